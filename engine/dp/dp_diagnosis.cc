// Copyright 2026 The hevsize Authors.
#include "engine/dp/dp_diagnosis.h"

#include <algorithm>
#include <cmath>

#include "engine/common/check.h"
#include "engine/common/format.h"
#include "engine/dp/dp_solver.h"

namespace hevsize::engine {

bool DpStartIsFeasibleInGear(const DpWorkspace& ws, bool level_set, double soc0, int gear) {
  HEVSIZE_CHECK(gear >= 1 && gear <= ws.gears()) << "gear " << gear;
  const size_t at = static_cast<size_t>(gear - 1) * ws.nodes();
  const double start_level = DpInterpolate(ws.level(0) + at, ws.grid(), soc0);
  return level_set ? start_level <= 0 : DpInterpolate(ws.value(0) + at, ws.grid(), soc0) < kDpFeasibleCostLimit;
}

bool DpStartIsFeasible(const DpWorkspace& ws, bool level_set, double soc0) {
  return DpStartIsFeasibleInGear(ws, level_set, soc0, kDpInitialGear);
}

double DpStartCost(const DpWorkspace& ws, bool level_set, double soc0, int gear) {
  HEVSIZE_CHECK(gear >= 1 && gear <= ws.gears()) << "gear " << gear;
  const size_t at = static_cast<size_t>(gear - 1) * ws.nodes();
  const double* j = ws.value(0) + at;
  return level_set ? DpInterpolateCubic(j, ws.level(0) + at, ws.grid(), soc0) : DpInterpolate(j, ws.grid(), soc0);
}

int DpInitialGear(const DpWorkspace& ws, bool level_set, double soc0, const DriveCycle& cycle) {
  if (!DpStartsMoving(cycle)) return kDpInitialGear;
  int best = kDpInitialGear;
  double best_cost = kDpInf, best_level = kDpInf;
  for (int g = 1; g <= ws.gears(); ++g) {
    const double cost = DpStartCost(ws, level_set, soc0, g);
    const double* l = ws.level(0) + static_cast<size_t>(g - 1) * ws.nodes();
    const double level = level_set ? DpInterpolate(l, ws.grid(), soc0) : (cost < kDpFeasibleCostLimit ? -1.0 : 1.0);
    if (g == 1 || DpBetter(cost, level, best_cost, best_level)) {
      best = g;
      best_cost = cost;
      best_level = level;
    }
  }
  return best;
}

bool DpFeasibleSocBand(const DpWorkspace& ws, bool level_set, int k, double* low, double* high) {
  *low = kDpInf;
  *high = -kDpInf;
  const int n_gears = ws.gears(), n_nodes = ws.nodes();
  const double* value = ws.value(k);
  const double* level = ws.level(k);
  const std::vector<double>& soc = ws.node_soc();
  for (int g = 0; g < n_gears; ++g) {
    for (int i = 0; i < n_nodes; ++i) {
      const size_t at = static_cast<size_t>(g) * n_nodes + i;
      const bool ok = level_set ? level[at] <= 0 : value[at] < kDpFeasibleCostLimit;
      if (ok) {
        *low = std::min(*low, soc[i]);
        *high = std::max(*high, soc[i]);
      }
    }
  }
  return *low <= *high;
}

DpInfeasibility DiagnoseDpInfeasibility(const DpWorkspace& ws, bool level_set, double soc0, const DriveCycle& cycle) {
  DpInfeasibility out;
  const DpGrid& grid = ws.grid();
  double low, high;
  int stage = -1;
  for (int k = ws.stages() - 1; k >= 0; --k) {
    if (!DpFeasibleSocBand(ws, level_set, k, &low, &high)) {
      stage = k;
      break;
    }
  }
  out.stage = stage;
  if (stage >= 0) {
    const bool next_ok = DpFeasibleSocBand(ws, level_set, stage + 1, &low, &high);
    out.soc_low = next_ok ? low : std::nan("");
    out.soc_high = next_ok ? high : std::nan("");
    out.message = "no control is feasible at stage " + std::to_string(stage) + " (t = " +
                  ShortestDouble(cycle.time_s[stage]) + " s, v = " +
                  FixedDouble(ws.controls().mean_speed_mps(stage) * 3.6, 1) + " km/h) from any SOC in [" +
                  ShortestDouble(grid.soc_min) + ", " + ShortestDouble(grid.soc_max) + "]" +
                  (next_ok ? "; the feasible SOC band after it is [" + FixedDouble(low, 3) + ", " +
                                 FixedDouble(high, 3) + "]"
                           : "");
  } else {
    DpFeasibleSocBand(ws, level_set, 0, &low, &high);
    out.soc_low = low;
    out.soc_high = high;
    // From standstill the initial gear is fixed at 1 (model spec section 3).
    // When SOC_0 itself is feasible in another gear, that rule, not the
    // terminal constraint, is what fails (no shift sequence from gear 1
    // reaches a feasible end). A cycle that starts moving has tried every
    // initial gear (DpInitialGear): its terminal constraint is what fails.
    const bool moving = DpStartsMoving(cycle);
    std::string other_gears;
    int n_other = 0;
    for (int g = 1; g <= ws.gears() && !moving; ++g) {
      if (g == kDpInitialGear || !DpStartIsFeasibleInGear(ws, level_set, soc0, g)) continue;
      other_gears += (n_other++ > 0 ? ", " : "") + std::to_string(g);
    }
    if (n_other == 0) {
      out.message = "the terminal constraint SOC_N >= " + ShortestDouble(soc0) + " cannot be met from SOC_0 = " +
                    ShortestDouble(soc0) + (moving ? " in any initial gear" : " in gear 1") +
                    "; feasible initial SOC band [" + FixedDouble(low, 3) + ", " + FixedDouble(high, 3) + "]";
    } else {
      const StageControls& c = ws.controls();
      const int reachable = std::min(kDpInitialGear + 1, ws.gears());  // gears 1 .. reachable drive stage 0
      bool stage0_blocked = true;
      for (int g = kDpInitialGear; g <= reachable; ++g) {
        stage0_blocked = stage0_blocked && c.gear(0, g - 1).num_controls == 0;
      }
      const std::string initial = std::to_string(kDpInitialGear);
      const std::string gears_text =
          "gear " + initial + (reachable > kDpInitialGear ? " or " + std::to_string(reachable) : "");
      out.message = "no feasible start from SOC_0 = " + ShortestDouble(soc0) + " in gear " + initial +
                    ", the DP's initial gear (model spec section 3): " +
                    (stage0_blocked ? "stage 0 (t = " + ShortestDouble(cycle.time_s[0]) + " s, v = " +
                                          FixedDouble(c.mean_speed_mps(0) * 3.6, 1) + " km/h) has no control in " +
                                          gears_text
                                    : "no shift sequence from gear " + initial + " reaches a feasible end") +
                    "; SOC_0 would be feasible with initial gear" + (n_other > 1 ? "s " : " ") + other_gears;
    }
  }
  return out;
}

}  // namespace hevsize::engine
