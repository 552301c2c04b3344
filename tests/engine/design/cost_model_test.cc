// Copyright 2026 The hevsize Authors.
#include "engine/design/cost_model.h"

#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/powertrain/design_variables.h"
#include "engine/powertrain/model_parameters.h"
#include "engine/powertrain/powertrain.h"
#include "tests/test_support.h"

namespace hevsize::engine {
namespace {

using ::hevsize::testing::IsOk;
using ::hevsize::testing::StatusIs;
using ::testing::HasSubstr;

// Model spec section 11 (defaults):
//   battery = 440 $/kWh * E_pack,   E_pack = 25*bat_num * 12.5 V * 60 Ah*bat_ah
//                                          = 18.75 kWh * bat_num*bat_ah
//   motor   = 23 $/kW * (94 kW*motorp) + 500 $
//   engine  = 50 $/kW * (155 kW*Vdscale) + 6250 $
//   retail  = 1.2 * (battery + motor + engine)
constexpr double kUsdTol = 1e-9;  // [$] double rounding of 5-digit sums only

DesignVariables HandDesign() {
  DesignVariables d;
  d.mot_tor = 1.5;
  d.mot_spd = 1.2;
  d.motorp = 1.2;
  d.vdscale = 0.9;
  d.sscale = 1.1;
  d.bat_num = 2.0;
  d.bat_ah = 1.5;
  d.i0 = 3.3;
  return d;
}

Powertrain MustCreate(const DesignVariables& d) {
  StatusOr<Powertrain> pt = Powertrain::Create(PaperModel(), d);
  HEVSIZE_CHECK(pt.ok()) << pt.status().message();
  return *std::move(pt);
}

TEST(CostParametersTest, DefaultsAreTheSpecSection11Table) {
  const CostParameters p;
  EXPECT_EQ(p.battery_usd_per_kwh, 440.0);
  EXPECT_EQ(p.motor_usd_per_kw, 23.0);
  EXPECT_EQ(p.motor_base_usd, 500.0);
  EXPECT_EQ(p.engine_usd_per_kw, 50.0);
  EXPECT_EQ(p.engine_base_usd, 6250.0);
  EXPECT_EQ(p.retail_markup, 1.2);
  EXPECT_EQ(p.first_year_distance_km, 59400.0);
  EXPECT_EQ(p.distance_factor_per_year, 0.923);
  EXPECT_EQ(p.life_years, 10);
  EXPECT_EQ(p.discount_rate_per_year, 0.03);
  EXPECT_EQ(p.diesel_usd_per_l, 0.83);
  EXPECT_THAT(ValidateCostParameters(p), IsOk());
}

TEST(ComponentCostTest, BaselineIsTheSpecsFigures) {
  // Spec: "Baseline: pack 18.75 kWh -> 8 250 $; motor 2 662 $; engine 14 000 $;
  // retail 29 894 $".
  //   pack    = 25 * 12.5 V * 60 Ah = 18 750 Wh = 18.75 kWh
  //   battery = 440 * 18.75         = 8250 $
  //   motor   = 23 * 94 + 500       = 2162 + 500  = 2662 $
  //   engine  = 50 * 155 + 6250     = 7750 + 6250 = 14000 $
  //   retail  = 1.2 * (8250 + 2662 + 14000) = 1.2 * 24912 = 29894.4 $
  const Powertrain pt = MustCreate(BaselineDesign());
  EXPECT_NEAR(pt.Figures().pack_energy_kwh, 18.75, 1e-12);
  const ComponentCost c = ComputeComponentCost(CostParameters{}, pt.Figures());
  EXPECT_NEAR(c.battery_usd, 8250.0, kUsdTol);
  EXPECT_NEAR(c.motor_usd, 2662.0, kUsdTol);
  EXPECT_NEAR(c.engine_usd, 14000.0, kUsdTol);
  EXPECT_NEAR(c.retail_usd, 29894.4, kUsdTol);
}

TEST(ComponentCostTest, HandComputedDesign) {
  // bat_num 2, bat_ah 1.5, motorp 1.2, Vdscale 0.9 (mot_tor 1.5, mot_spd 1.2,
  // Sscale 1.1, i0 3.3 cost nothing):
  //   pack    = 18.75 * 2 * 1.5 = 56.25 kWh;  battery = 440 * 56.25 = 24750 $
  //   Mp      = 94 * 1.2 = 112.8 kW;          motor   = 23 * 112.8 + 500 = 2594.4 + 500 = 3094.4 $
  //   P_e,max = 155 * 0.9 = 139.5 kW;         engine  = 50 * 139.5 + 6250 = 6975 + 6250 = 13225 $
  //   retail  = 1.2 * (24750 + 3094.4 + 13225) = 1.2 * 41069.4 = 49283.28 $
  const ComponentCost c = ComputeComponentCost(CostParameters{}, MustCreate(HandDesign()).Figures());
  EXPECT_NEAR(c.battery_usd, 24750.0, kUsdTol);
  EXPECT_NEAR(c.motor_usd, 3094.4, kUsdTol);
  EXPECT_NEAR(c.engine_usd, 13225.0, kUsdTol);
  EXPECT_NEAR(c.retail_usd, 49283.28, kUsdTol);
}

TEST(ComponentCostTest, MotorCostUsesMpNotThePeakPower) {
  // mot_tor 0.3, mot_spd 0.9: Mt*Ms = 180 N*m * 2160 rpm = 40.7 kW < Mp = 94 kW.
  // The spec prices "23 $/kW of Mp": motor = 23 * 94 + 500 = 2662 $ still.
  DesignVariables d;
  d.mot_tor = 0.3;
  d.mot_spd = 0.9;
  const Powertrain pt = MustCreate(d);
  ASSERT_LT(pt.Figures().motor_peak_power_kw, 41.0);
  EXPECT_NEAR(ComputeComponentCost(CostParameters{}, pt.Figures()).motor_usd, 2662.0, kUsdTol);
}

TEST(ComponentCostTest, UsesTheGivenPrices) {
  CostParameters p;
  p.battery_usd_per_kwh = 100.0;
  p.motor_usd_per_kw = 10.0;
  p.motor_base_usd = 0.0;
  p.engine_usd_per_kw = 20.0;
  p.engine_base_usd = 1000.0;
  p.retail_markup = 1.0;
  CostDrivers s;
  s.pack_energy_kwh = 10.0;
  s.motor_power_kw = 50.0;
  s.engine_power_kw = 100.0;
  // battery = 100*10 = 1000;  motor = 10*50 + 0 = 500;  engine = 20*100 + 1000 = 3000
  // retail  = 1.0 * 4500 = 4500 $
  const ComponentCost c = ComputeComponentCost(p, s);
  EXPECT_NEAR(c.battery_usd, 1000.0, kUsdTol);
  EXPECT_NEAR(c.motor_usd, 500.0, kUsdTol);
  EXPECT_NEAR(c.engine_usd, 3000.0, kUsdTol);
  EXPECT_NEAR(c.retail_usd, 4500.0, kUsdTol);
}

// The design-only sizes (no Powertrain) are bit-identical to the Figures a
// Powertrain reports, so the cost the Pareto study constrains is the cost the
// reports print.
TEST(CostDriversTest, CostDriversOfMatchesTheFiguresBitForBit) {
  std::vector<DesignVariables> designs = {BaselineDesign(), PaperOptimumDesign(), HandDesign()};
  for (int i = 0; i < kNumDesignVariables; ++i) {
    std::array<double, kNumDesignVariables> lo{}, hi{};
    for (int j = 0; j < kNumDesignVariables; ++j) {
      lo[j] = DesignVariableInfos()[j].lower;
      hi[j] = DesignVariableInfos()[j].upper;
    }
    designs.push_back(DesignVariables::FromArray(lo));
    designs.push_back(DesignVariables::FromArray(hi));
  }
  designs.push_back(DesignVariables{0.7, 1.3, 0.77, 1.13, 1.01, 1.37, 0.61, 3.9});
  for (const DesignVariables& d : designs) {
    SCOPED_TRACE(FormatDesign(d));
    const CostDrivers a = CostDriversOf(PaperModel(), d);
    const CostDrivers b = CostDriversFromFigures(MustCreate(d).Figures());
    EXPECT_EQ(a.pack_energy_kwh, b.pack_energy_kwh);
    EXPECT_EQ(a.motor_power_kw, b.motor_power_kw);
    EXPECT_EQ(a.engine_power_kw, b.engine_power_kw);
    EXPECT_EQ(ComputeComponentCost(CostParameters{}, PaperModel(), d).retail_usd,
              ComputeComponentCost(CostParameters{}, MustCreate(d).Figures()).retail_usd);
  }
}

TEST(RetailCostGradientTest, HandComputedAtTheHandDesign) {
  // d retail/d motorp  = 1.2 * 23 * 94           = 2594.4 $
  // d retail/d vdscale = 1.2 * 50 * 155          = 9300 $
  // d retail/d bat_num = 1.2 * 440 * 18.75 * bat_ah  = 9900 * 1.5 = 14850 $
  // d retail/d bat_ah  = 1.2 * 440 * 18.75 * bat_num = 9900 * 2   = 19800 $
  // mot_tor, mot_spd, sscale, i0: 0
  const std::array<double, kNumDesignVariables> g =
      RetailCostGradient(CostParameters{}, PaperModel(), HandDesign());
  const std::array<double, kNumDesignVariables> expected = {0.0, 0.0, 2594.4, 9300.0,
                                                            0.0, 14850.0, 19800.0, 0.0};
  for (int i = 0; i < kNumDesignVariables; ++i) {
    EXPECT_NEAR(g[i], expected[i], kUsdTol) << DesignVariableInfos()[i].name;
  }
}

// Central differences of the retail cost computed through Powertrain::Figures.
// Retail cost is linear in each variable separately (bilinear only in
// bat_num*bat_ah), so the central difference has no truncation error; what is
// left is rounding, ~1e-11 $ / 2h = 5e-8 $ at h = 1e-4.
TEST(RetailCostGradientTest, AgreesWithCentralDifferences) {
  const CostParameters p;
  const double h = 1e-4;
  // Interior designs only: x +- h must stay inside the bounds (Powertrain::Create).
  std::vector<DesignVariables> designs = {BaselineDesign(), HandDesign(),
                                          DesignVariables{0.7, 1.3, 0.77, 1.13, 1.01, 2.9, 0.6, 3.9},
                                          DesignVariables{1.63, 1.0, 0.883, 1.05, 1.0, 1.26, 0.55, 3.3}};
  for (const DesignVariables& d : designs) {
    SCOPED_TRACE(FormatDesign(d));
    const std::array<double, kNumDesignVariables> g = RetailCostGradient(p, PaperModel(), d);
    const std::array<double, kNumDesignVariables> x = d.ToArray();
    for (int i = 0; i < kNumDesignVariables; ++i) {
      std::array<double, kNumDesignVariables> xp = x, xm = x;
      xp[i] += h;
      xm[i] -= h;
      const double fp = ComputeComponentCost(p, MustCreate(DesignVariables::FromArray(xp)).Figures()).retail_usd;
      const double fm = ComputeComponentCost(p, MustCreate(DesignVariables::FromArray(xm)).Figures()).retail_usd;
      EXPECT_NEAR(g[i], (fp - fm) / (2 * h), 1e-5) << DesignVariableInfos()[i].name;
    }
  }
}

TEST(LifetimeFuelCostTest, HandComputedAt18999LitresPer100Km) {
  // fuel cost = sum_{y=0}^{9} 59400 * 0.923^y * (18.999/100) * 0.83 / 1.03^y
  //   y   D_y [km]     1.03^y     term [$]
  //   0   59400.000    1.000000   9366.886980   (= 59400 * 0.18999 * 0.83)
  //   1   54826.200    1.030000   8393.822022
  //   2   50604.583    1.060900   7521.842453
  //   3   46708.030    1.092727   6740.447169
  //   4   43111.511    1.125509   6040.225958
  //   5   39791.925    1.159274   5412.746174
  //   6   36727.947    1.194052   4850.451183
  //   7   33899.895    1.229874   4346.569361
  //   8   31289.603    1.266770   3895.032544
  //   9   28880.304    1.304773   3490.402950
  //   sum                         60058.426793 $
  // Check: a geometric series, q = 0.923/1.03 = 0.8961165;
  //   9366.88698 * (1 - q^10)/(1 - q) = 9366.88698 * 6.4117809 = 60058.4268 $.
  // Discounted distance: sum D_y/1.03^y = 380859.78395 km.
  const CostParameters p;
  EXPECT_NEAR(DiscountedLifetimeDistanceKm(p), 380859.78395, 1e-5);
  EXPECT_NEAR(LifetimeFuelCostUsd(p, 18.999), 60058.426793, 1e-6);
  // TCO of the baseline at that fuel = 29894.4 + 60058.426793 = 89952.826793 $.
  const ComponentCost c = ComputeComponentCost(p, MustCreate(BaselineDesign()).Figures());
  EXPECT_NEAR(TcoUsd(p, c, 18.999), 89952.826793, 1e-6);
  EXPECT_EQ(LifetimeFuelCostUsd(p, 0.0), 0.0);
}

// Model spec section 13.2 for a pack that lasts exactly 3.5 years of the
// default schedule (D_y of the table above, uniform within each year):
//   D_life = S(3.5) = 59400 + 54826.2 + 50604.583 + 0.5*46708.030 = 188 184.797 km
//   t_1 = 3.5;  t_2: S(t_2) = 376 369.595 km; S(8) = 365 070.094 km, so
//   t_2 = 8 + (376 369.595 - 365 070.094)/31 289.603 = 8.361126 years; t_3 would be
//   past S(10) = 425 240.0 km: two replacements.
//   cost   = 9900/1.03^3.5 + 9900/1.03^8.361126 = 8927.07 + 7732.09 = 16 659.160 $
//   f_L    = 425 240.0/188 184.797 - 2 = 0.259694
//   credit = 9900 * (1 - 0.259694) / 1.03^10 = 7329.03/1.343916 = 5453.489 $
//   net    = 11 205.671 $ (what the TCO adds)
TEST(PackReplacementTest, APackThatLastsThreeAndAHalfYears) {
  const CostParameters p;
  EXPECT_NEAR(CumulativeDistanceKm(p, 3.5), 188184.797469900, 1e-6);
  EXPECT_NEAR(CumulativeDistanceKm(p, 10.0), 425239.997237944, 1e-6);
  EXPECT_NEAR(TimeAtDistanceYears(p, 188184.797469900), 3.5, 1e-12);
  const PackReplacement r = ComputePackReplacement(p, 9900.0, 188184.797469900);
  EXPECT_NEAR(r.life_years, 3.5, 1e-12);
  ASSERT_EQ(r.replacements, 2);
  EXPECT_NEAR(r.times_years[0], 3.5, 1e-12);
  EXPECT_NEAR(r.times_years[1], 8.36112648360, 1e-9);
  EXPECT_NEAR(r.replacement_cost_usd, 16659.1596340, 1e-6);
  EXPECT_NEAR(r.used_fraction_at_end, 0.259693678529, 1e-9);
  EXPECT_NEAR(r.credit_usd, 5453.48854677, 1e-6);
  EXPECT_NEAR(r.net_usd, 11205.6710873, 1e-6);
}

TEST(PackReplacementTest, TheNetCostIsContinuousWhereAReplacementAppears) {
  // A replacement that appears at t_r -> L is offset by its own credit: the
  // net cost tends to 0 from both sides of D_life = S(L).
  const CostParameters p;
  const double total = CumulativeDistanceKm(p, p.life_years);
  const PackReplacement longer = ComputePackReplacement(p, 9900.0, total * (1 + 1e-9));
  const PackReplacement shorter = ComputePackReplacement(p, 9900.0, total * (1 - 1e-9));
  EXPECT_EQ(longer.replacements, 0);
  EXPECT_EQ(shorter.replacements, 1);
  EXPECT_NEAR(longer.net_usd, 0.0, 1e-3);
  EXPECT_NEAR(shorter.net_usd, 0.0, 1e-3);
  // A pack that outlives the truck by far is credited its unused share:
  // D_life = 2 S(L): f_L = 0.5, credit = 9900 * 0.5 / 1.03^10 = 3683.26 $.
  const PackReplacement half = ComputePackReplacement(p, 9900.0, 2 * total);
  EXPECT_EQ(half.replacements, 0);
  EXPECT_NEAR(half.net_usd, -9900.0 * 0.5 / std::pow(1.03, 10), 1e-9);
  // Beyond the life, the last year's distance (D_9 = 28 880.304 km) is held.
  EXPECT_NEAR(TimeAtDistanceYears(p, total + 59400 * std::pow(0.923, 9)), 11.0, 1e-12);
}

TEST(PackReplacementTest, TcoAddsTheNetReplacementCost) {
  // The baseline pack's retail price is 1.2 * 8250 = 9900 $; with a life of
  // 188 184.797 km the TCO at 18.999 L/100 km is 89 952.827 + 11 205.671 $.
  const CostParameters p;
  const ComponentCost c = ComputeComponentCost(p, MustCreate(BaselineDesign()).Figures());
  const TcoBreakdown t = ComputeTco(p, c, 18.999, 188184.797469900);
  ASSERT_TRUE(t.has_replacement);
  EXPECT_NEAR(t.replacement.pack_price_usd, 9900.0, 1e-9);
  EXPECT_NEAR(t.tco_usd, 89952.826793 + 11205.6710873, 1e-5);
  EXPECT_NEAR(t.fuel_cost_usd, 60058.426793, 1e-6);
  // No wear figure (hevsize-2026): the section 11 TCO.
  const TcoBreakdown none = ComputeTco(p, c, 18.999, 0.0);
  EXPECT_FALSE(none.has_replacement);
  EXPECT_NEAR(none.tco_usd, 89952.826793, 1e-6);
}

TEST(PackWearWeightTest, IsThePackPriceInGramsOfFuel) {
  // 1.2 * 440 $/kWh / (0.83 $/L / 832 g/L) = 528 / 9.97596e-4 = 529 272.289 g/kWh.
  EXPECT_NEAR(PackWearWeightGPerKwh(CostParameters{}, DefaultModel()), 529272.2891566, 1e-6);
  CostParameters free_fuel;
  free_fuel.diesel_usd_per_l = 0;
  EXPECT_EQ(PackWearWeightGPerKwh(free_fuel, DefaultModel()), 0.0);
}

TEST(LifetimeFuelCostTest, SimpleCases) {
  CostParameters p;
  p.life_years = 1;
  // One year, no discounting yet: 59400 * (10/100) * 0.83 = 4930.2 $.
  EXPECT_NEAR(LifetimeFuelCostUsd(p, 10.0), 4930.2, 1e-9);
  p.life_years = 10;
  p.distance_factor_per_year = 1.0;
  p.discount_rate_per_year = 0.0;
  p.diesel_usd_per_l = 1.0;
  // 10 equal years: 594000 km * (20/100) * 1 = 118800 $.
  EXPECT_NEAR(LifetimeFuelCostUsd(p, 20.0), 118800.0, 1e-8);
  // Two years, r = 10 %, no decline: 59400*0.2*1 * (1 + 1/1.1) = 11880 * 1.9090909 = 22680 $.
  p.life_years = 2;
  p.discount_rate_per_year = 0.1;
  EXPECT_NEAR(LifetimeFuelCostUsd(p, 20.0), 22680.0, 1e-8);
}

TEST(ValidateCostParametersTest, NamesTheFieldAndTheBound) {
  {
    CostParameters p;
    p.battery_usd_per_kwh = -1.0;
    EXPECT_THAT(ValidateCostParameters(p),
                StatusIs(StatusCode::kInvalidArgument,
                         "CostParameters.battery_usd_per_kwh = -1 must be in [0, 10000]"));
  }
  {
    CostParameters p;
    p.retail_markup = 0.5;
    EXPECT_THAT(ValidateCostParameters(p),
                StatusIs(StatusCode::kInvalidArgument, "CostParameters.retail_markup = 0.5 must be in [1, 3]"));
  }
  {
    CostParameters p;
    p.distance_factor_per_year = 0.0;
    EXPECT_THAT(ValidateCostParameters(p),
                StatusIs(StatusCode::kInvalidArgument,
                         "CostParameters.distance_factor_per_year = 0 must be in (0, 2]"));
  }
  {
    CostParameters p;
    p.life_years = 0;
    EXPECT_THAT(ValidateCostParameters(p),
                StatusIs(StatusCode::kInvalidArgument, "CostParameters.life_years = 0 must be in [1, 50]"));
  }
  {
    CostParameters p;
    p.discount_rate_per_year = 3.0;  // percent given where a fraction is meant
    EXPECT_THAT(ValidateCostParameters(p),
                StatusIs(StatusCode::kInvalidArgument,
                         "CostParameters.discount_rate_per_year = 3 must be in [0, 1]"));
  }
  {
    CostParameters p;
    p.diesel_usd_per_l = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THAT(ValidateCostParameters(p),
                StatusIs(StatusCode::kInvalidArgument, HasSubstr("CostParameters.diesel_usd_per_l = nan")));
  }
  {
    CostParameters p;
    p.first_year_distance_km = 2e6;
    EXPECT_THAT(ValidateCostParameters(p),
                StatusIs(StatusCode::kInvalidArgument,
                         "CostParameters.first_year_distance_km = 2e+06 must be in [0, 1000000]"));
  }
}

TEST(ValidateCostParametersTest, AFieldPrefixNamesTheFields) {
  CostParameters p;
  p.life_years = 51;
  EXPECT_EQ(ValidateCostParameters(p, "spec.cost.").message(), "spec.cost.life_years = 51 must be in [1, 50]");
  p = CostParameters{};
  p.motor_base_usd = -1;
  EXPECT_EQ(ValidateCostParameters(p, "spec.cost.").message(), "spec.cost.motor_base_usd = -1 must be in [0, 1000000]");
  p = CostParameters{};
  p.diesel_usd_per_l = 100.5;  // after life_years, in the second group of fields
  EXPECT_EQ(ValidateCostParameters(p, "c.").message(), "c.diesel_usd_per_l = 100.5 must be in [0, 100]");
}

TEST(LifetimeFuelCostDeathTest, ChecksTheFuelFigure) {
  EXPECT_DEATH(LifetimeFuelCostUsd(CostParameters{}, -1.0), "l_per_100km");
  EXPECT_DEATH(LifetimeFuelCostUsd(CostParameters{}, std::numeric_limits<double>::infinity()), "l_per_100km");
}

}  // namespace
}  // namespace hevsize::engine
