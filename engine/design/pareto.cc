// Copyright 2026 The hevsize Authors.
#include "engine/design/pareto.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <numeric>

#include "engine/common/format.h"
#include "engine/design/free_variables.h"
#include "engine/design/nlopt_driver.h"
#include "engine/design/study_gradient.h"

namespace hevsize::engine {

namespace {

constexpr double kConstraintJacobianStep = 1e-4;  // as the study's
constexpr double kCheapestMargin = 1e-6;          // SLSQP asked for c + margin <= 0
constexpr double kCostSlack = 1e-9;               // retail <= eps (1 + slack) counts as within
constexpr const char* kConstraintNames[kNumStudyConstraints] = {"doh", "top_speed_mph", "accel_0_50mph_s",
                                                                 "grade_6mph_percent", "cycle"};

using DesignKey = DesignBits;
DesignKey KeyOf(const DesignVariables& d) { return BitsOf(d); }

struct Rec {
  DesignVariables design;
  bool performance_ok = false;
  std::array<double, kNumStudyConstraints> scaled{};
  bool feasible = false;
  double l_per_100km = 0;
  double fuel_g = 0;
  double objective_error_estimate = 0;  // [L/100 km]
  double battery_life_km = 0;           // DpOutcome's (0: no wear model)
  double battery_damage_per_100km = 0;
  ComponentCost cost;
};

class ParetoRunner {
 public:
  ParetoRunner(const StudySpec& spec, const ParetoOptions& options, const ConstraintEvaluator& constraints,
               const StudyCostModel& cost_model, const BatchEvaluator& evaluator, const StudyProgress& progress,
               const CancellationToken* cancel)
      : spec_(spec),
        options_(options),
        constraints_(constraints),
        cost_model_(cost_model),
        evaluator_(evaluator),
        progress_(progress),
        cancel_(cancel),
        vars_(spec) {}

  ParetoResult Run();

 private:
  bool Cancelled() const { return cancel_ != nullptr && cancel_->cancelled(); }

  DesignVariables DesignAt(const std::vector<double>& u) const { return vars_.DesignAt(u); }
  std::vector<double> UOf(const DesignVariables& d) const { return vars_.UOf(d); }
  // d retail / d u [$].
  std::vector<double> RetailGradientU(const DesignVariables& d) const {
    return vars_.GradientInU(cost_model_.retail_gradient(d));
  }

  void Seed(const StudyResult& study);
  std::vector<int> EvaluateBatch(const std::vector<DesignVariables>& designs);
  // The best feasible record with retail <= eps (1 + slack); -1 if none.
  int BestWithin(double eps) const;
  DesignVariables Cheapest(const DesignVariables& start);
  // Returns the start's record.
  int RunEpsilon(double eps, const DesignVariables& start, ParetoPoint* point);
  ParetoPoint PointOf(int rec, double eps, bool cost_bound) const;

