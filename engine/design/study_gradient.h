// Copyright 2026 The hevsize Authors.
//
// The finite differences of the study's optimizer (engine/design/study.h),
// in normalized variables u in [0, 1]^d:
//  * the objective's gradient from DP fuel values: the stencil of points
//      u + h e_f (clamped to 1) and, central, u - h e_f (clamped to 0),
//    and the gradient from their (penalized) values:
//      g_f = (f+ - f-)/(h+ + h-)                       both sides alike, or an infeasible centre
//      g_f = (f+ - f0)/h+  or  (f0 - f-)/h-            feasible centre, one side infeasible:
//                                                      the one-sided difference from the feasible side
//    (forward differences: f- = f0 and h- = 0);
//  * the constraint Jacobian by central differences of the cheap constraint
//    functions, J[c*d + f] = (c(u + s e_f) - c(u - s e_f))/(u+_f - u-_f), each
//    side clamped to [0, 1].
//
// Thread safety: pure functions; the Jacobian calls `constraints` on the
// calling thread.
#ifndef HEVSIZE_ENGINE_DESIGN_STUDY_GRADIENT_H_
#define HEVSIZE_ENGINE_DESIGN_STUDY_GRADIENT_H_

#include <functional>
#include <vector>

namespace hevsize::engine {

// The points of one finite-difference gradient at u.
struct FiniteDifferenceStencil {
  bool central = true;
  // In evaluation order: for f = 0 .. d-1 the plus point, then (central) the
  // minus point; d or 2d points.
  std::vector<std::vector<double>> points;
  std::vector<double> up;    // u_f of the plus point of f (min(u_f + h, 1))
  std::vector<double> down;  // u_f of the minus point (max(u_f - h, 0); u_f when forward)
};

// The stencil of step `step` > 0 at `u` (coordinates in [0, 1]).
FiniteDifferenceStencil MakeFiniteDifferenceStencil(const std::vector<double>& u, double step, bool central);

// The objective at one point of the stencil (or its centre).
struct FiniteDifferenceSample {
  double value = 0;       // penalized objective
  bool feasible = false;  // performance and DP feasible
};

// The gradient (size d) at u from the centre and the stencil's samples,
// `sides` in the order of stencil.points.
std::vector<double> FiniteDifferenceGradient(const FiniteDifferenceStencil& stencil, const std::vector<double>& u,
                                             const FiniteDifferenceSample& center,
                                             const std::vector<FiniteDifferenceSample>& sides);

// m constraint values at a point u into out[0 .. m-1].
using ConstraintVectorFunction = std::function<void(const std::vector<double>& u, double* out)>;

// The m x d Jacobian (row-major, into `jacobian`, size m*d) by central
// differences of step `step` at u. Calls `constraints` 2d times, plus then
// minus point for f = 0 .. d-1.
void ConstraintJacobian(const std::vector<double>& u, double step, int m, const ConstraintVectorFunction& constraints,
                        std::vector<double>* jacobian);

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_DESIGN_STUDY_GRADIENT_H_
