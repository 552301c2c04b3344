// Copyright 2026 The hevsize Authors.
//
// Feasibility of the DP's start and, when it is infeasible, the diagnosis
// (engine/dp/dp_solver.h, DpResult's infeasible_stage and feasible SOC band):
// after the backward pass, a node is feasible when its level L <= 0 (level
// set) or its cost J < kDpFeasibleCostLimit (naive). The start is
// (SOC_0, gear 1), interpolated. When it is infeasible, the diagnosis names
//  * the last stage k from which no SOC node of any gear leads on to a
//    feasible end, with the feasible SOC band of layer k+1 (the SOC the truck
//    had to reach right after it; NaN when layer k+1 is empty too), or
//  * when every stage has some feasible node: the terminal constraint, with
//    the feasible band of initial SOC (layer 0).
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

// The feasible SOC band [low, high] over every gear of layer k in [0, N];
// false (and low = inf, high = -inf) when layer k has no feasible node.
bool DpFeasibleSocBand(const DpWorkspace& ws, bool level_set, int k, double* low, double* high);

struct DpInfeasibility {
  int stage = -1;             // the last stage with no feasible node, or -1
  double soc_low = 0;         // the band after `stage` (or of SOC_0 when stage = -1); NaN when empty
  double soc_high = 0;
  std::string message;        // names the stage (time, speed) or the terminal constraint
};

// The diagnosis of an infeasible start; `cycle` is the solved cycle.
DpInfeasibility DiagnoseDpInfeasibility(const DpWorkspace& ws, bool level_set, double soc0, const DriveCycle& cycle);

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_DP_DP_DIAGNOSIS_H_
