// Copyright 2026 The hevsize Authors.
#include "engine/design/latin_hypercube.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "engine/common/check.h"
#include "engine/design/random.h"

// The search must not depend on whether the compiler fuses a*b+c into an FMA
// (GCC does not in ISO C++ mode; clang would within an expression). The code
// below also keeps products and sums in separate statements.
#if defined(__clang__)
#pragma STDC FP_CONTRACT OFF
#endif

namespace hevsize::engine {
namespace {

constexpr int kMaxIterations = 10000000;
constexpr int kMaxPhiP = 200;
// w(D) is tabulated for D below this (8 MB at most); larger D are computed.
constexpr int64_t kMaxTable = int64_t{1} << 20;

// n x d integer permutations, column-major: perm[j * n + i] = perm_j(i).
std::vector<int> RandomPermutations(int n, int d, SplitMix64& rng) {
  std::vector<int> perm(static_cast<size_t>(n) * d);
  std::vector<int> column(n);
  for (int j = 0; j < d; ++j) {
    for (int i = 0; i < n; ++i) column[i] = i;
    Shuffle(column, rng);
    std::copy(column.begin(), column.end(), perm.begin() + static_cast<size_t>(j) * n);
  }
  return perm;
}

Eigen::MatrixXd ToPoints(const std::vector<int>& perm, int n, int d) {
  Eigen::MatrixXd x(n, d);
  const double dn = n;
  for (int j = 0; j < d; ++j) {
    for (int i = 0; i < n; ++i) x(i, j) = (perm[static_cast<size_t>(j) * n + i] + 0.5) / dn;
  }
  return x;
}

// The phi_p search state of the header's algorithm.
class PhiPSearch {
 public:
  PhiPSearch(std::vector<int> perm, int n, int d, int p) : perm_(std::move(perm)), n_(n), d_(d), p_(p) {
    dist_.assign(static_cast<size_t>(n) * n, 0);
    int64_t d_min = std::numeric_limits<int64_t>::max();
    for (int i = 0; i < n; ++i) {
      for (int k = i + 1; k < n; ++k) {
        int64_t s = 0;
        for (int j = 0; j < d; ++j) {
          const int64_t t = At(i, j) - At(k, j);
          s += t * t;
        }
        dist_[Index(i, k)] = s;
        dist_[Index(k, i)] = s;
        d_min = std::min(d_min, s);
      }
    }
    d_ref_ = n >= 2 ? static_cast<double>(d_min) : 1.0;
    const int64_t d_max = static_cast<int64_t>(d) * (n - 1) * (n - 1);
    const int64_t table_size = std::min(d_max + 1, kMaxTable);
    table_.resize(static_cast<size_t>(table_size));
    for (int64_t x = 1; x < table_size; ++x) table_[static_cast<size_t>(x)] = Compute(x);
  }

  // Change of sum w(D) when perm_j(i1) and perm_j(i2) are swapped.
  double SwapDelta(int i1, int i2, int j) const {
    const int64_t a = At(i1, j), b = At(i2, j);
    double delta = 0;
    for (int k = 0; k < n_; ++k) {
      if (k == i1 || k == i2) continue;
      const int64_t change = Change(a, b, At(k, j));
      const int64_t d1 = dist_[Index(i1, k)], d2 = dist_[Index(i2, k)];
      const double t1 = W(d1 + change) - W(d1);
      const double t2 = W(d2 - change) - W(d2);
      delta += t1;
      delta += t2;
    }
    return delta;
  }

  void ApplySwap(int i1, int i2, int j) {
    const int64_t a = At(i1, j), b = At(i2, j);
    for (int k = 0; k < n_; ++k) {
      if (k == i1 || k == i2) continue;
      const int64_t change = Change(a, b, At(k, j));
      dist_[Index(i1, k)] += change;
      dist_[Index(k, i1)] += change;
      dist_[Index(i2, k)] -= change;
      dist_[Index(k, i2)] -= change;
    }
    std::swap(perm_[static_cast<size_t>(j) * n_ + i1], perm_[static_cast<size_t>(j) * n_ + i2]);
  }

  const std::vector<int>& perm() const { return perm_; }

 private:
  int64_t At(int i, int j) const { return perm_[static_cast<size_t>(j) * n_ + i]; }
  size_t Index(int i, int k) const { return static_cast<size_t>(i) * n_ + k; }

