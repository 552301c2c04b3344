// Copyright 2026 The hevsize Authors.
//
// StudySpec (engine/design/study_spec.h): the documented defaults and every
// validation rule at and beyond its bound (the message names the field by its
// proto path and the bound).
#include "engine/design/study_spec.h"

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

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
  EXPECT_EQ(s.max_evaluations, 2000);
  EXPECT_EQ(s.xtol, 1e-3);
  EXPECT_EQ(s.ftol, 1e-5);
  EXPECT_EQ(s.fd_step, 0.05);
  EXPECT_TRUE(s.central_differences);
  EXPECT_EQ(s.penalty, 10);
  EXPECT_EQ(s.starts, 4);
  EXPECT_EQ(s.near_optimal_percent, 0.25);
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
      [](StudySpec& s) { s.starts = 2; },
      [](StudySpec& s) { s.near_optimal_percent = 1; },
      [](StudySpec& s) { s.dp.soc_step = 0.01; },
      [](StudySpec& s) { s.dp.torque_controls = 3; },
      [](StudySpec& s) { s.dp.shift_penalty_g = 1; },
      [](StudySpec& s) { s.dp.threads = 2; },
      [](StudySpec& s) { s.dp.boundary = DpBoundaryMethod::kNaive; },
      [](StudySpec& s) { s.controller = ControllerKind::kEcms; },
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
  for (int good : {0, 2, 40, 10000}) {
    StudySpec s;
    s.doe_size = good;
    ExpectValid(s);
  }
  for (int bad : {1, -1, -40, 10001}) {
    SCOPED_TRACE(bad);
    StudySpec s;
    s.doe_size = bad;
    ExpectInvalid(s, {"spec.doe_size = " + std::to_string(bad), "0", "[2, 10000]"});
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

TEST(StudySpecValidateTest, Controller) {
  EXPECT_EQ(StudySpec{}.controller, ControllerKind::kDp);
  for (ControllerKind k : {ControllerKind::kDp, ControllerKind::kEcms, ControllerKind::kRules}) {
    StudySpec s;
    s.controller = k;
    ExpectValid(s);
  }
  StudySpec s;
  s.controller = static_cast<ControllerKind>(5);
  ExpectInvalid(s, {"spec.controller = 5", "is not one of dp, ecms, rules"});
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
      {&StudySpec::max_evaluations, "max_evaluations", {1, 100000}, {0, -5, 100001},
       "[1, 100000]"},
      {&StudySpec::starts, "starts", {1, 4, 16}, {0, -1, 17}, "[1, 16]"},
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
      {&StudySpec::near_optimal_percent, "near_optimal_percent", {0, 0.25, 100}, {-0.1, 100.5}, "[0, 100]"},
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

TEST(StudySpecValidateTest, CustomSpecIsValid) { ExpectValid(hevsize::testing::CustomStudySpec()); }

// The messages name hevsize.v1.StudySpec's fields by their proto paths
// (tests/api/convert_test.cc resolves each against the descriptor).
TEST(StudySpecValidateTest, MessagesNameTheProtoFieldPaths) {
  StudySpec s;
  s.doe_size = 1;
  EXPECT_EQ(InvalidMessage(s), "spec.doe_size = 1 must be 0 (5 x free variables) or in [2, 10000]");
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
  EXPECT_EQ(InvalidMessage(s), "spec.max_evaluations = 0 must be in [1, 100000]");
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
