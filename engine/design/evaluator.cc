// Copyright 2026 The hevsize Authors.
#include "engine/design/evaluator.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>

#include "engine/control/ecms.h"
#include "engine/control/rule_controller.h"
#include "engine/control/rule_extraction.h"
#include "engine/dp/dp_solver.h"
#include "engine/powertrain/achievable_trace.h"
#include "engine/powertrain/battery_wear.h"
#include "engine/powertrain/powertrain.h"

namespace hevsize::engine {

const char* DpOutcomeStatusName(DpOutcome::Status s) {
  switch (s) {
    case DpOutcome::Status::kOptimal: return "OPTIMAL";
    case DpOutcome::Status::kInfeasible: return "INFEASIBLE";
    case DpOutcome::Status::kFailed: return "FAILED";
  }
  return "FAILED";
}

const char* ControllerKindName(ControllerKind k) {
  switch (k) {
    case ControllerKind::kDp: return "dp";
    case ControllerKind::kEcms: return "ecms";
    case ControllerKind::kRules: return "rules";
  }
  return "dp";
}

bool ParseControllerKind(std::string_view name, ControllerKind* out) {
  for (ControllerKind k : {ControllerKind::kDp, ControllerKind::kEcms, ControllerKind::kRules}) {
    if (name == ControllerKindName(k)) {
      *out = k;
      return true;
    }
  }
  return false;
}

void SetCycleWear(const Powertrain& pt, const DpResult& r, CycleFuel* out) {
  out->wear_cost_g = r.wear_cost_g;
  SetCycleWear(pt, r.trajectory, out);
}

void SetCycleWear(const Powertrain& pt, const DpTrajectory& tr, CycleFuel* out) {
  if (!HasBatteryWear(pt.params())) return;
  const BatteryWear w = ComputeBatteryWear(pt.params().wear, tr.battery_current_a,
                                           pt.battery().capacity_ah(), pt.params().time_step_s);
  out->has_wear = true;
  out->battery_damage = w.damage;
  out->battery_damage_per_100km = out->distance_km > 0 ? 100 * w.damage / out->distance_km : 0.0;
  out->peak_c_rate = w.peak_c_rate;
  out->rms_c_rate = w.rms_c_rate;
  out->battery_throughput_ah = w.throughput_ah;
  out->equivalent_full_cycles = w.equivalent_full_cycles;
}

void SetOutcomeWear(const std::vector<WeightedCycle>& cycles, DpOutcome* out) {
  double weight_sum = 0;
  for (const WeightedCycle& c : cycles) weight_sum += c.weight;
  out->has_wear = !out->cycles.empty();
  for (size_t i = 0; i < out->cycles.size() && i < cycles.size(); ++i) {
    const CycleFuel& f = out->cycles[i];
    const double share = cycles[i].weight / weight_sum;
    out->has_wear = out->has_wear && f.has_wear;
    out->battery_damage_per_100km += share * f.battery_damage_per_100km;
    out->peak_c_rate = std::max(out->peak_c_rate, f.peak_c_rate);
    out->rms_c_rate += share * f.rms_c_rate;
    out->wear_cost_g += share * f.wear_cost_g;
  }
  if (!out->has_wear) {
    out->battery_damage_per_100km = out->peak_c_rate = out->rms_c_rate = 0;
    return;
  }
  out->battery_life_km = out->battery_damage_per_100km > 0 ? 100 / out->battery_damage_per_100km : 0.0;
}

namespace {

// Adds one cycle's figures to the outcome's weighted means (share = its
// normalized weight).
void AddCycle(double share, const CycleFuel& f, DpOutcome* out) {
  out->objective += share * f.l_per_100km;
  out->fuel_g += share * f.fuel_g;
  out->grid_error_estimate_g += share * f.grid_error_estimate_g;
  if (f.fuel_g > 0) out->objective_error_estimate += share * f.l_per_100km * f.grid_error_estimate_g / f.fuel_g;
}

// A cycle driven by a causal controller (the header comment).
struct ControllerCycle {
  DriveCycle trace;         // what the DP (and the controller) drives
  AchievableTrace achievable;
  DpResult dp;              // kRules: the DP on `trace`
};

// The controller's CycleFuel of each cycle into out->cycles, or the outcome
// kInfeasible with the message.
void RunController(const Powertrain& pt, const std::vector<WeightedCycle>& cycles, const DpOptions& dp,
                   ControllerKind controller, const std::vector<ControllerCycle>& runs, DpOutcome* out) {
  auto infeasible = [&](const std::string& message) {
    out->status = DpOutcome::Status::kInfeasible;
    out->message = message;
    out->cycles.clear();
  };
  RuleMaps maps;
  if (controller == ControllerKind::kRules) {
    std::vector<RuleSource> sources;
    for (const ControllerCycle& r : runs) sources.push_back({&r.trace, &r.dp});
    StatusOr<RuleMaps> m = ExtractRules(pt, sources);
    if (!m.ok()) return infeasible("rules: " + m.status().message());
    maps = *std::move(m);
  }
  EcmsOptions ecms;
  ecms.torque_controls = dp.torque_controls;
  ecms.shift_penalty_g = dp.shift_penalty_g;
  for (size_t i = 0; i < runs.size(); ++i) {
    const ControllerCycle& run = runs[i];
    const ControlResult r = controller == ControllerKind::kEcms ? TuneEcms(pt, run.trace, ecms)
                                                                : RunRules(pt, run.trace, maps, dp.torque_controls);
    if (r.status != ControlStatus::kOk) {
      return infeasible(cycles[i].cycle.name + ": " + ControllerKindName(controller) + ": " + r.message);
    }
    CycleFuel f{cycles[i].cycle.name, r.corrected_fuel_g, r.l_per_100km, r.distance_km, r.shifts, r.final_soc,
                run.achievable.distance_shortfall_percent, run.achievable.max_speed_deficit_kmh,
                run.achievable.full_power_s};
    SetCycleWear(pt, r.trajectory, &f);
    out->cycles.push_back(f);
  }
}

DpOutcome Evaluate(const ModelParameters& params, const std::vector<WeightedCycle>& cycles, DpSolver& solver,
                   const DesignVariables& design, ControllerKind controller,
                   const CancellationToken* cancel = nullptr) {
  const auto t0 = std::chrono::steady_clock::now();
  DpOutcome out;
  auto pt = Powertrain::Create(params, design);
  if (!pt.ok()) {
    out.status = DpOutcome::Status::kFailed;
    out.message = pt.status().message();
    return out;
  }
  double weight_sum = 0;
  for (const WeightedCycle& c : cycles) weight_sum += c.weight;
  out.status = DpOutcome::Status::kOptimal;
  const bool exact_following = IsPaper2012(params);
  std::vector<ControllerCycle> runs;
  for (const WeightedCycle& c : cycles) {
    AchievableTrace trace;
    if (!exact_following) {
      trace = ComputeAchievableTrace(*pt, c.cycle);
      if (trace.cannot_move) {
        out.status = DpOutcome::Status::kInfeasible;
        out.message = c.cycle.name + ": " + trace.cannot_move->message;
        out.cycles.clear();
        break;
      }
    }
    if (controller != ControllerKind::kDp) {
      runs.push_back({exact_following ? c.cycle : AchievedCycle(c.cycle, trace), trace, {}});
      if (controller == ControllerKind::kEcms) continue;
    }
    const DpResult r = controller == ControllerKind::kRules ? solver.Solve(*pt, runs.back().trace, cancel)
                       : exact_following                    ? solver.Solve(*pt, c.cycle, cancel)
                                                            : solver.Solve(*pt, AchievedCycle(c.cycle, trace), cancel);
    if (r.termination != DpTermination::kOptimal) {
      out.status = r.termination == DpTermination::kInfeasible ? DpOutcome::Status::kInfeasible
                                                               : DpOutcome::Status::kFailed;
      out.message = c.cycle.name + ": " + r.message;
      out.cycles.clear();
      break;
    }
    if (controller == ControllerKind::kRules) {
      runs.back().dp = r;
      continue;
    }
    out.cycles.push_back({c.cycle.name, r.fuel_g, r.l_per_100km, r.distance_km, r.shifts, r.final_soc,
                          trace.distance_shortfall_percent, trace.max_speed_deficit_kmh, trace.full_power_s,
                          r.grid_error_estimate_g, r.soc_step});
    SetCycleWear(*pt, r, &out.cycles.back());
  }
  if (out.status == DpOutcome::Status::kOptimal && controller != ControllerKind::kDp) {
    RunController(*pt, cycles, solver.options(), controller, runs, &out);
  }
  if (out.status == DpOutcome::Status::kOptimal) {
    for (size_t i = 0; i < out.cycles.size(); ++i) AddCycle(cycles[i].weight / weight_sum, out.cycles[i], &out);
    SetOutcomeWear(cycles, &out);
  }
  out.compute_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace

DpOutcome EvaluateDesignDp(const ModelParameters& params, const std::vector<WeightedCycle>& cycles,
                           const DpOptions& dp_options, const DesignVariables& design,
                           const CancellationToken* cancel, ControllerKind controller) {
  DpSolver solver(dp_options);
  return Evaluate(params, cycles, solver, design, controller, cancel);
}

BatchEvaluator MakeLocalEvaluator(const ModelParameters& params, std::vector<WeightedCycle> cycles,
                                  const DpOptions& dp_options, int threads, ControllerKind controller) {
  struct State {
    ModelParameters params;
    std::vector<WeightedCycle> cycles;
    DpOptions options;
    int threads;
    ControllerKind controller;
  };
  auto state =
      std::make_shared<State>(State{params, std::move(cycles), dp_options, std::max(1, threads), controller});
  return [state](const std::vector<DesignVariables>& designs) {
    std::vector<DpOutcome> out(designs.size());
    if (designs.empty()) return out;
    const int workers = std::min<int>(state->threads, static_cast<int>(designs.size()));
    DpOptions options = state->options;
    options.threads = std::max(1, state->threads / workers);
    std::atomic<size_t> next{0};
    auto work = [&] {
      DpSolver solver(options);
      for (size_t i = next.fetch_add(1); i < designs.size(); i = next.fetch_add(1)) {
        out[i] = Evaluate(state->params, state->cycles, solver, designs[i], state->controller);
      }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < workers; ++t) pool.emplace_back(work);
    work();
    for (std::thread& t : pool) t.join();
    return out;
  };
}

}  // namespace hevsize::engine
