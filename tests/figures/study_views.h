// Copyright 2026 The hevsize Authors.
//
// The small study views of the figures' tests (figures_test.cc,
// surface_figures_test.cc): five evaluations over motorp x vdscale and a
// plane as the response surface, every number stated by hand.
#ifndef HEVSIZE_TESTS_FIGURES_STUDY_VIEWS_H_
#define HEVSIZE_TESTS_FIGURES_STUDY_VIEWS_H_

#include "figures/figures.h"
#include "hevsize/v1/sizing_service.pb.h"

namespace hevsize::figures::test_views {

namespace v1 = hevsize::v1;

inline v1::DesignVariables Design(double motorp, double vdscale, double i0) {
  v1::DesignVariables d;
  d.set_mot_tor(1);
  d.set_mot_spd(1);
  d.set_motorp(motorp);
  d.set_vdscale(vdscale);
  d.set_sscale(1);
  d.set_bat_num(1);
  d.set_bat_ah(1);
  d.set_i0(i0);
  return d;
}

inline v1::StudyPoint Point(int index, bool feasible, double l, double motorp, double vdscale, v1::StudyPhase phase) {
  v1::StudyPoint p;
  p.set_index(index);
  p.set_phase(phase);
  p.set_feasible(feasible);
  p.set_performance_ok(feasible);
  if (feasible) p.set_l_per_100km(l);
  *p.mutable_design() = Design(motorp, vdscale, 4);
  return p;
}

// motorp free over [0.5, 1.5], vdscale over [0.7, 1.5], i0 over [2, 8], the rest fixed at 1.
inline v1::StudySpec Spec() {
  v1::StudySpec s;
  s.set_name("test");
  for (const char* name : {"mot_tor", "mot_spd", "sscale", "bat_num", "bat_ah"}) {
    v1::VariableSpec* v = s.add_variables();
    v->set_name(name);
    v->set_fixed(true);
    v->set_value(1);
  }
  auto add_free = [&](const char* name, double lo, double hi) {
    v1::VariableSpec* v = s.add_variables();
    v->set_name(name);
    v->set_lower(lo);
    v->set_upper(hi);
  };
  add_free("motorp", 0.5, 1.5);
  add_free("vdscale", 0.7, 1.5);
  add_free("i0", 2, 8);
  return s;
}

// Five evaluations: objectives 20, 19, 18.5, (infeasible), 17.
inline StudyView FiveView() {
  StudyView v;
  v.spec = Spec();
  v.evaluations = {Point(0, true, 20, 1, 1, v1::STUDY_PHASE_DOE), Point(1, true, 19, 0.6, 0.8, v1::STUDY_PHASE_DOE),
                   Point(2, true, 18.5, 1.2, 1.3, v1::STUDY_PHASE_DOE), Point(3, false, 0, 1.5, 0.7, v1::STUDY_PHASE_DOE),
                   Point(4, true, 17, 1.4, 1.1, v1::STUDY_PHASE_OPTIMIZER)};
  return v;
}

// The response surface y = 10 + z_motorp + 2 z_vdscale + 0.5 z_i0 (a plane).
inline void AddPlaneSurface(StudyView* v) {
  v->has_response_surface = true;
  v->finished = true;
  v1::ResponseSurface& rs = v->response_surface;
  rs.set_model(v1::ResponseSurface::MODEL_LINEAR);
  for (const char* n : {"motorp", "vdscale", "i0"}) rs.add_variable_names(n);
  auto term = [&](const char* name, int i, double b) {
    v1::ResponseTerm* t = rs.add_terms();
    t->set_name(name);
    t->set_i(i);
    t->set_j(-1);
    t->set_coefficient(b);
  };
  term("1", -1, 10);
  term("motorp", 0, 1);
  term("vdscale", 1, 2);
  term("i0", 2, 0.5);
  auto pareto = [&](const char* name, int i, double b, double pct) {
    v1::ResponseTerm* t = rs.add_pareto();
    t->set_name(name);
    t->set_i(i);
    t->set_j(-1);
    t->set_coefficient(b);
    t->set_effect_percent(pct);
  };
  // |b| sum 3.5: 2/3.5 = 57.14 %, 1/3.5 = 28.57 %, 0.5/3.5 = 14.29 %.
  pareto("vdscale", 1, 2, 100 * 2 / 3.5);
  pareto("motorp", 0, 1, 100 * 1 / 3.5);
  pareto("i0", 2, -0.5, 100 * 0.5 / 3.5);
  rs.set_r_squared(1);
  rs.set_points(30);
}

}  // namespace hevsize::figures::test_views

#endif  // HEVSIZE_TESTS_FIGURES_STUDY_VIEWS_H_
