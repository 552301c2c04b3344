// Copyright 2026 The hevsize Authors.
#include "engine/dp/dp_solver.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <thread>

#include "engine/common/format.h"
#include "engine/cycle/drive_cycle.h"

namespace hevsize::engine {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Cost of an unreachable node. Finite, so that linear interpolation next to it
// stays exact at the feasible node (w = 0 gives J_j + 0*(big - J_j) = J_j) and
// never produces NaN; any cost above kFeasibleCostLimit is unreachable.
constexpr double kUnreachableCost = 1e30;
constexpr double kFeasibleCostLimit = 1e20;
// Level-set value of a node from which no control is feasible at all (a SOC
// deficit larger than any real one; finite so that it interpolates).
constexpr double kHardInfeasibleLevel = 1.0;
constexpr double kSocTolerance = 1e-12;
// Slack of the forward pass on the interpolated level set (SOC units).
constexpr double kForwardLevelSlack = 1e-6;
// SOC_N >= SOC_0 - this counts as meeting the terminal constraint.
constexpr double kTerminalSocTolerance = 1e-9;

double Seconds(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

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

// The fixed data of the SOC grid and battery for one solve.
struct Grid {
  int nodes = 0;
  double soc_min = 0, soc_max = 0, step = 0, inv_step = 0;
  double current_max = 0, current_min = 0;  // A (min < 0: charging)
  double soc_per_amp = 0;                  // Ts / C_b
};

// One candidate's outcome at one SOC.
struct Candidate {
  double cost = kInf;   // stage fuel + interpolated cost-to-go
  double level = kInf;  // interpolated level set (<= 0 feasible)
};

// Interpolates a node table at `soc` (inside the grid up to kSocTolerance).
// Branch-free; exact at nodes.
inline double Interpolate(const double* table, const Grid& g, double soc) {
  const double x = std::max((soc - g.soc_min) * g.inv_step, 0.0);
  const int j = std::min(static_cast<int>(x), g.nodes - 2);
  const double w = std::min(x - j, 1.0);
  return table[j] + w * (table[j + 1] - table[j]);
}

// The best control of one gear at one SOC: evaluates every control of the
// stage's grid (battery step eq. 2.6, current and SOC limits), interpolates
// J_k+1 and L_k+1, and picks by the level-set rule: a feasible candidate
// (L <= 0) of least cost, else the candidate of least L. Returns the node
// value (cost, and the least L over all candidates) and the chosen index.
template <bool kLevelSet>
inline Candidate BestControl(const double* fuel, const double* power, int num_controls, const double* j_next,
                             const double* l_next, const Grid& g, double soc, double voc, double r_dis,
                             double r_chg, int* chosen, double* chosen_current) {
  const double v2 = voc * voc;
  const double r4d = 4 * r_dis, r4c = 4 * r_chg;
  const double lo = g.soc_min - kSocTolerance, hi = g.soc_max + kSocTolerance;
  double best_feasible = kUnreachableCost, fallback_cost = kUnreachableCost, min_level = kInf;
  int best_index = -1, fallback_index = -1;
  double best_current = 0, fallback_current = 0;
  for (int c = 0; c < num_controls; ++c) {
    const double p = power[c];
    const double disc = v2 - (p > 0 ? r4d : r4c) * p;
    if (!(disc >= 0)) continue;
    const double current = 2 * p / (voc + std::sqrt(disc));
    if (current > g.current_max || current < g.current_min) continue;
    const double next = soc - current * g.soc_per_amp;
    if (next < lo || next > hi) continue;
    const double cost = fuel[c] + Interpolate(j_next, g, next);
    if constexpr (kLevelSet) {
      const double level = Interpolate(l_next, g, next);
      if (level <= 0) {
        if (cost < best_feasible) {
          best_feasible = cost;
          best_index = c;
          best_current = current;
        }
      } else if (level < min_level || (level == min_level && cost < fallback_cost)) {
        fallback_cost = cost;
        fallback_index = c;
        fallback_current = current;
      }
      if (level < min_level) min_level = level;
    } else {
      if (cost < best_feasible) {
        best_feasible = cost;
        best_index = c;
        best_current = current;
      }
    }
  }
  Candidate out;
  if constexpr (kLevelSet) {
    if (best_index >= 0) {
      out = {best_feasible, min_level};
      *chosen = best_index;
      *chosen_current = best_current;
    } else if (fallback_index >= 0) {
      out = {fallback_cost, min_level};
      *chosen = fallback_index;
      *chosen_current = fallback_current;
    } else {
      out = {kUnreachableCost, kHardInfeasibleLevel};
      *chosen = -1;
    }
  } else {
    const bool ok = best_index >= 0 && best_feasible < kFeasibleCostLimit;
    out = {ok ? best_feasible : kUnreachableCost, ok ? -1.0 : 1.0};
    if (!ok) best_index = -1;
    *chosen = best_index;
    *chosen_current = best_current;
  }
  return out;
}

// Per-node arrays of the grid (battery at each node), precomputed once.
struct NodeArrays {
  const double* soc;
  const double* voc;
  const double* voc2;      // V_oc^2
  const double* r4_dis;    // 4*R_dis
  const double* r4_chg;    // 4*R_chg
};

// The backward pass's kernel: BestControl for every node i in [i0, i1) of
// one gear at once, with the controls in the outer loop and the nodes in the
// inner one. The inner loop has no data-dependent branch (selects only), so
// it pipelines well; it applies exactly BestControl's rule and visits the
// controls in the same order, so both give identical node values.
// Scratch: best/fallback arrays of the block (indexed by i).
template <bool kLevelSet>
void BestControlBlock(const double* fuel, const double* power, int num_controls, const double* j_next,
                      const double* l_next, const Grid& g, const NodeArrays& na, int i0, int i1, double* q_out,
                      double* l_out, double* best, double* fb_cost, double* fb_level, double* min_level) {
  for (int i = i0; i < i1; ++i) {
    best[i] = kUnreachableCost;
    fb_cost[i] = kUnreachableCost;
    fb_level[i] = kInf;
    min_level[i] = kInf;
  }
  const double lo = g.soc_min - kSocTolerance, hi = g.soc_max + kSocTolerance;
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
        level = valid ? l_next[j] + w * (l_next[j + 1] - l_next[j]) : kInf;
      } else {
        level = valid & (cost < kFeasibleCostLimit) ? -1.0 : kInf;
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
    } else if (fb_level[i] < kInf && kLevelSet) {
      q_out[i] = fb_cost[i];
      l_out[i] = min_level[i];
    } else {
      q_out[i] = kUnreachableCost;
      l_out[i] = kLevelSet ? kHardInfeasibleLevel : 1.0;
    }
  }
}

