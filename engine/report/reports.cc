// Copyright 2026 The hevsize Authors.
#include "engine/report/reports.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "engine/common/format.h"

namespace hevsize::report {

using engine::ConstraintCheck;

Json DesignToJson(const engine::DesignVariables& d) {
  Json j = Json::Object();
  const auto values = d.ToArray();
  for (int i = 0; i < engine::kNumDesignVariables; ++i) {
    j.Set(engine::DesignVariableInfos()[i].name, values[i]);
  }
  return j;
}

Json CycleStatsToJson(const engine::DriveCycle& c, const engine::CycleStats& s) {
  Json j = Json::Object();
  j.Set("name", c.name);
  j.Set("source", c.source);
  j.Set("samples", s.num_samples);
  j.Set("time_step_s", c.time_step_s);
  j.Set("duration_s", s.duration_s);
  j.Set("distance_km", s.distance_m / 1000);
  j.Set("mean_speed_kmh", s.mean_speed_mps * 3.6);
  j.Set("max_speed_kmh", s.max_speed_mps * 3.6);
  j.Set("idle_percent", 100 * s.idle_fraction);
  j.Set("max_accel_mps2", s.max_accel_mps2);
  j.Set("max_decel_mps2", s.max_decel_mps2);
  return j;
}

Json FiguresToJson(const engine::ComponentFigures& f) {
  Json j = Json::Object();
  j.Set("engine_displacement_l", f.engine_displacement_l);
  j.Set("engine_stroke_m", f.engine_stroke_m);
  j.Set("engine_max_power_kw", f.engine_max_power_kw);
  j.Set("motor_max_torque_nm", f.motor_max_torque_nm);
  j.Set("motor_max_speed_rpm", f.motor_max_speed_rpm);
  j.Set("motor_max_power_kw", f.motor_max_power_kw);
  j.Set("motor_peak_power_kw", f.motor_peak_power_kw);
  j.Set("total_power_kw", f.total_power_kw);
  j.Set("doh", f.doh);
  j.Set("battery_modules", f.battery_modules);
  j.Set("pack_nominal_voltage_v", f.pack_nominal_voltage_v);
  j.Set("pack_ocv_at_soc0_v", f.pack_ocv_at_soc0_v);
  j.Set("pack_capacity_ah", f.pack_capacity_ah);
  j.Set("pack_energy_kwh", f.pack_energy_kwh);
  j.Set("final_drive_ratio", f.final_drive_ratio);
  return j;
}

namespace {
// JSON has no infinity: an unreachable acceleration target is reported as null.
Json FiniteOrNull(double v) { return std::isfinite(v) ? Json(v) : Json(); }
}  // namespace

Json CannotMoveToJson(const engine::TraceCannotMove& m) {
  Json c = Json::Object();
  c.Set("stage", m.stage);
  c.Set("time_s", m.time_s);
  c.Set("grade", m.grade);
  c.Set("max_force_n", m.max_force_n);
  c.Set("resistance_n", m.resistance_n);
  c.Set("message", m.message);
  return c;
}

Json TraceToJson(const engine::AchievableTrace& t) {
  Json j = Json::Object();
  j.Set("distance_shortfall_percent", t.distance_shortfall_percent);
  j.Set("max_speed_deficit_kmh", t.max_speed_deficit_kmh);
  j.Set("full_power_s", t.full_power_s);
  j.Set("scheduled_distance_km", t.scheduled_distance_m / 1000);
  j.Set("achieved_distance_km", t.achieved_distance_m / 1000);
  j.Set("exact", t.exact());
  if (t.cannot_move) {
    j.Set("cannot_move", CannotMoveToJson(*t.cannot_move));
  } else {
    j.Set("cannot_move", nullptr);
  }
  return j;
}

Json PerformanceToJson(const engine::DesignVariables& d, const engine::PerformanceReport& r) {
  Json j = Json::Object();
  j.Set("design", DesignToJson(d));
  j.Set("figures", FiguresToJson(r.figures));
  j.Set("vehicle_mass_kg", r.vehicle_mass_kg);
  Json mass = Json::Object();
  mass.Set("battery", r.component_mass.battery_kg);
  mass.Set("motor", r.component_mass.motor_kg);
  mass.Set("inverter", r.component_mass.inverter_kg);
  mass.Set("engine", r.component_mass.engine_kg);
  j.Set("component_mass_kg", std::move(mass));
  Json constraints = Json::Object();
  for (const ConstraintCheck& c : r.checks) {
    Json cj = Json::Object();
    cj.Set("value", FiniteOrNull(c.value));
    cj.Set("bound", c.bound);
    cj.Set("sense", c.sense == ConstraintCheck::Sense::kUpper ? "<=" : ">=");
    cj.Set("unit", c.unit);
    cj.Set("ok", c.ok);
    cj.Set("margin", FiniteOrNull(c.margin()));
    constraints.Set(c.name, std::move(cj));
  }
  j.Set("constraints", std::move(constraints));
  if (r.cycle_checked) {
    Json cc = Json::Object();
    cc.Set("ok", r.cycle.ok);
    cc.Set("max_force_deficit_kn", r.cycle.max_force_deficit_n / 1000);
    cc.Set("max_power_deficit_kw", r.cycle.max_power_deficit_w / 1000);
    cc.Set("failing_stages", r.cycle.failing_stages);
    if (!r.cycle.ok) {
      cc.Set("first_failing_stage", r.cycle.first_failing_stage);
      cc.Set("time_s", r.cycle.time_s);
      cc.Set("speed_kmh", r.cycle.speed_mps * 3.6);
      cc.Set("power_asked_kw", r.cycle.power_asked_w / 1000);
      cc.Set("power_available_kw", r.cycle.power_available_w / 1000);
      cc.Set("reason", r.cycle.reason);
    }
    j.Set("cycle_check", std::move(cc));
  }
  if (r.trace) j.Set("trace", TraceToJson(*r.trace));
  j.Set("feasible", r.feasible);
  Json v = Json::Array();
  for (const std::string& s : r.violations) v.push_back(s);
  j.Set("violations", std::move(v));
  return j;
}

namespace {

std::string Pad(const std::string& s, size_t width) {
  return s.size() >= width ? s + " " : s + std::string(width - s.size(), ' ');
}

std::string Cell(double v, int decimals) {
  return std::isfinite(v) ? FixedDouble(v, decimals) : std::string(v > 0 ? "inf" : "-inf");
}

}  // namespace

EvaluationFeasibility Feasibility(const engine::PerformanceReport& performance, const engine::DpResult* dp) {
  EvaluationFeasibility f;
  f.violations = performance.violations;
  if (!performance.feasible) return f;
  if (dp == nullptr) {
    f.violations.push_back("dp: not run");
    return f;
  }
  f.feasible = dp->termination == engine::DpTermination::kOptimal;
  if (!f.feasible) {
    f.violations.push_back(std::string("dp: ") + engine::DpTerminationName(dp->termination) + ": " + dp->message);
  }
  return f;
}

std::string PerformanceTable(const std::vector<std::string>& labels,
                             const std::vector<engine::DesignVariables>& designs,
                             const std::vector<engine::PerformanceReport>& reports) {
  constexpr size_t kName = 30, kCol = 18;
  std::ostringstream o;
  auto row = [&](const std::string& name, const std::vector<std::string>& cells) {
    o << "  " << Pad(name, kName);
    for (const auto& c : cells) o << Pad(c, kCol);
    o << "\n";
  };
  auto each = [&](auto fn) {
    std::vector<std::string> cells;
    for (size_t i = 0; i < reports.size(); ++i) cells.push_back(fn(i));
    return cells;
  };
  o << "Design variables\n";
  row("", labels);
  for (int v = 0; v < engine::kNumDesignVariables; ++v) {
    row(engine::DesignVariableInfos()[v].name,
        each([&](size_t i) { return ShortestDouble(designs[i].ToArray()[v]); }));
  }
  o << "Components\n";
  row("engine displacement [L]", each([&](size_t i) { return Cell(reports[i].figures.engine_displacement_l, 2); }));
  row("engine max power [kW]", each([&](size_t i) { return Cell(reports[i].figures.engine_max_power_kw, 1); }));
  row("motor max torque [N*m]", each([&](size_t i) { return Cell(reports[i].figures.motor_max_torque_nm, 0); }));
  row("motor max speed [rpm]", each([&](size_t i) { return Cell(reports[i].figures.motor_max_speed_rpm, 0); }));
  row("motor max power [kW]", each([&](size_t i) { return Cell(reports[i].figures.motor_max_power_kw, 1); }));
  row("pack voltage, nominal [V]", each([&](size_t i) { return Cell(reports[i].figures.pack_nominal_voltage_v, 1); }));
  row("pack capacity [Ah]", each([&](size_t i) { return Cell(reports[i].figures.pack_capacity_ah, 1); }));
  row("pack energy [kWh]", each([&](size_t i) { return Cell(reports[i].figures.pack_energy_kwh, 2); }));
  row("vehicle mass [kg]", each([&](size_t i) { return Cell(reports[i].vehicle_mass_kg, 1); }));
  o << "Constraints (value / bound)\n";
  for (size_t c = 0; c < reports.front().checks.size(); ++c) {
    const ConstraintCheck& first = reports.front().checks[c];
    const std::string name = first.name + " [" + first.unit + "] " +
                             (first.sense == ConstraintCheck::Sense::kUpper ? "<= " : ">= ") +
                             ShortestDouble(first.bound);
    row(name, each([&](size_t i) {
          const ConstraintCheck& k = reports[i].checks[c];
          return Cell(k.value, k.name == "doh" ? 4 : 2) + (k.ok ? "  ok" : "  FAIL");
        }));
  }
  row("performance ok", each([&](size_t i) { return std::string(reports[i].feasible ? "yes" : "NO"); }));
  for (size_t i = 0; i < reports.size(); ++i) {
    for (const std::string& v : reports[i].violations) o << "  " << labels[i] << ": " << v << "\n";
  }
  return o.str();
}

std::string CycleStatsTable(const engine::DriveCycle& c, const engine::CycleStats& s) {
  std::ostringstream o;
  o << "cycle        " << c.name << " (" << c.source << ")\n"
    << "samples      " << s.num_samples << " at " << ShortestDouble(c.time_step_s) << " s\n"
    << "duration     " << FixedDouble(s.duration_s, 0) << " s\n"
    << "distance     " << FixedDouble(s.distance_m / 1000, 3) << " km\n"
    << "mean speed   " << FixedDouble(s.mean_speed_mps * 3.6, 2) << " km/h (stops included)\n"
    << "max speed    " << FixedDouble(s.max_speed_mps * 3.6, 2) << " km/h\n"
    << "idle         " << FixedDouble(100 * s.idle_fraction, 1) << " % of samples\n"
    << "max accel    " << FixedDouble(s.max_accel_mps2, 3) << " m/s^2\n"
    << "max decel    " << FixedDouble(s.max_decel_mps2, 3) << " m/s^2\n";
  return o.str();
}

std::string ParetoTable(const engine::StudyResult& r, int rows) {
  std::ostringstream o;
  if (!r.surface) return "Response surface: " + r.surface_message + "\n";
  char line[256];
  std::snprintf(line, sizeof(line), "Pareto of standardized effects (R^2 = %.4f, adjusted %.4f, %d points)\n",
                r.surface->r_squared, r.surface->adjusted_r_squared, r.surface->points);
  o << line;
  int k = 0;
  for (const engine::ResponseTerm& t : r.surface->Pareto()) {
    if (k++ >= rows) break;
    const int bar = static_cast<int>(t.effect_percent / 2);
    std::snprintf(line, sizeof(line), "  %-22s %7.2f %%  %+.5f  %s\n", t.name.c_str(), t.effect_percent,
                  t.coefficient, std::string(bar, '#').c_str());
    o << line;
  }
  return o.str();
}

Json DpResultToJson(const engine::DpResult& r) {
  Json j = Json::Object();
  j.Set("termination", engine::DpTerminationName(r.termination));
  j.Set("message", r.message);
  j.Set("feasible", r.termination == engine::DpTermination::kOptimal);
  if (r.termination == engine::DpTermination::kOptimal) {
    j.Set("fuel_g", r.fuel_g);
    j.Set("shifts", r.shifts);
    j.Set("initial_gear", r.initial_gear);
    j.Set("objective_g", r.objective_g);
    j.Set("wear_cost_g", r.wear_cost_g);
    j.Set("final_soc", r.final_soc);
    j.Set("l_per_100km", r.l_per_100km);
    j.Set("mpg", r.mpg);
    j.Set("grid_error_estimate_g", r.grid_error_estimate_g);
    if (r.coarse_fuel_g > 0) j.Set("coarse_fuel_g", r.coarse_fuel_g);
  } else if (r.infeasible_stage >= 0) {
    j.Set("infeasible_stage", r.infeasible_stage);
  }
  j.Set("distance_km", r.distance_km);
  Json grid = Json::Object();
  grid.Set("stages", r.stages);
  grid.Set("gears", r.gears);
  grid.Set("soc_nodes", r.soc_nodes);
  grid.Set("soc_step", r.soc_step);
  grid.Set("torque_controls", r.torque_controls);
  grid.Set("soc_window_low", r.soc_window_low);
  grid.Set("soc_window_high", r.soc_window_high);
  j.Set("grid", std::move(grid));
  j.Set("span_refined", r.span_refined);
  if (r.span_refined) j.Set("unrefined_fuel_g", r.unrefined_fuel_g);
  j.Set("evaluations", static_cast<double>(r.evaluations));
  j.Set("threads", r.threads);
  j.Set("wall_s", r.wall_s);
  j.Set("setup_s", r.setup_s);
  j.Set("backward_s", r.backward_s);
  j.Set("forward_s", r.forward_s);
  j.Set("estimate_s", r.estimate_s);
  j.Set("memory_mb", r.memory_bytes / 1048576.0);
  return j;
}

std::string RobustnessText(const engine::StudyResult& r) {
  const bool tco = r.objective == engine::StudyObjective::kTco;
  const char* unit = tco ? "$" : "L/100 km";
  auto figure = [tco](double v) { return tco ? FixedDouble(v, 0) : FixedDouble(v, 4); };
  std::string out;
  if (!r.starts.empty()) {
    out += "Multi-start (" + std::to_string(r.starts.size()) + (r.starts.size() == 1 ? " start" : " starts") +
           ", objective in " + unit + ")\n";
    for (const engine::StudyStart& st : r.starts) {
      const engine::EvaluationRecord& from = r.evaluations[st.start_record];
      out += "  start " + std::to_string(st.start) + ": " + figure(from.minimized) + " (" +
             engine::StudyPhaseName(from.phase) + " point " + std::to_string(st.start_record) + ") -> " +
             figure(st.end.minimized) + ", " + engine::StudyTerminationName(st.termination) + ", " +
             std::to_string(st.iterations) + " steps, " + std::to_string(st.evaluations) + " new designs" +
             (st.best ? "  <- the optimum" : "") + "\n";
    }
    out += "\n";
  }
  const engine::NearOptimalSet& n = r.near_optimal;
  if (n.available) {
    out += "Near-optimal set: " + std::to_string(n.members.size()) + " feasible designs within " +
           figure(n.tolerance) + " " + unit + " of the optimum (max of the grid error " + figure(n.grid_error) +
           " and " + FixedDouble(n.delta_percent, 2) + " %)\n";
    out += "  variable        bounds            range over the set     optimum  recommended  sensitivity\n";
    for (const engine::NearOptimalVariable& v : n.variables) {
      char line[256];
      std::snprintf(line, sizeof line, "  %-10s %7.3f - %-7.3f   %7.3f - %-7.3f   %9.4f  %11.4f  ", v.name.c_str(),
                    v.bound_lower, v.bound_upper, v.lower, v.upper, v.optimum, v.recommended);
      out += line;
      out += !v.sensitivity_known  ? "unknown"
             : v.zero_sensitivity  ? "0 (no effect: its value is arbitrary)"
             : v.below_grid_error  ? figure(v.sensitivity) + " (below the grid error)"
                                   : figure(v.sensitivity);
      out += "\n";
    }
    out += "  recommended (the cheapest of the set): retail " + FixedDouble(n.recommended.cost.retail_usd, 0) +
           " $, " + FixedDouble(n.recommended.objective, 4) + " L/100 km" +
           (n.recommended.tco_usd > 0 ? ", TCO " + FixedDouble(n.recommended.tco_usd, 0) + " $" : "") + "\n\n";
  }
  if (!r.warnings.empty()) {
    std::vector<std::string> order;
    std::map<std::string, int> count;
    for (const std::string& w : r.warnings) {
      if (count[w]++ == 0) order.push_back(w);
    }
    // The first few; all of them are in the JSON, the report and the dashboard.
    constexpr size_t kShown = 6;
    out += "Warnings (" + std::to_string(r.warnings.size()) + ")\n";
    for (size_t k = 0; k < order.size() && k < kShown; ++k) {
      const std::string& w = order[k];
      out += "  - " + w + (count[w] > 1 ? " (" + std::to_string(count[w]) + " times)" : "") + "\n";
    }
    if (order.size() > kShown) {
      out += "  ... and " + std::to_string(order.size() - kShown) +
             " more (all of them: --json, the report, the dashboard)\n";
    }
  }
  return out;
}

}  // namespace hevsize::report
