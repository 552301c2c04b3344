// Copyright 2026 The hevsize Authors.
#include "engine/powertrain/powertrain.h"

#include <algorithm>

#include "engine/powertrain/driveline.h"

namespace hevsize::engine {

StatusOr<Powertrain> Powertrain::Create(const ModelParameters& params, const DesignVariables& design) {
  HEVSIZE_RETURN_IF_ERROR(ValidateModelParameters(params));
  HEVSIZE_RETURN_IF_ERROR(ValidateDesign(design));
  return Powertrain(params, design);
}

Powertrain::Powertrain(const ModelParameters& params, const DesignVariables& design)
    : params_(params),
      design_(design),
      engine_(params.engine, design.vdscale, design.sscale),
      motor_(params.motor, design.mot_tor, design.mot_spd, design.motorp),
      battery_(params.battery, design.bat_num, design.bat_ah) {
  if (!IsPaper2012(params)) {
    component_mass_ = ComputeComponentMass(params.mass, design);
    params_.vehicle.curb_mass_kg = params.mass.base_vehicle_mass_kg + component_mass_.delta_kg();
  }
}

double Powertrain::Ratio(int gear) const { return TotalRatio(params_.driveline, gear, design_.i0); }

ComponentFigures Powertrain::Figures() const {
  ComponentFigures f;
  f.engine_displacement_l = engine_.displacement_m3() * 1000.0;
  f.engine_stroke_m = engine_.stroke_m();
  f.engine_max_power_kw = engine_.max_power_w() / 1000.0;
  f.motor_max_torque_nm = motor_.max_torque_nm();
  f.motor_max_speed_rpm = motor_.max_speed_rad_s() / kRpmToRadPerS;
  f.motor_max_power_kw = motor_.max_power_w() / 1000.0;
  f.motor_peak_power_kw = motor_.peak_power_w() / 1000.0;
  f.total_power_kw = f.engine_max_power_kw + f.motor_peak_power_kw;
  f.doh = DegreeOfHybridization(motor_.peak_power_w(), engine_.max_power_w());
  f.battery_modules = battery_.modules();
  f.pack_nominal_voltage_v = battery_.nominal_voltage_v();
  f.pack_ocv_at_soc0_v = battery_.OpenCircuitVoltage(params_.battery.soc_initial);
  f.pack_capacity_ah = battery_.capacity_ah();
  f.pack_energy_kwh = battery_.energy_kwh();
  f.final_drive_ratio = design_.i0;
  return f;
}

double Powertrain::BatteryMotorTorqueMax(double omega_rad_s, double soc) const {
  return motor_.TorqueForElectricalPower(battery_.MaxDischargePower(soc), omega_rad_s);
}

double Powertrain::BatteryMotorTorqueMin(double omega_rad_s, double soc) const {
  return motor_.TorqueForElectricalPower(battery_.MaxChargePower(soc), omega_rad_s);
}

double DegreeOfHybridization(double motor_peak_power_w, double engine_max_power_w) {
  const double motor_kw = motor_peak_power_w / 1000.0;
  const double engine_kw = engine_max_power_w / 1000.0;
  return motor_kw / (engine_kw + motor_kw);
}

namespace {

// The expressions of Motor (Mt, Ms, Mp, peak_power_w) and
// WillansEngine::max_power_w, in the same order (bit-identical), without
// their checks: a figure of a damaged stored design gets NaN, not an abort.
struct DohPowers {
  double torque_speed_w;  // Mt*Ms
  double mp_w;            // Mp
  double engine_w;        // P_e,max
  double motor_peak_w() const { return std::min(mp_w, torque_speed_w); }
};
DohPowers PowersOf(const ModelParameters& params, const DesignVariables& design) {
  const double mt = params.motor.max_torque_nm * design.mot_tor;
  const double ms = params.motor.max_speed_rad_s * design.mot_spd;
  return {mt * ms, params.motor.max_power_w * design.motorp, params.engine.rated_power_w * design.vdscale};
}

}  // namespace

double DegreeOfHybridization(const ModelParameters& params, const DesignVariables& design) {
  const DohPowers p = PowersOf(params, design);
  return DegreeOfHybridization(p.motor_peak_w(), p.engine_w);
}

std::optional<double> MotorpForDegreeOfHybridization(const ModelParameters& params, const DesignVariables& design,
                                                     double doh) {
  const DohPowers p = PowersOf(params, design);
  const double motor_power_w = doh * p.engine_w / (1 - doh);
  if (motor_power_w > p.torque_speed_w * (1 + 1e-12)) return std::nullopt;
  return motor_power_w / params.motor.max_power_w;
}

GearCapability Powertrain::Capability(int gear, double wheel_speed_rad_s, double soc) const {
  GearCapability c;
  const double ratio = Ratio(gear);
  c.input_speed_rad_s = ratio * wheel_speed_rad_s;
  if (motor_.OverSpeed(c.input_speed_rad_s)) return c;  // infeasible gear
  c.feasible = true;
  const double w = c.input_speed_rad_s;
  c.engine_available = w <= engine_.max_speed_rad_s();
  if (c.engine_available) {
    c.engine_speed_rad_s = std::max(w, engine_.idle_speed_rad_s());
    c.max_engine_torque_nm = engine_.MaxTorque(c.engine_speed_rad_s);
  }
  c.max_motor_torque_nm = motor_.MaxTorque(w);
  if (w > 0) c.max_motor_torque_nm = std::min(c.max_motor_torque_nm, BatteryMotorTorqueMax(w, soc));
  c.max_input_torque_nm = c.max_engine_torque_nm + c.max_motor_torque_nm;
  c.max_wheel_torque_nm = WheelTorqueForInputTorque(params_.driveline, c.max_input_torque_nm, w, ratio);
  return c;
}

}  // namespace hevsize::engine