// The level-set preference between two options: feasible beats infeasible,
// then lower cost among feasible, lower level among infeasible.
inline bool Better(double cost, double level, double best_cost, double best_level) {
  const bool f = level <= 0, bf = best_level <= 0;
  if (f != bf) return f;
  if (f) return cost < best_cost;
  return level < best_level || (level == best_level && cost < best_cost);
}

// A buffer that grows but is never zero-filled: the solver writes every cell
// it reads.
class Buffer {
 public:
  void Resize(size_t n) {
    if (n > capacity_) {
      data_.reset(new double[n]);
      capacity_ = n;
    }
  }
  double* data() { return data_.get(); }
  double& operator[](size_t i) { return data_[i]; }
  size_t capacity() const { return capacity_; }

 private:
  std::unique_ptr<double[]> data_;
  size_t capacity_ = 0;
};

}  // namespace

struct DpSolver::Workspace {
  StageControls controls;
  Buffer value;                 // J: (N+1) x gears x nodes
  Buffer level;                 // L: same
  std::vector<double> soc, voc, r_dis, r_chg;  // per node
  std::vector<double> voc2, r4_dis, r4_chg;    // per node, for the kernel
  std::vector<std::vector<double>> q, lq;      // per thread: gears x nodes
  std::vector<std::vector<double>> scratch;    // per thread: 4 x nodes
};

