// Copyright 2026 The hevsize Authors.
//
// RunRules (engine/control/rule_controller.h): the shift hysteresis on a
// two-gear DP run, the SOC correction, determinism, a whole cycle within the
// SOC window and an infeasible stage as a value.
#include "engine/control/rule_controller.h"

#include <cmath>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/control/rule_extraction.h"
#include "engine/cycle/builtin_cycle.h"
#include "engine/dp/dp_solver.h"
#include "engine/powertrain/achievable_trace.h"
#include "tests/test_support.h"

namespace hevsize::engine {
namespace {

using ::testing::HasSubstr;

RuleMaps MapsOf(const Powertrain& pt, const DriveCycle& c, const RuleExtractionOptions& o = {}) {
  const DpResult dp = DpSolver(DpOptions{}).Solve(pt, c);
  HEVSIZE_CHECK(dp.termination == DpTermination::kOptimal) << dp.message;
  return ExtractRules(pt, {{&c, &dp}}, o).value();
}

// The map's 8/9 boundary at the ramp's torque lies at 60 km/h; with the
// hysteresis h = 2 km/h the controller upshifts at the first stage whose
// speed v has map(v - 2) = 9, i.e. v >= 62 km/h: stage 52 (62.64 km/h).
// With h = 0 it upshifts where the DP did, stage 51 (61.2 km/h).
TEST(RuleControllerTest, UpshiftsPastTheBoundaryByTheHysteresis) {
  const Powertrain pt = testing::BaselinePowertrain(DefaultModel());
  const DriveCycle c = DpCycle(pt, testing::TwoGearCycle());
  for (const auto& [h, want] : std::vector<std::pair<double, int>>{{2.0, 52}, {0.0, 51}}) {
    RuleExtractionOptions o;
    o.hysteresis_kmh = h;
    const ControlResult r = RunRules(pt, c, MapsOf(pt, c, o));
    ASSERT_EQ(r.status, ControlStatus::kOk) << r.message;
    int first9 = -1;
    for (int k = 0; k < r.trajectory.size(); ++k) {
      if (r.trajectory.gear[k] == 9) {
        first9 = k;
        break;
      }
    }
    EXPECT_EQ(first9, want) << "h = " << h;
    EXPECT_EQ(r.trajectory.gear[0], 8);  // the map's gear at the start
    EXPECT_EQ(r.shifts, 1) << "h = " << h;
  }
}

TEST(RuleControllerTest, DrivesTheBuiltinCycleDeterministicallyInTheSocWindow) {
  const Powertrain pt = testing::BaselinePowertrain(DefaultModel());
  const DriveCycle c = DpCycle(pt, BuiltinUrbanDeliveryCycle());
  const RuleMaps maps = MapsOf(pt, c);
  const ControlResult a = RunRules(pt, c, maps);
  const ControlResult b = RunRules(pt, c, maps);
  ASSERT_EQ(a.status, ControlStatus::kOk) << a.message;
  EXPECT_EQ(a.controller, "rules");
  EXPECT_EQ(a.fuel_g, b.fuel_g);
  EXPECT_EQ(a.trajectory.soc, b.trajectory.soc);
  EXPECT_EQ(a.trajectory.gear, b.trajectory.gear);
  for (double s : a.trajectory.soc) {
    EXPECT_GE(s, 0.4);
    EXPECT_LE(s, 0.8);
  }
  EXPECT_GT(a.correction_factor, 1.0 / 0.5);  // 1/eta_e, eta_e < 50 %
  EXPECT_EQ(a.s0, 0);
}

// The SOC correction draws the SOC towards SOC_0: a larger gain ends nearer.
TEST(RuleControllerTest, SocGainHoldsTheChargeNearer) {
  const Powertrain pt = testing::BaselinePowertrain(DefaultModel());
  const DriveCycle c = DpCycle(pt, BuiltinUrbanDeliveryCycle());
  RuleMaps maps = MapsOf(pt, c);
  maps.soc_gain = 0;
  const ControlResult loose = RunRules(pt, c, maps);
  maps.soc_gain = 20;
  const ControlResult tight = RunRules(pt, c, maps);
  ASSERT_EQ(loose.status, ControlStatus::kOk);
  ASSERT_EQ(tight.status, ControlStatus::kOk);
  EXPECT_LT(std::abs(tight.delta_soc), std::abs(loose.delta_soc));
}

// As in ecms_test.cc: no gear within one shift of gear 2 drives 18 km/h.
TEST(RuleControllerTest, InfeasibleStageIsAValue) {
  const Powertrain pt = testing::BaselinePowertrain(DefaultModel());
  const DriveCycle c = DpCycle(pt, testing::TwoGearCycle());
  const RuleMaps maps = MapsOf(pt, c);
  const ControlResult r = RunRules(pt, testing::FlatCycle({0, 0, 5, 5}, "jump"), maps);
  EXPECT_EQ(r.status, ControlStatus::kInfeasible);
  EXPECT_EQ(r.infeasible_stage, 2);
  EXPECT_THAT(r.message, HasSubstr("rules: no feasible control at stage 2 (t = 2 s, 18.0 km/h)"));
}

}  // namespace
}  // namespace hevsize::engine
