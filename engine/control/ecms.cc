// Copyright 2026 The hevsize Authors.
#include "engine/control/ecms.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "engine/common/check.h"
#include "engine/common/format.h"
#include "engine/dp/dp_backward_pass.h"
#include "engine/dp/dp_diagnosis.h"
#include "engine/dp/dp_grid.h"
#include "engine/dp/dp_workspace.h"

namespace hevsize::engine {
namespace {

Status RangeError(std::string_view prefix, const char* name, double v, const std::string& range) {
  return InvalidArgumentError(std::string(prefix) + name + " = " + ShortestDouble(v) + " violates " + range);
}

// The bracket and the false position never leave (0, kMaxS].
constexpr double kMaxS = 100.0;

}  // namespace

Status ValidateEcmsOptions(const EcmsOptions& o, std::string_view p) {
  if (!(o.s0 > 0 && o.s0 <= kMaxS)) return RangeError(p, "s0", o.s0, "0 < s0 <= 100");
  if (!(o.k_p >= 0 && o.k_p <= 1000)) return RangeError(p, "k_p", o.k_p, "0 <= k_p <= 1000");
  if (!(o.soc_tolerance > 0 && o.soc_tolerance <= 0.1)) {
    return RangeError(p, "soc_tolerance", o.soc_tolerance, "0 < soc_tolerance <= 0.1");
  }
  if (!(o.max_tuning_iterations >= 1 && o.max_tuning_iterations <= 200)) {
    return RangeError(p, "max_tuning_iterations", o.max_tuning_iterations, "1 <= max_tuning_iterations <= 200");
  }
  if (!(o.torque_controls >= 2 && o.torque_controls <= 1001)) {
    return RangeError(p, "torque_controls", o.torque_controls, "2 <= torque_controls <= 1001");
  }
  if (!(o.shift_penalty_g >= 0 && o.shift_penalty_g <= 1000)) {
    return RangeError(p, "shift_penalty_g", o.shift_penalty_g, "0 <= shift_penalty_g <= 1000");
  }
  return OkStatus();
}

ControlResult RunEcms(const Powertrain& pt, const DriveCycle& cycle, const EcmsOptions& o, double s0) {
  const Status valid = ValidateEcmsOptions(o);
  HEVSIZE_CHECK(valid.ok()) << valid.ToString();
  CausalRun run(pt, cycle, o.torque_controls);
  const StageControls& controls = run.controls();
  const double ts = pt.params().time_step_s;
  const double q_g = pt.params().engine.lower_heating_value_j_kg / 1000.0;
  const double soc_ref = pt.params().battery.soc_initial;
  for (int k = 0; k < run.stages(); ++k) {
    const double s = s0 + o.k_p * (soc_ref - run.soc());
    const double price = s * run.open_circuit_voltage() * ts / q_g;  // g per A of current
    double best = std::numeric_limits<double>::infinity();
    int best_gear = 0, best_control = -1;
    ControlStep best_step;
    const int g0 = run.gear();
    // The gears in the order of the ties: no shift first, then down, then up
    // (a moving start: every gear, no shift cost).
    int order[16];
    int n = 0;
    if (g0 > 0) {
      order[n++] = g0;
      order[n++] = g0 - 1;
      order[n++] = g0 + 1;
    } else {
      for (int g = 1; g <= run.gears() && n < 16; ++g) order[n++] = g;
    }
    for (int i = 0; i < n; ++i) {
      const int h = order[i];
      if (!run.GearAllowed(k, h)) continue;
      const double shift_cost = g0 > 0 && h != g0 ? o.shift_penalty_g : 0.0;
      const double* fuel = controls.fuel_g(k, h - 1);
      const int nc = controls.gear(k, h - 1).num_controls;
      for (int c = 0; c < nc; ++c) {
        const ControlStep step = run.Try(k, h, c);
        if (!step.feasible) continue;
        const double cost = fuel[c] + price * step.current_a + shift_cost;
        if (cost < best) {
          best = cost;
          best_gear = h;
          best_control = c;
          best_step = step;
        }
      }
    }
    if (best_control < 0) return run.Infeasible(k, "ecms");
    run.Drive(k, best_gear, best_control, best_step);
  }
  ControlResult r = run.Finish("ecms", s0);
  r.s0 = s0;
  r.k_p = o.k_p;
  return r;
}

DpOptions EcmsDpOptions(const EcmsOptions& o) {
  DpOptions d;
  d.torque_controls = o.torque_controls;
  d.shift_penalty_g = o.shift_penalty_g;
  return d;
}

EcmsCostate DpEquivalenceFactor(const Powertrain& pt, const DriveCycle& cycle, const DpOptions& dp) {
  const Status valid = ValidateDpOptions(dp);
  HEVSIZE_CHECK(valid.ok()) << valid.ToString();
  EcmsCostate out;
  DpWorkspace ws;
  ws.Prepare(pt, cycle, dp);
  RunDpBackwardPass(pt, cycle, dp, ws, nullptr);
  const bool level_set = dp.boundary == DpBoundaryMethod::kLevelSet;
  const double soc0 = pt.params().battery.soc_initial;
  const int gear = DpInitialGear(ws, level_set, soc0, cycle);
  out.initial_gear = gear;
  if (!DpStartIsFeasibleInGear(ws, level_set, soc0, gear)) {
    out.message = DiagnoseDpInfeasibility(ws, level_set, soc0, cycle).message;
    return out;
  }
  const DpGrid& grid = ws.grid();
  const double* level = ws.level(0) + static_cast<size_t>(gear - 1) * ws.nodes();
  auto feasible = [&](double soc) {
    if (soc < grid.soc_min || soc > grid.soc_max) return false;
    return level_set ? DpInterpolate(level, grid, soc) <= 0 : DpStartCost(ws, false, soc, gear) < kDpFeasibleCostLimit;
  };
  const double h = 2 * grid.step;
  const double lo = feasible(soc0 - h) ? soc0 - h : soc0;
  const double hi = feasible(soc0 + h) ? soc0 + h : soc0;
  if (!(hi > lo)) {
    out.message = "the DP's cost-to-go is feasible only at SOC_0 itself: no slope";
    return out;
  }
  out.dj_dsoc_g = (DpStartCost(ws, level_set, hi, gear) - DpStartCost(ws, level_set, lo, gear)) / (hi - lo);
  const double q_g = pt.params().engine.lower_heating_value_j_kg / 1000.0;
  out.s = -out.dj_dsoc_g * q_g / (pt.battery().OpenCircuitVoltage(soc0) * pt.battery().capacity_c());
  out.ok = true;
  return out;
}

ControlResult TuneEcms(const Powertrain& pt, const DriveCycle& cycle, const EcmsOptions& o) {
  const Status valid = ValidateEcmsOptions(o);
  HEVSIZE_CHECK(valid.ok()) << valid.ToString();
  const double soc0 = pt.params().battery.soc_initial;
  double start = o.s0;
  if (o.start_from_dp_costate) {
    const EcmsCostate c = DpEquivalenceFactor(pt, cycle, EcmsDpOptions(o));
    if (c.ok && c.s > 0 && c.s <= kMaxS) start = c.s;
  }
  int iterations = 0;
  ControlResult best;
  double best_error = std::numeric_limits<double>::infinity();
  // f(s) = SOC_N - SOC_0 of one run (at the stop when infeasible), kept best.
  auto f = [&](double s) {
    ControlResult r = RunEcms(pt, cycle, o, s);
    ++iterations;
    const double e = r.final_soc - soc0;
    const bool ok = r.status == ControlStatus::kOk;
    const bool best_ok = best.status == ControlStatus::kOk;
    if ((ok && !best_ok) || (ok == best_ok && std::abs(e) < best_error)) {
      best_error = std::abs(e);
      best = std::move(r);
    }
    return e;
  };
  auto done = [&](ControlResult r, ControlStatus status, const std::string& why) {
    if (status != ControlStatus::kOk) {
      r.status = status == ControlStatus::kNotChargeSustaining && r.status == ControlStatus::kInfeasible
                     ? ControlStatus::kInfeasible
                     : status;
      r.message = why + (r.status == ControlStatus::kInfeasible ? "; the closest run: " + r.message : "");
    }
    r.tuning_iterations = iterations;
    r.start_s0 = start;
    return r;
  };
  // Done when the run just made is within the tolerance and the kept run (the
  // one returned) is too: a run that stopped infeasible near SOC_0 does not
  // make an earlier feasible run far from it charge-sustaining.
  auto sustained = [&](double e) {
    return std::abs(e) <= o.soc_tolerance && best.status == ControlStatus::kOk &&
           std::abs(best.final_soc - soc0) <= o.soc_tolerance;
  };
  double a = start, fa = f(a);
  if (sustained(fa)) return done(best, ControlStatus::kOk, "");
  // Bracket: s moves up when SOC_N < SOC_0 (battery too cheap), down otherwise.
  const double dir = fa < 0 ? 1.0 : -1.0;
  double step = 0.05 * start, b = a, fb = fa;
  while (iterations < o.max_tuning_iterations) {
    b = std::clamp(a + dir * step, 1e-6, kMaxS);
    fb = f(b);
    if (sustained(fb)) return done(best, ControlStatus::kOk, "");
    if ((fb < 0) != (fa < 0)) break;
    a = b;
    fa = fb;
    if (b <= 1e-6 || b >= kMaxS) break;
    step *= 2;
  }
  auto fail = [&](const std::string& what) {
    return done(best, ControlStatus::kNotChargeSustaining,
                "ECMS tuning: " + what + " after " + std::to_string(iterations) + " runs; the closest: s0 = " +
                    FixedDouble(best.s0, 4) + ", SOC_N - SOC_0 = " + FixedDouble(best.delta_soc, 4) +
                    " (tolerance " + ShortestDouble(o.soc_tolerance) +
                    "; raise k_p, max_tuning_iterations or soc_tolerance)");
  };
  if ((fb < 0) == (fa < 0)) return fail("no s0 in (0, 100] changes the sign of SOC_N - SOC_0");
  // Illinois false position on [a, b], f(a) and f(b) of opposite signs.
  int side = 0;
  while (iterations < o.max_tuning_iterations && std::abs(b - a) > 1e-9 * std::max(1.0, std::abs(a))) {
    double c = (a * fb - b * fa) / (fb - fa);
    if (!(c > std::min(a, b) && c < std::max(a, b))) c = 0.5 * (a + b);
    const double fc = f(c);
    if (sustained(fc)) return done(best, ControlStatus::kOk, "");
    if ((fc < 0) == (fb < 0)) {
      b = c;
      fb = fc;
      if (side == -1) fa *= 0.5;
      side = -1;
    } else {
      a = c;
      fa = fc;
      if (side == 1) fb *= 0.5;
      side = 1;
    }
  }
  return fail("SOC_N(s0) jumps across the tolerance band");
}

}  // namespace hevsize::engine
