// Copyright 2026 The hevsize Authors.
//
// Strategy export/import (engine/control/strategy_io.h): an ECMS strategy
// (s0 tuned on the built-in cycle) and a rules strategy (extracted from the
// DP on it) written to a directory and read back from the CSV tables and
// from strategy.json drive the same fuel, bit for bit (EXPECT_EQ on fuel_g,
// corrected_fuel_g and final SOC: the doubles are written in their shortest
// exact form); damaged files give errors naming the file, line and field.
#include "engine/control/strategy_io.h"

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/control/rule_controller.h"
#include "engine/cycle/builtin_cycle.h"
#include "engine/dp/dp_solver.h"
#include "engine/powertrain/achievable_trace.h"
#include "tests/test_support.h"

namespace hevsize::engine {
namespace {

using ::hevsize::testing::StatusIs;
using ::testing::HasSubstr;

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void Spit(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// Replaces the first `from` in the file by `to` (the test's damage).
void Damage(const std::string& path, const std::string& from, const std::string& to) {
  std::string text = Slurp(path);
  const size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from << " not in " << path;
  text.replace(at, from.size(), to);
  Spit(path, text);
}

class StrategyIoTest : public ::testing::Test {
 protected:
  StrategyIoTest()
      : pt_(Powertrain::Create(DefaultModel(), BaselineDesign()).value()),
        trace_(DpCycle(pt_, BuiltinUrbanDeliveryCycle())) {}

  ControlStrategy Ecms() const {
    ControlStrategy s;
    const ControlResult tuned = TuneEcms(pt_, trace_, EcmsOptions{});
    EXPECT_EQ(tuned.status, ControlStatus::kOk) << tuned.message;
    s.controller = StrategyController::kEcms;
    s.ecms.s0 = tuned.s0;
    s.ecms.k_p = 3.25;  // not the default: the file carries it
    s.tune_cycles = {trace_.name};
    s.design = BaselineDesign();
    return s;
  }

  ControlStrategy Rules() const {
    ControlStrategy s;
    const DpResult dp = DpSolver(DpOptions{}).Solve(pt_, trace_);
    EXPECT_EQ(dp.termination, DpTermination::kOptimal) << dp.message;
    s.controller = StrategyController::kRules;
    s.rules = ExtractRules(pt_, {{&trace_, &dp}}).value();
    s.tune_cycles = {trace_.name};
    s.design = BaselineDesign();
    return s;
  }

  void ExpectSameRun(const ControlStrategy& a, const ControlStrategy& b) {
    const ControlResult ra = RunControlStrategy(pt_, trace_, a);
    const ControlResult rb = RunControlStrategy(pt_, trace_, b);
    ASSERT_EQ(ra.status, ControlStatus::kOk) << ra.message;
    EXPECT_EQ(rb.status, ra.status);
    EXPECT_GT(ra.fuel_g, 0.0);
    EXPECT_EQ(rb.fuel_g, ra.fuel_g);
    EXPECT_EQ(rb.corrected_fuel_g, ra.corrected_fuel_g);
    EXPECT_EQ(rb.final_soc, ra.final_soc);
    EXPECT_EQ(rb.shifts, ra.shifts);
  }

  Powertrain pt_;
  DriveCycle trace_;
};

TEST_F(StrategyIoTest, EcmsRoundTripsThroughCsvAndJsonBitForBit) {
  const ControlStrategy s = Ecms();
  const std::string dir = testing::MakeTempDir() + "/ecms";
  ASSERT_THAT(WriteControlStrategy(s, dir), testing::IsOk());
  // ECMS writes no maps.
  EXPECT_FALSE(std::ifstream(dir + "/shift_map.csv").good());
  const StatusOr<ControlStrategy> csv = ReadControlStrategy(dir);
  ASSERT_THAT(csv, testing::IsOk());
  EXPECT_EQ(csv->controller, StrategyController::kEcms);
  EXPECT_EQ(csv->ecms.s0, s.ecms.s0);
  EXPECT_EQ(csv->ecms.k_p, 3.25);
  EXPECT_EQ(csv->tune_cycles, s.tune_cycles);
  EXPECT_EQ(csv->design, s.design);
  ExpectSameRun(s, *csv);
  const StatusOr<ControlStrategy> json = ReadControlStrategyJson(dir + "/strategy.json");
  ASSERT_THAT(json, testing::IsOk());
  ExpectSameRun(s, *json);
  // The run is RunEcms at the stored s0: the same as calling it directly.
  EXPECT_EQ(RunControlStrategy(pt_, trace_, *csv).fuel_g, RunEcms(pt_, trace_, s.ecms, s.ecms.s0).fuel_g);
}

TEST_F(StrategyIoTest, RulesRoundTripThroughCsvAndJsonBitForBit) {
  const ControlStrategy s = Rules();
  const std::string dir = testing::MakeTempDir() + "/rules";
  ASSERT_THAT(WriteControlStrategy(s, dir), testing::IsOk());
  const StatusOr<ControlStrategy> csv = ReadControlStrategy(dir);
  ASSERT_THAT(csv, testing::IsOk());
  EXPECT_EQ(csv->rules.shift.gear, s.rules.shift.gear);
  EXPECT_EQ(csv->rules.split.motor_share, s.rules.split.motor_share);
  EXPECT_EQ(csv->rules.split.samples, s.rules.split.samples);
  EXPECT_EQ(csv->rules.sources, s.rules.sources);
  EXPECT_EQ(csv->rules.shift.speed_kmh.cells, s.rules.shift.speed_kmh.cells);
  ExpectSameRun(s, *csv);
  const StatusOr<ControlStrategy> json = ReadControlStrategyJson(dir + "/strategy.json");
  ASSERT_THAT(json, testing::IsOk());
  ExpectSameRun(s, *json);
  EXPECT_EQ(RunControlStrategy(pt_, trace_, *csv).corrected_fuel_g, RunRules(pt_, trace_, s.rules).corrected_fuel_g);
}

// scalars.csv: line 1 is the header, 2 the controller, 3 the tuning cycle,
// 4..11 the design, 12 ecms.s0.
TEST_F(StrategyIoTest, DamagedScalarNamesFileLineAndField) {
  const std::string dir = testing::MakeTempDir() + "/bad";
  ASSERT_THAT(WriteControlStrategy(Ecms(), dir), testing::IsOk());
  const std::string scalars = Slurp(dir + "/scalars.csv");
  const size_t at = scalars.find("ecms.s0,");
  const std::string s0_line = scalars.substr(at, scalars.find('\n', at) - at);
  Damage(dir + "/scalars.csv", s0_line, "ecms.s0,-1");
  EXPECT_THAT(ReadControlStrategy(dir),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr(dir + "/scalars.csv:12: ecms.s0 = -1 violates 0 < s0")));
  Damage(dir + "/scalars.csv", "ecms.s0,-1", "ecms.s0,two");
  EXPECT_THAT(ReadControlStrategy(dir),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("scalars.csv:12: ecms.s0: 'two' is not a finite number")));
  Damage(dir + "/scalars.csv", "ecms.s0,two", "ecms.sO,2");
  EXPECT_THAT(ReadControlStrategy(dir), StatusIs(StatusCode::kInvalidArgument, HasSubstr("ecms.s0: missing")));
  Spit(dir + "/scalars.csv", "key,value\ncontroller,dp\n");
  EXPECT_THAT(ReadControlStrategy(dir),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("scalars.csv:2: controller = 'dp' is not one of ecms, rules")));
  EXPECT_THAT(ReadControlStrategy(dir + "/absent"), StatusIs(StatusCode::kInvalidArgument, HasSubstr("cannot read")));
}

