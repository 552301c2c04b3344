// Copyright 2026 The hevsize Authors.
#include "engine/design/study.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <memory>

#include "engine/common/format.h"
#include "engine/design/latin_hypercube.h"
#include "engine/design/free_variables.h"
#include "engine/design/nlopt_driver.h"
#include "engine/design/study_gradient.h"
#include "engine/design/study_termination.h"
#include "engine/powertrain/powertrain.h"

namespace hevsize::engine {

const char* StudyPhaseName(StudyPhase p) {
  switch (p) {
    case StudyPhase::kBaseline: return "baseline";
    case StudyPhase::kDoe: return "doe";
    case StudyPhase::kOptimizer: return "optimizer";
    case StudyPhase::kFinalCheck: return "final-check";
  }
  return "unknown";
}

namespace {

constexpr double kConstraintJacobianStep = 1e-4;  // normalized; the checks are smooth and cheap
constexpr double kCycleDeficitScaleN = 10000.0;

using DesignKey = DesignBits;
DesignKey KeyOf(const DesignVariables& d) { return BitsOf(d); }

// The scaled cycle constraint of one cycle's report (<= 0 holds). paper-2012
// (no trace): the largest force deficit / 10 kN, as always. Other profiles
// (model spec section 12): the achievable trace's distance shortfall over its
// bound, relative to the bound (at least 0.1 %): (shortfall - bound) /
// max(bound, 0.1); 1 when the truck cannot move at some stage; and the
// achieved trace's own force deficit when that is positive (a braking stage
// that over-speeds the motor in every gear), whichever is worse.
double ScaledCycleConstraint(const PerformanceReport& r, const PerformanceBounds& b) {
  const double force = r.cycle.max_force_deficit_n / kCycleDeficitScaleN;
  if (!r.trace) return force;
  if (r.trace->cannot_move) return std::max(1.0, force);
  const double shortfall = (r.trace->distance_shortfall_percent - b.trace_shortfall_max_percent) /
                           std::max(b.trace_shortfall_max_percent, 0.1);
  return force > 0 ? std::max(shortfall, force) : shortfall;
}

ConstraintEvaluation CheckTruck(const ModelParameters& params, const std::vector<DriveCycle>& cycles,
                                const DesignVariables& d) {
  ConstraintEvaluation e;
  auto pt = Powertrain::Create(params, d);
  HEVSIZE_CHECK(pt.ok()) << pt.status().ToString();  // the spec keeps designs inside the model bounds
  const PerformanceBounds& b = params.bounds;
  std::vector<PerformanceReport> reports;
  reports.reserve(cycles.size());
  for (const DriveCycle& c : cycles) reports.push_back(EvaluatePerformance(*pt, &c));
  // The worst cycle's followability stands for all.
  size_t worst = 0;
  for (size_t i = 1; i < reports.size(); ++i) {
    if (ScaledCycleConstraint(reports[i], b) > ScaledCycleConstraint(reports[worst], b)) worst = i;
  }
  const PerformanceReport& r = reports[worst];
  e.checks = r.checks;
  e.ok = true;
  for (const PerformanceReport& rep : reports) e.ok = e.ok && rep.feasible;
  std::vector<std::string> v;
  for (const PerformanceReport& rep : reports) {
    for (const std::string& s : rep.violations) {
      if (std::find(v.begin(), v.end(), s) == v.end()) v.push_back(s);
    }
  }
  for (size_t i = 0; i < v.size(); ++i) e.violations += (i ? "; " : "") + v[i];
  const double accel = std::isfinite(r.accel_time_s) ? r.accel_time_s : 3 * b.accel_time_max_s;
  e.scaled[0] = (r.doh - b.doh_max) / b.doh_max;
  e.scaled[1] = (b.top_speed_min_m_s - r.top_speed_m_s) / std::max(b.top_speed_min_m_s, 1.0);
  e.scaled[2] = (std::min(accel, 3 * b.accel_time_max_s) - b.accel_time_max_s) / b.accel_time_max_s;
  e.scaled[3] = (b.grade_min - r.grade) / std::max(std::abs(b.grade_min), 0.01);
  e.scaled[4] = ScaledCycleConstraint(r, b);
  return e;
}

class StudyRunner {
 public:
  StudyRunner(const StudySpec& spec, const ConstraintEvaluator& constraints, const StudyCostModel& cost_model,
              const BatchEvaluator& evaluator, const StudyProgress& progress, const CancellationToken* cancel)
      : spec_(spec),
        constraints_(constraints),
        cost_model_(cost_model),
        evaluator_(evaluator),
        progress_(progress),
        cancel_(cancel),
        tco_(spec.objective == StudyObjective::kTco),
        scale_(tco_ ? FuelCostPerLPer100Km(spec.cost) : 1.0),
        vars_(spec),
        free_(vars_.indices()) {
    result_.objective = spec.objective;
    for (int i : free_) result_.free_variables.push_back(DesignVariableInfos()[i].name);
  }

