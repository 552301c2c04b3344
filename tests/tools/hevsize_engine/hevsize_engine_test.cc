// Copyright 2026 The hevsize Authors.
//
// End-to-end tests of the hevsize-engine binary: run it, parse its output.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/common/json.h"
#include "tests/test_support.h"

namespace hevsize {
namespace {

using ::hevsize::testing::EngineBinary;
using ::hevsize::testing::MakeTempDir;
using ::hevsize::testing::WriteTempFile;
using ::hevsize::testing::ExpectEngineBadInput;
using ::hevsize::testing::RunCommand;
using ::hevsize::testing::RunEngineJson;
using ::testing::HasSubstr;
using ::testing::StartsWith;


// ------------------------------------------------------------ performance

TEST(HevsizeEngineTest, PerformanceJsonForTheBaseline) {
  // hevsize-2026: the machines' figures (hevsize-2027's traction limit is
  // checked at the end).
  const Json j = RunEngineJson("performance --profile hevsize-2026 --json");
  ASSERT_TRUE(j.is_object());
  for (const char* key : {"design", "figures", "constraints", "cycle_check", "feasible", "violations", "cycle"}) {
    EXPECT_TRUE(j.Contains(key)) << key;
  }
  if (!j.Contains("constraints") || !j.Contains("design")) return;
  EXPECT_EQ(j["cycle"].string(), "builtin-urban-delivery");
  const Json& d = j["design"];
  for (const char* key : {"mot_tor", "mot_spd", "motorp", "vdscale", "sscale", "bat_num", "bat_ah"}) {
    EXPECT_EQ(d[key].number(), 1.0) << key;
  }
  EXPECT_EQ(d["i0"].number(), 4.769);
  const Json& c = j["constraints"];
  // DOH = 94/(155 + 94) = 0.377510
  EXPECT_NEAR(c["doh"]["value"].number(), 0.37751004, 1e-8);
  // Top speed = motor over-speed in 9th: 251.327*0.5/4.769 = 26.3501 m/s = 58.9435 mph
  EXPECT_NEAR(c["top_speed_mph"]["value"].number(), 58.9435, 1e-4);
  // 0-50 mph ~ 20.36 s (Euler cross-check in performance_test.cc)
  EXPECT_NEAR(c["accel_0_50mph_s"]["value"].number(), 20.36, 0.01);
  // Grade at 6 mph in gear 2: tan(alpha) = 0.6585
  EXPECT_NEAR(c["grade_6mph_percent"]["value"].number(), 65.84997, 1e-4);
  for (const char* name : {"doh", "top_speed_mph", "accel_0_50mph_s", "grade_6mph_percent", "cycle"}) {
    ASSERT_TRUE(c.Contains(name)) << name;
    EXPECT_TRUE(c[name]["ok"].boolean()) << name;
    EXPECT_TRUE(c[name].Contains("bound")) << name;
  }
  EXPECT_TRUE(j["feasible"].boolean());
  const Json& f = j["figures"];
  EXPECT_EQ(f["pack_nominal_voltage_v"].number(), 312.5);
  EXPECT_NEAR(f["pack_ocv_at_soc0_v"].number(), 313.9, 1e-9);
  EXPECT_EQ(f["pack_capacity_ah"].number(), 60.0);
  EXPECT_NEAR(f["pack_energy_kwh"].number(), 18.75, 1e-12);
  // The default hevsize-2027 caps the tractive force at 0.8*0.65*16 000*9.81
  // = 81.6 kN (model spec 13.3): the grade at 6 mph is 51.18 %
  // (performance_test.cc), and the launch, traction-limited while the
  // machines could push harder, takes longer than 20.36 s.
  const Json t = RunEngineJson("performance --json");
  EXPECT_EQ(t["profile"].string(), "hevsize-2027");
  EXPECT_NEAR(t["constraints"]["grade_6mph_percent"]["value"].number(), 51.18270, 1e-4);
  EXPECT_GT(t["constraints"]["accel_0_50mph_s"]["value"].number(), 20.37);
  EXPECT_LT(t["constraints"]["accel_0_50mph_s"]["value"].number(), 21.0);
}

TEST(HevsizeEngineTest, PerformanceJsonReportsTheMass) {
  // paper-2012: 16 000 kg + payload, no component mass.
  const Json paper = RunEngineJson("performance --profile paper-2012 --design bat_num=2 --payload-kg 1000 --json");
  EXPECT_EQ(paper["vehicle_mass_kg"].number(), 17000.0);
  EXPECT_EQ(paper["component_mass_kg"]["battery"].number(), 0.0);
  EXPECT_FALSE(paper.Contains("trace"));
  // hevsize-2026: + 13.4*25*(2 - 1) = 335 kg of battery.
  const Json next = RunEngineJson("performance --profile hevsize-2026 --design bat_num=2 --payload-kg 1000 --json");
  // No --profile: the default, hevsize-2027, whose masses are hevsize-2026's.
  const Json now = RunEngineJson("performance --design bat_num=2 --payload-kg 1000 --json");
  EXPECT_EQ(now["profile"].string(), "hevsize-2027");
  EXPECT_EQ(now["vehicle_mass_kg"].number(), next["vehicle_mass_kg"].number());
  EXPECT_NEAR(next["vehicle_mass_kg"].number(), 17335.0, 1e-9);
  EXPECT_NEAR(next["component_mass_kg"]["battery"].number(), 335.0, 1e-9);
  EXPECT_EQ(next["component_mass_kg"]["motor"].number(), 0.0);
  EXPECT_EQ(next["component_mass_kg"]["inverter"].number(), 0.0);
  EXPECT_EQ(next["component_mass_kg"]["engine"].number(), 0.0);
  EXPECT_EQ(next["constraints"]["cycle"]["unit"].string(), "%");
  EXPECT_EQ(next["trace"]["distance_shortfall_percent"].number(), 0.0);  // the built-in cycle is followed
}

TEST(HevsizeEngineTest, PerformanceAndEvaluateJsonReportTheCost) {
  // Model spec section 11 at the default prices, baseline: battery 440 $/kWh
  // x 18.75 kWh = 8 250 $, motor 23 x 94 + 500 = 2 662 $, engine 50 x 155 +
  // 6 250 = 14 000 $, retail 1.2 x 24 912 = 29 894.4 $.
  const Json p = RunEngineJson("performance --json");
  EXPECT_NEAR(p["cost_usd"]["battery"].number(), 8250, 1e-9);
  EXPECT_NEAR(p["cost_usd"]["motor"].number(), 2662, 1e-9);
  EXPECT_NEAR(p["cost_usd"]["engine"].number(), 14000, 1e-9);
  EXPECT_NEAR(p["cost_usd"]["retail"].number(), 29894.4, 1e-9);
  EXPECT_FALSE(p.Contains("tco_usd")) << "no fuel figure, no TCO";
  // bat_num 2 doubles the pack: +8 250 $ of battery, +9 900 $ retail.
  const Json q = RunEngineJson("performance --design bat_num=2 --json");
  EXPECT_NEAR(q["cost_usd"]["retail"].number(), 29894.4 + 9900, 1e-9);
  // evaluate: fuel cost = 380 859.8 km (discounted lifetime distance, docs/design/model.md#component-mass-and-cost)
  // x L/100 km / 100 x 0.83 $/L; TCO = retail + fuel cost.
  const Json e = RunEngineJson("evaluate --json");
  const double lpk = e["l_per_100km"].number();
  EXPECT_NEAR(e["fuel_cost_usd"].number(), 380859.8 * lpk / 100 * 0.83, 1.0);
  // hevsize-2027 adds the pack's replacement (model spec 13.2): the baseline
  // on the built-in cycle is replaced once, net of the credit at year 10.
  ASSERT_TRUE(e.Contains("battery_replacement"));
  EXPECT_NEAR(e["tco_usd"].number(),
              29894.4 + e["fuel_cost_usd"].number() + e["battery_replacement"]["net_usd"].number(), 1e-6);
  const Json old = RunEngineJson("evaluate --profile hevsize-2026 --json");
  EXPECT_FALSE(old.Contains("battery_replacement"));
  EXPECT_NEAR(old["tco_usd"].number(), 29894.4 + old["fuel_cost_usd"].number(), 1e-6);
}

TEST(HevsizeEngineTest, EvaluateJsonReportsTheTraceUnderHevsize2026) {
  HEVSIZE_REQUIRE_SHARED_FILE(path, "cycles/uddshdv.csv");
  const Json paper = RunEngineJson("evaluate --profile paper-2012 --cycle " + path + " --json");
  EXPECT_FALSE(paper["feasible"].boolean());
  const Json j = RunEngineJson("evaluate --cycle " + path + " --json");  // the default, hevsize-2026
  EXPECT_TRUE(j["feasible"].boolean());
  EXPECT_NEAR(j["trace"]["distance_shortfall_percent"].number(), 0.0366, 0.0001);
  EXPECT_NEAR(j["trace"]["max_speed_deficit_kmh"].number(), 2.12, 0.005);
  EXPECT_EQ(j["trace"]["full_power_s"].number(), 16.0);
  // 1708.7749111203862 g before the cubic cost-to-go (DP algorithm 3),
  // 1710.3448220820092 g before its boundary extension (algorithm 2).
  EXPECT_NEAR(j["fuel_g"].number(), 1706.497362777334, 1e-6);
  // evaluate runs the second solve: the estimate is at least the Richardson term.
  EXPECT_GE(j["grid_error_estimate_g"].number(), std::abs(j["coarse_fuel_g"].number() - j["fuel_g"].number()));
  EXPECT_NEAR(j["distance_km"].number(), j["trace"]["achieved_distance_km"].number(), 1e-12);
}

TEST(HevsizeEngineTest, BadProfileOrPayloadIsBadInput) {
  ExpectEngineBadInput("performance --profile paper-2013", "--profile");
  ExpectEngineBadInput("evaluate --payload-kg 20001", "--payload-kg");
  ExpectEngineBadInput("study --payload-kg -1", "--payload-kg");
}

TEST(HevsizeEngineTest, PaperOptimumIsFeasible) {
  const Json j = RunEngineJson("performance --design paper-optimum --json");
  ASSERT_TRUE(j.is_object());
  ASSERT_TRUE(j.Contains("feasible"));
  EXPECT_TRUE(j["feasible"].boolean());
  // DOH = 83.002/(162.75 + 83.002) = 0.337747; pack 31.5*12.5 = 393.75 V, 30 Ah
  EXPECT_NEAR(j["constraints"]["doh"]["value"].number(), 0.33774700, 1e-8);
  EXPECT_NEAR(j["figures"]["pack_nominal_voltage_v"].number(), 393.75, 1e-9);
  EXPECT_NEAR(j["figures"]["pack_capacity_ah"].number(), 30.0, 1e-12);
  EXPECT_EQ(j["design"]["i0"].number(), 3.3);
}

TEST(HevsizeEngineTest, PaperOptimumIsFeasibleOnCwtvc) {
  HEVSIZE_REQUIRE_SHARED_FILE(path, "cycles/cwtvc.csv");
  const Json j = RunEngineJson("performance --design paper-optimum --cycle " + path + " --json");
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j["cycle"].string(), "cwtvc");
  EXPECT_TRUE(j["feasible"].boolean());
}

TEST(HevsizeEngineTest, OverridesAndSeveralDesigns) {
  const Json j = RunEngineJson("performance --design baseline --design 'i0=8' --design paper-optimum --json");
  ASSERT_TRUE(j.is_object());
  ASSERT_TRUE(j.Contains("reports"));
  const Json& r = j["reports"];
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0]["label"].string(), "baseline");
  EXPECT_EQ(r[1]["label"].string(), "design 2");
  EXPECT_EQ(r[2]["label"].string(), "paper-optimum");
  EXPECT_TRUE(r[0]["feasible"].boolean());
  EXPECT_FALSE(r[1]["feasible"].boolean());
  EXPECT_TRUE(r[2]["feasible"].boolean());
  // i0 = 8: over-speed at 251.327*0.5/8 = 15.708 m/s = 35.1377 mph; 0-50 mph is null (never)
  EXPECT_NEAR(r[1]["constraints"]["top_speed_mph"]["value"].number(), 35.1377, 1e-4);
  EXPECT_TRUE(r[1]["constraints"]["accel_0_50mph_s"]["value"].is_null());
  EXPECT_EQ(r[1]["design"]["i0"].number(), 8.0);
}

