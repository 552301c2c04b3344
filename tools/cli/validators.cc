// Copyright 2026 The hevsize Authors.
#include "tools/cli/validators.h"

#include <algorithm>
#include <charconv>
#include <cmath>

#include "engine/common/format.h"

namespace hevsize::cli {

CLI::Validator FiniteRange(double lo, double hi, bool open_low) {
  const std::string desc = std::string(open_low ? "(" : "[") + ShortestDouble(lo) + ", " +
                           (std::isfinite(hi) ? ShortestDouble(hi) + "]" : std::string("inf)"));
  return CLI::Validator(
      [lo, hi, open_low, desc](std::string& s) -> std::string {
        double v = 0;
        const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
        if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v)) {
          return "'" + s + "' is not a finite number";
        }
        if ((open_low ? !(v > lo) : !(v >= lo)) || v > hi) return s + " is outside " + desc;
        return "";
      },
      desc);
}

CLI::Validator IntRange(long long lo, long long hi) {
  const std::string desc = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
      [lo, hi, desc](std::string& s) -> std::string {
        long long v = 0;
        const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
        if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size()) return "'" + s + "' is not an integer";
        if (v < lo || v > hi) return s + " is outside " + desc;
        return "";
      },
      desc);
}

CLI::Validator OneOf(std::vector<std::string> names) {
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
  return CLI::Validator(
      [names, list](std::string& s) -> std::string {
        if (std::find(names.begin(), names.end(), s) != names.end()) return "";
        return "'" + s + "' is not one of " + list;
      },
      "{" + list + "}");
}

}  // namespace hevsize::cli
