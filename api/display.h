// Copyright 2026 The hevsize Authors.
//
// Untrusted strings made safe to show: an id, a name or a
// message that came from a client or from the store is echoed in an error
// message, printed by the client or written to a terminal only through
// DisplayString, which
//   - keeps printable ASCII and valid UTF-8 (except U+2028/U+2029 and C1
//     controls) as is, and a backslash doubled;
//   - escapes \n \r \t, every other control byte and every byte of invalid
//     UTF-8 as \xNN (so NUL, ESC sequences and newlines cannot forge lines or
//     move the cursor);
//   - cuts the input at `max_bytes` (on a character boundary) and says how
//     much was cut: "...(+9936 bytes)".
//
// Pure functions; thread-safe.
#ifndef HEVSIZE_API_DISPLAY_H_
#define HEVSIZE_API_DISPLAY_H_

#include <cstddef>
#include <string>
#include <string_view>

namespace hevsize::api {

// Echoed inputs (ids, names) in error messages are cut to this many bytes.
inline constexpr std::size_t kMaxEchoBytes = 64;
// Any client-visible error message is cut to this many bytes.
inline constexpr std::size_t kMaxMessageBytes = 1024;

// `s` escaped as above and cut after `max_bytes` input bytes.
std::string DisplayString(std::string_view s, std::size_t max_bytes = kMaxEchoBytes);

// True when `s` is non-empty printable text: valid UTF-8 without control
// characters (C0, DEL, C1, U+2028, U+2029). Study names must be.
bool IsPrintableText(std::string_view s);

}  // namespace hevsize::api

#endif  // HEVSIZE_API_DISPLAY_H_
