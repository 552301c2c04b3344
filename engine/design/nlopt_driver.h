// Copyright 2026 The hevsize Authors.
//
// The one seam to NLopt (the only file that includes nlopt.hpp is
// nlopt_driver.cc). It runs a bound-constrained minimization with nonlinear
// inequality constraints c(x) <= 0 and turns every nlopt::result and every
// exception into an NloptOutcome value; nothing escapes as an exception.
//
//   LD_SLSQP  sequential quadratic programming (Kraft 1988), the open
//             equivalent of the paper's NLPQL; needs gradients.
//   LN_COBYLA derivative-free, linear approximations, handles the constraints.
//   LN_BOBYQA derivative-free, bound constraints only: the caller folds the
//             constraints into the objective as a penalty.
//
// Thread safety: RunNlopt may be called from several threads at once (each
// call has its own nlopt::opt); the callbacks run on the calling thread.
#ifndef HEVSIZE_ENGINE_DESIGN_NLOPT_DRIVER_H_
#define HEVSIZE_ENGINE_DESIGN_NLOPT_DRIVER_H_

#include <functional>
#include <string>
#include <vector>

namespace hevsize::engine {

enum class NloptAlgorithm { kSlsqp, kCobyla, kBobyqa };

enum class NloptOutcome {
  kSuccess,          // NLOPT_SUCCESS
  kStopValReached,   // NLOPT_STOPVAL_REACHED
  kFtolReached,      // NLOPT_FTOL_REACHED
  kXtolReached,      // NLOPT_XTOL_REACHED
  kMaxEvalReached,   // NLOPT_MAXEVAL_REACHED
  kMaxTimeReached,   // NLOPT_MAXTIME_REACHED
  kRoundoffLimited,  // NLOPT_ROUNDOFF_LIMITED / nlopt::roundoff_limited
  kForcedStop,       // the stop predicate fired (cancellation)
  kInvalidArgs,      // NLOPT_INVALID_ARGS / std::invalid_argument
  kOutOfMemory,      // NLOPT_OUT_OF_MEMORY / std::bad_alloc
  kFailure,          // NLOPT_FAILURE / std::runtime_error / anything else
};
const char* NloptOutcomeName(NloptOutcome o);  // "XTOL_REACHED", ...

struct NloptSettings {
  NloptAlgorithm algorithm = NloptAlgorithm::kSlsqp;
  std::vector<double> lower, upper, x0;  // same size n >= 1
  double xtol_abs = 1e-4;     // on every coordinate (the driver works in [0, 1])
  double ftol_rel = 1e-6;
  int max_evaluations = 100;  // objective calls
  double constraint_tolerance = 1e-6;
  double initial_step = 0.05; // derivative-free methods' first trust radius
};

// f(x); fill `grad` (size n) when it is non-null.
using NloptObjective = std::function<double(const std::vector<double>& x, std::vector<double>* grad)>;
// c(x) into `values` (size m); fill `jacobian` (m x n, row-major) when non-null.
using NloptConstraints =
    std::function<void(const std::vector<double>& x, std::vector<double>* values, std::vector<double>* jacobian)>;

struct NloptRunResult {
  NloptOutcome outcome = NloptOutcome::kFailure;
  std::string message;
  std::vector<double> x;  // the last point NLopt returned (its best)
  double f = 0;
  int evaluations = 0;    // objective calls
};

// Minimizes `objective` subject to `constraints` (m >= 0 of them; ignored for
// BOBYQA, which must get m = 0). `should_stop` is polled at every callback.
NloptRunResult RunNlopt(const NloptSettings& settings, int num_constraints, const NloptObjective& objective,
                        const NloptConstraints& constraints, const std::function<bool()>& should_stop);

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_DESIGN_NLOPT_DRIVER_H_
