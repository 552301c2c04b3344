// Copyright 2026 The hevsize Authors.
//
// Latin hypercube designs of experiments (paper section 4: the DOE that
// explores the sizing space before NLPQL is "based on Optimal Latin Hypercube
// sampling").
//
// A Latin hypercube of n points in [0,1]^d divides every axis into n equal
// strata and puts exactly one point in each stratum of each axis. Here the
// points sit at the stratum centres,
//     x_ij = (perm_j(i) + 0.5) / n,   i = 0..n-1 (point), j = 0..d-1 (axis),
// so a design is fully described by d integer permutations perm_j of
// {0, ..., n-1}. Rows of the returned matrices are points, columns axes; map
// them to physical ranges with lo + (hi - lo) * x, or to the normalized
// variables of engine/design/response_surface.h with z = 2x - 1.
//
// Optimal LHS: a random LHS can leave points close together and regions
// empty. OptimalLatinHypercube() improves the space filling by minimizing the
// Morris-Mitchell criterion
//     phi_p(X) = ( sum_{i<j} d_ij^-p )^(1/p),   d_ij = ||x_i - x_j||_2,
// (M. D. Morris and T. J. Mitchell, "Exploratory designs for computational
// experiments", J. Statist. Plann. Inference 43 (1995) 381-402). For large p
// phi_p -> 1 / (min_{i<j} d_ij), so minimizing phi_p maximizes the smallest
// distance (maximin), while breaking ties by the number of pairs at that
// distance and then by the next distances.
//
// Algorithm (a greedy element-exchange local search):
//   1. Start from RandomLatinHypercube(n, d, seed); the same SplitMix64
//      stream then drives the search.
//   2. Repeat options.iterations times: draw a column j (Below(d)) and two
//      distinct rows i1 != i2 (Below(n), then Below(n-1) shifted past i1), and
//      evaluate the change of sum d^-p caused by swapping perm_j(i1) and
//      perm_j(i2). Such a swap keeps every column a permutation (the
//      Latin property), and only the 2(n-2) distances from rows i1 and i2 to
//      the others change (d_{i1,i2} does not), so a candidate costs O(n).
//   3. Keep the swap if it strictly decreases the criterion.
// The exchange move is Morris & Mitchell's; their simulated annealing
// schedule and the enhanced stochastic evolutionary (ESE) algorithm of
// R. Jin, W. Chen and A. Sudjianto ("An efficient algorithm for constructing
// optimal design of computer experiments", J. Statist. Plann. Inference 134
// (2005) 268-287) accept some worsening swaps to escape local optima. For the
// budgets used here (thousands of candidates) they were measured worse than
// greedy acceptance (a prototype with the same move and candidate count;
// n = 40, d = 8, mean over seeds 1..10 of the minimum distance, random LHS
// 0.434):
//                               2000 candidates  20000  200000
//   greedy (this file)               0.788       0.872   0.911
//   ESE (J = 50, M = 100)            0.710       0.857   0.906
//   linearly cooled threshold        0.75-0.78   0.83-0.85
// (ESE does not even finish its first temperature-update cycle of
// M * J = 5000 candidates within the default budget.)
//
// Determinism: the search state is integer only. Squared distances are kept
// in units of (1/n)^2, where they are exact integers D_ij = sum_k
// (perm_k(i) - perm_k(j))^2 >= d. The criterion is evaluated on
// w(D) = (D / D_ref)^(-p/2), D_ref = the smallest D of the starting design,
// by exponentiation by squaring (plus one sqrt for odd p): only correctly
// rounded IEEE operations (*, /, sqrt), summed in a fixed order, and no FMA
// contraction. Hence the same (n, d, seed, options) give bit-identical
// designs on every machine, compiler and standard library (checked: GCC 12
// and clang at -O0 to -O3 -march=native -ffp-contract=fast, and an
// independent Python re-implementation, give the same golden design; do not
// build with -ffast-math, which may reorder the sums). Dividing by D_ref
// rescales phi_p by a constant and keeps w <= 1 in the starting design; as
// the sum only decreases, accepted states stay finite for p up to 200, and a
// candidate whose w overflows to +inf is simply rejected. For n <= 2 every
// swap is neutral and the random design is returned.
//
// Cost: O(n^2 d) to start, O(n) per iteration, 8 n^2 bytes of memory for the
// distance matrix (n = 1000: 8 MB). n = 40, d = 8, 2000 iterations: under
// 1 ms (tests/engine/design/latin_hypercube_test.cc prints the timing).
//
// Thread safety: pure functions.
#ifndef HEVSIZE_ENGINE_DESIGN_LATIN_HYPERCUBE_H_
#define HEVSIZE_ENGINE_DESIGN_LATIN_HYPERCUBE_H_

#include <cstdint>
#include <string_view>

#include <Eigen/Core>

#include "engine/common/status.h"

namespace hevsize::engine {

struct LhsOptions {
  // Candidate exchanges (column swaps of two rows) evaluated by the greedy
  // search above; each costs O(n). 0 returns the random LHS unchanged.
  // Range [0, 1e7]. Default 2000: for n = 40, d = 8 it raises the minimum
  // distance from about 0.43 to about 0.79 (of a cube of side 1).
  int iterations = 2000;

  // Exponent p of the Morris-Mitchell phi_p criterion. Larger p weighs the
  // closest pair more (p -> inf is maximin); Morris & Mitchell use p in
  // {1, 2, 5, 10, 20, 50, 100}. Range [1, 200]. Default 50.
  int phi_p = 50;
};

// OK, or INVALID_ARGUMENT naming the field and its constraint, e.g.
// "LhsOptions::iterations = -1 violates 0 <= iterations <= 10000000".
// `field_prefix` names the fields instead of "LhsOptions::" (ValidateStudySpec:
// "spec.lhs.").
Status ValidateLhsOptions(const LhsOptions& options, std::string_view field_prefix = "LhsOptions::");

// n points in [0,1]^d (rows) at the centres of the n strata of every axis:
// x_ij = (perm_j(i) + 0.5) / n, with perm_0, perm_1, ... drawn in that order
// by Shuffle() of the identity from one SplitMix64(seed). n >= 1, d >= 1
// (HEVSIZE_CHECK; callers validate).
Eigen::MatrixXd RandomLatinHypercube(int n, int d, uint64_t seed);

// Optimal (space-filling) LHS: RandomLatinHypercube(n, d, seed) improved by
// the greedy exchange search above. Still a Latin hypercube on the same
// stratum centres. Deterministic for (n, d, seed, options) on every machine.
// n >= 1, d >= 1 and a valid `options` (HEVSIZE_CHECK; callers validate).
Eigen::MatrixXd OptimalLatinHypercube(int n, int d, uint64_t seed, const LhsOptions& options = {});

// The smallest Euclidean distance between two rows; +inf for fewer than two
// rows. 0 when two rows coincide.
double MinPairwiseDistance(const Eigen::MatrixXd& points);

// phi_p = (sum_{i<j} d_ij^-p)^(1/p) over the rows, computed as
// (1/d_min) * (sum (d_min/d_ij)^p)^(1/p) so that it neither overflows nor
// underflows. 0 for fewer than two rows, +inf when two rows coincide.
// p >= 1 (HEVSIZE_CHECK). A report quantity: it uses std::pow, so its last
// bits may differ between math libraries (the optimizer does not use it).
double PhiP(const Eigen::MatrixXd& points, int p);

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_DESIGN_LATIN_HYPERCUBE_H_
