// Copyright 2026 The hevsize Authors.
#include "engine/powertrain/performance.h"

#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/cycle/builtin_cycle.h"
#include "engine/cycle/drive_cycle.h"
#include "engine/powertrain/design_variables.h"
#include "engine/powertrain/driveline.h"
#include "engine/powertrain/model_parameters.h"
#include "engine/powertrain/powertrain.h"
#include "engine/powertrain/vehicle.h"
#include "engine/powertrain/achievable_trace.h"
#include "tests/test_support.h"

namespace hevsize::engine {
namespace {

using ::testing::HasSubstr;

Powertrain Make(const DesignVariables& d) {
  StatusOr<Powertrain> pt = Powertrain::Create(PaperModel(), d);
  HEVSIZE_CHECK(pt.ok()) << pt.status().ToString();
  return *std::move(pt);
}

DesignVariables Design(const std::string& text) {
  StatusOr<DesignVariables> d = ParseDesignOverrides(text);
  HEVSIZE_CHECK(d.ok()) << d.status().ToString();
  return *d;
}

// The designs of the tests below.
DesignVariables SmallMotor() { return Design("mot_tor=0.3,motorp=0.5"); }
DesignVariables HighFinalDrive() { return Design("i0=8"); }
DesignVariables SmallEngine() { return Design("vdscale=0.7"); }

// An integration independent of AccelerationTime: explicit Euler in time,
//   M_r dv/dt = max_g F_g(v) - F_road(v),  dt = 1e-3 s, from rest,
// with linear interpolation of the crossing of the target speed.
double EulerAccelerationTime(const Powertrain& pt, double target) {
  const VehicleParameters& veh = pt.params().vehicle;
  const double mr = veh.effective_mass_kg();
  constexpr double kDt = 1e-3;
  double v = 0, t = 0;
  while (t < 1000) {
    const double a = (MaxTractiveForce(pt, v, 0.6) - SteadyResistanceForce(veh, v, 0.0)) / mr;
    if (!(a > 0)) return std::numeric_limits<double>::infinity();
    if (v + a * kDt >= target) return t + (target - v) / a;
    v += a * kDt;
    t += kDt;
  }
  return std::numeric_limits<double>::infinity();
}

// alpha = asin(Q/sqrt(1 + c_r^2)) - atan(c_r), Q = (F - 0.5*rho*Cd*A*v^2)/(M*g): tan(alpha).
double GradeFromForce(double force_n, double v) {
  const double q = (force_n - 3.36 * v * v) / (16000 * 9.81);
  return std::tan(std::asin(q / std::sqrt(1 + 0.008 * 0.008)) - std::atan(0.008));
}

DriveCycle MakeCycle(std::vector<double> t, std::vector<double> v) {
  DriveCycle c;
  c.name = "hand";
  c.source = "test";
  c.time_step_s = t.size() > 1 ? t[1] - t[0] : 1.0;
  c.grade.assign(t.size(), 0.0);
  c.time_s = std::move(t);
  c.speed_mps = std::move(v);
  return c;
}

constexpr double kMph = 0.44704;          // m/s per mph
constexpr double kSixMph = 6 * 0.44704;   // 2.68224 m/s

// --------------------------------------------------------------- top speed

TEST(TopSpeedTest, BaselineIsLimitedByMotorOverSpeedInNinthGear) {
  const Powertrain pt = Make(BaselineDesign());
  // v = Ms*r_w/(i_g9*i0) = 251.327412*0.5/(1.00*4.769) = 26.350117 m/s = 58.9435 mph
  const double v_os = 80 * kPi * 0.5 / 4.769;
  EXPECT_NEAR(v_os, 26.350116616, 1e-8);
  EXPECT_NEAR(TopSpeed(pt), v_os, 1e-6);
  EXPECT_NEAR(TopSpeed(pt) / kMph, 58.9435, 1e-4);
  // Just below it the truck still has plenty of surplus in gear 9:
  // omega_in = 251.327 (2400 rpm): T_e = 611, T_m = min(600, 94000/251.327 = 374.0141) -> 985.0141 N*m
  // T_w = 4.4871521*985.0141 - 0.05*251.3274 = 4419.9087 - 12.5664 = 4407.3423 N*m -> F = 8814.684 N
  // F_road = 1255.68 + 3.36*26.3501^2 = 1255.68 + 2332.92 = 3588.6 N
  EXPECT_NEAR(MaxTractiveForce(pt, v_os * (1 - 1e-9), 0.6), 8814.684, 1e-3);
  EXPECT_NEAR(SteadyResistanceForce(pt.params().vehicle, v_os, 0.0), 3588.6, 0.1);
  // Just above it every gear over-speeds the motor: no tractive force at all.
  EXPECT_EQ(MaxTractiveForce(pt, v_os * (1 + 1e-9), 0.6), 0.0);
}

TEST(TopSpeedTest, OtherOverSpeedLimitedDesigns) {
  // i0 = 8: v = 251.327412*0.5/8 = 15.707963 m/s = 35.1377 mph (< 50 mph)
  EXPECT_NEAR(TopSpeed(Make(HighFinalDrive())), 80 * kPi * 0.5 / 8, 1e-6);
  EXPECT_NEAR(TopSpeed(Make(HighFinalDrive())) / kMph, 35.1377, 1e-4);
  // The small motor and the small engine still reach the over-speed limit 26.350117 m/s.
  EXPECT_NEAR(TopSpeed(Make(SmallMotor())), 80 * kPi * 0.5 / 4.769, 1e-6);
  EXPECT_NEAR(TopSpeed(Make(SmallEngine())), 80 * kPi * 0.5 / 4.769, 1e-6);
}

TEST(TopSpeedTest, PaperOptimumIsPowerLimited) {
  const Powertrain pt = Make(PaperOptimumDesign());
  // Over-speed would be at 251.327*0.5/3.3 = 38.0799 m/s; power runs out first:
  // at v = 37.80928 m/s in gear 9: omega_in = 3.3*75.61855 = 249.5412 rad/s (2382.94 rpm)
  //   T_e = 1.05*(672.8 + (182.94/200)*(611 - 672.8)) = 1.05*616.2705 = 647.0840 N*m
  //   T_m = min(978, 83002/249.5412 = 332.6184, battery 105840*0.9/249.5412 = 381.7) = 332.6184 N*m
  //   T_w = 0.9409*3.3*979.7024 - 0.05*249.5412 = 3042.0425 - 12.4771 = 3029.4697 N*m -> F = 6058.939 N
  //   F_road = 1255.68 + 3.36*37.80928^2 = 1255.68 + 4803.259 = 6058.939 N   (balance)
  // 37.80928 m/s = 84.5769 mph
  const double top = TopSpeed(pt);
  EXPECT_NEAR(top, 37.809277, 1e-5);
  EXPECT_NEAR(top / kMph, 84.5769, 1e-3);
  EXPECT_NEAR(MaxTractiveForce(pt, top, 0.6), 6058.939, 1e-3);
  EXPECT_GE(MaxTractiveForce(pt, top - 1e-6, 0.6), SteadyResistanceForce(pt.params().vehicle, top - 1e-6, 0));
  EXPECT_LT(MaxTractiveForce(pt, top + 1e-6, 0.6), SteadyResistanceForce(pt.params().vehicle, top + 1e-6, 0));
}

// ------------------------------------------------------------- gradeability

TEST(GradeabilityTest, BaselineByHandInGearTwo) {
  const Powertrain pt = Make(BaselineDesign());
  // v = 6 mph = 2.68224 m/s, wheel 5.36448 rad/s.
  // Gear 1: omega_in = 57.75259*5.36448 = 309.81 rad/s > Ms: infeasible.
  // Gear 2: omega_in = 38.53352*5.36448 = 206.7123 rad/s (1973.96 rpm)
  //   T_e,max = 822.3 + ((1973.96 - 1800)/200)*(740.1 - 822.3) = 822.3 - 71.4963 = 750.8037 N*m
  //   T_m = min(600, 94000/206.7123 = 454.7383) = 454.7383 (battery: 168000*0.9/206.71 = 731.45)
  //   T_w = 0.9409*38.53352*1205.5420 - 0.05*206.7123 = 43708.357 - 10.336 = 43698.022 N*m
  //   F = T_w/0.5 = 87396.043 N
  // Gear 3 (1448.7 rpm, 900 + 600 N*m): F = (0.9409*28.28017*1500 - 0.05*151.708)/0.5 = 79811.27 N < gear 2.
  EXPECT_NEAR(pt.Capability(2, kSixMph / 0.5, 0.6).max_wheel_torque_nm / 0.5, 87396.043, 1e-3);
  EXPECT_NEAR(pt.Capability(3, kSixMph / 0.5, 0.6).max_wheel_torque_nm / 0.5, 79811.265, 1e-3);
  EXPECT_NEAR(MaxTractiveForce(pt, kSixMph, 0.6), 87396.043, 1e-3);
  // Q = (87396.043 - 3.36*2.68224^2)/(16000*9.81) = (87396.043 - 24.1732)/156960 = 0.5566505
  // alpha = asin(0.5566505/sqrt(1.000064)) - atan(0.008) = 0.5903270 - 0.0079998 = 0.5823272
  // tan(alpha) = 0.6585 -> 65.850 %
  EXPECT_NEAR(Gradeability(pt, kSixMph), 0.6584997, 1e-6);
}

// Model spec section 13.3 (hevsize-2027): the drive axle transmits at most
// mu*phi_d*M*g*cos(alpha) = 0.8*0.65*156 960*cos(alpha) N (81.619 kN flat). At
// 6 mph: A = 0.52 - 0.008 = 0.512, aero/(M g) = 24.1732/156 960 = 1.54009e-4,
//   alpha = acos(1.54009e-4/sqrt(1 + 0.512^2)) - atan2(1, 0.512) = 0.4730 rad,
//   tan(alpha) = 0.511827 -> 51.18 % (the spec's "about 51 %"), below the
//   machines' 65.85 %.
TEST(GradeabilityTest, TractionLimitsTheBaselineUnderHevsize2027) {
  StatusOr<Powertrain> pt = Powertrain::Create(*ModelForProfile("hevsize-2027"), BaselineDesign());
  ASSERT_TRUE(pt.ok()) << pt.status().ToString();
  EXPECT_NEAR(TractionLimitForce(*pt, 0.0), 81619.2, 1e-6);
  EXPECT_NEAR(TractionLimitForce(*pt, 0.3), 81619.2 / std::sqrt(1.09), 1e-6);
  EXPECT_NEAR(Gradeability(*pt, kSixMph), 0.5118269907, 1e-9);
  // The machines alone would give 87.4 kN at 6 mph; the axle caps it.
  EXPECT_NEAR(MachineTractiveForce(*pt, kSixMph, 0.6), 87396.043, 1e-3);
  EXPECT_NEAR(MaxTractiveForce(*pt, kSixMph, 0.6), 81619.2, 1e-6);
  // hevsize-2026 has no traction limit: the paper's 65.85 %.
  StatusOr<Powertrain> old = Powertrain::Create(*ModelForProfile("hevsize-2026"), BaselineDesign());
  ASSERT_TRUE(old.ok());
  EXPECT_TRUE(std::isinf(TractionLimitForce(*old, 0.0)));
  EXPECT_NEAR(Gradeability(*old, kSixMph), 0.6584997, 1e-6);
  // A weak design stays machine-limited: the same grade as under hevsize-2026
  // (the same mass model), below the axle's limit.
  StatusOr<Powertrain> weak = Powertrain::Create(*ModelForProfile("hevsize-2027"), SmallMotor());
  StatusOr<Powertrain> weak_old = Powertrain::Create(*ModelForProfile("hevsize-2026"), SmallMotor());
  ASSERT_TRUE(weak.ok() && weak_old.ok());
  EXPECT_LT(Gradeability(*weak, kSixMph), 0.5);
  EXPECT_EQ(Gradeability(*weak, kSixMph), Gradeability(*weak_old, kSixMph));
}

TEST(GradeabilityTest, OtherDesigns) {
  // Paper optimum: best gear 1 (omega_in = 39.963*5.36448 = 214.38 rad/s, 2047.2 rpm):
  //   T_e = 1.05*(740.1 - (47.185/200)*67.3) = 1.05*724.2224 = 760.4334, T_m = 83002/214.38 = 387.1710
  //   F = (0.9409*39.963*1147.6044 - 0.05*214.381)/0.5 = 86281.13 N; Q = 0.5495474 -> tan = 0.646345
  EXPECT_NEAR(MaxTractiveForce(Make(PaperOptimumDesign()), kSixMph, 0.6), 86281.134, 1e-3);
  EXPECT_NEAR(Gradeability(Make(PaperOptimumDesign()), kSixMph), 0.6463450, 1e-6);
  // Small motor: gear 2, T_m = 180: F = (0.9409*38.53352*930.8037 - 10.336)/0.5 = 67474.12 N -> 0.466117
  EXPECT_NEAR(Gradeability(Make(SmallMotor()), kSixMph), 0.4661165, 1e-6);
  // i0 = 8: gears 1-3 over-speed; gear 4: omega_in = 35.36*5.36448 = 189.688 (1811.4 rpm)
  //   T_e = 822.3 - (11.387/200)*82.2 = 817.6199, T_m = 94000/189.688 = 495.5506
  //   F = (0.9409*35.36*1313.1705 - 0.05*189.688)/0.5 = 87359.98 N -> 0.658103
  EXPECT_NEAR(Gradeability(Make(HighFinalDrive()), kSixMph), 0.6581033, 1e-6);
  // vdscale 0.7: gear 2, T_e = 0.7*750.8037 = 525.5626: F = 71063.28 N -> 0.497513
  EXPECT_NEAR(Gradeability(Make(SmallEngine()), kSixMph), 0.4975127, 1e-6);
  // The formula in the test agrees with the model for each.
  for (const DesignVariables& d :
       {BaselineDesign(), PaperOptimumDesign(), SmallMotor(), HighFinalDrive(), SmallEngine()}) {
    const Powertrain pt = Make(d);
    EXPECT_NEAR(Gradeability(pt, kSixMph), GradeFromForce(MaxTractiveForce(pt, kSixMph, 0.6), kSixMph), 1e-9);
  }
}

// Regression: Gradeability() once formed the aero term as
//   SteadyResistanceForce(v, 0) - M*g*c_r,
// which is only the aero drag for v > 0: at v = 0 SteadyResistanceForce drops
// rolling resistance ([v > 0] = 0) and the subtraction left -M*g*c_r, so the
// rolling resistance was credited to the truck instead of charged. The spec's
// grade formula (section 7) has no [v > 0] factor:
//   F = M*g*(c_r*cos(a) + sin(a)) + 0.5*rho*Cd*A*v^2.
// Baseline at v = 0: F = 0.9409*57.75259*(450 + 600)/0.5 = 114112.765 N (gear 1, engine at idle)
//   spec: Q = 114112.765/156960 = 0.7270181, alpha = asin(0.7270181/1.000032) - 0.0079998 = 0.8059354,
//         tan = 1.041942
//   the old code: Q = (114112.765 + 1255.68)/156960 = 0.7350181 -> tan = 1.066696
TEST(GradeabilityTest, AtStandstillChargesRollingResistance) {
  const Powertrain pt = Make(BaselineDesign());
  EXPECT_NEAR(MaxTractiveForce(pt, 0.0, 0.6), 114112.765, 1e-3);
  EXPECT_NEAR(Gradeability(pt, 0.0), 1.041942, 1e-6);
}

TEST(GradeabilityTest, ZeroGradeAtTopSpeed) {
  // Where the tractive force equals the flat-road resistance the grade is 0.
  const Powertrain pt = Make(PaperOptimumDesign());
  EXPECT_NEAR(Gradeability(pt, TopSpeed(pt)), 0.0, 1e-7);
}

// -------------------------------------------------------------- acceleration

TEST(AccelerationTimeTest, AgreesWithAnIndependentEulerIntegration) {
  const double target = 50 * kMph;  // 22.352 m/s
  struct Case {
    const char* label;
    DesignVariables design;
    double approx_s;  // from the Euler integration (to 0.01 s)
  };
  const Case cases[] = {
      {"baseline", BaselineDesign(), 20.36},
      {"paper optimum", PaperOptimumDesign(), 20.73},
      {"small motor", SmallMotor(), 27.72},
      {"vdscale 0.7", SmallEngine(), 26.18},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.label);
    const Powertrain pt = Make(c.design);
    const double reference = EulerAccelerationTime(pt, target);
    const double t = AccelerationTime(pt, target);
    EXPECT_NEAR(t, reference, 0.002 * reference);  // 0.2 %
    EXPECT_NEAR(t, c.approx_s, 0.01);
  }
}

TEST(AccelerationTimeTest, UnreachableTargetIsInfinite) {
  // i0 = 8 tops out at 35.14 mph, so 0-50 mph never ends.
  EXPECT_TRUE(std::isinf(AccelerationTime(Make(HighFinalDrive()), 50 * kMph)));
  // But 0-30 mph (13.4112 m/s) works, and agrees with Euler.
  const Powertrain pt = Make(HighFinalDrive());
  const double t = AccelerationTime(pt, 30 * kMph);
  EXPECT_TRUE(std::isfinite(t));
  EXPECT_NEAR(t, EulerAccelerationTime(pt, 30 * kMph), 0.002 * t);
}

TEST(AccelerationTimeTest, ConstantForceLaunchByHand) {
  // Over the first 0.1 m/s the baseline is in gear 1 at its standstill force,
  // F(0) = 0.9409*57.75259*(450 + 600)/0.5 = 114112.77 N; the road asks 1255.68 N (v > 0),
  // so t(0 -> 0.1 m/s) ~ M_r*dv/(F - F_road) = 16120*0.1/112857.09 = 0.0142836 s
  // (the viscous loss, 0.05*omega_in <= 0.6 N*m at the input, changes it by < 1e-5 relative).
  const Powertrain pt = Make(BaselineDesign());
  EXPECT_NEAR(MaxTractiveForce(pt, 0.0, 0.6), 0.9409 * 57.75259 * 1050 / 0.5, 1e-6);
  EXPECT_NEAR(AccelerationTime(pt, 0.1), 0.0142836, 1e-6);
}

// ------------------------------------------------------------------- cycle

TEST(CheckCycleTest, HandMadeCycleThatAsksTooMuch) {
  const Powertrain pt = Make(BaselineDesign());
  // Samples at t = 10, 11, 12 s: v = 5, 5, 15 m/s.
  // Stage 0: v = 5, a = 0: F = 1255.68 + 3.36*25 = 1339.68 N (easily followed).
  // Stage 1: v = 10, a = 10 m/s^2: F = 16120*10 + 1255.68 + 336 = 162791.68 N,
  //   P asked = F*v = 1627916.8 W = 1627.9 kW.
  //   Best gear at 10 m/s (wheel 20 rad/s): gears 1-5 over-speed (gear 5: 320.5 rad/s);
  //   gear 6: omega_in = 11.49329*20 = 229.8658 rad/s (2195.06 rpm),
  //     T_e = 740.1 - (195.06/200)*67.3 = 674.4619, T_m = min(600, 94000/229.8658 = 408.9345) = 408.9345
  //     T_w = 0.9409*11.49329*1083.3964 - 0.05*229.8658 = 11715.90 - 11.49 = 11704.41 N*m -> F = 23408.82 N
  //   gear 7 (1603 rpm): F = 23024.38 N < gear 6.
  //   P available = 23408.82*10 = 234088.2 W = 234.1 kW
  const DriveCycle c = MakeCycle({10, 11, 12}, {5, 5, 15});
  const CycleFollowability r = CheckCycle(pt, c);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.first_failing_stage, 1);
  EXPECT_EQ(r.failing_stages, 1);
  EXPECT_NEAR(r.time_s, 11.0, 1e-12);
  EXPECT_NEAR(r.speed_mps, 10.0, 1e-12);
  EXPECT_NEAR(r.power_asked_w, 1627916.8, 1e-6);
  EXPECT_NEAR(r.power_available_w, 234088.176, 1e-3);
  // Deficit: 162791.68 - 23408.82 = 139382.86 N; in power (162791.68 - 23408.82)*10 = 1393828.6 W
  EXPECT_NEAR(r.max_force_deficit_n, 139382.862, 1e-3);
  EXPECT_NEAR(r.max_power_deficit_w, 1393828.62, 1e-2);
  EXPECT_EQ(r.reason, "stage 1 (t = 11 s, v = 36.0 km/h) asks 1627.9 kW at the wheel; the best gear gives 234.1 kW");
}

