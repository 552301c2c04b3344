// Copyright 2026 The hevsize Authors.
//
// StudyView (figures.h): one input for a finished and for a running study,
// and the deterministic downsampling of its evaluations.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "engine/common/check.h"
#include "figures/figures.h"

namespace hevsize::figures {

namespace v1 = hevsize::v1;

namespace {

// The fields every view takes from the Study itself.
StudyView ViewOfStudy(const v1::Study& study) {
  StudyView view;
  view.id = study.id();
  view.name = study.spec().name();
  view.state = study.state();
  view.kind = study.spec().kind() == v1::STUDY_KIND_PARETO ? v1::STUDY_KIND_PARETO : v1::STUDY_KIND_SIZING;
  view.spec = study.spec();
  view.progress = study.progress();
  return view;
}

}  // namespace

StudyView StudyViewFromStudy(const v1::Study& study) {
  StudyView view = ViewOfStudy(study);
  view.last_sequence = study.progress().last_sequence();
  if (study.has_baseline()) {
    view.has_baseline = true;
    view.baseline = study.baseline();
  }
  if (study.has_optimum()) {
    view.has_optimum = true;
    view.optimum = study.optimum();
  }
  view.improvement_percent = study.improvement_percent();
  if (!study.has_result()) return view;
  const v1::StudyResult& r = study.result();
  view.finished = true;
  view.evaluations.assign(r.evaluations().begin(), r.evaluations().end());
  view.iterations.assign(r.iterations().begin(), r.iterations().end());
  view.iterations_complete = true;
  if (r.has_response_surface() && r.response_surface().terms_size() > 0) {
    view.has_response_surface = true;
    view.response_surface = r.response_surface();
  }
  view.table3.assign(r.table3().begin(), r.table3().end());
  if (r.has_baseline()) {
    view.has_baseline = true;
    view.baseline = r.baseline();
  }
  if (r.has_optimum()) {
    view.has_optimum = true;
    view.optimum = r.optimum();
  }
  view.improvement_percent = r.improvement_percent();
  if (r.has_pareto()) {
    view.has_pareto = true;
    view.pareto = r.pareto();
  }
  view.termination = r.termination();
  view.starts.assign(r.starts().begin(), r.starts().end());
  view.near_optimal = r.near_optimal();
  view.warnings.assign(r.warnings().begin(), r.warnings().end());
  return view;
}

v1::StudyPoint PointFromEvaluation(const v1::DesignEvaluation& e, int index) {
  v1::StudyPoint p;
  p.set_index(index);
  *p.mutable_design() = e.design();
  p.set_status(e.status());
  p.set_performance_ok(e.status() != v1::EVALUATION_STATUS_PERFORMANCE_INFEASIBLE);
  p.set_dp_run(e.status() == v1::EVALUATION_STATUS_OPTIMAL || e.status() == v1::EVALUATION_STATUS_DP_INFEASIBLE ||
               e.status() == v1::EVALUATION_STATUS_FAILED);
  p.set_feasible(e.status() == v1::EVALUATION_STATUS_OPTIMAL);
  if (p.feasible()) {
    p.set_l_per_100km(e.l_per_100km());
    p.set_fuel_g(e.fuel_g());
  }
  p.set_violations(e.violations());
  p.set_cache_hit(e.cache_hit());
  return p;
}

void AppendEvent(const v1::StudyEvent& event, StudyView* view) {
  HEVSIZE_CHECK(view != nullptr);
  if (event.sequence() <= view->last_sequence) return;
  view->last_sequence = event.sequence();
  if (event.has_progress()) view->progress = event.progress();
  switch (event.type()) {
    case v1::StudyEvent::TYPE_EVALUATION: {
      v1::StudyPoint p = PointFromEvaluation(event.evaluation(), static_cast<int>(view->evaluations.size()));
      p.set_phase(event.progress().phase());
      p.set_iteration(event.progress().iteration());
      view->evaluations.push_back(std::move(p));
      break;
    }
    case v1::StudyEvent::TYPE_ITERATION: {
      v1::OptimizerIteration it;
      it.set_iteration(event.progress().iteration());
      if (event.progress().has_best()) {
        // A server without best_objective (objective_unit unset) sends the fuel only.
        const v1::StudyProgress& pr = event.progress();
        it.set_best_objective(pr.objective_unit().empty() ? pr.best_l_per_100km() : pr.best_objective());
        *it.mutable_design() = event.progress().best_design();
      }
      it.set_evaluations(event.progress().done());
      view->iterations.push_back(std::move(it));
      view->iterations_complete = false;
      break;
    }
    case v1::StudyEvent::TYPE_FINISHED:
      view->state = event.state();
      break;
    default:
      break;
  }
}

StudyView StudyViewFromEvents(const v1::Study& study, const std::vector<v1::StudyEvent>& events) {
  StudyView view = ViewOfStudy(study);
  view.evaluations.reserve(events.size());
  for (const v1::StudyEvent& e : events) AppendEvent(e, &view);
  return view;
}

std::vector<int> SamplePoints(const std::vector<v1::StudyPoint>& points, int max_points) {
  HEVSIZE_CHECK(max_points >= 1);
  const int n = static_cast<int>(points.size());
  std::vector<int> all;
  if (n <= max_points) {
    all.resize(n);
    for (int k = 0; k < n; ++k) all[k] = k;
    return all;
  }
  // 1. The feasible best-so-far improvements, in order.
  std::vector<int> improving;
  double best = INFINITY;
  for (int k = 0; k < n; ++k) {
    if (points[k].feasible() && points[k].l_per_100km() < best) {
      best = points[k].l_per_100km();
      improving.push_back(k);
    }
  }
  std::vector<char> keep(n, 0);
  int kept = 0;
  auto mark = [&](int k) {
    if (!keep[k]) {
      keep[k] = 1;
      ++kept;
    }
  };
  mark(0);
  mark(n - 1);
  const int room_for_best = max_points - kept;
  if (static_cast<int>(improving.size()) <= room_for_best) {
    for (int k : improving) mark(k);
  } else if (room_for_best > 0) {
    // Stride over the improvements, always keeping the last (the best).
    const int m = static_cast<int>(improving.size());
    const int stride = (m + room_for_best - 1) / room_for_best;
    mark(improving[m - 1]);
    for (int q = m - 1 - stride; q >= 0 && kept < max_points; q -= stride) mark(improving[q]);
  }
  // 2. A stride sample of the rest.
  const int room = max_points - kept;
  if (room > 0) {
    // The j-th pick (j = 0 .. room-1) is the floor(j * rest / room)-th of
    // the points not yet kept: exactly `room` picks, evenly spread.
    const std::int64_t rest = n - kept;
    std::int64_t seen = 0, j = 0, target = 0;
    for (int k = 0; k < n && j < room; ++k) {
      if (keep[k]) continue;
      if (seen == target) {
        mark(k);
        ++j;
        target = j * rest / room;
      }
      ++seen;
    }
  }
  std::vector<int> out;
  out.reserve(kept);
  for (int k = 0; k < n; ++k) {
    if (keep[k]) out.push_back(k);
  }
  return out;
}

}  // namespace hevsize::figures
