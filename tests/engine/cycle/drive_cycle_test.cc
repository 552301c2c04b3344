// Copyright 2026 The hevsize Authors.
#include "engine/cycle/drive_cycle.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/common/format.h"
#include "tests/test_support.h"

namespace hevsize::engine {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::hevsize::testing::IsOk;
using ::hevsize::testing::StatusIs;
using ::testing::StartsWith;

constexpr double kKmh = 1.0 / 3.6;  // [m/s] per km/h

// Speeds 0, 2, 4, 4, 1, 0 m/s at t = 0 … 50 s (a 10 s step, so that the
// cycle is longer than the 100 m minimum), with stray spaces.
constexpr char kSmallCycle[] =
    "time_s,speed_mps\n"
    "0,0\n"
    "10, 2\n"
    " 20 ,4\n"
    "30,\t4.0\n"
    "40,1e0\n"
    "50,0\n";

// Hand computation for kSmallCycle:
//   duration  50 - 0 = 50 s
//   distance  10 * [(0+2)/2 + (2+4)/2 + (4+4)/2 + (4+1)/2 + (1+0)/2] = 10 * (1 + 3 + 4 + 2.5 + 0.5)
//             = 110 m
//   mean      110 / 50 = 2.2 m/s;   max 4 m/s
//   idle      v < 0.01 at t = 0 and t = 50: 2 of 6 samples = 1/3
//   accel     forward differences +0.2, +0.2, 0, -0.3, -0.1: max +0.2, most negative -0.3 m/s^2
TEST(ParseCycleCsvTest, SmallCycleHasHandComputedStats) {
  const StatusOr<DriveCycle> cycle = ParseCycleCsv(kSmallCycle, "dir/small.csv");
  ASSERT_THAT(cycle, IsOk());
  EXPECT_EQ(cycle->name, "small");
  EXPECT_EQ(cycle->source, "dir/small.csv");
  EXPECT_EQ(cycle->time_step_s, 10.0);
  EXPECT_EQ(cycle->num_stages(), 5);
  EXPECT_EQ(cycle->time_s, (std::vector<double>{0, 10, 20, 30, 40, 50}));
  EXPECT_EQ(cycle->speed_mps, (std::vector<double>{0, 2, 4, 4, 1, 0}));
  EXPECT_EQ(cycle->grade, (std::vector<double>(6, 0.0)));
  EXPECT_THAT(ValidateCycle(*cycle), IsOk());

  const CycleStats stats = ComputeCycleStats(*cycle);
  constexpr double kTol = 1e-12;
  EXPECT_EQ(stats.num_samples, 6);
  EXPECT_NEAR(stats.duration_s, 50.0, kTol);
  EXPECT_NEAR(stats.distance_m, 110.0, kTol);
  EXPECT_NEAR(stats.mean_speed_mps, 2.2, kTol);
  EXPECT_NEAR(stats.max_speed_mps, 4.0, kTol);
  EXPECT_NEAR(stats.idle_fraction, 1.0 / 3.0, kTol);
  EXPECT_NEAR(stats.max_accel_mps2, 0.2, kTol);
  EXPECT_NEAR(stats.max_decel_mps2, -0.3, kTol);
}

// Hand computation: Ts = 5 s; distance (10+10)/2*5 + (10+12)/2*5 = 50 + 55 =
// 105 m over 10 s (10.5 m/s); accelerations 0 and +0.4 m/s^2, the speed never
// falls, so the decel is 0; no sample is idle.
TEST(ParseCycleCsvTest, ThreeColumnsReadTheGradeAndKeepTheFileStep) {
  const StatusOr<DriveCycle> cycle = ParseCycleCsv(
      "time_s,speed_mps,grade\n0,10,0.01\n5,10,-0.02\n10,12,0\n", "hill.csv");
  ASSERT_THAT(cycle, IsOk());
  EXPECT_EQ(cycle->time_step_s, 5.0);  // Not resampled to 1 s.
  EXPECT_EQ(cycle->grade, (std::vector<double>{0.01, -0.02, 0.0}));
  const CycleStats stats = ComputeCycleStats(*cycle);
  constexpr double kTol = 1e-12;
  EXPECT_NEAR(stats.duration_s, 10.0, kTol);
  EXPECT_NEAR(stats.distance_m, 105.0, kTol);
  EXPECT_NEAR(stats.mean_speed_mps, 10.5, kTol);
  EXPECT_NEAR(stats.max_accel_mps2, 0.4, kTol);
  EXPECT_EQ(stats.max_decel_mps2, 0.0);
  EXPECT_EQ(stats.idle_fraction, 0.0);
}

// Distance 10 * (0+6)/2 + 10 * (6+12)/2 = 30 + 90 = 120 m, above the 100 m minimum.
TEST(ParseCycleCsvTest, AcceptsCrlfTrailingBlankLinesBomAndNoFinalNewline) {
  const std::vector<std::string> texts = {
      "time_s,speed_mps\r\n0,0\r\n10,6\r\n20,12\r\n",
      "time_s,speed_mps\n0,0\n10,6\n20,12\n\n  \n\t\n",
      "time_s,speed_mps\r\n0,0\r\n10,6\r\n20,12\r\n\r\n\r\n",
      "\xEF\xBB\xBFtime_s,speed_mps\n0,0\n10,6\n20,12\n",
      " time_s , speed_mps \n0,0\n10,6\n20,12",
  };
  for (const std::string& text : texts) {
    SCOPED_TRACE(text);
    const StatusOr<DriveCycle> cycle = ParseCycleCsv(text, "ok.csv");
    ASSERT_THAT(cycle, IsOk());
    EXPECT_EQ(cycle->speed_mps, (std::vector<double>{0, 6, 12}));
  }
}

TEST(ParseCycleCsvTest, AcceptsStepJitterWithinTheRelativeTolerance) {
  // Steps 0.1, 0.1 + 2.8e-17 (0.3 - 0.2 in binary), 0.1 * (1 + 5e-7), then
  // 0.1 s steps to t = 10 s: 100 stages at 12 m/s, 120 m.
  std::string text = "time_s,speed_mps\n0,12\n0.1,12\n0.2,12\n0.3,12\n0.40000005,12\n";
  for (int k = 5; k <= 100; ++k) text += std::to_string(k / 10) + "." + std::to_string(k % 10) + ",12\n";
  const StatusOr<DriveCycle> cycle = ParseCycleCsv(text, "fine.csv");
  ASSERT_THAT(cycle, IsOk());
  EXPECT_NEAR(cycle->time_step_s, 0.1, 1e-15);
  EXPECT_EQ(cycle->num_stages(), 100);
}

struct BadInput {
  std::string text;
  int line;                // Expected line number in the message.
  std::string problem;     // A word naming the problem.
  std::string detail = {};  // A second expected substring (a count, a token, a value).
};

TEST(ParseCycleCsvTest, BadInputIsInvalidArgumentNamingSourceLineAndProblem) {
  const std::string h2 = "time_s,speed_mps\n";
  const std::string h3 = "time_s,speed_mps,grade\n";
  const std::vector<BadInput> cases = {
      {"", 1, "empty file"},
      {"\n\r\n  \n", 1, "empty file"},
      {"0,0\n1,1\n", 1, "header", "'0,0'"},
      {"time,speed\n0,0\n1,1\n", 1, "header", "expected 'time_s,speed_mps'"},
      {"speed_mps,time_s\n0,0\n1,1\n", 1, "header"},
      {"time_s\n0\n1\n", 1, "header"},
      {"time_s,speed_mps,grade,extra\n0,0,0,0\n1,0,0,0\n", 1, "header"},
      {"\n" + h2 + "0,0\n1,0\n", 1, "header"},
      {h2 + "0,0\n1\n", 3, "missing column", "expected 2 columns as in the header, found 1"},
      {h2 + "0,0\n1,1,0\n", 3, "extra column", "expected 2 columns as in the header, found 3"},
      {h3 + "0,0,0\n1,1\n2,1,0\n", 3, "missing column",
       "expected 3 columns as in the header, found 2"},
      {h2 + "0,0\n1,abc\n", 3, "not a number", "speed_mps value 'abc'"},
      {h2 + "0,0\n1,2x\n", 3, "not a number", "'2x'"},
      {h2 + "0,0\n1,+2\n", 3, "not a number", "'+2'"},
      {h2 + "0,0\n1,\n", 3, "not a number", "''"},
      {h2 + "0,0\nt1,0\n", 3, "not a number", "time_s value 't1'"},
      {h3 + "0,0,0\n1,0,2%\n", 3, "not a number", "grade value '2%'"},
      {h2 + "0,0\n1,1e999\n", 3, "out of the double range", "'1e999'"},
      {h2 + "0,0\n1,0\n2,nan\n", 4, "not finite", "speed_mps = nan"},
      {h2 + "0,0\ninf,0\n", 3, "not finite", "time_s = inf"},
      {h3 + "0,0,0\n1,0,-inf\n", 3, "not finite", "grade = -inf"},
      {h2 + "0,0\n1,0\n2,-0.5\n", 4, "negative speed", "-0.5"},
      {h2 + "0,0\n1,0\n1,0\n", 4, "strictly increasing"},
      {h2 + "0,0\n2,0\n1,0\n", 4, "strictly increasing"},
      {h2 + "0,0\n1,0\n3,0\n", 4, "time step 2 s", "uniform step 1 s"},
      {h2 + "0,0\n1,0\n2.00001,0\n", 4, "time step", "uniform step"},
      {h2 + "0,0\n", 2, "fewer than 2 samples", "found 1"},
      {h2, 1, "fewer than 2 samples", "found 0"},
      {h2 + "0,0\n1,2\n2,8\n", 4, "absurd acceleration 6 m/s^2"},
      {h2 + "0,10\n1,4.5\n", 3, "absurd acceleration -5.5 m/s^2"},
      {h3 + "0,0,0\n1,0,0.31\n", 3, "absurd grade 0.31"},
      {h3 + "0,0,0\n1,0,-0.5\n", 3, "absurd grade -0.5"},
      {h2 + "0,0\n\n1,0\n", 3, "blank line"},
      // Plausibility rules.
      {h2 + "12,0\n13,0\n", 2, "time starts at 12 s",
       "shift it so the first sample is at t = 0"},
      {h2 + "0,41\n1,42\n", 3, "speed 42 m/s (151.2 km/h) is above 150 km/h",
       "is the file in km/h? divide the speed column by 3.6"},
      // 5.4 m/s^2 / 3.6 = 1.5 m/s^2 would pass: the message suggests km/h.
      {h2 + "0,0\n1,5.4\n", 3, "absurd acceleration 5.4 m/s^2",
       "is the file in km/h? divide the speed column by 3.6"},
  };
  for (const BadInput& c : cases) {
    SCOPED_TRACE("input: \"" + c.text + "\"");
    const StatusOr<DriveCycle> cycle = ParseCycleCsv(c.text, "bad/input.csv");
    ASSERT_THAT(cycle, StatusIs(StatusCode::kInvalidArgument));
    EXPECT_THAT(cycle.status().message(),
                AllOf(StartsWith("bad/input.csv:" + std::to_string(c.line) + ": "),
                      HasSubstr(c.problem), HasSubstr(c.detail)));
  }
}

TEST(ParseCycleCsvTest, AccelerationGradeAndSpeedAtTheLimitAreAccepted) {
  // |dv/dt| = 5 m/s^2 exactly is allowed; 5.5 above is not (previous test).
  // Distance 2.5 + 7.5 + 12.5 + 17.5 + 20 + 17.5 + 12.5 + 7.5 + 2.5 = 100 m.
  EXPECT_THAT(ParseCycleCsv("time_s,speed_mps\n0,0\n1,5\n2,10\n3,15\n4,20\n5,20\n6,15\n7,10\n8,5\n9,0\n",
                            "limit.csv"),
              IsOk());
  // |grade| = 0.3 and 150 km/h: 3 stages at 125/3 m/s, 125 m.
  EXPECT_THAT(ParseCycleCsv("time_s,speed_mps,grade\n0,41.6666666666666,0.3\n1,41.6666666666666,-0.3\n"
                            "2,41.6666666666666,0\n3,41.6666666666666,0\n",
                            "limit.csv"),
              IsOk());
}

// 601 samples at 0 m/s (t = 0 … 600 s): accepted by every sample rule, but
// the distance is 0 m. Before the distance rule it was evaluated as 0 g,
// 0 L/100 km.
TEST(ParseCycleCsvTest, AnIdleCycleIsRefusedByTheDistanceRuleNamingTheFix) {
  std::string text = "time_s,speed_mps\n";
  for (int t = 0; t <= 600; ++t) text += std::to_string(t) + ",0\n";
  const StatusOr<DriveCycle> cycle = ParseCycleCsv(text, "idle.csv");
  EXPECT_THAT(cycle, StatusIs(StatusCode::kInvalidArgument,
                              "idle.csv: distance 0 m over 600 s (601 samples, 100 % idle) is below the "
                              "100 m minimum: fuel per distance is undefined for a cycle that barely moves; "
                              "use a cycle that drives (or check the speed column)"));
}

// Either side of the minimum, at a 10 s step: speeds 0, v, v give
// (0 + v)/2 * 10 + (v + v)/2 * 10 = 15 v: v = 6.6 gives 99 m, v = 6.7 gives 100.5 m.
TEST(ParseCycleCsvTest, TheDistanceMinimumIs100Metres) {
  const StatusOr<DriveCycle> short_cycle = ParseCycleCsv("time_s,speed_mps\n0,0\n10,6.6\n20,6.6\n", "s.csv");
  EXPECT_THAT(short_cycle, StatusIs(StatusCode::kInvalidArgument, HasSubstr("s.csv: distance 99 m over 20 s")));
  EXPECT_THAT(ParseCycleCsv("time_s,speed_mps\n0,0\n10,6.7\n20,6.7\n", "s.csv"), IsOk());
}

// 2 m long: it passes the sample rules, and ValidateCycle refuses it by the
// distance rule, checked last; the mutations below break an earlier rule.
DriveCycle ThreeSampleCycle() {
  DriveCycle cycle;
  cycle.name = "mem";
  cycle.source = "test";
  cycle.time_step_s = 1.0;
  cycle.time_s = {0, 1, 2};
  cycle.speed_mps = {0, 1, 2};
  cycle.grade = {0, 0, 0};
  return cycle;
}

TEST(ValidateCycleTest, AcceptsAValidCycle) {
  DriveCycle cycle = ThreeSampleCycle();
  cycle.speed_mps = {40, 40, 40};  // Two 2 s stages at 40 m/s: 160 m.
  cycle.time_s = {0, 2, 4};
  cycle.time_step_s = 2;
  EXPECT_THAT(ValidateCycle(cycle), IsOk());
}

TEST(ValidateCycleSamplesTest, AppliesTheSampleRulesOnly) {
  DriveCycle cycle = ThreeSampleCycle();
  EXPECT_THAT(ValidateCycleSamples(cycle), IsOk());  // 2 m
  EXPECT_THAT(ValidateCycle(cycle),
              StatusIs(StatusCode::kInvalidArgument,
                       "mem: distance 2 m over 2 s (3 samples, 33.3333 % idle) is below the 100 m minimum: "
                       "fuel per distance is undefined for a cycle that barely moves; use a cycle that "
                       "drives (or check the speed column)"));
  cycle.time_s = {5, 6, 7};
  EXPECT_THAT(ValidateCycleSamples(cycle), IsOk());
  EXPECT_THAT(ValidateCycle(cycle), StatusIs(StatusCode::kInvalidArgument, HasSubstr("sample 0: time starts at 5 s")));
  cycle.time_s = {0, 1, 2};
  cycle.speed_mps = {45, 45, 45};
  EXPECT_THAT(ValidateCycleSamples(cycle), IsOk());
  EXPECT_THAT(ValidateCycle(cycle), StatusIs(StatusCode::kInvalidArgument, HasSubstr("sample 0: speed 45 m/s (162 km/h)")));
  cycle.speed_mps = {0, 1, -1};
  EXPECT_THAT(ValidateCycleSamples(cycle), StatusIs(StatusCode::kInvalidArgument, "mem: sample 2: negative speed -1 m/s"));
}

TEST(ValidateCycleTest, NamesTheSampleIndexAndTheProblem) {
  struct Case {
    void (*mutate)(DriveCycle*);
    std::string message;  // Expected full message.
  };
  const std::vector<Case> cases = {
      {[](DriveCycle* c) { c->speed_mps[2] = -1; }, "mem: sample 2: negative speed -1 m/s"},
      {[](DriveCycle* c) { c->speed_mps[1] = std::numeric_limits<double>::quiet_NaN(); },
       "mem: sample 1: speed_mps = nan is not finite (NaN/Inf)"},
      {[](DriveCycle* c) { c->grade[0] = 0.5; },
       "mem: sample 0: absurd grade 0.5 (|grade| must be <= 0.3)"},
      {[](DriveCycle* c) { c->time_s[2] = 1; },
       "mem: sample 2: time 1 s is not after the previous time 1 s (time must be strictly "
       "increasing)"},
      {[](DriveCycle* c) { c->time_s[2] = 2.5; },
       "mem: sample 2: time step 1.5 s differs from the cycle's uniform step 1 s (set by the first "
       "two samples)"},
      {[](DriveCycle* c) { c->speed_mps[2] = 7; },
       "mem: sample 2: absurd acceleration 6 m/s^2 (|dv/dt| must be <= 5): is the file in km/h? "
       "divide the speed column by 3.6"},
      {[](DriveCycle* c) { c->speed_mps[2] = 20; },  // 19 m/s^2 / 3.6 > 5: no unit hint
       "mem: sample 2: absurd acceleration 19 m/s^2 (|dv/dt| must be <= 5)"},
      {[](DriveCycle* c) { c->time_s = {1, 2, 3}; },
       "mem: sample 0: time starts at 1 s; shift it so the first sample is at t = 0 (subtract 1 s "
       "from every time)"},
      {[](DriveCycle* c) { c->grade.clear(); },
       "mem: column sizes differ: time_s has 3 samples, speed_mps 3, grade 0"},
      {[](DriveCycle* c) { c->speed_mps.pop_back(); },
       "mem: column sizes differ: time_s has 3 samples, speed_mps 2, grade 3"},
      {[](DriveCycle* c) { *c = DriveCycle{}; }, "cycle: fewer than 2 samples (found 0)"},
      {[](DriveCycle* c) { c->time_step_s = 2.0; },
       "mem: time_step_s = 2 differs from the step t_1 - t_0 = 1 s"},
  };
  for (const Case& c : cases) {
    DriveCycle cycle = ThreeSampleCycle();
    c.mutate(&cycle);
    const Status status = ValidateCycle(cycle);
    EXPECT_THAT(status, StatusIs(StatusCode::kInvalidArgument, c.message)) << c.message;
  }
}

TEST(ValidateCycleTest, SharesTheProblemTextWithTheParser) {
  // Sample 2 of the file is on line 4.
  const StatusOr<DriveCycle> parsed =
      ParseCycleCsv("time_s,speed_mps\n0,0\n1,1\n2,-1\n", "same.csv");
  DriveCycle cycle = ThreeSampleCycle();
  cycle.speed_mps[2] = -1;
  EXPECT_EQ(parsed.status().message(), "same.csv:4: negative speed -1 m/s");
  EXPECT_EQ(ValidateCycle(cycle).message(), "mem: sample 2: negative speed -1 m/s");
}

TEST(ComputeCycleStatsTest, ConstantSpeedHasNoAccelerationEitherWay) {
  DriveCycle cycle = ThreeSampleCycle();
  cycle.speed_mps = {3, 3, 3};
  const CycleStats stats = ComputeCycleStats(cycle);
  EXPECT_EQ(stats.max_accel_mps2, 0.0);
  EXPECT_EQ(stats.max_decel_mps2, 0.0);
  EXPECT_DOUBLE_EQ(stats.distance_m, 6.0);  // 3 m/s for 2 s.
}

TEST(ComputeCycleStatsDeathTest, AnInvalidCycleIsABug) {
  DriveCycle cycle = ThreeSampleCycle();
  cycle.speed_mps.pop_back();
  EXPECT_DEATH(ComputeCycleStats(cycle), "needs a valid cycle");
}

TEST(ReadCycleCsvTest, MissingFileIsNotFoundNamingThePath) {
  const std::string path = "/nonexistent/dir/cycle.csv";
  const StatusOr<DriveCycle> cycle = ReadCycleCsv(path);
  EXPECT_THAT(cycle, StatusIs(StatusCode::kNotFound, HasSubstr(path)));
}

TEST(ReadCycleCsvTest, DirectoryIsNotFound) {
  const std::string dir = ::hevsize::testing::MakeTempDir();
  ASSERT_FALSE(dir.empty());
  const StatusOr<DriveCycle> cycle = ReadCycleCsv(dir);
  EXPECT_THAT(cycle, StatusIs(StatusCode::kNotFound, HasSubstr("directory")));
  std::filesystem::remove_all(dir);
}

TEST(ReadCycleCsvTest, ReadsAFileAndNamesItByItsStem) {
  const std::string dir = ::hevsize::testing::MakeTempDir();
  ASSERT_FALSE(dir.empty());
  const std::string path = dir + "/my.cycle.csv";
  std::ofstream(path) << kSmallCycle;
  const StatusOr<DriveCycle> cycle = ReadCycleCsv(path);
  ASSERT_THAT(cycle, IsOk());
  EXPECT_EQ(cycle->name, "my.cycle");
  EXPECT_EQ(cycle->source, path);
  EXPECT_EQ(cycle->speed_mps, (std::vector<double>{0, 2, 4, 4, 1, 0}));

  // Errors name the path and the line.
  std::ofstream(path) << "time_s,speed_mps\n0,0\n1,-1\n";
  EXPECT_EQ(ReadCycleCsv(path).status().message(), path + ":3: negative speed -1 m/s");
  std::filesystem::remove_all(dir);
}

// Warnings, on cycles at a 1 s step with hand-computed statistics.
TEST(CycleWarningsTest, NameTheQuantityTheBoundAndWhatToCheck) {
  // A plain cruise at 20 m/s (72 km/h): no idle, no acceleration.
  DriveCycle cruise = ThreeSampleCycle();
  cruise.speed_mps = {20, 20, 20};
  EXPECT_TRUE(CycleWarnings(cruise).empty());

  // 1000 samples: 960 at 0 m/s, then 40 at 5 m/s. Idle 960/1000 = 96 % > 95 %;
  // 0 -> 5 m/s in 1 s is 5 m/s^2, at the refusal bound, above the 3 m/s^2
  // warning. Distance (0 + 5)/2 + 39 * 5 = 197.5 m.
  DriveCycle idle;
  idle.name = "idle";
  for (int k = 0; k < 1000; ++k) {
    idle.time_s.push_back(k);
    idle.speed_mps.push_back(k < 960 ? 0.0 : 5.0);
    idle.grade.push_back(0.0);
  }
  ASSERT_THAT(ValidateCycle(idle), IsOk());
  EXPECT_NEAR(ComputeCycleStats(idle).distance_m, 197.5, 1e-9);
  EXPECT_EQ(CycleWarnings(idle),
            (std::vector<std::string>{
                "idle share 96 % is above 95 %: the results are mostly those of standing still; trim the "
                "idle or check the speed column",
                "acceleration of 5 m/s^2 is above 3 m/s^2, more than a heavy truck does: is the file in "
                "km/h? then divide the speed column by 3.6"}));

  // 130 km/h = 36.1111 m/s, constant: above 120 km/h, below the 150 km/h refusal.
  DriveCycle fast = ThreeSampleCycle();
  fast.speed_mps = {130 * kKmh, 130 * kKmh, 130 * kKmh};
  EXPECT_EQ(CycleWarnings(fast),
            (std::vector<std::string>{"max speed 130 km/h is above 120 km/h, faster than heavy trucks drive: "
                                      "check the speed column's unit (m/s)"}));
  // A deceleration counts as well: 20 -> 16 m/s in 1 s is -4 m/s^2.
  DriveCycle braking = ThreeSampleCycle();
  braking.speed_mps = {20, 20, 16};
  ASSERT_EQ(CycleWarnings(braking).size(), 1u);
  EXPECT_THAT(CycleWarnings(braking)[0], StartsWith("acceleration of 4 m/s^2 is above 3 m/s^2"));
}

// The published table of ../shared/cycles/README.md ("Summary"), in its units
// and rounding: distance to 1 m, speeds to 0.01 km/h, idle to 0.1 %,
// accelerations to 0.01 m/s^2.
struct PublishedStats {
  int points;
  double duration_s;
  double distance_km;
  double max_speed_kmh;
  double mean_speed_kmh;
  double idle_percent;
  double max_accel_mps2;
  double max_decel_mps2;
  bool has_grade;
};

const std::map<std::string, PublishedStats>& PublishedTable() {
  static const auto* table = new std::map<std::string, PublishedStats>{
      {"uddshdv.csv", {1061, 1060, 8.935, 93.34, 30.35, 33.3, 1.96, -2.07, false}},
      {"hhddt_transient.csv", {669, 668, 4.574, 76.50, 24.65, 16.9, 1.32, -2.43, false}},
      {"hhddt_cruise.csv", {2084, 2083, 37.132, 95.43, 64.17, 7.8, 0.96, -1.05, false}},
      {"cwtvc.csv", {1801, 1800, 20.510, 87.80, 41.02, 10.4, 0.92, -1.03, false}},
      {"hwfet.csv", {766, 765, 16.507, 96.40, 77.68, 0.8, 1.43, -1.48, false}},
      {"udds.csv", {1370, 1369, 11.990, 91.25, 31.53, 18.9, 1.48, -1.48, false}},
      {"epa_ph2_55mph_grade.csv", {816, 815, 20.039, 88.51, 88.51, 0.0, 0.0, 0.0, true}},
      {"epa_ph2_65mph_grade.csv", {691, 690, 20.050, 104.61, 104.61, 0.0, 0.0, 0.0, true}},
  };
  return *table;
}

// Half a unit in the last published digit, plus floating-point slack.
constexpr double HalfUnit(double unit) { return 0.5 * unit * (1 + 1e-9); }

TEST(RealCyclesTest, EveryFileMatchesThePublishedTable) {
  HEVSIZE_REQUIRE_SHARED_FILE(cwtvc_path, "cycles/cwtvc.csv");
  const std::filesystem::path dir = std::filesystem::path(cwtvc_path).parent_path();

  std::set<std::string> seen;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".csv") continue;
    const std::string file = entry.path().filename().string();
    SCOPED_TRACE(file);
    const auto it = PublishedTable().find(file);
    ASSERT_NE(it, PublishedTable().end()) << "no published row for " << file;
    seen.insert(file);
    const PublishedStats& want = it->second;

