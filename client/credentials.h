// Copyright 2026 The hevsize Authors.
//
// How the client authenticates to hevsize-server (docs/operations/security.md):
//
//   * TLS: --tls-ca FILE (PEM CA bundle that signed the server's
//     certificate; the certificate must name the --server host) turns the
//     channel into TLS; --tls-cert FILE with --tls-key FILE add a client
//     certificate for a server with --tls-client-ca (mutual TLS). Without
//     them the channel is plaintext.
//   * Token: read from --token-file FILE (its first line, surrounding
//     whitespace dropped) or, without it, from the environment variable
//     HEVSIZE_TOKEN; never from the command line (argv is visible to every
//     user of the machine). Sent on every call, streams included, as
//     `authorization: Bearer TOKEN` metadata. A token is 1 to 4096 printable
//     ASCII characters without spaces. Errors never quote the token or name
//     the token file.
//
// Thread safety: the functions are reentrant.
#ifndef HEVSIZE_CLIENT_CREDENTIALS_H_
#define HEVSIZE_CLIENT_CREDENTIALS_H_

#include <memory>
#include <optional>
#include <string>

#include <grpcpp/grpcpp.h>

#include "engine/common/status.h"

namespace hevsize::client {

inline constexpr char kTokenEnvironmentVariable[] = "HEVSIZE_TOKEN";
inline constexpr std::size_t kMaxTokenBytes = 4096;

struct ChannelSecurity {
  std::string tls_ca;    // PEM file; empty: plaintext
  std::string tls_cert;  // PEM file; with tls_key
  std::string tls_key;
  std::string token;     // empty: no authorization metadata
};

// The token: --token-file's first line when `token_file` is given, else
// `env_token` (nullptr or empty: no token). INVALID_ARGUMENT "--token-file:
// ..." or "HEVSIZE_TOKEN: ..." for an unreadable or empty file or a token
// with spaces, control characters or more than kMaxTokenBytes.
StatusOr<std::string> ReadToken(const std::optional<std::string>& token_file, const char* env_token);

// Checks the flag combination and reads the PEM files: INVALID_ARGUMENT
// naming the flag ("--tls-cert needs --tls-key and --tls-ca", "--tls-ca:
// cannot read FILE").
StatusOr<std::shared_ptr<grpc::ChannelCredentials>> MakeChannelCredentials(const ChannelSecurity& security);

// The channel to `server` with MakeChannelCredentials and, when
// security.token is set, an interceptor that adds the authorization metadata
// to every call; the channel arguments of MakeChannel (invocation.h).
StatusOr<std::shared_ptr<grpc::Channel>> MakeSecureChannel(const std::string& server, const ChannelSecurity& security);
// The same with the caller's channel arguments (the coordinator's evaluator
// channel: its service config; server/evaluation/remote_evaluator.h).
StatusOr<std::shared_ptr<grpc::Channel>> MakeSecureChannel(const std::string& server, const ChannelSecurity& security,
                                                           const grpc::ChannelArguments& arguments);

}  // namespace hevsize::client

#endif  // HEVSIZE_CLIENT_CREDENTIALS_H_
