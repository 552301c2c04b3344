// Copyright 2026 The hevsize Authors.
//
// hevsize-engine evaluate | convergence | line-scan: the DP of one design.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "api/evaluation_table.h"
#include "engine/common/format.h"
#include "engine/control/control_comparison.h"
#include "engine/control/strategy_io.h"
#include "engine/design/evaluator.h"
#include "engine/dp/dp_solver.h"
#include "engine/powertrain/achievable_trace.h"
#include "engine/powertrain/performance.h"
#include "engine/powertrain/powertrain.h"
#include "engine/report/reports.h"
#include "tools/hevsize_engine/commands.h"

namespace hevsize::tool {

using namespace report;

namespace {

// --boundary into DpOptions, then the engine's check.
Status ReadDpFlags(const DpArgs& f, engine::DpOptions* o) {
  *o = f.options;
  const std::string& b = f.boundary;
  if (b == "level-set") {
    o->boundary = engine::DpBoundaryMethod::kLevelSet;
  } else if (b == "naive") {
    o->boundary = engine::DpBoundaryMethod::kNaive;
  } else {
    return InvalidArgumentError("--boundary: '" + b + "' is not one of level-set, naive");
  }
  return engine::ValidateDpOptions(*o);
}

// evaluate --controller / --import-strategy: the controller's run on the
// DP's trace of the cycle, against `dp` (optimal).
struct ControllerRun {
  engine::ControlStrategy strategy;
  engine::ControlResult result;
  double gap_percent = 0;
  bool imported = false;
};

StatusOr<ControllerRun> RunEvaluateController(const EvaluateArgs& a, const DpSetup& setup, const engine::DpResult& dp) {
  ControllerRun run;
  const engine::Powertrain& pt = *setup.powertrain;
  const engine::DriveCycle trace = engine::DpCycle(pt, setup.cycle);
  if (!a.import_strategy.empty()) {
    HEVSIZE_ASSIGN_OR_RETURN(run.strategy, engine::ReadControlStrategy(a.import_strategy));
    if (a.controller != "dp" && a.controller != engine::StrategyControllerName(run.strategy.controller)) {
      return InvalidArgumentError("--controller " + a.controller + ": the strategy in " + a.import_strategy +
                                  " is " + engine::StrategyControllerName(run.strategy.controller) +
                                  " (drop --controller to run it)");
    }
    if (!a.tune_cycles.empty()) {
      return InvalidArgumentError("--tune-cycle: an imported strategy is run unchanged (no tuning); drop --tune-cycle");
    }
    if (!(run.strategy.design == setup.design)) {
      std::cerr << "hevsize-engine: warning: " << a.import_strategy << ": the strategy was tuned for another design\n";
    }
    run.imported = true;
  } else {
    engine::ControlComparisonOptions o;
    o.dp = setup.options;
    o.dp.error_estimate = false;
    o.run_ecms = a.controller == "ecms";
    o.run_rules = a.controller == "rules";
    std::vector<engine::DriveCycle> tune;
    for (const std::string& c : a.tune_cycles) {
      HEVSIZE_ASSIGN_OR_RETURN(engine::DriveCycle loaded, LoadCycle(c, setup.params));
      tune.push_back(std::move(loaded));
    }
    if (tune.empty()) tune.push_back(setup.cycle);
    auto cmp = engine::CompareControllers(pt, tune, {setup.cycle}, o);
    if (!cmp.ok()) return InvalidArgumentError("--controller " + a.controller + ": " + cmp.status().message());
    engine::ControlStrategy& s = run.strategy;
    s.controller = o.run_rules ? engine::StrategyController::kRules : engine::StrategyController::kEcms;
    s.ecms = o.ecms;
    s.ecms.s0 = o.run_ecms ? cmp->s0 : s.ecms.s0;
    s.ecms.torque_controls = o.dp.torque_controls;
    s.ecms.shift_penalty_g = o.dp.shift_penalty_g;
    if (o.run_rules) s.rules = cmp->rules;
    s.tune_cycles = cmp->tune_cycles;
    s.design = setup.design;
  }
  run.result = engine::RunControlStrategy(pt, trace, run.strategy);
  run.gap_percent = dp.fuel_g > 0 ? 100.0 * (run.result.corrected_fuel_g - dp.fuel_g) / dp.fuel_g : 0.0;
  if (!a.export_strategy.empty()) {
    HEVSIZE_RETURN_IF_ERROR(engine::WriteControlStrategy(run.strategy, a.export_strategy));
  }
  return run;
}

Json ControllerRunJson(const ControllerRun& r) {
  Json j = Json::Object();
  const engine::ControlResult& c = r.result;
  j["controller"] = engine::StrategyControllerName(r.strategy.controller);
  j["imported"] = r.imported;
  j["status"] = engine::ControlStatusName(c.status);
  j["message"] = c.message;
  j["fuel_g"] = c.fuel_g;
  j["corrected_fuel_g"] = c.corrected_fuel_g;
  j["l_per_100km"] = c.l_per_100km;
  j["final_soc"] = c.final_soc;
  j["shifts"] = c.shifts;
  j["engine_starts"] = c.engine_starts;
  j["gap_percent"] = r.gap_percent;
  j["strategy"] = engine::ControlStrategyToJson(r.strategy);
  return j;
}

std::string ControllerRunText(const ControllerRun& r, const engine::DpResult& dp) {
  const engine::ControlResult& c = r.result;
  const engine::ControlStrategy& s = r.strategy;
  std::string params;
  if (s.controller == engine::StrategyController::kEcms) {
    params = "s0 " + FixedDouble(s.ecms.s0, 4) + ", k_p " + ShortestDouble(s.ecms.k_p);
  } else {
    params = "shift map " + std::to_string(s.rules.shift.speed_kmh.cells) + " x " +
             std::to_string(s.rules.shift.wheel_torque_nm.cells) + " cells, split map " +
             std::to_string(s.rules.split.input_power_kw.cells) + " x " + std::to_string(s.rules.split.soc.cells) +
             ", SOC gain " + ShortestDouble(s.rules.soc_gain) + ", hysteresis " +
             ShortestDouble(s.rules.shift.hysteresis_kmh) + " km/h";
  }
  std::string tuned;
  for (const std::string& t : s.tune_cycles) tuned += (tuned.empty() ? "" : ", ") + t;
  std::string out = std::string("Controller ") + engine::StrategyControllerName(s.controller) +
                    (r.imported ? " (imported, run unchanged; tuned on " : " (tuned on ") + tuned + ")\n" +
                    "  parameters    " + params + ", " + std::to_string(s.ecms.torque_controls) +
                    " torque controls\n" + "  status        " + engine::ControlStatusName(c.status) +
                    (c.message.empty() ? "" : ": " + c.message) + "\n";
  if (c.status != engine::ControlStatus::kOk) return out;
  return out + "  fuel          " + FixedDouble(c.fuel_g, 1) + " g, corrected " + FixedDouble(c.corrected_fuel_g, 1) +
         " g (" + FixedDouble(c.l_per_100km, 2) + " L/100 km)\n" + "  final SOC     " + FixedDouble(c.final_soc, 4) +
         "\n  shifts        " + std::to_string(c.shifts) + ", engine starts " + std::to_string(c.engine_starts) +
         "\n  DP bound      " + FixedDouble(dp.fuel_g, 1) + " g, gap " + FixedDouble(r.gap_percent, 2) + " %\n";
}

}  // namespace

StatusOr<DpSetup> ReadDpSetup(const ModelArgs& model, const DpArgs& dp, const std::string& design,
                              const std::string& cycle) {
  DpSetup s;
  HEVSIZE_ASSIGN_OR_RETURN(s.params, ReadModel(model));
  HEVSIZE_RETURN_IF_ERROR(ReadDpFlags(dp, &s.options));
  if (dp.tco_wear) {
    if (s.options.pack_wear_g_per_kwh != 0) {
      return InvalidArgumentError("--tco-wear and --pack-wear-g-per-kwh exclude each other");
    }
    s.options.pack_wear_g_per_kwh = engine::PackWearWeightGPerKwh(engine::CostParameters{}, s.params);
  }
  if (Status st = engine::ValidateDpOptionsForModel(s.options, s.params, ""); !st.ok()) {
    return InvalidArgumentError("--pack-wear-g-per-kwh / --tco-wear: " + st.message() + " (use --profile hevsize-2027)");
  }
  HEVSIZE_ASSIGN_OR_RETURN(s.cycle, LoadCycle(cycle, s.params));
  HEVSIZE_ASSIGN_OR_RETURN(s.design, engine::ParseDesignArgument(design));
  HEVSIZE_ASSIGN_OR_RETURN(s.powertrain, engine::Powertrain::Create(s.params, s.design));
  return s;
}

int RunEvaluate(const EvaluateArgs& a) {
  auto setup = ReadDpSetup(a.model, a.dp, a.design, a.cycle);
  if (!setup.ok()) return Fail(setup.status());
  engine::DpOptions options = setup->options;
  options.error_estimate = a.error_estimate;
  const engine::DriveCycle* cycle = &setup->cycle;
  const engine::DesignVariables* design = &setup->design;
  const std::optional<engine::Powertrain>& pt = setup->powertrain;

  const engine::PerformanceReport perf = engine::EvaluatePerformance(*pt, &*cycle);
  engine::DpResult dp;
  const bool run_dp = perf.feasible;
  if (run_dp) {
    engine::DpSolver solver(options);
    // hevsize-2026: the DP drives the achievable trace (model spec section 12).
    dp = perf.trace ? solver.Solve(*pt, engine::AchievedCycle(*cycle, *perf.trace)) : solver.Solve(*pt, *cycle);
    if (!a.trajectory.empty() && dp.termination == engine::DpTermination::kOptimal) {
      const std::string& path = a.trajectory;
      std::ofstream out(path);
      if (!out) return Fail(InvalidArgumentError("--trajectory: cannot write '" + path + "'"));
      google::protobuf::RepeatedPtrField<hevsize::v1::TrajectoryPoint> points;
      api::TrajectoryToProto(dp.trajectory, &points);
      out << api::TrajectoryTableCsv(points);
      if (!out) return Fail(InvalidArgumentError("--trajectory: write to '" + path + "' failed"));
    }
  }
  std::optional<ControllerRun> controller;
  if ((a.controller != "dp" || !a.import_strategy.empty()) && run_dp &&
      dp.termination == engine::DpTermination::kOptimal) {
    auto r = RunEvaluateController(a, *setup, dp);
    if (!r.ok()) return Fail(r.status());
    controller = *std::move(r);
  } else if (!a.export_strategy.empty() && a.import_strategy.empty() && a.controller == "dp") {
    return Fail(InvalidArgumentError("--export-strategy: name the controller to export (--controller ecms|rules)"));
  }
  if (a.json) {
    Json j = PerformanceToJson(*design, perf);
    if (controller) j.Set("controller", ControllerRunJson(*controller));
    j.Set("cycle", cycle->name);
    j.Set("profile", setup->params.profile);
    if (run_dp) {
      const Json dp_json = DpResultToJson(dp);
      for (const auto& [k, v] : dp_json.items()) j.Set(k, v);
    } else {
      j.Set("termination", "INFEASIBLE");
      j.Set("message", "performance constraints violated; DP not run");
    }
    const EvaluationFeasibility fact = Feasibility(perf, run_dp ? &dp : nullptr);
    const bool feasible = fact.feasible;
    j.Set("performance_ok", perf.feasible);
    j.Set("feasible", feasible);
    Json violations = Json::Array();
    for (const std::string& v : fact.violations) violations.push_back(v);
    j.Set("violations", std::move(violations));
    engine::CycleFuel wear;
    if (feasible) {
      wear.distance_km = dp.distance_km;
      engine::SetCycleWear(*pt, dp, &wear);
      if (wear.has_wear) j.Set("battery_wear", BatteryWearJson(wear));
      j.Set("pack_wear_g_per_kwh", options.pack_wear_g_per_kwh);
    }
    SetCostJson(setup->params, *design, feasible ? j["l_per_100km"].number() : NAN, &j,
                wear.has_wear && wear.battery_damage_per_100km > 0 ? 100 / wear.battery_damage_per_100km : 0.0);
    std::cout << j.Pretty() << "\n";
    return kExitOk;
  }
  std::cout << PerformanceTable({"design"}, {*design}, {perf});
  const EvaluationFeasibility fact = Feasibility(perf, run_dp ? &dp : nullptr);
  auto feasible_line = [&fact] {
    std::string line = std::string("feasible        ") + (fact.feasible ? "yes" : "NO");
    if (!fact.violations.empty()) line += ": " + fact.violations.back();
    return line + "\n";
  };
  if (!run_dp) {
    std::cout << "DP not run: the design violates its performance constraints\n" << feasible_line();
    return kExitOk;
  }
  if (perf.trace) {
    std::cout << "Achievable trace (" << setup->params.profile << "): distance shortfall "
              << FixedDouble(perf.trace->distance_shortfall_percent, 3) << " %, max speed deficit "
              << FixedDouble(perf.trace->max_speed_deficit_kmh, 2) << " km/h, " << ShortestDouble(perf.trace->full_power_s)
              << " s at full power; the DP drives it\n";
  }
  std::cout << "DP on " << cycle->name << " (" << dp.stages << " stages, " << dp.soc_nodes << " SOC nodes, "
            << dp.torque_controls << " torque controls, " << dp.threads << " thread(s))\n"
            << "  termination   " << engine::DpTerminationName(dp.termination) << ": " << dp.message << "\n";
  if (dp.termination == engine::DpTermination::kOptimal) {
    std::cout << "  fuel          " << FixedDouble(dp.fuel_g, 1) << " g, " << FixedDouble(dp.l_per_100km, 2)
              << " L/100 km, " << FixedDouble(dp.mpg, 2) << " mpg\n"
              << "  shifts        " << dp.shifts << " (objective " << FixedDouble(dp.objective_g, 1) << " g)\n"
              << (engine::DpStartsMoving(*cycle) ? "  initial gear  " + std::to_string(dp.initial_gear) +
                                                       " (the cycle starts moving: the best gear at SOC_0)\n"
                                                 : std::string())
              << (dp.span_refined ? "  span refined  the SOC span at soc_step " + ShortestDouble(options.soc_step) +
                                        " (" + FixedDouble(dp.unrefined_fuel_g, 1) +
                                        " g) covers fewer than " + std::to_string(options.min_span_cells) +
                                        " cells: re-solved at " + ShortestDouble(dp.soc_step) + " in [" +
                                        FixedDouble(dp.soc_window_low, 4) + ", " + FixedDouble(dp.soc_window_high, 4) +
                                        "]\n"
                                  : std::string())
              << "  final SOC     " << FixedDouble(dp.final_soc, 4) << "\n"
              << "  grid error    +-" << FixedDouble(dp.grid_error_estimate_g, 2) << " g estimated"
              << (options.error_estimate ? " (fuel at 2x the step " + FixedDouble(dp.coarse_fuel_g, 1) + " g)"
                                         : " (backward/forward gap only: --error-estimate for the full estimate)")
              << "\n";
  }
  if (dp.termination == engine::DpTermination::kOptimal && engine::HasBatteryWear(setup->params)) {
    engine::CycleFuel wear;
    wear.distance_km = dp.distance_km;
    engine::SetCycleWear(*pt, dp, &wear);
    std::cout << BatteryWearText(wear)
              << (options.pack_wear_g_per_kwh > 0
                      ? "  wear cost     " + FixedDouble(dp.wear_cost_g, 1) + " g of fuel priced in the DP (" +
                            ShortestDouble(options.pack_wear_g_per_kwh) + " g per pack kWh per life)\n"
                      : std::string("  wear cost     not priced (the fuel objective; --tco-wear prices it)\n"));
  }
  std::cout << "  wall time     " << FixedDouble(dp.wall_s, 3) << " s (" << FixedDouble(dp.evaluations / 1e6, 1)
            << " M state-control evaluations, " << FixedDouble(dp.memory_bytes / 1048576.0, 1) << " MB)\n"
            << feasible_line();
  if (controller) std::cout << ControllerRunText(*controller, dp);
  return kExitOk;
}

int RunConvergence(const ConvergenceArgs& a) {
  auto setup = ReadDpSetup(a.model, a.dp, a.design, a.cycle);
  if (!setup.ok()) return Fail(setup.status());
  const engine::DpOptions& base = setup->options;
  const engine::DriveCycle* cycle = &setup->cycle;
  const engine::DesignVariables* design = &setup->design;
  const std::optional<engine::Powertrain>& pt = setup->powertrain;

  auto parse_list = [](const std::string& text, const char* flag) -> StatusOr<std::vector<double>> {
    std::vector<double> out;
    size_t start = 0;
    while (start <= text.size()) {
      const size_t comma = std::min(text.find(',', start), text.size());
      const std::string tok = text.substr(start, comma - start);
      char* end = nullptr;
      const double v = std::strtod(tok.c_str(), &end);
      if (tok.empty() || *end != '\0' || !std::isfinite(v)) {
        return InvalidArgumentError(std::string("--") + flag + ": '" + tok + "' is not a number");
      }
      out.push_back(v);
      start = comma + 1;
    }
    return out;
  };
  auto steps = parse_list(a.soc_steps, "soc-steps");
  if (!steps.ok()) return Fail(steps.status());
  auto counts = parse_list(a.control_counts.empty() ? std::to_string(base.torque_controls) : a.control_counts,
                           "control-counts");
  if (!counts.ok()) return Fail(counts.status());

  const engine::DriveCycle dp_cycle = engine::DpCycle(*pt, *cycle);  // the achieved trace under hevsize-2026
  Json rows = Json::Array();
  if (!a.json) {
    std::cout << "DP grid convergence on " << cycle->name << ", design " << engine::FormatDesign(*design) << ", "
              << engine::DpBoundaryMethodName(base.boundary) << " boundary\n"
              << "  soc_step   nodes  controls   fuel_g      L/100km   final_soc  shifts  wall_s"
              << (base.pack_wear_g_per_kwh > 0 ? "   wear_g   objective_g (fuel + beta*shifts + wear)" : "") << "\n";
  }
  for (double c : *counts) {
    for (double step : *steps) {
      engine::DpOptions o = base;
      o.soc_step = step;
      o.min_span_cells = 0;  // the fixed grid of each step: a convergence table, not the span refinement
      o.torque_controls = static_cast<int>(c);
      if (Status s = engine::ValidateDpOptions(o); !s.ok()) return Fail(s);
      engine::DpSolver solver(o);
      const engine::DpResult r = solver.Solve(*pt, dp_cycle);
      Json row = DpResultToJson(r);
      rows.push_back(row);
      if (!a.json) {
        char line[200];
        if (r.termination == engine::DpTermination::kOptimal) {
          std::snprintf(line, sizeof(line), "  %-9.5g %6d %9d %11.2f %10.4f %10.4f %7d %7.3f", r.soc_step,
                        r.soc_nodes, r.torque_controls, r.fuel_g, r.l_per_100km, r.final_soc, r.shifts, r.wall_s);
          std::string text = line;
          if (base.pack_wear_g_per_kwh > 0) {
            std::snprintf(line, sizeof(line), " %9.2f %11.2f", r.wear_cost_g, r.objective_g);
            text += line;
          }
          std::snprintf(line, sizeof(line), "%s\n", text.c_str());
        } else {
          std::snprintf(line, sizeof(line), "  %-9.5g %6d %9d %s\n", r.soc_step, r.soc_nodes, r.torque_controls,
                        engine::DpTerminationName(r.termination));
        }
        std::cout << line << std::flush;
      }
    }
  }
  if (a.json) {
    Json out = Json::Object();
    out.Set("design", DesignToJson(*design));
    out.Set("cycle", cycle->name);
    out.Set("boundary", engine::DpBoundaryMethodName(base.boundary));
    out.Set("runs", std::move(rows));
    std::cout << out.Pretty() << "\n";
  }
  return kExitOk;
}

// Fuel along a line in one normalized variable: the DP's grid noise, from
// which the study's finite-difference step is chosen (docs/design/study.md#finite-difference-step).
int RunLineScan(const LineScanArgs& scan) {
  auto setup = ReadDpSetup(scan.model, scan.dp, scan.design, scan.cycle);
  if (!setup.ok()) return Fail(setup.status());
  const engine::DpOptions& options = setup->options;
  const engine::DriveCycle* cycle = &setup->cycle;
  const engine::DesignVariables* design = &setup->design;
  const engine::ModelParameters& params = setup->params;
  const std::string& var = scan.variable;
  const int index = engine::DesignVariableIndex(var);
  if (index < 0) return Fail(InvalidArgumentError("--variable: unknown variable '" + var + "'"));
  const int* points = &scan.points;
  const double* step = &scan.step;
  if (!(*step > 0) || *step > 0.1) return Fail(InvalidArgumentError("--step must be in (0, 0.1] (normalized)"));
  const engine::DesignVariableInfo& info = engine::DesignVariableInfos()[index];
  const double range = info.upper - info.lower;
  engine::DpSolver solver(options);
  std::vector<double> u, f;
  Json rows = Json::Array();
  for (int k = 0; k < *points; ++k) {
    const double du = (k - (*points - 1) / 2) * *step;
    auto values = design->ToArray();
    values[index] += du * range;
    const engine::DesignVariables d = engine::DesignVariables::FromArray(values);
    auto pt = engine::Powertrain::Create(params, d);
    if (!pt.ok()) return Fail(pt.status());
    const engine::DpResult r = solver.Solve(*pt, engine::DpCycle(*pt, *cycle));
    if (r.termination != engine::DpTermination::kOptimal) continue;
    u.push_back(du);
    f.push_back(r.l_per_100km);
    Json row = Json::Object();
    row.Set("du", du);
    row.Set(var, values[index]);
    row.Set("l_per_100km", r.l_per_100km);
    rows.push_back(std::move(row));
  }
  if (u.size() < 4) return Fail(InvalidArgumentError("line-scan: fewer than 4 feasible points"));
  // Least-squares quadratic; the residual is the grid noise.
  Eigen::MatrixXd a(u.size(), 3);
  Eigen::VectorXd b(u.size());
  for (size_t i = 0; i < u.size(); ++i) {
    a.row(i) << 1.0, u[i], u[i] * u[i];
    b(i) = f[i];
  }
  const Eigen::VectorXd c = a.colPivHouseholderQr().solve(b);
  const Eigen::VectorXd res = a * c - b;
  const double rms = std::sqrt(res.squaredNorm() / u.size());
  const double curvature = 2 * c(2);
  // Forward-difference optimum h = 2*sqrt(eps/|f''|); central differences
  // tolerate about twice that with a third-order truncation error.
  const double h_forward = std::abs(curvature) > 0 ? 2 * std::sqrt(rms / std::abs(curvature)) : 0.0;
  if (scan.json) {
    Json j = Json::Object();
    j.Set("variable", var);
    j.Set("points", rows);
    j.Set("slope", c(1));
    j.Set("curvature", curvature);
    j.Set("noise_rms", rms);
    j.Set("noise_max", res.cwiseAbs().maxCoeff());
    j.Set("forward_step", h_forward);
    std::cout << j.Pretty() << "\n";
    return kExitOk;
  }
  for (size_t i = 0; i < u.size(); ++i) {
    std::printf("  du %+8.5f  %s %9.5f  %10.5f L/100km  residual %+9.6f\n", u[i], var.c_str(),
                design->ToArray()[index] + u[i] * range, f[i], -res(i));
  }
  std::printf("%s: slope %.4f, curvature %.3f L/100km per normalized unit; noise RMS %.5f, max %.5f L/100km; "
              "forward-difference step 2*sqrt(noise/|f''|) = %.4f\n",
              var.c_str(), c(1), curvature, rms, res.cwiseAbs().maxCoeff(), h_forward);
  return kExitOk;
}

}  // namespace hevsize::tool
