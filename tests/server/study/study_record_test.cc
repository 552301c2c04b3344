// Copyright 2026 The hevsize Authors.
//
// Unit tests of server/study/study_record.h: the stored forms of a study's spec
// (both schema versions), the stored enums at the wire seam, the final state
// of a run, and the events it writes. No network; a real store in a temporary file for the
// recorder.
#include "server/study/study_record.h"

#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "api/convert.h"
#include "engine/design/study_spec.h"
#include "tests/test_support.h"

namespace hevsize::server {
namespace {

using ::hevsize::testing::StatusIs;

using ::testing::HasSubstr;

TEST(ReadStoredSpecTest, ReadsTheSerializedProtoOfSchemaTwo) {
  engine::StudySpec spec;
  spec.name = "v2";
  spec.doe_size = 9;
  spec.fd_step = 0.02;
  StoredStudy row;
  row.id = "st-1";
  row.spec = SerializeSpec(spec);
  const auto back = ReadStoredSpec(row);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_TRUE(back->spec == spec);
  EXPECT_EQ(back->model.profile, "paper-2012") << "SerializeSpec's default model";
}

TEST(ReadStoredSpecTest, ReadsTheEngineJsonOfSchemaOneRows) {
  StoredStudy row;
  row.id = "st-old";
  row.legacy_spec_json = R"({"name": "v1", "doe": {"size": 12}})";
  const auto back = ReadStoredSpec(row);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->spec.name, "v1");
  EXPECT_EQ(back->spec.doe_size, 12);
}

TEST(ReadStoredSpecTest, ADamagedRowIsInternalNamingTheStudy) {
  StoredStudy row;
  row.id = "st-bad";
  row.spec = std::string("\xff\xff\xff", 3);
  const auto a = ReadStoredSpec(row);
  ASSERT_FALSE(a.ok());
  EXPECT_THAT(a.status(), StatusIs(StatusCode::kInternal));
  EXPECT_THAT(a.status().message(), HasSubstr("st-bad"));
  row.spec.clear();
  row.legacy_spec_json = "{";
  EXPECT_THAT(ReadStoredSpec(row).status(), StatusIs(StatusCode::kInternal));
}

TEST(UpgradeLegacySpecJsonTest, ASchemaOneSpecBecomesTheSameSpecAsProtoBytes) {
  const auto bytes = UpgradeLegacySpecJson(R"({"name": "v1", "doe": {"size": 12}})");
  ASSERT_TRUE(bytes.ok()) << bytes.status().ToString();
  StoredStudy row;
  row.spec = *bytes;
  const auto spec = ReadStoredSpec(row);
  ASSERT_TRUE(spec.ok()) << spec.status().ToString();
  EXPECT_EQ(spec->spec.name, "v1");
  EXPECT_EQ(spec->spec.doe_size, 12);
  EXPECT_FALSE(UpgradeLegacySpecJson("{").ok());
  EXPECT_FALSE(UpgradeLegacySpecJson(R"({"doe": {"size": -3}})").ok()) << "an invalid value stays legacy";
}

TEST(ReadStoredSpecModelTest, TheSerializedSpecCarriesTheModelAndOldRowsArePaper2012) {
  auto h = engine::ModelForProfile(engine::kHevsize2026Profile);
  ASSERT_TRUE(h.ok());
  h->vehicle.payload_kg = 1200;
  StoredStudy row;
  row.id = "st-m";
  row.spec = SerializeSpec(engine::StudySpec{}, *h);
  const auto m = ReadStoredSpec(row);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  EXPECT_EQ(m->model.profile, "hevsize-2026");
  EXPECT_EQ(m->model.vehicle.payload_kg, 1200);
  StoredStudy legacy;
  legacy.legacy_spec_json = "{}";
  const auto p = ReadStoredSpec(legacy);
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  EXPECT_EQ(p->model.profile, "paper-2012");
}

TEST(SerializeSpecTest, IsDeterministic) {
  engine::StudySpec spec;
  spec.cycles = {{"cwtvc", 2}, {"builtin", 1}};
  EXPECT_EQ(SerializeSpec(spec), SerializeSpec(spec));
  EXPECT_FALSE(SerializeSpec(spec).empty());
}

// The seam: each stored enumerator is the wire's of the same name and
// number, both ways; a number no enumerator has stays that number.
TEST(StoredEnumSeamTest, EveryEnumeratorIsTheWiresOfTheSameNumber) {
  EXPECT_EQ(ToProto(StoredStudyState::kQueued), hevsize::v1::STUDY_STATE_QUEUED);
  EXPECT_EQ(ToProto(StoredStudyState::kCancelled), hevsize::v1::STUDY_STATE_CANCELLED);
  EXPECT_EQ(FromProto(hevsize::v1::STUDY_STATE_RUNNING), StoredStudyState::kRunning);
  EXPECT_EQ(FromProto(hevsize::v1::STUDY_STATE_UNSPECIFIED), StoredStudyState::kUnspecified);
  EXPECT_EQ(ToProto(StoredStudyPhase::kDoe), hevsize::v1::STUDY_PHASE_DOE);
  EXPECT_EQ(FromProto(hevsize::v1::STUDY_PHASE_FINAL_CHECK), StoredStudyPhase::kFinalCheck);
  EXPECT_EQ(ToProto(StoredTermination::kStalled), hevsize::v1::STUDY_TERMINATION_STALLED);
  EXPECT_EQ(FromProto(hevsize::v1::STUDY_TERMINATION_OPTIMIZER_FAILED), StoredTermination::kOptimizerFailed);
  EXPECT_EQ(FromProto(hevsize::v1::STUDY_TERMINATION_NO_IMPROVEMENT), StoredTermination::kNoImprovement);
  for (int i = hevsize::v1::StudyState_MIN; i <= hevsize::v1::StudyState_MAX; ++i) {
    const auto wire = static_cast<hevsize::v1::StudyState>(i);
    EXPECT_EQ(StoredStudyStateName(FromProto(wire)), hevsize::v1::StudyState_Name(wire)) << i;
    EXPECT_EQ(ToProto(FromProto(wire)), wire);
  }
  for (int i = hevsize::v1::StudyPhase_MIN; i <= hevsize::v1::StudyPhase_MAX; ++i) {
    const auto wire = static_cast<hevsize::v1::StudyPhase>(i);
    EXPECT_EQ(StoredStudyPhaseName(FromProto(wire)), hevsize::v1::StudyPhase_Name(wire)) << i;
    EXPECT_EQ(ToProto(FromProto(wire)), wire);
  }
  for (int i = hevsize::v1::StudyTermination_MIN; i <= hevsize::v1::StudyTermination_MAX; ++i) {
    const auto wire = static_cast<hevsize::v1::StudyTermination>(i);
    EXPECT_EQ(StoredTerminationName(FromProto(wire)), hevsize::v1::StudyTermination_Name(wire)) << i;
    EXPECT_EQ(ToProto(FromProto(wire)), wire);
  }
  EXPECT_EQ(static_cast<int>(ToProto(static_cast<StoredStudyState>(9))), 9);
}

TEST(FinalStateTest, CancelledFailedOrSucceeded) {
  using engine::StudyTermination;
  EXPECT_EQ(FinalState(StudyTermination::kCancelled), StoredStudyState::kCancelled);
  EXPECT_EQ(FinalState(StudyTermination::kOptimizerFailed), StoredStudyState::kFailed);
  EXPECT_EQ(FinalState(StudyTermination::kNoImprovement), StoredStudyState::kSucceeded);
  EXPECT_EQ(FinalState(StudyTermination::kNoFeasiblePoint), StoredStudyState::kFailed);
  for (StudyTermination t : {StudyTermination::kConverged, StudyTermination::kStalled,
                             StudyTermination::kIterationLimit, StudyTermination::kEvaluationLimit,
                             StudyTermination::kDoeOnly}) {
    EXPECT_EQ(FinalState(t), StoredStudyState::kSucceeded) << engine::StudyTerminationName(t);
  }
}

TEST(IsFinishedTest, OnlyTheThreeFinalStates) {
  EXPECT_FALSE(IsFinished(StoredStudyState::kUnspecified));
  EXPECT_FALSE(IsFinished(StoredStudyState::kQueued));
  EXPECT_FALSE(IsFinished(StoredStudyState::kRunning));
  EXPECT_TRUE(IsFinished(StoredStudyState::kSucceeded));
  EXPECT_TRUE(IsFinished(StoredStudyState::kFailed));
  EXPECT_TRUE(IsFinished(StoredStudyState::kCancelled));
}

TEST(FillProgressTest, RemainingTimeIsProportionalToTheEvaluationsLeft) {
  StoredStudy s;
  s.done = 10;
  s.planned = 40;
  s.elapsed_s = 5;  // 0.5 s per evaluation, 30 left: 15 s
  s.last_sequence = 12;
  hevsize::v1::StudyProgress p;
  FillProgress(s, &p);
  EXPECT_DOUBLE_EQ(p.remaining_s(), 15);
  EXPECT_EQ(p.last_sequence(), 12);
  s.done = 0;
  FillProgress(s, &p);
  EXPECT_EQ(p.remaining_s(), 0) << "no estimate before the first evaluation";
}

TEST(FinishedEventTest, CarriesStateSequenceAndMessage) {
  StoredStudy s;
  s.state = StoredStudyState::kCancelled;
  s.last_sequence = 7;
  const hevsize::v1::StudyEvent e = FinishedEvent(s, "cancelled before it started");
  EXPECT_EQ(e.type(), hevsize::v1::StudyEvent::TYPE_FINISHED);
  EXPECT_EQ(e.state(), hevsize::v1::STUDY_STATE_CANCELLED);
  EXPECT_EQ(e.sequence(), 7);
  EXPECT_EQ(e.message(), "cancelled before it started");
}

TEST(RecordToProtoTest, APerformanceInfeasibleRecordKeepsItsViolations) {
  engine::EvaluationRecord r;
  r.performance_ok = false;
  r.violations = "doh = 0.45 > 0.4";
  StoredEvaluation row;
  row.key = "k";
  row.status = StoredEvaluationStatus::kPerformanceInfeasible;
  const hevsize::v1::DesignEvaluation e = RecordToProto(r, row);
  EXPECT_EQ(e.key(), "k");
  EXPECT_EQ(e.status(), hevsize::v1::EVALUATION_STATUS_PERFORMANCE_INFEASIBLE);
  EXPECT_EQ(e.message(), "doh = 0.45 > 0.4");
  EXPECT_EQ(e.violations(), "doh = 0.45 > 0.4");
}

TEST(RecordToProtoTest, AFeasibleRecordCarriesItsCycles) {
  engine::EvaluationRecord r;
  r.performance_ok = true;
  r.dp_run = true;
  r.feasible = true;
  r.objective = 17.5;
  r.dp.status = engine::DpOutcome::Status::kOptimal;
  r.dp.fuel_g = 2000;
  r.dp.cycles = {{"builtin", 2000, 17.5, 14.8, 40, 0.6}};
  StoredEvaluation row;
  row.status = StoredEvaluationStatus::kOptimal;
  const hevsize::v1::DesignEvaluation e = RecordToProto(r, row);
  EXPECT_EQ(e.l_per_100km(), 17.5);
  EXPECT_EQ(e.message(), "");
  ASSERT_EQ(e.cycles_size(), 1);
  EXPECT_EQ(e.cycles(0).shifts(), 40);
}

}  // namespace
}  // namespace hevsize::server
