// Copyright 2026 The hevsize Authors.
//
// The DP's SOC grid numerics (engine/dp/dp_grid.h): node count and node SOC,
// interpolation at, between and outside the nodes, and the level-set
// preference. Hand-computed values.
#include "engine/dp/dp_grid.h"

#include <gtest/gtest.h>

namespace hevsize::engine {
namespace {

// [0.4, 0.8] in 4 intervals: nodes 0.4, 0.5, 0.6, 0.7, 0.8.
DpGrid FiveNodes() {
  DpGrid g;
  g.nodes = 5;
  g.soc_min = 0.4;
  g.soc_max = 0.8;
  g.step = (0.8 - 0.4) / 4;
  g.inv_step = 1.0 / g.step;
  return g;
}

TEST(DpGridTest, NodeCountRoundsTheIntervalsAndKeepsTwoNodes) {
  EXPECT_EQ(DpNodeCount(0.0025, 0.4, 0.8), 161);  // 0.4/0.0025 = 160 intervals
  EXPECT_EQ(DpNodeCount(0.1, 0.4, 0.8), 5);       // 4 intervals
  EXPECT_EQ(DpNodeCount(0.3, 0.4, 0.8), 2);       // round(1.33) = 1 interval
  EXPECT_EQ(DpNodeCount(0.09, 0.4, 0.8), 5);      // round(4.44) = 4
  EXPECT_EQ(DpNodeCount(0.085, 0.4, 0.8), 6);     // round(4.71) = 5
  EXPECT_EQ(DpNodeCount(1.0, 0.4, 0.8), 2);       // round(0.4) = 0: at least 2 nodes
}

TEST(DpGridTest, LastNodeIsExactlySocMax) {
  const DpGrid g = FiveNodes();
  EXPECT_EQ(DpNodeSoc(g, 0), 0.4);
  EXPECT_NEAR(DpNodeSoc(g, 2), 0.6, 1e-15);
  EXPECT_EQ(DpNodeSoc(g, 4), 0.8);  // not 0.4 + 4*0.1
}

TEST(DpGridTest, InterpolatesLinearlyAndHoldsTheEnds) {
  const DpGrid g = FiveNodes();
  const double table[5] = {10, 20, 40, 40, 0};
  constexpr double kTol = 1e-12;
  EXPECT_EQ(DpInterpolate(table, g, 0.4), 10);   // exact at the first node
  EXPECT_EQ(DpInterpolate(table, g, 0.8), 0);    // and at the last (w = 1 of the last interval)
  EXPECT_NEAR(DpInterpolate(table, g, 0.45), 15, kTol);   // 10 + 0.5*(20 - 10)
  EXPECT_NEAR(DpInterpolate(table, g, 0.525), 25, kTol);  // 20 + 0.25*(40 - 20)
  EXPECT_NEAR(DpInterpolate(table, g, 0.65), 40, kTol);   // plateau
  EXPECT_NEAR(DpInterpolate(table, g, 0.775), 10, kTol);  // 40 + 0.75*(0 - 40)
  EXPECT_EQ(DpInterpolate(table, g, 0.3), 10);   // below: first value
  EXPECT_EQ(DpInterpolate(table, g, 0.95), 0);   // above: last value
}

TEST(DpGridTest, InterpolationNextToAnUnreachableNode) {
  const DpGrid g = FiveNodes();
  const double table[5] = {7.25, kDpUnreachableCost, 0, 0, 0};
  // w = 0 at the node: J_0 + 0*(big - J_0) is exactly J_0, no NaN.
  EXPECT_EQ(DpInterpolate(table, g, 0.4), 7.25);
  // Between a reachable and an unreachable node: above the feasible limit.
  EXPECT_GT(DpInterpolate(table, g, 0.45), kDpFeasibleCostLimit);
}

TEST(DpGridTest, LevelSetPreference) {
  // Feasible (level <= 0) beats infeasible whatever the costs.
  EXPECT_TRUE(DpBetter(100, 0.0, 1, 1e-3));
  EXPECT_FALSE(DpBetter(1, 1e-3, 100, 0.0));
  // Both feasible: lower cost; the levels do not matter.
  EXPECT_TRUE(DpBetter(1, -0.1, 2, -0.2));
  EXPECT_FALSE(DpBetter(2, -0.2, 1, -0.1));
  // Both infeasible: lower level, then lower cost.
  EXPECT_TRUE(DpBetter(100, 0.01, 1, 0.02));
  EXPECT_TRUE(DpBetter(1, 0.01, 2, 0.01));
  EXPECT_FALSE(DpBetter(2, 0.01, 1, 0.01));
  // Ties are not better.
  EXPECT_FALSE(DpBetter(1, -1, 1, -1));
  EXPECT_FALSE(DpBetter(1, 1, 1, 1));
}

}  // namespace
}  // namespace hevsize::engine