  const StudySpec& spec_;
  const ParetoOptions& options_;
  const ConstraintEvaluator& constraints_;
  const StudyCostModel& cost_model_;
  const BatchEvaluator& evaluator_;
  const StudyProgress& progress_;
  const CancellationToken* cancel_;
  const FreeVariables vars_;
  std::vector<Rec> recs_;
  std::map<DesignKey, int> memo_;
  ParetoCounts counts_;
  double reference_fallback_ = 0;  // the fuel optimum's L/100 km
};

void ParetoRunner::Seed(const StudyResult& study) {
  for (const EvaluationRecord& e : study.evaluations) {
    Rec r;
    r.design = e.design;
    r.performance_ok = e.performance_ok;
    r.scaled = e.constraints;
    r.feasible = e.feasible;
    r.l_per_100km = e.objective;
    r.fuel_g = e.dp.fuel_g;
    r.objective_error_estimate = e.dp.objective_error_estimate;
    r.battery_life_km = e.dp.battery_life_km;
    r.battery_damage_per_100km = e.dp.battery_damage_per_100km;
    r.cost = e.cost;
    memo_.emplace(KeyOf(e.design), static_cast<int>(recs_.size()));
    recs_.push_back(r);
  }
  counts_.evaluated = study.counts.evaluated;
  counts_.dp_runs = study.counts.dp_runs;
  counts_.cache_hits = study.counts.cache_hits;
  counts_.repeated = study.counts.repeated;
  counts_.performance_infeasible = study.counts.performance_infeasible;
}

std::vector<int> ParetoRunner::EvaluateBatch(const std::vector<DesignVariables>& designs) {
  std::vector<int> idx(designs.size(), -1);
  std::vector<DesignVariables> to_run;
  std::vector<int> run_recs;
  for (size_t q = 0; q < designs.size(); ++q) {
    const DesignKey key = KeyOf(designs[q]);
    if (auto it = memo_.find(key); it != memo_.end()) {
      idx[q] = it->second;
      ++counts_.repeated;
      continue;
    }
    Rec r;
    r.design = designs[q];
    const ConstraintEvaluation pe = constraints_(designs[q]);
    r.performance_ok = pe.ok;
    r.scaled = pe.scaled;
    r.cost = cost_model_.cost(designs[q]);
    const int i = static_cast<int>(recs_.size());
    if (r.performance_ok) {
      to_run.push_back(designs[q]);
      run_recs.push_back(i);
    } else {
      ++counts_.performance_infeasible;
    }
    memo_.emplace(key, i);
    recs_.push_back(r);
    ++counts_.evaluated;
    idx[q] = i;
  }
  if (!to_run.empty()) {
    const std::vector<DpOutcome> out = evaluator_(to_run);
    HEVSIZE_CHECK(out.size() == to_run.size()) << "evaluator returned " << out.size() << " for " << to_run.size();
    counts_.dp_runs += static_cast<int>(to_run.size());
    for (size_t k = 0; k < out.size(); ++k) {
      Rec& r = recs_[run_recs[k]];
      if (out[k].cache_hit) ++counts_.cache_hits;
      if (out[k].status == DpOutcome::Status::kOptimal) {
        r.feasible = true;
        r.l_per_100km = out[k].objective;
        r.fuel_g = out[k].fuel_g;
        r.objective_error_estimate = out[k].objective_error_estimate;
        r.battery_life_km = out[k].battery_life_km;
        r.battery_damage_per_100km = out[k].battery_damage_per_100km;
      }
    }
  }
  return idx;
}

int ParetoRunner::BestWithin(double eps) const {
  int best = -1;
  const double limit = eps * (1 + kCostSlack);
  for (int i = 0; i < static_cast<int>(recs_.size()); ++i) {
    const Rec& r = recs_[i];
    if (!r.feasible || !(r.cost.retail_usd <= limit)) continue;
    if (best < 0 || r.l_per_100km < recs_[best].l_per_100km ||
        (r.l_per_100km == recs_[best].l_per_100km && r.cost.retail_usd < recs_[best].cost.retail_usd)) {
      best = i;
    }
  }
  return best;
}

DesignVariables ParetoRunner::Cheapest(const DesignVariables& start) {
  const int d = vars_.size();
  const std::vector<double> u0 = UOf(start);
  const double scale = std::max(cost_model_.cost(start).retail_usd, 1.0);
  NloptSettings s;
  s.algorithm = NloptAlgorithm::kSlsqp;
  s.lower.assign(d, 0.0);
  s.upper.assign(d, 1.0);
  s.x0 = u0;
  s.xtol_abs = 1e-7;
  s.ftol_rel = 1e-12;
  s.max_evaluations = 500;
  const NloptRunResult run = RunNlopt(
      s, kNumStudyConstraints,
      [&](const std::vector<double>& u, std::vector<double>* grad) {
        const DesignVariables x = DesignAt(u);
        if (grad != nullptr) {
          const std::vector<double> g = RetailGradientU(x);
          for (int f = 0; f < d; ++f) (*grad)[f] = g[f] / scale;
        }
        return cost_model_.cost(x).retail_usd / scale;
      },
      [&](const std::vector<double>& u, std::vector<double>* values, std::vector<double>* jacobian) {
        const auto c = constraints_(DesignAt(u)).scaled;
        for (int j = 0; j < kNumStudyConstraints; ++j) (*values)[j] = c[j] + kCheapestMargin;
        if (jacobian == nullptr) return;
        ConstraintJacobian(u, kConstraintJacobianStep, kNumStudyConstraints,
                           [&](const std::vector<double>& at, double* out) {
                             const auto cc = constraints_(DesignAt(at)).scaled;
                             std::copy(cc.begin(), cc.end(), out);
                           },
                           jacobian);
      },
      [this] { return Cancelled(); });
  DesignVariables x = DesignAt(run.x.size() == u0.size() ? run.x : u0);
  if (constraints_(x).ok) return x;
  // SLSQP's point violates a constraint by round-off: bisect on the segment
  // from the (feasible) start towards it for the last feasible point.
  const std::vector<double> u1 = run.x.size() == u0.size() ? run.x : u0;
  double lo = 0, hi = 1;  // lo feasible (the start), hi not
  for (int it = 0; it < 50; ++it) {
    const double mid = 0.5 * (lo + hi);
    std::vector<double> um(d);
    for (int f = 0; f < d; ++f) um[f] = u0[f] + mid * (u1[f] - u0[f]);
    if (constraints_(DesignAt(um)).ok) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  std::vector<double> ul(d);
  for (int f = 0; f < d; ++f) ul[f] = u0[f] + lo * (u1[f] - u0[f]);
  return DesignAt(ul);
}

int ParetoRunner::RunEpsilon(double eps, const DesignVariables& start, ParetoPoint* point) {
  const int d = vars_.size();
  const size_t before = recs_.size();
  const int start_rec = EvaluateBatch({start})[0];
  // The penalty's reference: the start's fuel when feasible, else the fuel optimum's.
  const double reference = recs_[start_rec].feasible ? recs_[start_rec].l_per_100km : reference_fallback_;
  int iterations = 0;
  bool stop = false;
  auto penalized = [&](const Rec& r) {
    if (r.feasible) return r.l_per_100km;
    double violation = 0;
    for (double c : r.scaled) violation += std::max(c, 0.0);
    if (r.performance_ok) violation = std::max(violation, 1.0);  // DP infeasible
    return reference + spec_.penalty * violation;
  };
  NloptSettings s;
  s.algorithm = NloptAlgorithm::kSlsqp;
  s.lower.assign(d, 0.0);
  s.upper.assign(d, 1.0);
  s.x0 = UOf(start);
  s.xtol_abs = spec_.xtol;
  s.ftol_rel = spec_.ftol;
  s.max_evaluations = 20 * options_.max_iterations_per_point + 100;
  const NloptRunResult run = RunNlopt(
      s, kNumStudyConstraints + 1,
      [&](const std::vector<double>& u, std::vector<double>* grad) {
        if (grad != nullptr) {
          if (iterations >= options_.max_iterations_per_point) {
            stop = true;
            return reference;
          }
          ++iterations;
        }
        std::vector<DesignVariables> batch = {DesignAt(u)};
        FiniteDifferenceStencil stencil;
        if (grad != nullptr) {
          stencil = MakeFiniteDifferenceStencil(u, spec_.fd_step, spec_.central_differences);
          for (const std::vector<double>& p : stencil.points) batch.push_back(DesignAt(p));
        }
        const std::vector<int> idx = EvaluateBatch(batch);
        const Rec& center = recs_[idx[0]];
        const double f0 = penalized(center);
        if (grad != nullptr) {
          std::vector<FiniteDifferenceSample> sides;
          for (size_t i = 1; i < idx.size(); ++i) sides.push_back({penalized(recs_[idx[i]]), recs_[idx[i]].feasible});
          const std::vector<double> g = FiniteDifferenceGradient(stencil, u, {f0, center.feasible}, sides);
          std::copy(g.begin(), g.end(), grad->begin());
        }
        return f0;
      },
      [&](const std::vector<double>& u, std::vector<double>* values, std::vector<double>* jacobian) {
        const DesignVariables x = DesignAt(u);
        const auto c = constraints_(x).scaled;
        std::copy(c.begin(), c.end(), values->begin());
        (*values)[kNumStudyConstraints] = (cost_model_.cost(x).retail_usd - eps) / eps;
        if (jacobian == nullptr) return;
        std::vector<double> jac(static_cast<size_t>(kNumStudyConstraints) * d);
        ConstraintJacobian(u, kConstraintJacobianStep, kNumStudyConstraints,
                           [&](const std::vector<double>& at, double* out) {
                             const auto cc = constraints_(DesignAt(at)).scaled;
                             std::copy(cc.begin(), cc.end(), out);
                           },
                           &jac);
        std::copy(jac.begin(), jac.end(), jacobian->begin());
        const std::vector<double> g = RetailGradientU(x);
        for (int f = 0; f < d; ++f) (*jacobian)[static_cast<size_t>(kNumStudyConstraints) * d + f] = g[f] / eps;
      },
      [&] { return Cancelled() || stop; });
  point->run_message = std::string("NLopt ") + NloptOutcomeName(run.outcome) +
                       (stop ? " (iteration limit)" : "") + ", " + std::to_string(iterations) + " iterations";
  if (!Cancelled() && run.x.size() == static_cast<size_t>(d)) EvaluateBatch({DesignAt(run.x)});
  point->run_evaluations = static_cast<int>(recs_.size() - before);
  return start_rec;
}

ParetoPoint ParetoRunner::PointOf(int rec, double eps, bool cost_bound) const {
  ParetoPoint p;
  p.epsilon_usd = eps;
  if (rec < 0) return p;
  const Rec& r = recs_[rec];
  p.design = r.design;
  p.feasible = r.feasible;
  p.l_per_100km = r.l_per_100km;
  p.fuel_g = r.fuel_g;
  p.objective_error_estimate = r.objective_error_estimate;
  p.cost = r.cost;
  p.retail_cost_usd = r.cost.retail_usd;
  if (r.feasible && std::isfinite(r.l_per_100km) && r.l_per_100km >= 0) {
    const TcoBreakdown tco = ComputeTco(spec_.cost, r.cost, r.l_per_100km, r.battery_life_km);
    p.fuel_cost_usd = tco.fuel_cost_usd;
    p.tco_usd = tco.tco_usd;
    p.battery_life_km = r.battery_life_km;
    p.battery_damage_per_100km = r.battery_damage_per_100km;
    p.has_replacement = tco.has_replacement;
    p.replacement = tco.replacement;
  }
  const double tol = options_.binding_tolerance;
  if (cost_bound && (r.cost.retail_usd - eps) / eps > -tol) p.binding.push_back("retail_cost <= eps");
  for (int j = 0; j < kNumStudyConstraints; ++j) {
    if (r.scaled[j] > -tol) p.binding.push_back(kConstraintNames[j]);
  }
  const std::vector<double> u = UOf(r.design);
  for (size_t f = 0; f < vars_.indices().size(); ++f) {
    const std::string name = DesignVariableInfos()[vars_.indices()[f]].name;
    if (u[f] <= 1e-6) p.binding.push_back(name + " = lower");
    if (u[f] >= 1 - 1e-6) p.binding.push_back(name + " = upper");
  }
  return p;
}

ParetoResult ParetoRunner::Run() {
  const auto t0 = std::chrono::steady_clock::now();
  ParetoResult result;
  StudySpec fuel_spec = spec_;
  fuel_spec.objective = StudyObjective::kFuel;
  result.study = RunStudyWith(fuel_spec, constraints_, cost_model_, evaluator_, progress_, cancel_);
  Seed(result.study);
  auto finish = [&] {
    result.counts = counts_;
    result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return std::move(result);
  };
  if (Cancelled()) {
    result.cancelled = true;
    result.message = "cancelled";
    return finish();
  }
  if (!result.study.optimum.available) {
    result.message = "the fuel study found no feasible design: " + result.study.message;
    return finish();
  }
  const DesignVariables fuel_opt = result.study.optimum.design;
  const int fuel_rec = memo_.at(KeyOf(fuel_opt));
  reference_fallback_ = recs_[fuel_rec].l_per_100km;
  const double c_max = recs_[fuel_rec].cost.retail_usd;
  result.fuel_optimum = PointOf(fuel_rec, c_max, false);

  // The cheapest feasible design (cheap constraints only), then its DP.
  const DesignVariables cheap = Cheapest(fuel_opt);
  const int cheap_rec = EvaluateBatch({cheap})[0];
  const double c_min = std::min(recs_[cheap_rec].cost.retail_usd, c_max);
  result.cheapest = PointOf(cheap_rec, c_min, false);

  // The sweep, cheapest first, each run warm-started from its neighbour.
  const int n = options_.points;
  DesignVariables start = cheap;
  for (int k = 0; k < n && !Cancelled(); ++k) {
    const double eps = k == n - 1 ? c_max : c_min + k * (c_max - c_min) / (n - 1);
    if (progress_) {
      StudyEvent e;
      e.type = StudyEvent::Type::kPhase;
      e.phase = StudyPhase::kOptimizer;
      e.evaluations_done = counts_.evaluated;
      // An upper bound of what is left: each remaining run's iterations,
      // each with a gradient (2 per free variable, central) and a point.
      const int per_iteration = 1 + (spec_.central_differences ? 2 : 1) * static_cast<int>(vars_.indices().size());
      e.evaluations_planned = counts_.evaluated + (n - 1 - k) * options_.max_iterations_per_point * per_iteration;
      e.has_best = true;
      e.best_objective = reference_fallback_;  // the fuel study's optimum [L/100 km]
      e.message = "pareto point " + std::to_string(k + 1) + "/" + std::to_string(n) + ", retail cost <= " +
                  FixedDouble(eps, 0) + " $";
      progress_(e);
    }
    ParetoPoint p;
    int start_rec = -1;
    if (k < n - 1 && c_max > c_min) start_rec = RunEpsilon(eps, start, &p);
    // The last point (eps = C_max) is the least fuel of everything evaluated
    // within the fuel optimum's cost: the study's optimum unless a sweep run
    // found a design of less fuel (then this point duplicates that one and is
    // dropped).
    const int best = BestWithin(eps);
    ParetoPoint q = PointOf(best, eps, k < n - 1);
    q.run_message = k == n - 1 ? "the fuel optimum (study)" : p.run_message;
    q.run_evaluations = p.run_evaluations;
    q.start = start;
    if (!q.feasible) {
      q.run_outcome = ParetoRunOutcome::kInfeasible;
      q.outcome_detail = "no feasible design with retail cost <= " + FixedDouble(eps, 0) + " $";
    } else if (start_rec >= 0 && recs_[start_rec].feasible) {
      const Rec& from = recs_[start_rec];
      const Rec& to = recs_[best];
      const double resolution = kParetoFuelResolutionL100km;
      if (!(to.l_per_100km < from.l_per_100km - resolution)) {
        q.run_outcome = ParetoRunOutcome::kStalled;
        q.outcome_detail = (best == start_rec ? "ended at its start (" + FixedDouble(from.l_per_100km, 4) + " L/100 km)"
                                              : "fuel " + FixedDouble(from.l_per_100km, 4) + " -> " +
                                                    FixedDouble(to.l_per_100km, 4) +
                                                    " L/100 km from its start, not more than the resolution " +
                                                    ShortestDouble(resolution)) +
                           "; " + p.run_message;
      }
    }
    if (best >= 0) start = recs_[best].design;
    result.sweep.push_back(std::move(q));
  }
  if (Cancelled()) {
    result.cancelled = true;
    result.message = "cancelled";
    return finish();
  }

  result.counts = counts_;
  AssembleParetoFront(&result);
  counts_ = result.counts;
  result.ok = true;
  result.message = std::to_string(result.front.size()) + " non-dominated points of " +
                   std::to_string(result.sweep.size()) + ", retail cost " + FixedDouble(c_min, 0) + " ... " +
                   FixedDouble(c_max, 0) + " $";
  if (counts_.points_merged > 0) result.message += ", " + std::to_string(counts_.points_merged) + " merged";
  if (!result.gaps.empty()) {
    result.message += ", " + std::to_string(result.gaps.size()) + (result.gaps.size() == 1 ? " gap" : " gaps") +
                      " (stalled or infeasible epsilon runs)";
  }
  return finish();
}

std::string EpsRange(double lo, double hi) {
  return lo == hi ? FixedDouble(lo, 0) + " $" : FixedDouble(lo, 0) + " ... " + FixedDouble(hi, 0) + " $";
}

std::string GapReason(const ParetoGap& g) {
  std::string out;
  if (g.stalled > 0) {
    out += std::to_string(g.stalled) + (g.stalled == 1 ? " epsilon run stalled" : " epsilon runs stalled");
  }
  if (g.infeasible > 0) {
    out += (out.empty() ? "" : ", ") + std::to_string(g.infeasible) +
           (g.infeasible == 1 ? " epsilon bound without" : " epsilon bounds without") + " a feasible design";
  }
  return out + " (eps " + EpsRange(g.epsilon_from_usd, g.epsilon_to_usd) + ")";
}

}  // namespace

const char* ParetoRunOutcomeName(ParetoRunOutcome o) {
  switch (o) {
    case ParetoRunOutcome::kOk: return "ok";
    case ParetoRunOutcome::kStalled: return "stalled";
    case ParetoRunOutcome::kInfeasible: return "infeasible";
    case ParetoRunOutcome::kMerged: return "merged";
    case ParetoRunOutcome::kDominated: return "dominated";
  }
  return "?";
}

bool ParetoWithinResolution(const ParetoPoint& a, const ParetoPoint& b) {
  if (!a.feasible || !b.feasible) return false;
  const double cost_resolution =
      std::max(kParetoCostResolutionUsd,
               kParetoCostResolutionRelative * std::max(std::fabs(a.retail_cost_usd), std::fabs(b.retail_cost_usd)));
  const double fuel_resolution = std::max(kParetoFuelResolutionL100km,
                                          std::max(a.objective_error_estimate, b.objective_error_estimate));
  return std::fabs(a.retail_cost_usd - b.retail_cost_usd) <= cost_resolution &&
         std::fabs(a.l_per_100km - b.l_per_100km) <= fuel_resolution;
}

void AssembleParetoFront(ParetoResult* result) {
  std::vector<ParetoPoint>& sweep = result->sweep;
  const int n = static_cast<int>(sweep.size());
  std::vector<double> cost, fuel;
  for (const ParetoPoint& p : sweep) {
    cost.push_back(p.feasible ? p.retail_cost_usd : NAN);
    fuel.push_back(p.feasible ? p.l_per_100km : NAN);
  }
  // NonDominated is by increasing cost and strictly decreasing fuel, so a
  // point within the resolution of the last kept one has less fuel: it
  // replaces it.
  const std::vector<int> non_dominated = NonDominated(cost, fuel);
  std::vector<int> kept, merged_into(n, -1);
  for (int i : non_dominated) {
    if (!kept.empty() && ParetoWithinResolution(sweep[kept.back()], sweep[i])) {
      merged_into[kept.back()] = i;
      kept.back() = i;
    } else {
      kept.push_back(i);
    }
  }
  std::vector<bool> on_front(n, false);
  for (int i : kept) on_front[i] = true;
  ParetoCounts& c = result->counts;
  c.points_infeasible = c.points_dominated = c.points_merged = c.points_stalled = 0;
  for (int i = 0; i < n; ++i) {
    ParetoPoint& p = sweep[i];
    int into = merged_into[i];
    while (into >= 0 && merged_into[into] >= 0) into = merged_into[into];
    if (into >= 0) ++c.points_merged;
    if (p.feasible && into < 0 && !on_front[i]) ++c.points_dominated;
    if (p.run_outcome == ParetoRunOutcome::kInfeasible) ++c.points_infeasible;
    if (p.run_outcome == ParetoRunOutcome::kStalled) ++c.points_stalled;
    if (p.run_outcome != ParetoRunOutcome::kOk) continue;
    if (into >= 0) {
      const ParetoPoint& q = sweep[into];
      p.run_outcome = ParetoRunOutcome::kMerged;
      p.outcome_detail = "merged into the point of eps " + FixedDouble(q.epsilon_usd, 0) + " $ (" +
                         FixedDouble(std::fabs(q.retail_cost_usd - p.retail_cost_usd), 2) + " $ and " +
                         FixedDouble(std::fabs(q.l_per_100km - p.l_per_100km), 4) + " L/100 km apart)";
    } else if (!on_front[i]) {
      p.run_outcome = ParetoRunOutcome::kDominated;
      for (int j : kept) {
        if (sweep[j].retail_cost_usd <= p.retail_cost_usd && sweep[j].l_per_100km <= p.l_per_100km) {
          p.outcome_detail = "dominated by or equal to the point of eps " + FixedDouble(sweep[j].epsilon_usd, 0) + " $";
          break;
        }
      }
    }
  }
  result->front.clear();
  for (int i : kept) result->front.push_back(sweep[i]);

  // Gaps: the stalled and infeasible bounds, grouped by the front interval
  // they fall in (the last front point at or below the bound).
  result->gaps.clear();
  const int m = static_cast<int>(result->front.size());
  int gap_lo = -2;
  for (const ParetoPoint& p : sweep) {
    if (p.run_outcome != ParetoRunOutcome::kStalled && p.run_outcome != ParetoRunOutcome::kInfeasible) continue;
    const double limit = p.epsilon_usd * (1 + kCostSlack);
    int lo = -1;
    while (lo + 1 < m && result->front[lo + 1].retail_cost_usd <= limit) ++lo;
    if (result->gaps.empty() || lo != gap_lo) {
      ParetoGap g;
      g.epsilon_from_usd = p.epsilon_usd;
      g.from_usd = lo >= 0 ? result->front[lo].retail_cost_usd : p.epsilon_usd;
      result->gaps.push_back(g);
      gap_lo = lo;
    }
    ParetoGap& g = result->gaps.back();
    g.epsilon_to_usd = p.epsilon_usd;
    g.to_usd = lo + 1 < m ? result->front[lo + 1].retail_cost_usd : p.epsilon_usd;
    (p.run_outcome == ParetoRunOutcome::kStalled ? g.stalled : g.infeasible) += 1;
  }
  for (ParetoGap& g : result->gaps) g.reason = GapReason(g);

  result->tco_index = -1;
  for (int i = 0; i < m; ++i) {
    if (result->tco_index < 0 || result->front[i].tco_usd < result->front[result->tco_index].tco_usd) {
      result->tco_index = i;
    }
  }
  if (result->tco_index >= 0) result->front[result->tco_index].tco_optimal = true;
}

std::vector<int> NonDominated(const std::vector<double>& cost, const std::vector<double>& fuel) {
  HEVSIZE_CHECK(cost.size() == fuel.size()) << cost.size() << " costs for " << fuel.size() << " fuels";
  std::vector<int> order;
  for (int i = 0; i < static_cast<int>(cost.size()); ++i) {
    if (std::isfinite(cost[i]) && std::isfinite(fuel[i])) order.push_back(i);
  }
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    if (cost[a] != cost[b]) return cost[a] < cost[b];
    return fuel[a] < fuel[b];
  });
  // Sorted by cost: a point is kept iff its fuel is strictly below every
  // kept point's (all of which cost no more).
  std::vector<int> kept;
  for (int i : order) {
    if (kept.empty() || fuel[i] < fuel[kept.back()]) kept.push_back(i);
  }
  return kept;
}

