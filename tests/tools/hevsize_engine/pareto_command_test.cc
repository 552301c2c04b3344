// Copyright 2026 The hevsize Authors.
//
// Tests of `hevsize-engine pareto` (tools/hevsize_engine/pareto_command.cc):
// the built binary run end to end on a small two-variable study of the
// built-in cycle (bat_num and bat_ah free, everything else fixed at the
// baseline; 4 DOE points, 3 optimizer steps, 3 sweep points), its JSON
// front, determinism and bad input.
#include <algorithm>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/common/json.h"
#include "tests/test_support.h"

namespace hevsize {
namespace {

using ::hevsize::testing::EngineBinary;
using ::hevsize::testing::MakeTempDir;
using ::hevsize::testing::RunCommand;
using ::testing::HasSubstr;
using ::testing::StartsWith;

std::string SmallSpec() {
  const std::string path = MakeTempDir() + "/pareto_spec.json";
  std::ofstream out(path);
  out << R"({"name":"small","doeSize":4,"maxIterations":3,"variables":[)"
      << R"({"name":"mot_tor","fixed":true},{"name":"mot_spd","fixed":true},{"name":"motorp","fixed":true},)"
      << R"({"name":"vdscale","fixed":true},{"name":"sscale","fixed":true},{"name":"i0","fixed":true,"value":4.769}]})";
  return path;
}

std::string RunEngine(const std::string& args) {
  std::string out;
  EXPECT_EQ(RunCommand(EngineBinary() + " " + args, &out), 0) << args << "\n" << out;
  return out;
}

TEST(ParetoCommandTest, JsonFrontOfASmallStudyIsSortedNonDominatedAndDeterministic) {
  const std::string args = "pareto --spec " + SmallSpec() + " --points 3 --max-iterations 2 --threads 2 --json --quiet";
  const std::string out = RunEngine(args);
  StatusOr<Json> j = ParseJson(out, "stdout");
  ASSERT_TRUE(j.ok()) << j.status().ToString() << "\n" << out;
  const Json& doc = *j;
  ASSERT_TRUE(doc.Contains("ok") && doc.Contains("front") && doc.Contains("counts")) << out;
  ASSERT_TRUE(doc["ok"].boolean()) << out;
  const Json& front = doc["front"];
  ASSERT_GE(front.size(), 1u) << out;
  double last_cost = -1, last_fuel = 1e300;
  int tco_marks = 0;
  for (size_t i = 0; i < front.size(); ++i) {
    const Json& p = front[i];
    for (const char* k : {"design", "l_per_100km", "retail_cost_usd", "tco_usd", "feasible"}) {
      EXPECT_TRUE(p.Contains(k)) << k;
    }
    EXPECT_TRUE(p["feasible"].boolean());
    EXPECT_GT(p["retail_cost_usd"].number(), last_cost);
    EXPECT_LT(p["l_per_100km"].number(), last_fuel);
    last_cost = p["retail_cost_usd"].number();
    last_fuel = p["l_per_100km"].number();
    // TCO = retail + fuel cost + the pack's net replacement cost (hevsize-2027), all reported.
    ASSERT_TRUE(p.Contains("battery_replacement"));
    EXPECT_GT(p["battery_life_km"].number(), 0.0);
    EXPECT_NEAR(p["tco_usd"].number(),
                p["retail_cost_usd"].number() + p["fuel_cost_usd"].number() +
                    p["battery_replacement"]["net_usd"].number(),
                1e-6);
    tco_marks += p["tco_optimal"].boolean();
    // Only bat_num and bat_ah move.
    EXPECT_EQ(p["design"]["motorp"].number(), 1.0);
  }
  EXPECT_EQ(tco_marks, 1);
  EXPECT_GT(doc["counts"]["dp_runs"].number(), 0);
  // Every sweep point names its outcome; the counts of the dropped ones add
  // up to the sweep less the front; every stalled or infeasible point lies in
  // one of the listed gaps.
  const Json& sweep = doc["sweep"];
  ASSERT_EQ(sweep.size(), 3u) << out;
  int stalled_or_infeasible = 0;
  for (size_t i = 0; i < sweep.size(); ++i) {
    const std::string o = sweep[i]["run_outcome"].string();
    EXPECT_TRUE(o == "ok" || o == "stalled" || o == "infeasible" || o == "merged" || o == "dominated") << o;
    stalled_or_infeasible += o == "stalled" || o == "infeasible";
  }
  const Json& c = doc["counts"];
  EXPECT_EQ(c["points_dominated"].number() + c["points_merged"].number() + c["points_infeasible"].number(),
            static_cast<double>(sweep.size() - front.size()));
  int in_gaps = 0;
  for (size_t g = 0; g < doc["gaps"].size(); ++g) {
    in_gaps += static_cast<int>(doc["gaps"][g]["stalled"].number() + doc["gaps"][g]["infeasible"].number());
  }
  EXPECT_EQ(in_gaps, stalled_or_infeasible);
  // Same spec, same front, bit for bit (the JSON numbers round-trip).
  const std::string again = RunEngine(args);
  StatusOr<Json> j2 = ParseJson(again, "stdout");
  ASSERT_TRUE(j2.ok());
  const Json& doc2 = *j2;
  EXPECT_EQ(doc2["front"].Dump(), front.Dump());
}

TEST(ParetoCommandTest, BadInputIsOneLineAndExitCode2) {
  std::string err;
  const int rc = RunCommand("(" + EngineBinary() + " pareto --points 1 >/dev/null)", &err, /*merge_stderr=*/true);
  EXPECT_EQ(rc, 2) << err;
  EXPECT_THAT(err, StartsWith("hevsize-engine: "));
  EXPECT_THAT(err, HasSubstr("--points"));
}

TEST(ParetoCommandTest, HelpNamesTheMethod) {
  const std::string out = RunEngine("pareto --help");
  EXPECT_THAT(out, HasSubstr("epsilon-constraint"));
  EXPECT_THAT(out, HasSubstr("--points"));
}

}  // namespace
}  // namespace hevsize
