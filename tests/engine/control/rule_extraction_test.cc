// Copyright 2026 The hevsize Authors.
//
// ExtractRules (engine/control/rule_extraction.h): maps from hand-made
// trajectories (cells, the neighbour fill, the split means), a map from a DP
// run that uses two gears reproducing the DP's gear at every stage and its
// shift speed, and the argument checks.
#include "engine/control/rule_extraction.h"

#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/powertrain/achievable_trace.h"
#include "tests/test_support.h"

namespace hevsize::engine {
namespace {

using ::hevsize::testing::StatusIs;
using ::testing::HasSubstr;

// Five stages at mean speeds 36, 43.2, 54, 64.8 and 72 km/h (speeds 10, 10,
// 14, 16, 20, 20 m/s), in gears 7, 7, 8, 8, 9; T_in 100, 100, 200, 200, 300
// N*m at 100 rad/s (10, 10, 20, 20, 30 kW), T_m 50, 50, 0, 0, -30 (u = 0.5,
// 0.5, 0, 0, -0.1), SOC 0.61, 0.61, 0.61, 0.61, 0.65 (cell centres: 0.6 is
// 9.999... cells above 0.4 in floating point).
TEST(RuleExtractionTest, HandMadeTrajectoryGivesTheCellsByHand) {
  const Powertrain pt = testing::BaselinePowertrain(DefaultModel());
  const DriveCycle c = testing::FlatCycle({10, 10, 14, 16, 20, 20}, "hand");
  DpResult dp;
  dp.termination = DpTermination::kOptimal;
  DpTrajectory& t = dp.trajectory;
  t.time_s = {0, 1, 2, 3, 4};
  t.gear = {7, 7, 8, 8, 9};
  t.input_torque_nm = {100, 100, 200, 200, 300};
  t.input_speed_rad_s = {100, 100, 100, 100, 100};
  t.motor_torque_nm = {50, 50, 0, 0, -30};
  t.soc = {0.61, 0.61, 0.61, 0.61, 0.65, 0.65};
  RuleExtractionOptions o;
  o.torque_bins = 1;
  o.power_bins = 2;
  auto maps = ExtractRules(pt, {{&c, &dp}}, o);
  ASSERT_TRUE(maps.ok()) << maps.status().ToString();
  const ShiftMap& s = maps->shift;
  // Speed cells of 2 km/h up to 72 km/h: 37; the samples in cells 18, 21,
  // 27, 32 and 36.
  EXPECT_EQ(s.speed_kmh.cells, 37);
  EXPECT_EQ(s.wheel_torque_nm.cells, 1);
  EXPECT_EQ(s.samples[18] + s.samples[21] + s.samples[27] + s.samples[32] + s.samples[36], 5);
  // Filled from the neighbours pass by pass: 22, 23 from 21 (7) and 26, 25
  // from 27 (8) in passes 1-2, then 24 between a 7 and an 8: the lower, 7;
  // 28..31 all 8; 33 from 32 (8), 35 from 36 (9), then 34 between: 8.
  EXPECT_EQ(s.Lookup(0, 0), 7);
  EXPECT_EQ(s.Lookup(49.9, 0), 7);   // cell 24
  EXPECT_EQ(s.Lookup(50.0, 0), 8);   // cell 25
  EXPECT_EQ(s.Lookup(69.9, 0), 8);   // cell 34
  EXPECT_EQ(s.Lookup(70.0, 0), 9);   // cell 35
  EXPECT_EQ(s.Lookup(200, 0), 9);    // clamped to the last cell
  const SplitMap& p = maps->split;
  // Power cells over [10, 30] kW, 2 of 10 kW; SOC cells of 0.02 from 0.4.
  EXPECT_EQ(p.input_power_kw.cells, 2);
  EXPECT_EQ(p.soc.cells, 20);
  EXPECT_DOUBLE_EQ(p.Lookup(10, 0.61), 0.5);  // (cell 0, SOC cell 10)
  EXPECT_DOUBLE_EQ(p.Lookup(25, 0.61), 0.0);  // (1, 10)
  EXPECT_DOUBLE_EQ(p.Lookup(25, 0.65), -0.1); // (1, 12)
  // (1, 11): the mean of its filled neighbours (1, 10) and (1, 12) in pass 1.
  EXPECT_DOUBLE_EQ(p.Lookup(25, 0.63), -0.05);
  EXPECT_EQ(maps->soc_ref, 0.6);
  EXPECT_EQ(maps->soc_gain, 5.0);
  EXPECT_THAT(maps->sources, ::testing::ElementsAre("hand"));
}

TEST(RuleExtractionTest, ShiftMapOfATwoGearDpRunReproducesItsBoundary) {
  const Powertrain pt = testing::BaselinePowertrain(DefaultModel());
  const DriveCycle c = DpCycle(pt, testing::TwoGearCycle());
  const DpResult dp = DpSolver(DpOptions{}).Solve(pt, c);
  ASSERT_EQ(dp.termination, DpTermination::kOptimal) << dp.message;
  const DpTrajectory& t = dp.trajectory;
  int first9 = -1;
  for (int k = 0; k < t.size(); ++k) {
    ASSERT_TRUE(t.gear[k] == 8 || t.gear[k] == 9) << "stage " << k << " gear " << t.gear[k];
    if (first9 < 0 && t.gear[k] == 9) first9 = k;
  }
  ASSERT_EQ(first9, 51);
  auto maps = ExtractRules(pt, {{&c, &dp}});
  ASSERT_TRUE(maps.ok()) << maps.status().ToString();
  StageControls sc;
  sc.Build(pt, c, 2);
  // Every stage's cell holds the DP's gear of that stage.
  for (int k = 0; k < t.size(); ++k) {
    EXPECT_EQ(maps->shift.Lookup(3.6 * sc.mean_speed_mps(k), sc.wheel_torque_nm(k)), t.gear[k]) << "stage " << k;
  }
  // The boundary: at the wheel torque of the shift stage, 8 in the speed cell
  // of stage 50 (59.8 km/h, cell [58, 60)), 9 in the cell of stage 51
  // (61.2 km/h, cell [60, 62)).
  const double tw = sc.wheel_torque_nm(51);
  EXPECT_NEAR(3.6 * sc.mean_speed_mps(51), 61.2, 1e-9);
  EXPECT_EQ(maps->shift.Lookup(59.9, tw), 8);
  EXPECT_EQ(maps->shift.Lookup(60.0, tw), 9);
}

TEST(RuleExtractionTest, BadArgumentsAreNamed) {
  const Powertrain pt = testing::BaselinePowertrain(DefaultModel());
  EXPECT_THAT(ExtractRules(pt, {}), StatusIs(StatusCode::kInvalidArgument, HasSubstr("no DP trajectory")));
  const DriveCycle c = testing::FlatCycle({10, 10}, "one");
  DpResult dp;  // kInfeasible
  EXPECT_THAT(ExtractRules(pt, {{&c, &dp}}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("the DP result on one is not an optimal trajectory")));
  RuleExtractionOptions o;
  o.speed_bin_kmh = 0;
  EXPECT_THAT(ValidateRuleExtractionOptions(o),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("RuleExtractionOptions::speed_bin_kmh = 0")));
  o = {};
  o.torque_bins = 0;
  EXPECT_THAT(ValidateRuleExtractionOptions(o), StatusIs(StatusCode::kInvalidArgument, HasSubstr("torque_bins")));
  o = {};
  o.power_bins = 1001;
  EXPECT_THAT(ValidateRuleExtractionOptions(o), StatusIs(StatusCode::kInvalidArgument, HasSubstr("power_bins")));
  o = {};
  o.soc_bin = 0.5;
  EXPECT_THAT(ValidateRuleExtractionOptions(o), StatusIs(StatusCode::kInvalidArgument, HasSubstr("soc_bin")));
  o = {};
  o.hysteresis_kmh = -1;
  EXPECT_THAT(ValidateRuleExtractionOptions(o), StatusIs(StatusCode::kInvalidArgument, HasSubstr("hysteresis_kmh")));
  o = {};
  o.soc_gain = -1;
  EXPECT_THAT(ValidateRuleExtractionOptions(o, "rules."), StatusIs(StatusCode::kInvalidArgument, HasSubstr("rules.soc_gain")));
}

TEST(RuleAxisTest, CellsClampToTheAxis) {
  const RuleAxis a{10.0, 2.0, 3};  // [10,12) [12,14) [14,16)
  EXPECT_EQ(a.Cell(9), 0);
  EXPECT_EQ(a.Cell(11.9), 0);
  EXPECT_EQ(a.Cell(12), 1);
  EXPECT_EQ(a.Cell(15.9), 2);
  EXPECT_EQ(a.Cell(100), 2);
  EXPECT_EQ(a.Cell(NAN), 0);
  EXPECT_DOUBLE_EQ(a.Center(1), 13.0);
}

}  // namespace
}  // namespace hevsize::engine
