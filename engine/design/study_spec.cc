// Copyright 2026 The hevsize Authors.
#include "engine/design/study_spec.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>

#include "engine/common/check.h"
#include "engine/common/format.h"
#include "engine/common/json.h"

namespace hevsize::engine {

namespace {

// ---------------------------------------------------------------------------
// Validation. Every message names the field by its path in hevsize.v1.StudySpec
// (proto/hevsize/v1/sizing_service.proto), rooted at "spec"; a design variable
// by its name (VariableSpec.name).
// ---------------------------------------------------------------------------

// "spec.<field> = <value> <problem>".
Status Invalid(std::string_view field, const std::string& value, std::string_view problem) {
  std::string m(kStudySpecPath);
  m += '.';
  m += field;
  m += " = ";
  m += value;
  m += ' ';
  m += problem;
  return InvalidArgumentError(std::move(m));
}

// "spec.<field> <problem>": a message without a value.
Status InvalidField(std::string_view field, std::string_view problem) {
  return InvalidArgumentError(std::string(kStudySpecPath) + "." + std::string(field) + " " + std::string(problem));
}

// "spec.<field>.": the prefix of a nested message's fields.
std::string Prefix(std::string_view field) { return std::string(kStudySpecPath) + "." + std::string(field) + "."; }

Status NonFinite(std::string_view field, double v) {
  return Invalid(field, ShortestDouble(v), "must be finite");
}

// Finite and lo <op> v <op> hi, with each end open or closed; `range` is the
// interval as the header documents it, e.g. "(0, 1]".
Status CheckRange(std::string_view field, double v, double lo, bool lo_open, double hi,
                  bool hi_open, std::string_view range) {
  if (!std::isfinite(v)) return NonFinite(field, v);
  const bool ok_lo = lo_open ? v > lo : v >= lo;
  const bool ok_hi = hi_open ? v < hi : v <= hi;
  if (ok_lo && ok_hi) return OkStatus();
  return Invalid(field, ShortestDouble(v), "must be in " + std::string(range));
}

Status CheckIntRange(std::string_view field, int64_t v, int64_t lo, int64_t hi) {
  if (v >= lo && v <= hi) return OkStatus();
  return Invalid(field, std::to_string(v),
                 "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

Status ValidateVariable(const DesignVariableInfo& info, const StudyVariable& v) {
  const std::string base = std::string("variables.") + info.name;
  const std::string lower = base + ".lower";
  const std::string upper = base + ".upper";
  const std::string value = base + ".value";
  // Every number must be finite, used or not: the spec is stored.
  if (!std::isfinite(v.lower)) return NonFinite(lower, v.lower);
  if (!std::isfinite(v.upper)) return NonFinite(upper, v.upper);
  if (!std::isfinite(v.value)) return NonFinite(value, v.value);
  auto below = [&](const std::string& field, double x) {
    return Invalid(field, ShortestDouble(x),
                   "is below the model bound " + ShortestDouble(info.lower));
  };
  auto above = [&](const std::string& field, double x) {
    return Invalid(field, ShortestDouble(x),
                   "is above the model bound " + ShortestDouble(info.upper));
  };
  if (v.free) {
    if (v.lower < info.lower) return below(lower, v.lower);
    if (v.lower > info.upper) return above(lower, v.lower);
    if (v.upper > info.upper) return above(upper, v.upper);
    if (v.upper < info.lower) return below(upper, v.upper);
    if (!(v.lower < v.upper)) {
      return Invalid(lower, ShortestDouble(v.lower),
                     "must be < " + Prefix(base) + "upper = " + ShortestDouble(v.upper) +
                         " for a free variable");
    }
  } else {
    if (v.value < info.lower) return below(value, v.value);
    if (v.value > info.upper) return above(value, v.value);
  }
  return OkStatus();
}

Status ValidateCycles(const std::vector<StudyCycleSpec>& cycles) {
  if (cycles.empty()) return InvalidField("cycles", "is empty (at least one cycle is required)");
  for (size_t i = 0; i < cycles.size(); ++i) {
    const std::string path = JsonElementPath("cycles", i);
    if (cycles[i].cycle.empty()) return InvalidField(path + ".name", "is empty");
    const double w = cycles[i].weight;
    if (!std::isfinite(w) || !(w > 0)) {
      return Invalid(path + ".weight", ShortestDouble(w), "must be finite and > 0");
    }
  }
  return OkStatus();
}

Status ValidateVariables(const StudySpec& s) {
  const auto& infos = DesignVariableInfos();
  for (int i = 0; i < kNumDesignVariables; ++i) {
    HEVSIZE_RETURN_IF_ERROR(ValidateVariable(infos[i], s.variables[i]));
  }
  if (s.num_free() == 0) return InvalidField("variables", "has no free variable (at least one must be free)");
  return OkStatus();
}

// The constraint bounds of paper eq. 3.4.
Status ValidateConstraintBounds(const StudySpec& s) {
  HEVSIZE_RETURN_IF_ERROR(CheckRange("doh_max", s.doh_max, 0, true, 1, false, "(0, 1]"));
  HEVSIZE_RETURN_IF_ERROR(
      CheckRange("top_speed_min_mph", s.top_speed_min_mph, 0, false, 200, false, "[0, 200]"));
  HEVSIZE_RETURN_IF_ERROR(
      CheckRange("accel_time_max_s", s.accel_time_max_s, 0, true, 1000, false, "(0, 1000]"));
  return CheckRange("grade_min_percent", s.grade_min_percent, -100, false, 1000, false, "[-100, 1000]");
}

// The design of experiments: its size, the seed and the Latin hypercube's search.
Status ValidateDoe(const StudySpec& s) {
  if (s.doe_size != 0 && (s.doe_size < 2 || s.doe_size > kMaxDoeSize)) {
    return Invalid("doe_size", std::to_string(s.doe_size),
                   "must be 0 (5 x free variables) or in [2, " + std::to_string(kMaxDoeSize) + "]");
  }
  if (s.seed > kMaxStudySeed) {
    return Invalid("seed", std::to_string(s.seed),
                   "is above 2^53 = 9007199254740992 (seeds must be exact in JSON)");
  }
  return ValidateLhsOptions(s.lhs, Prefix("lhs"));
}

Status ValidateOptimizer(const StudySpec& s) {
  if (s.optimizer != StudyOptimizer::kSlsqp && s.optimizer != StudyOptimizer::kCobyla &&
      s.optimizer != StudyOptimizer::kBobyqa && s.optimizer != StudyOptimizer::kNone) {
    return Invalid("optimizer", std::to_string(static_cast<int>(s.optimizer)), "is not a StudyOptimizer value");
  }
  HEVSIZE_RETURN_IF_ERROR(CheckIntRange("max_iterations", s.max_iterations, 1, 10000));
  HEVSIZE_RETURN_IF_ERROR(CheckIntRange("max_evaluations", s.max_evaluations, 1, kMaxStudyEvaluations));
  HEVSIZE_RETURN_IF_ERROR(CheckRange("xtol", s.xtol, 0, true, 1, false, "(0, 1]"));
  HEVSIZE_RETURN_IF_ERROR(CheckRange("ftol", s.ftol, 0, false, 1, false, "[0, 1]"));
  HEVSIZE_RETURN_IF_ERROR(CheckRange("fd_step", s.fd_step, 0, true, 0.25, false, "(0, 0.25]"));
  HEVSIZE_RETURN_IF_ERROR(CheckRange("penalty", s.penalty, 0, false, 1e6, false, "[0, 1e6]"));
  HEVSIZE_RETURN_IF_ERROR(CheckIntRange("starts", s.starts, 1, 16));
  return CheckRange("near_optimal_percent", s.near_optimal_percent, 0, false, 100, false, "[0, 100]");
}

// The objective and its cost, the kind and its Pareto sweep.
Status ValidateObjectiveAndKind(const StudySpec& s) {
  if (s.objective != StudyObjective::kFuel && s.objective != StudyObjective::kTco) {
    return Invalid("objective", std::to_string(static_cast<int>(s.objective)),
                   "is not a StudyObjective value (fuel, tco)");
  }
  HEVSIZE_RETURN_IF_ERROR(ValidateCostParameters(s.cost, Prefix("cost")));
  if (s.kind != StudyKind::kSizing && s.kind != StudyKind::kPareto) {
    return Invalid("kind", std::to_string(static_cast<int>(s.kind)), "is not a StudyKind value (sizing, pareto)");
  }
  return ValidateParetoOptions(s.pareto, Prefix("pareto"));
}

}  // namespace

const char* StudyOptimizerName(StudyOptimizer o) {
  switch (o) {
    case StudyOptimizer::kSlsqp: return "slsqp";
    case StudyOptimizer::kCobyla: return "cobyla";
    case StudyOptimizer::kBobyqa: return "bobyqa";
    case StudyOptimizer::kNone: return "none";
  }
  return "unknown";
}

const char* StudyObjectiveName(StudyObjective o) {
  switch (o) {
    case StudyObjective::kFuel: return "fuel";
    case StudyObjective::kTco: return "tco";
  }
  return "unknown";
}

const char* StudyKindName(StudyKind k) {
  switch (k) {
    case StudyKind::kSizing: return "sizing";
    case StudyKind::kPareto: return "pareto";
  }
  return "unknown";
}

Status ValidateParetoOptions(const ParetoOptions& o, std::string_view field_prefix) {
  const std::string prefix(field_prefix);
  if (o.points < 2 || o.points > 100) {
    return InvalidArgumentError(prefix + "points = " + std::to_string(o.points) + " must be in [2, 100]");
  }
  if (o.max_iterations_per_point < 1 || o.max_iterations_per_point > 10000) {
    return InvalidArgumentError(prefix + "max_iterations_per_point = " + std::to_string(o.max_iterations_per_point) +
                                " must be in [1, 10000]");
  }
  if (!std::isfinite(o.binding_tolerance) || !(o.binding_tolerance > 0) || o.binding_tolerance > 1) {
    return InvalidArgumentError(prefix + "binding_tolerance = " + ShortestDouble(o.binding_tolerance) +
                                " must be in (0, 1]");
  }
  return OkStatus();
}

std::array<StudyVariable, kNumDesignVariables> StudySpec::DefaultVariables() {
  std::array<StudyVariable, kNumDesignVariables> v;
  const auto& infos = DesignVariableInfos();
  for (int i = 0; i < kNumDesignVariables; ++i) {
    v[i].free = true;
    v[i].lower = infos[i].lower;
    v[i].upper = infos[i].upper;
    v[i].value = infos[i].baseline;
  }
  return v;
}

int StudySpec::num_free() const {
  int n = 0;
  for (const StudyVariable& v : variables) n += v.free ? 1 : 0;
  return n;
}

PerformanceBounds StudySpec::performance_bounds() const {
  PerformanceBounds b;
  b.doh_max = doh_max;
  b.top_speed_min_m_s = top_speed_min_mph * kMphToMps;
  b.accel_time_max_s = accel_time_max_s;
  b.grade_min = grade_min_percent / 100;
  return b;
}

bool operator==(const StudySpec& a, const StudySpec& b) {
  return a.name == b.name && a.cycles == b.cycles && a.variables == b.variables &&
         a.doh_max == b.doh_max && a.top_speed_min_mph == b.top_speed_min_mph &&
         a.accel_time_max_s == b.accel_time_max_s && a.grade_min_percent == b.grade_min_percent &&
         a.doe_size == b.doe_size && a.seed == b.seed && a.lhs.iterations == b.lhs.iterations &&
         a.lhs.phi_p == b.lhs.phi_p && a.optimizer == b.optimizer &&
         a.max_iterations == b.max_iterations && a.max_evaluations == b.max_evaluations &&
         a.xtol == b.xtol && a.ftol == b.ftol && a.fd_step == b.fd_step &&
         a.central_differences == b.central_differences && a.penalty == b.penalty &&
         a.starts == b.starts && a.near_optimal_percent == b.near_optimal_percent &&
         a.dp.soc_step == b.dp.soc_step && a.dp.torque_controls == b.dp.torque_controls &&
         a.dp.shift_penalty_g == b.dp.shift_penalty_g && a.dp.threads == b.dp.threads &&
         a.dp.boundary == b.dp.boundary && a.dp.min_span_cells == b.dp.min_span_cells &&
         a.dp.pack_wear_g_per_kwh == b.dp.pack_wear_g_per_kwh && a.objective == b.objective && a.kind == b.kind &&
         a.pareto == b.pareto && a.controller == b.controller &&
         a.cost.battery_usd_per_kwh == b.cost.battery_usd_per_kwh &&
         a.cost.motor_usd_per_kw == b.cost.motor_usd_per_kw &&
         a.cost.motor_base_usd == b.cost.motor_base_usd &&
         a.cost.engine_usd_per_kw == b.cost.engine_usd_per_kw &&
         a.cost.engine_base_usd == b.cost.engine_base_usd &&
         a.cost.retail_markup == b.cost.retail_markup &&
         a.cost.first_year_distance_km == b.cost.first_year_distance_km &&
         a.cost.distance_factor_per_year == b.cost.distance_factor_per_year &&
         a.cost.life_years == b.cost.life_years &&
         a.cost.discount_rate_per_year == b.cost.discount_rate_per_year &&
         a.cost.diesel_usd_per_l == b.cost.diesel_usd_per_l;
}

Status ValidateStudySpec(const StudySpec& s) {
  HEVSIZE_RETURN_IF_ERROR(ValidateCycles(s.cycles));
  HEVSIZE_RETURN_IF_ERROR(ValidateVariables(s));
  HEVSIZE_RETURN_IF_ERROR(ValidateConstraintBounds(s));
  HEVSIZE_RETURN_IF_ERROR(ValidateDoe(s));
  HEVSIZE_RETURN_IF_ERROR(ValidateOptimizer(s));
  HEVSIZE_RETURN_IF_ERROR(ValidateObjectiveAndKind(s));
  if (s.controller != ControllerKind::kDp && s.controller != ControllerKind::kEcms &&
      s.controller != ControllerKind::kRules) {
    return InvalidArgumentError(std::string(kStudySpecPath) + ".controller = " +
                                std::to_string(static_cast<int>(s.controller)) +
                                " is not one of dp, ecms, rules");
  }
  return ValidateDpOptions(s.dp, Prefix("dp"));
}

DpOptions StudyDpOptions(const StudySpec& spec, const ModelParameters& model) {
  DpOptions dp = spec.dp;
  if (spec.objective == StudyObjective::kTco && spec.kind == StudyKind::kSizing && HasBatteryWear(model) &&
      dp.pack_wear_g_per_kwh == 0) {
    dp.pack_wear_g_per_kwh = PackWearWeightGPerKwh(spec.cost, model);
  }
  return dp;
}

Status ValidateDpOptionsForModel(const DpOptions& dp, const ModelParameters& model, std::string_view field_prefix) {
  if (dp.pack_wear_g_per_kwh > 0 && !HasBatteryWear(model)) {
    return InvalidArgumentError(std::string(field_prefix) + "pack_wear_g_per_kwh = " +
                                ShortestDouble(dp.pack_wear_g_per_kwh) + " needs a profile with battery wear (" +
                                kHevsize2027Profile + "); the model is " + model.profile);
  }
  return OkStatus();
}

}  // namespace hevsize::engine
