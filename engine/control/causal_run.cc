// Copyright 2026 The hevsize Authors.
#include "engine/control/causal_run.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "engine/common/check.h"
#include "engine/common/format.h"
#include "engine/dp/dp_grid.h"

namespace hevsize::engine {

const char* ControlStatusName(ControlStatus s) {
  switch (s) {
    case ControlStatus::kOk: return "OK";
    case ControlStatus::kInfeasible: return "INFEASIBLE";
    case ControlStatus::kNotChargeSustaining: return "NOT_CHARGE_SUSTAINING";
  }
  return "UNKNOWN";
}

int CountEngineStarts(const DpTrajectory& tr) {
  int starts = 0;
  bool on = false;
  for (double te : tr.engine_torque_nm) {
    if (te > 0 && !on) ++starts;
    on = te > 0;
  }
  return starts;
}

CausalRun::CausalRun(const Powertrain& pt, const DriveCycle& cycle, int torque_controls) : pt_(pt), cycle_(cycle) {
  HEVSIZE_CHECK(std::abs(cycle.time_step_s - pt.params().time_step_s) <= 1e-9 * pt.params().time_step_s)
      << "cycle step " << cycle.time_step_s << " != model Ts";
  HEVSIZE_CHECK(cycle.num_stages() >= 1);
  controls_.Build(pt, cycle, torque_controls);
  initial_gear_ = DpStartsMoving(cycle) ? 0 : kDpInitialGear;
  gear_ = initial_gear_;
  const int n = cycle.num_stages();
  for (auto* v : {&tr_.time_s, &tr_.speed_mps, &tr_.soc, &tr_.input_speed_rad_s, &tr_.input_torque_nm,
                  &tr_.engine_speed_rad_s, &tr_.engine_torque_nm, &tr_.motor_torque_nm, &tr_.brake_torque_nm,
                  &tr_.battery_power_w, &tr_.battery_current_a, &tr_.fuel_rate_g_s}) {
    v->reserve(n + 1);
  }
  tr_.gear.reserve(n);
  tr_.shift.reserve(n);
  SetSoc(pt.params().battery.soc_initial);
  tr_.soc.push_back(soc_);
}

void CausalRun::SetSoc(double soc) {
  soc_ = soc;
  const Battery& b = pt_.battery();
  voc_ = b.OpenCircuitVoltage(soc);
  r_dis_ = b.Resistance(soc, 1.0);
  r_chg_ = b.Resistance(soc, -1.0);
}

bool CausalRun::Drivable(int k, int g) const {
  if (g < 1 || g > gears()) return false;
  if (gear_ > 0 && std::abs(g - gear_) > 1) return false;
  return controls_.gear(k, g - 1).num_controls > 0;
}

int CausalRun::DecelerationGearCap(int k) const {
  const double w = controls_.wheel_speed_rad_s(k);
  int cap = 1;
  for (int g = 1; g <= gears(); ++g) {
    if (pt_.Ratio(g) * w >= pt_.engine().idle_speed_rad_s()) cap = g;
  }
  return cap;
}

bool CausalRun::GearAllowed(int k, int g) const {
  if (!Drivable(k, g)) return false;
  if (gear_ == 0 || controls_.wheel_torque_nm(k) > 0) return true;
  const int cap = std::max(DecelerationGearCap(k), gear_ - 1);
  if (g <= cap) return true;
  for (int h = std::max(1, gear_ - 1); h <= cap; ++h) {
    if (Drivable(k, h)) return false;  // a gear within the cap drives this stage
  }
  return true;
}

ControlStep CausalRun::Try(int k, int g, int c) const {
  ControlStep s;
  const double p = controls_.battery_power_w(k, g - 1)[c];
  const double current = BatteryCurrent(voc_, p > 0 ? r_dis_ : r_chg_, p);
  const Battery& b = pt_.battery();
  if (!(current <= b.max_discharge_current_a() && current >= -b.max_charge_current_a())) return s;
  const double next = soc_ - current * pt_.params().time_step_s / b.capacity_c();
  const BatteryParameters& bp = pt_.params().battery;
  if (next < bp.soc_min - kDpSocTolerance || next > bp.soc_max + kDpSocTolerance) return s;
  s.feasible = true;
  s.current_a = current;
  s.soc_next = next;
  return s;
}

void CausalRun::Drive(int k, int g, int c, const ControlStep& step) {
  HEVSIZE_CHECK(k == tr_.size() && step.feasible) << "stage " << k;
  const StageGear& sg = controls_.gear(k, g - 1);
  const double tm = controls_.motor_torque(k, g - 1)[c];
  const double fuel = controls_.fuel_g(k, g - 1)[c];
  const double t_in = sg.input_torque_nm;
  const double te = t_in > 0 ? std::max(t_in - tm, 0.0) : 0.0;
  const double we = te > 0 ? sg.engine_speed_rad_s : 0.0;
  const double ts = pt_.params().time_step_s;
  tr_.time_s.push_back(cycle_.time_s[k]);
  tr_.speed_mps.push_back(controls_.mean_speed_mps(k));
  tr_.gear.push_back(g);
  tr_.shift.push_back(gear_ > 0 ? g - gear_ : 0);
  tr_.input_speed_rad_s.push_back(sg.input_speed_rad_s);
  tr_.input_torque_nm.push_back(t_in);
  tr_.engine_speed_rad_s.push_back(we);
  tr_.engine_torque_nm.push_back(te);
  tr_.motor_torque_nm.push_back(tm);
  tr_.brake_torque_nm.push_back(t_in < 0 ? t_in - tm : 0.0);
  tr_.battery_power_w.push_back(controls_.battery_power_w(k, g - 1)[c]);
  tr_.battery_current_a.push_back(step.current_a);
  tr_.fuel_rate_g_s.push_back(fuel / ts);
  fuel_g_ += fuel;
  engine_work_j_ += te * we * ts;
  shifts_ += std::abs(tr_.shift.back());
  gear_ = g;
  SetSoc(step.soc_next);
  tr_.soc.push_back(soc_);
}

ControlResult CausalRun::Infeasible(int k, const std::string& controller) const {
  ControlResult r;
  r.controller = controller;
  r.status = ControlStatus::kInfeasible;
  r.infeasible_stage = k;
  r.final_soc = soc_;
  r.trajectory = tr_;
  std::string from = gear_ > 0 ? "gear " + std::to_string(gear_) + " (so gears " + std::to_string(std::max(1, gear_ - 1)) +
                                     ".." + std::to_string(std::min(gears(), gear_ + 1)) + " allowed)"
                               : "any gear (moving start)";
  r.message = controller + ": no feasible control at stage " + std::to_string(k) + " (t = " +
              ShortestDouble(cycle_.time_s[k]) + " s, " + FixedDouble(3.6 * controls_.mean_speed_mps(k), 1) +
              " km/h) from SOC " + FixedDouble(soc_, 4) + " in " + from +
              ": every control over-speeds a machine, exceeds the pack's current limits or leaves the SOC window [" +
              ShortestDouble(pt_.params().battery.soc_min) + ", " + ShortestDouble(pt_.params().battery.soc_max) +
              "]; check that the design can drive this cycle (hevsize-engine evaluate)";
  return r;
}

ControlResult CausalRun::Finish(const std::string& controller, double s_c) const {
  ControlResult r;
  r.controller = controller;
  r.status = ControlStatus::kOk;
  r.message = "drove " + std::to_string(tr_.size()) + " stages";
  const ModelParameters& p = pt_.params();
  const double q_g = p.engine.lower_heating_value_j_kg / 1000.0;
  const double soc0 = p.battery.soc_initial;
  r.fuel_g = fuel_g_;
  r.final_soc = soc_;
  r.delta_soc = soc_ - soc0;
  if (!(s_c > 0)) s_c = engine_work_j_ > 0 && fuel_g_ > 0 ? fuel_g_ * q_g / engine_work_j_ : 0.0;
  r.correction_factor = s_c;
  const double de_j = r.delta_soc * pt_.battery().OpenCircuitVoltage(soc0) * pt_.battery().capacity_c();
  r.corrected_fuel_g = fuel_g_ - s_c * de_j / q_g;
  r.shifts = shifts_;
  r.engine_starts = CountEngineStarts(tr_);
  r.distance_km = ComputeCycleStats(cycle_).distance_m / 1000.0;
  r.l_per_100km = LitresPer100Km(r.corrected_fuel_g, r.distance_km, p.engine.fuel_density_kg_l);
  r.trajectory = tr_;
  r.has_wear = HasBatteryWear(p);
  if (r.has_wear) {
    r.wear = ComputeBatteryWear(p.wear, tr_.battery_current_a, pt_.battery().capacity_ah(), p.time_step_s);
  }
  return r;
}

}  // namespace hevsize::engine
