// Copyright 2026 The hevsize Authors.
#include "server/store/page_token.h"

#include <bit>
#include <charconv>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"

namespace hevsize::server {
namespace {

Status MalformedTokenError() { return InvalidArgumentError("page_token is malformed"); }

bool IsLowerHex(std::string_view s) {
  for (char ch : s) {
    if (!((ch >= '0' && ch <= '9') || (ch >= 'a' && ch <= 'f'))) return false;
  }
  return true;
}

}  // namespace

std::string EncodePageToken(const PageToken& t) {
  return absl::BytesToHexString(absl::StrCat(absl::string_view(&t.kind, 1), ":", t.a, ":", t.b, ":", t.text));
}

StatusOr<PageToken> DecodePageToken(std::string_view token, char expected_kind) {
  if (token.size() % 2 != 0 || token.size() < 12 || !IsLowerHex(token)) return MalformedTokenError();
  const std::string raw = absl::HexStringToBytes(absl::string_view(token.data(), token.size()));
  if (raw.size() < 6 || raw[0] != expected_kind || raw[1] != ':') return MalformedTokenError();
  PageToken t;
  t.kind = raw[0];
  const char* p = raw.data() + 2;
  const char* end = raw.data() + raw.size();
  for (std::int64_t* field : {&t.a, &t.b}) {
    const auto [next, ec] = std::from_chars(p, end, *field);
    if (ec != std::errc() || next == end || *next != ':') return MalformedTokenError();
    p = next + 1;
  }
  t.text.assign(p, end);
  return t;
}

std::int64_t DoubleBits(double v) { return std::bit_cast<std::int64_t>(v); }
double BitsDouble(std::int64_t bits) { return std::bit_cast<double>(bits); }

StatusOr<int> ResolvePageSize(int page_size, int default_size) {
  constexpr int kMaxPageSize = 1000;
  if (page_size == 0) return default_size;
  if (page_size < 0 || page_size > kMaxPageSize) {
    return InvalidArgumentError(absl::StrCat("page_size = ", page_size, " is outside [0, ", kMaxPageSize,
                                             "] (0 means the default, ", default_size, ")"));
  }
  return page_size;
}

}  // namespace hevsize::server
