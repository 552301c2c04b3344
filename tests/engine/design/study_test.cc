// Copyright 2026 The hevsize Authors.
//
// The sizing-study driver (engine/design/study.h) through its real seams:
// RunStudyWith with analytic constraint evaluators and fake BatchEvaluators
// built from lambdas, plus one short RunStudy on the real truck model.
//
// Every analytic problem is posed on the normalized free variables
// u in [0, 1]^d, u_f = (x_f - lower_f) / (upper_f - lower_f) over the spec's
// bounds (the driver's own normalization). The fake evaluator recovers u from
// the design it is handed, so the objective it returns is an exact function
// of u; the constraint evaluator puts the problem's constraint into the first
// scaled slot (the others are held at -1, always satisfied).
//
// Known optima:
//   * quadratic  30 + 10 |u - (0.8, 0.7)|^2, u0 + u1 <= 1: (0.55, 0.45), 31.25
//     (the projection of (0.8, 0.7) on u0 + u1 = 1);
//   * |u - (0.9, 0.9)|^2, u0 + u1 <= 1: (0.5, 0.5), 0.32;
//   * disk-constrained Rosenbrock (the fmincon documentation example)
//     100 (z1 - z0^2)^2 + (1 - z0)^2, z0^2 + z1^2 <= 1, z = 2u - 1:
//     z* = (0.7864, 0.6177), f* = 0.04568 in the literature; the test computes
//     it to 1e-12 by golden-section search along the circle;
//   * 8-D Rosenbrock sum_i 100 (u_i+1 - u_i^2)^2 + (1 - u_i)^2 with
//     |u|^2 <= 4 on [0, 1]^8 (the unconstrained optimum u = 1, |u|^2 = 8, is
//     cut off; the box excludes the second local minimum of the 8-D
//     Rosenbrock function near (-1, 1, ..., 1), which a local method started
//     from the best DOE point may legitimately find on [-1, 1]^8): the
//     reference is computed here by RunNlopt SLSQP with the analytic gradient
//     from several starts and verified by its KKT conditions.
#include "engine/design/study.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/common/cancellation.h"
#include "engine/control/ecms.h"
#include "engine/cycle/builtin_cycle.h"
#include "engine/cycle/drive_cycle.h"
#include "engine/design/evaluator.h"
#include "engine/design/nlopt_driver.h"
#include "engine/design/study_spec.h"
#include "engine/powertrain/design_variables.h"
#include "engine/powertrain/model_parameters.h"
#include "engine/powertrain/achievable_trace.h"
#include "engine/powertrain/powertrain.h"
#include "tests/test_support.h"

