// Copyright 2026 The hevsize Authors.
//
// Longitudinal vehicle model, paper eq. 2.9, used backward: the drive cycle
// prescribes the speed, the model returns the force and torque at the wheel.
// Model spec section 2:
//
//   F_k = M_r*a_k + [v_k > 0]*M*g*(c_r*cos(alpha_k) + sin(alpha_k)) + 0.5*rho*C_d*A*v_k^2
//   alpha_k = atan(theta_k),  T_wheel,k = F_k*r_w,  omega_wheel,k = v_k / r_w
//   M_r = M + J_r / r_w^2
//
// where v_k is the stage's mean speed, a_k its acceleration and theta_k its
// grade (rise/run). Rolling and grade resistance vanish at standstill (the
// brakes hold the truck). Pure functions; thread-safe.
#ifndef HEVSIZE_ENGINE_POWERTRAIN_VEHICLE_H_
#define HEVSIZE_ENGINE_POWERTRAIN_VEHICLE_H_

#include "engine/powertrain/model_parameters.h"

namespace hevsize::engine {

struct WheelDemand {
  double force_n = 0;            // F_k [N], positive = traction.
  double torque_nm = 0;          // T_wheel,k = F_k * r_w [N*m].
  double speed_rad_s = 0;        // omega_wheel,k = v / r_w [rad/s].
  double power_w() const { return torque_nm * speed_rad_s; }
};

// Tractive force [N] needed at mean speed `speed_m_s` >= 0, acceleration
// `accel_m_s2` and grade `grade` (rise/run).
double RoadLoadForce(const VehicleParameters& v, double speed_m_s, double accel_m_s2, double grade);

// Steady-state resistance at speed > 0 on grade (no inertia term):
// M*g*(c_r*cos(alpha) + sin(alpha)) + 0.5*rho*C_d*A*v^2.
double SteadyResistanceForce(const VehicleParameters& v, double speed_m_s, double grade);

// The wheel demand of eq. 2.9 for one stage.
WheelDemand ComputeWheelDemand(const VehicleParameters& v, double speed_m_s, double accel_m_s2,
                               double grade);

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_POWERTRAIN_VEHICLE_H_
