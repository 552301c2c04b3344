// Copyright 2026 The hevsize Authors.
//
// Dynamic programming for the energy management of one design on one drive
// cycle (paper section 4, eqs. 4.1-4.2; model spec section 8): the
// fuel-optimal gear-shift sequence and engine/motor torque split.
//
//   states    x_k = (SOC_k on a grid, gear_k in 1..9)
//   controls  u_k = (shift_k in {-1, 0, +1}, motor torque T_m on the stage's grid)
//   cost      J = sum_k [ mdot_f,k*Ts + beta*|shift_k| ],  SOC_N >= SOC_0,
//             0.4 <= SOC_k <= 0.8, every limit of sections 3-6
//
// Backward pass with split evaluation: everything that does not depend on SOC
// (engine speed, torque bounds, fuel, battery power of every gear and control)
// is computed once per stage (StageControls); over the SOC grid only the
// battery step (eq. 2.6) and the interpolation of the cost-to-go run. The
// shift is a 3-way minimum over neighbouring gears after the split minimum.
// The infeasible region is handled by the level-set method (DpOptions), whose
// cost-to-go is interpolated with a monotone cubic Hermite polynomial inside
// the feasible set and linearly next to its boundary (DpInterpolateCubic,
// dp_grid.h: repeated linear interpolation diffuses J on short cycles whose
// SOC swings are a cell or two; docs/design/dp.md#how-it-is-solved).
// The forward pass starts at (SOC_0, initial gear), re-optimizes at the actual SOC
// with the interpolated cost-to-go (no snapping to nodes) and records the
// trajectory; the reported fuel is that trajectory's fuel.
//
// Short SOC spans: when the optimal trajectory moves the SOC over fewer than
// DpOptions::min_span_cells cells, Solve() solves again on a finer grid in a
// window around it (RefineSpan; docs/design/dp.md#span-refinement): a stop-and-go trip whose SOC swings are a cell or two is then
// resolved like a cycle that sweeps twenty.
//
// Initial gear: 1 for a cycle that starts at standstill (model spec section
// 3: "The initial gear is 1"; kDpInitialGear, dp_grid.h), so stage 0 is driven
// in gear 1 or 2. A cycle that starts moving (e.g. epa_ph2_55mph_grade at
// 88.5 km/h, where only gear 9 turns below the baseline motor's 2400 rpm)
// starts in the gear of layer 0 that is best at SOC_0 (DpInitialGear,
// dp_diagnosis.h; DpResult::initial_gear): the spec's rule would make every
// design infeasible there, a case it does not cover
// (docs/design/dp.md#initial-gear). When no start is feasible, the message
// names why (dp_diagnosis.h).
//
// Usage:
//   DpSolver solver(DpOptions{});               // options must be valid
//   DpResult r = solver.Solve(powertrain, cycle);
//   if (r.termination == DpTermination::kOptimal) use(r.fuel_g, r.trajectory);
//   else log(r.message);                         // infeasible / cancelled: a value
//
// Memory: the working memory (value and level-set tables, (N+1) x gears x
// SOC nodes doubles each, plus the stage control tables) is sized once from
// the dimensions and reused by later Solve() calls with dimensions that fit;
// nothing is allocated inside the stage loops.
//
// Units: Solve() is a short orchestration of engine/dp/dp_workspace.h (the
// working memory and SOC grid), dp_backward_pass.h, dp_diagnosis.h (the
// infeasible start) and dp_forward_pass.h, which share dp_grid.h.
//
// Thread safety: a DpSolver is not thread-safe (it owns its workspace); use
// one per thread. Solve() itself runs options.threads threads, and its result
// is bit-identical for any thread count. With DpOptions::error_estimate the
// second solve (twice the step) runs after the first in the same workspace
// (1 or >= 3 threads), or, with 2 threads, concurrently on the second thread
// in a workspace of its own, which then joins the first solve's backward
// pass for its remaining stages (RunDpBackwardPass's late joiner).
#ifndef HEVSIZE_ENGINE_DP_DP_SOLVER_H_
#define HEVSIZE_ENGINE_DP_DP_SOLVER_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "engine/common/cancellation.h"
#include "engine/cycle/drive_cycle.h"
#include "engine/dp/dp_grid.h"
#include "engine/dp/dp_options.h"
#include "engine/dp/stage_controls.h"
#include "engine/powertrain/powertrain.h"

