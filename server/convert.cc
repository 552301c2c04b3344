// Copyright 2026 The hevsize Authors.
#include "server/convert.h"

#include <cmath>

#include "engine/common/format.h"

namespace hevsize::server {

using engine::DesignVariableInfos;
using engine::kNumDesignVariables;

namespace {

std::string Num(double v) { return ShortestDouble(v); }

Status Finite(double v, const std::string& field) {
  if (!std::isfinite(v)) return InvalidArgumentError(field + " = " + Num(v) + " is not a finite number");
  return OkStatus();
}

}  // namespace

StatusOr<engine::DesignVariables> DesignFromProto(const hevsize::v1::DesignVariables& p, const std::string& field) {
  const std::array<double, kNumDesignVariables> v = {p.mot_tor(), p.mot_spd(), p.motorp(), p.vdscale(),
                                                     p.sscale(),  p.bat_num(), p.bat_ah(), p.i0()};
  for (int i = 0; i < kNumDesignVariables; ++i) {
    const std::string f = field + "." + DesignVariableInfos()[i].name;
    HEVSIZE_RETURN_IF_ERROR(Finite(v[i], f));
    if (v[i] < DesignVariableInfos()[i].lower || v[i] > DesignVariableInfos()[i].upper) {
      return InvalidArgumentError(f + " = " + Num(v[i]) + " is outside its bounds [" +
                                  Num(DesignVariableInfos()[i].lower) + ", " + Num(DesignVariableInfos()[i].upper) +
                                  "]");
    }
  }
  return engine::DesignVariables::FromArray(v);
}

hevsize::v1::DesignVariables DesignToProto(const engine::DesignVariables& d) {
  hevsize::v1::DesignVariables p;
  p.set_mot_tor(d.mot_tor);
  p.set_mot_spd(d.mot_spd);
  p.set_motorp(d.motorp);
  p.set_vdscale(d.vdscale);
  p.set_sscale(d.sscale);
  p.set_bat_num(d.bat_num);
  p.set_bat_ah(d.bat_ah);
  p.set_i0(d.i0);
  return p;
}

StatusOr<engine::DpOptions> DpOptionsFromProto(const hevsize::v1::DpSettings& p, const std::string& field) {
  engine::DpOptions o;
  if (p.soc_step() != 0) {
    HEVSIZE_RETURN_IF_ERROR(Finite(p.soc_step(), field + ".soc_step"));
    o.soc_step = p.soc_step();
  }
  if (p.torque_controls() != 0) o.torque_controls = p.torque_controls();
  if (p.has_shift_penalty_g()) {
    HEVSIZE_RETURN_IF_ERROR(Finite(p.shift_penalty_g(), field + ".shift_penalty_g"));
    o.shift_penalty_g = p.shift_penalty_g();
  }
  const Status s = engine::ValidateDpOptions(o);
  if (!s.ok()) return InvalidArgumentError(field + ": " + s.message());
  return o;
}

Status ValidateCycleName(const std::string& name, const std::string& field) {
  if (name.empty() || name.size() > 64) {
    return InvalidArgumentError(field + " = '" + name + "' must have 1 to 64 characters");
  }
  for (char c : name) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-')) {
      return InvalidArgumentError(field + " = '" + name + "' may only contain a-z, 0-9, '_' and '-'");
    }
  }
  return OkStatus();
}

StatusOr<std::vector<engine::StudyCycleSpec>> CyclesFromProto(
    const google::protobuf::RepeatedPtrField<hevsize::v1::CycleRef>& p, const std::string& field) {
  std::vector<engine::StudyCycleSpec> out;
  if (p.empty()) return std::vector<engine::StudyCycleSpec>{engine::StudyCycleSpec{}};
  if (p.size() > 16) return InvalidArgumentError(field + " has " + std::to_string(p.size()) + " cycles; at most 16");
  for (int i = 0; i < p.size(); ++i) {
    const std::string f = field + "[" + std::to_string(i) + "]";
    HEVSIZE_RETURN_IF_ERROR(ValidateCycleName(p[i].name(), f + ".name"));
    HEVSIZE_RETURN_IF_ERROR(Finite(p[i].weight(), f + ".weight"));
    if (p[i].weight() < 0) return InvalidArgumentError(f + ".weight = " + Num(p[i].weight()) + " must be >= 0");
    out.push_back({p[i].name(), p[i].weight() == 0 ? 1.0 : p[i].weight()});
  }
  return out;
}

