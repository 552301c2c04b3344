// Copyright 2026 The hevsize Authors.
//
// Unit tests of server/evaluation/request_pricing.h: the DP's memory and work estimated
// in floating point before anything is allocated, and the refusals.
#include "server/evaluation/request_pricing.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/cycle/builtin_cycle.h"
#include "engine/dp/dp_solver.h"
#include "engine/powertrain/achievable_trace.h"
#include "engine/powertrain/powertrain.h"
#include "tests/test_support.h"

namespace hevsize::server {
namespace {

using ::hevsize::testing::StatusIs;
using ::testing::HasSubstr;

// Default grid on a 1801-sample cycle (C-WTVC's length), 9 gears:
//   n = round(0.4/0.0025) + 1 = 161, N = 1800, C = 11 + 1 = 12
//   doubles = 2*1801*9*161 (J, L) = 5 219 298
//           + 3*1800*9*12 + 3*1800 = 583 200 + 5 400
//           + 1*(2*9*161 + 4*161) + 7*161 = 3 542 + 1 127
//           + 14*1801 = 25 214                     -> 5 837 781 doubles
//   bytes   = 8*5 837 781 + 32*1800*9 = 46 702 248 + 518 400 = 47 220 648
//   work    = 1800*9*161*12 = 31 298 400 evaluations
TEST(PriceDpSolveTest, DefaultGridOnACwtvcLengthCycle) {
  const engine::ModelParameters params = engine::DefaultModel();
  const DpPrice p = PriceDpSolve(params, engine::DpOptions{}, 1801);
  EXPECT_EQ(p.soc_nodes, 161);
  EXPECT_EQ(p.stages, 1800);
  EXPECT_EQ(p.gears, 9);
  EXPECT_EQ(p.controls, 12);
  EXPECT_EQ(p.memory_bytes, 47220648);
  EXPECT_EQ(p.evaluations, 31298400);
  EXPECT_DOUBLE_EQ(p.seconds, 31298400 / 50e6);
}

// The estimate is an upper bound of what the solver reports, within 10 %.
TEST(PriceDpSolveTest, BoundsTheSolversOwnWorkingMemory) {
  const engine::ModelParameters params = engine::DefaultModel();
  auto pt = engine::Powertrain::Create(params, engine::BaselineDesign());
  ASSERT_TRUE(pt.ok());
  const engine::DriveCycle cycle = engine::DpCycle(*pt, engine::BuiltinUrbanDeliveryCycle());
  engine::DpSolver solver(engine::DpOptions{});
  const engine::DpResult r = solver.Solve(*pt, cycle);
  const DpPrice p = PriceDpSolve(params, engine::DpOptions{}, static_cast<double>(cycle.speed_mps.size()));
  EXPECT_GE(p.memory_bytes, static_cast<double>(r.memory_bytes));
  EXPECT_LE(p.memory_bytes, 1.10 * static_cast<double>(r.memory_bytes));
}

// Findings soc_step = 1e-6 (bad_alloc) and 5e-324 (an int overflow that
// collapsed the grid to 2 nodes): in floating point, 0.4/1e-6 + 1 = 400 001
// nodes and 0.4/5e-324 = inf; neither passes a finite limit.
TEST(PriceDpSolveTest, TinySocStepsGiveHugeOrInfiniteFiguresNotOverflow) {
  const engine::ModelParameters params = engine::DefaultModel();
  engine::DpOptions dp;
  dp.soc_step = 1e-6;
  EXPECT_EQ(PriceDpSolve(params, dp, 101).soc_nodes, 400001);
  dp.soc_step = 5e-324;
  const DpPrice inf = PriceDpSolve(params, dp, 101);
  EXPECT_TRUE(std::isinf(inf.soc_nodes));
  EXPECT_TRUE(std::isinf(inf.memory_bytes));
  dp.soc_step = 1e-300;
  EXPECT_DOUBLE_EQ(PriceDpSolve(params, dp, 101).soc_nodes, 4e299);
}

EvaluationContext ContextOf(double soc_step, int samples) {
  engine::DriveCycle cycle;
  cycle.name = "flat";
  cycle.time_step_s = 1;
  cycle.speed_mps.assign(samples, 0.0);
  engine::DpOptions dp;
  dp.soc_step = soc_step;
  EvaluationContext c;
  c.params = engine::DefaultModel();
  c.cycles.push_back({cycle, 1.0});
  c.dp = dp;
  return c;
}

TEST(PriceEvaluationTest, RefusesBeyondTheMemoryLimitNamingEstimateAndLimit) {
  RequestLimits limits;
  EXPECT_TRUE(PriceEvaluation(ContextOf(0.0025, 1801), limits).ok());
  // 1e-6 on 101 samples: J and L are 2*101*9*400001*8 B = 5549 MiB alone.
  const Status s = PriceEvaluation(ContextOf(1e-6, 101), limits);
  EXPECT_THAT(s, StatusIs(StatusCode::kResourceExhausted));
  EXPECT_THAT(s.message(), HasSubstr("the DP of cycle 'flat' needs an estimated 5"));
  EXPECT_THAT(s.message(), HasSubstr("400001 SOC nodes (soc_step = 1e-06) x 100 stages x 9 gears x 12 controls"));
  EXPECT_THAT(s.message(), HasSubstr("the limit is --max-dp-memory-mb = 1024"));
  EXPECT_THAT(PriceEvaluation(ContextOf(5e-324, 101), limits).message(), HasSubstr("needs an estimated inf MiB"));
  // The 4 MiB upload of the review (390 512 samples) at the default grid:
  // 2*390512*9*161*8 B = 8 636 MiB for J and L: refused by memory when the
  // sample limit allows it.
  limits.max_cycle_samples = 1000000;
  EXPECT_THAT(PriceEvaluation(ContextOf(0.0025, 390512), limits), StatusIs(StatusCode::kResourceExhausted));
}

TEST(PriceEvaluationTest, RefusesBeyondTheSampleLimit) {
  RequestLimits limits;
  limits.max_cycle_samples = 1000;
  const Status s = PriceEvaluation(ContextOf(0.0025, 1001), limits);
  EXPECT_THAT(s, StatusIs(StatusCode::kResourceExhausted));
  EXPECT_EQ(s.message(), "cycle 'flat' has 1001 samples; the limit is --max-cycle-samples = 1000");
  EXPECT_TRUE(PriceEvaluation(ContextOf(0.0025, 1000), limits).ok());
}

// The built-in cycle: valid by every rule (ValidateCycle), at the model's Ts.
EvaluationContext BuiltinContext() {
  return MakeEvaluationContext(engine::DefaultModel(), {{engine::BuiltinUrbanDeliveryCycle(), 1.0}},
                               engine::DpOptions{});
}

// The default spec: n = 5 x 8 free = 40 points, d = 8, lhs.iterations 2000.
//   LHS      8*40^2 = 12 800 + 8*min(8*39^2 + 1 = 12 169, 2^20) = 97 352 + 12*40*8 = 3 840
//            -> 113 992 B; work 40*39*8/2 + 2*40*2000 = 166 240 operations
//   planned  1 + 40 + 4 starts x (30 x 17 + 20*30 + 100 = 1 210) = 4 881, capped by
//            max_evaluations = 2000 -> 2000
//   records  2000 x 4096 = 8 192 000 B; surface 3*8*40*45 = 43 200 B
//   memory   113 992 + 8 192 000 + 43 200 = 8 349 192 B
TEST(PriceStudySpecTest, DefaultSpec) {
  const StudyPrice p = PriceStudySpec(engine::StudySpec{}, 0.5);
  EXPECT_EQ(p.doe_points, 40);
  EXPECT_EQ(p.lhs_bytes, 113992);
  EXPECT_DOUBLE_EQ(p.lhs_seconds, 166240 / kLhsOperationsPerSecond);
  EXPECT_EQ(p.evaluations, 2000);
  EXPECT_EQ(p.pareto_evaluations, 0);
  EXPECT_EQ(p.record_bytes, 8192000);
  EXPECT_EQ(p.surface_bytes, 43200);
  EXPECT_EQ(p.memory_bytes, 8349192);
  EXPECT_DOUBLE_EQ(p.dp_seconds, 1000);
}

// The review's doeSize = 100000 (the proto's old bound): the distance table
// alone is 8*10^10 B; + the phi_p table 8*2^20 = 8 388 608 + 12*10^5*8 = 9 600 000
// -> 80 017 988 608 B (74.5 GiB), which the server used to try.
TEST(PriceStudySpecTest, ADoeOf100000PointsIs80Gigabytes) {
  engine::StudySpec spec;
  spec.doe_size = 100000;
  const StudyPrice p = PriceStudySpec(spec, 0.5);
  EXPECT_EQ(p.lhs_bytes, 80017988608.0);
  EXPECT_EQ(p.evaluations, 2000);  // max_evaluations still caps the DP runs
}

// points 100 x (10000 x 17 + 20*10000 + 100 = 370 100) = 37 010 000, plus the
// fuel study's 2000.
TEST(PriceStudySpecTest, TheParetoSweepAddsPointsTimesItsIterations) {
  engine::StudySpec spec;
  spec.kind = engine::StudyKind::kPareto;
  spec.pareto.points = 100;
  spec.pareto.max_iterations_per_point = 10000;
  const StudyPrice p = PriceStudySpec(spec, 0.5);
  EXPECT_EQ(p.pareto_evaluations, 37010000);
  EXPECT_EQ(p.evaluations, 37012000);
  // Forward differences: stencil 9; optimizer none: 1 + 40 for the study.
  spec.central_differences = false;
  spec.optimizer = engine::StudyOptimizer::kNone;
  spec.pareto.points = 2;
  spec.pareto.max_iterations_per_point = 1;
  EXPECT_EQ(PriceStudySpec(spec, 0.5).evaluations, 41 + 2 * (9 + 20 + 100));
}

// The largest spec ValidateStudySpec accepts runs on the default limits:
// doe 10000: LHS 8*10^8 + 8 388 608 + 960 000 = 809 348 608 B; records
// (16 starts x 10000 iterations plan more than max_evaluations = 100000)
// 100000 x 4096 = 409 600 000; surface 3*8*10000*45 = 10 800 000
// -> 1 229 748 608 B < 2048 MiB = 2 147 483 648 B.
TEST(AdmitStudyTest, TheLargestValidSpecFitsTheDefaultLimits) {
  engine::StudySpec spec;
  spec.doe_size = engine::kMaxDoeSize;
  spec.max_evaluations = engine::kMaxStudyEvaluations;
  spec.max_iterations = 10000;
  spec.starts = 16;
  ASSERT_TRUE(engine::ValidateStudySpec(spec).ok());
  EXPECT_EQ(PriceStudySpec(spec, 0).memory_bytes, 1229748608.0);
  EXPECT_TRUE(AdmitStudy(spec, BuiltinContext(), RequestLimits{}).ok());
  EXPECT_TRUE(AdmitStudy(engine::StudySpec{}, BuiltinContext(), RequestLimits{}).ok());
}

// doe 10000 under 512 MiB = 536 870 912 B: LHS 809 348 608 B (772 MiB), the
// records and surface 8 192 000 + 10 800 000 B (19 MiB). The largest doe_size
// that fits: 8 n^2 + 1176 n + 16 580 608 <= 536 870 912 -> n = 7991.
// Work: (10000*9999*8/2 + 2*10000*2000) / 0.05e9 = 8.8 s.
TEST(AdmitStudyTest, RefusesADoeBeyondTheMemoryLimitNamingTheFieldTheEstimateAndTheFlag) {
  engine::StudySpec spec;
  spec.doe_size = 10000;
  RequestLimits limits;
  limits.max_study_memory_mb = 512;
  const Status s = AdmitStudy(spec, BuiltinContext(), limits);
  EXPECT_THAT(s, StatusIs(StatusCode::kResourceExhausted));
  EXPECT_EQ(s.message(),
            "spec.doe_size = 10000 implies ~772 MiB for the Latin hypercube's 10000 x 10000 distance table "
            "(about 9 s of work) and ~19 MiB for the study's records and response surface; the limit is "
            "--max-study-memory-mb = 512 (doe_size <= 7991 on it) (docs/reference/study-spec.md#limits)");
  spec.doe_size = 7991;
  EXPECT_TRUE(AdmitStudy(spec, BuiltinContext(), limits).ok());
  spec.doe_size = 7992;
  EXPECT_FALSE(AdmitStudy(spec, BuiltinContext(), limits).ok());
}

TEST(AdmitStudyTest, RefusesPlannedEvaluationsBeyondTheLimitNamingTheFields) {
  RequestLimits limits;
  limits.max_study_evaluations = 1000;
  const Status s = AdmitStudy(engine::StudySpec{}, BuiltinContext(), limits);
  EXPECT_THAT(s, StatusIs(StatusCode::kResourceExhausted));
  EXPECT_THAT(s.message(), HasSubstr("spec.max_evaluations = 2000 (with spec.doe_size = 40, spec.starts = 4, "
                                     "spec.max_iterations = 30) implies up to 2000 DP evaluations (about "));
  EXPECT_THAT(s.message(), HasSubstr("the limit is --max-study-evaluations = 1000"));
  engine::StudySpec pareto;
  pareto.kind = engine::StudyKind::kPareto;
  pareto.pareto.points = 100;
  pareto.pareto.max_iterations_per_point = 10000;
  EXPECT_THAT(AdmitStudy(pareto, BuiltinContext(), RequestLimits{}).message(),
              HasSubstr("spec.pareto.points x spec.pareto.max_iterations_per_point = 100 x 10000 implies up to "
                        "37012000 DP evaluations"));
}

// The DP of a study is priced too (AdmitEvaluation inside AdmitStudy).
TEST(AdmitStudyTest, PricesTheDpOfItsCycles) {
  EvaluationContext c = BuiltinContext();
  c.dp.soc_step = 5e-324;
  EXPECT_THAT(AdmitStudy(engine::StudySpec{}, c, RequestLimits{}), StatusIs(StatusCode::kResourceExhausted));
}

// What the review sent the evaluator, each refused by the one admission.
TEST(AdmitEvaluationTest, RefusesWhatTheCoordinatorRefuses) {
  const engine::DriveCycle builtin = engine::BuiltinUrbanDeliveryCycle();
  engine::DriveCycle zero = builtin;
  zero.name = "zero";
  std::fill(zero.speed_mps.begin(), zero.speed_mps.end(), 0.0);
  engine::DriveCycle long_cycle;
  long_cycle.name = "long";
  long_cycle.time_step_s = 1;
  for (int k = 0; k < 174000; ++k) {
    long_cycle.time_s.push_back(k);
    long_cycle.speed_mps.push_back(10);
    long_cycle.grade.push_back(0);
  }
  engine::DriveCycle named = builtin;
  named.name = std::string(10000, 'n');
  engine::DriveCycle coarse = builtin;
  coarse.time_step_s = 2;
  for (size_t k = 0; k < coarse.time_s.size(); ++k) coarse.time_s[k] = 2.0 * static_cast<double>(k);
  struct Case {
    const char* what;
    std::vector<engine::WeightedCycle> cycles;
    double soc_step;
    StatusCode code;
    const char* message;
  };
  const std::vector<Case> cases = {
      {"valid", {{builtin, 1}}, 0.0025, StatusCode::kOk, ""},
      {"soc_step 5e-324", {{builtin, 1}}, 5e-324, StatusCode::kResourceExhausted, "needs an estimated inf MiB"},
      {"soc_step 0", {{builtin, 1}}, 0, StatusCode::kInvalidArgument, "dp.soc_step = 0"},
      {"weights 1e308", {{builtin, 1e308}, {builtin, 1e308}}, 0.0025, StatusCode::kInvalidArgument,
       "cycles: the weights sum to inf (overflow)"},
      {"weight 0", {{builtin, 0}}, 0.0025, StatusCode::kInvalidArgument, "weight = 0 must be finite and > 0"},
      {"weight nan", {{builtin, std::nan("")}}, 0.0025, StatusCode::kInvalidArgument, "weight = nan"},
      {"an all-zero cycle", {{zero, 1}}, 0.0025, StatusCode::kInvalidArgument, "cycle 'zero': distance"},
      {"174 000 samples", {{long_cycle, 1}}, 0.0025, StatusCode::kResourceExhausted,
       "cycle 'long' has 174000 samples; the limit is --max-cycle-samples = 100000"},
      {"Ts = 2 s", {{coarse, 1}}, 0.0025, StatusCode::kInvalidArgument, "differs from the model's Ts = 1 s"},
      {"no cycle", {}, 0.0025, StatusCode::kInvalidArgument, "cycles: at least one cycle is needed"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    EvaluationContext ctx = BuiltinContext();
    ctx.cycles = c.cycles;
    ctx.dp.soc_step = c.soc_step;
    const Status s = AdmitEvaluation(ctx, RequestLimits{});
    EXPECT_EQ(s.code(), c.code) << s.ToString();
    EXPECT_THAT(s.message(), HasSubstr(c.message));
  }
  // A 10 kB name is shown by a bounded prefix only.
  EvaluationContext ctx = BuiltinContext();
  named.speed_mps[1] = -1;
  ctx.cycles = {{named, 1}};
  const Status s = AdmitEvaluation(ctx, RequestLimits{});
  EXPECT_THAT(s, StatusIs(StatusCode::kInvalidArgument));
  EXPECT_LT(s.message().size(), 400u) << s.message();
}

}  // namespace
}  // namespace hevsize::server
