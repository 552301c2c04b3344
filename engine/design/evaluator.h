// Copyright 2026 The hevsize Authors.
//
// The evaluator seam of a sizing study: the study never calls the DP itself;
// it hands a batch of designs that passed the performance constraints to a
// BatchEvaluator and gets their DP outcomes back, in order. The server plugs
// in an evaluator that answers from its SQLite cache, runs the rest on its
// pool and deduplicates concurrent requests; offline, MakeLocalEvaluator runs
// the batch on a thread pool.
//
// An evaluator must be a pure function of the design (for a given model,
// cycles and DP options): the study's determinism rests on it.
#ifndef HEVSIZE_ENGINE_DESIGN_EVALUATOR_H_
#define HEVSIZE_ENGINE_DESIGN_EVALUATOR_H_

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "engine/common/cancellation.h"
#include "engine/cycle/drive_cycle.h"
#include "engine/dp/dp_options.h"
#include "engine/powertrain/design_variables.h"
#include "engine/powertrain/model_parameters.h"

namespace hevsize::engine {

// A drive cycle of the study's objective with its weight.
struct WeightedCycle {
  DriveCycle cycle;
  double weight = 1.0;  // > 0; weights are normalized by their sum
};

struct CycleFuel {
  std::string cycle;
  double fuel_g = 0;
  double l_per_100km = 0;   // per the distance driven (the achieved one, see below)
  double distance_km = 0;   // the distance driven: the achieved trace's under hevsize-2026
  int shifts = 0;
  double final_soc = 0;
  // The achievable trace the DP ran on (model spec section 12), profiles
  // other than paper-2012 only (zero under paper-2012: exact following).
  double distance_shortfall_percent = 0;  // [%]
  double max_speed_deficit_kmh = 0;       // [km/h]
  double full_power_s = 0;                // [s]
  // DpResult::grid_error_estimate_g of this cycle's solve [g] (>= 0; the
  // full estimate only with DpOptions::error_estimate).
  double grid_error_estimate_g = 0;
  // DpResult::soc_step: the SOC step of the grid the fuel came from, finer
  // than DpOptions::soc_step when the span refinement re-solved this cycle
  // (DpOptions::min_span_cells).
  double soc_step = 0;
};

// The DP outcome of one design over the study's cycles.
struct DpOutcome {
  enum class Status { kOptimal, kInfeasible, kFailed };
  Status status = Status::kFailed;
  std::string message;         // why, when not kOptimal
  double objective = 0;        // weighted mean of L/100 km over the cycles (kOptimal)
  double fuel_g = 0;           // weighted mean of the cycles' fuel [g]
  std::vector<CycleFuel> cycles;
  bool cache_hit = false;      // answered without computing (server cache)
  double compute_s = 0;        // wall time spent computing it
  // Weighted mean of the cycles' grid_error_estimate_g [g] (kOptimal), and
  // the same in the objective's unit, L/100 km (the study compares it with
  // its finite-difference signal).
  double grid_error_estimate_g = 0;
  double objective_error_estimate = 0;
};
const char* DpOutcomeStatusName(DpOutcome::Status s);  // "OPTIMAL", "INFEASIBLE", "FAILED"

// Takes a batch of designs, returns one outcome per design in the same order.
// May evaluate the batch concurrently. Called from one thread at a time.
using BatchEvaluator = std::function<std::vector<DpOutcome>(const std::vector<DesignVariables>& designs)>;

// Runs the DP of every design of a batch on `threads` worker threads (each
// design on all cycles; one DpSolver per worker, reused). When a batch has
// fewer designs than threads, the DP itself gets the spare threads (its
// result does not depend on the thread count).
BatchEvaluator MakeLocalEvaluator(const ModelParameters& params, std::vector<WeightedCycle> cycles,
                                  const DpOptions& dp_options, int threads);

// The DP outcome of one design (used by MakeLocalEvaluator and the server).
// Profiles: under paper-2012 the DP runs on each cycle as given; under the
// other profiles on its achievable trace (AchievedCycle of
// ComputeAchievableTrace, model spec section 12), so fuel per distance uses
// the achieved distance; a design that cannot move the truck on a cycle is
// kInfeasible with "<cycle>: stage k (t = ..., grade ...): the truck cannot
// move: ...". The shortfall bound is not checked here (the performance
// constraints do that before the DP).
// `cancel` (optional) is polled once per DP stage; a cancelled evaluation is
// kFailed with "<cycle>: cancelled during the backward pass".
DpOutcome EvaluateDesignDp(const ModelParameters& params, const std::vector<WeightedCycle>& cycles,
                           const DpOptions& dp_options, const DesignVariables& design,
                           const CancellationToken* cancel = nullptr);

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_DESIGN_EVALUATOR_H_
