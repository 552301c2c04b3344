// Copyright 2026 The hevsize Authors.
//
// server/rpc/stored_results.h: the summary and the list-free result read
// from a stored StudyResult give the fields ParseFromString gives, skip the
// rest, and refuse bytes that are not a message.
#include "server/rpc/stored_results.h"

#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace hevsize::server {
namespace {

namespace v1 = hevsize::v1;

v1::DesignEvaluation Evaluation(const std::string& key, double l_per_100km) {
  v1::DesignEvaluation e;
  e.set_key(key);
  e.set_status(v1::EVALUATION_STATUS_OPTIMAL);
  e.set_l_per_100km(l_per_100km);
  e.mutable_design()->set_bat_ah(1.5);
  return e;
}

// A result with every kind of field, its lists included.
v1::StudyResult FullResult() {
  v1::StudyResult r;
  r.set_termination(v1::STUDY_TERMINATION_CONVERGED);
  r.set_message("converged");
  r.add_free_variables("bat_ah");
  *r.mutable_baseline() = Evaluation("base", 20.5);
  *r.mutable_best_doe() = Evaluation("doe", 18.25);
  *r.mutable_optimum() = Evaluation("opt", 17.035);
  r.set_improvement_percent(16.9);
  r.add_table3()->set_name("fuel");
  for (int i = 0; i < 50; ++i) {
    v1::StudyPoint* p = r.add_evaluations();
    p->set_index(i);
    p->mutable_design()->set_i0(3 + i * 0.01);
  }
  for (int i = 0; i < 5; ++i) r.add_iterations()->set_iteration(i);
  r.set_response_surface_message("fitted");
  r.set_wall_s(3.5);
  return r;
}

// A field of number `field` as a group (wire types 3 and 4) holding one varint.
std::string Group(int field, int end_field) {
  std::string g;
  g += static_cast<char>((field << 3) | 3);
  g += static_cast<char>((1 << 3) | 0);
  g += static_cast<char>(7);
  g += static_cast<char>((end_field << 3) | 4);
  return g;
}

TEST(ParseResultSummary, ReadsTheBaselineOptimumAndImprovementOnly) {
  const v1::StudyResult r = FullResult();
  v1::Study study;
  study.set_id("st-1");
  ASSERT_TRUE(ParseResultSummary(r.SerializeAsString(), &study));
  EXPECT_EQ(study.id(), "st-1");  // left as it was
  EXPECT_EQ(study.baseline().SerializeAsString(), r.baseline().SerializeAsString());
  EXPECT_EQ(study.optimum().SerializeAsString(), r.optimum().SerializeAsString());
  EXPECT_EQ(study.improvement_percent(), r.improvement_percent());
  EXPECT_FALSE(study.has_result());
}

TEST(ParseResultSummary, AnEmptyResultSetsNothing) {
  v1::Study study;
  ASSERT_TRUE(ParseResultSummary("", &study));
  EXPECT_EQ(study.ByteSizeLong(), 0u);
}

TEST(ParseResultSummary, RepeatedFieldsMergeAsParseFromStringDoes) {
  v1::StudyResult first, second;
  *first.mutable_optimum() = Evaluation("first", 18);
  first.set_improvement_percent(1);
  second.mutable_optimum()->set_message("second's message");
  second.set_improvement_percent(2);
  const std::string bytes = first.SerializeAsString() + second.SerializeAsString();
  v1::StudyResult parsed;
  ASSERT_TRUE(parsed.ParseFromString(bytes));
  v1::Study study;
  ASSERT_TRUE(ParseResultSummary(bytes, &study));
  EXPECT_EQ(study.optimum().SerializeAsString(), parsed.optimum().SerializeAsString());
  EXPECT_EQ(study.optimum().key(), "first");
  EXPECT_EQ(study.optimum().message(), "second's message");
  EXPECT_EQ(study.improvement_percent(), 2);
}

TEST(ParseResultWithoutLists, IsTheFullResultWithoutEvaluationsAndIterations) {
  const v1::StudyResult r = FullResult();
  v1::StudyResult expected = r;
  expected.clear_evaluations();
  expected.clear_iterations();
  v1::StudyResult got;
  ASSERT_TRUE(ParseResultWithoutLists(r.SerializeAsString(), &got));
  EXPECT_EQ(got.SerializeAsString(), expected.SerializeAsString());
  EXPECT_EQ(got.evaluations_size(), 0);
  EXPECT_EQ(got.iterations_size(), 0);
  EXPECT_EQ(got.table3_size(), 1);
}

TEST(StoredResults, UnknownFieldsAndGroupsAreSkipped) {
  // Field 99 as a varint, field 98 as a well-formed group: both parsers skip them.
  const std::string extra = std::string("\x98\x06\x05", 3) + Group(9, 9);  // tag (99 << 3) | 0 = 792
  const std::string bytes = FullResult().SerializeAsString() + extra;
  v1::StudyResult reference;
  ASSERT_TRUE(reference.ParseFromString(bytes));
  v1::Study study;
  EXPECT_TRUE(ParseResultSummary(bytes, &study));
  EXPECT_EQ(study.optimum().key(), "opt");
  v1::StudyResult without;
  EXPECT_TRUE(ParseResultWithoutLists(bytes, &without));
  EXPECT_EQ(without.optimum().key(), "opt");
}

TEST(StoredResults, BytesThatAreNotAMessageAreRefused) {
  const std::string good = FullResult().SerializeAsString();
  const std::string bad[] = {
      good.substr(0, good.size() - 1),          // cut inside the last field
      std::string("\x22\x7f", 2),               // baseline (4) longer than the bytes
      std::string("\x39\x00\x00", 3),           // improvement (7, fixed64) cut short
      std::string("\x4a\xff\xff\xff\xff\x0f", 6),  // evaluations (9): a length past the end
      std::string("\x0e", 1),                   // field 1, wire type 6
      std::string("\x07", 1),                   // field 0, wire type 7
      std::string("\x02\x00", 2),               // field 0, an empty length-delimited value
      std::string("\x0c", 1),                   // an end group without its start
      Group(9, 8),                              // a group ended by another field's end tag
      std::string("\x0b\x08\x01", 3),           // a group that never ends
  };
  for (const std::string& b : bad) {
    v1::StudyResult reference;
    EXPECT_FALSE(reference.ParseFromString(b)) << "the case must be invalid for the parser too";
    v1::Study study;
    EXPECT_FALSE(ParseResultSummary(b, &study)) << testing::PrintToString(b);
    v1::StudyResult without;
    EXPECT_FALSE(ParseResultWithoutLists(b, &without)) << testing::PrintToString(b);
  }
}

}  // namespace
}  // namespace hevsize::server
