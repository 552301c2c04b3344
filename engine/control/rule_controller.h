// Copyright 2026 The hevsize Authors.
//
// The rule-based controller: a causal controller that runs the maps
// extracted from the DP (engine/control/rule_extraction.h) on the DP's stage
// model (engine/control/causal_run.h). At each stage k, from gear g (the
// gear of stage k-1):
//
//  1. Gear. The map's gear with hysteresis: g+1 when
//     shift.Lookup(v - h, T_w) > g, g-1 when shift.Lookup(v + h, T_w) < g,
//     else g (v the stage's mean speed [km/h], T_w its wheel torque, h =
//     shift.hysteresis_kmh). A cycle that starts moving starts in the map's
//     gear at (v, T_w). When that gear has no feasible control, the nearest
//     allowed gear to it that has one (ties: the lower), within one shift
//     of g.
//  2. Split. The motor share u = split.Lookup(P_in, SOC) + soc_gain *
//     (SOC - soc_ref) when driving (T_in > 0; P_in = T_in omega_in of the
//     chosen gear), the map's u alone when braking; the target T_m = u T_in,
//     clipped to the stage's range, is driven by the feasible control of the
//     gear's grid nearest to it (ties: the lower index).
//
// The result (ControlResult, controller "rules") has the correction factor
// 1/eta_e of the run (causal_run.h). Deterministic: the same maps, design
// and cycle give the same bits.
//
// Thread safety: a pure function; concurrent calls are safe.
#ifndef HEVSIZE_ENGINE_CONTROL_RULE_CONTROLLER_H_
#define HEVSIZE_ENGINE_CONTROL_RULE_CONTROLLER_H_

#include "engine/control/causal_run.h"
#include "engine/control/rule_extraction.h"
#include "engine/cycle/drive_cycle.h"
#include "engine/powertrain/powertrain.h"

namespace hevsize::engine {

// Runs `maps` for `pt` on `cycle` (the trace it drives, DpCycle(pt, cycle);
// step = the model's Ts) on the control grid of `torque_controls` (>= 2; the
// DP's default 11) per gear.
ControlResult RunRules(const Powertrain& pt, const DriveCycle& cycle, const RuleMaps& maps, int torque_controls = 11);

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_CONTROL_RULE_CONTROLLER_H_
