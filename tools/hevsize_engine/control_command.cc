// Copyright 2026 The hevsize Authors.
//
// hevsize-engine control: the causal controllers of one design against the
// DP bound (engine/control/control_comparison.h; docs/design/control.md).
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "engine/common/format.h"
#include "engine/common/json.h"
#include "engine/control/control_comparison.h"
#include "engine/powertrain/powertrain.h"
#include "engine/report/reports.h"
#include "tools/hevsize_engine/commands.h"

namespace hevsize::tool {

namespace {

Json ControlJson(const engine::ControlResult& r, double gap) {
  Json j = Json::Object();
  j.Set("status", engine::ControlStatusName(r.status));
  j.Set("message", r.message);
  j.Set("fuel_g", r.fuel_g);
  j.Set("corrected_fuel_g", r.corrected_fuel_g);
  j.Set("correction_factor", r.correction_factor);
  j.Set("l_per_100km", r.l_per_100km);
  j.Set("gap_percent", gap);
  j.Set("final_soc", r.final_soc);
  j.Set("delta_soc", r.delta_soc);
  j.Set("shifts", r.shifts);
  j.Set("engine_starts", r.engine_starts);
  if (r.has_wear) j.Set("battery_damage", r.wear.damage);
  if (r.controller == "ecms") {
    j.Set("s0", r.s0);
    j.Set("k_p", r.k_p);
  }
  return j;
}

std::string Row(const std::string& name, double fuel, double gap, double soc, int shifts, int starts, bool ok) {
  std::ostringstream o;
  o << "  " << std::left << std::setw(7) << name << std::right << std::setw(11) << FixedDouble(fuel, 1)
    << std::setw(9) << (name == "DP" ? std::string("-") : FixedDouble(gap, 2)) << std::setw(9) << FixedDouble(soc, 4)
    << std::setw(8) << shifts << std::setw(8) << starts << (ok ? "" : "  (not OK)") << "\n";
  return o.str();
}

}  // namespace

int RunControl(const ControlArgs& a) {
  auto model = ReadModel(a.model);
  if (!model.ok()) return Fail(model.status());
  const engine::ModelParameters& params = *model;
  auto design = engine::ParseDesignArgument(a.design);
  if (!design.ok()) return Fail(design.status());
  auto pt = engine::Powertrain::Create(params, *design);
  if (!pt.ok()) return Fail(pt.status());
  std::vector<engine::DriveCycle> eval, tune;
  for (const std::string& c : a.cycles.empty() ? std::vector<std::string>{"builtin"} : a.cycles) {
    auto cycle = LoadCycle(c, params);
    if (!cycle.ok()) return Fail(Status(cycle.status().code(), "--cycle: " + cycle.status().message()));
    eval.push_back(*cycle);
  }
  for (const std::string& c : a.tune_cycles) {
    auto cycle = LoadCycle(c, params);
    if (!cycle.ok()) return Fail(Status(cycle.status().code(), "--tune-cycle: " + cycle.status().message()));
    tune.push_back(*cycle);
  }
  if (tune.empty()) tune.push_back(eval.front());
  engine::ControlComparisonOptions o;
  o.ecms.k_p = a.k_p;
  o.rules.soc_gain = a.soc_gain;
  o.run_ecms = a.controller != "rules";
  o.run_rules = a.controller != "ecms";
  auto cmp = engine::CompareControllers(*pt, tune, eval, o);
  if (!cmp.ok()) return Fail(cmp.status());

  if (a.json) {
    Json j = Json::Object();
    j.Set("design", report::DesignToJson(*design));
    j.Set("profile", params.profile);
    Json tuned = Json::Array();
    for (const std::string& n : cmp->tune_cycles) tuned.push_back(n);
    j.Set("tune_cycles", std::move(tuned));
    if (o.run_ecms) {
      j.Set("s0", cmp->s0);
      j.Set("k_p", o.ecms.k_p);
      j.Set("dp_costate_s", cmp->dp_costate_s);
      Json its = Json::Array();
      for (const engine::ControlResult& t : cmp->tuning) its.push_back(t.tuning_iterations);
      j.Set("tuning_iterations", std::move(its));
    }
    Json cycles = Json::Array();
    for (const engine::CycleComparison& c : cmp->cycles) {
      Json cj = Json::Object();
      cj.Set("cycle", c.cycle);
      Json dp = Json::Object();
      dp.Set("fuel_g", c.dp.fuel_g);
      dp.Set("l_per_100km", c.dp.l_per_100km);
      dp.Set("final_soc", c.dp.final_soc);
      dp.Set("shifts", c.dp.shifts);
      dp.Set("engine_starts", engine::CountEngineStarts(c.dp.trajectory));
      cj.Set("dp", std::move(dp));
      if (o.run_ecms) cj.Set("ecms", ControlJson(c.ecms, c.ecms_gap_percent));
      if (o.run_rules) cj.Set("rules", ControlJson(c.rules, c.rules_gap_percent));
      cycles.push_back(std::move(cj));
    }
    j.Set("cycles", std::move(cycles));
    std::cout << j.Pretty() << "\n";
    return kExitOk;
  }
  std::cout << "Causal controllers of " << a.design << " (model " << params.profile << "), tuned on";
  for (const std::string& n : cmp->tune_cycles) std::cout << " " << n;
  std::cout << "\n";
  if (o.run_ecms) {
    std::cout << "  ECMS s0 " << FixedDouble(cmp->s0, 4) << " (from the DP's costate " << FixedDouble(cmp->dp_costate_s, 4)
              << ", " << cmp->tuning.front().tuning_iterations << " runs), k_p " << ShortestDouble(o.ecms.k_p) << "\n";
  }
  if (o.run_rules) {
    std::cout << "  rules: shift map " << cmp->rules.shift.speed_kmh.cells << " x " << cmp->rules.shift.wheel_torque_nm.cells
              << " cells, split map " << cmp->rules.split.input_power_kw.cells << " x " << cmp->rules.split.soc.cells
              << ", SOC gain " << ShortestDouble(cmp->rules.soc_gain) << "\n";
  }
  for (const engine::CycleComparison& c : cmp->cycles) {
    std::cout << "\n" << c.cycle << " (fuel corrected for SOC_N - SOC_0; gap against the DP)\n"
              << "  controller  fuel [g]  gap [%]  SOC_N   shifts  starts\n"
              << Row("DP", c.dp.fuel_g, 0, c.dp.final_soc, c.dp.shifts, engine::CountEngineStarts(c.dp.trajectory), true);
    if (o.run_ecms) {
      std::cout << Row("ECMS", c.ecms.corrected_fuel_g, c.ecms_gap_percent, c.ecms.final_soc, c.ecms.shifts,
                       c.ecms.engine_starts, c.ecms.status == engine::ControlStatus::kOk);
    }
    if (o.run_rules) {
      std::cout << Row("rules", c.rules.corrected_fuel_g, c.rules_gap_percent, c.rules.final_soc, c.rules.shifts,
                       c.rules.engine_starts, c.rules.status == engine::ControlStatus::kOk);
    }
    for (const engine::ControlResult* r : {&c.ecms, &c.rules}) {
      if (!r->controller.empty() && r->status != engine::ControlStatus::kOk) std::cout << "  " << r->message << "\n";
    }
  }
  return kExitOk;
}

}  // namespace hevsize::tool
