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
//
// What a design's fuel is (ControllerKind): the DP's bound (the default), or
// what a causal controller tuned on the study's own cycles burns
// (engine/control/; docs/design/control.md):
//   kEcms   each cycle: TuneEcms on the cycle's DP trace (EcmsOptions'
//           defaults with the DP's torque_controls and shift_penalty_g);
//           the cycle's fuel is the tuned run's corrected_fuel_g.
//   kRules  the DP on every cycle, rules extracted from all of those
//           trajectories together (ExtractRules, RuleExtractionOptions'
//           defaults), then RunRules on each cycle; its corrected_fuel_g.
// A controller that is infeasible on a cycle, an ECMS tuning that is not
// charge-sustaining and a failed extraction make the outcome kInfeasible
// with "<cycle>: <controller>: <message>". The controllers' CycleFuel has
// grid_error_estimate_g = 0, soc_step = 0 and wear_cost_g = 0 (no grid
// noise, no wear price), its wear from the controller's trajectory.
#ifndef HEVSIZE_ENGINE_DESIGN_EVALUATOR_H_
#define HEVSIZE_ENGINE_DESIGN_EVALUATOR_H_

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "engine/common/cancellation.h"
#include "engine/cycle/drive_cycle.h"
#include "engine/dp/dp_solver.h"
#include "engine/dp/dp_options.h"
#include "engine/powertrain/design_variables.h"
#include "engine/powertrain/model_parameters.h"

namespace hevsize::engine {

enum class ControllerKind {
  kDp,     // the DP's optimum (default)
  kEcms,   // adaptive ECMS tuned per cycle (engine/control/ecms.h)
  kRules,  // the rules extracted from the design's DP (engine/control/rule_controller.h)
};
const char* ControllerKindName(ControllerKind k);  // "dp", "ecms", "rules"
// "dp" | "ecms" | "rules" into *out; false for anything else.
bool ParseControllerKind(std::string_view name, ControllerKind* out);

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
  // Battery wear of the DP's trajectory (model spec section 13.1,
  // battery_wear.h), profile hevsize-2027 only (all zero under the others):
  bool has_wear = false;
  double battery_damage = 0;             // d of one pass [-]
  double battery_damage_per_100km = 0;   // 100 * d / distance_km
  double peak_c_rate = 0;                // [1/h]
  double rms_c_rate = 0;                 // [1/h]
  double battery_throughput_ah = 0;      // [Ah] of the pack, one pass
  double equivalent_full_cycles = 0;     // throughput / (2 C_b), one pass
  // DpResult::wear_cost_g: the wear the DP priced [g of fuel] (0 unless
  // DpOptions::pack_wear_g_per_kwh > 0).
  double wear_cost_g = 0;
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
  // Battery wear over the cycles (kOptimal, hevsize-2027; zero otherwise):
  // the weighted mean of the cycles' damage per 100 km, like `objective`, and
  // the pack life it implies, D_life = 100 / battery_damage_per_100km [km]
  // (0 when no cycle wears the pack: an infinite life; see has_wear).
  bool has_wear = false;
  double battery_damage_per_100km = 0;
  double battery_life_km = 0;
  double peak_c_rate = 0;                // the largest over the cycles [1/h]
  double rms_c_rate = 0;                 // weighted mean over the cycles [1/h]
  double wear_cost_g = 0;                // weighted mean of the cycles' wear_cost_g
};
const char* DpOutcomeStatusName(DpOutcome::Status s);  // "OPTIMAL", "INFEASIBLE", "FAILED"

// Sets the wear fields of `out` from the DP trajectory `r` of `pt` on one
// cycle of `distance_km` (has_wear only under hevsize-2027).
void SetCycleWear(const Powertrain& pt, const DpResult& r, CycleFuel* out);
// The same from any trajectory of `pt` (a causal controller's); wear_cost_g
// is left as it is.
void SetCycleWear(const Powertrain& pt, const DpTrajectory& tr, CycleFuel* out);
// Sets the outcome's wear fields from its cycles (weights as `cycles`).
void SetOutcomeWear(const std::vector<WeightedCycle>& cycles, DpOutcome* out);

// Takes a batch of designs, returns one outcome per design in the same order.
// May evaluate the batch concurrently. Called from one thread at a time.
using BatchEvaluator = std::function<std::vector<DpOutcome>(const std::vector<DesignVariables>& designs)>;

// Runs the DP of every design of a batch on `threads` worker threads (each
// design on all cycles; one DpSolver per worker, reused). When a batch has
// fewer designs than threads, the DP itself gets the spare threads (its
// result does not depend on the thread count). `controller` as
// EvaluateDesignDp.
BatchEvaluator MakeLocalEvaluator(const ModelParameters& params, std::vector<WeightedCycle> cycles,
                                  const DpOptions& dp_options, int threads,
                                  ControllerKind controller = ControllerKind::kDp);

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
// `controller` (see the header comment): kDp, the default, is the DP's
// outcome; kEcms / kRules the causal controller's on the same traces.
DpOutcome EvaluateDesignDp(const ModelParameters& params, const std::vector<WeightedCycle>& cycles,
                           const DpOptions& dp_options, const DesignVariables& design,
                           const CancellationToken* cancel = nullptr,
                           ControllerKind controller = ControllerKind::kDp);

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_DESIGN_EVALUATOR_H_
