// Copyright 2026 The hevsize Authors.
//
// ECMS (engine/control/ecms.h): option checks, the costate conversion by
// hand, ECMS at the DP's costate with k_p = 0 against the DP on a hand-made
// cycle, the monotonicity the tuning relies on, a charge-sustaining tune on
// the built-in cycle, determinism and an infeasible stage as a value.
#include "engine/control/ecms.h"

#include <cmath>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/cycle/builtin_cycle.h"
#include "engine/cycle/drive_cycle.h"
#include "engine/dp/dp_solver.h"
#include "engine/powertrain/achievable_trace.h"
#include "tests/test_support.h"

namespace hevsize::engine {
namespace {

using ::hevsize::testing::StatusIs;
using ::testing::HasSubstr;

TEST(EcmsOptionsTest, DefaultsAreValidAndEachBoundIsNamed) {
  EXPECT_TRUE(ValidateEcmsOptions(EcmsOptions{}).ok());
  EcmsOptions o;
  o.s0 = 0;
  EXPECT_THAT(ValidateEcmsOptions(o), StatusIs(StatusCode::kInvalidArgument, HasSubstr("EcmsOptions::s0 = 0 violates 0 < s0")));
  o = {};
  o.k_p = -1;
  EXPECT_THAT(ValidateEcmsOptions(o, "--"), StatusIs(StatusCode::kInvalidArgument, HasSubstr("--k_p = -1")));
  o = {};
  o.soc_tolerance = 0.2;
  EXPECT_THAT(ValidateEcmsOptions(o), StatusIs(StatusCode::kInvalidArgument, HasSubstr("soc_tolerance")));
  o = {};
  o.max_tuning_iterations = 0;
  EXPECT_THAT(ValidateEcmsOptions(o), StatusIs(StatusCode::kInvalidArgument, HasSubstr("max_tuning_iterations")));
  o = {};
  o.torque_controls = 1;
  EXPECT_THAT(ValidateEcmsOptions(o), StatusIs(StatusCode::kInvalidArgument, HasSubstr("torque_controls")));
  o = {};
  o.shift_penalty_g = NAN;
  EXPECT_THAT(ValidateEcmsOptions(o), StatusIs(StatusCode::kInvalidArgument, HasSubstr("shift_penalty_g")));
}

// s = -(dJ/dSOC) Q_lhv / (V_oc(SOC_0) C_b): Q_lhv = 43.1e6 J/kg = 43 100 J/g,
// C_b in coulombs. A unit of SOC stored saves fuel (dJ/dSOC < 0), and a
// diesel hybrid's equivalence factor lies between 1/0.45 * 0.7 ~ 1.5 and
// 1/0.3 ~ 3.5 (engine efficiency 30-45 %, electric round trip ~70 %).
TEST(EcmsCostateTest, IsTheDpSlopeConvertedToAnEquivalenceFactor) {
  const Powertrain pt = testing::BaselinePowertrain(DefaultModel());
  const DriveCycle c = DpCycle(pt, testing::StopAndGoCycle());
  const EcmsCostate cs = DpEquivalenceFactor(pt, c, DpOptions{});
  ASSERT_TRUE(cs.ok) << cs.message;
  EXPECT_EQ(cs.initial_gear, 1);
  EXPECT_LT(cs.dj_dsoc_g, 0);
  const double voc = pt.battery().OpenCircuitVoltage(0.6);
  const double cb = pt.battery().capacity_ah() * 3600;
  EXPECT_NEAR(cs.s, -cs.dj_dsoc_g * 43100.0 / (voc * cb), 1e-12 * cs.s);
  EXPECT_GT(cs.s, 1.5);
  EXPECT_LT(cs.s, 3.5);
}

// With k_p = 0 and s0 the DP's costate, ECMS makes the DP's stage choice to
// first order with the costate frozen at its stage-0 value; the fuel,
// corrected for SOC_N - SOC_0 at that price, is within 2 % of the DP's
// (the costate varies along the cycle, the DP's does not
// stay at its stage-0 value, and the control set is discrete).
TEST(EcmsTest, AtTheDpCostateWithoutFeedbackIsWithinTwoPercentOfTheDp) {
  const Powertrain pt = testing::BaselinePowertrain(DefaultModel());
  const DriveCycle c = DpCycle(pt, testing::StopAndGoCycle());
  const DpResult dp = DpSolver(DpOptions{}).Solve(pt, c);
  ASSERT_EQ(dp.termination, DpTermination::kOptimal) << dp.message;
  const EcmsCostate cs = DpEquivalenceFactor(pt, c, DpOptions{});
  ASSERT_TRUE(cs.ok);
  EcmsOptions o;
  o.k_p = 0;
  const ControlResult r = RunEcms(pt, c, o, cs.s);
  ASSERT_EQ(r.status, ControlStatus::kOk) << r.message;
  EXPECT_EQ(r.s0, cs.s);
  EXPECT_EQ(r.k_p, 0);
  EXPECT_EQ(r.correction_factor, cs.s);
  EXPECT_EQ(r.trajectory.size(), c.num_stages());
  EXPECT_NEAR(r.corrected_fuel_g, dp.fuel_g, 0.02 * dp.fuel_g);
  EXPECT_GE(r.final_soc, 0.4);
  EXPECT_LE(r.final_soc, 0.8);
}

// The tuning's premise: a dearer battery (higher s0) ends at a higher SOC.
TEST(EcmsTest, FinalSocGrowsWithTheEquivalenceFactor) {
  const Powertrain pt = testing::BaselinePowertrain(DefaultModel());
  const DriveCycle c = DpCycle(pt, BuiltinUrbanDeliveryCycle());
  EcmsOptions o;
  o.k_p = 0;
  const ControlResult cheap = RunEcms(pt, c, o, 1.8);
  const ControlResult dear = RunEcms(pt, c, o, 2.6);
  ASSERT_EQ(cheap.status, ControlStatus::kOk);
  ASSERT_EQ(dear.status, ControlStatus::kOk);
  EXPECT_LT(cheap.final_soc, 0.6);
  EXPECT_GT(dear.final_soc, 0.6);
}

TEST(EcmsTest, TuningIsChargeSustainingOnTheBuiltinCycle) {
  const Powertrain pt = testing::BaselinePowertrain(DefaultModel());
  const DriveCycle c = DpCycle(pt, BuiltinUrbanDeliveryCycle());
  for (double k_p : {4.0, 0.0}) {
    EcmsOptions o;
    o.k_p = k_p;
    const ControlResult r = TuneEcms(pt, c, o);
    ASSERT_EQ(r.status, ControlStatus::kOk) << "k_p " << k_p << ": " << r.message;
    EXPECT_LE(std::abs(r.final_soc - 0.6), 0.005) << "k_p " << k_p;
    EXPECT_EQ(r.delta_soc, r.final_soc - 0.6);
    EXPECT_GE(r.tuning_iterations, 1);
    EXPECT_LE(r.tuning_iterations, o.max_tuning_iterations);
    EXPECT_GT(r.start_s0, 1.5);  // the DP's costate
    // The tuned run is the run at the tuned s0.
    const ControlResult again = RunEcms(pt, c, o, r.s0);
    EXPECT_EQ(again.fuel_g, r.fuel_g);
  }
}

// A tuning whose last run stops infeasible near SOC_0 is not done while the
// run it keeps (the best feasible one) is far from SOC_0: a large pack (the
// ECMS study's optimum on C-WTVC, 130 kWh) once came back kOk with SOC_N =
// 0.745. Whatever the outcome, kOk means |SOC_N - SOC_0| <= the tolerance.
TEST(EcmsTest, OkIsAlwaysChargeSustaining) {
  const std::string path = testing::SharedFile("cycles/cwtvc.csv");
  if (path.empty()) GTEST_SKIP() << "../shared/cycles/cwtvc.csv not found";
  const DriveCycle cwtvc = ReadCycleCsv(path).value();
  const DesignVariables d = ParseDesignOverrides(
      "mot_tor=1.0012505282159418,mot_spd=1.57375,motorp=0.6875039576033417,vdscale=1.32998842023062,"
      "sscale=1.1737507129335625,bat_num=2.9687505401011838,bat_ah=2.3437181340301576,i0=3.875025054770126").value();
  const Powertrain pt = Powertrain::Create(DefaultModel(), d).value();
  const ControlResult r = TuneEcms(pt, DpCycle(pt, cwtvc), EcmsOptions{});
  if (r.status == ControlStatus::kOk) {
    EXPECT_LE(std::abs(r.delta_soc), 0.005);
  } else {
    EXPECT_THAT(r.message, HasSubstr("ECMS tuning"));
  }
  // Here no feasible run is within the tolerance: the tuning fails, naming
  // the closest run (the 0.745 one).
  EXPECT_NE(r.status, ControlStatus::kOk) << r.message;
}

TEST(EcmsTest, NotChargeSustainingWhenTheIterationsRunOut) {
  const Powertrain pt = testing::BaselinePowertrain(DefaultModel());
  const DriveCycle c = DpCycle(pt, BuiltinUrbanDeliveryCycle());
  EcmsOptions o;
  o.k_p = 0;
  o.start_from_dp_costate = false;
  o.s0 = 1.0;  // far from the ~2.3 that sustains the charge
  o.max_tuning_iterations = 2;
  const ControlResult r = TuneEcms(pt, c, o);
  EXPECT_EQ(r.status, ControlStatus::kNotChargeSustaining);
  EXPECT_EQ(r.tuning_iterations, 2);
  EXPECT_THAT(r.message, HasSubstr("after 2 runs"));
  EXPECT_THAT(r.message, HasSubstr("raise k_p, max_tuning_iterations or soc_tolerance"));
}

TEST(EcmsTest, IsDeterministic) {
  const Powertrain pt = testing::BaselinePowertrain(DefaultModel());
  const DriveCycle c = DpCycle(pt, BuiltinUrbanDeliveryCycle());
  const ControlResult a = RunEcms(pt, c, EcmsOptions{}, 2.2);
  const ControlResult b = RunEcms(pt, c, EcmsOptions{}, 2.2);
  EXPECT_EQ(a.fuel_g, b.fuel_g);
  EXPECT_EQ(a.trajectory.soc, b.trajectory.soc);
  EXPECT_EQ(a.trajectory.gear, b.trajectory.gear);
  EXPECT_EQ(a.trajectory.motor_torque_nm, b.trajectory.motor_torque_nm);
}

// 0 -> 5 m/s at 5 m/s^2 after a second at standstill: stage 1 (9 km/h)
// only gear 2 drives (gear 1 over-speeds the motor); stage 2 (18 km/h)
// needs gear 4 or higher, but from gear 2 only gears 1..3 are allowed, and
// they over-speed the motor (gear 3: 283 rad/s).
TEST(EcmsTest, InfeasibleStageIsAValue) {
  const Powertrain pt = testing::BaselinePowertrain(DefaultModel());
  const ControlResult r = RunEcms(pt, testing::FlatCycle({0, 0, 5, 5}, "jump"), EcmsOptions{}, 2.2);
  EXPECT_EQ(r.status, ControlStatus::kInfeasible);
  EXPECT_EQ(r.infeasible_stage, 2);
  EXPECT_EQ(r.trajectory.size(), 2);
  EXPECT_EQ(r.trajectory.gear[1], 2);
  EXPECT_THAT(r.message, HasSubstr("ecms: no feasible control at stage 2 (t = 2 s, 18.0 km/h)"));
}

}  // namespace
}  // namespace hevsize::engine
