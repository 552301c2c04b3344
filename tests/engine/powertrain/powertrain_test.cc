// Copyright 2026 The hevsize Authors.
#include "engine/powertrain/powertrain.h"

#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/powertrain/design_variables.h"
#include "engine/powertrain/model_parameters.h"
#include "engine/powertrain/vehicle.h"
#include <string>
#include "tests/test_support.h"

namespace hevsize::engine {
namespace {

using ::hevsize::testing::StatusIs;

using ::testing::HasSubstr;

Powertrain Make(const DesignVariables& d) {
  StatusOr<Powertrain> pt = Powertrain::Create(PaperModel(), d);
  HEVSIZE_CHECK(pt.ok()) << pt.status().ToString();
  return *std::move(pt);
}

// -------------------------------------------------------------------- Create

TEST(PowertrainCreateTest, RejectsAnOutOfBoundsDesignNamingIt) {
  DesignVariables d;
  d.vdscale = 1.6;
  const StatusOr<Powertrain> pt = Powertrain::Create(PaperModel(), d);
  ASSERT_FALSE(pt.ok());
  EXPECT_THAT(pt.status(), StatusIs(StatusCode::kInvalidArgument));
  EXPECT_EQ(pt.status().message(), "vdscale = 1.6 is outside its bounds [0.7, 1.5]");
  d = BaselineDesign();
  d.i0 = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(Powertrain::Create(PaperModel(), d).status().message(), HasSubstr("i0"));
}

TEST(PowertrainCreateTest, RejectsBadModelParametersNamingTheField) {
  ModelParameters p = PaperModel();
  p.vehicle.wheel_radius_m = 0;
  const StatusOr<Powertrain> pt = Powertrain::Create(p, BaselineDesign());
  ASSERT_FALSE(pt.ok());
  EXPECT_THAT(pt.status(), StatusIs(StatusCode::kInvalidArgument));
  EXPECT_THAT(pt.status().message(), HasSubstr("vehicle.wheel_radius_m"));
}

TEST(PowertrainCreateTest, AcceptsBoundaryDesigns) {
  const auto& infos = DesignVariableInfos();
  std::array<double, kNumDesignVariables> lo, hi;
  for (int i = 0; i < kNumDesignVariables; ++i) {
    lo[i] = infos[i].lower;
    hi[i] = infos[i].upper;
  }
  EXPECT_TRUE(Powertrain::Create(PaperModel(), DesignVariables::FromArray(lo)).ok());
  EXPECT_TRUE(Powertrain::Create(PaperModel(), DesignVariables::FromArray(hi)).ok());
}

// ------------------------------------------------------------------- Figures

TEST(PowertrainFiguresTest, Baseline) {
  const ComponentFigures f = Make(BaselineDesign()).Figures();
  constexpr double kTol = 1e-9;
  EXPECT_NEAR(f.engine_displacement_l, 7.0, kTol);
  EXPECT_NEAR(f.engine_stroke_m, 0.125, kTol);
  EXPECT_NEAR(f.engine_max_power_kw, 155.0, kTol);
  EXPECT_NEAR(f.motor_max_torque_nm, 600.0, kTol);
  EXPECT_NEAR(f.motor_max_speed_rpm, 2400.0, kTol);
  EXPECT_NEAR(f.motor_max_power_kw, 94.0, kTol);
  // P_m,max = min(94, 600*251.327/1000 = 150.8) = 94 kW
  EXPECT_NEAR(f.motor_peak_power_kw, 94.0, kTol);
  EXPECT_NEAR(f.total_power_kw, 249.0, kTol);
  // DOH = 94/(155 + 94) = 94/249 = 0.377510
  EXPECT_NEAR(f.doh, 0.37751004016064255, 1e-12);
  EXPECT_NEAR(f.battery_modules, 25.0, kTol);
  EXPECT_NEAR(f.pack_nominal_voltage_v, 312.5, kTol);  // 25*12.5
  EXPECT_NEAR(f.pack_ocv_at_soc0_v, 313.9, kTol);      // 25*12.556
  EXPECT_NEAR(f.pack_capacity_ah, 60.0, kTol);
  EXPECT_NEAR(f.pack_energy_kwh, 18.75, kTol);         // 312.5*60/1000
  EXPECT_NEAR(f.final_drive_ratio, 4.769, kTol);
}

TEST(PowertrainFiguresTest, PaperOptimum) {
  const ComponentFigures f = Make(PaperOptimumDesign()).Figures();
  constexpr double kTol = 1e-9;
  EXPECT_NEAR(f.engine_displacement_l, 7.35, kTol);       // 1.05*7.0
  EXPECT_NEAR(f.engine_max_power_kw, 162.75, kTol);       // 1.05*155
  EXPECT_NEAR(f.motor_max_torque_nm, 978.0, kTol);        // 1.63*600
  EXPECT_NEAR(f.motor_max_power_kw, 83.002, kTol);        // 0.883*94
  // P_m,max = min(83.002, 978*251.327/1000 = 245.8) = 83.002 kW
  EXPECT_NEAR(f.motor_peak_power_kw, 83.002, kTol);
  EXPECT_NEAR(f.total_power_kw, 245.752, kTol);           // 162.75 + 83.002
  // DOH = 83.002/245.752 = 0.337747
  EXPECT_NEAR(f.doh, 0.33774699697255767, 1e-12);
  EXPECT_NEAR(f.battery_modules, 31.5, kTol);             // 1.26*25
  EXPECT_NEAR(f.pack_nominal_voltage_v, 393.75, kTol);    // 31.5*12.5
  EXPECT_NEAR(f.pack_ocv_at_soc0_v, 395.514, kTol);       // 31.5*12.556
  EXPECT_NEAR(f.pack_capacity_ah, 30.0, kTol);            // 0.5*60
  EXPECT_NEAR(f.pack_energy_kwh, 11.8125, kTol);          // 393.75*30/1000
  EXPECT_NEAR(f.final_drive_ratio, 3.3, kTol);
}

TEST(PowertrainFiguresTest, TorqueLimitedMotorPeakPower) {
  DesignVariables d;
  d.mot_tor = 0.3;
  d.mot_spd = 0.9;
  const ComponentFigures f = Make(d).Figures();
  // Mt*Ms = 180*(0.9*251.327412) = 40715.0408 W < Mp = 94 kW -> P_m,max = 40.7150 kW
  // DOH = 40.7150408/(155 + 40.7150408) = 0.208032
  EXPECT_NEAR(f.motor_peak_power_kw, 40.7150407905, 1e-9);
  EXPECT_NEAR(f.doh, 40.7150407905 / 195.7150407905, 1e-10);
  EXPECT_NEAR(f.motor_max_speed_rpm, 2160.0, 1e-9);
}

// ------------------------------------------------------ DOH (eq. 3.2), both ways

TEST(DegreeOfHybridizationTest, OfThePowersAndOfADesignIsTheFiguresDoh) {
  // 94 kW / (155 kW + 94 kW) = 94/249.
  EXPECT_DOUBLE_EQ(DegreeOfHybridization(94000, 155000), 94.0 / 249.0);
  EXPECT_EQ(DegreeOfHybridization(0, 155000), 0.0);
  DesignVariables torque_limited;
  torque_limited.mot_tor = 0.3;
  torque_limited.mot_spd = 0.9;
  for (const DesignVariables& d : {BaselineDesign(), PaperOptimumDesign(), torque_limited}) {
    EXPECT_EQ(DegreeOfHybridization(PaperModel(), d), Make(d).Figures().doh) << FormatDesign(d);
  }
  // The torque-limited motor: P_m,max = Mt*Ms = 40.715 kW (above), not Mp.
  EXPECT_NEAR(DegreeOfHybridization(PaperModel(), torque_limited), 40.7150407905 / 195.7150407905, 1e-10);
}

TEST(DegreeOfHybridizationTest, TheMotorpOfADoh) {
  // Baseline engine, 155 kW: DOH 0.3 needs P_m = 0.3 * 155 / 0.7 = 66.4286 kW,
  // motorp = 66.4286 / 94 = 0.706687 (Mt*Ms = 150.8 kW does not bind).
  const std::optional<double> m = MotorpForDegreeOfHybridization(PaperModel(), BaselineDesign(), 0.3);
  ASSERT_TRUE(m.has_value());
  EXPECT_NEAR(*m, 0.3 * 155.0 / 0.7 / 94.0, 1e-12);
  DesignVariables d = BaselineDesign();
  d.motorp = *m;
  EXPECT_NEAR(DegreeOfHybridization(PaperModel(), d), 0.3, 1e-15);
  EXPECT_EQ(MotorpForDegreeOfHybridization(PaperModel(), BaselineDesign(), 0), 0.0);
  // vdscale 1.2: P_e = 186 kW; DOH 0.25 -> P_m = 62 kW -> motorp = 62/94.
  d = BaselineDesign();
  d.vdscale = 1.2;
  EXPECT_NEAR(*MotorpForDegreeOfHybridization(PaperModel(), d, 0.25), 62.0 / 94.0, 1e-12);
}

TEST(DegreeOfHybridizationTest, NoMotorpWhereTheTorqueTimesSpeedLimitCaps) {
  // Mt*Ms = 40.715 kW: DOH 0.2 needs 0.2 * 155 / 0.8 = 38.75 kW (reached,
  // motorp 0.41223, below its bound: not checked), DOH 0.3 needs 66.43 kW (not).
  DesignVariables d;
  d.mot_tor = 0.3;
  d.mot_spd = 0.9;
  const std::optional<double> low = MotorpForDegreeOfHybridization(PaperModel(), d, 0.2);
  ASSERT_TRUE(low.has_value());
  EXPECT_NEAR(*low, 38.75 / 94.0, 1e-12);
  EXPECT_FALSE(MotorpForDegreeOfHybridization(PaperModel(), d, 0.3).has_value());
  // At the cap itself (DOH of P_m = Mt*Ms) it is reached, within round-off.
  const double cap_doh = DegreeOfHybridization(PaperModel(), d);
  EXPECT_TRUE(MotorpForDegreeOfHybridization(PaperModel(), d, cap_doh).has_value());
  EXPECT_FALSE(MotorpForDegreeOfHybridization(PaperModel(), d, cap_doh + 1e-9).has_value());
}

TEST(PowertrainTest, Ratio) {
  const Powertrain pt = Make(PaperOptimumDesign());
  EXPECT_EQ(pt.num_gears(), 9);
  EXPECT_NEAR(pt.Ratio(1), 12.11 * 3.3, 1e-12);  // 39.963
  EXPECT_NEAR(pt.Ratio(9), 3.3, 1e-12);
}

// ---------------------------------------------------------------- Capability

TEST(PowertrainCapabilityTest, MotorOverSpeedMakesTheGearInfeasible) {
  const Powertrain pt = Make(BaselineDesign());
  // Gear 1 at wheel 5 rad/s: omega_in = 57.75259*5 = 288.763 rad/s > Ms = 251.327 rad/s
  const GearCapability c = pt.Capability(1, 5.0, 0.6);
  EXPECT_FALSE(c.feasible);
  EXPECT_NEAR(c.input_speed_rad_s, 288.76295, 1e-9);
  EXPECT_EQ(c.max_wheel_torque_nm, 0.0);
  EXPECT_EQ(c.max_input_torque_nm, 0.0);
  // Gear 2 at the same wheel speed: 38.53352*5 = 192.668 rad/s: fine.
  EXPECT_TRUE(pt.Capability(2, 5.0, 0.6).feasible);
}

TEST(PowertrainCapabilityTest, EngineAndMotorAtFullTorqueInTheLockedRange) {
  const Powertrain pt = Make(BaselineDesign());
  // Gear 2 at 6 mph: wheel = 2.68224/0.5 = 5.36448 rad/s, omega_in = 38.53352*5.36448 = 206.7123 rad/s
  // (1973.96 rpm). T_e,max = 822.3 + (173.957/200)*(740.1 - 822.3) = 822.3 - 71.4964 = 750.8037 N*m
  // T_m = min(600, 94000/206.7123 = 454.7383, battery 168000*0.9/206.7123 = 731.45) = 454.7383 N*m
  // T_wheel = 0.9409*38.53352*1205.5420 - 0.05*206.7123 = 43708.357 - 10.3356 = 43698.022 N*m
  const GearCapability c = pt.Capability(2, 2.68224 / 0.5, 0.6);
  EXPECT_TRUE(c.feasible);
  EXPECT_TRUE(c.engine_available);
  EXPECT_NEAR(c.input_speed_rad_s, 206.71229736960004, 1e-9);
  EXPECT_NEAR(c.engine_speed_rad_s, 206.71229736960004, 1e-9);
  EXPECT_NEAR(c.max_engine_torque_nm, 750.8036584279051, 1e-8);
  EXPECT_NEAR(c.max_motor_torque_nm, 454.73830631338154, 1e-8);
  EXPECT_NEAR(c.max_input_torque_nm, 1205.5419647412866, 1e-8);
  EXPECT_NEAR(c.max_wheel_torque_nm, 43698.021667645604, 1e-6);
}

TEST(PowertrainCapabilityTest, AboveEngineMaxSpeedOnlyElectric) {
  DesignVariables d;
  d.mot_spd = 1.5;  // Ms = 3600 rpm = 376.99 rad/s > 2600 rpm
  const Powertrain pt = Make(d);
  // Gear 9 at wheel 60 rad/s: omega_in = 4.769*60 = 286.14 rad/s (2732.4 rpm) > 2600 rpm
  // T_m = min(600, 94000/286.14 = 328.5105, battery 168000*0.9/286.14 = 528.41) = 328.5105 N*m
  // T_wheel = 0.9409*4.769*328.5105 - 0.05*286.14 = 1474.0766 - 14.307 = 1459.7697 N*m
  const GearCapability c = pt.Capability(9, 60.0, 0.6);
  EXPECT_TRUE(c.feasible);
  EXPECT_FALSE(c.engine_available);
  EXPECT_EQ(c.max_engine_torque_nm, 0.0);
  EXPECT_EQ(c.engine_speed_rad_s, 0.0);
  EXPECT_NEAR(c.max_motor_torque_nm, 328.51051932620396, 1e-9);
  EXPECT_NEAR(c.max_wheel_torque_nm, 1459.7696666666668, 1e-8);
  // Just below 2600 rpm the engine still runs (omega_in <= omega_e,max) with T_e,max = 0.
  const double w2600 = 2600 * kPi / 30;
  const GearCapability at = pt.Capability(9, w2600 * (1 - 1e-12) / 4.769, 0.6);
  EXPECT_TRUE(at.engine_available);
  EXPECT_NEAR(at.max_engine_torque_nm, 0.0, 1e-6);  // 532.8 N*m per 100 rpm * 2.6e-9 rpm
}

TEST(PowertrainCapabilityTest, BelowIdleTheEngineRunsAtIdleWithItsIdleTorque) {
  DesignVariables d;
  d.vdscale = 1.2;
  const Powertrain pt = Make(d);
  // Gear 1 at wheel 1 rad/s: omega_in = 57.75259 rad/s (551.5 rpm) < idle 62.83 rad/s
  // engine at idle, T_e,max = 1.2*450 = 540 N*m; T_m = min(600, 94000/57.75 = 1627.6) = 600 N*m
  // T_wheel = 0.9409*57.75259*1140 - 0.05*57.75259 = 61946.93 - 2.8876 = 61944.042 N*m
  const GearCapability c = pt.Capability(1, 1.0, 0.6);
  EXPECT_TRUE(c.feasible);
  EXPECT_TRUE(c.engine_available);
  EXPECT_NEAR(c.input_speed_rad_s, 57.75259, 1e-9);
  EXPECT_NEAR(c.engine_speed_rad_s, 600 * kPi / 30, 1e-12);
  EXPECT_NEAR(c.max_engine_torque_nm, 540.0, 1e-9);
  EXPECT_NEAR(c.max_motor_torque_nm, 600.0, 1e-9);
  EXPECT_NEAR(c.max_wheel_torque_nm, 61944.04197183999, 1e-6);
  // At standstill too: engine at idle (540 N*m), motor Mt = 600 N*m, no viscous loss:
  // T_wheel = 0.9409*57.75259*1140 = 61946.93 N*m
  const GearCapability s = pt.Capability(1, 0.0, 0.6);
  EXPECT_TRUE(s.feasible);
  EXPECT_NEAR(s.engine_speed_rad_s, 600 * kPi / 30, 1e-12);
  EXPECT_NEAR(s.max_engine_torque_nm, 540.0, 1e-9);
  EXPECT_NEAR(s.max_motor_torque_nm, 600.0, 1e-9);
  EXPECT_NEAR(s.max_wheel_torque_nm, 0.9409 * 57.75259 * 1140, 1e-6);
}

TEST(PowertrainCapabilityTest, BatteryLimitIsAppliedToTheMotorTorque) {
  DesignVariables d;
  d.mot_tor = 2.0;   // Mt = 1200 N*m
  d.motorp = 1.5;    // Mp = 141 kW
  d.bat_num = 0.5;   // 12.5 modules: V = 12.5*12.556 = 156.95 V
  d.bat_ah = 0.5;    // 30 Ah: 10C = 300 A; R = (0.5/0.5)*25*0.00226 = 0.0565 Ohm
  const Powertrain pt = Make(d);
  // P_b,max = 156.95*300 - 0.0565*300^2 = 47085 - 5085 = 42000 W
  EXPECT_NEAR(pt.battery().MaxDischargePower(0.6), 42000.0, 1e-8);
  // Gear 9 at wheel 20 rad/s: omega_in = 95.38 rad/s (910.81 rpm)
  //   motor alone: min(1200, 141000/95.38 = 1478.3) = 1200 N*m
  //   battery: T = P*eta/omega = 42000*0.9/95.38 = 396.3095 N*m  <- binding
  //   T_e,max(910.81 rpm) = 627 + (110.81/200)*175.1 = 724.0158 N*m
  //   T_wheel = 0.9409*4.769*(724.0158 + 396.3095) - 0.05*95.38 = 5027.0701 - 4.769 = 5022.3011 N*m
  const GearCapability c = pt.Capability(9, 20.0, 0.6);
  EXPECT_TRUE(c.feasible);
  EXPECT_NEAR(c.max_motor_torque_nm, 396.3094988467184, 1e-9);
  EXPECT_NEAR(pt.BatteryMotorTorqueMax(95.38, 0.6), 396.3094988467184, 1e-9);
  EXPECT_NEAR(c.max_engine_torque_nm, 724.0158257396744, 1e-8);
  EXPECT_NEAR(c.max_wheel_torque_nm, 5022.301132901014, 1e-6);
  // Charge side: I = -6C = -180 A, R_chg = 25*0.00208 = 0.052:
  //   P = 156.95*(-180) - 0.052*32400 = -28251 - 1684.8 = -29935.8 W
  //   T = P/(eta*omega) = -29935.8/(0.9*95.38) = -348.7314 N*m
  EXPECT_NEAR(pt.BatteryMotorTorqueMin(95.38, 0.6), -348.7313902285594, 1e-9);
}

TEST(PowertrainCapabilityTest, BaselineBatteryDoesNotBindAtTheCornerSpeed) {
  const Powertrain pt = Make(BaselineDesign());
  // At omega = 156.667 rad/s (Mp/Mt): battery allows 168000*0.9/156.667 = 965.1 N*m > 600.
  EXPECT_NEAR(pt.BatteryMotorTorqueMax(94000.0 / 600.0, 0.6), 168000.0 * 0.9 * 600.0 / 94000.0, 1e-9);
  const double wheel = (94000.0 / 600.0) / pt.Ratio(5);
  EXPECT_NEAR(pt.Capability(5, wheel, 0.6).max_motor_torque_nm, 600.0, 1e-9);
}


// ------------------------------------------------------------ profiles: mass

Powertrain MakeIn(const char* profile, const std::string& overrides, double payload_kg = 0) {
  StatusOr<ModelParameters> p = ModelForProfile(profile);
  HEVSIZE_CHECK(p.ok()) << p.status().ToString();
  p->vehicle.payload_kg = payload_kg;
  StatusOr<DesignVariables> d = ParseDesignOverrides(overrides);
  HEVSIZE_CHECK(d.ok()) << d.status().ToString();
  StatusOr<Powertrain> pt = Powertrain::Create(*p, *d);
  HEVSIZE_CHECK(pt.ok()) << pt.status().ToString();
  return *std::move(pt);
}

TEST(PowertrainMassTest, Paper2012KeepsTheMassFixed) {
  const Powertrain pt = MakeIn("paper-2012", "bat_num=2,mot_tor=1.5", /*payload_kg=*/1000);
  EXPECT_EQ(pt.vehicle_mass_kg(), 17000.0);  // 16 000 + payload, whatever the design
  EXPECT_EQ(pt.params().vehicle.curb_mass_kg, 16000.0);
  EXPECT_EQ(pt.component_mass().delta_kg(), 0.0);
}

TEST(PowertrainMassTest, Hevsize2026PutsTheDesignsMassIntoTheVehicle) {
  // bat_num = 2: dM = 13.4 kg * 25 * (2*1 - 1) = 335 kg.
  const Powertrain pt = MakeIn("hevsize-2026", "bat_num=2", /*payload_kg=*/1000);
  EXPECT_NEAR(pt.component_mass().battery_kg, 335.0, 1e-9);
  EXPECT_EQ(pt.component_mass().motor_kg, 0.0);
  EXPECT_NEAR(pt.params().vehicle.curb_mass_kg, 16335.0, 1e-9);
  EXPECT_NEAR(pt.vehicle_mass_kg(), 17335.0, 1e-9);  // + payload
  // M_r = M + J_r / r_w^2 = 17335 + 30 / 0.25 = 17455.
  EXPECT_NEAR(pt.params().vehicle.effective_mass_kg(), 17455.0, 1e-9);
  // The baseline design adds nothing: M = 16 000 kg exactly.
  EXPECT_EQ(MakeIn("hevsize-2026", "").vehicle_mass_kg(), 16000.0);
}

TEST(PowertrainMassTest, HeavierDesignRaisesTheRoadLoadByItsMassTerms) {
  const Powertrain heavy = MakeIn("hevsize-2026", "bat_num=2");
  const Powertrain paper = MakeIn("paper-2012", "bat_num=2");
  // eq. 2.9 at v = 10 m/s, a = 0.5 m/s^2, flat:
  //   F = M_r*a + M*g*c_r + 0.5*rho*C_d*A*v^2
  //     = 16455*0.5 + 16335*9.81*0.008 + 0.5*1.2*0.7*8*100
  //     = 8227.5 + 1281.9708 + 336 = 9845.4708 N
  EXPECT_NEAR(RoadLoadForce(heavy.params().vehicle, 10.0, 0.5, 0.0), 9845.4708, 1e-8);
  // and the difference to paper-2012 is dM*(a + g*c_r) = 335*(0.5 + 0.07848) = 193.7908 N.
  EXPECT_NEAR(RoadLoadForce(heavy.params().vehicle, 10.0, 0.5, 0.0) -
                  RoadLoadForce(paper.params().vehicle, 10.0, 0.5, 0.0),
              193.7908, 1e-8);
  // On a 2 % grade at standstill-free speed: dM*g*(c_r*cos(a) + sin(a)), a = atan(0.02):
  // cos = 1/sqrt(1.0004), sin = 0.02/sqrt(1.0004); 335*9.81*(0.028/sqrt(1.0004)) = 91.99839...
  const double expected = 335 * 9.81 * (0.008 + 0.02) / std::sqrt(1.0004);
  EXPECT_NEAR(SteadyResistanceForce(heavy.params().vehicle, 10.0, 0.02) -
                  SteadyResistanceForce(paper.params().vehicle, 10.0, 0.02),
              expected, 1e-8);
}

}  // namespace
}  // namespace hevsize::engine
