// Copyright 2026 The hevsize Authors.
//
// The working memory of one DpSolver (engine/dp/dp_solver.h), in the acados
// style: every array is sized from the problem's dimensions (stages N, gears G,
// SOC nodes n, threads T) by Prepare() and reused by later solves whose
// dimensions fit; nothing is allocated inside the stage loops.
//
//   value  J   (N+1) x G x n doubles, layer k = stage k's cost-to-go
//   level  L   (N+1) x G x n doubles, the level set (or +-1, naive)
//   nodes      n doubles each: SOC, V_oc, R_dis, R_chg, V_oc^2, 4 R_dis, 4 R_chg
//   q, lq      per thread, G x n: the best control of each gear before the shift
//   scratch    per thread, 4 x n: the backward kernel's candidate arrays
//   sj, sl, xj, xl  per thread, G x n: one stage's shift minimum and
//              boundary-extended layer (own and ghost nodes)
//   ab         shared, 2 x G x 2n: the cubic cells of the layer the next
//              stage reads, two slots by parity
//   controls   the stage tables (StageControls), sized here, filled by the
//              backward pass's threads
//
// Buffers are never zero-filled: each pass writes every cell it reads.
//
// Usage (DpSolver::Solve):
//   ws.Prepare(pt, cycle, options);       // grid, node arrays, sizes
//   RunDpBackwardPass(pt, cycle, options, ws, cancel);
//
// Thread safety: not thread-safe; the backward pass's threads write disjoint
// node ranges of the shared layers and each its own q/lq/scratch.
#ifndef HEVSIZE_ENGINE_DP_DP_WORKSPACE_H_
#define HEVSIZE_ENGINE_DP_DP_WORKSPACE_H_

#include <cstddef>
#include <memory>
#include <vector>

#include "engine/common/check.h"
#include "engine/cycle/drive_cycle.h"
#include "engine/dp/dp_buffer.h"
#include "engine/dp/dp_grid.h"
#include "engine/dp/dp_options.h"
#include "engine/dp/stage_controls.h"
#include "engine/powertrain/powertrain.h"

namespace hevsize::engine {

// Per-node battery arrays of the grid, for the backward kernel.
struct DpNodeArrays {
  const double* soc;
  const double* voc;
  const double* voc2;    // V_oc^2
  const double* r4_dis;  // 4*R_dis
  const double* r4_chg;  // 4*R_chg
};

class DpWorkspace {
 public:
  // The grid of `pt`'s battery window at options.soc_step (DpNodeCount nodes),
  // with its current limits and Ts/C_b.
  // With a non-empty `window`, the grid of that window (inside the battery's)
  // instead, at options.soc_step.
  static DpGrid MakeGrid(const Powertrain& pt, const DpOptions& options, const DpSocWindow& window = {});

  // Sizes everything for `pt` on `cycle` with `options` (valid), computes the
  // grid and fills the node arrays; resizes the stage tables (not filled).
  // threads() = min(options.threads, nodes).
  // keep_stage_tables: the stage tables were built by the last backward pass
  // for the same `pt`, `cycle` and options.torque_controls (they do not
  // depend on the SOC grid) and are kept: the error estimate's second solve
  // on the coarser grid (DpSolver::Solve) reuses them and this workspace's
  // (already mapped) value and level tables.
  // shared_stage_tables: not null: the stage tables of another workspace,
  // built for the same `pt`, `cycle` and options.torque_controls, are read
  // from there (not owned; they must outlive this workspace's passes and
  // stay unchanged): the 2-thread error estimate's coarse solve reads the
  // main solve's (DpSolver::Solve). Excludes keep_stage_tables.
  // window: the SOC window of the grid (MakeGrid; empty: the battery's).
  void Prepare(const Powertrain& pt, const DriveCycle& cycle, const DpOptions& options,
               bool keep_stage_tables = false, const StageControls* shared_stage_tables = nullptr,
               const DpSocWindow& window = {});
  // True when the stage tables are built for the prepared problem (the
  // backward pass then does not build them again).
  bool stage_tables_ready() const { return shared_controls_ != nullptr || stage_tables_ready_; }
  // Marks this workspace's own tables built (shared ones: nothing to mark).
  void SetStageTablesReady() {
    if (shared_controls_ == nullptr) stage_tables_ready_ = true;
  }

  // Sizes the value and level tables for `stages` x `gears` x `nodes` ahead
  // of the first Prepare() (optional).
  void Reserve(int stages, int gears, int nodes);

