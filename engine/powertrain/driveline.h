// Copyright 2026 The hevsize Authors.
//
// Driveline (transmission input shaft to wheels), paper eq. 2.7, and the gear
// dynamics of eq. 2.8. Model spec section 3.
//
//   i = i_g * i_0,  omega_in = i * omega_wheel
//   forward (traction):  T_wheel = eta_gear*eta_FD*i*T_in - eta_t*omega_in      (eq. 2.7)
//   backward:            T' = T_wheel + eta_t*omega_in
//                        T_in = T' / (eta_gear*eta_FD*i)   if T' >= 0  (traction)
//                        T_in = T' * eta_gear*eta_FD / i   if T' <  0  (braking)
//   gear_k+1 = clamp(gear_k + shift_k, 1, num_gears),  shift in {-1, 0, +1}  (eq. 2.8)
//
// Gears are numbered from 1. Pure functions; thread-safe.
#ifndef HEVSIZE_ENGINE_POWERTRAIN_DRIVELINE_H_
#define HEVSIZE_ENGINE_POWERTRAIN_DRIVELINE_H_

#include "engine/powertrain/model_parameters.h"

namespace hevsize::engine {

// Total ratio i_g(gear) * i_0; gear in [1, num_gears] (a bug otherwise).
double TotalRatio(const DrivelineParameters& d, int gear, double final_drive_ratio);

// Input-shaft torque [N*m] that delivers `wheel_torque_nm` at input speed
// `input_speed_rad_s` through total ratio `ratio` (backward eq. 2.7).
double InputTorqueForWheelTorque(const DrivelineParameters& d, double wheel_torque_nm,
                                 double input_speed_rad_s, double ratio);

// Wheel torque [N*m] produced by input torque `input_torque_nm` >= 0 (forward
// eq. 2.7, traction).
double WheelTorqueForInputTorque(const DrivelineParameters& d, double input_torque_nm,
                                 double input_speed_rad_s, double ratio);

// Eq. 2.8.
int NextGear(int gear, int shift, int num_gears);

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_POWERTRAIN_DRIVELINE_H_
