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

#include "tests/test_support.h"

namespace hevsize::engine {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::hevsize::testing::IsOk;
using ::hevsize::testing::StatusIs;
using ::testing::StartsWith;

constexpr double kKmh = 1.0 / 3.6;  // [m/s] per km/h

// Speeds 0, 2, 4, 4, 1, 0 m/s at t = 0 … 5 s, with stray spaces.
constexpr char kSmallCycle[] =
    "time_s,speed_mps\n"
    "0,0\n"
    "1, 2\n"
    " 2 ,4\n"
    "3,\t4.0\n"
    "4,1e0\n"
    "5,0\n";

// Hand computation for kSmallCycle:
//   duration  5 - 0 = 5 s
//   distance  (0+2)/2 + (2+4)/2 + (4+4)/2 + (4+1)/2 + (1+0)/2 = 1 + 3 + 4 + 2.5 + 0.5 = 11 m
//   mean      11 / 5 = 2.2 m/s;   max 4 m/s
//   idle      v < 0.01 at t = 0 and t = 5: 2 of 6 samples = 1/3
//   accel     forward differences +2, +2, 0, -3, -1: max +2, most negative -3 m/s^2
TEST(ParseCycleCsvTest, SmallCycleHasHandComputedStats) {
  const StatusOr<DriveCycle> cycle = ParseCycleCsv(kSmallCycle, "dir/small.csv");
  ASSERT_THAT(cycle, IsOk());
  EXPECT_EQ(cycle->name, "small");
  EXPECT_EQ(cycle->source, "dir/small.csv");
  EXPECT_EQ(cycle->time_step_s, 1.0);
  EXPECT_EQ(cycle->num_stages(), 5);
  EXPECT_EQ(cycle->time_s, (std::vector<double>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(cycle->speed_mps, (std::vector<double>{0, 2, 4, 4, 1, 0}));
  EXPECT_EQ(cycle->grade, (std::vector<double>(6, 0.0)));
  EXPECT_THAT(ValidateCycle(*cycle), IsOk());

  const CycleStats stats = ComputeCycleStats(*cycle);
  constexpr double kTol = 1e-12;
  EXPECT_EQ(stats.num_samples, 6);
  EXPECT_NEAR(stats.duration_s, 5.0, kTol);
  EXPECT_NEAR(stats.distance_m, 11.0, kTol);
  EXPECT_NEAR(stats.mean_speed_mps, 2.2, kTol);
  EXPECT_NEAR(stats.max_speed_mps, 4.0, kTol);
  EXPECT_NEAR(stats.idle_fraction, 1.0 / 3.0, kTol);
  EXPECT_NEAR(stats.max_accel_mps2, 2.0, kTol);
  EXPECT_NEAR(stats.max_decel_mps2, -3.0, kTol);
}

// Hand computation: Ts = 2 s; distance (10+10)/2*2 + (10+12)/2*2 = 20 + 22 =
// 42 m over 4 s (10.5 m/s); accelerations 0 and +1 m/s^2, the speed never
// falls, so the decel is 0; no sample is idle.
TEST(ParseCycleCsvTest, ThreeColumnsReadTheGradeAndKeepTheFileStep) {
  const StatusOr<DriveCycle> cycle = ParseCycleCsv(
      "time_s,speed_mps,grade\n0,10,0.01\n2,10,-0.02\n4,12,0\n", "hill.csv");
  ASSERT_THAT(cycle, IsOk());
  EXPECT_EQ(cycle->time_step_s, 2.0);  // Not resampled to 1 s.
  EXPECT_EQ(cycle->grade, (std::vector<double>{0.01, -0.02, 0.0}));
  const CycleStats stats = ComputeCycleStats(*cycle);
  constexpr double kTol = 1e-12;
  EXPECT_NEAR(stats.duration_s, 4.0, kTol);
  EXPECT_NEAR(stats.distance_m, 42.0, kTol);
  EXPECT_NEAR(stats.mean_speed_mps, 10.5, kTol);
  EXPECT_NEAR(stats.max_accel_mps2, 1.0, kTol);
  EXPECT_EQ(stats.max_decel_mps2, 0.0);
  EXPECT_EQ(stats.idle_fraction, 0.0);
}

TEST(ParseCycleCsvTest, AcceptsCrlfTrailingBlankLinesBomAndNoFinalNewline) {
  const std::vector<std::string> texts = {
      "time_s,speed_mps\r\n0,0\r\n1,2\r\n2,4\r\n",
      "time_s,speed_mps\n0,0\n1,2\n2,4\n\n  \n\t\n",
      "time_s,speed_mps\r\n0,0\r\n1,2\r\n2,4\r\n\r\n\r\n",
      "\xEF\xBB\xBFtime_s,speed_mps\n0,0\n1,2\n2,4\n",
      " time_s , speed_mps \n0,0\n1,2\n2,4",
  };
  for (const std::string& text : texts) {
    SCOPED_TRACE(text);
    const StatusOr<DriveCycle> cycle = ParseCycleCsv(text, "ok.csv");
    ASSERT_THAT(cycle, IsOk());
    EXPECT_EQ(cycle->speed_mps, (std::vector<double>{0, 2, 4}));
  }
}

TEST(ParseCycleCsvTest, AcceptsStepJitterWithinTheRelativeTolerance) {
  // Steps 0.1, 0.1 + 2.8e-17 (0.3 - 0.2 in binary), 0.1 * (1 + 5e-7).
  const StatusOr<DriveCycle> cycle =
      ParseCycleCsv("time_s,speed_mps\n0.1,0\n0.2,0\n0.3,0\n0.40000005,0\n", "fine.csv");
  ASSERT_THAT(cycle, IsOk());
  EXPECT_NEAR(cycle->time_step_s, 0.1, 1e-15);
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

TEST(ParseCycleCsvTest, AccelerationAtTheLimitIsAccepted) {
  // |dv/dt| = 5 m/s^2 exactly is allowed; 5.5 above is not (previous test).
  EXPECT_THAT(ParseCycleCsv("time_s,speed_mps\n0,0\n1,5\n2,0\n", "limit.csv"), IsOk());
  EXPECT_THAT(ParseCycleCsv("time_s,speed_mps,grade\n0,0,0.3\n1,0,-0.3\n", "limit.csv"), IsOk());
}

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

TEST(ValidateCycleTest, AcceptsAValidCycle) { EXPECT_THAT(ValidateCycle(ThreeSampleCycle()), IsOk()); }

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
       "mem: sample 2: absurd acceleration 6 m/s^2 (|dv/dt| must be <= 5)"},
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
