// Copyright 2026 The hevsize Authors.
//
// Certificates made at test time with OpenSSL's C API (no openssl binary
// needed): a self-signed CA and leaf certificates it signs, EC P-256 keys,
// PEM text. Leaves name 127.0.0.1 and localhost (subjectAltName), valid
// from one hour ago for 1 day.
#ifndef HEVSIZE_TESTS_SERVER_TEST_CERTIFICATES_H_
#define HEVSIZE_TESTS_SERVER_TEST_CERTIFICATES_H_

#include <string>

namespace hevsize::testing {

struct PemPair {
  std::string cert;  // PEM certificate
  std::string key;   // PEM private key (PKCS#8, unencrypted)
};

class TestCa {
 public:
  explicit TestCa(const std::string& common_name);
  ~TestCa();
  TestCa(const TestCa&) = delete;
  TestCa& operator=(const TestCa&) = delete;

  const std::string& cert_pem() const { return ca_.cert; }
  // A leaf signed by this CA; `server` adds serverAuth, else clientAuth.
  PemPair Issue(const std::string& common_name, bool server) const;

 private:
  PemPair ca_;
  void* key_ = nullptr;   // EVP_PKEY*
  void* cert_ = nullptr;  // X509*
};

// Writes `text` to `path` atomically (a temporary file, then rename).
void WriteFileAtomically(const std::string& path, const std::string& text);

}  // namespace hevsize::testing

#endif  // HEVSIZE_TESTS_SERVER_TEST_CERTIFICATES_H_
