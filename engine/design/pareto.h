// Copyright 2026 The hevsize Authors.
//
// The fuel-cost Pareto front of a sizing study by the epsilon-constraint
// method (model spec sections 9 and 11; docs/how-to/pareto-front.md):
//
//   1. the fuel optimum: the ordinary study (RunStudyWith, objective fuel:
//      baseline, optimal Latin hypercube, SLSQP); its retail cost is C_max;
//   2. the cheapest feasible design: minimize the analytic retail cost subject
//      to the cheap performance constraints (no DP; SLSQP through the NLopt
//      seam with the exact RetailCostGradient and the constraints' central-
//      difference Jacobian), started from the fuel optimum; its cost is C_min
//      (its fuel is then computed by one DP run);
//   3. for eps_k = C_min + k (C_max - C_min) / (N - 1), k = 0 ... N-2 in
//      increasing order: minimize fuel subject to the performance constraints
//      and (retail - eps_k) / eps_k <= 0 (exact gradient), SLSQP with the
//      study's finite-difference gradient of the DP fuel, warm-started from
//      the point of eps_{k-1} (the cheapest design for k = 0). The point of
//      eps_k is the feasible design of least fuel among EVERY design
//      evaluated so far (the study's included) whose retail cost is
//      <= eps_k (1 + 1e-9); eps_{N-1} = C_max gets no run of its own (the
//      study's optimum, or a design of less fuel that a sweep run found; the
//      DP objective is noisy at its grid scale, so a constrained run can end
//      below the study's optimum);
//   4. points with no feasible design, and points dominated by another (no
//      more fuel and no more cost, one strictly less) or equal to an earlier
//      one, are dropped; the front is sorted by cost; front points closer
//      than the front's resolution in both objectives (ParetoWithinResolution) are
//      merged into the one of less fuel; the epsilon bounds whose run
//      stalled or found no feasible design are listed as gaps of the front
//      (ParetoGap); the point of least TCO (TcoUsd with the spec's
//      CostParameters) is marked (docs/how-to/pareto-front.md#merged-points-and-gaps).
//
// All DP evaluations go through ONE BatchEvaluator and one memo (seeded with
// the study's records), so a design asked twice is computed once, and a
// caching evaluator answers repeats across runs (counted as cache hits).
//
// Determinism: the same spec, options, model and cycles give a bit-identical
// front for any evaluator that is a pure function of the design.
//
// Thread safety: RunPareto runs on the calling thread (the evaluator may use
// more).
#ifndef HEVSIZE_ENGINE_DESIGN_PARETO_H_
#define HEVSIZE_ENGINE_DESIGN_PARETO_H_

#include <string>
#include <vector>

#include "engine/common/cancellation.h"
#include "engine/common/status.h"
#include "engine/cycle/drive_cycle.h"
#include "engine/design/cost_model.h"
#include "engine/design/evaluator.h"
#include "engine/design/study.h"
#include "engine/design/study_spec.h"