  // Change of D(i1, k) when row i1's entry in a column goes from a to b:
  // (b - c)^2 - (a - c)^2. D(i2, k) changes by its negative.
  static int64_t Change(int64_t a, int64_t b, int64_t c) {
    const int64_t new_sq = (b - c) * (b - c);
    const int64_t old_sq = (a - c) * (a - c);
    return new_sq - old_sq;
  }

  double W(int64_t x) const {
    return x < static_cast<int64_t>(table_.size()) ? table_[static_cast<size_t>(x)] : Compute(x);
  }

  // (x / d_ref)^(-p/2) by exponentiation by squaring (and a sqrt for odd p):
  // correctly rounded operations only.
  double Compute(int64_t x) const {
    const double r = static_cast<double>(x) / d_ref_;
    double power = 1, base = r;
    for (int k = p_ / 2; k > 0; k >>= 1) {
      if (k & 1) power *= base;
      base *= base;
    }
    if (p_ & 1) power *= std::sqrt(r);
    return 1.0 / power;
  }

  std::vector<int> perm_;
  int n_, d_, p_;
  std::vector<int64_t> dist_;  // n x n squared distances in units of (1/n)^2.
  double d_ref_ = 1;
  std::vector<double> table_;  // table_[x] = w(x); table_[0] is unused.
};

}  // namespace

Status ValidateLhsOptions(const LhsOptions& o, std::string_view field_prefix) {
  auto bad = [field_prefix](const char* field, int value, const std::string& constraint) {
    return InvalidArgumentError(std::string(field_prefix) + field + " = " + std::to_string(value) +
                                " violates " + constraint);
  };
  if (o.iterations < 0 || o.iterations > kMaxIterations) {
    return bad("iterations", o.iterations, "0 <= iterations <= " + std::to_string(kMaxIterations));
  }
  if (o.phi_p < 1 || o.phi_p > kMaxPhiP) {
    return bad("phi_p", o.phi_p, "1 <= phi_p <= " + std::to_string(kMaxPhiP));
  }
  return OkStatus();
}

Eigen::MatrixXd RandomLatinHypercube(int n, int d, uint64_t seed) {
  HEVSIZE_CHECK(n >= 1 && d >= 1) << "RandomLatinHypercube(n = " << n << ", d = " << d << ")";
  SplitMix64 rng(seed);
  return ToPoints(RandomPermutations(n, d, rng), n, d);
}

Eigen::MatrixXd OptimalLatinHypercube(int n, int d, uint64_t seed, const LhsOptions& options) {
  HEVSIZE_CHECK(n >= 1 && d >= 1) << "OptimalLatinHypercube(n = " << n << ", d = " << d << ")";
  const Status valid = ValidateLhsOptions(options);
  HEVSIZE_CHECK(valid.ok()) << valid.ToString();
  SplitMix64 rng(seed);
  std::vector<int> perm = RandomPermutations(n, d, rng);
  if (n < 3 || options.iterations == 0) return ToPoints(perm, n, d);  // n <= 2: every swap is neutral.
  PhiPSearch search(std::move(perm), n, d, options.phi_p);
  for (int it = 0; it < options.iterations; ++it) {
    const int j = static_cast<int>(rng.Below(static_cast<uint64_t>(d)));
    const int i1 = static_cast<int>(rng.Below(static_cast<uint64_t>(n)));
    int i2 = static_cast<int>(rng.Below(static_cast<uint64_t>(n - 1)));
    if (i2 >= i1) ++i2;
    if (search.SwapDelta(i1, i2, j) < 0) search.ApplySwap(i1, i2, j);
  }
  return ToPoints(search.perm(), n, d);
}

double MinPairwiseDistance(const Eigen::MatrixXd& points) {
  const Eigen::Index n = points.rows();
  double min_sq = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index k = i + 1; k < n; ++k) {
      const double sq = (points.row(i) - points.row(k)).squaredNorm();
      min_sq = std::min(min_sq, sq);
    }
  }
  return std::sqrt(min_sq);
}

double PhiP(const Eigen::MatrixXd& points, int p) {
  HEVSIZE_CHECK(p >= 1) << "PhiP(p = " << p << ")";
  const Eigen::Index n = points.rows();
  if (n < 2) return 0;
  const double d_min = MinPairwiseDistance(points);
  if (!(d_min > 0)) return std::numeric_limits<double>::infinity();
  double sum = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index k = i + 1; k < n; ++k) {
      const double dist = (points.row(i) - points.row(k)).norm();
      sum += std::pow(d_min / dist, p);
    }
  }
  return std::pow(sum, 1.0 / p) / d_min;
}

}  // namespace hevsize::engine