namespace hevsize::engine {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::IsEmpty;

constexpr int kMotorp = 2;  // [0.5, 1.5]
constexpr int kI0 = 7;      // [2, 8]

using U = std::vector<double>;

// ---------------------------------------------------------------------------
// Problem plumbing

// A spec with `free` variables free over their model bounds and every other
// variable fixed at its baseline; small, tight optimizer settings suited to
// smooth analytic objectives.
StudySpec SpecWithFree(const std::vector<int>& free) {
  StudySpec s;
  const auto& infos = DesignVariableInfos();
  for (int i = 0; i < kNumDesignVariables; ++i) {
    s.variables[i].free = false;
    s.variables[i].lower = infos[i].lower;
    s.variables[i].upper = infos[i].upper;
    s.variables[i].value = infos[i].baseline;
  }
  for (int i : free) s.variables[i].free = true;
  s.doe_size = 12;
  s.seed = 3;
  s.optimizer = StudyOptimizer::kSlsqp;
  s.max_iterations = 200;
  s.max_evaluations = kMaxStudyEvaluations;
  s.xtol = 1e-9;
  s.ftol = 1e-12;
  s.fd_step = 1e-6;
  s.starts = 1;  // one run from the best DOE point; the multi-start tests ask for more
  return s;
}

// The spec with the baseline out of its space (vdscale, fixed, at 1.1
// instead of its baseline 1): the baseline is then neither a start nor a
// candidate for the answer, and the optimizer starts from the best DOE point.
StudySpec WithoutBaseline(StudySpec s) {
  constexpr int kVdscale = 3;
  s.variables[kVdscale].value = 1.1;
  return s;
}

std::vector<int> FreeOf(const StudySpec& s) {
  std::vector<int> f;
  for (int i = 0; i < kNumDesignVariables; ++i) {
    if (s.variables[i].free) f.push_back(i);
  }
  return f;
}

U UOf(const StudySpec& spec, const DesignVariables& d) {
  const auto x = d.ToArray();
  U u;
  for (int i : FreeOf(spec)) {
    const StudyVariable& v = spec.variables[i];
    u.push_back((x[i] - v.lower) / (v.upper - v.lower));
  }
  return u;
}

bool BitwiseEqual(const DesignVariables& a, const DesignVariables& b) {
  const auto x = a.ToArray(), y = b.ToArray();
  return std::memcmp(x.data(), y.data(), sizeof(double) * x.size()) == 0;
}

bool BitwiseEqual(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

std::string Str(const U& u) {
  std::string s = "(";
  char buf[32];
  for (size_t i = 0; i < u.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%s%.7f", i ? ", " : "", u[i]);
    s += buf;
  }
  return s + ")";
}

struct Problem {
  StudySpec spec;
  std::function<double(const U&)> f;
  std::function<double(const U&)> c;  // scaled, <= 0 holds
};

ConstraintEvaluator MakeConstraints(const Problem& p) {
  return [spec = p.spec, c = p.c](const DesignVariables& d) {
    ConstraintEvaluation e;
    const double v = c(UOf(spec, d));
    e.scaled = {v, -1.0, -1.0, -1.0, -1.0};
    e.ok = v <= 0;
    ConstraintCheck check;
    check.name = "g";
    check.unit = "-";
    check.value = v;
    check.bound = 0;
    check.ok = e.ok;
    e.checks.push_back(check);
    if (!e.ok) e.violations = "g = " + std::to_string(v) + " violates <= 0";
    return e;
  };
}

// A fake BatchEvaluator: records every batch, returns f(u) as the objective.
// Optional hooks mark regions DP-infeasible or failed, flag cache hits and
// run code when a batch arrives (before it is answered).
struct Fake {
  explicit Fake(Problem p) : problem(std::move(p)) {}
  Problem problem;
  std::vector<std::vector<DesignVariables>> batches;
  std::function<DpOutcome::Status(const U&)> status;  // default: optimal
  std::function<bool(const U&)> cache_hit;
  std::function<void(int batch_index)> on_batch;
  double objective_error = 0;  // DpOutcome::objective_error_estimate of every optimal answer

  std::vector<DpOutcome> Evaluate(const std::vector<DesignVariables>& designs) {
    batches.push_back(designs);
    if (on_batch) on_batch(static_cast<int>(batches.size()) - 1);
    std::vector<DpOutcome> out;
    for (const DesignVariables& d : designs) {
      const U u = UOf(problem.spec, d);
      DpOutcome o;
      o.status = status ? status(u) : DpOutcome::Status::kOptimal;
      if (o.status == DpOutcome::Status::kOptimal) {
        o.objective = problem.f(u);
        o.fuel_g = 100 * o.objective;
        o.cycles.push_back({"fake", o.fuel_g, o.objective, 1.0, 0, 0.6});
        o.objective_error_estimate = objective_error;
      } else {
        o.message = o.status == DpOutcome::Status::kInfeasible ? "fake: SOC window" : "fake: crashed";
      }
      o.cache_hit = cache_hit && cache_hit(u);
      out.push_back(std::move(o));
    }
    return out;
  }
  BatchEvaluator AsEvaluator() {
    return [this](const std::vector<DesignVariables>& d) { return Evaluate(d); };
  }
  int designs_seen() const {
    int n = 0;
    for (const auto& b : batches) n += static_cast<int>(b.size());
    return n;
  }
};

StudyResult RunFake(Fake& fake, const StudyProgress& progress = nullptr, const CancellationToken* cancel = nullptr) {
  const BatchEvaluator ev = fake.AsEvaluator();
  return RunStudyWith(fake.problem.spec, MakeConstraints(fake.problem), ev, progress, cancel);
}

// 30 + 10 |u - (0.8, 0.7)|^2 with u0 + u1 <= 1 over (motorp, i0).
Problem ConstrainedQuadratic() {
  Problem p;
  p.spec = SpecWithFree({kMotorp, kI0});
  p.f = [](const U& u) { return 30 + 10 * ((u[0] - 0.8) * (u[0] - 0.8) + (u[1] - 0.7) * (u[1] - 0.7)); };
  p.c = [](const U& u) { return u[0] + u[1] - 1.0; };
  return p;
}
const U kQuadraticOptimum = {0.55, 0.45};
constexpr double kQuadraticMin = 31.25;

double Rosenbrock(const std::vector<double>& z, std::vector<double>* grad = nullptr) {
  double f = 0;
  if (grad != nullptr) grad->assign(z.size(), 0.0);
  for (size_t i = 0; i + 1 < z.size(); ++i) {
    const double a = z[i + 1] - z[i] * z[i], b = 1 - z[i];
    f += 100 * a * a + b * b;
    if (grad != nullptr) {
      (*grad)[i] += -400 * a * z[i] - 2 * b;
      (*grad)[i + 1] += 200 * a;
    }
  }
  return f;
}

std::vector<double> ZOf(const U& u) {
  std::vector<double> z(u.size());
  for (size_t i = 0; i < u.size(); ++i) z[i] = 2 * u[i] - 1;
  return z;
}

double SumSquares(const std::vector<double>& z) {
  double s = 0;
  for (double v : z) s += v * v;
  return s;
}

// The disk-constrained Rosenbrock optimum: the unconstrained minimum (1, 1)
// lies outside the disk and f has no other stationary point, so the minimum is
// on the circle; a brute-force scan of f(cos t, sin t) at 100001 angles, then
// golden-section search in the bracket of +-1e-4 rad around the best angle.
std::array<double, 3> DiskRosenbrockReference() {
  auto g = [](double t) { return Rosenbrock({std::cos(t), std::sin(t)}); };
  double best_t = 0, best = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= 100000; ++k) {  // brute force over the whole circle
    const double t = 2 * M_PI * k / 100000.0;
    if (g(t) < best) best = g(t), best_t = t;
  }
  double a = best_t - 1e-4, b = best_t + 1e-4;
  const double r = (std::sqrt(5.0) - 1) / 2;
  for (int i = 0; i < 200 && b - a > 1e-15; ++i) {
    const double c = b - r * (b - a), d = a + r * (b - a);
    if (g(c) < g(d)) b = d; else a = c;
  }
  const double t = (a + b) / 2;
  return {std::cos(t), std::sin(t), g(t)};
}

// ---------------------------------------------------------------------------
// Shared checks

// The reported optimum: the best feasible record, the baseline included
// unless the spec leaves it out of its space (WithoutBaseline).
void ExpectOptimumIsBestFeasibleRecord(const StudyResult& r, bool baseline_candidate = true) {
  ASSERT_TRUE(r.optimum.available);
  EXPECT_TRUE(r.optimum.feasible);
  int best = -1;
  for (const EvaluationRecord& e : r.evaluations) {
    if (!e.feasible || (!baseline_candidate && e.phase == StudyPhase::kBaseline)) continue;
    if (best < 0 || e.objective < r.evaluations[best].objective) best = e.index;
  }
  ASSERT_GE(best, 0);
  EXPECT_TRUE(BitwiseEqual(r.optimum.design, r.evaluations[best].design));
  EXPECT_EQ(r.optimum.objective, r.evaluations[best].objective);
  ASSERT_TRUE(r.best_doe.available);
  EXPECT_LE(r.optimum.objective, r.best_doe.objective);
}

int FinalCheckRecords(const StudyResult& r) {
  int n = 0;
  for (const EvaluationRecord& e : r.evaluations) n += e.phase == StudyPhase::kFinalCheck;
  return n;
}

void PrintSummary(const char* what, const StudyResult& r, const U& u) {
  std::printf("[%s] %s: u = %s, objective %.10g (best DOE %.10g), %zu records, %zu gradient steps, "
              "%d DP runs, %d saved, %d repeated; %s\n",
              what, StudyTerminationName(r.termination), Str(u).c_str(), r.optimum.objective, r.best_doe.objective,
              r.evaluations.size(), r.iterations.size(), r.counts.dp_runs, r.counts.dp_runs_saved, r.counts.repeated,
              r.message.c_str());
}

// ---------------------------------------------------------------------------
// Optimum of analytic problems

// A gradient whose central differences |f(x+h) - f(x-h)|/2 are
// below the evaluator's grid error estimate is flagged. On the quadratic the
// signal of motorp is 10*|(u+h-0.8)^2 - (u-h-0.8)^2|/2 = 20 h |u - 0.8|
// <= 20*1e-6*0.8 = 1.6e-5 (the test spec's h = 1e-6), so an estimate of 1
// exceeds it everywhere in [0, 1]; 0 (no estimate) never warns.
TEST(StudyGridNoiseTest, WarnsWhenTheErrorEstimateExceedsTheFiniteDifferenceSignal) {
  Fake quiet{ConstrainedQuadratic()};
  EXPECT_TRUE(RunFake(quiet).warnings.empty());
  Fake noisy{ConstrainedQuadratic()};
  noisy.objective_error = 1.0;
  std::vector<std::string> event_messages;
  const StudyResult r = RunFake(noisy, [&](const StudyEvent& e) {
    if (e.type == StudyEvent::Type::kIteration && !e.message.empty()) event_messages.push_back(e.message);
  });
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_THAT(r.warnings[0], ::testing::HasSubstr("grid error estimate exceeds the finite-difference signal"));
  EXPECT_THAT(r.warnings[0], ::testing::HasSubstr("motorp"));
  EXPECT_EQ(event_messages.size(), r.warnings.size());
  EXPECT_EQ(event_messages[0], r.warnings[0]);
}

TEST(StudyOptimumTest, SlsqpFindsTheConstrainedQuadraticOptimum) {
  Fake fake{ConstrainedQuadratic()};
  const StudyResult r = RunFake(fake);
  const U u = UOf(fake.problem.spec, r.optimum.design);
  PrintSummary("quadratic slsqp", r, u);
  EXPECT_THAT(r.termination, ::testing::AnyOf(StudyTermination::kConverged, StudyTermination::kStalled))
      << StudyTerminationName(r.termination) << ": " << r.message;
  EXPECT_EQ(r.free_variables, (std::vector<std::string>{"motorp", "i0"}));
  ExpectOptimumIsBestFeasibleRecord(r);
  // Within 1e-3 in u of the analytic optimum, feasible, and no better than the
  // constrained minimum (it is feasible).
  EXPECT_NEAR(u[0], kQuadraticOptimum[0], 1e-3);
  EXPECT_NEAR(u[1], kQuadraticOptimum[1], 1e-3);
  EXPECT_LE(u[0] + u[1], 1.0);
  EXPECT_GE(r.optimum.objective, kQuadraticMin - 1e-9);
  EXPECT_LE(r.optimum.objective, kQuadraticMin + 1e-4);
  EXPECT_LT(r.optimum.objective, r.best_doe.objective);
  ASSERT_GE(r.iterations.size(), 1u);
  // SQP starts from the best of the DOE points and the baseline (its
  // normalized coordinates map back to the same design, so the first center
  // is answered from the memo).
  ASSERT_EQ(r.starts.size(), 1u);
  const EvaluationRecord& start = r.evaluations[r.starts[0].start_record];
  EXPECT_TRUE(BitwiseEqual(r.iterations[0].design, start.design));
  EXPECT_EQ(r.iterations[0].objective, start.objective);
  EXPECT_LE(start.objective, r.best_doe.objective);
  // The fixed variables kept their values.
  const auto x = r.optimum.design.ToArray();
  for (int i = 0; i < kNumDesignVariables; ++i) {
    if (i != kMotorp && i != kI0) {
      EXPECT_EQ(x[i], DesignVariableInfos()[i].baseline) << i;
    }
  }
  // The summary carries the record's data.
  EXPECT_EQ(r.optimum.fuel_g, r.optimum.dp.fuel_g);
  EXPECT_EQ(r.optimum.dp.status, DpOutcome::Status::kOptimal);
  ASSERT_EQ(r.optimum.checks.size(), 1u);
  EXPECT_TRUE(r.optimum.checks[0].ok);
  EXPECT_TRUE(r.optimum.violations.empty());
}

TEST(StudyOptimumTest, UnconstrainedOptimumInfeasibleEndsOnTheBoundary) {
  // min |u - (0.9, 0.9)|^2 s.t. u0 + u1 <= 1: (0.5, 0.5), f = 0.32.
  Problem p;
  p.spec = WithoutBaseline(SpecWithFree({kMotorp, kI0}));  // SLSQP from the best DOE point
  p.f = [](const U& u) { return (u[0] - 0.9) * (u[0] - 0.9) + (u[1] - 0.9) * (u[1] - 0.9); };
  p.c = [](const U& u) { return u[0] + u[1] - 1.0; };
  Fake fake{p};
  const StudyResult r = RunFake(fake);
  const U u = UOf(p.spec, r.optimum.design);
  PrintSummary("boundary", r, u);
  ExpectOptimumIsBestFeasibleRecord(r, /*baseline_candidate=*/false);
  EXPECT_NEAR(u[0], 0.5, 1e-3);
  EXPECT_NEAR(u[1], 0.5, 1e-3);
  // On the boundary (within 1e-5) and feasible.
  EXPECT_LE(u[0] + u[1], 1.0);
  EXPECT_GE(u[0] + u[1], 1.0 - 1e-5);
  EXPECT_GE(r.optimum.objective, 0.32 - 1e-12);
  EXPECT_LE(r.optimum.objective, 0.32 + 1e-5);
  // The final check ran and found the optimizer's final point feasible.
  EXPECT_THAT(r.message, HasSubstr("satisfies every constraint")) << r.message;
  for (const EvaluationRecord& e : r.evaluations) {
    if (e.phase == StudyPhase::kFinalCheck) {
      EXPECT_TRUE(e.feasible) << e.violations;
      EXPECT_TRUE(e.performance_ok);
    }
  }
}

TEST(StudyOptimumTest, DiskConstrainedRosenbrock2D) {
  const auto ref = DiskRosenbrockReference();
  std::printf("[rosenbrock 2d] reference z* = (%.10f, %.10f), f* = %.12f\n", ref[0], ref[1], ref[2]);
  // The literature value (MATLAB fmincon example): (0.7864, 0.6177), 0.0457.
  ASSERT_NEAR(ref[0], 0.7864, 1e-4);
  ASSERT_NEAR(ref[1], 0.6177, 1e-4);
  ASSERT_NEAR(ref[2], 0.04567, 1e-5);

  Problem p;
  p.spec = SpecWithFree({kMotorp, kI0});
  p.spec.doe_size = 16;
  p.f = [](const U& u) { return Rosenbrock(ZOf(u)); };
  p.c = [](const U& u) { return SumSquares(ZOf(u)) - 1.0; };
  Fake fake{p};
  const StudyResult r = RunFake(fake);
  const U u = UOf(p.spec, r.optimum.design);
  const std::vector<double> z = ZOf(u);
  PrintSummary("rosenbrock 2d", r, u);
  std::printf("[rosenbrock 2d] z = (%.10f, %.10f), |z|^2 - 1 = %.3g, f - f* = %.3g\n", z[0], z[1],
              SumSquares(z) - 1, r.optimum.objective - ref[2]);
  ExpectOptimumIsBestFeasibleRecord(r);
  // Tolerance: the reported design is the best strictly feasible point
  // evaluated. With central differences of step 1e-6 (one-sided on the
  // boundary, error ~ h f'' / 2 ~ 1e-6 * 2e3 in u) SLSQP's KKT point is within
  // ~1e-6 of z*; 1e-4 in z leaves margin for the last line-search step, and
  // f - f* <= 1e-6 follows from f being quadratic around z* along the circle.
  EXPECT_NEAR(z[0], ref[0], 1e-4);
  EXPECT_NEAR(z[1], ref[1], 1e-4);
  EXPECT_LE(SumSquares(z), 1.0);
  EXPECT_GE(r.optimum.objective, ref[2] - 1e-9);  // feasible: not below the minimum
  EXPECT_LE(r.optimum.objective, ref[2] + 1e-6);
}

// Regression (fixed): SLSQP through the study does not converge on the disk-constrained
// Rosenbrock problem within 200 objective calls (76 gradient steps, NLopt
// MAXEVAL_REACHED), where plain SLSQP with the same central differences from
// the same start converges in 14 calls (10 gradients). Cause (see the
// report): at a gradient center that violates the constraint (often by
// rounding only, c ~ 1e-13 on the boundary) study.cc takes the one-sided
// difference between the center's penalized value f_ref + penalty * c and a
// DP value, (f0 - fm) / h, which is unrelated to either function (observed
// 3.3e5 where df/du is -5). Expected: the study converges (CONVERGED).
TEST(StudyOptimumTest, SlsqpThroughTheStudyConvergesLikePlainSlsqp) {
  Problem p;
  p.spec = SpecWithFree({kMotorp, kI0});
  p.spec.doe_size = 16;
  p.f = [](const U& u) { return Rosenbrock(ZOf(u)); };
  p.c = [](const U& u) { return SumSquares(ZOf(u)) - 1.0; };
  Fake fake{p};
  const StudyResult r = RunFake(fake);
  ASSERT_GE(r.iterations.size(), 1u);
  const U start = UOf(p.spec, r.iterations[0].design);

  // Plain SLSQP from the same start with the same central differences
  // (step 1e-6) of the same objective, and the constraint's exact Jacobian.
  NloptSettings s;
  s.algorithm = NloptAlgorithm::kSlsqp;
  s.lower = {0, 0};
  s.upper = {1, 1};
  s.x0 = start;
  s.xtol_abs = p.spec.xtol;
  s.ftol_rel = p.spec.ftol;
  s.max_evaluations = p.spec.max_iterations;
  int plain_gradients = 0;
  const NloptRunResult plain = RunNlopt(
      s, 1,
      [&](const std::vector<double>& u, std::vector<double>* g) {
        if (g != nullptr) {
          ++plain_gradients;
          for (int f = 0; f < 2; ++f) {
            U up = u, um = u;
            up[f] += p.spec.fd_step;
            um[f] -= p.spec.fd_step;
            (*g)[f] = (p.f(up) - p.f(um)) / (2 * p.spec.fd_step);
          }
        }
        return p.f(u);
      },
      [](const std::vector<double>& u, std::vector<double>* v, std::vector<double>* j) {
        const std::vector<double> z = ZOf(u);
        (*v)[0] = SumSquares(z) - 1.0;
        if (j != nullptr) {
          (*j)[0] = 4 * z[0];
          (*j)[1] = 4 * z[1];
        }
      },
      [] { return false; });
  const std::vector<double> zp = ZOf(plain.x);
  std::printf("[slsqp plain vs study] plain: %s, %d evaluations, %d gradients, z = (%.9f, %.9f); study: %s, "
              "%zu gradient steps, %zu records\n",
              NloptOutcomeName(plain.outcome), plain.evaluations, plain_gradients, zp[0], zp[1],
              StudyTerminationName(r.termination), r.iterations.size(), r.evaluations.size());
  ASSERT_TRUE(plain.outcome == NloptOutcome::kXtolReached || plain.outcome == NloptOutcome::kFtolReached ||
              plain.outcome == NloptOutcome::kSuccess);
  EXPECT_EQ(r.termination, StudyTermination::kConverged) << StudyTerminationName(r.termination);
}

// The 8-D reference: SLSQP with the analytic gradient on [0, 1]^8 from
// several starts; the best is checked against its KKT conditions.
std::vector<double> Rosenbrock8Reference() {
  std::vector<double> best;
  double best_f = std::numeric_limits<double>::infinity();
  for (double start : {0.0, 0.3, 0.5, 0.7}) {
    NloptSettings s;
    s.algorithm = NloptAlgorithm::kSlsqp;
    s.lower.assign(8, 0.0);
    s.upper.assign(8, 1.0);
    s.x0.assign(8, start);
    s.xtol_abs = 1e-14;
    s.ftol_rel = 1e-16;
    s.max_evaluations = 5000;
    s.constraint_tolerance = 1e-12;
    const NloptRunResult run = RunNlopt(
        s, 1, [](const std::vector<double>& z, std::vector<double>* g) { return Rosenbrock(z, g); },
        [](const std::vector<double>& z, std::vector<double>* v, std::vector<double>* j) {
          (*v)[0] = SumSquares(z) - 4.0;
          if (j != nullptr) {
            for (int i = 0; i < 8; ++i) (*j)[i] = 2 * z[i];
          }
        },
        [] { return false; });
    std::printf("[rosenbrock 8d] reference SLSQP from %.1f: %s, %d evaluations, f = %.12f\n", start,
                NloptOutcomeName(run.outcome), run.evaluations, run.f);
    const bool converged = run.outcome == NloptOutcome::kFtolReached || run.outcome == NloptOutcome::kXtolReached ||
                           run.outcome == NloptOutcome::kSuccess;
    if (converged && SumSquares(run.x) <= 4.0 + 1e-12 && run.f < best_f) {
      best_f = run.f;
      best = run.x;
    }
  }
  return best;
}

TEST(StudyOptimumTest, BallConstrainedRosenbrock8D) {
  const std::vector<double> zr = Rosenbrock8Reference();
  ASSERT_EQ(zr.size(), 8u);
  const double fr = Rosenbrock(zr);
  // KKT: grad f + lambda * 2 u = 0 with lambda > 0 and |u|^2 = 4 (no bound active).
  std::vector<double> g;
  Rosenbrock(zr, &g);
  double lambda_num = 0, lambda_den = 0;
  for (int i = 0; i < 8; ++i) lambda_num -= g[i] * 2 * zr[i], lambda_den += 4 * zr[i] * zr[i];
  const double lambda = lambda_num / lambda_den;
  double residual = 0, gnorm = 0;
  for (int i = 0; i < 8; ++i) {
    residual = std::max(residual, std::abs(g[i] + lambda * 2 * zr[i]));
    gnorm = std::max(gnorm, std::abs(g[i]));
    EXPECT_GT(zr[i], 1e-6) << i;  // interior of the box
    EXPECT_LT(zr[i], 1.0 - 1e-6) << i;
  }
  std::printf("[rosenbrock 8d] reference f* = %.12f, lambda = %.6f, KKT residual %.2e (|grad| %.2e), u* = %s\n",
              fr, lambda, residual, gnorm, Str(zr).c_str());
  ASSERT_GT(lambda, 0);
  ASSERT_LT(residual, 1e-6 * std::max(1.0, gnorm));
  ASSERT_NEAR(SumSquares(zr), 4.0, 1e-9);
  // A brute-force sanity check: no feasible point of a 20000-point random
  // sample is better.
  {
    std::uint64_t state = 12345;
    auto next = [&] {
      state = state * 6364136223846793005ULL + 1442695040888963407ULL;
      return static_cast<double>(state >> 11) / 9007199254740992.0;
    };
    for (int k = 0; k < 20000; ++k) {
      std::vector<double> z(8);
      for (double& v : z) v = next();
      if (SumSquares(z) <= 4.0) {
        EXPECT_GE(Rosenbrock(z), fr) << Str(z);
      }
    }
  }

  std::vector<int> all(kNumDesignVariables);
  for (int i = 0; i < kNumDesignVariables; ++i) all[i] = i;
  Problem p;
  p.spec = SpecWithFree(all);
  p.spec.doe_size = 40;
  p.spec.max_iterations = 400;
  p.f = [](const U& u) { return Rosenbrock(u); };
  p.c = [](const U& u) { return (SumSquares(u) - 4.0) / 4.0; };
  Fake fake{p};
  const StudyResult r = RunFake(fake);
  const U u = UOf(p.spec, r.optimum.design);
  PrintSummary("rosenbrock 8d", r, u);
  double dz = 0;
  for (int i = 0; i < 8; ++i) dz = std::max(dz, std::abs(u[i] - zr[i]));
  std::printf("[rosenbrock 8d] max |u - u*| = %.3g, f - f* = %.3g, |u|^2 - 4 = %.3g\n", dz, r.optimum.objective - fr,
              SumSquares(u) - 4);
  ExpectOptimumIsBestFeasibleRecord(r);
  // Tolerance: f within 2e-6 relative of f* and u within 2e-4 (measured:
  // 3.4e-7 and 1.0e-5). The reported design is the best strictly feasible
  // point evaluated, and the gradients near the boundary are one-sided
  // differences of step 1e-6 (error ~ h f''/2 ~ 1e-6 * 1e3); the valley of the
  // 8-D function is ill-conditioned, so a given error in f allows a larger
  // one in u along its flattest direction.
  EXPECT_LE(SumSquares(u), 4.0);
  EXPECT_GE(r.optimum.objective, fr - 1e-9);
  EXPECT_LE(r.optimum.objective, fr * (1 + 2e-6));
  EXPECT_LE(dz, 2e-4);
}

TEST(StudyOptimumTest, CobylaAndBobyqaReachTheConstrainedQuadraticOptimum) {
  for (StudyOptimizer o : {StudyOptimizer::kCobyla, StudyOptimizer::kBobyqa}) {
    SCOPED_TRACE(StudyOptimizerName(o));
    Problem p = ConstrainedQuadratic();
    // From the best DOE point: BOBYQA's penalty converges to 3e-2 in u only
    // from the baseline's start (0.515, 0.485; objective 31.274).
    p.spec = WithoutBaseline(p.spec);
    p.spec.optimizer = o;
    p.spec.max_iterations = 300;
    p.spec.fd_step = 0.05;  // the derivative-free methods' initial trust radius is max(fd_step, 0.05)
    p.spec.xtol = 1e-7;
    Fake fake{p};
    const StudyResult r = RunFake(fake);
    const U u = UOf(p.spec, r.optimum.design);
    PrintSummary(StudyOptimizerName(o), r, u);
    ExpectOptimumIsBestFeasibleRecord(r, /*baseline_candidate=*/false);
    // Derivative-free: COBYLA's linear models and BOBYQA's penalty (the
    // constraint folded into the objective with a kink at the boundary)
    // converge more loosely: 1e-2 in u, 1e-3 in the objective (the objective
    // rises by 10 * 2 * 0.25 * 1e-2 * sqrt(2) ~ 0.07 per 1e-2 along the
    // boundary normal but only quadratically along it).
    EXPECT_NEAR(u[0], kQuadraticOptimum[0], 1e-2);
    EXPECT_NEAR(u[1], kQuadraticOptimum[1], 1e-2);
    EXPECT_LE(u[0] + u[1], 1.0);
    EXPECT_LE(r.optimum.objective, kQuadraticMin + 1e-2);
    // No gradients: every derivative-free call is one optimizer step (an
    // iteration record), never a line search or a finite-difference point.
    EXPECT_FALSE(r.iterations.empty());
    for (const EvaluationRecord& e : r.evaluations) {
      EXPECT_FALSE(e.gradient_point);
      EXPECT_FALSE(e.line_search);
    }
  }
}

TEST(StudyOptimumTest, OptimizerNoneIsDoeOnly) {
  Problem p = ConstrainedQuadratic();
  p.spec = WithoutBaseline(p.spec);
  p.spec.optimizer = StudyOptimizer::kNone;
  Fake fake{p};
  const StudyResult r = RunFake(fake);
  EXPECT_EQ(r.termination, StudyTermination::kDoeOnly);
  EXPECT_THAT(r.message, Not(IsEmpty()));
  EXPECT_EQ(r.evaluations.size(), 1u + 12u);
  for (const EvaluationRecord& e : r.evaluations) {
    EXPECT_NE(e.phase, StudyPhase::kOptimizer);
    EXPECT_NE(e.phase, StudyPhase::kFinalCheck);
  }
  EXPECT_TRUE(r.iterations.empty());
  ASSERT_TRUE(r.optimum.available);
  EXPECT_TRUE(BitwiseEqual(r.optimum.design, r.best_doe.design));
  EXPECT_EQ(r.optimum.objective, r.best_doe.objective);
  ExpectOptimumIsBestFeasibleRecord(r, /*baseline_candidate=*/false);
  // Baseline + one DOE batch.
  EXPECT_EQ(fake.batches.size(), 2u);
}

TEST(StudyOptimumTest, DoeOnlyWithABetterBaselineIsNoImprovement) {
  // ConstrainedQuadratic's baseline u = (0.5, 0.4615) has 30 + 10 (0.09 +
  // 0.0570) = 31.47, better than the best of the 12 DOE points (32.06): a
  // DOE-only study ends NO_IMPROVEMENT with the baseline, naming DOE_ONLY.
  Problem p = ConstrainedQuadratic();
  p.spec.optimizer = StudyOptimizer::kNone;
  Fake fake{p};
  const StudyResult r = RunFake(fake);
  EXPECT_EQ(r.termination, StudyTermination::kNoImprovement);
  EXPECT_THAT(r.message, HasSubstr("DOE_ONLY"));
  ASSERT_TRUE(r.optimum.available);
  EXPECT_TRUE(BitwiseEqual(r.optimum.design, BaselineDesign()));
  EXPECT_NEAR(r.optimum.objective, 31.47, 0.01);
  EXPECT_GT(r.best_doe.objective, r.optimum.objective);
}

TEST(StudyOptimumTest, NoFeasibleDoePoint) {
  Problem p = ConstrainedQuadratic();
  p.c = [](const U& u) { return 0.5 + u[0] * u[1]; };  // > 0 everywhere
  Fake fake{p};
  std::vector<StudyEvent::Type> events;
  const StudyResult r = RunFake(fake, [&](const StudyEvent& e) { events.push_back(e.type); });
  EXPECT_EQ(r.termination, StudyTermination::kNoFeasiblePoint);
  EXPECT_STREQ(StudyTerminationName(r.termination), "NO_FEASIBLE_POINT");
  EXPECT_THAT(r.message, Not(IsEmpty()));
  EXPECT_FALSE(r.optimum.available);
  EXPECT_FALSE(r.best_doe.available);
  EXPECT_TRUE(r.iterations.empty());
  EXPECT_EQ(r.improvement_percent, 0);
  // Nothing reached the evaluator (the baseline is infeasible too).
  EXPECT_TRUE(fake.batches.empty());
  EXPECT_EQ(r.counts.dp_runs, 0);
  EXPECT_EQ(r.counts.dp_runs_saved, 13);
  EXPECT_EQ(r.counts.performance_infeasible, 13);
  EXPECT_EQ(r.evaluations.size(), 13u);
  EXPECT_FALSE(r.surface.has_value());
  EXPECT_THAT(r.surface_message, Not(IsEmpty()));
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.back(), StudyEvent::Type::kFinished);
  // The baseline summary exists (it was looked at) and is infeasible.
  EXPECT_TRUE(r.baseline.available);
  EXPECT_FALSE(r.baseline.feasible);
  EXPECT_THAT(r.baseline.violations, HasSubstr("violates"));
}