TEST(CheckCycleTest, FollowableCycleHasNegativeDeficit) {
  const Powertrain pt = Make(BaselineDesign());
  // Stage 0: v = 5, a = 0: F = 1339.68 N; the best gear at 5 m/s gives far more, so the deficit < 0.
  const CycleFollowability r = CheckCycle(pt, MakeCycle({0, 1}, {5, 5}));
  EXPECT_TRUE(r.ok);
  EXPECT_EQ(r.first_failing_stage, -1);
  EXPECT_EQ(r.failing_stages, 0);
  EXPECT_TRUE(r.reason.empty());
  EXPECT_NEAR(r.max_force_deficit_n, 1339.68 - MaxTractiveForce(pt, 5.0, 0.6), 1e-6);
  EXPECT_LT(r.max_force_deficit_n, 0.0);
}

TEST(CheckCycleTest, BrakingStagesAreAlwaysFollowable) {
  const Powertrain pt = Make(SmallMotor());
  // v = 20, 15, 10 m/s: a = -5 m/s^2; stage 0: F = -80600 + 1255.68 + 3.36*17.5^2 = -78315.32 N,
  // stage 1: -80600 + 1255.68 + 3.36*12.5^2 = -78819.32 N. Both far beyond regeneration, the
  // friction brake takes the rest.
  const CycleFollowability r = CheckCycle(pt, MakeCycle({0, 1, 2}, {20, 15, 10}));
  EXPECT_TRUE(r.ok) << r.reason;
  EXPECT_EQ(r.failing_stages, 0);
  // No traction stage: the deficit is 0 by definition.
  EXPECT_EQ(r.max_force_deficit_n, 0.0);
  EXPECT_EQ(r.max_power_deficit_w, 0.0);
}

