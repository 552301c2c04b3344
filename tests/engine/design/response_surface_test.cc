// Copyright 2026 The hevsize Authors.
//
// Second-order response surfaces (engine/design/response_surface.h): exact
// recovery of known polynomials, R^2 with and without noise, the Pareto of
// effects (Figure 5), the fallback to smaller models, the error messages, and
// the grid of Figures 6-7.
#include "engine/design/response_surface.h"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/design/latin_hypercube.h"
#include "engine/design/random.h"
#include "tests/test_support.h"

namespace hevsize::engine {
namespace {

using ::testing::HasSubstr;
using ::hevsize::testing::IsOk;
using ::hevsize::testing::StatusIs;
using Model = ResponseSurface::Model;

// Points of an optimal LHS mapped to z = 2x - 1 in [-1, 1]^d.
Eigen::MatrixXd LhsZ(int n, int d, uint64_t seed) {
  return (2 * OptimalLatinHypercube(n, d, seed).array() - 1).matrix();
}

// A known full quadratic in d = 3, written out term by term:
// y = 1.5 + 2 z0 - z1 + 0.5 z2 + 0.3 z0^2 - 0.7 z1^2 + 1.1 z2^2
//     + 0.8 z0 z1 - 0.4 z0 z2 + 0.25 z1 z2.
// Canonical order: 1, z0, z1, z2, z0^2, z1^2, z2^2, z0z1, z0z2, z1z2.
const std::vector<double> kTrue3 = {1.5, 2, -1, 0.5, 0.3, -0.7, 1.1, 0.8, -0.4, 0.25};

double Quadratic3(const Eigen::VectorXd& z) {
  return 1.5 + 2 * z(0) - z(1) + 0.5 * z(2) + 0.3 * z(0) * z(0) - 0.7 * z(1) * z(1) + 1.1 * z(2) * z(2) +
         0.8 * z(0) * z(1) - 0.4 * z(0) * z(2) + 0.25 * z(1) * z(2);
}

// 10 LHS points plus the centre and 3 corners: 14 points for 10 terms.
Eigen::MatrixXd Design3() {
  Eigen::MatrixXd z(14, 3);
  z.topRows(10) = LhsZ(10, 3, 1);
  z.row(10) << 0, 0, 0;
  z.row(11) << 1, 1, 1;
  z.row(12) << -1, 1, -1;
  z.row(13) << 1, -1, -1;
  return z;
}

Eigen::VectorXd Evaluate(const Eigen::MatrixXd& z, double (*f)(const Eigen::VectorXd&)) {
  Eigen::VectorXd y(z.rows());
  for (Eigen::Index r = 0; r < z.rows(); ++r) y(r) = f(z.row(r).transpose());
  return y;
}

TEST(ResponseSurfaceTest, RecoversAKnownFullQuadraticExactly) {
  const Eigen::MatrixXd z = Design3();
  const StatusOr<ResponseSurface> rs = FitResponseSurface(z, Evaluate(z, Quadratic3), {"a", "b", "c"});
  ASSERT_THAT(rs, IsOk());
  EXPECT_EQ(rs->model, Model::kFullQuadratic);
  EXPECT_EQ(rs->dimension, 3);
  EXPECT_EQ(rs->points, 14);
  ASSERT_EQ(rs->terms.size(), 10u);  // 1 + 2*3 + 3*2/2
  const std::vector<std::string> names = {"1", "a", "b", "c", "a^2", "b^2", "c^2", "a*b", "a*c", "b*c"};
  const std::vector<std::pair<int, int>> indices = {{-1, -1}, {0, -1}, {1, -1}, {2, -1}, {0, 0},
                                                    {1, 1},   {2, 2},  {0, 1},  {0, 2},  {1, 2}};
  for (size_t t = 0; t < 10; ++t) {
    EXPECT_EQ(rs->terms[t].name, names[t]);
    EXPECT_EQ(rs->terms[t].i, indices[t].first) << names[t];
    EXPECT_EQ(rs->terms[t].j, indices[t].second) << names[t];
    EXPECT_NEAR(rs->terms[t].coefficient, kTrue3[t], 1e-10) << names[t];
  }
  EXPECT_NEAR(rs->r_squared, 1.0, 1e-12);
  EXPECT_NEAR(rs->adjusted_r_squared, 1.0, 1e-12);
  EXPECT_LT(rs->rms_residual, 1e-12);
  // Effects: sum of |b_t| without the intercept = 2+1+0.5+0.3+0.7+1.1+0.8+0.4+0.25 = 7.05;
  // "a" has 100 * 2 / 7.05 = 28.369 %.
  EXPECT_NEAR(rs->terms[1].effect_percent, 100 * 2 / 7.05, 1e-8);
  EXPECT_EQ(rs->terms[0].effect_percent, 0);
  // Predict reproduces the polynomial away from the data.
  Eigen::VectorXd probe(3);
  probe << 0.37, -0.91, 0.05;
  EXPECT_NEAR(rs->Predict(probe), Quadratic3(probe), 1e-10);
}

TEST(ResponseSurfaceTest, OneVariableByHand) {
  // z = -1, 0, 1 and y = 1, 0, 3: b0 = y(0) = 0, b1 = (3 - 1)/2 = 1,
  // b11 = (1 + 3)/2 - 0 = 2, i.e. y = z + 2 z^2. 3 points = 3 terms (for
  // d = 1 the full and the main+squares models coincide): adjusted R^2 is
  // reported as R^2 = 1.
  Eigen::MatrixXd z(3, 1);
  z << -1, 0, 1;
  Eigen::VectorXd y(3);
  y << 1, 0, 3;
  const StatusOr<ResponseSurface> rs = FitResponseSurface(z, y, {});
  ASSERT_THAT(rs, IsOk());
  EXPECT_EQ(rs->model, Model::kFullQuadratic);
  ASSERT_EQ(rs->terms.size(), 3u);
  EXPECT_EQ(rs->terms[1].name, "x0");
  EXPECT_EQ(rs->terms[2].name, "x0^2");
  EXPECT_NEAR(rs->terms[0].coefficient, 0, 1e-14);
  EXPECT_NEAR(rs->terms[1].coefficient, 1, 1e-14);
  EXPECT_NEAR(rs->terms[2].coefficient, 2, 1e-14);
  EXPECT_NEAR(rs->r_squared, 1, 1e-14);
  EXPECT_EQ(rs->adjusted_r_squared, rs->r_squared);
  // Effects: |1| / (1 + 2) = 33.33 %, |2| / 3 = 66.67 %.
  EXPECT_NEAR(rs->terms[1].effect_percent, 100.0 / 3, 1e-10);
  EXPECT_NEAR(rs->terms[2].effect_percent, 200.0 / 3, 1e-10);
}

TEST(ResponseSurfaceTest, NoiseLowersRSquared) {
  // 30 points, uniform noise of amplitude +-0.3 from a fixed seed. The
  // response varies by several units over the cube (|b| sum 7.05), so R^2
  // stays high but below 1.
  const Eigen::MatrixXd z = LhsZ(30, 3, 8);
  Eigen::VectorXd y = Evaluate(z, Quadratic3);
  SplitMix64 rng(77);
  for (Eigen::Index r = 0; r < y.size(); ++r) y(r) += 0.6 * (rng.Uniform01() - 0.5);
  const StatusOr<ResponseSurface> rs = FitResponseSurface(z, y, {});
  ASSERT_THAT(rs, IsOk());
  EXPECT_LT(rs->r_squared, 1.0);
  EXPECT_GT(rs->r_squared, 0.5);
  EXPECT_LT(rs->adjusted_r_squared, rs->r_squared);
  // adjusted = 1 - (1 - R^2)(n - 1)/(n - p), n = 30, p = 10.
  EXPECT_NEAR(rs->adjusted_r_squared, 1 - (1 - rs->r_squared) * 29 / 20, 1e-14);
  // Residual rms of uniform noise of half-width 0.3 is at most 0.3 / sqrt(3) = 0.173
  // (plus nothing, the model is exact); the fit absorbs some of it.
  EXPECT_GT(rs->rms_residual, 0.01);
  EXPECT_LT(rs->rms_residual, 0.3);
  // R^2 and the rms residual agree with a direct computation.
  double sse = 0, sst = 0;
  const double mean = y.mean();
  for (Eigen::Index r = 0; r < y.size(); ++r) {
    const double e = y(r) - rs->Predict(z.row(r).transpose());
    sse += e * e;
    sst += (y(r) - mean) * (y(r) - mean);
  }
  EXPECT_NEAR(rs->r_squared, 1 - sse / sst, 1e-12);
  EXPECT_NEAR(rs->rms_residual, std::sqrt(sse / 30), 1e-12);
  // The coefficients are still close to the truth (noise 0.17 rms over 30 points).
  for (size_t t = 0; t < 10; ++t) EXPECT_NEAR(rs->terms[t].coefficient, kTrue3[t], 0.3) << rs->terms[t].name;
}

double ParetoFunction(const Eigen::VectorXd& z) { return 5 * z(0) * z(1) + 2 * z(2) + 0.5 * z(0) * z(0); }

TEST(ResponseSurfaceTest, ParetoOrdersByEffect) {
  // y = 5 z0 z1 + 2 z2 + 0.5 z0^2: sum |b| = 7.5, so the Pareto starts
  // "x0*x1" 5/7.5 = 66.67 %, "x2" 2/7.5 = 26.67 %, "x0^2" 0.5/7.5 = 6.67 %,
  // and the other 6 terms are 0 (to rounding).
  const Eigen::MatrixXd z = LhsZ(15, 3, 4);
  const StatusOr<ResponseSurface> rs = FitResponseSurface(z, Evaluate(z, ParetoFunction), {});
  ASSERT_THAT(rs, IsOk());
  const std::vector<ResponseTerm> pareto = rs->Pareto();
  ASSERT_EQ(pareto.size(), 9u);  // all but the intercept
  EXPECT_EQ(pareto[0].name, "x0*x1");
  EXPECT_NEAR(pareto[0].effect_percent, 100 * 5 / 7.5, 1e-8);
  EXPECT_EQ(pareto[1].name, "x2");
  EXPECT_NEAR(pareto[1].effect_percent, 100 * 2 / 7.5, 1e-8);
  EXPECT_EQ(pareto[2].name, "x0^2");
  EXPECT_NEAR(pareto[2].effect_percent, 100 * 0.5 / 7.5, 1e-8);
  double total = 0;
  for (size_t t = 0; t < pareto.size(); ++t) {
    total += pareto[t].effect_percent;
    if (t >= 3) {
      EXPECT_LT(pareto[t].effect_percent, 1e-8) << pareto[t].name;
    }
    if (t > 0) {
      EXPECT_GE(std::abs(pareto[t - 1].coefficient), std::abs(pareto[t].coefficient));
    }
  }
  EXPECT_NEAR(total, 100, 1e-10);
}

TEST(ResponseSurfaceTest, ParetoTiesKeepCanonicalOrder) {
  // y = z0 - z1 + z0 z1 exactly from a 3^2 factorial: |b| ties at 1 for
  // "x0", "x1" and "x0*x1" and the squares are 0: the Pareto keeps the
  // canonical order x0, x1, ..., x0*x1 among the tied terms. Coefficients
  // from the factorial are exact to rounding, so set them exactly here.
  ResponseSurface rs;
  rs.dimension = 2;
  rs.variable_names = {"x0", "x1"};
  rs.terms = {{"1", -1, -1, 3.0}, {"x0", 0, -1, 1.0},  {"x1", 1, -1, -1.0},
              {"x0^2", 0, 0, 0.0}, {"x1^2", 1, 1, 0.0}, {"x0*x1", 0, 1, 1.0}};
  const std::vector<ResponseTerm> pareto = rs.Pareto();
  ASSERT_EQ(pareto.size(), 5u);
  EXPECT_EQ(pareto[0].name, "x0");
  EXPECT_EQ(pareto[1].name, "x1");
  EXPECT_EQ(pareto[2].name, "x0*x1");
  EXPECT_EQ(pareto[3].name, "x0^2");
  EXPECT_EQ(pareto[4].name, "x1^2");
}

double MainAndSquares3(const Eigen::VectorXd& z) {
  return -0.5 + z(0) + 3 * z(1) - 2 * z(2) + 0.4 * z(0) * z(0) + 0.6 * z(2) * z(2);
}

double Linear3(const Eigen::VectorXd& z) { return 4 - z(0) + 0.5 * z(1) + 2.5 * z(2); }

TEST(ResponseSurfaceTest, FallsBackToMainAndSquaresThenLinear) {
  // d = 3: the full model needs 10 points, main + squares 7, linear 4.
  {
    const Eigen::MatrixXd z = LhsZ(8, 3, 2);  // 7 <= 8 < 10
    const StatusOr<ResponseSurface> rs = FitResponseSurface(z, Evaluate(z, MainAndSquares3), {});
    ASSERT_THAT(rs, IsOk());
    EXPECT_EQ(rs->model, Model::kMainAndSquares);
    ASSERT_EQ(rs->terms.size(), 7u);
    EXPECT_EQ(rs->terms[6].name, "x2^2");
    const std::vector<double> expected = {-0.5, 1, 3, -2, 0.4, 0, 0.6};
    for (size_t t = 0; t < 7; ++t) EXPECT_NEAR(rs->terms[t].coefficient, expected[t], 1e-10) << rs->terms[t].name;
    EXPECT_NEAR(rs->r_squared, 1, 1e-12);
  }
  {
    const Eigen::MatrixXd z = LhsZ(5, 3, 2);  // 4 <= 5 < 7
    const StatusOr<ResponseSurface> rs = FitResponseSurface(z, Evaluate(z, Linear3), {});
    ASSERT_THAT(rs, IsOk());
    EXPECT_EQ(rs->model, Model::kLinear);
    ASSERT_EQ(rs->terms.size(), 4u);
    const std::vector<double> expected = {4, -1, 0.5, 2.5};
    for (size_t t = 0; t < 4; ++t) EXPECT_NEAR(rs->terms[t].coefficient, expected[t], 1e-10) << rs->terms[t].name;
    // Pareto of the linear fit: |2.5| > |1| > |0.5|; effects 2.5/4, 1/4, 0.5/4.
    const std::vector<ResponseTerm> pareto = rs->Pareto();
    ASSERT_EQ(pareto.size(), 3u);
    EXPECT_EQ(pareto[0].name, "x2");
    EXPECT_NEAR(pareto[0].effect_percent, 62.5, 1e-8);
    EXPECT_EQ(pareto[2].name, "x1");
    EXPECT_NEAR(pareto[2].effect_percent, 12.5, 1e-8);
  }
  EXPECT_STREQ(ResponseModelName(Model::kFullQuadratic), "full-quadratic");
  EXPECT_STREQ(ResponseModelName(Model::kMainAndSquares), "main-and-squares");
  EXPECT_STREQ(ResponseModelName(Model::kLinear), "linear");
}

TEST(ResponseSurfaceTest, TooFewPoints) {
  const Eigen::MatrixXd z = LhsZ(3, 3, 2);
  const StatusOr<ResponseSurface> rs = FitResponseSurface(z, Evaluate(z, Linear3), {});
  ASSERT_THAT(rs, StatusIs(StatusCode::kInvalidArgument, HasSubstr("3 points given")));
  EXPECT_THAT(rs.status().message(), HasSubstr("at least 4 for a linear model"));
  EXPECT_THAT(rs.status().message(), HasSubstr("10 for the full quadratic"));
}

TEST(ResponseSurfaceTest, NonFiniteInputNamesTheRow) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  Eigen::MatrixXd z = Design3();
  Eigen::VectorXd y = Evaluate(z, Quadratic3);
  z(2, 1) = nan;
  StatusOr<ResponseSurface> rs = FitResponseSurface(z, y, {});
  EXPECT_THAT(rs, StatusIs(StatusCode::kInvalidArgument, HasSubstr("row 2 of z")));
  z = Design3();
  y(4) = inf;
  rs = FitResponseSurface(z, y, {});
  EXPECT_THAT(rs, StatusIs(StatusCode::kInvalidArgument, HasSubstr("y(4)")));
}

TEST(ResponseSurfaceTest, RankDeficientDesigns) {
  // 12 identical points: every column of the design matrix is constant, rank 1.
  const Eigen::MatrixXd same = Eigen::MatrixXd::Constant(12, 3, 0.25);
  StatusOr<ResponseSurface> rs = FitResponseSurface(same, Eigen::VectorXd::Ones(12), {});
  ASSERT_THAT(rs, StatusIs(StatusCode::kInvalidArgument, HasSubstr("rank 1")));
  EXPECT_THAT(rs.status().message(), HasSubstr("12 points given"));
  EXPECT_THAT(rs.status().message(), HasSubstr("10 terms"));
  // A two-level factorial (all 8 corners of [-1,1]^3, replicated to 16
  // points): z_i^2 = 1 = the intercept column, so the squares are not
  // identifiable: rank 7 of 10.
  Eigen::MatrixXd corners(16, 3);
  for (int r = 0; r < 16; ++r) {
    for (int i = 0; i < 3; ++i) corners(r, i) = ((r >> i) & 1) ? 1.0 : -1.0;
  }
  rs = FitResponseSurface(corners, Evaluate(corners, Quadratic3), {});
  EXPECT_THAT(rs, StatusIs(StatusCode::kInvalidArgument, HasSubstr("rank 7")));
}

TEST(ResponseSurfaceTest, ShapeErrors) {
  const Eigen::MatrixXd z = Design3();
  const Eigen::VectorXd y = Evaluate(z, Quadratic3);
  EXPECT_THAT(FitResponseSurface(z, y.head(13), {}).status().message(), HasSubstr("y has 13 entries"));
  EXPECT_THAT(FitResponseSurface(z, y, {"a", "b"}).status().message(), HasSubstr("2 variable names given for 3"));
  EXPECT_THAT(FitResponseSurface(Eigen::MatrixXd(5, 0), Eigen::VectorXd::Zero(5), {}),
              StatusIs(StatusCode::kInvalidArgument));
}

TEST(ResponseSurfaceTest, ConstantResponse) {
  // SST = 0 and SSE = 0 to rounding (the mean of 14 x 0.1 and the fit are
  // rounded, leaving sums of squares of order 1e-32): R^2 = 1, not a ratio of
  // two rounding errors. Every non-constant coefficient is ~0.
  const Eigen::MatrixXd z = Design3();
  for (double c : {2.5, 0.1, -7.3, 0.0}) {
    const StatusOr<ResponseSurface> rs = FitResponseSurface(z, Eigen::VectorXd::Constant(14, c), {});
    ASSERT_THAT(rs, IsOk());
    EXPECT_NEAR(rs->terms[0].coefficient, c, 1e-12) << c;
    EXPECT_EQ(rs->r_squared, 1.0) << c;
    EXPECT_EQ(rs->adjusted_r_squared, 1.0) << c;
    for (size_t t = 1; t < rs->terms.size(); ++t) EXPECT_NEAR(rs->terms[t].coefficient, 0, 1e-12) << c;
  }
  // A response that is constant except for one point is not "constant": R^2 < 1
  // from a genuine SSE/SST. (With 14 points and 10 terms the fit cannot match
  // a single outlier exactly.)
  Eigen::VectorXd y = Eigen::VectorXd::Constant(14, 0.1);
  y(5) = 1.1;
  const StatusOr<ResponseSurface> rs = FitResponseSurface(z, y, {});
  ASSERT_THAT(rs, IsOk());
  EXPECT_LT(rs->r_squared, 1.0);
  EXPECT_GT(rs->r_squared, 0.0);
}

TEST(ResponseGridTest, CornersAndCentreEqualPredict) {
  const Eigen::MatrixXd z = Design3();
  const StatusOr<ResponseSurface> rs = FitResponseSurface(z, Evaluate(z, Quadratic3), {});
  ASSERT_THAT(rs, IsOk());
  Eigen::VectorXd at(3);
  at << 0.3, -0.2, 0.9;
  // Variables a = 0 and b = 2 on a 5 x 7 grid: a levels -1, -0.5, 0, 0.5, 1;
  // b levels -1, -2/3, ..., 1. z_1 stays at -0.2.
  const Eigen::MatrixXd grid = ResponseGrid(*rs, 0, 2, 5, 7, at);
  ASSERT_EQ(grid.rows(), 5);
  ASSERT_EQ(grid.cols(), 7);
  auto predict = [&](double za, double zb) {
    Eigen::VectorXd p(3);
    p << za, -0.2, zb;
    return rs->Predict(p);
  };
  EXPECT_EQ(grid(0, 0), predict(-1, -1));
  EXPECT_EQ(grid(4, 0), predict(1, -1));
  EXPECT_EQ(grid(0, 6), predict(-1, 1));
  EXPECT_EQ(grid(4, 6), predict(1, 1));
  EXPECT_EQ(grid(2, 3), predict(0, 0));
  EXPECT_NEAR(grid(1, 2), predict(-0.5, -1.0 / 3), 1e-14);
  // And the surface is the true polynomial: at (1, -0.2, 1),
  // 1.5 + 2 + 0.2 + 0.5 + 0.3 - 0.028 + 1.1 - 0.16 - 0.4 - 0.05 = 4.962.
  EXPECT_NEAR(grid(4, 6), 4.962, 1e-10);
  // A single level sits at z = 0.
  const Eigen::MatrixXd line = ResponseGrid(*rs, 1, 0, 1, 3, at);
  Eigen::VectorXd p(3);
  p << 1, 0, 0.9;
  EXPECT_EQ(line(0, 2), rs->Predict(p));
}

double Quadratic8(const Eigen::VectorXd& z) {
  // Coefficient of term t (canonical order) = 0.1 * (t + 1) * (-1)^t, written
  // out as a loop over the canonical order: mains, squares, interactions.
  double y = 0.1;
  int t = 1;
  auto c = [&]() { const double v = 0.1 * (t + 1) * ((t % 2) ? -1 : 1); ++t; return v; };
  for (int i = 0; i < 8; ++i) y += c() * z(i);
  for (int i = 0; i < 8; ++i) y += c() * z(i) * z(i);
  for (int i = 0; i < 8; ++i) {
    for (int j = i + 1; j < 8; ++j) y += c() * z(i) * z(j);
  }
  return y;
}

TEST(ResponseSurfaceTest, EightVariablesWith45PointsFitTheFullModel) {
  // The paper's 8 sizing variables: 1 + 16 + 28 = 45 terms, so 45 points of
  // an optimal LHS determine the full quadratic (interpolation: n = p).
  const Eigen::MatrixXd z = LhsZ(45, 8, 3);
  const std::vector<std::string> names = {"mot_tor", "mot_spd", "motorp", "vdscale",
                                          "sscale",  "bat_num", "bat_ah", "i0"};
  const StatusOr<ResponseSurface> rs = FitResponseSurface(z, Evaluate(z, Quadratic8), names);
  ASSERT_THAT(rs, IsOk());
  EXPECT_EQ(rs->model, Model::kFullQuadratic);
  ASSERT_EQ(rs->terms.size(), 45u);
  EXPECT_EQ(rs->terms[17].name, "mot_tor*mot_spd");
  EXPECT_EQ(rs->terms[44].name, "bat_ah*i0");
  for (int t = 0; t < 45; ++t) {
    const double expected = 0.1 * (t + 1) * ((t % 2) ? -1 : 1);
    EXPECT_NEAR(rs->terms[t].coefficient, expected, 1e-8) << rs->terms[t].name;
  }
  EXPECT_EQ(rs->adjusted_r_squared, rs->r_squared);  // n = p
  EXPECT_NEAR(rs->r_squared, 1, 1e-10);
  // The largest |b| is the last interaction (4.5): first in the Pareto.
  EXPECT_EQ(rs->Pareto().front().name, "bat_ah*i0");
}

TEST(ResponseSurfaceDeathTest, BadArgumentsAreBugs) {
  const Eigen::MatrixXd z = Design3();
  const StatusOr<ResponseSurface> rs = FitResponseSurface(z, Evaluate(z, Quadratic3), {});
  ASSERT_THAT(rs, IsOk());
  EXPECT_DEATH(rs->Predict(Eigen::VectorXd::Zero(2)), "Predict");
  EXPECT_DEATH(ResponseGrid(*rs, 0, 0, 3, 3, Eigen::VectorXd::Zero(3)), "ResponseGrid");
  EXPECT_DEATH(ResponseGrid(*rs, 0, 1, 0, 3, Eigen::VectorXd::Zero(3)), "ResponseGrid");
}

}  // namespace
}  // namespace hevsize::engine
