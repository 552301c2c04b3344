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
// Determinism: the same spec, model and cycles give a bit-identical
// evaluation sequence and optimum for any evaluator that is a pure function
// of the design (thread counts do not matter). This is what lets the server
// restart a study and have its cache answer every finished point.
//
// Thread safety: RunStudy runs on the calling thread (the evaluator may use
// more); the progress callback is called on that thread.
#ifndef HEVSIZE_ENGINE_DESIGN_STUDY_H_
#define HEVSIZE_ENGINE_DESIGN_STUDY_H_

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "engine/common/cancellation.h"
#include "engine/cycle/drive_cycle.h"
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
};

struct IterationRecord {
  int iteration = 0;
  double objective = 0;          // at the optimizer's point of this step (penalized if infeasible)
  double best_objective = 0;     // best feasible so far
  double max_violation = 0;      // of the step's point (scaled)
  DesignVariables design;
  int evaluations = 0;           // records so far
};

struct DesignSummary {
  bool available = false;        // false: there is no such design (no feasible point)
  DesignVariables design;
  bool feasible = false;
  double objective = 0;          // weighted L/100 km
  double fuel_g = 0;             // weighted fuel [g]
  std::vector<ConstraintCheck> checks;
  DpOutcome dp;
  std::string violations;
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
  int evaluations_planned = 0;   // an upper bound during the optimizer
  double best_objective = 0;     // 0 until a feasible point exists
  bool has_best = false;
  const EvaluationRecord* evaluation = nullptr;  // kEvaluation
  std::string message;
};
using StudyProgress = std::function<void(const StudyEvent&)>;

struct StudyResult {
  StudyTermination termination = StudyTermination::kOptimizerFailed;
  std::string message;
  std::vector<std::string> free_variables;
  DesignSummary baseline;
  DesignSummary best_doe;
  DesignSummary optimum;            // the best feasible design evaluated
  double improvement_percent = 0;   // 100*(baseline - optimum)/baseline objective
  std::vector<EvaluationRecord> evaluations;
  std::vector<IterationRecord> iterations;
  StudyCounts counts;
  double wall_s = 0;
  std::optional<ResponseSurface> surface;  // over the feasible points
  std::string surface_message;             // why there is none
};

// `cycles` are the resolved cycles of spec.cycles, in order (same size).
// The spec must be valid (ValidateStudySpec; a bug otherwise). Uses
// MakePerformanceConstraints(params with spec's bounds, cycles).
StudyResult RunStudy(const StudySpec& spec, const ModelParameters& params, const std::vector<DriveCycle>& cycles,
                     const BatchEvaluator& evaluator, const StudyProgress& progress = nullptr,
                     const CancellationToken* cancel = nullptr);

// The same driver with any constraint evaluator (analytic test problems).
StudyResult RunStudyWith(const StudySpec& spec, const ConstraintEvaluator& constraints,
                         const BatchEvaluator& evaluator, const StudyProgress& progress = nullptr,
                         const CancellationToken* cancel = nullptr);

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_DESIGN_STUDY_H_
