// Copyright 2026 The hevsize Authors.
//
// Unit tests of server/evaluation/request_pricing.h: the DP's memory and work estimated
// in floating point before anything is allocated, and the refusals.
#include "server/evaluation/request_pricing.h"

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

}  // namespace
}  // namespace hevsize::server
