// Copyright 2026 The hevsize Authors.
#include "api/convert.h"

#include <array>
#include <cmath>
#include <tuple>

#include "api/display.h"
#include "engine/common/check.h"
#include "engine/common/format.h"
#include "engine/powertrain/powertrain.h"

namespace hevsize::api {

using engine::DesignVariableInfos;
using engine::kNumDesignVariables;

namespace {

std::string Num(double v) { return ShortestDouble(v); }

Status Finite(double v, const std::string& field) {
  if (!std::isfinite(v)) return InvalidArgumentError(field + " = " + Num(v) + " is not a finite number");
  return OkStatus();
}

}  // namespace

namespace {

// The proto field of design variable i: DesignVariables' fields carry the
// engine's names (mot_tor, ..., i0), so the 8 values are enumerated once, by
// DesignVariableInfos(), and read and written through reflection.
const google::protobuf::FieldDescriptor* DesignField(int i) {
  static const std::array<const google::protobuf::FieldDescriptor*, kNumDesignVariables> fields = [] {
    std::array<const google::protobuf::FieldDescriptor*, kNumDesignVariables> f{};
    for (int k = 0; k < kNumDesignVariables; ++k) {
      f[k] = hevsize::v1::DesignVariables::descriptor()->FindFieldByName(DesignVariableInfos()[k].name);
      HEVSIZE_CHECK(f[k] != nullptr && f[k]->type() == google::protobuf::FieldDescriptor::TYPE_DOUBLE)
          << "hevsize.v1.DesignVariables has no double field " << DesignVariableInfos()[k].name;
    }
    return f;
  }();
  return fields[i];
}

}  // namespace

double DesignValue(const hevsize::v1::DesignVariables& p, int index) {
  HEVSIZE_CHECK(index >= 0 && index < kNumDesignVariables) << "no design variable " << index;
  return p.GetReflection()->GetDouble(p, DesignField(index));
}

std::array<double, kNumDesignVariables> DesignArrayFromProto(const hevsize::v1::DesignVariables& p) {
  std::array<double, kNumDesignVariables> v{};
  for (int i = 0; i < kNumDesignVariables; ++i) v[i] = DesignValue(p, i);
  return v;
}

hevsize::v1::DesignVariables DesignArrayToProto(const std::array<double, kNumDesignVariables>& v) {
  hevsize::v1::DesignVariables p;
  const google::protobuf::Reflection* r = p.GetReflection();
  for (int i = 0; i < kNumDesignVariables; ++i) r->SetDouble(&p, DesignField(i), v[i]);
  return p;
}

StatusOr<engine::DesignVariables> DesignFromProto(const hevsize::v1::DesignVariables& p, const std::string& field) {
  const std::array<double, kNumDesignVariables> v = DesignArrayFromProto(p);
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

hevsize::v1::DesignVariables DesignToProto(const engine::DesignVariables& d) { return DesignArrayToProto(d.ToArray()); }

namespace {

// DpSettings over the engine defaults, finite and enum checks only.
StatusOr<engine::DpOptions> DpOptionsFromProtoUnvalidated(const hevsize::v1::DpSettings& p, const std::string& field) {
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
  if (p.has_min_span_cells()) o.min_span_cells = p.min_span_cells();
  if (p.has_pack_wear_g_per_kwh()) {
    HEVSIZE_RETURN_IF_ERROR(Finite(p.pack_wear_g_per_kwh(), field + ".pack_wear_g_per_kwh"));
    o.pack_wear_g_per_kwh = p.pack_wear_g_per_kwh();
  }
  switch (p.boundary()) {
    case hevsize::v1::DP_BOUNDARY_UNSPECIFIED:
    case hevsize::v1::DP_BOUNDARY_LEVEL_SET: o.boundary = engine::DpBoundaryMethod::kLevelSet; break;
    case hevsize::v1::DP_BOUNDARY_NAIVE: o.boundary = engine::DpBoundaryMethod::kNaive; break;
    default:
      return InvalidArgumentError(field + ".boundary = " + std::to_string(p.boundary()) +
                                  " is not a DpBoundary value");
  }
  return o;
}

// CostSettings over the spec's defaults, finite checks only.
StatusOr<engine::CostParameters> CostFromProtoUnvalidated(const hevsize::v1::CostSettings& p,
                                                          const std::string& field) {
  engine::CostParameters c;
  for (const auto& [has, value, name, target] : {
           std::tuple{p.has_battery_usd_per_kwh(), p.battery_usd_per_kwh(), "battery_usd_per_kwh", &c.battery_usd_per_kwh},
           {p.has_motor_usd_per_kw(), p.motor_usd_per_kw(), "motor_usd_per_kw", &c.motor_usd_per_kw},
           {p.has_motor_base_usd(), p.motor_base_usd(), "motor_base_usd", &c.motor_base_usd},
           {p.has_engine_usd_per_kw(), p.engine_usd_per_kw(), "engine_usd_per_kw", &c.engine_usd_per_kw},
           {p.has_engine_base_usd(), p.engine_base_usd(), "engine_base_usd", &c.engine_base_usd},
           {p.has_retail_markup(), p.retail_markup(), "retail_markup", &c.retail_markup},
           {p.has_first_year_distance_km(), p.first_year_distance_km(), "first_year_distance_km",
            &c.first_year_distance_km},
           {p.has_distance_factor_per_year(), p.distance_factor_per_year(), "distance_factor_per_year",
            &c.distance_factor_per_year},
           {p.has_discount_rate_per_year(), p.discount_rate_per_year(), "discount_rate_per_year",
            &c.discount_rate_per_year},
           {p.has_diesel_usd_per_l(), p.diesel_usd_per_l(), "diesel_usd_per_l", &c.diesel_usd_per_l}}) {
    if (!has) continue;
    HEVSIZE_RETURN_IF_ERROR(Finite(value, field + "." + name));
    *target = value;
  }
  if (p.has_life_years()) c.life_years = p.life_years();
  return c;
}

}  // namespace

StatusOr<engine::DpOptions> DpOptionsFromProto(const hevsize::v1::DpSettings& p, const std::string& field) {
  HEVSIZE_ASSIGN_OR_RETURN(engine::DpOptions o, DpOptionsFromProtoUnvalidated(p, field));
  const Status s = engine::ValidateDpOptions(o);
  if (!s.ok()) return InvalidArgumentError(field + ": " + s.message());
  return o;
}

Status ValidateCycleName(const std::string& name, const std::string& field) {
  if (name.empty() || name.size() > 64) {
    return InvalidArgumentError(field + " = '" + DisplayString(name) + "' must have 1 to 64 characters");
  }
  for (char c : name) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-')) {
      return InvalidArgumentError(field + " = '" + DisplayString(name) + "' may only contain a-z, 0-9, '_' and '-'");
    }
  }
  return OkStatus();
}