    const StatusOr<DriveCycle> cycle = ReadCycleCsv(entry.path().string());
    ASSERT_THAT(cycle, IsOk());
    EXPECT_EQ(cycle->name, entry.path().stem().string());
    EXPECT_EQ(cycle->time_step_s, 1.0);
    EXPECT_EQ(cycle->time_s.front(), 0.0);
    EXPECT_THAT(ValidateCycle(*cycle), IsOk());
    EXPECT_EQ(CycleWarnings(*cycle), std::vector<std::string>{});

    const CycleStats got = ComputeCycleStats(*cycle);
    EXPECT_EQ(got.num_samples, want.points);
    EXPECT_EQ(got.duration_s, want.duration_s);
    EXPECT_NEAR(got.distance_m / 1000.0, want.distance_km, HalfUnit(0.001));
    EXPECT_NEAR(got.max_speed_mps / kKmh, want.max_speed_kmh, HalfUnit(0.01));
    EXPECT_NEAR(got.mean_speed_mps / kKmh, want.mean_speed_kmh, HalfUnit(0.01));
    EXPECT_NEAR(got.idle_fraction * 100.0, want.idle_percent, HalfUnit(0.1));
    EXPECT_NEAR(got.max_accel_mps2, want.max_accel_mps2, HalfUnit(0.01));
    EXPECT_NEAR(got.max_decel_mps2, want.max_decel_mps2, HalfUnit(0.01));

