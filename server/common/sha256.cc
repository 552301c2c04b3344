// Copyright 2026 The hevsize Authors.
#include "server/common/sha256.h"

#include <openssl/evp.h>

#include "absl/strings/escaping.h"
#include "engine/common/check.h"

namespace hevsize::server {

void Sha256::CtxDeleter::operator()(evp_md_ctx_st* ctx) const { EVP_MD_CTX_free(ctx); }

Sha256::Sha256() : ctx_(EVP_MD_CTX_new()) {
  HEVSIZE_CHECK(ctx_ != nullptr) << "EVP_MD_CTX_new failed";
  Reset();
}

Sha256::~Sha256() = default;
Sha256::Sha256(Sha256&&) noexcept = default;
Sha256& Sha256::operator=(Sha256&&) noexcept = default;

void Sha256::Reset() {
  HEVSIZE_CHECK(EVP_DigestInit_ex(ctx_.get(), EVP_sha256(), nullptr) == 1) << "EVP_DigestInit_ex(sha256) failed";
}

void Sha256::Update(std::string_view data) { Update(data.data(), data.size()); }

void Sha256::Update(const void* data, std::size_t size) {
  HEVSIZE_CHECK(ctx_ != nullptr) << "Sha256 used after being moved from";
  if (size == 0) return;
  HEVSIZE_CHECK(EVP_DigestUpdate(ctx_.get(), data, size) == 1) << "EVP_DigestUpdate failed";
}

std::array<std::uint8_t, Sha256::kDigestBytes> Sha256::Finish() {
  HEVSIZE_CHECK(ctx_ != nullptr) << "Sha256 used after being moved from";
  std::array<std::uint8_t, kDigestBytes> digest;
  unsigned int size = 0;
  HEVSIZE_CHECK(EVP_DigestFinal_ex(ctx_.get(), digest.data(), &size) == 1 && size == kDigestBytes)
      << "EVP_DigestFinal_ex failed";
  Reset();
  return digest;
}

std::string DigestHex(const std::array<std::uint8_t, Sha256::kDigestBytes>& digest) {
  return absl::BytesToHexString(
      absl::string_view(reinterpret_cast<const char*>(digest.data()), digest.size()));  // lowercase
}

std::string Sha256Hex(std::string_view data) {
  std::array<std::uint8_t, Sha256::kDigestBytes> digest;
  unsigned int size = 0;
  HEVSIZE_CHECK(EVP_Digest(data.data(), data.size(), digest.data(), &size, EVP_sha256(), nullptr) == 1 &&
                size == Sha256::kDigestBytes)
      << "EVP_Digest(sha256) failed";
  return DigestHex(digest);
}

}  // namespace hevsize::server
