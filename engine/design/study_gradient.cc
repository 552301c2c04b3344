// Copyright 2026 The hevsize Authors.
#include "engine/design/study_gradient.h"

#include <algorithm>

#include "engine/common/check.h"

namespace hevsize::engine {

FiniteDifferenceStencil MakeFiniteDifferenceStencil(const std::vector<double>& u, double step, bool central) {
  const int d = static_cast<int>(u.size());
  FiniteDifferenceStencil s;
  s.central = central;
  s.up.resize(d);
  s.down.resize(d);
  s.points.reserve(central ? 2 * d : d);
  for (int f = 0; f < d; ++f) {
    std::vector<double> p = u, m = u;
    p[f] = std::min(u[f] + step, 1.0);
    m[f] = central ? std::max(u[f] - step, 0.0) : u[f];
    s.up[f] = p[f];
    s.down[f] = m[f];
    s.points.push_back(std::move(p));
    if (central) s.points.push_back(std::move(m));
  }
  return s;
}

std::vector<double> FiniteDifferenceGradient(const FiniteDifferenceStencil& stencil, const std::vector<double>& u,
                                             const FiniteDifferenceSample& center,
                                             const std::vector<FiniteDifferenceSample>& sides) {
  const int d = static_cast<int>(u.size());
  HEVSIZE_CHECK(sides.size() == stencil.points.size()) << sides.size() << " samples for " << stencil.points.size()
                                                       << " points";
  std::vector<double> grad(d);
  const double f0 = center.value;
  for (int f = 0; f < d; ++f) {
    const FiniteDifferenceSample& rp = sides[stencil.central ? 2 * f : f];
    const FiniteDifferenceSample& rm = stencil.central ? sides[2 * f + 1] : center;
    const double fp = rp.value, fm = rm.value;
    const double hp = stencil.up[f] - u[f], hm = u[f] - stencil.down[f];
    // A feasible centre with one infeasible side: the one-sided difference
    // from the feasible side (the penalty would mislead). Otherwise (both
    // sides alike, or an infeasible centre): the central difference of the
    // penalized values, consistent at all points.
    double g;
    if (center.feasible && rp.feasible != rm.feasible && hp > 0 && hm > 0) {
      g = rp.feasible ? (fp - f0) / hp : (f0 - fm) / hm;
    } else {
      g = (hp + hm) > 0 ? (fp - fm) / (hp + hm) : 0.0;
    }
    grad[f] = g;
  }
  return grad;
}

void ConstraintJacobian(const std::vector<double>& u, double step, int m, const ConstraintVectorFunction& constraints,
                        std::vector<double>* jacobian) {
  const int d = static_cast<int>(u.size());
  HEVSIZE_CHECK(jacobian->size() >= static_cast<size_t>(m) * d) << "Jacobian of size " << jacobian->size();
  std::vector<double> cp(m), cm(m);
  for (int f = 0; f < d; ++f) {
    std::vector<double> p = u, q = u;
    p[f] = std::min(u[f] + step, 1.0);
    q[f] = std::max(u[f] - step, 0.0);
    constraints(p, cp.data());
    constraints(q, cm.data());
    for (int c = 0; c < m; ++c) (*jacobian)[c * d + f] = (cp[c] - cm[c]) / (p[f] - q[f]);
  }
}

}  // namespace hevsize::engine
