// Copyright 2026 The hevsize Authors.
#include "engine/powertrain/component_mass.h"

#include <cmath>
#include <string>
#include <string_view>

#include "engine/common/check.h"
#include "engine/common/range_check.h"

namespace hevsize::engine {
Status ValidateMassParameters(const MassParameters& p) {
  return CheckRanges(
      "MassParameters.",
      {
          {"base_vehicle_mass_kg", p.base_vehicle_mass_kg, 0.0, true, 100000.0, "(0, 100000]"},
          {"battery_module_mass_kg", p.battery_module_mass_kg, 0.0, false, 1000.0, "[0, 1000]"},
          {"baseline_battery_modules", p.baseline_battery_modules, 0.0, true, 1000.0, "(0, 1000]"},
          {"motor_mass_kg_per_nm", p.motor_mass_kg_per_nm, 0.0, false, 10.0, "[0, 10]"},
          {"baseline_motor_torque_nm", p.baseline_motor_torque_nm, 0.0, true, 100000.0, "(0, 100000]"},
          {"inverter_mass_kg_per_kw", p.inverter_mass_kg_per_kw, 0.0, false, 10.0, "[0, 10]"},
          {"baseline_motor_power_kw", p.baseline_motor_power_kw, 0.0, true, 10000.0, "(0, 10000]"},
          {"engine_mass_kg_per_kw", p.engine_mass_kg_per_kw, 0.0, false, 50.0, "[0, 50]"},
          {"baseline_engine_power_kw", p.baseline_engine_power_kw, 0.0, true, 10000.0, "(0, 10000]"},
      });
}

Status ValidatePayloadKg(double payload_kg) {
  return CheckRange("payload_kg", payload_kg, 0.0, false, kMaxPayloadKg, "[0, 20000]");
}

ComponentMass ComputeComponentMass(const MassParameters& p, const DesignVariables& design) {
  ComponentMass m;
  m.battery_kg = p.battery_module_mass_kg * p.baseline_battery_modules * (design.bat_num * design.bat_ah - 1.0);
  m.motor_kg = p.motor_mass_kg_per_nm * p.baseline_motor_torque_nm * (design.mot_tor - 1.0);
  m.inverter_kg = p.inverter_mass_kg_per_kw * p.baseline_motor_power_kw * (design.motorp - 1.0);
  m.engine_kg = p.engine_mass_kg_per_kw * p.baseline_engine_power_kw * (design.vdscale - 1.0);
  return m;
}

double VehicleMassKg(const MassParameters& p, const DesignVariables& design, double payload_kg) {
  HEVSIZE_CHECK(payload_kg >= 0.0 && payload_kg <= kMaxPayloadKg)
      << "payload_kg = " << payload_kg << " is outside [0, " << kMaxPayloadKg
      << "]; validate it with ValidatePayloadKg";
  return p.base_vehicle_mass_kg + payload_kg + ComputeComponentMass(p, design).delta_kg();
}

}  // namespace hevsize::engine
