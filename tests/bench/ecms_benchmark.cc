// Copyright 2026 The hevsize Authors.
//
// One ECMS evaluation (engine/control/ecms.h; fixed s0, no tuning) against
// one DP solve of the same design on the same trace: the baseline under
// hevsize-2027 on C-WTVC's achievable trace (../shared/cycles/cwtvc.csv;
// skipped with a message when absent). Run:
//   build/tests/bench/ecms_benchmark --benchmark_counters_tabular=true
// Counters: fuel_g (ECMS: corrected), stages. The figures are in
// docs/benchmarks/ecms.md.
#include <benchmark/benchmark.h>

#include <string>

#include "engine/control/ecms.h"
#include "engine/cycle/drive_cycle.h"
#include "engine/dp/dp_solver.h"
#include "engine/powertrain/achievable_trace.h"
#include "engine/powertrain/powertrain.h"

namespace hevsize::engine {
namespace {

// The baseline and its C-WTVC trace, or null when the file is absent.
const DriveCycle* Trace(const Powertrain& pt) {
  static const DriveCycle* trace = [&pt]() -> const DriveCycle* {
    auto c = ReadCycleCsv(std::string(HEVSIZE_SHARED_DIR) + "/cycles/cwtvc.csv");
    return c.ok() ? new DriveCycle(DpCycle(pt, *c)) : nullptr;
  }();
  return trace;
}

const Powertrain& Baseline() {
  static const Powertrain pt = Powertrain::Create(DefaultModel(), BaselineDesign()).value();
  return pt;
}

// s0 = 2.2: about the s0 TuneEcms finds for the baseline on C-WTVC.
void BM_EcmsCwtvc(benchmark::State& state) {
  const DriveCycle* trace = Trace(Baseline());
  if (trace == nullptr) {
    state.SkipWithError("shared/cycles/cwtvc.csv not found; skipped");
    return;
  }
  ControlResult r;
  for (auto _ : state) {
    r = RunEcms(Baseline(), *trace, EcmsOptions{}, 2.2);
    const double fuel = r.corrected_fuel_g;
    benchmark::DoNotOptimize(fuel);
  }
  state.counters["fuel_g"] = r.corrected_fuel_g;
  state.counters["stages"] = trace->num_stages();
}
BENCHMARK(BM_EcmsCwtvc)->Unit(benchmark::kMillisecond);

// The DP with its defaults (one thread, span refinement, no error estimate).
void BM_DpCwtvc(benchmark::State& state) {
  const DriveCycle* trace = Trace(Baseline());
  if (trace == nullptr) {
    state.SkipWithError("shared/cycles/cwtvc.csv not found; skipped");
    return;
  }
  DpSolver solver{DpOptions{}};
  DpResult r;
  for (auto _ : state) {
    r = solver.Solve(Baseline(), *trace);
    const double fuel = r.fuel_g;
    benchmark::DoNotOptimize(fuel);
  }
  state.counters["fuel_g"] = r.fuel_g;
  state.counters["stages"] = trace->num_stages();
}
BENCHMARK(BM_DpCwtvc)->Unit(benchmark::kMillisecond);

// The whole tuning (the DP's backward pass for the costate, then ECMS runs).
void BM_TuneEcmsCwtvc(benchmark::State& state) {
  const DriveCycle* trace = Trace(Baseline());
  if (trace == nullptr) {
    state.SkipWithError("shared/cycles/cwtvc.csv not found; skipped");
    return;
  }
  ControlResult r;
  for (auto _ : state) {
    r = TuneEcms(Baseline(), *trace, EcmsOptions{});
    const double fuel = r.corrected_fuel_g;
    benchmark::DoNotOptimize(fuel);
  }
  state.counters["fuel_g"] = r.corrected_fuel_g;
  state.counters["runs"] = r.tuning_iterations;
}
BENCHMARK(BM_TuneEcmsCwtvc)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace hevsize::engine

BENCHMARK_MAIN();
