// Copyright 2026 The hevsize Authors.
//
// Component cost, lifetime fuel cost and total cost of ownership of a design:
// model spec section 11 (US dollars of 2022, NREL T3CO FY22 assumptions).
//
//   battery  = 440 $/kWh * E_pack                 E_pack = nominal pack energy [kWh]
//   motor    = 23 $/kW * Mp + 500 $               Mp = motorp * 94 kW (motor + power electronics)
//   engine   = 50 $/kW * P_e,max + 6 250 $        P_e,max = 155 kW * Vdscale (rated, as for DOH)
//   retail   = 1.2 * (battery + motor + engine)
//
//   fuel cost = sum_{y=0}^{L-1} D_y * (L/100 km)/100 * price / (1 + r)^y,
//               D_y = 59 400 km * 0.923^y,  L = 10 yr,  r = 3 %/yr,  price = 0.83 $/L
//   TCO       = retail + fuel cost          (maintenance equal for all designs, left out)
//
// With E_pack = 25*bat_num * 12.5 V * 60 Ah*bat_ah = 18.75 kWh * bat_num*bat_ah the
// baseline costs 8 250 $ (battery), 2 662 $ (motor), 14 000 $ (engine) and
// 29 894.40 $ retail. Mp is the motor's power scale (spec: "23 $/kW of Mp"),
// not the peak power min(Mp, Mt*Ms) used for DOH; the two agree at the
// baseline. Retail cost is linear in motorp and Vdscale and bilinear in
// bat_num*bat_ah; mot_tor, mot_spd, Sscale and i_0 do not change it.
//
// Used by the study (cost of every record, the kTco objective), the Pareto
// study (engine/design/pareto.h) and the API (api/convert.h SetMassAndCost,
// StudySpec.cost). Cost is not part of the model fingerprint: it prices DP
// results and never changes them.
//
// Usage:
//   const CostParameters cp;  // the spec's defaults
//   HEVSIZE_RETURN_IF_ERROR(ValidateCostParameters(cp));
//   const ComponentCost c = ComputeComponentCost(cp, powertrain.Figures());
//   const double tco = TcoUsd(cp, c, /*l_per_100km=*/18.999);
//   const auto grad = RetailCostGradient(cp, PaperModel(), design);  // d retail / d x
//
// Pure functions of plain data; thread-safe.
#ifndef HEVSIZE_ENGINE_DESIGN_COST_MODEL_H_
#define HEVSIZE_ENGINE_DESIGN_COST_MODEL_H_

#include <array>
#include <string_view>
#include <vector>

#include "engine/common/status.h"
#include "engine/powertrain/design_variables.h"
#include "engine/powertrain/model_parameters.h"
#include "engine/powertrain/powertrain.h"

