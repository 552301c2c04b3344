// Copyright 2026 The hevsize Authors.
#include "engine/powertrain/vehicle.h"

#include <cmath>

namespace hevsize::engine {

double SteadyResistanceForce(const VehicleParameters& v, double speed_m_s, double grade) {
  const double alpha = std::atan(grade);
  const double rolling_and_grade =
      speed_m_s > 0 ? v.mass_kg() * v.gravity_m_s2 * (v.rolling_resistance * std::cos(alpha) + std::sin(alpha))
                    : 0.0;
  const double aero = 0.5 * v.air_density_kg_m3 * v.drag_coefficient * v.frontal_area_m2 * speed_m_s * speed_m_s;
  return rolling_and_grade + aero;
}

double RoadLoadForce(const VehicleParameters& v, double speed_m_s, double accel_m_s2, double grade) {
  return v.effective_mass_kg() * accel_m_s2 + SteadyResistanceForce(v, speed_m_s, grade);
}

WheelDemand ComputeWheelDemand(const VehicleParameters& v, double speed_m_s, double accel_m_s2,
                               double grade) {
  WheelDemand d;
  d.force_n = RoadLoadForce(v, speed_m_s, accel_m_s2, grade);
  d.torque_nm = d.force_n * v.wheel_radius_m;
  d.speed_rad_s = speed_m_s / v.wheel_radius_m;
  return d;
}

}  // namespace hevsize::engine
