// Copyright 2026 The hevsize Authors.
#include "engine/powertrain/model_parameters.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <string_view>

#include "engine/common/format.h"

namespace hevsize::engine {

double LinearTable::operator()(double at) const {
  HEVSIZE_CHECK(!x.empty() && x.size() == y.size()) << "malformed LinearTable";
  if (std::isnan(at)) return at;
  if (at <= x.front()) return y.front();
  if (at >= x.back()) return y.back();
  // First breakpoint strictly greater than `at`.
  const auto it = std::upper_bound(x.begin(), x.end(), at);
  const size_t hi = static_cast<size_t>(it - x.begin());
  const size_t lo = hi - 1;
  const double w = (at - x[lo]) / (x[hi] - x[lo]);
  return y[lo] + w * (y[hi] - y[lo]);
}

namespace {

std::string Num(double v) { return ShortestDouble(v); }

Status Positive(const char* field, double v) {
  if (!std::isfinite(v) || !(v > 0)) {
    return InvalidArgumentError(std::string(field) + " = " + Num(v) + " must be finite and > 0");
  }
  return OkStatus();
}

Status NonNegative(const char* field, double v) {
  if (!std::isfinite(v) || v < 0) {
    return InvalidArgumentError(std::string(field) + " = " + Num(v) + " must be finite and >= 0");
  }
  return OkStatus();
}

Status Finite(const char* field, double v) {
  if (!std::isfinite(v)) return InvalidArgumentError(std::string(field) + " = " + Num(v) + " must be finite");
  return OkStatus();
}

Status Fraction(const char* field, double v) {
  if (!std::isfinite(v) || !(v > 0) || v > 1) {
    return InvalidArgumentError(std::string(field) + " = " + Num(v) + " must be in (0, 1]");
  }
  return OkStatus();
}

Status ValidTable(std::string_view field, const LinearTable& t, bool values_positive) {
  const std::string f(field);
  if (t.x.size() < 2 || t.x.size() != t.y.size()) {
    return InvalidArgumentError(f + " must have >= 2 breakpoints and as many values");
  }
  for (size_t i = 0; i < t.x.size(); ++i) {
    if (!std::isfinite(t.x[i]) || !std::isfinite(t.y[i])) {
      return InvalidArgumentError(f + "[" + std::to_string(i) + "] is not finite");
    }
    if (i > 0 && !(t.x[i] > t.x[i - 1])) {
      return InvalidArgumentError(f + " breakpoints must increase strictly (index " + std::to_string(i) + ")");
    }
    if (values_positive && !(t.y[i] > 0)) {
      return InvalidArgumentError(f + "[" + std::to_string(i) + "] = " + Num(t.y[i]) + " must be > 0");
    }
  }
  return OkStatus();
}

// "battery." of "battery.soc_max" (empty for a top-level field).
std::string_view Section(std::string_view field) {
  const size_t dot = field.rfind('.');
  return dot == std::string_view::npos ? std::string_view() : field.substr(0, dot + 1);
}

Status CheckScalar(std::string_view name, double v, const FieldCheck& c) {
  const std::string field(name);
  switch (c.range) {
    case FieldRange::kAny:
      return OkStatus();
    case FieldRange::kPositive:
      return Positive(field.c_str(), v);
    case FieldRange::kNonNegative:
      return NonNegative(field.c_str(), v);
    case FieldRange::kFinite:
      return Finite(field.c_str(), v);
    case FieldRange::kFraction:
      return Fraction(field.c_str(), v);
    case FieldRange::kPositiveAbove:
      HEVSIZE_RETURN_IF_ERROR(Positive(field.c_str(), v));
      if (!(v > *c.other)) {
        return InvalidArgumentError(field + " must exceed " + std::string(Section(name)) + c.other_name);
      }
      return OkStatus();
    case FieldRange::kUnitWindowUpper: {
      const std::string_view short_name = name.substr(Section(name).size());
      if (!(*c.other >= 0 && *c.other < v && v <= 1)) {
        return InvalidArgumentError(std::string(Section(name)) + c.other_name + "/" + std::string(short_name) +
                                    " must satisfy 0 <= " + c.other_name + " < " + std::string(short_name) +
                                    " <= 1");
      }
      return OkStatus();
    }
    case FieldRange::kPercent:
      if (!std::isfinite(v) || v < 0 || v > 100) {
        return InvalidArgumentError(field + " = " + Num(v) + " must be in [0, 100]");
      }
      return OkStatus();
    case FieldRange::kWithin:
      if (!(v >= *c.other && v <= *c.other_high)) {
        return InvalidArgumentError(field + " = " + Num(v) + " must be in [" + c.other_name + ", " +
                                    c.other_high_name + "]");
      }
      return OkStatus();
    default:
      break;
  }
  HEVSIZE_CHECK(false) << field << ": range " << static_cast<int>(c.range) << " is not one of a number";
  return OkStatus();
}

// The visitor of ValidateModelParameters: the first violation wins.
struct Validator {
  Status status;

