// Copyright 2026 The hevsize Authors.
#include "engine/design/study.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <condition_variable>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <thread>

#include "engine/common/format.h"
#include "engine/design/latin_hypercube.h"
#include "engine/design/free_variables.h"
#include "engine/design/nlopt_driver.h"
#include "engine/design/study_gradient.h"
#include "engine/design/study_termination.h"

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
// Two starts of the multi-start are at least this RMS distance apart in the
// normalized variables (sqrt(sum (u_f - v_f)^2 / d)); a tenth of the box.
constexpr double kStartSeparation = 0.1;
// Two figures this close (relative) are the same figure: zero sensitivity.
constexpr double kZeroSensitivityRelative = 1e-9;

using DesignKey = DesignBits;
DesignKey KeyOf(const DesignVariables& d) { return BitsOf(d); }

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
    int start = 0;  // 1-based optimizer start, 0 outside the optimizer
  };

  // One optimizer start. Its NLopt run executes on a thread of its own, but
  // never concurrently with the coordinator or another start: the threads
  // take turns (turn_), so the study stays a deterministic sequential program
  // and the evaluator, the progress callback and the records are only touched
  // by one thread at a time. Each round, every start that has not finished
  // runs until it asks for a batch (Submit) or ends; the coordinator (the
  // calling thread) then evaluates all the starts' batches as one evaluator
  // batch and commits the starts' iteration records and warnings in start
  // order.
  struct StartRun {
    int start = 1;             // 1-based
    int start_record = -1;
    std::vector<double> x0;
    int iteration = 0;
    bool stop_budget = false;
    bool stop_iterations = false;
    double reference = 0;      // f_ref of the penalty: the best feasible figure known to it
    std::string pending_warning;
    std::vector<IterationRecord> new_iterations;   // committed by the coordinator
    std::vector<std::string> new_messages;         // the iterations' event messages
    std::vector<std::string> new_warnings;
    std::vector<Request> requests;                 // this round's batch
    std::vector<int> answer;
    bool done = false;
    NloptRunResult run;
    StudyTermination termination = StudyTermination::kOptimizerFailed;
    std::string message;
  };
  // Evaluates a batch (performance first, then one evaluator call for the
  // feasible new ones); returns the record index of each request.
  std::vector<int> EvaluateBatch(const std::vector<Request>& requests);

  // f_ref (`reference`): the best feasible figure the asking start knows.
  double PenalizedObjective(const EvaluationRecord& r, double reference) const {
    if (r.feasible) return r.minimized;
    double violation = 0;
    for (double c : r.constraints) violation += std::max(c, 0.0);
    if (r.performance_ok) violation = std::max(violation, 1.0);  // DP infeasible
    // scale_ = 1 (fuel): penalty * 1.0 is exact, the fuel study is unchanged.
    return reference + spec_.penalty * scale_ * violation;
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
  void WarnIfGridErrorExceedsSignal(StartRun& run, const FiniteDifferenceStencil& stencil,
                                    const EvaluationRecord& center, const std::vector<int>& idx) {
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
    run.pending_warning = (spec_.starts > 1 ? "start " + std::to_string(run.start) + ", " : std::string()) +
                          "iteration " + std::to_string(run.iteration) +
                          ": the DP's grid error estimate exceeds the finite-difference signal |f(x+h)-f(x-h)|/2 of " +
                          names + figures + "; the gradient is grid noise there (refine dp.soc_step or raise fd_step)";
    run.new_warnings.push_back(run.pending_warning);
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
    s.has_replacement = r.has_replacement;
    s.replacement = r.replacement;
    s.minimized = r.minimized;
    s.checks = r.checks;
    s.dp = r.dp;
    s.violations = r.violations;
    return s;
  }

  bool Cancelled() const { return cancel_ != nullptr && cancel_->cancelled(); }
  // A feasible record that may be the answer: any but the baseline's, and
  // the baseline's when it lies in the study's space (a DOE point equal to
  // the baseline design is answered by the baseline's record, and then the
  // baseline lies in the space).
  bool IsCandidate(const EvaluationRecord& r) const {
    return r.feasible && (r.phase != StudyPhase::kBaseline || baseline_candidate_);
  }
  // The optimizer's callbacks (NloptObjective, NloptConstraints).
  double OptimizerObjective(StartRun& run, const std::vector<double>& u, std::vector<double>* grad);
  void OptimizerConstraints(const std::vector<double>& u, std::vector<double>* values,
                            std::vector<double>* jacobian) const;
  std::vector<double> UOfRecord(int index) const { return vars_.UOf(result_.evaluations[index].design); }
  std::vector<int> ChooseStarts() const;
  void RunOptimizer();
  void RunStart(StartRun& run);
  // A start's batch: hands the turn back to the coordinator and waits for the answer.
  std::vector<int> Submit(StartRun& run, std::vector<Request> requests);
  void WaitTurn(int slot);
  void GiveTurn(int slot);
  void CommitStart(StartRun& run);
  void DescribeNearOptimalSet();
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
  StudyResult result_;
  std::map<DesignKey, int> memo_;
  StudyPhase phase_ = StudyPhase::kBaseline;
  int iteration_ = 0;
  int planned_ = 0;
  int best_index_ = -1;
  bool baseline_candidate_ = false;  // the baseline lies in the study's space
  int gradient_batch_ = 0;        // evaluations of one gradient: centre and stencil
  bool gradient_based_ = false;   // SLSQP
  bool doe_truncated_ = false;
  // The starts' turns: -1 the coordinator, else the index in runs_ of the
  // start that may run.
  std::mutex turn_mu_;
  std::condition_variable turn_cv_;
  int turn_ = -1;
  std::vector<StartRun> runs_;
  int round_reserved_ = 0;        // DP runs asked for by earlier starts of this round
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
    rec.start = req.start;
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
          const TcoBreakdown tco = ComputeTco(spec_.cost, rec.cost, rec.objective, rec.dp.battery_life_km);
          rec.fuel_cost_usd = tco.fuel_cost_usd;
          rec.tco_usd = tco.tco_usd;
          rec.has_replacement = tco.has_replacement;
          rec.replacement = tco.replacement;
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
    // Every design asked for is a candidate for the answer, the baseline too
    // when it lies in the study's space (a tie keeps the earlier record).
    if (requests[q].phase != StudyPhase::kBaseline) searched_[idx] = true;
    if (IsCandidate(rec) && (best_index_ < 0 || rec.minimized < result_.evaluations[best_index_].minimized)) {
      best_index_ = idx;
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

double StudyRunner::OptimizerObjective(StartRun& run, const std::vector<double>& u, std::vector<double>* grad) {
  // SLSQP asks for the gradient at each new iterate and only the value in
  // its line search; a derivative-free method's every call is a step.
  const bool line_search = gradient_based_ && grad == nullptr;
  if (!line_search) {
    if (run.iteration >= spec_.max_iterations) {
      run.stop_iterations = true;
      return run.reference / scale_;  // the stop predicate ends the run next
    }
    ++run.iteration;
  }
  // The budget counts what the earlier starts of this round asked for.
  const int dp_left = spec_.max_evaluations - result_.counts.dp_runs - round_reserved_;
  const int asked = grad == nullptr ? 1 : gradient_batch_;
  if (dp_left < asked) {
    run.stop_budget = true;
    return run.reference / scale_;  // the stop predicate ends the run next
  }
  round_reserved_ += asked;
  std::vector<Request> reqs;
  reqs.push_back({DesignAt(u), StudyPhase::kOptimizer, run.iteration, line_search, false, run.start});
  FiniteDifferenceStencil stencil;
  if (grad != nullptr) {
    stencil = MakeFiniteDifferenceStencil(u, spec_.fd_step, spec_.central_differences);
    for (const std::vector<double>& p : stencil.points) {
      reqs.push_back({DesignAt(p), StudyPhase::kOptimizer, run.iteration, false, true, run.start});
    }
  }
  const std::vector<int> idx = Submit(run, std::move(reqs));
  const EvaluationRecord& center = result_.evaluations[idx[0]];
  const double f0 = PenalizedObjective(center, run.reference);
  if (grad != nullptr) {
    // tco: differentiate the fuel part (penalized objective - retail) by
    // finite differences and add the exact retail gradient.
    auto fd_value = [this, &run](const EvaluationRecord& r) {
      const double f = PenalizedObjective(r, run.reference);
      return tco_ ? f - r.cost.retail_usd : f;
    };
    std::vector<FiniteDifferenceSample> sides;
    sides.reserve(stencil.points.size());
    for (size_t i = 1; i < idx.size(); ++i) {
      const EvaluationRecord& r = result_.evaluations[idx[i]];
      sides.push_back({fd_value(r), r.feasible});
    }
    std::vector<double> g = FiniteDifferenceGradient(stencil, u, {fd_value(center), center.feasible}, sides);
    WarnIfGridErrorExceedsSignal(run, stencil, center, idx);
    if (tco_) {
      const std::vector<double> rg = vars_.GradientInU(cost_model_.retail_gradient(center.design));
      for (size_t f = 0; f < free_.size(); ++f) g[f] = (g[f] + rg[f]) / scale_;
    }
    std::copy(g.begin(), g.end(), grad->begin());
  }
  if (!line_search) {
    IterationRecord it;
    it.iteration = run.iteration;
    it.start = run.start;
    it.objective = f0;
    it.best_objective = result_.evaluations[best_index_].minimized;
    it.max_violation = 0;
    for (double c : center.constraints) it.max_violation = std::max(it.max_violation, c);
    it.design = center.design;
    it.evaluations = static_cast<int>(result_.evaluations.size());
    run.new_iterations.push_back(it);
    run.new_messages.push_back(std::move(run.pending_warning));
    run.pending_warning.clear();
  }
  run.reference = std::min(run.reference, result_.evaluations[best_index_].minimized);
  return f0 / scale_;
}

void StudyRunner::WaitTurn(int slot) {
  std::unique_lock<std::mutex> lock(turn_mu_);
  turn_cv_.wait(lock, [&] { return turn_ == slot; });
}

void StudyRunner::GiveTurn(int slot) {
  {
    std::lock_guard<std::mutex> lock(turn_mu_);
    turn_ = slot;
  }
  turn_cv_.notify_all();
}

std::vector<int> StudyRunner::Submit(StartRun& run, std::vector<Request> requests) {
  run.requests = std::move(requests);
  GiveTurn(-1);
  WaitTurn(run.start - 1);
  return std::move(run.answer);
}

void StudyRunner::CommitStart(StartRun& run) {
  for (size_t i = 0; i < run.new_iterations.size(); ++i) {
    result_.iterations.push_back(run.new_iterations[i]);
    iteration_ = run.new_iterations[i].iteration;
    Emit(StudyEvent::Type::kIteration, nullptr, std::move(run.new_messages[i]));
  }
  run.new_iterations.clear();
  run.new_messages.clear();
  for (std::string& w : run.new_warnings) result_.warnings.push_back(std::move(w));
  run.new_warnings.clear();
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

std::vector<int> StudyRunner::ChooseStarts() const {
  // Candidates: the feasible designs asked for so far (the DOE points, and
  // the baseline when it lies in the space), by increasing objective.
  std::vector<int> candidates;
  for (const EvaluationRecord& r : result_.evaluations) {
    if (IsCandidate(r)) candidates.push_back(r.index);
  }
  std::stable_sort(candidates.begin(), candidates.end(), [this](int a, int b) {
    return result_.evaluations[a].minimized < result_.evaluations[b].minimized;
  });
  const double d = static_cast<double>(free_.size());
  std::vector<int> chosen;
  std::vector<std::vector<double>> at;
  for (int c : candidates) {
    if (static_cast<int>(chosen.size()) >= spec_.starts) break;
    const std::vector<double> u = UOfRecord(c);
    bool far = true;
    for (const std::vector<double>& v : at) {
      double sq = 0;
      for (size_t f = 0; f < u.size(); ++f) sq += (u[f] - v[f]) * (u[f] - v[f]);
      far = far && std::sqrt(sq / d) >= kStartSeparation;
    }
    if (!far) continue;
    chosen.push_back(c);
    at.push_back(u);
  }
  return chosen;
}

void StudyRunner::RunStart(StartRun& run) {
  WaitTurn(run.start - 1);
  const NloptSettings s = OptimizerSettings(spec_, run.x0);
  // BOBYQA gets no constraints: PenalizedObjective folds them in.
  const int m = s.algorithm == NloptAlgorithm::kBobyqa ? 0 : kNumStudyConstraints;
  run.run = RunNlopt(
      s, m,
      [this, &run](const std::vector<double>& u, std::vector<double>* grad) {
        return OptimizerObjective(run, u, grad);
      },
      [this](const std::vector<double>& u, std::vector<double>* values, std::vector<double>* jacobian) {
        OptimizerConstraints(u, values, jacobian);
      },
      [this, &run] { return Cancelled() || run.stop_budget || run.stop_iterations; });
  run.termination = StudyTerminationFromNlopt(run.run.outcome, Cancelled(), run.stop_iterations);
  run.message = run.run.message;
  if (run.termination != StudyTermination::kCancelled) {
    // Re-check NLopt's final point against every constraint before claiming it.
    const DesignVariables final_design = DesignAt(run.run.x);
    if (!memo_.count(KeyOf(final_design)) &&
        result_.counts.dp_runs + round_reserved_ >= spec_.max_evaluations) {
      run.message += "; the optimizer's final point was not re-checked (evaluation budget spent)";
    } else {
      ++round_reserved_;
      const int fi = Submit(run, {{final_design, StudyPhase::kFinalCheck, run.iteration, false, false, run.start}})[0];
      const EvaluationRecord& fr = result_.evaluations[fi];
      run.message += fr.feasible ? "; the optimizer's final point satisfies every constraint"
                                 : "; the optimizer's final point violates: " + fr.violations;
    }
  }
  run.done = true;
  GiveTurn(-1);
}

void StudyRunner::RunOptimizer() {
  const int d = static_cast<int>(free_.size());
  phase_ = StudyPhase::kOptimizer;
  gradient_batch_ = spec_.central_differences ? 2 * d + 1 : d + 1;
  gradient_based_ = spec_.optimizer == StudyOptimizer::kSlsqp;

  // Starts: the best feasible designs so far that are far apart; the first
  // is the best of all.
  const std::vector<int> chosen = ChooseStarts();
  runs_.resize(chosen.size());
  for (size_t k = 0; k < chosen.size(); ++k) {
    StartRun& run = runs_[k];
    run.start = static_cast<int>(k) + 1;
    run.start_record = chosen[k];
    run.x0 = UOfRecord(chosen[k]);
    run.reference = result_.evaluations[best_index_].minimized;
  }
  const int starts = static_cast<int>(runs_.size());
  planned_ = static_cast<int>(result_.evaluations.size()) +
             starts * (spec_.max_iterations * (gradient_based_ ? gradient_batch_ : 1) + 1);
  Emit(StudyEvent::Type::kPhase, nullptr,
       std::string("optimizer ") + StudyOptimizerName(spec_.optimizer) + " from " + std::to_string(starts) +
           (starts == 1 ? " start" : " starts"));
  if (starts < spec_.starts) {
    result_.warnings.push_back("multi-start: " + std::to_string(starts) + " of the " + std::to_string(spec_.starts) +
                               " starts asked for: no more feasible designs at an RMS distance of at least " +
                               ShortestDouble(kStartSeparation) + " (normalized) from the others");
  }

  // Rounds: every unfinished start runs to its next batch, then one
  // evaluator batch answers them all.
  std::vector<std::thread> threads;
  threads.reserve(runs_.size());
  for (StartRun& run : runs_) threads.emplace_back([this, &run] { RunStart(run); });
  while (true) {
    round_reserved_ = 0;
    std::vector<Request> merged;
    std::vector<std::pair<int, size_t>> owners;  // (run, count) in merged order
    for (StartRun& run : runs_) {
      if (run.done) continue;
      GiveTurn(run.start - 1);
      WaitTurn(-1);
      CommitStart(run);
      if (run.done) continue;
      owners.emplace_back(run.start - 1, run.requests.size());
      for (Request& q : run.requests) merged.push_back(std::move(q));
      run.requests.clear();
    }
    if (owners.empty()) break;
    iteration_ = 0;
    for (const auto& [k, n] : owners) iteration_ = std::max(iteration_, runs_[k].iteration);
    const std::vector<int> idx = EvaluateBatch(merged);
    size_t at = 0;
    for (const auto& [k, n] : owners) {
      runs_[k].answer.assign(idx.begin() + at, idx.begin() + at + n);
      at += n;
    }
  }
  for (std::thread& t : threads) t.join();

  // The starts' ends: each run's best feasible design (its start point when
  // no step beat it).
  for (StartRun& run : runs_) {
    StudyStart st;
    st.start = run.start;
    st.start_record = run.start_record;
    st.start_design = result_.evaluations[run.start_record].design;
    int end = run.start_record;
    for (const EvaluationRecord& r : result_.evaluations) {
      if (r.start != run.start) continue;
      ++st.evaluations;
      if (r.feasible && r.minimized < result_.evaluations[end].minimized) end = r.index;
    }
    st.end_record = end;
    st.end = Summarize(end);
    st.termination = run.termination;
    st.message = run.message;
    st.iterations = run.iteration;
    result_.starts.push_back(std::move(st));
  }
  // The study ends as the start whose end is the answer (the first such).
  int owner = 0;
  for (size_t k = 0; k < result_.starts.size(); ++k) {
    if (result_.starts[k].end_record == best_index_) {
      owner = static_cast<int>(k);
      break;
    }
  }
  bool cancelled = false;
  for (const StartRun& run : runs_) cancelled = cancelled || run.termination == StudyTermination::kCancelled;
  if (!result_.starts.empty()) result_.starts[owner].best = result_.starts[owner].end_record == best_index_;
  result_.termination = cancelled ? StudyTermination::kCancelled : runs_[owner].termination;
  result_.message = (starts > 1 ? "start " + std::to_string(owner + 1) + " of " + std::to_string(starts) + ": "
                                : std::string()) +
                    runs_[owner].message;
  if (!cancelled) {
    phase_ = StudyPhase::kFinalCheck;
    Emit(StudyEvent::Type::kPhase, nullptr, "final check");
  }
}

void StudyRunner::DescribeNearOptimalSet() {
  NearOptimalSet& set = result_.near_optimal;
  set.delta_percent = spec_.near_optimal_percent;
  if (best_index_ < 0) return;
  const int centre_index = best_index_;
  const std::vector<double> u0 = UOfRecord(centre_index);
  // The sensitivity stencil at the answer (mostly in the memo already: the
  // answer of an SLSQP run is the centre of one of its gradients).
  FiniteDifferenceStencil stencil;
  std::vector<int> idx;
  // Within the budget (at most 2d DP runs, mostly memo hits); not for a DOE
  // only study, whose sensitivities stay unknown.
  const int points = 2 * static_cast<int>(free_.size());
  if (!Cancelled() && spec_.optimizer != StudyOptimizer::kNone && !doe_truncated_ &&
      result_.counts.dp_runs + points <= spec_.max_evaluations) {
    stencil = MakeFiniteDifferenceStencil(u0, spec_.fd_step, /*central=*/true);
    std::vector<Request> reqs;
    for (const std::vector<double>& p : stencil.points) {
      reqs.push_back({DesignAt(p), StudyPhase::kFinalCheck, iteration_, false, false});
    }
    idx = EvaluateBatch(reqs);
    if (best_index_ != centre_index) {
      result_.warnings.push_back("a point of the sensitivity stencil beat the optimizer's best; it is the answer, "
                                 "and the sensitivities are those at the previous best");
    }
  }
  const EvaluationRecord& centre = result_.evaluations[centre_index];
  const EvaluationRecord& b = result_.evaluations[best_index_];
  set.available = true;
  set.grid_error = b.dp.objective_error_estimate * scale_;
  set.tolerance = std::max(set.grid_error, spec_.near_optimal_percent / 100 * std::abs(b.minimized));
  set.threshold = b.minimized + set.tolerance;
  for (const EvaluationRecord& r : result_.evaluations) {
    if (IsCandidate(r) && r.minimized <= set.threshold) set.members.push_back(r.index);
  }
  std::stable_sort(set.members.begin(), set.members.end(), [this](int x, int y) {
    return result_.evaluations[x].minimized < result_.evaluations[y].minimized;
  });
  set.recommended_record = best_index_;
  for (int m : set.members) {
    const EvaluationRecord& r = result_.evaluations[m];
    const EvaluationRecord& c = result_.evaluations[set.recommended_record];
    if (r.cost.retail_usd < c.cost.retail_usd) set.recommended_record = m;
  }
  set.recommended = Summarize(set.recommended_record);
  const auto xb = b.design.ToArray();
  const auto xr = result_.evaluations[set.recommended_record].design.ToArray();
  for (size_t f = 0; f < free_.size(); ++f) {
    const int i = free_[f];
    NearOptimalVariable v;
    v.name = result_.free_variables[f];
    v.bound_lower = spec_.variables[i].lower;
    v.bound_upper = spec_.variables[i].upper;
    v.optimum = xb[i];
    v.recommended = xr[i];
    v.lower = v.upper = xb[i];
    for (int m : set.members) {
      const double x = result_.evaluations[m].design.ToArray()[i];
      v.lower = std::min(v.lower, x);
      v.upper = std::max(v.upper, x);
    }
    if (!idx.empty()) {
      // The largest change of the figure over one step h to either side (a
      // side clipped at a bound is the centre itself and tells nothing).
      for (int side = 0; side < 2; ++side) {
        const EvaluationRecord& rs = result_.evaluations[idx[2 * f + side]];
        const double us = side == 0 ? stencil.up[f] : stencil.down[f];
        if (!rs.feasible || us == u0[f]) continue;
        v.sensitivity_known = true;
        v.sensitivity = std::max(v.sensitivity, std::abs(rs.minimized - centre.minimized));
      }
      v.zero_sensitivity =
          v.sensitivity_known && v.sensitivity <= kZeroSensitivityRelative * std::abs(centre.minimized);
      v.below_grid_error = v.sensitivity_known && !v.zero_sensitivity && v.sensitivity < set.grid_error;
    }
    set.variables.push_back(std::move(v));
  }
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

  // Baseline: a candidate for the answer when it lies in the study's space.
  baseline_candidate_ = vars_.Contains(BaselineDesign());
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
  int best_doe = -1;
  for (const EvaluationRecord& r : result_.evaluations) {
    if (searched_[r.index] && r.feasible && (best_doe < 0 || r.minimized < result_.evaluations[best_doe].minimized)) {
      best_doe = r.index;
    }
  }
  result_.best_doe = Summarize(best_doe);

  if (Cancelled()) {
    result_.termination = StudyTermination::kCancelled;
    result_.message = "cancelled";
  } else if (best_index_ < 0) {
    result_.termination = StudyTermination::kNoFeasiblePoint;
    result_.message = "none of the " + std::to_string(n) + " DOE points" +
                      (baseline_candidate_ ? " nor the baseline" : "") +
                      " satisfies the constraints; widen the variable bounds or relax a constraint";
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

  if (result_.termination != StudyTermination::kNoFeasiblePoint) DescribeNearOptimalSet();
  if (baseline_candidate_ && best_index_ == base && result_.termination != StudyTermination::kCancelled) {
    result_.message = "no design evaluated beats the baseline; the baseline is the answer (" +
                      std::string(StudyTerminationName(result_.termination)) +
                      (result_.message.empty() ? "" : ": " + result_.message) + ")";
    result_.termination = StudyTermination::kNoImprovement;
  }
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

}  // namespace hevsize::engine