TEST(StudyOptimumTest, DpInfeasibleEverywhereIsNoFeasiblePoint) {
  // Every design passes the cheap checks, but the DP finds none feasible.
  Problem p = ConstrainedQuadratic();
  p.c = [](const U&) { return -1.0; };
  Fake fake{p};
  fake.status = [](const U&) { return DpOutcome::Status::kInfeasible; };
  const StudyResult r = RunFake(fake);
  EXPECT_EQ(r.termination, StudyTermination::kNoFeasiblePoint);
  EXPECT_FALSE(r.optimum.available);
  EXPECT_EQ(r.counts.dp_infeasible, 13);
  EXPECT_EQ(r.counts.dp_runs, 13);
  for (const EvaluationRecord& e : r.evaluations) {
    EXPECT_FALSE(e.feasible);
    EXPECT_THAT(e.violations, HasSubstr("DP: fake: SOC window"));
  }
}

// ---------------------------------------------------------------------------
// Feasibility first, counts, budgets

TEST(StudyCountsTest, PerformanceInfeasibleDesignsNeverReachTheEvaluator) {
  Problem p = ConstrainedQuadratic();
  p.spec.doe_size = 20;
  Fake fake{p};
  // Some DP-infeasible and failed designs and some cache hits among the feasible ones.
  fake.status = [](const U& u) {
    if (u[1] < 0.1) return DpOutcome::Status::kInfeasible;
    if (u[0] < 0.1) return DpOutcome::Status::kFailed;
    return DpOutcome::Status::kOptimal;
  };
  fake.cache_hit = [](const U& u) { return u[0] > 0.5; };
  const auto check = MakeConstraints(p);
  int infeasible_seen = 0;
  fake.on_batch = [&](int b) {
    for (const DesignVariables& d : fake.batches[b]) infeasible_seen += check(d).ok ? 0 : 1;
  };
  const StudyResult r = RunFake(fake);
  EXPECT_EQ(infeasible_seen, 0);

  int infeasible_records = 0, dp_records = 0, dp_infeasible = 0, failed = 0, cache = 0;
  for (const EvaluationRecord& e : r.evaluations) {
    EXPECT_EQ(e.dp_run, e.performance_ok) << e.index;
    EXPECT_EQ(e.performance_ok, check(e.design).ok) << e.index;
    if (!e.performance_ok) {
      ++infeasible_records;
      EXPECT_FALSE(e.feasible);
      EXPECT_THAT(e.violations, HasSubstr("violates"));
    }
    if (e.dp_run) {
      ++dp_records;
      if (e.dp.status == DpOutcome::Status::kInfeasible) {
        ++dp_infeasible;
        EXPECT_THAT(e.violations, HasSubstr("DP: "));
      }
      if (e.dp.status == DpOutcome::Status::kFailed) {
        ++failed;
        EXPECT_THAT(e.violations, HasSubstr("evaluation failed: "));
      }
      if (e.dp.cache_hit) ++cache;
      EXPECT_EQ(e.feasible, e.dp.status == DpOutcome::Status::kOptimal);
    }
  }
  std::printf("[counts] %zu records: %d performance-infeasible, %d DP runs (%d infeasible, %d failed, %d cached), "
              "%d repeated\n",
              r.evaluations.size(), infeasible_records, dp_records, dp_infeasible, failed, cache, r.counts.repeated);
  EXPECT_GT(infeasible_records, 0);  // the test exercises the rule
  EXPECT_GT(dp_infeasible + failed, 0);
  EXPECT_EQ(r.counts.dp_runs_saved, infeasible_records);
  EXPECT_EQ(r.counts.performance_infeasible, infeasible_records);
  EXPECT_EQ(r.counts.dp_runs, fake.designs_seen());
  EXPECT_EQ(r.counts.dp_runs, dp_records);
  EXPECT_EQ(r.counts.dp_infeasible, dp_infeasible);
  EXPECT_EQ(r.counts.failed, failed);
  EXPECT_EQ(r.counts.cache_hits, cache);
  EXPECT_EQ(r.counts.evaluated, static_cast<int>(r.evaluations.size()));
  // The designs the fake saw are the dp_run records, in record order.
  std::vector<DesignVariables> seen, expected;
  for (const auto& b : fake.batches) seen.insert(seen.end(), b.begin(), b.end());
  for (const EvaluationRecord& e : r.evaluations) {
    if (e.dp_run) expected.push_back(e.design);
  }
  ASSERT_EQ(seen.size(), expected.size());
  for (size_t i = 0; i < seen.size(); ++i) EXPECT_TRUE(BitwiseEqual(seen[i], expected[i])) << i;
  // No design is evaluated twice.
  std::set<std::array<double, kNumDesignVariables>> distinct;
  for (const EvaluationRecord& e : r.evaluations) distinct.insert(e.design.ToArray());
  EXPECT_EQ(distinct.size(), r.evaluations.size());
  ExpectOptimumIsBestFeasibleRecord(r);
}

