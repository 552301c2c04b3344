// Copyright 2026 The hevsize Authors.
#include "engine/design/response_surface.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>
#include <utility>

#include <Eigen/QR>

#include "engine/common/check.h"

namespace hevsize::engine {
namespace {

constexpr double kRankThreshold = 1e-10;

int TermCount(ResponseSurface::Model model, int d) {
  switch (model) {
    case ResponseSurface::Model::kFullQuadratic:
      return 1 + 2 * d + d * (d - 1) / 2;
    case ResponseSurface::Model::kMainAndSquares:
      return 1 + 2 * d;
    case ResponseSurface::Model::kLinear:
      return 1 + d;
  }
  return 0;
}

// The terms of `model`, in canonical order, with names and zero coefficients.
std::vector<ResponseTerm> CanonicalTerms(ResponseSurface::Model model, const std::vector<std::string>& names) {
  const int d = static_cast<int>(names.size());
  std::vector<ResponseTerm> terms;
  terms.push_back({"1", -1, -1});
  for (int i = 0; i < d; ++i) terms.push_back({names[i], i, -1});
  if (model == ResponseSurface::Model::kLinear) return terms;
  for (int i = 0; i < d; ++i) terms.push_back({names[i] + "^2", i, i});
  if (model == ResponseSurface::Model::kMainAndSquares) return terms;
  for (int i = 0; i < d; ++i) {
    for (int j = i + 1; j < d; ++j) terms.push_back({names[i] + "*" + names[j], i, j});
  }
  return terms;
}

// The regressor of a term at point z.
double TermValue(const ResponseTerm& t, const Eigen::Ref<const Eigen::VectorXd>& z) {
  if (t.i < 0) return 1;
  if (t.j < 0) return z(t.i);
  return z(t.i) * z(t.j);
}

}  // namespace

const char* ResponseModelName(ResponseSurface::Model m) {
  switch (m) {
    case ResponseSurface::Model::kFullQuadratic:
      return "full-quadratic";
    case ResponseSurface::Model::kMainAndSquares:
      return "main-and-squares";
    case ResponseSurface::Model::kLinear:
      return "linear";
  }
  return "unknown";
}

double ResponseSurface::Predict(const Eigen::VectorXd& z) const {
  HEVSIZE_CHECK(z.size() == dimension) << "ResponseSurface::Predict: z has " << z.size() << " entries, dimension is "
                                       << dimension;
  double y = 0;
  for (const ResponseTerm& t : terms) y += t.coefficient * TermValue(t, z);
  return y;
}

std::vector<ResponseTerm> ResponseSurface::Pareto() const {
  std::vector<ResponseTerm> pareto;
  for (const ResponseTerm& t : terms) {
    if (t.i >= 0) pareto.push_back(t);
  }
  std::stable_sort(pareto.begin(), pareto.end(), [](const ResponseTerm& a, const ResponseTerm& b) {
    return std::abs(a.coefficient) > std::abs(b.coefficient);
  });
  return pareto;
}

StatusOr<ResponseSurface> FitResponseSurface(const Eigen::MatrixXd& z, const Eigen::VectorXd& y,
                                             const std::vector<std::string>& variable_names) {
  const int n = static_cast<int>(z.rows());
  const int d = static_cast<int>(z.cols());
  if (d < 1) return InvalidArgumentError("FitResponseSurface: z has 0 columns; at least 1 variable is needed");
  if (y.size() != n) {
    return InvalidArgumentError("FitResponseSurface: z has " + std::to_string(n) + " rows (points) but y has " +
                                std::to_string(y.size()) + " entries");
  }
  std::vector<std::string> names = variable_names;
  if (names.empty()) {
    // (Appending rather than "x" + to_string avoids GCC 12's false -Wrestrict.)
    for (int i = 0; i < d; ++i) names.push_back(std::string(1, 'x').append(std::to_string(i)));
  } else if (static_cast<int>(names.size()) != d) {
    return InvalidArgumentError("FitResponseSurface: " + std::to_string(names.size()) +
                                " variable names given for " + std::to_string(d) + " variables (columns of z)");
  }
  for (int r = 0; r < n; ++r) {
    if (!z.row(r).allFinite()) {
      return InvalidArgumentError("FitResponseSurface: row " + std::to_string(r) + " of z is not finite");
    }
    if (!std::isfinite(y(r))) {
      return InvalidArgumentError("FitResponseSurface: y(" + std::to_string(r) + ") is not finite");
    }
  }

  using Model = ResponseSurface::Model;
  Model model;
  if (n >= TermCount(Model::kFullQuadratic, d)) {
    model = Model::kFullQuadratic;
  } else if (n >= TermCount(Model::kMainAndSquares, d)) {
    model = Model::kMainAndSquares;
  } else if (n >= TermCount(Model::kLinear, d)) {
    model = Model::kLinear;
  } else {
    return InvalidArgumentError("FitResponseSurface: " + std::to_string(n) + " points given; d = " +
                                std::to_string(d) + " variables need at least " +
                                std::to_string(TermCount(Model::kLinear, d)) + " for a linear model (" +
                                std::to_string(TermCount(Model::kMainAndSquares, d)) + " for main effects and squares, " +
                                std::to_string(TermCount(Model::kFullQuadratic, d)) + " for the full quadratic)");
  }

  ResponseSurface rs;
  rs.model = model;
  rs.dimension = d;
  rs.variable_names = names;
  rs.terms = CanonicalTerms(model, names);
  rs.points = n;
  const int p = static_cast<int>(rs.terms.size());

  Eigen::MatrixXd a(n, p);
  for (int r = 0; r < n; ++r) {
    const Eigen::VectorXd zr = z.row(r).transpose();
    for (int c = 0; c < p; ++c) a(r, c) = TermValue(rs.terms[c], zr);
  }
  Eigen::VectorXd scale(p);
  for (int c = 0; c < p; ++c) {
    const double norm = a.col(c).norm();
    scale(c) = norm > 0 ? norm : 1.0;
    a.col(c) /= scale(c);
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a.rows(), a.cols());
  qr.setThreshold(kRankThreshold);
  qr.compute(a);
  if (qr.rank() < p) {
    return InvalidArgumentError("FitResponseSurface: the " + std::string(ResponseModelName(model)) + " model has " +
                                std::to_string(p) + " terms but the design matrix of the " + std::to_string(n) +
                                " points given has rank " + std::to_string(qr.rank()) +
                                "; the points do not determine the model (identical points, or a variable with "
                                "too few distinct levels); " +
                                std::to_string(p) + " points in general position are needed");
  }
  const Eigen::VectorXd c = qr.solve(y);
  for (int t = 0; t < p; ++t) rs.terms[t].coefficient = c(t) / scale(t);

  double abs_sum = 0;
  for (const ResponseTerm& t : rs.terms) {
    if (t.i >= 0) abs_sum += std::abs(t.coefficient);
  }
  for (ResponseTerm& t : rs.terms) {
    t.effect_percent = (t.i >= 0 && abs_sum > 0) ? 100 * std::abs(t.coefficient) / abs_sum : 0;
  }

  const Eigen::VectorXd residual = y - a * c;
  const double sse = residual.squaredNorm();
  const double sst = (y.array() - y.mean()).matrix().squaredNorm();
  // "Zero" sums of squares to rounding: a constant y may leave SST and SSE at
  // ~1e-32 instead of 0 (the mean and the fit are rounded), which must not
  // turn into a meaningless ratio.
  const double y_scale = 1e-12 * y.cwiseAbs().maxCoeff();
  const double negligible = n * y_scale * y_scale;
  rs.r_squared = sst > negligible ? 1 - sse / sst : (sse <= negligible ? 1.0 : 0.0);
  rs.adjusted_r_squared = n > p ? 1 - (1 - rs.r_squared) * (n - 1) / static_cast<double>(n - p) : rs.r_squared;
  rs.rms_residual = std::sqrt(sse / n);
  return rs;
}

Eigen::MatrixXd ResponseGrid(const ResponseSurface& rs, int a, int b, int n_a, int n_b, const Eigen::VectorXd& at) {
  HEVSIZE_CHECK(a >= 0 && a < rs.dimension && b >= 0 && b < rs.dimension && a != b)
      << "ResponseGrid: variables a = " << a << ", b = " << b << " of dimension " << rs.dimension;
  HEVSIZE_CHECK(n_a >= 1 && n_b >= 1) << "ResponseGrid: n_a = " << n_a << ", n_b = " << n_b;
  HEVSIZE_CHECK(at.size() == rs.dimension) << "ResponseGrid: `at` has " << at.size() << " entries, dimension is "
                                           << rs.dimension;
  auto level = [](int k, int count) { return count == 1 ? 0.0 : -1.0 + 2.0 * k / (count - 1); };
  Eigen::MatrixXd grid(n_a, n_b);
  Eigen::VectorXd z = at;
  for (int k = 0; k < n_a; ++k) {
    z(a) = level(k, n_a);
    for (int l = 0; l < n_b; ++l) {
      z(b) = level(l, n_b);
      grid(k, l) = rs.Predict(z);
    }
  }
  return grid;
}

}  // namespace hevsize::engine
