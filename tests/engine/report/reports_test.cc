// Copyright 2026 The hevsize Authors.
#include "engine/report/reports.h"

#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/common/json.h"
#include "engine/cycle/builtin_cycle.h"
#include "engine/design/study.h"
#include "engine/powertrain/achievable_trace.h"
#include "engine/powertrain/design_variables.h"
#include "engine/powertrain/performance.h"
#include "engine/powertrain/powertrain.h"

namespace hevsize::report {
namespace {

using ::testing::ElementsAre;
using ::testing::ElementsAreArray;
using ::testing::HasSubstr;
using ::testing::Not;

engine::Powertrain Make(const engine::DesignVariables& d) {
  StatusOr<engine::Powertrain> pt = engine::Powertrain::Create(engine::PaperModel(), d);
  HEVSIZE_CHECK(pt.ok()) << pt.status().ToString();
  return *std::move(pt);
}

std::vector<std::string> Keys(const Json& j) {
  std::vector<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.push_back(k);
  return keys;
}

const std::vector<std::string> kDesignKeys = {"mot_tor", "mot_spd", "motorp", "vdscale",
                                              "sscale",  "bat_num", "bat_ah", "i0"};

TEST(DesignToJsonTest, HasTheEightNamesInOrder) {
  const Json j = DesignToJson(engine::PaperOptimumDesign());
  ASSERT_TRUE(j.is_object());
  EXPECT_THAT(Keys(j), ElementsAreArray(kDesignKeys));
  EXPECT_EQ(j["mot_tor"].number(), 1.63);
  EXPECT_EQ(j["motorp"].number(), 0.883);
  EXPECT_EQ(j["vdscale"].number(), 1.05);
  EXPECT_EQ(j["bat_num"].number(), 1.26);
  EXPECT_EQ(j["bat_ah"].number(), 0.5);
  EXPECT_EQ(j["i0"].number(), 3.3);
  EXPECT_EQ(j["mot_spd"].number(), 1.0);
  EXPECT_EQ(j["sscale"].number(), 1.0);
}

TEST(PerformanceToJsonTest, HasTheDocumentedKeys) {
  const engine::DriveCycle cycle = engine::BuiltinUrbanDeliveryCycle();
  const engine::DesignVariables d = engine::BaselineDesign();
  const engine::PerformanceReport r = engine::EvaluatePerformance(Make(d), &cycle);
  const Json j = PerformanceToJson(d, r);
  ASSERT_TRUE(j.is_object());
  for (const char* key : {"design", "figures", "constraints", "cycle_check", "feasible", "violations"}) {
    EXPECT_TRUE(j.Contains(key)) << key;
  }
  EXPECT_THAT(Keys(j["design"]), ElementsAreArray(kDesignKeys));
  EXPECT_EQ(j["design"]["i0"].number(), 4.769);

  const Json& c = j["constraints"];
  EXPECT_THAT(Keys(c), ElementsAre("doh", "top_speed_mph", "accel_0_50mph_s", "grade_6mph_percent", "cycle"));
  for (const auto& [name, check] : c.items()) {
    SCOPED_TRACE(name);
    for (const char* key : {"value", "bound", "ok", "sense", "unit", "margin"}) {
      EXPECT_TRUE(check.Contains(key)) << key;
    }
    EXPECT_TRUE(check["value"].is_number());
    EXPECT_TRUE(check["bound"].is_number());
    EXPECT_TRUE(check["ok"].is_bool());
    EXPECT_TRUE(check["ok"].boolean());
  }
  // Baseline values (see tests/engine/powertrain/performance_test.cc for the hand computations):
  // DOH = 94/249 = 0.377510, top speed 58.9435 mph, grade 65.850 %.
  EXPECT_NEAR(c["doh"]["value"].number(), 0.37751004, 1e-8);
  EXPECT_EQ(c["doh"]["bound"].number(), 0.4);
  EXPECT_EQ(c["doh"]["sense"].string(), "<=");
  EXPECT_EQ(c["doh"]["unit"].string(), "-");
  EXPECT_NEAR(c["doh"]["margin"].number(), 0.4 - 0.37751004, 1e-8);
  EXPECT_NEAR(c["top_speed_mph"]["value"].number(), 58.9435, 1e-4);
  EXPECT_EQ(c["top_speed_mph"]["sense"].string(), ">=");
  EXPECT_NEAR(c["top_speed_mph"]["bound"].number(), 50.0, 1e-12);
  EXPECT_NEAR(c["accel_0_50mph_s"]["value"].number(), 20.36, 0.01);
  EXPECT_EQ(c["accel_0_50mph_s"]["bound"].number(), 45.0);
  EXPECT_NEAR(c["grade_6mph_percent"]["value"].number(), 65.84997, 1e-4);
  EXPECT_NEAR(c["grade_6mph_percent"]["bound"].number(), 20.0, 1e-12);
  EXPECT_EQ(c["cycle"]["bound"].number(), 0.0);
  EXPECT_EQ(c["cycle"]["unit"].string(), "kN");
  EXPECT_LT(c["cycle"]["value"].number(), 0.0);

  EXPECT_TRUE(j["feasible"].is_bool());
  EXPECT_TRUE(j["feasible"].boolean());
  EXPECT_TRUE(j["violations"].is_array());
  EXPECT_EQ(j["violations"].size(), 0u);
  // cycle_check of a followable cycle: no failing-stage keys.
  const Json& cc = j["cycle_check"];
  EXPECT_TRUE(cc["ok"].boolean());
  EXPECT_EQ(cc["failing_stages"].number(), 0);
  EXPECT_TRUE(cc.Contains("max_force_deficit_kn"));
  EXPECT_TRUE(cc.Contains("max_power_deficit_kw"));
  EXPECT_FALSE(cc.Contains("first_failing_stage"));
  EXPECT_FALSE(cc.Contains("reason"));
  // Figures.
  const Json& f = j["figures"];
  EXPECT_EQ(f["engine_max_power_kw"].number(), 155.0);
  EXPECT_EQ(f["pack_nominal_voltage_v"].number(), 312.5);
  EXPECT_NEAR(f["pack_energy_kwh"].number(), 18.75, 1e-12);
  EXPECT_NEAR(f["doh"].number(), 0.37751004, 1e-8);
  // The document round-trips through the parser.
  const StatusOr<Json> back = ParseJson(j.Dump(), "dump");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(*back, j);
}

TEST(PerformanceToJsonTest, InfeasibleDesignCarriesViolationsAndNulls) {
  const engine::DriveCycle cycle = engine::BuiltinUrbanDeliveryCycle();
  engine::DesignVariables d;
  d.i0 = 8;  // top speed 35.1 mph, 0-50 mph never, motor over-speeds on the cycle
  const engine::PerformanceReport r = engine::EvaluatePerformance(Make(d), &cycle);
  const Json j = PerformanceToJson(d, r);
  EXPECT_FALSE(j["feasible"].boolean());
  // JSON has no infinity: the unreachable 0-50 mph time is null, and so is its margin.
  EXPECT_TRUE(j["constraints"]["accel_0_50mph_s"]["value"].is_null());
  EXPECT_TRUE(j["constraints"]["accel_0_50mph_s"]["margin"].is_null());
  EXPECT_FALSE(j["constraints"]["accel_0_50mph_s"]["ok"].boolean());
  EXPECT_FALSE(j["constraints"]["top_speed_mph"]["ok"].boolean());
  EXPECT_FALSE(j["constraints"]["cycle"]["ok"].boolean());
  EXPECT_TRUE(j["constraints"]["doh"]["ok"].boolean());
  ASSERT_EQ(j["violations"].size(), 3u);
  EXPECT_THAT(j["violations"][1].string(), HasSubstr("accel_0_50mph_s = inf"));
  const Json& cc = j["cycle_check"];
  EXPECT_FALSE(cc["ok"].boolean());
  for (const char* key : {"first_failing_stage", "time_s", "speed_kmh", "power_asked_kw", "power_available_kw",
                          "reason"}) {
    EXPECT_TRUE(cc.Contains(key)) << key;
  }
  EXPECT_EQ(cc["first_failing_stage"].number(), r.cycle.first_failing_stage);
  EXPECT_THAT(cc["reason"].string(), HasSubstr("over-speeds"));
  // Still valid JSON (no inf, no NaN).
  EXPECT_TRUE(ParseJson(j.Dump()).ok());
}

TEST(PerformanceToJsonTest, NoCycleCheckWithoutACycle) {
  const engine::DesignVariables d = engine::BaselineDesign();
  const Json j = PerformanceToJson(d, engine::EvaluatePerformance(Make(d), nullptr));
  EXPECT_FALSE(j.Contains("cycle_check"));
  EXPECT_FALSE(j["constraints"].Contains("cycle"));
  EXPECT_EQ(j["constraints"].size(), 4u);
}

TEST(CycleStatsToJsonTest, Keys) {
  const engine::DriveCycle c = engine::BuiltinUrbanDeliveryCycle();
  const Json j = CycleStatsToJson(c, engine::ComputeCycleStats(c));
  EXPECT_THAT(Keys(j), ElementsAre("name", "source", "samples", "time_step_s", "duration_s", "distance_km",
                                   "mean_speed_kmh", "max_speed_kmh", "idle_percent", "max_accel_mps2",
                                   "max_decel_mps2"));
  // builtin_cycle.h: 1827 samples, 1826 s, 14842.99763 m, max 21.66667 m/s = 78.000 km/h.
  EXPECT_EQ(j["name"].string(), "builtin-urban-delivery");
  EXPECT_EQ(j["samples"].number(), 1827);
  EXPECT_EQ(j["duration_s"].number(), 1826);
  EXPECT_NEAR(j["distance_km"].number(), 14.84299763, 1e-8);
  EXPECT_NEAR(j["max_speed_kmh"].number(), 78.0, 1e-4);
  // idle 414/1827 = 22.66 %
  EXPECT_NEAR(j["idle_percent"].number(), 100.0 * 414 / 1827, 1e-9);
}

TEST(PerformanceTableTest, ShowsEachDesignSideBySide) {
  const engine::DriveCycle cycle = engine::BuiltinUrbanDeliveryCycle();
  engine::DesignVariables bad;
  bad.vdscale = 0.7;  // DOH 0.4642 > 0.4
  const std::vector<engine::DesignVariables> designs = {engine::BaselineDesign(), bad};
  const std::vector<engine::PerformanceReport> reports = {engine::EvaluatePerformance(Make(designs[0]), &cycle),
                                                          engine::EvaluatePerformance(Make(designs[1]), &cycle)};
  const std::string table = PerformanceTable({"baseline", "small engine"}, designs, reports);
  EXPECT_THAT(table, HasSubstr("baseline"));
  EXPECT_THAT(table, HasSubstr("small engine"));
  EXPECT_THAT(table, HasSubstr("0.3775  ok"));
  EXPECT_THAT(table, HasSubstr("0.4642  FAIL"));
  EXPECT_THAT(table, HasSubstr("58.94  ok"));
  EXPECT_THAT(table, HasSubstr("small engine: doh = 0.4641975308641975 violates <= 0.4"));
  EXPECT_THAT(table, HasSubstr("312.5"));  // pack voltage
}

// ------------------------------------------------------------ DP, CSV

TEST(DpResultToJsonTest, OptimalCarriesFuelAndGrid) {
  engine::DpResult r;
  r.termination = engine::DpTermination::kOptimal;
  r.message = "ok";
  r.fuel_g = 1234.5;
  r.shifts = 7;
  r.stages = 10;
  r.soc_nodes = 51;
  r.memory_bytes = 2 * 1048576;  // 2 MiB = 2 MB in the report
  r.evaluations = 99;
  const Json j = DpResultToJson(r);
  EXPECT_EQ(j["termination"].string(), "OPTIMAL");
  EXPECT_TRUE(j["feasible"].boolean());
  EXPECT_EQ(j["fuel_g"].number(), 1234.5);
  EXPECT_EQ(j["shifts"].number(), 7);
  EXPECT_EQ(j["grid"]["stages"].number(), 10);
  EXPECT_EQ(j["grid"]["soc_nodes"].number(), 51);
  EXPECT_EQ(j["memory_mb"].number(), 2.0);
  EXPECT_EQ(j["evaluations"].number(), 99);
  EXPECT_FALSE(j.Contains("infeasible_stage"));
}

TEST(DpResultToJsonTest, InfeasibleHasNoFuelButItsStage) {
  engine::DpResult r;
  r.termination = engine::DpTermination::kInfeasible;
  r.infeasible_stage = 12;
  const Json j = DpResultToJson(r);
  EXPECT_FALSE(j["feasible"].boolean());
  EXPECT_FALSE(j.Contains("fuel_g"));
  EXPECT_FALSE(j.Contains("l_per_100km"));
  EXPECT_EQ(j["infeasible_stage"].number(), 12);
}

// ------------------------------------------------------------ mass, trace

TEST(PerformanceToJsonTest, CarriesTheMassAndTheTrace) {
  engine::PerformanceReport r;
  r.vehicle_mass_kg = 16335;
  r.component_mass.battery_kg = 335;
  r.component_mass.motor_kg = -9.36;
  r.component_mass.inverter_kg = 1.4946;
  r.component_mass.engine_kg = 55.8;
  Json j = PerformanceToJson(engine::BaselineDesign(), r);
  EXPECT_EQ(j["vehicle_mass_kg"].number(), 16335.0);
  EXPECT_EQ(j["component_mass_kg"]["battery"].number(), 335.0);
  EXPECT_EQ(j["component_mass_kg"]["motor"].number(), -9.36);
  EXPECT_EQ(j["component_mass_kg"]["inverter"].number(), 1.4946);
  EXPECT_EQ(j["component_mass_kg"]["engine"].number(), 55.8);
  EXPECT_FALSE(j.Contains("trace"));  // paper-2012: no trace
  engine::AchievableTrace t;
  t.scheduled_distance_m = 1000;
  t.achieved_distance_m = 990;
  t.distance_shortfall_percent = 1.0;
  t.max_speed_deficit_kmh = 7.2;
  t.full_power_stages = 4;
  t.full_power_s = 4;
  r.trace = t;
  j = PerformanceToJson(engine::BaselineDesign(), r);
  const Json& tj = j["trace"];
  EXPECT_EQ(tj["distance_shortfall_percent"].number(), 1.0);
  EXPECT_EQ(tj["max_speed_deficit_kmh"].number(), 7.2);
  EXPECT_EQ(tj["full_power_s"].number(), 4.0);
  EXPECT_EQ(tj["scheduled_distance_km"].number(), 1.0);
  EXPECT_EQ(tj["achieved_distance_km"].number(), 0.99);
  EXPECT_FALSE(tj["exact"].boolean());
  EXPECT_TRUE(tj["cannot_move"].is_null());
}

TEST(PerformanceTableTest, ShowsTheVehicleMass) {
  engine::PerformanceReport r = engine::EvaluatePerformance(Make(engine::BaselineDesign()), nullptr);
  EXPECT_THAT(PerformanceTable({"baseline"}, {engine::BaselineDesign()}, {r}), HasSubstr("vehicle mass [kg]"));
  EXPECT_THAT(PerformanceTable({"baseline"}, {engine::BaselineDesign()}, {r}), HasSubstr("16000.0"));
}

// A hand-made result: two starts, a near-optimal set with a zero-effect
// variable, and 8 distinct warnings (one twice).
engine::StudyResult RobustResult() {
  engine::StudyResult r;
  r.objective = engine::StudyObjective::kFuel;
  r.evaluations.resize(3);
  r.evaluations[0].phase = engine::StudyPhase::kBaseline;
  r.evaluations[0].minimized = 17.4594;
  r.evaluations[1].phase = engine::StudyPhase::kDoe;
  r.evaluations[1].minimized = 17.5142;
  r.evaluations[2].phase = engine::StudyPhase::kOptimizer;
  r.evaluations[2].minimized = 17.0384;
  for (int k = 0; k < 2; ++k) {
    engine::StudyStart st;
    st.start = k + 1;
    st.start_record = k;
    st.end.minimized = k == 0 ? 17.1893 : 17.0384;
    st.end_record = k == 0 ? 0 : 2;
    st.termination = engine::StudyTermination::kConverged;
    st.iterations = k == 0 ? 8 : 21;
    st.evaluations = k == 0 ? 141 : 352;
    st.best = k == 1;
    r.starts.push_back(st);
  }
  engine::NearOptimalSet& n = r.near_optimal;
  n.available = true;
  n.delta_percent = 0.25;
  n.grid_error = 0.0117;
  n.tolerance = 0.0426;
  n.members = {2, 0};
  engine::NearOptimalVariable v;
  v.name = "mot_spd";
  v.bound_lower = 0.9;
  v.bound_upper = 2.0;
  v.lower = 1.209;
  v.upper = 2.0;
  v.optimum = 1.2959;
  v.recommended = 1.2959;
  v.sensitivity_known = true;
  v.zero_sensitivity = true;
  n.variables.push_back(v);
  v.name = "i0";
  v.zero_sensitivity = false;
  v.sensitivity = 0.0586;
  n.variables.push_back(v);
  n.recommended.cost.retail_usd = 33348;
  n.recommended.objective = 17.0638;
  for (int k = 0; k < 8; ++k) r.warnings.push_back("warning " + std::to_string(k));
  r.warnings.push_back("warning 0");
  return r;
}

TEST(RobustnessTextTest, StartsTheNearOptimalSetAndTheFirstWarnings) {
  const std::string t = RobustnessText(RobustResult());
  EXPECT_THAT(t, HasSubstr("Multi-start (2 starts, objective in L/100 km)\n"));
  EXPECT_THAT(t, HasSubstr("  start 1: 17.4594 (baseline point 0) -> 17.1893, CONVERGED, 8 steps, 141 new designs\n"));
  EXPECT_THAT(t, HasSubstr("  start 2: 17.5142 (doe point 1) -> 17.0384, CONVERGED, 21 steps, 352 new designs  <- the "
                           "optimum\n"));
  EXPECT_THAT(t, HasSubstr("Near-optimal set: 2 feasible designs within 0.0426 L/100 km of the optimum (max of the "
                           "grid error 0.0117 and 0.25 %)\n"));
  EXPECT_THAT(t, HasSubstr("mot_spd")) << t;
  EXPECT_THAT(t, HasSubstr("0 (no effect: its value is arbitrary)\n"));
  EXPECT_THAT(t, HasSubstr("0.0586\n"));
  EXPECT_THAT(t, HasSubstr("  recommended (the cheapest of the set): retail 33348 $, 17.0638 L/100 km\n"));
  // 9 warnings, 8 distinct: "warning 0" once with its count, the first 6
  // distinct shown, then how many more.
  EXPECT_THAT(t, HasSubstr("Warnings (9)\n  - warning 0 (2 times)\n  - warning 1\n"));
  EXPECT_THAT(t, HasSubstr("  - warning 5\n  ... and 2 more (all of them: --json, the report, the dashboard)\n"));
  EXPECT_THAT(t, Not(HasSubstr("warning 6")));
}

TEST(RobustnessTextTest, NothingToSayIsEmpty) { EXPECT_EQ(RobustnessText(engine::StudyResult()), ""); }

}  // namespace
}  // namespace hevsize::report
