// Copyright 2026 The hevsize Authors.
#include "engine/powertrain/battery_wear.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "engine/powertrain/model_parameters.h"

namespace hevsize::engine {
namespace {

// Model spec section 13.1 with the defaults, R*T = 8.314 * 298.15 =
// 2478.8191 J/mol:
//   A_EOL(c) = (20 / (B(c) * exp(-(31700 - 370.3 c) / 2478.8191)))^(1/0.55)
//   c = 0.5: B = 31630, exponent -(31700 - 185.15)/RT = -12.713611
//            A_EOL = (20 / (31630 * 3.0146e-6))^(1.81818) = 16 693.486 Ah
//   c = 2:   B = 21681, -(31700 - 740.6)/RT = -12.489664 -> 22 071.240 Ah
//            (the spec's "about 22 000 Ah ... at 2 C")
//   c = 6:   B = 12934, -(31700 - 2221.8)/RT = -11.892086 -> 19 049.957 Ah
//   c = 10:  B = 15512, -(31700 - 3703)/RT = -11.294508 -> 4 618.921 Ah
// (computed in double precision from the formula; tolerance 1e-6 relative).
TEST(BatteryWearTest, ThroughputToEndOfLifeAtTheTableCRates) {
  const BatteryWearParameters p;
  EXPECT_NEAR(CellThroughputToEndOfLifeAh(p, 0.5), 16693.485760382, 1e-6 * 16693.5);
  EXPECT_NEAR(CellThroughputToEndOfLifeAh(p, 2.0), 22071.240156472, 1e-6 * 22071.2);
  EXPECT_NEAR(CellThroughputToEndOfLifeAh(p, 6.0), 19049.957464735, 1e-6 * 19050.0);
  EXPECT_NEAR(CellThroughputToEndOfLifeAh(p, 10.0), 4618.921390413, 1e-6 * 4618.9);
}

TEST(BatteryWearTest, SeverityFactorIsLinearBetweenAndHeldOutsideThePoints) {
  const BatteryWearParameters p;
  // c = 1: B = 31630 + (1 - 0.5)/1.5 * (21681 - 31630) = 28 313.667 -> 17 824.927 Ah.
  EXPECT_NEAR(CellThroughputToEndOfLifeAh(p, 1.0), 17824.926599792, 1e-6 * 17825.0);
  // Below 0.5 C, B holds 31630 but the Arrhenius term still moves with c:
  // at c = 0.25 the exponent is -(31700 - 92.575)/RT, so A_EOL > A_EOL(0.5).
  EXPECT_GT(CellThroughputToEndOfLifeAh(p, 0.25), CellThroughputToEndOfLifeAh(p, 0.5));
  // Above 10 C, B holds 15512 and the exponent keeps rising: shorter life.
  EXPECT_LT(CellThroughputToEndOfLifeAh(p, 12.0), CellThroughputToEndOfLifeAh(p, 10.0));
}

// A hand-made profile in a 60 Ah pack (the baseline), Ts = 1 s:
//   10 s at +120 A (2 C discharge): a = 120/3600 * 2.2/60 = 1.2222e-3 Ah per stage,
//                                   dd = a / 22 071.240 = 5.53762e-8 each
//   20 s at -30 A (0.5 C charge):   a = 30/3600 * 2.2/60 = 3.0556e-4, dd = a / 16 693.486
//    5 s at 0 A:                    no damage
//    1 s at +600 A (10 C):          a = 6.1111e-3, dd = a / 4 618.921
//   d = 2.2429002e-6 (the same sum in double precision).
TEST(BatteryWearTest, DamageOfAHandMadeProfile) {
  const BatteryWearParameters p;
  std::vector<double> current(10, 120.0);
  current.insert(current.end(), 20, -30.0);
  current.insert(current.end(), 5, 0.0);
  current.push_back(600.0);
  EXPECT_NEAR(StageDamage(p, 120.0, 60.0, 1.0), 5.53762368384e-8, 1e-9 * 5.5e-8);
  EXPECT_EQ(StageDamage(p, 0.0, 60.0, 1.0), 0.0);
  EXPECT_EQ(StageDamage(p, -30.0, 60.0, 1.0), StageDamage(p, 30.0, 60.0, 1.0));  // charge wears as discharge
  const BatteryWear w = ComputeBatteryWear(p, current, 60.0, 1.0);
  EXPECT_NEAR(w.damage, 2.2429001742639e-6, 1e-9 * 2.24e-6);
  EXPECT_DOUBLE_EQ(w.peak_c_rate, 10.0);
  // RMS C-rate: sqrt((10*4 + 20*0.25 + 5*0 + 1*100) / 36) = sqrt(145/36) = 2.006932.
  EXPECT_NEAR(w.rms_c_rate, std::sqrt(145.0 / 36.0), 1e-12);
  // Throughput: (10*120 + 20*30 + 600) / 3600 = 2400/3600 = 0.666667 Ah; EFC = 0.666667/120.
  EXPECT_NEAR(w.throughput_ah, 2400.0 / 3600.0, 1e-12);
  EXPECT_NEAR(w.equivalent_full_cycles, 2400.0 / 3600.0 / 120.0, 1e-15);
}

TEST(BatteryWearTest, ASmallerPackAtTheSameCurrentWearsFaster) {
  // Half the capacity doubles the C-rate and the cell-normalized throughput.
  const BatteryWearParameters p;
  EXPECT_GT(StageDamage(p, 120.0, 30.0, 1.0), 2 * StageDamage(p, 120.0, 60.0, 1.0));
}

TEST(BatteryWearTest, CostTableInterpolatesTheExactDamage) {
  const BatteryWearParameters p;
  const double capacity = 60.0, i_max = 600.0, weight = 1e7;
  const WearCostTable t = MakeWearCostTable(p, capacity, 1.0, i_max, weight);
  ASSERT_EQ(t.cost_g.size(), static_cast<size_t>(kWearTableIntervals + 1));
  EXPECT_EQ(t.cost_g[0], 0.0);
  EXPECT_DOUBLE_EQ(t.inv_step_per_a, kWearTableIntervals / i_max);
  // Exact at the nodes; within 1e-4 relative between them away from the
  // kinks of B(c) (0.5, 2, 6 C = 30, 120, 360 A), 1e-3 next to them. The
  // error of linear interpolation is dc^2/8 * h''/h: at 5 A (0.083 C, below
  // the first kink, h = c*k*exp(0.2716 c)) (0.00977^2/8) * 0.543/0.083 = 7.8e-5.
  for (double amps : {5.0, 47.3, 100.0, 200.7, 299.9, 450.0, 599.0}) {
    const double exact = weight * StageDamage(p, amps, capacity, 1.0);
    const double table = InterpolateWearCost(t.cost_g.data(), kWearTableIntervals - 1, t.inv_step_per_a, -amps);
    EXPECT_NEAR(table, exact, 1e-4 * exact) << amps << " A";
  }
  for (double amps : {30.1, 119.9, 360.2}) {
    const double exact = weight * StageDamage(p, amps, capacity, 1.0);
    EXPECT_NEAR(InterpolateWearCost(t.cost_g.data(), kWearTableIntervals - 1, t.inv_step_per_a, amps), exact,
                1e-3 * exact)
        << amps << " A";
  }
  // At and beyond the table's end: its last entry.
  EXPECT_DOUBLE_EQ(InterpolateWearCost(t.cost_g.data(), kWearTableIntervals - 1, t.inv_step_per_a, i_max),
                   t.cost_g.back());
}

}  // namespace
}  // namespace hevsize::engine
