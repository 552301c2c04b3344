// Copyright 2026 The hevsize Authors.
//
// StudySpec (engine/design/study_spec.h): the documented defaults, every
// validation rule at and beyond its bound (the message names the field path
// and the bound), the JSON reader's errors (unknown keys at every level, wrong
// types, non-integral integers, seeds beyond 2^53) and the bit-exact JSON
// round trip.
#include "engine/design/study_spec.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "engine/common/format.h"
#include "tests/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace hevsize::engine {
namespace {

using ::testing::HasSubstr;
using ::hevsize::testing::IsOk;
using ::hevsize::testing::StatusIs;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::uint64_t kTwoPow53 = std::uint64_t{1} << 53;

// Index of a variable in the canonical order.
int Var(const char* name) {
  const int i = DesignVariableIndex(name);
  EXPECT_GE(i, 0) << name;
  return i;
}

std::string InvalidMessage(const StudySpec& s) {
  const Status st = ValidateStudySpec(s);
  EXPECT_THAT(st, StatusIs(StatusCode::kInvalidArgument)) << st.ToString();
  return st.message();
}

// Validation fails and the message contains every one of `parts`.
void ExpectInvalid(const StudySpec& s, const std::vector<std::string>& parts) {
  const std::string m = InvalidMessage(s);
  for (const std::string& p : parts) EXPECT_THAT(m, HasSubstr(p));
}

void ExpectValid(const StudySpec& s) {
  const Status st = ValidateStudySpec(s);
  EXPECT_THAT(st, IsOk());
}

// FromJson of `text` fails and the message contains every one of `parts`.
void ExpectJsonError(const std::string& text, const std::vector<std::string>& parts) {
  SCOPED_TRACE(text);
  const StatusOr<StudySpec> r = ParseStudySpec(text, "spec.json");
  ASSERT_THAT(r, StatusIs(StatusCode::kInvalidArgument));
  for (const std::string& p : parts) EXPECT_THAT(r.status().message(), HasSubstr(p));
}

StudySpec ParseOk(const std::string& text) {
  const StatusOr<StudySpec> r = ParseStudySpec(text, "spec.json");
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
  const std::string text = StudySpecToJson(s).Dump();
  const StatusOr<Json> json = ParseJson(text, "roundtrip");
  EXPECT_THAT(json, IsOk());
  if (!json.ok()) return {};
  const StatusOr<StudySpec> back = StudySpecFromJson(*json);
  EXPECT_THAT(back, IsOk()) << text;
  return back.ok() ? *back : StudySpec{};
}

// A spec with every field away from its default and awkward doubles.
StudySpec CustomSpec() {
  StudySpec s;
  s.name = "custom \"quoted\"\n\tname / \xc3\xbc";
  s.cycles = {{"builtin", 0.1 + 0.2}, {"/data/cycles/c-wtvc.csv", 1e-300}};
  // Fixed: lower/upper are not checked against the model bounds, only finite.
  s.variables[Var("mot_tor")] = {false, 0.1 + 0.2, 123.456, 1.63};
  s.variables[Var("sscale")] = {false, -0.0, 0, 1.2};  // value at the model upper bound
  s.variables[Var("motorp")] = {false, 0.5, 1.5, 0.883};
  // Free, a sliver-wide range and odd bounds.
  s.variables[Var("bat_ah")] = {true, 0.5, std::nextafter(0.5, 1.0), 1e-300};
  s.variables[Var("i0")] = {true, 2.0000000000000004, 7.999999999999999, 4.769};
  s.variables[Var("bat_num")] = {true, 0.5 + 1.0 / 3, 1 + 2.0 / 3, -5};
  s.doh_max = 0.1 + 0.2;
  s.top_speed_min_mph = -0.0;
  s.accel_time_max_s = 1000;
  s.grade_min_percent = -100;
  s.doe_size = 100000;
  s.seed = kTwoPow53;
  s.lhs.iterations = 0;
  s.lhs.phi_p = 200;
  s.optimizer = StudyOptimizer::kBobyqa;
  s.max_iterations = 10000;
  s.max_evaluations = 1000000;
  s.xtol = 1e-300;
  s.ftol = 5e-324;  // the smallest subnormal
  s.fd_step = 0.25;
  s.central_differences = false;
  s.penalty = 999999.9999999999;
  s.dp.soc_step = 0.1 / 3;
  s.dp.torque_controls = 1001;
  s.dp.shift_penalty_g = 1000;
  s.dp.threads = 256;
  s.dp.boundary = DpBoundaryMethod::kNaive;
  return s;
}

// ---------------------------------------------------------------------------
// Defaults and derived quantities
// ---------------------------------------------------------------------------

TEST(StudySpecTest, DefaultsAreDocumentedAndValid) {
  const StudySpec s;
  ExpectValid(s);
  EXPECT_EQ(s.name, "study");
  ASSERT_EQ(s.cycles.size(), 1u);
  EXPECT_EQ(s.cycles[0].cycle, "builtin");
  EXPECT_EQ(s.cycles[0].weight, 1.0);
  EXPECT_EQ(s.num_free(), 8);
  EXPECT_EQ(s.effective_doe_size(), 40);
  EXPECT_EQ(s.doh_max, 0.4);
  EXPECT_EQ(s.top_speed_min_mph, 50);
  EXPECT_EQ(s.accel_time_max_s, 45);
  EXPECT_EQ(s.grade_min_percent, 20);
  EXPECT_EQ(s.doe_size, 0);
  EXPECT_EQ(s.seed, 1u);
  EXPECT_EQ(s.lhs.iterations, 2000);
  EXPECT_EQ(s.lhs.phi_p, 50);
  EXPECT_EQ(s.optimizer, StudyOptimizer::kSlsqp);
  EXPECT_EQ(s.max_iterations, 30);
  EXPECT_EQ(s.max_evaluations, 600);
  EXPECT_EQ(s.xtol, 1e-3);
  EXPECT_EQ(s.ftol, 1e-5);
  EXPECT_EQ(s.fd_step, 0.05);
  EXPECT_TRUE(s.central_differences);
  EXPECT_EQ(s.penalty, 10);
  EXPECT_EQ(s.dp.soc_step, DpOptions{}.soc_step);
  EXPECT_EQ(s.dp.boundary, DpBoundaryMethod::kLevelSet);
}

TEST(StudySpecTest, DefaultVariablesAreFreeOverTheModelBounds) {
  const auto vars = StudySpec::DefaultVariables();
  const auto& infos = DesignVariableInfos();
  for (int i = 0; i < kNumDesignVariables; ++i) {
    SCOPED_TRACE(infos[i].name);
    EXPECT_TRUE(vars[i].free);
    EXPECT_EQ(vars[i].lower, infos[i].lower);
    EXPECT_EQ(vars[i].upper, infos[i].upper);
    EXPECT_EQ(vars[i].value, infos[i].baseline);
  }
  EXPECT_EQ(vars[Var("i0")].value, 4.769);
  EXPECT_EQ(vars[Var("bat_ah")].lower, 0.5);
  EXPECT_EQ(vars[Var("bat_ah")].upper, 3);
  EXPECT_TRUE(StudySpec{}.variables == vars);
}

TEST(StudySpecTest, NumFreeAndEffectiveDoeSize) {
  StudySpec s;
  s.variables[Var("sscale")].free = false;
  s.variables[Var("mot_spd")].free = false;
  EXPECT_EQ(s.num_free(), 6);
  EXPECT_EQ(s.effective_doe_size(), 30);
  s.doe_size = 7;
  EXPECT_EQ(s.effective_doe_size(), 7);
}

TEST(StudySpecTest, PerformanceBounds) {
  const PerformanceBounds defaults;
  const PerformanceBounds b = StudySpec{}.performance_bounds();
  EXPECT_EQ(b.doh_max, 0.4);
  EXPECT_EQ(b.top_speed_min_m_s, 22.352);  // 50 mph, exactly (0.44704 m/s per mph)
  EXPECT_EQ(b.accel_time_max_s, 45);
  EXPECT_EQ(b.grade_min, 0.2);
  EXPECT_EQ(b.accel_target_m_s, defaults.accel_target_m_s);
  EXPECT_EQ(b.grade_speed_m_s, defaults.grade_speed_m_s);
  // The default spec reproduces the model's bounds.
  EXPECT_EQ(b.doh_max, defaults.doh_max);
  EXPECT_EQ(b.top_speed_min_m_s, defaults.top_speed_min_m_s);
  EXPECT_EQ(b.accel_time_max_s, defaults.accel_time_max_s);
  EXPECT_EQ(b.grade_min, defaults.grade_min);

  StudySpec s;
  s.doh_max = 0.3;
  s.top_speed_min_mph = 60;
  s.accel_time_max_s = 30;
  s.grade_min_percent = 15;
  const PerformanceBounds c = s.performance_bounds();
  EXPECT_EQ(c.doh_max, 0.3);
  EXPECT_EQ(c.top_speed_min_m_s, 26.8224);
  EXPECT_EQ(c.accel_time_max_s, 30);
  EXPECT_EQ(c.grade_min, 0.15);
  EXPECT_EQ(c.accel_target_m_s, defaults.accel_target_m_s);  // 0-50 mph stays
  EXPECT_EQ(c.grade_speed_m_s, defaults.grade_speed_m_s);    // 6 mph stays
}

TEST(StudySpecTest, OptimizerNames) {
  EXPECT_STREQ(StudyOptimizerName(StudyOptimizer::kSlsqp), "slsqp");
  EXPECT_STREQ(StudyOptimizerName(StudyOptimizer::kCobyla), "cobyla");
  EXPECT_STREQ(StudyOptimizerName(StudyOptimizer::kBobyqa), "bobyqa");
  EXPECT_STREQ(StudyOptimizerName(StudyOptimizer::kNone), "none");
}

TEST(StudySpecTest, EqualityComparesEveryField) {
  const StudySpec base;
  EXPECT_TRUE(base == StudySpec{});
  std::vector<std::function<void(StudySpec&)>> mutations = {
      [](StudySpec& s) { s.name = "x"; },
      [](StudySpec& s) { s.cycles[0].cycle = "x"; },
      [](StudySpec& s) { s.cycles[0].weight = 2; },
      [](StudySpec& s) { s.cycles.push_back({}); },
      [](StudySpec& s) { s.variables[7].free = false; },
      [](StudySpec& s) { s.variables[7].lower = 3; },
      [](StudySpec& s) { s.variables[7].upper = 7; },
      [](StudySpec& s) { s.variables[7].value = 5; },
      [](StudySpec& s) { s.doh_max = 0.3; },
      [](StudySpec& s) { s.top_speed_min_mph = 40; },
      [](StudySpec& s) { s.accel_time_max_s = 40; },
      [](StudySpec& s) { s.grade_min_percent = 10; },
      [](StudySpec& s) { s.doe_size = 10; },
      [](StudySpec& s) { s.seed = 2; },
      [](StudySpec& s) { s.lhs.iterations = 1; },
      [](StudySpec& s) { s.lhs.phi_p = 2; },
      [](StudySpec& s) { s.optimizer = StudyOptimizer::kNone; },
      [](StudySpec& s) { s.max_iterations = 3; },
      [](StudySpec& s) { s.max_evaluations = 3; },
      [](StudySpec& s) { s.xtol = 0.5; },
      [](StudySpec& s) { s.ftol = 0.5; },
      [](StudySpec& s) { s.fd_step = 0.1; },
      [](StudySpec& s) { s.central_differences = false; },
      [](StudySpec& s) { s.penalty = 1; },
      [](StudySpec& s) { s.dp.soc_step = 0.01; },
      [](StudySpec& s) { s.dp.torque_controls = 3; },
      [](StudySpec& s) { s.dp.shift_penalty_g = 1; },
      [](StudySpec& s) { s.dp.threads = 2; },
      [](StudySpec& s) { s.dp.boundary = DpBoundaryMethod::kNaive; },
  };
  for (size_t i = 0; i < mutations.size(); ++i) {
    StudySpec s;
    mutations[i](s);
    EXPECT_FALSE(s == base) << "mutation " << i;
    EXPECT_FALSE(base == s) << "mutation " << i;
  }
}

// ---------------------------------------------------------------------------
// Validation
// ---------------------------------------------------------------------------

TEST(StudySpecValidateTest, Cycles) {
  StudySpec s;
  s.cycles.clear();
  ExpectInvalid(s, {"spec.cycles is empty"});

  s.cycles = {{"builtin", 1}, {"b.csv", 0}};
  ExpectInvalid(s, {"spec.cycles[1].weight = 0 must be finite and > 0"});
  for (double bad : {-1.0, -0.0, kNaN, kInf, -kInf}) {
    SCOPED_TRACE(bad);
    s.cycles[1].weight = bad;
    ExpectInvalid(s, {"spec.cycles[1].weight = ", "must be finite and > 0"});
  }
  s.cycles[1].weight = 1e-300;
  ExpectValid(s);
  s.cycles[1].weight = 1e300;
  ExpectValid(s);

  s.cycles[0].cycle = "";
  ExpectInvalid(s, {"spec.cycles[0].name is empty"});
}

TEST(StudySpecValidateTest, FreeVariableBounds) {
  const int a = Var("bat_ah");
  StudySpec s;
  s.variables[a].lower = 0.2;
  EXPECT_EQ(InvalidMessage(s), "spec.variables.bat_ah.lower = 0.2 is below the model bound 0.5");

  s = StudySpec{};
  s.variables[a].upper = 3.5;
  EXPECT_EQ(InvalidMessage(s), "spec.variables.bat_ah.upper = 3.5 is above the model bound 3");

  s = StudySpec{};
  s.variables[a].lower = 3.25;
  s.variables[a].upper = 3;
  ExpectInvalid(s, {"spec.variables.bat_ah.lower = 3.25", "above the model bound 3"});

  s = StudySpec{};
  s.variables[a].upper = 0.25;
  ExpectInvalid(s, {"spec.variables.bat_ah.upper = 0.25", "below the model bound 0.5"});

  s = StudySpec{};
  s.variables[a].lower = 1;
  s.variables[a].upper = 1;
  ExpectInvalid(s, {"spec.variables.bat_ah.lower = 1 must be < ", "upper = 1"});
  s.variables[a].lower = 2;
  ExpectInvalid(s, {"spec.variables.bat_ah.lower = 2 must be < ", "upper = 1"});

  // The model bounds themselves and a sliver-wide range are fine.
  s.variables[a].lower = 0.5;
  s.variables[a].upper = std::nextafter(0.5, 1.0);
  ExpectValid(s);
  s.variables[a].upper = 3;
  ExpectValid(s);

  // Another variable, named in the message.
  s = StudySpec{};
  s.variables[Var("i0")].upper = 8.5;
  ExpectInvalid(s, {"spec.variables.i0.upper = 8.5 is above the model bound 8"});
}

TEST(StudySpecValidateTest, FixedVariableValue) {
  const int v = Var("sscale");
  StudySpec s;
  s.variables[v].free = false;
  s.variables[v].value = 1.25;
  ExpectInvalid(s, {"spec.variables.sscale.value = 1.25 is above the model bound 1.2"});
  s.variables[v].value = 0.8;
  ExpectInvalid(s, {"spec.variables.sscale.value = 0.8 is below the model bound 0.9"});
  s.variables[v].value = 1.2;
  ExpectValid(s);
  s.variables[v].value = 0.9;
  ExpectValid(s);
  // A fixed variable's search bounds are unused: any finite value.
  s.variables[v].lower = 5;
  s.variables[v].upper = -5;
  ExpectValid(s);
  // A free variable's value is unused: any finite value.
  s = StudySpec{};
  s.variables[v].value = 100;
  ExpectValid(s);
}

TEST(StudySpecValidateTest, VariablesMustBeFinite) {
  for (bool free : {true, false}) {
    for (const char* field : {"lower", "upper", "value"}) {
      for (double bad : {kNaN, kInf, -kInf}) {
        SCOPED_TRACE(std::string(field) + (free ? " free " : " fixed ") + std::to_string(bad));
        StudySpec s;
        StudyVariable& var = s.variables[Var("motorp")];
        var.free = free;
        (std::string(field) == "lower" ? var.lower
         : std::string(field) == "upper" ? var.upper
                                         : var.value) = bad;
        ExpectInvalid(s, {"spec.variables.motorp." + std::string(field) + " = ",
                          "must be finite"});
      }
    }
  }
}

TEST(StudySpecValidateTest, AtLeastOneFreeVariable) {
  StudySpec s;
  for (StudyVariable& v : s.variables) v.free = false;
  ExpectInvalid(s, {"spec.variables", "no free variable"});
  s.variables[Var("i0")].free = true;
  ExpectValid(s);
  EXPECT_EQ(s.effective_doe_size(), 5);
}

TEST(StudySpecValidateTest, ConstraintBounds) {
  struct Case {
    double StudySpec::*field;
    const char* path;
    std::vector<double> good;
    std::vector<double> bad;
    const char* bound;
  };
  const std::vector<Case> cases = {
      {&StudySpec::doh_max, "doh_max", {1e-300, 0.4, 1}, {0, -0.1, 1.0000001}, "(0, 1]"},
      {&StudySpec::top_speed_min_mph, "top_speed_min_mph", {0, 50, 200},
       {-1e-9, 200.5}, "[0, 200]"},
      {&StudySpec::accel_time_max_s, "accel_time_max_s", {1e-9, 45, 1000},
       {0, -1, 1000.001}, "(0, 1000]"},
      {&StudySpec::grade_min_percent, "grade_min_percent", {-100, 0, 20, 1000},
       {-100.5, 1000.5}, "[-100, 1000]"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.path);
    for (double g : c.good) {
      StudySpec s;
      s.*c.field = g;
      ExpectValid(s);
    }
    for (double b : c.bad) {
      StudySpec s;
      s.*c.field = b;
      ExpectInvalid(s, {std::string("spec.") + c.path + " = ", c.bound});
    }
    for (double b : {kNaN, kInf, -kInf}) {
      StudySpec s;
      s.*c.field = b;
      ExpectInvalid(s, {std::string("spec.") + c.path + " = ", "must be finite"});
    }
  }
  StudySpec s;
  s.doh_max = 0;
  EXPECT_EQ(InvalidMessage(s), "spec.doh_max = 0 must be in (0, 1]");
}

TEST(StudySpecValidateTest, DoeSize) {
  for (int good : {0, 2, 40, 100000}) {
    StudySpec s;
    s.doe_size = good;
    ExpectValid(s);
  }
  for (int bad : {1, -1, -40, 100001}) {
    SCOPED_TRACE(bad);
    StudySpec s;
    s.doe_size = bad;
    ExpectInvalid(s, {"spec.doe_size = " + std::to_string(bad), "0", "[2, 100000]"});
  }
}

TEST(StudySpecValidateTest, Seed) {
  StudySpec s;
  s.seed = 0;
  ExpectValid(s);
  s.seed = kTwoPow53;
  ExpectValid(s);
  s.seed = kTwoPow53 + 1;
  ExpectInvalid(s, {"spec.seed = 9007199254740993", "2^53"});
  s.seed = std::numeric_limits<std::uint64_t>::max();
  ExpectInvalid(s, {"spec.seed = 18446744073709551615", "2^53"});
}

TEST(StudySpecValidateTest, LhsOptionsArePrefixed) {
  StudySpec s;
  s.lhs.iterations = -1;
  EXPECT_EQ(InvalidMessage(s), "spec.lhs.iterations = -1 violates 0 <= iterations <= 10000000");
  s = StudySpec{};
  s.lhs.phi_p = 0;
  EXPECT_EQ(InvalidMessage(s), "spec.lhs.phi_p = 0 violates 1 <= phi_p <= 200");
}

TEST(StudySpecValidateTest, Optimizer) {
  for (StudyOptimizer o : {StudyOptimizer::kSlsqp, StudyOptimizer::kCobyla,
                           StudyOptimizer::kBobyqa, StudyOptimizer::kNone}) {
    StudySpec s;
    s.optimizer = o;
    ExpectValid(s);
  }
  StudySpec s;
  s.optimizer = static_cast<StudyOptimizer>(7);
  ExpectInvalid(s, {"spec.optimizer = 7", "is not a StudyOptimizer value"});
}

TEST(StudySpecValidateTest, OptimizerIntegers) {
  struct Case {
    int StudySpec::*field;
    const char* path;
    std::vector<int> good;
    std::vector<int> bad;
    const char* bound;
  };
  const std::vector<Case> cases = {
      {&StudySpec::max_iterations, "max_iterations", {1, 10000}, {0, -1, 10001},
       "[1, 10000]"},
      {&StudySpec::max_evaluations, "max_evaluations", {1, 1000000}, {0, -5, 1000001},
       "[1, 1000000]"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.path);
    for (int g : c.good) {
      StudySpec s;
      s.*c.field = g;
      ExpectValid(s);
    }
    for (int b : c.bad) {
      StudySpec s;
      s.*c.field = b;
      ExpectInvalid(s, {std::string("spec.") + c.path + " = " + std::to_string(b), c.bound});
    }
  }
}

TEST(StudySpecValidateTest, OptimizerTolerancesAndPenalty) {
  struct Case {
    double StudySpec::*field;
    const char* path;
    std::vector<double> good;
    std::vector<double> bad;
    const char* bound;
  };
  const std::vector<Case> cases = {
      {&StudySpec::xtol, "xtol", {5e-324, 1e-3, 1}, {0, -1e-3, 1.5}, "(0, 1]"},
      {&StudySpec::ftol, "ftol", {0, 1e-5, 1}, {-1e-9, 1.1}, "[0, 1]"},
      {&StudySpec::fd_step, "fd_step", {1e-9, 0.02, 0.25}, {0, -0.02, 0.2500001},
       "(0, 0.25]"},
      {&StudySpec::penalty, "penalty", {0, 10, 1e6}, {-1, 1000000.1}, "[0, 1e6]"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.path);
    for (double g : c.good) {
      StudySpec s;
      s.*c.field = g;
      ExpectValid(s);
    }
    for (double b : c.bad) {
      StudySpec s;
      s.*c.field = b;
      ExpectInvalid(s, {std::string("spec.") + c.path + " = ", c.bound});
    }
    for (double b : {kNaN, kInf, -kInf}) {
      StudySpec s;
      s.*c.field = b;
      ExpectInvalid(s, {std::string("spec.") + c.path + " = ", "must be finite"});
    }
  }
}

TEST(StudySpecValidateTest, DpOptionsArePrefixed) {
  StudySpec s;
  s.dp.soc_step = 0;
  EXPECT_EQ(InvalidMessage(s), "spec.dp.soc_step = 0 violates 0 < soc_step <= 0.1");
  s = StudySpec{};
  s.dp.torque_controls = 1002;
  EXPECT_EQ(InvalidMessage(s), "spec.dp.torque_controls = 1002 violates 2 <= torque_controls <= 1001");
  s = StudySpec{};
  s.dp.min_span_cells = -1;
  EXPECT_EQ(InvalidMessage(s), "spec.dp.min_span_cells = -1 violates 0 <= min_span_cells <= 1000");
  // Not a proto field (a server setting there), named in the same style.
  s = StudySpec{};
  s.dp.threads = 0;
  EXPECT_EQ(InvalidMessage(s), "spec.dp.threads = 0 violates 1 <= threads <= 256");
  s = StudySpec{};
  s.dp.shift_penalty_g = kNaN;
  ExpectInvalid(s, {"spec.dp.shift_penalty_g = nan violates"});
}

TEST(StudySpecValidateTest, CustomSpecIsValid) { ExpectValid(CustomSpec()); }

// The messages name hevsize.v1.StudySpec's fields by their proto paths
// (tests/api/convert_test.cc resolves each against the descriptor).
TEST(StudySpecValidateTest, MessagesNameTheProtoFieldPaths) {
  StudySpec s;
  s.doe_size = 1;
  EXPECT_EQ(InvalidMessage(s), "spec.doe_size = 1 must be 0 (5 x free variables) or in [2, 100000]");
  s = StudySpec{};
  s.cycles = {{"builtin", 1}, {"b.csv", -2}};
  EXPECT_EQ(InvalidMessage(s), "spec.cycles[1].weight = -2 must be finite and > 0");
  s = StudySpec{};
  s.variables[Var("bat_ah")].lower = 3;
  s.variables[Var("bat_ah")].upper = 2;
  EXPECT_EQ(InvalidMessage(s),
            "spec.variables.bat_ah.lower = 3 must be < spec.variables.bat_ah.upper = 2 for a free variable");
  s = StudySpec{};
  s.accel_time_max_s = 0;
  EXPECT_EQ(InvalidMessage(s), "spec.accel_time_max_s = 0 must be in (0, 1000]");
  s = StudySpec{};
  s.grade_min_percent = 1001;
  EXPECT_EQ(InvalidMessage(s), "spec.grade_min_percent = 1001 must be in [-100, 1000]");
  s = StudySpec{};
  s.max_evaluations = 0;
  EXPECT_EQ(InvalidMessage(s), "spec.max_evaluations = 0 must be in [1, 1000000]");
  s = StudySpec{};
  s.cost.life_years = 0;
  EXPECT_EQ(InvalidMessage(s), "spec.cost.life_years = 0 must be in [1, 50]");
  s = StudySpec{};
  s.cost.diesel_usd_per_l = 101;
  EXPECT_EQ(InvalidMessage(s), "spec.cost.diesel_usd_per_l = 101 must be in [0, 100]");
  s = StudySpec{};
  s.pareto.points = 1;
  EXPECT_EQ(InvalidMessage(s), "spec.pareto.points = 1 must be in [2, 100]");
  s = StudySpec{};
  s.pareto.binding_tolerance = 0;
  EXPECT_EQ(InvalidMessage(s), "spec.pareto.binding_tolerance = 0 must be in (0, 1]");
  s = StudySpec{};
  s.kind = static_cast<StudyKind>(5);
  EXPECT_EQ(InvalidMessage(s), "spec.kind = 5 is not a StudyKind value (sizing, pareto)");
}

TEST(StudySpecValidateTest, ParetoOptionsKeepTheirOwnNamesAlone) {
  ParetoOptions o;
  o.max_iterations_per_point = 0;
  EXPECT_EQ(ValidateParetoOptions(o).message(), "ParetoOptions.max_iterations_per_point = 0 must be in [1, 10000]");
  EXPECT_EQ(ValidateParetoOptions(o, "x.").message(), "x.max_iterations_per_point = 0 must be in [1, 10000]");
  EXPECT_THAT(ValidateParetoOptions(ParetoOptions{}, "x."), IsOk());
}

// ---------------------------------------------------------------------------
// JSON
// ---------------------------------------------------------------------------

TEST(StudySpecJsonTest, RoundTripOfDefaults) {
  const StudySpec s;
  ExpectBitIdentical(RoundTrip(s), s);
  // And through Pretty() too.
  const StudySpec p = ParseOk(StudySpecToJson(s).Pretty());
  ExpectBitIdentical(p, s);
}

TEST(StudySpecJsonTest, RoundTripOfCustomSpecIsBitExact) {
  for (StudyOptimizer o : {StudyOptimizer::kSlsqp, StudyOptimizer::kCobyla,
                           StudyOptimizer::kBobyqa, StudyOptimizer::kNone}) {
    for (bool central : {true, false}) {
      for (DpBoundaryMethod b : {DpBoundaryMethod::kLevelSet, DpBoundaryMethod::kNaive}) {
        SCOPED_TRACE(StudyOptimizerName(o));
        StudySpec s = CustomSpec();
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
  const StudySpec back = RoundTrip(CustomSpec());
  EXPECT_TRUE(std::signbit(back.top_speed_min_mph));
  EXPECT_TRUE(std::signbit(back.variables[Var("sscale")].lower));
  EXPECT_FALSE(std::signbit(back.variables[Var("sscale")].upper));
  EXPECT_EQ(back.seed, kTwoPow53);
  EXPECT_EQ(back.ftol, 5e-324);
  EXPECT_EQ(back.cycles[0].weight, 0.1 + 0.2);
  EXPECT_EQ(back.name, CustomSpec().name);
}

TEST(StudySpecJsonTest, RoundTripOfManySeeds) {
  for (std::uint64_t seed : {std::uint64_t{0}, std::uint64_t{1}, std::uint64_t{4294967296},
                             kTwoPow53 - 1, kTwoPow53}) {
    StudySpec s;
    s.seed = seed;
    EXPECT_EQ(RoundTrip(s).seed, seed);
  }
}

TEST(StudySpecJsonTest, LayoutOfDefaults) {
  const Json j = StudySpecToJson(StudySpec{});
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
            R"({"method":"slsqp","max_iterations":30,"max_evaluations":600,"xtol":0.001,)"
            R"("ftol":1e-05,"fd_step":)" + ShortestDouble(StudySpec{}.fd_step) +
                R"(,"differences":"central","penalty":10})");
  EXPECT_EQ(j["dp"].Dump(),
            R"({"soc_step":0.0025,"torque_controls":11,"shift_penalty_g":0.5,"threads":1,)"
            R"("boundary":"level-set"})");
}

TEST(StudySpecJsonTest, PrettyTextOfDefaultsHasTheDocumentedKeys) {
  const std::string text = StudySpecToJson(StudySpec{}).Pretty();
  for (const char* part :
       {R"("name": "study")", R"("cycles": [)", R"("cycle": "builtin")", R"("weight": 1)",
        R"("variables": {)", R"("mot_tor": {)", R"("mot_spd": {)", R"("motorp": {)",
        R"("vdscale": {)", R"("sscale": {)", R"("bat_num": {)", R"("bat_ah": {)", R"("i0": {)",
        R"("free": true)", R"("lower": 0.5)", R"("upper": 3)", R"("value": 4.769)",
        R"("constraints": {)", R"("doh_max": 0.4)", R"("top_speed_min_mph": 50)",
        R"("accel_0_50mph_max_s": 45)", R"("grade_6mph_min_percent": 20)", R"("doe": {)",
        R"("size": 0)", R"("seed": 1)", R"("lhs_iterations": 2000)", R"("phi_p": 50)",
        R"("optimizer": {)", R"("method": "slsqp")", R"("max_iterations": 30)",
        R"("max_evaluations": 600)", R"("xtol": 0.001)", R"("ftol": 1e-05)",
        R"("differences": "central")", R"("penalty": 10)", R"("dp": {)", R"("soc_step": 0.0025)",
        R"("torque_controls": 11)", R"("shift_penalty_g": 0.5)", R"("threads": 1)",
        R"("boundary": "level-set")"}) {
    EXPECT_THAT(text, HasSubstr(part));
  }
  EXPECT_THAT(text, HasSubstr(R"("fd_step": )" + ShortestDouble(StudySpec{}.fd_step)));
}

TEST(StudySpecJsonTest, EmptyObjectIsTheDefaults) {
  ExpectBitIdentical(ParseOk("{}"), StudySpec{});
  ExpectBitIdentical(ParseOk(" \n{ }\n"), StudySpec{});
}

TEST(StudySpecJsonTest, PartialJsonKeepsDefaults) {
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

TEST(StudySpecJsonTest, CyclesReplaceTheDefaultListAndElementsHaveDefaults) {
  const StudySpec s = ParseOk(R"({"cycles": [{}, {"cycle": "c.csv"}, {"weight": 2.5}]})");
  ASSERT_EQ(s.cycles.size(), 3u);
  EXPECT_EQ(s.cycles[0], (StudyCycleSpec{"builtin", 1}));
  EXPECT_EQ(s.cycles[1], (StudyCycleSpec{"c.csv", 1}));
  EXPECT_EQ(s.cycles[2], (StudyCycleSpec{"builtin", 2.5}));
  ExpectJsonError(R"({"cycles": []})", {"spec.cycles is empty"});
}

TEST(StudySpecJsonTest, HeaderExampleParses) {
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

TEST(StudySpecJsonTest, UnknownKeysAtEveryLevel) {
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

TEST(StudySpecJsonTest, WrongTypes) {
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

TEST(StudySpecJsonTest, IntegersMustBeIntegral) {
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

TEST(StudySpecJsonTest, SeedRange) {
  EXPECT_EQ(ParseOk(R"({"doe": {"seed": 9007199254740992}})").seed, kTwoPow53);
  EXPECT_EQ(ParseOk(R"({"doe": {"seed": 0}})").seed, 0u);
  ExpectJsonError(R"({"doe": {"seed": 9007199254740994}})",
                  {"study.doe.seed: 9007199254740994 is outside [0, 2^53]"});
  ExpectJsonError(R"({"doe": {"seed": 1e19}})", {"study.doe.seed:", "outside [0, 2^53]"});
  ExpectJsonError(R"({"doe": {"seed": -1}})", {"study.doe.seed: -1 is outside [0, 2^53]"});
}

TEST(StudySpecJsonTest, ValuesAreValidated) {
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

TEST(StudySpecJsonTest, ParseErrorsNameTheSource) {
  ExpectJsonError(R"({"name": "x",})", {"spec.json:1:"});
  ExpectJsonError("", {"spec.json:"});
  ExpectJsonError(R"({"name": "a", "name": "b"})", {"spec.json:1:"});
}

TEST(StudySpecJsonTest, NonFiniteValuesAreWrittenAsNull) {
  // An invalid spec still serializes (no crash); the result does not parse back.
  StudySpec s;
  s.xtol = kNaN;
  s.variables[0].lower = kInf;
  const Json j = StudySpecToJson(s);
  EXPECT_TRUE(j["optimizer"]["xtol"].is_null());
  EXPECT_TRUE(j["variables"]["mot_tor"]["lower"].is_null());
  ExpectJsonError(j.Dump(), {"expected a number, got null"});
}

TEST(StudySpecTest, ObjectiveAndCostParametersAreValidated) {
  StudySpec s;
  EXPECT_EQ(s.objective, StudyObjective::kFuel);
  EXPECT_STREQ(StudyObjectiveName(StudyObjective::kFuel), "fuel");
  EXPECT_STREQ(StudyObjectiveName(StudyObjective::kTco), "tco");
  EXPECT_EQ(s.cost.battery_usd_per_kwh, 440.0);  // model spec section 11
  s.objective = StudyObjective::kTco;
  EXPECT_TRUE(ValidateStudySpec(s).ok());
  s.objective = static_cast<StudyObjective>(7);
  EXPECT_THAT(ValidateStudySpec(s).message(), HasSubstr("spec.objective = 7"));
  s.objective = StudyObjective::kFuel;
  s.cost.retail_markup = 0.5;
  EXPECT_THAT(ValidateStudySpec(s).message(),
              ::testing::Eq("spec.cost.retail_markup = 0.5 must be in [1, 3]"));
  // operator== sees the new fields.
  StudySpec a, b;
  EXPECT_TRUE(a == b);
  b.cost.diesel_usd_per_l = 1.0;
  EXPECT_FALSE(a == b);
  b = a;
  b.objective = StudyObjective::kTco;
  EXPECT_FALSE(a == b);
}

}  // namespace
}  // namespace hevsize::engine