ParetoResult RunPareto(const StudySpec& spec, const ParetoOptions& options, const ModelParameters& params,
                       const std::vector<DriveCycle>& cycles, const BatchEvaluator& evaluator,
                       const StudyProgress& progress, const CancellationToken* cancel) {
  HEVSIZE_CHECK(cycles.size() == spec.cycles.size()) << cycles.size() << " cycles for " << spec.cycles.size();
  ModelParameters p = params;
  p.bounds = spec.performance_bounds();
  return RunParetoWith(spec, options, MakePerformanceConstraints(p, cycles), MakeStudyCostModel(spec.cost, params),
                       evaluator, progress, cancel);
}

ParetoResult RunParetoWith(const StudySpec& spec, const ParetoOptions& options, const ConstraintEvaluator& constraints,
                           const StudyCostModel& cost_model, const BatchEvaluator& evaluator,
                           const StudyProgress& progress, const CancellationToken* cancel) {
  const Status s = ValidateStudySpec(spec);
  HEVSIZE_CHECK(s.ok()) << s.ToString();
  const Status o = ValidateParetoOptions(options);
  HEVSIZE_CHECK(o.ok()) << o.ToString();
  HEVSIZE_CHECK(cost_model.cost && cost_model.retail_gradient) << "StudyCostModel with an empty function";
  ParetoRunner runner(spec, options, constraints, cost_model, evaluator, progress, cancel);
  return runner.Run();
}

}  // namespace hevsize::engine
