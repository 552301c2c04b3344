// Copyright 2026 The hevsize Authors.
//
// The achievable trace of a design on a drive cycle: the speed the truck
// reaches when it drives at full power wherever the schedule asks more than it
// has, until it is back on the schedule. Model spec section 12 ("Following a
// cycle the design cannot meet"; 40 CFR 1066.415(e)(5), FASTSim
// `set_ach_speed`):
//
//   v_ach,0 = v_0;   v_ach,k+1 = min(v_k+1, v_reach(v_ach,k)),   k = 0 ... N-1
//
// v_reach(v) is the speed reached in one step Ts from v with the design's
// largest tractive force on the stage's grade theta_k: best gear, engine at
// full load, motor within its and the battery's limits at SOC_0, exactly the
// MaxTractiveForce() of performance.h that the performance constraints and the
// cycle check use (model spec section 7).
//
// Integration of the step. The model's vehicle equation (eq. 2.9, vehicle.h)
// treats a stage [t_k, t_k+1] by its mean speed vbar = (v_k + v_k+1)/2 and its
// finite-difference acceleration a = (v_k+1 - v_k)/Ts. The step is integrated
// the same way (implicitly, not with the force at the start speed): v_reach(v)
// is the largest v' in [0, v_k+1] such that the stage (v -> v') is followable
// in that model,
//
//   RoadLoadForce(vbar, (v' - v)/Ts, theta_k) <= MaxTractiveForce(vbar, SOC_0),
//   vbar = (v + v')/2,
//
// i.e. M_r*(v' - v)/Ts + [vbar > 0]*M*g*(c_r*cos(alpha) + sin(alpha))
//      + 0.5*rho*C_d*A*vbar^2 <= F_tr,max(vbar).
// Why: every achieved stage is then a stage the backward model, CheckCycle()
// and the DP accept (the achieved trace passes the cycle check whenever the
// truck can move), with no sub-step scheme to reconcile; an explicit step with
// the force at the start speed would over-estimate the gain at launch (the
// force falls with speed) and yield stages the backward model refuses.
// Solving: when v_k+1 itself satisfies the inequality it is taken exactly (bit
// for bit: a design that follows the cycle has v_ach = v). Otherwise a scan
// down from v_k+1 in steps of kTraceScanStep (0.05 m/s) finds the first
// followable speed and bisection refines the crossing to kTraceBisection
// (1e-9 m/s), returning the followable end; so v_reach is the largest
// followable speed up to followable gaps narrower than the scan step (the
// force-speed curve has none of that size in practice). v' = 0 is always
// reachable: the truck stops and the brakes hold it (eq. 2.9's [v > 0]).
//
// Figures (Ts = the cycle's step):
//   scheduled_distance_m = Ts * sum_k (v_k + v_k+1)/2            (trapezoid, as CycleStats)
//   achieved_distance_m  = Ts * sum_k (v_ach,k + v_ach,k+1)/2
//   distance_shortfall_percent = 100 * (1 - d_ach/d)  in [0, 100]; 0 when d = 0
//   max_speed_deficit_kmh      = 3.6 * max_k (v_k - v_ach,k)   >= 0
//   full_power_s               = Ts * #{k : v_ach,k+1 < v_k+1}  (stages at full power)
// A design follows the cycle exactly iff full_power_stages == 0; then
// achieved == scheduled and the shortfall is exactly 0.
//
// Cannot move. When the schedule wants to go on (v_k+1 >= kCycleIdleSpeed,
// 0.01 m/s) but the achieved speed at the end of the stage is below
// kCycleIdleSpeed, the largest force does not cover the rolling and grade
// resistance (a steep uphill): the truck stalls or cannot launch. The first
// such stage is reported in `cannot_move` (time, grade, force and resistance
// at the crawl speed kCycleIdleSpeed, a message); the trace itself goes on
// (the truck waits until the grade lets it move). Section 12 keeps such a
// design infeasible on that cycle. Slowing down on a grade while still moving
// (the heavy truck's crawl) is not "cannot move": it is the trace lagging.
//
// Not covered here (left to CheckCycle): a braking stage in which every gear
// over-speeds the motor; it costs the trace nothing.
//
// Use by profile (model_parameters.h): under paper-2012 nothing uses the
// trace (exact following; `hevsize-engine trace` shows it for information).
// Under the other profiles EvaluatePerformance's "cycle" constraint is the
// shortfall against bounds.trace_shortfall_max_percent and the DP
// (EvaluateDesignDp, the tool's DP commands) runs on AchievedCycle / DpCycle.
//
// Thread safety: pure functions of their arguments; may be called
// concurrently. The results are values.
#ifndef HEVSIZE_ENGINE_POWERTRAIN_ACHIEVABLE_TRACE_H_
#define HEVSIZE_ENGINE_POWERTRAIN_ACHIEVABLE_TRACE_H_