TEST(CheckCycleTest, StandstillStagesAskNothing) {
  const Powertrain pt = Make(BaselineDesign());
  const CycleFollowability r = CheckCycle(pt, MakeCycle({0, 1, 2}, {0, 0, 0}));
  EXPECT_TRUE(r.ok);
  EXPECT_EQ(r.max_force_deficit_n, 0.0);
}

TEST(CheckCycleTest, OverSpeedInEveryGearFailsEvenWhenBraking) {
  const Powertrain pt = Make(BaselineDesign());
  // v = 32 -> 28 m/s: mean 30 m/s, gear 9: omega_in = 4.769*60 = 286.14 rad/s > 251.33: no gear.
  const CycleFollowability r = CheckCycle(pt, MakeCycle({0, 1}, {32, 28}));
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.first_failing_stage, 0);
  EXPECT_EQ(r.power_available_w, 0.0);
  EXPECT_EQ(r.reason, "stage 0 (t = 0 s, v = 108.0 km/h): the motor over-speeds in every gear");
  // The constraint value must then say "violated".
  EXPECT_GT(r.max_force_deficit_n, 0.0);
}

TEST(CheckCycleTest, CountsEveryFailingStageButReportsTheFirst) {
  const Powertrain pt = Make(BaselineDesign());
  // Stage 0 (5 -> 15) and stage 2 (15 -> 25) ask 10 m/s^2; stage 1 holds 15 m/s.
  const CycleFollowability r = CheckCycle(pt, MakeCycle({0, 1, 2, 3}, {5, 15, 15, 25}));
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.first_failing_stage, 0);
  EXPECT_EQ(r.failing_stages, 2);
}

