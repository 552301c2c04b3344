// Copyright 2026 The hevsize Authors.
#include "engine/cycle/builtin_cycle.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/cycle/drive_cycle.h"
#include "tests/test_support.h"

namespace hevsize::engine {
namespace {

using ::hevsize::testing::IsOk;

constexpr double kKmh = 1.0 / 3.6;  // [m/s] per km/h
// Speeds are rounded to 1e-5 m/s = 3.6e-5 km/h: 30 km/h is stored as 8.33333
// m/s = 29.999988 km/h.
constexpr double kRoundingKmh = 1e-4;

TEST(BuiltinCycleTest, IsDeterministic) {
  const DriveCycle a = BuiltinUrbanDeliveryCycle();
  const DriveCycle b = BuiltinUrbanDeliveryCycle();
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.source, b.source);
  EXPECT_EQ(a.time_step_s, b.time_step_s);
  EXPECT_EQ(a.time_s, b.time_s);  // Bit-identical.
  EXPECT_EQ(a.speed_mps, b.speed_mps);
  EXPECT_EQ(a.grade, b.grade);
}

TEST(BuiltinCycleTest, IsAValidOneSecondCycleWithZeroGrade) {
  const DriveCycle cycle = BuiltinUrbanDeliveryCycle();
  EXPECT_EQ(cycle.name, "builtin-urban-delivery");
  EXPECT_EQ(cycle.name, kBuiltinCycleName);
  EXPECT_EQ(cycle.source, "builtin");
  EXPECT_THAT(ValidateCycle(cycle), IsOk());
  EXPECT_EQ(CycleWarnings(cycle), std::vector<std::string>{});  // a plausible cycle, no warning
  EXPECT_EQ(cycle.time_step_s, 1.0);
  for (size_t k = 0; k < cycle.time_s.size(); ++k) {
    ASSERT_EQ(cycle.time_s[k], static_cast<double>(k));  // Integer times from 0.
    ASSERT_EQ(cycle.grade[k], 0.0);
    // Rounded to 1e-5 m/s: v * 1e5 is an integer up to floating-point error.
    const double steps = cycle.speed_mps[k] * 1e5;
    ASSERT_NEAR(steps, std::round(steps), 1e-6) << "t = " << k;
  }
  const CycleStats stats = ComputeCycleStats(cycle);
  EXPECT_GE(stats.duration_s, 1200.0);
  EXPECT_LE(stats.duration_s, 2400.0);
  EXPECT_LE(stats.max_speed_mps / kKmh, 80.0 + kRoundingKmh);
}

TEST(BuiltinCycleTest, StartsAndEndsWithAFewSecondsOfIdle) {
  const std::vector<double>& v = BuiltinUrbanDeliveryCycle().speed_mps;
  ASSERT_GE(v.size(), 10u);
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(v[k], 0.0) << "t = " << k;
    EXPECT_EQ(v[v.size() - 1 - k], 0.0) << "t = " << v.size() - 1 - k;
  }
}

// Plateaus (>= 10 s at one nonzero speed) are the cruises: all inside
// [30, 80] km/h, with urban (30-50), arterial (55-65) and fast (70-80) ones.
// Runs of standstill between legs are the stops: 15 to 25 legs, each dwell
// 10 to 60 s (+1 sample, since the stop may land between two samples).
TEST(BuiltinCycleTest, HasDeliveryLegsWithCruisesAndDwells) {
  const std::vector<double>& v = BuiltinUrbanDeliveryCycle().speed_mps;
  int urban = 0, arterial = 0, fast = 0, stops = 0;
  size_t k = 0;
  while (k < v.size()) {
    size_t end = k;
    while (end < v.size() && v[end] == v[k]) ++end;
    const size_t run = end - k;
    const double kmh = v[k] / kKmh;
    if (v[k] > 0.0 && run >= 10) {
      EXPECT_GE(kmh, 30.0 - kRoundingKmh) << "cruise at t = " << k;
      EXPECT_LE(kmh, 80.0 + kRoundingKmh) << "cruise at t = " << k;
      urban += kmh <= 50.0 + kRoundingKmh;
      arterial += kmh >= 55.0 - kRoundingKmh && kmh <= 65.0 + kRoundingKmh;
      fast += kmh >= 70.0 - kRoundingKmh;
    }
    if (v[k] == 0.0 && k > 0 && end < v.size()) {  // A stop between two legs.
      ++stops;
      EXPECT_GE(run, 10u) << "dwell at t = " << k;
      EXPECT_LE(run, 61u) << "dwell at t = " << k;
    }
    k = end;
  }
  const int legs = stops + 1;
  EXPECT_GE(legs, 15);
  EXPECT_LE(legs, 25);
  EXPECT_GE(urban, 5);
  EXPECT_GE(arterial, 3);
  EXPECT_GE(fast, 1);
}

// The limits of builtin_cycle.h, applied to each 1 s forward difference
// a_k = v_k+1 - v_k by the band of its higher end speed (the stricter reading):
// a_k <= 0.6 below 40 km/h, 0.4 in [40, 60) km/h, 0.25 from 60 km/h;
// a_k >= -0.9 m/s^2. The ramps are jerk-limited: |a_k+1 - a_k| <= 0.15 m/s^3
// in the generator, 0.16 allowed for the sampling and the 1e-5 rounding.
TEST(BuiltinCycleTest, AccelerationsATruckCanFollow) {
  const std::vector<double>& v = BuiltinUrbanDeliveryCycle().speed_mps;
  std::vector<double> a(v.size() - 1);
  for (size_t k = 0; k + 1 < v.size(); ++k) {
    a[k] = v[k + 1] - v[k];
    const double top = std::max(v[k], v[k + 1]);
    const double limit = top < 40.0 * kKmh ? 0.6 : top < 60.0 * kKmh ? 0.4 : 0.25;
    EXPECT_LE(a[k], limit) << "t = " << k << ", v = " << v[k] / kKmh << " km/h";
    EXPECT_GE(a[k], -0.9) << "t = " << k;
  }
  for (size_t k = 0; k + 1 < a.size(); ++k) {
    EXPECT_LE(std::abs(a[k + 1] - a[k]), 0.16) << "t = " << k;
  }
}

// The numbers in the header comment of engine/cycle/builtin_cycle.h; keep the
// two in step.
TEST(BuiltinCycleTest, StatsMatchTheDocumentedNumbers) {
  const CycleStats stats = ComputeCycleStats(BuiltinUrbanDeliveryCycle());
  const auto rel = [](double want) { return 1e-6 * std::abs(want); };
  EXPECT_EQ(stats.num_samples, 1827);
  EXPECT_NEAR(stats.duration_s, 1826.0, rel(1826.0));
  EXPECT_NEAR(stats.distance_m, 14842.99763, rel(14842.99763));
  EXPECT_NEAR(stats.mean_speed_mps, 8.128695307, rel(8.128695307));
  EXPECT_NEAR(stats.max_speed_mps, 21.66667, rel(21.66667));
  EXPECT_NEAR(stats.idle_fraction, 414.0 / 1827.0, rel(414.0 / 1827.0));
  EXPECT_NEAR(stats.idle_fraction, 0.2266009852, rel(0.2266009852));
  EXPECT_NEAR(stats.max_accel_mps2, 0.55, rel(0.55));
  EXPECT_NEAR(stats.max_decel_mps2, -0.75, rel(0.75));
}

}  // namespace
}  // namespace hevsize::engine
