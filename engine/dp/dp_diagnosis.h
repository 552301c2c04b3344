// Copyright 2026 The hevsize Authors.
//
// Feasibility of the DP's start and, when it is infeasible, the diagnosis
// (engine/dp/dp_solver.h, DpResult's infeasible_stage and feasible SOC band):
// after the backward pass, a node is feasible when its level L <= 0 (level
// set) or its cost J < kDpFeasibleCostLimit (naive). The start is
// (SOC_0, gear 1), interpolated, for a cycle that starts at standstill (the
// initial gear is 1: model spec section 3, kDpInitialGear in dp_grid.h), and
// (SOC_0, the best gear) for one that starts moving (DpInitialGear below).
// When the start is infeasible, the diagnosis names
//  * the last stage k from which no SOC node of any gear leads on to a
//    feasible end, with the feasible SOC band of layer k+1 (the SOC the truck
//    had to reach right after it; NaN when layer k+1 is empty too), or
//  * when every stage has some feasible node and SOC_0 is feasible from no
//    other initial gear either: the terminal constraint, with the band of
//    initial SOC (layer 0, every gear), or
//  * when SOC_0 is feasible from some other gear of layer 0: the initial-gear
//    rule, naming stage 0 (time, speed) when it has no control in gear 1 or 2,
//    and the initial gears (layer 0's gear_0, from which stage 0 is driven in
//    gear_0 - 1 .. gear_0 + 1) from which SOC_0 would be feasible (stage -1,
//    band of layer 0).
//
// Thread safety: reads the workspace only.
#ifndef HEVSIZE_ENGINE_DP_DP_DIAGNOSIS_H_
#define HEVSIZE_ENGINE_DP_DP_DIAGNOSIS_H_

#include <string>

#include "engine/cycle/drive_cycle.h"
#include "engine/dp/dp_workspace.h"

namespace hevsize::engine {

// True when the start (soc0 in gear 1, interpolated in layer 0) is feasible.
bool DpStartIsFeasible(const DpWorkspace& ws, bool level_set, double soc0);

// True when soc0 is feasible in `gear` (1-based, in [1, ws.gears()]; a bug
// otherwise) of layer 0, interpolated; DpStartIsFeasible is gear 1.
bool DpStartIsFeasibleInGear(const DpWorkspace& ws, bool level_set, double soc0, int gear);

// The cost-to-go J_0 at soc0 in `gear` (1-based, in [1, ws.gears()]) of
// layer 0, interpolated as the passes do (the cubic under the level set,
// linear otherwise): what DpInitialGear compares and the solver's
// backward/forward gap starts from.
double DpStartCost(const DpWorkspace& ws, bool level_set, double soc0, int gear);

// The feasible SOC band [low, high] over every gear of layer k in [0, N];
// false (and low = inf, high = -inf) when layer k has no feasible node.
bool DpFeasibleSocBand(const DpWorkspace& ws, bool level_set, int k, double* low, double* high);

struct DpInfeasibility {
  int stage = -1;             // the last stage with no feasible node, or -1
  double soc_low = 0;         // the band after `stage` (or of SOC_0 when stage = -1); NaN when empty
  double soc_high = 0;
  std::string message;        // names the stage (time, speed), the terminal constraint or the initial gear
};

// The diagnosis of an infeasible start; `cycle` is the solved cycle.
DpInfeasibility DiagnoseDpInfeasibility(const DpWorkspace& ws, bool level_set, double soc0, const DriveCycle& cycle);

// The gear before stage 0 (1-based) from which the forward pass starts:
// kDpInitialGear (1, model spec section 3) for a cycle that starts at
// standstill; for one that starts moving (DpStartsMoving), the gear of layer
// 0 that is best at soc0 by DpBetter (interpolated level, then cost: as the
// passes interpolate them), the lowest on a tie. The spec's rule names gear 1
// for every cycle, which cannot drive a cycle that starts at cruise speed
// (gears 1 and 2 over-speed from ~30 km/h); hevsize's choice for that case
// is the one a driver makes, the gear the truck is already in
// (docs/design/dp.md#initial-gear).
int DpInitialGear(const DpWorkspace& ws, bool level_set, double soc0, const DriveCycle& cycle);

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_DP_DP_DIAGNOSIS_H_
