// Copyright 2026 The hevsize Authors.
//
// The study's finite differences (engine/design/study_gradient.h): the
// stencil's points and clamping, the gradient's central, forward and
// one-sided cases on hand-computed values, and the constraint Jacobian of
// linear and quadratic functions.
#include "engine/design/study_gradient.h"

#include <vector>

#include <gtest/gtest.h>

namespace hevsize::engine {
namespace {

constexpr double kTol = 1e-12;

TEST(FiniteDifferenceStencilTest, CentralPointsInOrderAndClampedToTheBox) {
  const std::vector<double> u = {0.5, 0.995, 0.002};
  const FiniteDifferenceStencil s = MakeFiniteDifferenceStencil(u, 0.01, true);
  ASSERT_EQ(s.points.size(), 6u);
  // f = 0: 0.51 / 0.49; f = 1: clamped to 1 / 0.985; f = 2: 0.012 / clamped to 0.
  const std::vector<std::vector<double>> expected = {{0.51, 0.995, 0.002}, {0.49, 0.995, 0.002},
                                                     {0.5, 1.0, 0.002},    {0.5, 0.985, 0.002},
                                                     {0.5, 0.995, 0.012},  {0.5, 0.995, 0.0}};
  for (size_t i = 0; i < expected.size(); ++i) {
    for (size_t f = 0; f < 3; ++f) EXPECT_NEAR(s.points[i][f], expected[i][f], kTol) << i << " " << f;
  }
  EXPECT_EQ(s.up[1], 1.0);
  EXPECT_EQ(s.down[2], 0.0);
  EXPECT_NEAR(s.up[0], 0.51, kTol);
  EXPECT_NEAR(s.down[1], 0.985, kTol);
}

TEST(FiniteDifferenceStencilTest, ForwardHasOnePointPerVariable) {
  const std::vector<double> u = {0.25, 0.75};
  const FiniteDifferenceStencil s = MakeFiniteDifferenceStencil(u, 0.05, false);
  ASSERT_EQ(s.points.size(), 2u);
  EXPECT_NEAR(s.points[0][0], 0.30, kTol);
  EXPECT_EQ(s.points[0][1], 0.75);
  EXPECT_EQ(s.points[1][0], 0.25);
  EXPECT_NEAR(s.points[1][1], 0.80, kTol);
  EXPECT_EQ(s.down[0], 0.25);  // the centre itself
  EXPECT_EQ(s.down[1], 0.75);
}

TEST(FiniteDifferenceGradientTest, CentralDifferenceOfAQuadraticIsExact) {
  // f(u) = 3 u0^2 + 2 u1 at (0.5, 0.5), h = 0.125: central differences of a
  // quadratic are exact: df/du0 = 6*0.5 = 3, df/du1 = 2.
  const std::vector<double> u = {0.5, 0.5};
  const FiniteDifferenceStencil s = MakeFiniteDifferenceStencil(u, 0.125, true);
  auto f = [](const std::vector<double>& x) { return 3 * x[0] * x[0] + 2 * x[1]; };
  std::vector<FiniteDifferenceSample> sides;
  for (const auto& p : s.points) sides.push_back({f(p), true});
  const std::vector<double> g = FiniteDifferenceGradient(s, u, {f(u), true}, sides);
  ASSERT_EQ(g.size(), 2u);
  EXPECT_NEAR(g[0], 3.0, kTol);
  EXPECT_NEAR(g[1], 2.0, kTol);
}

TEST(FiniteDifferenceGradientTest, ForwardDifference) {
  // f = u0^2 at 0.5, h = 0.25: (0.75^2 - 0.5^2)/0.25 = 1.25.
  const std::vector<double> u = {0.5};
  const FiniteDifferenceStencil s = MakeFiniteDifferenceStencil(u, 0.25, false);
  const std::vector<double> g = FiniteDifferenceGradient(s, u, {0.25, true}, {{0.5625, true}});
  EXPECT_NEAR(g[0], 1.25, kTol);
}

TEST(FiniteDifferenceGradientTest, OneInfeasibleSideUsesTheFeasibleSide) {
  const std::vector<double> u = {0.5};
  const FiniteDifferenceStencil s = MakeFiniteDifferenceStencil(u, 0.25, true);
  // Centre 10, plus side 11 (feasible), minus side 100 (penalized): (11 - 10)/0.25 = 4.
  EXPECT_NEAR(FiniteDifferenceGradient(s, u, {10, true}, {{11, true}, {100, false}})[0], 4.0, kTol);
  // Plus side infeasible, minus side 9: (10 - 9)/0.25 = 4.
  EXPECT_NEAR(FiniteDifferenceGradient(s, u, {10, true}, {{100, false}, {9, true}})[0], 4.0, kTol);
  // An infeasible centre: the central difference of the penalized values, (100 - 9)/0.5 = 182.
  EXPECT_NEAR(FiniteDifferenceGradient(s, u, {10, false}, {{100, false}, {9, true}})[0], 182.0, kTol);
  // Both sides infeasible: central, (50 - 40)/0.5 = 20.
  EXPECT_NEAR(FiniteDifferenceGradient(s, u, {10, true}, {{50, false}, {40, false}})[0], 20.0, kTol);
}

TEST(FiniteDifferenceGradientTest, OneSidedAtTheBoundsAndZeroWithoutWidth) {
  // u = 1: the plus point is clamped onto the centre (h+ = 0), so the
  // difference is (f0 - f-)/h-, even with one side infeasible.
  const std::vector<double> u = {1.0};
  const FiniteDifferenceStencil s = MakeFiniteDifferenceStencil(u, 0.25, true);
  EXPECT_NEAR(FiniteDifferenceGradient(s, u, {10, true}, {{10, true}, {9, false}})[0], 4.0, kTol);
  // Forward difference at u = 1: no width at all, gradient 0.
  const FiniteDifferenceStencil fwd = MakeFiniteDifferenceStencil(u, 0.25, false);
  EXPECT_EQ(FiniteDifferenceGradient(fwd, u, {10, true}, {{10, true}})[0], 0.0);
}

TEST(ConstraintJacobianTest, CentralDifferencesOfLinearAndQuadraticConstraints) {
  // c0 = 2 u0 - u1, c1 = u0^2 + 3 u1 at (0.5, 0.25): J = [[2, -1], [1, 3]].
  const std::vector<double> u = {0.5, 0.25};
  int calls = 0;
  auto c = [&](const std::vector<double>& x, double* out) {
    ++calls;
    out[0] = 2 * x[0] - x[1];
    out[1] = x[0] * x[0] + 3 * x[1];
  };
  std::vector<double> jac(4, -7);
  ConstraintJacobian(u, 1e-3, 2, c, &jac);
  EXPECT_EQ(calls, 4);  // 2 per variable
  EXPECT_NEAR(jac[0], 2.0, 1e-9);   // dc0/du0
  EXPECT_NEAR(jac[1], -1.0, 1e-9);  // dc0/du1
  EXPECT_NEAR(jac[2], 1.0, 1e-9);   // dc1/du0 = 2*0.5
  EXPECT_NEAR(jac[3], 3.0, 1e-9);   // dc1/du1
}

TEST(ConstraintJacobianTest, ClampsAtTheBoxAndDividesByTheActualWidth) {
  // c = u0^2 at u0 = 1 with step 0.5: sides 1 and 0.5, (1 - 0.25)/0.5 = 1.5.
  const std::vector<double> u = {1.0};
  std::vector<double> jac(1);
  ConstraintJacobian(u, 0.5, 1, [](const std::vector<double>& x, double* out) { out[0] = x[0] * x[0]; }, &jac);
  EXPECT_NEAR(jac[0], 1.5, kTol);
}

}  // namespace
}  // namespace hevsize::engine
