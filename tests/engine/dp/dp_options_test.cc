// Copyright 2026 The hevsize Authors.
//
// DpOptions and ValidateDpOptions (engine/dp/dp_options.h): the defaults are
// valid, every field's range is enforced at and beyond its bounds, and the
// message names "DpOptions::<field>".
#include "engine/dp/dp_options.h"

#include <limits>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace hevsize::engine {
namespace {

using ::testing::HasSubstr;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

void ExpectInvalid(const DpOptions& o, const std::string& field) {
  const Status s = ValidateDpOptions(o);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << field << ": " << s.ToString();
  EXPECT_THAT(s.message(), HasSubstr("DpOptions::" + field)) << s.ToString();
}

TEST(DpOptionsTest, DefaultsAreDocumentedAndValid) {
  const DpOptions o;
  EXPECT_EQ(o.soc_step, 0.0025);  // 161 nodes over [0.4, 0.8]
  EXPECT_EQ(o.torque_controls, 11);
  EXPECT_EQ(o.shift_penalty_g, 0.5);
  EXPECT_EQ(o.threads, 1);
  EXPECT_EQ(o.boundary, DpBoundaryMethod::kLevelSet);
  EXPECT_TRUE(ValidateDpOptions(o).ok()) << ValidateDpOptions(o).ToString();
}

TEST(DpOptionsTest, BoundsThemselvesAreValid) {
  DpOptions o;
  o.soc_step = 0.1;
  o.torque_controls = 2;
  o.shift_penalty_g = 0;
  o.threads = 256;
  EXPECT_TRUE(ValidateDpOptions(o).ok());
  o.soc_step = 1e-6;
  o.torque_controls = 1001;
  o.shift_penalty_g = 1000;
  o.threads = 1;
  o.boundary = DpBoundaryMethod::kNaive;
  EXPECT_TRUE(ValidateDpOptions(o).ok());
}

TEST(DpOptionsTest, SocStep) {
  for (double bad : {0.0, -0.0025, kNaN, 0.1000001, 0.2, kInf, -kInf}) {
    DpOptions o;
    o.soc_step = bad;
    SCOPED_TRACE(bad);
    ExpectInvalid(o, "soc_step");
  }
  DpOptions o;
  o.soc_step = 0;
  // The documented message form.
  EXPECT_EQ(ValidateDpOptions(o).message(), "DpOptions::soc_step = 0 violates 0 < soc_step <= 0.1");
}

TEST(DpOptionsTest, TorqueControls) {
  for (int bad : {1, 0, -5, 1002, 100000}) {
    DpOptions o;
    o.torque_controls = bad;
    SCOPED_TRACE(bad);
    ExpectInvalid(o, "torque_controls");
  }
}

TEST(DpOptionsTest, ShiftPenalty) {
  for (double bad : {-1.0, -1e-12, kNaN, kInf, 1000.5}) {
    DpOptions o;
    o.shift_penalty_g = bad;
    SCOPED_TRACE(bad);
    ExpectInvalid(o, "shift_penalty_g");
  }
}

TEST(DpOptionsTest, Threads) {
  for (int bad : {0, -1, 257}) {
    DpOptions o;
    o.threads = bad;
    SCOPED_TRACE(bad);
    ExpectInvalid(o, "threads");
  }
}

TEST(DpOptionsTest, BoundaryEnumOutOfRange) {
  for (int bad : {2, -1, 42}) {
    DpOptions o;
    o.boundary = static_cast<DpBoundaryMethod>(bad);
    SCOPED_TRACE(bad);
    ExpectInvalid(o, "boundary");
  }
}

TEST(DpOptionsTest, FirstBadFieldIsReported) {
  DpOptions o;
  o.torque_controls = 0;
  o.threads = 0;
  ExpectInvalid(o, "torque_controls");
}

TEST(DpOptionsTest, BoundaryNames) {
  EXPECT_STREQ(DpBoundaryMethodName(DpBoundaryMethod::kLevelSet), "level-set");
  EXPECT_STREQ(DpBoundaryMethodName(DpBoundaryMethod::kNaive), "naive");
}

}  // namespace
}  // namespace hevsize::engine
