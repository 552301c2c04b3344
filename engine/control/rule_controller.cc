// Copyright 2026 The hevsize Authors.
#include "engine/control/rule_controller.h"

#include <cmath>
#include <cstdlib>
#include <limits>

namespace hevsize::engine {
namespace {

// The feasible control of gear g at stage k nearest to `share` of T_in
// (-1: none); *step its battery step.
int NearestControl(const CausalRun& run, const RuleMaps& maps, int k, int g, ControlStep* step) {
  const StageControls& controls = run.controls();
  const StageGear& sg = controls.gear(k, g - 1);
  const double t_in = sg.input_torque_nm;
  double share = 0;
  if (std::abs(t_in) > 0) {
    share = maps.split.Lookup(t_in * sg.input_speed_rad_s / 1000.0, run.soc());
    if (t_in > 0) share += maps.soc_gain * (run.soc() - maps.soc_ref);
  }
  const double target = share * t_in;
  const double* tm = controls.motor_torque(k, g - 1);
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (int c = 0; c < sg.num_controls; ++c) {
    const double d = std::abs(tm[c] - target);
    if (d >= best_d) continue;
    const ControlStep s = run.Try(k, g, c);
    if (!s.feasible) continue;
    best = c;
    best_d = d;
    *step = s;
  }
  return best;
}

}  // namespace

ControlResult RunRules(const Powertrain& pt, const DriveCycle& cycle, const RuleMaps& maps, int torque_controls) {
  CausalRun run(pt, cycle, torque_controls);
  const StageControls& controls = run.controls();
  const double h = maps.shift.hysteresis_kmh;
  for (int k = 0; k < run.stages(); ++k) {
    const double v = 3.6 * controls.mean_speed_mps(k);
    const double tw = controls.wheel_torque_nm(k);
    const int g0 = run.gear();
    int want;
    if (g0 == 0) {
      want = maps.shift.Lookup(v, tw);
    } else if (g0 < run.gears() && maps.shift.Lookup(v - h, tw) > g0) {
      want = g0 + 1;
    } else if (g0 > 1 && maps.shift.Lookup(v + h, tw) < g0) {
      want = g0 - 1;
    } else {
      want = g0;
    }
    // The wanted gear, else the nearest allowed one with a feasible control.
    int gear = 0, control = -1;
    ControlStep step;
    for (int d = 0; d < run.gears() && control < 0; ++d) {
      const int candidates[2] = {want - d, want + d};
      for (int i = 0; i < (d == 0 ? 1 : 2); ++i) {
        const int g = candidates[i];
        if (control >= 0 || !run.GearAllowed(k, g)) continue;
        ControlStep s;
        const int c = NearestControl(run, maps, k, g, &s);
        if (c < 0) continue;
        gear = g;
        control = c;
        step = s;
      }
    }
    if (control < 0) return run.Infeasible(k, "rules");
    run.Drive(k, gear, control, step);
  }
  return run.Finish("rules", 0.0);
}

}  // namespace hevsize::engine
