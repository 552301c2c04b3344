// Copyright 2026 The hevsize Authors.
//
// Tests of `hevsize-engine trace` (tools/hevsize_engine/trace_command.cc):
// the help text, and the built binary run end to end against the engine's
// ComputeAchievableTrace.
#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/common/format.h"
#include "engine/common/json.h"
#include "engine/cycle/drive_cycle.h"
#include "engine/powertrain/achievable_trace.h"
#include "tests/test_support.h"
#include "tools/hevsize_engine/command_line.h"

namespace hevsize {
namespace {

using ::hevsize::testing::BaselinePowertrain;
using ::hevsize::testing::EngineBinary;
using ::hevsize::testing::MakeTempDir;
using ::hevsize::testing::WriteTempFile;
using ::hevsize::testing::ExpectEngineBadInput;
using ::hevsize::testing::RunCommand;
using ::hevsize::testing::RunEngineJson;
using ::testing::HasSubstr;
using ::testing::StartsWith;


// The hand-made cycle of achievable_trace_test's lag test: 10 m/s, then
// +3 m/s per second to 19 m/s, then 19 m/s; 46 samples.
std::string HardCycleCsv() {
  std::string csv = "time_s,speed_mps\n";
  const double head[] = {10, 10, 10, 13, 16, 19};
  for (int k = 0; k < 46; ++k) csv += std::to_string(k) + "," + std::to_string(k < 6 ? head[k] : 19.0) + "\n";
  return csv;
}

TEST(TraceCommandTest, HelpListsTheFlagsWithDefaults) {
  EXPECT_THAT(tool::HelpText(""), HasSubstr("trace"));
  const std::string h = tool::HelpText("trace");
  EXPECT_THAT(h, HasSubstr("--design TEXT=baseline"));
  EXPECT_THAT(h, HasSubstr("--cycle TEXT=builtin"));
  EXPECT_THAT(h, HasSubstr("--trajectory"));
  EXPECT_THAT(h, HasSubstr("--json"));
  EXPECT_THAT(h, HasSubstr("within 1 %"));
  EXPECT_EQ(tool::RunCommandLine({"trace", "--help"}), 0);
}

TEST(TraceCommandTest, JsonEqualsTheEngineAndTheTrajectoryIsWritten) {
  const std::string cycle_path = WriteTempFile("hard.csv", HardCycleCsv());
  const std::string out_path = MakeTempDir() + "/trace.csv";
  const Json j = RunEngineJson("trace --cycle " + cycle_path + " --json --trajectory " + out_path);
  ASSERT_TRUE(j.is_object());

  StatusOr<engine::DriveCycle> cycle = engine::ReadCycleCsv(cycle_path);
  ASSERT_TRUE(cycle.ok()) << cycle.status().ToString();
  const engine::AchievableTrace t = engine::ComputeAchievableTrace(BaselinePowertrain(), *cycle);
  EXPECT_EQ(j["cycle"].string(), "hard");
  EXPECT_EQ(j["design"]["vdscale"].number(), 1.0);
  // Bit for bit: the JSON numbers are shortest round-trip text.
  EXPECT_EQ(j["scheduled_distance_m"].number(), 823.5);
  EXPECT_EQ(j["achieved_distance_m"].number(), t.achieved_distance_m);
  EXPECT_EQ(j["distance_shortfall_percent"].number(), t.distance_shortfall_percent);
  EXPECT_EQ(j["max_speed_deficit_kmh"].number(), t.max_speed_deficit_kmh);
  EXPECT_EQ(j["max_speed_deficit_time_s"].number(), 5.0);
  EXPECT_EQ(j["full_power_s"].number(), 10.0);  // rejoins at t = 13 (see achievable_trace_test)
  EXPECT_EQ(j["full_power_stages"].number(), 10.0);
  EXPECT_EQ(j["shortfall_max_percent"].number(), 1.0);
  EXPECT_FALSE(j["within_shortfall"].boolean());  // ~3.3 % > 1 %
  EXPECT_TRUE(j["cannot_move"].is_null());
  EXPECT_EQ(j["trajectory"].string(), out_path);

  std::ifstream in(out_path);
  ASSERT_TRUE(in) << out_path;
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "time_s,scheduled_speed_mps,achieved_speed_mps");
  int rows = 0;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string time, scheduled, achieved;
    std::getline(ss, time, ',');
    std::getline(ss, scheduled, ',');
    std::getline(ss, achieved, ',');
    ASSERT_LT(rows, 46);
    EXPECT_EQ(std::stod(time), rows);
    EXPECT_EQ(std::stod(scheduled), cycle->speed_mps[rows]) << rows;
    EXPECT_EQ(std::stod(achieved), t.speed_mps[rows]) << rows;  // shortest round-trip text
    ++rows;
  }
  EXPECT_EQ(rows, 46);
}

