// Copyright 2026 The hevsize Authors.
//
// Battery cycle wear, model spec section 13.1 (profile hevsize-2027): the
// Wang et al. (2011) graphite/LiFePO4 capacity-loss model, summed per stage
// by Miner's rule on throughput (as in Ebbesen, Elbert and Guzzella 2012).
//
//   Q_loss(c, A) = B(c) * exp(-(E_a - E_c*c) / (R*T)) * A^z         [%]
//   A_EOL(c)     = (Q_EOL / (B(c) * exp(-(E_a - E_c*c) / (R*T))))^(1/z)
//                  [Ah of one cell of cell_capacity_ah; about 22 000 Ah at 2 C]
//   c_k  = |I_k| / C_b                      C-rate of stage k [1/h]
//   a_k  = |I_k| * Ts/3600 * C_cell / C_b   cell-normalized throughput [Ah]
//   dd_k = a_k / A_EOL(c_k)                 damage of stage k [-]
//   d    = sum_k dd_k                       the share of the pack's life one pass uses
//
// with C_b the pack's capacity [Ah] (Battery::capacity_ah), Q_EOL =
// wear.end_of_life_loss_percent (20 %) and the constants of
// BatteryWearParameters (model_parameters.h). A stage at rest (I = 0) does no
// damage. Calendar ageing is left out (equal for all designs to first order).
//
// Pure functions of plain data; thread-safe.
#ifndef HEVSIZE_ENGINE_POWERTRAIN_BATTERY_WEAR_H_
#define HEVSIZE_ENGINE_POWERTRAIN_BATTERY_WEAR_H_

#include <vector>

#include "engine/powertrain/model_parameters.h"

namespace hevsize::engine {

// A_EOL(c) [Ah of one cell] at a constant C-rate c >= 0 (B is held constant
// below 0.5 C and above 10 C). Preconditions: `p` valid, c finite.
double CellThroughputToEndOfLifeAh(const BatteryWearParameters& p, double c_rate);

// dd of one stage: the damage of |current_a| [A] drawn from (or charged into)
// a pack of `capacity_ah` [Ah] for `time_step_s` [s]; 0 at zero current.
double StageDamage(const BatteryWearParameters& p, double current_a, double capacity_ah, double time_step_s);

// The wear of one pass of a cycle.
struct BatteryWear {
  double damage = 0;            // d [-]: the share of the pack's life used
  double peak_c_rate = 0;       // max_k |I_k| / C_b [1/h]
  double rms_c_rate = 0;        // sqrt(mean_k (I_k / C_b)^2) over every stage [1/h]
  double throughput_ah = 0;     // sum_k |I_k| Ts / 3600 [Ah of the pack]
  // throughput / (2 C_b): a full cycle is one full discharge and one full
  // charge [-].
  double equivalent_full_cycles = 0;
};

// The wear of the stage currents `current_a` [A] (one per stage of
// `time_step_s` [s]) in a pack of `capacity_ah` [Ah] > 0.
BatteryWear ComputeBatteryWear(const BatteryWearParameters& p, const std::vector<double>& current_a,
                               double capacity_ah, double time_step_s);

// The DP's wear cost as a table in |I| (model spec section 13.2): entry j is
// weight_g * StageDamage(j * step_a), j = 0 .. intervals, so that the DP's
// inner loop interpolates it linearly instead of evaluating exp and pow per
// candidate. weight_g is the fuel [g] whose price equals one pack (w of
// the spec); max_current_a the largest |I| the battery allows (the table
// holds its last value beyond). 1024 intervals over 10 C: the relative
// interpolation error is below 1e-4 away from the kinks of B(c) and below
// 1e-3 next to them (tests/engine/powertrain/battery_wear_test.cc); the
// reported damage is always the exact formula's.
struct WearCostTable {
  std::vector<double> cost_g;  // intervals + 1 entries
  double inv_step_per_a = 0;   // 1 / step_a [1/A]
};
inline constexpr int kWearTableIntervals = 1024;
WearCostTable MakeWearCostTable(const BatteryWearParameters& p, double capacity_ah, double time_step_s,
                                double max_current_a, double weight_g);

// The DP's interpolated wear cost [g] of a stage current [A] from `table`
// (the same arithmetic as the DP's kernels).
inline double InterpolateWearCost(const double* cost_g, int last_interval, double inv_step_per_a,
                                  double current_a) {
  double x = (current_a < 0 ? -current_a : current_a) * inv_step_per_a;
  int j = static_cast<int>(x);
  j = j < last_interval ? j : last_interval;
  double w = x - j;
  w = w < 1 ? w : 1.0;
  return cost_g[j] + w * (cost_g[j + 1] - cost_g[j]);
}

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_POWERTRAIN_BATTERY_WEAR_H_