StatusOr<engine::StudySpec> StudySpecFromProto(const hevsize::v1::StudySpec& p) {
  engine::StudySpec s;
  s.name = p.name().empty() ? "study" : p.name();
  if (s.name.size() > 200) return InvalidArgumentError("spec.name is longer than 200 characters");
  HEVSIZE_ASSIGN_OR_RETURN(s.cycles, CyclesFromProto(p.cycles(), "spec.cycles"));
  std::array<bool, kNumDesignVariables> seen{};
  for (int i = 0; i < p.variables_size(); ++i) {
    const hevsize::v1::VariableSpec& v = p.variables(i);
    const std::string f = "spec.variables[" + std::to_string(i) + "]";
    const int index = engine::DesignVariableIndex(v.name());
    if (index < 0) {
      return InvalidArgumentError(f + ".name = '" + v.name() +
                                  "' is not a design variable (mot_tor, mot_spd, motorp, vdscale, sscale, bat_num, "
                                  "bat_ah, i0)");
    }
    if (seen[index]) return InvalidArgumentError(f + ".name = '" + v.name() + "' is given twice");
    seen[index] = true;
    const engine::DesignVariableInfo& info = DesignVariableInfos()[index];
    engine::StudyVariable& sv = s.variables[index];
    for (const auto& [value, name] : {std::pair{v.lower(), "lower"}, {v.upper(), "upper"}, {v.value(), "value"}}) {
      HEVSIZE_RETURN_IF_ERROR(Finite(value, f + "." + name));
    }
    sv.free = !v.fixed();
    if (sv.free) {
      sv.lower = v.lower() != 0 ? v.lower() : info.lower;
      sv.upper = v.upper() != 0 ? v.upper() : info.upper;
      if (sv.lower < info.lower) {
        return InvalidArgumentError(f + ".lower = " + Num(sv.lower) + " is below the model bound " + Num(info.lower));
      }
      if (sv.upper > info.upper) {
        return InvalidArgumentError(f + ".upper = " + Num(sv.upper) + " is above the model bound " + Num(info.upper));
      }
      if (!(sv.lower < sv.upper)) {
        return InvalidArgumentError(f + ": lower = " + Num(sv.lower) + " must be below upper = " + Num(sv.upper));
      }
    } else {
      sv.value = v.value() != 0 ? v.value() : info.baseline;
      if (sv.value < info.lower || sv.value > info.upper) {
        return InvalidArgumentError(f + ".value = " + Num(sv.value) + " is outside the model bounds [" +
                                    Num(info.lower) + ", " + Num(info.upper) + "]");
      }
    }
  }
  if (p.has_doh_max()) s.doh_max = p.doh_max();
  if (p.has_top_speed_min_mph()) s.top_speed_min_mph = p.top_speed_min_mph();
  if (p.has_accel_time_max_s()) s.accel_time_max_s = p.accel_time_max_s();
  if (p.has_grade_min_percent()) s.grade_min_percent = p.grade_min_percent();
  for (const auto& [value, name] : {std::pair{s.doh_max, "spec.doh_max"}, {s.top_speed_min_mph, "spec.top_speed_min_mph"},
                                    {s.accel_time_max_s, "spec.accel_time_max_s"},
                                    {s.grade_min_percent, "spec.grade_min_percent"}}) {
    HEVSIZE_RETURN_IF_ERROR(Finite(value, name));
  }
  s.doe_size = p.doe_size();
  if (p.has_seed()) s.seed = p.seed();
  switch (p.optimizer()) {
    case hevsize::v1::OPTIMIZER_UNSPECIFIED:
    case hevsize::v1::OPTIMIZER_SLSQP: s.optimizer = engine::StudyOptimizer::kSlsqp; break;
    case hevsize::v1::OPTIMIZER_COBYLA: s.optimizer = engine::StudyOptimizer::kCobyla; break;
    case hevsize::v1::OPTIMIZER_BOBYQA: s.optimizer = engine::StudyOptimizer::kBobyqa; break;
    case hevsize::v1::OPTIMIZER_NONE: s.optimizer = engine::StudyOptimizer::kNone; break;
    default:
      return InvalidArgumentError("spec.optimizer = " + std::to_string(p.optimizer()) + " is not an Optimizer value");
  }
  if (p.max_iterations() != 0) s.max_iterations = p.max_iterations();
  if (p.max_evaluations() != 0) s.max_evaluations = p.max_evaluations();
  HEVSIZE_ASSIGN_OR_RETURN(s.dp, DpOptionsFromProto(p.dp(), "spec.dp"));
  const Status v = engine::ValidateStudySpec(s);
  if (!v.ok()) return InvalidArgumentError("spec: " + v.message());
  return s;
}

