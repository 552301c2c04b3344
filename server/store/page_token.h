// Copyright 2026 The hevsize Authors.
//
// Page tokens of the store's listings. A token is the keyset position after
// the last row of a page: lowercase hex of "<kind>:<a>:<b>:<text>", where the
// kind names the listing (so that a token of one listing is rejected by
// another) and a, b, text are that listing's sort key. Objectives travel as
// their 64 IEEE bits (DoubleBits), so resuming is exact. Tokens are opaque to
// clients; the format is stable (tokens handed out before an upgrade keep
// working).
//
//   std::string t = EncodePageToken({kStudiesToken, created_ms, 0, id});
//   HEVSIZE_ASSIGN_OR_RETURN(PageToken p, DecodePageToken(t, kStudiesToken));
//
// Thread safety: pure functions.
#ifndef HEVSIZE_SERVER_STORE_PAGE_TOKEN_H_
#define HEVSIZE_SERVER_STORE_PAGE_TOKEN_H_

#include <cstdint>
#include <string>
#include <string_view>

#include "engine/common/status.h"

namespace hevsize::server {

struct PageToken {
  char kind = 0;
  std::int64_t a = 0;
  std::int64_t b = 0;
  std::string text;  // any bytes
};

inline constexpr char kStudiesToken = 'S';           // a = created_ms, text = id
inline constexpr char kStudyByOrdinalToken = 'O';    // a = ordinal
// The two rank kinds are 'R' and 'W' since store schema 4 (OPTIMAL rows by
// objective, then the rest): a token of the old order ('Q', 'V') is refused
// as malformed instead of resuming a listing in another order.
inline constexpr char kStudyByObjectiveToken = 'R';  // a = rank bits (objective, +inf if not OPTIMAL), b = ordinal, text = key
inline constexpr char kAllByCreationToken = 'C';     // a = created_ms, text = key
inline constexpr char kAllByObjectiveToken = 'W';    // a = rank bits, text = key

std::string EncodePageToken(const PageToken& token);

// INVALID_ARGUMENT "page_token is malformed" unless `token` is what
// EncodePageToken made for a token of `expected_kind`.
StatusOr<PageToken> DecodePageToken(std::string_view token, char expected_kind);

// The IEEE bits of a double and back (bit-exact, including -0.0 and NaNs).
std::int64_t DoubleBits(double v);
double BitsDouble(std::int64_t bits);

// page_size 0 means `default_size`; otherwise it must lie in [1, 1000]
// (INVALID_ARGUMENT naming the value and the bounds).
StatusOr<int> ResolvePageSize(int page_size, int default_size);

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_STORE_PAGE_TOKEN_H_
