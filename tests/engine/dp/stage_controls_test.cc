// Copyright 2026 The hevsize Authors.
//
// StageControls (engine/dp/stage_controls.h) on tiny hand-made cycles: the
// standstill, launch, cruise and braking stages of the header's control-grid
// rules, with the input torque of eqs. 2.9/2.7 computed by hand.
#include "engine/dp/stage_controls.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "engine/cycle/drive_cycle.h"
#include "engine/powertrain/design_variables.h"
#include "engine/powertrain/driveline.h"
#include "engine/powertrain/model_parameters.h"
#include "engine/powertrain/powertrain.h"
#include "engine/powertrain/vehicle.h"

namespace hevsize::engine {
namespace {

Powertrain Make(const DesignVariables& d, const ModelParameters& p = PaperModel()) {
  StatusOr<Powertrain> pt = Powertrain::Create(p, d);
  HEVSIZE_CHECK(pt.ok()) << pt.status().ToString();
  return *std::move(pt);
}

DriveCycle MakeCycle(std::vector<double> speed, std::vector<double> grade = {}) {
  DriveCycle c;
  c.name = "hand";
  c.source = "test";
  c.time_step_s = 1.0;
  for (size_t k = 0; k < speed.size(); ++k) c.time_s.push_back(static_cast<double>(k));
  if (grade.empty()) grade.assign(speed.size(), 0.0);
  c.speed_mps = std::move(speed);
  c.grade = std::move(grade);
  const Status s = ValidateCycleSamples(c);  // a few metres are enough for the solver
  HEVSIZE_CHECK(s.ok()) << s.ToString();
  return c;
}

// Samples v = 0, 0, 1.0, 1.0, 0.2 m/s (grade 0), Ts = 1 s:
//   stage 0: standstill            v = 0,   a = 0
//   stage 1: launch                v = 0.5, a = +1.0
//   stage 2: cruise                v = 1.0, a = 0
//   stage 3: braking               v = 0.6, a = -0.8
DriveCycle HandCycle() { return MakeCycle({0.0, 0.0, 1.0, 1.0, 0.2}); }

constexpr int kControls = 5;  // torque_controls of the tests below
constexpr double kRel = 1e-12;

double Tol(double expected) { return kRel * std::max(1.0, std::abs(expected)); }

// Every control of every gear of every stage obeys the header's rules: the
// fuel is FuelRate(T_in - T_m, omega_e)*Ts*1000 (0 when the engine is off or
// braking) and the power is Motor::ElectricalPower(T_m, omega_in).
void CheckAllControls(const Powertrain& pt, const StageControls& sc) {
  const double ts = pt.params().time_step_s;
  for (int k = 0; k < sc.num_stages(); ++k) {
    for (int g = 0; g < sc.num_gears(); ++g) {
      const StageGear& sg = sc.gear(k, g);
      SCOPED_TRACE("stage " + std::to_string(k) + " gear " + std::to_string(g + 1));
      ASSERT_LE(sg.num_controls, sc.slots());
      for (int c = 0; c < sg.num_controls; ++c) {
        const double tm = sc.motor_torque(k, g)[c];
        const double t_in = sg.input_torque_nm;
        const double te = t_in > 0 ? std::max(t_in - tm, 0.0) : 0.0;
        const double want_fuel =
            sg.engine_speed_rad_s > 0 ? pt.engine().FuelRate(te, sg.engine_speed_rad_s) * ts * 1000.0 : 0.0;
        EXPECT_NEAR(sc.fuel_g(k, g)[c], want_fuel, Tol(want_fuel)) << "control " << c;
        const double want_power = pt.motor().ElectricalPower(tm, sg.input_speed_rad_s);
        EXPECT_NEAR(sc.battery_power_w(k, g)[c], want_power, Tol(want_power)) << "control " << c;
        // Motor limits.
        const double tm_max = pt.motor().MaxTorque(sg.input_speed_rad_s);
        EXPECT_LE(std::abs(tm), tm_max + 1e-9);
        if (t_in > 0) {
          EXPECT_LE(tm, t_in + 1e-9);  // no negative engine torque
          if (sg.engine_speed_rad_s > 0) {
            EXPECT_LE(te, pt.engine().MaxTorque(sg.engine_speed_rad_s) + 1e-9);
          }
        } else {
          EXPECT_GE(tm, t_in - 1e-9);  // regenerate no more than the demand
          EXPECT_LE(tm, 0.0);
          EXPECT_EQ(sc.fuel_g(k, g)[c], 0.0);
        }
      }
    }
  }
}

TEST(StageControlsTest, SlotsPerGearIsControlsPlusEngineOnly) {
  EXPECT_EQ(StageControls::SlotsPerGear(2), 3);
  EXPECT_EQ(StageControls::SlotsPerGear(11), 12);
  const Powertrain pt = Make(BaselineDesign());
  StageControls sc;
  sc.Build(pt, HandCycle(), kControls);
  EXPECT_EQ(sc.num_stages(), 4);
  EXPECT_EQ(sc.num_gears(), 9);
  EXPECT_EQ(sc.slots(), kControls + 1);
  EXPECT_GT(sc.memory_bytes(), 0u);
}

TEST(StageControlsTest, StandstillHasOneZeroControlInEveryGear) {
  const Powertrain pt = Make(BaselineDesign());
  StageControls sc;
  sc.Build(pt, HandCycle(), kControls);
  EXPECT_EQ(sc.mean_speed_mps(0), 0.0);
  EXPECT_EQ(sc.wheel_speed_rad_s(0), 0.0);
  // F = M_r*0 + [v > 0]*... + 0 = 0 at standstill.
  EXPECT_EQ(sc.wheel_torque_nm(0), 0.0);
  for (int g = 0; g < 9; ++g) {
    const StageGear& sg = sc.gear(0, g);
    EXPECT_EQ(sg.num_controls, 1) << "gear " << g + 1;
    EXPECT_EQ(sg.input_speed_rad_s, 0.0);
    EXPECT_EQ(sg.engine_speed_rad_s, 0.0);
    EXPECT_EQ(sg.input_torque_nm, 0.0);
    EXPECT_EQ(sc.motor_torque(0, g)[0], 0.0);
    EXPECT_EQ(sc.fuel_g(0, g)[0], 0.0);
    EXPECT_EQ(sc.battery_power_w(0, g)[0], 0.0);
  }
}

TEST(StageControlsTest, CruiseInputTorqueByHand) {
  const Powertrain pt = Make(BaselineDesign());
  StageControls sc;
  sc.Build(pt, HandCycle(), kControls);
  // Stage 2: v = 1.0 m/s, a = 0, grade 0 (eq. 2.9):
  //   F = 16000*9.81*0.008 + 0.5*1.2*0.70*8.0*1.0^2 = 1255.68 + 3.36 = 1259.04 N
  //   T_wheel = 1259.04*0.5 = 629.52 N*m, omega_wheel = 1.0/0.5 = 2 rad/s
  EXPECT_NEAR(sc.mean_speed_mps(2), 1.0, 1e-15);
  EXPECT_NEAR(sc.wheel_torque_nm(2), 629.52, 1e-9);
  EXPECT_NEAR(sc.wheel_speed_rad_s(2), 2.0, 1e-15);
  // Gear 1 (eq. 2.7): i = 12.11*4.769 = 57.75259, omega_in = 115.50518 rad/s
  //   T' = 629.52 + 0.05*115.50518 = 635.295259 (>= 0: traction)
  //   T_in = 635.295259/(0.97*0.97*57.75259) = 635.295259/54.339411931 = 11.6912428093 N*m
  const StageGear& g1 = sc.gear(2, 0);
  EXPECT_NEAR(g1.input_speed_rad_s, 115.50518, 1e-9);
  EXPECT_NEAR(g1.input_torque_nm, 11.6912428093, 1e-9);
  // Clutch locked: 600 rpm = 62.83 rad/s <= 115.5 <= 2600 rpm.
  EXPECT_EQ(g1.engine_speed_rad_s, g1.input_speed_rad_s);
  // Gear 9: i = 4.769, omega_in = 9.538 rad/s, T' = 629.52 + 0.4769 = 629.9969
  //   T_in = 629.9969/(0.9409*4.769) = 140.400166065 N*m; below idle: omega_e = idle.
  const StageGear& g9 = sc.gear(2, 8);
  EXPECT_NEAR(g9.input_speed_rad_s, 9.538, 1e-12);
  EXPECT_NEAR(g9.input_torque_nm, 140.400166065, 1e-8);
  EXPECT_NEAR(g9.engine_speed_rad_s, 600.0 * kPi / 30.0, 1e-12);
  // The same through the model functions.
  const WheelDemand d = ComputeWheelDemand(pt.params().vehicle, 1.0, 0.0, 0.0);
  for (int g = 0; g < 9; ++g) {
    const double w = pt.Ratio(g + 1) * d.speed_rad_s;
    EXPECT_EQ(sc.gear(2, g).input_speed_rad_s, w);
    EXPECT_EQ(sc.gear(2, g).input_torque_nm,
              InputTorqueForWheelTorque(pt.params().driveline, d.torque_nm, w, pt.Ratio(g + 1)));
  }
}

TEST(StageControlsTest, TractionGridHasPureElectricEngineOnlyAndLowerBound) {
  const Powertrain pt = Make(BaselineDesign());
  StageControls sc;
  sc.Build(pt, HandCycle(), kControls);
  // Stage 2 (cruise), gear 1: T_in = 11.6912 N*m, omega = 115.505 rad/s.
  //   T_m,max = min(600, 94000/115.505 = 813.8) = 600
  //   T_e,max(115.505 rad/s = 1103.0 rpm) = 802.1 + (1103.0-1000)/200*(900-802.1) = 852.5 N*m
  //   lo = max(-600, 11.69 - 852.5) = -600, hi = min(600, 11.69) = 11.69
  // 5 points from lo to hi, then T_m = 0 (engine only) since lo < 0 < hi.
  const StageGear& sg = sc.gear(2, 0);
  const double t_in = sg.input_torque_nm;
  const double te_max = pt.engine().MaxTorque(sg.engine_speed_rad_s);
  const double rpm = sg.engine_speed_rad_s * 30 / kPi;
  EXPECT_NEAR(te_max, 802.1 + (rpm - 1000) / 200 * (900 - 802.1), 1e-9);
  EXPECT_NEAR(te_max, 852.5, 0.1);
  const double lo = std::max(-600.0, t_in - te_max), hi = std::min(600.0, t_in);
  EXPECT_EQ(lo, -600.0);
  ASSERT_EQ(sg.num_controls, kControls + 1);
  const double* tm = sc.motor_torque(2, 0);
  EXPECT_EQ(tm[0], lo);                 // maximum charging
  EXPECT_EQ(tm[kControls - 1], hi);     // pure electric T_m = T_in
  EXPECT_EQ(tm[kControls - 1], t_in);
  EXPECT_EQ(tm[kControls], 0.0);        // engine only
  for (int c = 0; c < kControls; ++c) {
    EXPECT_NEAR(tm[c], lo + (hi - lo) * c / (kControls - 1), 1e-9) << c;
  }
  // Pure electric burns nothing; engine only draws no battery power.
  EXPECT_EQ(sc.fuel_g(2, 0)[kControls - 1], 0.0);
  EXPECT_EQ(sc.battery_power_w(2, 0)[kControls], 0.0);
  // Engine only: FuelRate(T_in, omega_e)*Ts*1000 g.
  EXPECT_NEAR(sc.fuel_g(2, 0)[kControls], pt.engine().FuelRate(t_in, sg.engine_speed_rad_s) * 1000.0, 1e-15);
  EXPECT_GT(sc.fuel_g(2, 0)[kControls], 0.0);
  // Max charging: T_e = T_in + 600, P_b = -600*115.50518*0.9 = -62372.80 W.
  EXPECT_NEAR(sc.battery_power_w(2, 0)[0], -600 * 115.50518 * 0.9, 1e-6);
  // Pure electric: P_b = 11.6912*115.50518/0.9 = 1500.41 W.
  EXPECT_NEAR(sc.battery_power_w(2, 0)[kControls - 1], 11.6912428093 * 115.50518 / 0.9, 1e-6);
  CheckAllControls(pt, sc);
}

TEST(StageControlsTest, LaunchBelowIdleRunsTheEngineAtIdle) {
  const Powertrain pt = Make(BaselineDesign());
  StageControls sc;
  sc.Build(pt, HandCycle(), kControls);
  // Stage 1: v = 0.5 m/s, a = 1.0 m/s^2 (eq. 2.9):
  //   M_r = 16000 + 30/0.5^2 = 16120 kg
  //   F = 16120*1.0 + 1255.68 + 0.5*1.2*0.7*8*0.25 = 16120 + 1255.68 + 0.84 = 17376.52 N
  //   T_wheel = 8688.26 N*m, omega_wheel = 1 rad/s
  EXPECT_NEAR(sc.wheel_torque_nm(1), 8688.26, 1e-9);
  // Gear 1: omega_in = 57.75259 rad/s < idle 62.832 rad/s -> omega_e = idle.
  //   T' = 8688.26 + 0.05*57.75259 = 8691.1476295
  //   T_in = 8691.1476295/54.339411931 = 159.94187866 N*m
  const StageGear& g1 = sc.gear(1, 0);
  EXPECT_NEAR(g1.input_speed_rad_s, 57.75259, 1e-9);
  EXPECT_NEAR(g1.input_torque_nm, 159.94187866, 1e-7);
  const double idle = 600.0 * kPi / 30.0;
  EXPECT_EQ(g1.engine_speed_rad_s, idle);
  // T_e,max(idle) = 450: lo = max(-600, 159.94 - 450) = -290.058, hi = 159.94.
  const double* tm = sc.motor_torque(1, 0);
  ASSERT_EQ(g1.num_controls, kControls + 1);
  EXPECT_NEAR(tm[0], 159.94187866 - 450.0, 1e-7);
  EXPECT_EQ(tm[kControls - 1], g1.input_torque_nm);
  EXPECT_EQ(tm[kControls], 0.0);
  // Fuel is evaluated at idle speed, not at omega_in.
  EXPECT_EQ(sc.fuel_g(1, 0)[kControls], pt.engine().FuelRate(g1.input_torque_nm, idle) * 1000.0);
  EXPECT_NE(sc.fuel_g(1, 0)[kControls], pt.engine().FuelRate(g1.input_torque_nm, g1.input_speed_rad_s) * 1000.0);

  // Gear 5: i = 3.36*4.769 = 16.02384, omega_in = 16.02 rad/s (launch at idle)
  //   T_in = (8688.26 + 0.801192)/(0.9409*16.02384) = 576.3188 N*m > T_e,max(idle) = 450
  //   lo = 576.32 - 450 = 126.32 > 0: the motor must assist, no engine-only point;
  //   hi = min(600, 576.32) = 576.32 (pure electric).
  const StageGear& g5 = sc.gear(1, 4);
  EXPECT_NEAR(g5.input_torque_nm, 576.31880066, 1e-7);
  EXPECT_EQ(g5.engine_speed_rad_s, idle);
  ASSERT_EQ(g5.num_controls, kControls);
  const double* tm5 = sc.motor_torque(1, 4);
  EXPECT_NEAR(tm5[0], 576.31880066 - 450.0, 1e-7);
  EXPECT_EQ(tm5[kControls - 1], g5.input_torque_nm);
  for (int c = 0; c < g5.num_controls; ++c) EXPECT_GT(tm5[c], 0.0);

  // Gear 9: T_in = 1936.31 N*m > 450 + 600: the machines cannot deliver it.
  EXPECT_NEAR(sc.gear(1, 8).input_torque_nm, 1936.3057584, 1e-6);
  EXPECT_EQ(sc.gear(1, 8).num_controls, 0);
  CheckAllControls(pt, sc);
}

TEST(StageControlsTest, BrakingTurnsTheEngineOffAndRegeneratesUpToTheMotorLimit) {
  const Powertrain pt = Make(BaselineDesign());
  StageControls sc;
  sc.Build(pt, HandCycle(), kControls);
  // Stage 3: v = 0.6 m/s, a = -0.8 m/s^2:
  //   F = 16120*(-0.8) + 1255.68 + 0.5*1.2*0.7*8*0.36 = -12896 + 1255.68 + 1.2096 = -11639.1104 N
  //   T_wheel = -5819.5552 N*m, omega_wheel = 1.2 rad/s
  EXPECT_NEAR(sc.wheel_torque_nm(3), -5819.5552, 1e-9);
  // Gear 1: omega_in = 69.303108, T' = -5819.5552 + 3.4651554 = -5816.0900446 (< 0)
  //   T_in = T'*0.9409/57.75259 = -94.7552157 N*m;  |T_in| < T_m,max = 600:
  //   T_m from lo = T_in (everything regenerated, no friction brake) to 0.
  const StageGear& g1 = sc.gear(3, 0);
  EXPECT_NEAR(g1.input_torque_nm, -94.7552157, 1e-6);
  EXPECT_EQ(g1.engine_speed_rad_s, 0.0);
  ASSERT_EQ(g1.num_controls, kControls);  // no engine-only point while braking
  EXPECT_EQ(sc.motor_torque(3, 0)[0], g1.input_torque_nm);
  EXPECT_EQ(sc.motor_torque(3, 0)[kControls - 1], 0.0);
  // Gear 9: omega_in = 5.7228, T_in = (-5819.5552 + 0.28614)*0.9409/4.769 = -1148.1129 N*m
  //   lo = max(-1148.11, -600) = -600: the motor's limit; the friction brake takes the rest.
  const StageGear& g9 = sc.gear(3, 8);
  EXPECT_NEAR(g9.input_torque_nm, -1148.1128661, 1e-6);
  ASSERT_EQ(g9.num_controls, kControls);
  EXPECT_EQ(sc.motor_torque(3, 8)[0], -600.0);
  EXPECT_EQ(sc.motor_torque(3, 8)[kControls - 1], 0.0);
  for (int g = 0; g < 9; ++g) {
    const StageGear& sg = sc.gear(3, g);
    EXPECT_EQ(sg.engine_speed_rad_s, 0.0);
    ASSERT_GT(sg.num_controls, 0);
    const double lo = std::max(sg.input_torque_nm, -pt.motor().MaxTorque(sg.input_speed_rad_s));
    const double* tm = sc.motor_torque(3, g);
    for (int c = 0; c < sg.num_controls; ++c) {
      EXPECT_NEAR(tm[c], lo + (0.0 - lo) * c / (kControls - 1), 1e-9);
      EXPECT_EQ(sc.fuel_g(3, g)[c], 0.0);
      // Regeneration: P_b = T_m*omega*0.9 <= 0.
      EXPECT_NEAR(sc.battery_power_w(3, g)[c], tm[c] * sg.input_speed_rad_s * 0.9, 1e-9);
    }
  }
  // Max regeneration in gear 9: -600*5.7228*0.9 = -3090.312 W.
  EXPECT_NEAR(sc.battery_power_w(3, 8)[0], -3090.312, 1e-9);
  CheckAllControls(pt, sc);
}

TEST(StageControlsTest, MotorOverSpeedGearsHaveNoControls) {
  const Powertrain pt = Make(BaselineDesign());
  StageControls sc;
  // 5 m/s cruise: omega_wheel = 10 rad/s; Ms = 2400 rpm = 251.327 rad/s.
  //   gear 1: 577.53, gear 2: 385.34, gear 3: 282.80 rad/s: over-speed;
  //   gear 4: 210.79 rad/s and above: feasible.
  sc.Build(pt, MakeCycle({5.0, 5.0}), kControls);
  for (int g = 0; g < 3; ++g) {
    EXPECT_EQ(sc.gear(0, g).num_controls, 0) << "gear " << g + 1;
    EXPECT_GT(sc.gear(0, g).input_speed_rad_s, pt.motor().max_speed_rad_s());
  }
  for (int g = 3; g < 9; ++g) EXPECT_GT(sc.gear(0, g).num_controls, 0) << "gear " << g + 1;
  // Gear 4: T_in = (669.84 + 0.05*210.7898)/(0.9409*21.07898) = 34.3050576 N*m.
  EXPECT_NEAR(sc.gear(0, 3).input_torque_nm, 34.3050576, 1e-6);
  EXPECT_EQ(sc.gear(0, 3).engine_speed_rad_s, sc.gear(0, 3).input_speed_rad_s);
  CheckAllControls(pt, sc);
}

TEST(StageControlsTest, AboveEngineMaxSpeedOnlyElectricDrive) {
  DesignVariables d = BaselineDesign();
  d.mot_spd = 2.0;  // Ms = 4800 rpm = 502.65 rad/s > omega_e,max = 272.27 rad/s
  const Powertrain pt = Make(d);
  StageControls sc;
  sc.Build(pt, MakeCycle({5.0, 5.0}), kControls);
  // 5 m/s: gear 1 577.5 rad/s > Ms: infeasible.
  EXPECT_EQ(sc.gear(0, 0).num_controls, 0);
  // Gears 2 (385.3) and 3 (282.8 rad/s) exceed 2600 rpm: engine off, the only
  // control is T_m = T_in (gear 3: 25.7050216 N*m), no fuel.
  for (int g = 1; g <= 2; ++g) {
    const StageGear& sg = sc.gear(0, g);
    EXPECT_GT(sg.input_speed_rad_s, pt.engine().max_speed_rad_s());
    EXPECT_EQ(sg.engine_speed_rad_s, 0.0);
    ASSERT_EQ(sg.num_controls, 1) << "gear " << g + 1;
    EXPECT_EQ(sc.motor_torque(0, g)[0], sg.input_torque_nm);
    EXPECT_EQ(sc.fuel_g(0, g)[0], 0.0);
    EXPECT_EQ(sc.battery_power_w(0, g)[0], pt.motor().ElectricalPower(sg.input_torque_nm, sg.input_speed_rad_s));
  }
  EXPECT_NEAR(sc.gear(0, 2).input_torque_nm, 25.7050216, 1e-6);
  // Gear 4 (210.8 rad/s) runs the engine again.
  EXPECT_GT(sc.gear(0, 3).num_controls, 1);
  CheckAllControls(pt, sc);
}

TEST(StageControlsTest, GradeEntersTheDemand) {
  const Powertrain pt = Make(BaselineDesign());
  StageControls sc;
  // 2 m/s on a 5 % grade: alpha = atan(0.05),
  //   F = 16000*9.81*(0.008*cos(alpha) + sin(alpha)) + 0.5*1.2*0.7*8*4
  //     = 156960*(0.0079900 + 0.0499376) + 13.44 = 9092.32 + 13.44 = 9105.76 N.
  sc.Build(pt, MakeCycle({2.0, 2.0}, {0.05, 0.05}), kControls);
  const double alpha = std::atan(0.05);
  const double f = 16000 * 9.81 * (0.008 * std::cos(alpha) + std::sin(alpha)) + 0.5 * 1.2 * 0.7 * 8.0 * 4.0;
  EXPECT_NEAR(f, 9105.76, 0.01);
  EXPECT_NEAR(sc.wheel_torque_nm(0), f * 0.5, 1e-9);
  CheckAllControls(pt, sc);
}

TEST(StageControlsTest, RebuildReusesStorageAndMatchesAFreshBuild) {
  const Powertrain pt = Make(BaselineDesign());
  std::vector<double> v(41);
  for (int k = 0; k < 41; ++k) v[k] = k < 20 ? 0.5 * k : std::max(0.0, 10.0 - 0.5 * (k - 20));
  const DriveCycle big = MakeCycle(v);
  StageControls reused;
  reused.Build(pt, big, kControls);
  const size_t bytes = reused.memory_bytes();
  reused.Build(pt, HandCycle(), kControls);
  EXPECT_EQ(reused.memory_bytes(), bytes);  // capacities kept, no reallocation
  StageControls fresh;
  fresh.Build(pt, HandCycle(), kControls);
  ASSERT_EQ(reused.num_stages(), fresh.num_stages());
  for (int k = 0; k < fresh.num_stages(); ++k) {
    for (int g = 0; g < 9; ++g) {
      ASSERT_EQ(reused.gear(k, g).num_controls, fresh.gear(k, g).num_controls);
      EXPECT_EQ(reused.gear(k, g).input_torque_nm, fresh.gear(k, g).input_torque_nm);
      EXPECT_EQ(reused.gear(k, g).engine_speed_rad_s, fresh.gear(k, g).engine_speed_rad_s);
      for (int c = 0; c < fresh.gear(k, g).num_controls; ++c) {
        EXPECT_EQ(reused.motor_torque(k, g)[c], fresh.motor_torque(k, g)[c]);
        EXPECT_EQ(reused.fuel_g(k, g)[c], fresh.fuel_g(k, g)[c]);
        EXPECT_EQ(reused.battery_power_w(k, g)[c], fresh.battery_power_w(k, g)[c]);
      }
    }
  }
  CheckAllControls(pt, reused);
  // The big cycle's tables obey the rules everywhere too.
  StageControls b;
  b.Build(pt, big, 2);
  CheckAllControls(pt, b);
}

}  // namespace
}  // namespace hevsize::engine