TEST(StudyCountsTest, IterationLimit) {
  Problem p;
  p.spec = SpecWithFree({kMotorp, kI0});
  p.f = [](const U& u) { return Rosenbrock(ZOf(u)); };
  p.c = [](const U& u) { return SumSquares(ZOf(u)) - 1.0; };
  p.spec.max_iterations = 3;
  Fake fake{p};
  const StudyResult r = RunFake(fake);
  EXPECT_EQ(r.termination, StudyTermination::kIterationLimit) << StudyTerminationName(r.termination);
  EXPECT_LE(r.iterations.size(), 3u);
  EXPECT_GE(r.iterations.size(), 1u);
  // max_iterations counts optimizer steps (gradient evaluations); line-search
  // points between them are not steps.
  for (const EvaluationRecord& e : r.evaluations) EXPECT_LE(e.iteration, 3);
  ExpectOptimumIsBestFeasibleRecord(r);
}

// With max_evaluations = baseline + DOE + 2 gradient batches the study ends
// as EVALUATION_LIMIT with at most max_evaluations DP runs.
TEST(StudyCountsTest, EvaluationLimitCapsDpRuns) {
  Problem p = ConstrainedQuadratic();
  p.c = [](const U&) { return -1.0; };  // no constraint: every point is DP-evaluated
  Fake probe{p};
  const StudyResult free_run = RunFake(probe);
  ASSERT_GT(free_run.counts.dp_runs, 1 + 12 + 2 * 5) << "the unlimited run must need more than the budget";
  p.spec.max_evaluations = 1 + 12 + 2 * 5;
  Fake fake{p};
  const StudyResult r = RunFake(fake);
  std::printf("[budget] max_evaluations %d: %s, %d DP runs, %zu gradient steps; %s\n", p.spec.max_evaluations,
              StudyTerminationName(r.termination), r.counts.dp_runs, r.iterations.size(), r.message.c_str());
  EXPECT_EQ(r.termination, StudyTermination::kEvaluationLimit) << StudyTerminationName(r.termination);
  EXPECT_LE(r.counts.dp_runs, p.spec.max_evaluations);
  EXPECT_LE(fake.designs_seen(), p.spec.max_evaluations);
  ExpectOptimumIsBestFeasibleRecord(r);
}

TEST(StudyCountsTest, EvaluationBudgetSweep) {
  // Every budget from the DOE's size up: never more DP runs than the budget,
  // and a run that stopped short of the unlimited run's count ends as
  // EVALUATION_LIMIT.
  Problem p = ConstrainedQuadratic();
  p.c = [](const U&) { return -1.0; };
  Fake probe{p};
  const int unlimited = RunFake(probe).counts.dp_runs;
  for (int budget = 13; budget <= unlimited + 2; ++budget) {
    SCOPED_TRACE(budget);
    p.spec.max_evaluations = budget;
    Fake fake{p};
    const StudyResult r = RunFake(fake);
    EXPECT_LE(r.counts.dp_runs, budget);
    if (r.counts.dp_runs < unlimited) {
      EXPECT_EQ(r.termination, StudyTermination::kEvaluationLimit) << StudyTerminationName(r.termination);
    }
    ASSERT_TRUE(r.optimum.available);
  }
}

// ---------------------------------------------------------------------------
// Batching

