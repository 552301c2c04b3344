// Copyright 2026 The hevsize Authors.
//
// The schema-1 spec JSON (server/study/legacy_spec_json.h): the reader's
// errors (unknown keys at every level, wrong types, non-integral integers,
// seeds beyond 2^53), the validation of what it read (engine::ValidateStudySpec,
// proto paths), and the bit-exact round trip through LegacySpecToJson.
#include "server/study/legacy_spec_json.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/common/format.h"
#include "engine/powertrain/design_variables.h"
#include "tests/test_support.h"

namespace hevsize::server {
namespace {

using ::hevsize::testing::IsOk;
using ::hevsize::testing::StatusIs;
using ::testing::HasSubstr;

using engine::DesignVariableInfos;
using engine::DpBoundaryMethod;
using engine::kNumDesignVariables;
using engine::StudyCycleSpec;
using engine::StudyOptimizer;
using engine::StudyOptimizerName;
using engine::StudySpec;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::uint64_t kTwoPow53 = std::uint64_t{1} << 53;

// Index of a variable in the canonical order.
int Var(const char* name) {
  const int i = engine::DesignVariableIndex(name);
  EXPECT_GE(i, 0) << name;
  return i;
}


void ExpectValid(const StudySpec& s) { EXPECT_THAT(engine::ValidateStudySpec(s), IsOk()); }

// FromJson of `text` fails and the message contains every one of `parts`.
void ExpectJsonError(const std::string& text, const std::vector<std::string>& parts) {
  SCOPED_TRACE(text);
  const StatusOr<StudySpec> r = ParseLegacySpecJson(text, "spec.json");
  ASSERT_THAT(r, StatusIs(StatusCode::kInvalidArgument));
  for (const std::string& p : parts) EXPECT_THAT(r.status().message(), HasSubstr(p));
}

StudySpec ParseOk(const std::string& text) {
  const StatusOr<StudySpec> r = ParseLegacySpecJson(text, "spec.json");
  EXPECT_THAT(r, IsOk()) << text;
  return r.ok() ? *r : StudySpec{};
}

std::uint64_t Bits(double x) { return std::bit_cast<std::uint64_t>(x); }

// Every double of a and b has the same bit pattern (== would accept 0 vs -0).
void ExpectBitIdentical(const StudySpec& a, const StudySpec& b) {
  EXPECT_TRUE(a == b);
  ASSERT_EQ(a.cycles.size(), b.cycles.size());
  for (size_t i = 0; i < a.cycles.size(); ++i) {
    EXPECT_EQ(Bits(a.cycles[i].weight), Bits(b.cycles[i].weight)) << i;
  }
  for (int i = 0; i < kNumDesignVariables; ++i) {
    EXPECT_EQ(Bits(a.variables[i].lower), Bits(b.variables[i].lower)) << i;
    EXPECT_EQ(Bits(a.variables[i].upper), Bits(b.variables[i].upper)) << i;
    EXPECT_EQ(Bits(a.variables[i].value), Bits(b.variables[i].value)) << i;
  }
  for (auto m : {&StudySpec::doh_max, &StudySpec::top_speed_min_mph, &StudySpec::accel_time_max_s,
                 &StudySpec::grade_min_percent, &StudySpec::xtol, &StudySpec::ftol,
                 &StudySpec::fd_step, &StudySpec::penalty}) {
    EXPECT_EQ(Bits(a.*m), Bits(b.*m));
  }
  EXPECT_EQ(Bits(a.dp.soc_step), Bits(b.dp.soc_step));
  EXPECT_EQ(Bits(a.dp.shift_penalty_g), Bits(b.dp.shift_penalty_g));
}

StudySpec RoundTrip(const StudySpec& s) {
  const std::string text = LegacySpecToJson(s).Dump();
  const StatusOr<Json> json = ParseJson(text, "roundtrip");
  EXPECT_THAT(json, IsOk());
  if (!json.ok()) return {};
  const StatusOr<StudySpec> back = LegacySpecFromJson(*json);
  EXPECT_THAT(back, IsOk()) << text;
  return back.ok() ? *back : StudySpec{};
}


// ---------------------------------------------------------------------------
// JSON
// ---------------------------------------------------------------------------

TEST(LegacySpecJsonTest, RoundTripOfDefaults) {
  const StudySpec s;
  ExpectBitIdentical(RoundTrip(s), s);
  // And through Pretty() too.
  const StudySpec p = ParseOk(LegacySpecToJson(s).Pretty());
  ExpectBitIdentical(p, s);
}

TEST(LegacySpecJsonTest, RoundTripOfCustomSpecIsBitExact) {
  for (StudyOptimizer o : {StudyOptimizer::kSlsqp, StudyOptimizer::kCobyla,
                           StudyOptimizer::kBobyqa, StudyOptimizer::kNone}) {
    for (bool central : {true, false}) {
      for (DpBoundaryMethod b : {DpBoundaryMethod::kLevelSet, DpBoundaryMethod::kNaive}) {
        SCOPED_TRACE(StudyOptimizerName(o));
        StudySpec s = hevsize::testing::CustomStudySpec();
        s.optimizer = o;
        s.central_differences = central;
        s.dp.boundary = b;
        ExpectValid(s);
        const StudySpec back = RoundTrip(s);
        ExpectBitIdentical(back, s);
        EXPECT_EQ(back.optimizer, o);
        EXPECT_EQ(back.central_differences, central);
        EXPECT_EQ(back.dp.boundary, b);
      }
    }
  }
  // Signed zeros survive, which == alone would not show.
  const StudySpec back = RoundTrip(hevsize::testing::CustomStudySpec());
  EXPECT_TRUE(std::signbit(back.top_speed_min_mph));
  EXPECT_TRUE(std::signbit(back.variables[Var("sscale")].lower));
  EXPECT_FALSE(std::signbit(back.variables[Var("sscale")].upper));
  EXPECT_EQ(back.seed, kTwoPow53);
  EXPECT_EQ(back.ftol, 5e-324);
  EXPECT_EQ(back.cycles[0].weight, 0.1 + 0.2);
  EXPECT_EQ(back.name, hevsize::testing::CustomStudySpec().name);
}

TEST(LegacySpecJsonTest, RoundTripOfManySeeds) {
  for (std::uint64_t seed : {std::uint64_t{0}, std::uint64_t{1}, std::uint64_t{4294967296},
                             kTwoPow53 - 1, kTwoPow53}) {
    StudySpec s;
    s.seed = seed;
    EXPECT_EQ(RoundTrip(s).seed, seed);
  }
}

TEST(LegacySpecJsonTest, LayoutOfDefaults) {
  const Json j = LegacySpecToJson(StudySpec{});
  std::vector<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.push_back(k);
  EXPECT_THAT(keys, ::testing::ElementsAre("name", "cycles", "variables", "constraints", "doe",
                                           "optimizer", "dp"));
  // Variables keyed by name, in canonical order.
  const Json& vars = j["variables"];
  ASSERT_EQ(vars.size(), static_cast<size_t>(kNumDesignVariables));
  for (int i = 0; i < kNumDesignVariables; ++i) {
    EXPECT_EQ(vars.items()[i].first, DesignVariableInfos()[i].name);
  }
  EXPECT_EQ(vars["bat_ah"].Dump(), R"({"free":true,"lower":0.5,"upper":3,"value":1})");
  EXPECT_EQ(vars["i0"].Dump(), R"({"free":true,"lower":2,"upper":8,"value":4.769})");
  EXPECT_EQ(j["cycles"].Dump(), R"([{"cycle":"builtin","weight":1}])");
  EXPECT_EQ(j["constraints"].Dump(),
            R"({"doh_max":0.4,"top_speed_min_mph":50,"accel_0_50mph_max_s":45,)"
            R"("grade_6mph_min_percent":20})");
  EXPECT_EQ(j["doe"].Dump(), R"({"size":0,"seed":1,"lhs_iterations":2000,"phi_p":50})");
  EXPECT_EQ(j["optimizer"].Dump(),
            R"({"method":"slsqp","max_iterations":30,"max_evaluations":2000,"xtol":0.001,)"
            R"("ftol":1e-05,"fd_step":)" + ShortestDouble(StudySpec{}.fd_step) +
                R"(,"differences":"central","penalty":10})");
  EXPECT_EQ(j["dp"].Dump(),
            R"({"soc_step":0.0025,"torque_controls":11,"shift_penalty_g":0.5,"threads":1,)"
            R"("boundary":"level-set"})");
}

TEST(LegacySpecJsonTest, PrettyTextOfDefaultsHasTheDocumentedKeys) {
  const std::string text = LegacySpecToJson(StudySpec{}).Pretty();
  for (const char* part :
       {R"("name": "study")", R"("cycles": [)", R"("cycle": "builtin")", R"("weight": 1)",
        R"("variables": {)", R"("mot_tor": {)", R"("mot_spd": {)", R"("motorp": {)",
        R"("vdscale": {)", R"("sscale": {)", R"("bat_num": {)", R"("bat_ah": {)", R"("i0": {)",
        R"("free": true)", R"("lower": 0.5)", R"("upper": 3)", R"("value": 4.769)",
        R"("constraints": {)", R"("doh_max": 0.4)", R"("top_speed_min_mph": 50)",
        R"("accel_0_50mph_max_s": 45)", R"("grade_6mph_min_percent": 20)", R"("doe": {)",
        R"("size": 0)", R"("seed": 1)", R"("lhs_iterations": 2000)", R"("phi_p": 50)",
        R"("optimizer": {)", R"("method": "slsqp")", R"("max_iterations": 30)",
        R"("max_evaluations": 2000)", R"("xtol": 0.001)", R"("ftol": 1e-05)",
        R"("differences": "central")", R"("penalty": 10)", R"("dp": {)", R"("soc_step": 0.0025)",
        R"("torque_controls": 11)", R"("shift_penalty_g": 0.5)", R"("threads": 1)",
        R"("boundary": "level-set")"}) {
    EXPECT_THAT(text, HasSubstr(part));
  }
  EXPECT_THAT(text, HasSubstr(R"("fd_step": )" + ShortestDouble(StudySpec{}.fd_step)));
}

TEST(LegacySpecJsonTest, EmptyObjectIsTheDefaults) {
  ExpectBitIdentical(ParseOk("{}"), StudySpec{});
  ExpectBitIdentical(ParseOk(" \n{ }\n"), StudySpec{});
}

TEST(LegacySpecJsonTest, PartialJsonKeepsDefaults) {
  const StudySpec s = ParseOk(R"({
    "name": "partial",
    "variables": {"sscale": {"free": false}, "bat_ah": {"upper": 2}},
    "constraints": {"doh_max": 0.3},
    "doe": {"seed": 7},
    "optimizer": {"method": "cobyla", "differences": "forward"},
    "dp": {"boundary": "naive"}
  })");
  StudySpec expected;
  expected.name = "partial";
  expected.variables[Var("sscale")].free = false;
  expected.variables[Var("bat_ah")].upper = 2;
  expected.doh_max = 0.3;
  expected.seed = 7;
  expected.optimizer = StudyOptimizer::kCobyla;
  expected.central_differences = false;
  expected.dp.boundary = DpBoundaryMethod::kNaive;
  ExpectBitIdentical(s, expected);
  EXPECT_EQ(s.num_free(), 7);
  EXPECT_EQ(s.effective_doe_size(), 35);
  // The fixed variable keeps the baseline value and the model bounds.
  EXPECT_EQ(s.variables[Var("sscale")].value, 1);
  EXPECT_EQ(s.variables[Var("sscale")].lower, 0.9);
}

TEST(LegacySpecJsonTest, CyclesReplaceTheDefaultListAndElementsHaveDefaults) {
  const StudySpec s = ParseOk(R"({"cycles": [{}, {"cycle": "c.csv"}, {"weight": 2.5}]})");
  ASSERT_EQ(s.cycles.size(), 3u);
  EXPECT_EQ(s.cycles[0], (StudyCycleSpec{"builtin", 1}));
  EXPECT_EQ(s.cycles[1], (StudyCycleSpec{"c.csv", 1}));
  EXPECT_EQ(s.cycles[2], (StudyCycleSpec{"builtin", 2.5}));
  ExpectJsonError(R"({"cycles": []})", {"spec.cycles is empty"});
}

TEST(LegacySpecJsonTest, HeaderExampleParses) {
  const StudySpec s = ParseOk(R"({
    "name": "my-study",
    "cycles": [{"cycle": "builtin", "weight": 1}],
    "variables": {"bat_ah": {"free": true, "lower": 0.5, "upper": 3, "value": 1},
                  "sscale": {"free": false, "value": 1}},
    "constraints": {"doh_max": 0.4, "top_speed_min_mph": 50,
                    "accel_0_50mph_max_s": 45, "grade_6mph_min_percent": 20},
    "doe": {"size": 0, "seed": 1, "lhs_iterations": 2000, "phi_p": 50},
    "optimizer": {"method": "slsqp", "max_iterations": 30, "max_evaluations": 400,
                  "xtol": 0.001, "ftol": 1e-05, "fd_step": 0.02,
                  "differences": "central", "penalty": 10},
    "dp": {"soc_step": 0.0025, "torque_controls": 11, "shift_penalty_g": 0.5,
           "threads": 1, "boundary": "level-set"}
  })");
  EXPECT_EQ(s.name, "my-study");
  EXPECT_EQ(s.num_free(), 7);
  EXPECT_EQ(s.max_evaluations, 400);
}