DpSolver::DpSolver(const DpOptions& options) : options_(options), ws_(new Workspace) {
  const Status s = ValidateDpOptions(options);
  HEVSIZE_CHECK(s.ok()) << s.ToString();
}

DpSolver::~DpSolver() { delete ws_; }

namespace {
int NodeCount(const DpOptions& o, double soc_min, double soc_max) {
  return std::max(2, static_cast<int>(std::lround((soc_max - soc_min) / o.soc_step)) + 1);
}
}  // namespace

void DpSolver::Reserve(int stages, int gears) {
  const BatteryParameters b;
  const int nodes = NodeCount(options_, b.soc_min, b.soc_max);
  const size_t cells = static_cast<size_t>(stages + 1) * gears * nodes;
  ws_->value.Resize(cells);
  ws_->level.Resize(cells);
}

const char* DpTerminationName(DpTermination t) {
  switch (t) {
    case DpTermination::kOptimal: return "OPTIMAL";
    case DpTermination::kInfeasible: return "INFEASIBLE";
    case DpTermination::kCancelled: return "CANCELLED";
  }
  return "UNKNOWN";
}

double LitresPer100Km(double fuel_g, double distance_km, double density_kg_l) {
  return distance_km > 0 ? fuel_g / 1000.0 / density_kg_l / distance_km * 100.0 : 0.0;
}

double MilesPerGallon(double fuel_g, double distance_km, double density_kg_l) {
  const double gallons = fuel_g / 1000.0 / density_kg_l / 3.785411784;
  return gallons > 0 ? distance_km / 1.609344 / gallons : 0.0;
}

