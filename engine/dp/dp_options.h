// Copyright 2026 The hevsize Authors.
//
// Options of the dynamic-programming solver (engine/dp/dp_solver.h). Plain
// data with documented defaults; ValidateDpOptions() is the one check; the
// fields are enumerated once, by VisitFields(). The
// defaults are the grid at which the fuel on C-WTVC is within 0.5 % of the
// grid-converged value for the baseline and the paper's optimum
// (docs/benchmarks/dp-convergence.md; `hevsize-engine convergence` reproduces
// the table).
#ifndef HEVSIZE_ENGINE_DP_DP_OPTIONS_H_
#define HEVSIZE_ENGINE_DP_DP_OPTIONS_H_

#include <string_view>
#include <type_traits>

#include "engine/common/status.h"

namespace hevsize::engine {

// How the cost-to-go is treated next to the infeasible region of SOC.
enum class DpBoundaryMethod {
  // Level-set method (Miretti et al., DynaProg, SoftwareX 2021): besides the
  // cost-to-go J, each node stores L = the smallest reachable violation of the
  // terminal constraint (SOC_0 - SOC_N, in SOC units; <= 0 is feasible). L is
  // continuous in SOC and is interpolated like J; a candidate is feasible when
  // its interpolated L <= 0. Nodes just outside the feasible set keep the
  // finite cost of their least-infeasible continuation, so interpolation near
  // the boundary stays accurate and the feasible set does not shrink.
  kLevelSet,
  // Infinite cost at infeasible nodes, interpolated as is: the classic
  // treatment that loses about one grid cell of feasible SOC per stage near
  // the boundary. Kept to measure that bias (docs/benchmarks/dp-boundary-bias.md).
  kNaive,
};

struct DpOptions {
  // SOC grid spacing over [soc_min, soc_max] = [0.4, 0.8]. The grid has
  // round((soc_max - soc_min)/soc_step) + 1 nodes, equally spaced (the
  // actual step is the window divided by the number of intervals).
  // Range (0, 0.1]. Default 0.0025 (161 nodes).
  double soc_step = 0.0025;

  // Motor-torque grid points per stage and gear between the feasible bounds
  // (max regeneration/charging ... max assist or pure electric), plus the
  // engine-only point T_m = 0 when it lies inside. Range [2, 1001].
  int torque_controls = 11;

  // Shift penalty beta [g of fuel per gear change], eq. 4.1. Range [0, 1000].
  double shift_penalty_g = 0.5;

  // Threads that share each stage's work (SOC blocks). The result is
  // bit-identical for any value. Range [1, 256].
  int threads = 1;

  DpBoundaryMethod boundary = DpBoundaryMethod::kLevelSet;

  // Whether Solve() also estimates the grid error of the fuel
  // (DpResult::grid_error_estimate_g) by a second solve on a grid of twice
  // soc_step (half the nodes: about +50 % CPU time; with threads = 2 it runs
  // concurrently, dp_solver.h). The fuel itself is bit-identical either way. Off by default (benchmarks, studies); on in
  // `hevsize-engine evaluate` (its --error-estimate flag). Range: false/true.
  bool error_estimate = false;

  // The span refinement (docs/design/dp.md#span-refinement). When the optimal trajectory at soc_step moves the SOC over
  // fewer than min_span_cells cells (max_k SOC_k - min_k SOC_k <
  // min_span_cells * soc_step: a trip whose SOC swings are a cell or two,
  // where the cost-to-go's interpolation error is a large share of the fuel),
  // Solve() solves again on a finer grid in a window around that trajectory:
  // step = clamp(span / (2 min_span_cells), soc_step / 32, soc_step / 2),
  // window = [min - m, max + m] within [soc_min, soc_max], m = span +
  // 2 soc_step, with SOC_0 on a node; the refined grid never has more nodes
  // than the first (a wider window coarsens the step), so memory and time
  // per stage stay the first solve's. A window edge that the refined
  // trajectory comes within soc_step of (and that is not the battery's limit)
  // doubles m (at most twice); if it is still touched, or the refined solve is
  // not optimal, or the first grid has fewer than 21 nodes, the result is the
  // solve at soc_step. 0 turns the refinement off (the fixed grid of soc_step, as
  // `hevsize-engine convergence` uses). Range [0, 1000]. Default 16
  // (docs/benchmarks/span-refinement.md: 6, 10 and 16 measured; more cells, more accuracy, more
  // refined solves).
  int min_span_cells = 16;

