// Copyright 2026 The hevsize Authors.
#include "server/security/tls.h"

#include <openssl/bio.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/x509.h>

#include <grpcpp/security/tls_certificate_provider.h>
#include <grpcpp/security/tls_credentials_options.h>

namespace hevsize::server {
namespace {

struct BioCloser {
  void operator()(BIO* b) const { BIO_free(b); }
};
struct X509Closer {
  void operator()(X509* x) const { X509_free(x); }
};
struct KeyCloser {
  void operator()(EVP_PKEY* k) const { EVP_PKEY_free(k); }
};

Status FlagError(const char* flag, const std::string& path, const std::string& what) {
  return InvalidArgumentError(std::string(flag) + ": " + path + " " + what);
}

std::unique_ptr<BIO, BioCloser> OpenFile(const std::string& path) {
  return std::unique_ptr<BIO, BioCloser>(BIO_new_file(path.c_str(), "r"));
}

}  // namespace

Status ValidateTlsServerFiles(const TlsServerFiles& f) {
  if (f.cert.empty() != f.key.empty()) {
    return InvalidArgumentError(f.cert.empty() ? "--tls-key needs --tls-cert" : "--tls-cert needs --tls-key");
  }
  if (f.cert.empty() && !f.client_ca.empty()) return InvalidArgumentError("--tls-client-ca needs --tls-cert and --tls-key");
  if (f.reload_s < 1 || f.reload_s > 86400) {
    return InvalidArgumentError("--tls-reload-s = " + std::to_string(f.reload_s) + " is outside [1, 86400]");
  }
  if (f.cert.empty()) return OkStatus();

  auto cert_bio = OpenFile(f.cert);
  if (!cert_bio) return FlagError("--tls-cert", f.cert, "cannot be read");
  std::unique_ptr<X509, X509Closer> cert(PEM_read_bio_X509(cert_bio.get(), nullptr, nullptr, nullptr));
  if (!cert) return FlagError("--tls-cert", f.cert, "holds no PEM certificate");
  auto key_bio = OpenFile(f.key);
  if (!key_bio) return FlagError("--tls-key", f.key, "cannot be read");
  std::unique_ptr<EVP_PKEY, KeyCloser> key(PEM_read_bio_PrivateKey(key_bio.get(), nullptr, nullptr, nullptr));
  if (!key) return FlagError("--tls-key", f.key, "holds no unencrypted PEM private key");
  if (X509_check_private_key(cert.get(), key.get()) != 1) {
    return FlagError("--tls-key", f.key, "does not match the certificate of --tls-cert");
  }
  if (!f.client_ca.empty()) {
    auto ca_bio = OpenFile(f.client_ca);
    if (!ca_bio) return FlagError("--tls-client-ca", f.client_ca, "cannot be read");
    std::unique_ptr<X509, X509Closer> ca(PEM_read_bio_X509(ca_bio.get(), nullptr, nullptr, nullptr));
    if (!ca) return FlagError("--tls-client-ca", f.client_ca, "holds no PEM certificate");
  }
  return OkStatus();
}

bool IsLoopbackHost(const std::string& host) {
  return host == "localhost" || host == "[::1]" || host == "::1" || host.rfind("127.", 0) == 0;
}

std::shared_ptr<grpc::ServerCredentials> MakeTlsServerCredentials(const TlsServerFiles& f) {
  auto provider = std::make_shared<grpc::experimental::FileWatcherCertificateProvider>(
      f.key, f.cert, f.client_ca, static_cast<unsigned int>(f.reload_s));
  grpc::experimental::TlsServerCredentialsOptions options(provider);
  options.watch_identity_key_cert_pairs();
  if (f.client_ca.empty()) {
    options.set_cert_request_type(GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE);
  } else {
    options.watch_root_certs();
    options.set_cert_request_type(GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY);
  }
  return grpc::experimental::TlsServerCredentials(options);
}

}  // namespace hevsize::server
