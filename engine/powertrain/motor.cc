// Copyright 2026 The hevsize Authors.
#include "engine/powertrain/motor.h"

#include <algorithm>

namespace hevsize::engine {

Motor::Motor(const MotorParameters& p, double mot_tor, double mot_spd, double motorp)
    : max_torque_nm_(p.max_torque_nm * mot_tor),
      max_speed_rad_s_(p.max_speed_rad_s * mot_spd),
      max_power_w_(p.max_power_w * motorp),
      efficiency_(p.efficiency) {
  HEVSIZE_CHECK(mot_tor > 0 && mot_spd > 0 && motorp > 0);
}

double Motor::peak_power_w() const { return std::min(max_power_w_, max_torque_nm_ * max_speed_rad_s_); }

double Motor::MaxTorque(double omega_rad_s) const {
  if (OverSpeed(omega_rad_s)) return 0.0;
  if (omega_rad_s <= 0) return max_torque_nm_;
  return std::min(max_torque_nm_, max_power_w_ / omega_rad_s);
}

double Motor::ElectricalPower(double torque_nm, double omega_rad_s) const {
  const double mech = torque_nm * omega_rad_s;
  return torque_nm > 0 ? mech / efficiency_ : mech * efficiency_;
}

double Motor::TorqueForElectricalPower(double power_w, double omega_rad_s) const {
  HEVSIZE_CHECK(omega_rad_s > 0);
  return power_w > 0 ? power_w * efficiency_ / omega_rad_s : power_w / (efficiency_ * omega_rad_s);
}

}  // namespace hevsize::engine