TEST(StudyBatchingTest, DoeIsOneBatchAndEachGradientIsOneBatch) {
  for (bool central : {true, false}) {
    SCOPED_TRACE(central ? "central" : "forward");
    // Interior optimum (0.3, 0.4); the constraint u0 + u1 <= 1.5 removes some
    // DOE points but is far from the optimizer's path.
    Problem p;
    p.spec = SpecWithFree({kMotorp, kI0});
    p.spec.central_differences = central;
    p.spec.fd_step = 1e-4;
    p.f = [](const U& u) {
      const double a = u[0] - 0.3, b = u[1] - 0.4;
      return 20 + 2 * a * a + b * b + 0.5 * a * b;
    };
    p.c = [](const U& u) { return u[0] + u[1] - 1.5; };
    const int d = 2;
    const int grad_batch = central ? 2 * d + 1 : d + 1;
    Fake fake{p};
    struct Step {
      size_t batches_before;  // fake batches when the gradient step was announced
    };
    std::vector<Step> steps;
    const StudyResult r = RunFake(fake, [&](const StudyEvent& e) {
      if (e.type == StudyEvent::Type::kIteration) {
        steps.push_back({fake.batches.size()});
      }
    });
    ASSERT_GE(fake.batches.size(), 2u);
    // Baseline alone, then all performance-feasible DOE points in one batch.
    EXPECT_EQ(fake.batches[0].size(), 1u);
    EXPECT_TRUE(BitwiseEqual(fake.batches[0][0], BaselineDesign()));
    int doe_feasible = 0, doe_total = 0;
    for (const EvaluationRecord& e : r.evaluations) {
      if (e.phase != StudyPhase::kDoe) continue;
      ++doe_total;
      doe_feasible += e.performance_ok;
    }
    EXPECT_EQ(doe_total, 12);
    EXPECT_LT(doe_feasible, 12);  // the constraint removed some
    EXPECT_EQ(static_cast<int>(fake.batches[1].size()), doe_feasible);

    ASSERT_EQ(steps.size(), r.iterations.size());
    ASSERT_GE(steps.size(), 2u);
    std::vector<int> sizes;
    for (size_t k = 0; k < steps.size(); ++k) {
      const IterationRecord& it = r.iterations[k];
      // Was the step's center evaluated before (by a line-search call)?
      bool center_known = false;
      for (const EvaluationRecord& e : r.evaluations) {
        if (BitwiseEqual(e.design, it.design)) {
          center_known = !(e.phase == StudyPhase::kOptimizer && e.iteration == it.iteration && !e.line_search);
        }
      }
      // The step's batch is the last one before its event.
      ASSERT_GE(steps[k].batches_before, 1u);
      const auto& batch = fake.batches[steps[k].batches_before - 1];
      sizes.push_back(static_cast<int>(batch.size()));
      const U uc = UOf(p.spec, it.design);
      const bool interior = std::all_of(uc.begin(), uc.end(), [&](double v) { return v > 1e-3 && v < 1 - 1e-3; });
      if (!interior) continue;
      EXPECT_EQ(static_cast<int>(batch.size()), grad_batch - (center_known ? 1 : 0)) << "step " << k;
      if (!center_known) {
        EXPECT_TRUE(BitwiseEqual(batch[0], it.design)) << "step " << k;
      }
      // Every design of the batch is within fd_step of the center in one coordinate.
      for (size_t q = center_known ? 0 : 1; q < batch.size(); ++q) {
        const U uq = UOf(p.spec, batch[q]);
        int moved = 0;
        for (int f = 0; f < d; ++f) {
          if (std::abs(uq[f] - uc[f]) > 1e-12) {
            ++moved;
            EXPECT_NEAR(std::abs(uq[f] - uc[f]), p.spec.fd_step, 1e-10);
          }
        }
        EXPECT_EQ(moved, 1) << "step " << k << " point " << q;
      }
    }
    std::printf("[batching %s] DOE batch %zu of 12; gradient batches:", central ? "central" : "forward",
                fake.batches[1].size());
    for (int s : sizes) std::printf(" %d", s);
    std::printf("; %zu batches in all\n", fake.batches.size());
    // Every batch but those of gradient steps is a single design (line
    // search, final check).
    std::set<size_t> step_batches;
    for (const Step& s : steps) step_batches.insert(s.batches_before - 1);
    // The last batch is the near-optimal analysis's stencil (at most 2d
    // designs, those the memo does not answer).
    EXPECT_LE(fake.batches.back().size(), static_cast<size_t>(2 * d));
    for (size_t b = 2; b + 1 < fake.batches.size(); ++b) {
      if (!step_batches.count(b)) {
        EXPECT_EQ(fake.batches[b].size(), 1u) << "batch " << b;
      }
    }
    // Requests answered from the study's memo: the total count adds up.
    int requests = 1 + 12 + static_cast<int>(steps.size()) * grad_batch;
    int line_search_calls = 0;
    for (const EvaluationRecord& e : r.evaluations) line_search_calls += e.line_search;
    requests += line_search_calls + FinalCheckRecords(r);
    EXPECT_LE(static_cast<int>(r.evaluations.size()), requests);
    EXPECT_GE(r.counts.repeated, requests - static_cast<int>(r.evaluations.size()));
    const U uo = UOf(p.spec, r.optimum.design);
    EXPECT_NEAR(uo[0], 0.3, 1e-3);
    EXPECT_NEAR(uo[1], 0.4, 1e-3);
  }
}

// ---------------------------------------------------------------------------
// Determinism

void ExpectSameSequence(const StudyResult& a, const StudyResult& b) {
  ASSERT_EQ(a.evaluations.size(), b.evaluations.size());
  for (size_t i = 0; i < a.evaluations.size(); ++i) {
    const EvaluationRecord &x = a.evaluations[i], &y = b.evaluations[i];
    EXPECT_TRUE(BitwiseEqual(x.design, y.design)) << i;
    EXPECT_EQ(x.phase, y.phase) << i;
    EXPECT_EQ(x.iteration, y.iteration) << i;
    EXPECT_EQ(x.line_search, y.line_search) << i;
    EXPECT_EQ(x.gradient_point, y.gradient_point) << i;
    EXPECT_EQ(x.feasible, y.feasible) << i;
    EXPECT_TRUE(BitwiseEqual(x.objective, y.objective)) << i;
    for (int c = 0; c < kNumStudyConstraints; ++c) EXPECT_TRUE(BitwiseEqual(x.constraints[c], y.constraints[c]));
  }
  ASSERT_EQ(a.iterations.size(), b.iterations.size());
  for (size_t k = 0; k < a.iterations.size(); ++k) {
    EXPECT_TRUE(BitwiseEqual(a.iterations[k].design, b.iterations[k].design)) << k;
    EXPECT_TRUE(BitwiseEqual(a.iterations[k].objective, b.iterations[k].objective)) << k;
  }
  EXPECT_EQ(a.termination, b.termination);
  EXPECT_EQ(a.optimum.available, b.optimum.available);
  EXPECT_TRUE(BitwiseEqual(a.optimum.design, b.optimum.design));
  EXPECT_TRUE(BitwiseEqual(a.optimum.objective, b.optimum.objective));
  EXPECT_EQ(a.counts.dp_runs, b.counts.dp_runs);
  EXPECT_EQ(a.counts.repeated, b.counts.repeated);
}

TEST(StudyDeterminismTest, SameSpecSameSequence) {
  Problem p;
  p.spec = SpecWithFree({kMotorp, kI0});
  p.f = [](const U& u) { return Rosenbrock(ZOf(u)); };
  p.c = [](const U& u) { return SumSquares(ZOf(u)) - 1.0; };
  Fake a(p), b(p);
  const StudyResult ra = RunFake(a), rb = RunFake(b);
  ExpectSameSequence(ra, rb);
  ASSERT_EQ(a.batches.size(), b.batches.size());
  for (size_t i = 0; i < a.batches.size(); ++i) ASSERT_EQ(a.batches[i].size(), b.batches[i].size());
  // A different seed gives a different DOE.
  p.spec.seed = 4;
  Fake c{p};
  const StudyResult rc = RunFake(c);
  bool differs = false;
  for (size_t i = 1; i < std::min(ra.evaluations.size(), rc.evaluations.size()) && i < 13; ++i) {
    differs = differs || !BitwiseEqual(ra.evaluations[i].design, rc.evaluations[i].design);
  }
  EXPECT_TRUE(differs);
}

// The first ~300 s of the built-in cycle, ending at standstill.
DriveCycle ShortBuiltinCycle() {
  const DriveCycle full = BuiltinUrbanDeliveryCycle();
  size_t last = 0;
  while (last + 1 < full.time_s.size() && (full.time_s[last] < 300 || full.speed_mps[last] != 0.0)) ++last;
  DriveCycle c = full;
  c.name = "builtin-300";
  c.time_s.resize(last + 1);
  c.speed_mps.resize(last + 1);
  c.grade.resize(last + 1);
  EXPECT_TRUE(ValidateCycle(c).ok());
  return c;
}

// A study whose evaluator is ECMS (StudySpec::controller kEcms): 2 free
// variables, DOE 4, 2 SLSQP iterations on the short built-in cycle under the
// default profile. Its optimum's fuel is the ECMS fuel of that design: TuneEcms
// on DpCycle of the cycle (the evaluator's trace) re-run here gives the same
// corrected fuel, bit for bit, and the objective is its L/100 km (one cycle).
TEST(StudyControllerTest, EcmsStudyOptimumIsTheEcmsFuelOfItsDesign) {
  const DriveCycle cycle = ShortBuiltinCycle();
  StudySpec spec = SpecWithFree({kMotorp, kI0});
  spec.doe_size = 4;
  spec.max_iterations = 2;
  spec.starts = 1;
  spec.controller = ControllerKind::kEcms;
  ASSERT_TRUE(ValidateStudySpec(spec).ok());
  const ModelParameters params = DefaultModel();
  const BatchEvaluator ev = MakeLocalEvaluator(params, {WeightedCycle{cycle, 1.0}}, spec.dp, 2, spec.controller);
  const StudyResult r = RunStudy(spec, params, {cycle}, ev);
  ASSERT_TRUE(r.optimum.available) << r.message;
  ASSERT_TRUE(r.optimum.feasible);
  const Powertrain pt = Powertrain::Create(params, r.optimum.design).value();
  EcmsOptions o;
  o.torque_controls = spec.dp.torque_controls;
  o.shift_penalty_g = spec.dp.shift_penalty_g;
  const ControlResult tuned = TuneEcms(pt, DpCycle(pt, cycle), o);
  ASSERT_EQ(tuned.status, ControlStatus::kOk) << tuned.message;
  EXPECT_EQ(r.optimum.fuel_g, tuned.corrected_fuel_g);
  EXPECT_EQ(r.optimum.objective, tuned.l_per_100km);
  // RunEcms at the tuned s0 is the tuned run itself.
  EXPECT_EQ(RunEcms(pt, DpCycle(pt, cycle), o, tuned.s0).corrected_fuel_g, tuned.corrected_fuel_g);
  // And not the DP's fuel: the causal controller burns more than the bound
  // (by more than 0.1 %, the DP's grid error on this cycle being far smaller).
  const DpOutcome dp = EvaluateDesignDp(params, {WeightedCycle{cycle, 1.0}}, spec.dp, r.optimum.design);
  ASSERT_EQ(dp.status, DpOutcome::Status::kOptimal) << dp.message;
  EXPECT_GT(r.optimum.fuel_g, 1.001 * dp.fuel_g);
}

TEST(StudyDeterminismTest, RealTruckStudyIsIndependentOfEvaluatorThreads) {
  const DriveCycle cycle = ShortBuiltinCycle();
  StudySpec spec = SpecWithFree({kMotorp, kI0});
  spec.doe_size = 6;
  spec.max_iterations = 3;
  spec.fd_step = 0.05;
  spec.xtol = 1e-3;
  spec.ftol = 1e-5;
  const ModelParameters params = PaperModel();
  std::vector<StudyResult> results;
  for (int threads : {1, 2}) {
    const BatchEvaluator ev = MakeLocalEvaluator(params, {WeightedCycle{cycle, 1.0}}, spec.dp, threads);
    results.push_back(RunStudy(spec, params, {cycle}, ev));
    const StudyResult& r = results.back();
    std::printf("[truck, %d threads] %s, %zu records, %d DP runs (%d saved), %zu steps, optimum %s at %.6f L/100km "
                "(baseline %.6f), %.2f s\n",
                threads, StudyTerminationName(r.termination), r.evaluations.size(), r.counts.dp_runs,
                r.counts.dp_runs_saved, r.iterations.size(), FormatDesign(r.optimum.design).c_str(),
                r.optimum.objective, r.baseline.objective, r.wall_s);
  }
  ExpectSameSequence(results[0], results[1]);
  for (size_t i = 0; i < results[0].evaluations.size(); ++i) {
    const EvaluationRecord &x = results[0].evaluations[i], &y = results[1].evaluations[i];
    EXPECT_TRUE(BitwiseEqual(x.dp.fuel_g, y.dp.fuel_g)) << i;
    EXPECT_EQ(x.violations, y.violations) << i;
  }
  const StudyResult& r = results[0];
  EXPECT_TRUE(r.baseline.available);
  EXPECT_EQ(r.evaluations[0].phase, StudyPhase::kBaseline);
  ASSERT_TRUE(r.optimum.available);
  EXPECT_TRUE(r.optimum.feasible);
  EXPECT_GT(r.optimum.objective, 0);
  EXPECT_LE(r.iterations.size(), 3u);
  if (r.baseline.feasible) {
    EXPECT_NEAR(r.improvement_percent,
                100 * (r.baseline.objective - r.optimum.objective) / r.baseline.objective, 1e-12);
  }
  // Each record's constraints are the real truck's checks.
  for (const EvaluationRecord& e : r.evaluations) {
    EXPECT_EQ(e.checks.size(), 5u) << e.index;
    EXPECT_EQ(e.dp_run, e.performance_ok) << e.index;
  }
}

