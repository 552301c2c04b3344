// Copyright 2026 The hevsize Authors.
//
// ECMS, the equivalent consumption minimization strategy (Paganelli et al.
// 2002), in the adaptive form with SOC feedback (Onori, Serrao and Rizzoni,
// "Hybrid Electric Vehicles: Energy Management Strategies", 2016, ch. 5): a
// causal controller (no look-ahead) on the DP's stage model (causal_run.h).
// At each stage k it picks the gear h in {g-1, g, g+1} (g the gear of stage
// k-1; 1 before a standstill start) and the control c of h's grid (the DP's
// StageControls) that minimize
//
//   H_k = fuel_k(h, c) + s_k * P_ech * Ts / Q_lhv + beta * |h - g|
//   s_k = s0 + k_p * (SOC_ref - SOC_k),   SOC_ref = SOC_0 (soc_initial)
//
// over the feasible controls (battery root, current limits, SOC window), with
// fuel_k in g, Q_lhv = engine.lower_heating_value_j_kg / 1000 [J/g] and
// P_ech = V_oc(SOC_k) * I the battery's electrochemical power [W] (I from
// eq. 2.6 for the control's terminal power P_b: P_ech = P_b + R I^2, so the
// pack's resistive loss is charged to the battery, and SOC_k+1 = SOC_k -
// P_ech Ts / (V_oc C_b) exactly). Ties go to the lower shift, then the lower
// control index. A cycle that starts moving starts in the gear of least H_0
// (no shift cost), as the DP starts in the gear it is best in.
//
// The DP's costate (the start of the tuning). The DP's stage choice is
//   min fuel_k + J_k+1(SOC_k - I Ts / C_b) ~ fuel_k + J_k+1(SOC_k) - dJ/dSOC * I Ts / C_b
// (C_b in coulombs), and ECMS's is min fuel_k + s * V_oc I Ts / Q_lhv: the two
// agree to first order in the SOC step when
//   s = -(dJ_0/dSOC)(SOC_0) * Q_lhv / (V_oc(SOC_0) * C_b)
// with J_0 the DP's cost-to-go at stage 0 in the initial gear [g], dJ/dSOC
// < 0 [g per unit SOC], V_oc C_b the chemical energy of one unit of SOC [J].
// DpEquivalenceFactor takes the slope as the central difference of J_0
// (interpolated as the DP's passes do, DpStartCost) over SOC_0 +- 2 grid
// steps; one-sided where SOC_0 +- 2 steps is infeasible
// (docs/design/control.md#the-dps-costate).
//
// Tuning (TuneEcms): SOC_N(s0) grows with s0 (dearer battery energy, more
// charging). From the start s (the DP's costate, or options.s0), the bracket
// grows by steps of 5 %, 10 %, 20 %, ... of s in the direction that corrects
// SOC_N - SOC_0 until the sign changes; then false position (Illinois) on the
// bracket until |SOC_N - SOC_0| <= options.soc_tolerance. Every ECMS run
// counts one iteration (the start included); a run that stops infeasible
// counts by its SOC when it stopped (below SOC_0: s0 too low). SOC_N(s0) is a
// step function (the control set is discrete), so a tolerance may be
// unreachable: kNotChargeSustaining then, with the run of least |SOC_N -
// SOC_0| seen and a message naming it.
//
// Usage:
//   EcmsOptions o;                                    // defaults below
//   ControlResult r = TuneEcms(pt, DpCycle(pt, cycle), o);
//   if (r.status == ControlStatus::kOk) use(r.corrected_fuel_g, r.s0);
//   ControlResult b = RunEcms(pt, other_cycle, o, r.s0);  // tuned on one, run on another
//
// Thread safety: pure functions of their arguments; concurrent calls are safe.
#ifndef HEVSIZE_ENGINE_CONTROL_ECMS_H_
#define HEVSIZE_ENGINE_CONTROL_ECMS_H_

#include <string>
#include <string_view>

#include "engine/common/status.h"
#include "engine/control/causal_run.h"
#include "engine/cycle/drive_cycle.h"
#include "engine/dp/dp_options.h"
#include "engine/powertrain/powertrain.h"

namespace hevsize::engine {

struct EcmsOptions {
  // Equivalence factor s0 [-] of RunEcms, and the tuning's start when
  // start_from_dp_costate is false. Range (0, 100]. Default 2.5 (about
  // 1 / (engine efficiency x electric path efficiency) of a diesel hybrid).
  double s0 = 2.5;

  // SOC feedback gain k_p [-] (per unit of SOC). Range [0, 1000]. Default 4:
  // at SOC = SOC_0 - 0.05 the battery's energy costs 0.2 more (about 9 % of
  // s0 on the baseline), which holds the SOC within about +-0.05 of SOC_0 on
  // the shipped cycles without overriding s0 (docs/design/control.md#ecms).
  double k_p = 4.0;

  // Charge-sustaining tolerance of the tuning: |SOC_N - SOC_0| <= this.
  // Range (0, 0.1]. Default 0.005.
  double soc_tolerance = 0.005;

  // ECMS runs the tuning may make. Range [1, 200]. Default 40.
  int max_tuning_iterations = 40;

  // TuneEcms starts from the DP's costate (DpEquivalenceFactor), else from s0.
  bool start_from_dp_costate = true;

  // The control set and shift cost, the DP's defaults (DpOptions): motor
  // torque points per gear [2, 1001] (11) and beta [g per gear change]
  // [0, 1000] (0.5).
  int torque_controls = 11;
  double shift_penalty_g = 0.5;
};

// OK, or INVALID_ARGUMENT naming the field and its range, e.g.
// "EcmsOptions::k_p = -1 violates 0 <= k_p <= 1000". `field_prefix` replaces
// "EcmsOptions::" (a command line names its flags).
Status ValidateEcmsOptions(const EcmsOptions& o, std::string_view field_prefix = "EcmsOptions::");

// One ECMS run of `pt` on `cycle` (the trace it drives: DpCycle(pt, cycle)
// under hevsize-2026/2027; step = the model's Ts) with equivalence factor
// `s0` and the other options of `o` (valid; a bug otherwise). The result's
// correction factor is s0 (causal_run.h).
ControlResult RunEcms(const Powertrain& pt, const DriveCycle& cycle, const EcmsOptions& o, double s0);

// The DP's costate at SOC_0 as an equivalence factor (see the header comment).
struct EcmsCostate {
  bool ok = false;
  std::string message;   // why not, when !ok (the DP's infeasibility)
  double dj_dsoc_g = 0;  // dJ_0/dSOC at SOC_0 [g per unit SOC], < 0
  double s = 0;          // -dj_dsoc_g * Q_lhv / (V_oc(SOC_0) C_b) [-]
  int initial_gear = 0;  // the DP's gear before stage 0
};
// With the DP's backward pass under `dp` (valid) on `cycle` (as RunEcms).
EcmsCostate DpEquivalenceFactor(const Powertrain& pt, const DriveCycle& cycle, const DpOptions& dp);

// The DP options whose costate TuneEcms starts from: the defaults with the
// control set and shift cost of `o`.
DpOptions EcmsDpOptions(const EcmsOptions& o);

// Tunes s0 (see the header comment) and returns the tuned run: kOk with
// |delta_soc| <= o.soc_tolerance, s0 and tuning_iterations set; or
// kNotChargeSustaining / kInfeasible with a message. `o` must be valid.
ControlResult TuneEcms(const Powertrain& pt, const DriveCycle& cycle, const EcmsOptions& o);

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_CONTROL_ECMS_H_
