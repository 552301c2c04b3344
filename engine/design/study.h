// Copyright 2026 The hevsize Authors.
//
// A deterministic sizing study (paper section 4 and Figure 3; model spec
// section 9): an optimal Latin hypercube over the free design variables,
// feasibility first, the DP for the feasible points through an injected
// BatchEvaluator, then SQP (NLopt LD_SLSQP) from the best feasible DOE point
// with the performance constraints as inequality constraints, and finally the
// analyses: a second-order response surface with its Pareto of standardized
// effects (Figure 5) and the baseline-versus-optimum comparison (Table 3).
//
//   auto evaluator = MakeLocalEvaluator(params, cycles, spec.dp, /*threads=*/2);
//   StudyResult r = RunStudy(spec, params, cycles, evaluator, progress, &token);
//
// Feasibility first: DOH, top speed, 0-50 mph, gradeability and cycle
// followability cost well under a millisecond; a design that fails one is
// recorded with its reasons and never reaches the evaluator. The result counts
// the DP runs this saved.
//
// Objective (StudySpec::objective): kFuel minimizes the weighted
// L/100 km (bit for bit the fuel-only study). kTco minimizes
// TCO(x) = retail(x) + k * L/100km(x), k = d fuel cost / d L/100 km
// (DiscountedLifetimeDistanceKm / 100 * diesel price, 3 161 $ with the
// defaults). NLopt sees TCO / k (fuel-equivalent L/100 km, so penalty and
// tolerances keep their scale); its gradient is the finite-difference
// gradient of the fuel part (penalized objective minus retail) plus the exact
// RetailCostGradient in normalized variables. Every record carries its
// component cost, and its lifetime fuel cost and TCO when feasible.
//
// Optimizer details (all in normalized variables u in [0, 1]^d, x = lo + u*(hi - lo)):
//  * constraints c(u) <= 0, each scaled by its bound:
//      (doh - doh_max)/doh_max, (v_min - v_top)/v_min, (t_accel - t_max)/t_max
//      (an unreachable speed counts as 3*t_max), (g_min - grade)/max(|g_min|, 1 %),
//      and the cycles' largest wheel-force deficit / 10 kN;
//    their Jacobian by central differences of these cheap functions (step 1e-4;
//    engine/design/study_gradient.h);
//  * the objective's gradient by central differences of the DP fuel with step
//    spec.fd_step, all 2d points of one gradient in one evaluator batch; where
//    the point on one side violates a performance constraint (and so gets no
//    DP), the one-sided difference from the other side is used
//    (study_gradient.h);
//  * an objective asked at a point that violates a constraint (SLSQP's line
//    search may step there) is f_ref + penalty * (sum of positive scaled
//    violations), f_ref = the best feasible objective so far;
//  * BOBYQA has no constraints: it minimizes that penalized objective.
//  * the point NLopt returns is evaluated again and checked against every
//    constraint; the reported optimum is the best feasible design evaluated
//    (never worse than the best DOE point).
//
// The answer is never worse than what the truck has: the baseline is a
// candidate for the optimum (when it lies in the study's space: every free
// variable inside its bounds, every fixed one at its value), and a study in
// which no design evaluated beats it ends kNoImprovement with the baseline as
// its optimum (the message keeps the optimizer's own outcome).
//
// Multi-start (StudySpec::starts, default 4; docs/design/study.md#multi-start):
// the starts are the best feasible designs among the DOE points and the
// baseline, taken in order of the objective and skipping any within an RMS
// distance of 0.1 (normalized variables) of one already taken; fewer when
// there are not enough (a warning says so). Each start runs its own NLopt
// run, all of them in lock step: each round every unfinished start asks for
// its next batch (a gradient stencil, a line-search point, its final check)
// and one evaluator call answers all of them, so a remote or parallel
// evaluator sees batches K times larger. Each NLopt run lives on a thread of
// its own, but the threads take turns: one runs at a time, the evaluator and
// the progress callback are only called on the calling thread, and the
// result stays deterministic. The budget (max_evaluations) is shared;
// max_iterations bounds each start. StudyResult::starts lists every start's
// end point; the study ends as the start whose end is the optimum.
//
// The near-optimal set (StudyResult::near_optimal): every feasible design
// evaluated whose minimized figure is within max(grid error of the optimum,
// StudySpec::near_optimal_percent % of it) of the optimum; each free
// variable's range over it; its sensitivity at the optimum from a central
// stencil of step fd_step (phase final-check; up to 2d DP runs within
// max_evaluations, mostly answered by the study's memo; not for a DOE-only
// study or when the budget is spent: unknown then), flagged zero (the objective does not
// depend on it: its value is arbitrary) or below the grid error; and the
// recommended design, the member with the least retail cost.
//
// Determinism: the same spec, model and cycles give a bit-identical
// evaluation sequence and optimum for any evaluator that is a pure function
// of the design (thread counts do not matter). This is what lets the server
// restart a study and have its cache answer every finished point.
//
// Thread safety: RunStudy runs on the calling thread (the evaluator may use
// more); the evaluator and the progress callback are called on that thread.
// The constraint evaluator and the cost model are also called from the
// starts' threads, one thread at a time (never concurrently).
#ifndef HEVSIZE_ENGINE_DESIGN_STUDY_H_
#define HEVSIZE_ENGINE_DESIGN_STUDY_H_

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "engine/common/cancellation.h"
#include "engine/cycle/drive_cycle.h"
#include "engine/design/cost_model.h"
#include "engine/design/evaluator.h"
#include "engine/design/response_surface.h"
#include "engine/design/study_spec.h"
#include "engine/design/study_termination.h"
#include "engine/powertrain/performance.h"

