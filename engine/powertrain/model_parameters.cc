// Copyright 2026 The hevsize Authors.
#include "engine/powertrain/model_parameters.h"

#include <algorithm>
#include <cmath>

#include "engine/common/format.h"

namespace hevsize::engine {

double LinearTable::operator()(double at) const {
  HEVSIZE_CHECK(!x.empty() && x.size() == y.size()) << "malformed LinearTable";
  if (std::isnan(at)) return at;
  if (at <= x.front()) return y.front();
  if (at >= x.back()) return y.back();
  // First breakpoint strictly greater than `at`.
  const auto it = std::upper_bound(x.begin(), x.end(), at);
  const size_t hi = static_cast<size_t>(it - x.begin());
  const size_t lo = hi - 1;
  const double w = (at - x[lo]) / (x[hi] - x[lo]);
  return y[lo] + w * (y[hi] - y[lo]);
}

namespace {

std::string Num(double v) { return ShortestDouble(v); }

Status Positive(const char* field, double v) {
  if (!std::isfinite(v) || !(v > 0)) {
    return InvalidArgumentError(std::string(field) + " = " + Num(v) + " must be finite and > 0");
  }
  return OkStatus();
}

Status NonNegative(const char* field, double v) {
  if (!std::isfinite(v) || v < 0) {
    return InvalidArgumentError(std::string(field) + " = " + Num(v) + " must be finite and >= 0");
  }
  return OkStatus();
}

Status Finite(const char* field, double v) {
  if (!std::isfinite(v)) return InvalidArgumentError(std::string(field) + " = " + Num(v) + " must be finite");
  return OkStatus();
}

Status Fraction(const char* field, double v) {
  if (!std::isfinite(v) || !(v > 0) || v > 1) {
    return InvalidArgumentError(std::string(field) + " = " + Num(v) + " must be in (0, 1]");
  }
  return OkStatus();
}

Status ValidTable(const char* field, const LinearTable& t, bool values_positive) {
  if (t.x.size() < 2 || t.x.size() != t.y.size()) {
    return InvalidArgumentError(std::string(field) + " must have >= 2 breakpoints and as many values");
  }
  for (size_t i = 0; i < t.x.size(); ++i) {
    if (!std::isfinite(t.x[i]) || !std::isfinite(t.y[i])) {
      return InvalidArgumentError(std::string(field) + "[" + std::to_string(i) + "] is not finite");
    }
    if (i > 0 && !(t.x[i] > t.x[i - 1])) {
      return InvalidArgumentError(std::string(field) + " breakpoints must increase strictly (index " +
                                  std::to_string(i) + ")");
    }
    if (values_positive && !(t.y[i] > 0)) {
      return InvalidArgumentError(std::string(field) + "[" + std::to_string(i) + "] = " + Num(t.y[i]) +
                                  " must be > 0");
    }
  }
  return OkStatus();
}

}  // namespace

Status ValidateModelParameters(const ModelParameters& p) {
  HEVSIZE_RETURN_IF_ERROR(Positive("time_step_s", p.time_step_s));
  const VehicleParameters& v = p.vehicle;
  HEVSIZE_RETURN_IF_ERROR(Positive("vehicle.curb_mass_kg", v.curb_mass_kg));
  HEVSIZE_RETURN_IF_ERROR(NonNegative("vehicle.payload_kg", v.payload_kg));
  HEVSIZE_RETURN_IF_ERROR(NonNegative("vehicle.wheel_inertia_kg_m2", v.wheel_inertia_kg_m2));
  HEVSIZE_RETURN_IF_ERROR(Positive("vehicle.wheel_radius_m", v.wheel_radius_m));
  HEVSIZE_RETURN_IF_ERROR(NonNegative("vehicle.drag_coefficient", v.drag_coefficient));
  HEVSIZE_RETURN_IF_ERROR(NonNegative("vehicle.frontal_area_m2", v.frontal_area_m2));
  HEVSIZE_RETURN_IF_ERROR(NonNegative("vehicle.rolling_resistance", v.rolling_resistance));
  HEVSIZE_RETURN_IF_ERROR(NonNegative("vehicle.air_density_kg_m3", v.air_density_kg_m3));
  HEVSIZE_RETURN_IF_ERROR(Positive("vehicle.gravity_m_s2", v.gravity_m_s2));

  const DrivelineParameters& d = p.driveline;
  if (d.gear_ratios.empty()) return InvalidArgumentError("driveline.gear_ratios must not be empty");
  for (size_t i = 0; i < d.gear_ratios.size(); ++i) {
    if (!std::isfinite(d.gear_ratios[i]) || !(d.gear_ratios[i] > 0)) {
      return InvalidArgumentError("driveline.gear_ratios[" + std::to_string(i) + "] must be > 0");
    }
    if (i > 0 && !(d.gear_ratios[i] < d.gear_ratios[i - 1])) {
      return InvalidArgumentError("driveline.gear_ratios must decrease strictly (index " +
                                  std::to_string(i) + ")");
    }
  }
  HEVSIZE_RETURN_IF_ERROR(Fraction("driveline.gear_efficiency", d.gear_efficiency));
  HEVSIZE_RETURN_IF_ERROR(Fraction("driveline.final_drive_efficiency", d.final_drive_efficiency));
  HEVSIZE_RETURN_IF_ERROR(NonNegative("driveline.viscous_loss_nms", d.viscous_loss_nms));

  const EngineParameters& e = p.engine;
  HEVSIZE_RETURN_IF_ERROR(Positive("engine.displacement_m3", e.displacement_m3));
  HEVSIZE_RETURN_IF_ERROR(Positive("engine.stroke_m", e.stroke_m));
  HEVSIZE_RETURN_IF_ERROR(Finite("engine.e00", e.e00));
  HEVSIZE_RETURN_IF_ERROR(Finite("engine.e01", e.e01));
  HEVSIZE_RETURN_IF_ERROR(Finite("engine.e02", e.e02));
  HEVSIZE_RETURN_IF_ERROR(Finite("engine.e10", e.e10));
  HEVSIZE_RETURN_IF_ERROR(Finite("engine.e11", e.e11));
  HEVSIZE_RETURN_IF_ERROR(Finite("engine.pmloss0_pa", e.pmloss0_pa));
  HEVSIZE_RETURN_IF_ERROR(Finite("engine.pmloss2_pa_s2_m2", e.pmloss2_pa_s2_m2));
  HEVSIZE_RETURN_IF_ERROR(Positive("engine.lower_heating_value_j_kg", e.lower_heating_value_j_kg));
  HEVSIZE_RETURN_IF_ERROR(Positive("engine.fuel_density_kg_l", e.fuel_density_kg_l));
  HEVSIZE_RETURN_IF_ERROR(Positive("engine.idle_speed_rad_s", e.idle_speed_rad_s));
  HEVSIZE_RETURN_IF_ERROR(Positive("engine.max_speed_rad_s", e.max_speed_rad_s));
  if (!(e.max_speed_rad_s > e.idle_speed_rad_s)) {
    return InvalidArgumentError("engine.max_speed_rad_s must exceed engine.idle_speed_rad_s");
  }
  HEVSIZE_RETURN_IF_ERROR(Positive("engine.rated_power_w", e.rated_power_w));
  HEVSIZE_RETURN_IF_ERROR(ValidTable("engine.full_load_torque_nm", e.full_load_torque_nm, false));
  for (size_t i = 0; i < e.full_load_torque_nm.y.size(); ++i) {
    if (e.full_load_torque_nm.y[i] < 0) {
      return InvalidArgumentError("engine.full_load_torque_nm[" + std::to_string(i) + "] = " +
                                  Num(e.full_load_torque_nm.y[i]) + " must be >= 0");
    }
  }

  const MotorParameters& m = p.motor;
  HEVSIZE_RETURN_IF_ERROR(Positive("motor.max_torque_nm", m.max_torque_nm));
  HEVSIZE_RETURN_IF_ERROR(Positive("motor.max_speed_rad_s", m.max_speed_rad_s));
  HEVSIZE_RETURN_IF_ERROR(Positive("motor.max_power_w", m.max_power_w));
  HEVSIZE_RETURN_IF_ERROR(Fraction("motor.efficiency", m.efficiency));

  const BatteryParameters& b = p.battery;
  HEVSIZE_RETURN_IF_ERROR(Positive("battery.modules", b.modules));
  HEVSIZE_RETURN_IF_ERROR(Positive("battery.module_capacity_ah", b.module_capacity_ah));
  HEVSIZE_RETURN_IF_ERROR(NonNegative("battery.terminal_resistance_ohm", b.terminal_resistance_ohm));
  HEVSIZE_RETURN_IF_ERROR(ValidTable("battery.module_voc_v", b.module_voc_v, true));
  HEVSIZE_RETURN_IF_ERROR(ValidTable("battery.module_r_discharge_ohm", b.module_r_discharge_ohm, true));
  HEVSIZE_RETURN_IF_ERROR(ValidTable("battery.module_r_charge_ohm", b.module_r_charge_ohm, true));
  HEVSIZE_RETURN_IF_ERROR(Positive("battery.max_discharge_c_rate", b.max_discharge_c_rate));
  HEVSIZE_RETURN_IF_ERROR(Positive("battery.max_charge_c_rate", b.max_charge_c_rate));
  if (!(b.soc_min >= 0 && b.soc_min < b.soc_max && b.soc_max <= 1)) {
    return InvalidArgumentError("battery.soc_min/soc_max must satisfy 0 <= soc_min < soc_max <= 1");
  }
  if (!(b.soc_initial >= b.soc_min && b.soc_initial <= b.soc_max)) {
    return InvalidArgumentError("battery.soc_initial = " + Num(b.soc_initial) + " must be in [soc_min, soc_max]");
  }
  HEVSIZE_RETURN_IF_ERROR(Positive("battery.module_nominal_voltage_v", b.module_nominal_voltage_v));

  const PerformanceBounds& pb = p.bounds;
  HEVSIZE_RETURN_IF_ERROR(Fraction("bounds.doh_max", pb.doh_max));
  HEVSIZE_RETURN_IF_ERROR(NonNegative("bounds.top_speed_min_m_s", pb.top_speed_min_m_s));
  HEVSIZE_RETURN_IF_ERROR(Positive("bounds.accel_time_max_s", pb.accel_time_max_s));
  HEVSIZE_RETURN_IF_ERROR(Positive("bounds.accel_target_m_s", pb.accel_target_m_s));
  HEVSIZE_RETURN_IF_ERROR(Positive("bounds.grade_speed_m_s", pb.grade_speed_m_s));
  HEVSIZE_RETURN_IF_ERROR(Finite("bounds.grade_min", pb.grade_min));
  return OkStatus();
}

}  // namespace hevsize::engine
