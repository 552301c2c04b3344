// Copyright 2026 The hevsize Authors.
#include "engine/dp/dp_diagnosis.h"

#include <algorithm>
#include <cmath>

#include "engine/common/format.h"

namespace hevsize::engine {

bool DpStartIsFeasible(const DpWorkspace& ws, bool level_set, double soc0) {
  const double start_level = DpInterpolate(ws.level(0), ws.grid(), soc0);
  return level_set ? start_level <= 0 : DpInterpolate(ws.value(0), ws.grid(), soc0) < kDpFeasibleCostLimit;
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
    out.message = "the terminal constraint SOC_N >= " + ShortestDouble(soc0) + " cannot be met from SOC_0 = " +
                  ShortestDouble(soc0) + " in gear 1; feasible initial SOC band [" + FixedDouble(low, 3) + ", " +
                  FixedDouble(high, 3) + "]";
  }
  return out;
}

}  // namespace hevsize::engine
