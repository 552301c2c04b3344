// Copyright 2026 The hevsize Authors.
//
// CompareControllers (engine/control/control_comparison.h): tuned on one
// cycle and run unchanged on another, the gaps by their formula, the
// argument checks, and C-WTVC (../shared; skipped when absent): ECMS within
// 2 % of the DP and charge-sustaining.
#include "engine/control/control_comparison.h"

#include <cmath>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/control/ecms.h"
#include "engine/cycle/builtin_cycle.h"
#include "engine/powertrain/achievable_trace.h"
#include "tests/test_support.h"

namespace hevsize::engine {
namespace {

using ::hevsize::testing::StatusIs;
using ::testing::HasSubstr;

TEST(CompareControllersTest, TunedOnOneCycleRunsUnchangedOnAnother) {
  const Powertrain pt = testing::BaselinePowertrain(DefaultModel());
  const DriveCycle builtin = BuiltinUrbanDeliveryCycle();
  auto r = CompareControllers(pt, {builtin}, {builtin, testing::StopAndGoCycle()});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->tuning.size(), 1u);
  EXPECT_THAT(r->tune_cycles, ::testing::ElementsAre(kBuiltinCycleName));
  EXPECT_EQ(r->s0, r->tuning[0].s0);
  EXPECT_EQ(r->dp_costate_s, r->tuning[0].start_s0);
  ASSERT_EQ(r->cycles.size(), 2u);
  // On the tuning cycle itself: the tuned run, bit for bit.
  const CycleComparison& a = r->cycles[0];
  EXPECT_EQ(a.ecms.fuel_g, r->tuning[0].fuel_g);
  EXPECT_LE(std::abs(a.ecms.delta_soc), 0.005);
  // On the other: the same s0, unchanged.
  const CycleComparison& b = r->cycles[1];
  EXPECT_EQ(b.cycle, "short");
  EXPECT_EQ(b.ecms.s0, r->s0);
  EXPECT_EQ(b.ecms.tuning_iterations, 0);
  for (const CycleComparison& c : r->cycles) {
    ASSERT_EQ(c.dp.termination, DpTermination::kOptimal);
    ASSERT_EQ(c.ecms.status, ControlStatus::kOk) << c.ecms.message;
    ASSERT_EQ(c.rules.status, ControlStatus::kOk) << c.rules.message;
    EXPECT_DOUBLE_EQ(c.ecms_gap_percent, 100 * (c.ecms.corrected_fuel_g - c.dp.fuel_g) / c.dp.fuel_g);
    EXPECT_DOUBLE_EQ(c.rules_gap_percent, 100 * (c.rules.corrected_fuel_g - c.dp.fuel_g) / c.dp.fuel_g);
    // The DP is the bound: no causal controller beats it by more than the
    // first-order error of the SOC correction (0.5 % here).
    EXPECT_GT(c.ecms_gap_percent, -0.5) << c.cycle;
    EXPECT_GT(c.rules_gap_percent, -0.5) << c.cycle;
  }
  EXPECT_EQ(r->rules.sources.size(), 1u);
}

TEST(CompareControllersTest, BadArgumentsAreNamed) {
  const Powertrain pt = testing::BaselinePowertrain(DefaultModel());
  const DriveCycle c = testing::StopAndGoCycle();
  EXPECT_THAT(CompareControllers(pt, {}, {c}), StatusIs(StatusCode::kInvalidArgument, HasSubstr("at least one")));
  ControlComparisonOptions o;
  o.ecms.k_p = -2;
  EXPECT_THAT(CompareControllers(pt, {c}, {c}, o), StatusIs(StatusCode::kInvalidArgument, HasSubstr("ecms.k_p = -2")));
  o = {};
  o.rules.soc_bin = 0;
  EXPECT_THAT(CompareControllers(pt, {c}, {c}, o), StatusIs(StatusCode::kInvalidArgument, HasSubstr("rules.soc_bin")));
  o = {};
  o.dp.soc_step = 0;
  EXPECT_THAT(CompareControllers(pt, {c}, {c}, o), StatusIs(StatusCode::kInvalidArgument, HasSubstr("dp.soc_step")));
}

// The target on the design cycle: ECMS tuned on C-WTVC within 2 %
// of the DP there (measured 1.54 %), charge-sustaining.
TEST(CompareControllersTest, EcmsIsWithinTwoPercentOfTheDpOnCwtvc) {
  const std::string path = testing::SharedFile("cycles/cwtvc.csv");
  if (path.empty()) GTEST_SKIP() << "../shared/cycles/cwtvc.csv not found";
  const DriveCycle cwtvc = ReadCycleCsv(path).value();
  const Powertrain pt = testing::BaselinePowertrain(DefaultModel());
  ControlComparisonOptions o;
  o.run_rules = false;
  auto r = CompareControllers(pt, {cwtvc}, {cwtvc}, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const CycleComparison& c = r->cycles[0];
  EXPECT_LE(std::abs(c.ecms.delta_soc), 0.005);
  EXPECT_LT(c.ecms_gap_percent, 2.0);
  EXPECT_GT(c.ecms_gap_percent, 0.0);
}

}  // namespace
}  // namespace hevsize::engine
