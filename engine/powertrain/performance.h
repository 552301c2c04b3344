// Copyright 2026 The hevsize Authors.
//
// Performance constraints of a design, paper eq. 3.2-3.4, model spec section
// 7. All are evaluated without DP, with both machines at full torque and the
// battery at SOC_0; they cost well under a millisecond, so a design that fails
// them never reaches the DP (paper section 3.1).
//
//   doh                 x_h = P_m,max/(P_e,max + P_m,max) in (0, 0.4]        (eq. 3.2)
//   top_speed_mph       flat road, best gear at each speed, >= 50 mph
//   accel_0_50mph_s     t = integral_0^v* M_r / (F_tr,max(v) - F_road(v)) dv <= 45 s
//                       (best gear at each instant, slipping clutch at idle below
//                       idle speed, no shift time; midpoint rule, dv = 0.01 m/s)
//   grade_6mph_percent  largest 100*tan(alpha) with F_tr,max(6 mph) >=
//                       M*g*(c_r*cos(alpha) + sin(alpha)) + 0.5*rho*C_d*A*v^2, >= 20 %;
//                       under hevsize-2027 also mu*phi_d*M*g*cos(alpha) >= the
//                       same load (section 13.3: about 51 % for any design)
//   cycle               paper-2012: the drive cycle can be followed: for every
//                       traction stage some gear delivers the wheel torque; value =
//                       the largest force deficit F_asked - F_available over the
//                       stages [kN], <= 0.
//                       Other profiles (section 12): value = the distance shortfall
//                       of the achievable trace [%] <= bounds.trace_shortfall_max_percent
//                       (default 1); violated also (whatever the shortfall) when the
//                       truck cannot move at some stage (the violation names it) or
//                       when the achieved trace itself fails the check above (a
//                       braking stage over-speeding the motor in every gear).
//                       `cycle` (CycleFollowability) is then the check of the
//                       achieved trace, `trace` the trace's figures.
//
// Mass: every figure uses pt.params().vehicle, i.e. the design's mass M(x)
// and M_r(x) under profiles other than paper-2012 (powertrain.h, "Mass").
//
// Top speed: the first speed, scanning up from rest in 0.05 m/s steps and
// refining the crossing by bisection to 1e-9 m/s, at which no gear's
// tractive force covers the flat-road resistance (capped at 100 m/s).
//
// Pure functions; thread-safe.
#ifndef HEVSIZE_ENGINE_POWERTRAIN_PERFORMANCE_H_
#define HEVSIZE_ENGINE_POWERTRAIN_PERFORMANCE_H_

#include <optional>
#include <string>
#include <vector>

#include "engine/cycle/drive_cycle.h"
#include "engine/powertrain/achievable_trace.h"
#include "engine/powertrain/component_mass.h"
#include "engine/powertrain/powertrain.h"

namespace hevsize::engine {

// One constraint: `ok` iff value <= bound (kUpper) or value >= bound (kLower).
struct ConstraintCheck {
  enum class Sense { kUpper, kLower };
  std::string name;  // "doh", "top_speed_mph", "accel_0_50mph_s", "grade_6mph_percent", "cycle"
  std::string unit;  // "-", "mph", "s", "%", "kN"
  double value = 0;
  double bound = 0;
  Sense sense = Sense::kUpper;
  bool ok = false;
  // Signed distance to the bound in the value's unit, >= 0 when satisfied.
  double margin() const { return sense == Sense::kUpper ? bound - value : value - bound; }
};

// Whether a drive cycle can be followed (model spec sections 1 and 7).
struct CycleFollowability {
  bool ok = true;
  int first_failing_stage = -1;      // k of the first stage that cannot be followed
  double time_s = 0;                 // t_k of that stage
  double speed_mps = 0;              // its mean speed
  double power_asked_w = 0;          // wheel power it asks
  double power_available_w = 0;      // best gear's wheel power there
  // max over traction stages of (F_asked - F_available) [N] at the wheel
  // (and over braking stages in which every gear over-speeds the motor, with
  // |F_asked| and nothing available); <= 0 when ok, 0 when no stage counts. This is the cycle
  // constraint's value: unlike the power deficit it does not vanish at
  // launch speeds, so it is a usable smooth inequality for SQP.
  double max_force_deficit_n = 0;
  // The same in power, (F_asked - F_available) * v [W].
  double max_power_deficit_w = 0;
  int failing_stages = 0;
  std::string reason;                // empty when ok
};

struct PerformanceReport {
  ComponentFigures figures;
  double vehicle_mass_kg = 0;   // M of the design [kg] (Powertrain::vehicle_mass_kg)
  ComponentMass component_mass;  // its change against the baseline [kg] (zero under paper-2012)
  double doh = 0;
  double top_speed_m_s = 0;
  double accel_time_s = 0;      // +inf when the target speed is not reached
  double grade = 0;             // tan(alpha) at the grade speed
  CycleFollowability cycle;
  bool cycle_checked = false;
  // The achievable trace on the cycle: set when the cycle was checked under a
  // profile other than paper-2012 (section 12).
  std::optional<AchievableTrace> trace;
  // doh, top_speed_mph, accel_0_50mph_s, grade_6mph_percent, and cycle when checked.
  std::vector<ConstraintCheck> checks;
  bool feasible = false;        // all checks ok
  // "top_speed_mph = 48.1 violates >= 50" for each failed check.
  std::vector<std::string> violations;
};

// Largest tractive force [N] the machines give over all gears at vehicle
// speed v [m/s] >= 0, battery at `soc`. 0 when every gear over-speeds the
// motor.
double MachineTractiveForce(const Powertrain& pt, double speed_m_s, double soc);

// The traction limit of model spec section 13.3 [N]: mu * phi_d * M * g *
// cos(alpha) on a road of `grade` (rise/run, cos(alpha) = 1/sqrt(1 + grade^2)),
// M the design's mass; +infinity under profiles without it (all but
// hevsize-2027). 81.6 kN for the baseline on a flat road.
double TractionLimitForce(const Powertrain& pt, double grade);

// The tractive force at the wheels [N]: min(MachineTractiveForce,
// TractionLimitForce(grade)). Every performance figure (top speed, the 0-50
// mph launch, gradeability) and the achievable trace use it, so under
// hevsize-2027 none of them asks the drive axle for more than it transmits.
double MaxTractiveForce(const Powertrain& pt, double speed_m_s, double soc, double grade = 0.0);

double TopSpeed(const Powertrain& pt);
double AccelerationTime(const Powertrain& pt, double target_speed_m_s);
double Gradeability(const Powertrain& pt, double speed_m_s);
CycleFollowability CheckCycle(const Powertrain& pt, const DriveCycle& cycle);

// All constraints; `cycle` may be null (then no cycle check).
PerformanceReport EvaluatePerformance(const Powertrain& pt, const DriveCycle* cycle);

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_POWERTRAIN_PERFORMANCE_H_
