// Copyright 2026 The hevsize Authors.
#include "engine/powertrain/achievable_trace.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/cycle/builtin_cycle.h"
#include "engine/cycle/drive_cycle.h"
#include "engine/powertrain/design_variables.h"
#include "engine/powertrain/model_parameters.h"
#include "engine/powertrain/performance.h"
#include "engine/powertrain/powertrain.h"
#include "engine/powertrain/vehicle.h"
#include "tests/test_support.h"

namespace hevsize::engine {
namespace {

using ::hevsize::testing::BaselinePowertrain;
using ::hevsize::testing::FlatCycle;
using ::testing::HasSubstr;

constexpr double kSoc0 = 0.6;  // PaperModel().battery.soc_initial

Powertrain Make(const std::string& overrides) {
  StatusOr<DesignVariables> d = ParseDesignOverrides(overrides);
  HEVSIZE_CHECK(d.ok()) << d.status().ToString();
  StatusOr<Powertrain> pt = Powertrain::Create(PaperModel(), *d);
  HEVSIZE_CHECK(pt.ok()) << pt.status().ToString();
  return *std::move(pt);
}

// A cycle at Ts = 1 s with one grade for every sample.
DriveCycle GradedCycle(const std::vector<double>& speed_mps, double grade) {
  DriveCycle c = FlatCycle(speed_mps, "graded");
  std::fill(c.grade.begin(), c.grade.end(), grade);
  HEVSIZE_CHECK(ValidateCycleSamples(c).ok()) << ValidateCycleSamples(c).ToString();
  return c;
}

// Trapezoidal distance of a speed vector at Ts = 1 s [m].
double Distance(const std::vector<double>& v) {
  double d = 0;
  for (size_t k = 0; k + 1 < v.size(); ++k) d += 0.5 * (v[k] + v[k + 1]);
  return d;
}

// 10 m/s for 2 s, then +3 m/s per second (3 m/s^2, about 48 kN of inertia
// force against ~22 kN available) up to 19 m/s, then 19 m/s for 40 s.
DriveCycle HardAcceleration() {
  std::vector<double> v = {10, 10, 10, 13, 16, 19};
  v.resize(46, 19.0);
  return FlatCycle(v, "hard-acceleration");
}

// ------------------------------------------------------------ the lag

TEST(AchievableTraceTest, LagsAtFullPowerThenRejoinsTheSchedule) {
  const Powertrain pt = BaselinePowertrain();
  const DriveCycle cycle = HardAcceleration();
  const VehicleParameters& veh = pt.params().vehicle;
  ASSERT_FALSE(CheckCycle(pt, cycle).ok);  // the premise: the schedule asks too much

  const AchievableTrace t = ComputeAchievableTrace(pt, cycle);
  ASSERT_EQ(t.speed_mps.size(), cycle.speed_mps.size());
  // Before the demand: followed exactly.
  for (int k = 0; k <= 2; ++k) EXPECT_EQ(t.speed_mps[k], 10.0) << k;

  // First full-power step, by hand. Above ~2 m/s the baseline's largest wheel
  // power is flat at P = 234 kW (MaxTractiveForce(v) * v = 234.1 kW at 10 m/s,
  // 233.6 at 11, 234.4 at 12), M_r = 16000 + 30/0.5^2 = 16120 kg. Guess
  // v' = 11.26, vbar = 10.63 m/s:
  //   F_max = 234000 / 10.63                             = 22013 N
  //   R     = 16000*9.81*0.008 + 0.5*1.2*0.7*8*10.63^2 = 1255.7 + 379.7 = 1635.4 N
  //   dv    = (F_max - R) / M_r = 20378 / 16120          = 1.264 m/s -> v' = 11.264
  // The 0.2 % ripple of P around 234 kW moves v' by < 0.005 m/s.
  EXPECT_NEAR(t.speed_mps[3], 11.264, 0.01);
  EXPECT_LT(t.speed_mps[3], cycle.speed_mps[3]);

  // Every lagging stage lies on the full-power line of eq. 2.9 (the same force
  // function): M_r*a + R(vbar) = F_max(vbar) to the bisection tolerance
  // (1e-9 m/s * ~16 kN/(m/s) = 2e-5 N).
  int rejoin = -1;
  for (int k = 2; k + 1 < static_cast<int>(t.speed_mps.size()); ++k) {
    const double v0 = t.speed_mps[k], v1 = t.speed_mps[k + 1];
    if (v1 == cycle.speed_mps[k + 1]) {
      rejoin = k + 1;
      break;
    }
    const double mean = 0.5 * (v0 + v1);
    EXPECT_NEAR(RoadLoadForce(veh, mean, v1 - v0, 0.0), MaxTractiveForce(pt, mean, kSoc0), 1e-3) << k;
    EXPECT_GT(v1, v0) << "full power accelerates: stage " << k;
  }
  // Rejoin: by energy, 10 -> 19 m/s at 234 kW takes M_r (19^2 - 10^2) / (2 P)
  // = 16120 * 261 / 468000 = 8.99 s, plus ~1.1 s for the ~1.9 kN of road load
  // over the ~150 m driven: ~10.1 s after t = 2, so the first sample back on
  // the schedule is t = 12 or 13.
  ASSERT_GE(rejoin, 12);
  ASSERT_LE(rejoin, 13);
  for (size_t k = rejoin; k < t.speed_mps.size(); ++k) EXPECT_EQ(t.speed_mps[k], 19.0) << k;
  // Full power from stage 2 to stage rejoin - 2; the stage into `rejoin` is
  // the min() taking the schedule.
  EXPECT_EQ(t.full_power_stages, rejoin - 3);
  EXPECT_EQ(t.full_power_s, rejoin - 3.0);
  EXPECT_FALSE(t.exact());

  // Distances: d = 10 + 10 + 11.5 + 14.5 + 17.5 + 40*19 = 823.5 m.
  EXPECT_DOUBLE_EQ(t.scheduled_distance_m, 823.5);
  EXPECT_NEAR(t.achieved_distance_m, Distance(t.speed_mps), 1e-9);
  EXPECT_NEAR(t.distance_shortfall_percent, 100 * (1 - Distance(t.speed_mps) / 823.5), 1e-12);
  EXPECT_GT(t.distance_shortfall_percent, 2.0);  // ~25 m lost of 823.5
  EXPECT_LT(t.distance_shortfall_percent, 5.0);
  // Largest deficit where the schedule reaches 19 m/s (t = 5): the truck has
  // gained ~1.26 + 1.18 + 1.1 m/s, so 19 - 13.5 = 5.5 m/s = ~20 km/h.
  EXPECT_EQ(t.max_speed_deficit_time_s, 5.0);
  EXPECT_DOUBLE_EQ(t.max_speed_deficit_kmh, 3.6 * (19.0 - t.speed_mps[5]));
  EXPECT_NEAR(t.max_speed_deficit_kmh, 20.0, 1.0);
  EXPECT_FALSE(t.cannot_move.has_value());
  EXPECT_FALSE(t.WithinShortfall(kTraceShortfallMaxPercent));
  EXPECT_TRUE(t.WithinShortfall(5.0));

  // The achieved trace is one the backward model accepts.
  const DriveCycle achieved = AchievedCycle(cycle, t);
  EXPECT_EQ(achieved.name, "hard-acceleration-achieved");
  EXPECT_EQ(achieved.time_s, cycle.time_s);
  EXPECT_EQ(achieved.speed_mps, t.speed_mps);
  const CycleFollowability check = CheckCycle(pt, achieved);
  EXPECT_TRUE(check.ok) << check.reason;
  EXPECT_LE(check.max_force_deficit_n, 0.0);
}

TEST(AchievableTraceTest, ReachableSpeedTakesAFollowableTargetBitForBit) {
  const Powertrain pt = BaselinePowertrain();
  // 10 -> 10.3 m/s: M_r*0.3 + R = 4836 + 1600 N << 23 kN available.
  EXPECT_EQ(ReachableSpeed(pt, 10.0, 10.3, 0.0, 1.0), 10.3);
  EXPECT_EQ(ReachableSpeed(pt, 10.0, 0.0, 0.0, 1.0), 0.0);  // stopping always is
  EXPECT_EQ(ReachableSpeed(pt, 10.0, 9.0, 0.0, 1.0), 9.0);   // braking too
  // Beyond the reach: the crossing, followable, below the target.
  const double v = ReachableSpeed(pt, 10.0, 13.0, 0.0, 1.0);
  EXPECT_NEAR(v, 11.264, 0.01);  // as in the lag test
  const double mean = 0.5 * (10.0 + v);
  EXPECT_LE(RoadLoadForce(pt.params().vehicle, mean, v - 10.0, 0.0), MaxTractiveForce(pt, mean, kSoc0));
}

// ------------------------------------------------------------ exact following

TEST(AchievableTraceTest, FollowsExactlyWhereTheDesignCan) {
  const Powertrain pt = BaselinePowertrain();
  // A gentle hand-made cycle (0.5 m/s^2 at most) and the built-in one, both
  // of which pass the cycle check.
  std::vector<double> gentle = {0, 0, 0.5, 1, 1.5, 2, 2.5, 3, 3, 3, 2, 1, 0, 0};
  for (const DriveCycle& cycle : {FlatCycle(gentle, "gentle"), BuiltinUrbanDeliveryCycle()}) {
    ASSERT_TRUE(CheckCycle(pt, cycle).ok) << cycle.name;
    const AchievableTrace t = ComputeAchievableTrace(pt, cycle);
    EXPECT_EQ(t.speed_mps, cycle.speed_mps) << cycle.name;  // bit for bit
    EXPECT_TRUE(t.exact()) << cycle.name;
    EXPECT_EQ(t.distance_shortfall_percent, 0.0) << cycle.name;
    EXPECT_EQ(t.achieved_distance_m, t.scheduled_distance_m) << cycle.name;
    EXPECT_EQ(t.max_speed_deficit_kmh, 0.0) << cycle.name;
    EXPECT_EQ(t.full_power_s, 0.0) << cycle.name;
    EXPECT_FALSE(t.cannot_move.has_value()) << cycle.name;
    EXPECT_TRUE(t.WithinShortfall(0.0)) << cycle.name;
  }
  // gentle: d = 0 + 0.25 + 0.75 + 1.25 + 1.75 + 2.25 + 2.75 + 3 + 3 + 2.5 + 1.5 + 0.5 + 0 = 19.5 m
  EXPECT_DOUBLE_EQ(ComputeAchievableTrace(pt, FlatCycle(gentle)).scheduled_distance_m, 19.5);
  // Standing still all along: d = 0, shortfall 0 (not NaN).
  const AchievableTrace still = ComputeAchievableTrace(pt, FlatCycle({0, 0, 0}));
  EXPECT_EQ(still.distance_shortfall_percent, 0.0);
  EXPECT_TRUE(still.exact());
}

// ------------------------------------------------------------ monotonicity

TEST(AchievableTraceTest, AStrongerDesignNeverFallsFurtherBehind) {
  // Mass is fixed in paper-2012, so a larger engine or motor torque only
  // raises F_max(v) pointwise. Stop-and-go at 2 m/s^2 up to 20 m/s, then a
  // launch to 10 m/s and the hard acceleration.
  std::vector<double> v;
  for (int rep = 0; rep < 3; ++rep) {
    for (double s = 0; s <= 20; s += 2) v.push_back(s);
    v.insert(v.end(), 5, 20.0);
    for (double s = 19; s >= 0; s -= 1) v.push_back(s);
    v.insert(v.end(), 3, 0.0);
  }
  for (double s : {2.0, 4.0, 6.0, 8.0}) v.push_back(s);
  std::vector<double> hard = HardAcceleration().speed_mps;
  v.insert(v.end(), hard.begin(), hard.end());
  const DriveCycle cycle = FlatCycle(v, "stop-and-go");
  for (const std::vector<std::string>& series :
       {std::vector<std::string>{"vdscale=0.7", "vdscale=0.85", "vdscale=1", "vdscale=1.25", "vdscale=1.5"},
        std::vector<std::string>{"mot_tor=0.3", "mot_tor=0.6", "mot_tor=1", "mot_tor=1.5", "mot_tor=2"},
        std::vector<std::string>{"vdscale=0.7,mot_tor=0.5", "vdscale=1", "vdscale=1.5,mot_tor=2,motorp=1.5"}}) {
    double previous = 101;
    std::vector<double> previous_speed;
    for (const std::string& d : series) {
      const AchievableTrace t = ComputeAchievableTrace(Make(d), cycle);
      EXPECT_LE(t.distance_shortfall_percent, previous) << d;
      if (!previous_speed.empty()) {
        for (size_t k = 0; k < v.size(); ++k) EXPECT_GE(t.speed_mps[k], previous_speed[k] - 1e-9) << d << " " << k;
      }
      previous = t.distance_shortfall_percent;
      previous_speed = t.speed_mps;
    }
    EXPECT_LT(previous, 101);
  }
}

// ------------------------------------------------------------ cannot move

// A deliberately weak design: i0 = 2 (the lower bound), vdscale 0.7,
// mot_tor 0.3. At launch (0.01 m/s: engine at idle with a slipping clutch,
// motor at its torque limit) MaxTractiveForce = 22.56 kN. On a 30 % grade
// (the steepest a cycle may have), alpha = atan(0.3) = 16.699 deg:
//   M*g*(c_r*cos(alpha) + sin(alpha)) = 16000*9.81*(0.008*0.957826 + 0.287348)
//                                     = 156960 * 0.295011 = 46304.9 N
// (+ aero 0.5*1.2*0.7*8*0.01^2 = 0.0003 N), twice what it has.
constexpr const char* kWeak = "i0=2,vdscale=0.7,mot_tor=0.3";

TEST(AchievableTraceTest, CannotLaunchOnASteepGrade) {
  const Powertrain weak = Make(kWeak);
  const DriveCycle cycle = GradedCycle({0, 0, 0, 0.5, 1, 1.5, 2, 2, 2, 2}, 0.3);
  const AchievableTrace t = ComputeAchievableTrace(weak, cycle);
  ASSERT_TRUE(t.cannot_move.has_value());
  const TraceCannotMove& c = *t.cannot_move;
  EXPECT_EQ(c.stage, 2);  // the first stage that asks to move: v_3 = 0.5
  EXPECT_EQ(c.time_s, 2.0);
  EXPECT_EQ(c.grade, 0.3);
  EXPECT_NEAR(c.resistance_n, 46304.9, 0.5);
  EXPECT_NEAR(c.max_force_n, 22560.7, 0.5);
  EXPECT_EQ(c.max_force_n, MaxTractiveForce(weak, kCycleIdleSpeed, kSoc0));
  EXPECT_THAT(c.message, HasSubstr("stage 2 (t = 2 s, grade 30.0 %): the truck cannot move"));
  EXPECT_THAT(c.message, HasSubstr("22.6 kN does not cover the rolling and grade resistance 46.3 kN"));
  for (double s : t.speed_mps) EXPECT_LT(s, kCycleIdleSpeed);
  EXPECT_NEAR(t.distance_shortfall_percent, 100.0, 1e-3);
  EXPECT_FALSE(t.WithinShortfall(100.0));  // cannot move is infeasible at any bound

  // The baseline climbs it exactly: launch at 0.5 m/s^2 asks
  // 16120*0.5 + 46.3 kN = 54.4 kN of the 114.1 kN it has at launch.
  const AchievableTrace base = ComputeAchievableTrace(BaselinePowertrain(), cycle);
  EXPECT_FALSE(base.cannot_move.has_value());
  EXPECT_TRUE(base.exact());
  EXPECT_EQ(base.speed_mps, cycle.speed_mps);
}

TEST(AchievableTraceTest, StallsWhenAGradeStopsIt) {
  // The weak truck at 2 m/s runs onto a 30 % grade: the net force
  // 46.3 - ~22 kN = ~24 kN decelerates it by ~1.5 m/s^2, so it stops within
  // 2 s although the schedule holds 2 m/s; it cannot move from then on.
  const Powertrain weak = Make(kWeak);
  DriveCycle cycle = GradedCycle(std::vector<double>(12, 2.0), 0.3);
  cycle.grade[0] = cycle.grade[1] = 0.0;  // flat for the first two stages
  const AchievableTrace t = ComputeAchievableTrace(weak, cycle);
  EXPECT_EQ(t.speed_mps[1], 2.0);
  EXPECT_EQ(t.speed_mps[2], 2.0);
  ASSERT_TRUE(t.cannot_move.has_value());
  EXPECT_GE(t.cannot_move->stage, 2);
  EXPECT_LE(t.cannot_move->stage, 4);
  for (int k = 2; k <= t.cannot_move->stage; ++k) EXPECT_LT(t.speed_mps[k + 1], t.speed_mps[k]) << k;
  for (size_t k = t.cannot_move->stage + 1; k < t.speed_mps.size(); ++k) EXPECT_LT(t.speed_mps[k], kCycleIdleSpeed);
}

// ------------------------------------------------------------ shipped cycles

// The baseline on every shipped cycle (measured 2026-12-15; also the table of
// docs/reference/model-profiles.md). Each cycle's first cycle-check failure is its most demanding
// second, e.g. UDDSHDV at t = 95 s asks 278.0 kW at the wheel against 234.2 kW.
struct Shipped {
  const char* file;
  double shortfall_percent;
  double max_deficit_kmh;
  double full_power_s;
};
constexpr Shipped kShipped[] = {
    {"cwtvc.csv", 0.0, 0.0, 0},
    {"epa_ph2_55mph_grade.csv", 0.0075274, 0.96247, 9},
    {"epa_ph2_65mph_grade.csv", 9.0417293, 11.80732, 690},
    {"hhddt_cruise.csv", 0.0024772, 0.58409, 11},
    {"hhddt_transient.csv", 0.0024449, 0.21530, 3},
    {"hwfet.csv", 0.0219275, 1.60934, 23},
    {"udds.csv", 0.0852482, 4.36456, 20},
    {"uddshdv.csv", 0.0365729, 2.11751, 16},
};

TEST(AchievableTraceTest, BaselineOnEveryShippedCycle) {
  if (hevsize::testing::SharedDir().empty()) GTEST_SKIP() << "shared/ not found (set HEVSIZE_SHARED_DIR); skipped";
  const Powertrain pt = BaselinePowertrain();
  int found = 0;
  for (const Shipped& s : kShipped) {
    const std::string path = hevsize::testing::SharedFile(std::string("cycles/") + s.file);
    if (path.empty()) continue;
    ++found;
    StatusOr<DriveCycle> cycle = ReadCycleCsv(path);
    ASSERT_TRUE(cycle.ok()) << cycle.status().ToString();
    const AchievableTrace t = ComputeAchievableTrace(pt, *cycle);
    EXPECT_NEAR(t.distance_shortfall_percent, s.shortfall_percent, 1e-6) << s.file;
    EXPECT_NEAR(t.max_speed_deficit_kmh, s.max_deficit_kmh, 1e-4) << s.file;
    EXPECT_EQ(t.full_power_s, s.full_power_s) << s.file;
    EXPECT_FALSE(t.cannot_move.has_value()) << s.file;
    if (std::string(s.file) == "epa_ph2_65mph_grade.csv") {
      // 65 mph = 104.6 km/h is above the baseline's top speed (58.9 mph =
      // 94.9 km/h: the 2400 rpm motor over-speeds in top gear), so the truck
      // drives the whole cycle at full power near its top speed:
      // 1 - 58.9/65 = 9.4 %, a little less thanks to the downhill stretches.
      EXPECT_GT(t.distance_shortfall_percent, 8.0);
      EXPECT_FALSE(t.WithinShortfall(kTraceShortfallMaxPercent));
      EXPECT_FALSE(CheckCycle(pt, AchievedCycle(*cycle, t)).ok);  // v_0 itself over-speeds the motor
      continue;
    }
    // All the others: a few seconds at full power, < 0.1 % of the distance.
    EXPECT_LT(t.distance_shortfall_percent, 0.1) << s.file;
    EXPECT_TRUE(t.WithinShortfall(kTraceShortfallMaxPercent)) << s.file;
    EXPECT_EQ(t.exact(), CheckCycle(pt, *cycle).ok) << s.file;
    const CycleFollowability achieved = CheckCycle(pt, AchievedCycle(*cycle, t));
    EXPECT_TRUE(achieved.ok) << s.file << ": " << achieved.reason;
    // A stronger engine never does worse.
    EXPECT_LE(ComputeAchievableTrace(Make("vdscale=1.5"), *cycle).distance_shortfall_percent,
              t.distance_shortfall_percent)
        << s.file;
  }
  if (found == 0) GTEST_SKIP() << "shared/cycles/*.csv not found; skipped";
}

}  // namespace
}  // namespace hevsize::engine
