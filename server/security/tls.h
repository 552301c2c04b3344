// Copyright 2026 The hevsize Authors.
//
// TLS for hevsize-server (--tls-cert, --tls-key, --tls-client-ca,
// --tls-reload-s; docs/operations/security.md).
//
// The server's certificate chain and key (PEM) are served through gRPC's
// FileWatcherCertificateProvider, which re-reads the files every
// `reload_s` seconds and uses the new pair for new connections when their
// contents changed (replace both files atomically, e.g. write and rename;
// connections already open keep theirs). With `client_ca` the server asks
// every client for a certificate and refuses a connection whose certificate
// does not verify against that CA bundle (mutual TLS; also re-read).
// Without it no client certificate is requested.
//
// Thread safety: the functions are reentrant.
#ifndef HEVSIZE_SERVER_SECURITY_TLS_H_
#define HEVSIZE_SERVER_SECURITY_TLS_H_

#include <memory>
#include <string>

#include <grpcpp/security/server_credentials.h>

#include "engine/common/status.h"

namespace hevsize::server {

inline constexpr int kDefaultTlsReloadS = 60;

struct TlsServerFiles {
  std::string cert;        // PEM certificate chain, the server's first
  std::string key;         // PEM private key of the first certificate
  std::string client_ca;   // PEM CA bundle for client certificates; empty: no client certificates
  int reload_s = kDefaultTlsReloadS;  // seconds between checks of the files, [1, 86400]
};

// Checks the files once at start, so that a bad flag fails there and not at
// the first handshake: each readable and PEM, the key that of the
// certificate, the CA bundle holding at least one certificate.
// INVALID_ARGUMENT naming the flag and the file ("--tls-key: /x/key.pem does
// not match the certificate of --tls-cert").
Status ValidateTlsServerFiles(const TlsServerFiles& files);

// Whether `host` (of --listen HOST:PORT) is a loopback address:
// "localhost", 127.0.0.0/8, "[::1]" or "::1".
bool IsLoopbackHost(const std::string& host);

// The credentials (grpc::experimental::TlsServerCredentials over a
// FileWatcherCertificateProvider) for validated files.
std::shared_ptr<grpc::ServerCredentials> MakeTlsServerCredentials(const TlsServerFiles& files);

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_SECURITY_TLS_H_
