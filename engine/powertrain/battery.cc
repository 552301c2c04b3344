// Copyright 2026 The hevsize Authors.
#include "engine/powertrain/battery.h"

#include <algorithm>

namespace hevsize::engine {

Battery::Battery(const BatteryParameters& p, double bat_num, double bat_ah)
    : p_(p),
      modules_(p.modules * bat_num),
      capacity_ah_(p.module_capacity_ah * bat_ah),
      resistance_scale_(bat_num / bat_ah * p.modules) {
  HEVSIZE_CHECK(bat_num > 0 && bat_ah > 0);
}

double Battery::Resistance(double soc, double power_w) const {
  const double module_r = power_w > 0 ? p_.module_r_discharge_ohm(soc) : p_.module_r_charge_ohm(soc);
  return resistance_scale_ * (module_r + p_.terminal_resistance_ohm);
}

BatteryStep Battery::Step(double soc, double power_w, double time_step_s) const {
  BatteryStep s;
  s.current_a = BatteryCurrent(OpenCircuitVoltage(soc), Resistance(soc, power_w), power_w);
  s.feasible = !std::isnan(s.current_a) && s.current_a <= max_discharge_current_a() &&
               s.current_a >= -max_charge_current_a();
  s.soc_next = soc - s.current_a * time_step_s / capacity_c();
  return s;
}

double Battery::MaxDischargePower(double soc) const {
  const double v = OpenCircuitVoltage(soc);
  const double r = Resistance(soc, 1.0);
  // P(I) = V*I - R*I^2 peaks at I = V/(2R) (the root limit).
  const double i = std::min(max_discharge_current_a(), v / (2 * r));
  return v * i - r * i * i;
}

double Battery::MaxChargePower(double soc) const {
  const double v = OpenCircuitVoltage(soc);
  const double r = Resistance(soc, -1.0);
  const double i = -max_charge_current_a();
  return v * i - r * i * i;
}

}  // namespace hevsize::engine
