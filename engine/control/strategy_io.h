// Copyright 2026 The hevsize Authors.
//
// A control strategy a truck can run, as plain data that leaves the engine
// and comes back unchanged: the causal controller (ECMS with its tuned s0, or
// the rules extracted from the DP with their maps), the cycles it was tuned
// on and the design it was tuned for (docs/design/control.md#strategy-files).
//
// Two forms, the same fields, each double written in the shortest form that
// reads back to the same bits (so an imported strategy drives the same fuel,
// bit for bit):
//
//   strategy.json   one document: {"format": "hevsize-control-strategy",
//                   "version": 1, "controller": "ecms" | "rules",
//                   "design": {mot_tor, ...}, "tune_cycles": [...],
//                   "ecms": {s0, k_p, soc_tolerance, max_tuning_iterations,
//                   start_from_dp_costate}, "torque_controls",
//                   "shift_penalty_g", and for rules "rules": {soc_ref,
//                   soc_gain, sources, shift: {speed_kmh: {start, step,
//                   cells}, wheel_torque_nm: {...}, hysteresis_kmh, gear,
//                   samples}, split: {input_power_kw: {...}, soc: {...},
//                   motor_share, samples}}}
//   scalars.csv     key,value: the same scalars under their dotted JSON
//                   paths ("ecms.s0", "rules.shift.speed_kmh.step", ...),
//                   "tune_cycles" and "rules.sources" once per name
//   shift_map.csv   rules only: speed_cell,torque_cell,speed_kmh,
//                   wheel_torque_nm,gear,samples (one row per cell; speed_kmh
//                   and wheel_torque_nm the cell's centre, checked)
//   split_map.csv   rules only: power_cell,soc_cell,input_power_kw,soc,
//                   motor_share,samples
//
// Ranges (ValidateControlStrategy): EcmsOptions' (ecms.h) for s0, k_p,
// soc_tolerance, max_tuning_iterations, torque_controls, shift_penalty_g;
// the design inside the model bounds (ValidateDesign); at least one tuning
// cycle, names non-empty. Rules: axes with finite start, step > 0 and
// [1, 100000] cells; gears in [1, 30]; motor shares finite in [-10, 10];
// samples >= 0; soc_ref in (0, 1); soc_gain in [0, 1000]; hysteresis in
// [0, 50] km/h; tables of exactly rows x columns cells.
//
// Errors are INVALID_ARGUMENT naming the file, the line (CSV) and the field:
//   "dir/scalars.csv:4: ecms.s0 = -1 violates 0 < s0 <= 100"
//   "dir/shift_map.csv:7: gear: 'x' is not an integer"
//   "strategy.json: rules.split.motor_share has 3 values, expected 320 (16 x 20)"
//
// Thread safety: pure functions of their arguments (the directory aside).
#ifndef HEVSIZE_ENGINE_CONTROL_STRATEGY_IO_H_
#define HEVSIZE_ENGINE_CONTROL_STRATEGY_IO_H_

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/common/json.h"
#include "engine/common/status.h"
#include "engine/control/causal_run.h"
#include "engine/control/ecms.h"
#include "engine/control/rule_extraction.h"
#include "engine/cycle/drive_cycle.h"
#include "engine/powertrain/design_variables.h"
#include "engine/powertrain/powertrain.h"

namespace hevsize::engine {

enum class StrategyController { kEcms, kRules };
const char* StrategyControllerName(StrategyController c);  // "ecms", "rules"

struct ControlStrategy {
  StrategyController controller = StrategyController::kEcms;
  // ECMS: s0 is the tuned equivalence factor, run unchanged (RunEcms). Both
  // controllers: torque_controls and shift_penalty_g are the run's control
  // set and shift cost (RunRules uses torque_controls).
  EcmsOptions ecms;
  RuleMaps rules;                        // kRules only (ignored for kEcms)
  std::vector<std::string> tune_cycles;  // the cycles it was tuned on (>= 1)
  DesignVariables design;                // the design it was tuned for
};

// OK, or INVALID_ARGUMENT "<where(field)><field> = <value> <bound>" (the
// ranges of the header comment); `where` (optional) names the file and line
// of a dotted field, e.g. "dir/scalars.csv:4: ".
Status ValidateControlStrategy(const ControlStrategy& s,
                               const std::function<std::string(const std::string& field)>& where = {});

// The strategy.json document, and back (validated; errors start with `source`).
Json ControlStrategyToJson(const ControlStrategy& s);
StatusOr<ControlStrategy> ControlStrategyFromJson(const Json& j, std::string_view source);

// Writes strategy.json, scalars.csv and, for rules, shift_map.csv and
// split_map.csv into `dir` (created when absent). `s` must be valid.
Status WriteControlStrategy(const ControlStrategy& s, const std::string& dir);
// Reads the CSV tables of `dir` (scalars.csv, and the maps for rules),
// validated. strategy.json is not read (ReadControlStrategyJson reads it).
StatusOr<ControlStrategy> ReadControlStrategy(const std::string& dir);
StatusOr<ControlStrategy> ReadControlStrategyJson(const std::string& path);

// Runs `s` unchanged for `pt` on `trace` (DpCycle(pt, cycle)): RunEcms with
// s.ecms.s0, or RunRules with s.rules on s.ecms.torque_controls controls.
ControlResult RunControlStrategy(const Powertrain& pt, const DriveCycle& trace, const ControlStrategy& s);

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_CONTROL_STRATEGY_IO_H_
