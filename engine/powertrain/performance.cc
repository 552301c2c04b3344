// Copyright 2026 The hevsize Authors.
#include "engine/powertrain/performance.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/common/format.h"
#include "engine/powertrain/achievable_trace.h"
#include "engine/powertrain/driveline.h"
#include "engine/powertrain/vehicle.h"

namespace hevsize::engine {
namespace {

constexpr double kTopSpeedCap = 100.0;   // m/s
constexpr double kTopSpeedScan = 0.05;   // m/s
constexpr double kAccelStep = 0.01;      // m/s

double Soc0(const Powertrain& pt) { return pt.params().battery.soc_initial; }

// Surplus force on a flat road at speed v > 0.
double FlatSurplus(const Powertrain& pt, double v) {
  return MaxTractiveForce(pt, v, Soc0(pt)) - SteadyResistanceForce(pt.params().vehicle, v, 0.0);
}

ConstraintCheck Check(std::string name, std::string unit, double value, double bound,
                      ConstraintCheck::Sense sense) {
  ConstraintCheck c{std::move(name), std::move(unit), value, bound, sense, false};
  c.ok = sense == ConstraintCheck::Sense::kUpper ? value <= bound : value >= bound;
  return c;
}

}  // namespace

double MachineTractiveForce(const Powertrain& pt, double speed_m_s, double soc) {
  const VehicleParameters& v = pt.params().vehicle;
  const double wheel_speed = speed_m_s / v.wheel_radius_m;
  double best = 0;
  for (int g = 1; g <= pt.num_gears(); ++g) {
    const GearCapability c = pt.Capability(g, wheel_speed, soc);
    if (c.feasible) best = std::max(best, c.max_wheel_torque_nm / v.wheel_radius_m);
  }
  return best;
}

double TractionLimitForce(const Powertrain& pt, double grade) {
  const ModelParameters& p = pt.params();
  if (!HasBatteryWear(p)) return std::numeric_limits<double>::infinity();
  return p.traction.friction_coefficient * p.traction.drive_axle_load_share * p.vehicle.mass_kg() *
         p.vehicle.gravity_m_s2 / std::sqrt(1 + grade * grade);
}

double MaxTractiveForce(const Powertrain& pt, double speed_m_s, double soc, double grade) {
  return std::min(MachineTractiveForce(pt, speed_m_s, soc), TractionLimitForce(pt, grade));
}

double TopSpeed(const Powertrain& pt) {
  double lo = kTopSpeedScan;
  if (FlatSurplus(pt, lo) < 0) return 0.0;
  while (lo < kTopSpeedCap) {
    const double hi = std::min(lo + kTopSpeedScan, kTopSpeedCap);
    if (FlatSurplus(pt, hi) < 0) {
      double a = lo, b = hi;  // surplus(a) >= 0 > surplus(b)
      while (b - a > 1e-9) {
        const double m = 0.5 * (a + b);
        (FlatSurplus(pt, m) >= 0 ? a : b) = m;
      }
      return a;
    }
    lo = hi;
  }
  return kTopSpeedCap;
}

double AccelerationTime(const Powertrain& pt, double target_speed_m_s) {
  const double mr = pt.params().vehicle.effective_mass_kg();
  const int n = static_cast<int>(std::ceil(target_speed_m_s / kAccelStep));
  const double dv = target_speed_m_s / n;
  double t = 0;
  for (int i = 0; i < n; ++i) {
    const double v = (i + 0.5) * dv;  // midpoint, v > 0
    const double net = FlatSurplus(pt, v);
    if (!(net > 0)) return std::numeric_limits<double>::infinity();
    t += mr * dv / net;
  }
  return t;
}

double Gradeability(const Powertrain& pt, double speed_m_s) {
  const VehicleParameters& v = pt.params().vehicle;
  // No [v > 0] factor here: the climb is judged at `speed_m_s`, rolling included.
  const double aero = 0.5 * v.air_density_kg_m3 * v.drag_coefficient * v.frontal_area_m2 * speed_m_s * speed_m_s;
  const double weight = v.mass_kg() * v.gravity_m_s2;
  const double q = (MachineTractiveForce(pt, speed_m_s, Soc0(pt)) - aero) / weight;
  // c_r*cos(a) + sin(a) = sqrt(1 + c_r^2) * sin(a + phi), phi = atan(c_r).
  const double amplitude = std::sqrt(1 + v.rolling_resistance * v.rolling_resistance);
  const double phi = std::atan(v.rolling_resistance);
  double alpha = std::asin(std::clamp(q / amplitude, -1.0, 1.0)) - phi;
  if (HasBatteryWear(pt.params())) {
    // Section 13.3: mu*phi_d*cos(a) >= c_r*cos(a) + sin(a) + aero/(M g), i.e.
    // A*cos(a) - sin(a) = sqrt(1 + A^2) * cos(a + psi) >= aero/(M g) with
    // A = mu*phi_d - c_r, psi = atan2(1, A). Both sides are monotone in a, so
    // the gradeability is the smaller of the two angles.
    const TractionParameters& t = pt.params().traction;
    const double a = t.friction_coefficient * t.drive_axle_load_share - v.rolling_resistance;
    const double alpha_traction =
        std::acos(std::clamp(aero / weight / std::sqrt(1 + a * a), -1.0, 1.0)) - std::atan2(1.0, a);
    alpha = std::min(alpha, alpha_traction);
  }
  return std::tan(alpha);
}

CycleFollowability CheckCycle(const Powertrain& pt, const DriveCycle& cycle) {
  CycleFollowability r;
  const VehicleParameters& veh = pt.params().vehicle;
  const double soc0 = Soc0(pt);
  const double ts = cycle.time_step_s;
  constexpr double kNone = -std::numeric_limits<double>::infinity();
  double worst_force = kNone, worst_power = kNone;
  for (int k = 0; k < cycle.num_stages(); ++k) {
    const double v = 0.5 * (cycle.speed_mps[k] + cycle.speed_mps[k + 1]);
    const double a = (cycle.speed_mps[k + 1] - cycle.speed_mps[k]) / ts;
    if (v <= 0) continue;  // standstill: engine off, nothing asked
    const WheelDemand d = ComputeWheelDemand(veh, v, a, cycle.grade[k]);
    bool any_gear = false;
    double best_torque = 0;
    for (int g = 1; g <= pt.num_gears(); ++g) {
      const GearCapability c = pt.Capability(g, d.speed_rad_s, soc0);
      if (!c.feasible) continue;
      best_torque = any_gear ? std::max(best_torque, c.max_wheel_torque_nm) : c.max_wheel_torque_nm;
      any_gear = true;
    }
    // The drive axle's limit (section 13.3; infinite under the other profiles).
    best_torque = std::min(best_torque, TractionLimitForce(pt, cycle.grade[k]) * veh.wheel_radius_m);
    // Braking needs only a gear in which the motor can turn (the friction
    // brake takes what regeneration cannot); traction needs the torque too.
    const bool traction = d.torque_nm > 0;
    const bool followed = any_gear && (!traction || d.torque_nm <= best_torque);
    if (traction || !any_gear) {
      const double available = any_gear ? std::max(best_torque, 0.0) : 0.0;
      worst_force = std::max(worst_force, (std::abs(d.torque_nm) - available) / veh.wheel_radius_m);
      worst_power = std::max(worst_power, (std::abs(d.torque_nm) - available) * d.speed_rad_s);
    }
    if (followed) continue;
    ++r.failing_stages;
    if (!r.ok) continue;
    r.ok = false;
    r.first_failing_stage = k;
    r.time_s = cycle.time_s[k];
    r.speed_mps = v;
    r.power_asked_w = d.power_w();
    r.power_available_w = any_gear ? best_torque * d.speed_rad_s : 0.0;
    const std::string where = "stage " + std::to_string(k) + " (t = " + ShortestDouble(cycle.time_s[k]) +
                              " s, v = " + FixedDouble(v * 3.6, 1) + " km/h)";
    r.reason = any_gear ? where + " asks " + FixedDouble(r.power_asked_w / 1000, 1) +
                              " kW at the wheel; the best gear gives " +
                              FixedDouble(r.power_available_w / 1000, 1) + " kW"
                        : where + ": the motor over-speeds in every gear";
  }
  r.max_force_deficit_n = worst_force == kNone ? 0.0 : worst_force;
  r.max_power_deficit_w = worst_power == kNone ? 0.0 : worst_power;
  return r;
}

PerformanceReport EvaluatePerformance(const Powertrain& pt, const DriveCycle* cycle) {
  PerformanceReport r;
  const PerformanceBounds& b = pt.params().bounds;
  r.figures = pt.Figures();
  r.vehicle_mass_kg = pt.vehicle_mass_kg();
  r.component_mass = pt.component_mass();
  r.doh = r.figures.doh;
  r.top_speed_m_s = TopSpeed(pt);
  r.accel_time_s = AccelerationTime(pt, b.accel_target_m_s);
  r.grade = Gradeability(pt, b.grade_speed_m_s);
  using Sense = ConstraintCheck::Sense;
  r.checks.push_back(Check("doh", "-", r.doh, b.doh_max, Sense::kUpper));
  r.checks.back().ok = r.checks.back().ok && r.doh > 0;
  r.checks.push_back(Check("top_speed_mph", "mph", r.top_speed_m_s / kMphToMps, b.top_speed_min_m_s / kMphToMps,
                           Sense::kLower));
  r.checks.push_back(Check("accel_0_50mph_s", "s", r.accel_time_s, b.accel_time_max_s, Sense::kUpper));
  r.checks.push_back(Check("grade_6mph_percent", "%", 100 * r.grade, 100 * b.grade_min, Sense::kLower));
  std::string cycle_reason;  // the violation's detail
  if (cycle != nullptr && IsPaper2012(pt.params())) {
    r.cycle_checked = true;
    r.cycle = CheckCycle(pt, *cycle);
    ConstraintCheck c = Check("cycle", "kN", r.cycle.max_force_deficit_n / 1000, 0.0, Sense::kUpper);
    c.ok = r.cycle.ok;
    r.checks.push_back(c);
    cycle_reason = r.cycle.reason;
  } else if (cycle != nullptr) {
    r.cycle_checked = true;
    r.trace = ComputeAchievableTrace(pt, *cycle);
    r.cycle = CheckCycle(pt, AchievedCycle(*cycle, *r.trace));
    const AchievableTrace& t = *r.trace;
    ConstraintCheck c =
        Check("cycle", "%", t.distance_shortfall_percent, b.trace_shortfall_max_percent, Sense::kUpper);
    c.ok = t.WithinShortfall(b.trace_shortfall_max_percent) && r.cycle.ok;
    r.checks.push_back(c);
    if (t.cannot_move) {
      cycle_reason = t.cannot_move->message;
    } else if (!(t.distance_shortfall_percent <= b.trace_shortfall_max_percent)) {
      cycle_reason = "distance shortfall of the achievable trace " + FixedDouble(t.distance_shortfall_percent, 3) +
                     " % exceeds trace_shortfall_max_percent " + ShortestDouble(b.trace_shortfall_max_percent) +
                     " %; largest speed deficit " + FixedDouble(t.max_speed_deficit_kmh, 1) + " km/h";
    } else if (!r.cycle.ok) {
      cycle_reason = "achieved trace: " + r.cycle.reason;
    }
  }
  r.feasible = true;
  for (const ConstraintCheck& c : r.checks) {
    if (c.ok) continue;
    r.feasible = false;
    r.violations.push_back(c.name + " = " + ShortestDouble(c.value) + " violates " +
                           (c.sense == Sense::kUpper ? "<= " : ">= ") + ShortestDouble(c.bound) +
                           (c.name == "cycle" ? " (" + cycle_reason + ")" : ""));
  }
  return r;
}

}  // namespace hevsize::engine