StatusOr<double> CycleWeightFromProto(double weight, const std::string& field) {
  HEVSIZE_RETURN_IF_ERROR(Finite(weight, field));
  if (weight < 0) return InvalidArgumentError(field + " = " + Num(weight) + " must be >= 0 (0 means 1)");
  return weight == 0 ? 1.0 : weight;
}

StatusOr<std::vector<engine::StudyCycleSpec>> CyclesFromProto(
    const google::protobuf::RepeatedPtrField<hevsize::v1::CycleRef>& p, const std::string& field) {
  std::vector<engine::StudyCycleSpec> out;
  if (p.empty()) return std::vector<engine::StudyCycleSpec>{engine::StudyCycleSpec{}};
  if (p.size() > kMaxCyclesPerRequest) {
    return InvalidArgumentError(field + " has " + std::to_string(p.size()) + " cycles; at most " +
                                std::to_string(kMaxCyclesPerRequest));
  }
  for (int i = 0; i < p.size(); ++i) {
    const std::string f = field + "[" + std::to_string(i) + "]";
    HEVSIZE_RETURN_IF_ERROR(ValidateCycleName(p[i].name(), f + ".name"));
    HEVSIZE_ASSIGN_OR_RETURN(const double weight, CycleWeightFromProto(p[i].weight(), f + ".weight"));
    out.push_back({p[i].name(), weight});
  }
  // The weights are normalized by their sum (w_i / sum): a sum that
  // overflows (two weights of 1e308) would make every weight 0 and the
  // objective 0 L/100 km, so the sum is checked in floating point here.
  double sum = 0;
  for (const engine::StudyCycleSpec& c : out) sum += c.weight;
  if (!std::isfinite(sum)) {
    return InvalidArgumentError(field + ": the weights sum to " + Num(sum) +
                                " (overflow); the weights are normalized by their sum, so their sum must be finite");
  }
  return out;
}

StatusOr<std::array<engine::StudyVariable, kNumDesignVariables>> VariablesFromProto(
    const google::protobuf::RepeatedPtrField<hevsize::v1::VariableSpec>& p, const std::string& field) {
  std::array<engine::StudyVariable, kNumDesignVariables> out = engine::StudySpec::DefaultVariables();
  std::array<bool, kNumDesignVariables> seen{};
  for (int i = 0; i < p.size(); ++i) {
    const hevsize::v1::VariableSpec& v = p[i];
    const std::string name_field = field + "[" + std::to_string(i) + "].name";
    const int index = engine::DesignVariableIndex(v.name());
    if (index < 0) {
      return InvalidArgumentError(name_field + " = '" + DisplayString(v.name()) + "' is not a design variable (" +
                                  engine::DesignVariableNames() + ")");
    }
    if (seen[index]) return InvalidArgumentError(name_field + " = '" + DisplayString(v.name()) + "' is given twice");
    seen[index] = true;
    const engine::DesignVariableInfo& info = DesignVariableInfos()[index];
    // Named as ValidateStudySpec names it: by the variable's name.
    const std::string f = field + "." + info.name;
    for (const auto& [value, name] : {std::pair{v.lower(), "lower"}, {v.upper(), "upper"}, {v.value(), "value"}}) {
      HEVSIZE_RETURN_IF_ERROR(Finite(value, f + "." + name));
    }
    engine::StudyVariable& sv = out[index];
    sv.free = !v.fixed();
    if (sv.free) {
      if (v.lower() != 0) sv.lower = v.lower();
      if (v.upper() != 0) sv.upper = v.upper();
    } else if (v.value() != 0) {
      sv.value = v.value();
    }
  }
  return out;
}

