// Copyright 2026 The hevsize Authors.
//
// The SOC grid of the DP and the numerics that its passes share
// (engine/dp/dp_solver.h; model spec section 8): the node count and spacing,
// the battery limits in grid units, linear interpolation of a node table, the
// sentinel values of unreachable nodes and the level-set preference between
// two candidates. Internal to the DP's units (workspace, backward pass,
// diagnosis, forward pass); header-only so that the hot loops inline it.
//
// Thread safety: plain values and pure functions.
#ifndef HEVSIZE_ENGINE_DP_DP_GRID_H_
#define HEVSIZE_ENGINE_DP_DP_GRID_H_

#include <algorithm>
#include <cmath>
#include <limits>

namespace hevsize::engine {

inline constexpr double kDpInf = std::numeric_limits<double>::infinity();
// Cost of an unreachable node. Finite, so that linear interpolation next to it
// stays exact at the feasible node (w = 0 gives J_j + 0*(big - J_j) = J_j) and
// never produces NaN; any cost above kDpFeasibleCostLimit is unreachable.
inline constexpr double kDpUnreachableCost = 1e30;
inline constexpr double kDpFeasibleCostLimit = 1e20;
// Level-set value of a node from which no control is feasible at all (a SOC
// deficit larger than any real one; finite so that it interpolates).
inline constexpr double kDpHardInfeasibleLevel = 1.0;
// A SOC this far outside [soc_min, soc_max] still counts as inside.
inline constexpr double kDpSocTolerance = 1e-12;
// The gear before stage 0, 1-based, of a cycle that starts at standstill:
// model spec section 3 fixes the initial gear at 1 (gear_0 = 1; stage 0 is
// driven in gear_1 = gear_0 + shift_0, so in gear 1 or 2). A cycle that starts
// moving (speed_mps[0] > 0, e.g. the EPA Phase 2 cruises at 88.5 km/h, where
// gears 1 and 2 over-speed) starts in the best gear at SOC_0 instead
// (DpInitialGear, dp_diagnosis.h): a case the spec's rule does not cover.
inline constexpr int kDpInitialGear = 1;

// The fixed data of the SOC grid and battery for one solve.
struct DpGrid {
  int nodes = 0;                           // >= 2
  double soc_min = 0, soc_max = 0;         // the window [-]
  double step = 0, inv_step = 0;           // actual spacing (soc_max - soc_min)/(nodes - 1) and its inverse
  double current_max = 0, current_min = 0; // A (min < 0: charging)
  double soc_per_amp = 0;                  // Ts / C_b [1/A]
  // The wear cost of section 13.2 (DpOptions::pack_wear_g_per_kwh > 0 under
  // hevsize-2027; battery_wear.h WearCostTable): the stage cost is then
  // fuel + InterpolateWearCost(wear_g, wear_last, wear_inv_step, I). Null:
  // the fuel alone (the paper's objective). Owned by the DpWorkspace.
  const double* wear_g = nullptr;
  int wear_last = 0;                       // intervals - 1
  double wear_inv_step = 0;                // 1/A
};

// A SOC window of the grid inside the battery's [soc_min, soc_max]: the span
// refinement's (DpOptions::min_span_cells, DpSolver::Solve). Empty (low >=
// high, the default): the battery's window. Outside the window the DP treats
// SOC as it treats SOC outside the battery's limits (infeasible).
struct DpSocWindow {
  double low = 0;
  double high = 0;
  bool empty() const { return !(low < high); }
};

// Nodes of a grid of spacing about `soc_step` over [soc_min, soc_max]:
// round((soc_max - soc_min)/soc_step) + 1, at least 2.
inline int DpNodeCount(double soc_step, double soc_min, double soc_max) {
  return std::max(2, static_cast<int>(std::lround((soc_max - soc_min) / soc_step)) + 1);
}

// SOC of node i: soc_min + i*step, and exactly soc_max at the last node.
inline double DpNodeSoc(const DpGrid& g, int i) { return i + 1 == g.nodes ? g.soc_max : g.soc_min + i * g.step; }

// Interpolates a node table (g.nodes values) at `soc`, linearly between the
// two neighbouring nodes; below soc_min the first value, above soc_max the
// last (inside up to kDpSocTolerance in use). Branch-free; exact at nodes.
inline double DpInterpolate(const double* table, const DpGrid& g, double soc) {
  const double x = std::max((soc - g.soc_min) * g.inv_step, 0.0);
  const int j = std::min(static_cast<int>(x), g.nodes - 2);
  const double w = std::min(x - j, 1.0);
  return table[j] + w * (table[j + 1] - table[j]);
}

// ---- The cubic cost-to-go (DP algorithm version 3; docs/design/dp.md#how-it-is-solved,
// measured in docs/benchmarks/numerical-diffusion.md). Linear interpolation of J at the next SOC, repeated over
// the stages, acts like a diffusion (a semi-Lagrangian advection with linear
// interpolation): each stage's sub-cell SOC steps blur the cost-to-go by
// about w(1-w)h^2 J''/2, and on short cycles whose SOC swings are a cell or
// two this smears the kink where the pack alone suffices for the rest of
// the cycle over several cells: the DP then sees SOC as too cheap, runs the
// battery low and pays with maximum charging at the end (+1.7 % on the
// synthetic stop_and_go at the default grid). The level-set method therefore
// interpolates J with a monotone cubic Hermite polynomial in the interior of
// the feasible set (the level L stays linear):
//   J(x) = J_j + w (J_j+1 - J_j) + w (1 - w) ((1 - w) a_j + w b_j)
// with a_j = s_j - D_j, b_j = D_j - s_j+1, D_j = J_j+1 - J_j and the node
// slopes (per cell) of the monotonized central limiter
//   s_i = minmod(2 (J_i - J_i-1), (J_i+1 - J_i-1)/2, 2 (J_i+1 - J_i)),
// which keep 0 <= s/D <= 2 on monotone data (the interpolant is monotone
// and never leaves the cell's values' range by more than the limiter
// allows; it reduces to linear where J has a local extremum). A cell gets
// a = b = 0 (linear) unless its four nodes j-1 .. j+2 are usable (feasible,
// finite cost): next to the feasible boundary, where the boundary extension
// has made up J, the interpolation stays linear. At a node (w = 0) the value
// is J_j exactly. The backward pass stores (a_j, b_j) of the next layer per
// stage (DpCubicRow); the forward pass computes a cell's pair on the fly
// (DpCubicCell): the same function of the same values, so the same bits.

// minmod(2 dm, (dm + dp)/2, 2 dp): the slope of node i in cost per cell
// (dm, dp: the differences to the left and right). Branch-free.
inline double DpLimitedSlope(double dm, double dp) {
  const double c = 0.5 * (dm + dp);
  const double up = std::min(std::min(2 * dm, c), 2 * dp);    // both > 0
  const double down = std::max(std::max(2 * dm, c), 2 * dp);  // both < 0
  return dm * dp > 0 ? (dm > 0 ? up : down) : 0.0;
}

// A node the cubic may use: feasible with a finite cost (DpUsableNode).
inline bool DpCubicNode(const double* j, const double* l, int i) { return l[i] <= 0 && j[i] < kDpFeasibleCostLimit; }

// (a, b) of cell c (nodes c, c+1) of a row of `nodes` values j, levels l.
inline void DpCubicCell(const double* j, const double* l, int nodes, int c, double* a, double* b) {
  *a = 0;
  *b = 0;
  if (c < 1 || c + 2 >= nodes) return;
  for (int i = c - 1; i <= c + 2; ++i) {
    if (!DpCubicNode(j, l, i)) return;
  }
  const double dm = j[c] - j[c - 1], d = j[c + 1] - j[c], dp = j[c + 2] - j[c + 1];
  *a = DpLimitedSlope(dm, d) - d;
  *b = d - DpLimitedSlope(d, dp);
}

// Writes (a_c, b_c) of cells c in [c0, c1) to ab[2c], ab[2c + 1], the values
// of DpCubicCell bit for bit (the last node's pair, c = nodes - 1, no cell,
// is (0, 0)), from per-node differences, slopes and usable flags computed
// once (branch-free loops). scratch: 3 x nodes doubles.
inline void DpCubicRow(const double* j, const double* l, int nodes, int c0, int c1, double* ab, double* scratch) {
  if (c1 <= c0) return;
  double* d = scratch;               // d[i] = j[i+1] - j[i]
  double* s = scratch + nodes;       // s[i] = slope of node i
  double* u = scratch + 2 * nodes;   // 1: usable node
  const int n0 = std::max(c0 - 1, 0), n1 = std::min(c1 + 2, nodes);  // nodes the cells read
  for (int i = n0; i < n1; ++i) u[i] = DpCubicNode(j, l, i) ? 1.0 : 0.0;
  for (int i = n0; i + 1 < n1; ++i) d[i] = j[i + 1] - j[i];
  for (int i = std::max(n0 + 1, 1); i + 1 < n1; ++i) s[i] = DpLimitedSlope(d[i - 1], d[i]);
  for (int c = c0; c < c1; ++c) {
    const bool inside = c >= 1 && c + 2 < nodes;
    const bool ok = inside && (u[c - 1] + u[c] + u[c + 1] + u[c + 2] == 4.0);
    ab[2 * c] = ok ? s[c] - d[c] : 0.0;
    ab[2 * c + 1] = ok ? d[c] - s[c + 1] : 0.0;
  }
}

// The cubic interpolation of row (j, l) at `soc` (DpInterpolate's cell and
// weight), the kernels' order of operations.
inline double DpInterpolateCubic(const double* j, const double* l, const DpGrid& g, double soc) {
  const double x = std::max((soc - g.soc_min) * g.inv_step, 0.0);
  const int c = std::min(static_cast<int>(x), g.nodes - 2);
  const double w = std::min(x - c, 1.0);
  double a, b;
  DpCubicCell(j, l, g.nodes, c, &a, &b);
  const double om = 1.0 - w;
  return (j[c] + w * (j[c + 1] - j[c])) + (w * om) * (om * a + w * b);
}

// The level-set preference between two options (cost, level): feasible
// (level <= 0) beats infeasible, then lower cost among feasible, lower level
// (then lower cost) among infeasible. True when the first is strictly better.
inline bool DpBetter(double cost, double level, double best_cost, double best_level) {
  const bool f = level <= 0, bf = best_level <= 0;
  if (f != bf) return f;
  if (f) return cost < best_cost;
  return level < best_level || (level == best_level && cost < best_cost);
}

// The level given to an unreachable node next to a feasible node n when no
// feasible point of the cell between them was found: so large that the
// interpolated level of the cell is <= 0 only next to n.
inline constexpr double kDpHardWallFactor = 1e6;

// A node whose value can be extrapolated from: feasible with a finite cost.
inline bool DpUsableNode(const double* j, const double* l, int i) { return l[i] <= 0 && j[i] < kDpFeasibleCostLimit; }

// The boundary extension of the level-set cost-to-go (docs/design/dp.md#how-it-is-solved;
// measured in docs/benchmarks/dp-boundary-bias.md), applied to each gear's row of every layer after the
// shift step. Interpolation in a boundary cell (a node i with L_i > 0 next to
// a feasible node n = i+-1) mixed J_n with a value that is not the cost of
// the row's continuation across the boundary:
//  * soft nodes (L_i > 0, finite J_i: the cost of the least-infeasible
//    continuation) are flat across the boundary, where the true cost rises
//    steeply towards it (only maximum charging reaches the end from there),
//    so a feasible candidate in the cell was underestimated by up to one cell
//    times that slope (~9 g on the baseline pack at the default grid);
//  * unreachable nodes (no valid control: J_i = 1e30, L_i = 1) blended 1e30
//    into every candidate of the cell, so the feasible part of the cell was
//    lost (as with the naive method) and the 1e30 blend propagated as absurd
//    "feasible" costs (small packs at their current limits: +1.4 % on UDDS).
// The node i gets the linear extrapolation ext = 2 J_n - J_n' of the two
// usable nodes n, n' beyond it (the steeper side when both exist): a soft
// node max(J_i, ext); an unreachable one max(ext, 0) and the level
//   L_i = |L_n| (1 - t)/t
// that puts the interpolated boundary at t, the feasible part of the cell
// from n towards i that `feasible_fraction(i, n)` returns (a bisection in the
// backward pass; t = 0: none, a wall of kDpHardWallFactor |L_n|).
// Reads the row (j, l) and writes the extended row's nodes [i0, i1) to
// (j_out, l_out) (the same values where nothing changes), so that threads can
// run it on disjoint blocks of one row concurrently and copy back after a
// barrier. Naive boundary: not used.
template <class FeasibleFraction>
void DpExtendCostAcrossBoundary(const double* j, const double* l, int nodes, int i0, int i1,
                                FeasibleFraction&& feasible_fraction, double* j_out, double* l_out) {
  for (int i = i0; i < i1; ++i) {
    j_out[i] = j[i];
    l_out[i] = l[i];
    if (!(l[i] > 0)) continue;
    double ext = -kDpInf;
    int n = -1;  // the usable neighbour
    if (i + 2 < nodes && DpUsableNode(j, l, i + 1) && DpUsableNode(j, l, i + 2)) {
      ext = 2 * j[i + 1] - j[i + 2];
      n = i + 1;
    }
    if (i >= 2 && DpUsableNode(j, l, i - 1) && DpUsableNode(j, l, i - 2)) {
      const double e = 2 * j[i - 1] - j[i - 2];
      if (n < 0 || e > ext) n = i - 1;
      ext = std::max(ext, e);
    }
    if (n < 0) continue;
    if (j[i] < kDpFeasibleCostLimit) {  // soft: least-infeasible continuation
      if (ext > j[i]) j_out[i] = ext;
      continue;
    }
    // Unreachable: a finite cost, and the level that puts the interpolated
    // boundary where the feasible part of the cell ends.
    const double t = feasible_fraction(i, n);  // feasible part of the cell, from n towards i, in [0, 1)
    j_out[i] = std::max(ext, 0.0);             // a cost-to-go is never negative
    l_out[i] = t > 0 && l[n] < 0 ? std::max(-l[n] * (1 - t) / t, 1e-12)
                                 : kDpHardInfeasibleLevel + kDpHardWallFactor * -l[n];
  }
}

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_DP_DP_GRID_H_
