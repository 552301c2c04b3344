// Copyright 2026 The hevsize Authors.
//
// Rendering the study figures of hevsize_figures with 100 000 evaluations
// (docs/benchmarks/figures-rendering.md): a synthetic finished study (seeded SplitMix64: 8 variables
// uniform in their bounds, 1 in 7 designs infeasible, a quadratic objective
// plus noise, a full quadratic response surface over the 8 variables, 30 SQP
// iterations), rendered with the default FigureOptions (max_points 2000).
// Run:
//   build/tests/bench/figures_benchmark --benchmark_counters_tabular=true
// Counters: evaluations, points (data elements drawn), bytes (of the SVG).
#include <benchmark/benchmark.h>

#include <string>

#include "engine/design/random.h"
#include "engine/powertrain/design_variables.h"
#include "figures/figures.h"

namespace hevsize::figures {
namespace {

namespace v1 = hevsize::v1;

void SetVariable(v1::DesignVariables* d, int k, double v) {
  switch (k) {
    case 0: d->set_mot_tor(v); break;
    case 1: d->set_mot_spd(v); break;
    case 2: d->set_motorp(v); break;
    case 3: d->set_vdscale(v); break;
    case 4: d->set_sscale(v); break;
    case 5: d->set_bat_num(v); break;
    case 6: d->set_bat_ah(v); break;
    default: d->set_i0(v); break;
  }
}

v1::Study SyntheticStudy(int evaluations) {
  engine::SplitMix64 rng(20261222);
  v1::Study s;
  s.set_id("st-bench");
  s.set_state(v1::STUDY_STATE_SUCCEEDED);
  const auto& infos = engine::DesignVariableInfos();
  for (const auto& info : infos) {
    v1::VariableSpec* v = s.mutable_spec()->add_variables();
    v->set_name(info.name);
    v->set_lower(info.lower);
    v->set_upper(info.upper);
  }
  v1::StudyResult& r = *s.mutable_result();
  for (int n = 0; n < evaluations; ++n) {
    v1::StudyPoint* p = r.add_evaluations();
    p->set_index(n);
    p->set_phase(n < evaluations / 2 ? v1::STUDY_PHASE_DOE : v1::STUDY_PHASE_OPTIMIZER);
    double f = 17;
    for (int k = 0; k < engine::kNumDesignVariables; ++k) {
      const double z = rng.Uniform01();
      SetVariable(p->mutable_design(), k, infos[k].lower + z * (infos[k].upper - infos[k].lower));
      f += 0.3 * (z - 0.4) * (z - 0.4) * (k + 1);
    }
    const bool feasible = rng.Below(7) != 0;
    p->set_feasible(feasible);
    p->set_performance_ok(feasible);
    if (feasible) p->set_l_per_100km(f + 0.05 * rng.Uniform01());
  }
  for (int i = 1; i <= 30; ++i) {
    v1::OptimizerIteration* it = r.add_iterations();
    it->set_iteration(i);
    it->set_objective(17.5 - 0.01 * i);
    it->set_best_objective(17.5 - 0.01 * i);
    it->set_max_violation(0.01 / i);
  }
  v1::ResponseSurface& rs = *r.mutable_response_surface();
  rs.set_model(v1::ResponseSurface::MODEL_FULL_QUADRATIC);
  for (const auto& info : infos) rs.add_variable_names(info.name);
  auto term = [&](int i, int j, double b) {
    v1::ResponseTerm* t = rs.add_terms();
    t->set_name(i < 0 ? "1" : std::string(infos[i].name) + (j < 0 ? "" : "*" + std::string(infos[j].name)));
    t->set_i(i);
    t->set_j(j);
    t->set_coefficient(b);
    *rs.add_pareto() = *t;
    rs.mutable_pareto(rs.pareto_size() - 1)->set_effect_percent(100.0 / 44);
  };
  term(-1, -1, 17);
  for (int i = 0; i < 8; ++i) term(i, -1, 0.1 * (i - 3));
  for (int i = 0; i < 8; ++i) term(i, i, 0.05 * (i + 1));
  for (int i = 0; i < 8; ++i)
    for (int j = i + 1; j < 8; ++j) term(i, j, 0.01 * (i - j));
  rs.mutable_pareto()->DeleteSubrange(0, 1);  // no intercept in the Pareto
  *r.mutable_optimum()->mutable_design() = r.evaluations(0).design();
  return s;
}

const StudyView& View() {
  static const StudyView* view = new StudyView(StudyViewFromStudy(SyntheticStudy(100000)));
  return *view;
}

void Report(benchmark::State& state, const std::string& svg) {
  const std::size_t at = svg.find("data-points=\"");
  state.counters["evaluations"] = static_cast<double>(View().evaluations.size());
  state.counters["points"] = at == std::string::npos ? 0 : std::stod(svg.substr(at + 13));
  state.counters["bytes"] = static_cast<double>(svg.size());
}

void BM_StudyViewFromStudy(benchmark::State& state) {
  const v1::Study s = SyntheticStudy(100000);
  for (auto _ : state) {
    StudyView v = StudyViewFromStudy(s);
    benchmark::DoNotOptimize(v.evaluations.data());
  }
  state.counters["evaluations"] = 100000;
}
BENCHMARK(BM_StudyViewFromStudy)->Unit(benchmark::kMillisecond);

void BM_History(benchmark::State& state) {
  std::string svg;
  for (auto _ : state) svg = HistoryFigure(View());
  Report(state, svg);
}
BENCHMARK(BM_History)->Unit(benchmark::kMillisecond);

void BM_Scatter(benchmark::State& state) {
  std::string svg;
  for (auto _ : state) svg = ScatterFigure(View(), "motorp", "vdscale").value();
  Report(state, svg);
}
BENCHMARK(BM_Scatter)->Unit(benchmark::kMillisecond);

void BM_ParallelCoordinates(benchmark::State& state) {
  std::string svg;
  for (auto _ : state) svg = ParallelCoordinatesFigure(View());
  Report(state, svg);
}
BENCHMARK(BM_ParallelCoordinates)->Unit(benchmark::kMillisecond);

void BM_Slice(benchmark::State& state) {
  std::string svg;
  for (auto _ : state) svg = SliceFigure(View(), "i0").value();
  Report(state, svg);
}
BENCHMARK(BM_Slice)->Unit(benchmark::kMillisecond);

void BM_Iterations(benchmark::State& state) {
  std::string svg;
  for (auto _ : state) svg = IterationsFigure(View());
  Report(state, svg);
}
BENCHMARK(BM_Iterations)->Unit(benchmark::kMillisecond);

void BM_Effects(benchmark::State& state) {
  std::string svg;
  for (auto _ : state) svg = EffectsParetoFigure(View());
  Report(state, svg);
}
BENCHMARK(BM_Effects)->Unit(benchmark::kMillisecond);

void BM_ResponseContour(benchmark::State& state) {
  std::string svg;
  for (auto _ : state) svg = ResponseContourFigure(View(), "motorp", "vdscale").value();
  Report(state, svg);
}
BENCHMARK(BM_ResponseContour)->Unit(benchmark::kMillisecond);

void BM_DohContour(benchmark::State& state) {
  std::string svg;
  for (auto _ : state) svg = DohContourFigure(View()).value();
  Report(state, svg);
}
BENCHMARK(BM_DohContour)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace hevsize::figures

BENCHMARK_MAIN();
