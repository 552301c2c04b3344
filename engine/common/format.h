// Copyright 2026 The hevsize Authors.
//
// Number formatting shared by messages, tables and files.
#ifndef HEVSIZE_ENGINE_COMMON_FORMAT_H_
#define HEVSIZE_ENGINE_COMMON_FORMAT_H_

#include <string>

namespace hevsize {

// Shortest decimal text that parses back to exactly `v` ("0.1", "4.769",
// "1e-09", "nan", "inf").
std::string ShortestDouble(double v);

// printf-style "%.*f".
std::string FixedDouble(double v, int decimals);

}  // namespace hevsize

#endif  // HEVSIZE_ENGINE_COMMON_FORMAT_H_