    bool any_grade = false;
    for (double g : cycle->grade) any_grade = any_grade || g != 0.0;
    EXPECT_EQ(any_grade, want.has_grade);
  }
  EXPECT_EQ(seen.size(), PublishedTable().size()) << "a published cycle file is missing";
}

// A shipped cycle written in km/h under the speed_mps header (every speed
// times 3.6) is refused by name: cwtvc reaches 41.67 "m/s" (150 km/h) when
// the real speed passes 41.67 km/h; its accelerations (0.92 * 3.6 = 3.3
// m/s^2) stay below the 5 m/s^2 refusal, so the speed rule is the one.
TEST(RealCyclesTest, AKmhFileIsRefusedByTheSpeedRuleNamingTheFix) {
  HEVSIZE_REQUIRE_SHARED_FILE(path, "cycles/cwtvc.csv");
  const StatusOr<DriveCycle> cycle = ReadCycleCsv(path);
  ASSERT_THAT(cycle, IsOk());
  std::string text = "time_s,speed_mps\n";
  int first_line_above = 0;
  for (size_t k = 0; k < cycle->speed_mps.size(); ++k) {
    const double v = cycle->speed_mps[k] * 3.6;
    if (first_line_above == 0 && v > kCycleMaxSpeed) first_line_above = static_cast<int>(k) + 2;
    text += ShortestDouble(cycle->time_s[k]) + "," + ShortestDouble(v) + "\n";
  }
  ASSERT_GT(first_line_above, 0);
  const StatusOr<DriveCycle> kmh = ParseCycleCsv(text, "cwtvc_kmh.csv");
  EXPECT_THAT(kmh, StatusIs(StatusCode::kInvalidArgument,
                            AllOf(StartsWith("cwtvc_kmh.csv:" + std::to_string(first_line_above) + ": speed "),
                                  HasSubstr("is above 150 km/h"),
                                  HasSubstr("is the file in km/h? divide the speed column by 3.6"))));
}

