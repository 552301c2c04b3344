// Copyright 2026 The hevsize Authors.
#include "engine/design/study_termination.h"

namespace hevsize::engine {

const char* StudyTerminationName(StudyTermination t) {
  switch (t) {
    case StudyTermination::kConverged: return "CONVERGED";
    case StudyTermination::kStalled: return "STALLED";
    case StudyTermination::kIterationLimit: return "ITERATION_LIMIT";
    case StudyTermination::kEvaluationLimit: return "EVALUATION_LIMIT";
    case StudyTermination::kDoeOnly: return "DOE_ONLY";
    case StudyTermination::kNoFeasiblePoint: return "NO_FEASIBLE_POINT";
    case StudyTermination::kCancelled: return "CANCELLED";
    case StudyTermination::kOptimizerFailed: return "OPTIMIZER_FAILED";
    case StudyTermination::kNoImprovement: return "NO_IMPROVEMENT";
  }
  return "UNKNOWN";
}

StudyTermination StudyTerminationFromNlopt(NloptOutcome outcome, bool cancelled, bool iteration_limit) {
  switch (outcome) {
    case NloptOutcome::kSuccess:
    case NloptOutcome::kFtolReached:
    case NloptOutcome::kXtolReached:
    case NloptOutcome::kStopValReached:
      return StudyTermination::kConverged;
    case NloptOutcome::kRoundoffLimited:
      return StudyTermination::kStalled;
    case NloptOutcome::kMaxEvalReached:
    case NloptOutcome::kMaxTimeReached:
      return StudyTermination::kIterationLimit;
    case NloptOutcome::kForcedStop:
      return cancelled         ? StudyTermination::kCancelled
             : iteration_limit ? StudyTermination::kIterationLimit
                               : StudyTermination::kEvaluationLimit;
    default:
      return StudyTermination::kOptimizerFailed;
  }
}

}  // namespace hevsize::engine