TEST(HevsizeEngineTest, PerformanceTableText) {
  std::string out;
  ASSERT_EQ(RunCommand(EngineBinary() + " performance --design paper-optimum", &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("builtin-urban-delivery"));
  EXPECT_THAT(out, HasSubstr("paper-optimum"));
  EXPECT_THAT(out, HasSubstr("393.8"));  // pack voltage 393.75 at 1 decimal
  EXPECT_THAT(out, HasSubstr("yes"));
}

// ------------------------------------------------------------- bad inputs

TEST(HevsizeEngineTest, UnknownDesignKey) {
  ExpectEngineBadInput("performance --design foo=1", "unknown variable 'foo'");
}

TEST(HevsizeEngineTest, OutOfBoundsDesignValue) {
  ExpectEngineBadInput("performance --design bat_ah=4", "bat_ah = 4 is outside its bounds [0.5, 3]");
  ExpectEngineBadInput("performance --design i0=nan", "i0");
}

TEST(HevsizeEngineTest, MalformedCycleFile) {
  const std::string path = WriteTempFile("bad_cycle.csv", "time_s,speed_mps\n0,0\n1,-1\n");
  // Line 3 has the negative speed.
  ExpectEngineBadInput("performance --cycle " + path, path + ":3:");
  const std::string text = WriteTempFile("text_cycle.csv", "time_s,speed_mps\n0,0\n1,fast\n");
  ExpectEngineBadInput("performance --cycle " + text, text + ":3:");
}

TEST(HevsizeEngineTest, CycleWithTheWrongTimeStep) {
  const std::string path = WriteTempFile("two_s.csv", "time_s,speed_mps\n0,10\n2,10\n4,10\n6,10\n8,10\n10,10\n12,10\n");
  ExpectEngineBadInput("performance --cycle " + path, "time step 2 s differs from the model's Ts = 1 s");
}

TEST(HevsizeEngineTest, MissingCycleFile) {
  const std::string path = MakeTempDir() + "/absent.csv";
  ExpectEngineBadInput("performance --cycle " + path, path);
  ExpectEngineBadInput("cycle-stats " + path, path);
}

TEST(HevsizeEngineTest, UnknownFlag) {
  ExpectEngineBadInput("performance --bogus", "unknown flag --bogus");
  ExpectEngineBadInput("cycle-stats builtin --design baseline", "unknown flag --design");
}

TEST(HevsizeEngineTest, UnknownCommand) {
  ExpectEngineBadInput("frobnicate", "unknown command 'frobnicate'");
}

TEST(HevsizeEngineTest, UnexpectedPositionalArgument) {
  ExpectEngineBadInput("performance extra", "unexpected argument 'extra'");
  ExpectEngineBadInput("cycle-stats", "expected one FILE");
}

TEST(HevsizeEngineTest, NoCommandIsBadInput) {
  std::string out;
  // Exit 2 and one line on stderr, like every bad input.
  EXPECT_EQ(RunCommand("(" + EngineBinary() + " >/dev/null)", &out, /*merge_stderr=*/true), 2);
  EXPECT_EQ(out, "hevsize-engine: missing COMMAND (see hevsize-engine --help)\n");
  EXPECT_EQ(RunCommand(EngineBinary() + " --help", &out), 0);
  EXPECT_THAT(out, HasSubstr("fit-engine"));
}

TEST(HevsizeEngineTest, VersionAndPerCommandHelp) {
  std::string out;
  EXPECT_EQ(RunCommand(EngineBinary() + " --version", &out), 0);
  EXPECT_EQ(out, "hevsize-engine 0.1.0\n");
  for (const char* command : {"performance", "cycle-stats", "fit-engine", "evaluate", "convergence", "line-scan",
                              "study"}) {
    EXPECT_EQ(RunCommand(EngineBinary() + " " + command + " --help", &out), 0) << command;
    EXPECT_THAT(out, HasSubstr(std::string("Usage: hevsize-engine ") + command)) << command;
  }
}

TEST(HevsizeEngineTest, OutOfRangeFlag) {
  ExpectEngineBadInput("line-scan --points 3", "--points: 3 is outside [5, 100001]");
  ExpectEngineBadInput("evaluate --design baseline --design paper-optimum", "--design");
}

// ------------------------------------------------------------ cycle-stats

TEST(HevsizeEngineTest, CycleStatsBuiltinJson) {
  const Json j = RunEngineJson("cycle-stats builtin --json");
  ASSERT_TRUE(j.is_object());
  for (const char* key : {"name", "source", "samples", "time_step_s", "duration_s", "distance_km", "mean_speed_kmh",
                          "max_speed_kmh", "idle_percent", "max_accel_mps2", "max_decel_mps2"}) {
    EXPECT_TRUE(j.Contains(key)) << key;
  }
  if (!j.Contains("samples")) return;
  // builtin_cycle.h: 1827 samples at 1 s, 1826 s, 14.84299763 km, 29.263 km/h, +0.55/-0.75 m/s^2
  EXPECT_EQ(j["name"].string(), "builtin-urban-delivery");
  EXPECT_EQ(j["source"].string(), "builtin");
  EXPECT_EQ(j["samples"].number(), 1827);
  EXPECT_EQ(j["time_step_s"].number(), 1);
  EXPECT_EQ(j["duration_s"].number(), 1826);
  EXPECT_NEAR(j["distance_km"].number(), 14.84299763, 1e-8);
  // mean = 14842.99763/1826 = 8.1286953 m/s = 29.26330 km/h
  EXPECT_NEAR(j["mean_speed_kmh"].number(), 29.26330, 1e-4);
  EXPECT_NEAR(j["max_accel_mps2"].number(), 0.55, 1e-9);
  EXPECT_NEAR(j["max_decel_mps2"].number(), -0.75, 1e-9);
}

// The plausibility rules in the offline tool: 601 samples at 0 m/s (0 m) and
// a km/h ramp (1 "m/s" per second to 60; 42 m/s at t = 42 s, line 44) exit 2
// naming the rule and the fix.
TEST(HevsizeEngineTest, AnIdleCycleAndAKmhFileAreRefusedByName) {
  std::string idle = "time_s,speed_mps\n", kmh = "time_s,speed_mps\n";
  for (int t = 0; t <= 600; ++t) idle += std::to_string(t) + ",0\n";
  for (int t = 0; t <= 60; ++t) kmh += std::to_string(t) + "," + std::to_string(t) + "\n";
  const std::string idle_path = WriteTempFile("idle.csv", idle);
  ExpectEngineBadInput("evaluate --cycle " + idle_path,
                       idle_path + ": distance 0 m over 600 s (601 samples, 100 % idle) is below the 100 m minimum");
  const std::string kmh_path = WriteTempFile("kmh.csv", kmh);
  ExpectEngineBadInput("cycle-stats " + kmh_path,
                       kmh_path + ":44: speed 42 m/s (151.2 km/h) is above 150 km/h (41.6667 m/s), faster than any "
                                  "truck: is the file in km/h? divide the speed column by 3.6");
}

TEST(HevsizeEngineTest, CycleStatsOfAFile) {
  // Speeds 0, 5, 10, 15, 20, 20, 20, 16, 12, 8, 4, 0 m/s: distance = 2.5 + 7.5 + 12.5 + 17.5 +
  // 20 + 20 + 18 + 14 + 10 + 6 + 2 = 130 m over 11 s; the steepest drop is -4 m/s^2.
  const std::string path =
      WriteTempFile("small.csv", "time_s,speed_mps\n0,0\n1,5\n2,10\n3,15\n4,20\n5,20\n6,20\n7,16\n8,12\n9,8\n10,4\n11,0\n");
  const Json j = RunEngineJson("cycle-stats " + path + " --json");
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j["name"].string(), "small");
  EXPECT_EQ(j["samples"].number(), 12);
  EXPECT_NEAR(j["distance_km"].number(), 0.130, 1e-15);
  EXPECT_NEAR(j["max_decel_mps2"].number(), -4.0, 1e-12);
}

