// Copyright 2026 The hevsize Authors.
#include "engine/powertrain/motor.h"

#include <cmath>

#include <gtest/gtest.h>

#include "engine/powertrain/model_parameters.h"

namespace hevsize::engine {
namespace {

// Model spec section 6: Mt = mot_tor*600 N*m, Ms = mot_spd*2400 rpm,
// Mp = motorp*94 kW; T_max(w) = min(Mt, Mp/w) for 0 <= w <= Ms, 0 beyond;
// P_b = T*w*eta^(-sgn T), eta = 0.9.
// Ms,bas = 2400*pi/30 = 80*pi = 251.327412 rad/s.
constexpr double kMsBas = 80 * kPi;

Motor Baseline() { return Motor(MotorParameters{}, 1.0, 1.0, 1.0); }

TEST(MotorTest, ScaledRatings) {
  const Motor m(MotorParameters{}, 1.63, 1.5, 0.883);
  // Mt = 1.63*600 = 978 N*m; Ms = 1.5*251.327412 = 376.991118 rad/s (3600 rpm); Mp = 0.883*94000 = 83002 W
  EXPECT_NEAR(m.max_torque_nm(), 978.0, 1e-9);
  EXPECT_NEAR(m.max_speed_rad_s(), 376.99111843077515, 1e-9);
  EXPECT_NEAR(m.max_power_w(), 83002.0, 1e-6);
  EXPECT_EQ(m.efficiency(), 0.9);
}

TEST(MotorTest, MaxTorqueAtLowAndHighSpeed) {
  const Motor m = Baseline();
  // Corner speed Mp/Mt = 94000/600 = 156.667 rad/s.
  // w = 100: min(600, 94000/100 = 940) = 600 N*m
  EXPECT_NEAR(m.MaxTorque(100.0), 600.0, 1e-12);
  // w = 0 (standstill): Mt = 600 N*m
  EXPECT_NEAR(m.MaxTorque(0.0), 600.0, 1e-12);
  // w = 200: min(600, 470) = 470 N*m
  EXPECT_NEAR(m.MaxTorque(200.0), 470.0, 1e-12);
  // w = Ms = 251.327412: 94000/251.327412 = 374.014116 N*m (still allowed)
  EXPECT_NEAR(m.MaxTorque(kMsBas), 374.0141163, 1e-6);
  EXPECT_FALSE(m.OverSpeed(kMsBas));
}

TEST(MotorTest, ZeroTorqueBeyondMaxSpeed) {
  const Motor m = Baseline();
  EXPECT_TRUE(m.OverSpeed(kMsBas * (1 + 1e-12)));
  EXPECT_EQ(m.MaxTorque(kMsBas * (1 + 1e-12)), 0.0);
  EXPECT_EQ(m.MaxTorque(300.0), 0.0);
  // A faster motor (mot_spd = 1.5, Ms = 376.99 rad/s) still turns at 300 rad/s:
  // min(600, 94000/300 = 313.333) = 313.333 N*m
  const Motor fast(MotorParameters{}, 1.0, 1.5, 1.0);
  EXPECT_FALSE(fast.OverSpeed(300.0));
  EXPECT_NEAR(fast.MaxTorque(300.0), 313.3333333333, 1e-9);
}

TEST(MotorTest, PeakPowerIsTheSmallerOfMpAndMtTimesMs) {
  // Baseline: Mt*Ms = 600*251.327412 = 150796.4 W > Mp = 94000 W -> 94000 W
  EXPECT_NEAR(Baseline().peak_power_w(), 94000.0, 1e-9);
  // mot_tor 0.3, mot_spd 0.9: Mt*Ms = 180*226.194671 = 40715.0408 W < Mp = 94000 -> 40715.0408 W
  const Motor weak(MotorParameters{}, 0.3, 0.9, 1.0);
  EXPECT_NEAR(weak.peak_power_w(), 180.0 * 0.9 * kMsBas, 1e-9);
  EXPECT_NEAR(weak.peak_power_w(), 40715.0408, 1e-4);
  // Paper optimum: Mt = 978, Ms = 251.33: Mt*Ms = 245798 W > Mp = 83002 W -> 83002 W
  EXPECT_NEAR(Motor(MotorParameters{}, 1.63, 1.0, 0.883).peak_power_w(), 83002.0, 1e-6);
}

TEST(MotorTest, ElectricalPowerBothSigns) {
  const Motor m = Baseline();
  // Motoring: P_b = T*w/eta = 300*200/0.9 = 66666.667 W
  EXPECT_NEAR(m.ElectricalPower(300.0, 200.0), 66666.66666666667, 1e-8);
  // Generating: P_b = T*w*eta = -300*200*0.9 = -54000 W
  EXPECT_NEAR(m.ElectricalPower(-300.0, 200.0), -54000.0, 1e-8);
  EXPECT_EQ(m.ElectricalPower(0.0, 200.0), 0.0);
  EXPECT_EQ(m.ElectricalPower(300.0, 0.0), 0.0);
}

TEST(MotorTest, TorqueForElectricalPowerInvertsElectricalPower) {
  const Motor m = Baseline();
  // T = P*eta/w = 66666.667*0.9/200 = 300 N*m
  EXPECT_NEAR(m.TorqueForElectricalPower(66666.66666666667, 200.0), 300.0, 1e-9);
  // T = P/(eta*w) = -54000/(0.9*200) = -300 N*m
  EXPECT_NEAR(m.TorqueForElectricalPower(-54000.0, 200.0), -300.0, 1e-9);
  // Battery 168 kW at 206.712 rad/s: T = 168000*0.9/206.712 = 731.4514 N*m
  EXPECT_NEAR(m.TorqueForElectricalPower(168000.0, 206.71229736960004), 731.4514033466307, 1e-8);
  for (const double t : {-500.0, -1.0, 1.0, 123.4, 600.0}) {
    for (const double w : {1.0, 50.0, 250.0}) {
      EXPECT_NEAR(m.TorqueForElectricalPower(m.ElectricalPower(t, w), w), t, 1e-12 * 600) << t << " " << w;
    }
  }
}

}  // namespace
}  // namespace hevsize::engine
