// Copyright 2026 The hevsize Authors.
#include "engine/dp/dp_backward_pass.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <thread>
#include <utility>
#include <vector>

#include "engine/common/check.h"
#include "engine/dp/dp_forward_pass.h"
#include "engine/dp/dp_threads.h"

namespace hevsize::engine {
namespace {

// The boundary extension's bisection (DpExtendCostAcrossBoundary,
// dp_grid.h): SOC s of layer k, gear g is feasible when some gear h in
// {g-1, g, g+1} has a control whose interpolated level L_k+1 is <= 0 (the
// rule of the backward pass, evaluated by the scalar DpBestControl at s).
// Between a feasible node at `from` and an unreachable one at `to`, returns
// t in [0, 1) such that s = from + t*(to - from) was found feasible (after
// kBisections halvings; 0 when none was): the feasible part of the cell.
constexpr int kBisections = 8;

bool FeasibleAt(const Powertrain& pt, const StageControls& controls, int k, int g, int n_gears, const double* j_next,
                const double* l_next, const DpGrid& grid, double soc) {
  const Battery& battery = pt.battery();
  const double voc = battery.OpenCircuitVoltage(soc);
  const double r_dis = battery.Resistance(soc, 1.0), r_chg = battery.Resistance(soc, -1.0);
  for (int h = std::max(0, g - 1); h <= std::min(n_gears - 1, g + 1); ++h) {
    const StageGear& sg = controls.gear(k, h);
    if (sg.num_controls == 0) continue;
    int chosen;
    double current;
    const DpCandidate c = DpBestControl(true, controls.fuel_g(k, h), controls.battery_power_w(k, h), sg.num_controls,
                                        j_next + h * grid.nodes, l_next + h * grid.nodes, grid, soc, voc, r_dis, r_chg,
                                        &chosen, &current);
    if (chosen >= 0 && c.level <= 0) return true;
  }
  return false;
}

double FeasibleCellFraction(const Powertrain& pt, const StageControls& controls, int k, int g, int n_gears,
                            const double* j_next, const double* l_next, const DpGrid& grid, double from, double to) {
  double lo = 0, hi = 1;
  for (int it = 0; it < kBisections; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (FeasibleAt(pt, controls, k, g, n_gears, j_next, l_next, grid, from + mid * (to - from))) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return lo;
}

// Block [t*n/T, (t+1)*n/T) of n items for thread t of T.
int BlockStart(int n, int t, int threads) { return static_cast<int>(static_cast<std::int64_t>(n) * t / threads); }

}  // namespace

namespace {

// One run of RunDpBackwardPass: its inputs, the state its threads share (the
// late joiner's handshake, the stop decisions, the barrier, the setup's
// progress) and one member function per step. Work(t) is thread t's part.
class BackwardPass {
 public:
  BackwardPass(const Powertrain& pt, const DriveCycle& cycle, const DpOptions& options, DpWorkspace& ws,
               const CancellationToken* cancel, const std::function<void()>* before_joining);

  // Runs Work(t) on threads 1 .. T-1 and Work(0) on the caller's; returns
  // after all are done.
  DpBackwardPassResult Run();

 private:
  void Stage(int k, int t, int active);
  void BestControls(int k, int t, int g0, int g1);
  void ExtendAcrossBoundary(int k, int t, int i0, int i1, int g0, int g1);
  bool Stages(int t, int active, int from, int to);
  void TerminalLayer(int i0, int i1);
  void LateSetup();
  void WaitReady(int k);
  void Work(int t);
  void LateJoinerWork(int t);

