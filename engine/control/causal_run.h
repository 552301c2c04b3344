// Copyright 2026 The hevsize Authors.
//
// What the causal controllers share (ECMS, engine/control/ecms.h; the rules
// extracted from the DP, engine/control/rule_controller.h): their result, and
// the stage model they drive, which is the DP's (engine/dp/dp_solver.h;
// model spec sections 2-8): the same control set per stage and gear
// (StageControls: motor torque, fuel and battery power of each control), the
// same battery step (eq. 2.6), current limits (-6C .. 10C) and SOC window
// [soc_min, soc_max], the same shift rule (shift in {-1, 0, +1} per stage)
// and the same initial gear (1 from standstill). A controller picks one
// (gear, control) per stage from what it has seen so far; CausalRun steps
// the battery, records the stage in a DpTrajectory (the DP's own record, so
// that the battery currents feed ComputeBatteryWear and the figures and
// trajectory tables read it as they read the DP's) and sums the figures.
//
// Figures of a run (ControlResult):
//   fuel_g            sum_k fuel_k [g] (the stage table's mdot_f*Ts)
//   delta_soc         SOC_N - SOC_0
//   corrected_fuel_g  fuel_g - s_c * dE / Q_lhv, with
//                     dE = delta_soc * V_oc(SOC_0) * C_b [J] (C_b in coulombs;
//                     the chemical energy the run left in, or took from, the
//                     pack) and Q_lhv the fuel's lower heating value [J/g];
//                     s_c the correction's equivalence factor: the tuned s0 for
//                     ECMS (the price the controller itself put on battery
//                     energy), 1/eta_e for the rules, eta_e the run's mean
//                     engine efficiency sum(T_e w_e Ts)/(fuel_g Q_lhv) (a
//                     charge made up by the engine at its mean efficiency;
//                     docs/design/control.md#fuel-correction)
//   l_per_100km       of corrected_fuel_g over the cycle's distance
//   shifts            sum_k |shift_k|
//   engine_starts     stages k with T_e,k > 0 after a stage with T_e = 0
//                     (the engine off -> on transitions; stage 0 counts when
//                     T_e,0 > 0: the truck starts with the engine off)
//   wear              ComputeBatteryWear of the trajectory's currents (has_wear
//                     under hevsize-2027, the profile with section 13)
//
// Thread safety: a CausalRun is for one thread; ControlResult is a value.
#ifndef HEVSIZE_ENGINE_CONTROL_CAUSAL_RUN_H_
#define HEVSIZE_ENGINE_CONTROL_CAUSAL_RUN_H_

#include <string>

#include "engine/cycle/drive_cycle.h"
#include "engine/dp/dp_solver.h"
#include "engine/dp/stage_controls.h"
#include "engine/powertrain/battery_wear.h"
#include "engine/powertrain/powertrain.h"

namespace hevsize::engine {

enum class ControlStatus {
  kOk,                    // the run drove the whole cycle (and, when tuned, is charge-sustaining)
  kInfeasible,            // no control of the allowed gears is feasible at some stage; see message
  kNotChargeSustaining,   // the ECMS tuning did not reach |SOC_N - SOC_0| <= tolerance; see message
};
const char* ControlStatusName(ControlStatus s);  // "OK", "INFEASIBLE", "NOT_CHARGE_SUSTAINING"

struct ControlResult {
  ControlStatus status = ControlStatus::kInfeasible;
  std::string message;
  std::string controller;       // "ecms" | "rules"

  double fuel_g = 0;            // [g], uncorrected
  double corrected_fuel_g = 0;  // [g], see the header comment
  double correction_factor = 0; // s_c [-] of the correction
  double final_soc = 0;         // SOC_N
  double delta_soc = 0;         // SOC_N - SOC_0
  int shifts = 0;
  int engine_starts = 0;
  double distance_km = 0;       // of the driven cycle (trapezoidal)
  double l_per_100km = 0;       // of corrected_fuel_g
  int infeasible_stage = -1;    // kInfeasible: the stage with no feasible control
  DpTrajectory trajectory;      // every stage driven (all N on kOk)