namespace hevsize::engine {

class DpWorkspace;  // engine/dp/dp_workspace.h

enum class DpTermination {
  kOptimal,     // A feasible optimal trajectory was found.
  kInfeasible,  // No control sequence satisfies the constraints; see message.
  kCancelled,   // The cancellation token fired.
};
const char* DpTerminationName(DpTermination t);  // "OPTIMAL", "INFEASIBLE", "CANCELLED"

// Per-stage trajectory of the forward pass, k = 0 .. N-1 (soc has N+1 entries).
struct DpTrajectory {
  std::vector<double> time_s;             // t_k
  std::vector<double> speed_mps;          // mean speed of the stage
  std::vector<int> gear;                  // gear driven in stage k (= gear_k+1), 1-based
  std::vector<int> shift;                 // shift_k in {-1, 0, +1}
  std::vector<double> soc;                // SOC_k, k = 0..N
  std::vector<double> input_speed_rad_s;  // omega_in = omega_m
  std::vector<double> input_torque_nm;    // T_in
  std::vector<double> engine_speed_rad_s; // omega_e (0 when off)
  std::vector<double> engine_torque_nm;   // T_e
  std::vector<double> motor_torque_nm;    // T_m
  std::vector<double> brake_torque_nm;    // T_brake <= 0 at the input shaft
  std::vector<double> battery_power_w;    // P_b
  std::vector<double> battery_current_a;  // I
  std::vector<double> fuel_rate_g_s;      // mdot_f [g/s]

  int size() const { return static_cast<int>(time_s.size()); }
};

struct DpResult {
  DpTermination termination = DpTermination::kInfeasible;
  std::string message;

  // Forward trajectory figures (meaningful when kOptimal).
  double fuel_g = 0;        // sum of mdot_f*Ts
  int shifts = 0;           // sum of |shift_k|
  double objective_g = 0;   // fuel_g + beta*shifts + wear_cost_g (the DP's cost)
  // sum_k w * dd_k of the trajectory from the DP's wear table [g of fuel]
  // (DpOptions::pack_wear_g_per_kwh > 0 under hevsize-2027; else 0).
  double wear_cost_g = 0;
  double final_soc = 0;
  // The gear before stage 0 (1-based): 1 for a cycle that starts at
  // standstill, the best at SOC_0 for one that starts moving (dp_diagnosis.h,
  // DpInitialGear); set once the start is feasible, else 0.
  int initial_gear = 0;
  double distance_km = 0;   // of the cycle (trapezoidal)
  double l_per_100km = 0;
  double mpg = 0;           // US miles per US gallon
  DpTrajectory trajectory;

  // Estimated grid error of fuel_g [g] (>= 0; meaningful when kOptimal).
  // With DpOptions::error_estimate, a second solve on a grid of twice the
  // step gives fuel_2h, and
  //   grid_error_estimate_g = |fuel_2h - fuel_g| + |J_0(SOC_0) - objective_g|
  // The first term is Richardson's rule for a first-order method (the SOC
  // convergence is first order: err(h) ~ c*h, so err(h) ~ fuel(2h) - fuel(h));
  // the second, free, is the a-posteriori gap between the backward pass's
  // cost-to-go at the start and the forward trajectory's cost, which catches
  // grids where the two solves agree by chance. Without the option only the
  // second term (a lower bound of little value: docs/design/dp.md#grid-error-estimate).
  // It brackets |fuel(h) - fuel(fine)| in the fraction of design-cycle pairs
  // that docs/benchmarks/grid-error-estimate.md states (tools/dp_accuracy.py
  // measures it).
  // Only the second term when the coarse solve is not optimal or when
  // 2*soc_step > 0.1.
  double grid_error_estimate_g = 0;
  double coarse_fuel_g = 0;  // fuel_2h (0 without the option)

  // The SOC window of the grid: the battery's [soc_min, soc_max], or the
  // span refinement's (DpOptions::min_span_cells).
  double soc_window_low = 0;
  double soc_window_high = 0;
  // True when this is the span refinement's solve (DpOptions::min_span_cells):
  // the figures above and soc_step / soc_nodes are then the refined grid's,
  // the error estimate's second solve ran at twice the refined step in the
  // same window, and unrefined_fuel_g is the fuel of the first solve at
  // options.soc_step (0 when not refined).
  bool span_refined = false;
  double unrefined_fuel_g = 0;