  StudyResult Run();

 private:
  DesignVariables DesignAt(const std::vector<double>& u) const { return vars_.DesignAt(u); }

  ConstraintEvaluation CheckPerformance(const DesignVariables& d) const { return constraints_(d); }
  std::array<double, kNumStudyConstraints> ScaledConstraints(const DesignVariables& d) const {
    return constraints_(d).scaled;
  }

  struct Request {
    DesignVariables design;
    StudyPhase phase;
    int iteration;
    bool line_search;
    bool gradient_point;
  };
  // Evaluates a batch (performance first, then one evaluator call for the
  // feasible new ones); returns the record index of each request.
  std::vector<int> EvaluateBatch(const std::vector<Request>& requests);

  double PenalizedObjective(const EvaluationRecord& r) const {
    if (r.feasible) return r.minimized;
    double violation = 0;
    for (double c : r.constraints) violation += std::max(c, 0.0);
    if (r.performance_ok) violation = std::max(violation, 1.0);  // DP infeasible
    // scale_ = 1 (fuel): penalty * 1.0 is exact, the fuel study is unchanged.
    return reference_objective_ + spec_.penalty * scale_ * violation;
  }

  void Emit(StudyEvent::Type type, const EvaluationRecord* rec = nullptr, std::string message = "") {
    if (!progress_) return;
    StudyEvent e;
    e.type = type;
    e.phase = phase_;
    e.iteration = iteration_;
    e.evaluations_done = static_cast<int>(result_.evaluations.size());
    e.evaluations_planned = planned_;
    e.has_best = best_index_ >= 0;
    e.best_objective = best_index_ >= 0 ? result_.evaluations[best_index_].objective : 0.0;
    e.evaluation = rec;
    e.message = std::move(message);
    progress_(e);
  }

  // The DP's grid error estimate against the finite-difference
  // signal. For each free variable whose two stencil points (plus and minus,
  // or plus and the centre for forward differences) are feasible, the signal
  // is |f(x+h) - f(x-h)|/2 in L/100 km and the noise the larger of the two
  // points' DpOutcome::objective_error_estimate; a variable whose noise
  // exceeds its signal gets a warning in result.warnings and the iteration's
  // event message. Zero estimates (an evaluator without them) never warn.
  void WarnIfGridErrorExceedsSignal(const FiniteDifferenceStencil& stencil, const EvaluationRecord& center,
                                    const std::vector<int>& idx) {
    std::string names;
    double worst_noise = 0, worst_signal = 0;
    for (size_t f = 0; f < free_.size(); ++f) {
      const EvaluationRecord& rp = result_.evaluations[idx[1 + (stencil.central ? 2 * f : f)]];
      const EvaluationRecord& rm = stencil.central ? result_.evaluations[idx[2 + 2 * f]] : center;
      if (!rp.feasible || !rm.feasible) continue;
      const double signal = std::abs(rp.objective - rm.objective) / 2;
      const double noise = std::max(rp.dp.objective_error_estimate, rm.dp.objective_error_estimate);
      if (!(noise > signal)) continue;
      names += (names.empty() ? "" : ", ") + result_.free_variables[f];
      if (noise - signal > worst_noise - worst_signal) {
        worst_noise = noise;
        worst_signal = signal;
      }
    }
    if (names.empty()) return;
    char figures[160];
    std::snprintf(figures, sizeof figures, " (largest: estimate %.4g L/100 km vs signal %.4g L/100 km)", worst_noise,
                  worst_signal);
    pending_warning_ = "iteration " + std::to_string(iteration_) +
                       ": the DP's grid error estimate exceeds the finite-difference signal |f(x+h)-f(x-h)|/2 of " +
                       names + figures + "; the gradient is grid noise there (refine dp.soc_step or raise fd_step)";
    result_.warnings.push_back(pending_warning_);
  }

