// Copyright 2026 The hevsize Authors.
#include "engine/cycle/builtin_cycle.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <vector>

namespace hevsize::engine {
namespace {

constexpr double kKmhToMps = 1.0 / 3.6;
constexpr int kSubstepsPerSecond = 100;
constexpr double kSubstep = 1.0 / kSubstepsPerSecond;  // [s]
constexpr double kJerk = 0.15;                          // [m/s^3], launch, braking, landing
constexpr double kServiceDecel = 0.75;                  // [m/s^2]
constexpr double kSpeedSteps = 1e5;                     // Speeds are rounded to 1e-5 m/s.

// Traction envelope a_max(v): piecewise linear through these points, held
// beyond the last one. It stays below the limits of builtin_cycle.h (0.6 / 0.4
// / 0.25 m/s^2 below 40 / 40-60 / above 60 km/h) with a margin, and tapers
// before each limit so that no 1 s interval ending above 40 km/h (resp.
// 60 km/h) averages more than 0.38 (resp. 0.23) m/s^2.
struct EnvelopePoint {
  double speed_mps;
  double accel_mps2;
};
constexpr EnvelopePoint kTractionEnvelope[] = {
    {0.0, 0.55}, {8.0, 0.55}, {10.5, 0.38}, {15.5, 0.38}, {16.2, 0.23}};

double TractionLimit(double v) {
  const EnvelopePoint* p = kTractionEnvelope;
  const int n = static_cast<int>(std::size(kTractionEnvelope));
  if (v >= p[n - 1].speed_mps) return p[n - 1].accel_mps2;
  int i = 0;
  while (v >= p[i + 1].speed_mps) ++i;
  const double w = (v - p[i].speed_mps) / (p[i + 1].speed_mps - p[i].speed_mps);
  return p[i].accel_mps2 + w * (p[i + 1].accel_mps2 - p[i].accel_mps2);
}

// Drive to `target_kmh`, then hold it for `hold_s` seconds. A target of 0 is a
// stop; its hold is the dwell.
struct Phase {
  double target_kmh;
  int hold_s;
};

// The schedule: an initial idle, 16 delivery legs (launch, cruise with
// optional speed changes, stop, dwell), a final idle.
constexpr Phase kSchedule[] = {
    {0, 10},                                // initial idle
    {32, 15}, {0, 25},                      // leg 1: urban
    {45, 20}, {38, 10}, {45, 10}, {0, 20},  // leg 2: urban, slows for a junction
    {40, 15}, {0, 35},                      // leg 3: urban
    {58, 25}, {0, 15},                      // leg 4: arterial
    {50, 20}, {42, 15}, {0, 25},            // leg 5: urban, slows before the stop
    {62, 30}, {56, 15}, {62, 20}, {0, 12},  // leg 6: arterial
    {30, 10}, {0, 45},                      // leg 7: urban, short hop
    {48, 20}, {0, 30},                      // leg 8: urban
    {75, 45}, {70, 20}, {78, 20}, {0, 18},  // leg 9: expressway
    {36, 10}, {0, 40},                      // leg 10: urban
    {60, 20}, {0, 20},                      // leg 11: arterial
    {42, 20}, {34, 10}, {42, 10}, {0, 25},  // leg 12: urban
    {55, 25}, {0, 30},                      // leg 13: arterial
    {65, 25}, {58, 15}, {0, 15},            // leg 14: arterial
    {38, 15}, {0, 30},                      // leg 15: urban
    {40, 15}, {0, 5},                       // leg 16: urban, back to the depot; final idle
};

// Jerk-limited speed controller: one substep from (v, a) towards `target`.
// The acceleration moves by at most kJerk per second and is bounded by the
// traction envelope (or kServiceDecel); near the target it follows
// |a| = sqrt(2 * kJerk * |target - v|), which reaches a = 0 exactly at the
// target when the acceleration is then ramped down at kJerk.
struct Motion {
  double v = 0.0;  // [m/s]
  double a = 0.0;  // [m/s^2]

  // Returns true, without moving, when the target is already reached
  // (v == target, a == 0); otherwise moves one substep and returns false.
  bool StepTowards(double target) {
    const double gap = target - v;
    if (gap == 0.0) {
      a = 0.0;
      return true;
    }
    const double landing = std::sqrt(2.0 * kJerk * std::abs(gap));
    if (gap > 0.0) {
      a = std::min({a + kJerk * kSubstep, TractionLimit(v), landing});
    } else {
      a = std::max({a - kJerk * kSubstep, -kServiceDecel, -landing});
    }
    const double next = v + a * kSubstep;
    if (gap > 0.0 ? next >= target : next <= target) {  // Arrives or would overshoot.
      v = target;
      a = 0.0;
    } else {
      v = next;
    }
    return false;
  }
};

}  // namespace

DriveCycle BuiltinUrbanDeliveryCycle() {
  DriveCycle cycle;
  cycle.name = kBuiltinCycleName;
  cycle.source = "builtin";
  cycle.time_step_s = 1.0;

  Motion motion;
  int64_t substep = 0;
  const auto record = [&] {
    cycle.time_s.push_back(static_cast<double>(substep / kSubstepsPerSecond));
    cycle.speed_mps.push_back(std::round(motion.v * kSpeedSteps) / kSpeedSteps);
  };
  // Advances one substep; records a sample on each whole second.
  const auto tick = [&] {
    ++substep;
    if (substep % kSubstepsPerSecond == 0) record();
  };

  record();  // t = 0
  for (const Phase& phase : kSchedule) {
    const double target = phase.target_kmh * kKmhToMps;
    while (!motion.StepTowards(target)) tick();
    for (int i = 0; i < phase.hold_s * kSubstepsPerSecond; ++i) tick();
  }
  while (substep % kSubstepsPerSecond != 0) tick();  // Finish the last second.

  cycle.grade.assign(cycle.time_s.size(), 0.0);
  return cycle;
}

}  // namespace hevsize::engine