  // Diagnostics of kInfeasible: the stage at which no SOC leads on to a
  // feasible end (-1 when every stage has some), and the feasible SOC band
  // that had to be reached right after it (NaN when empty).
  int infeasible_stage = -1;
  double feasible_soc_low = 0;
  double feasible_soc_high = 0;

  // Grid and work.
  int stages = 0;
  int gears = 0;
  int soc_nodes = 0;
  double soc_step = 0;      // actual grid spacing
  int torque_controls = 0;
  int threads = 1;
  std::int64_t evaluations = 0;  // state-control evaluations of the backward pass
  // evaluations, setup_s, backward_s and forward_s sum over the solves that
  // made the result (with the span refinement: the first and the refined).
  double setup_s = 0;       // workspace, stage tables, terminal layer (the fresh pages of a new workspace)
  double backward_s = 0;
  double forward_s = 0;
  double estimate_s = 0;    // the error estimate's second solve (0 without DpOptions::error_estimate)
  double wall_s = 0;
  std::size_t memory_bytes = 0;  // working memory of the solve
};

// True when `cycle` starts moving (speed_mps[0] > 0): its initial gear is the
// best at SOC_0 instead of gear 1 (see "Initial gear" above).
bool DpStartsMoving(const DriveCycle& cycle);

class DpSolver {
 public:
  // `options` must satisfy ValidateDpOptions (a bug otherwise).
  explicit DpSolver(const DpOptions& options);
  ~DpSolver();
  DpSolver(const DpSolver&) = delete;
  DpSolver& operator=(const DpSolver&) = delete;

  const DpOptions& options() const { return options_; }

  // Solves for `pt` on `cycle` (whose step must equal pt.params().time_step_s;
  // a bug otherwise). `cancel` may be null; it is polled once per stage.
  DpResult Solve(const Powertrain& pt, const DriveCycle& cycle, const CancellationToken* cancel = nullptr);

  // Sizes the workspace for a cycle of `stages` stages (optional: Solve()
  // does it too). Later solves of up to that size allocate nothing but the
  // result's trajectory.
  void Reserve(int stages, int gears);

 private:
  // One solve with options `o` in ws_ (Solve() runs it once, and again at
  // twice the step for the error estimate, keeping the stage tables; with 2
  // threads the second thread runs *before_joining, the coarse solve, first:
  // RunDpBackwardPass's late joiner, reading the main solve's stage tables:
  // shared_stage_tables, DpWorkspace::Prepare).
  DpResult SolveOnce(const DpOptions& o, const Powertrain& pt, const DriveCycle& cycle,
                     const CancellationToken* cancel, bool keep_stage_tables,
                     const std::function<void()>* before_joining,
                     const StageControls* shared_stage_tables = nullptr, const DpSocWindow& window = {});
  // The span refinement of the optimal result `r` at options_.soc_step
  // (DpOptions::min_span_cells): `r` itself when its SOC span covers enough
  // cells, or when the refined solve is not usable; else the refined result
  // (with its own error estimate when options_.error_estimate).
  DpResult RefineSpan(DpResult r, const Powertrain& pt, const DriveCycle& cycle, const CancellationToken* cancel);

  // The error estimate's solve: twice the step, no estimate, no span
  // refinement; one thread when options_.threads = 2 (its own solver).
  DpOptions CoarseOptions() const;

  DpOptions options_;
  std::unique_ptr<DpWorkspace> ws_;      // never null
  std::unique_ptr<DpSolver> coarse_;     // 2 threads: the coarse solve's own solver (1 thread), made on first use
};

// Validates options and cycle step, then solves. INVALID_ARGUMENT for bad
// options or a cycle whose step differs from the model's Ts.
StatusOr<DpResult> SolveDp(const Powertrain& pt, const DriveCycle& cycle, const DpOptions& options,
                           const CancellationToken* cancel = nullptr);

// Fuel figures from grams and kilometres (density from the engine parameters).
double LitresPer100Km(double fuel_g, double distance_km, double fuel_density_kg_l);
double MilesPerGallon(double fuel_g, double distance_km, double fuel_density_kg_l);

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_DP_DP_SOLVER_H_
