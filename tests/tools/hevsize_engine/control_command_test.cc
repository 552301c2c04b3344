// Copyright 2026 The hevsize Authors.
//
// Tests of `hevsize-engine control` (tools/hevsize_engine/control_command.cc):
// the help text, the built binary's JSON against the engine's
// CompareControllers, the text table, and bad flags.
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/common/json.h"
#include "engine/control/control_comparison.h"
#include "engine/cycle/builtin_cycle.h"
#include "tests/test_support.h"
#include "tools/hevsize_engine/command_line.h"

namespace hevsize {
namespace {

using ::hevsize::testing::EngineBinary;
using ::hevsize::testing::ExpectEngineBadInput;
using ::hevsize::testing::RunCommand;
using ::hevsize::testing::RunEngineJson;
using ::testing::HasSubstr;

TEST(ControlCommandTest, HelpListsTheFlagsWithDefaults) {
  EXPECT_THAT(tool::HelpText(""), HasSubstr("control"));
  const std::string h = tool::HelpText("control");
  EXPECT_THAT(h, HasSubstr("--tune-cycle"));
  EXPECT_THAT(h, HasSubstr("--controller TEXT:{ecms, rules, all}=all"));
  EXPECT_THAT(h, HasSubstr("--k-p FLOAT:[0, 1000]=4"));
  EXPECT_THAT(h, HasSubstr("--json"));
}

TEST(ControlCommandTest, JsonEqualsTheEngine) {
  const Json j = RunEngineJson("control --json");
  ASSERT_TRUE(j.is_object());
  const engine::Powertrain pt = engine::Powertrain::Create(engine::DefaultModel(), engine::BaselineDesign()).value();
  const engine::DriveCycle c = engine::BuiltinUrbanDeliveryCycle();
  const auto want = engine::CompareControllers(pt, {c}, {c}).value();
  EXPECT_EQ(j["profile"].string(), "hevsize-2027");
  EXPECT_EQ(j["tune_cycles"][0].string(), engine::kBuiltinCycleName);
  EXPECT_EQ(j["s0"].number(), want.s0);
  const Json& cy = j["cycles"][0];
  EXPECT_EQ(cy["dp"]["fuel_g"].number(), want.cycles[0].dp.fuel_g);
  EXPECT_EQ(cy["ecms"]["corrected_fuel_g"].number(), want.cycles[0].ecms.corrected_fuel_g);
  EXPECT_EQ(cy["ecms"]["gap_percent"].number(), want.cycles[0].ecms_gap_percent);
  EXPECT_EQ(cy["rules"]["corrected_fuel_g"].number(), want.cycles[0].rules.corrected_fuel_g);
  EXPECT_EQ(cy["rules"]["shifts"].number(), want.cycles[0].rules.shifts);
  EXPECT_EQ(cy["ecms"]["status"].string(), "OK");
}

TEST(ControlCommandTest, TextNamesTheTuningCycleAndOneControllerOnly) {
  std::string out;
  ASSERT_EQ(RunCommand(EngineBinary() + " control --controller ecms", &out), 0);
  EXPECT_THAT(out, HasSubstr(std::string("tuned on ") + engine::kBuiltinCycleName));
  EXPECT_THAT(out, HasSubstr("ECMS s0 "));
  EXPECT_THAT(out, HasSubstr("  ECMS "));
  EXPECT_THAT(out, ::testing::Not(HasSubstr("  rules ")));
}

TEST(ControlCommandTest, BadFlagsAreNamed) {
  ExpectEngineBadInput("control --controller pid", "--controller");
  ExpectEngineBadInput("control --k-p -1", "--k-p");
  ExpectEngineBadInput("control --tune-cycle /nonexistent.csv", "--tune-cycle");
}

}  // namespace
}  // namespace hevsize
