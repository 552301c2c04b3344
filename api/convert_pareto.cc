// Copyright 2026 The hevsize Authors.
//
// The fuel-cost Pareto front's conversion (engine::ParetoResult ->
// hevsize.v1.ParetoFront and the PARETO study's StudyResult); declared in
// api/convert.h with the rest of the seam.
#include "api/convert.h"

namespace hevsize::api {

namespace {

hevsize::v1::ParetoRunOutcome ParetoRunOutcomeToProto(engine::ParetoRunOutcome o) {
  switch (o) {
    case engine::ParetoRunOutcome::kOk: return hevsize::v1::PARETO_RUN_OUTCOME_OK;
    case engine::ParetoRunOutcome::kStalled: return hevsize::v1::PARETO_RUN_OUTCOME_STALLED;
    case engine::ParetoRunOutcome::kInfeasible: return hevsize::v1::PARETO_RUN_OUTCOME_INFEASIBLE;
    case engine::ParetoRunOutcome::kMerged: return hevsize::v1::PARETO_RUN_OUTCOME_MERGED;
    case engine::ParetoRunOutcome::kDominated: return hevsize::v1::PARETO_RUN_OUTCOME_DOMINATED;
  }
  return hevsize::v1::PARETO_RUN_OUTCOME_UNSPECIFIED;
}

hevsize::v1::ParetoPoint ParetoPointToProto(const engine::ParetoPoint& q) {
  hevsize::v1::ParetoPoint p;
  p.set_epsilon_usd(q.epsilon_usd);
  *p.mutable_design() = DesignToProto(q.design);
  p.set_feasible(q.feasible);
  if (q.feasible) {
    p.set_l_per_100km(q.l_per_100km);
    p.set_fuel_g(q.fuel_g);
    p.set_fuel_cost_usd(q.fuel_cost_usd);
    p.set_tco_usd(q.tco_usd);
    p.set_battery_life_km(q.battery_life_km);
    p.set_battery_damage_per_100km(q.battery_damage_per_100km);
    if (q.has_replacement) *p.mutable_replacement() = PackReplacementToProto(q.replacement);
  }
  *p.mutable_cost() = ComponentCostToProto(q.cost);
  p.set_retail_cost_usd(q.retail_cost_usd);
  p.set_tco_optimal(q.tco_optimal);
  for (const std::string& b : q.binding) p.add_binding(b);
  *p.mutable_start() = DesignToProto(q.start);
  p.set_run_message(q.run_message);
  p.set_run_evaluations(q.run_evaluations);
  p.set_objective_error_estimate(q.objective_error_estimate);
  p.set_run_outcome(ParetoRunOutcomeToProto(q.run_outcome));
  p.set_outcome_detail(q.outcome_detail);
  return p;
}

}  // namespace

hevsize::v1::ParetoFront ParetoFrontToProto(const engine::ParetoResult& r) {
  hevsize::v1::ParetoFront p;
  p.set_ok(r.ok);
  p.set_message(r.message);
  for (const engine::ParetoPoint& q : r.front) *p.add_front() = ParetoPointToProto(q);
  p.set_tco_index(r.tco_index);
  *p.mutable_fuel_optimum() = ParetoPointToProto(r.fuel_optimum);
  *p.mutable_cheapest() = ParetoPointToProto(r.cheapest);
  for (const engine::ParetoPoint& q : r.sweep) *p.add_sweep() = ParetoPointToProto(q);
  hevsize::v1::ParetoCounts* c = p.mutable_counts();
  c->set_evaluated(r.counts.evaluated);
  c->set_dp_runs(r.counts.dp_runs);
  c->set_cache_hits(r.counts.cache_hits);
  c->set_repeated(r.counts.repeated);
  c->set_performance_infeasible(r.counts.performance_infeasible);
  c->set_points_infeasible(r.counts.points_infeasible);
  c->set_points_dominated(r.counts.points_dominated);
  c->set_points_merged(r.counts.points_merged);
  c->set_points_stalled(r.counts.points_stalled);
  p.set_wall_s(r.wall_s);
  for (const engine::ParetoGap& g : r.gaps) {
    hevsize::v1::ParetoGap* q = p.add_gaps();
    q->set_from_usd(g.from_usd);
    q->set_to_usd(g.to_usd);
    q->set_epsilon_from_usd(g.epsilon_from_usd);
    q->set_epsilon_to_usd(g.epsilon_to_usd);
    q->set_stalled(g.stalled);
    q->set_infeasible(g.infeasible);
    q->set_reason(g.reason);
  }
  return p;
}

hevsize::v1::StudyResult ParetoStudyResultToProto(const engine::StudySpec& spec, const engine::ParetoResult& r,
                                                  const engine::ModelParameters& model) {
  hevsize::v1::StudyResult p = StudyResultToProto(spec, r.study, model);
  *p.mutable_pareto() = ParetoFrontToProto(r);
  if (r.cancelled) p.set_termination(hevsize::v1::STUDY_TERMINATION_CANCELLED);
  return p;
}

}  // namespace hevsize::api
