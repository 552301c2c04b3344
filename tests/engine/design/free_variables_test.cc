// Copyright 2026 The hevsize Authors.
//
// engine/design/free_variables.h: normalized coordinates of a study's free
// variables, with hand-computed values.
#include "engine/design/free_variables.h"

#include <gtest/gtest.h>

namespace hevsize::engine {
namespace {

// motorp free over [0.5, 1.5], i0 free over [2, 6]; the rest fixed.
StudySpec TwoFree() {
  StudySpec s;
  for (StudyVariable& v : s.variables) v.free = false;
  for (int i = 0; i < kNumDesignVariables; ++i) s.variables[i].value = DesignVariableInfos()[i].baseline;
  s.variables[2] = {true, 0.5, 1.5, 1.0};
  s.variables[7] = {true, 2.0, 6.0, 4.769};
  return s;
}

TEST(FreeVariablesTest, IndicesAreTheFreeOnesInCanonicalOrder) {
  const FreeVariables v(TwoFree());
  EXPECT_EQ(v.size(), 2);
  EXPECT_EQ(v.indices(), (std::vector<int>{2, 7}));
}

TEST(FreeVariablesTest, DesignAtMapsAndClampsAndHitsTheUpperBoundExactly) {
  const FreeVariables v(TwoFree());
  // u = (0.25, 0.5): motorp = 0.5 + 0.25 * 1 = 0.75, i0 = 2 + 0.5 * 4 = 4.
  DesignVariables d = v.DesignAt({0.25, 0.5});
  EXPECT_EQ(d.motorp, 0.75);
  EXPECT_EQ(d.i0, 4.0);
  EXPECT_EQ(d.mot_tor, 1.0) << "fixed variables keep their values";
  d = v.DesignAt({-3, 7});  // clamped to (0, 1)
  EXPECT_EQ(d.motorp, 0.5);
  EXPECT_EQ(d.i0, 6.0);
}

TEST(FreeVariablesTest, UOfIsTheInverseClampedAndGradientIsTheChainRule) {
  const FreeVariables v(TwoFree());
  DesignVariables d = v.DesignAt({0.25, 0.5});
  const std::vector<double> u = v.UOf(d);
  EXPECT_EQ(u, (std::vector<double>{0.25, 0.5}));
  d.i0 = 9;  // outside [2, 6]
  EXPECT_EQ(v.UOf(d)[1], 1.0);
  std::array<double, kNumDesignVariables> g{};
  g[2] = 10;  // d/d motorp
  g[7] = -3;  // d/d i0
  g[0] = 99;  // a fixed variable: not in the result
  // spans 1 and 4: (10 * 1, -3 * 4)
  EXPECT_EQ(v.GradientInU(g), (std::vector<double>{10, -12}));
}

}  // namespace
}  // namespace hevsize::engine