// ---------------------------------------------------------------------------
// Cancellation

TEST(StudyCancellationTest, CancelAfterTheFirstDoeEvaluation) {
  Fake fake{ConstrainedQuadratic()};
  CancellationToken token;
  size_t batches_at_cancel = 0;
  std::vector<StudyEvent::Type> types;
  const StudyResult r = RunFake(
      fake,
      [&](const StudyEvent& e) {
        types.push_back(e.type);
        if (e.type == StudyEvent::Type::kEvaluation && e.phase == StudyPhase::kDoe && !token.cancelled()) {
          token.Cancel();
          batches_at_cancel = fake.batches.size();
        }
      },
      &token);
  EXPECT_EQ(r.termination, StudyTermination::kCancelled);
  EXPECT_THAT(r.message, HasSubstr("cancelled"));
  ASSERT_TRUE(token.cancelled());
  EXPECT_LE(fake.batches.size() - batches_at_cancel, 1u);
  // The DOE batch had been answered: its best point is reported.
  ASSERT_TRUE(r.optimum.available);
  EXPECT_TRUE(r.optimum.feasible);
  ExpectOptimumIsBestFeasibleRecord(r);
  for (const EvaluationRecord& e : r.evaluations) EXPECT_NE(e.phase, StudyPhase::kOptimizer);
  ASSERT_FALSE(types.empty());
  EXPECT_EQ(types.back(), StudyEvent::Type::kFinished);
  EXPECT_EQ(std::count(types.begin(), types.end(), StudyEvent::Type::kFinished), 1);
}

TEST(StudyCancellationTest, CancelFromTheEvaluatorDuringTheOptimizer) {
  for (int cancel_batch : {1, 3, 5}) {
    SCOPED_TRACE(cancel_batch);
    Fake fake{ConstrainedQuadratic()};
    CancellationToken token;
    fake.on_batch = [&](int b) {
      if (b == cancel_batch) token.Cancel();
    };
    std::vector<StudyPhase> phases;
    const StudyResult r = RunFake(
        fake,
        [&](const StudyEvent& e) {
          if (e.type == StudyEvent::Type::kPhase) phases.push_back(e.phase);
        },
        &token);
    EXPECT_EQ(r.termination, StudyTermination::kCancelled) << StudyTerminationName(r.termination);
    EXPECT_THAT(r.message, HasSubstr("cancelled"));
    // The batch during which the token fired is the last one.
    EXPECT_EQ(fake.batches.size(), static_cast<size_t>(cancel_batch) + 1);
    ASSERT_TRUE(r.optimum.available);
    ExpectOptimumIsBestFeasibleRecord(r);
    EXPECT_EQ(std::count(phases.begin(), phases.end(), StudyPhase::kFinalCheck), 0);
    EXPECT_EQ(FinalCheckRecords(r), 0);
  }
}

TEST(StudyCancellationTest, CancelledBeforeTheStart) {
  Fake fake{ConstrainedQuadratic()};
  CancellationToken token;
  token.Cancel();
  const StudyResult r = RunFake(fake, nullptr, &token);
  EXPECT_EQ(r.termination, StudyTermination::kCancelled);
  EXPECT_LE(fake.batches.size(), 1u);  // at most the baseline
  // Nothing but the baseline: it is the best design so far.
  ASSERT_TRUE(r.optimum.available);
  EXPECT_TRUE(BitwiseEqual(r.optimum.design, BaselineDesign()));
}

// ---------------------------------------------------------------------------
// Multi-start and the near-optimal set

double RmsDistance(const U& a, const U& b) {
  double sq = 0;
  for (size_t f = 0; f < a.size(); ++f) sq += (a[f] - b[f]) * (a[f] - b[f]);
  return std::sqrt(sq / static_cast<double>(a.size()));
}

// Two wells over (motorp, i0): A at (0.2, 0.25) with minimum 10, B at
// (0.8, 0.75) with minimum 9.5; no binding constraint.
Problem TwoWells() {
  Problem p;
  p.spec = SpecWithFree({kMotorp, kI0});
  p.f = [](const U& u) {
    const double a = (u[0] - 0.2) * (u[0] - 0.2) + (u[1] - 0.25) * (u[1] - 0.25);
    const double b = (u[0] - 0.8) * (u[0] - 0.8) + (u[1] - 0.75) * (u[1] - 0.75);
    return std::min(10 + 20 * a, 9.5 + 20 * b);
  };
  p.c = [](const U& u) { return u[0] + u[1] - 10; };  // always holds
  return p;
}

TEST(StudyMultiStartTest, FourStartsEndInTheirOwnWellsAndTheAnswerIsTheDeepest) {
  Problem p = TwoWells();
  p.spec.starts = 4;
  Fake fake{p};
  const StudyResult r = RunFake(fake);
  ASSERT_GE(r.starts.size(), 2u);
  ASSERT_LE(r.starts.size(), 4u);
  // The starts are feasible designs of the DOE (or the baseline), by
  // increasing objective, pairwise at least 0.1 apart (RMS, normalized).
  for (size_t k = 0; k < r.starts.size(); ++k) {
    const StudyStart& st = r.starts[k];
    EXPECT_EQ(st.start, static_cast<int>(k) + 1);
    const EvaluationRecord& from = r.evaluations[st.start_record];
    EXPECT_TRUE(from.feasible);
    EXPECT_TRUE(from.phase == StudyPhase::kDoe || from.phase == StudyPhase::kBaseline);
    if (k > 0) EXPECT_GE(from.minimized, r.evaluations[r.starts[k - 1].start_record].minimized);
    for (size_t j = 0; j < k; ++j) {
      EXPECT_GE(RmsDistance(UOf(p.spec, from.design), UOf(p.spec, r.starts[j].start_design)), 0.1);
    }
    // Its end is its best feasible record, no worse than where it started.
    ASSERT_TRUE(st.end.available);
    EXPECT_LE(st.end.minimized, from.minimized);
    const EvaluationRecord& end = r.evaluations[st.end_record];
    EXPECT_TRUE(end.start == st.start || st.end_record == st.start_record);
    EXPECT_GT(st.iterations, 0);
    EXPECT_GT(st.evaluations, 0);
    std::printf("[multi-start] start %d from %s (%.6f) -> %s (%.6f), %s, %d steps\n", st.start,
                Str(UOf(p.spec, from.design)).c_str(), from.minimized, Str(UOf(p.spec, end.design)).c_str(),
                st.end.minimized, StudyTerminationName(st.termination), st.iterations);
  }
  // The answer is the deepest well's minimum (9.5 at (0.8, 0.75)), and the
  // one start that reached it is marked; the study ends as that start did.
  EXPECT_NEAR(r.optimum.objective, 9.5, 1e-6);
  const U u = UOf(p.spec, r.optimum.design);
  EXPECT_NEAR(u[0], 0.8, 1e-3);
  EXPECT_NEAR(u[1], 0.75, 1e-3);
  int best = 0;
  for (const StudyStart& st : r.starts) {
    if (!st.best) continue;
    ++best;
    EXPECT_TRUE(BitwiseEqual(st.end.design, r.optimum.design));
    EXPECT_EQ(r.termination, st.termination);
  }
  EXPECT_EQ(best, 1);
  // Iterations and optimizer records name their start.
  for (const IterationRecord& it : r.iterations) {
    EXPECT_GE(it.start, 1);
    EXPECT_LE(it.start, static_cast<int>(r.starts.size()));
  }
  for (const EvaluationRecord& e : r.evaluations) {
    if (e.phase == StudyPhase::kOptimizer) EXPECT_GE(e.start, 1);
    if (e.phase == StudyPhase::kDoe || e.phase == StudyPhase::kBaseline) EXPECT_EQ(e.start, 0);
  }
  // The starts' gradients travel in one evaluator batch: the first optimizer
  // batch holds the stencils of every start (2d = 4 points each, their
  // centres answered from the memo).
  ASSERT_GE(fake.batches.size(), 3u);
  EXPECT_EQ(fake.batches[2].size(), 4 * r.starts.size());
}

TEST(StudyMultiStartTest, MoreStartsAreNeverWorseAndTheFirstStartRunsAsASingleRun) {
  // Without a binding constraint no penalty reference enters, so the first
  // start's run is the single run's, step for step: the multi-start optimum
  // is at most the single start's.
  Problem p = TwoWells();
  Fake one{p};
  const StudyResult r1 = RunFake(one);
  p.spec.starts = 4;
  Fake four{p};
  const StudyResult r4 = RunFake(four);
  ASSERT_EQ(r1.starts.size(), 1u);
  ASSERT_GE(r4.starts.size(), 2u);
  // From the best DOE point, (0.208, 0.208), the single run ends in the
  // shallower well A (10); the other starts find B (9.5).
  EXPECT_NEAR(r1.optimum.minimized, 10.0, 1e-6);
  EXPECT_NEAR(r4.optimum.minimized, 9.5, 1e-6);
  EXPECT_LE(r4.optimum.minimized, r1.optimum.minimized);
  EXPECT_TRUE(BitwiseEqual(r4.starts[0].end.design, r1.starts[0].end.design));
  EXPECT_EQ(r4.starts[0].iterations, r1.starts[0].iterations);
}

TEST(StudyMultiStartTest, MultiStartIsDeterministic) {
  Problem p = TwoWells();
  p.spec.starts = 4;
  Fake a{p}, b{p};
  const StudyResult ra = RunFake(a), rb = RunFake(b);
  ExpectSameSequence(ra, rb);
  ASSERT_EQ(ra.starts.size(), rb.starts.size());
  for (size_t k = 0; k < ra.starts.size(); ++k) EXPECT_EQ(ra.starts[k].end_record, rb.starts[k].end_record);
}

TEST(StudyMultiStartTest, FewerFarApartCandidatesThanStartsIsAWarning) {
  // 2 DOE points (and the baseline) cannot give 16 starts.
  Problem p = TwoWells();
  p.spec.doe_size = 2;
  p.spec.starts = 16;
  Fake fake{p};
  const StudyResult r = RunFake(fake);
  EXPECT_LE(r.starts.size(), 3u);
  EXPECT_THAT(r.warnings, ::testing::Contains(HasSubstr("of the 16 starts asked for")));
}

TEST(StudyMultiStartTest, SmallStudyOnTwoRealCyclesAnswersTheBaselineOrBetter) {
  // A small study on real routes (UDDSHDV and the HHDDT transient mode, 669 s,
  // profile hevsize-2026, doeSize 8, maxIterations 3, seed 1, one start):
  // before the baseline was a candidate such a study answered a design worse
  // than the baseline (20.060 against 19.799 L/100 km). The answer is now the
  // baseline or better, and a study that finds nothing better ends
  // NO_IMPROVEMENT with the baseline.
  HEVSIZE_REQUIRE_SHARED_FILE(udds, "cycles/uddshdv.csv");
  HEVSIZE_REQUIRE_SHARED_FILE(hhddt, "cycles/hhddt_transient.csv");
  const auto a = ReadCycleCsv(udds), b = ReadCycleCsv(hhddt);
  ASSERT_TRUE(a.ok() && b.ok());
  StudySpec spec;
  spec.cycles = {{"uddshdv", 1.0}, {"hhddt_transient", 1.0}};
  spec.doe_size = 8;
  spec.max_iterations = 3;
  spec.seed = 1;
  spec.starts = 1;
  const ModelParameters params = DefaultModel();
  const BatchEvaluator ev = MakeLocalEvaluator(params, {{*a, 1.0}, {*b, 1.0}}, spec.dp, 2);
  const StudyResult r = RunStudy(spec, params, {*a, *b}, ev);
  std::printf("[small study] %s (%s): baseline %.4f, best DOE %.4f, optimum %.4f L/100 km\n",
              StudyTerminationName(r.termination), r.message.c_str(), r.baseline.objective, r.best_doe.objective,
              r.optimum.objective);
  ASSERT_TRUE(r.baseline.feasible);
  ASSERT_TRUE(r.optimum.available);
  EXPECT_LE(r.optimum.minimized, r.baseline.minimized);
  EXPECT_GE(r.improvement_percent, 0.0);
  if (BitwiseEqual(r.optimum.design, BaselineDesign())) {
    EXPECT_EQ(r.termination, StudyTermination::kNoImprovement);
  } else {
    EXPECT_NE(r.termination, StudyTermination::kNoImprovement);
  }
}

