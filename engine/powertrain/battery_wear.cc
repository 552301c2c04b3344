// Copyright 2026 The hevsize Authors.
#include "engine/powertrain/battery_wear.h"

#include <algorithm>
#include <cmath>

#include "engine/common/check.h"

namespace hevsize::engine {

double CellThroughputToEndOfLifeAh(const BatteryWearParameters& p, double c_rate) {
  const double arrhenius =
      std::exp(-(p.activation_energy_j_mol - p.activation_energy_per_c_rate_j_mol * c_rate) /
               (p.gas_constant_j_mol_k * p.temperature_k));
  return std::pow(p.end_of_life_loss_percent / (p.severity_factor(c_rate) * arrhenius), 1.0 / p.throughput_exponent);
}

double StageDamage(const BatteryWearParameters& p, double current_a, double capacity_ah, double time_step_s) {
  const double amps = std::abs(current_a);
  if (amps == 0) return 0.0;
  const double c_rate = amps / capacity_ah;
  const double cell_ah = amps * time_step_s / 3600.0 * p.cell_capacity_ah / capacity_ah;
  return cell_ah / CellThroughputToEndOfLifeAh(p, c_rate);
}

BatteryWear ComputeBatteryWear(const BatteryWearParameters& p, const std::vector<double>& current_a,
                               double capacity_ah, double time_step_s) {
  HEVSIZE_CHECK(capacity_ah > 0 && time_step_s > 0) << "capacity " << capacity_ah << " Ah, step " << time_step_s;
  BatteryWear w;
  double sum_sq = 0;
  for (double i : current_a) {
    const double c = std::abs(i) / capacity_ah;
    w.damage += StageDamage(p, i, capacity_ah, time_step_s);
    w.peak_c_rate = std::max(w.peak_c_rate, c);
    sum_sq += c * c;
    w.throughput_ah += std::abs(i) * time_step_s / 3600.0;
  }
  w.rms_c_rate = current_a.empty() ? 0.0 : std::sqrt(sum_sq / static_cast<double>(current_a.size()));
  w.equivalent_full_cycles = w.throughput_ah / (2 * capacity_ah);
  return w;
}

WearCostTable MakeWearCostTable(const BatteryWearParameters& p, double capacity_ah, double time_step_s,
                                double max_current_a, double weight_g) {
  HEVSIZE_CHECK(capacity_ah > 0 && time_step_s > 0 && max_current_a > 0 && weight_g >= 0)
      << "capacity " << capacity_ah << " Ah, step " << time_step_s << " s, I_max " << max_current_a << " A, w "
      << weight_g << " g";
  WearCostTable t;
  const double step_a = max_current_a / kWearTableIntervals;
  t.inv_step_per_a = 1.0 / step_a;
  t.cost_g.resize(kWearTableIntervals + 1);
  for (int j = 0; j <= kWearTableIntervals; ++j) {
    t.cost_g[j] = weight_g * StageDamage(p, j * step_a, capacity_ah, time_step_s);
  }
  return t;
}

}  // namespace hevsize::engine
