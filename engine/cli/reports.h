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

}  // namespace hevsize::cli

#endif  // HEVSIZE_ENGINE_CLI_REPORTS_H_