TEST(StudyNearOptimalTest, RangesZeroSensitivityAndTheCheapestMember) {
  // f = 30 + 10 (u0 - 0.5)^2 over (motorp, i0): i0 has no effect. With no
  // grid error the band is 0.25 % of 30 = 0.075, so the members are the
  // feasible designs with |u0 - 0.5| <= sqrt(0.0075) = 0.0866 (motorp within
  // 0.0866 of 1.0: [0.913, 1.087]) and any i0.
  Problem p;
  p.spec = SpecWithFree({kMotorp, kI0});
  p.spec.fd_step = 0.05;
  p.spec.doe_size = 40;
  p.f = [](const U& u) { return 30 + 10 * (u[0] - 0.5) * (u[0] - 0.5); };
  p.c = [](const U& u) { return u[0] + u[1] - 10; };
  Fake fake{p};
  const StudyResult r = RunFake(fake);
  const NearOptimalSet& n = r.near_optimal;
  ASSERT_TRUE(n.available);
  EXPECT_EQ(n.delta_percent, 0.25);
  EXPECT_EQ(n.grid_error, 0.0);
  EXPECT_NEAR(n.tolerance, 0.0025 * r.optimum.minimized, 1e-12);
  EXPECT_NEAR(n.threshold, r.optimum.minimized + n.tolerance, 1e-12);
  // Exactly the feasible records within the band, by increasing objective.
  std::vector<int> expected;
  for (const EvaluationRecord& e : r.evaluations) {
    if (e.feasible && e.minimized <= n.threshold) expected.push_back(e.index);
  }
  std::vector<int> members = n.members;
  std::sort(members.begin(), members.end());
  EXPECT_EQ(members, expected);
  for (size_t k = 1; k < n.members.size(); ++k) {
    EXPECT_LE(r.evaluations[n.members[k - 1]].minimized, r.evaluations[n.members[k]].minimized);
  }
  ASSERT_EQ(n.variables.size(), 2u);
  const NearOptimalVariable &motorp = n.variables[0], &i0 = n.variables[1];
  EXPECT_EQ(motorp.name, "motorp");
  EXPECT_EQ(i0.name, "i0");
  // motorp within [0.913, 1.087] on the set; i0 spread over much of [2, 8].
  EXPECT_GE(motorp.lower, 1.0 - 0.0867);
  EXPECT_LE(motorp.upper, 1.0 + 0.0867);
  EXPECT_GT(i0.upper - i0.lower, 3.0);
  EXPECT_EQ(i0.bound_lower, 2.0);
  EXPECT_EQ(i0.bound_upper, 8.0);
  // Sensitivities at the optimum: one step h = 0.05 of motorp changes f by
  // 10 (0.05 + |u0 - 0.5|)^2 >= 0.025; i0 changes nothing.
  EXPECT_TRUE(motorp.sensitivity_known);
  EXPECT_GE(motorp.sensitivity, 0.025 - 1e-9);
  EXPECT_FALSE(motorp.zero_sensitivity);
  EXPECT_TRUE(i0.sensitivity_known);
  EXPECT_EQ(i0.sensitivity, 0.0);
  EXPECT_TRUE(i0.zero_sensitivity);
  // The recommended design is the member with the least retail cost.
  double cheapest = std::numeric_limits<double>::infinity();
  for (int m : n.members) cheapest = std::min(cheapest, r.evaluations[m].cost.retail_usd);
  ASSERT_GE(n.recommended_record, 0);
  EXPECT_EQ(r.evaluations[n.recommended_record].cost.retail_usd, cheapest);
  EXPECT_TRUE(n.recommended.available);
  EXPECT_EQ(n.recommended.cost.retail_usd, cheapest);
  EXPECT_EQ(motorp.recommended, r.evaluations[n.recommended_record].design.ToArray()[kMotorp]);
}

TEST(StudyNearOptimalTest, TheBandIsTheGridErrorWhenThatIsLarger) {
  // A grid error estimate of 0.5 L/100 km is more than 0.25 % of ~30.
  Problem p = ConstrainedQuadratic();
  Fake fake{p};
  fake.objective_error = 0.5;
  const StudyResult r = RunFake(fake);
  ASSERT_TRUE(r.near_optimal.available);
  EXPECT_EQ(r.near_optimal.grid_error, 0.5);
  EXPECT_EQ(r.near_optimal.tolerance, 0.5);
}

// ---------------------------------------------------------------------------
// Events

TEST(StudyEventsTest, PhasesEvaluationsIterationsAndOneFinishedLast) {
  Fake fake{ConstrainedQuadratic()};
  struct Seen {
    StudyEvent::Type type;
    StudyPhase phase;
    int iteration;
    int done, planned;
    bool has_best;
    double best;
    int index = -1;
    StudyPhase record_phase = StudyPhase::kBaseline;
    std::string message;
  };
  std::vector<Seen> seen;
  const StudyResult r = RunFake(fake, [&](const StudyEvent& e) {
    Seen s{e.type, e.phase, e.iteration, e.evaluations_done, e.evaluations_planned, e.has_best, e.best_objective,
           -1, StudyPhase::kBaseline, e.message};
    if (e.type == StudyEvent::Type::kEvaluation) {
      EXPECT_NE(e.evaluation, nullptr);
      if (e.evaluation != nullptr) {
        s.index = e.evaluation->index;
        s.record_phase = e.evaluation->phase;
      }
    } else {
      EXPECT_EQ(e.evaluation, nullptr);
    }
    seen.push_back(s);
  });
  ASSERT_FALSE(seen.empty());
  // Phases in order: baseline, doe, optimizer, final-check.
  std::vector<StudyPhase> phases;
  for (const Seen& s : seen) {
    if (s.type == StudyEvent::Type::kPhase) phases.push_back(s.phase);
  }
  EXPECT_EQ(phases, (std::vector<StudyPhase>{StudyPhase::kBaseline, StudyPhase::kDoe, StudyPhase::kOptimizer,
                                             StudyPhase::kFinalCheck}));
  EXPECT_EQ(seen.front().type, StudyEvent::Type::kPhase);
  EXPECT_EQ(seen.front().phase, StudyPhase::kBaseline);
  // One kEvaluation per record, in order, during the record's phase.
  int next = 0;
  for (const Seen& s : seen) {
    if (s.type != StudyEvent::Type::kEvaluation) continue;
    EXPECT_EQ(s.index, next) << "evaluation events must follow the records";
    EXPECT_EQ(s.record_phase, r.evaluations[s.index].phase);
    EXPECT_EQ(s.phase, s.record_phase);
    EXPECT_GT(s.done, s.index);
    ++next;
  }
  EXPECT_EQ(next, static_cast<int>(r.evaluations.size()));
  // One kIteration per gradient step, in order.
  std::vector<int> its;
  for (const Seen& s : seen) {
    if (s.type == StudyEvent::Type::kIteration) {
      its.push_back(s.iteration);
      EXPECT_EQ(s.phase, StudyPhase::kOptimizer);
    }
  }
  ASSERT_EQ(its.size(), r.iterations.size());
  for (size_t k = 0; k < its.size(); ++k) {
    EXPECT_EQ(its[k], r.iterations[k].iteration);
    EXPECT_EQ(r.iterations[k].iteration, static_cast<int>(k) + 1);
  }
  EXPECT_GE(its.size(), 1u);
  // Exactly one kFinished, last, with the final counts.
  EXPECT_EQ(std::count_if(seen.begin(), seen.end(),
                          [](const Seen& s) { return s.type == StudyEvent::Type::kFinished; }),
            1);
  EXPECT_EQ(seen.back().type, StudyEvent::Type::kFinished);
  EXPECT_EQ(seen.back().done, static_cast<int>(r.evaluations.size()));
  EXPECT_EQ(seen.back().planned, seen.back().done);  // the plan was an upper bound until now
  EXPECT_EQ(seen.back().message, StudyTerminationName(r.termination));
  EXPECT_TRUE(seen.back().has_best);
  EXPECT_EQ(seen.back().best, r.optimum.objective);
  // The best objective never rises; done never exceeds planned.
  double best = std::numeric_limits<double>::infinity();
  for (const Seen& s : seen) {
    if (s.has_best) {
      EXPECT_LE(s.best, best);
      best = s.best;
    }
    if (s.type != StudyEvent::Type::kFinished) {
      EXPECT_LE(s.done, s.planned) << StudyPhaseName(s.phase);
    }
  }
}

TEST(StudyEventsTest, Names) {
  EXPECT_STREQ(StudyPhaseName(StudyPhase::kBaseline), "baseline");
  EXPECT_STREQ(StudyPhaseName(StudyPhase::kDoe), "doe");
  EXPECT_STREQ(StudyPhaseName(StudyPhase::kOptimizer), "optimizer");
  EXPECT_STREQ(StudyPhaseName(StudyPhase::kFinalCheck), "final-check");
  EXPECT_STREQ(StudyTerminationName(StudyTermination::kConverged), "CONVERGED");
  EXPECT_STREQ(StudyTerminationName(StudyTermination::kStalled), "STALLED");
  EXPECT_STREQ(StudyTerminationName(StudyTermination::kIterationLimit), "ITERATION_LIMIT");
  EXPECT_STREQ(StudyTerminationName(StudyTermination::kEvaluationLimit), "EVALUATION_LIMIT");
  EXPECT_STREQ(StudyTerminationName(StudyTermination::kDoeOnly), "DOE_ONLY");
  EXPECT_STREQ(StudyTerminationName(StudyTermination::kNoFeasiblePoint), "NO_FEASIBLE_POINT");
  EXPECT_STREQ(StudyTerminationName(StudyTermination::kCancelled), "CANCELLED");
  EXPECT_STREQ(StudyTerminationName(StudyTermination::kOptimizerFailed), "OPTIMIZER_FAILED");
}

// ---------------------------------------------------------------------------
// Analyses: response surface, baseline

