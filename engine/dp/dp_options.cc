// Copyright 2026 The hevsize Authors.
#include "engine/dp/dp_options.h"

#include <cmath>

#include "engine/common/format.h"

namespace hevsize::engine {

Status ValidateDpOptions(const DpOptions& o) {
  auto bad = [](const char* field, const std::string& value, const char* constraint) {
    return InvalidArgumentError(std::string("DpOptions::") + field + " = " + value + " violates " + constraint);
  };
  if (!std::isfinite(o.soc_step) || !(o.soc_step > 0) || o.soc_step > 0.1) {
    return bad("soc_step", ShortestDouble(o.soc_step), "0 < soc_step <= 0.1");
  }
  if (o.torque_controls < 2 || o.torque_controls > 1001) {
    return bad("torque_controls", std::to_string(o.torque_controls), "2 <= torque_controls <= 1001");
  }
  if (!std::isfinite(o.shift_penalty_g) || o.shift_penalty_g < 0 || o.shift_penalty_g > 1000) {
    return bad("shift_penalty_g", ShortestDouble(o.shift_penalty_g), "0 <= shift_penalty_g <= 1000");
  }
  if (o.threads < 1 || o.threads > 256) return bad("threads", std::to_string(o.threads), "1 <= threads <= 256");
  if (o.boundary != DpBoundaryMethod::kLevelSet && o.boundary != DpBoundaryMethod::kNaive) {
    return bad("boundary", std::to_string(static_cast<int>(o.boundary)), "a DpBoundaryMethod value");
  }
  return OkStatus();
}

const char* DpBoundaryMethodName(DpBoundaryMethod m) {
  return m == DpBoundaryMethod::kLevelSet ? "level-set" : "naive";
}

}  // namespace hevsize::engine