void VariablesToProto(const std::array<engine::StudyVariable, kNumDesignVariables>& v,
                      google::protobuf::RepeatedPtrField<hevsize::v1::VariableSpec>* out) {
  out->Clear();
  for (int i = 0; i < kNumDesignVariables; ++i) {
    hevsize::v1::VariableSpec* p = out->Add();
    p->set_name(DesignVariableInfos()[i].name);
    p->set_fixed(!v[i].free);
    p->set_lower(v[i].lower);
    p->set_upper(v[i].upper);
    p->set_value(v[i].value);
  }
}

namespace {

// The optimizer, its options and the objective (enums and finite numbers).
Status OptimizerFromProto(const hevsize::v1::StudySpec& p, engine::StudySpec* s) {
  switch (p.optimizer()) {
    case hevsize::v1::OPTIMIZER_UNSPECIFIED:
    case hevsize::v1::OPTIMIZER_SLSQP: s->optimizer = engine::StudyOptimizer::kSlsqp; break;
    case hevsize::v1::OPTIMIZER_COBYLA: s->optimizer = engine::StudyOptimizer::kCobyla; break;
    case hevsize::v1::OPTIMIZER_BOBYQA: s->optimizer = engine::StudyOptimizer::kBobyqa; break;
    case hevsize::v1::OPTIMIZER_NONE: s->optimizer = engine::StudyOptimizer::kNone; break;
    default:
      return InvalidArgumentError("spec.optimizer = " + std::to_string(p.optimizer()) + " is not an Optimizer value");
  }
  if (p.max_iterations() != 0) s->max_iterations = p.max_iterations();
  if (p.max_evaluations() != 0) s->max_evaluations = p.max_evaluations();
  if (p.has_starts()) s->starts = p.starts();
  for (const auto& [has, value, name, target] :
       {std::tuple{p.has_xtol(), p.xtol(), "spec.xtol", &s->xtol}, {p.has_ftol(), p.ftol(), "spec.ftol", &s->ftol},
        {p.has_fd_step(), p.fd_step(), "spec.fd_step", &s->fd_step},
        {p.has_penalty(), p.penalty(), "spec.penalty", &s->penalty},
        {p.has_near_optimal_percent(), p.near_optimal_percent(), "spec.near_optimal_percent",
         &s->near_optimal_percent}}) {
    if (!has) continue;
    HEVSIZE_RETURN_IF_ERROR(Finite(value, name));
    *target = value;
  }
  switch (p.differences()) {
    case hevsize::v1::FINITE_DIFFERENCES_UNSPECIFIED:
    case hevsize::v1::FINITE_DIFFERENCES_CENTRAL: s->central_differences = true; break;
    case hevsize::v1::FINITE_DIFFERENCES_FORWARD: s->central_differences = false; break;
    default:
      return InvalidArgumentError("spec.differences = " + std::to_string(p.differences()) +
                                  " is not a FiniteDifferences value");
  }
  switch (p.objective()) {
    case hevsize::v1::STUDY_OBJECTIVE_UNSPECIFIED:
    case hevsize::v1::STUDY_OBJECTIVE_FUEL: s->objective = engine::StudyObjective::kFuel; break;
    case hevsize::v1::STUDY_OBJECTIVE_TCO: s->objective = engine::StudyObjective::kTco; break;
    default:
      return InvalidArgumentError("spec.objective = " + std::to_string(p.objective()) +
                                  " is not a StudyObjective value");
  }
  return OkStatus();
}

// The kind and its Pareto sweep.
Status KindFromProto(const hevsize::v1::StudySpec& p, engine::StudySpec* s) {
  switch (p.kind()) {
    case hevsize::v1::STUDY_KIND_UNSPECIFIED:
    case hevsize::v1::STUDY_KIND_SIZING: s->kind = engine::StudyKind::kSizing; break;
    case hevsize::v1::STUDY_KIND_PARETO: s->kind = engine::StudyKind::kPareto; break;
    default:
      return InvalidArgumentError("spec.kind = " + std::to_string(p.kind()) + " is not a StudyKind value");
  }
  if (p.pareto().has_points()) s->pareto.points = p.pareto().points();
  if (p.pareto().has_max_iterations_per_point()) {
    s->pareto.max_iterations_per_point = p.pareto().max_iterations_per_point();
  }
  if (p.pareto().has_binding_tolerance()) {
    HEVSIZE_RETURN_IF_ERROR(Finite(p.pareto().binding_tolerance(), "spec.pareto.binding_tolerance"));
    s->pareto.binding_tolerance = p.pareto().binding_tolerance();
  }
  return OkStatus();
}

}  // namespace