TEST(StudyAnalysisTest, ResponseSurfaceOfAQuadraticIsExact) {
  // f = 30 + 10 ((u0 - 0.8)^2 + (u1 - 0.7)^2) with u = (z + 1)/2 is
  // 31.3 - 3 z0 - 2 z1 + 2.5 z0^2 + 2.5 z1^2 + 0 z0 z1.
  Problem p = ConstrainedQuadratic();
  p.spec.optimizer = StudyOptimizer::kNone;
  Fake fake{p};
  const StudyResult r = RunFake(fake);
  ASSERT_TRUE(r.surface.has_value()) << r.surface_message;
  const ResponseSurface& s = *r.surface;
  int feasible_doe = 0;
  for (const EvaluationRecord& e : r.evaluations) feasible_doe += e.feasible && e.phase == StudyPhase::kDoe;
  EXPECT_EQ(s.points, feasible_doe);
  EXPECT_EQ(s.dimension, 2);
  EXPECT_EQ(s.variable_names, (std::vector<std::string>{"motorp", "i0"}));
  EXPECT_EQ(s.model, ResponseSurface::Model::kFullQuadratic);
  EXPECT_NEAR(s.r_squared, 1.0, 1e-12);
  std::map<std::string, double> b;
  for (const ResponseTerm& t : s.terms) b[t.name] = t.coefficient;
  EXPECT_NEAR(b["1"], 31.3, 1e-9);
  EXPECT_NEAR(b["motorp"], -3.0, 1e-9);
  EXPECT_NEAR(b["i0"], -2.0, 1e-9);
  EXPECT_NEAR(b["motorp^2"], 2.5, 1e-9);
  EXPECT_NEAR(b["i0^2"], 2.5, 1e-9);
  EXPECT_NEAR(b["motorp*i0"], 0.0, 1e-9);
}

TEST(StudyAnalysisTest, SurfaceNeedsEnoughFeasiblePoints) {
  // Only u0 + u1 <= 0.25 is allowed: of 12 DOE points at most a couple pass,
  // fewer than the 3 a linear model in 2 variables needs.
  Problem p = ConstrainedQuadratic();
  p.spec.optimizer = StudyOptimizer::kNone;
  p.c = [](const U& u) { return u[0] + u[1] - 0.25; };
  Fake fake{p};
  const StudyResult r = RunFake(fake);
  int feasible = 0;
  for (const EvaluationRecord& e : r.evaluations) feasible += e.feasible && e.phase != StudyPhase::kBaseline;
  ASSERT_LT(feasible, 3);
  EXPECT_FALSE(r.surface.has_value());
  EXPECT_THAT(r.surface_message, Not(IsEmpty()));
}

TEST(StudyAnalysisTest, BaselineBetterThanEverythingEndsNoImprovementWithTheBaseline) {
  // The baseline is the best design of all (objective 1 against >= 30
  // elsewhere): no design beats it, so the study ends NO_IMPROVEMENT with the
  // baseline as its optimum and 0 % improvement, and says so.
  Problem p = ConstrainedQuadratic();
  const U ub = UOf(p.spec, BaselineDesign());
  const auto f = p.f;
  p.f = [f, ub](const U& u) { return u == ub ? 1.0 : f(u); };
  p.c = [](const U& u) { return u[0] + u[1] - 1.2; };  // the baseline (0.5, 0.4615) is feasible
  Fake fake{p};
  const StudyResult r = RunFake(fake);
  ASSERT_FALSE(r.evaluations.empty());
  const EvaluationRecord& b = r.evaluations[0];
  EXPECT_EQ(b.phase, StudyPhase::kBaseline);
  EXPECT_TRUE(BitwiseEqual(b.design, BaselineDesign()));
  EXPECT_TRUE(b.feasible);
  EXPECT_EQ(b.objective, 1.0);
  EXPECT_EQ(r.termination, StudyTermination::kNoImprovement) << StudyTerminationName(r.termination);
  EXPECT_THAT(r.message, HasSubstr("no design evaluated beats the baseline")) << r.message;
  ASSERT_TRUE(r.optimum.available);
  EXPECT_TRUE(BitwiseEqual(r.optimum.design, BaselineDesign()));
  EXPECT_EQ(r.optimum.objective, 1.0);
  EXPECT_EQ(r.improvement_percent, 0.0);
  // The DOE's best is still a DOE point, and the single start is the baseline.
  EXPECT_FALSE(BitwiseEqual(r.best_doe.design, BaselineDesign()));
  ASSERT_EQ(r.starts.size(), 1u);
  EXPECT_EQ(r.starts[0].start_record, 0);
  EXPECT_TRUE(r.starts[0].best);
  ExpectOptimumIsBestFeasibleRecord(r);
  // The optimizer started from the baseline, so it is a point of the search
  // and of the surface like every other feasible record.
  ASSERT_TRUE(r.surface.has_value());
  int feasible = 0;
  for (const EvaluationRecord& e : r.evaluations) feasible += e.feasible;
  EXPECT_EQ(r.surface->points, feasible);
}

TEST(StudyAnalysisTest, BaselineOutsideTheSpaceIsNeverTheAnswer) {
  // The same problem with motorp's bounds [0.5, 0.9], which leave the
  // baseline (motorp 1) out: it is recorded, but neither a start nor the
  // answer; the optimum is a design of the space.
  Problem p = ConstrainedQuadratic();
  p.spec.variables[kMotorp].upper = 0.9;
  p.c = [](const U& u) { return u[0] + u[1] - 1.2; };
  Fake fake{p};
  const StudyResult r = RunFake(fake);
  ASSERT_TRUE(r.baseline.available);
  ASSERT_TRUE(r.optimum.available);
  EXPECT_FALSE(BitwiseEqual(r.optimum.design, BaselineDesign()));
  EXPECT_NE(r.termination, StudyTermination::kNoImprovement);
  for (const StudyStart& st : r.starts) EXPECT_NE(st.start_record, 0);
}

// Regression (fixed): a DOE point that is the baseline design is answered from the memo by
// the baseline record (phase kBaseline), and so never counts for the DOE: it
// is left out of best_doe, the optimum and the response surface. Here one
// free variable, motorp over [0.5, 1.5], and 5 DOE points at the stratum
// centres u = 0.1, 0.3, 0.5, 0.7, 0.9: u = 0.5 is motorp = 1, the baseline,
// and the objective 30 + 10 (u - 0.5)^2 is smallest there. Expected: the best
// DOE point (and the optimum) is that design with objective 30, and the
// surface is fitted to all 5 DOE points.
TEST(StudyAnalysisTest, DoePointEqualToTheBaselineCountsForTheDoe) {
  Problem p;
  p.spec = SpecWithFree({kMotorp});
  p.spec.doe_size = 5;
  p.spec.optimizer = StudyOptimizer::kNone;
  p.f = [](const U& u) { return 30 + 10 * (u[0] - 0.5) * (u[0] - 0.5); };
  p.c = [](const U&) { return -1.0; };
  Fake fake{p};
  const StudyResult r = RunFake(fake);
  std::printf("[baseline in DOE] %zu records, %d repeated; best DOE motorp = %.17g, objective %.17g\n",
              r.evaluations.size(), r.counts.repeated, r.best_doe.design.motorp, r.best_doe.objective);
  ASSERT_TRUE(r.best_doe.available);
  EXPECT_EQ(r.best_doe.design.motorp, 1.0);
  EXPECT_EQ(r.best_doe.objective, 30.0);
  EXPECT_EQ(r.optimum.objective, 30.0);
  ASSERT_TRUE(r.surface.has_value()) << r.surface_message;
  EXPECT_EQ(r.surface->points, 5);
  // The baseline itself is still the one record of phase kBaseline.
  EXPECT_EQ(r.evaluations[0].phase, StudyPhase::kBaseline);
}

// ---------------------------------------------------------------------------
// Cost and the tco objective

// Free a = bat_num, b = bat_ah over [0.5, 3]; fuel f = 1/a + 4/b L/100 km
// (fake evaluator), an injected retail cost C = k (a + b) $ with
// k = FuelCostPerLPer100Km(defaults), so TCO = C + k f (up to the rounding of
// LifetimeFuelCostUsd) = k (a + b + 1/a + 4/b): least at a = 1, b = 2
// (d/da: 1 - 1/a^2 = 0, d/db: 1 - 4/b^2 = 0), TCO = 6 k, fuel 3. The fuel
// objective alone goes to the corner (3, 3), fuel 5/3.
struct TcoProblem {
  StudySpec spec;
  double k = FuelCostPerLPer100Km(CostParameters{});
  ConstraintEvaluator constraints = [](const DesignVariables&) {
    ConstraintEvaluation e;
    e.ok = true;
    e.scaled = {-1.0, -1.0, -1.0, -1.0, -1.0};
    return e;
  };
  StudyCostModel cost;
  BatchEvaluator evaluator = [](const std::vector<DesignVariables>& designs) {
    std::vector<DpOutcome> out;
    for (const DesignVariables& d : designs) {
      DpOutcome o;
      o.status = DpOutcome::Status::kOptimal;
      o.objective = 1 / d.bat_num + 4 / d.bat_ah;
      o.fuel_g = 100 * o.objective;
      out.push_back(o);
    }
    return out;
  };
  TcoProblem() {
    spec = SpecWithFree({5, 6});
    const double kk = k;
    cost.cost = [kk](const DesignVariables& d) {
      ComponentCost c;
      c.battery_usd = kk * (d.bat_num + d.bat_ah);
      c.retail_usd = c.battery_usd;
      return c;
    };
    cost.retail_gradient = [kk](const DesignVariables&) {
      std::array<double, kNumDesignVariables> g{};
      g[5] = kk;
      g[6] = kk;
      return g;
    };
  }
};

TEST(StudyCostTest, FuelStudyRecordsCarryCostFuelCostAndTco) {
  TcoProblem p;
  const StudyResult r = RunStudyWith(p.spec, p.constraints, p.cost, p.evaluator);
  ASSERT_TRUE(r.optimum.available);
  EXPECT_NEAR(r.optimum.design.bat_num, 3.0, 1e-6);
  EXPECT_NEAR(r.optimum.design.bat_ah, 3.0, 1e-6);
  EXPECT_EQ(r.optimum.minimized, r.optimum.objective);
  for (const EvaluationRecord& e : r.evaluations) {
    EXPECT_EQ(e.cost.retail_usd, p.k * (e.design.bat_num + e.design.bat_ah));
    ASSERT_TRUE(e.feasible);
    EXPECT_EQ(e.fuel_cost_usd, LifetimeFuelCostUsd(p.spec.cost, e.objective));
    EXPECT_EQ(e.tco_usd, e.cost.retail_usd + e.fuel_cost_usd);
    EXPECT_EQ(e.minimized, e.objective);
  }
  EXPECT_EQ(r.optimum.tco_usd, r.optimum.cost.retail_usd + r.optimum.fuel_cost_usd);
}

TEST(StudyCostTest, TcoObjectiveFindsTheAnalyticOptimum) {
  TcoProblem p;
  p.spec.objective = StudyObjective::kTco;
  const StudyResult r = RunStudyWith(p.spec, p.constraints, p.cost, p.evaluator);
  ASSERT_TRUE(r.optimum.available) << r.message;
  EXPECT_NEAR(r.optimum.design.bat_num, 1.0, 1e-4);
  EXPECT_NEAR(r.optimum.design.bat_ah, 2.0, 1e-4);
  EXPECT_NEAR(r.optimum.objective, 3.0, 1e-6);             // L/100 km
  EXPECT_NEAR(r.optimum.tco_usd, 6 * p.k, 1e-6 * 6 * p.k);  // $
  EXPECT_EQ(r.optimum.minimized, r.optimum.tco_usd);
  // The best DOE point is the least TCO of the DOE, not the least fuel.
  for (const EvaluationRecord& e : r.evaluations) {
    if (e.phase == StudyPhase::kDoe) EXPECT_GE(e.tco_usd, r.best_doe.tco_usd);
  }
}

}  // namespace
}  // namespace hevsize::engine
