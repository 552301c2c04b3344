// Copyright 2026 The hevsize Authors.
#include "engine/control/control_comparison.h"

#include <string>
#include <utility>
#include <vector>

#include "engine/control/rule_controller.h"
#include "engine/powertrain/achievable_trace.h"

namespace hevsize::engine {
namespace {

EcmsOptions EcmsOf(const ControlComparisonOptions& o) {
  EcmsOptions e = o.ecms;
  e.torque_controls = o.dp.torque_controls;
  e.shift_penalty_g = o.dp.shift_penalty_g;
  return e;
}

double Gap(double fuel, double bound) { return bound > 0 ? 100.0 * (fuel - bound) / bound : 0.0; }

}  // namespace

Status ValidateControlComparisonOptions(const ControlComparisonOptions& o) {
  HEVSIZE_RETURN_IF_ERROR(ValidateDpOptions(o.dp, "dp."));
  HEVSIZE_RETURN_IF_ERROR(ValidateEcmsOptions(EcmsOf(o), "ecms."));
  return ValidateRuleExtractionOptions(o.rules, "rules.");
}

StatusOr<ControlComparison> CompareControllers(const Powertrain& pt, const std::vector<DriveCycle>& tune_cycles,
                                               const std::vector<DriveCycle>& eval_cycles,
                                               const ControlComparisonOptions& o) {
  HEVSIZE_RETURN_IF_ERROR(ValidateControlComparisonOptions(o));
  if (tune_cycles.empty() || eval_cycles.empty()) {
    return InvalidArgumentError("compare controllers: need at least one tuning and one evaluation cycle");
  }
  const EcmsOptions ecms = EcmsOf(o);
  DpSolver solver(o.dp);
  auto solve = [&](const DriveCycle& trace, const std::string& role) -> StatusOr<DpResult> {
    DpResult r = solver.Solve(pt, trace);
    if (r.termination != DpTermination::kOptimal) {
      return FailedPreconditionError("the DP on " + role + " cycle " + trace.name + " is " +
                                     DpTerminationName(r.termination) + ": " + r.message);
    }
    return r;
  };
  ControlComparison out;
  std::vector<DriveCycle> tune_traces;
  double weighted_s0 = 0, weights = 0;
  for (const DriveCycle& c : tune_cycles) {
    out.tune_cycles.push_back(c.name);
    tune_traces.push_back(DpCycle(pt, c));
    HEVSIZE_ASSIGN_OR_RETURN(DpResult dp, solve(tune_traces.back(), "tuning"));
    out.tune_dp.push_back(std::move(dp));
    if (o.run_ecms) {
      ControlResult t = TuneEcms(pt, tune_traces.back(), ecms);
      if (t.status != ControlStatus::kOk) {
        return FailedPreconditionError("ECMS on tuning cycle " + c.name + ": " + t.message);
      }
      if (out.tuning.empty()) out.dp_costate_s = t.start_s0;
      weighted_s0 += t.s0 * tune_traces.back().num_stages();
      weights += tune_traces.back().num_stages();
      out.tuning.push_back(std::move(t));
    }
  }
  out.s0 = weights > 0 ? weighted_s0 / weights : 0.0;
  if (o.run_rules) {
    std::vector<RuleSource> sources;
    for (size_t i = 0; i < tune_traces.size(); ++i) sources.push_back({&tune_traces[i], &out.tune_dp[i]});
    HEVSIZE_ASSIGN_OR_RETURN(out.rules, ExtractRules(pt, sources, o.rules));
  }
  for (const DriveCycle& c : eval_cycles) {
    CycleComparison cc;
    cc.cycle = c.name;
    const DriveCycle trace = DpCycle(pt, c);
    HEVSIZE_ASSIGN_OR_RETURN(cc.dp, solve(trace, "evaluation"));
    if (o.run_ecms) {
      cc.ecms = RunEcms(pt, trace, ecms, out.s0);
      cc.ecms_gap_percent = Gap(cc.ecms.corrected_fuel_g, cc.dp.fuel_g);
    }
    if (o.run_rules) {
      cc.rules = RunRules(pt, trace, out.rules, o.dp.torque_controls);
      cc.rules_gap_percent = Gap(cc.rules.corrected_fuel_g, cc.dp.fuel_g);
    }
    out.cycles.push_back(std::move(cc));
  }
  return out;
}

}  // namespace hevsize::engine