// ../shared/cycles/README.md: grade range -0.0499 … +0.0493 (55 mph file), -0.0500 … +0.0496
// (65 mph file), to 1e-4.
TEST(RealCyclesTest, GradeFilesHaveThePublishedGradeRange) {
  HEVSIZE_REQUIRE_SHARED_FILE(path55, "cycles/epa_ph2_55mph_grade.csv");
  HEVSIZE_REQUIRE_SHARED_FILE(path65, "cycles/epa_ph2_65mph_grade.csv");
  const struct {
    std::string path;
    double min_grade, max_grade;
  } files[] = {{path55, -0.0499, 0.0493}, {path65, -0.0500, 0.0496}};
  for (const auto& f : files) {
    SCOPED_TRACE(f.path);
    const StatusOr<DriveCycle> cycle = ReadCycleCsv(f.path);
    ASSERT_THAT(cycle, IsOk());
    double lo = 0.0, hi = 0.0;
    for (double g : cycle->grade) {
      lo = std::min(lo, g);
      hi = std::max(hi, g);
    }
    EXPECT_NEAR(lo, f.min_grade, HalfUnit(1e-4));
    EXPECT_NEAR(hi, f.max_grade, HalfUnit(1e-4));
  }
}

}  // namespace
}  // namespace hevsize::engine
