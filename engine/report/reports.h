// Copyright 2026 The hevsize Authors.
//
// JSON, CSV and text renderings of engine results (library hevsize_report,
// pure C++ over hevsize_engine), shared by hevsize-engine, the client and the
// server's stored details. The JSON keys are a documented interface
// (docs/reference/hevsize-engine.md#json-keys): scripts rely on them, so renaming one is a breaking change.
//
// Every function is pure (no I/O) and reentrant.
#ifndef HEVSIZE_ENGINE_REPORT_REPORTS_H_
#define HEVSIZE_ENGINE_REPORT_REPORTS_H_

#include <string>
#include <vector>

#include "engine/common/json.h"
#include "engine/cycle/drive_cycle.h"
#include "engine/design/study.h"
#include "engine/dp/dp_solver.h"
#include "engine/powertrain/design_variables.h"
#include "engine/powertrain/performance.h"

namespace hevsize::report {

// {"mot_tor": 1, "mot_spd": 1, ..., "i0": 4.769}
Json DesignToJson(const engine::DesignVariables& d);
// {"name", "source", "duration_s", "distance_km", ...}
Json CycleStatsToJson(const engine::DriveCycle& c, const engine::CycleStats& s);
// {"engine_max_power_kw", ...}
Json FiguresToJson(const engine::ComponentFigures& f);
// {"distance_shortfall_percent", "max_speed_deficit_kmh", "full_power_s",
//  "scheduled_distance_km", "achieved_distance_km", "exact",
//  "cannot_move": null | {"stage", "time_s", "grade", "max_force_n", "resistance_n", "message"}}
Json TraceToJson(const engine::AchievableTrace& t);
// {"stage", "time_s", "grade", "max_force_n", "resistance_n", "message"}.
Json CannotMoveToJson(const engine::TraceCannotMove& c);
// {"design", "figures", "vehicle_mass_kg", "component_mass_kg": {"battery",
//  "motor", "inverter", "engine"} (the change against the baseline [kg], all 0
//  under paper-2012), "constraints": {"doh": {"value","bound","ok","sense","unit","margin"}, ...},
//  "cycle_check", "trace" (TraceToJson; profiles other than paper-2012, when a
//  cycle was checked), "feasible", "violations"}
Json PerformanceToJson(const engine::DesignVariables& d, const engine::PerformanceReport& r);

// The one feasibility fact of an evaluation (hevsize-engine evaluate: its
// text and JSON say the same): feasible iff the performance constraints hold
// and the DP (`dp`, null when it was not run) terminated OPTIMAL. The
// violations are the performance report's, or "dp: <termination>: <message>"
// when the DP could not drive the cycle.
struct EvaluationFeasibility {
  bool feasible = false;
  std::vector<std::string> violations;
};
EvaluationFeasibility Feasibility(const engine::PerformanceReport& performance, const engine::DpResult* dp);

// Human-readable tables. `columns` are side by side; the last row,
// "performance ok", is whether the performance constraints hold (a design
// is feasible only if the DP also drives the cycle: Feasibility).
std::string PerformanceTable(const std::vector<std::string>& labels,
                             const std::vector<engine::DesignVariables>& designs,
                             const std::vector<engine::PerformanceReport>& reports);
std::string CycleStatsTable(const engine::DriveCycle& c, const engine::CycleStats& s);

// The Pareto of effects, as text (Table 3: engine/report/table3.h).
std::string ParetoTable(const engine::StudyResult& r, int rows);
// The answer's robustness as text: every start of the multi-start (start
// and end objective, termination, steps), the near-optimal set (its band,
// each free variable's range, sensitivity and flag, the recommended
// design) and the run's warnings (identical ones once, counted; the first 6,
// then how many more).
std::string RobustnessText(const engine::StudyResult& r);

// The DP result: termination, message, feasible, fuel_g, shifts,
// objective_g, final_soc, l_per_100km, mpg (those six only when OPTIMAL),
// infeasible_stage (when known), distance_km, grid{stages, gears, soc_nodes,
// soc_step, torque_controls}, evaluations, threads, wall_s, setup_s,
// backward_s, forward_s, memory_mb.
Json DpResultToJson(const engine::DpResult& r);

}  // namespace hevsize::report

#endif  // HEVSIZE_ENGINE_REPORT_REPORTS_H_