namespace hevsize::engine {

// ParetoOptions and ValidateParetoOptions: engine/design/study_spec.h (a
// study spec of kind kPareto carries them).

// The front's resolution: two front points are one design for the user when
// both |retail_a - retail_b| <= max(kParetoCostResolutionUsd,
// kParetoCostResolutionRelative * max(retail_a, retail_b)) and
// |fuel_a - fuel_b| <= max(kParetoFuelResolutionL100km, the larger of their
// DP grid error estimates in L/100 km (ParetoPoint::objective_error_estimate;
// the Richardson term only with DpOptions::error_estimate)). An epsilon run
// "improves" on its start only when it lowers the fuel by more than
// kParetoFuelResolutionL100km (the floor alone: the grid estimates, often
// several times the true error, would call real progress a stall).
inline constexpr double kParetoCostResolutionUsd = 1.0;          // [$]
inline constexpr double kParetoCostResolutionRelative = 1e-4;    // 0.01 % of the retail cost
inline constexpr double kParetoFuelResolutionL100km = 1e-3;      // [L/100 km]

// What became of a sweep point, the first that applies:
//   kInfeasible  no feasible design within the point's bound;
//   kStalled     its epsilon run did not lower the fuel of its (feasible) start
//                by more than kParetoFuelResolutionL100km (SLSQP stalled,
//                ended at its start, found no feasible improvement or ran out
//                of iterations);
//   kMerged      on the front, merged into a point of less fuel within the
//                resolution (ParetoWithinResolution);
//   kDominated   dropped as dominated or equal to another point;
//   kOk          a point of the front.
// The two ends (cheapest, fuel_optimum) and the last sweep point (eps = C_max,
// no run of its own) are never kStalled.
enum class ParetoRunOutcome { kOk, kStalled, kInfeasible, kMerged, kDominated };
const char* ParetoRunOutcomeName(ParetoRunOutcome o);  // "ok", "stalled", "infeasible", "merged", "dominated"

struct ParetoPoint {
  double epsilon_usd = 0;          // the cost bound of this point's run [$]
  DesignVariables design;
  bool feasible = false;           // a feasible design was found (always true on the front)
  double l_per_100km = 0;          // weighted L/100 km
  double fuel_g = 0;               // weighted fuel [g]
  ComponentCost cost;              // cost.retail_usd is the front's cost axis [$]
  double retail_cost_usd = 0;      // = cost.retail_usd
  double fuel_cost_usd = 0;        // discounted lifetime fuel cost [$]
  double tco_usd = 0;              // retail_cost_usd + fuel_cost_usd + replacement.net_usd [$]
  // The DP outcome's battery wear and the pack replacements it implies
  // (hevsize-2027; has_replacement false otherwise): pack life, damage.
  double battery_life_km = 0;
  double battery_damage_per_100km = 0;
  bool has_replacement = false;
  PackReplacement replacement;
  bool tco_optimal = false;        // the least TCO of the front
  // Binding at the design: "retail_cost <= eps", the study constraints (doh,
  // top_speed_mph, accel_0_50mph_s, grade_6mph_percent, cycle) and the free
  // variables at a bound ("bat_ah = upper").
  std::vector<std::string> binding;
  DesignVariables start;           // where this point's run started (the previous point; the cheapest for the first)
  std::string run_message;         // the SLSQP outcome of this point's run
  int run_evaluations = 0;         // new records of this point's run
  double objective_error_estimate = 0;  // the DP's grid error estimate of l_per_100km [L/100 km] (>= 0)
  ParetoRunOutcome run_outcome = ParetoRunOutcome::kOk;
  // Why, when not kOk: "fuel 20.1234 -> 20.1230 L/100 km from its start, not
  // more than the resolution 0.001; NLopt ...", "merged into the point of eps
  // 27000 $ (0.09 $ and 0.0004 L/100 km apart)", ...
  std::string outcome_detail;
};

// A stretch of the front's cost axis that the sweep did not explore: the
// epsilon bounds in it stalled or found no feasible design, so the front
// between the two front points around them is unknown (a better design may
// exist there). from_usd: the retail cost of the last front point at or below
// the bounds (the lowest bound when none); to_usd: the next front point's
// (the highest bound when none).
struct ParetoGap {
  double from_usd = 0;              // [$]
  double to_usd = 0;                // [$]
  double epsilon_from_usd = 0;      // the lowest stalled or infeasible bound in it [$]
  double epsilon_to_usd = 0;        // the highest [$]
  int stalled = 0;                  // bounds whose run stalled
  int infeasible = 0;               // bounds without a feasible design
  std::string reason;               // e.g. "2 epsilon runs stalled (eps 27048 ... 28100 $)"
};

struct ParetoCounts {
  int evaluated = 0;          // distinct designs looked at (study + Pareto runs)
  int dp_runs = 0;            // designs sent to the evaluator
  int cache_hits = 0;         // evaluator answers marked cache_hit
  int repeated = 0;           // designs asked again, answered from the memo (the study's own included)
  int performance_infeasible = 0;
  int points_infeasible = 0;  // sweep points without a feasible design
  int points_dominated = 0;   // sweep points dropped as dominated or duplicate
  int points_merged = 0;      // front points merged into a neighbour within the resolution
  int points_stalled = 0;     // sweep points whose epsilon run stalled (on the front or not)
};

struct ParetoResult {
  bool ok = false;                  // false: no feasible fuel optimum (see message)
  // The fuel study or the sweep was cancelled (message "cancelled"; the
  // result holds what was done).
  bool cancelled = false;
  std::string message;
  StudyResult study;                // the fuel-optimum study (step 1)
  ParetoPoint cheapest;             // step 2 (its epsilon_usd is its cost)
  ParetoPoint fuel_optimum;         // the study's optimum (its cost is C_max)
  std::vector<ParetoPoint> sweep;   // every epsilon point, in sweep order
  std::vector<ParetoPoint> front;   // non-dominated feasible points, by increasing cost
  std::vector<ParetoGap> gaps;      // unexplored stretches of the front, by increasing cost
  int tco_index = -1;               // index in `front` of the TCO-optimal point
  ParetoCounts counts;              // study and Pareto runs together
  double wall_s = 0;
};

// `spec` must be valid (ValidateStudySpec) and `options` valid (a bug
// otherwise); spec.objective is ignored (the sweep minimizes fuel). `cycles`
// are the resolved cycles of spec.cycles. `progress` gets the fuel study's
// events, then one kPhase event (phase kOptimizer, message "pareto point
// k/N, retail cost <= eps $") before each sweep point; `cancel` stops
// the study or the sweep at its next callback (message "cancelled", ok false).
ParetoResult RunPareto(const StudySpec& spec, const ParetoOptions& options, const ModelParameters& params,
                       const std::vector<DriveCycle>& cycles, const BatchEvaluator& evaluator,
                       const StudyProgress& progress = nullptr, const CancellationToken* cancel = nullptr);

// The same with any constraint evaluator and cost model (analytic tests).
ParetoResult RunParetoWith(const StudySpec& spec, const ParetoOptions& options, const ConstraintEvaluator& constraints,
                           const StudyCostModel& cost_model, const BatchEvaluator& evaluator,
                           const StudyProgress& progress = nullptr, const CancellationToken* cancel = nullptr);

// Indices of the non-dominated points of (cost, fuel) pairs, by increasing
// cost (ties: increasing fuel, then index). A point is dropped when another
// has cost <= and fuel <= with one strictly less, or is equal to an earlier
// kept point. Non-finite pairs are dropped.
std::vector<int> NonDominated(const std::vector<double>& cost, const std::vector<double>& fuel);

// Whether two feasible points are within the front's resolution in both
// retail cost and fuel (kParetoCostResolutionUsd, ... above).
bool ParetoWithinResolution(const ParetoPoint& a, const ParetoPoint& b);

// Step 4 of RunPareto on result->sweep (whose run_outcome is kOk, kStalled or
// kInfeasible): sets front (NonDominated, then near-duplicates merged into the
// point of less fuel, always the dearer one there), the sweep's kMerged and kDominated
// outcomes, gaps, tco_index and counts.points_{infeasible, dominated, merged,
// stalled}. Public for tests.
void AssembleParetoFront(ParetoResult* result);

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_DESIGN_PARETO_H_