TEST_F(StrategyIoTest, DamagedMapNamesFileLineAndColumn) {
  const ControlStrategy s = Rules();
  const std::string dir = testing::MakeTempDir() + "/badmap";
  ASSERT_THAT(WriteControlStrategy(s, dir), testing::IsOk());
  // Line 2 is cell (0, 0); its gear column is the fifth.
  const std::string shift = Slurp(dir + "/shift_map.csv");
  const size_t l2 = shift.find('\n') + 1;
  std::string row = shift.substr(l2, shift.find('\n', l2) - l2);
  std::vector<std::string> cols;
  for (size_t p = 0, q; p <= row.size(); p = q + 1) {
    q = row.find(',', p);
    if (q == std::string::npos) q = row.size();
    cols.push_back(row.substr(p, q - p));
  }
  ASSERT_EQ(cols.size(), 6u);
  const std::string bad = cols[0] + "," + cols[1] + "," + cols[2] + "," + cols[3] + ",x," + cols[5];
  Damage(dir + "/shift_map.csv", row, bad);
  EXPECT_THAT(ReadControlStrategy(dir),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("shift_map.csv:2: gear: 'x' is not an integer")));
  Damage(dir + "/shift_map.csv", bad, cols[0] + "," + cols[1] + "," + cols[2] + "," + cols[3] + ",0," + cols[5]);
  EXPECT_THAT(ReadControlStrategy(dir),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("shift_map.csv:2: gear = 0 must be in [1, 30]")));
  // A missing row: the count names the grid.
  Spit(dir + "/shift_map.csv", shift.substr(0, l2));
  EXPECT_THAT(ReadControlStrategy(dir),
              StatusIs(StatusCode::kInvalidArgument,
                       HasSubstr("shift_map.csv: 0 cells, expected " +
                                 std::to_string(s.rules.shift.speed_kmh.cells * s.rules.shift.wheel_torque_nm.cells))));
}

TEST_F(StrategyIoTest, DamagedJsonNamesTheField) {
  const ControlStrategy s = Rules();
  Json j = ControlStrategyToJson(s);
  j["rules"]["split"]["motor_share"] = Json::Array({0.5, 0.5, 0.5});
  const size_t cells = static_cast<size_t>(s.rules.split.input_power_kw.cells) * s.rules.split.soc.cells;
  EXPECT_THAT(ControlStrategyFromJson(j, "strategy.json"),
              StatusIs(StatusCode::kInvalidArgument,
                       HasSubstr("strategy.json: rules.split.motor_share has 3 values, expected " + std::to_string(cells))));
  Json k = ControlStrategyToJson(Ecms());
  k["design"]["bat_ah"] = 40.0;
  EXPECT_THAT(ControlStrategyFromJson(k, "s.json"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("s.json: design.bat_ah = 40")));
  k = ControlStrategyToJson(Ecms());
  k["version"] = 2;
  EXPECT_THAT(ControlStrategyFromJson(k, "s.json"), StatusIs(StatusCode::kInvalidArgument, HasSubstr("version")));
}

TEST(StrategyValidateTest, DefaultsNeedATuningCycle) {
  ControlStrategy s;
  EXPECT_THAT(ValidateControlStrategy(s), StatusIs(StatusCode::kInvalidArgument, HasSubstr("tune_cycles is empty")));
  s.tune_cycles = {"builtin"};
  EXPECT_THAT(ValidateControlStrategy(s), testing::IsOk());
  s.ecms.torque_controls = 1;
  EXPECT_THAT(ValidateControlStrategy(s), StatusIs(StatusCode::kInvalidArgument, HasSubstr("torque_controls = 1")));
  EXPECT_STREQ(StrategyControllerName(StrategyController::kRules), "rules");
}

}  // namespace
}  // namespace hevsize::engine
