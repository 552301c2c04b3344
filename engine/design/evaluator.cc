// Copyright 2026 The hevsize Authors.
#include "engine/design/evaluator.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>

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

void SetCycleWear(const Powertrain& pt, const DpResult& r, CycleFuel* out) {
  out->wear_cost_g = r.wear_cost_g;
  if (!HasBatteryWear(pt.params())) return;
  const BatteryWear w = ComputeBatteryWear(pt.params().wear, r.trajectory.battery_current_a,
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

DpOutcome Evaluate(const ModelParameters& params, const std::vector<WeightedCycle>& cycles, DpSolver& solver,
                   const DesignVariables& design, const CancellationToken* cancel = nullptr) {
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
    const DpResult r = exact_following ? solver.Solve(*pt, c.cycle, cancel)
                                       : solver.Solve(*pt, AchievedCycle(c.cycle, trace), cancel);
    if (r.termination != DpTermination::kOptimal) {
      out.status = r.termination == DpTermination::kInfeasible ? DpOutcome::Status::kInfeasible
                                                               : DpOutcome::Status::kFailed;
      out.message = c.cycle.name + ": " + r.message;
      out.cycles.clear();
      break;
    }
    out.cycles.push_back({c.cycle.name, r.fuel_g, r.l_per_100km, r.distance_km, r.shifts, r.final_soc,
                          trace.distance_shortfall_percent, trace.max_speed_deficit_kmh, trace.full_power_s,
                          r.grid_error_estimate_g, r.soc_step});
    SetCycleWear(*pt, r, &out.cycles.back());
    out.objective += c.weight / weight_sum * r.l_per_100km;
    out.fuel_g += c.weight / weight_sum * r.fuel_g;
    out.grid_error_estimate_g += c.weight / weight_sum * r.grid_error_estimate_g;
    if (r.fuel_g > 0) {
      out.objective_error_estimate += c.weight / weight_sum * r.l_per_100km * r.grid_error_estimate_g / r.fuel_g;
    }
  }
  if (out.status == DpOutcome::Status::kOptimal) SetOutcomeWear(cycles, &out);
  if (out.status != DpOutcome::Status::kOptimal) {
    out.objective = 0;
    out.fuel_g = 0;
    out.grid_error_estimate_g = 0;
    out.objective_error_estimate = 0;
  }
  out.compute_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace

DpOutcome EvaluateDesignDp(const ModelParameters& params, const std::vector<WeightedCycle>& cycles,
                           const DpOptions& dp_options, const DesignVariables& design,
                           const CancellationToken* cancel) {
  DpSolver solver(dp_options);
  return Evaluate(params, cycles, solver, design, cancel);
}

BatchEvaluator MakeLocalEvaluator(const ModelParameters& params, std::vector<WeightedCycle> cycles,
                                  const DpOptions& dp_options, int threads) {
  struct State {
    ModelParameters params;
    std::vector<WeightedCycle> cycles;
    DpOptions options;
    int threads;
  };
  auto state = std::make_shared<State>(State{params, std::move(cycles), dp_options, std::max(1, threads)});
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
        out[i] = Evaluate(state->params, state->cycles, solver, designs[i]);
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