  DesignSummary Summarize(int index) const {
    DesignSummary s;
    if (index < 0) return s;
    const EvaluationRecord& r = result_.evaluations[index];
    s.available = true;
    s.design = r.design;
    s.feasible = r.feasible;
    s.objective = r.objective;
    s.fuel_g = r.dp.fuel_g;
    s.cost = r.cost;
    s.fuel_cost_usd = r.fuel_cost_usd;
    s.tco_usd = r.tco_usd;
    s.minimized = r.minimized;
    s.checks = r.checks;
    s.dp = r.dp;
    s.violations = r.violations;
    return s;
  }

  bool Cancelled() const { return cancel_ != nullptr && cancel_->cancelled(); }
  // The optimizer's callbacks (NloptObjective, NloptConstraints).
  double OptimizerObjective(const std::vector<double>& u, std::vector<double>* grad);
  void OptimizerConstraints(const std::vector<double>& u, std::vector<double>* values,
                            std::vector<double>* jacobian) const;
  void RunOptimizer();
  void FitSurface();

  const StudySpec& spec_;
  const ConstraintEvaluator& constraints_;
  const StudyCostModel& cost_model_;
  const BatchEvaluator& evaluator_;
  const StudyProgress& progress_;
  const CancellationToken* cancel_;
  const bool tco_;      // objective tco
  const double scale_;  // NLopt sees minimized / scale_ (1 for fuel)
  const FreeVariables vars_;
  const std::vector<int>& free_;  // vars_.indices()
  std::string pending_warning_;   // the grid-noise warning of the current gradient, for its iteration event
  StudyResult result_;
  std::map<DesignKey, int> memo_;
  StudyPhase phase_ = StudyPhase::kBaseline;
  int iteration_ = 0;
  int planned_ = 0;
  int best_index_ = -1;
  double reference_objective_ = 0;
  int gradient_batch_ = 0;        // evaluations of one gradient: centre and stencil
  bool gradient_based_ = false;   // SLSQP
  bool stop_budget_ = false;
  bool stop_iterations_ = false;
  bool doe_truncated_ = false;
  // Records asked for by the search (DOE, optimizer, final check): a DOE
  // point equal to the baseline design counts for the DOE too.
  std::vector<bool> searched_;
};

std::vector<int> StudyRunner::EvaluateBatch(const std::vector<Request>& requests) {
  std::vector<int> indices(requests.size(), -1);
  std::vector<DesignVariables> to_run;
  std::vector<int> run_records;
  std::map<DesignKey, int> in_batch;
  for (size_t q = 0; q < requests.size(); ++q) {
    const Request& req = requests[q];
    const DesignKey key = KeyOf(req.design);
    if (auto it = memo_.find(key); it != memo_.end()) {
      indices[q] = it->second;
      ++result_.counts.repeated;
      continue;
    }
    if (auto it = in_batch.find(key); it != in_batch.end()) {
      indices[q] = it->second;
      ++result_.counts.repeated;
      continue;
    }
    EvaluationRecord rec;
    rec.index = static_cast<int>(result_.evaluations.size());
    rec.phase = req.phase;
    rec.iteration = req.iteration;
    rec.line_search = req.line_search;
    rec.gradient_point = req.gradient_point;
    rec.design = req.design;
    rec.cost = cost_model_.cost(req.design);
    ConstraintEvaluation pe = CheckPerformance(req.design);
    rec.performance_ok = pe.ok;
    rec.constraints = pe.scaled;
    rec.checks = std::move(pe.checks);
    rec.violations = std::move(pe.violations);
    if (rec.performance_ok) {
      rec.dp_run = true;
      to_run.push_back(req.design);
      run_records.push_back(rec.index);
    } else {
      ++result_.counts.performance_infeasible;
      ++result_.counts.dp_runs_saved;
    }
    indices[q] = rec.index;
    in_batch[key] = rec.index;
    result_.evaluations.push_back(std::move(rec));
  }
  if (!to_run.empty()) {
    std::vector<DpOutcome> outcomes = evaluator_(to_run);
    HEVSIZE_CHECK(outcomes.size() == to_run.size()) << "evaluator returned " << outcomes.size() << " for "
                                                    << to_run.size();
    result_.counts.dp_runs += static_cast<int>(to_run.size());
    for (size_t i = 0; i < outcomes.size(); ++i) {
      EvaluationRecord& rec = result_.evaluations[run_records[i]];
      rec.dp = std::move(outcomes[i]);
      if (rec.dp.cache_hit) ++result_.counts.cache_hits;
      if (rec.dp.status == DpOutcome::Status::kOptimal) {
        rec.feasible = true;
        rec.objective = rec.dp.objective;
        // (An injected test evaluator may return a negative "L/100 km": no cost then.)
        if (std::isfinite(rec.objective) && rec.objective >= 0) {
          rec.fuel_cost_usd = LifetimeFuelCostUsd(spec_.cost, rec.objective);
          rec.tco_usd = TcoUsd(spec_.cost, rec.cost, rec.objective);
        }
        rec.minimized = tco_ ? rec.tco_usd : rec.objective;
      } else if (rec.dp.status == DpOutcome::Status::kInfeasible) {
        ++result_.counts.dp_infeasible;
        rec.violations = "DP: " + rec.dp.message;
      } else {
        ++result_.counts.failed;
        rec.violations = "evaluation failed: " + rec.dp.message;
      }
    }
  }
  // Commit in order: memo, best, events.
  searched_.resize(result_.evaluations.size(), false);
  for (size_t q = 0; q < requests.size(); ++q) {
    const int idx = indices[q];
    EvaluationRecord& rec = result_.evaluations[idx];
    if (requests[q].phase != StudyPhase::kBaseline && !searched_[idx]) {
      searched_[idx] = true;
      if (rec.feasible && (best_index_ < 0 || rec.minimized < result_.evaluations[best_index_].minimized)) {
        best_index_ = idx;
      }
    }
    if (memo_.count(KeyOf(rec.design))) continue;
    memo_[KeyOf(rec.design)] = idx;
    ++result_.counts.evaluated;
    Emit(StudyEvent::Type::kEvaluation, &rec);
  }
  return indices;
}

NloptSettings OptimizerSettings(const StudySpec& spec, std::vector<double> x0) {
  const int d = static_cast<int>(x0.size());
  NloptSettings s;
  s.algorithm = spec.optimizer == StudyOptimizer::kSlsqp    ? NloptAlgorithm::kSlsqp
                : spec.optimizer == StudyOptimizer::kCobyla ? NloptAlgorithm::kCobyla
                                                            : NloptAlgorithm::kBobyqa;
  s.lower.assign(d, 0.0);
  s.upper.assign(d, 1.0);
  s.x0 = std::move(x0);
  s.xtol_abs = spec.xtol;
  s.ftol_rel = spec.ftol;
  // Iterations are counted (and stopped) by the objective; NLopt's own
  // evaluation cap only guards against a runaway line search.
  s.max_evaluations = 20 * spec.max_iterations + 100;
  s.initial_step = std::max(spec.fd_step, 0.05);
  return s;
}

double StudyRunner::OptimizerObjective(const std::vector<double>& u, std::vector<double>* grad) {
  // SLSQP asks for the gradient at each new iterate and only the value in
  // its line search; a derivative-free method's every call is a step.
  const bool line_search = gradient_based_ && grad == nullptr;
  if (!line_search) {
    if (iteration_ >= spec_.max_iterations) {
      stop_iterations_ = true;
      return reference_objective_ / scale_;  // the stop predicate ends the run next
    }
    ++iteration_;
  }
  const int dp_left = spec_.max_evaluations - result_.counts.dp_runs;
  if (dp_left < (grad == nullptr ? 1 : gradient_batch_)) {
    stop_budget_ = true;
    return reference_objective_ / scale_;  // the stop predicate ends the run next
  }
  std::vector<Request> reqs;
  reqs.push_back({DesignAt(u), phase_, iteration_, line_search, false});
  FiniteDifferenceStencil stencil;
  if (grad != nullptr) {
    stencil = MakeFiniteDifferenceStencil(u, spec_.fd_step, spec_.central_differences);
    for (const std::vector<double>& p : stencil.points) reqs.push_back({DesignAt(p), phase_, iteration_, false, true});
  }
  const std::vector<int> idx = EvaluateBatch(reqs);
  const EvaluationRecord& center = result_.evaluations[idx[0]];
  const double f0 = PenalizedObjective(center);
  if (grad != nullptr) {
    // tco: differentiate the fuel part (penalized objective - retail) by
    // finite differences and add the exact retail gradient.
    auto fd_value = [this](const EvaluationRecord& r) {
      return tco_ ? PenalizedObjective(r) - r.cost.retail_usd : PenalizedObjective(r);
    };
    std::vector<FiniteDifferenceSample> sides;
    sides.reserve(stencil.points.size());
    for (size_t i = 1; i < idx.size(); ++i) {
      const EvaluationRecord& r = result_.evaluations[idx[i]];
      sides.push_back({fd_value(r), r.feasible});
    }
    std::vector<double> g = FiniteDifferenceGradient(stencil, u, {fd_value(center), center.feasible}, sides);
    WarnIfGridErrorExceedsSignal(stencil, center, idx);
    if (tco_) {
      const std::vector<double> rg = vars_.GradientInU(cost_model_.retail_gradient(center.design));
      for (size_t f = 0; f < free_.size(); ++f) g[f] = (g[f] + rg[f]) / scale_;
    }
    std::copy(g.begin(), g.end(), grad->begin());
  }
  if (!line_search) {
    IterationRecord it;
    it.iteration = iteration_;
    it.objective = f0;
    it.best_objective = result_.evaluations[best_index_].minimized;
    it.max_violation = 0;
    for (double c : center.constraints) it.max_violation = std::max(it.max_violation, c);
    it.design = center.design;
    it.evaluations = static_cast<int>(result_.evaluations.size());
    result_.iterations.push_back(it);
    Emit(StudyEvent::Type::kIteration, nullptr, std::move(pending_warning_));
    pending_warning_.clear();
  }
  if (result_.evaluations[best_index_].minimized < reference_objective_) {
    reference_objective_ = result_.evaluations[best_index_].minimized;
  }
  return f0 / scale_;
}

void StudyRunner::OptimizerConstraints(const std::vector<double>& u, std::vector<double>* values,
                                       std::vector<double>* jacobian) const {
  const auto c0 = ScaledConstraints(DesignAt(u));
  std::copy(c0.begin(), c0.end(), values->begin());
  if (jacobian == nullptr) return;
  ConstraintJacobian(u, kConstraintJacobianStep, kNumStudyConstraints,
                     [this](const std::vector<double>& at, double* out) {
                       const auto c = ScaledConstraints(DesignAt(at));
                       std::copy(c.begin(), c.end(), out);
                     },
                     jacobian);
}

void StudyRunner::RunOptimizer() {
  const int d = static_cast<int>(free_.size());
  phase_ = StudyPhase::kOptimizer;
  gradient_batch_ = spec_.central_differences ? 2 * d + 1 : d + 1;
  gradient_based_ = spec_.optimizer == StudyOptimizer::kSlsqp;
  planned_ = static_cast<int>(result_.evaluations.size()) +
             spec_.max_iterations * (gradient_based_ ? gradient_batch_ : 1) + 1;
  Emit(StudyEvent::Type::kPhase, nullptr, std::string("optimizer ") + StudyOptimizerName(spec_.optimizer));

  // Start: the best feasible DOE point, in normalized coordinates.
  const DesignVariables start = result_.evaluations[best_index_].design;
  std::vector<double> x0(d);
  for (int f = 0; f < d; ++f) {
    const StudyVariable& v = spec_.variables[free_[f]];
    x0[f] = (start.ToArray()[free_[f]] - v.lower) / (v.upper - v.lower);
  }
  reference_objective_ = result_.evaluations[best_index_].minimized;

  // BOBYQA gets no constraints: PenalizedObjective folds them in.
  const NloptSettings s = OptimizerSettings(spec_, std::move(x0));
  const int m = s.algorithm == NloptAlgorithm::kBobyqa ? 0 : kNumStudyConstraints;
  const NloptRunResult run = RunNlopt(
      s, m, [this](const std::vector<double>& u, std::vector<double>* grad) { return OptimizerObjective(u, grad); },
      [this](const std::vector<double>& u, std::vector<double>* values, std::vector<double>* jacobian) {
        OptimizerConstraints(u, values, jacobian);
      },
      [this] { return Cancelled() || stop_budget_ || stop_iterations_; });
  result_.termination = StudyTerminationFromNlopt(run.outcome, Cancelled(), stop_iterations_);
  result_.message = run.message;
  if (result_.termination == StudyTermination::kCancelled) return;

  // Re-check NLopt's final point against every constraint before claiming it.
  phase_ = StudyPhase::kFinalCheck;
  Emit(StudyEvent::Type::kPhase, nullptr, "final check");
  const DesignVariables final_design = DesignAt(run.x);
  if (!memo_.count(KeyOf(final_design)) && result_.counts.dp_runs >= spec_.max_evaluations) {
    result_.message += "; the optimizer's final point was not re-checked (evaluation budget spent); "
                       "the best feasible design evaluated is reported";
    return;
  }
  const int fi = EvaluateBatch({{final_design, phase_, iteration_, false, false}})[0];
  const EvaluationRecord& fr = result_.evaluations[fi];
  result_.message += fr.feasible ? "; the optimizer's final point satisfies every constraint"
                                 : "; the optimizer's final point violates: " + fr.violations +
                                       " (the best feasible design evaluated is reported)";
}

void StudyRunner::FitSurface() {
  std::vector<int> rows;
  for (const EvaluationRecord& r : result_.evaluations) {
    if (r.feasible && searched_[r.index]) rows.push_back(r.index);
  }
  const int d = static_cast<int>(free_.size());
  Eigen::MatrixXd z(rows.size(), d);
  Eigen::VectorXd y(rows.size());
  for (size_t k = 0; k < rows.size(); ++k) {
    const EvaluationRecord& r = result_.evaluations[rows[k]];
    const auto x = r.design.ToArray();
    for (int f = 0; f < d; ++f) {
      const StudyVariable& v = spec_.variables[free_[f]];
      z(k, f) = 2 * (x[free_[f]] - v.lower) / (v.upper - v.lower) - 1;
    }
    y(k) = r.minimized;
  }
  auto fit = FitResponseSurface(z, y, result_.free_variables);
  if (fit.ok()) {
    result_.surface = std::move(fit).value();
  } else {
    result_.surface_message = fit.status().message();
  }
}

StudyResult StudyRunner::Run() {
  const auto t0 = std::chrono::steady_clock::now();
  const int d = static_cast<int>(free_.size());
  const int n = spec_.effective_doe_size();
  planned_ = 1 + n;

  // Baseline.
  phase_ = StudyPhase::kBaseline;
  Emit(StudyEvent::Type::kPhase, nullptr, "baseline");
  const int base = EvaluateBatch({{BaselineDesign(), phase_, 0, false, false}})[0];
  result_.baseline = Summarize(base);

  // DOE.
  if (!Cancelled()) {
    phase_ = StudyPhase::kDoe;
    Emit(StudyEvent::Type::kPhase, nullptr, "optimal Latin hypercube, " + std::to_string(n) + " points");
    const Eigen::MatrixXd lhs = OptimalLatinHypercube(n, d, spec_.seed, spec_.lhs);
    // The evaluation budget covers the DOE too: the first points only.
    doe_truncated_ = 1 + n > spec_.max_evaluations;
    const int n_run = doe_truncated_ ? std::max(0, spec_.max_evaluations - 1) : n;
    std::vector<Request> reqs;
    for (int i = 0; i < n_run; ++i) {
      std::vector<double> u(d);
      for (int f = 0; f < d; ++f) u[f] = lhs(i, f);
      reqs.push_back({DesignAt(u), phase_, 0, false, false});
    }
    EvaluateBatch(reqs);
  }
  result_.best_doe = Summarize(best_index_);

  if (Cancelled()) {
    result_.termination = StudyTermination::kCancelled;
    result_.message = "cancelled";
  } else if (best_index_ < 0) {
    result_.termination = StudyTermination::kNoFeasiblePoint;
    result_.message = "none of the " + std::to_string(n) +
                      " DOE points satisfies the constraints; widen the variable bounds or relax a constraint";
  } else if (doe_truncated_) {
    result_.termination = StudyTermination::kEvaluationLimit;
    result_.message = "max_evaluations = " + std::to_string(spec_.max_evaluations) +
                      " does not cover the baseline and the " + std::to_string(n) + " DOE points";
  } else if (spec_.optimizer == StudyOptimizer::kNone) {
    result_.termination = StudyTermination::kDoeOnly;
    result_.message = "DOE only (optimizer none)";
  } else {
    RunOptimizer();
  }
  if (result_.termination == StudyTermination::kCancelled && result_.message.empty()) result_.message = "cancelled";
  if (result_.termination == StudyTermination::kCancelled) result_.message = "cancelled; the best design so far is reported";

  result_.optimum = Summarize(best_index_);
  if (result_.optimum.available && result_.baseline.feasible && result_.baseline.minimized > 0) {
    result_.improvement_percent =
        100 * (result_.baseline.minimized - result_.optimum.minimized) / result_.baseline.minimized;
  }
  FitSurface();
  result_.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // Finished: what was planned is what was done (during the optimizer the
  // plan is an upper bound, e.g. 274 of 552 for the default study).
  planned_ = static_cast<int>(result_.evaluations.size());
  Emit(StudyEvent::Type::kFinished, nullptr, StudyTerminationName(result_.termination));
  return std::move(result_);
}

}  // namespace

ConstraintEvaluator MakePerformanceConstraints(const ModelParameters& params, std::vector<DriveCycle> cycles) {
  auto shared = std::make_shared<const std::pair<ModelParameters, std::vector<DriveCycle>>>(params, std::move(cycles));
  return [shared](const DesignVariables& d) { return CheckTruck(shared->first, shared->second, d); };
}

StudyResult RunStudy(const StudySpec& spec, const ModelParameters& params, const std::vector<DriveCycle>& cycles,
                     const BatchEvaluator& evaluator, const StudyProgress& progress, const CancellationToken* cancel) {
  HEVSIZE_CHECK(cycles.size() == spec.cycles.size()) << cycles.size() << " cycles for " << spec.cycles.size();
  ModelParameters p = params;
  p.bounds = spec.performance_bounds();
  return RunStudyWith(spec, MakePerformanceConstraints(p, cycles), MakeStudyCostModel(spec.cost, params), evaluator,
                      progress, cancel);
}

StudyResult RunStudyWith(const StudySpec& spec, const ConstraintEvaluator& constraints,
                         const BatchEvaluator& evaluator, const StudyProgress& progress,
                         const CancellationToken* cancel) {
  return RunStudyWith(spec, constraints, MakeStudyCostModel(spec.cost, PaperModel()), evaluator, progress, cancel);
}

StudyResult RunStudyWith(const StudySpec& spec, const ConstraintEvaluator& constraints,
                         const StudyCostModel& cost_model, const BatchEvaluator& evaluator,
                         const StudyProgress& progress, const CancellationToken* cancel) {
  const Status s = ValidateStudySpec(spec);
  HEVSIZE_CHECK(s.ok()) << s.ToString();
  HEVSIZE_CHECK(cost_model.cost && cost_model.retail_gradient) << "StudyCostModel with an empty function";
  StudyRunner runner(spec, constraints, cost_model, evaluator, progress, cancel);
  return runner.Run();
}

StudyCostModel MakeStudyCostModel(const CostParameters& p, const ModelParameters& model) {
  auto shared = std::make_shared<const std::pair<CostParameters, ModelParameters>>(p, model);
  StudyCostModel m;
  m.cost = [shared](const DesignVariables& d) { return ComputeComponentCost(shared->first, shared->second, d); };
  m.retail_gradient = [shared](const DesignVariables& d) {
    return RetailCostGradient(shared->first, shared->second, d);
  };
  return m;
}

double FuelCostPerLPer100Km(const CostParameters& p) {
  return DiscountedLifetimeDistanceKm(p) / 100 * p.diesel_usd_per_l;
}

}  // namespace hevsize::engine
