// Copyright 2026 The hevsize Authors.
//
// RunNlopt (engine/design/nlopt_driver.h), the one seam to NLopt: SLSQP with
// analytic gradients, COBYLA and BOBYQA on problems with known solutions,
// and the mapping of every way a run can end (stop predicate, evaluation
// budget, NaN objective, throwing callbacks, bad arguments) to an
// NloptOutcome value with no exception escaping.
#include "engine/design/nlopt_driver.h"

#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <new>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace hevsize::engine {
namespace {

using ::testing::Not;
using ::testing::IsEmpty;

// The outcomes that mean "converged" (a tolerance or the stop value met).
bool Converged(NloptOutcome o) {
  return o == NloptOutcome::kSuccess || o == NloptOutcome::kFtolReached || o == NloptOutcome::kXtolReached ||
         o == NloptOutcome::kStopValReached;
}

// min (x - 0.8)^2 + (y - 0.7)^2  s.t.  x + y <= 1,  0 <= x, y <= 1.
// The unconstrained minimum (0.8, 0.7) violates the constraint; the solution is
// its projection on x + y = 1: (0.8, 0.7) - 0.25 (1, 1) = (0.55, 0.45), f = 0.125,
// multiplier 0.5.
constexpr double kQx = 0.55, kQy = 0.45, kQf = 0.125;

double Quadratic(const std::vector<double>& x, std::vector<double>* grad) {
  const double a = x[0] - 0.8, b = x[1] - 0.7;
  if (grad != nullptr) {
    (*grad)[0] = 2 * a;
    (*grad)[1] = 2 * b;
  }
  return a * a + b * b;
}

void SumConstraint(const std::vector<double>& x, std::vector<double>* values, std::vector<double>* jac) {
  (*values)[0] = x[0] + x[1] - 1.0;
  if (jac != nullptr) {
    (*jac)[0] = 1.0;
    (*jac)[1] = 1.0;
  }
}

NloptSettings UnitBox(NloptAlgorithm a, std::vector<double> x0) {
  NloptSettings s;
  s.algorithm = a;
  s.lower.assign(x0.size(), 0.0);
  s.upper.assign(x0.size(), 1.0);
  s.x0 = std::move(x0);
  return s;
}

const std::function<bool()> kNeverStop = [] { return false; };

TEST(NloptDriverTest, SlsqpSolvesTheConstrainedQuadraticWithAnalyticGradients) {
  NloptSettings s = UnitBox(NloptAlgorithm::kSlsqp, {0.1, 0.2});
  s.xtol_abs = 1e-10;
  s.ftol_rel = 1e-14;
  s.max_evaluations = 200;
  int objective_calls = 0, gradient_calls = 0;
  const NloptObjective f = [&](const std::vector<double>& x, std::vector<double>* g) {
    ++objective_calls;
    if (g != nullptr) {
      EXPECT_EQ(g->size(), 2u);
      ++gradient_calls;
    }
    return Quadratic(x, g);
  };
  const NloptRunResult r = RunNlopt(s, 1, f, SumConstraint, kNeverStop);
  std::printf("[slsqp quadratic] %s: x = (%.9f, %.9f), f = %.12f, %d evaluations (%d with gradient)\n",
              NloptOutcomeName(r.outcome), r.x[0], r.x[1], r.f, r.evaluations, gradient_calls);
  EXPECT_TRUE(Converged(r.outcome)) << NloptOutcomeName(r.outcome) << ": " << r.message;
  ASSERT_EQ(r.x.size(), 2u);
  EXPECT_NEAR(r.x[0], kQx, 1e-4);
  EXPECT_NEAR(r.x[1], kQy, 1e-4);
  EXPECT_NEAR(r.f, kQf, 1e-6);
  EXPECT_LE(r.x[0] + r.x[1] - 1.0, 1e-6);  // constraint_tolerance
  EXPECT_EQ(r.evaluations, objective_calls);
  EXPECT_GE(gradient_calls, 1);
  EXPECT_LE(r.evaluations, 200);
  EXPECT_THAT(r.message, Not(IsEmpty()));
}

TEST(NloptDriverTest, SlsqpSolvesUnconstrainedRosenbrock) {
  // min 100 (y - x^2)^2 + (1 - x)^2 on [-2, 2]^2 from the classic (-1.2, 1): (1, 1).
  NloptSettings s;
  s.algorithm = NloptAlgorithm::kSlsqp;
  s.lower = {-2, -2};
  s.upper = {2, 2};
  s.x0 = {-1.2, 1.0};
  s.xtol_abs = 1e-10;
  s.ftol_rel = 1e-16;
  s.max_evaluations = 500;
  const NloptObjective f = [](const std::vector<double>& x, std::vector<double>* g) {
    const double a = x[1] - x[0] * x[0], b = 1 - x[0];
    if (g != nullptr) {
      (*g)[0] = -400 * a * x[0] - 2 * b;
      (*g)[1] = 200 * a;
    }
    return 100 * a * a + b * b;
  };
  const NloptRunResult r = RunNlopt(s, 0, f, nullptr, kNeverStop);
  std::printf("[slsqp rosenbrock] %s: x = (%.9f, %.9f), f = %.3g, %d evaluations\n", NloptOutcomeName(r.outcome),
              r.x[0], r.x[1], r.f, r.evaluations);
  EXPECT_TRUE(Converged(r.outcome)) << r.message;
  EXPECT_NEAR(r.x[0], 1.0, 1e-4);
  EXPECT_NEAR(r.x[1], 1.0, 2e-4);
  EXPECT_LT(r.f, 1e-8);
}

TEST(NloptDriverTest, CobylaSolvesTheConstrainedQuadraticWithoutGradients) {
  NloptSettings s = UnitBox(NloptAlgorithm::kCobyla, {0.1, 0.2});
  s.xtol_abs = 1e-9;
  s.ftol_rel = 1e-14;
  s.max_evaluations = 2000;
  s.initial_step = 0.1;
  bool saw_gradient_request = false;
  const NloptObjective f = [&](const std::vector<double>& x, std::vector<double>* g) {
    saw_gradient_request = saw_gradient_request || g != nullptr;
    return Quadratic(x, nullptr);
  };
  bool saw_jacobian_request = false;
  const NloptConstraints c = [&](const std::vector<double>& x, std::vector<double>* v, std::vector<double>* j) {
    saw_jacobian_request = saw_jacobian_request || j != nullptr;
    SumConstraint(x, v, nullptr);
  };
  const NloptRunResult r = RunNlopt(s, 1, f, c, kNeverStop);
  std::printf("[cobyla quadratic] %s: x = (%.9f, %.9f), f = %.12f, %d evaluations\n", NloptOutcomeName(r.outcome),
              r.x[0], r.x[1], r.f, r.evaluations);
  EXPECT_TRUE(Converged(r.outcome)) << r.message;
  EXPECT_FALSE(saw_gradient_request);
  EXPECT_FALSE(saw_jacobian_request);
  EXPECT_NEAR(r.x[0], kQx, 1e-4);
  EXPECT_NEAR(r.x[1], kQy, 1e-4);
  EXPECT_NEAR(r.f, kQf, 1e-5);
  EXPECT_LE(r.x[0] + r.x[1] - 1.0, 1e-6);
}

TEST(NloptDriverTest, BobyqaFindsTheMinimumAtABound) {
  // min (x - 1.3)^2 + (y - 0.4)^2 on [0, 1]^2: the minimum is on the bound x = 1,
  // at (1, 0.4), f = 0.09.
  NloptSettings s = UnitBox(NloptAlgorithm::kBobyqa, {0.3, 0.8});
  s.xtol_abs = 1e-9;
  s.ftol_rel = 1e-14;
  s.max_evaluations = 1000;
  s.initial_step = 0.1;
  const NloptObjective f = [](const std::vector<double>& x, std::vector<double>* g) {
    EXPECT_EQ(g, nullptr);
    const double a = x[0] - 1.3, b = x[1] - 0.4;
    return a * a + b * b;
  };
  bool constraints_called = false;
  const NloptConstraints c = [&](const std::vector<double>&, std::vector<double>*, std::vector<double>*) {
    constraints_called = true;
  };
  const NloptRunResult r = RunNlopt(s, 0, f, c, kNeverStop);
  std::printf("[bobyqa bound] %s: x = (%.12f, %.9f), f = %.12f, %d evaluations\n", NloptOutcomeName(r.outcome),
              r.x[0], r.x[1], r.f, r.evaluations);
  EXPECT_TRUE(Converged(r.outcome)) << r.message;
  EXPECT_FALSE(constraints_called);
  EXPECT_NEAR(r.x[0], 1.0, 1e-6);
  EXPECT_LE(r.x[0], 1.0);  // never outside the bounds
  EXPECT_NEAR(r.x[1], 0.4, 1e-4);
  EXPECT_NEAR(r.f, 0.09, 1e-6);
}

TEST(NloptDriverTest, StopPredicateEndsTheRunAsForcedStop) {
  for (NloptAlgorithm a : {NloptAlgorithm::kSlsqp, NloptAlgorithm::kCobyla, NloptAlgorithm::kBobyqa}) {
    SCOPED_TRACE(static_cast<int>(a));
    NloptSettings s = UnitBox(a, {0.1, 0.2});
    s.xtol_abs = 1e-12;
    s.ftol_rel = 0;
    s.max_evaluations = 1000;
    int calls = 0;
    const NloptObjective f = [&](const std::vector<double>& x, std::vector<double>* g) {
      ++calls;
      return Quadratic(x, g);
    };
    const int m = a == NloptAlgorithm::kBobyqa ? 0 : 1;
    NloptRunResult r;
    EXPECT_NO_THROW(r = RunNlopt(s, m, f, SumConstraint, [&] { return calls >= 3; }));
    EXPECT_EQ(r.outcome, NloptOutcome::kForcedStop) << r.message;
    EXPECT_THAT(r.message, Not(IsEmpty()));
    // The predicate is polled before every callback: the 4th objective call never runs.
    EXPECT_EQ(calls, 3);
    EXPECT_EQ(r.evaluations, 3);
    EXPECT_EQ(r.x.size(), 2u);
  }
}

TEST(NloptDriverTest, StopPredicateTrueFromTheStartCallsNothing) {
  NloptSettings s = UnitBox(NloptAlgorithm::kSlsqp, {0.1, 0.2});
  int calls = 0;
  const NloptObjective f = [&](const std::vector<double>& x, std::vector<double>* g) {
    ++calls;
    return Quadratic(x, g);
  };
  const NloptRunResult r = RunNlopt(s, 1, f, SumConstraint, [] { return true; });
  EXPECT_EQ(r.outcome, NloptOutcome::kForcedStop);
  EXPECT_EQ(calls, 0);
  EXPECT_EQ(r.evaluations, 0);
  EXPECT_EQ(r.x, s.x0);
}

TEST(NloptDriverTest, EvaluationBudgetEndsAsMaxEvalReached) {
  // Rosenbrock from (-1.2, 1) cannot converge in 7 evaluations.
  for (NloptAlgorithm a : {NloptAlgorithm::kSlsqp, NloptAlgorithm::kCobyla, NloptAlgorithm::kBobyqa}) {
    SCOPED_TRACE(static_cast<int>(a));
    NloptSettings s;
    s.algorithm = a;
    s.lower = {-2, -2};
    s.upper = {2, 2};
    s.x0 = {-1.2, 1.0};
    s.xtol_abs = 1e-12;
    s.ftol_rel = 0;
    s.max_evaluations = 7;
    int calls = 0;
    const NloptObjective f = [&](const std::vector<double>& x, std::vector<double>* g) {
      ++calls;
      const double p = x[1] - x[0] * x[0], q = 1 - x[0];
      if (g != nullptr) {
        (*g)[0] = -400 * p * x[0] - 2 * q;
        (*g)[1] = 200 * p;
      }
      return 100 * p * p + q * q;
    };
    const NloptRunResult r = RunNlopt(s, 0, f, nullptr, kNeverStop);
    EXPECT_EQ(r.outcome, NloptOutcome::kMaxEvalReached) << r.message;
    EXPECT_EQ(r.evaluations, 7);
    EXPECT_EQ(calls, 7);
    EXPECT_THAT(r.message, ::testing::HasSubstr("MAXEVAL_REACHED"));
    // The returned point is NLopt's best so far, inside the bounds.
    ASSERT_EQ(r.x.size(), 2u);
    for (int i = 0; i < 2; ++i) {
      EXPECT_GE(r.x[i], -2);
      EXPECT_LE(r.x[i], 2);
    }
    EXPECT_LE(r.f, 100 * std::pow(1.0 - 1.44, 2) + std::pow(2.2, 2));  // <= f(x0) = 24.2
  }
}

// Regression (fixed): an objective that is NaN everywhere ends as XTOL_REACHED (COBYLA,
// BOBYQA) or MAXEVAL_REACHED (SLSQP) with f = NaN; RunNlopt passes NLopt's
// result through unchanged. Expected: a failure outcome (FAILURE or
// ROUNDOFF_LIMITED), never a claim of convergence with a NaN objective.
TEST(NloptDriverTest, NanObjectiveIsAFailureOutcomeNotACrash) {
  for (NloptAlgorithm a : {NloptAlgorithm::kSlsqp, NloptAlgorithm::kCobyla, NloptAlgorithm::kBobyqa}) {
    SCOPED_TRACE(static_cast<int>(a));
    NloptSettings s = UnitBox(a, {0.1, 0.2});
    s.max_evaluations = 50;
    const NloptObjective f = [](const std::vector<double>&, std::vector<double>* g) {
      if (g != nullptr) (*g)[0] = (*g)[1] = std::numeric_limits<double>::quiet_NaN();
      return std::numeric_limits<double>::quiet_NaN();
    };
    const int m = a == NloptAlgorithm::kBobyqa ? 0 : 1;
    NloptRunResult r;
    EXPECT_NO_THROW(r = RunNlopt(s, m, f, SumConstraint, kNeverStop));
    std::printf("[nan] algorithm %d: %s (%s), %d evaluations, f = %g\n", static_cast<int>(a),
                NloptOutcomeName(r.outcome), r.message.c_str(), r.evaluations, r.f);
    EXPECT_THAT(r.outcome, ::testing::AnyOf(NloptOutcome::kFailure, NloptOutcome::kRoundoffLimited))
        << NloptOutcomeName(r.outcome) << " with f = " << r.f;
    EXPECT_LE(r.evaluations, 50);
    EXPECT_EQ(r.x.size(), 2u);
    EXPECT_THAT(r.message, Not(IsEmpty()));
  }
}

TEST(NloptDriverTest, NanAfterAGoodPointIsNotACrash) {
  // One finite value, then NaN everywhere: whatever NLopt makes of it,
  // RunNlopt returns a value within the budget and never reports a minimum
  // below the one finite value it saw.
  for (NloptAlgorithm a : {NloptAlgorithm::kSlsqp, NloptAlgorithm::kCobyla, NloptAlgorithm::kBobyqa}) {
    SCOPED_TRACE(static_cast<int>(a));
    NloptSettings s = UnitBox(a, {0.1, 0.2});
    s.max_evaluations = 50;
    int calls = 0;
    const NloptObjective f = [&](const std::vector<double>& x, std::vector<double>* g) {
      const double v = Quadratic(x, g);
      if (calls++ < 1) return v;
      if (g != nullptr) (*g)[0] = (*g)[1] = std::numeric_limits<double>::quiet_NaN();
      return std::numeric_limits<double>::quiet_NaN();
    };
    const int m = a == NloptAlgorithm::kBobyqa ? 0 : 1;
    NloptRunResult r;
    EXPECT_NO_THROW(r = RunNlopt(s, m, f, SumConstraint, kNeverStop));
    std::printf("[nan after one] algorithm %d: %s, %d evaluations, f = %g\n", static_cast<int>(a),
                NloptOutcomeName(r.outcome), r.evaluations, r.f);
    EXPECT_LE(r.evaluations, 50);
    EXPECT_EQ(r.x.size(), 2u);
    EXPECT_FALSE(std::isfinite(r.f) && r.f < Quadratic({0.1, 0.2}, nullptr)) << r.f;
  }
}

TEST(NloptDriverTest, ThrowingCallbacksBecomeOutcomes) {
  NloptSettings s = UnitBox(NloptAlgorithm::kSlsqp, {0.1, 0.2});
  {
    const NloptObjective f = [](const std::vector<double>&, std::vector<double>*) -> double {
      throw std::runtime_error("objective exploded");
    };
    NloptRunResult r;
    EXPECT_NO_THROW(r = RunNlopt(s, 1, f, SumConstraint, kNeverStop));
    EXPECT_EQ(r.outcome, NloptOutcome::kFailure) << r.message;
    EXPECT_THAT(r.message, Not(IsEmpty()));
  }
  {
    const NloptObjective f = [](const std::vector<double>&, std::vector<double>*) -> double {
      throw std::invalid_argument("bad");
    };
    NloptRunResult r;
    EXPECT_NO_THROW(r = RunNlopt(s, 1, f, SumConstraint, kNeverStop));
    EXPECT_EQ(r.outcome, NloptOutcome::kInvalidArgs) << r.message;
  }
  {
    const NloptObjective f = [](const std::vector<double>&, std::vector<double>*) -> double {
      throw std::bad_alloc();
    };
    NloptRunResult r;
    EXPECT_NO_THROW(r = RunNlopt(s, 1, f, SumConstraint, kNeverStop));
    EXPECT_EQ(r.outcome, NloptOutcome::kOutOfMemory) << r.message;
  }
  {
    const NloptConstraints c = [](const std::vector<double>&, std::vector<double>*, std::vector<double>*) {
      throw 42;  // not even a std::exception
    };
    NloptRunResult r;
    EXPECT_NO_THROW(r = RunNlopt(s, 1, Quadratic, c, kNeverStop));
    EXPECT_EQ(r.outcome, NloptOutcome::kFailure) << r.message;
  }
}

TEST(NloptDriverTest, InvalidArgumentsAreAnOutcome) {
  // x0 outside the bounds, and lower > upper: NLopt rejects them.
  NloptSettings s = UnitBox(NloptAlgorithm::kSlsqp, {0.5, 0.5});
  s.lower = {1.0, 0.0};
  s.upper = {0.0, 1.0};
  NloptRunResult r;
  EXPECT_NO_THROW(r = RunNlopt(s, 1, Quadratic, SumConstraint, kNeverStop));
  EXPECT_EQ(r.outcome, NloptOutcome::kInvalidArgs) << NloptOutcomeName(r.outcome) << ": " << r.message;
  EXPECT_THAT(r.message, Not(IsEmpty()));
}

TEST(NloptDriverTest, OutcomeNames) {
  EXPECT_STREQ(NloptOutcomeName(NloptOutcome::kSuccess), "SUCCESS");
  EXPECT_STREQ(NloptOutcomeName(NloptOutcome::kStopValReached), "STOPVAL_REACHED");
  EXPECT_STREQ(NloptOutcomeName(NloptOutcome::kFtolReached), "FTOL_REACHED");
  EXPECT_STREQ(NloptOutcomeName(NloptOutcome::kXtolReached), "XTOL_REACHED");
  EXPECT_STREQ(NloptOutcomeName(NloptOutcome::kMaxEvalReached), "MAXEVAL_REACHED");
  EXPECT_STREQ(NloptOutcomeName(NloptOutcome::kMaxTimeReached), "MAXTIME_REACHED");
  EXPECT_STREQ(NloptOutcomeName(NloptOutcome::kRoundoffLimited), "ROUNDOFF_LIMITED");
  EXPECT_STREQ(NloptOutcomeName(NloptOutcome::kForcedStop), "FORCED_STOP");
  EXPECT_STREQ(NloptOutcomeName(NloptOutcome::kInvalidArgs), "INVALID_ARGS");
  EXPECT_STREQ(NloptOutcomeName(NloptOutcome::kOutOfMemory), "OUT_OF_MEMORY");
  EXPECT_STREQ(NloptOutcomeName(NloptOutcome::kFailure), "FAILURE");
  // An out-of-range value still names something.
  EXPECT_STREQ(NloptOutcomeName(static_cast<NloptOutcome>(999)), "FAILURE");
}

TEST(NloptDriverTest, ConcurrentRunsAreIndependent) {
  // Each call owns its nlopt::opt; two runs on two threads give the results of
  // the same runs done one after the other.
  auto run = [] {
    NloptSettings s = UnitBox(NloptAlgorithm::kSlsqp, {0.1, 0.2});
    s.xtol_abs = 1e-10;
    s.ftol_rel = 1e-14;
    return RunNlopt(s, 1, Quadratic, SumConstraint, kNeverStop);
  };
  const NloptRunResult serial = run();
  NloptRunResult a, b;
  std::thread ta([&] { a = run(); });
  std::thread tb([&] { b = run(); });
  ta.join();
  tb.join();
  EXPECT_EQ(a.x, serial.x);
  EXPECT_EQ(b.x, serial.x);
  EXPECT_EQ(a.evaluations, serial.evaluations);
  EXPECT_EQ(b.outcome, serial.outcome);
}

}  // namespace
}  // namespace hevsize::engine