  const Powertrain& pt_;
  const DriveCycle& cycle_;
  DpWorkspace& ws_;
  const CancellationToken* const cancel_;
  const std::function<void()>* const before_joining_;
  const bool level_set_;
  const DpGrid& grid_;
  const DpNodeArrays nodes_;
  const int n_stages_, n_gears_, n_nodes_, n_threads_;
  const double soc0_;
  const double beta_;
  const StageControls& controls_;  // built by the setup unless ready
  const DpKernel kernel_;
  // Late joiner (dp_backward_pass.h): after its setup (LateSetup), thread 1
  // runs *before_joining while thread 0 alone does the stages; thread 0 looks
  // at `arrived_` before each stage and, once thread 1 is there, publishes the
  // stage from which both share the nodes (join_stage_; -2: finished or
  // stopped without it). Before that stage no barrier is needed.
  const bool late_;
  std::atomic<bool> arrived_{false};
  std::atomic<int> join_stage_;
  // Stage k's stop decision lives in slot k % 2: thread 0 writes it before
  // the stage's barrier, everyone reads it after. A slow thread still reading
  // stage k's slot cannot see thread 0's write for stage k-1 (the other
  // slot), and thread 0 cannot get further ahead without the slow thread.
  std::atomic<bool> stop_slot_[2] = {false, false};
  std::atomic<bool> cancelled_{false};
  SpinBarrier barrier_;
  const std::chrono::steady_clock::time_point start_;
  const bool fresh_;
  const bool build_stages_;
  std::chrono::steady_clock::time_point setup_end_;
  // Two threads: start the second one off the first one's CPU (LeaveCpu,
  // dp_threads.h; with more threads the futex barrier spreads them).
  const int first_cpu_;
  // The late joiner's setup: the lowest stage whose tables are ready
  // (LateSetup stores it with release, WaitReady loads it with acquire).
  std::atomic<int> ready_from_;
};

BackwardPass::BackwardPass(const Powertrain& pt, const DriveCycle& cycle, const DpOptions& options,
                           DpWorkspace& ws, const CancellationToken* cancel,
                           const std::function<void()>* before_joining)
    : pt_(pt),
      cycle_(cycle),
      ws_(ws),
      cancel_(cancel),
      before_joining_(before_joining),
      level_set_(options.boundary == DpBoundaryMethod::kLevelSet),
      grid_(ws.grid()),
      nodes_(ws.node_arrays()),
      n_stages_(ws.stages()),
      n_gears_(ws.gears()),
      n_nodes_(ws.nodes()),
      n_threads_(ws.threads()),
      soc0_(pt.params().battery.soc_initial),
      beta_(options.shift_penalty_g),
      controls_(std::as_const(ws).controls()),
      kernel_(DpActiveKernel()),
      late_(before_joining != nullptr && n_threads_ == 2),
      join_stage_(late_ ? -1 : n_stages_),
      barrier_(n_threads_),
      start_(std::chrono::steady_clock::now()),
      fresh_(ws.tables_fresh()),
      build_stages_(!ws.stage_tables_ready()),
      setup_end_(start_),
      first_cpu_(n_threads_ == 2 ? CurrentCpu() : -1),
      ready_from_(n_stages_ + 1) {}

// One stage k computed by thread t of `active` threads: its nodes [i0, i1)
// of layer k and their cubic cells. Level set: the nodes it computes
// besides its own, so that the boundary extension and the cubic cells of
// its block need no other thread's values (one barrier per stage): its
// cubic cells [i0, i1) read the extended layer at [i0 - 1, i1 + 2), whose
// extension reads the shift minimum at two nodes either side. The ghost
// nodes' values are the same pure functions of layer k+1 as their owner's,
// so the bits do not depend on the thread count; they are computed, never
// stored in the layer.
void BackwardPass::Stage(int k, int t, int active) {
  const int i0 = BlockStart(n_nodes_, t, active), i1 = BlockStart(n_nodes_, t + 1, active);
  const int g0 = level_set_ ? std::max(0, i0 - 3) : i0;  // kernel and shift: [g0, g1)
  const int g1 = level_set_ ? std::min(n_nodes_, i1 + 4) : i1;
  BestControls(k, t, g0, g1);
  if (!level_set_) {
    // Shift: 3-way minimum over neighbouring gears.
    DpShiftBlockWith(kernel_, level_set_, ws_.q(t), ws_.lq(t), n_gears_, n_nodes_, beta_, i0, i1, ws_.value(k),
               ws_.level(k));
    return;
  }
  ExtendAcrossBoundary(k, t, i0, i1, g0, g1);
}

// The kernel's part of stage k for thread t: every gear's best control at
// nodes [g0, g1), into the thread's q and lq.
void BackwardPass::BestControls(int k, int t, int g0, int g1) {
  double* q = ws_.q(t);
  double* lq = ws_.lq(t);
  double* sc = ws_.scratch(t);
  const double* j_next = ws_.value(k + 1);
  const double* l_next = ws_.level(k + 1);
  const double* ab_next = ws_.cubic(k + 1);
  for (int g = 0; g < n_gears_; ++g) {
    const StageGear& sg = controls_.gear(k, g);
    double* qg = q + g * n_nodes_;
    double* lg = lq + g * n_nodes_;
    if (sg.num_controls == 0) {
      for (int i = g0; i < g1; ++i) {
        qg[i] = kDpUnreachableCost;
        lg[i] = level_set_ ? kDpHardInfeasibleLevel : 1.0;
      }
      continue;
    }
    const double* fuel = controls_.fuel_g(k, g);
    const double* power = controls_.battery_power_w(k, g);
    const double* jg = j_next + g * n_nodes_;
    const double* lgn = l_next + g * n_nodes_;
    DpBestControlBlockWith(kernel_, level_set_, fuel, power, sg.num_controls, jg, lgn,
                           level_set_ ? ab_next + 2 * g * n_nodes_ : nullptr, grid_, nodes_, g0, g1, qg, lg, sc);
  }
}

// Level set, after BestControls: the shift step (3-way minimum over
// neighbouring gears), the boundary extension
// (DpExtendCostAcrossBoundary in dp_grid.h) and the cubic cells of layer k
// (DpCubicRow), on thread t's nodes and ghosts: shift minimum at [g0, g1),
// extension at [x0, x1), then layer k's own nodes [i0, i1) and their cells.
void BackwardPass::ExtendAcrossBoundary(int k, int t, int i0, int i1, int g0, int g1) {
  const int x0 = std::max(0, i0 - 1), x1 = std::min(n_nodes_, i1 + 2);  // extension: [x0, x1)
  double* sc = ws_.scratch(t);
  const double* j_next = ws_.value(k + 1);
  const double* l_next = ws_.level(k + 1);
  double* jk = ws_.value(k);
  double* lk = ws_.level(k);
  double* sj = ws_.shifted_value(t);
  double* sl = ws_.shifted_level(t);
  double* xj = ws_.extended_value(t);
  double* xl = ws_.extended_level(t);
  DpShiftBlockWith(kernel_, level_set_, ws_.q(t), ws_.lq(t), n_gears_, n_nodes_, beta_, g0, g1, sj, sl);
  double* ab = ws_.cubic(k);
  for (int g = 0; g < n_gears_; ++g) {
    const int r = g * n_nodes_;
    auto fraction = [&](int i, int n) {
      return FeasibleCellFraction(pt_, controls_, k, g, n_gears_, j_next, l_next, grid_, nodes_.soc[n],
                                  nodes_.soc[i]);
    };
    DpExtendCostAcrossBoundary(sj + r, sl + r, n_nodes_, x0, x1, fraction, xj + r, xl + r);
    std::copy(xj + r + i0, xj + r + i1, jk + r + i0);
    std::copy(xl + r + i0, xl + r + i1, lk + r + i0);
    DpCubicRowWith(kernel_, xj + r, xl + r, n_nodes_, i0, i1, ab + 2 * r, sc);
  }
}

// Stages `from` .. `to` by thread t of `active`: one barrier per stage when
// several share it; true when stopped (cancelled).
bool BackwardPass::Stages(int t, int active, int from, int to) {
  for (int k = from; k >= to; --k) {
    Stage(k, t, active);
    if (t == 0) {
      const bool stop = cancel_ != nullptr && cancel_->cancelled();
      stop_slot_[k % 2].store(stop, std::memory_order_relaxed);
      if (stop) cancelled_.store(true, std::memory_order_relaxed);
    }
    if (active > 1) barrier_.Wait();
    if (stop_slot_[k % 2].load(std::memory_order_relaxed)) return true;
  }
  return false;
}

// The terminal layer's nodes [i0, i1): J_N = 0; L_N = SOC_0 - SOC (level
// set) or +-1 (naive); its cubic cells are linear (J_N is constant).
void BackwardPass::TerminalLayer(int i0, int i1) {
  if (level_set_) {
    double* ab = ws_.cubic(n_stages_);
    for (int g = 0; g < n_gears_; ++g) {
      std::fill(ab + 2 * (g * n_nodes_ + i0), ab + 2 * (g * n_nodes_ + i1), 0.0);
    }
  }
  double* jn = ws_.value(n_stages_);
  double* ln = ws_.level(n_stages_);
  for (int g = 0; g < n_gears_; ++g) {
    for (int i = i0; i < i1; ++i) {
      const bool ok = nodes_.soc[i] >= soc0_ - kDpSocTolerance;
      jn[g * n_nodes_ + i] = level_set_ || ok ? 0.0 : kDpUnreachableCost;
      ln[g * n_nodes_ + i] = level_set_ ? soc0_ - nodes_.soc[i] : (ok ? -1.0 : 1.0);
    }
  }
}

// Late joiner: thread 1 does the setup ahead of thread 0, which starts the
// stages as soon as the top ones are ready (the setup is off thread 0's
// path, the solve's critical path: the shared stages after the join scale
// poorly on machines with slow cross-CPU latency, docs/design/dp.md#threads). Chunk by chunk from the top down, thread 1 maps the fresh
// value/level pages of the chunk's layers (DpWorkspace::PopulateTables: no
// value written), builds its stages' tables and publishes the lowest stage
// ready (ready_from_: release; thread 0 waits for stage k's with acquire), so
// that thread 0 neither builds tables nor takes a page fault, nor waits for
// one that thread 1 takes at the same time.
void BackwardPass::LateSetup() {
  constexpr int kLateChunk = 32;
  for (int hi = n_stages_ + 1; hi > 0;) {  // layers [lo, hi)
    const int lo = std::max(0, hi - kLateChunk);
    if (fresh_) ws_.PopulateTables(lo, hi);
    if (build_stages_) ws_.controls().BuildStages(pt_, cycle_, lo, std::min(hi, n_stages_));
    ready_from_.store(lo, std::memory_order_release);
    hi = lo;
  }
}

// Thread 1 readies stages ~20x faster than they run.
void BackwardPass::WaitReady(int k) {
  SpinUntil([&] { return k >= ready_from_.load(std::memory_order_acquire); });
}

void BackwardPass::Work(int t) {
  if (t == 1) LeaveCpu(first_cpu_);
  if (late_) {
    LateJoinerWork(t);
    return;
  }
  // Every thread shares the setup: its share of the fresh pages, mapped in
  // parallel before anyone writes a table value, of the stage tables and of
  // the terminal layer.
  const int i0 = BlockStart(n_nodes_, t, n_threads_), i1 = BlockStart(n_nodes_, t + 1, n_threads_);
  if (fresh_) {
    ws_.TouchTables(t, n_threads_);
    if (n_threads_ > 1) barrier_.Wait();
  }
  if (build_stages_) {
    ws_.controls().BuildStages(pt_, cycle_, BlockStart(n_stages_, t, n_threads_),
                               BlockStart(n_stages_, t + 1, n_threads_));
  }
  TerminalLayer(i0, i1);
  if (n_threads_ > 1) barrier_.Wait();
  if (t == 0) setup_end_ = std::chrono::steady_clock::now();
  Stages(t, n_threads_, n_stages_ - 1, 0);
}

// Work(t) with a late joiner (two threads).
void BackwardPass::LateJoinerWork(int t) {
  if (t == 1) {
    LateSetup();
    (*before_joining_)();
    arrived_.store(true, std::memory_order_release);
    int from;  // thread 0 is at most one stage away
    SpinUntil([&] { return (from = join_stage_.load(std::memory_order_acquire)) != -1; });
    if (from >= 0) Stages(1, 2, from, 0);
    return;
  }
  // Thread 0: the terminal layer, then the stages alone until thread 1
  // arrives.
  WaitReady(n_stages_ - 1);
  TerminalLayer(0, n_nodes_);
  setup_end_ = std::chrono::steady_clock::now();
  for (int k = n_stages_ - 1; k >= 0; --k) {
    WaitReady(k);
    if (arrived_.load(std::memory_order_acquire)) {
      join_stage_.store(k, std::memory_order_release);  // layer k+1 is complete
      Stages(0, 2, k, 0);
      return;
    }
    if (Stages(0, 1, k, k)) break;
  }
  join_stage_.store(-2, std::memory_order_release);  // finished (or stopped) alone
}

DpBackwardPassResult BackwardPass::Run() {
  {
    std::vector<std::thread> pool;
    pool.reserve(n_threads_ - 1);
    for (int t = 1; t < n_threads_; ++t) pool.emplace_back(&BackwardPass::Work, this, t);
    Work(0);
    for (std::thread& th : pool) th.join();
  }
  ws_.ClearTablesFresh();
  ws_.SetStageTablesReady();
  DpBackwardPassResult result;
  std::int64_t evaluations = 0;
  for (int k = 0; k < n_stages_; ++k) {
    for (int g = 0; g < n_gears_; ++g) evaluations += controls_.gear(k, g).num_controls;
  }
  result.evaluations = evaluations * n_nodes_;
  result.cancelled = cancelled_.load();
  result.setup_s = std::chrono::duration<double>(setup_end_ - start_).count();
  result.joined_at_stage = join_stage_.load();
  return result;
}

}  // namespace

DpBackwardPassResult RunDpBackwardPass(const Powertrain& pt, const DriveCycle& cycle, const DpOptions& options,
                                       DpWorkspace& ws, const CancellationToken* cancel,
                                       const std::function<void()>* before_joining) {
  HEVSIZE_CHECK(before_joining == nullptr || ws.threads() == 2) << "a late joiner needs exactly 2 threads";
  return BackwardPass(pt, cycle, options, ws, cancel, before_joining).Run();
}

}  // namespace hevsize::engine
