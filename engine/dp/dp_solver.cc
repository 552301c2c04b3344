// Copyright 2026 The hevsize Authors.
#include "engine/dp/dp_solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <memory>
#include <utility>
#include <vector>

#include "engine/common/format.h"
#include "engine/cycle/drive_cycle.h"
#include "engine/dp/dp_backward_pass.h"
#include "engine/dp/dp_diagnosis.h"
#include "engine/dp/dp_forward_pass.h"
#include "engine/dp/dp_grid.h"
#include "engine/dp/dp_workspace.h"

namespace hevsize::engine {

bool DpStartsMoving(const DriveCycle& cycle) { return !cycle.speed_mps.empty() && cycle.speed_mps[0] > 0; }

namespace {

double Seconds(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// The Richardson term of the grid error estimate (DpResult::
// grid_error_estimate_g): the coarse solve's fuel and |fuel_2h - fuel_h|,
// when that solve is optimal (else the gap alone stays).
void AddCoarseSolve(const DpResult& coarse, DpResult* r) {
  if (coarse.termination != DpTermination::kOptimal) return;
  r->coarse_fuel_g = coarse.fuel_g;
  r->grid_error_estimate_g += std::abs(coarse.fuel_g - r->fuel_g);
}

}  // namespace

DpSolver::DpSolver(const DpOptions& options) : options_(options), ws_(std::make_unique<DpWorkspace>()) {
  const Status s = ValidateDpOptions(options);
  HEVSIZE_CHECK(s.ok()) << s.ToString();
}

DpSolver::~DpSolver() = default;

void DpSolver::Reserve(int stages, int gears) {
  const BatteryParameters b;
  ws_->Reserve(stages, gears, DpNodeCount(options_.soc_step, b.soc_min, b.soc_max));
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
  const bool estimate = options_.error_estimate && 2 * options_.soc_step <= 0.1;
  DpOptions c = CoarseOptions();  // the error estimate's solve at twice the step
  DpResult r, coarse;
  if (estimate && options_.threads == 2) {
    // Two threads: the second solves the coarse grid on its own (its own
    // workspace; the stage tables are this solve's, which the second thread
    // has built in its setup before *before_joining runs: they do not
    // depend on the SOC grid), then joins this solve's backward pass for the
    // remaining stages (RunDpBackwardPass's late joiner): no barrier while
    // they work apart, and the same bits as one after the other.
    if (coarse_ == nullptr) coarse_ = std::make_unique<DpSolver>(c);
    const std::function<void()> solve_coarse = [&] {
      const auto t1 = std::chrono::steady_clock::now();
      coarse = coarse_->SolveOnce(c, pt, cycle, cancel, /*keep_stage_tables=*/false, nullptr,
                                  &std::as_const(*ws_).controls());
      r.estimate_s = Seconds(t1, std::chrono::steady_clock::now());
    };
    DpResult main = SolveOnce(options_, pt, cycle, cancel, /*keep_stage_tables=*/false, &solve_coarse);
    main.estimate_s = r.estimate_s;
    r = std::move(main);
  } else {
    r = SolveOnce(options_, pt, cycle, cancel, /*keep_stage_tables=*/false, nullptr);
    if (estimate && r.termination == DpTermination::kOptimal) {
      // One thread, or more than two: after this solve, in the same
      // workspace once its forward pass is done with the tables: the stage
      // tables are the same (they do not depend on the SOC grid) and the
      // value and level tables are already mapped (no fresh pages).
      const auto t1 = std::chrono::steady_clock::now();
      coarse = SolveOnce(c, pt, cycle, cancel, /*keep_stage_tables=*/true, nullptr);
      r.estimate_s = Seconds(t1, std::chrono::steady_clock::now());
    }
  }
  if (estimate && r.termination == DpTermination::kOptimal) AddCoarseSolve(coarse, &r);
  if (options_.min_span_cells > 0 && r.termination == DpTermination::kOptimal) {
    r = RefineSpan(std::move(r), pt, cycle, cancel);
  }
  r.wall_s = Seconds(t0, std::chrono::steady_clock::now());
  return r;
}

DpOptions DpSolver::CoarseOptions() const {
  DpOptions c = options_;
  c.soc_step = 2 * options_.soc_step;
  c.error_estimate = false;
  c.min_span_cells = 0;
  if (options_.threads == 2) c.threads = 1;  // the 2-thread estimate's own solver runs on one
  return c;
}

DpResult DpSolver::RefineSpan(DpResult r, const Powertrain& pt, const DriveCycle& cycle,
                              const CancellationToken* cancel) {
  const std::vector<double>& soc = r.trajectory.soc;
  const auto [lowest, highest] = std::minmax_element(soc.begin(), soc.end());
  const double span = *highest - *lowest;
  const double h = r.soc_step;
  const int cells = options_.min_span_cells;
  // A grid of fewer than 21 nodes (soc_step > 0.02) is left alone: too few
  // nodes to narrow.
  if (span >= cells * h || r.soc_nodes < 21) return r;
  // The refined step: the span over 2 * min_span_cells cells, at least 2x and
  // at most 32x finer than soc_step (a span of ~0, e.g. an idling cycle,
  // still gets a bounded grid).
  const double fine_step = std::clamp(span / (2.0 * cells), h / 32, h / 2);
  const BatteryParameters& bp = pt.params().battery;
  const double soc0 = bp.soc_initial;
  double margin = span + 2 * h;
  for (int attempt = 0; attempt < 3; ++attempt, margin *= 2) {
    // The window's reach below and above SOC_0, within the battery's.
    const double down = std::min(soc0 - (*lowest - margin), soc0 - bp.soc_min);
    const double up = std::min(*highest + margin - soc0, bp.soc_max - soc0);
    // No more nodes than the first grid (the workspace, the memory a server
    // priced and the time stay the first solve's): a wide window coarsens
    // the step instead (4 nodes of slack for the rounding below).
    const double step = std::max(fine_step, (down + up) / (r.soc_nodes - 5));
    // Nodes below / above SOC_0 (even, so that the error estimate's grid at
    // twice the step has SOC_0 on a node too).
    const auto nodes_to = [&](double distance, double room) {
      const int fit = static_cast<int>(std::floor(room / step + 1e-9)) / 2 * 2;
      const int want = static_cast<int>(std::ceil(distance / step / 2)) * 2;
      return std::max(2, std::min(want, fit));
    };
    const int below = nodes_to(down, soc0 - bp.soc_min);
    const int above = nodes_to(up, bp.soc_max - soc0);
    const DpSocWindow window{soc0 - below * step, soc0 + above * step};
    DpOptions o = options_;
    o.soc_step = step;
    o.error_estimate = false;
    o.min_span_cells = 0;
    DpResult f = SolveOnce(o, pt, cycle, cancel, /*keep_stage_tables=*/true, nullptr, nullptr, window);
    if (f.termination == DpTermination::kCancelled) return f;
    if (f.termination != DpTermination::kOptimal) return r;
    // The window must not have bound the trajectory: an edge (other than the
    // battery's limit) within one cell of soc_step of it widens the window.
    const auto [f_low, f_high] = std::minmax_element(f.trajectory.soc.begin(), f.trajectory.soc.end());
    const bool low_bound = window.low > bp.soc_min + step && *f_low < window.low + h;
    const bool high_bound = window.high < bp.soc_max - step && *f_high > window.high - h;
    if (low_bound || high_bound) continue;
    if (options_.error_estimate && 2 * step <= 0.1) {
      DpOptions c = o;
      c.soc_step = 2 * step;
      const DpResult coarse = SolveOnce(c, pt, cycle, cancel, /*keep_stage_tables=*/true, nullptr, nullptr, window);
      if (coarse.termination == DpTermination::kCancelled) return coarse;
      f.estimate_s = coarse.wall_s;
      AddCoarseSolve(coarse, &f);
    }
    f.span_refined = true;
    f.unrefined_fuel_g = r.fuel_g;
    f.evaluations += r.evaluations;
    f.setup_s += r.setup_s;
    f.backward_s += r.backward_s;
    f.forward_s += r.forward_s;
    f.estimate_s += r.estimate_s;
    f.threads = r.threads;
    f.memory_bytes = std::max(f.memory_bytes, r.memory_bytes);
    return f;
  }
  return r;
}

DpResult DpSolver::SolveOnce(const DpOptions& o, const Powertrain& pt, const DriveCycle& cycle,
                             const CancellationToken* cancel, bool keep_stage_tables,
                             const std::function<void()>* before_joining,
                             const StageControls* shared_stage_tables, const DpSocWindow& window) {
  const auto t0 = std::chrono::steady_clock::now();
  HEVSIZE_CHECK(std::abs(cycle.time_step_s - pt.params().time_step_s) <= 1e-9 * pt.params().time_step_s)
      << "cycle step " << cycle.time_step_s << " != model Ts";
  HEVSIZE_CHECK(cycle.num_stages() >= 1);
  const bool level_set = o.boundary == DpBoundaryMethod::kLevelSet;
  const double soc0 = pt.params().battery.soc_initial;
  DpWorkspace& ws = *ws_;

  DpResult r;
  r.stages = cycle.num_stages();
  r.gears = pt.num_gears();
  r.torque_controls = o.torque_controls;
  r.threads = o.threads;
  ws.Prepare(pt, cycle, o, keep_stage_tables, shared_stage_tables, window);
  r.soc_nodes = ws.nodes();
  r.soc_step = ws.grid().step;
  r.soc_window_low = ws.grid().soc_min;
  r.soc_window_high = ws.grid().soc_max;
  r.memory_bytes = ws.memory_bytes();

  const auto t1 = std::chrono::steady_clock::now();
  const DpBackwardPassResult backward = RunDpBackwardPass(pt, cycle, o, ws, cancel, before_joining);
  const auto t2 = std::chrono::steady_clock::now();
  r.setup_s = Seconds(t0, t1) + backward.setup_s;  // workspace, stage tables, terminal layer
  r.backward_s = Seconds(t1, t2) - backward.setup_s;
  r.evaluations = backward.evaluations;
  r.distance_km = ComputeCycleStats(cycle).distance_m / 1000.0;
  if (backward.cancelled) {
    r.termination = DpTermination::kCancelled;
    r.message = "cancelled during the backward pass";
    r.wall_s = Seconds(t0, std::chrono::steady_clock::now());
    return r;
  }

  // Gear 1 from standstill (model spec section 3); a cycle that starts
  // moving starts in the best gear at SOC_0 (dp_diagnosis.h).
  const int initial_gear = DpInitialGear(ws, level_set, soc0, cycle);
  if (!DpStartIsFeasibleInGear(ws, level_set, soc0, initial_gear)) {
    const DpInfeasibility why = DiagnoseDpInfeasibility(ws, level_set, soc0, cycle);
    r.termination = DpTermination::kInfeasible;
    r.infeasible_stage = why.stage;
    r.feasible_soc_low = why.soc_low;
    r.feasible_soc_high = why.soc_high;
    r.message = why.message;
    r.wall_s = Seconds(t0, std::chrono::steady_clock::now());
    return r;
  }

  r.initial_gear = initial_gear;
  if (!RunDpForwardPass(pt, cycle, o, ws, initial_gear, &r)) {
    r.wall_s = Seconds(t0, std::chrono::steady_clock::now());
    return r;
  }
  r.objective_g = r.fuel_g + o.shift_penalty_g * r.shifts + r.wear_cost_g;
  // The a-posteriori part of the grid error estimate (dp_solver.h), with the
  // cost-to-go interpolated as the passes do.
  r.grid_error_estimate_g = std::abs(DpStartCost(ws, level_set, soc0, initial_gear) - r.objective_g);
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
  // The sample rules only: the plausibility rules are for user input
  // (docs/reference/drive-cycle-csv.md#validity-rules), checked where a cycle
  // enters; the DP computes on any cycle it can.
  HEVSIZE_RETURN_IF_ERROR(ValidateCycleSamples(cycle));
  if (std::abs(cycle.time_step_s - pt.params().time_step_s) > 1e-9 * pt.params().time_step_s) {
    return InvalidArgumentError(cycle.name + ": time step " + ShortestDouble(cycle.time_step_s) +
                                " s differs from the model's Ts = " + ShortestDouble(pt.params().time_step_s) + " s");
  }
  DpSolver solver(options);
  return solver.Solve(pt, cycle, cancel);
}

}  // namespace hevsize::engine