namespace hevsize::engine {

enum class StudyPhase { kBaseline, kDoe, kOptimizer, kFinalCheck };
const char* StudyPhaseName(StudyPhase p);  // "baseline", "doe", "optimizer", "final-check"

// StudyTermination and StudyTerminationName: engine/design/study_termination.h.

// The five scaled constraint values of a design (<= 0 holds), in the order
// doh, top_speed_mph, accel_0_50mph_s, grade_6mph_percent, cycle.
inline constexpr int kNumStudyConstraints = 5;

// The cheap half of an evaluation: the constraints of one design.
struct ConstraintEvaluation {
  bool ok = false;                                      // every constraint holds
  std::array<double, kNumStudyConstraints> scaled{};    // <= 0 holds (see above)
  std::vector<ConstraintCheck> checks;                  // unscaled, for reports
  std::string violations;                               // "; "-joined, empty when ok
};
// Must be a pure, cheap function of the design (called many times for the
// constraint Jacobian). Tests inject analytic ones.
using ConstraintEvaluator = std::function<ConstraintEvaluation(const DesignVariables&)>;

// The truck's performance constraints (model spec section 7) with `params`'
// bounds, on every cycle (followability of the worst cycle).
ConstraintEvaluator MakePerformanceConstraints(const ModelParameters& params, std::vector<DriveCycle> cycles);

// The component cost of a design and the exact gradient of its retail cost
// with respect to the 8 scaled design variables (DesignVariableInfos order)
// [$ per unit]. Pure functions of the design; tests inject analytic ones.
struct StudyCostModel {
  std::function<ComponentCost(const DesignVariables&)> cost;
  std::function<std::array<double, kNumDesignVariables>(const DesignVariables&)> retail_gradient;
};
// ComputeComponentCost(p, model, d) and RetailCostGradient(p, model, d).
// Preconditions: `p` passes ValidateCostParameters, `model` is valid.
StudyCostModel MakeStudyCostModel(const CostParameters& p, const ModelParameters& model);

// d lifetime fuel cost / d L/100 km [$ per L/100 km]:
// DiscountedLifetimeDistanceKm(p) / 100 * p.diesel_usd_per_l (3 161.14 $ with
// the defaults). LifetimeFuelCostUsd(p, l) = this * l up to rounding.
double FuelCostPerLPer100Km(const CostParameters& p);

struct EvaluationRecord {
  int index = 0;                 // position in StudyResult::evaluations
  StudyPhase phase = StudyPhase::kDoe;
  int iteration = 0;             // optimizer step (0 outside the optimizer)
  bool line_search = false;      // an objective-only call of the optimizer
  bool gradient_point = false;   // a finite-difference point
  DesignVariables design;
  bool performance_ok = false;
  std::array<double, kNumStudyConstraints> constraints{};  // scaled, <= 0 holds
  std::vector<ConstraintCheck> checks;   // unscaled, with bounds (cycle = worst cycle)
  std::string violations;               // "; "-joined, empty when ok
  bool dp_run = false;                   // reached the evaluator
  DpOutcome dp;
  bool feasible = false;                 // performance_ok && dp optimal
  double objective = 0;                  // weighted L/100 km when feasible
  ComponentCost cost;                    // component and retail cost [$] (every record)
  double fuel_cost_usd = 0;              // discounted lifetime fuel cost [$] when feasible
  double tco_usd = 0;                    // cost.retail_usd + fuel_cost_usd + replacement.net_usd [$] when feasible
  // Pack replacements (model spec 13.2) when feasible under hevsize-2027
  // (has_replacement: the DP outcome has wear); empty otherwise.
  bool has_replacement = false;
  PackReplacement replacement;
  double minimized = 0;                  // the study's objective when feasible: objective
                                         // (fuel) or tco_usd (tco)
  int start = 0;                         // the optimizer start (1-based) that asked for it;
                                         // 0: the baseline, the DOE or the near-optimal analysis
};

struct IterationRecord {
  int iteration = 0;
  double objective = 0;          // the minimized figure at the optimizer's point of this step
                                 // (penalized if infeasible): L/100 km (fuel) or $ (tco)
  double best_objective = 0;     // best feasible minimized figure so far
  double max_violation = 0;      // of the step's point (scaled)
  DesignVariables design;
  int evaluations = 0;           // records so far
  int start = 1;                 // the optimizer start (1-based) of this step
};

struct DesignSummary {
  bool available = false;        // false: there is no such design (no feasible point)
  DesignVariables design;
  bool feasible = false;
  double objective = 0;          // weighted L/100 km
  double fuel_g = 0;             // weighted fuel [g]
  ComponentCost cost;            // component and retail cost [$]
  double fuel_cost_usd = 0;      // lifetime fuel cost [$] when feasible
  double tco_usd = 0;            // TCO [$] when feasible (replacements included)
  bool has_replacement = false;  // EvaluationRecord's
  PackReplacement replacement;
  double minimized = 0;          // L/100 km (fuel) or TCO [$] (tco) when feasible
  std::vector<ConstraintCheck> checks;
  DpOutcome dp;
  std::string violations;
};

// One optimizer start of the multi-start (StudySpec::starts).
struct StudyStart {
  int start = 1;                 // 1-based
  int start_record = -1;         // the record it started from (the baseline's or a DOE point's)
  DesignVariables start_design;
  DesignSummary end;             // the best feasible design of its run (its start point when no
                                 // step beat it)
  int end_record = -1;
  StudyTermination termination = StudyTermination::kOptimizerFailed;  // of its NLopt run
  std::string message;           // NLopt's, and the final check's verdict
  int iterations = 0;            // its optimizer steps
  int evaluations = 0;           // new designs its run asked for
  bool best = false;             // the study's answer is this start's end point
};

// A free variable over the near-optimal set.
struct NearOptimalVariable {
  std::string name;
  double lower = 0, upper = 0;              // its range over the set (scaled, as the design)
  double bound_lower = 0, bound_upper = 0;  // the study's bounds
  double optimum = 0, recommended = 0;      // its value in the answer and in the recommended design
  // Sensitivity of the minimized figure at the answer: the largest change
  // max(|f(x+h) - f(x)|, |f(x-h) - f(x)|) over one step h = fd_step of the
  // normalized variable (the feasible sides only; a side clipped at a bound
  // is the answer itself and is left out), in the objective's unit.
  bool sensitivity_known = false;           // false: both sides infeasible, or not evaluated
  double sensitivity = 0;
  // The objective does not depend on it there: both sides give the same figure
  // (within 1e-9 relative). Its value in the answer is arbitrary.
  bool zero_sensitivity = false;
  // Its effect is below the answer's grid error estimate: the DP does not pin it down.
  bool below_grid_error = false;
};

// The designs as good as the answer within what the model can tell apart.
struct NearOptimalSet {
  bool available = false;        // false: no feasible design
  double delta_percent = 0;      // StudySpec::near_optimal_percent
  double grid_error = 0;         // the answer's grid error estimate, in the objective's unit
  double tolerance = 0;          // max(grid_error, delta_percent % of |best|)
  double threshold = 0;          // best + tolerance: members have minimized <= threshold
  std::vector<int> members;      // record indices (searched feasible designs), by increasing minimized
  std::vector<NearOptimalVariable> variables;  // the free variables, in free-variable order
  int recommended_record = -1;   // the member with the least retail cost (ties: least minimized)
  DesignSummary recommended;
};

struct StudyCounts {
  int evaluated = 0;             // records (designs looked at)
  int performance_infeasible = 0;
  int dp_infeasible = 0;
  int failed = 0;
  int cache_hits = 0;            // evaluator answers marked cache_hit
  int dp_runs = 0;               // designs sent to the evaluator
  int dp_runs_saved = 0;         // designs that never reached it (performance-infeasible)
  int repeated = 0;              // designs asked again and answered from the study's own memo
};

struct StudyEvent {
  enum class Type { kPhase, kEvaluation, kIteration, kFinished };
  Type type = Type::kPhase;
  StudyPhase phase = StudyPhase::kBaseline;
  int iteration = 0;
  int evaluations_done = 0;
  int evaluations_planned = 0;   // an upper bound during the optimizer; = evaluations_done in kFinished
  double best_objective = 0;     // L/100 km of the best design; 0 until a feasible point exists
  bool has_best = false;
  const EvaluationRecord* evaluation = nullptr;  // kEvaluation
  std::string message;
};
using StudyProgress = std::function<void(const StudyEvent&)>;

struct StudyResult {
  StudyTermination termination = StudyTermination::kOptimizerFailed;
  std::string message;
  StudyObjective objective = StudyObjective::kFuel;  // the spec's: what `minimized` is
  std::vector<std::string> free_variables;
  DesignSummary baseline;
  DesignSummary best_doe;
  DesignSummary optimum;            // the best feasible design evaluated (least `minimized`)
  double improvement_percent = 0;   // 100*(baseline - optimum)/baseline, of `minimized`
  std::vector<EvaluationRecord> evaluations;
  std::vector<IterationRecord> iterations;
  StudyCounts counts;
  double wall_s = 0;
  std::optional<ResponseSurface> surface;  // over the feasible points
  std::string surface_message;             // why there is none
  // Warnings of the run, e.g. a gradient whose finite differences are below
  // the DP's grid error estimate (also the message of that iteration's
  // kIteration event; docs/design/study.md#finite-difference-step).
  std::vector<std::string> warnings;
  // Every optimizer start's run and end point (multi-start), in start order.
  std::vector<StudyStart> starts;
  NearOptimalSet near_optimal;
};

// `cycles` are the resolved cycles of spec.cycles, in order (same size).
// The spec must be valid (ValidateStudySpec; a bug otherwise). Uses
// MakePerformanceConstraints(params with spec's bounds, cycles).
StudyResult RunStudy(const StudySpec& spec, const ModelParameters& params, const std::vector<DriveCycle>& cycles,
                     const BatchEvaluator& evaluator, const StudyProgress& progress = nullptr,
                     const CancellationToken* cancel = nullptr);

// The same driver with any constraint evaluator (analytic test problems);
// the cost model is MakeStudyCostModel(spec.cost, PaperModel()).
StudyResult RunStudyWith(const StudySpec& spec, const ConstraintEvaluator& constraints,
                         const BatchEvaluator& evaluator, const StudyProgress& progress = nullptr,
                         const CancellationToken* cancel = nullptr);
// ... and with any cost model.
StudyResult RunStudyWith(const StudySpec& spec, const ConstraintEvaluator& constraints,
                         const StudyCostModel& cost_model, const BatchEvaluator& evaluator,
                         const StudyProgress& progress = nullptr, const CancellationToken* cancel = nullptr);

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_DESIGN_STUDY_H_
