// Copyright 2026 The hevsize Authors.
#include "server/common/memory.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "engine/common/log.h"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace hevsize::server {

bool ReleaseFreedMemory(std::string_view reason) {
#if defined(__GLIBC__)
  static const bool enabled = [] {
    const char* v = std::getenv("HEVSIZE_MALLOC_TRIM");
    return v == nullptr || std::string_view(v) != "0";
  }();
  if (!enabled) return false;
  const std::int64_t before = ResidentBytes();
  const bool released = malloc_trim(0) == 1;
  const std::int64_t after = ResidentBytes();
  log::Logger("memory").Debug("returned freed memory to the system",
                              {{"reason", reason},
                               {"released", released},
                               {"rss_before_mb", before >> 20},
                               {"rss_after_mb", after >> 20}});
  return released;
#else
  (void)reason;
  return false;
#endif
}

std::int64_t ResidentBytes() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (f == nullptr) return -1;
  long long size = 0, resident = 0;
  const int n = std::fscanf(f, "%lld %lld", &size, &resident);
  std::fclose(f);
  if (n != 2) return -1;
  return static_cast<std::int64_t>(resident) * static_cast<std::int64_t>(::sysconf(_SC_PAGESIZE));
}

}  // namespace hevsize::server
