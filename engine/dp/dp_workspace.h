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

#include "engine/cycle/drive_cycle.h"
#include "engine/dp/dp_grid.h"
#include "engine/dp/dp_options.h"
#include "engine/dp/stage_controls.h"
#include "engine/powertrain/powertrain.h"

namespace hevsize::engine {

// A double array that grows but is never shrunk or zero-filled. Large
// arrays (>= 2 MiB) are aligned to 2 MiB and, on Linux, advised for
// transparent huge pages (madvise MADV_HUGEPAGE): the value and level tables
// of a C-WTVC solve (45 MB) then take ~20 page faults on first touch instead
// of ~11000, which is most of a fresh process's setup.
class DpBuffer {
 public:
  // Capacity >= n afterwards; reallocates (contents lost) only when n grows.
  void Resize(size_t n);
  double* data() { return data_.get(); }
  const double* data() const { return data_.get(); }
  double& operator[](size_t i) { return data_.get()[i]; }
  double operator[](size_t i) const { return data_.get()[i]; }
  size_t capacity() const { return capacity_; }

 private:
  struct Free {
    Free() : alignment(alignof(double)) {}
    explicit Free(size_t a) : alignment(a) {}
    size_t alignment;
    void operator()(double* p) const;
  };
  std::unique_ptr<double[], Free> data_;
  size_t capacity_ = 0;
};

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
  static DpGrid MakeGrid(const Powertrain& pt, const DpOptions& options);

  // Sizes everything for `pt` on `cycle` with `options` (valid), computes the
  // grid and fills the node arrays; resizes the stage tables (not filled).
  // threads() = min(options.threads, nodes).
  void Prepare(const Powertrain& pt, const DriveCycle& cycle, const DpOptions& options);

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

  StageControls& controls() { return controls_; }
  const StageControls& controls() const { return controls_; }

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

  // True after a Prepare() that (re)allocated the value and level tables:
  // their pages are not mapped yet (a fresh process, a larger problem).
  bool tables_fresh() const { return tables_fresh_; }
  // Writes one double per 4 KiB of share t of `threads` of the value and level
  // tables (the values are overwritten later), so that the threads map the
  // pages, and the OS zeroes them, in parallel and up front instead of
  // serially on the backward pass's first writes. Thread-safe for distinct t.
  void TouchTables(int t, int threads);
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
  StageControls controls_;
  DpBuffer value_;                               // J: (N+1) x gears x nodes
  DpBuffer level_;                               // L: same
  std::vector<double> soc_, voc_, r_dis_, r_chg_;  // per node
  std::vector<double> voc2_, r4_dis_, r4_chg_;     // per node, for the kernel
  std::vector<std::vector<double>> q_, lq_;        // per thread: gears x nodes
  std::vector<std::vector<double>> scratch_;       // per thread: 4 x nodes
};

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_DP_DP_WORKSPACE_H_