  // The wear price of model spec section 13.2 [g of fuel per kWh of pack per
  // pack life]: with it > 0 (profile hevsize-2027 only) the DP minimizes
  // sum_k fuel_k + w * dd_k + beta*|shift_k|, w = pack_wear_g_per_kwh * E_pack,
  // dd_k the stage's battery damage (battery_wear.h). The TCO study sets it to
  // PackWearWeightGPerKwh (cost_model.h; 529 272 g/kWh with the defaults), so
  // the controller trades fuel against pack life as a fleet owner pays for
  // both; 0 (the default) is the paper's fuel objective. Not in the
  // evaluation key when 0 (keys of the fuel objective are unchanged).
  // Range [0, 1e8].
  double pack_wear_g_per_kwh = 0;
};

// The version of the DP algorithm: bumped when the same options give a
// different result (the server's model fingerprint includes it, so cached
// rows of an older DP are not reused). 2: the boundary extension
// (DpExtendCostAcrossBoundary, dp_grid.h). 3: the monotone cubic cost-to-go
// (DpInterpolateCubic, dp_grid.h).
inline constexpr int kDpAlgorithmVersion = 3;

// The valid range of one DpOptions field, lo (<, or <=) value <= hi, as
// ValidateDpOptions checks it.
struct DpOptionRange {
  double lo = 0;
  double hi = 0;
  bool lo_open = false;        // lo < value; else lo <= value
  bool affects_result = true;  // false: results are bit-identical for any value (threads)
  bool keyed_at_zero = true;   // false: the fingerprint omits the field when it is 0
};

// Calls v(name, field, range) for every field of `o` in declaration order:
// name converts to std::string_view ("soc_step", ...), field is a reference
// (double, int, DpBoundaryMethod or bool; const when `o` is). The boundary's range
// is "one of the enumerators" (lo/hi unused). ValidateDpOptions and the
// server's model fingerprint run over it; tests/engine/dp/dp_options_test.cc
// guards the field count.
template <class Self, class V>
  requires std::is_same_v<std::remove_const_t<Self>, DpOptions>
void VisitFields(Self& o, V&& v) {
  v("soc_step", o.soc_step, DpOptionRange{.lo = 0, .hi = 0.1, .lo_open = true});
  v("torque_controls", o.torque_controls, DpOptionRange{.lo = 2, .hi = 1001});
  v("shift_penalty_g", o.shift_penalty_g, DpOptionRange{.lo = 0, .hi = 1000});
  v("threads", o.threads, DpOptionRange{.lo = 1, .hi = 256, .affects_result = false});
  v("boundary", o.boundary, DpOptionRange{});
  v("error_estimate", o.error_estimate, DpOptionRange{.lo = 0, .hi = 1});
  v("min_span_cells", o.min_span_cells, DpOptionRange{.lo = 0, .hi = 1000});
  v("pack_wear_g_per_kwh", o.pack_wear_g_per_kwh, DpOptionRange{.lo = 0, .hi = 1e8, .keyed_at_zero = false});
}

// OK, or INVALID_ARGUMENT naming the field and its constraint, e.g.
// "DpOptions::soc_step = 0 violates 0 < soc_step <= 0.1". `field_prefix`
// names the fields instead of "DpOptions::" (ValidateStudySpec: "spec.dp.").
Status ValidateDpOptions(const DpOptions& options, std::string_view field_prefix = "DpOptions::");

const char* DpBoundaryMethodName(DpBoundaryMethod m);  // "level-set", "naive"

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_DP_DP_OPTIONS_H_
