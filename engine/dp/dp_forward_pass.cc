// Copyright 2026 The hevsize Authors.
#include "engine/dp/dp_forward_pass.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "engine/common/check.h"
#include "engine/common/format.h"
#include "engine/powertrain/battery_wear.h"

namespace hevsize::engine {
namespace {

// Slack of the forward pass on the interpolated level set (SOC units).
constexpr double kForwardLevelSlack = 1e-6;
// SOC_N >= SOC_0 - this counts as meeting the terminal constraint.
constexpr double kTerminalSocTolerance = 1e-9;

template <bool kLevelSet>
inline DpCandidate BestControl(const double* fuel, const double* power, int num_controls, const double* j_next,
                               const double* l_next, const DpGrid& g, double soc, double voc, double r_dis,
                               double r_chg, int* chosen, double* chosen_current) {
  const double v2 = voc * voc;
  const double r4d = 4 * r_dis, r4c = 4 * r_chg;
  const double lo = g.soc_min - kDpSocTolerance, hi = g.soc_max + kDpSocTolerance;
  double best_feasible = kDpUnreachableCost, fallback_cost = kDpUnreachableCost, min_level = kDpInf;
  int best_index = -1, fallback_index = -1;
  double best_current = 0, fallback_current = 0;
  for (int c = 0; c < num_controls; ++c) {
    const double p = power[c];
    const double disc = v2 - (p > 0 ? r4d : r4c) * p;
    if (!(disc >= 0)) continue;
    const double current = 2 * p / (voc + std::sqrt(disc));
    if (current > g.current_max || current < g.current_min) continue;
    const double next = soc - current * g.soc_per_amp;
    if (next < lo || next > hi) continue;
    // Level set: the cubic cost-to-go (DpInterpolateCubic, dp_grid.h), as
    // the backward kernel; naive: linear.
    // The stage cost: fuel, plus the wear cost when the DP prices wear (the
    // backward kernels' sum, in their order).
    const double fw =
        g.wear_g == nullptr ? fuel[c] : fuel[c] + InterpolateWearCost(g.wear_g, g.wear_last, g.wear_inv_step, current);
    const double cost =
        fw + (kLevelSet ? DpInterpolateCubic(j_next, l_next, g, next) : DpInterpolate(j_next, g, next));
    if constexpr (kLevelSet) {
      const double level = DpInterpolate(l_next, g, next);
      if (level <= 0) {
        if (cost < best_feasible) {
          best_feasible = cost;
          best_index = c;
          best_current = current;
        }
      } else if (level < min_level || (level == min_level && cost < fallback_cost)) {
        fallback_cost = cost;
        fallback_index = c;
        fallback_current = current;
      }
      if (level < min_level) min_level = level;
    } else {
      if (cost < best_feasible) {
        best_feasible = cost;
        best_index = c;
        best_current = current;
      }
    }
  }
  DpCandidate out;
  if constexpr (kLevelSet) {
    if (best_index >= 0) {
      out = {best_feasible, min_level};
      *chosen = best_index;
      *chosen_current = best_current;
    } else if (fallback_index >= 0) {
      out = {fallback_cost, min_level};
      *chosen = fallback_index;
      *chosen_current = fallback_current;
    } else {
      out = {kDpUnreachableCost, kDpHardInfeasibleLevel};
      *chosen = -1;
    }
  } else {
    const bool ok = best_index >= 0 && best_feasible < kDpFeasibleCostLimit;
    out = {ok ? best_feasible : kDpUnreachableCost, ok ? -1.0 : 1.0};
    if (!ok) best_index = -1;
    *chosen = best_index;
    *chosen_current = best_current;
  }
  return out;
}

}  // namespace

DpCandidate DpBestControl(bool level_set, const double* fuel, const double* power, int num_controls,
                          const double* j_next, const double* l_next, const DpGrid& grid, double soc, double voc,
                          double r_dis, double r_chg, int* chosen, double* chosen_current) {
  return level_set ? BestControl<true>(fuel, power, num_controls, j_next, l_next, grid, soc, voc, r_dis, r_chg,
                                       chosen, chosen_current)
                   : BestControl<false>(fuel, power, num_controls, j_next, l_next, grid, soc, voc, r_dis, r_chg,
                                        chosen, chosen_current);
}

bool RunDpForwardPass(const Powertrain& pt, const DriveCycle& cycle, const DpOptions& options,
                      const DpWorkspace& ws, int initial_gear, DpResult* r) {
  HEVSIZE_CHECK(initial_gear >= 1 && initial_gear <= ws.gears()) << "initial gear " << initial_gear;
  const bool level_set = options.boundary == DpBoundaryMethod::kLevelSet;
  const Battery& battery = pt.battery();
  const DpGrid& grid = ws.grid();
  const StageControls& controls = ws.controls();
  const int n_stages = ws.stages(), n_gears = ws.gears(), n_nodes = ws.nodes();
  const double soc0 = pt.params().battery.soc_initial;
  const double beta = options.shift_penalty_g;
  const double ts = pt.params().time_step_s;

  DpTrajectory& tr = r->trajectory;
  auto reserve = [&](auto& v) { v.reserve(n_stages); };
  reserve(tr.time_s); reserve(tr.speed_mps); reserve(tr.gear); reserve(tr.shift);
  reserve(tr.input_speed_rad_s); reserve(tr.input_torque_nm); reserve(tr.engine_speed_rad_s);
  reserve(tr.engine_torque_nm); reserve(tr.motor_torque_nm); reserve(tr.brake_torque_nm);
  reserve(tr.battery_power_w); reserve(tr.battery_current_a); reserve(tr.fuel_rate_g_s);
  tr.soc.reserve(n_stages + 1);
  double soc = soc0;
  int gear = initial_gear - 1;  // 0-based
  tr.soc.push_back(soc);
  for (int k = 0; k < n_stages; ++k) {
    const double voc = battery.OpenCircuitVoltage(soc);
    const double r_dis = battery.Resistance(soc, 1.0), r_chg = battery.Resistance(soc, -1.0);
    const double* j_next = ws.value(k + 1);
    const double* l_next = ws.level(k + 1);
    double best_cost = kDpInf, best_level = kDpInf;
    int best_gear = -1, best_control = -1;
    double best_current = 0;
    for (int s = -1; s <= 1; ++s) {
      const int h = gear + s;
      if (h < 0 || h >= n_gears) continue;
      const StageGear& sg = controls.gear(k, h);
      if (sg.num_controls == 0) continue;
      int chosen;
      double current;
      const double* jh = j_next + h * n_nodes;
      const double* lh = l_next + h * n_nodes;
      const DpCandidate c =
          level_set ? BestControl<true>(controls.fuel_g(k, h), controls.battery_power_w(k, h), sg.num_controls, jh,
                                        lh, grid, soc, voc, r_dis, r_chg, &chosen, &current)
                    : BestControl<false>(controls.fuel_g(k, h), controls.battery_power_w(k, h), sg.num_controls, jh,
                                         lh, grid, soc, voc, r_dis, r_chg, &chosen, &current);
      if (chosen < 0) continue;
      // The chosen control's own level (the node value carries the minimum).
      const double level = level_set ? DpInterpolate(lh, grid, soc - current * grid.soc_per_amp) : c.level;
      const double cost = c.cost + (s != 0 ? beta : 0.0);
      if (best_gear < 0 || DpBetter(cost, level, best_cost, best_level)) {
        best_cost = cost;
        best_level = level;
        best_gear = h;
        best_control = chosen;
        best_current = current;
      }
    }
    // The interpolated level set can be optimistic by ~1e-8 next to the
    // boundary (linear interpolation of a convex-ish L); a step whose best
    // level is within kForwardLevelSlack is taken, and the terminal
    // constraint is checked exactly at the end.
    if (best_gear < 0 || best_level > kForwardLevelSlack) {
      r->termination = DpTermination::kInfeasible;
      r->infeasible_stage = k;
      r->message = "forward pass: no feasible control at stage " + std::to_string(k) + " (t = " +
                   ShortestDouble(cycle.time_s[k]) + " s) from SOC " + FixedDouble(soc, 4) + " in gear " +
                   std::to_string(gear + 1) + " (grid too coarse near the boundary; refine soc_step)";
      return false;
    }
    const StageGear& sg = controls.gear(k, best_gear);
    const double tm = controls.motor_torque(k, best_gear)[best_control];
    const double fuel = controls.fuel_g(k, best_gear)[best_control];
    const double t_in = sg.input_torque_nm;
    tr.time_s.push_back(cycle.time_s[k]);
    tr.speed_mps.push_back(controls.mean_speed_mps(k));
    tr.gear.push_back(best_gear + 1);
    tr.shift.push_back(best_gear - gear);
    tr.input_speed_rad_s.push_back(sg.input_speed_rad_s);
    tr.input_torque_nm.push_back(t_in);
    tr.engine_torque_nm.push_back(t_in > 0 ? std::max(t_in - tm, 0.0) : 0.0);
    tr.engine_speed_rad_s.push_back(t_in > 0 && tr.engine_torque_nm.back() > 0 ? sg.engine_speed_rad_s : 0.0);
    tr.motor_torque_nm.push_back(tm);
    tr.brake_torque_nm.push_back(t_in < 0 ? t_in - tm : 0.0);
    tr.battery_power_w.push_back(controls.battery_power_w(k, best_gear)[best_control]);
    tr.battery_current_a.push_back(best_current);
    tr.fuel_rate_g_s.push_back(fuel / ts);
    r->fuel_g += fuel;
    if (grid.wear_g != nullptr) {
      r->wear_cost_g += InterpolateWearCost(grid.wear_g, grid.wear_last, grid.wear_inv_step, best_current);
    }
    r->shifts += std::abs(best_gear - gear);
    soc -= best_current * grid.soc_per_amp;
    tr.soc.push_back(soc);
    gear = best_gear;
  }
  r->final_soc = soc;
  if (soc < soc0 - kTerminalSocTolerance) {
    r->termination = DpTermination::kInfeasible;
    r->infeasible_stage = n_stages - 1;
    r->message = "forward pass ends at SOC " + FixedDouble(soc, 6) + " < SOC_0 = " + ShortestDouble(soc0) +
                 " (grid too coarse near the boundary; refine soc_step)";
    r->trajectory = DpTrajectory{};
    return false;
  }
  return true;
}

}  // namespace hevsize::engine
