// Copyright 2026 The hevsize Authors.
//
// Range checks of plain-data parameter structs whose validation messages read
// "<field> = <value> must be in <range>" (MassParameters, CostParameters, the
// payload). `range` is the interval exactly as the struct's header documents
// it ("(0, 100000]"), so the message and the manual agree.
//
// Pure functions; thread-safe.
#ifndef HEVSIZE_ENGINE_COMMON_RANGE_CHECK_H_
#define HEVSIZE_ENGINE_COMMON_RANGE_CHECK_H_

#include <initializer_list>
#include <string_view>

#include "engine/common/status.h"

namespace hevsize {

// OK when `v` is finite and lo <= v <= hi (lo < v when `lo_open`); otherwise
// INVALID_ARGUMENT "<field> = <v> must be in <range>".
Status CheckRange(std::string_view field, double v, double lo, bool lo_open, double hi, std::string_view range);

// One double field of a struct and its documented interval.
struct RangeField {
  const char* name;
  double value;
  double lo;
  bool lo_open;
  double hi;
  const char* range;
};

// CheckRange of each field in order, the field named "<prefix><name>"; the
// first failure is returned.
Status CheckRanges(std::string_view prefix, std::initializer_list<RangeField> fields);

}  // namespace hevsize

#endif  // HEVSIZE_ENGINE_COMMON_RANGE_CHECK_H_
