// Copyright 2026 The hevsize Authors.
//
// Wall-clock time as stored in the database (milliseconds since the Unix
// epoch). Thread-safe.
#ifndef HEVSIZE_SERVER_COMMON_CLOCK_H_
#define HEVSIZE_SERVER_COMMON_CLOCK_H_

#include <chrono>
#include <cstdint>
#include <ctime>
#include <string>

namespace hevsize::server {

inline std::int64_t NowUnixMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// A Unix time in ms as UTC text to the second: "2026-05-01T12:00:00Z".
inline std::string UtcTimeText(std::int64_t unix_ms) {
  const std::time_t t = static_cast<std::time_t>(unix_ms / 1000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_COMMON_CLOCK_H_
