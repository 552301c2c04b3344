// Copyright 2026 The hevsize Authors.
//
// The NLopt outcome -> StudyTermination mapping and the termination names
// (engine/design/study_termination.h), every outcome of nlopt_driver.h.
#include "engine/design/study_termination.h"

#include <gtest/gtest.h>

namespace hevsize::engine {
namespace {

TEST(StudyTerminationTest, ToleranceOutcomesConverge) {
  for (NloptOutcome o : {NloptOutcome::kSuccess, NloptOutcome::kFtolReached, NloptOutcome::kXtolReached,
                         NloptOutcome::kStopValReached}) {
    SCOPED_TRACE(NloptOutcomeName(o));
    EXPECT_EQ(StudyTerminationFromNlopt(o, false, false), StudyTermination::kConverged);
    // The flags matter only for a forced stop.
    EXPECT_EQ(StudyTerminationFromNlopt(o, true, true), StudyTermination::kConverged);
  }
}

TEST(StudyTerminationTest, RoundoffStallsAndNloptLimitsAreIterationLimits) {
  EXPECT_EQ(StudyTerminationFromNlopt(NloptOutcome::kRoundoffLimited, false, false), StudyTermination::kStalled);
  EXPECT_EQ(StudyTerminationFromNlopt(NloptOutcome::kMaxEvalReached, false, false),
            StudyTermination::kIterationLimit);
  EXPECT_EQ(StudyTerminationFromNlopt(NloptOutcome::kMaxTimeReached, true, false),
            StudyTermination::kIterationLimit);
}

TEST(StudyTerminationTest, ForcedStopSaysWhyTheDriverStopped) {
  // Cancellation wins over the iteration limit; neither: the DP budget.
  EXPECT_EQ(StudyTerminationFromNlopt(NloptOutcome::kForcedStop, true, true), StudyTermination::kCancelled);
  EXPECT_EQ(StudyTerminationFromNlopt(NloptOutcome::kForcedStop, true, false), StudyTermination::kCancelled);
  EXPECT_EQ(StudyTerminationFromNlopt(NloptOutcome::kForcedStop, false, true), StudyTermination::kIterationLimit);
  EXPECT_EQ(StudyTerminationFromNlopt(NloptOutcome::kForcedStop, false, false),
            StudyTermination::kEvaluationLimit);
}

TEST(StudyTerminationTest, FailuresAreOptimizerFailed) {
  for (NloptOutcome o : {NloptOutcome::kInvalidArgs, NloptOutcome::kOutOfMemory, NloptOutcome::kFailure}) {
    SCOPED_TRACE(NloptOutcomeName(o));
    EXPECT_EQ(StudyTerminationFromNlopt(o, false, false), StudyTermination::kOptimizerFailed);
  }
}

TEST(StudyTerminationTest, Names) {
  EXPECT_STREQ(StudyTerminationName(StudyTermination::kConverged), "CONVERGED");
  EXPECT_STREQ(StudyTerminationName(StudyTermination::kStalled), "STALLED");
  EXPECT_STREQ(StudyTerminationName(StudyTermination::kIterationLimit), "ITERATION_LIMIT");
  EXPECT_STREQ(StudyTerminationName(StudyTermination::kEvaluationLimit), "EVALUATION_LIMIT");
  EXPECT_STREQ(StudyTerminationName(StudyTermination::kDoeOnly), "DOE_ONLY");
  EXPECT_STREQ(StudyTerminationName(StudyTermination::kNoFeasiblePoint), "NO_FEASIBLE_POINT");
  EXPECT_STREQ(StudyTerminationName(StudyTermination::kCancelled), "CANCELLED");
  EXPECT_STREQ(StudyTerminationName(StudyTermination::kOptimizerFailed), "OPTIMIZER_FAILED");
  EXPECT_STREQ(StudyTerminationName(StudyTermination::kNoImprovement), "NO_IMPROVEMENT");
}

}  // namespace
}  // namespace hevsize::engine
