// Copyright 2026 The hevsize Authors.
#include "engine/dp/dp_backward_pass.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <thread>
#include <vector>

#include "engine/dp/dp_forward_pass.h"

namespace hevsize::engine {
namespace {

// A sense-reversing spin barrier for the threads of one solve: each stage is
// ~0.1 ms of work, far too short for a condition variable's wake-up latency.
class SpinBarrier {
 public:
  explicit SpinBarrier(int n) : n_(n) {}
  void Wait() {
    const int gen = generation_.load(std::memory_order_acquire);
    if (count_.fetch_add(1, std::memory_order_acq_rel) + 1 == n_) {
      count_.store(0, std::memory_order_relaxed);
      generation_.fetch_add(1, std::memory_order_release);
      return;
    }
    int spins = 0;
    while (generation_.load(std::memory_order_acquire) == gen) {
      if (++spins > 4096) std::this_thread::yield();
    }
  }

 private:
  const int n_;
  std::atomic<int> count_{0};
  std::atomic<int> generation_{0};
};

// DpBestControlBlock for one boundary method. Scratch: best/fallback arrays
// of the block (indexed by i). The inner loop has no data-dependent branch
// (selects only), so it pipelines well.
template <bool kLevelSet>
void BestControlBlock(const double* fuel, const double* power, int num_controls, const double* j_next,
                      const double* l_next, const DpGrid& g, const DpNodeArrays& na, int i0, int i1, double* q_out,
                      double* l_out, double* best, double* fb_cost, double* fb_level, double* min_level) {
  for (int i = i0; i < i1; ++i) {
    best[i] = kDpUnreachableCost;
    fb_cost[i] = kDpUnreachableCost;
    fb_level[i] = kDpInf;
    min_level[i] = kDpInf;
  }
  const double lo = g.soc_min - kDpSocTolerance, hi = g.soc_max + kDpSocTolerance;
  const int last = g.nodes - 2;
  for (int c = 0; c < num_controls; ++c) {
    const double p = power[c], f = fuel[c];
    const double* r4 = p > 0 ? na.r4_dis : na.r4_chg;
    for (int i = i0; i < i1; ++i) {
      const double disc = na.voc2[i] - r4[i] * p;
      const double current = 2 * p / (na.voc[i] + std::sqrt(disc >= 0 ? disc : 0.0));
      const double next = na.soc[i] - current * g.soc_per_amp;
      // Bitwise & on purpose: no short-circuit branches in the hot loop.
      const bool valid = (disc >= 0) & (current <= g.current_max) & (current >= g.current_min) & (next >= lo) &
                         (next <= hi);
      const double at = valid ? next : na.soc[i];
      double x = (at - g.soc_min) * g.inv_step;
      x = x > 0 ? x : 0.0;
      int j = static_cast<int>(x);
      j = j < last ? j : last;
      double w = x - j;
      w = w < 1 ? w : 1.0;
      const double cost = f + (j_next[j] + w * (j_next[j + 1] - j_next[j]));
      double level;
      if constexpr (kLevelSet) {
        level = valid ? l_next[j] + w * (l_next[j + 1] - l_next[j]) : kDpInf;
      } else {
        level = valid & (cost < kDpFeasibleCostLimit) ? -1.0 : kDpInf;
      }
      const bool feasible = level <= 0;
      best[i] = feasible & (cost < best[i]) ? cost : best[i];
      const bool fallback = valid & !feasible &
                            ((level < fb_level[i]) | ((level == fb_level[i]) & (cost < fb_cost[i])));
      fb_cost[i] = fallback ? cost : fb_cost[i];
      fb_level[i] = fallback ? level : fb_level[i];
      min_level[i] = level < min_level[i] ? level : min_level[i];
    }
  }
  for (int i = i0; i < i1; ++i) {
    if (min_level[i] <= 0) {
      q_out[i] = best[i];
      l_out[i] = kLevelSet ? min_level[i] : -1.0;
    } else if (fb_level[i] < kDpInf && kLevelSet) {
      q_out[i] = fb_cost[i];
      l_out[i] = min_level[i];
    } else {
      q_out[i] = kDpUnreachableCost;
      l_out[i] = kLevelSet ? kDpHardInfeasibleLevel : 1.0;
    }
  }
}

// The boundary extension's bisection (issue 10; DpExtendCostAcrossBoundary,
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

void DpBestControlBlock(bool level_set, const double* fuel, const double* power, int num_controls,
                        const double* j_next, const double* l_next, const DpGrid& grid, const DpNodeArrays& nodes,
                        int i0, int i1, double* q_out, double* l_out, double* scratch) {
  const int n = grid.nodes;
  if (level_set) {
    BestControlBlock<true>(fuel, power, num_controls, j_next, l_next, grid, nodes, i0, i1, q_out, l_out, scratch,
                           scratch + n, scratch + 2 * n, scratch + 3 * n);
  } else {
    BestControlBlock<false>(fuel, power, num_controls, j_next, l_next, grid, nodes, i0, i1, q_out, l_out, scratch,
                            scratch + n, scratch + 2 * n, scratch + 3 * n);
  }
}

DpBackwardPassResult RunDpBackwardPass(const Powertrain& pt, const DriveCycle& cycle, const DpOptions& options,
                                       DpWorkspace& ws, const CancellationToken* cancel) {
  const bool level_set = options.boundary == DpBoundaryMethod::kLevelSet;
  const DpGrid& grid = ws.grid();
  const DpNodeArrays nodes = ws.node_arrays();
  const double* node_soc = nodes.soc;
  const int n_stages = ws.stages(), n_gears = ws.gears(), n_nodes = ws.nodes(), n_threads = ws.threads();
  const double soc0 = pt.params().battery.soc_initial;
  const double beta = options.shift_penalty_g;
  StageControls& controls = ws.controls();
  // Stage k's stop decision lives in slot k % 2: thread 0 writes it before
  // the stage's barrier, everyone reads it after. A slow thread still reading
  // stage k's slot cannot see thread 0's write for stage k-1 (the other
  // slot), and thread 0 cannot get further ahead without the slow thread.
  std::atomic<bool> stop_slot[2] = {false, false};
  std::atomic<bool> cancelled{false};
  SpinBarrier barrier(n_threads);
  auto work = [&](int t) {
    const int i0 = BlockStart(n_nodes, t, n_threads);
    const int i1 = BlockStart(n_nodes, t + 1, n_threads);
    double* q = ws.q(t);
    double* lq = ws.lq(t);
    double* sc = ws.scratch(t);
    // Stage tables for this thread's share of the stages.
    controls.BuildStages(pt, cycle, BlockStart(n_stages, t, n_threads), BlockStart(n_stages, t + 1, n_threads));
    // Terminal layer: J_N = 0; L_N = SOC_0 - SOC (level set) or +-1 (naive).
    {
      double* jn = ws.value(n_stages);
      double* ln = ws.level(n_stages);
      for (int g = 0; g < n_gears; ++g) {
        for (int i = i0; i < i1; ++i) {
          const bool ok = node_soc[i] >= soc0 - kDpSocTolerance;
          jn[g * n_nodes + i] = level_set || ok ? 0.0 : kDpUnreachableCost;
          ln[g * n_nodes + i] = level_set ? soc0 - node_soc[i] : (ok ? -1.0 : 1.0);
        }
      }
    }
    barrier.Wait();
    for (int k = n_stages - 1; k >= 0; --k) {
      const double* j_next = ws.value(k + 1);
      const double* l_next = ws.level(k + 1);
      for (int g = 0; g < n_gears; ++g) {
        const StageGear& sg = controls.gear(k, g);
        double* qg = q + g * n_nodes;
        double* lg = lq + g * n_nodes;
        if (sg.num_controls == 0) {
          for (int i = i0; i < i1; ++i) {
            qg[i] = kDpUnreachableCost;
            lg[i] = level_set ? kDpHardInfeasibleLevel : 1.0;
          }
          continue;
        }
        const double* fuel = controls.fuel_g(k, g);
        const double* power = controls.battery_power_w(k, g);
        const double* jg = j_next + g * n_nodes;
        const double* lgn = l_next + g * n_nodes;
        if (level_set) {
          BestControlBlock<true>(fuel, power, sg.num_controls, jg, lgn, grid, nodes, i0, i1, qg, lg, sc,
                                 sc + n_nodes, sc + 2 * n_nodes, sc + 3 * n_nodes);
        } else {
          BestControlBlock<false>(fuel, power, sg.num_controls, jg, lgn, grid, nodes, i0, i1, qg, lg, sc,
                                  sc + n_nodes, sc + 2 * n_nodes, sc + 3 * n_nodes);
        }
      }
      // Shift: 3-way minimum over neighbouring gears.
      double* jk = ws.value(k);
      double* lk = ws.level(k);
      for (int g = 0; g < n_gears; ++g) {
        for (int i = i0; i < i1; ++i) {
          double best_cost = q[g * n_nodes + i], best_level = lq[g * n_nodes + i];
          double min_level = best_level;
          for (int s = -1; s <= 1; s += 2) {
            const int h = g + s;
            if (h < 0 || h >= n_gears) continue;
            const double cost = q[h * n_nodes + i] + beta, level = lq[h * n_nodes + i];
            if (DpBetter(cost, level, best_cost, best_level)) {
              best_cost = cost;
              best_level = level;
            }
            min_level = std::min(min_level, level);
          }
          jk[g * n_nodes + i] = best_cost;
          lk[g * n_nodes + i] = level_set ? min_level : best_level;
        }
      }
      // ---- Boundary extension (issue 10; DpExtendCostAcrossBoundary in
      // dp_grid.h): once every thread has its shift minimum of layer k, each
      // computes the extension of its own nodes into its q/lq (free after
      // the shift) from the complete layer; after a second barrier it copies
      // them back, and the stage's barrier below orders that before layer
      // k-1 reads layer k.
      if (level_set) {
        barrier.Wait();
        for (int g = 0; g < n_gears; ++g) {
          auto fraction = [&](int i, int n) {
            return FeasibleCellFraction(pt, controls, k, g, n_gears, j_next, l_next, grid, node_soc[n], node_soc[i]);
          };
          DpExtendCostAcrossBoundary(jk + g * n_nodes, lk + g * n_nodes, n_nodes, i0, i1, fraction, q + g * n_nodes,
                                     lq + g * n_nodes);
        }
        barrier.Wait();
        for (int g = 0; g < n_gears; ++g) {
          std::copy(q + g * n_nodes + i0, q + g * n_nodes + i1, jk + g * n_nodes + i0);
          std::copy(lq + g * n_nodes + i0, lq + g * n_nodes + i1, lk + g * n_nodes + i0);
        }
      }
      // ---- end of the boundary extension.
      if (t == 0) {
        const bool stop = cancel != nullptr && cancel->cancelled();
        stop_slot[k % 2].store(stop, std::memory_order_relaxed);
        if (stop) cancelled.store(true, std::memory_order_relaxed);
      }
      barrier.Wait();
      if (stop_slot[k % 2].load(std::memory_order_relaxed)) return;
    }
  };
  {
    std::vector<std::thread> pool;
    pool.reserve(n_threads - 1);
    for (int t = 1; t < n_threads; ++t) pool.emplace_back(work, t);
    work(0);
    for (std::thread& th : pool) th.join();
  }
  DpBackwardPassResult result;
  std::int64_t evaluations = 0;
  for (int k = 0; k < n_stages; ++k) {
    for (int g = 0; g < n_gears; ++g) evaluations += controls.gear(k, g).num_controls;
  }
  result.evaluations = evaluations * n_nodes;
  result.cancelled = cancelled.load();
  return result;
}

}  // namespace hevsize::engine
