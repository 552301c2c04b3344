// Copyright 2026 The hevsize Authors.
//
// The DP's backward pass (engine/dp/dp_solver.h; paper eq. 4.2, model spec
// section 8): from the terminal layer
//   J_N = 0,  L_N = SOC_0 - SOC      (level set; naive: J_N = 0 or unreachable, L_N = -1 or +1)
// down to stage 0, each layer k of the workspace's value J and level L tables
// gets, for every gear g and SOC node i,
//   q(g, i) = min over the stage's controls of  fuel + J_k+1(g, SOC')   (level-set rule)
//   J_k(g, i) = min over h in {g-1, g, g+1} of  q(h, i) + beta*|h - g|
// with SOC' the battery step of eq. 2.6 and J_k+1, L_k+1 interpolated at
// SOC'. The level-set rule (DpBoundaryMethod): a candidate with interpolated
// L <= 0 of least cost, else the one of least L; the node's L is the least L
// of all its candidates. Level set only, each layer's rows then get the
// boundary extension (DpExtendCostAcrossBoundary, dp_grid.h): the
// infeasible node next to the feasible set gets an extrapolated cost (and,
// when unreachable, the level that places the boundary where a bisection of
// the cell with DpBestControl finds it), instead of a flat or 1e30 value.
//
// Threads: options.threads (at most one per node) share each stage by SOC
// blocks and build the stage tables (StageControls) for their share of the
// stages first; a barrier (SpinBarrier, dp_threads.h: spins, then sleeps)
// separates the stages. Every node value is
// computed by one thread in a fixed order, so the tables are bit-identical for
// any thread count. The cancellation token is polled once per stage.
//
// Thread safety: uses the workspace exclusively; runs its own threads.
#ifndef HEVSIZE_ENGINE_DP_DP_BACKWARD_PASS_H_
#define HEVSIZE_ENGINE_DP_DP_BACKWARD_PASS_H_

#include <cstdint>
#include <functional>

#include "engine/common/cancellation.h"
#include "engine/cycle/drive_cycle.h"
#include "engine/dp/dp_grid.h"
#include "engine/dp/dp_options.h"
#include "engine/dp/dp_workspace.h"
#include "engine/powertrain/powertrain.h"

namespace hevsize::engine {

struct DpBackwardPassResult {
  bool cancelled = false;        // the token fired; layers below the stop are not filled
  std::int64_t evaluations = 0;  // state-control evaluations: sum of controls over stages and gears, x nodes
  // Wall time before thread 0's first stage: fresh pages, stage tables and
  // terminal layer (all threads); with a late joiner, thread 0's wait for the
  // top chunk and the terminal layer (the rest of the setup is thread 1's).
  double setup_s = 0;
  // With a late joiner: the stage from which both threads shared the nodes
  // (-2: thread 0 finished alone); else the stage count.
  int joined_at_stage = 0;
};

// Fills the stage tables and layers N .. 0 of `ws`, which Prepare() sized for
// `pt`, `cycle` and `options`. `cancel` may be null.
//
// before_joining (optional; only with ws.threads() == 2): a late joiner.
// Thread 1 does the setup (fresh pages, stage tables) chunk by chunk ahead of
// thread 0, which starts the stages as soon as the top ones are ready; then
// thread 1 runs *before_joining (the error estimate's coarse solve,
// DpSolver::Solve), while thread 0 alone does the stages; from
// the first stage that thread 0 starts after thread 1 is back, both share
// each stage as usual (one barrier per stage); before that none is needed.
// The tables are the same bits as without it (every node value is a pure
// function of the layer after it, whoever computes it). Returns after both
// are done (also *before_joining).
DpBackwardPassResult RunDpBackwardPass(const Powertrain& pt, const DriveCycle& cycle, const DpOptions& options,
                                       DpWorkspace& ws, const CancellationToken* cancel,
                                       const std::function<void()>* before_joining = nullptr);

// The backward kernel (DpActiveKernel()): the best control of one gear for every node i in
// [i0, i1) at once (controls in the outer loop, nodes in the inner one,
// branch-free), by exactly the rule and in the order of DpBestControl
// (dp_forward_pass.h), so that both give identical node values.
//   fuel, power    the gear's num_controls >= 1 controls (g per stage, W)
//   j_next, l_next the gear's layer k+1 of J and L (grid.nodes values each)
//   ab_next        level set: the cubic cells of that row (2 x grid.nodes,
//                  DpCubicRow in dp_grid.h: J is interpolated by
//                  DpInterpolateCubic); naive: unused (may be null), linear
//   q_out, l_out   node value and level, written at [i0, i1)
//   scratch        4 x grid.nodes doubles of working memory
// Unreachable nodes get kDpUnreachableCost and kDpHardInfeasibleLevel (level
// set) or 1 (naive).
// The implementations of the backward kernel. kScalar is portable (the
// reference); kAvx2 (x86-64 CPUs with AVX2, chosen at run time) runs 4 nodes
// per instruction. Both give bit-identical results on every CPU: the AVX2
// kernel performs per node and control the scalar kernel's IEEE operations in
// the same order and is compiled without FMA (no contraction), so results and
// cache keys do not depend on the machine's ISA.
enum class DpKernel { kScalar, kAvx2 };
const char* DpKernelName(DpKernel kernel);  // "scalar", "avx2"
// True when `kernel` can run on this CPU (kScalar always).
bool DpKernelAvailable(DpKernel kernel);
// The kernel that RunDpBackwardPass and DpBestControlBlock use: kAvx2 when
// available, unless the environment variable HEVSIZE_DP_KERNEL=scalar (read
// once per process) selects the portable one. Thread-safe.
DpKernel DpActiveKernel();

void DpBestControlBlock(bool level_set, const double* fuel, const double* power, int num_controls,
                        const double* j_next, const double* l_next, const double* ab_next, const DpGrid& grid,
                        const DpNodeArrays& nodes, int i0, int i1, double* q_out, double* l_out, double* scratch);
// DpBestControlBlock with a given kernel, which must be available (a bug
// otherwise). The AVX2 kernel does not use `scratch` and falls back to the
// scalar one for blocks of fewer than 4 nodes.
void DpBestControlBlockWith(DpKernel kernel, bool level_set, const double* fuel, const double* power,
                            int num_controls, const double* j_next, const double* l_next, const double* ab_next,
                            const DpGrid& grid, const DpNodeArrays& nodes, int i0, int i1, double* q_out,
                            double* l_out, double* scratch);

// DpCubicRow (dp_grid.h) with a given kernel (available; a bug otherwise):
// the backward pass computes each layer's cubic cells with the active one.
// Bit-identical results for either kernel. scratch: 3 x nodes doubles.
void DpCubicRowWith(DpKernel kernel, const double* j, const double* l, int nodes, int c0, int c1, double* ab,
                    double* scratch);

// The shift step of one stage for nodes [i0, i1) with a given kernel: for
// gear g, the best by DpBetter of staying (q, lq of g), then g-1, then g+1
// with cost + beta, and (level set) the least level of the three, into jk
// and lk (gears x n_nodes each). Bit-identical results for either kernel.
void DpShiftBlockWith(DpKernel kernel, bool level_set, const double* q, const double* lq, int n_gears, int n_nodes,
                      double beta, int i0, int i1, double* jk, double* lk);

// The kernels above are implemented in dp_kernels.cc; the pass in
// dp_backward_pass.cc.

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_DP_DP_BACKWARD_PASS_H_
