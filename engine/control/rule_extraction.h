// Copyright 2026 The hevsize Authors.
//
// Rules extracted from the DP (the paper's "law extracted from the
// optimization results"; its Figs. 9 and 11): from one or several DP
// trajectories of one design, two lookup tables on documented grids, plain
// data (vectors and grid definitions) that a controls team can load and that
// the rule controller (engine/control/rule_controller.h) runs.
//
// Shift map: the gear as a function of (vehicle speed v [km/h], demanded
// wheel torque T_w [N*m]) of each stage (the stage's mean speed and eq. 2.9's
// wheel torque, StageControls). Grid: speed cells [i dv, (i+1) dv), dv =
// speed_bin_kmh, i = 0 .. floor(v_max/dv) over the samples' largest speed;
// torque cells of equal width over [T_min, T_max] of the samples
// (torque_bins cells; one cell of 1 N*m when all are equal). A cell holds
// the DP's most frequent gear among the stages that fall in it (ties: the
// lower gear); an empty cell takes the most frequent gear of its filled
// 4-neighbours (ties: the lower gear), repeated until every cell is filled.
// Hysteresis (RuleController): from gear g, upshift when the map at
// (v - hysteresis_kmh, T_w) says more than g, downshift when the map at
// (v + hysteresis_kmh, T_w) says less than g: a boundary at speed v_b is
// crossed upwards at v_b + h and downwards at v_b - h.
//
// Split map: the motor share u = T_m / T_in as a function of (demanded input
// power P_in = T_in omega_in [kW], SOC) over the stages with |T_in| > 1 N*m:
// P_in > 0 driving (u = 1: electric, 0: engine only, < 0: the engine
// charges), P_in < 0 braking (u in [0, 1]: the regenerated share). Grid:
// power cells of equal width over [P_min, P_max] of the samples
// (power_bins cells), SOC cells [soc_min + j ds, soc_min + (j+1) ds) over
// the battery's window, ds = soc_bin. A cell holds the mean of the DP's u of
// its stages; empty cells the mean of their filled 4-neighbours, repeated.
// SOC correction (RuleController): u_cmd = u_map + soc_gain * (SOC - SOC_ref)
// when driving, SOC_ref = SOC_0: below SOC_ref less assist, more charging.
//
// Lookups clamp to the grid (a speed above the last cell uses the last).
//
// Thread safety: pure functions; the maps are values.
#ifndef HEVSIZE_ENGINE_CONTROL_RULE_EXTRACTION_H_
#define HEVSIZE_ENGINE_CONTROL_RULE_EXTRACTION_H_

#include <string>
#include <string_view>
#include <vector>

#include "engine/common/status.h"
#include "engine/cycle/drive_cycle.h"
#include "engine/dp/dp_solver.h"
#include "engine/powertrain/powertrain.h"

namespace hevsize::engine {

// Equally spaced cells: cell i covers [start + i step, start + (i+1) step).
struct RuleAxis {
  double start = 0;
  double step = 1;  // > 0
  int cells = 1;    // >= 1
  // The cell of x, clamped to [0, cells - 1].
  int Cell(double x) const;
  double Center(int i) const { return start + (i + 0.5) * step; }
};

struct ShiftMap {
  RuleAxis speed_kmh;        // rows
  RuleAxis wheel_torque_nm;  // columns
  std::vector<int> gear;     // rows x columns, row-major, 1-based gears
  std::vector<int> samples;  // DP stages per cell (0: filled from neighbours)
  double hysteresis_kmh = 0;
  int Lookup(double speed_kmh, double wheel_torque_nm) const;
};

struct SplitMap {
  RuleAxis input_power_kw;         // rows
  RuleAxis soc;                    // columns
  std::vector<double> motor_share; // rows x columns, row-major
  std::vector<int> samples;
  double Lookup(double input_power_kw, double soc) const;
};

struct RuleMaps {
  ShiftMap shift;
  SplitMap split;
  double soc_ref = 0;   // SOC_0 of the model
  double soc_gain = 0;  // [share per unit SOC]
  std::vector<std::string> sources;  // the cycles the DP trajectories came from
};

struct RuleExtractionOptions {
  // Speed cell width [km/h]. Range (0, 50]. Default 2.
  double speed_bin_kmh = 2.0;
  // Wheel-torque cells. Range [1, 1000]. Default 16.
  int torque_bins = 16;
  // Input-power cells. Range [1, 1000]. Default 16.
  int power_bins = 16;
  // SOC cell width [-]. Range (0, 0.4]. Default 0.02 (20 cells over [0.4, 0.8]).
  double soc_bin = 0.02;
  // Shift hysteresis h [km/h] (see the header comment). Range [0, 50]. Default 2.
  double hysteresis_kmh = 2.0;
  // SOC correction gain of the split [share per unit SOC]. Range [0, 1000].
  // Default 5: 0.05 below SOC_0 takes 0.25 off the motor's share.
  double soc_gain = 5.0;
};
// OK, or INVALID_ARGUMENT naming the field and its range.
Status ValidateRuleExtractionOptions(const RuleExtractionOptions& o,
                                     std::string_view field_prefix = "RuleExtractionOptions::");

// One DP run to learn from: the cycle the DP drove (DpCycle(pt, cycle)) and
// its optimal result on it.
struct RuleSource {
  const DriveCycle* cycle = nullptr;
  const DpResult* dp = nullptr;
};

// The maps of `pt` from `sources` (at least one, each kOptimal with a
// trajectory of the cycle's stages). INVALID_ARGUMENT for bad options, no
// source, or a source that is not optimal / does not match its cycle (naming
// the cycle).
StatusOr<RuleMaps> ExtractRules(const Powertrain& pt, const std::vector<RuleSource>& sources,
                                const RuleExtractionOptions& o = {});

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_CONTROL_RULE_EXTRACTION_H_
