// Copyright 2026 The hevsize Authors.
#include "engine/design/cost_model.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <string_view>

#include "engine/common/check.h"
#include "engine/common/range_check.h"

namespace hevsize::engine {
Status ValidateCostParameters(const CostParameters& p, std::string_view field_prefix) {
  // In declaration order; life_years (an int) is checked in its place.
  HEVSIZE_RETURN_IF_ERROR(CheckRanges(
      field_prefix,
      {
          {"battery_usd_per_kwh", p.battery_usd_per_kwh, 0.0, false, 10000.0, "[0, 10000]"},
          {"motor_usd_per_kw", p.motor_usd_per_kw, 0.0, false, 1000.0, "[0, 1000]"},
          {"motor_base_usd", p.motor_base_usd, 0.0, false, 1e6, "[0, 1000000]"},
          {"engine_usd_per_kw", p.engine_usd_per_kw, 0.0, false, 1000.0, "[0, 1000]"},
          {"engine_base_usd", p.engine_base_usd, 0.0, false, 1e6, "[0, 1000000]"},
          {"retail_markup", p.retail_markup, 1.0, false, 3.0, "[1, 3]"},
          {"first_year_distance_km", p.first_year_distance_km, 0.0, false, 1e6, "[0, 1000000]"},
          {"distance_factor_per_year", p.distance_factor_per_year, 0.0, true, 2.0, "(0, 2]"},
      }));
  if (p.life_years < 1 || p.life_years > 50) {
    return InvalidArgumentError(std::string(field_prefix) + "life_years = " + std::to_string(p.life_years) +
                                " must be in [1, 50]");
  }
  return CheckRanges(field_prefix,
                     {
                         {"discount_rate_per_year", p.discount_rate_per_year, 0.0, false, 1.0, "[0, 1]"},
                         {"diesel_usd_per_l", p.diesel_usd_per_l, 0.0, false, 100.0, "[0, 100]"},
                     });
}

CostDrivers CostDriversFromFigures(const ComponentFigures& figures) {
  CostDrivers d;
  d.pack_energy_kwh = figures.pack_energy_kwh;
  d.motor_power_kw = figures.motor_max_power_kw;
  d.engine_power_kw = figures.engine_max_power_kw;
  return d;
}

CostDrivers CostDriversOf(const ModelParameters& model, const DesignVariables& design) {
  // The expressions of Battery::energy_kwh, Motor::max_power_w and
  // WillansEngine::max_power_w, in the same order (bit-identical).
  const double modules = model.battery.modules * design.bat_num;
  const double capacity_ah = model.battery.module_capacity_ah * design.bat_ah;
  const double nominal_voltage_v = modules * model.battery.module_nominal_voltage_v;
  CostDrivers d;
  d.pack_energy_kwh = nominal_voltage_v * capacity_ah / 1000.0;
  d.motor_power_kw = model.motor.max_power_w * design.motorp / 1000.0;
  d.engine_power_kw = model.engine.rated_power_w * design.vdscale / 1000.0;
  return d;
}

ComponentCost ComputeComponentCost(const CostParameters& p, const CostDrivers& sizes) {
  ComponentCost c;
  c.battery_usd = p.battery_usd_per_kwh * sizes.pack_energy_kwh;
  c.motor_usd = p.motor_usd_per_kw * sizes.motor_power_kw + p.motor_base_usd;
  c.engine_usd = p.engine_usd_per_kw * sizes.engine_power_kw + p.engine_base_usd;
  c.retail_usd = p.retail_markup * (c.battery_usd + c.motor_usd + c.engine_usd);
  return c;
}

ComponentCost ComputeComponentCost(const CostParameters& p, const ComponentFigures& figures) {
  return ComputeComponentCost(p, CostDriversFromFigures(figures));
}

ComponentCost ComputeComponentCost(const CostParameters& p, const ModelParameters& model,
                                   const DesignVariables& design) {
  return ComputeComponentCost(p, CostDriversOf(model, design));
}

double DiscountedLifetimeDistanceKm(const CostParameters& p) {
  double distance_km = p.first_year_distance_km;  // D_y
  double discount = 1.0;                          // (1 + r)^y
  double sum_km = 0.0;
  for (int y = 0; y < p.life_years; ++y) {
    sum_km += distance_km / discount;
    distance_km *= p.distance_factor_per_year;
    discount *= 1.0 + p.discount_rate_per_year;
  }
  return sum_km;
}

double LifetimeFuelCostUsd(const CostParameters& p, double l_per_100km) {
  HEVSIZE_CHECK(std::isfinite(l_per_100km) && l_per_100km >= 0.0)
      << "l_per_100km = " << l_per_100km << " must be finite and >= 0";
  return DiscountedLifetimeDistanceKm(p) * (l_per_100km / 100.0) * p.diesel_usd_per_l;
}

double TcoUsd(const CostParameters& p, const ComponentCost& cost, double l_per_100km, double replacement_net_usd) {
  return cost.retail_usd + LifetimeFuelCostUsd(p, l_per_100km) + replacement_net_usd;
}

namespace {
// D_y [km] of year y >= 0, the last year's held beyond the life.
double YearDistanceKm(const CostParameters& p, int y) {
  return p.first_year_distance_km * std::pow(p.distance_factor_per_year, std::min(y, p.life_years - 1));
}
}  // namespace

double CumulativeDistanceKm(const CostParameters& p, double t_years) {
  HEVSIZE_CHECK(t_years >= 0 && std::isfinite(t_years)) << "t = " << t_years;
  double sum = 0;
  int y = 0;
  for (; y + 1 <= t_years; ++y) sum += YearDistanceKm(p, y);
  return sum + (t_years - y) * YearDistanceKm(p, y);
}

double TimeAtDistanceYears(const CostParameters& p, double distance_km) {
  HEVSIZE_CHECK(distance_km >= 0 && std::isfinite(distance_km)) << "distance = " << distance_km;
  HEVSIZE_CHECK(p.first_year_distance_km > 0) << "no distance is driven";
  double left = distance_km;
  int y = 0;
  // Whole years first; from the life on, every year is D_{L-1}.
  for (; y < p.life_years; ++y) {
    const double d = YearDistanceKm(p, y);
    if (left <= d) return y + left / d;
    left -= d;
  }
  const double d = YearDistanceKm(p, y);
  return y + left / d;
}

PackReplacement ComputePackReplacement(const CostParameters& p, double pack_price_usd, double life_km) {
  HEVSIZE_CHECK(life_km > 0 && std::isfinite(life_km) && pack_price_usd >= 0)
      << "life " << life_km << " km, price " << pack_price_usd << " $";
  PackReplacement r;
  r.pack_price_usd = pack_price_usd;
  r.life_km = life_km;
  r.life_years = TimeAtDistanceYears(p, life_km);
  const double life = p.life_years;
  const double total_km = CumulativeDistanceKm(p, life);
  const double growth = 1.0 + p.discount_rate_per_year;
  for (int n = 1; n * life_km < total_km; ++n) {
    const double t = TimeAtDistanceYears(p, n * life_km);
    if (!(t < life)) break;
    r.times_years.push_back(t);
    r.replacement_cost_usd += pack_price_usd / std::pow(growth, t);
  }
  r.replacements = static_cast<int>(r.times_years.size());
  r.used_fraction_at_end = std::clamp(total_km / life_km - r.replacements, 0.0, 1.0);
  r.credit_usd = pack_price_usd * (1.0 - r.used_fraction_at_end) / std::pow(growth, life);
  r.net_usd = r.replacement_cost_usd - r.credit_usd;
  return r;
}

TcoBreakdown ComputeTco(const CostParameters& p, const ComponentCost& cost, double l_per_100km,
                        double battery_life_km) {
  TcoBreakdown t;
  t.retail_usd = cost.retail_usd;
  t.fuel_cost_usd = LifetimeFuelCostUsd(p, l_per_100km);
  if (battery_life_km > 0 && std::isfinite(battery_life_km)) {
    t.has_replacement = true;
    t.replacement = ComputePackReplacement(p, p.retail_markup * cost.battery_usd, battery_life_km);
  }
  t.tco_usd = TcoUsd(p, cost, l_per_100km, t.replacement.net_usd);
  return t;
}

double PackWearWeightGPerKwh(const CostParameters& p, const ModelParameters& model) {
  if (!(p.diesel_usd_per_l > 0)) return 0.0;
  const double usd_per_g = p.diesel_usd_per_l / (1000.0 * model.engine.fuel_density_kg_l);
  return p.retail_markup * p.battery_usd_per_kwh / usd_per_g;
}

std::array<double, kNumDesignVariables> RetailCostGradient(const CostParameters& p,
                                                           const ModelParameters& model,
                                                           const DesignVariables& design) {
  // E_1: nominal energy of the baseline pack [kWh] (bat_num = bat_ah = 1).
  const double e1_kwh =
      model.battery.modules * model.battery.module_nominal_voltage_v * model.battery.module_capacity_ah / 1000.0;
  DesignVariables g;  // By name, so that the order is DesignVariableInfos()'s.
  g.mot_tor = 0.0;
  g.mot_spd = 0.0;
  g.motorp = p.retail_markup * p.motor_usd_per_kw * model.motor.max_power_w / 1000.0;
  g.vdscale = p.retail_markup * p.engine_usd_per_kw * model.engine.rated_power_w / 1000.0;
  g.sscale = 0.0;
  g.bat_num = p.retail_markup * p.battery_usd_per_kwh * e1_kwh * design.bat_ah;
  g.bat_ah = p.retail_markup * p.battery_usd_per_kwh * e1_kwh * design.bat_num;
  g.i0 = 0.0;
  return g.ToArray();
}

}  // namespace hevsize::engine