  bool has_wear = false;        // hevsize-2027
  BatteryWear wear;             // of trajectory.battery_current_a

  // ECMS only (0 for the rules): the equivalence factor s0 [-] and SOC gain
  // k_p [-] the run used, and the tuning's ECMS runs (0: not tuned).
  double s0 = 0;
  double k_p = 0;
  int tuning_iterations = 0;
  double start_s0 = 0;  // the tuning's start (the DP's costate by default; 0: not tuned)
};

// The outcome of one control at one SOC: feasible when the battery step has a
// root, the current is within the pack's limits and SOC' within
// [soc_min, soc_max] (the DP's kDpSocTolerance included).
struct ControlStep {
  bool feasible = false;
  double current_a = 0;  // I [A], > 0 discharging
  double soc_next = 0;   // SOC'
};

// Engine starts of a trajectory (the DP's or a controller's): the stages k
// with engine_torque_nm[k] > 0 after one with 0 (stage 0 counts when > 0).
int CountEngineStarts(const DpTrajectory& tr);

class CausalRun {
 public:
  // Builds the stage tables of `cycle` (whose step must be the model's Ts; a
  // bug otherwise) at `torque_controls` (>= 2) per gear, as the DP does.
  // `pt` and `cycle` must outlive the run (it keeps references).
  CausalRun(const Powertrain& pt, const DriveCycle& cycle, int torque_controls);

  const StageControls& controls() const { return controls_; }
  const Powertrain& powertrain() const { return pt_; }
  int stages() const { return controls_.num_stages(); }
  int gears() const { return controls_.num_gears(); }
  // The gear before stage 0 (1-based): 1 (model spec section 3) for a cycle
  // that starts at standstill; 0 for one that starts moving, where the
  // controller picks any gear for stage 0 with no shift cost (the gear the
  // truck is already in).
  int initial_gear() const { return initial_gear_; }
  double soc() const { return soc_; }
  int gear() const { return gear_; }  // the gear of the last stage driven (initial_gear() before)
  double open_circuit_voltage() const { return voc_; }  // V_oc(SOC) at the current SOC

  // Control c of gear g (1-based) at stage k from the current SOC.
  ControlStep Try(int k, int g, int c) const;
  // Gear g (1-based) may be driven at stage k: within one shift of the
  // current gear (any gear at stage 0 of a moving start), with controls, and,
  // at a stage that does not drive the wheels (T_w <= 0: braking, coasting,
  // standstill), not above max(DecelerationGearCap(k), current gear - 1)
  // unless no gear up to that drives the stage: the causal controllers
  // downshift as the truck slows, one gear per stage, so that it can pull
  // away again (the DP does so because it sees the launch coming; without
  // the rule a controller that stays in a high gear while braking finds no
  // gear within one shift that can launch: docs/design/control.md#downshift-when-slowing).
  bool GearAllowed(int k, int g) const;
  // The highest gear whose input speed at stage k is at least the engine's
  // idle speed (1 when none, e.g. at standstill).
  int DecelerationGearCap(int k) const;

  // Drives stage k (the next one) in gear g with control c, which Try found
  // feasible: records the stage and steps the SOC.
  void Drive(int k, int g, int c, const ControlStep& step);

  // kInfeasible at stage k: the message names the stage, its time and speed,
  // the SOC and the gear, and what `controller` was looking for.
  ControlResult Infeasible(int k, const std::string& controller) const;
  // The figures of the run so far (all stages driven), with the correction
  // factor `s_c` (> 0; <= 0: 1/eta_e of the run, see the header comment).
  ControlResult Finish(const std::string& controller, double s_c) const;

 private:
  const Powertrain& pt_;
  const DriveCycle& cycle_;
  StageControls controls_;
  DpTrajectory tr_;
  double soc_ = 0, voc_ = 0, r_dis_ = 0, r_chg_ = 0;
  int gear_ = 0, initial_gear_ = 0;
  double fuel_g_ = 0, engine_work_j_ = 0;
  int shifts_ = 0;
  void SetSoc(double soc);
  bool Drivable(int k, int g) const;  // within one shift, with controls
};

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_CONTROL_CAUSAL_RUN_H_
