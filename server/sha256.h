// Copyright 2026 The hevsize Authors.
//
// SHA-256 (FIPS 180-4, section 6.2), for cache keys and content hashes. Not
// for secrets: it makes no attempt at constant time or at wiping its state.
//
//   std::string key = Sha256Hex("eval " + fingerprint);   // 64 lowercase hex
//
//   Sha256 h;                        // streaming form, same digest
//   h.Update(part1); h.Update(part2.data(), part2.size());
//   std::array<std::uint8_t, 32> digest = h.Finish();
//
// Thread safety: Sha256Hex is reentrant; a Sha256 object is a value that one
// thread uses at a time.
#ifndef HEVSIZE_SERVER_SHA256_H_
#define HEVSIZE_SERVER_SHA256_H_

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace hevsize::server {

class Sha256 {
 public:
  static constexpr std::size_t kDigestBytes = 32;

  Sha256();  // Ready for the first Update.

  // Appends bytes to the message. Any split of a message into Update calls
  // gives the same digest.
  void Update(std::string_view data);
  void Update(const void* data, std::size_t size);

  // The digest of everything appended since construction (or since the last
  // Finish), and resets the object to its initial state for a new message.
  std::array<std::uint8_t, kDigestBytes> Finish();

 private:
  void Reset();
  void ProcessBlock(const std::uint8_t* block);

  std::array<std::uint32_t, 8> state_;
  std::array<std::uint8_t, 64> buffer_;
  std::size_t buffered_ = 0;       // bytes in buffer_, < 64
  std::uint64_t total_bytes_ = 0;  // message length so far
};

// SHA-256 of `data` as 64 lowercase hex digits.
std::string Sha256Hex(std::string_view data);

// 64 lowercase hex digits of a digest returned by Sha256::Finish.
std::string DigestHex(const std::array<std::uint8_t, Sha256::kDigestBytes>& digest);

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_SHA256_H_