  void operator()(std::string_view name, double v, const FieldCheck& c) {
    if (status.ok()) status = CheckScalar(name, v, c);
  }
  void operator()(std::string_view name, int, const FieldCheck& c) {
    HEVSIZE_CHECK(c.range == FieldRange::kAny) << name << ": integer fields carry no range";
  }
  void operator()(std::string_view name, const std::string&, const FieldCheck& c) {
    HEVSIZE_CHECK(c.range == FieldRange::kAny) << name << ": string fields carry no range";
  }
  void operator()(std::string_view name, const LinearTable& t, const FieldCheck& c) {
    if (!status.ok()) return;
    HEVSIZE_CHECK(c.range == FieldRange::kTable || c.range == FieldRange::kTableNonNegative ||
                  c.range == FieldRange::kTablePositive)
        << name << ": not a table range";
    status = ValidTable(name, t, c.range == FieldRange::kTablePositive);
    if (!status.ok() || c.range != FieldRange::kTableNonNegative) return;
    for (size_t i = 0; i < t.y.size(); ++i) {
      if (t.y[i] < 0) {
        status = InvalidArgumentError(std::string(name) + "[" + std::to_string(i) + "] = " + Num(t.y[i]) +
                                      " must be >= 0");
        return;
      }
    }
  }
  void operator()(std::string_view name, const std::vector<double>& r, const FieldCheck& c) {
    if (!status.ok()) return;
    HEVSIZE_CHECK(c.range == FieldRange::kDecreasingPositive) << name << ": not a vector range";
    const std::string field(name);
    if (r.empty()) {
      status = InvalidArgumentError(field + " must not be empty");
      return;
    }
    for (size_t i = 0; i < r.size(); ++i) {
      if (!std::isfinite(r[i]) || !(r[i] > 0)) {
        status = InvalidArgumentError(field + "[" + std::to_string(i) + "] must be > 0");
        return;
      }
      if (i > 0 && !(r[i] < r[i - 1])) {
        status = InvalidArgumentError(field + " must decrease strictly (index " + std::to_string(i) + ")");
        return;
      }
    }
  }
};

}  // namespace

std::string KnownProfiles() {
  return std::string(kPaper2012Profile) + ", " + kHevsize2026Profile + ", " + kHevsize2027Profile;
}

ModelParameters DefaultModel() {
  StatusOr<ModelParameters> p = ModelForProfile(kDefaultProfile);
  HEVSIZE_CHECK(p.ok()) << "the default profile does not build: " << p.status().message();
  return *std::move(p);
}

StatusOr<ModelParameters> ModelForProfile(std::string_view name) {
  if (name == kPaper2012Profile) return PaperModel();
  if (name == kHevsize2026Profile || name == kHevsize2027Profile) {
    ModelParameters p = PaperModel();
    p.profile = std::string(name);
    return p;
  }
  return InvalidArgumentError("profile '" + std::string(name) + "' is unknown; known profiles: " + KnownProfiles());
}

Status ValidateModelParameters(const ModelParameters& p) {
  if (p.profile != kPaper2012Profile && p.profile != kHevsize2026Profile && p.profile != kHevsize2027Profile) {
    return InvalidArgumentError("profile = '" + p.profile + "' is unknown; known profiles: " + KnownProfiles());
  }
  Validator validator;
  VisitFields(p, validator);
  if (!validator.status.ok() || IsPaper2012(p)) return validator.status;
  HEVSIZE_RETURN_IF_ERROR(ValidateMassParameters(p.mass));
  HEVSIZE_RETURN_IF_ERROR(ValidatePayloadKg(p.vehicle.payload_kg));
  if (p.mass.base_vehicle_mass_kg != p.vehicle.curb_mass_kg) {
    return InvalidArgumentError("mass.base_vehicle_mass_kg = " + Num(p.mass.base_vehicle_mass_kg) +
                                " must equal vehicle.curb_mass_kg = " + Num(p.vehicle.curb_mass_kg) +
                                " (profile " + p.profile + ")");
  }
  if (!HasBatteryWear(p)) return OkStatus();
  if (p.wear.end_of_life_loss_percent > 100) {
    return InvalidArgumentError("wear.end_of_life_loss_percent = " + Num(p.wear.end_of_life_loss_percent) +
                                " must be in (0, 100]");
  }
  if (p.traction.friction_coefficient > 2) {
    return InvalidArgumentError("traction.friction_coefficient = " + Num(p.traction.friction_coefficient) +
                                " must be in (0, 2]");
  }
  return OkStatus();
}

}  // namespace hevsize::engine