TEST(CheckCycleTest, SmallMotorAndSmallEngineFollowTheBuiltinCycle) {
  // The built-in cycle tops out at 78 km/h = 21.67 m/s < 26.35 m/s (over-speed at i0 = 4.769)
  // and asks at most 0.55 m/s^2; both weak designs can follow it.
  const DriveCycle cycle = BuiltinUrbanDeliveryCycle();
  for (const DesignVariables& d : {SmallMotor(), SmallEngine()}) {
    const CycleFollowability r = CheckCycle(Make(d), cycle);
    EXPECT_TRUE(r.ok) << FormatDesign(d) << ": " << r.reason;
    EXPECT_LT(r.max_force_deficit_n, 0.0);
  }
}

TEST(CheckCycleTest, HighFinalDriveFailsCwtvcWithOverSpeed) {
  HEVSIZE_REQUIRE_SHARED_FILE(path, "cycles/cwtvc.csv");
  const StatusOr<DriveCycle> c = ReadCycleCsv(path);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  // C-WTVC peaks at 87.8 km/h = 24.39 m/s > the i0 = 8 over-speed limit 15.708 m/s (56.5 km/h).
  const CycleFollowability r = CheckCycle(Make(HighFinalDrive()), *c);
  EXPECT_FALSE(r.ok);
  EXPECT_GT(r.speed_mps, 80 * kPi * 0.5 / 8);
  EXPECT_THAT(r.reason, HasSubstr("the motor over-speeds in every gear"));
  EXPECT_GT(r.max_force_deficit_n, 0.0);
}

