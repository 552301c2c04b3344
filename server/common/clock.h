// Copyright 2026 The hevsize Authors.
//
// Wall-clock time as stored in the database (milliseconds since the Unix
// epoch). Thread-safe.
#ifndef HEVSIZE_SERVER_COMMON_CLOCK_H_
#define HEVSIZE_SERVER_COMMON_CLOCK_H_

#include <chrono>
#include <cstdint>

namespace hevsize::server {

inline std::int64_t NowUnixMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_COMMON_CLOCK_H_
