// Copyright 2026 The hevsize Authors.
#include "engine/powertrain/willans_engine.h"

#include <cmath>
#include <limits>

namespace hevsize::engine {

WillansEngine::WillansEngine(const EngineParameters& p, double vdscale, double sscale)
    : p_(p),
      vdscale_(vdscale),
      displacement_m3_(p.displacement_m3 * vdscale),
      stroke_m_(p.stroke_m * sscale) {
  HEVSIZE_CHECK(vdscale > 0 && sscale > 0) << "vdscale " << vdscale << " sscale " << sscale;
}

double WillansEngine::FrictionPressure(double cm) const {
  return p_.pmloss0_pa + p_.pmloss2_pa_s2_m2 * cm * cm;
}

double WillansEngine::MaxTorque(double omega_rad_s) const {
  return vdscale_ * p_.full_load_torque_nm(omega_rad_s);
}

double WillansEngine::MinTorque(double omega_rad_s) const {
  return -FrictionPressure(MeanPistonSpeed(omega_rad_s)) * displacement_m3_ / (4 * kPi);
}

double WillansEngine::AvailablePressure(double p_me, double cm) const {
  const double e0 = p_.e00 + p_.e01 * cm + p_.e02 * cm * cm;
  const double e1 = p_.e10 + p_.e11 * cm;
  const double x = p_me + FrictionPressure(cm);
  const double disc = e0 * e0 - 4 * e1 * x;
  const double denom = e0 + std::sqrt(disc);
  if (!(disc >= 0) || !(denom > 0)) return std::numeric_limits<double>::quiet_NaN();
  return 2 * x / denom;
}

double WillansEngine::FuelRate(double torque_nm, double omega_rad_s) const {
  if (torque_nm <= 0) return 0.0;
  const double p_ma = AvailablePressure(MeanEffectivePressure(torque_nm), MeanPistonSpeed(omega_rad_s));
  return p_ma * displacement_m3_ * omega_rad_s / (4 * kPi * p_.lower_heating_value_j_kg);
}

}  // namespace hevsize::engine
