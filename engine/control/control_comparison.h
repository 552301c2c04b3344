// Copyright 2026 The hevsize Authors.
//
// The causal controllers measured against the DP bound for one design:
// tuned on one set of cycles, evaluated on another (the same or cycles the
// controllers never saw; docs/design/control.md#tuned-on-a-run-on-b).
//
//   For every tuning cycle A:  the DP on DpCycle(pt, A) (its trajectory and
//                              its costate); ECMS tuned on it (TuneEcms).
//   s0 = the tuned s0 of the tuning cycles, weighted by their stage counts
//   (one cycle: its own); the rules are extracted from the DP trajectories
//   of all tuning cycles together (ExtractRules).
//   For every evaluation cycle B: the DP on DpCycle(pt, B), ECMS with that
//   s0 unchanged (RunEcms) and the rules unchanged (RunRules), on the same
//   trace; gap = 100 (corrected_fuel_g - dp.fuel_g) / dp.fuel_g [%].
//
// The DP's own fuel is not corrected (its SOC_N >= SOC_0 is the DP's
// terminal constraint; the span refinement puts it within a small fraction
// of a grid cell of SOC_0).
//
// Thread safety: a pure function; concurrent calls are safe.
#ifndef HEVSIZE_ENGINE_CONTROL_CONTROL_COMPARISON_H_
#define HEVSIZE_ENGINE_CONTROL_CONTROL_COMPARISON_H_

#include <string>
#include <vector>

#include "engine/common/status.h"
#include "engine/control/causal_run.h"
#include "engine/control/ecms.h"
#include "engine/control/rule_extraction.h"
#include "engine/cycle/drive_cycle.h"
#include "engine/dp/dp_options.h"
#include "engine/dp/dp_solver.h"
#include "engine/powertrain/powertrain.h"

namespace hevsize::engine {

struct ControlComparisonOptions {
  DpOptions dp;                  // the bound (and the rules' source); DpOptions' defaults
  EcmsOptions ecms;              // torque_controls / shift_penalty_g are set from dp
  RuleExtractionOptions rules;
  bool run_ecms = true;
  bool run_rules = true;
};
// OK or INVALID_ARGUMENT naming the field (of dp, ecms or rules) at fault.
Status ValidateControlComparisonOptions(const ControlComparisonOptions& o);

struct CycleComparison {
  std::string cycle;             // the evaluation cycle's name
  DpResult dp;
  ControlResult ecms;            // set when run_ecms
  ControlResult rules;           // set when run_rules
  double ecms_gap_percent = 0;   // of ecms.corrected_fuel_g against dp.fuel_g
  double rules_gap_percent = 0;
};

struct ControlComparison {
  std::vector<std::string> tune_cycles;
  std::vector<ControlResult> tuning;  // ECMS tuned on each tuning cycle (run_ecms)
  std::vector<DpResult> tune_dp;      // the DP on each tuning cycle
  double s0 = 0;                      // the s0 run on the evaluation cycles
  double dp_costate_s = 0;            // the tuning's start on the first tuning cycle
  RuleMaps rules;                     // run_rules
  std::vector<CycleComparison> cycles;
};

// INVALID_ARGUMENT for bad options or no cycle; FAILED_PRECONDITION naming
// the cycle when the DP is not optimal on a tuning or evaluation cycle, when
// the ECMS tuning fails on a tuning cycle (its message) or when the rules
// cannot be extracted. A controller that is infeasible on an evaluation
// cycle is a value (its ControlResult), not an error.
StatusOr<ControlComparison> CompareControllers(const Powertrain& pt, const std::vector<DriveCycle>& tune_cycles,
                                               const std::vector<DriveCycle>& eval_cycles,
                                               const ControlComparisonOptions& o = {});

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_CONTROL_CONTROL_COMPARISON_H_
