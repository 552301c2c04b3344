// Copyright 2026 The hevsize Authors.
#include "engine/common/range_check.h"

#include <cmath>
#include <string>

#include "engine/common/format.h"

namespace hevsize {

Status CheckRange(std::string_view field, double v, double lo, bool lo_open, double hi, std::string_view range) {
  const bool ok = std::isfinite(v) && (lo_open ? v > lo : v >= lo) && v <= hi;
  if (ok) return OkStatus();
  return InvalidArgumentError(std::string(field) + " = " + ShortestDouble(v) + " must be in " + std::string(range));
}

Status CheckRanges(std::string_view prefix, std::initializer_list<RangeField> fields) {
  for (const RangeField& f : fields) {
    HEVSIZE_RETURN_IF_ERROR(CheckRange(std::string(prefix) + f.name, f.value, f.lo, f.lo_open, f.hi, f.range));
  }
  return OkStatus();
}

}  // namespace hevsize
