// Copyright 2026 The hevsize Authors.
//
// Benchmarks of the DP solver on C-WTVC (../shared/cycles/cwtvc.csv; skipped
// with a message when absent). Run:
//   build/tests/bench/dp_solver_benchmark --benchmark_counters_tabular=true
// Counters: stages, soc_nodes, controls (per gear), evals_per_s (state-control
// evaluations of the backward pass per second), fuel_g, workspace_mb and
// peak_rss_mb (the process's VmHWM).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

#include "engine/cycle/drive_cycle.h"
#include "engine/dp/dp_solver.h"
#include "engine/powertrain/powertrain.h"

namespace hevsize::engine {
namespace {

const DriveCycle* Cwtvc() {
  static const DriveCycle* cycle = [] {
    auto c = ReadCycleCsv(std::string(HEVSIZE_SHARED_DIR) + "/cycles/cwtvc.csv");
    return c.ok() ? new DriveCycle(*c) : nullptr;
  }();
  return cycle;
}

double PeakRssMb() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  }
  return 0;
}

void Run(benchmark::State& state, const DesignVariables& design, DpOptions options) {
  const DriveCycle* cycle = Cwtvc();
  if (cycle == nullptr) {
    state.SkipWithError("shared/cycles/cwtvc.csv not found; skipped");
    return;
  }
  const Powertrain pt = Powertrain::Create(PaperModel(), design).value();
  DpSolver solver(options);
  DpResult r;
  for (auto _ : state) {
    r = solver.Solve(pt, *cycle);
    // The const overload: benchmark 1.7's non-const DoNotOptimize ("+m,r")
    // miscompiles with a double member under GCC -O3 (it zeroed r.fuel_g).
    const double fuel = r.fuel_g;
    benchmark::DoNotOptimize(fuel);
  }
  state.counters["stages"] = r.stages;
  state.counters["soc_nodes"] = r.soc_nodes;
  state.counters["controls"] = r.torque_controls;
  state.counters["threads"] = r.threads;
  state.counters["evals_per_s"] =
      benchmark::Counter(static_cast<double>(r.evaluations), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["fuel_g"] = benchmark::Counter(r.fuel_g);
  state.counters["workspace_mb"] = r.memory_bytes / 1048576.0;
  state.counters["peak_rss_mb"] = PeakRssMb();
}

// One baseline evaluation at the default grid, 1 and 2 threads.
void BM_DpBaselineCwtvc(benchmark::State& state) {
  DpOptions o;
  o.threads = static_cast<int>(state.range(0));
  Run(state, BaselineDesign(), o);
}
BENCHMARK(BM_DpBaselineCwtvc)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_DpPaperOptimumCwtvc(benchmark::State& state) {
  DpOptions o;
  o.threads = static_cast<int>(state.range(0));
  Run(state, PaperOptimumDesign(), o);
}
BENCHMARK(BM_DpPaperOptimumCwtvc)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// Convergence: fuel vs SOC step (1e-5 units: 1000 = 0.01) and control count.
void ConvergenceArgs(benchmark::internal::Benchmark* b) {
  for (int controls : {7, 11, 21}) {
    for (int step : {1000, 500, 250, 125, 63}) b->Args({step, controls});
  }
}
void BM_DpConvergenceBaseline(benchmark::State& state) {
  DpOptions o;
  o.soc_step = state.range(0) * 1e-5;
  o.torque_controls = static_cast<int>(state.range(1));
  o.threads = 2;
  Run(state, BaselineDesign(), o);
}
BENCHMARK(BM_DpConvergenceBaseline)->Apply(ConvergenceArgs)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_DpConvergencePaperOptimum(benchmark::State& state) {
  DpOptions o;
  o.soc_step = state.range(0) * 1e-5;
  o.torque_controls = static_cast<int>(state.range(1));
  o.threads = 2;
  Run(state, PaperOptimumDesign(), o);
}
BENCHMARK(BM_DpConvergencePaperOptimum)->Apply(ConvergenceArgs)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace hevsize::engine

BENCHMARK_MAIN();
