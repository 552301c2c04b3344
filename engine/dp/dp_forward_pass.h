// Copyright 2026 The hevsize Authors.
//
// The DP's forward pass (engine/dp/dp_solver.h; model spec section 8): from
// (SOC_0, initial gear) -- gear 1 for a cycle that starts at standstill
// (model spec section 3; kDpInitialGear, dp_grid.h), the best gear at SOC_0
// for one that starts moving (DpInitialGear, dp_diagnosis.h) -- at each stage
// k the best of the gears h in {g-1, g, g+1}
// re-optimized at the actual SOC (no snapping to nodes) with the interpolated
// cost-to-go J_k+1 and level L_k+1 of the backward pass, cost + beta*|h - g|,
// by the level-set preference (DpBetter). It records the trajectory (speeds,
// torques, battery power and current, fuel rate of each stage); the reported
// fuel is that trajectory's fuel.
//
// Two checks can still fail on a grid that is too coarse next to the
// boundary: a stage whose best interpolated level exceeds 1e-6 (SOC units),
// and a final SOC_N below SOC_0 - 1e-9 (the terminal constraint, exactly).
//
// Thread safety: reads the workspace only.
#ifndef HEVSIZE_ENGINE_DP_DP_FORWARD_PASS_H_
#define HEVSIZE_ENGINE_DP_DP_FORWARD_PASS_H_

#include "engine/cycle/drive_cycle.h"
#include "engine/dp/dp_grid.h"
#include "engine/dp/dp_options.h"
#include "engine/dp/dp_solver.h"
#include "engine/dp/dp_workspace.h"
#include "engine/powertrain/powertrain.h"

namespace hevsize::engine {

// One candidate's outcome at one SOC.
struct DpCandidate {
  double cost = kDpInf;   // stage fuel + interpolated cost-to-go [g]
  double level = kDpInf;  // least interpolated level set over the candidates (<= 0 feasible)
};

// The best control of one gear at one SOC: evaluates every control of the
// stage's grid (battery step eq. 2.6 with V_oc `voc` and resistances r_dis,
// r_chg; current and SOC limits of `grid`), interpolates J_k+1 (`j_next`) and
// L_k+1 (`l_next`), and picks by the level-set rule: a feasible candidate
// (L <= 0) of least cost, else the candidate of least L (then least cost).
// Naive: the least cost whose J_k+1 is reachable; level -1 or +1.
// Returns the node value; *chosen is the control's index (-1: none) and
// *chosen_current its battery current [A].
DpCandidate DpBestControl(bool level_set, const double* fuel, const double* power, int num_controls,
                          const double* j_next, const double* l_next, const DpGrid& grid, double soc, double voc,
                          double r_dis, double r_chg, int* chosen, double* chosen_current);

// The forward pass over the tables that the backward pass left in `ws`
// (prepared for `pt`, `cycle`, `options`), from `initial_gear` (1-based, in
// [1, gears]; the gear before stage 0). Adds to `r`: the trajectory,
// fuel_g, shifts and final_soc, and returns true; or, when a check fails,
// sets termination = kInfeasible, infeasible_stage and message and returns
// false (a failed terminal check also sets final_soc and clears the
// trajectory).
bool RunDpForwardPass(const Powertrain& pt, const DriveCycle& cycle, const DpOptions& options,
                      const DpWorkspace& ws, int initial_gear, DpResult* r);

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_DP_DP_FORWARD_PASS_H_
