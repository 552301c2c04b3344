// Copyright 2026 The hevsize Authors.
//
// Tests of `hevsize-engine evaluate --controller` (tools/hevsize_engine/
// dp_commands.cc): the built binary's controller figures against the
// engine's CompareControllers on the built-in cycle (the same doubles: JSON
// writes them exactly), the gap by hand from the printed DP fuel, a strategy
// exported then imported driving the same fuel bit for bit without tuning,
// and bad flag combinations.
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

TEST(EvaluateControllerTest, HelpListsTheFlags) {
  const std::string h = tool::HelpText("evaluate");
  EXPECT_THAT(h, HasSubstr("--controller TEXT:{dp, ecms, rules}=dp"));
  EXPECT_THAT(h, HasSubstr("--tune-cycle"));
  EXPECT_THAT(h, HasSubstr("--export-strategy"));
  EXPECT_THAT(h, HasSubstr("--import-strategy"));
}

TEST(EvaluateControllerTest, EcmsAndRulesEqualTheEngine) {
  const engine::Powertrain pt = engine::Powertrain::Create(engine::DefaultModel(), engine::BaselineDesign()).value();
  const engine::DriveCycle c = engine::BuiltinUrbanDeliveryCycle();
  const auto want = engine::CompareControllers(pt, {c}, {c}).value();
  for (const char* kind : {"ecms", "rules"}) {
    SCOPED_TRACE(kind);
    const Json j = RunEngineJson(std::string("evaluate --no-error-estimate --json --controller ") + kind);
    ASSERT_TRUE(j.is_object());
    const Json& k = j["controller"];
    const engine::ControlResult& r = std::string(kind) == "ecms" ? want.cycles[0].ecms : want.cycles[0].rules;
    EXPECT_EQ(k["status"].string(), "OK");
    EXPECT_EQ(k["corrected_fuel_g"].number(), r.corrected_fuel_g);
    EXPECT_EQ(k["fuel_g"].number(), r.fuel_g);
    EXPECT_EQ(k["final_soc"].number(), r.final_soc);
    EXPECT_EQ(k["shifts"].number(), r.shifts);
    EXPECT_EQ(k["engine_starts"].number(), r.engine_starts);
    // gap = 100 (corrected - DP) / DP, the DP's fuel as evaluate prints it.
    const double dp = j["fuel_g"].number();
    EXPECT_NEAR(k["gap_percent"].number(), 100 * (r.corrected_fuel_g - dp) / dp, 1e-12);
    EXPECT_EQ(k["strategy"]["tune_cycles"][0].string(), engine::kBuiltinCycleName);
  }
  EXPECT_EQ(RunEngineJson("evaluate --no-error-estimate --json --controller ecms")["controller"]["strategy"]["ecms"]["s0"]
                .number(),
            want.s0);
}

TEST(EvaluateControllerTest, ExportedStrategyImportsToTheSameFuelWithoutTuning) {
  for (const char* kind : {"ecms", "rules"}) {
    SCOPED_TRACE(kind);
    const std::string dir = testing::MakeTempDir() + "/strategy";
    const Json a = RunEngineJson(std::string("evaluate --no-error-estimate --json --controller ") + kind +
                                 " --export-strategy " + dir);
    const Json b = RunEngineJson("evaluate --no-error-estimate --json --import-strategy " + dir);
    EXPECT_FALSE(a["controller"]["imported"].boolean());
    EXPECT_TRUE(b["controller"]["imported"].boolean());
    EXPECT_EQ(b["controller"]["controller"].string(), kind);
    EXPECT_EQ(b["controller"]["corrected_fuel_g"].number(), a["controller"]["corrected_fuel_g"].number());
    EXPECT_EQ(b["controller"]["fuel_g"].number(), a["controller"]["fuel_g"].number());
  }
  std::string out;
  const std::string dir = testing::MakeTempDir() + "/s";
  ASSERT_EQ(RunCommand(EngineBinary() + " evaluate --no-error-estimate --controller ecms --export-strategy " + dir, &out), 0);
  ASSERT_EQ(RunCommand(EngineBinary() + " evaluate --no-error-estimate --import-strategy " + dir, &out), 0);
  EXPECT_THAT(out, HasSubstr("Controller ecms (imported, run unchanged; tuned on "));
  EXPECT_THAT(out, HasSubstr("DP bound"));
  EXPECT_THAT(out, HasSubstr("engine starts"));
  ExpectEngineBadInput("evaluate --no-error-estimate --controller rules --import-strategy " + dir,
                       "the strategy in " + dir + " is ecms");
  ExpectEngineBadInput("evaluate --no-error-estimate --import-strategy " + dir + " --tune-cycle builtin",
                       "run unchanged");
}

TEST(EvaluateControllerTest, BadFlagsAreNamed) {
  ExpectEngineBadInput("evaluate --controller pid", "--controller");
  ExpectEngineBadInput("evaluate --no-error-estimate --export-strategy /tmp/x", "--export-strategy: name the controller");
  ExpectEngineBadInput("evaluate --no-error-estimate --import-strategy /nonexistent", "/nonexistent/scalars.csv");
  ExpectEngineBadInput("evaluate --no-error-estimate --controller ecms --tune-cycle /nonexistent.csv", "nonexistent.csv");
}

}  // namespace
}  // namespace hevsize