DpResult DpSolver::Solve(const Powertrain& pt, const DriveCycle& cycle, const CancellationToken* cancel) {
  const auto t0 = std::chrono::steady_clock::now();
  HEVSIZE_CHECK(std::abs(cycle.time_step_s - pt.params().time_step_s) <= 1e-9 * pt.params().time_step_s)
      << "cycle step " << cycle.time_step_s << " != model Ts";
  HEVSIZE_CHECK(cycle.num_stages() >= 1);
  Workspace& ws = *ws_;
  const DpOptions& o = options_;
  const bool level_set = o.boundary == DpBoundaryMethod::kLevelSet;
  const BatteryParameters& bp = pt.params().battery;
  const Battery& battery = pt.battery();

  DpResult r;
  r.stages = cycle.num_stages();
  r.gears = pt.num_gears();
  r.torque_controls = o.torque_controls;
  r.threads = o.threads;

  Grid grid;
  grid.nodes = NodeCount(o, bp.soc_min, bp.soc_max);
  grid.soc_min = bp.soc_min;
  grid.soc_max = bp.soc_max;
  grid.step = (bp.soc_max - bp.soc_min) / (grid.nodes - 1);
  grid.inv_step = 1.0 / grid.step;
  grid.current_max = battery.max_discharge_current_a();
  grid.current_min = -battery.max_charge_current_a();
  grid.soc_per_amp = pt.params().time_step_s / battery.capacity_c();
  r.soc_nodes = grid.nodes;
  r.soc_step = grid.step;

  const int n_stages = r.stages, n_gears = r.gears, n_nodes = grid.nodes;
  const size_t layer = static_cast<size_t>(n_gears) * n_nodes;
  ws.controls.Resize(pt, cycle, o.torque_controls);
  ws.value.Resize((n_stages + 1) * layer);
  ws.level.Resize((n_stages + 1) * layer);
  ws.soc.resize(n_nodes);
  ws.voc.resize(n_nodes);
  ws.r_dis.resize(n_nodes);
  ws.r_chg.resize(n_nodes);
  ws.voc2.resize(n_nodes);
  ws.r4_dis.resize(n_nodes);
  ws.r4_chg.resize(n_nodes);
  for (int i = 0; i < n_nodes; ++i) {
    const double s = i + 1 == n_nodes ? grid.soc_max : grid.soc_min + i * grid.step;
    ws.soc[i] = s;
    ws.voc[i] = battery.OpenCircuitVoltage(s);
    ws.r_dis[i] = battery.Resistance(s, 1.0);
    ws.r_chg[i] = battery.Resistance(s, -1.0);
    ws.voc2[i] = ws.voc[i] * ws.voc[i];
    ws.r4_dis[i] = 4 * ws.r_dis[i];
    ws.r4_chg[i] = 4 * ws.r_chg[i];
  }
  const NodeArrays nodes{ws.soc.data(), ws.voc.data(), ws.voc2.data(), ws.r4_dis.data(), ws.r4_chg.data()};
  const int n_threads = std::min(o.threads, n_nodes);
  ws.q.resize(n_threads);
  ws.lq.resize(n_threads);
  ws.scratch.resize(n_threads);
  for (int t = 0; t < n_threads; ++t) {
    ws.q[t].resize(layer);
    ws.lq[t].resize(layer);
    ws.scratch[t].resize(4 * static_cast<size_t>(n_nodes));
  }
  r.memory_bytes = ws.controls.memory_bytes() +
                   (ws.value.capacity() + ws.level.capacity() + 4 * static_cast<size_t>(n_nodes)) * sizeof(double) +
                   2 * static_cast<size_t>(n_threads) * layer * sizeof(double);

  const double soc0 = bp.soc_initial;
  const auto t1 = std::chrono::steady_clock::now();

  // ---- Backward pass ----
  const double beta = o.shift_penalty_g;
  // Stage k's stop decision lives in slot k % 2: thread 0 writes it before
  // the stage's barrier, everyone reads it after. A slow thread still reading
  // stage k's slot cannot see thread 0's write for stage k-1 (the other
  // slot), and thread 0 cannot get further ahead without the slow thread.
  std::atomic<bool> stop_slot[2] = {false, false};
  std::atomic<bool> cancelled{false};
  SpinBarrier barrier(n_threads);
  auto work = [&](int t) {
    const int i0 = static_cast<int>(static_cast<std::int64_t>(n_nodes) * t / n_threads);
    const int i1 = static_cast<int>(static_cast<std::int64_t>(n_nodes) * (t + 1) / n_threads);
    double* q = ws.q[t].data();
    double* lq = ws.lq[t].data();
    // Stage tables for this thread's share of the stages.
    ws.controls.BuildStages(pt, cycle, static_cast<int>(static_cast<std::int64_t>(n_stages) * t / n_threads),
                            static_cast<int>(static_cast<std::int64_t>(n_stages) * (t + 1) / n_threads));
    // Terminal layer: J_N = 0; L_N = SOC_0 - SOC (level set) or +-1 (naive).
    {
      double* jn = &ws.value[n_stages * layer];
      double* ln = &ws.level[n_stages * layer];
      for (int g = 0; g < n_gears; ++g) {
        for (int i = i0; i < i1; ++i) {
          const bool ok = ws.soc[i] >= soc0 - kSocTolerance;
          jn[g * n_nodes + i] = level_set || ok ? 0.0 : kUnreachableCost;
          ln[g * n_nodes + i] = level_set ? soc0 - ws.soc[i] : (ok ? -1.0 : 1.0);
        }
      }
    }
    barrier.Wait();
    for (int k = n_stages - 1; k >= 0; --k) {
      const double* j_next = &ws.value[(k + 1) * layer];
      const double* l_next = &ws.level[(k + 1) * layer];
      for (int g = 0; g < n_gears; ++g) {
        const StageGear& sg = ws.controls.gear(k, g);
        double* qg = q + g * n_nodes;
        double* lg = lq + g * n_nodes;
        if (sg.num_controls == 0) {
          for (int i = i0; i < i1; ++i) {
            qg[i] = kUnreachableCost;
            lg[i] = level_set ? kHardInfeasibleLevel : 1.0;
          }
          continue;
        }
        const double* fuel = ws.controls.fuel_g(k, g);
        const double* power = ws.controls.battery_power_w(k, g);
        const double* jg = j_next + g * n_nodes;
        const double* lgn = l_next + g * n_nodes;
        double* sc = ws.scratch[t].data();
        if (level_set) {
          BestControlBlock<true>(fuel, power, sg.num_controls, jg, lgn, grid, nodes, i0, i1, qg, lg, sc,
                                 sc + n_nodes, sc + 2 * n_nodes, sc + 3 * n_nodes);
        } else {
          BestControlBlock<false>(fuel, power, sg.num_controls, jg, lgn, grid, nodes, i0, i1, qg, lg, sc,
                                  sc + n_nodes, sc + 2 * n_nodes, sc + 3 * n_nodes);
        }
      }
      // Shift: 3-way minimum over neighbouring gears.
      double* jk = &ws.value[k * layer];
      double* lk = &ws.level[k * layer];
      for (int g = 0; g < n_gears; ++g) {
        for (int i = i0; i < i1; ++i) {
          double best_cost = q[g * n_nodes + i], best_level = lq[g * n_nodes + i];
          double min_level = best_level;
          for (int s = -1; s <= 1; s += 2) {
            const int h = g + s;
            if (h < 0 || h >= n_gears) continue;
            const double cost = q[h * n_nodes + i] + beta, level = lq[h * n_nodes + i];
            if (Better(cost, level, best_cost, best_level)) {
              best_cost = cost;
              best_level = level;
            }
            min_level = std::min(min_level, level);
          }
          jk[g * n_nodes + i] = best_cost;
          lk[g * n_nodes + i] = level_set ? min_level : best_level;
        }
      }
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
  const auto t2 = std::chrono::steady_clock::now();
  r.backward_s = Seconds(t1, t2);
  std::int64_t evaluations = 0;
  for (int k = 0; k < n_stages; ++k) {
    for (int g = 0; g < n_gears; ++g) evaluations += ws.controls.gear(k, g).num_controls;
  }
  r.evaluations = evaluations * n_nodes;
  const CycleStats stats = ComputeCycleStats(cycle);
  r.distance_km = stats.distance_m / 1000.0;
  if (cancelled.load()) {
    r.termination = DpTermination::kCancelled;
    r.message = "cancelled during the backward pass";
    r.wall_s = Seconds(t0, std::chrono::steady_clock::now());
    return r;
  }

  // ---- Feasibility of the start (SOC_0, gear 1) ----
  const double start_level = Interpolate(&ws.level[0], grid, soc0);
  const bool start_ok =
      level_set ? start_level <= 0 : Interpolate(&ws.value[0], grid, soc0) < kFeasibleCostLimit;
  if (!start_ok) {
    r.termination = DpTermination::kInfeasible;
    // The last stage from which no SOC node leads on to a feasible end.
    auto band = [&](int k, double* low, double* high) {
      *low = kInf;
      *high = -kInf;
      for (int g = 0; g < n_gears; ++g) {
        for (int i = 0; i < n_nodes; ++i) {
          const size_t at = k * layer + g * n_nodes + i;
          const bool ok = level_set ? ws.level[at] <= 0 : ws.value[at] < kFeasibleCostLimit;
          if (ok) {
            *low = std::min(*low, ws.soc[i]);
            *high = std::max(*high, ws.soc[i]);
          }
        }
      }
      return *low <= *high;
    };
    double low, high;
    int stage = -1;
    for (int k = n_stages - 1; k >= 0; --k) {
      if (!band(k, &low, &high)) {
        stage = k;
        break;
      }
    }
    r.infeasible_stage = stage;
    if (stage >= 0) {
      const bool next_ok = band(stage + 1, &low, &high);
      r.feasible_soc_low = next_ok ? low : std::nan("");
      r.feasible_soc_high = next_ok ? high : std::nan("");
      r.message = "no control is feasible at stage " + std::to_string(stage) + " (t = " +
                  ShortestDouble(cycle.time_s[stage]) + " s, v = " +
                  FixedDouble(ws.controls.mean_speed_mps(stage) * 3.6, 1) + " km/h) from any SOC in [" +
                  ShortestDouble(grid.soc_min) + ", " + ShortestDouble(grid.soc_max) + "]" +
                  (next_ok ? "; the feasible SOC band after it is [" + FixedDouble(low, 3) + ", " +
                                 FixedDouble(high, 3) + "]"
                           : "");
    } else {
      band(0, &low, &high);
      r.feasible_soc_low = low;
      r.feasible_soc_high = high;
      r.message = "the terminal constraint SOC_N >= " + ShortestDouble(soc0) + " cannot be met from SOC_0 = " +
                  ShortestDouble(soc0) + " in gear 1; feasible initial SOC band [" + FixedDouble(low, 3) + ", " +
                  FixedDouble(high, 3) + "]";
    }
    r.wall_s = Seconds(t0, std::chrono::steady_clock::now());
    return r;
  }

  // ---- Forward pass from (SOC_0, gear 1) ----
  DpTrajectory& tr = r.trajectory;
  auto reserve = [&](auto& v) { v.reserve(n_stages); };
  reserve(tr.time_s); reserve(tr.speed_mps); reserve(tr.gear); reserve(tr.shift);
  reserve(tr.input_speed_rad_s); reserve(tr.input_torque_nm); reserve(tr.engine_speed_rad_s);
  reserve(tr.engine_torque_nm); reserve(tr.motor_torque_nm); reserve(tr.brake_torque_nm);
  reserve(tr.battery_power_w); reserve(tr.battery_current_a); reserve(tr.fuel_rate_g_s);
  tr.soc.reserve(n_stages + 1);
  double soc = soc0;
  int gear = 0;  // 0-based
  tr.soc.push_back(soc);
  const double ts = pt.params().time_step_s;
  for (int k = 0; k < n_stages; ++k) {
    const double voc = battery.OpenCircuitVoltage(soc);
    const double r_dis = battery.Resistance(soc, 1.0), r_chg = battery.Resistance(soc, -1.0);
    double best_cost = kInf, best_level = kInf;
    int best_gear = -1, best_control = -1;
    double best_current = 0;
    for (int s = -1; s <= 1; ++s) {
      const int h = gear + s;
      if (h < 0 || h >= n_gears) continue;
      const StageGear& sg = ws.controls.gear(k, h);
      if (sg.num_controls == 0) continue;
      int chosen;
      double current;
      const Candidate c =
          level_set
              ? BestControl<true>(ws.controls.fuel_g(k, h), ws.controls.battery_power_w(k, h), sg.num_controls,
                                  &ws.value[(k + 1) * layer + h * n_nodes], &ws.level[(k + 1) * layer + h * n_nodes],
                                  grid, soc, voc, r_dis, r_chg, &chosen, &current)
              : BestControl<false>(ws.controls.fuel_g(k, h), ws.controls.battery_power_w(k, h), sg.num_controls,
                                   &ws.value[(k + 1) * layer + h * n_nodes],
                                   &ws.level[(k + 1) * layer + h * n_nodes], grid, soc, voc, r_dis, r_chg, &chosen,
                                   &current);
      if (chosen < 0) continue;
      // The chosen control's own level (the node value carries the minimum).
      const double level =
          level_set ? Interpolate(&ws.level[(k + 1) * layer + h * n_nodes], grid, soc - current * grid.soc_per_amp)
                    : c.level;
      const double cost = c.cost + (s != 0 ? beta : 0.0);
      if (best_gear < 0 || Better(cost, level, best_cost, best_level)) {
        best_cost = cost;
        best_level = level;
        best_gear = h;
        best_control = chosen;
        best_current = current;
      }
    }
    // The interpolated level set can be optimistic by ~1e-8 next to the
    // boundary (linear interpolation of a convex-ish L); a step whose best
    // level is within kForwardLevelSlack is taken, and the terminal
    // constraint is checked exactly at the end.
    if (best_gear < 0 || best_level > kForwardLevelSlack) {
      r.termination = DpTermination::kInfeasible;
      r.infeasible_stage = k;
      r.message = "forward pass: no feasible control at stage " + std::to_string(k) + " (t = " +
                  ShortestDouble(cycle.time_s[k]) + " s) from SOC " + FixedDouble(soc, 4) + " in gear " +
                  std::to_string(gear + 1) + " (grid too coarse near the boundary; refine soc_step)";
      r.wall_s = Seconds(t0, std::chrono::steady_clock::now());
      return r;
    }
    const StageGear& sg = ws.controls.gear(k, best_gear);
    const double tm = ws.controls.motor_torque(k, best_gear)[best_control];
    const double fuel = ws.controls.fuel_g(k, best_gear)[best_control];
    const double t_in = sg.input_torque_nm;
    tr.time_s.push_back(cycle.time_s[k]);
    tr.speed_mps.push_back(ws.controls.mean_speed_mps(k));
    tr.gear.push_back(best_gear + 1);
    tr.shift.push_back(best_gear - gear);
    tr.input_speed_rad_s.push_back(sg.input_speed_rad_s);
    tr.input_torque_nm.push_back(t_in);
    tr.engine_torque_nm.push_back(t_in > 0 ? std::max(t_in - tm, 0.0) : 0.0);
    tr.engine_speed_rad_s.push_back(t_in > 0 && tr.engine_torque_nm.back() > 0 ? sg.engine_speed_rad_s : 0.0);
    tr.motor_torque_nm.push_back(tm);
    tr.brake_torque_nm.push_back(t_in < 0 ? t_in - tm : 0.0);
    tr.battery_power_w.push_back(ws.controls.battery_power_w(k, best_gear)[best_control]);
    tr.battery_current_a.push_back(best_current);
    tr.fuel_rate_g_s.push_back(fuel / ts);
    r.fuel_g += fuel;
    r.shifts += std::abs(best_gear - gear);
    soc -= best_current * grid.soc_per_amp;
    tr.soc.push_back(soc);
    gear = best_gear;
  }
  r.final_soc = soc;
  if (soc < soc0 - kTerminalSocTolerance) {
    r.termination = DpTermination::kInfeasible;
    r.infeasible_stage = n_stages - 1;
    r.message = "forward pass ends at SOC " + FixedDouble(soc, 6) + " < SOC_0 = " + ShortestDouble(soc0) +
                " (grid too coarse near the boundary; refine soc_step)";
    r.trajectory = DpTrajectory{};
    r.wall_s = Seconds(t0, std::chrono::steady_clock::now());
    return r;
  }
  r.objective_g = r.fuel_g + beta * r.shifts;
  const double density = pt.params().engine.fuel_density_kg_l;
  r.l_per_100km = LitresPer100Km(r.fuel_g, r.distance_km, density);
  r.mpg = MilesPerGallon(r.fuel_g, r.distance_km, density);
  r.termination = DpTermination::kOptimal;
  r.message = "optimal on the grid";
  const auto t3 = std::chrono::steady_clock::now();
  r.forward_s = Seconds(t2, t3);
  r.wall_s = Seconds(t0, t3);
  return r;
}

StatusOr<DpResult> SolveDp(const Powertrain& pt, const DriveCycle& cycle, const DpOptions& options,
                           const CancellationToken* cancel) {
  HEVSIZE_RETURN_IF_ERROR(ValidateDpOptions(options));
  HEVSIZE_RETURN_IF_ERROR(ValidateCycle(cycle));
  if (std::abs(cycle.time_step_s - pt.params().time_step_s) > 1e-9 * pt.params().time_step_s) {
    return InvalidArgumentError(cycle.name + ": time step " + ShortestDouble(cycle.time_step_s) +
                                " s differs from the model's Ts = " + ShortestDouble(pt.params().time_step_s) + " s");
  }
  DpSolver solver(options);
  return solver.Solve(pt, cycle, cancel);
}

}  // namespace hevsize::engine
