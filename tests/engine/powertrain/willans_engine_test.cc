// Copyright 2026 The hevsize Authors.
#include "engine/powertrain/willans_engine.h"

#include <cmath>

#include <gtest/gtest.h>

#include "engine/powertrain/model_parameters.h"

namespace hevsize::engine {
namespace {

// Model spec section 5 (eqs. 2.1-2.4) at the baseline point 1400 rpm, 900 N*m,
// V_d = 7.0 L, S = 0.125 m:
//   omega = 1400*pi/30 = 146.60766 rad/s
//   c_m   = S*omega/pi = 0.125*146.60766/pi = 0.125*1400/30 = 5.833333 m/s
//   p_me  = 4*pi*T/V_d = 4*pi*900/0.007 = 11309.734/0.007 = 1615676.22 Pa
//   e_0   = 0.2052 + 0.0745*5.833333 - 0.004538*5.833333^2
//         = 0.2052 + 0.4345833 - 0.1544181 = 0.4853653
//   e_1   = -2.508e-9 + 2.128e-9*5.833333 = -2.508e-9 + 12.413333e-9 = 9.905333e-9 1/Pa
//   p_mloss = 48490 + 774.6*34.027778 = 48490 + 26357.917 = 74847.917 Pa
//   x = p_me + p_mloss = 1690524.14 Pa
//   disc = e_0^2 - 4*e_1*x = 0.2355794 - 0.0669808 = 0.1685986
//   p_ma = 2*x/(e_0 + sqrt(disc)) = 3381048.28/(0.4853653 + 0.4106077) = 3381048.28/0.8959730 = 3773605.45 Pa
//   mdot = p_ma*V_d*omega/(4*pi*H) = 3773605.45*0.007*146.60766/(4*pi*43.1e6) = 0.00715030 kg/s
//        = 25741.07 g/h
//   P = T*omega = 900*146.60766 = 131946.89 W;  BSFC = 25741.07/131.94689 = 195.087 g/kWh
constexpr double kOmega1400 = 1400 * kPi / 30;
constexpr double kCm1400 = 0.125 * 1400 / 30;

WillansEngine Baseline() { return WillansEngine(EngineParameters{}, 1.0, 1.0); }

TEST(WillansEngineTest, IntermediatesAtTheHandPoint) {
  const WillansEngine e = Baseline();
  EXPECT_NEAR(kOmega1400, 146.60765716752366, 1e-12);
  EXPECT_NEAR(e.MeanPistonSpeed(kOmega1400), 5.833333333333333, 1e-12);
  EXPECT_NEAR(e.MeanEffectivePressure(900.0), 1615676.2218461793, 1e-6);  // [Pa]
  EXPECT_NEAR(e.FrictionPressure(kCm1400), 74847.91666666666, 1e-8);        // [Pa]
  EXPECT_NEAR(e.AvailablePressure(e.MeanEffectivePressure(900.0), kCm1400), 3773605.45, 0.01);  // [Pa]
}

TEST(WillansEngineTest, FuelRateAndBsfcAtTheHandPoint) {
  const WillansEngine e = Baseline();
  const double mdot = e.FuelRate(900.0, kOmega1400);
  EXPECT_NEAR(mdot, 0.00715029648, 1e-11);        // [kg/s], hand value above
  EXPECT_NEAR(mdot * 3.6e6, 25741.07, 0.01);      // [g/h]
  const double bsfc = mdot * 3.6e6 / (900.0 * kOmega1400 / 1000.0);
  EXPECT_NEAR(bsfc, 195.087, 0.001);              // [g/kWh]
}

TEST(WillansEngineTest, FuelRateAtPartLoad) {
  const WillansEngine e = Baseline();
  // 1000 rpm, 300 N*m: omega = 104.71976, c_m = 0.125*1000/30 = 4.166667
  //   p_me = 4*pi*300/0.007 = 538558.74 Pa
  //   e_0 = 0.2052 + 0.0745*4.166667 - 0.004538*17.361111 = 0.2052 + 0.3104167 - 0.0787847 = 0.4368319
  //   e_1 = -2.508e-9 + 2.128e-9*4.166667 = 6.358667e-9
  //   p_mloss = 48490 + 774.6*17.361111 = 61937.92 Pa;  x = 600496.66 Pa
  //   disc = 0.4368319^2 - 4*6.358667e-9*600496.66 = 0.1908221 - 0.0152734 = 0.1755487
  //   p_ma = 1200993.31/(0.4368319 + 0.4189853) = 1403329.12 Pa
  //   mdot = 1403329.12*0.007*104.71976/(4*pi*43.1e6) = 0.00189932 kg/s
  //   BSFC = 0.00189932*3.6e6/(300*104.71976/1000) = 6837.6/31.41593 = 217.65 g/kWh
  const double w = 1000 * kPi / 30;
  EXPECT_NEAR(e.FuelRate(300.0, w), 0.0018993240177, 1e-12);
  EXPECT_NEAR(e.FuelRate(300.0, w) * 3.6e6 / (300 * w / 1000), 217.6465, 1e-3);
}

TEST(WillansEngineTest, NoFuelAtZeroOrNegativeTorque) {
  const WillansEngine e = Baseline();
  EXPECT_EQ(e.FuelRate(0.0, kOmega1400), 0.0);
  EXPECT_EQ(e.FuelRate(-30.0, kOmega1400), 0.0);
  EXPECT_EQ(e.FuelRate(-1e6, 200.0), 0.0);
  // Just above 0 the engine burns its friction: p_me -> 0, x -> p_mloss,
  // p_ma ~ 74847.92/0.4853653*... > 0, so the rate jumps to the motoring value.
  EXPECT_GT(e.FuelRate(1e-6, kOmega1400), 0.0);
}

TEST(WillansEngineTest, StableRootEqualsTheTextbookRoot) {
  const WillansEngine e = Baseline();
  const EngineParameters& p = e.parameters();
  for (const double rpm : {600.0, 1000.0, 1400.0, 1800.0, 2200.0, 2600.0}) {
    for (const double torque : {10.0, 200.0, 500.0, 900.0}) {
      const double cm = 0.125 * rpm / 30;  // S*omega/pi
      const double pme = 4 * kPi * torque / 7.0e-3;
      const double e0 = p.e00 + p.e01 * cm + p.e02 * cm * cm;
      const double e1 = p.e10 + p.e11 * cm;
      const double x = pme + p.pmloss0_pa + p.pmloss2_pa_s2_m2 * cm * cm;
      // Textbook: e_1*p_ma^2 - e_0*p_ma + x = 0, root 0 at x = 0:
      // p_ma = (e_0 - sqrt(e_0^2 - 4*e_1*x)) / (2*e_1)
      const double textbook = (e0 - std::sqrt(e0 * e0 - 4 * e1 * x)) / (2 * e1);
      EXPECT_NEAR(e.AvailablePressure(pme, cm), textbook, 1e-7 * textbook)
          << rpm << " rpm, " << torque << " N*m";
      // And it satisfies eq. 2.4: p_me = e_0*p_ma - e_1*p_ma^2 - p_mloss
      const double pma = e.AvailablePressure(pme, cm);
      EXPECT_NEAR(e0 * pma - e1 * pma * pma - (x - pme), pme, 1e-6 * pme);
    }
  }
}

TEST(WillansEngineTest, AvailablePressureIsZeroAtMinusFriction) {
  const WillansEngine e = Baseline();
  // p_me = -p_mloss: x = 0, p_ma = 0 (the root the spec picks).
  const double pml = e.FrictionPressure(kCm1400);
  EXPECT_EQ(e.AvailablePressure(-pml, kCm1400), 0.0);
  // e_1 = 0 exactly (c_m = 2.508/2.128 = 1.178571): no division by e_1, p_ma = x/e_0.
  const double cm = 2.508 / 2.128;
  const double e0 = 0.2052 + 0.0745 * cm - 0.004538 * cm * cm;
  const double x = 1.0e6 + e.FrictionPressure(cm);
  EXPECT_NEAR(e.AvailablePressure(1.0e6, cm), x / e0, 1e-6 * x / e0);
  EXPECT_TRUE(std::isfinite(e.AvailablePressure(1.0e6, cm)));
}

TEST(WillansEngineTest, OutsideTheDomainIsNaN) {
  const WillansEngine e = Baseline();
  // disc < 0 when x > e_0^2/(4*e_1) = 0.2355794/(3.962133e-8) = 5.9458e6 Pa at c_m = 5.8333,
  // i.e. p_me > 5.871e6 Pa, T > 5.871e6*0.007/(4*pi) = 3270 N*m.
  EXPECT_TRUE(std::isnan(e.FuelRate(4000.0, kOmega1400)));
  EXPECT_FALSE(std::isnan(e.FuelRate(3000.0, kOmega1400)));
}

TEST(WillansEngineTest, DisplacementScalingDoublesTorqueAndFuel) {
  const WillansEngine base = Baseline();
  const WillansEngine big(EngineParameters{}, 2.0, 1.0);
  // V_d = 2*7.0 L = 14 L
  EXPECT_NEAR(big.displacement_m3(), 0.014, 1e-15);
  EXPECT_NEAR(big.stroke_m(), 0.125, 1e-15);
  // Full-load torque doubles: 2*900 = 1800 at 1400 rpm, 2*450 = 900 at idle,
  // 2*781.2 = 1562.4 at 1900 rpm.
  EXPECT_NEAR(big.MaxTorque(kOmega1400), 1800.0, 1e-9);
  EXPECT_NEAR(big.MaxTorque(600 * kPi / 30), 900.0, 1e-9);
  EXPECT_NEAR(big.MaxTorque(1900 * kPi / 30), 1562.4, 1e-9);
  EXPECT_NEAR(base.MaxTorque(1900 * kPi / 30), 781.2, 1e-9);
  // Same p_me (4*pi*1800/0.014 = 1615676.22 Pa) and c_m, so the same p_ma;
  // mdot = p_ma*V_d*omega/(4*pi*H) doubles: 2*0.00715029648 = 0.01430059296 kg/s
  EXPECT_NEAR(big.FuelRate(1800.0, kOmega1400), 0.01430059296, 2e-11);
  // P_e,max = 155 kW * Vdscale
  EXPECT_NEAR(big.max_power_w(), 310000.0, 1e-6);
  EXPECT_NEAR(base.max_power_w(), 155000.0, 1e-6);
  EXPECT_NEAR(WillansEngine(EngineParameters{}, 1.05, 1.0).max_power_w(), 162750.0, 1e-6);
  EXPECT_NEAR(WillansEngine(EngineParameters{}, 0.7, 1.0).max_power_w(), 108500.0, 1e-6);
}

TEST(WillansEngineTest, StrokeScalingChangesMeanPistonSpeed) {
  const WillansEngine e(EngineParameters{}, 1.0, 1.2);
  // S = 1.2*0.125 = 0.15 m; c_m(1400 rpm) = 0.15*1400/30 = 7.0 m/s
  EXPECT_NEAR(e.stroke_m(), 0.15, 1e-15);
  EXPECT_NEAR(e.MeanPistonSpeed(kOmega1400), 7.0, 1e-12);
  // Full-load torque is not changed by Sscale.
  EXPECT_NEAR(e.MaxTorque(kOmega1400), 900.0, 1e-9);
  // At c_m = 7: e_0 = 0.2052 + 0.5215 - 0.222362 = 0.504338, e_1 = -2.508e-9 + 14.896e-9 = 12.388e-9,
  //   p_mloss = 48490 + 774.6*49 = 86445.4 Pa, x = 1615676.22 + 86445.4 = 1702121.62 Pa
  //   disc = 0.254357 - 4*12.388e-9*1702121.62 = 0.254357 - 0.084344 = 0.170013
  //   p_ma = 3404243.24/(0.504338 + 0.412327) = 3713727.97 Pa
  //   mdot = 3713727.97*0.007*146.60766/(4*pi*43.1e6) = 0.00703684 kg/s
  EXPECT_NEAR(e.FuelRate(900.0, kOmega1400), 0.0070368395364, 1e-12);
}

TEST(WillansEngineTest, MinTorqueIsMinusFrictionTimesDisplacement) {
  const WillansEngine e = Baseline();
  // T_min = -p_mloss*V_d/(4*pi)
  // 1400 rpm: -74847.917*0.007/(4*pi) = -41.693456 N*m
  EXPECT_NEAR(e.MinTorque(kOmega1400), -41.693455711705894, 1e-9);
  // 0 rad/s: -48490*0.007/(4*pi) = -27.010981 N*m
  EXPECT_NEAR(e.MinTorque(0.0), -27.01098116684102, 1e-9);
  // 2600 rpm: c_m = 10.833333, p_mloss = 48490 + 774.6*117.36111 = 139398.40 Pa -> -77.650536 N*m
  EXPECT_NEAR(e.MinTorque(2600 * kPi / 30), -77.65053622974237, 1e-9);
  // Scales with V_d: vdscale 2 doubles it.
  EXPECT_NEAR(WillansEngine(EngineParameters{}, 2.0, 1.0).MinTorque(kOmega1400), -83.38691142341179, 1e-9);
}

TEST(WillansEngineTest, SpeedRangeDoesNotScale) {
  const WillansEngine e(EngineParameters{}, 1.5, 1.2);
  EXPECT_NEAR(e.idle_speed_rad_s(), 600 * kPi / 30, 1e-12);
  EXPECT_NEAR(e.max_speed_rad_s(), 2600 * kPi / 30, 1e-12);
}

TEST(WillansEngineTest, FullLoadAtTableEndsIsClamped) {
  const WillansEngine e(EngineParameters{}, 1.2, 1.0);
  // Below idle: 1.2*450 = 540 N*m (the table's first value); above 2600 rpm: 0.
  EXPECT_NEAR(e.MaxTorque(10.0), 540.0, 1e-9);
  EXPECT_EQ(e.MaxTorque(3000 * kPi / 30), 0.0);
}

}  // namespace
}  // namespace hevsize::engine