TEST(LegacySpecJsonTest, UnknownKeysAtEveryLevel) {
  ExpectJsonError(R"({"nmae": "x"})", {"study.nmae: unknown key (allowed: name, cycles"});
  ExpectJsonError(R"({"cycles": [{"cycle": "a"}, {"wieght": 1}]})",
                  {"study.cycles[1].wieght: unknown key (allowed: cycle, weight)"});
  ExpectJsonError(R"({"variables": {"battery": {}}})",
                  {"study.variables.battery: unknown key (allowed: mot_tor, mot_spd, motorp, "
                   "vdscale, sscale, bat_num, bat_ah, i0)"});
  ExpectJsonError(R"({"variables": {"bat_ah": {"lo": 1}}})",
                  {"study.variables.bat_ah.lo: unknown key (allowed: free, lower, upper, value)"});
  ExpectJsonError(R"({"constraints": {"doh": 0.4}})", {"study.constraints.doh: unknown key"});
  ExpectJsonError(R"({"doe": {"sise": 4}})", {"study.doe.sise: unknown key"});
  ExpectJsonError(R"({"optimizer": {"algorithm": "slsqp"}})",
                  {"study.optimizer.algorithm: unknown key"});
  ExpectJsonError(R"({"dp": {"boundary_method": "naive"}})",
                  {"study.dp.boundary_method: unknown key"});
}