// -------------------------------------------------------------- fit-engine

TEST(HevsizeEngineTest, FitEngineNeedsDisplacement) {
  const std::string path = WriteTempFile("map.csv", "h\n600,0,500\n");
  ExpectEngineBadInput("fit-engine " + path, "--displacement-l is required");
  ExpectEngineBadInput("fit-engine " + path + " --displacement-l abc", "--displacement-l: 'abc' is not a finite number");
  ExpectEngineBadInput("fit-engine", "expected one MAP.csv");
}

TEST(HevsizeEngineTest, FitEngineBadMapNamesFileAndLine) {
  const std::string path = WriteTempFile("bad_map.csv", "h\n600,0,500\n600,100,-1\n");
  ExpectEngineBadInput("fit-engine " + path + " --displacement-l 7", path + ":3: fuel rate -1 g/h must be >= 0");
  const std::string absent = MakeTempDir() + "/nomap.csv";
  ExpectEngineBadInput("fit-engine " + absent + " --displacement-l 7", absent);
}

TEST(HevsizeEngineTest, FitEngineVectoMapJson) {
  HEVSIZE_REQUIRE_SHARED_FILE(path, "engine/vecto_generic_6.9L_175kW_fuelmap.csv");
  const Json j = RunEngineJson("fit-engine " + path + " --displacement-l 6.871 --json");
  ASSERT_TRUE(j.is_object());
  ASSERT_TRUE(j.Contains("coefficients"));
  const Json& c = j["coefficients"];
  // Spec section 5 values, to 3 significant digits (relative 1e-3).
  EXPECT_NEAR(c["e00"].number(), 0.2052, 0.2052e-3);
  EXPECT_NEAR(c["e01_s_per_m"].number(), 0.07450, 0.07450e-3);
  EXPECT_NEAR(c["e02_s2_per_m2"].number(), -0.004538, 0.004538e-3);
  EXPECT_NEAR(c["e10_per_pa"].number(), -2.508e-9, 2.508e-12);
  EXPECT_NEAR(c["e11_s_per_m_pa"].number(), 2.128e-9, 2.128e-12);
  EXPECT_NEAR(c["pmloss0_pa"].number(), 48490, 48.49);
  EXPECT_NEAR(c["pmloss2_pa_s2_per_m2"].number(), 774.6, 0.7746);
  EXPECT_NEAR(j["pme_rms_error_bar"].number(), 0.23, 0.005);
  EXPECT_NEAR(j["fuel_rms_error_percent"].number(), 2.9, 0.05);
  EXPECT_EQ(j["points_skipped"].number(), 12);
  EXPECT_EQ(j["displacement_l"].number(), 6.871);
}

