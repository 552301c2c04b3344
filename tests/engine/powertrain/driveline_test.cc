// Copyright 2026 The hevsize Authors.
#include "engine/powertrain/driveline.h"

#include <cmath>

#include <gtest/gtest.h>

#include "engine/powertrain/model_parameters.h"

namespace hevsize::engine {
namespace {

// Model spec section 3 (eq. 2.7): eta = eta_gear*eta_FD = 0.97*0.97 = 0.9409,
// eta_t = 0.05 N*m*s/rad,
//   T' = T_wheel + eta_t*omega_in
//   T_in = T'/(eta*i)  if T' >= 0,   T_in = T'*eta/i  if T' < 0.
// Gear 5 with the baseline final drive: i = 3.36*4.769 = 16.02384, eta*i = 15.076831056.
constexpr double kI5 = 3.36 * 4.769;

TEST(DrivelineTest, TotalRatio) {
  const DrivelineParameters d;
  // i = i_g*i_0
  EXPECT_NEAR(TotalRatio(d, 1, 4.769), 12.11 * 4.769, 1e-12);  // 57.75259
  EXPECT_NEAR(TotalRatio(d, 1, 4.769), 57.75259, 1e-9);
  EXPECT_NEAR(TotalRatio(d, 5, 4.769), 16.02384, 1e-9);
  EXPECT_NEAR(TotalRatio(d, 9, 3.3), 3.3, 1e-12);
  EXPECT_NEAR(TotalRatio(d, 2, 8.0), 64.64, 1e-9);  // 8.08*8
}

TEST(DrivelineTest, TractionBranchByHand) {
  const DrivelineParameters d;
  // T_wheel = 5000 N*m, omega_in = 200 rad/s:
  // T' = 5000 + 0.05*200 = 5010; T_in = 5010/(0.9409*16.02384) = 5010/15.076831 = 332.29795 N*m
  EXPECT_NEAR(InputTorqueForWheelTorque(d, 5000.0, 200.0, kI5), 332.297946524128, 1e-9);
}

TEST(DrivelineTest, BrakingBranchByHand) {
  const DrivelineParameters d;
  // T_wheel = -5000 N*m, omega_in = 200 rad/s:
  // T' = -5000 + 10 = -4990 < 0; T_in = -4990*0.9409/16.02384 = -293.00661 N*m
  EXPECT_NEAR(InputTorqueForWheelTorque(d, -5000.0, 200.0, kI5), -293.00660765459463, 1e-9);
  // The efficiency acts the other way: |T_in| braking < |T'|/i < |T_in| traction.
  EXPECT_LT(std::abs(InputTorqueForWheelTorque(d, -5000.0, 0.0, kI5)), 5000.0 / kI5);
  EXPECT_GT(InputTorqueForWheelTorque(d, 5000.0, 0.0, kI5), 5000.0 / kI5);
}

TEST(DrivelineTest, SmallNegativeWheelTorqueBelowTheViscousLossIsTraction) {
  const DrivelineParameters d;
  // T_wheel = -5, omega_in = 200: T' = -5 + 10 = 5 >= 0, traction branch:
  // T_in = 5/15.076831 = 0.33163 N*m (the input must still drive the viscous loss)
  EXPECT_NEAR(InputTorqueForWheelTorque(d, -5.0, 200.0, kI5), 0.3316346771697884, 1e-12);
  // T' exactly 0: T_in = 0
  EXPECT_EQ(InputTorqueForWheelTorque(d, -10.0, 200.0, kI5), 0.0);
}

TEST(DrivelineTest, ForwardByHand) {
  const DrivelineParameters d;
  // T_wheel = eta*i*T_in - eta_t*omega_in = 15.076831*300 - 0.05*200 = 4523.0493 - 10 = 4513.0493 N*m
  EXPECT_NEAR(WheelTorqueForInputTorque(d, 300.0, 200.0, kI5), 4513.0493168, 1e-7);
  // Zero input torque: only the viscous drag, -0.05*200 = -10 N*m
  EXPECT_NEAR(WheelTorqueForInputTorque(d, 0.0, 200.0, kI5), -10.0, 1e-12);
}

TEST(DrivelineTest, ForwardInvertsBackwardInTraction) {
  const DrivelineParameters d;
  // For T' >= 0: Forward(Backward(T)) = eta*i*(T + eta_t*w)/(eta*i) - eta_t*w = T.
  for (int gear = 1; gear <= d.num_gears(); ++gear) {
    for (const double i0 : {2.0, 4.769, 8.0}) {
      const double ratio = TotalRatio(d, gear, i0);
      for (const double w : {0.0, 10.0, 150.0, 250.0}) {
        for (const double t : {-0.5 * d.viscous_loss_nms * w, 0.0, 1.0, 850.0, 12000.0}) {
          const double t_in = InputTorqueForWheelTorque(d, t, w, ratio);
          ASSERT_GE(t_in, 0.0);
          EXPECT_NEAR(WheelTorqueForInputTorque(d, t_in, w, ratio), t, 1e-9 * (1 + std::abs(t)))
              << "gear " << gear << " i0 " << i0 << " w " << w << " T " << t;
        }
      }
    }
  }
}

TEST(DrivelineTest, BackwardIsContinuousAtTPrimeZeroAndMonotone) {
  const DrivelineParameters d;
  const double w = 100.0;  // T' = 0 at T_wheel = -5
  const double below = InputTorqueForWheelTorque(d, -5.0 - 1e-9, w, kI5);
  const double above = InputTorqueForWheelTorque(d, -5.0 + 1e-9, w, kI5);
  EXPECT_NEAR(below, 0.0, 1e-9);
  EXPECT_NEAR(above, 0.0, 1e-9);
  EXPECT_LT(below, above);
  double prev = -1e300;
  for (double t = -20000; t <= 20000; t += 250) {
    const double t_in = InputTorqueForWheelTorque(d, t, w, kI5);
    EXPECT_GT(t_in, prev);
    prev = t_in;
  }
}

TEST(DrivelineTest, NextGearClamps) {
  // gear_k+1 = clamp(gear_k + shift, 1, 9)
  EXPECT_EQ(NextGear(1, -1, 9), 1);
  EXPECT_EQ(NextGear(1, 0, 9), 1);
  EXPECT_EQ(NextGear(1, 1, 9), 2);
  EXPECT_EQ(NextGear(5, -1, 9), 4);
  EXPECT_EQ(NextGear(5, 1, 9), 6);
  EXPECT_EQ(NextGear(9, 1, 9), 9);
  EXPECT_EQ(NextGear(9, -1, 9), 8);
  EXPECT_EQ(NextGear(3, 1, 3), 3);
}

}  // namespace
}  // namespace hevsize::engine