TEST(TraceCommandTest, TextNamesTheThreeFiguresAndTheVerdict) {
  std::string out;
  ASSERT_EQ(RunCommand(EngineBinary() + " trace", &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("Achievable trace of baseline on cycle builtin-urban-delivery"));
  EXPECT_THAT(out, HasSubstr("distance shortfall   0.000 % (within 1 %)"));
  EXPECT_THAT(out, HasSubstr("max speed deficit    0.00 km/h"));
  EXPECT_THAT(out, HasSubstr("full power           0 s (0 stages)"));
  EXPECT_THAT(out, HasSubstr("cannot move          no"));

  const std::string hard = WriteTempFile("hard.csv", HardCycleCsv());
  ASSERT_EQ(RunCommand(EngineBinary() + " trace --cycle " + hard, &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("(NOT within 1 %)"));
  EXPECT_THAT(out, HasSubstr("at t = 5 s"));
  EXPECT_THAT(out, HasSubstr("full power           10 s (10 stages)"));
}

TEST(TraceCommandTest, CannotMoveIsReportedNotAnError) {
  // The weak design of achievable_trace_test on a 30 % grade: exit 0, the
  // stage named. The schedule: 3 s at rest, 0.5 m/s^2 to 10 m/s (t = 22 s),
  // 10 s at 10 m/s: 100 + 100 = 200 m, above the 100 m minimum.
  std::string csv = "time_s,speed_mps,grade\n";
  for (int k = 0; k <= 32; ++k) {
    csv += std::to_string(k) + "," + ShortestDouble(std::min(10.0, std::max(0.0, 0.5 * (k - 2)))) + ",0.3\n";
  }
  const std::string path = WriteTempFile("steep.csv", csv);
  const Json j = RunEngineJson("trace --design i0=2,vdscale=0.7,mot_tor=0.3 --json --cycle " + path);
  ASSERT_TRUE(j.Contains("cannot_move"));
  ASSERT_TRUE(j["cannot_move"].is_object());
  EXPECT_EQ(j["cannot_move"]["stage"].number(), 2.0);
  EXPECT_THAT(j["cannot_move"]["message"].string(), HasSubstr("the truck cannot move"));
  EXPECT_FALSE(j["within_shortfall"].boolean());
}

TEST(TraceCommandTest, ShippedUddshdvIsWithinOnePercent) {
  HEVSIZE_REQUIRE_SHARED_FILE(path, "cycles/uddshdv.csv");
  const Json j = RunEngineJson("trace --json --cycle " + path);
  // Measured (docs/design/model.md#achievable-trace): 0.0366 %, 2.12 km/h, 16 s.
  EXPECT_NEAR(j["distance_shortfall_percent"].number(), 0.0365729, 1e-6);
  EXPECT_NEAR(j["max_speed_deficit_kmh"].number(), 2.11751, 1e-4);
  EXPECT_EQ(j["full_power_s"].number(), 16.0);
  EXPECT_TRUE(j["within_shortfall"].boolean());
}

TEST(TraceCommandTest, BadInputExitsTwo) {
  ExpectEngineBadInput("trace --design foo=1", "unknown variable 'foo'");
  ExpectEngineBadInput("trace --design bat_ah=4", "bat_ah = 4 is outside its bounds [0.5, 3]");
  const std::string absent = MakeTempDir() + "/absent.csv";
  ExpectEngineBadInput("trace --cycle " + absent, absent);
  const std::string bad = WriteTempFile("bad.csv", "time_s,speed_mps\n0,0\n1,-1\n");
  ExpectEngineBadInput("trace --cycle " + bad, bad + ":3:");
  ExpectEngineBadInput("trace --trajectory " + MakeTempDir() + "/no/such/dir/t.csv", "--trajectory: cannot write");
  ExpectEngineBadInput("trace --bogus", "unknown flag --bogus");
  ExpectEngineBadInput("trace extra", "unexpected argument 'extra'");
  ExpectEngineBadInput("trace --design", "--design");
}

}  // namespace
}  // namespace hevsize
