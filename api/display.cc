// Copyright 2026 The hevsize Authors.
#include "api/display.h"

#include <algorithm>
#include <cstdio>

namespace hevsize::api {
namespace {

// Length of the valid, printable UTF-8 character at s[i] (1..4), or 0 when
// the byte starts no such character (a control byte or invalid UTF-8).
std::size_t PrintableCharLength(std::string_view s, std::size_t i) {
  const unsigned char c = static_cast<unsigned char>(s[i]);
  if (c >= 0x20 && c < 0x7f) return 1;
  if (c < 0xc2 || c > 0xf4) return 0;  // controls, DEL, continuation bytes, overlong leads
  const std::size_t n = c < 0xe0 ? 2 : c < 0xf0 ? 3 : 4;
  if (i + n > s.size()) return 0;
  unsigned cp = c & (n == 2 ? 0x1f : n == 3 ? 0x0f : 0x07);
  for (std::size_t k = 1; k < n; ++k) {
    const unsigned char b = static_cast<unsigned char>(s[i + k]);
    if ((b & 0xc0) != 0x80) return 0;
    cp = (cp << 6) | (b & 0x3f);
  }
  if ((n == 3 && cp < 0x800) || (n == 4 && (cp < 0x10000 || cp > 0x10ffff))) return 0;  // overlong, too big
  if (cp >= 0xd800 && cp <= 0xdfff) return 0;                                         // surrogates
  if (cp < 0xa0 || cp == 0x2028 || cp == 0x2029) return 0;                            // C1, line separators
  return n;
}

}  // namespace

std::string DisplayString(std::string_view s, std::size_t max_bytes) {
  std::string out;
  out.reserve(std::min(s.size(), max_bytes) + 8);
  std::size_t i = 0;
  while (i < s.size() && i < max_bytes) {
    const std::size_t n = PrintableCharLength(s, i);
    if (n > 0 && i + n > max_bytes) break;  // never split a character
    if (n == 1 && s[i] == '\\') {
      out += "\\\\";
    } else if (n > 0) {
      out.append(s.substr(i, n));
    } else {
      const unsigned char c = static_cast<unsigned char>(s[i]);
      if (c == '\n') {
        out += "\\n";
      } else if (c == '\r') {
        out += "\\r";
      } else if (c == '\t') {
        out += "\\t";
      } else {
        char buf[8];
        std::snprintf(buf, sizeof buf, "\\x%02x", c);
        out += buf;
      }
      i += 1;
      continue;
    }
    i += n;
  }
  if (i < s.size()) out += "...(+" + std::to_string(s.size() - i) + " bytes)";
  return out;
}

bool IsPrintableText(std::string_view s) {
  if (s.empty()) return false;
  for (std::size_t i = 0; i < s.size();) {
    const std::size_t n = PrintableCharLength(s, i);
    if (n == 0) return false;
    i += n;
  }
  return true;
}

}  // namespace hevsize::api
