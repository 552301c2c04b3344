// Copyright 2026 The hevsize Authors.
#include "engine/powertrain/vehicle.h"

#include <cmath>

#include <gtest/gtest.h>

#include "engine/powertrain/model_parameters.h"

namespace hevsize::engine {
namespace {

// Model spec section 2 (eq. 2.9):
//   F = M_r*a + [v > 0]*M*g*(c_r*cos(alpha) + sin(alpha)) + 0.5*rho*C_d*A*v^2
// with M = 16000 kg, J_r = 30 kg*m^2, r_w = 0.5 m, C_d = 0.7, A = 8 m^2,
// c_r = 0.008, rho = 1.2, g = 9.81. Constants used below:
//   M_r = 16000 + 30/0.25 = 16120 kg
//   M*g*c_r = 16000*9.81*0.008 = 1255.68 N
//   0.5*rho*C_d*A = 0.5*1.2*0.7*8 = 3.36 N*s^2/m^2
constexpr double kTol = 1e-9;  // [N] double rounding only

TEST(VehicleTest, EffectiveMass) {
  const VehicleParameters v;
  // M_r = M + J_r/r_w^2 = 16000 + 30/0.5^2 = 16000 + 120 = 16120 kg
  EXPECT_NEAR(v.effective_mass_kg(), 16120.0, 1e-12);
  VehicleParameters loaded;
  loaded.payload_kg = 4000;
  // M = 16000 + 4000 = 20000; M_r = 20120 kg
  EXPECT_NEAR(loaded.mass_kg(), 20000.0, 1e-12);
  EXPECT_NEAR(loaded.effective_mass_kg(), 20120.0, 1e-12);
}

TEST(VehicleTest, ForceAcceleratingOnAFlatRoad) {
  const VehicleParameters v;
  // v = 10 m/s, a = 0.5 m/s^2, flat:
  // F = 16120*0.5 + 16000*9.81*0.008 + 0.5*1.2*0.7*8*100 = 8060 + 1255.68 + 336 = 9651.68 N
  EXPECT_NEAR(RoadLoadForce(v, 10.0, 0.5, 0.0), 9651.68, kTol);
}

TEST(VehicleTest, SteadyResistance) {
  const VehicleParameters v;
  // v = 20 m/s, flat: 1255.68 + 3.36*400 = 1255.68 + 1344 = 2599.68 N
  EXPECT_NEAR(SteadyResistanceForce(v, 20.0, 0.0), 2599.68, kTol);
  // The inertia term is the only difference: RoadLoad(a = 1) - Steady = M_r*1 = 16120 N
  EXPECT_NEAR(RoadLoadForce(v, 20.0, 1.0, 0.0) - SteadyResistanceForce(v, 20.0, 0.0), 16120.0, kTol);
}

TEST(VehicleTest, StandstillHasNoRollingOrGradeResistance) {
  const VehicleParameters v;
  // v = 0: [v > 0] = 0, aero 0: F = M_r*a = 16120*0.3 = 4836 N
  EXPECT_NEAR(RoadLoadForce(v, 0.0, 0.3, 0.0), 4836.0, kTol);
  // ... also on a 10 % grade (the brakes hold the truck).
  EXPECT_NEAR(RoadLoadForce(v, 0.0, 0.3, 0.10), 4836.0, kTol);
  EXPECT_EQ(RoadLoadForce(v, 0.0, 0.0, 0.10), 0.0);
  EXPECT_EQ(SteadyResistanceForce(v, 0.0, 0.2), 0.0);
  // A tiny positive speed switches rolling resistance on: 1255.68 + 3.36*1e-6^2 ~ 1255.68 N
  EXPECT_NEAR(SteadyResistanceForce(v, 1e-6, 0.0), 1255.68, 1e-6);
}

TEST(VehicleTest, ForceOnATwoPercentGrade) {
  const VehicleParameters v;
  // alpha = atan(0.02): cos = 1/sqrt(1.0004) = 0.99980006, sin = 0.02/sqrt(1.0004) = 0.01999600
  // M*g*(c_r*cos + sin) = 156960*(0.008*0.99980006 + 0.01999600) = 156960*0.02799440 = 4394.0013 N
  // v = 10 m/s, a = 0: F = 4394.0013 + 336 = 4730.0013 N
  EXPECT_NEAR(RoadLoadForce(v, 10.0, 0.0, 0.02), 4730.001287604933, 1e-6);
  // Downhill 2 %: M*g*(0.008*0.99980006 - 0.01999600) = 156960*(-0.01199760) = -1883.1433 N
  // F = -1883.1433 + 336 = -1547.1433 N
  EXPECT_NEAR(RoadLoadForce(v, 10.0, 0.0, -0.02), -1547.1433, 1e-3);
}

TEST(VehicleTest, ForceWhileBraking) {
  const VehicleParameters v;
  // v = 15 m/s, a = -1.5 m/s^2, flat:
  // F = 16120*(-1.5) + 1255.68 + 3.36*225 = -24180 + 1255.68 + 756 = -22168.32 N
  EXPECT_NEAR(RoadLoadForce(v, 15.0, -1.5, 0.0), -22168.32, kTol);
}

TEST(VehicleTest, WheelTorqueAndSpeed) {
  const VehicleParameters v;
  const WheelDemand d = ComputeWheelDemand(v, 10.0, 0.5, 0.0);
  // F = 9651.68 N (above); T = F*r_w = 9651.68*0.5 = 4825.84 N*m; omega = v/r_w = 10/0.5 = 20 rad/s
  EXPECT_NEAR(d.force_n, 9651.68, kTol);
  EXPECT_NEAR(d.torque_nm, 4825.84, kTol);
  EXPECT_NEAR(d.speed_rad_s, 20.0, 1e-12);
  // P = T*omega = 4825.84*20 = 96516.8 W (= F*v)
  EXPECT_NEAR(d.power_w(), 96516.8, 1e-8);

  const WheelDemand b = ComputeWheelDemand(v, 15.0, -1.5, 0.0);
  // T = -22168.32*0.5 = -11084.16 N*m; omega = 30 rad/s; P = -332524.8 W
  EXPECT_NEAR(b.torque_nm, -11084.16, kTol);
  EXPECT_NEAR(b.speed_rad_s, 30.0, 1e-12);
  EXPECT_NEAR(b.power_w(), -332524.8, 1e-7);
}

TEST(VehicleTest, PayloadRaisesRollingButInertiaUsesMr) {
  VehicleParameters v;
  v.payload_kg = 4000;  // M = 20000 kg, M_r = 20120 kg
  // v = 10, a = 1, flat: F = 20120*1 + 20000*9.81*0.008 + 336 = 20120 + 1569.6 + 336 = 22025.6 N
  EXPECT_NEAR(RoadLoadForce(v, 10.0, 1.0, 0.0), 22025.6, kTol);
}

}  // namespace
}  // namespace hevsize::engine