namespace hevsize::engine {

// Prices, mileage, life and discount rate of model spec section 11, each a
// study input (StudySpec.cost, hevsize.v1.CostSettings) with the spec's default. Plain data;
// validate with ValidateCostParameters. The upper bounds only catch unit
// mistakes; they lie far outside any real value.
struct CostParameters {
  // HEV pack cost per kWh of nominal pack energy [$/kWh]. T3CO
  // ess_cost_dol_per_kwh. Range [0, 10 000].
  double battery_usd_per_kwh = 440.0;
  // Motor plus power electronics per kW of Mp [$/kW]. T3CO
  // pe_mc_cost_dol_per_kw. Range [0, 1000].
  double motor_usd_per_kw = 23.0;
  // Fixed part of the motor cost [$]. T3CO pe_mc_base_cost_dol. Range [0, 1e6].
  double motor_base_usd = 500.0;
  // Engine cost per kW of rated power P_e,max [$/kW]. T3CO
  // fc_ice_cost_dol_per_kw. Range [0, 1000].
  double engine_usd_per_kw = 50.0;
  // Fixed part of the engine cost [$]. T3CO fc_ice_base_cost_dol. Range [0, 1e6].
  double engine_base_usd = 6250.0;
  // Retail price over the sum of the parts [-]. T3CO markup_pct (20 %).
  // Range [1, 3].
  double retail_markup = 1.2;
  // Distance driven in the first year, D_0 [km]. T3CO vmt, Class 7.
  // Range [0, 1 000 000].
  double first_year_distance_km = 59400.0;
  // D_y+1 / D_y [-] (-7.7 %/yr). T3CO vmt. Range (0, 2].
  double distance_factor_per_year = 0.923;
  // Vehicle life L [years]: years y = 0 ... L-1 are summed. Range [1, 50].
  int life_years = 10;
  // Discount rate r [1/yr] (0.03 = 3 %/yr). T3CO discount_rate_pct_per_yr.
  // Range [0, 1].
  double discount_rate_per_year = 0.03;
  // Diesel price [$/L]. T3CO FuelPrices.csv, 2025. Range [0, 100].
  double diesel_usd_per_l = 0.83;
};

// OK when every field is finite and inside the range its comment gives;
// otherwise INVALID_ARGUMENT naming the first offending field and the bound,
// e.g. "CostParameters.retail_markup = 0.5 must be in [1, 3]". `field_prefix`
// names the fields instead of "CostParameters." (ValidateStudySpec: "spec.cost.").
Status ValidateCostParameters(const CostParameters& p, std::string_view field_prefix = "CostParameters.");

// The component sizes that cost depends on.
struct CostDrivers {
  double pack_energy_kwh = 0;  // nominal pack energy (ComponentFigures::pack_energy_kwh)
  double motor_power_kw = 0;   // Mp (ComponentFigures::motor_max_power_kw)
  double engine_power_kw = 0;  // P_e,max (ComponentFigures::engine_max_power_kw)
};

// The sizes of a design as Powertrain::Figures() reports them.
CostDrivers CostDriversFromFigures(const ComponentFigures& figures);

// The same sizes computed from the model and the design without building a
// Powertrain, by the same expressions as Battery, Motor and WillansEngine, so
// the result is bit-identical to CostDriversFromFigures(Powertrain::Create(
// model, design)->Figures()):
//   pack_energy_kwh = (modules*bat_num) * module_nominal_voltage_v * (module_capacity_ah*bat_ah) / 1000
//   motor_power_kw  = max_power_w*motorp / 1000
//   engine_power_kw = rated_power_w*vdscale / 1000
// Preconditions (not re-checked): `model` and `design` are valid.
CostDrivers CostDriversOf(const ModelParameters& model, const DesignVariables& design);

// Part costs before markup and the retail cost after it [$].
struct ComponentCost {
  double battery_usd = 0;  // battery_usd_per_kwh * pack_energy_kwh
  double motor_usd = 0;    // motor_usd_per_kw * motor_power_kw + motor_base_usd
  double engine_usd = 0;   // engine_usd_per_kw * engine_power_kw + engine_base_usd
  double retail_usd = 0;   // retail_markup * (battery_usd + motor_usd + engine_usd)
};

// Preconditions (not re-checked): `p` passes ValidateCostParameters; the sizes
// are finite and >= 0.
ComponentCost ComputeComponentCost(const CostParameters& p, const CostDrivers& sizes);
// ComputeComponentCost(p, CostDriversFromFigures(figures)).
ComponentCost ComputeComponentCost(const CostParameters& p, const ComponentFigures& figures);
// ComputeComponentCost(p, CostDriversOf(model, design)).
ComponentCost ComputeComponentCost(const CostParameters& p, const ModelParameters& model,
                                   const DesignVariables& design);

// sum_{y=0}^{L-1} D_0 * factor^y / (1 + r)^y [km]: the discounted lifetime
// distance (380 859.78 km with the defaults), so that
// LifetimeFuelCostUsd = this * (l_per_100km / 100) * diesel_usd_per_l.
double DiscountedLifetimeDistanceKm(const CostParameters& p);

// The spec's discounted lifetime fuel cost [$] of a design that uses
// `l_per_100km` [L/100 km]; HEVSIZE_CHECKs that it is finite and >= 0 (an
// infeasible design has no fuel figure: do not ask for its cost). Linear in
// l_per_100km. 60 058.43 $ at 18.999 L/100 km with the defaults.
double LifetimeFuelCostUsd(const CostParameters& p, double l_per_100km);

// TCO = cost.retail_usd + LifetimeFuelCostUsd(p, l_per_100km) +
// replacement_net_usd [$]; replacement_net_usd is PackReplacement::net_usd
// under hevsize-2027 (model spec section 13.2) and 0 under the other profiles.
double TcoUsd(const CostParameters& p, const ComponentCost& cost, double l_per_100km,
              double replacement_net_usd = 0.0);

// ---- Pack replacement, model spec section 13.2 (profile hevsize-2027).
// The mileage schedule D_y = D_0 * factor^y is uniform within each year y,
// so the cumulative distance S(t) at a fractional time t [years] is
// sum_{y < floor(t)} D_y + (t - floor(t)) * D_floor(t). Beyond the life L the
// distance of year L-1 is held (a choice of hevsize: the spec's schedule
// ends at L; it only matters for a pack that outlives the truck, whose life
// in years it extends), so every pack life has a finite time.

// S(t) [km] for t >= 0 [years].
double CumulativeDistanceKm(const CostParameters& p, double t_years);
// The t [years] at which S(t) = distance_km >= 0 (the inverse of S).
double TimeAtDistanceYears(const CostParameters& p, double distance_km);

struct PackReplacement {
  double pack_price_usd = 0;       // P_b: the retail battery price (markup * battery_usd)
  double life_km = 0;              // D_life: the km one pack lasts
  double life_years = 0;           // t_1 = TimeAtDistanceYears(D_life): the first pack's life
  // t_r = TimeAtDistanceYears(r * D_life) for every t_r < L, increasing.
  std::vector<double> times_years;
  int replacements = 0;            // times_years.size()
  double replacement_cost_usd = 0; // sum_r P_b / (1 + r)^t_r
  double used_fraction_at_end = 0; // f_L: S(L)/D_life - replacements, in [0, 1]
  double credit_usd = 0;           // P_b * (1 - f_L) / (1 + r)^L
  double net_usd = 0;              // replacement_cost_usd - credit_usd (what the TCO adds)
};

// The replacement schedule of a pack of retail price `pack_price_usd` [$]
// >= 0 that lasts `life_km` [km] > 0 (finite), and its discounted cost. A pack
// that outlives the truck (life_km > S(L)) has no replacement and a credit of
// the unused share of the first pack: its net cost is negative, and it tends
// to 0 as the life tends to S(L) from above, as the TCO needs (continuous in
// the design). Preconditions: `p` valid.
PackReplacement ComputePackReplacement(const CostParameters& p, double pack_price_usd, double life_km);

// The TCO of a feasible design and its parts [$]: retail + fuel +
// replacement.net_usd. The replacement is computed when `battery_life_km`
// > 0 (a DP outcome with wear, hevsize-2027: DpOutcome::battery_life_km),
// with the pack price markup * battery_usd; otherwise it is empty (all zero,
// the TCO of section 11). Preconditions: l_per_100km finite and >= 0.
struct TcoBreakdown {
  double retail_usd = 0;
  double fuel_cost_usd = 0;
  bool has_replacement = false;
  PackReplacement replacement;
  double tco_usd = 0;
};
TcoBreakdown ComputeTco(const CostParameters& p, const ComponentCost& cost, double l_per_100km,
                        double battery_life_km);

// w of section 13.2 per kWh of pack [g of fuel per kWh]: the fuel whose
// price equals the retail price of one kWh of pack, markup *
// battery_usd_per_kwh / (diesel_usd_per_l / (1000 * fuel_density_kg_l)).
// 529 272 g/kWh with the defaults (0.832 kg/L, the model's density, rather
// than the spec's 0.835: the DP then prices fuel as the TCO's litres do).
// The TCO study's DP minimizes fuel + w * E_pack * damage
// (DpOptions::pack_wear_g_per_kwh). 0 when diesel_usd_per_l is 0 (no fuel
// price: the trade is undefined, the DP keeps the fuel objective).
double PackWearWeightGPerKwh(const CostParameters& p, const ModelParameters& model);

// The exact gradient of ComputeComponentCost(p, model, design).retail_usd
// with respect to the 8 scaled design variables, in the order of
// DesignVariableInfos() (mot_tor, mot_spd, motorp, vdscale, sscale, bat_num,
// bat_ah, i0) [$ per unit of the variable]:
//   d/d motorp  = markup * motor_usd_per_kw * max_power_w/1000
//   d/d vdscale = markup * engine_usd_per_kw * rated_power_w/1000
//   d/d bat_num = markup * battery_usd_per_kwh * E_1 * bat_ah
//   d/d bat_ah  = markup * battery_usd_per_kwh * E_1 * bat_num
//   others 0,   E_1 = modules * module_nominal_voltage_v * module_capacity_ah / 1000
//              (18.75 kWh, the baseline pack)
// With the defaults: 2 594.4 $, 9 300 $, 9 900 $ * bat_ah, 9 900 $ * bat_num.
// Same preconditions as ComputeComponentCost.
std::array<double, kNumDesignVariables> RetailCostGradient(const CostParameters& p,
                                                           const ModelParameters& model,
                                                           const DesignVariables& design);

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_DESIGN_COST_MODEL_H_