// ------------------------------------------------------------------ study

TEST(HevsizeEngineTest, StudySpecIsProto3JsonAndTheResultToo) {
  const std::string spec =
      WriteTempFile("spec.json", R"({"name":"small","cycles":[{"name":"builtin"}],"doeSize":8,"maxEvaluations":12})");
  const Json j = RunEngineJson("study --spec " + spec + " --json --quiet --threads 1");
  ASSERT_TRUE(j.is_object());
  // A hevsize.v1.StudyResult: lowerCamelCase names, enums by name.
  EXPECT_THAT(j["termination"].string(), StartsWith("STUDY_TERMINATION_"));
  ASSERT_TRUE(j.Contains("baseline"));
  EXPECT_EQ(j["baseline"]["status"].string(), "EVALUATION_STATUS_OPTIMAL");
  // The baseline's DP fuel on the built-in cycle (docs/design/model.md#performance-constraints): bit-identical.
  // The cubic cost-to-go (DP algorithm 3) moved it from
  // 2154.764112511298 g (17.44836707996563 L/100 km), its boundary extension
  // before from 2155.7954643570824 g (17.456718530358444 L/100 km).
  EXPECT_EQ(j["baseline"]["fuelG"].number(), 2156.1216281963716);
  EXPECT_EQ(j["baseline"]["lPer100km"].number(), 17.459359666974315);
}