StatusOr<engine::StudySpec> StudySpecFromProto(const hevsize::v1::StudySpec& p) {
  engine::StudySpec s;
  s.name = p.name().empty() ? "study" : p.name();
  if (s.name.size() > 200) return InvalidArgumentError("spec.name is longer than 200 characters");
  if (!IsPrintableText(s.name)) {
    return InvalidArgumentError("spec.name = '" + DisplayString(s.name) +
                                "' must be printable text (UTF-8 without control characters, newlines or NUL)");
  }
  HEVSIZE_ASSIGN_OR_RETURN(s.cycles, CyclesFromProto(p.cycles(), "spec.cycles"));
  HEVSIZE_ASSIGN_OR_RETURN(s.variables, VariablesFromProto(p.variables(), "spec.variables"));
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
  if (p.lhs().has_iterations()) s.lhs.iterations = p.lhs().iterations();
  if (p.lhs().has_phi_p()) s.lhs.phi_p = p.lhs().phi_p();
  HEVSIZE_RETURN_IF_ERROR(OptimizerFromProto(p, &s));
  HEVSIZE_ASSIGN_OR_RETURN(s.cost, CostFromProtoUnvalidated(p.cost(), "spec.cost"));
  HEVSIZE_RETURN_IF_ERROR(KindFromProto(p, &s));
  HEVSIZE_ASSIGN_OR_RETURN(s.dp, DpOptionsFromProtoUnvalidated(p.dp(), "spec.dp"));
  // The ranges and the rules across fields: the engine's one validation, whose
  // messages name the same proto paths.
  HEVSIZE_RETURN_IF_ERROR(engine::ValidateStudySpec(s));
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
  VariablesToProto(s.variables, p.mutable_variables());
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
  p.mutable_dp()->set_min_span_cells(s.dp.min_span_cells);
  p.mutable_dp()->set_pack_wear_g_per_kwh(s.dp.pack_wear_g_per_kwh);
  p.mutable_dp()->set_boundary(s.dp.boundary == engine::DpBoundaryMethod::kNaive ? hevsize::v1::DP_BOUNDARY_NAIVE
                                                                                 : hevsize::v1::DP_BOUNDARY_LEVEL_SET);
  p.set_xtol(s.xtol);
  p.set_ftol(s.ftol);
  p.set_fd_step(s.fd_step);
  p.set_differences(s.central_differences ? hevsize::v1::FINITE_DIFFERENCES_CENTRAL
                                          : hevsize::v1::FINITE_DIFFERENCES_FORWARD);
  p.set_penalty(s.penalty);
  p.set_starts(s.starts);
  p.set_near_optimal_percent(s.near_optimal_percent);
  p.mutable_lhs()->set_iterations(s.lhs.iterations);
  p.mutable_lhs()->set_phi_p(s.lhs.phi_p);
  p.set_objective(s.objective == engine::StudyObjective::kTco ? hevsize::v1::STUDY_OBJECTIVE_TCO
                                                             : hevsize::v1::STUDY_OBJECTIVE_FUEL);
  *p.mutable_cost() = CostToProto(s.cost);
  p.set_kind(s.kind == engine::StudyKind::kPareto ? hevsize::v1::STUDY_KIND_PARETO : hevsize::v1::STUDY_KIND_SIZING);
  p.mutable_pareto()->set_points(s.pareto.points);
  p.mutable_pareto()->set_max_iterations_per_point(s.pareto.max_iterations_per_point);
  p.mutable_pareto()->set_binding_tolerance(s.pareto.binding_tolerance);
  return p;
}

StatusOr<engine::CostParameters> CostFromProto(const hevsize::v1::CostSettings& p, const std::string& field) {
  HEVSIZE_ASSIGN_OR_RETURN(engine::CostParameters c, CostFromProtoUnvalidated(p, field));
  if (const Status s = engine::ValidateCostParameters(c); !s.ok()) return InvalidArgumentError(field + ": " + s.message());
  return c;
}

hevsize::v1::CostSettings CostToProto(const engine::CostParameters& c) {
  hevsize::v1::CostSettings p;
  p.set_battery_usd_per_kwh(c.battery_usd_per_kwh);
  p.set_motor_usd_per_kw(c.motor_usd_per_kw);
  p.set_motor_base_usd(c.motor_base_usd);
  p.set_engine_usd_per_kw(c.engine_usd_per_kw);
  p.set_engine_base_usd(c.engine_base_usd);
  p.set_retail_markup(c.retail_markup);
  p.set_first_year_distance_km(c.first_year_distance_km);
  p.set_distance_factor_per_year(c.distance_factor_per_year);
  p.set_life_years(c.life_years);
  p.set_discount_rate_per_year(c.discount_rate_per_year);
  p.set_diesel_usd_per_l(c.diesel_usd_per_l);
  return p;
}

hevsize::v1::ComponentCost ComponentCostToProto(const engine::ComponentCost& c) {
  hevsize::v1::ComponentCost p;
  p.set_battery_usd(c.battery_usd);
  p.set_motor_usd(c.motor_usd);
  p.set_engine_usd(c.engine_usd);
  p.set_retail_usd(c.retail_usd);
  return p;
}

namespace {

void SetMass(const engine::ModelParameters& model, const engine::DesignVariables& design,
             hevsize::v1::DesignEvaluation* out) {
  // Powertrain::Create validates what DesignFromProto and ModelFromProto
  // already checked; it cannot fail for their results.
  StatusOr<engine::Powertrain> pt = engine::Powertrain::Create(model, design);
  HEVSIZE_CHECK(pt.ok()) << "the powertrain of a validated design failed: " << pt.status().message();
  out->set_vehicle_mass_kg(pt->vehicle_mass_kg());
  const engine::ComponentMass& m = pt->component_mass();
  hevsize::v1::ComponentMass* pm = out->mutable_component_mass();
  pm->set_battery_kg(m.battery_kg);
  pm->set_motor_kg(m.motor_kg);
  pm->set_inverter_kg(m.inverter_kg);
  pm->set_engine_kg(m.engine_kg);
}

}  // namespace

