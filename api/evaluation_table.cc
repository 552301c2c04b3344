// Copyright 2026 The hevsize Authors.
#include "api/evaluation_table.h"

#include <cmath>
#include <map>

#include "api/convert.h"
#include "api/display.h"
#include "engine/common/format.h"

namespace hevsize::api {

namespace v1 = hevsize::v1;

namespace {

// Cells longer than this (a message from the store) are cut (DisplayString).
constexpr std::size_t kMaxCellBytes = 4096;

std::string Text(const std::string& untrusted) {
  const std::string s = DisplayString(untrusted, kMaxCellBytes);  // no control bytes
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

std::string Number(double v) {
  if (std::isnan(v)) return "";
  if (std::isinf(v) || std::abs(v) >= 1e299) return v > 0 ? "inf" : "-inf";  // 1e300: the wire's unreachable
  return ShortestDouble(v);
}

std::string Bool(bool b) { return b ? "true" : "false"; }

std::string Join(const std::vector<std::string>& cells) {
  std::string line;
  for (size_t i = 0; i < cells.size(); ++i) {
    if (i > 0) line += ',';
    line += cells[i];
  }
  line += '\n';
  return line;
}

std::vector<TableColumn> MakeEvaluationColumns() {
  std::vector<TableColumn> c;
  for (const engine::DesignVariableInfo& info : engine::DesignVariableInfos()) {
    c.push_back({info.name, "-", info.description});
  }
  const std::vector<TableColumn> rest = {
      {"status", "-", "EvaluationStatus name: EVALUATION_STATUS_OPTIMAL, _PERFORMANCE_INFEASIBLE, _DP_INFEASIBLE, _FAILED"},
      {"objective", "L/100 km or $", "the figure the row's study minimized: tco_usd for a TCO study, else l_per_100km"},
      {"l_per_100km", "L/100 km", "fuel consumption, weighted over the cycles"},
      {"fuel_g", "g", "fuel mass, weighted over the cycles"},
      {"vehicle_mass_kg", "kg", "vehicle mass M (16 000 kg + payload + the deltas)"},
      {"battery_kg", "kg", "battery mass change against the baseline"},
      {"motor_kg", "kg", "motor mass change against the baseline"},
      {"inverter_kg", "kg", "inverter mass change against the baseline"},
      {"engine_kg", "kg", "engine mass change against the baseline"},
      {"battery_usd", "$", "battery cost"},
      {"motor_usd", "$", "motor cost"},
      {"engine_usd", "$", "engine cost"},
      {"retail_usd", "$", "retail cost: markup x (battery + motor + engine)"},
      {"tco_usd", "$", "total cost of ownership: retail + lifetime fuel cost + pack replacements (net)"},
      {"fuel_cost_usd", "$", "discounted lifetime fuel cost"},
      {"battery_life_km", "km", "pack life by its cycle wear (hevsize-2027); empty: no wear figure or no wear"},
      {"battery_life_years", "years", "the pack life by the mileage schedule of the cost settings"},
      {"battery_damage_per_100km", "-", "share of the pack's life used per 100 km, weighted over the cycles"},
      {"peak_c_rate", "1/h", "the largest battery C-rate over the cycles"},
      {"rms_c_rate", "1/h", "RMS battery C-rate, weighted over the cycles"},
      {"equivalent_full_cycles", "-", "equivalent full cycles over the pack's life (PackLifeFullCycles)"},
      {"battery_replacements", "-", "pack replacements within the vehicle's life"},
      {"replacement_net_usd", "$", "their discounted cost less the credit for the last pack's unused share"},
      {"c_doh", "-", "scaled degree-of-hybridization constraint (<= 0 holds)"},
      {"c_top_speed", "-", "scaled top-speed constraint (<= 0 holds)"},
      {"c_accel", "-", "scaled 0-50 mph time constraint (<= 0 holds)"},
      {"c_grade", "-", "scaled gradeability constraint (<= 0 holds)"},
      {"c_cycle", "-", "scaled drive-cycle constraint (<= 0 holds)"},
      {"violations", "-", "the failed constraints, \"; \"-joined; empty when none"},
      {"phase", "-", "StudyPhase name: STUDY_PHASE_BASELINE, _DOE, _OPTIMIZER, _FINAL_CHECK"},
      {"iteration", "-", "optimizer step (0 outside the optimizer phase)"},
      {"grid_error_g", "g", "the DP's estimated grid error of fuel_g, weighted over the cycles"},
      {"key", "-", "the server's cache key (64 hex digits)"},
      {"cache_hit", "-", "true when the figures came from the server's store"},
  };
  c.insert(c.end(), rest.begin(), rest.end());
  return c;
}

std::string Header(const std::vector<TableColumn>& columns) {
  std::vector<std::string> names;
  for (const TableColumn& c : columns) names.push_back(c.name);
  return Join(names);
}

std::array<double, engine::kNumDesignVariables> DesignKey(const v1::DesignVariables& d) {
  return DesignArrayFromProto(d);
}

}  // namespace

const std::vector<TableColumn>& EvaluationColumns() {
  static const std::vector<TableColumn>* columns = new std::vector<TableColumn>(MakeEvaluationColumns());
  return *columns;
}

std::string EvaluationTableHeader() { return Header(EvaluationColumns()); }

std::vector<std::string> EvaluationTableCells(const v1::DesignEvaluation& e, const EvaluationRowContext& context) {
  std::vector<std::string> cells;
  cells.reserve(EvaluationColumns().size());
  for (double v : DesignArrayFromProto(e.design())) cells.push_back(Number(v));
  const bool optimal = e.status() == v1::EVALUATION_STATUS_OPTIMAL;
  const bool has_cost = e.has_cost();
  auto when = [](bool known, double v) { return known ? Number(v) : std::string(); };
  cells.push_back(Text(v1::EvaluationStatus_Name(e.status())));
  const bool tco = context.objective == v1::STUDY_OBJECTIVE_TCO;
  cells.push_back(tco ? when(optimal && has_cost, e.tco_usd()) : when(optimal, e.l_per_100km()));
  cells.push_back(when(optimal, e.l_per_100km()));
  cells.push_back(when(optimal, e.fuel_g()));
  // The vehicle mass is at least 16 000 kg when set: 0 is unset.
  const bool has_mass = e.vehicle_mass_kg() != 0 || e.has_component_mass();
  cells.push_back(when(has_mass, e.vehicle_mass_kg()));
  const v1::ComponentMass& m = e.component_mass();
  for (double v : {m.battery_kg(), m.motor_kg(), m.inverter_kg(), m.engine_kg()}) cells.push_back(when(has_mass, v));
  const v1::ComponentCost& c = e.cost();
  for (double v : {c.battery_usd(), c.motor_usd(), c.engine_usd(), c.retail_usd()}) cells.push_back(when(has_cost, v));
  cells.push_back(when(optimal && has_cost, e.tco_usd()));
  cells.push_back(when(optimal && has_cost, e.fuel_cost_usd()));
  const bool wear = optimal && e.has_wear();
  const bool life = wear && e.wear().battery_life_km() > 0;
  const bool replaced = wear && e.has_replacement();
  cells.push_back(when(life, e.wear().battery_life_km()));
  cells.push_back(when(replaced, e.replacement().life_years()));
  cells.push_back(when(wear, e.wear().battery_damage_per_100km()));
  cells.push_back(when(wear, e.wear().peak_c_rate()));
  cells.push_back(when(wear, e.wear().rms_c_rate()));
  cells.push_back(when(life, PackLifeFullCycles(e)));
  cells.push_back(replaced ? std::to_string(e.replacement().replacements()) : std::string());
  cells.push_back(when(replaced, e.replacement().net_usd()));
  const v1::StudyPoint* p = context.point;
  for (int i = 0; i < engine::kNumStudyConstraints; ++i) {
    cells.push_back(p != nullptr && i < p->scaled_constraints_size() ? Number(p->scaled_constraints(i)) : "");
  }
  cells.push_back(Text(p != nullptr ? p->violations() : e.violations()));
  cells.push_back(p != nullptr ? Text(v1::StudyPhase_Name(p->phase())) : "");
  cells.push_back(p != nullptr ? std::to_string(p->iteration()) : "");
  cells.push_back(when(optimal, e.grid_error_estimate_g()));
  cells.push_back(Text(e.key()));
  cells.push_back(Bool(p != nullptr ? p->cache_hit() : e.cache_hit()));
  return cells;
}

std::string EvaluationTableRow(const v1::DesignEvaluation& e, const EvaluationRowContext& context) {
  return Join(EvaluationTableCells(e, context));
}

std::string EvaluationTableCsv(const google::protobuf::RepeatedPtrField<v1::DesignEvaluation>& evaluations,
                               const v1::Study* study) {
  std::map<std::array<double, engine::kNumDesignVariables>, const v1::StudyPoint*> first;
  EvaluationRowContext context;
  if (study != nullptr) {
    context.objective = study->spec().objective();
    for (const v1::StudyPoint& p : study->result().evaluations()) first.emplace(DesignKey(p.design()), &p);
  }
  std::string out = EvaluationTableHeader();
  for (const v1::DesignEvaluation& e : evaluations) {
    auto it = first.find(DesignKey(e.design()));
    context.point = it == first.end() ? nullptr : it->second;
    out += EvaluationTableRow(e, context);
  }
  return out;
}

v1::DesignEvaluation EvaluationRecordToProto(const engine::EvaluationRecord& r, const engine::ModelParameters& model,
                                             const engine::CostParameters& cost) {
  v1::DesignEvaluation p;
  *p.mutable_design() = DesignToProto(r.design);
  p.set_status(EvaluationStatusToProto(r.performance_ok, r.dp));
  p.set_message(r.performance_ok ? r.dp.message : r.violations);
  p.set_violations(r.violations);
  if (r.feasible) {
    p.set_l_per_100km(r.objective);
    p.set_fuel_g(r.dp.fuel_g);
    p.set_grid_error_estimate_g(r.dp.grid_error_estimate_g);
    if (r.dp.has_wear) OutcomeWearToProto(r.dp, p.mutable_wear());
  }
  ChecksToProto(r.checks, p.mutable_constraints());
  for (const engine::CycleFuel& c : r.dp.cycles) *p.add_cycles() = CycleFuelToProto(c);
  p.set_cache_hit(r.dp.cache_hit);
  p.set_compute_s(r.dp.compute_s);
  SetMassAndCost(model, cost, r.design, r.feasible, r.objective, r.dp.battery_life_km, &p);
  return p;
}

std::string StudyEvaluationTableCsv(const engine::StudySpec& spec, const engine::StudyResult& r,
                                    const engine::ModelParameters& model) {
  EvaluationRowContext context;
  context.objective =
      spec.objective == engine::StudyObjective::kTco ? v1::STUDY_OBJECTIVE_TCO : v1::STUDY_OBJECTIVE_FUEL;
  std::string out = EvaluationTableHeader();
  for (const engine::EvaluationRecord& e : r.evaluations) {
    const v1::StudyPoint point = StudyPointToProto(e);
    context.point = &point;
    out += EvaluationTableRow(EvaluationRecordToProto(e, model, spec.cost), context);
  }
  return out;
}

const std::vector<TableColumn>& TrajectoryColumns() {
  static const std::vector<TableColumn>* columns = new std::vector<TableColumn>{
      {"stage", "-", "stage k = 0 .. N-1"},
      {"time_s", "s", "time t_k at the stage's start"},
      {"speed_mps", "m/s", "mean speed of the stage"},
      {"gear", "-", "gear driven in the stage, 1-based"},
      {"shift", "-", "gear shift at the stage's start: -1, 0 or +1"},
      {"soc", "-", "battery state of charge SOC_k at the stage's start"},
      {"input_speed_rad_s", "rad/s", "gearbox input shaft speed (= motor speed)"},
      {"input_torque_nm", "N m", "torque demanded at the gearbox input"},
      {"engine_speed_rad_s", "rad/s", "engine speed (0 when off)"},
      {"engine_torque_nm", "N m", "engine torque"},
      {"motor_torque_nm", "N m", "motor torque (< 0 regenerating)"},
      {"brake_torque_nm", "N m", "friction brake torque at the input shaft (<= 0)"},
      {"battery_power_w", "W", "battery power (> 0 discharging)"},
      {"battery_current_a", "A", "battery current"},
      {"fuel_rate_g_s", "g/s", "fuel mass flow"},
  };
  return *columns;
}

std::string TrajectoryTableHeader() { return Header(TrajectoryColumns()); }

void TrajectoryToProto(const engine::DpTrajectory& t,
                       google::protobuf::RepeatedPtrField<v1::TrajectoryPoint>* out) {
  out->Reserve(out->size() + t.size());
  for (int k = 0; k < t.size(); ++k) {
    v1::TrajectoryPoint* p = out->Add();
    p->set_time_s(t.time_s[k]);
    p->set_speed_mps(t.speed_mps[k]);
    p->set_gear(t.gear[k]);
    p->set_shift(t.shift[k]);
    p->set_soc(t.soc[k]);
    p->set_input_speed_rad_s(t.input_speed_rad_s[k]);
    p->set_input_torque_nm(t.input_torque_nm[k]);
    p->set_engine_speed_rad_s(t.engine_speed_rad_s[k]);
    p->set_engine_torque_nm(t.engine_torque_nm[k]);
    p->set_motor_torque_nm(t.motor_torque_nm[k]);
    p->set_brake_torque_nm(t.brake_torque_nm[k]);
    p->set_battery_power_w(t.battery_power_w[k]);
    p->set_battery_current_a(t.battery_current_a[k]);
    p->set_fuel_rate_g_s(t.fuel_rate_g_s[k]);
  }
}

std::string TrajectoryTableCsv(const google::protobuf::RepeatedPtrField<v1::TrajectoryPoint>& points) {
  std::string out = TrajectoryTableHeader();
  int k = 0;
  for (const v1::TrajectoryPoint& t : points) {
    out += Join({std::to_string(k++), Number(t.time_s()), Number(t.speed_mps()), std::to_string(t.gear()),
                 std::to_string(t.shift()), Number(t.soc()), Number(t.input_speed_rad_s()),
                 Number(t.input_torque_nm()), Number(t.engine_speed_rad_s()), Number(t.engine_torque_nm()),
                 Number(t.motor_torque_nm()), Number(t.brake_torque_nm()), Number(t.battery_power_w()),
                 Number(t.battery_current_a()), Number(t.fuel_rate_g_s())});
  }
  return out;
}

}  // namespace hevsize::api
