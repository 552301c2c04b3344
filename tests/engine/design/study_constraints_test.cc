// Copyright 2026 The hevsize Authors.
//
// The study's performance constraints and cost model
// (engine/design/study_constraints.cc, declared in engine/design/study.h).
#include <string>

#include <gtest/gtest.h>

#include "engine/cycle/drive_cycle.h"
#include "engine/design/study.h"
#include "engine/powertrain/design_variables.h"
#include "engine/powertrain/model_parameters.h"
#include "tests/test_support.h"

namespace hevsize::engine {
namespace {

TEST(StudyCostTest, FuelCostPerLPer100KmIsTheSlopeOfLifetimeFuelCost) {
  const CostParameters p;
  // 380 859.78 km / 100 * 0.83 $/L (cost_model.h).
  EXPECT_NEAR(FuelCostPerLPer100Km(p), 3161.1362, 1e-3);
  EXPECT_NEAR(LifetimeFuelCostUsd(p, 18.999), FuelCostPerLPer100Km(p) * 18.999, 1e-8);
}

TEST(StudyCostTest, MakeStudyCostModelIsTheSpecsCostModel) {
  const StudyCostModel m = MakeStudyCostModel(CostParameters{}, PaperModel());
  EXPECT_NEAR(m.cost(BaselineDesign()).retail_usd, 29894.4, 1e-6);  // model spec section 11
  const auto g = m.retail_gradient(BaselineDesign());
  EXPECT_NEAR(g[2], 2594.4, 1e-9);  // motorp
  EXPECT_NEAR(g[5], 9900, 1e-9);    // bat_num at bat_ah = 1
}

// Under hevsize-2026 the cycle constraint is the achievable trace's distance
// shortfall against its bound (model spec section 12), not the force deficit
// of exact following: measured shortfalls of the baseline (hevsize-engine
// trace): UDDSHDV 0.037 %, the 65 mph grade cruise 9.04 % (its top speed is
// 58.9 mph). With the default bound of 1 %: (0.037 - 1) / 1 = -0.963 and
// (9.04 - 1) / 1 = 8.04.
TEST(PerformanceConstraintsTest, Hevsize2026CycleConstraintIsTheTraceShortfallOverItsBound) {
  const std::string udds = testing::SharedFile("cycles/uddshdv.csv");
  const std::string cruise = testing::SharedFile("cycles/epa_ph2_65mph_grade.csv");
  if (udds.empty() || cruise.empty()) GTEST_SKIP() << "../shared/cycles is absent";
  const auto params = ModelForProfile(kHevsize2026Profile);
  ASSERT_TRUE(params.ok()) << params.status().ToString();
  const auto a = ReadCycleCsv(udds);
  const auto b = ReadCycleCsv(cruise);
  ASSERT_TRUE(a.ok() && b.ok());
  const ConstraintEvaluation one = MakePerformanceConstraints(*params, {*a})(BaselineDesign());
  EXPECT_TRUE(one.ok) << one.violations;
  EXPECT_NEAR(one.scaled[4], 0.037 - 1, 0.001);
  // Two cycles: the worse one (the cruise) stands for both.
  const ConstraintEvaluation two = MakePerformanceConstraints(*params, {*a, *b})(BaselineDesign());
  EXPECT_FALSE(two.ok);
  EXPECT_NEAR(two.scaled[4], 9.04 - 1, 0.01);
  // paper-2012 keeps the force deficit of exact following (UDDSHDV fails it).
  const ConstraintEvaluation paper = MakePerformanceConstraints(PaperModel(), {*a})(BaselineDesign());
  EXPECT_FALSE(paper.ok);
  EXPECT_GT(paper.scaled[4], 0);
}

}  // namespace
}  // namespace hevsize::engine