#include <optional>
#include <string>
#include <vector>

#include "engine/cycle/drive_cycle.h"
#include "engine/powertrain/powertrain.h"

namespace hevsize::engine {

inline constexpr double kTraceScanStep = 0.05;   // [m/s] downward scan for v_reach
inline constexpr double kTraceBisection = 1e-9;  // [m/s] bracket width at which bisection stops
// The shortfall within which section 12 calls a design feasible on a cycle
// (the study input `trace_shortfall_max_percent` will default to it).
inline constexpr double kTraceShortfallMaxPercent = 1.0;  // [%]

// The first stage at which the truck cannot move (see the header comment).
struct TraceCannotMove {
  int stage = -1;              // k
  double time_s = 0;           // t_k [s]
  double grade = 0;            // theta_k [-] (rise/run)
  double max_force_n = 0;      // MaxTractiveForce at kCycleIdleSpeed, SOC_0 [N]
  double resistance_n = 0;     // SteadyResistanceForce at kCycleIdleSpeed on theta_k [N]
  // "stage 12 (t = 12 s, grade 30 %): the truck cannot move: the largest
  //  tractive force 41.2 kN does not cover the rolling and grade resistance 46.3 kN"
  std::string message;
};

struct AchievableTrace {
  // v_ach,0 ... v_ach,N [m/s], same size as the cycle's speed_mps.
  std::vector<double> speed_mps;
  double scheduled_distance_m = 0;        // d [m]
  double achieved_distance_m = 0;         // d_ach [m], <= d
  double distance_shortfall_percent = 0;  // 100 (1 - d_ach/d) [%]
  double max_speed_deficit_kmh = 0;       // [km/h], >= 0
  double max_speed_deficit_time_s = 0;    // t_k of the largest deficit (t_0 when none) [s]
  int full_power_stages = 0;              // stages with v_ach,k+1 < v_k+1
  double full_power_s = 0;                // full_power_stages * Ts [s]
  std::optional<TraceCannotMove> cannot_move;  // set when the truck cannot move at some stage

  // The design follows the schedule exactly (speed_mps == the cycle's).
  bool exact() const { return full_power_stages == 0; }
  // Feasible on the cycle under section 12: it can move everywhere and the
  // shortfall is <= max_percent.
  bool WithinShortfall(double max_percent) const {
    return !cannot_move.has_value() && distance_shortfall_percent <= max_percent;
  }
};

// The achieved trace of `pt` on `cycle`. Precondition: ValidateCycleSamples(cycle)
// is OK (sizes that differ or fewer than 2 samples are a bug, HEVSIZE_CHECK).
// Cost: one MaxTractiveForce per stage followed exactly, ~30-60 per stage at
// full power (measured: under 5 ms for epa_ph2_65mph_grade, 690 stages all at
// full power, file reading included; ~1 ms for the other shipped cycles).
AchievableTrace ComputeAchievableTrace(const Powertrain& pt, const DriveCycle& cycle);

// v_reach of one stage: the largest speed in [0, target_m_s] reached in one
// step `time_step_s` from `speed_m_s` on `grade` (see the header comment);
// exactly target_m_s when that is followable. Preconditions: speeds >= 0,
// time_step_s > 0.
double ReachableSpeed(const Powertrain& pt, double speed_m_s, double target_m_s, double grade,
                      double time_step_s);

// The cycle the DP of `pt` drives: `cycle` itself (a copy) under paper-2012,
// AchievedCycle(cycle, ComputeAchievableTrace(pt, cycle)) under the other
// profiles. Same preconditions as ComputeAchievableTrace.
DriveCycle DpCycle(const Powertrain& pt, const DriveCycle& cycle);

// `cycle` with its speeds replaced by the achieved ones (name "<name>-achieved",
// same source, times and grades): what the DP will run on.
DriveCycle AchievedCycle(const DriveCycle& cycle, const AchievableTrace& trace);

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_POWERTRAIN_ACHIEVABLE_TRACE_H_