TEST(CheckCycleTest, PaperOptimumFollowsBuiltinAndCwtvc) {
  const Powertrain pt = Make(PaperOptimumDesign());
  const CycleFollowability builtin = CheckCycle(pt, BuiltinUrbanDeliveryCycle());
  EXPECT_TRUE(builtin.ok) << builtin.reason;
  EXPECT_LT(builtin.max_force_deficit_n, 0.0);
  HEVSIZE_REQUIRE_SHARED_FILE(path, "cycles/cwtvc.csv");
  const StatusOr<DriveCycle> c = ReadCycleCsv(path);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  const CycleFollowability cwtvc = CheckCycle(pt, *c);
  EXPECT_TRUE(cwtvc.ok) << cwtvc.reason;
  EXPECT_LT(cwtvc.max_force_deficit_n, 0.0);
}

// ------------------------------------------------------ EvaluatePerformance

const ConstraintCheck* FindCheck(const PerformanceReport& r, const std::string& name) {
  for (const ConstraintCheck& c : r.checks) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

TEST(EvaluatePerformanceTest, BaselineOnTheBuiltinCycle) {
  const DriveCycle cycle = BuiltinUrbanDeliveryCycle();
  const PerformanceReport r = EvaluatePerformance(Make(BaselineDesign()), &cycle);
  ASSERT_EQ(r.checks.size(), 5u);
  EXPECT_TRUE(r.cycle_checked);
  EXPECT_TRUE(r.feasible);
  EXPECT_TRUE(r.violations.empty());
  // DOH = 94/249 = 0.377510
  EXPECT_NEAR(r.doh, 0.37751004, 1e-8);
  EXPECT_EQ(r.checks[0].name, "doh");
  EXPECT_EQ(r.checks[0].sense, ConstraintCheck::Sense::kUpper);
  EXPECT_EQ(r.checks[0].bound, 0.4);
  EXPECT_NEAR(r.checks[0].margin(), 0.4 - 0.37751004, 1e-8);
  // Top speed 26.350117 m/s = 58.9435 mph (>= 50)
  EXPECT_EQ(r.checks[1].name, "top_speed_mph");
  EXPECT_EQ(r.checks[1].unit, "mph");
  EXPECT_EQ(r.checks[1].sense, ConstraintCheck::Sense::kLower);
  EXPECT_NEAR(r.checks[1].value, 58.9435, 1e-4);
  EXPECT_NEAR(r.checks[1].bound, 50.0, 1e-12);
  // 0-50 mph ~ 20.36 s (<= 45)
  EXPECT_EQ(r.checks[2].name, "accel_0_50mph_s");
  EXPECT_NEAR(r.checks[2].value, 20.36, 0.01);
  EXPECT_EQ(r.checks[2].bound, 45.0);
  // Grade 65.850 % (>= 20)
  EXPECT_EQ(r.checks[3].name, "grade_6mph_percent");
  EXPECT_EQ(r.checks[3].unit, "%");
  EXPECT_NEAR(r.checks[3].value, 65.84997, 1e-4);
  EXPECT_NEAR(r.checks[3].bound, 20.0, 1e-12);
  EXPECT_EQ(r.checks[4].name, "cycle");
  EXPECT_TRUE(r.checks[4].ok);
  EXPECT_LE(r.checks[4].value, 0.0);
  EXPECT_NEAR(r.checks[4].value, r.cycle.max_force_deficit_n / 1000, 1e-12);
  for (const ConstraintCheck& c : r.checks) EXPECT_TRUE(c.ok) << c.name;
}

TEST(EvaluatePerformanceTest, PaperOptimumIsFeasible) {
  const DriveCycle cycle = BuiltinUrbanDeliveryCycle();
  const PerformanceReport r = EvaluatePerformance(Make(PaperOptimumDesign()), &cycle);
  EXPECT_TRUE(r.feasible);
  EXPECT_NEAR(r.doh, 0.33774700, 1e-8);                                 // 83.002/245.752
  EXPECT_NEAR(FindCheck(r, "top_speed_mph")->value, 84.5769, 1e-3);      // power-limited
  EXPECT_NEAR(FindCheck(r, "accel_0_50mph_s")->value, 20.73, 0.01);
  EXPECT_NEAR(FindCheck(r, "grade_6mph_percent")->value, 64.6345, 1e-3);
  EXPECT_NEAR(r.figures.pack_nominal_voltage_v, 393.75, 1e-9);
}

TEST(EvaluatePerformanceTest, SmallMotorIsFeasible) {
  const DriveCycle cycle = BuiltinUrbanDeliveryCycle();
  const PerformanceReport r = EvaluatePerformance(Make(SmallMotor()), &cycle);
  // P_m = min(0.5*94 = 47, 180*251.327/1000 = 45.239) = 45.239 kW; DOH = 45.239/200.239 = 0.225925
  EXPECT_NEAR(r.doh, 45.23893421169302 / 200.23893421169302, 1e-10);
  EXPECT_NEAR(FindCheck(r, "top_speed_mph")->value, 58.9435, 1e-4);
  EXPECT_NEAR(FindCheck(r, "accel_0_50mph_s")->value, 27.72, 0.01);
  EXPECT_NEAR(FindCheck(r, "grade_6mph_percent")->value, 46.6117, 1e-3);
  EXPECT_TRUE(r.feasible);
}

TEST(EvaluatePerformanceTest, HighFinalDriveViolatesTopSpeedAccelerationAndCycle) {
  const DriveCycle cycle = BuiltinUrbanDeliveryCycle();
  const PerformanceReport r = EvaluatePerformance(Make(HighFinalDrive()), &cycle);
  EXPECT_FALSE(r.feasible);
  EXPECT_TRUE(FindCheck(r, "doh")->ok);
  EXPECT_FALSE(FindCheck(r, "top_speed_mph")->ok);
  EXPECT_NEAR(FindCheck(r, "top_speed_mph")->value, 35.1377, 1e-4);
  EXPECT_NEAR(FindCheck(r, "top_speed_mph")->margin(), 35.1377 - 50, 1e-4);
  EXPECT_FALSE(FindCheck(r, "accel_0_50mph_s")->ok);
  EXPECT_TRUE(std::isinf(FindCheck(r, "accel_0_50mph_s")->value));
  EXPECT_TRUE(FindCheck(r, "grade_6mph_percent")->ok);
  EXPECT_NEAR(FindCheck(r, "grade_6mph_percent")->value, 65.8103, 1e-3);
  EXPECT_FALSE(FindCheck(r, "cycle")->ok);
  EXPECT_GT(FindCheck(r, "cycle")->value, 0.0);
  ASSERT_EQ(r.violations.size(), 3u);
  EXPECT_THAT(r.violations[0], HasSubstr("top_speed_mph = 35.137"));
  EXPECT_THAT(r.violations[0], HasSubstr("violates >= 50"));
  EXPECT_EQ(r.violations[1], "accel_0_50mph_s = inf violates <= 45");
  EXPECT_THAT(r.violations[2], HasSubstr("cycle = "));
  EXPECT_THAT(r.violations[2], HasSubstr("over-speeds in every gear"));
}

TEST(EvaluatePerformanceTest, SmallEngineViolatesDoh) {
  const PerformanceReport r = EvaluatePerformance(Make(SmallEngine()), nullptr);
  // P_e = 0.7*155 = 108.5 kW; DOH = 94/(108.5 + 94) = 0.464198 > 0.4
  EXPECT_NEAR(r.doh, 94.0 / 202.5, 1e-12);
  EXPECT_FALSE(r.cycle_checked);
  ASSERT_EQ(r.checks.size(), 4u);  // no cycle check without a cycle
  EXPECT_FALSE(r.feasible);
  EXPECT_FALSE(FindCheck(r, "doh")->ok);
  EXPECT_EQ(FindCheck(r, "cycle"), nullptr);
  EXPECT_NEAR(FindCheck(r, "top_speed_mph")->value, 58.9435, 1e-4);
  EXPECT_NEAR(FindCheck(r, "accel_0_50mph_s")->value, 26.18, 0.01);
  EXPECT_NEAR(FindCheck(r, "grade_6mph_percent")->value, 49.7513, 1e-3);
  ASSERT_EQ(r.violations.size(), 1u);
  EXPECT_EQ(r.violations[0], "doh = 0.4641975308641975 violates <= 0.4");
}


// ------------------------------------------------------------------ profiles

ModelParameters Profile(const char* name) {
  StatusOr<ModelParameters> p = ModelForProfile(name);
  HEVSIZE_CHECK(p.ok()) << p.status().ToString();
  return *p;
}

PerformanceReport Report(const ModelParameters& p, const DesignVariables& d, const DriveCycle* cycle) {
  StatusOr<Powertrain> pt = Powertrain::Create(p, d);
  HEVSIZE_CHECK(pt.ok()) << pt.status().ToString();
  return EvaluatePerformance(*pt, cycle);
}

// The baseline's constraint values recorded before the profiles existed
// (/work/briefs/golden_study.json, the default study's baseline on the
// built-in cycle): paper-2012 must reproduce them bit for bit, and ignore
// the mass model and the trace bound it does not use.
TEST(PerformanceProfileTest, Paper2012ReportIsBitIdentical) {
  const DriveCycle cycle = BuiltinUrbanDeliveryCycle();
  ModelParameters ignored = Profile("paper-2012");
  ignored.mass.battery_module_mass_kg = 100;
  ignored.mass.engine_mass_kg_per_kw = 50;
  ignored.bounds.trace_shortfall_max_percent = 0;
  for (const ModelParameters& p : {PaperModel(), Profile("paper-2012"), ignored}) {
    const PerformanceReport r = Report(p, BaselineDesign(), &cycle);
    ASSERT_EQ(r.checks.size(), 5u);
    EXPECT_EQ(r.checks[0].value, 0.37751004016064255);
    EXPECT_EQ(r.checks[1].value, 58.94353215762056);
    EXPECT_EQ(r.checks[2].value, 20.36501478695808);
    EXPECT_EQ(r.checks[3].value, 65.84996771437099);
    EXPECT_EQ(r.checks[4].name, "cycle");
    EXPECT_EQ(r.checks[4].unit, "kN");
    EXPECT_EQ(r.checks[4].value, -4.514025501985494);
    EXPECT_TRUE(r.feasible);
    EXPECT_FALSE(r.trace.has_value());
    EXPECT_EQ(r.vehicle_mass_kg, 16000.0);
    EXPECT_EQ(r.component_mass.delta_kg(), 0.0);
  }
  // A heavy design too: same numbers under PaperModel() and an ignored mass model.
  const DesignVariables heavy = Design("bat_num=3,bat_ah=3");
  const PerformanceReport a = Report(PaperModel(), heavy, &cycle);
  const PerformanceReport b = Report(ignored, heavy, &cycle);
  ASSERT_EQ(a.checks.size(), b.checks.size());
  for (size_t i = 0; i < a.checks.size(); ++i) EXPECT_EQ(a.checks[i].value, b.checks[i].value) << a.checks[i].name;
  EXPECT_EQ(a.checks[2].value, 20.36501478695808);  // paper-2012: the pack weighs nothing
}

TEST(PerformanceProfileTest, Hevsize2026AtTheBaselineDesignHasThePaperFigures) {
  // dM = 0 at the baseline, so every constraint but the cycle one is the same.
  const PerformanceReport a = Report(PaperModel(), BaselineDesign(), nullptr);
  const PerformanceReport b = Report(Profile("hevsize-2026"), BaselineDesign(), nullptr);
  ASSERT_EQ(a.checks.size(), 4u);
  for (size_t i = 0; i < 4; ++i) EXPECT_EQ(a.checks[i].value, b.checks[i].value) << a.checks[i].name;
}

TEST(PerformanceProfileTest, AddedMassBreaksTheAccelerationBoundUnderHevsize2026Only) {
  // dM = 335*(3*3 - 1) + 93.6*(0.3 - 1) + 14.946*(0.5 - 1) + 558*(0.7 - 1)
  //    = 2680 - 65.52 - 7.473 - 167.4 = 2439.607 kg
  const DesignVariables d = Design("vdscale=0.7,mot_tor=0.3,motorp=0.5,bat_num=3,bat_ah=3");
  const PerformanceReport paper = Report(PaperModel(), d, nullptr);
  const PerformanceReport heavy = Report(Profile("hevsize-2026"), d, nullptr);
  EXPECT_NEAR(heavy.vehicle_mass_kg, 18439.607, 1e-9);
  EXPECT_NEAR(heavy.component_mass.battery_kg, 2680.0, 1e-9);
  EXPECT_NEAR(heavy.component_mass.motor_kg, -65.52, 1e-9);
  EXPECT_NEAR(heavy.component_mass.inverter_kg, -7.473, 1e-9);
  EXPECT_NEAR(heavy.component_mass.engine_kg, -167.4, 1e-9);
  // paper-2012: 39.94 s <= 45 s; hevsize-2026: 47.54 s > 45 s (measured).
  // Sanity of the scale: t ~ M_r / (F - F_road), so the time grows by more
  // than M_r's ratio (18559.607 / 16120 = 1.151) as rolling resistance grows too.
  EXPECT_TRUE(paper.checks[2].ok) << paper.checks[2].value;
  EXPECT_NEAR(paper.accel_time_s, 39.94, 0.01);
  EXPECT_FALSE(heavy.checks[2].ok) << heavy.checks[2].value;
  EXPECT_NEAR(heavy.accel_time_s, 47.54, 0.01);
  EXPECT_GT(heavy.accel_time_s / paper.accel_time_s, 18559.607 / 16120.0);
  EXPECT_FALSE(heavy.feasible);
  ASSERT_EQ(heavy.violations.size(), 1u);
  EXPECT_THAT(heavy.violations[0], HasSubstr("accel_0_50mph_s = 47.5"));
  // Gradeability falls with the mass too (same force, more weight).
  EXPECT_LT(heavy.grade, paper.grade);
}

TEST(PerformanceProfileTest, Hevsize2026CycleConstraintIsTheTraceShortfall) {
  // A flat cycle asking more than the baseline's ~234 kW: 0 -> 20 m/s in 10 s
  // at 2 m/s^2 needs M_r*a*v = 16120*2*19 = 612 kW near the end.
  std::vector<double> v(31, 20.0);
  for (int k = 0; k <= 10; ++k) v[k] = 2.0 * k;
  const DriveCycle cycle = hevsize::testing::FlatCycle(v, "hard-launch");
  const PerformanceReport paper = Report(PaperModel(), BaselineDesign(), &cycle);
  EXPECT_FALSE(paper.checks[4].ok);
  EXPECT_EQ(paper.checks[4].unit, "kN");
  ModelParameters p = Profile("hevsize-2026");
  p.bounds.trace_shortfall_max_percent = 100;
  const PerformanceReport loose = Report(p, BaselineDesign(), &cycle);
  ASSERT_TRUE(loose.trace.has_value());
  const ConstraintCheck& c = loose.checks[4];
  EXPECT_EQ(c.name, "cycle");
  EXPECT_EQ(c.unit, "%");
  EXPECT_EQ(c.value, loose.trace->distance_shortfall_percent);
  EXPECT_GT(c.value, 1.0);  // it falls behind by more than 1 % of 510 m
  EXPECT_TRUE(c.ok);
  EXPECT_TRUE(loose.cycle.ok);  // the achieved trace passes the exact check
  EXPECT_TRUE(loose.feasible);
  p.bounds.trace_shortfall_max_percent = 1;
  const PerformanceReport tight = Report(p, BaselineDesign(), &cycle);
  EXPECT_FALSE(tight.checks[4].ok);
  EXPECT_EQ(tight.checks[4].bound, 1.0);
  ASSERT_FALSE(tight.violations.empty());
  EXPECT_THAT(tight.violations.back(), HasSubstr("exceeds trace_shortfall_max_percent 1 %"));
}

TEST(PerformanceProfileTest, Hevsize2026DesignThatCannotMoveIsInfeasibleNamingTheStage) {
  // The weak design of achievable_trace_test (i0 = 2, vdscale 0.7, mot_tor
  // 0.3: 22.6 kN at launch) on a 30 % grade, the steepest a cycle may have:
  // the resistance M*g*(c_r*cos(alpha) + sin(alpha)) is 46.3 kN at 16 000 kg
  // (dM = 93.6*(0.3 - 1) + 558*(0.7 - 1) = -232.92 kg makes it 45.6 kN).
  DriveCycle cycle = hevsize::testing::FlatCycle({0, 0, 0, 0.5, 1, 1.5, 2, 2}, "wall");
  for (double& g : cycle.grade) g = 0.3;
  const PerformanceReport r = Report(Profile("hevsize-2026"), Design("i0=2,vdscale=0.7,mot_tor=0.3"), &cycle);
  EXPECT_NEAR(r.vehicle_mass_kg, 16000 - 232.92, 1e-9);
  ASSERT_TRUE(r.trace.has_value());
  ASSERT_TRUE(r.trace->cannot_move.has_value());
  EXPECT_FALSE(r.checks[4].ok);
  EXPECT_FALSE(r.feasible);
  EXPECT_THAT(r.violations.back(), HasSubstr("stage 2 (t = 2 s, grade 30.0 %): the truck cannot move"));
  EXPECT_THAT(r.violations.back(), HasSubstr("resistance 45.6 kN"));
}

}  // namespace
}  // namespace hevsize::engine
