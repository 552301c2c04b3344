// Copyright 2026 The hevsize Authors.
//
// JSON and text renderings of engine results, shared by the hevsize-engine
// commands. The JSON keys are a documented interface (README, "JSON keys"):
// scripts rely on them, so renaming one is a breaking change.
#ifndef HEVSIZE_ENGINE_CLI_REPORTS_H_
#define HEVSIZE_ENGINE_CLI_REPORTS_H_

#include <string>

#include "engine/common/json.h"
#include "engine/cycle/drive_cycle.h"
#include "engine/design/study.h"
#include "engine/design/study_spec.h"
#include "engine/powertrain/design_variables.h"
#include "engine/powertrain/performance.h"

namespace hevsize::cli {

// {"mot_tor": 1, "mot_spd": 1, ..., "i0": 4.769}
Json DesignToJson(const engine::DesignVariables& d);
// {"name", "source", "duration_s", "distance_km", ...}
Json CycleStatsToJson(const engine::DriveCycle& c, const engine::CycleStats& s);
// {"engine_max_power_kw", ...}
Json FiguresToJson(const engine::ComponentFigures& f);
// {"design", "figures", "constraints": {"doh": {"value","bound","ok","sense","unit","margin"}, ...},
//  "cycle_check", "feasible", "violations"}
Json PerformanceToJson(const engine::DesignVariables& d, const engine::PerformanceReport& r);

// Human-readable tables. `columns` are side by side.
std::string PerformanceTable(const std::vector<std::string>& labels,
                             const std::vector<engine::DesignVariables>& designs,
                             const std::vector<engine::PerformanceReport>& reports);
std::string CycleStatsTable(const engine::DriveCycle& c, const engine::CycleStats& s);

// One cycle's DP figures: {"cycle", "fuel_g", "l_per_100km", "distance_km",
// "shifts", "final_soc"} (also the server's stored evaluation detail).
Json CycleFuelToJson(const engine::CycleFuel& c);

// A study's baseline/optimum summary: {"available", "design", "feasible",
// "fuel_g", "l_per_100km", "cycles", "constraints"}.
Json SummaryToJson(const engine::DesignSummary& s);
// The whole study result (the `study --json` document): termination, message,
// baseline, best_doe, optimum, improvement_percent, evaluations, dp_runs,
// dp_runs_saved, ..., iterations, response_surface, wall_s, spec.
Json StudyResultToJson(const engine::StudySpec& spec, const engine::StudyResult& r);
// The paper's Table 3 analogue and the Pareto of effects, as text.
std::string Table3(const engine::StudyResult& r);
std::string ParetoTable(const engine::StudyResult& r, int rows);

}  // namespace hevsize::cli

#endif  // HEVSIZE_ENGINE_CLI_REPORTS_H_
