// Copyright 2026 The hevsize Authors.
#include "engine/powertrain/battery.h"

#include <cmath>

#include <gtest/gtest.h>

#include "engine/powertrain/model_parameters.h"

namespace hevsize::engine {
namespace {

// Model spec section 6: n = bat_num*25, C_b = bat_ah*60 Ah,
//   V_oc = n*V_oc,module(SOC),  R = (bat_num/bat_ah)*25*(R_module(SOC) + 0.0002)
//   I = (V - sqrt(V^2 - 4*R*P))/(2*R),  SOC+ = SOC - I*Ts/C_b
// At SOC 0.6: V_oc,module = 12.556 V, R_dis = 0.00206, R_chg = 0.00188 Ohm.
//
// Baseline (1, 1):      V = 25*12.556 = 313.9 V
//                       R_dis = 25*(0.00206 + 0.0002) = 25*0.00226 = 0.0565 Ohm
//                       R_chg = 25*(0.00188 + 0.0002) = 25*0.00208 = 0.052 Ohm
// bat_num 1.26, bat_ah 0.5 (paper optimum):
//                       V = 31.5*12.556 = 395.514 V
//                       R_dis = (1.26/0.5)*25*0.00226 = 63*0.00226 = 0.14238 Ohm
//                       R_chg = 63*0.00208 = 0.13104 Ohm
Battery Baseline() { return Battery(BatteryParameters{}, 1.0, 1.0); }
Battery Optimum() { return Battery(BatteryParameters{}, 1.26, 0.5); }

TEST(BatteryTest, OpenCircuitVoltageAndResistanceBaseline) {
  const Battery b = Baseline();
  EXPECT_NEAR(b.OpenCircuitVoltage(0.6), 313.9, 1e-12);
  EXPECT_NEAR(b.Resistance(0.6, 1000.0), 0.0565, 1e-15);   // discharge
  EXPECT_NEAR(b.Resistance(0.6, -1000.0), 0.052, 1e-15);   // charge
  EXPECT_NEAR(b.Resistance(0.6, 0.0), 0.052, 1e-15);       // P = 0 uses the charge table
  // SOC 0.5: V = 25*(12.215 + 12.556)/2 = 25*12.3855 = 309.6375 V
  //          R_dis = 25*((0.00201 + 0.00206)/2 + 0.0002) = 25*0.002235 = 0.055875 Ohm
  EXPECT_NEAR(b.OpenCircuitVoltage(0.5), 309.6375, 1e-10);
  EXPECT_NEAR(b.Resistance(0.5, 1.0), 0.055875, 1e-15);
}

TEST(BatteryTest, OpenCircuitVoltageAndResistanceScaled) {
  const Battery b = Optimum();
  EXPECT_NEAR(b.modules(), 31.5, 1e-12);
  EXPECT_NEAR(b.OpenCircuitVoltage(0.6), 395.514, 1e-10);
  EXPECT_NEAR(b.Resistance(0.6, 1.0), 0.14238, 1e-14);
  EXPECT_NEAR(b.Resistance(0.6, -1.0), 0.13104, 1e-14);
  // Resistance scales with bat_num/bat_ah only: bat_num 2, bat_ah 2 -> 25*0.00226 = 0.0565 Ohm
  EXPECT_NEAR(Battery(BatteryParameters{}, 2.0, 2.0).Resistance(0.6, 1.0), 0.0565, 1e-15);
}

TEST(BatteryTest, NominalFigures) {
  const Battery b = Baseline();
  // 25*12.5 = 312.5 V; 60 Ah; 312.5*60/1000 = 18.75 kWh; 60*3600 = 216000 C
  EXPECT_NEAR(b.nominal_voltage_v(), 312.5, 1e-12);
  EXPECT_NEAR(b.capacity_ah(), 60.0, 1e-12);
  EXPECT_NEAR(b.energy_kwh(), 18.75, 1e-12);
  EXPECT_NEAR(b.capacity_c(), 216000.0, 1e-9);
  // Limits: 10C = 600 A, 6C = 360 A
  EXPECT_NEAR(b.max_discharge_current_a(), 600.0, 1e-12);
  EXPECT_NEAR(b.max_charge_current_a(), 360.0, 1e-12);
  const Battery o = Optimum();
  // 31.5*12.5 = 393.75 V; 30 Ah; 393.75*30/1000 = 11.8125 kWh; 10C = 300 A, 6C = 180 A
  EXPECT_NEAR(o.nominal_voltage_v(), 393.75, 1e-12);
  EXPECT_NEAR(o.capacity_ah(), 30.0, 1e-12);
  EXPECT_NEAR(o.energy_kwh(), 11.8125, 1e-12);
  EXPECT_NEAR(o.max_discharge_current_a(), 300.0, 1e-12);
  EXPECT_NEAR(o.max_charge_current_a(), 180.0, 1e-12);
}

TEST(BatteryTest, CurrentByTheQuadraticFormulaAndSocStep) {
  const Battery b = Baseline();
  // P = 50 kW: disc = 313.9^2 - 4*0.0565*50000 = 98533.21 - 11300 = 87233.21, sqrt = 295.352687
  //   I = (313.9 - 295.352687)/(2*0.0565) = 18.547313/0.113 = 164.135509 A
  //   SOC+ = 0.6 - 164.135509*1/216000 = 0.599240113
  BatteryStep s = b.Step(0.6, 50000.0, 1.0);
  EXPECT_TRUE(s.feasible);
  EXPECT_NEAR(s.current_a, 164.1355090513957, 1e-9);
  EXPECT_NEAR(s.soc_next, 0.5992401133840213, 1e-13);
  // P = -50 kW (charge, R = 0.052): disc = 98533.21 + 10400 = 108933.21, sqrt = 330.050314
  //   I = (313.9 - 330.050314)/0.104 = -155.291484 A;  SOC+ = 0.6 + 155.291484/216000 = 0.600718942
  s = b.Step(0.6, -50000.0, 1.0);
  EXPECT_TRUE(s.feasible);
  EXPECT_NEAR(s.current_a, -155.2914840977068, 1e-9);
  EXPECT_NEAR(s.soc_next, 0.6007189420560078, 1e-13);
  // Time step 2 s doubles the SOC change: 0.6 - 2*164.135509/216000 = 0.598480227
  EXPECT_NEAR(b.Step(0.6, 50000.0, 2.0).soc_next, 0.6 - 2 * 164.1355090513957 / 216000, 1e-13);
  // Scaled pack, P = 50 kW: disc = 395.514^2 - 4*0.14238*50000 = 156431.32 - 28476 = 127955.32
  //   I = (395.514 - 357.708435)/0.28476 = 132.762907 A;  C_b = 30 Ah = 108000 C
  //   SOC+ = 0.6 - 132.762907/108000 = 0.598770714
  s = Optimum().Step(0.6, 50000.0, 1.0);
  EXPECT_TRUE(s.feasible);
  EXPECT_NEAR(s.current_a, 132.76290695042164, 1e-9);
  EXPECT_NEAR(s.soc_next, 0.5987707138245331, 1e-13);
  // Zero power: zero current, SOC unchanged.
  s = b.Step(0.55, 0.0, 1.0);
  EXPECT_TRUE(s.feasible);
  EXPECT_EQ(s.current_a, 0.0);
  EXPECT_EQ(s.soc_next, 0.55);
}

TEST(BatteryTest, CurrentAtSmallPowerDoesNotCancel) {
  // P = 1 W: I = P/V + R*P^2/V^3 + 2*R^2*P^3/V^5 + ...
  //          = 1/313.9 + 0.0565/313.9^3 + 2*0.0565^2/313.9^5 = 0.0031857279 + 1.83e-9 + 2.1e-15 A
  const double v = 313.9, r = 0.0565;
  const double i = BatteryCurrent(v, r, 1.0);
  const double series = 1.0 / v + r / (v * v * v) + 2 * r * r / (v * v * v * v * v);
  EXPECT_NEAR(i, series, 1e-17);
  // P = 1e-9 W: I = 1e-9/313.9 to full relative precision.
  EXPECT_NEAR(BatteryCurrent(313.9, 0.0565, 1e-9) / (1e-9 / 313.9), 1.0, 1e-14);
}

TEST(BatteryTest, CurrentLimitsTenCDischargeSixCCharge) {
  const Battery b = Baseline();
  // 160 kW: disc = 98533.21 - 36160 = 62373.21, sqrt = 249.7463; I = 64.1537/0.113 = 567.73 A <= 600: ok
  BatteryStep s = b.Step(0.6, 160000.0, 1.0);
  EXPECT_TRUE(s.feasible);
  EXPECT_NEAR(s.current_a, 567.73, 0.01);
  // 170 kW: disc = 98533.21 - 38420 = 60113.21, sqrt = 245.1800; I = 68.72/0.113 = 608.14 A > 600: infeasible
  s = b.Step(0.6, 170000.0, 1.0);
  EXPECT_FALSE(s.feasible);
  EXPECT_NEAR(s.current_a, 608.14, 0.01);
  // -110 kW: disc = 98533.21 + 22880 = 121413.21, sqrt = 348.4440; I = -34.544/0.104 = -332.15 A: ok
  s = b.Step(0.6, -110000.0, 1.0);
  EXPECT_TRUE(s.feasible);
  EXPECT_NEAR(s.current_a, -332.15, 0.01);
  // -125 kW: disc = 98533.21 + 26000 = 124533.21, sqrt = 352.8926; I = -38.9926/0.104 = -374.93 A < -360
  s = b.Step(0.6, -125000.0, 1.0);
  EXPECT_FALSE(s.feasible);
  EXPECT_NEAR(s.current_a, -374.93, 0.01);
}

TEST(BatteryTest, InfeasibleWhenNoRealRoot) {
  const Battery b = Baseline();
  // V^2/(4R) = 98533.21/(4*0.0565) = 435987.65 W is the largest power with a root.
  const BatteryStep s = b.Step(0.6, 500000.0, 1.0);
  EXPECT_FALSE(s.feasible);
  EXPECT_TRUE(std::isnan(s.current_a));
  EXPECT_TRUE(std::isnan(BatteryCurrent(313.9, 0.0565, 435988.0)));
  // Just below, P = 435987 W: disc = 98533.21 - 98533.062 = 0.148, sqrt = 0.38471
  //   I = (313.9 - 0.38471)/0.113 = 2774.47 A (a root exists, far above 10C); V/(2R) = 2777.88 A is the limit.
  EXPECT_NEAR(BatteryCurrent(313.9, 0.0565, 435987.0), 2774.47, 0.01);
}

TEST(BatteryTest, MaxDischargeAndChargePowerBaseline) {
  const Battery b = Baseline();
  // Discharge: I = min(600, V/(2R) = 2777.9) = 600 A
  //   P = V*I - R*I^2 = 313.9*600 - 0.0565*360000 = 188340 - 20340 = 168000 W
  EXPECT_NEAR(b.MaxDischargePower(0.6), 168000.0, 1e-8);
  // Charge: I = -360 A, P = 313.9*(-360) - 0.052*129600 = -113004 - 6739.2 = -119743.2 W
  EXPECT_NEAR(b.MaxChargePower(0.6), -119743.2, 1e-8);
  // Consistency with Step: the current at those powers is exactly at the limits.
  EXPECT_NEAR(b.Step(0.6, 168000.0, 1.0).current_a, 600.0, 1e-8);
  EXPECT_NEAR(b.Step(0.6, -119743.2, 1.0).current_a, -360.0, 1e-8);
}

TEST(BatteryTest, MaxDischargeAndChargePowerScaled) {
  const Battery b = Optimum();
  // I = min(300, 395.514/(2*0.14238) = 1388.9) = 300 A
  //   P = 395.514*300 - 0.14238*90000 = 118654.2 - 12814.2 = 105840 W
  EXPECT_NEAR(b.MaxDischargePower(0.6), 105840.0, 1e-8);
  // I = -180 A: P = 395.514*(-180) - 0.13104*32400 = -71192.52 - 4245.696 = -75438.216 W
  EXPECT_NEAR(b.MaxChargePower(0.6), -75438.216, 1e-8);
}

TEST(BatteryTest, MaxDischargePowerIsRootLimitedAtLowSoc) {
  const Battery b = Baseline();
  // SOC 0: V = 25*10.847 = 271.175 V, R = 25*(0.02931 + 0.0002) = 0.73775 Ohm
  //   V/(2R) = 271.175/1.4755 = 183.79 A < 600 A, so P = V^2/(4R) = 73535.88/2.951 = 24918.97 W
  EXPECT_NEAR(b.MaxDischargePower(0.0), 24918.97005252457, 1e-6);
}

}  // namespace
}  // namespace hevsize::engine
