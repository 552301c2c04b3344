// Copyright 2026 The hevsize Authors.
//
// The quick start's default study (deploy/default_study.json: the built-in
// cycle, profile hevsize-2026, every option at its default) with 1 and 4
// optimizer starts, and the default study on C-WTVC
// (../shared/cycles/cwtvc.csv; skipped with a message when absent), each run
// once. Run:
//   build/tests/bench/study_benchmark --benchmark_counters_tabular=true
// Counters: evaluations (designs looked at), dp_runs, dp_runs_saved (by
// feasibility first), evals_per_s (designs per wall second), optimizer steps,
// l_per_100km of the baseline and the optimum, improvement_percent.
#include <benchmark/benchmark.h>

#include <string>
#include <thread>

#include "engine/cycle/builtin_cycle.h"
#include "engine/cycle/drive_cycle.h"
#include "engine/design/evaluator.h"
#include "engine/design/study.h"

namespace hevsize::engine {
namespace {

void BM_DefaultStudyCwtvc(benchmark::State& state) {
  auto cycle = ReadCycleCsv(std::string(HEVSIZE_SHARED_DIR) + "/cycles/cwtvc.csv");
  if (!cycle.ok()) {
    state.SkipWithError("shared/cycles/cwtvc.csv not found; skipped");
    return;
  }
  StudySpec spec;
  spec.cycles = {StudyCycleSpec{"cwtvc", 1.0}};
  const int threads = static_cast<int>(state.range(0));
  StudyResult r;
  for (auto _ : state) {
    const BatchEvaluator evaluator = MakeLocalEvaluator(PaperModel(), {{*cycle, 1.0}}, spec.dp, threads);
    r = RunStudy(spec, PaperModel(), {*cycle}, evaluator);
  }
  state.counters["evaluations"] = r.counts.evaluated;
  state.counters["dp_runs"] = r.counts.dp_runs;
  state.counters["dp_runs_saved"] = r.counts.dp_runs_saved;
  state.counters["evals_per_s"] = r.counts.evaluated / r.wall_s;
  state.counters["dp_runs_per_s"] = r.counts.dp_runs / r.wall_s;
  state.counters["optimizer_steps"] = static_cast<double>(r.iterations.size());
  state.counters["baseline_l100"] = r.baseline.objective;
  state.counters["optimum_l100"] = r.optimum.objective;
  state.counters["improvement_pct"] = r.improvement_percent;
  state.SetLabel(StudyTerminationName(r.termination));
}
BENCHMARK(BM_DefaultStudyCwtvc)->Arg(2)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

// Args: starts, evaluator threads.
void BM_DefaultStudyBuiltin(benchmark::State& state) {
  StudySpec spec;
  spec.name = "default";
  spec.starts = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const DriveCycle cycle = BuiltinUrbanDeliveryCycle();
  StudyResult r;
  for (auto _ : state) {
    const BatchEvaluator evaluator = MakeLocalEvaluator(DefaultModel(), {{cycle, 1.0}}, spec.dp, threads);
    r = RunStudy(spec, DefaultModel(), {cycle}, evaluator);
  }
  state.counters["starts"] = static_cast<double>(r.starts.size());
  state.counters["evaluations"] = r.counts.evaluated;
  state.counters["dp_runs"] = r.counts.dp_runs;
  state.counters["optimizer_steps"] = static_cast<double>(r.iterations.size());
  state.counters["optimum_l100"] = r.optimum.objective;
  state.counters["near_optimal"] = static_cast<double>(r.near_optimal.members.size());
  state.SetLabel(StudyTerminationName(r.termination));
}
BENCHMARK(BM_DefaultStudyBuiltin)
    ->Args({1, 2})
    ->Args({4, 2})
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace
}  // namespace hevsize::engine

BENCHMARK_MAIN();
