// Copyright 2026 The hevsize Authors.
//
// The only file of hevsize that includes nlopt.hpp.
#include "engine/design/nlopt_driver.h"

#include <cmath>
#include <limits>
#include <new>
#include <stdexcept>

#include <nlopt.hpp>

#include "engine/common/check.h"

namespace hevsize::engine {

const char* NloptOutcomeName(NloptOutcome o) {
  switch (o) {
    case NloptOutcome::kSuccess: return "SUCCESS";
    case NloptOutcome::kStopValReached: return "STOPVAL_REACHED";
    case NloptOutcome::kFtolReached: return "FTOL_REACHED";
    case NloptOutcome::kXtolReached: return "XTOL_REACHED";
    case NloptOutcome::kMaxEvalReached: return "MAXEVAL_REACHED";
    case NloptOutcome::kMaxTimeReached: return "MAXTIME_REACHED";
    case NloptOutcome::kRoundoffLimited: return "ROUNDOFF_LIMITED";
    case NloptOutcome::kForcedStop: return "FORCED_STOP";
    case NloptOutcome::kInvalidArgs: return "INVALID_ARGS";
    case NloptOutcome::kOutOfMemory: return "OUT_OF_MEMORY";
    case NloptOutcome::kFailure: return "FAILURE";
  }
  return "FAILURE";
}

namespace {

NloptOutcome FromResult(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS: return NloptOutcome::kSuccess;
    case nlopt::STOPVAL_REACHED: return NloptOutcome::kStopValReached;
    case nlopt::FTOL_REACHED: return NloptOutcome::kFtolReached;
    case nlopt::XTOL_REACHED: return NloptOutcome::kXtolReached;
    case nlopt::MAXEVAL_REACHED: return NloptOutcome::kMaxEvalReached;
    case nlopt::MAXTIME_REACHED: return NloptOutcome::kMaxTimeReached;
    case nlopt::ROUNDOFF_LIMITED: return NloptOutcome::kRoundoffLimited;
    case nlopt::FORCED_STOP: return NloptOutcome::kForcedStop;
    case nlopt::INVALID_ARGS: return NloptOutcome::kInvalidArgs;
    case nlopt::OUT_OF_MEMORY: return NloptOutcome::kOutOfMemory;
    case nlopt::FAILURE: return NloptOutcome::kFailure;
    default: return NloptOutcome::kFailure;
  }
}

struct CallbackData {
  const NloptObjective* objective = nullptr;
  const NloptConstraints* constraints = nullptr;
  const std::function<bool()>* should_stop = nullptr;
  int n = 0;
  int m = 0;
  int evaluations = 0;
  std::vector<double> x, grad, values, jacobian;
  // The best finite objective value seen, for runs that end in an exception.
  std::vector<double> best_x;
  double best_f = std::numeric_limits<double>::quiet_NaN();
};

double ObjectiveThunk(unsigned n, const double* x, double* grad, void* data) {
  auto* d = static_cast<CallbackData*>(data);
  if ((*d->should_stop)()) throw nlopt::forced_stop();
  d->x.assign(x, x + n);
  ++d->evaluations;
  double f;
  if (grad == nullptr) {
    f = (*d->objective)(d->x, nullptr);
  } else {
    d->grad.assign(n, 0.0);
    f = (*d->objective)(d->x, &d->grad);
    for (double g : d->grad) {
      if (!std::isfinite(g)) throw std::runtime_error("the objective's gradient is not finite");
    }
    std::copy(d->grad.begin(), d->grad.end(), grad);
  }
  // NLopt would carry on (and even report XTOL_REACHED) with NaN values.
  if (!std::isfinite(f)) throw std::runtime_error("the objective returned a non-finite value");
  if (!(f >= d->best_f)) {  // also when best_f is NaN (none yet)
    d->best_f = f;
    d->best_x = d->x;
  }
  return f;
}

void ConstraintsThunk(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
  auto* d = static_cast<CallbackData*>(data);
  if ((*d->should_stop)()) throw nlopt::forced_stop();
  d->x.assign(x, x + n);
  d->values.assign(m, 0.0);
  if (grad == nullptr) {
    (*d->constraints)(d->x, &d->values, nullptr);
  } else {
    d->jacobian.assign(static_cast<size_t>(m) * n, 0.0);
    (*d->constraints)(d->x, &d->values, &d->jacobian);
    std::copy(d->jacobian.begin(), d->jacobian.end(), grad);
  }
  std::copy(d->values.begin(), d->values.end(), result);
}

}  // namespace

