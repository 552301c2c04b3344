// Copyright 2026 The hevsize Authors.
//
// hevsize-engine trace: the achievable trace of one design on one cycle
// (engine/powertrain/achievable_trace.h, model spec section 12).
#include <fstream>
#include <iostream>
#include <string>

#include "engine/common/format.h"
#include "engine/common/json.h"
#include "engine/powertrain/achievable_trace.h"
#include "engine/powertrain/powertrain.h"
#include "engine/report/reports.h"
#include "tools/hevsize_engine/commands.h"

namespace hevsize::tool {

namespace {

std::string TraceCsv(const engine::DriveCycle& cycle, const engine::AchievableTrace& trace) {
  std::string out = "time_s,scheduled_speed_mps,achieved_speed_mps\n";
  for (size_t k = 0; k < cycle.speed_mps.size(); ++k) {
    out += ShortestDouble(cycle.time_s[k]) + "," + ShortestDouble(cycle.speed_mps[k]) + "," +
           ShortestDouble(trace.speed_mps[k]) + "\n";
  }
  return out;
}

}  // namespace

int RunTrace(const TraceArgs& a) {
  auto model = ReadModel(a.model);
  if (!model.ok()) return Fail(model.status());
  const engine::ModelParameters& params = *model;
  auto cycle = LoadCycle(a.cycle, params);
  if (!cycle.ok()) return Fail(cycle.status());
  auto design = engine::ParseDesignArgument(a.design);
  if (!design.ok()) return Fail(design.status());
  auto pt = engine::Powertrain::Create(params, *design);
  if (!pt.ok()) return Fail(pt.status());

  const engine::AchievableTrace t = engine::ComputeAchievableTrace(*pt, *cycle);
  const double bound = params.bounds.trace_shortfall_max_percent;
  const bool within = t.WithinShortfall(bound);
  if (!a.trajectory.empty()) {
    std::ofstream out(a.trajectory);
    if (!out) return Fail(InvalidArgumentError("--trajectory: cannot write '" + a.trajectory + "'"));
    out << TraceCsv(*cycle, t);
    if (!out) return Fail(InvalidArgumentError("--trajectory: write to '" + a.trajectory + "' failed"));
  }
  if (a.json) {
    Json j = Json::Object();
    j.Set("design", report::DesignToJson(*design));
    j.Set("cycle", cycle->name);
    j.Set("profile", params.profile);
    j.Set("scheduled_distance_m", t.scheduled_distance_m);
    j.Set("achieved_distance_m", t.achieved_distance_m);
    j.Set("distance_shortfall_percent", t.distance_shortfall_percent);
    j.Set("max_speed_deficit_kmh", t.max_speed_deficit_kmh);
    j.Set("max_speed_deficit_time_s", t.max_speed_deficit_time_s);
    j.Set("full_power_s", t.full_power_s);
    j.Set("full_power_stages", t.full_power_stages);
    j.Set("shortfall_max_percent", bound);
    j.Set("within_shortfall", within);
    if (t.cannot_move) {
      j.Set("cannot_move", report::CannotMoveToJson(*t.cannot_move));
    } else {
      j.Set("cannot_move", nullptr);
    }
    if (!a.trajectory.empty()) j.Set("trajectory", a.trajectory);
    std::cout << j.Pretty() << "\n";
    return kExitOk;
  }
  std::cout << "Achievable trace of " << a.design << " on cycle " << cycle->name << " (model " << params.profile
            << ", spec section 12; full power until back on the schedule)\n"
            << "  scheduled distance   " << FixedDouble(t.scheduled_distance_m / 1000, 3) << " km\n"
            << "  achieved distance    " << FixedDouble(t.achieved_distance_m / 1000, 3) << " km\n"
            << "  distance shortfall   " << FixedDouble(t.distance_shortfall_percent, 3) << " % ("
            << (within ? "within" : "NOT within") << " " << ShortestDouble(bound) << " %)\n"
            << "  max speed deficit    " << FixedDouble(t.max_speed_deficit_kmh, 2) << " km/h at t = "
            << ShortestDouble(t.max_speed_deficit_time_s) << " s\n"
            << "  full power           " << ShortestDouble(t.full_power_s) << " s (" << t.full_power_stages
            << " stages)\n"
            << "  cannot move          " << (t.cannot_move ? t.cannot_move->message : std::string("no")) << "\n";
  if (!a.trajectory.empty()) std::cout << "  trajectory           " << a.trajectory << "\n";
  return kExitOk;
}

}  // namespace hevsize::tool
