// Copyright 2026 The hevsize Authors.
//
// SHA-256 (FIPS 180-4), for cache keys and content hashes: OpenSSL's EVP
// digest (EVP_sha256) behind the project's names. Not for secrets.
//
//   std::string key = Sha256Hex("eval " + fingerprint);   // 64 lowercase hex
//
//   Sha256 h;                        // streaming form, same digest
//   h.Update(part1); h.Update(part2.data(), part2.size());
//   std::array<std::uint8_t, 32> digest = h.Finish();
//
// The digests are the keys of stored databases: they must never change
// (tests/server/common/sha256_test.cc pins the NIST vectors and a stored cache key).
// An OpenSSL failure (memory exhaustion) is a HEVSIZE_CHECK failure.
//
// Thread safety: Sha256Hex and DigestHex are reentrant; a Sha256 object is
// movable, not copyable, and used by one thread at a time.
#ifndef HEVSIZE_SERVER_COMMON_SHA256_H_
#define HEVSIZE_SERVER_COMMON_SHA256_H_

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

struct evp_md_ctx_st;  // OpenSSL's EVP_MD_CTX; the header stays OpenSSL-free

namespace hevsize::server {

class Sha256 {
 public:
  static constexpr std::size_t kDigestBytes = 32;

  Sha256();  // Ready for the first Update.
  ~Sha256();
  Sha256(Sha256&&) noexcept;
  Sha256& operator=(Sha256&&) noexcept;
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;

  // Appends bytes to the message. Any split of a message into Update calls
  // gives the same digest.
  void Update(std::string_view data);
  void Update(const void* data, std::size_t size);

  // The digest of everything appended since construction (or since the last
  // Finish), and resets the object to its initial state for a new message.
  std::array<std::uint8_t, kDigestBytes> Finish();

 private:
  struct CtxDeleter {
    void operator()(evp_md_ctx_st* ctx) const;
  };
  void Reset();

  std::unique_ptr<evp_md_ctx_st, CtxDeleter> ctx_;
};

// SHA-256 of `data` as 64 lowercase hex digits.
std::string Sha256Hex(std::string_view data);

// 64 lowercase hex digits of a digest returned by Sha256::Finish.
std::string DigestHex(const std::array<std::uint8_t, Sha256::kDigestBytes>& digest);

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_COMMON_SHA256_H_
