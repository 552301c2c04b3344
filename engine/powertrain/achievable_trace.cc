// Copyright 2026 The hevsize Authors.
#include "engine/powertrain/achievable_trace.h"

#include <algorithm>
#include <utility>

#include "engine/common/check.h"
#include "engine/common/format.h"
#include "engine/powertrain/performance.h"
#include "engine/powertrain/vehicle.h"

namespace hevsize::engine {
namespace {

constexpr double kMpsToKmh = 3.6;

// Whether the stage v -> v_next over `ts` on `grade` is followable in the
// backward model: the force eq. 2.9 asks at the mean speed is at most the
// largest tractive force there (braking stages always are).
bool Followable(const Powertrain& pt, double v, double v_next, double grade, double ts) {
  const double mean = 0.5 * (v + v_next);
  const double asked = RoadLoadForce(pt.params().vehicle, mean, (v_next - v) / ts, grade);
  if (asked <= 0) return true;
  return asked <= MaxTractiveForce(pt, mean, pt.params().battery.soc_initial, grade);
}

}  // namespace

double ReachableSpeed(const Powertrain& pt, double speed_m_s, double target_m_s, double grade,
                      double time_step_s) {
  HEVSIZE_CHECK(speed_m_s >= 0 && target_m_s >= 0 && time_step_s > 0);
  if (target_m_s <= 0 || Followable(pt, speed_m_s, target_m_s, grade, time_step_s)) return target_m_s;
  // Scan down for the first followable speed; 0 (stop, brakes hold) always is.
  double hi = target_m_s;
  double lo = target_m_s - kTraceScanStep;
  while (lo > 0 && !Followable(pt, speed_m_s, lo, grade, time_step_s)) {
    hi = lo;
    lo -= kTraceScanStep;
  }
  lo = std::max(lo, 0.0);
  // Invariant: lo followable (or 0), hi not.
  while (hi - lo > kTraceBisection) {
    const double mid = 0.5 * (lo + hi);
    (Followable(pt, speed_m_s, mid, grade, time_step_s) ? lo : hi) = mid;
  }
  return lo;
}

AchievableTrace ComputeAchievableTrace(const Powertrain& pt, const DriveCycle& cycle) {
  const int n = cycle.num_stages();
  HEVSIZE_CHECK(n >= 1);
  HEVSIZE_CHECK(cycle.time_s.size() == cycle.speed_mps.size() && cycle.grade.size() == cycle.speed_mps.size());
  const double ts = cycle.time_step_s;
  const std::vector<double>& v = cycle.speed_mps;
  AchievableTrace r;
  r.speed_mps.resize(v.size());
  r.speed_mps[0] = v[0];
  r.max_speed_deficit_time_s = cycle.time_s[0];
  double deficit = 0;
  for (int k = 0; k < n; ++k) {
    const double from = r.speed_mps[k];
    const double to = ReachableSpeed(pt, from, v[k + 1], cycle.grade[k], ts);
    r.speed_mps[k + 1] = to;
    if (to < v[k + 1]) ++r.full_power_stages;
    if (v[k + 1] - to > deficit) {
      deficit = v[k + 1] - to;
      r.max_speed_deficit_time_s = cycle.time_s[k + 1];
    }
    if (!r.cannot_move && v[k + 1] >= kCycleIdleSpeed && to < kCycleIdleSpeed) {
      TraceCannotMove c;
      c.stage = k;
      c.time_s = cycle.time_s[k];
      c.grade = cycle.grade[k];
      c.max_force_n = MaxTractiveForce(pt, kCycleIdleSpeed, pt.params().battery.soc_initial, c.grade);
      c.resistance_n = SteadyResistanceForce(pt.params().vehicle, kCycleIdleSpeed, cycle.grade[k]);
      c.message = "stage " + std::to_string(k) + " (t = " + ShortestDouble(c.time_s) + " s, grade " +
                  FixedDouble(100 * c.grade, 1) + " %): the truck cannot move: the largest tractive force " +
                  FixedDouble(c.max_force_n / 1000, 1) + " kN does not cover the rolling and grade resistance " +
                  FixedDouble(c.resistance_n / 1000, 1) + " kN";
      r.cannot_move = std::move(c);
    }
  }
  double d = 0, d_ach = 0;
  for (int k = 0; k < n; ++k) {
    d += 0.5 * (v[k] + v[k + 1]) * ts;
    d_ach += 0.5 * (r.speed_mps[k] + r.speed_mps[k + 1]) * ts;
  }
  r.scheduled_distance_m = d;
  r.achieved_distance_m = d_ach;
  r.distance_shortfall_percent = d > 0 ? 100 * (1 - d_ach / d) : 0.0;
  r.max_speed_deficit_kmh = kMpsToKmh * deficit;
  r.full_power_s = r.full_power_stages * ts;
  return r;
}

DriveCycle AchievedCycle(const DriveCycle& cycle, const AchievableTrace& trace) {
  HEVSIZE_CHECK(trace.speed_mps.size() == cycle.speed_mps.size());
  DriveCycle out = cycle;
  out.name = cycle.name + "-achieved";
  out.speed_mps = trace.speed_mps;
  return out;
}

DriveCycle DpCycle(const Powertrain& pt, const DriveCycle& cycle) {
  if (IsPaper2012(pt.params())) return cycle;
  return AchievedCycle(cycle, ComputeAchievableTrace(pt, cycle));
}

}  // namespace hevsize::engine
