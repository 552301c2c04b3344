// Copyright 2026 The hevsize Authors.
#include "tools/hevsize_engine/command_line.h"

#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace hevsize::tool {
namespace {

using ::testing::HasSubstr;

TEST(HelpTextTest, TopLevelListsEveryCommandAndVersion) {
  const std::string h = HelpText("");
  for (const char* c : {"performance", "cycle-stats", "fit-engine", "evaluate", "convergence", "line-scan", "study",
                        "--version", "--help"}) {
    EXPECT_THAT(h, HasSubstr(c)) << c;
  }
}

TEST(HelpTextTest, DpFlagsWithDefaultsAndRanges) {
  for (const char* command : {"evaluate", "convergence", "line-scan"}) {
    SCOPED_TRACE(command);
    const std::string h = HelpText(command);
    // The DpOptions defaults: soc_step 0.0025, 11 controls, beta 0.5 g, 1 thread.
    EXPECT_THAT(h, HasSubstr("--soc-step FLOAT:(0, 0.1]=0.0025"));
    EXPECT_THAT(h, HasSubstr("--controls INT:[2, 1001]=11"));
    EXPECT_THAT(h, HasSubstr("--beta FLOAT:[0, 1000]=0.5"));
    EXPECT_THAT(h, HasSubstr("--threads INT:[1, 256]=1"));
    EXPECT_THAT(h, HasSubstr("--boundary TEXT:{level-set, naive}=level-set"));
    EXPECT_THAT(h, HasSubstr("--design TEXT=baseline"));
    EXPECT_THAT(h, HasSubstr("--cycle TEXT=builtin"));
    EXPECT_THAT(h, HasSubstr("--json"));
    EXPECT_THAT(h, HasSubstr("-h,--help"));
  }
  EXPECT_THAT(HelpText("line-scan"), HasSubstr("--points INT:[5, 100001]=41"));
  EXPECT_THAT(HelpText("line-scan"), HasSubstr("--step FLOAT:(0, 0.1]=0.0005"));
  EXPECT_THAT(HelpText("evaluate"), HasSubstr("--trajectory"));
  EXPECT_THAT(HelpText("evaluate"), HasSubstr("--error-estimate"));  // with --no-error-estimate
  EXPECT_THAT(HelpText("convergence"), HasSubstr("--soc-steps TEXT=0.02,0.01,0.005,0.0025,0.00125"));
}

TEST(HelpTextTest, OtherCommands) {
  const std::string study = HelpText("study");
  for (const char* f : {"--spec", "--cycle", "--doe INT:[0, 10000]", "--seed UINT:[0, 9007199254740992]",
                        "--optimizer TEXT:{slsqp, cobyla, bobyqa, none}", "--max-iterations INT:[1, 10000]",
                        "--threads INT:[1, 256]=", "--out", "--json", "--quiet"}) {
    EXPECT_THAT(study, HasSubstr(f)) << f;
  }
  const std::string fit = HelpText("fit-engine");
  EXPECT_THAT(fit, HasSubstr("--displacement-l FLOAT:(0, inf)"));
  EXPECT_THAT(fit, HasSubstr("--stroke-m FLOAT:(0, inf)=0.125"));
  EXPECT_THAT(fit, HasSubstr("--lhv-mj-kg FLOAT:(0, inf)=43.1"));
  EXPECT_THAT(HelpText("performance"), HasSubstr("--cycle TEXT=builtin"));
  EXPECT_THAT(HelpText("cycle-stats"), HasSubstr("FILE"));
}

TEST(HelpTextTest, ModelFlagsOnEveryCommandThatEvaluates) {
  for (const char* command : {"performance", "evaluate", "trace", "convergence", "line-scan", "study"}) {
    SCOPED_TRACE(command);
    const std::string h = HelpText(command);
    EXPECT_THAT(h, HasSubstr("--profile TEXT:{paper-2012, hevsize-2026, hevsize-2027}=hevsize-2027"));  // the default profile
    EXPECT_THAT(h, HasSubstr("--payload-kg FLOAT:[0, 20000]=0"));
  }
}

TEST(RunCommandLineTest, HelpAndVersionExitZero) {
  ::testing::internal::CaptureStdout();
  EXPECT_EQ(RunCommandLine({"--version"}), 0);
  EXPECT_EQ(::testing::internal::GetCapturedStdout(), "hevsize-engine 0.1.0\n");
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {"--help"}, {"-h"}, {"help"}, {"study", "--help"}, {"evaluate", "-h"}, {"fit-engine", "--help"}}) {
    ::testing::internal::CaptureStdout();
    EXPECT_EQ(RunCommandLine(args), 0) << args[0];
    EXPECT_THAT(::testing::internal::GetCapturedStdout(), HasSubstr("Usage: hevsize-engine")) << args[0];
  }
}

// Each bad command line: exit 2 and one line on stderr naming the problem.
TEST(RunCommandLineTest, BadFlagsExitTwoNamingTheFlag) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{}, "hevsize-engine: missing COMMAND (see hevsize-engine --help)\n"},
      {{"frobnicate"}, "hevsize-engine: unknown command 'frobnicate' (see hevsize-engine --help)\n"},
      {{"performance", "--bogus"}, "hevsize-engine: performance: unknown flag --bogus\n"},
      {{"performance", "--bogus=1"}, "hevsize-engine: performance: unknown flag --bogus\n"},
      {{"performance", "extra"}, "hevsize-engine: performance: unexpected argument 'extra'\n"},
      {{"line-scan", "--points", "3"}, "hevsize-engine: --points: 3 is outside [5, 100001]\n"},
      {{"line-scan", "--step", "0"}, "hevsize-engine: --step: 0 is outside (0, 0.1]\n"},
      {{"line-scan", "--variable", "foo"},
       "hevsize-engine: --variable: 'foo' is not one of mot_tor, mot_spd, motorp, vdscale, sscale, bat_num, bat_ah, "
       "i0\n"},
      {{"evaluate", "--controls", "1"}, "hevsize-engine: --controls: 1 is outside [2, 1001]\n"},
      {{"evaluate", "--controls", "2.5"}, "hevsize-engine: --controls: '2.5' is not an integer\n"},
      {{"evaluate", "--soc-step", "nan"}, "hevsize-engine: --soc-step: 'nan' is not a finite number\n"},
      {{"evaluate", "--boundary", "x"}, "hevsize-engine: --boundary: 'x' is not one of level-set, naive\n"},
      {{"study", "--seed", "-1"}, "hevsize-engine: --seed: -1 is outside [0, 9007199254740992]\n"},
      {{"study", "--optimizer", "sgd"}, "hevsize-engine: --optimizer: 'sgd' is not one of slsqp, cobyla, bobyqa, none\n"},
      {{"study", "--doe", "10001"}, "hevsize-engine: --doe: 10001 is outside [0, 10000]\n"},
  };
  for (const auto& [args, message] : cases) {
    SCOPED_TRACE(args.empty() ? "(none)" : args.back());
    ::testing::internal::CaptureStderr();
    EXPECT_EQ(RunCommandLine(args), 2);
    EXPECT_EQ(::testing::internal::GetCapturedStderr(), message);
  }
}

TEST(RunCommandLineTest, AValueIsNeeded) {
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(RunCommandLine({"evaluate", "--design"}), 2);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_THAT(err, HasSubstr("--design"));
  EXPECT_EQ(err.find('\n'), err.size() - 1);  // one line
}

}  // namespace
}  // namespace hevsize::tool