NloptRunResult RunNlopt(const NloptSettings& s, int num_constraints, const NloptObjective& objective,
                        const NloptConstraints& constraints, const std::function<bool()>& should_stop) {
  const int n = static_cast<int>(s.x0.size());
  HEVSIZE_CHECK(n >= 1 && s.lower.size() == s.x0.size() && s.upper.size() == s.x0.size());
  HEVSIZE_CHECK(s.algorithm != NloptAlgorithm::kBobyqa || num_constraints == 0)
      << "BOBYQA takes no nonlinear constraints";
  NloptRunResult out;
  out.x = s.x0;
  CallbackData data;
  data.objective = &objective;
  data.constraints = &constraints;
  data.should_stop = &should_stop;
  data.n = n;
  data.m = num_constraints;
  bool ended_by_exception = true;
  try {
    const nlopt::algorithm alg = s.algorithm == NloptAlgorithm::kSlsqp    ? nlopt::LD_SLSQP
                                 : s.algorithm == NloptAlgorithm::kCobyla ? nlopt::LN_COBYLA
                                                                          : nlopt::LN_BOBYQA;
    nlopt::opt opt(alg, static_cast<unsigned>(n));
    opt.set_lower_bounds(s.lower);
    opt.set_upper_bounds(s.upper);
    opt.set_min_objective(ObjectiveThunk, &data);
    if (num_constraints > 0) {
      const std::vector<double> tol(num_constraints, s.constraint_tolerance);
      opt.add_inequality_mconstraint(ConstraintsThunk, &data, tol);
    }
    opt.set_xtol_abs(s.xtol_abs);
    opt.set_ftol_rel(s.ftol_rel);
    opt.set_maxeval(s.max_evaluations);
    if (s.algorithm != NloptAlgorithm::kSlsqp) opt.set_initial_step(s.initial_step);
    std::vector<double> x = s.x0;
    double f = 0;
    const nlopt::result r = opt.optimize(x, f);
    out.outcome = FromResult(r);
    out.x = x;
    out.f = f;
    out.message = std::string("NLopt ") + NloptOutcomeName(out.outcome);
    ended_by_exception = false;
  } catch (const nlopt::forced_stop&) {
    out.outcome = NloptOutcome::kForcedStop;
    out.message = "stopped on request";
  } catch (const nlopt::roundoff_limited&) {
    out.outcome = NloptOutcome::kRoundoffLimited;
    out.message = "NLopt: roundoff limited the progress";
  } catch (const std::invalid_argument& e) {
    out.outcome = NloptOutcome::kInvalidArgs;
    out.message = std::string("NLopt: invalid arguments: ") + e.what();
  } catch (const std::bad_alloc&) {
    out.outcome = NloptOutcome::kOutOfMemory;
    out.message = "NLopt: out of memory";
  } catch (const std::exception& e) {
    out.outcome = NloptOutcome::kFailure;
    out.message = std::string("NLopt failure: ") + e.what();
  }
  if (ended_by_exception) {
    // Ended by an exception: report the best point seen (x0 and NaN if none).
    if (!data.best_x.empty()) out.x = data.best_x;
    out.f = data.best_f;
  }
  out.evaluations = data.evaluations;
  return out;
}

}  // namespace hevsize::engine