TEST(HevsizeEngineTest, StudySpecModelIsUsedUnlessAModelFlagIsGiven) {
  // Regression: the offline study ignored the spec's `model` (it always ran
  // the --profile default). The cycle constraint's unit tells the profiles
  // apart: % (trace shortfall) under hevsize-2026, kN under paper-2012.
  const std::string spec = WriteTempFile(
      "model.json", R"({"cycles":[{"name":"builtin"}],"doeSize":8,"maxEvaluations":9,"model":{"profile":"paper-2012"}})");
  auto cycle_unit = [](const Json& j) {
    for (const Json& c : j["baseline"]["constraints"].array()) {
      if (c["name"].string() == "cycle") return c["unit"].string();
    }
    return std::string("none");
  };
  EXPECT_EQ(cycle_unit(RunEngineJson("study --spec " + spec + " --json --quiet --threads 1")), "kN");
  EXPECT_EQ(cycle_unit(RunEngineJson("study --spec " + spec + " --profile hevsize-2026 --json --quiet --threads 1")),
            "%");
  // --payload-kg alone replaces the spec's whole model: the default profile.
  EXPECT_EQ(cycle_unit(RunEngineJson("study --spec " + spec + " --payload-kg 0 --json --quiet --threads 1")), "%");
}

TEST(HevsizeEngineTest, StudySpecUnknownFieldIsNamed) {
  const std::string spec = WriteTempFile("old.json", R"({"doe":{"size":8}})");
  ExpectEngineBadInput("study --spec " + spec + " --quiet", "doe");
  ExpectEngineBadInput("study --spec " + spec + " --quiet", spec);
}

// A bad value names the file and the field by its proto path, as the server
// does (engine::ValidateStudySpec).
TEST(HevsizeEngineTest, StudySpecBadValuesNameTheProtoPath) {
  const std::string doe = WriteTempFile("doe.json", R"({"doeSize":1})");
  ExpectEngineBadInput("study --spec " + doe + " --quiet",
                       doe + ": spec.doe_size = 1 must be 0 (5 x free variables) or in [2, 10000]");
  const std::string lower = WriteTempFile("lower.json", R"({"variables":[{"name":"bat_ah","lower":0.2}]})");
  ExpectEngineBadInput("study --spec " + lower + " --quiet",
                       lower + ": spec.variables.bat_ah.lower = 0.2 is below the model bound 0.5");
  const std::string weight =
      WriteTempFile("weight.json", R"({"cycles":[{"name":"builtin"},{"name":"builtin","weight":-2}]})");
  ExpectEngineBadInput("study --spec " + weight + " --quiet",
                       weight + ": spec.cycles[1].weight = -2 must be >= 0 (0 means 1)");
  // A flag applied over the spec is validated the same way.
  ExpectEngineBadInput("study --doe 1 --quiet", "spec.doe_size = 1 must be 0");
}

}  // namespace
}  // namespace hevsize