void SetMassAndCost(const engine::ModelParameters& model, const engine::CostParameters& cost,
                    const engine::DesignVariables& design, bool feasible, double l_per_100km,
                    double battery_life_km, hevsize::v1::DesignEvaluation* out) {
  SetMass(model, design, out);
  const engine::ComponentCost c = engine::ComputeComponentCost(cost, model, design);
  *out->mutable_cost() = ComponentCostToProto(c);
  if (feasible && std::isfinite(l_per_100km) && l_per_100km >= 0) {
    const engine::TcoBreakdown tco =
        engine::ComputeTco(cost, c, l_per_100km, std::isfinite(battery_life_km) ? battery_life_km : 0);
    out->set_fuel_cost_usd(tco.fuel_cost_usd);
    out->set_tco_usd(tco.tco_usd);
    if (tco.has_replacement) *out->mutable_replacement() = PackReplacementToProto(tco.replacement);
  }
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

StatusOr<engine::ModelParameters> ModelFromProto(const hevsize::v1::ModelSelection& p, const std::string& field) {
  const std::string profile = p.profile().empty() ? std::string(engine::kDefaultProfile) : p.profile();
  StatusOr<engine::ModelParameters> params = engine::ModelForProfile(profile);
  if (!params.ok()) {
    // The engine's message echoes the name: a hostile one is cut and escaped.
    if (profile.size() > kMaxEchoBytes || !IsPrintableText(profile)) {
      return InvalidArgumentError(field + ".profile = '" + DisplayString(profile) + "' is unknown");
    }
    return InvalidArgumentError(field + ".profile: " + params.status().message());
  }
  HEVSIZE_RETURN_IF_ERROR(Finite(p.payload_kg(), field + ".payload_kg"));
  if (const Status s = engine::ValidatePayloadKg(p.payload_kg()); !s.ok()) {
    return InvalidArgumentError(field + ": " + s.message());
  }
  params->vehicle.payload_kg = p.payload_kg();
  if (const Status s = engine::ValidateModelParameters(*params); !s.ok()) {
    return InvalidArgumentError(field + ": " + s.message());
  }
  return params;
}

hevsize::v1::ModelSelection ModelToProto(const engine::ModelParameters& params) {
  hevsize::v1::ModelSelection p;
  p.set_profile(params.profile);
  p.set_payload_kg(params.vehicle.payload_kg);
  return p;
}

hevsize::v1::StudyTermination TerminationToProto(engine::StudyTermination t) {
  using engine::StudyTermination;
  switch (t) {
    case StudyTermination::kConverged: return hevsize::v1::STUDY_TERMINATION_CONVERGED;
    case StudyTermination::kStalled: return hevsize::v1::STUDY_TERMINATION_STALLED;
    case StudyTermination::kIterationLimit: return hevsize::v1::STUDY_TERMINATION_ITERATION_LIMIT;
    case StudyTermination::kEvaluationLimit: return hevsize::v1::STUDY_TERMINATION_EVALUATION_LIMIT;
    case StudyTermination::kDoeOnly: return hevsize::v1::STUDY_TERMINATION_DOE_ONLY;
    case StudyTermination::kNoFeasiblePoint: return hevsize::v1::STUDY_TERMINATION_NO_FEASIBLE_POINT;
    case StudyTermination::kCancelled: return hevsize::v1::STUDY_TERMINATION_CANCELLED;
    case StudyTermination::kOptimizerFailed: return hevsize::v1::STUDY_TERMINATION_OPTIMIZER_FAILED;
    case StudyTermination::kNoImprovement: return hevsize::v1::STUDY_TERMINATION_NO_IMPROVEMENT;
  }
  return hevsize::v1::STUDY_TERMINATION_UNSPECIFIED;
}

hevsize::v1::CycleResult CycleFuelToProto(const engine::CycleFuel& c) {
  hevsize::v1::CycleResult p;
  p.set_cycle(c.cycle);
  p.set_fuel_g(c.fuel_g);
  p.set_l_per_100km(c.l_per_100km);
  p.set_distance_km(c.distance_km);
  p.set_shifts(c.shifts);
  p.set_final_soc(c.final_soc);
  p.set_distance_shortfall_percent(c.distance_shortfall_percent);
  p.set_max_speed_deficit_kmh(c.max_speed_deficit_kmh);
  p.set_full_power_s(c.full_power_s);
  p.set_grid_error_estimate_g(c.grid_error_estimate_g);
  p.set_soc_step(c.soc_step);
  p.set_has_wear(c.has_wear);
  p.set_battery_damage(c.battery_damage);
  p.set_battery_damage_per_100km(c.battery_damage_per_100km);
  p.set_peak_c_rate(c.peak_c_rate);
  p.set_rms_c_rate(c.rms_c_rate);
  p.set_battery_throughput_ah(c.battery_throughput_ah);
  p.set_equivalent_full_cycles(c.equivalent_full_cycles);
  p.set_wear_cost_g(c.wear_cost_g);
  return p;
}

engine::CycleFuel CycleFuelFromProto(const hevsize::v1::CycleResult& p) {
  engine::CycleFuel c;
  c.cycle = p.cycle();
  c.fuel_g = p.fuel_g();
  c.l_per_100km = p.l_per_100km();
  c.distance_km = p.distance_km();
  c.shifts = p.shifts();
  c.final_soc = p.final_soc();
  c.distance_shortfall_percent = p.distance_shortfall_percent();
  c.max_speed_deficit_kmh = p.max_speed_deficit_kmh();
  c.full_power_s = p.full_power_s();
  c.grid_error_estimate_g = p.grid_error_estimate_g();
  c.soc_step = p.soc_step();
  c.has_wear = p.has_wear();
  c.battery_damage = p.battery_damage();
  c.battery_damage_per_100km = p.battery_damage_per_100km();
  c.peak_c_rate = p.peak_c_rate();
  c.rms_c_rate = p.rms_c_rate();
  c.battery_throughput_ah = p.battery_throughput_ah();
  c.equivalent_full_cycles = p.equivalent_full_cycles();
  c.wear_cost_g = p.wear_cost_g();
  return c;
}

hevsize::v1::EvaluationStatus EvaluationStatusToProto(bool performance_ok, const engine::DpOutcome& dp) {
  if (!performance_ok) return hevsize::v1::EVALUATION_STATUS_PERFORMANCE_INFEASIBLE;
  switch (dp.status) {
    case engine::DpOutcome::Status::kOptimal: return hevsize::v1::EVALUATION_STATUS_OPTIMAL;
    case engine::DpOutcome::Status::kInfeasible: return hevsize::v1::EVALUATION_STATUS_DP_INFEASIBLE;
    case engine::DpOutcome::Status::kFailed: return hevsize::v1::EVALUATION_STATUS_FAILED;
  }
  return hevsize::v1::EVALUATION_STATUS_FAILED;
}

hevsize::v1::DesignEvaluation DesignSummaryToProto(const engine::DesignSummary& s,
                                                   const engine::ModelParameters& model) {
  hevsize::v1::DesignEvaluation p;
  *p.mutable_design() = DesignToProto(s.design);
  // A summary whose constraints fail never reached the DP.
  const bool performance_ok = s.violations.empty();
  p.set_status(EvaluationStatusToProto(performance_ok, s.dp));
  p.set_message(performance_ok ? s.dp.message : s.violations);
  p.set_violations(s.violations);
  if (s.feasible) {
    p.set_l_per_100km(s.objective);
    p.set_fuel_g(s.fuel_g);
    p.set_grid_error_estimate_g(s.dp.grid_error_estimate_g);
    if (s.dp.has_wear) OutcomeWearToProto(s.dp, p.mutable_wear());
  }
  ChecksToProto(s.checks, p.mutable_constraints());
  for (const engine::CycleFuel& c : s.dp.cycles) *p.add_cycles() = CycleFuelToProto(c);
  p.set_cache_hit(s.dp.cache_hit);
  p.set_compute_s(s.dp.compute_s);
  SetMass(model, s.design, &p);
  *p.mutable_cost() = ComponentCostToProto(s.cost);
  if (s.feasible) {
    p.set_fuel_cost_usd(s.fuel_cost_usd);
    p.set_tco_usd(s.tco_usd);
    if (s.has_replacement) *p.mutable_replacement() = PackReplacementToProto(s.replacement);
  }
  return p;
}

namespace {

hevsize::v1::ResponseTerm TermToProto(const engine::ResponseTerm& t) {
  hevsize::v1::ResponseTerm p;
  p.set_name(t.name);
  p.set_i(t.i);
  p.set_j(t.j);
  p.set_coefficient(t.coefficient);
  p.set_effect_percent(t.effect_percent);
  return p;
}

hevsize::v1::ResponseSurface::Model ModelToProto(engine::ResponseSurface::Model m) {
  switch (m) {
    case engine::ResponseSurface::Model::kFullQuadratic: return hevsize::v1::ResponseSurface::MODEL_FULL_QUADRATIC;
    case engine::ResponseSurface::Model::kMainAndSquares: return hevsize::v1::ResponseSurface::MODEL_MAIN_AND_SQUARES;
    case engine::ResponseSurface::Model::kLinear: return hevsize::v1::ResponseSurface::MODEL_LINEAR;
  }
  return hevsize::v1::ResponseSurface::MODEL_UNSPECIFIED;
}

}  // namespace

hevsize::v1::StudyPoint StudyPointToProto(const engine::EvaluationRecord& e) {
  hevsize::v1::StudyPoint p;
  p.set_index(e.index);
  p.set_phase(PhaseToProto(e.phase));
  p.set_iteration(e.iteration);
  p.set_line_search(e.line_search);
  p.set_gradient_point(e.gradient_point);
  *p.mutable_design() = DesignToProto(e.design);
  p.set_performance_ok(e.performance_ok);
  for (double c : e.constraints) p.add_scaled_constraints(std::isfinite(c) ? c : 1e300);
  p.set_violations(e.violations);
  p.set_dp_run(e.dp_run);
  p.set_status(EvaluationStatusToProto(e.performance_ok, e.dp));
  p.set_feasible(e.feasible);
  if (e.feasible) {
    p.set_l_per_100km(e.objective);
    p.set_fuel_g(e.dp.fuel_g);
    p.set_battery_life_km(e.dp.battery_life_km);
  }
  p.set_cache_hit(e.dp.cache_hit);
  p.set_start(e.start);
  return p;
}

namespace {

hevsize::v1::OptimizerIteration IterationToProto(const engine::IterationRecord& it) {
  hevsize::v1::OptimizerIteration p;
  p.set_iteration(it.iteration);
  p.set_objective(std::isfinite(it.objective) ? it.objective : 1e300);
  p.set_best_objective(it.best_objective);
  p.set_max_violation(std::isfinite(it.max_violation) ? it.max_violation : 1e300);
  *p.mutable_design() = DesignToProto(it.design);
  p.set_evaluations(it.evaluations);
  p.set_start(it.start);
  return p;
}

hevsize::v1::StudyStart StartToProto(const engine::StudyStart& st, const engine::ModelParameters& model) {
  hevsize::v1::StudyStart p;
  p.set_start(st.start);
  p.set_start_evaluation(st.start_record);
  *p.mutable_start_design() = DesignToProto(st.start_design);
  *p.mutable_end() = DesignSummaryToProto(st.end, model);
  p.set_end_evaluation(st.end_record);
  p.set_termination(TerminationToProto(st.termination));
  p.set_message(st.message);
  p.set_iterations(st.iterations);
  p.set_evaluations(st.evaluations);
  p.set_best(st.best);
  return p;
}

hevsize::v1::NearOptimalSet NearOptimalToProto(const engine::NearOptimalSet& n, engine::StudyObjective objective,
                                               const engine::ModelParameters& model) {
  hevsize::v1::NearOptimalSet p;
  p.set_available(n.available);
  p.set_delta_percent(n.delta_percent);
  p.set_unit(objective == engine::StudyObjective::kTco ? "$" : "L/100 km");
  if (!n.available) return p;
  p.set_grid_error(n.grid_error);
  p.set_tolerance(n.tolerance);
  p.set_threshold(n.threshold);
  for (int m : n.members) p.add_members(m);
  for (const engine::NearOptimalVariable& v : n.variables) {
    hevsize::v1::NearOptimalVariable* q = p.add_variables();
    q->set_name(v.name);
    q->set_lower(v.lower);
    q->set_upper(v.upper);
    q->set_bound_lower(v.bound_lower);
    q->set_bound_upper(v.bound_upper);
    q->set_optimum(v.optimum);
    q->set_recommended(v.recommended);
    q->set_sensitivity_known(v.sensitivity_known);
    q->set_sensitivity(v.sensitivity);
    q->set_zero_sensitivity(v.zero_sensitivity);
    q->set_below_grid_error(v.below_grid_error);
  }
  p.set_recommended_evaluation(n.recommended_record);
  *p.mutable_recommended() = DesignSummaryToProto(n.recommended, model);
  return p;
}

}  // namespace

hevsize::v1::ResponseSurface ResponseSurfaceToProto(const engine::ResponseSurface& rs) {
  hevsize::v1::ResponseSurface p;
  p.set_model(ModelToProto(rs.model));
  for (const std::string& n : rs.variable_names) p.add_variable_names(n);
  for (const engine::ResponseTerm& t : rs.terms) *p.add_terms() = TermToProto(t);
  for (const engine::ResponseTerm& t : rs.Pareto()) *p.add_pareto() = TermToProto(t);
  p.set_r_squared(rs.r_squared);
  p.set_adjusted_r_squared(rs.adjusted_r_squared);
  p.set_rms_residual(rs.rms_residual);
  p.set_points(rs.points);
  return p;
}

engine::ResponseSurface ResponseSurfaceFromProto(const hevsize::v1::ResponseSurface& p) {
  engine::ResponseSurface rs;
  switch (p.model()) {
    case hevsize::v1::ResponseSurface::MODEL_MAIN_AND_SQUARES:
      rs.model = engine::ResponseSurface::Model::kMainAndSquares;
      break;
    case hevsize::v1::ResponseSurface::MODEL_LINEAR: rs.model = engine::ResponseSurface::Model::kLinear; break;
    default: rs.model = engine::ResponseSurface::Model::kFullQuadratic; break;
  }
  rs.variable_names.assign(p.variable_names().begin(), p.variable_names().end());
  rs.dimension = static_cast<int>(rs.variable_names.size());
  for (const hevsize::v1::ResponseTerm& t : p.terms()) {
    engine::ResponseTerm term;
    term.name = t.name();
    term.i = t.i();
    term.j = t.j();
    term.coefficient = t.coefficient();
    term.effect_percent = t.effect_percent();
    rs.terms.push_back(term);
  }
  rs.r_squared = p.r_squared();
  rs.adjusted_r_squared = p.adjusted_r_squared();
  rs.rms_residual = p.rms_residual();
  rs.points = p.points();
  return rs;
}

std::vector<hevsize::v1::Table3Row> Table3Rows(const engine::StudySpec& spec, const engine::ModelParameters& model,
                                               const engine::StudyResult& r) {
  std::vector<hevsize::v1::Table3Row> rows;
  for (const report::Table3Line& l : report::Table3Lines(spec, model, r)) {
    hevsize::v1::Table3Row p;
    p.set_name(l.name);
    p.set_unit(l.unit);
    p.set_group(l.group);
    p.set_label(l.label);
    p.set_decimals(l.decimals);
    // NaN-free on the wire: an unreachable speed (accel +inf) is stored as 1e300.
    auto finite = [](double v) { return std::isfinite(v) ? v : std::copysign(1e300, v); };
    p.set_baseline_missing(!l.baseline.has_value());
    if (l.baseline) p.set_baseline(finite(*l.baseline));
    p.set_has_optimum(l.optimum.has_value());
    if (l.optimum) p.set_optimum(finite(*l.optimum));
    p.set_baseline_marker(l.baseline_marker);
    p.set_optimum_marker(l.optimum_marker);
    p.set_has_scale(l.baseline_scale.has_value() || l.optimum_scale.has_value());
    if (l.baseline_scale) p.set_baseline_scale(*l.baseline_scale);
    if (l.optimum_scale) p.set_optimum_scale(*l.optimum_scale);
    p.set_bound(l.bound);
    rows.push_back(std::move(p));
  }
  return rows;
}

report::Table3Line Table3LineFromProto(const hevsize::v1::Table3Row& row) {
  report::Table3Line l;
  l.group = row.group();
  l.name = row.name();
  l.label = row.label().empty() ? row.name() : row.label();
  l.unit = row.unit();
  l.decimals = row.decimals() > 0 || !row.group().empty() ? row.decimals() : 4;  // rows stored before `decimals`
  auto value = [](double v) { return std::fabs(v) >= 1e300 ? std::copysign(INFINITY, v) : v; };
  if (!row.baseline_missing()) l.baseline = value(row.baseline());
  if (row.has_optimum()) l.optimum = value(row.optimum());
  l.baseline_marker = row.baseline_marker();
  l.optimum_marker = row.optimum_marker();
  if (row.has_scale()) {
    l.baseline_scale = row.baseline_scale();
    if (row.has_optimum()) l.optimum_scale = row.optimum_scale();
  }
  l.bound = row.bound();
  return l;
}

report::ObjectiveFigures ObjectiveFiguresFromProto(const hevsize::v1::DesignEvaluation& e) {
  return report::ObjectiveFigures{e.status() == hevsize::v1::EVALUATION_STATUS_OPTIMAL, e.l_per_100km(), e.tco_usd()};
}

std::string InfeasibleNoteFromProto(bool has, const hevsize::v1::DesignEvaluation& e) {
  return report::InfeasibleNote(has, e.status() == hevsize::v1::EVALUATION_STATUS_OPTIMAL, e.violations(),
                                e.message());
}

Table3Heading Table3HeadingFromProto(hevsize::v1::StudyObjective objective, bool has_baseline,
                                     const hevsize::v1::DesignEvaluation& baseline, bool has_optimum,
                                     const hevsize::v1::DesignEvaluation& optimum) {
  const engine::StudyObjective o = ObjectiveFromProto(objective);
  Table3Heading h;
  h.title = std::string("Table 3 (baseline vs optimum); objective ") + report::ObjectiveLabel(o) + " [" +
            report::ObjectiveUnit(o) + "]";
  report::ObjectiveFigures b = ObjectiveFiguresFromProto(baseline), p = ObjectiveFiguresFromProto(optimum);
  b.feasible = b.feasible && has_baseline;
  p.feasible = p.feasible && has_optimum;
  h.change = report::ChangeText(b, p);
  for (const auto& [name, has, e] : {std::tuple{"baseline", has_baseline, &baseline},
                                     std::tuple{"optimum", has_optimum, &optimum}}) {
    const std::string note = InfeasibleNoteFromProto(has, *e);
    if (!note.empty()) h.notes.push_back(std::string(name) + " " + note);
  }
  return h;
}

engine::StudyObjective ObjectiveFromProto(hevsize::v1::StudyObjective o) {
  return o == hevsize::v1::STUDY_OBJECTIVE_TCO ? engine::StudyObjective::kTco : engine::StudyObjective::kFuel;
}

hevsize::v1::StudyResult StudyResultToProto(const engine::StudySpec& spec, const engine::StudyResult& r,
                                            const engine::ModelParameters& model) {
  hevsize::v1::StudyResult p;
  p.set_termination(TerminationToProto(r.termination));
  p.set_message(r.message);
  for (const std::string& v : r.free_variables) p.add_free_variables(v);
  *p.mutable_baseline() = DesignSummaryToProto(r.baseline, model);
  if (r.best_doe.available) *p.mutable_best_doe() = DesignSummaryToProto(r.best_doe, model);
  if (r.optimum.available) *p.mutable_optimum() = DesignSummaryToProto(r.optimum, model);
  p.set_improvement_percent(r.improvement_percent);
  for (hevsize::v1::Table3Row& row : Table3Rows(spec, model, r)) *p.add_table3() = std::move(row);
  for (const engine::EvaluationRecord& e : r.evaluations) *p.add_evaluations() = StudyPointToProto(e);
  for (const engine::IterationRecord& it : r.iterations) *p.add_iterations() = IterationToProto(it);
  if (r.surface) *p.mutable_response_surface() = ResponseSurfaceToProto(*r.surface);
  p.set_response_surface_message(r.surface_message);
  hevsize::v1::StudyCounts* c = p.mutable_counts();
  c->set_evaluated(r.counts.evaluated);
  c->set_performance_infeasible(r.counts.performance_infeasible);
  c->set_dp_infeasible(r.counts.dp_infeasible);
  c->set_failed(r.counts.failed);
  c->set_cache_hits(r.counts.cache_hits);
  c->set_dp_runs(r.counts.dp_runs);
  c->set_dp_runs_saved(r.counts.dp_runs_saved);
  c->set_repeated(r.counts.repeated);
  p.set_wall_s(r.wall_s);
  for (const engine::StudyStart& st : r.starts) *p.add_starts() = StartToProto(st, model);
  *p.mutable_near_optimal() = NearOptimalToProto(r.near_optimal, r.objective, model);
  for (const std::string& w : r.warnings) p.add_warnings(w);
  return p;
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

}  // namespace hevsize::api
