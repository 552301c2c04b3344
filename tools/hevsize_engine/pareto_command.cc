// Copyright 2026 The hevsize Authors.
//
// hevsize-engine pareto: the fuel-cost Pareto front offline
// (engine/design/pareto.h). --json prints
//   {"front": [{"design": {...}, "l_per_100km", "retail_cost_usd", "tco_usd",
//               "feasible", "fuel_cost_usd", "epsilon_usd", "tco_optimal",
//               "battery_life_km", "battery_damage_per_100km", "battery_replacement"
//               (hevsize-2027),
//               "binding": [...]}, ...],
//    "fuel_optimum": {...}, "cheapest": {...}, "sweep": [...],
//    "tco_index", "counts": {...}, "wall_s", "message"}
// rendered with engine/common/json (numbers shortest round-trip).
#include <unistd.h>

#include <cstdio>
#include <iostream>

#include "engine/common/format.h"
#include "engine/common/json.h"
#include "engine/design/evaluator.h"
#include "engine/design/pareto.h"
#include "engine/powertrain/design_variables.h"
#include "engine/report/reports.h"
#include "tools/hevsize_engine/commands.h"

namespace hevsize::tool {

namespace {

Json PointToJson(const engine::ParetoPoint& p) {
  Json j = Json::Object();
  j.Set("design", report::DesignToJson(p.design));
  j.Set("l_per_100km", p.feasible ? Json(p.l_per_100km) : Json());
  j.Set("retail_cost_usd", p.retail_cost_usd);
  j.Set("tco_usd", p.feasible ? Json(p.tco_usd) : Json());
  j.Set("feasible", p.feasible);
  j.Set("fuel_g", p.feasible ? Json(p.fuel_g) : Json());
  j.Set("fuel_cost_usd", p.feasible ? Json(p.fuel_cost_usd) : Json());
  Json cost = Json::Object();
  cost.Set("battery", p.cost.battery_usd);
  cost.Set("motor", p.cost.motor_usd);
  cost.Set("engine", p.cost.engine_usd);
  cost.Set("retail", p.cost.retail_usd);
  j.Set("cost_usd", cost);
  if (p.feasible && p.battery_life_km > 0) {
    j.Set("battery_life_km", p.battery_life_km);
    j.Set("battery_damage_per_100km", p.battery_damage_per_100km);
  }
  if (p.feasible && p.has_replacement) j.Set("battery_replacement", ReplacementJson(p.replacement));
  j.Set("epsilon_usd", p.epsilon_usd);
  j.Set("tco_optimal", p.tco_optimal);
  Json binding = Json::Array();
  for (const std::string& b : p.binding) binding.push_back(b);
  j.Set("binding", binding);
  j.Set("run", p.run_message);
  j.Set("run_evaluations", p.run_evaluations);
  j.Set("objective_error_estimate", p.objective_error_estimate);
  j.Set("run_outcome", engine::ParetoRunOutcomeName(p.run_outcome));
  j.Set("outcome_detail", p.outcome_detail);
  return j;
}

Json ParetoToJson(const engine::ParetoResult& r) {
  Json j = Json::Object();
  Json front = Json::Array();
  for (const engine::ParetoPoint& p : r.front) front.push_back(PointToJson(p));
  j.Set("front", front);
  j.Set("ok", r.ok);
  j.Set("message", r.message);
  j.Set("tco_index", r.tco_index);
  j.Set("fuel_optimum", PointToJson(r.fuel_optimum));
  j.Set("cheapest", PointToJson(r.cheapest));
  Json sweep = Json::Array();
  for (const engine::ParetoPoint& p : r.sweep) sweep.push_back(PointToJson(p));
  j.Set("sweep", sweep);
  Json c = Json::Object();
  c.Set("evaluated", r.counts.evaluated);
  c.Set("dp_runs", r.counts.dp_runs);
  c.Set("cache_hits", r.counts.cache_hits);
  c.Set("repeated", r.counts.repeated);
  c.Set("performance_infeasible", r.counts.performance_infeasible);
  c.Set("points_infeasible", r.counts.points_infeasible);
  c.Set("points_dominated", r.counts.points_dominated);
  c.Set("points_merged", r.counts.points_merged);
  c.Set("points_stalled", r.counts.points_stalled);
  c.Set("study_evaluated", r.study.counts.evaluated);
  j.Set("counts", c);
  Json gaps = Json::Array();
  for (const engine::ParetoGap& g : r.gaps) {
    Json q = Json::Object();
    q.Set("from_usd", g.from_usd);
    q.Set("to_usd", g.to_usd);
    q.Set("epsilon_from_usd", g.epsilon_from_usd);
    q.Set("epsilon_to_usd", g.epsilon_to_usd);
    q.Set("stalled", g.stalled);
    q.Set("infeasible", g.infeasible);
    q.Set("reason", g.reason);
    gaps.push_back(q);
  }
  j.Set("gaps", gaps);
  j.Set("study_termination", engine::StudyTerminationName(r.study.termination));
  j.Set("wall_s", r.wall_s);
  return j;
}

}  // namespace

std::string ParetoFrontTable(const engine::ParetoResult& r) {
  std::string out;
  char line[512];
  std::snprintf(line, sizeof(line), "  %3s %10s %10s %10s %10s  %-46s %s\n", "#", "retail $", "L/100 km", "TCO $",
                "eps $", ("design (" + engine::DesignVariableNames(" ") + ")").c_str(), "binding");
  out += line;
  for (size_t i = 0; i < r.front.size(); ++i) {
    const engine::ParetoPoint& p = r.front[i];
    const auto x = p.design.ToArray();
    std::string binding;
    for (size_t b = 0; b < p.binding.size(); ++b) binding += (b ? ", " : "") + p.binding[b];
    std::snprintf(line, sizeof(line),
                  "  %3zu %10.0f %10.4f %10.0f %10.0f  %5.3f %5.3f %5.3f %5.3f %5.3f %5.3f %5.3f %5.3f %s%s%s\n", i,
                  p.retail_cost_usd, p.l_per_100km, p.tco_usd, p.epsilon_usd, x[0], x[1], x[2], x[3], x[4], x[5],
                  x[6], x[7], binding.c_str(),
                  p.run_outcome == engine::ParetoRunOutcome::kStalled ? "  (its run stalled)" : "",
                  p.tco_optimal ? "  <- TCO optimum" : "");
    out += line;
  }
  // docs/how-to/pareto-front.md#merged-points-and-gaps
  for (const engine::ParetoGap& g : r.gaps) {
    out += "  gap " + FixedDouble(g.from_usd, 0) + " ... " + FixedDouble(g.to_usd, 0) + " $: " + g.reason +
           "; the front is not explored there\n";
  }
  return out;
}

int RunParetoCommand(const ParetoArgs& a) {
  auto setup = LoadStudySetup(a.spec, a.cycle, a.cycles_dir, a.model);
  if (!setup.ok()) return Fail(setup.status());
  setup->spec.kind = engine::StudyKind::kPareto;
  if (a.points) setup->spec.pareto.points = *a.points;
  if (a.max_iterations_per_point) setup->spec.pareto.max_iterations_per_point = *a.max_iterations_per_point;
  if (Status s = engine::ValidateStudySpec(setup->spec); !s.ok()) return Fail(s);
  const engine::ParetoOptions& options = setup->spec.pareto;
  if (Status s = engine::ValidateDpOptionsForModel(setup->spec.dp, setup->params, "spec.dp."); !s.ok()) return Fail(s);
  const engine::BatchEvaluator evaluator = engine::MakeLocalEvaluator(
      setup->params, setup->weighted, engine::StudyDpOptions(setup->spec, setup->params), a.threads);
  const bool progress = !a.quiet && ::isatty(2);
  const engine::ParetoResult r = engine::RunPareto(
      setup->spec, options, setup->params, setup->cycles, evaluator, [&](const engine::StudyEvent& e) {
        if (progress && e.type == engine::StudyEvent::Type::kPhase) std::cerr << e.message << "\n";
      });
  if (a.json) {
    std::cout << ParetoToJson(r).Pretty() << "\n";
    return kExitOk;
  }
  std::cout << "Pareto front of fuel vs retail component cost (epsilon-constraint, " << options.points
            << " points): " << r.message << "\n"
            << "  fuel study: " << engine::StudyTerminationName(r.study.termination) << ", "
            << r.study.counts.evaluated << " evaluations\n"
            << "  all: evaluations " << r.counts.evaluated << ", DP runs " << r.counts.dp_runs << ", reused "
            << r.counts.repeated << " (memo) + " << r.counts.cache_hits << " (evaluator cache), points dropped "
            << r.counts.points_dominated << " dominated + " << r.counts.points_merged << " merged + "
            << r.counts.points_infeasible << " infeasible, " << r.counts.points_stalled << " runs stalled, wall "
            << FixedDouble(r.wall_s, 1) << " s\n";
  if (!r.ok) return kExitOk;
  std::cout << "  fuel optimum: " << FixedDouble(r.fuel_optimum.l_per_100km, 4) << " L/100 km, retail "
            << FixedDouble(r.fuel_optimum.retail_cost_usd, 0) << " $, TCO " << FixedDouble(r.fuel_optimum.tco_usd, 0)
            << " $\n"
            << "  cheapest feasible: retail " << FixedDouble(r.cheapest.retail_cost_usd, 0) << " $"
            << (r.cheapest.feasible ? ", " + FixedDouble(r.cheapest.l_per_100km, 4) + " L/100 km" : ", DP-infeasible")
            << "\n\n"
            << ParetoFrontTable(r);
  return kExitOk;
}

}  // namespace hevsize::tool