TEST(LegacySpecJsonTest, WrongTypes) {
  ExpectJsonError("[]", {"study: expected an object, got array"});
  ExpectJsonError(R"({"name": 1})", {"study.name: expected a string, got number"});
  ExpectJsonError(R"({"cycles": {}})", {"study.cycles: expected an array, got object"});
  ExpectJsonError(R"({"cycles": ["builtin"]})", {"study.cycles[0]: expected an object, got string"});
  ExpectJsonError(R"({"cycles": [{"cycle": 3}]})", {"study.cycles[0].cycle: expected a string"});
  ExpectJsonError(R"({"cycles": [{"weight": "1"}]})",
                  {"study.cycles[0].weight: expected a number, got string"});
  ExpectJsonError(R"({"variables": []})", {"study.variables: expected an object, got array"});
  ExpectJsonError(R"({"variables": {"i0": 4}})",
                  {"study.variables.i0: expected an object, got number"});
  ExpectJsonError(R"({"variables": {"i0": {"free": "yes"}}})",
                  {"study.variables.i0.free: expected a bool"});
  ExpectJsonError(R"({"variables": {"i0": {"lower": null}}})",
                  {"study.variables.i0.lower: expected a number, got null"});
  ExpectJsonError(R"({"constraints": 1})", {"study.constraints: expected an object, got number"});
  ExpectJsonError(R"({"constraints": {"doh_max": true}})",
                  {"study.constraints.doh_max: expected a number, got bool"});
  ExpectJsonError(R"({"doe": {"seed": "1"}})", {"study.doe.seed: expected a number, got string"});
  ExpectJsonError(R"({"optimizer": {"method": 1}})",
                  {"study.optimizer.method: expected a string, got number"});
  ExpectJsonError(R"({"optimizer": {"method": "nlpql"}})",
                  {"study.optimizer.method: unknown value \"nlpql\"", "\"slsqp\"", "\"none\""});
  ExpectJsonError(R"({"optimizer": {"differences": "backward"}})",
                  {"study.optimizer.differences: unknown value \"backward\"", "\"central\"",
                   "\"forward\""});
  ExpectJsonError(R"({"optimizer": {"differences": true}})",
                  {"study.optimizer.differences: expected a string, got bool"});
  ExpectJsonError(R"({"dp": {"boundary": "levelset"}})",
                  {"study.dp.boundary: unknown value \"levelset\"", "\"level-set\"", "\"naive\""});
  ExpectJsonError(R"({"dp": []})", {"study.dp: expected an object, got array"});
}

