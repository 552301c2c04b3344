// Copyright 2026 The hevsize Authors.
#include "server/fingerprint.h"

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "engine/common/format.h"
#include "server/sha256.h"

namespace hevsize::server {
namespace {

void Put(std::ostringstream& o, const char* key, double v) { o << key << '=' << ShortestDouble(v) << '\n'; }

void PutTable(std::ostringstream& o, const char* key, const engine::LinearTable& t) {
  o << key << '=';
  for (size_t i = 0; i < t.x.size(); ++i) o << ShortestDouble(t.x[i]) << ':' << ShortestDouble(t.y[i]) << ';';
  o << '\n';
}

std::string Bits(double v) {
  if (v == 0) v = 0.0;  // -0 -> 0
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(b));
  return buf;
}

}  // namespace

std::string ModelFingerprintText(const engine::ModelParameters& p, const std::vector<engine::WeightedCycle>& cycles,
                                 const engine::DpOptions& dp) {
  std::ostringstream o;
  o << "hevsize-model-fingerprint 1\nprofile=" << p.profile << "\nversion=" << p.version << '\n';
  Put(o, "time_step_s", p.time_step_s);
  const auto& v = p.vehicle;
  Put(o, "vehicle.curb_mass_kg", v.curb_mass_kg);
  Put(o, "vehicle.payload_kg", v.payload_kg);
  Put(o, "vehicle.wheel_inertia_kg_m2", v.wheel_inertia_kg_m2);
  Put(o, "vehicle.wheel_radius_m", v.wheel_radius_m);
  Put(o, "vehicle.drag_coefficient", v.drag_coefficient);
  Put(o, "vehicle.frontal_area_m2", v.frontal_area_m2);
  Put(o, "vehicle.rolling_resistance", v.rolling_resistance);
  Put(o, "vehicle.air_density_kg_m3", v.air_density_kg_m3);
  Put(o, "vehicle.gravity_m_s2", v.gravity_m_s2);
  const auto& d = p.driveline;
  o << "driveline.gear_ratios=";
  for (double r : d.gear_ratios) o << ShortestDouble(r) << ';';
  o << '\n';
  Put(o, "driveline.gear_efficiency", d.gear_efficiency);
  Put(o, "driveline.final_drive_efficiency", d.final_drive_efficiency);
  Put(o, "driveline.viscous_loss_nms", d.viscous_loss_nms);
  const auto& e = p.engine;
  Put(o, "engine.displacement_m3", e.displacement_m3);
  Put(o, "engine.stroke_m", e.stroke_m);
  Put(o, "engine.e00", e.e00);
  Put(o, "engine.e01", e.e01);
  Put(o, "engine.e02", e.e02);
  Put(o, "engine.e10", e.e10);
  Put(o, "engine.e11", e.e11);
  Put(o, "engine.pmloss0_pa", e.pmloss0_pa);
  Put(o, "engine.pmloss2_pa_s2_m2", e.pmloss2_pa_s2_m2);
  Put(o, "engine.lower_heating_value_j_kg", e.lower_heating_value_j_kg);
  Put(o, "engine.fuel_density_kg_l", e.fuel_density_kg_l);
  Put(o, "engine.idle_speed_rad_s", e.idle_speed_rad_s);
  Put(o, "engine.max_speed_rad_s", e.max_speed_rad_s);
  Put(o, "engine.rated_power_w", e.rated_power_w);
  PutTable(o, "engine.full_load_torque_nm", e.full_load_torque_nm);
  const auto& m = p.motor;
  Put(o, "motor.max_torque_nm", m.max_torque_nm);
  Put(o, "motor.max_speed_rad_s", m.max_speed_rad_s);
  Put(o, "motor.max_power_w", m.max_power_w);
  Put(o, "motor.efficiency", m.efficiency);
  const auto& b = p.battery;
  Put(o, "battery.modules", b.modules);
  Put(o, "battery.module_capacity_ah", b.module_capacity_ah);
  Put(o, "battery.terminal_resistance_ohm", b.terminal_resistance_ohm);
  PutTable(o, "battery.module_voc_v", b.module_voc_v);
  PutTable(o, "battery.module_r_discharge_ohm", b.module_r_discharge_ohm);
  PutTable(o, "battery.module_r_charge_ohm", b.module_r_charge_ohm);
  Put(o, "battery.max_discharge_c_rate", b.max_discharge_c_rate);
  Put(o, "battery.max_charge_c_rate", b.max_charge_c_rate);
  Put(o, "battery.soc_min", b.soc_min);
  Put(o, "battery.soc_max", b.soc_max);
  Put(o, "battery.soc_initial", b.soc_initial);
  Put(o, "battery.module_nominal_voltage_v", b.module_nominal_voltage_v);
  Put(o, "dp.soc_step", dp.soc_step);
  o << "dp.torque_controls=" << dp.torque_controls << '\n';
  Put(o, "dp.shift_penalty_g", dp.shift_penalty_g);
  o << "dp.boundary=" << engine::DpBoundaryMethodName(dp.boundary) << '\n';
  for (const engine::WeightedCycle& c : cycles) {
    o << "cycle=" << c.cycle.name << " weight=" << ShortestDouble(c.weight) << " step=" << ShortestDouble(c.cycle.time_step_s)
      << " samples=" << c.cycle.speed_mps.size() << " content=";
    Sha256 h;
    for (size_t i = 0; i < c.cycle.speed_mps.size(); ++i) {
      const std::string row = Bits(c.cycle.time_s[i]) + Bits(c.cycle.speed_mps[i]) + Bits(c.cycle.grade[i]);
      h.Update(row);
    }
    o << DigestHex(h.Finish()) << '\n';
  }
  return o.str();
}

std::string ModelFingerprint(const engine::ModelParameters& params, const std::vector<engine::WeightedCycle>& cycles,
                             const engine::DpOptions& dp) {
  return Sha256Hex(ModelFingerprintText(params, cycles, dp));
}

std::string EvaluationKey(const std::string& fingerprint, const engine::DesignVariables& design) {
  std::string text = "eval " + fingerprint;
  for (double v : design.ToArray()) text.append(" ").append(Bits(v));
  return Sha256Hex(text);
}

std::string PerformanceRecordKey(const std::string& fingerprint, const engine::PerformanceBounds& b,
                                 const engine::DesignVariables& design) {
  std::string text = "perf " + fingerprint;
  for (double v : {b.doh_max, b.top_speed_min_m_s, b.accel_time_max_s, b.accel_target_m_s, b.grade_speed_m_s,
                   b.grade_min}) {
    text.append(" ").append(Bits(v));
  }
  for (double v : design.ToArray()) text.append(" ").append(Bits(v));
  return Sha256Hex(text);
}

}  // namespace hevsize::server
