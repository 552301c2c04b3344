// Copyright 2026 The hevsize Authors.
//
// Giving freed heap memory back to the system. glibc's malloc keeps the
// pages of freed blocks in its arenas (one per thread that allocated, up to
// 8 x cores): after a load of DP solves (each a few to hundreds of MB of
// tables, freed when the solve ends) the server's resident set stayed at
// 159-379 MB against 23 MB idle. The server calls ReleaseFreedMemory at its
// idle transitions: the last computation in flight has finished
// (EvaluationCache, and the evaluator role's EvaluateBatch), and the last
// open WatchStudy stream has closed (SizingServiceImpl, on the watch thread:
// 1 000 streams leave ~230-280 MB of freed event and stream buffers that the
// cache's trim, which comes first, cannot see). Its cost (a walk over every
// arena's free lists under the arena's lock) is thus never paid between the
// solves of a busy server. Memory still in use is untouched. Figures:
// docs/benchmarks/memory.md.
//
// Thread-safe (malloc_trim takes each arena's lock in turn).
#ifndef HEVSIZE_SERVER_COMMON_MEMORY_H_
#define HEVSIZE_SERVER_COMMON_MEMORY_H_

#include <cstdint>
#include <string_view>

namespace hevsize::server {

// Returns the free pages of every malloc arena to the system
// (malloc_trim(0) with glibc; nothing elsewhere). True when some memory was
// released. Logs at debug level "returned freed memory to the system" with
// `reason` (which idle transition, e.g. "last watch stream closed") and the
// resident set before and after in MB. The environment variable
// HEVSIZE_MALLOC_TRIM=0 (read once) turns it off, log line included: the
// memory benchmarks' "before" figures (docs/benchmarks/memory.md).
bool ReleaseFreedMemory(std::string_view reason);

// The resident set size of this process in bytes (/proc/self/statm), or -1
// where it cannot be read.
std::int64_t ResidentBytes();

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_COMMON_MEMORY_H_
