// Copyright 2026 The hevsize Authors.
//
// The DP's SOC grid numerics (engine/dp/dp_grid.h): node count and node SOC,
// interpolation at, between and outside the nodes, and the level-set
// preference. Hand-computed values.
#include "engine/dp/dp_grid.h"

#include <algorithm>
#include <vector>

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

// ------------------------------------------------- boundary extension

// In place, for the tests: the extension of the whole row [i0, i1).
template <class F>
void Extend(double* j, double* l, int nodes, int i0, int i1, F&& f) {
  std::vector<double> jo(j, j + nodes), lo(l, l + nodes);
  DpExtendCostAcrossBoundary(j, l, nodes, i0, i1, f, jo.data(), lo.data());
  std::copy(jo.begin() + i0, jo.begin() + i1, j + i0);
  std::copy(lo.begin() + i0, lo.begin() + i1, l + i0);
}

// Hand-computed: nodes 0, 1 infeasible (soft, flat J = 30), 2..4 feasible
// with J = 20, 14, 10. Node 1 (next to feasible 2, 3) gets
// max(30, 2*20 - 14 = 26) = 30 (kept); with J_1 = 25 it becomes 26. Node 0
// has no usable neighbour pair and is left alone.
TEST(DpBoundaryExtensionTest, SoftNodeGetsTheExtrapolationWhenLarger) {
  auto never = [](int, int) -> double { ADD_FAILURE() << "soft nodes need no bisection"; return 0; };
  double j[5] = {30, 30, 20, 14, 10};
  double l[5] = {0.004, 0.0015, -0.001, -0.0035, -0.006};
  Extend(j, l, 5, 0, 5, never);
  EXPECT_EQ(j[1], 30);
  j[1] = 25;
  Extend(j, l, 5, 0, 5, never);
  EXPECT_EQ(j[1], 26);
  EXPECT_EQ(j[0], 30);
  EXPECT_EQ(l[1], 0.0015);  // levels of soft nodes are never touched
  for (int i = 2; i < 5; ++i) EXPECT_LE(l[i], 0);
}

// Unreachable node 1 next to feasible 2 (L_2 = -0.2), 3: J_1 = 2*20 - 14 =
// 26, and with the feasible part t = 0.25 of the cell from node 2, L_1 =
// 0.2*(1 - 0.25)/0.25 = 0.6, so that the interpolated level crosses 0 at a
// quarter of the cell from node 2: L(w) = 0.6 + w*(-0.2 - 0.6) = 0 at w = 0.75.
TEST(DpBoundaryExtensionTest, UnreachableNodeGetsAFiniteCostAndTheBisectedBoundary) {
  double j[4] = {kDpUnreachableCost, kDpUnreachableCost, 20, 14};
  double l[4] = {kDpHardInfeasibleLevel, kDpHardInfeasibleLevel, -0.2, -0.2};
  int calls = 0;
  auto quarter = [&](int i, int n) {
    ++calls;
    EXPECT_EQ(i, 1);
    EXPECT_EQ(n, 2);
    return 0.25;
  };
  Extend(j, l, 4, 0, 4, quarter);
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(j[1], 26);
  EXPECT_NEAR(l[1], 0.6, 1e-15);
  EXPECT_EQ(j[0], kDpUnreachableCost);  // not next to the feasible set
  const double table_l[4] = {l[0], l[1], l[2], l[3]};
  const DpGrid g{.nodes = 4, .soc_min = 0.4, .soc_max = 0.7, .step = 0.1, .inv_step = 10};
  EXPECT_NEAR(DpInterpolate(table_l, g, 0.5 + 0.075), 0.0, 1e-12);
  EXPECT_LT(DpInterpolate(j, g, 0.58), kDpFeasibleCostLimit);  // no 1e30 blend in the cell
  // No feasible point found: a wall, the cell counts as infeasible.
  double j2[4] = {kDpUnreachableCost, kDpUnreachableCost, 20, 14};
  double l2[4] = {kDpHardInfeasibleLevel, kDpHardInfeasibleLevel, -0.2, -0.2};
  Extend(j2, l2, 4, 0, 4, [](int, int) { return 0.0; });
  EXPECT_EQ(l2[1], kDpHardInfeasibleLevel + kDpHardWallFactor * 0.2);
  EXPECT_GT(DpInterpolate(l2, g, 0.5 + 0.0999), 0);
}

// The input row is only read and [i0, i1) of the output written: blocks of
// a split give the same row as one pass.
TEST(DpBoundaryExtensionTest, BlocksGiveTheSameRowAsOnePass) {
  const double j0[6] = {kDpUnreachableCost, 40, 31, 20, 14, 10};
  const double l0[6] = {kDpHardInfeasibleLevel, 0.003, 0.0005, -0.002, -0.0045, -0.007};
  auto half = [](int, int) { return 0.5; };
  double ja[6], la[6], jb[6], lb[6];
  DpExtendCostAcrossBoundary(j0, l0, 6, 0, 6, half, ja, la);
  DpExtendCostAcrossBoundary(j0, l0, 6, 3, 6, half, jb, lb);
  DpExtendCostAcrossBoundary(j0, l0, 6, 0, 3, half, jb, lb);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(ja[i], jb[i]) << i;
    EXPECT_EQ(la[i], lb[i]) << i;
  }
  EXPECT_EQ(ja[2], 31);  // max(31, 2*20 - 14 = 26)
  EXPECT_EQ(ja[1], 40);  // its neighbours 2, 3 are not both usable
}

}  // namespace
}  // namespace hevsize::engine
