// Copyright 2026 The hevsize Authors.
//
// The hevsize release version, printed by `--version` of every binary and
// returned by GetServerInfo. HEVSIZE_VERSION comes from project(VERSION) in
// the top-level CMakeLists.txt; the fallback keeps non-CMake builds honest.
#ifndef HEVSIZE_ENGINE_COMMON_VERSION_H_
#define HEVSIZE_ENGINE_COMMON_VERSION_H_

namespace hevsize {

#ifdef HEVSIZE_VERSION
inline constexpr const char kVersion[] = HEVSIZE_VERSION;
#else
inline constexpr const char kVersion[] = "unknown";
#endif

}  // namespace hevsize

#endif  // HEVSIZE_ENGINE_COMMON_VERSION_H_
