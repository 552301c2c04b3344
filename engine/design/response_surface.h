// Copyright 2026 The hevsize Authors.
//
// Second-order response surfaces: the least-squares polynomial fitted to the
// DOE results in the paper's section 5. Figure 5 (the Pareto of the factors'
// influence on fuel consumption) orders "the scaled and normalized
// coefficients of a standard least-squares second-order polynomial fit";
// Figures 6-7 (fuel over motor power x engine size, and over i_0 x DOH) are
// sections of such a surface over two variables.
//
// The model is a full quadratic in normalized variables z in [-1, 1]^d
// (z = 2 (x - lo) / (hi - lo) - 1 for a physical variable x in [lo, hi]):
//   y = b0 + sum_i b_i z_i + sum_i b_ii z_i^2 + sum_{i<j} b_ij z_i z_j,
// 1 + 2d + d(d-1)/2 terms (d = 8: 45). Because every variable spans the same
// [-1, 1], the coefficients are directly comparable: a term's share of the
// sum of |b_t| over the non-constant terms is its "effect" in the Pareto.
//
// Fitting: ordinary linear least squares. The design matrix (one row per
// point, one column per term, canonical order below) has each column scaled
// to unit Euclidean norm (a zero column is left unscaled) and is solved with
// Eigen's ColPivHouseholderQR with rank threshold 1e-10; the coefficients are
// then unscaled. With fewer points than the full model needs, the fit falls
// back to a smaller model (see FitResponseSurface).
//
// Thread safety: values and pure functions.
#ifndef HEVSIZE_ENGINE_DESIGN_RESPONSE_SURFACE_H_
#define HEVSIZE_ENGINE_DESIGN_RESPONSE_SURFACE_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "engine/common/status.h"

namespace hevsize::engine {

struct ResponseTerm {
  // "1" (intercept), "motorp" (main effect), "motorp^2" (square),
  // "motorp*vdscale" (interaction), built from the variable names.
  std::string name;
  // Variables of the term: intercept i = j = -1; main effect i >= 0, j = -1;
  // square i == j; interaction i < j.
  int i = -1, j = -1;
  double coefficient = 0;  // b_t, for the normalized variables z.
  // 100 * |b_t| / sum_{t != intercept} |b_t|; 0 for the intercept, and 0 for
  // every term when all non-constant coefficients are 0.
  double effect_percent = 0;
};

struct ResponseSurface {
  // Which polynomial could be fitted with the points given.
  enum class Model {
    kFullQuadratic,   // 1 + 2d + d(d-1)/2 terms: mains, squares, interactions.
    kMainAndSquares,  // 1 + 2d terms: no interactions.
    kLinear,          // 1 + d terms.
  };
  Model model = Model::kFullQuadratic;
  int dimension = 0;
  std::vector<std::string> variable_names;  // dimension entries.

  // Canonical order: "1"; mains z_0..z_{d-1}; squares z_0^2..z_{d-1}^2 (if the
  // model has them); interactions z_i z_j, i < j, lexicographic
  // ((0,1), (0,2), ..., (1,2), ...) (full model only).
  std::vector<ResponseTerm> terms;

  // R^2 = 1 - SSE/SST, SST = sum (y - mean y)^2; when SST = 0 (constant
  // responses), R^2 = 1 if SSE = 0 else 0. "= 0" means at most
  // n (1e-12 max|y|)^2, so that rounding of a constant response does not make
  // a ratio of two ~1e-32 numbers.
  double r_squared = 0;
  // 1 - (1 - R^2)(n - 1)/(n - p) for n points and p terms. When n = p (an
  // interpolating fit, no residual degrees of freedom) it is undefined and
  // R^2 is reported instead.
  double adjusted_r_squared = 0;
  double rms_residual = 0;  // sqrt(SSE / n), in the units of y.
  int points = 0;           // n.

  // The fitted polynomial at z (dimension entries, HEVSIZE_CHECK).
  double Predict(const Eigen::VectorXd& z) const;

  // The terms except the intercept, sorted by |coefficient| descending, ties
  // in canonical order: the Pareto of the paper's Figure 5. Their
  // effect_percent sum to 100 (unless all coefficients are 0).
  std::vector<ResponseTerm> Pareto() const;
};

// "full-quadratic", "main-and-squares", "linear".
const char* ResponseModelName(ResponseSurface::Model m);

// Fits a response surface to n points: z is n x d (rows are points in
// [-1, 1]^d; not checked beyond finiteness), y has n entries.
// variable_names has d entries, or is empty for "x0", "x1", ...
// The model is the largest of full quadratic (needs n >= 1 + 2d + d(d-1)/2),
// main effects and squares (n >= 1 + 2d) and linear (n >= 1 + d) that the
// number of points allows. INVALID_ARGUMENT, with a message that says what
// was given and what is needed, when:
//   * d = 0, z and y disagree on n, or variable_names has the wrong size;
//   * z or y holds a NaN or an infinity (the message names the row);
//   * n < 1 + d (too few points even for the linear model);
//   * the design matrix of the chosen model is rank deficient (e.g. identical
//     points, or a variable with fewer than 3 distinct levels for the squares);
//     no further fallback is tried, since more points are what is missing.
StatusOr<ResponseSurface> FitResponseSurface(const Eigen::MatrixXd& z, const Eigen::VectorXd& y,
                                             const std::vector<std::string>& variable_names);

// The fitted response over variables a and b on an n_a x n_b grid of
// z_a, z_b in [-1, 1], the other variables held at `at` (dimension entries;
// its entries a and b are ignored): the data of the paper's Figures 6-7.
// Element (k, l) is Predict at z_a = -1 + 2k/(n_a - 1), z_b = -1 + 2l/(n_b - 1);
// a grid of one point along an axis sits at z = 0. Requires a != b, both in
// [0, dimension), n_a, n_b >= 1 (HEVSIZE_CHECK; callers validate).
Eigen::MatrixXd ResponseGrid(const ResponseSurface& rs, int a, int b, int n_a, int n_b,
                             const Eigen::VectorXd& at);

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_DESIGN_RESPONSE_SURFACE_H_