  // Dimensions of the last Prepare().
  const DpGrid& grid() const { return grid_; }
  int stages() const { return stages_; }
  int gears() const { return gears_; }
  int nodes() const { return grid_.nodes; }
  int threads() const { return threads_; }
  size_t layer() const { return static_cast<size_t>(gears_) * grid_.nodes; }  // G x n

  // The stage tables: this workspace's own, or the shared ones of Prepare().
  // The mutable form (to build them) is for own tables only.
  StageControls& controls() {
    HEVSIZE_CHECK(shared_controls_ == nullptr) << "the stage tables are another workspace's";
    return controls_;
  }
  const StageControls& controls() const { return shared_controls_ != nullptr ? *shared_controls_ : controls_; }

  // Layer k in [0, N] of J and L: gear g's node i at [g*n + i].
  double* value(int k) { return value_.data() + k * layer(); }
  const double* value(int k) const { return value_.data() + k * layer(); }
  double* level(int k) { return level_.data() + k * layer(); }
  const double* level(int k) const { return level_.data() + k * layer(); }

  const std::vector<double>& node_soc() const { return soc_; }
  DpNodeArrays node_arrays() const { return {soc_.data(), voc_.data(), voc2_.data(), r4_dis_.data(), r4_chg_.data()}; }

  // Per-thread arrays, t < threads().
  double* q(int t) { return q_[t].data(); }
  double* lq(int t) { return lq_[t].data(); }
  double* scratch(int t) { return scratch_[t].data(); }

  // Per thread (level set): one stage's shift minimum and boundary-extended
  // layer, G x n each, of the thread's nodes and ghost nodes.
  double* shifted_value(int t) { return sj_[t].data(); }
  double* shifted_level(int t) { return sl_[t].data(); }
  double* extended_value(int t) { return xj_[t].data(); }
  double* extended_level(int t) { return xl_[t].data(); }
  // Shared (level set): the cubic cells of layer k (G x 2n: gear g's cell c
  // at [2 (g n + c)], a then b; DpCubicRow, dp_grid.h), in one of two slots
  // by the parity of k: stage k-1 reads layer k's while a faster thread
  // writes layer k-1's.
  double* cubic(int k) { return ab_[k & 1].data(); }

  // True after a Prepare() that (re)allocated the value and level tables:
  // their pages are not mapped yet (a fresh process, a larger problem).
  bool tables_fresh() const { return tables_fresh_; }
  // Writes one double per 4 KiB of share t of `threads` of the value and level
  // tables (the values are overwritten later), so that the threads map the
  // pages, and the OS zeroes them, in parallel and up front instead of
  // serially on the backward pass's first writes. Thread-safe for distinct t.
  void TouchTables(int t, int threads);
  // Maps the fresh pages of layers [first, last) of the value and level
  // tables without writing them (Linux >= 5.14: madvise MADV_POPULATE_WRITE;
  // elsewhere, or on failure, nothing: the pass's first writes map them), so
  // that another thread may write those layers at the same time: the late
  // joiner's setup (RunDpBackwardPass). Only for tables of 2 MiB or more
  // (DpBuffer aligns those to 2 MiB); thread-safe.
  void PopulateTables(int first, int last);
  void ClearTablesFresh() { tables_fresh_ = false; }

  // Working memory of the solve: the stage tables, J and L (capacities), the
  // four node arrays the kernel reads besides SOC, and the per-thread q/lq.
  size_t memory_bytes() const;

 private:
  DpGrid grid_;
  int stages_ = 0;
  int gears_ = 0;
  int threads_ = 1;
  bool tables_fresh_ = false;
  bool stage_tables_ready_ = false;
  StageControls controls_;
  const StageControls* shared_controls_ = nullptr;  // not owned; Prepare()
  DpBuffer value_;                               // J: (N+1) x gears x nodes
  DpBuffer level_;                               // L: same
  std::vector<double> soc_, voc_, r_dis_, r_chg_;  // per node
  std::vector<double> voc2_, r4_dis_, r4_chg_;     // per node, for the kernel
  std::vector<std::vector<double>> q_, lq_;        // per thread: gears x nodes
  std::vector<std::vector<double>> scratch_;       // per thread: 4 x nodes
  std::vector<std::vector<double>> sj_, sl_, xj_, xl_;  // per thread: gears x nodes
  std::vector<double> ab_[2];                            // shared: gears x 2 nodes, by parity
  std::vector<double> wear_g_;                           // the wear cost table of grid_ (empty: none)
};

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_DP_DP_WORKSPACE_H_
