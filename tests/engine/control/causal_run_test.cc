// Copyright 2026 The hevsize Authors.
//
// CausalRun (engine/control/causal_run.h): engine starts by hand, the fuel
// correction of Finish() replayed from the stage tables, the initial gear,
// and an infeasible stage as a value.
#include "engine/control/causal_run.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/powertrain/model_parameters.h"
#include "tests/test_support.h"

namespace hevsize::engine {
namespace {

using ::testing::HasSubstr;

TEST(CountEngineStartsTest, CountsOffToOnTransitions) {
  DpTrajectory tr;
  // off, on, on, off, on, off: two starts.
  tr.engine_torque_nm = {0, 5, 5, 0, 3, 0};
  EXPECT_EQ(CountEngineStarts(tr), 2);
  // On at stage 0 counts (the truck starts with the engine off), then off.
  tr.engine_torque_nm = {4, 0};
  EXPECT_EQ(CountEngineStarts(tr), 1);
  tr.engine_torque_nm = {};
  EXPECT_EQ(CountEngineStarts(tr), 0);
}

TEST(CausalRunTest, StandstillStartIsGearOneAndMovingStartIsAnyGear) {
  const Powertrain pt = testing::BaselinePowertrain(DefaultModel());
  const DriveCycle still = testing::FlatCycle({0, 1, 2}, "still");
  const DriveCycle moving = testing::FlatCycle({10, 10, 10}, "moving");
  CausalRun a(pt, still, 11);
  EXPECT_EQ(a.initial_gear(), 1);
  EXPECT_TRUE(a.GearAllowed(0, 1));
  EXPECT_TRUE(a.GearAllowed(0, 2));
  EXPECT_FALSE(a.GearAllowed(0, 3));  // two shifts from gear 1
  CausalRun b(pt, moving, 11);
  EXPECT_EQ(b.initial_gear(), 0);
  EXPECT_TRUE(b.GearAllowed(0, 9));  // 36 km/h in 9th: no over-speed
}

// One stage at 36 km/h in gear 9, the first (most charging) control: the
// figures of Finish(s_c = 2) replayed by hand from the stage table:
//   corrected = fuel - 2 * (SOC_1 - SOC_0) * V_oc(SOC_0) * C_b / (43.1e6 / 1000).
TEST(CausalRunTest, FinishCorrectsTheFuelForTheSocChange) {
  const Powertrain pt = testing::BaselinePowertrain(DefaultModel());
  const DriveCycle c = testing::FlatCycle({10, 10}, "one");
  CausalRun run(pt, c, 11);
  const int g = 9, ctl = 0;
  const ControlStep step = run.Try(0, g, ctl);
  ASSERT_TRUE(step.feasible);
  EXPECT_LT(step.current_a, 0);  // charging
  run.Drive(0, g, ctl, step);
  const ControlResult r = run.Finish("test", 2.0);
  const double fuel = run.controls().fuel_g(0, g - 1)[ctl];
  const double soc0 = 0.6;
  const double de = (step.soc_next - soc0) * pt.battery().OpenCircuitVoltage(soc0) * pt.battery().capacity_c();
  EXPECT_EQ(r.status, ControlStatus::kOk);
  EXPECT_DOUBLE_EQ(r.fuel_g, fuel);
  EXPECT_NEAR(r.corrected_fuel_g, fuel - 2.0 * de / 43100.0, 1e-9);
  EXPECT_DOUBLE_EQ(r.final_soc, step.soc_next);
  EXPECT_GT(r.final_soc, soc0);
  EXPECT_EQ(r.trajectory.size(), 1);
  EXPECT_EQ(r.trajectory.gear[0], 9);
  EXPECT_EQ(r.trajectory.shift[0], 0);  // a moving start: no shift
  EXPECT_EQ(r.engine_starts, 1);
  EXPECT_TRUE(r.has_wear);  // hevsize-2027
  EXPECT_GT(r.wear.damage, 0);
}

// 4 m/s in gear 9 (a moving start), braking to 2 m/s (mean 3 m/s: gear 6
// is the highest above idle), then 2 m/s. The cap is the highest gear with
// i_g i_0 omega_wheel >= omega_idle; from gear 9 on that braking stage only
// the downshift to 8 is allowed. At standstill the cap is 1.
TEST(CausalRunTest, SlowingDownForcesDownshifts) {
  const Powertrain pt = testing::BaselinePowertrain(DefaultModel());
  const DriveCycle c = testing::FlatCycle({4, 4, 2, 2}, "brake");
  CausalRun run(pt, c, 11);
  const ControlStep s0 = run.Try(0, 9, 0);
  ASSERT_TRUE(s0.feasible);
  run.Drive(0, 9, 0, s0);
  ASSERT_LE(run.controls().wheel_torque_nm(1), 0);  // braking
  const double w = run.controls().wheel_speed_rad_s(1);
  int cap = 1;
  for (int g = 1; g <= 9; ++g) {
    if (pt.Ratio(g) * w >= pt.engine().idle_speed_rad_s()) cap = g;
  }
  EXPECT_EQ(run.DecelerationGearCap(1), cap);
  ASSERT_LT(cap, 8);
  EXPECT_FALSE(run.GearAllowed(1, 9));
  EXPECT_TRUE(run.GearAllowed(1, 8));
  const DriveCycle stopped = testing::FlatCycle({0, 0}, "still");
  CausalRun still(pt, stopped, 11);
  EXPECT_EQ(still.DecelerationGearCap(0), 1);
}

// 0 -> 5 m/s at 5 m/s^2 after a second at standstill: at stage 1 (9 km/h)
// gear 1 over-speeds the motor and gear 3 is two shifts from gear 1; the
// message of a stage with no control names it.
TEST(CausalRunTest, InfeasibleStageIsAValueNamingTheStage) {
  const Powertrain pt = testing::BaselinePowertrain(DefaultModel());
  const DriveCycle c = testing::FlatCycle({0, 0, 5, 5}, "jump");
  CausalRun run(pt, c, 11);
  EXPECT_FALSE(run.GearAllowed(1, 1));
  EXPECT_TRUE(run.GearAllowed(1, 2));
  EXPECT_FALSE(run.GearAllowed(1, 3));
  const ControlResult r = run.Infeasible(1, "test");
  EXPECT_EQ(r.status, ControlStatus::kInfeasible);
  EXPECT_EQ(r.infeasible_stage, 1);
  EXPECT_THAT(r.message, HasSubstr("stage 1 (t = 1 s"));
  EXPECT_THAT(r.message, HasSubstr("gear 1"));
  EXPECT_STREQ(ControlStatusName(r.status), "INFEASIBLE");
}

}  // namespace
}  // namespace hevsize::engine
