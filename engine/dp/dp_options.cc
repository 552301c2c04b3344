// Copyright 2026 The hevsize Authors.
#include "engine/dp/dp_options.h"

#include <cmath>
#include <string>
#include <string_view>

#include "engine/common/format.h"

namespace hevsize::engine {

namespace {

// The visitor of ValidateDpOptions: the first violation wins. Messages:
// "<prefix><field> = <value> violates <lo> <(=) <field> <= <hi>", the prefix
// "DpOptions::" by default.
struct Validator {
  std::string_view prefix;
  Status status;

  Status Bad(std::string_view field, const std::string& value, const std::string& constraint) const {
    return InvalidArgumentError(std::string(prefix) + std::string(field) + " = " + value + " violates " + constraint);
  }
  static std::string Constraint(std::string_view field, const DpOptionRange& r) {
    return ShortestDouble(r.lo) + (r.lo_open ? " < " : " <= ") + std::string(field) + " <= " + ShortestDouble(r.hi);
  }
  void operator()(std::string_view field, double v, const DpOptionRange& r) {
    if (!status.ok()) return;
    if (!std::isfinite(v) || (r.lo_open ? !(v > r.lo) : v < r.lo) || v > r.hi) {
      status = Bad(field, ShortestDouble(v), Constraint(field, r));
    }
  }
  void operator()(std::string_view field, int v, const DpOptionRange& r) {
    if (!status.ok()) return;
    if ((r.lo_open ? !(v > r.lo) : v < r.lo) || v > r.hi) status = Bad(field, std::to_string(v), Constraint(field, r));
  }
  void operator()(std::string_view, bool, const DpOptionRange&) {}
  void operator()(std::string_view field, DpBoundaryMethod m, const DpOptionRange&) {
    if (!status.ok()) return;
    if (m != DpBoundaryMethod::kLevelSet && m != DpBoundaryMethod::kNaive) {
      status = Bad(field, std::to_string(static_cast<int>(m)), "a DpBoundaryMethod value");
    }
  }
};

}  // namespace

Status ValidateDpOptions(const DpOptions& o, std::string_view field_prefix) {
  Validator validator{field_prefix, OkStatus()};
  VisitFields(o, validator);
  return validator.status;
}

const char* DpBoundaryMethodName(DpBoundaryMethod m) {
  return m == DpBoundaryMethod::kLevelSet ? "level-set" : "naive";
}

}  // namespace hevsize::engine
