// Copyright 2026 The hevsize Authors.
//
// How a sizing study ends (engine/design/study.h), and the mapping from the
// NLopt seam's outcome (engine/design/nlopt_driver.h) to it:
//   SUCCESS, FTOL_REACHED, XTOL_REACHED, STOPVAL_REACHED  -> kConverged
//   ROUNDOFF_LIMITED                                      -> kStalled
//   MAXEVAL_REACHED, MAXTIME_REACHED                      -> kIterationLimit
//   forced stop (the driver's stop predicate)             -> kCancelled when the token fired, else
//                                                            kIterationLimit when the iteration count
//                                                            stopped it, else kEvaluationLimit (the DP budget)
//   INVALID_ARGS, OUT_OF_MEMORY, FAILURE                  -> kOptimizerFailed
// and, whatever the optimizer did, kNoImprovement when the best feasible
// design evaluated is the baseline itself (RunStudy sets it; the message keeps
// the optimizer's own outcome).
//
// Thread safety: pure functions.
#ifndef HEVSIZE_ENGINE_DESIGN_STUDY_TERMINATION_H_
#define HEVSIZE_ENGINE_DESIGN_STUDY_TERMINATION_H_

#include "engine/design/nlopt_driver.h"

namespace hevsize::engine {

enum class StudyTermination {
  kConverged,        // the optimizer met its x or f tolerance
  kStalled,          // the optimizer could make no more progress (round-off / grid noise)
  kIterationLimit,   // spec.max_iterations optimizer steps
  kEvaluationLimit,  // spec.max_evaluations DP runs
  kDoeOnly,          // spec.optimizer = none
  kNoFeasiblePoint,  // no DOE point satisfies the constraints; nothing to start from
  kCancelled,        // the token fired; the best design so far is reported
  kOptimizerFailed,  // NLopt failed (message says why); the best design so far is reported
  kNoImprovement,    // no design evaluated beats the (feasible) baseline: the baseline is the answer
};
const char* StudyTerminationName(StudyTermination t);  // "CONVERGED", ...

// The termination of an optimizer run that NLopt ended with `outcome`.
// `cancelled`: the cancellation token had fired; `iteration_limit`: the
// driver's objective stopped at spec.max_iterations (both only matter for a
// forced stop).
StudyTermination StudyTerminationFromNlopt(NloptOutcome outcome, bool cancelled, bool iteration_limit);

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_DESIGN_STUDY_TERMINATION_H_