TEST(LegacySpecJsonTest, IntegersMustBeIntegral) {
  ExpectJsonError(R"({"doe": {"size": 2.5}})", {"study.doe.size: expected an integer, got 2.5"});
  ExpectJsonError(R"({"doe": {"lhs_iterations": 1e-3}})",
                  {"study.doe.lhs_iterations: expected an integer"});
  ExpectJsonError(R"({"doe": {"phi_p": 50.5}})", {"study.doe.phi_p: expected an integer"});
  ExpectJsonError(R"({"doe": {"seed": 1.5}})", {"study.doe.seed: expected an integer, got 1.5"});
  ExpectJsonError(R"({"optimizer": {"max_iterations": 30.1}})",
                  {"study.optimizer.max_iterations: expected an integer"});
  ExpectJsonError(R"({"optimizer": {"max_evaluations": 0.5}})",
                  {"study.optimizer.max_evaluations: expected an integer"});
  ExpectJsonError(R"({"dp": {"threads": 1.5}})", {"study.dp.threads: expected an integer"});
  ExpectJsonError(R"({"dp": {"torque_controls": 11.000001}})",
                  {"study.dp.torque_controls: expected an integer"});
  // Integral but beyond int: named, not wrapped around.
  ExpectJsonError(R"({"optimizer": {"max_iterations": 4294967297}})",
                  {"study.optimizer.max_iterations: 4294967297 is outside the range"});
  ExpectJsonError(R"({"doe": {"size": -1e300}})", {"study.doe.size:", "int64 range"});
  // Integral notation of any form is fine.
  EXPECT_EQ(ParseOk(R"({"doe": {"size": 1e1}})").doe_size, 10);
  EXPECT_EQ(ParseOk(R"({"doe": {"size": 20.0}})").doe_size, 20);
}

