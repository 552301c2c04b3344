// Copyright 2026 The hevsize Authors.
//
// Scalable electric motor, paper eq. 2.5 and eq. 3.1. Model spec section 6.
//
//   Mt = mot_tor*Mt_bas,  Ms = mot_spd*Ms_bas,  Mp = motorp*Mp_bas
//   T_m,max(omega) = min(Mt, Mp/omega),  T_m,min(omega) = -T_m,max(omega),  0 <= omega <= Ms
//   P_b = T_m*omega*eta_m^(-sgn T_m)     electrical power at the battery [W]
//
// The motor turns with the transmission input shaft; omega > Ms is over-speed
// (the gear is infeasible). The battery's own limits (eq. 2.5's T_bat terms)
// are applied by the caller through Battery. Immutable; thread-safe.
#ifndef HEVSIZE_ENGINE_POWERTRAIN_MOTOR_H_
#define HEVSIZE_ENGINE_POWERTRAIN_MOTOR_H_

#include "engine/powertrain/model_parameters.h"

namespace hevsize::engine {

class Motor {
 public:
  Motor(const MotorParameters& p, double mot_tor, double mot_spd, double motorp);

  double max_torque_nm() const { return max_torque_nm_; }    // Mt
  double max_speed_rad_s() const { return max_speed_rad_s_; }  // Ms
  double max_power_w() const { return max_power_w_; }          // Mp
  double efficiency() const { return efficiency_; }
  // P_m,max = min(Mp, Mt*Ms) [W], the DOH numerator (eq. 3.2).
  double peak_power_w() const;

  bool OverSpeed(double omega_rad_s) const { return omega_rad_s > max_speed_rad_s_; }
  // T_m,max(omega) [N*m] >= 0 (0 beyond Ms).
  double MaxTorque(double omega_rad_s) const;
  // Battery-side power [W] for torque T_m at speed omega.
  double ElectricalPower(double torque_nm, double omega_rad_s) const;
  // Inverse of ElectricalPower: torque [N*m] that draws `power_w` at omega > 0.
  double TorqueForElectricalPower(double power_w, double omega_rad_s) const;

 private:
  double max_torque_nm_;
  double max_speed_rad_s_;
  double max_power_w_;
  double efficiency_;
};

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_POWERTRAIN_MOTOR_H_
