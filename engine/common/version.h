// Copyright 2026 The hevsize Authors.
//
// The hevsize release version, printed by `--version` of every binary and
// returned by GetServerInfo. The top-level CMakeLists.txt refuses to configure
// when this string disagrees with project(VERSION) (a constant rather than a
// compile definition, so that a version bump recompiles one header's users
// only and ccache stays warm).
#ifndef HEVSIZE_ENGINE_COMMON_VERSION_H_
#define HEVSIZE_ENGINE_COMMON_VERSION_H_

namespace hevsize {

inline constexpr const char kVersion[] = "0.1.0";

}  // namespace hevsize

#endif  // HEVSIZE_ENGINE_COMMON_VERSION_H_
