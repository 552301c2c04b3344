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

// Human-readable tables. `columns` are side by side.
std::string PerformanceTable(const std::vector<std::string>& labels,
                             const std::vector<engine::DesignVariables>& designs,
                             const std::vector<engine::PerformanceReport>& reports);
std::string CycleStatsTable(const engine::DriveCycle& c, const engine::CycleStats& s);

// The paper's Table 3 analogue and the Pareto of effects, as text.
std::string Table3(const engine::StudyResult& r);
std::string ParetoTable(const engine::StudyResult& r, int rows);
// The answer's robustness as text: every start of the multi-start (start
// and end objective, termination, steps), the near-optimal set (its band,
// each free variable's range, sensitivity and flag, the recommended
// design) and the run's warnings (identical ones once, counted).
std::string RobustnessText(const engine::StudyResult& r);

// The DP result: termination, message, feasible, fuel_g, shifts,
// objective_g, final_soc, l_per_100km, mpg (those six only when OPTIMAL),
// infeasible_stage (when known), distance_km, grid{stages, gears, soc_nodes,
// soc_step, torque_controls}, evaluations, threads, wall_s, setup_s,
// backward_s, forward_s, memory_mb.
Json DpResultToJson(const engine::DpResult& r);

// The per-stage trajectory as CSV: the header
//   stage,time_s,speed_mps,gear,shift,soc,input_speed_rad_s,input_torque_nm,
//   engine_speed_rad_s,engine_torque_nm,motor_torque_nm,brake_torque_nm,
//   battery_power_w,battery_current_a,fuel_rate_g_s
// and one row per stage, numbers in shortest round-trip form, '\n' line ends.
std::string TrajectoryCsv(const engine::DpTrajectory& t);

// Every evaluation of a study as CSV (`study --out DIR`/evaluations.csv): the
// header index,phase,iteration,line_search,gradient_point,<the 8 variables>,
// performance_ok,dp_run,feasible,cache_hit,l_per_100km,fuel_g,c_doh,
// c_top_speed,c_accel,c_grade,c_cycle,violations and one row per evaluation;
// l_per_100km and fuel_g are empty unless feasible; violations is quoted
// (its double quotes become single quotes).
std::string StudyEvaluationsCsv(const engine::StudyResult& r);

}  // namespace hevsize::report

#endif  // HEVSIZE_ENGINE_REPORT_REPORTS_H_