TEST(LegacySpecJsonTest, SeedRange) {
  EXPECT_EQ(ParseOk(R"({"doe": {"seed": 9007199254740992}})").seed, kTwoPow53);
  EXPECT_EQ(ParseOk(R"({"doe": {"seed": 0}})").seed, 0u);
  ExpectJsonError(R"({"doe": {"seed": 9007199254740994}})",
                  {"study.doe.seed: 9007199254740994 is outside [0, 2^53]"});
  ExpectJsonError(R"({"doe": {"seed": 1e19}})", {"study.doe.seed:", "outside [0, 2^53]"});
  ExpectJsonError(R"({"doe": {"seed": -1}})", {"study.doe.seed: -1 is outside [0, 2^53]"});
}

TEST(LegacySpecJsonTest, ValuesAreValidated) {
  ExpectJsonError(R"({"variables": {"bat_ah": {"lower": 0.2}}})",
                  {"spec.variables.bat_ah.lower = 0.2 is below the model bound 0.5"});
  ExpectJsonError(R"({"variables": {"sscale": {"free": false, "value": 2}}})",
                  {"spec.variables.sscale.value = 2 is above the model bound 1.2"});
  ExpectJsonError(R"({"cycles": [{"weight": 0}]})",
                  {"spec.cycles[0].weight = 0 must be finite and > 0"});
  ExpectJsonError(R"({"cycles": [{"cycle": ""}]})", {"spec.cycles[0].name is empty"});
  ExpectJsonError(R"({"doe": {"size": 1}})", {"spec.doe_size = 1"});
  ExpectJsonError(R"({"doe": {"lhs_iterations": -1}})", {"spec.lhs.iterations = -1"});
  ExpectJsonError(R"({"optimizer": {"xtol": 0}})", {"spec.xtol = 0", "(0, 1]"});
  ExpectJsonError(R"({"dp": {"threads": 0}})", {"spec.dp.threads = 0"});
}

TEST(LegacySpecJsonTest, ParseErrorsNameTheSource) {
  ExpectJsonError(R"({"name": "x",})", {"spec.json:1:"});
  ExpectJsonError("", {"spec.json:"});
  ExpectJsonError(R"({"name": "a", "name": "b"})", {"spec.json:1:"});
}

TEST(LegacySpecJsonTest, NonFiniteValuesAreWrittenAsNull) {
  // An invalid spec still serializes (no crash); the result does not parse back.
  StudySpec s;
  s.xtol = kNaN;
  s.variables[0].lower = kInf;
  const Json j = LegacySpecToJson(s);
  EXPECT_TRUE(j["optimizer"]["xtol"].is_null());
  EXPECT_TRUE(j["variables"]["mot_tor"]["lower"].is_null());
  ExpectJsonError(j.Dump(), {"expected a number, got null"});
}

}  // namespace
}  // namespace hevsize::server