hevsize::v1::StudySpec StudySpecToProto(const engine::StudySpec& s) {
  hevsize::v1::StudySpec p;
  p.set_name(s.name);
  for (const engine::StudyCycleSpec& c : s.cycles) {
    hevsize::v1::CycleRef* r = p.add_cycles();
    r->set_name(c.cycle);
    r->set_weight(c.weight);
  }
  for (int i = 0; i < kNumDesignVariables; ++i) {
    const engine::StudyVariable& v = s.variables[i];
    hevsize::v1::VariableSpec* vp = p.add_variables();
    vp->set_name(DesignVariableInfos()[i].name);
    vp->set_fixed(!v.free);
    vp->set_lower(v.lower);
    vp->set_upper(v.upper);
    vp->set_value(v.value);
  }
  p.set_doh_max(s.doh_max);
  p.set_top_speed_min_mph(s.top_speed_min_mph);
  p.set_accel_time_max_s(s.accel_time_max_s);
  p.set_grade_min_percent(s.grade_min_percent);
  p.set_doe_size(s.doe_size);
  p.set_seed(s.seed);
  p.set_optimizer(OptimizerToProto(s.optimizer));
  p.set_max_iterations(s.max_iterations);
  p.set_max_evaluations(s.max_evaluations);
  p.mutable_dp()->set_soc_step(s.dp.soc_step);
  p.mutable_dp()->set_torque_controls(s.dp.torque_controls);
  p.mutable_dp()->set_shift_penalty_g(s.dp.shift_penalty_g);
  return p;
}

hevsize::v1::StudyPhase PhaseToProto(engine::StudyPhase p) {
  switch (p) {
    case engine::StudyPhase::kBaseline: return hevsize::v1::STUDY_PHASE_BASELINE;
    case engine::StudyPhase::kDoe: return hevsize::v1::STUDY_PHASE_DOE;
    case engine::StudyPhase::kOptimizer: return hevsize::v1::STUDY_PHASE_OPTIMIZER;
    case engine::StudyPhase::kFinalCheck: return hevsize::v1::STUDY_PHASE_FINAL_CHECK;
  }
  return hevsize::v1::STUDY_PHASE_UNSPECIFIED;
}

hevsize::v1::Optimizer OptimizerToProto(engine::StudyOptimizer o) {
  switch (o) {
    case engine::StudyOptimizer::kSlsqp: return hevsize::v1::OPTIMIZER_SLSQP;
    case engine::StudyOptimizer::kCobyla: return hevsize::v1::OPTIMIZER_COBYLA;
    case engine::StudyOptimizer::kBobyqa: return hevsize::v1::OPTIMIZER_BOBYQA;
    case engine::StudyOptimizer::kNone: return hevsize::v1::OPTIMIZER_NONE;
  }
  return hevsize::v1::OPTIMIZER_UNSPECIFIED;
}

void ChecksToProto(const std::vector<engine::ConstraintCheck>& checks,
                   google::protobuf::RepeatedPtrField<hevsize::v1::ConstraintValue>* out) {
  for (const engine::ConstraintCheck& c : checks) {
    hevsize::v1::ConstraintValue* v = out->Add();
    v->set_name(c.name);
    v->set_value(std::isfinite(c.value) ? c.value : 1e300);
    v->set_bound(c.bound);
    v->set_ok(c.ok);
    v->set_unit(c.unit);
  }
}

}  // namespace hevsize::server
