// Copyright 2026 The hevsize Authors.
//
// hevsize-engine performance | cycle-stats | fit-engine.
#include <iostream>

#include "tools/hevsize_engine/commands.h"

#include <cmath>
#include "engine/common/format.h"
#include "engine/cycle/builtin_cycle.h"
#include "engine/design/cost_model.h"
#include "engine/powertrain/performance.h"
#include "engine/powertrain/powertrain.h"
#include "engine/powertrain/willans_fit.h"
#include "engine/report/reports.h"

namespace hevsize::tool {

using engine::DesignVariables;
using engine::ParseDesignArgument;
using namespace report;

int Fail(const Status& s) {
  std::cerr << "hevsize-engine: " << s.message() << "\n";
  return kExitBadInput;
}

StatusOr<engine::DriveCycle> LoadCycle(const std::string& spec, const engine::ModelParameters& params) {
  engine::DriveCycle cycle;
  if (spec.empty() || spec == "builtin" || spec == engine::kBuiltinCycleName) {
    cycle = engine::BuiltinUrbanDeliveryCycle();
  } else {
    HEVSIZE_ASSIGN_OR_RETURN(cycle, engine::ReadCycleCsv(spec));
  }
  if (std::abs(cycle.time_step_s - params.time_step_s) > 1e-9 * params.time_step_s) {
    return InvalidArgumentError(cycle.source + ": time step " + ShortestDouble(cycle.time_step_s) +
                                " s differs from the model's Ts = " + ShortestDouble(params.time_step_s) +
                                " s; resample the cycle to " + ShortestDouble(params.time_step_s) + " s");
  }
  // Plausibility warnings do not stop the command (docs/reference/drive-cycle-csv.md#warnings).
  for (const std::string& w : engine::CycleWarnings(cycle)) {
    std::cerr << "hevsize-engine: warning: " << cycle.source << ": " << w << "\n";
  }
  return cycle;
}

void SetCostJson(const engine::ModelParameters& params, const engine::DesignVariables& design, double l_per_100km,
                 Json* j, double battery_life_km) {
  const engine::CostParameters prices;  // the spec's defaults
  const engine::ComponentCost c = engine::ComputeComponentCost(prices, params, design);
  Json cost = Json::Object();
  cost.Set("battery", c.battery_usd);
  cost.Set("motor", c.motor_usd);
  cost.Set("engine", c.engine_usd);
  cost.Set("retail", c.retail_usd);
  j->Set("cost_usd", std::move(cost));
  if (std::isfinite(l_per_100km) && l_per_100km >= 0) {
    const engine::TcoBreakdown tco = engine::ComputeTco(prices, c, l_per_100km, battery_life_km);
    j->Set("fuel_cost_usd", tco.fuel_cost_usd);
    if (tco.has_replacement) j->Set("battery_replacement", ReplacementJson(tco.replacement));
    j->Set("tco_usd", tco.tco_usd);
  }
}

Json ReplacementJson(const engine::PackReplacement& r) {
  Json j = Json::Object();
  j.Set("pack_price_usd", r.pack_price_usd);
  j.Set("life_km", r.life_km);
  j.Set("life_years", r.life_years);
  j.Set("replacements", r.replacements);
  Json times = Json::Array();
  for (double t : r.times_years) times.push_back(t);
  j.Set("times_years", std::move(times));
  j.Set("replacement_cost_usd", r.replacement_cost_usd);
  j.Set("used_fraction_at_end", r.used_fraction_at_end);
  j.Set("credit_usd", r.credit_usd);
  j.Set("net_usd", r.net_usd);
  return j;
}

Json BatteryWearJson(const engine::CycleFuel& w) {
  Json j = Json::Object();
  j.Set("damage", w.battery_damage);
  j.Set("damage_per_100km", w.battery_damage_per_100km);
  const double life_km = w.battery_damage_per_100km > 0 ? 100 / w.battery_damage_per_100km : 0.0;
  j.Set("life_km", life_km);
  if (life_km > 0) j.Set("life_years", engine::TimeAtDistanceYears(engine::CostParameters{}, life_km));
  j.Set("peak_c_rate", w.peak_c_rate);
  j.Set("rms_c_rate", w.rms_c_rate);
  j.Set("throughput_ah", w.battery_throughput_ah);
  j.Set("equivalent_full_cycles", w.equivalent_full_cycles);
  if (life_km > 0) {
    j.Set("lifetime_equivalent_full_cycles",
          w.equivalent_full_cycles / w.distance_km *
              engine::CumulativeDistanceKm(engine::CostParameters{}, engine::CostParameters{}.life_years));
  }
  return j;
}

std::string BatteryWearText(const engine::CycleFuel& w) {
  const Json j = BatteryWearJson(w);
  const double life_km = j["life_km"].number();
  std::string s = "  battery wear  " + FixedDouble(w.battery_damage_per_100km * 1e6, 3) +
                  " ppm of the pack's life per 100 km; peak " + FixedDouble(w.peak_c_rate, 2) + " C, RMS " +
                  FixedDouble(w.rms_c_rate, 2) + " C, " + FixedDouble(w.equivalent_full_cycles, 3) +
                  " equivalent full cycles per pass\n";
  if (life_km > 0) {
    s += "  pack life     " + FixedDouble(life_km, 0) + " km, " + FixedDouble(j["life_years"].number(), 2) +
         " years by the mileage schedule (" + FixedDouble(j["lifetime_equivalent_full_cycles"].number(), 0) +
         " equivalent full cycles over the truck's life)\n";
  }
  return s;
}

StatusOr<engine::ModelParameters> ReadModel(const ModelArgs& m) {
  StatusOr<engine::ModelParameters> params = engine::ModelForProfile(m.profile);
  if (!params.ok()) return InvalidArgumentError("--profile: " + params.status().message());
  if (Status s = engine::ValidatePayloadKg(m.payload_kg); !s.ok()) {
    return InvalidArgumentError("--payload-kg: " + s.message());
  }
  params->vehicle.payload_kg = m.payload_kg;
  HEVSIZE_RETURN_IF_ERROR(engine::ValidateModelParameters(*params));
  return params;
}

int RunPerformance(const PerformanceArgs& a) {
  auto model = ReadModel(a.model);
  if (!model.ok()) return Fail(model.status());
  const engine::ModelParameters& params = *model;
  auto cycle = LoadCycle(a.cycle, params);
  if (!cycle.ok()) return Fail(cycle.status());

  std::vector<std::string> texts = a.designs;
  if (texts.empty()) texts.push_back("baseline");
  std::vector<std::string> labels;
  std::vector<DesignVariables> designs;
  std::vector<engine::PerformanceReport> reports;
  for (const std::string& t : texts) {
    auto design = ParseDesignArgument(t);
    if (!design.ok()) return Fail(design.status());
    auto pt = engine::Powertrain::Create(params, *design);
    if (!pt.ok()) return Fail(pt.status());
    labels.push_back(t == "baseline" || t == "paper-optimum" ? t : "design " + std::to_string(labels.size() + 1));
    designs.push_back(*design);
    reports.push_back(engine::EvaluatePerformance(*pt, &*cycle));
  }
  if (a.json) {
    if (reports.size() == 1) {
      Json j = PerformanceToJson(designs[0], reports[0]);
      SetCostJson(params, designs[0], NAN, &j);
      j.Set("cycle", cycle->name);
      j.Set("profile", params.profile);
      std::cout << j.Pretty() << "\n";
    } else {
      Json all = Json::Array();
      for (size_t i = 0; i < reports.size(); ++i) {
        Json j = PerformanceToJson(designs[i], reports[i]);
        SetCostJson(params, designs[i], NAN, &j);
        j.Set("label", labels[i]);
        j.Set("cycle", cycle->name);
        j.Set("profile", params.profile);
        all.push_back(std::move(j));
      }
      Json out = Json::Object();
      out.Set("reports", std::move(all));
      std::cout << out.Pretty() << "\n";
    }
    return kExitOk;
  }
  std::cout << "Performance and feasibility on cycle " << cycle->name << " (model " << params.profile << ")\n"
            << PerformanceTable(labels, designs, reports);
  return kExitOk;
}

int RunCycleStats(const CycleStatsArgs& a) {
  if (a.files.size() != 1) {
    return Fail(InvalidArgumentError(a.files.empty() ? "cycle-stats: expected one FILE (or 'builtin')"
                                                     : "cycle-stats: unexpected argument '" + a.files[1] + "'"));
  }
  auto cycle = LoadCycle(a.files[0], engine::PaperModel());
  if (!cycle.ok()) return Fail(cycle.status());
  const engine::CycleStats stats = engine::ComputeCycleStats(*cycle);
  if (a.json) {
    std::cout << CycleStatsToJson(*cycle, stats).Pretty() << "\n";
  } else {
    std::cout << CycleStatsTable(*cycle, stats);
  }
  return kExitOk;
}

int RunFitEngine(const FitEngineArgs& a) {
  if (a.files.size() > 1) return Fail(InvalidArgumentError("fit-engine: unexpected argument '" + a.files[1] + "'"));
  if (a.files.size() != 1) return Fail(InvalidArgumentError("fit-engine: expected one MAP.csv"));
  if (!a.displacement_l) {
    return Fail(InvalidArgumentError("fit-engine: --displacement-l is required (the map engine's displacement, "
                                     "e.g. 6.871 for the VECTO generic 175 kW map)"));
  }
  engine::WillansFitOptions options;
  const double* vd = &*a.displacement_l;
  const double* s = &a.stroke_m;
  const double* h = &a.lhv_mj_kg;
  options.displacement_m3 = *vd / 1000;
  options.stroke_m = *s;
  options.lower_heating_value_j_kg = *h * 1e6;
  auto map = engine::ReadFuelMapCsv(a.files[0]);
  if (!map.ok()) return Fail(map.status());
  auto fit = engine::FitWillans(*map, options);
  if (!fit.ok()) return Fail(fit.status());
  const engine::EngineParameters& e = fit->coefficients;
  if (a.json) {
    Json j = Json::Object();
    Json c = Json::Object();
    c.Set("e00", e.e00);
    c.Set("e01_s_per_m", e.e01);
    c.Set("e02_s2_per_m2", e.e02);
    c.Set("e10_per_pa", e.e10);
    c.Set("e11_s_per_m_pa", e.e11);
    c.Set("pmloss0_pa", e.pmloss0_pa);
    c.Set("pmloss2_pa_s2_per_m2", e.pmloss2_pa_s2_m2);
    j.Set("coefficients", std::move(c));
    j.Set("map", map->source);
    j.Set("displacement_l", *vd);
    j.Set("stroke_m", *s);
    j.Set("lhv_mj_kg", *h);
    j.Set("points_used", fit->points_used);
    j.Set("points_skipped", fit->points_skipped);
    j.Set("pme_rms_error_bar", fit->pme_rms_error_bar);
    j.Set("pme_max_error_bar", fit->pme_max_error_bar);
    j.Set("fuel_rms_error_g_h", fit->fuel_rms_error_g_h);
    j.Set("fuel_max_error_g_h", fit->fuel_max_error_g_h);
    j.Set("fuel_rms_error_percent", fit->fuel_rms_error_percent);
    j.Set("fuel_max_error_percent", fit->fuel_max_error_percent);
    j.Set("fuel_error_points", fit->fuel_error_points);
    std::cout << j.Pretty() << "\n";
    return kExitOk;
  }
  std::cout << "Willans fit of " << map->source << " (V_d = " << ShortestDouble(*vd) << " L, S = "
            << ShortestDouble(*s) << " m, H_LHV = " << ShortestDouble(*h) << " MJ/kg)\n"
            << "  points used " << fit->points_used << ", skipped (T < 0) " << fit->points_skipped << "\n"
            << "  e00      = " << e.e00 << "\n"
            << "  e01      = " << e.e01 << " s/m\n"
            << "  e02      = " << e.e02 << " s^2/m^2\n"
            << "  e10      = " << e.e10 << " 1/Pa\n"
            << "  e11      = " << e.e11 << " s/(m*Pa)\n"
            << "  pmloss0  = " << e.pmloss0_pa << " Pa\n"
            << "  pmloss2  = " << e.pmloss2_pa_s2_m2 << " Pa*s^2/m^2\n"
            << "  p_me error: RMS " << FixedDouble(fit->pme_rms_error_bar, 3) << " bar, max "
            << FixedDouble(fit->pme_max_error_bar, 3) << " bar\n"
            << "  fuel-rate error (" << fit->fuel_error_points << " points above "
            << FixedDouble(100 * options.fuel_error_min_load, 0) << " % load): RMS "
            << FixedDouble(fit->fuel_rms_error_g_h, 1) << " g/h (" << FixedDouble(fit->fuel_rms_error_percent, 2)
            << " %), max " << FixedDouble(fit->fuel_max_error_g_h, 1) << " g/h ("
            << FixedDouble(fit->fuel_max_error_percent, 2) << " %)\n";
  return kExitOk;
}

}  // namespace hevsize::tool
