// Copyright 2026 The hevsize Authors.
//
// Benchmarks of the DP solver on C-WTVC (../shared/cycles/cwtvc.csv; skipped
// with a message when absent). Run:
//   build/tests/bench/dp_solver_benchmark --benchmark_counters_tabular=true
// Counters: stages, soc_nodes, controls (per gear), evals_per_s (state-control
// evaluations of the backward pass per second), fuel_g, workspace_mb,
// peak_rss_mb (the process's VmHWM), and the split of one solve in ms:
// setup_ms (workspace, stage tables, terminal layer), backward_ms, forward_ms,
// estimate_ms (the error estimate's second solve, *WithEstimate only).
// The kernel is the CPU's best (DpActiveKernel(): avx2 where available);
// HEVSIZE_DP_KERNEL=scalar runs the portable one.
//
// BM_EvaluateProcess/N/E runs `hevsize-engine evaluate --threads N --cycle
// cwtvc.csv` (E = 0: with --no-error-estimate) as a whole process per iteration (the way a user and the server
// see one evaluation: process start, cycle, performance check and achievable
// trace, DP, output); BM_ProcessStart runs `hevsize-engine --version` (the
// cost of starting the binary). child_cpu_ms: the child's CPU time (user +
// system, all threads), which a busy machine does not inflate as it does the
// wall time.
#include <benchmark/benchmark.h>

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>  // environ

#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "engine/cycle/drive_cycle.h"
#include "engine/design/cost_model.h"
#include "engine/dp/dp_backward_pass.h"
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

void Run(benchmark::State& state, const DesignVariables& design, DpOptions options,
         const ModelParameters& model = PaperModel()) {
  const DriveCycle* cycle = Cwtvc();
  if (cycle == nullptr) {
    state.SkipWithError("shared/cycles/cwtvc.csv not found; skipped");
    return;
  }
  const Powertrain pt = Powertrain::Create(model, design).value();
  DpSolver solver(options);
  DpResult r;
  double setup_s = 0, backward_s = 0, forward_s = 0, estimate_s = 0;
  for (auto _ : state) {
    r = solver.Solve(pt, *cycle);
    // The const overload: benchmark 1.7's non-const DoNotOptimize ("+m,r")
    // miscompiles with a double member under GCC -O3 (it zeroed r.fuel_g).
    const double fuel = r.fuel_g;
    benchmark::DoNotOptimize(fuel);
    setup_s += r.setup_s;
    backward_s += r.backward_s;
    forward_s += r.forward_s;
    estimate_s += r.estimate_s;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["stages"] = r.stages;
  state.counters["soc_nodes"] = r.soc_nodes;
  state.counters["controls"] = r.torque_controls;
  state.counters["threads"] = r.threads;
  state.counters["evals_per_s"] =
      benchmark::Counter(static_cast<double>(r.evaluations), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["fuel_g"] = benchmark::Counter(r.fuel_g);
  state.counters["workspace_mb"] = r.memory_bytes / 1048576.0;
  state.counters["peak_rss_mb"] = PeakRssMb();
  state.counters["setup_ms"] = 1e3 * setup_s / n;
  state.counters["backward_ms"] = 1e3 * backward_s / n;
  state.counters["forward_ms"] = 1e3 * forward_s / n;
  state.counters["estimate_ms"] = 1e3 * estimate_s / n;
  state.SetLabel(DpKernelName(DpActiveKernel()));
}

// One baseline evaluation at the default grid, 1 and 2 threads.
void BM_DpBaselineCwtvc(benchmark::State& state) {
  DpOptions o;
  o.threads = static_cast<int>(state.range(0));
  Run(state, BaselineDesign(), o);
}
BENCHMARK(BM_DpBaselineCwtvc)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same with the grid error estimate (the second solve at twice the step
// that `hevsize-engine evaluate` and the server's EvaluateDesign run).
void BM_DpBaselineCwtvcWithEstimate(benchmark::State& state) {
  DpOptions o;
  o.threads = static_cast<int>(state.range(0));
  o.error_estimate = true;
  Run(state, BaselineDesign(), o);
}
BENCHMARK(BM_DpBaselineCwtvcWithEstimate)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The baseline with the TCO study's wear price (model spec 13.2,
// hevsize-2027): the kernels add a wear-table interpolation per candidate.
// Against BM_DpBaselineCwtvc it measures what pricing wear costs.
void BM_DpBaselineCwtvcWearPriced(benchmark::State& state) {
  const ModelParameters model = *ModelForProfile(kHevsize2027Profile);
  DpOptions o;
  o.threads = static_cast<int>(state.range(0));
  o.pack_wear_g_per_kwh = PackWearWeightGPerKwh(CostParameters{}, model);
  Run(state, BaselineDesign(), o, model);
}
BENCHMARK(BM_DpBaselineCwtvcWearPriced)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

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

// Runs `argv` as a child process with stdout and stderr to /dev/null and
// waits for it; false when it cannot start or exits non-zero. Adds the
// child's CPU time (user + system, all its threads) to *cpu_s.
bool RunProcess(const std::vector<std::string>& args, double* cpu_s) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return false;
  int status = 0;
  rusage usage{};
  if (wait4(pid, &status, 0, &usage) != pid) return false;
  *cpu_s += usage.ru_utime.tv_sec + 1e-6 * usage.ru_utime.tv_usec + usage.ru_stime.tv_sec +
            1e-6 * usage.ru_stime.tv_usec;
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

// One baseline C-WTVC evaluation as a whole hevsize-engine process; args
// threads, estimate (1: the default, with the grid error estimate; 0:
// --no-error-estimate).
void BM_EvaluateProcess(benchmark::State& state) {
  if (Cwtvc() == nullptr) {
    state.SkipWithError("shared/cycles/cwtvc.csv not found; skipped");
    return;
  }
  std::vector<std::string> args = {HEVSIZE_ENGINE_BIN, "evaluate", "--threads", std::to_string(state.range(0)),
                                   "--cycle", std::string(HEVSIZE_SHARED_DIR) + "/cycles/cwtvc.csv"};
  if (state.range(1) == 0) args.push_back("--no-error-estimate");
  double cpu_s = 0;
  for (auto _ : state) {
    if (!RunProcess(args, &cpu_s)) {
      state.SkipWithError("hevsize-engine evaluate failed");
      return;
    }
  }
  state.counters["threads"] = static_cast<double>(state.range(0));
  state.counters["estimate"] = static_cast<double>(state.range(1));
  state.counters["child_cpu_ms"] = 1e3 * cpu_s / static_cast<double>(state.iterations());
  state.SetLabel(DpKernelName(DpActiveKernel()));
}
BENCHMARK(BM_EvaluateProcess)
    ->Args({1, 1})
    ->Args({2, 1})
    ->Args({1, 0})
    ->Args({2, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Starting the binary: `hevsize-engine --version`.
void BM_ProcessStart(benchmark::State& state) {
  const std::vector<std::string> args = {HEVSIZE_ENGINE_BIN, "--version"};
  double cpu_s = 0;
  for (auto _ : state) {
    if (!RunProcess(args, &cpu_s)) {
      state.SkipWithError("hevsize-engine --version failed");
      return;
    }
  }
  state.counters["child_cpu_ms"] = 1e3 * cpu_s / static_cast<double>(state.iterations());
}
BENCHMARK(BM_ProcessStart)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace hevsize::engine

BENCHMARK_MAIN();
