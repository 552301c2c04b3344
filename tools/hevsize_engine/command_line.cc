// Copyright 2026 The hevsize Authors.
#include "tools/hevsize_engine/command_line.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <functional>
#include <iostream>
#include <limits>
#include <memory>
#include <thread>

#include "engine/common/format.h"
#include "engine/common/version.h"
#include "engine/design/study_spec.h"
#include "engine/powertrain/design_variables.h"
#include "tools/cli/validators.h"
#include "tools/hevsize_engine/commands.h"

namespace hevsize::tool {

namespace {

using cli::FiniteRange;
using cli::IntRange;
using cli::OneOf;

constexpr double kInf = std::numeric_limits<double>::infinity();

// The DP flags shared by evaluate, convergence and line-scan.
void AddDpFlags(CLI::App* sub, DpArgs* dp) {
  sub->add_option("--soc-step", dp->options.soc_step, "SOC grid spacing, range (0, 0.1]")
      ->check(FiniteRange(0, 0.1, /*open_low=*/true))
      ->capture_default_str();
  sub->add_option("--controls", dp->options.torque_controls, "motor-torque grid points, range [2, 1001]")
      ->check(IntRange(2, 1001))
      ->capture_default_str();
  sub->add_option("--beta", dp->options.shift_penalty_g, "shift penalty [g per gear change], range [0, 1000]")
      ->check(FiniteRange(0, 1000))
      ->capture_default_str();
  sub->add_option("--threads", dp->options.threads, "threads of the DP (result identical), range [1, 256]")
      ->check(IntRange(1, 256))
      ->capture_default_str();
  sub->add_option("--boundary", dp->boundary, "feasible-SOC boundary method: level-set or naive")
      ->check(OneOf({"level-set", "naive"}))
      ->capture_default_str();
  sub->add_option("--pack-wear-g-per-kwh", dp->options.pack_wear_g_per_kwh,
                  "the DP's wear price [g of fuel per kWh of pack per pack life] (model spec 13.2): the DP "
                  "minimizes fuel + w*damage, w = this * pack kWh; 0: fuel only; hevsize-2027 only; range [0, 1e8]")
      ->check(FiniteRange(0, 1e8))
      ->capture_default_str();
  sub->add_flag("--tco-wear", dp->tco_wear,
                "the TCO study's wear price: --pack-wear-g-per-kwh from the default prices (529272 g/kWh: "
                "1.2 * 440 $/kWh at 0.83 $/L); hevsize-2027 only");
}

// --min-span-cells: evaluate and line-scan (convergence solves fixed grids).
void AddSpanFlag(CLI::App* sub, DpArgs* dp) {
  sub->add_option("--min-span-cells", dp->options.min_span_cells,
                  "re-solve on a finer grid around the trajectory when its SOC span covers fewer cells; "
                  "0: the fixed grid; range [0, 1000]")
      ->check(IntRange(0, 1000))
      ->capture_default_str();
}

// --profile and --payload-kg, shared by every command that evaluates a design.
void AddModelFlags(CLI::App* sub, ModelArgs* m) {
  sub->add_option("--profile", m->profile,
                  "model profile: paper-2012 (fixed 16000 kg + payload, exact cycle following), hevsize-2026 "
                  "(component mass, achievable trace within 1 %) or hevsize-2027 (hevsize-2026 plus battery wear, "
                  "pack replacement and the traction limit; the default, unless a study spec names its model)")
      ->check(OneOf({"paper-2012", "hevsize-2026", "hevsize-2027"}))
      ->each([m](const std::string&) { m->given = true; })
      ->capture_default_str();
  sub->add_option("--payload-kg", m->payload_kg, "payload added to the vehicle mass [kg], range [0, 20000]")
      ->check(FiniteRange(0, 20000))
      ->each([m](const std::string&) { m->given = true; })
      ->capture_default_str();
}

void AddDesignAndCycle(CLI::App* sub, std::string* design, std::string* cycle) {
  sub->add_option("--design", *design,
                  "SPEC: baseline, paper-optimum or k=v,... over the baseline (keys " + engine::DesignVariableNames() +
                      "; each within its bounds)")
      ->capture_default_str();
  sub->add_option("--cycle", *cycle, "drive cycle: builtin or a CSV file time_s,speed_mps[,grade] at Ts = 1 s")
      ->capture_default_str();
}

struct Parsed {
  std::unique_ptr<CLI::App> app;
  PerformanceArgs performance;
  CycleStatsArgs cycle_stats;
  FitEngineArgs fit_engine;
  double displacement_l = 0;
  CLI::Option* displacement_opt = nullptr;
  EvaluateArgs evaluate;
  TraceArgs trace;
  ControlArgs control;
  ConvergenceArgs convergence;
  LineScanArgs line_scan;
  StudyArgs study;
  ParetoArgs pareto;
  std::string objective;
  CLI::Option* objective_opt = nullptr;
  int doe = 0;
  std::uint64_t seed = 0;
  std::string optimizer;
  int max_iterations = 0;
  CLI::Option *doe_opt = nullptr, *seed_opt = nullptr, *optimizer_opt = nullptr, *iterations_opt = nullptr;
  std::vector<std::pair<CLI::App*, std::function<int()>>> commands;
};

// performance: the constraints and feasibility of one or more designs.
void AddPerformanceCommand(CLI::App* app, Parsed* p) {
  CLI::App* perf = app->add_subcommand("performance", "performance constraints and feasibility of one or more designs");
  perf->add_option("--design", p->performance.designs,
                   "SPEC (repeatable, side by side): baseline, paper-optimum or k=v,... over the baseline (keys " +
                       engine::DesignVariableNames() + "); default baseline");
  perf->add_option("--cycle", p->performance.cycle, "drive cycle: builtin or a CSV file time_s,speed_mps[,grade]")
      ->capture_default_str();
  AddModelFlags(perf, &p->performance.model);
  perf->add_flag("--json", p->performance.json, "one JSON document on stdout");
  p->commands.push_back({perf, [q = p] { return RunPerformance(q->performance); }});
}

// cycle-stats: the statistics of drive cycles.
void AddCycleStatsCommand(CLI::App* app, Parsed* p) {
  CLI::App* stats = app->add_subcommand("cycle-stats", "statistics of a drive cycle (CSV time_s,speed_mps[,grade])");
  stats->add_option("FILE", p->cycle_stats.files, "the cycle CSV, or builtin");
  stats->add_flag("--json", p->cycle_stats.json, "one JSON document on stdout");
  p->commands.push_back({stats, [q = p] { return RunCycleStats(q->cycle_stats); }});
}

// fit-engine: the Willans coefficients of a fuel map.
void AddFitEngineCommand(CLI::App* app, Parsed* p) {
  CLI::App* fit = app->add_subcommand(
      "fit-engine", "least-squares Willans coefficients of a fuel map (speed rpm, torque N*m, fuel g/h)");
  fit->add_option("MAP", p->fit_engine.files, "the fuel map CSV");
  p->displacement_opt =
      fit->add_option("--displacement-l", p->displacement_l,
                      "required: the map engine's displacement [L], range (0, inf) (e.g. 6.871 for the VECTO "
                      "generic 175 kW map)")
          ->check(FiniteRange(0, kInf, /*open_low=*/true));
  fit->add_option("--stroke-m", p->fit_engine.stroke_m, "its stroke [m], range (0, inf)")
      ->check(FiniteRange(0, kInf, /*open_low=*/true))
      ->capture_default_str();
  fit->add_option("--lhv-mj-kg", p->fit_engine.lhv_mj_kg, "fuel lower heating value [MJ/kg], range (0, inf)")
      ->check(FiniteRange(0, kInf, /*open_low=*/true))
      ->capture_default_str();
  fit->add_flag("--json", p->fit_engine.json, "one JSON document on stdout");
  p->commands.push_back({fit, [q = p] {
                           if (q->displacement_opt->count() > 0) q->fit_engine.displacement_l = q->displacement_l;
                           return RunFitEngine(q->fit_engine);
                         }});
}

// evaluate: the performance check, then the DP of one design.
void AddEvaluateCommand(CLI::App* app, Parsed* p) {
  CLI::App* eval = app->add_subcommand(
      "evaluate", "performance check, then the DP: fuel (g, L/100 km, mpg), shifts, final SOC, wall time");
  AddDesignAndCycle(eval, &p->evaluate.design, &p->evaluate.cycle);
  AddModelFlags(eval, &p->evaluate.model);
  AddDpFlags(eval, &p->evaluate.dp);
  AddSpanFlag(eval, &p->evaluate.dp);
  eval->add_option("--trajectory", p->evaluate.trajectory, "write the DP trajectory as CSV to this file (the trajectory table, as hevsize evaluate --trajectory)");
  eval->add_flag("--json", p->evaluate.json, "one JSON document on stdout");
  eval->add_flag("--error-estimate,!--no-error-estimate", p->evaluate.error_estimate,
                 "estimate the fuel's grid error by a second solve at twice --soc-step (default on; about +50 % time)");
  eval->add_option("--controller", p->evaluate.controller,
                   "dp (the DP only), ecms or rules: also run that causal controller, tuned on --tune-cycle, and "
                   "print its fuel against the DP")
      ->check(OneOf({"dp", "ecms", "rules"}))
      ->capture_default_str();
  eval->add_option("--tune-cycle", p->evaluate.tune_cycles,
                   "a cycle (builtin or CSV) to tune the controller on, repeatable; default: --cycle");
  eval->add_option("--export-strategy", p->evaluate.export_strategy,
                   "write the controller's strategy (strategy.json, scalars.csv, shift_map.csv, split_map.csv) into "
                   "this directory");
  eval->add_option("--import-strategy", p->evaluate.import_strategy,
                   "run the strategy stored in this directory (written by --export-strategy) unchanged: no tuning");
  p->commands.push_back({eval, [q = p] { return RunEvaluate(q->evaluate); }});
}

// trace: the achievable trace of one design.
void AddTraceCommand(CLI::App* app, Parsed* p) {
  CLI::App* trace = app->add_subcommand(
      "trace", "achievable trace (full power until back on the schedule): distance shortfall, largest speed "
               "deficit, seconds at full power, within the 1 % bound or not");
  AddDesignAndCycle(trace, &p->trace.design, &p->trace.cycle);
  AddModelFlags(trace, &p->trace.model);
  trace->add_option("--trajectory", p->trace.trajectory,
                    "write time_s,scheduled_speed_mps,achieved_speed_mps as CSV to this file");
  trace->add_flag("--json", p->trace.json, "one JSON document on stdout");
  p->commands.push_back({trace, [q = p] { return RunTrace(q->trace); }});
}

// convergence: the DP fuel on a sequence of refined grids.
void AddConvergenceCommand(CLI::App* app, Parsed* p) {
  CLI::App* conv = app->add_subcommand("convergence", "DP fuel for a sequence of refined grids");
  AddDesignAndCycle(conv, &p->convergence.design, &p->convergence.cycle);
  AddModelFlags(conv, &p->convergence.model);
  AddDpFlags(conv, &p->convergence.dp);
  conv->add_option("--soc-steps", p->convergence.soc_steps, "comma-separated SOC steps, each in (0, 0.1]")
      ->capture_default_str();
  conv->add_option("--control-counts", p->convergence.control_counts,
                   "comma-separated torque-control counts, each in [2, 1001]; default: --controls");
  conv->add_flag("--json", p->convergence.json, "one JSON document on stdout");
  p->commands.push_back({conv, [q = p] { return RunConvergence(q->convergence); }});
}

// line-scan: the DP fuel along a line in one design variable.
void AddLineScanCommand(CLI::App* app, Parsed* p) {
  CLI::App* scan = app->add_subcommand(
      "line-scan", "DP fuel along a line in one normalized variable: the grid noise behind fd_step");
  AddDesignAndCycle(scan, &p->line_scan.design, &p->line_scan.cycle);
  AddModelFlags(scan, &p->line_scan.model);
  AddDpFlags(scan, &p->line_scan.dp);
  AddSpanFlag(scan, &p->line_scan.dp);
  std::vector<std::string> names;
  for (const engine::DesignVariableInfo& info : engine::DesignVariableInfos()) names.push_back(info.name);
  scan->add_option("--variable", p->line_scan.variable, "the design variable scanned")
      ->check(OneOf(names))
      ->capture_default_str();
  scan->add_option("--points", p->line_scan.points, "points of the scan, range [5, 100001]")
      ->check(IntRange(5, 100001))
      ->capture_default_str();
  scan->add_option("--step", p->line_scan.step, "spacing in normalized units, range (0, 0.1]")
      ->check(FiniteRange(0, 0.1, /*open_low=*/true))
      ->capture_default_str();
  scan->add_flag("--json", p->line_scan.json, "one JSON document on stdout");
  p->commands.push_back({scan, [q = p] { return RunLineScan(q->line_scan); }});
}

// study: a sizing study (DOE, then the optimizer).
void AddStudyCommand(CLI::App* app, Parsed* p) {
  CLI::App* study = app->add_subcommand(
      "study", "a sizing study: optimal Latin hypercube, then SQP; Table 3 and the effect Pareto");
  study->add_option("--spec", p->study.spec, "a hevsize.v1.StudySpec in proto3 JSON, as for hevsize submit (cycles[].name: builtin, a name under "
                    "--cycles-dir, or a CSV path); default: the built-in defaults");
  study->add_option("--cycle", p->study.cycle, "one cycle (builtin or a CSV file) instead of the spec's");
  study->add_option("--cycles-dir", p->study.cycles_dir,
                    "resolve the spec's cycle names (other than builtin) as DIR/NAME.csv, as hevsize-server "
                    "--cycles-dir does; default: none (names are file paths)");
  p->doe_opt = study->add_option("--doe", p->doe, "DOE size, range [0, 10000] (0: 5 x free variables); "
                                                  "default: the spec's (0)")
                   ->check(IntRange(0, engine::kMaxDoeSize));
  p->seed_opt = study->add_option("--seed", p->seed, "LHS seed, range [0, 2^53]; default: the spec's (1)")
                    ->check(IntRange(0, 9007199254740992LL));
  p->optimizer_opt = study->add_option("--optimizer", p->optimizer, "slsqp, cobyla, bobyqa or none; default: "
                                                                    "the spec's (slsqp)")
                         ->check(OneOf({"slsqp", "cobyla", "bobyqa", "none"}));
  p->iterations_opt = study->add_option("--max-iterations", p->max_iterations,
                                        "optimizer iterations, range [1, 10000]; default: the spec's (30)")
                          ->check(IntRange(1, 10000));
  AddModelFlags(study, &p->study.model);
  p->objective_opt = study->add_option("--objective", p->objective,
                                       "fuel (weighted L/100 km) or tco (retail cost + discounted lifetime fuel "
                                       "cost, model spec section 11); default: the spec's (fuel)")
                         ->check(OneOf({"fuel", "tco"}));
  study->add_option("--controller", p->study.controller,
                    "what a design's fuel is: dp (the DP's bound), ecms (adaptive ECMS tuned on each cycle) or "
                    "rules (rules extracted from the design's DP), their corrected fuel")
      ->check(OneOf({"dp", "ecms", "rules"}))
      ->capture_default_str();
  p->study.threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  study->add_option("--threads", p->study.threads, "parallel evaluations, range [1, 256]; default: the cores")
      ->check(IntRange(1, 256))
      ->capture_default_str();
  study->add_option("--out", p->study.out, "write evaluations.csv and result.json (the StudyResult in proto3 JSON) into this directory");
  study->add_flag("--json", p->study.json, "the result as one JSON document on stdout: a hevsize.v1.StudyResult in proto3 JSON");
  study->add_flag("--quiet", p->study.quiet, "no progress bar on stderr");
  p->commands.push_back({study, [q = p] {
                           if (q->doe_opt->count() > 0) q->study.doe = q->doe;
                           if (q->seed_opt->count() > 0) q->study.seed = q->seed;
                           if (q->optimizer_opt->count() > 0) q->study.optimizer = q->optimizer;
                           if (q->iterations_opt->count() > 0) q->study.max_iterations = q->max_iterations;
                           if (q->objective_opt->count() > 0) q->study.objective = q->objective;
                           return RunStudyCommand(q->study);
                         }});
}

// pareto: the fuel-cost Pareto front.
void AddParetoCommand(CLI::App* app, Parsed* p) {
  CLI::App* pareto = app->add_subcommand(
      "pareto", "the fuel-cost Pareto front by the epsilon-constraint method: the fuel study, the cheapest "
                "feasible design, then fuel minimized under an even sweep of retail-cost bounds");
  pareto->add_option("--spec", p->pareto.spec, "a hevsize.v1.StudySpec in proto3 JSON, as for study; default: the "
                                               "built-in defaults");
  pareto->add_option("--cycle", p->pareto.cycle, "one cycle (builtin or a CSV file) instead of the spec's");
  AddModelFlags(pareto, &p->pareto.model);
  pareto->add_option("--cycles-dir", p->pareto.cycles_dir, "resolve the spec's cycle names as DIR/NAME.csv, as for study");
  pareto->add_option("--points", p->pareto.points, "epsilon values of the sweep, both ends included, range [2, 100]; "
                                               "default: the spec's pareto.points (10)")
      ->check(IntRange(2, 100));
  pareto->add_option("--max-iterations", p->pareto.max_iterations_per_point,
                     "SLSQP iterations of each epsilon run, range [1, 10000]; default: the spec's "
                     "pareto.maxIterationsPerPoint (15)")
      ->check(IntRange(1, 10000));
  p->pareto.threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  pareto->add_option("--threads", p->pareto.threads, "parallel evaluations, range [1, 256]; default: the cores")
      ->check(IntRange(1, 256))
      ->capture_default_str();
  pareto->add_flag("--json", p->pareto.json,
                   "one JSON document on stdout: {\"front\": [{\"design\", \"l_per_100km\", \"retail_cost_usd\", "
                   "\"tco_usd\", \"feasible\", ...}], ...}");
  pareto->add_flag("--quiet", p->pareto.quiet, "no progress on stderr");
  p->commands.push_back({pareto, [q = p] { return RunParetoCommand(q->pareto); }});
}

// control: the causal controllers against the DP bound.
void AddControlCommand(CLI::App* app, Parsed* p) {
  CLI::App* control = app->add_subcommand(
      "control", "causal controllers against the DP: DP, ECMS and DP-extracted rule fuel, gaps, final SOC, shifts, "
                 "engine starts; tuned on --tune-cycle, run unchanged on each --cycle");
  control->add_option("--design", p->control.design,
                      "SPEC: baseline, paper-optimum or k=v,... over the baseline (keys " +
                          engine::DesignVariableNames() + "; each within its bounds)")
      ->capture_default_str();
  control->add_option("--cycle", p->control.cycles,
                      "evaluation cycle (repeatable): builtin or a CSV file time_s,speed_mps[,grade]; default builtin");
  control->add_option("--tune-cycle", p->control.tune_cycles,
                      "tuning cycle (repeatable): ECMS's s0 is tuned and the rules extracted here; default: the "
                      "first --cycle");
  control->add_option("--controller", p->control.controller, "ecms, rules or all")
      ->check(OneOf({"ecms", "rules", "all"}))
      ->capture_default_str();
  control->add_option("--k-p", p->control.k_p, "ECMS SOC feedback gain k_p [-], range [0, 1000]")
      ->check(FiniteRange(0, 1000))
      ->capture_default_str();
  control->add_option("--soc-gain", p->control.soc_gain,
                      "the rules' SOC correction of the motor share [per unit SOC], range [0, 1000]")
      ->check(FiniteRange(0, 1000))
      ->capture_default_str();
  AddModelFlags(control, &p->control.model);
  control->add_flag("--json", p->control.json, "one JSON document on stdout");
  p->commands.push_back({control, [q = p] { return RunControl(q->control); }});
}

std::unique_ptr<Parsed> MakeApp() {
  auto p = std::make_unique<Parsed>();
  p->app = std::make_unique<CLI::App>("hevsize-engine: the offline tool of hevsize (no server). Sizing of a heavy "
                                      "parallel hybrid truck: performance checks, the DP of one design, a sizing "
                                      "study.\nExit codes: 0 success, 2 bad input (a one-line message on stderr).",
                                      "hevsize-engine");
  CLI::App& app = *p->app;
  app.set_version_flag("--version", std::string("hevsize-engine ") + kVersion);
  app.require_subcommand(0, 1);
  app.allow_extras();

  AddPerformanceCommand(&app, p.get());
  AddCycleStatsCommand(&app, p.get());
  AddFitEngineCommand(&app, p.get());
  AddEvaluateCommand(&app, p.get());
  AddTraceCommand(&app, p.get());
  AddControlCommand(&app, p.get());
  AddConvergenceCommand(&app, p.get());
  AddLineScanCommand(&app, p.get());
  AddStudyCommand(&app, p.get());
  AddParetoCommand(&app, p.get());
  for (auto& [sub, run] : p->commands) sub->allow_extras();
  return p;
}

// The first flag-like token in `extras` becomes "unknown flag --x", else
// "unexpected argument 'x'".
std::string ExtrasMessage(const std::string& command, const std::vector<std::string>& extras) {
  for (const std::string& e : extras) {
    if (e.size() > 1 && e[0] == '-') {
      const std::string name = e.substr(0, e.find('='));
      return (command.empty() ? "" : command + ": ") + "unknown flag " + name;
    }
  }
  return (command.empty() ? "" : command + ": ") + "unexpected argument '" + extras.front() + "'";
}

}  // namespace

std::string HelpText(const std::string& command) {
  const std::unique_ptr<Parsed> p = MakeApp();
  if (command.empty()) return p->app->help();
  return p->app->get_subcommand(command)->help("hevsize-engine");
}

int RunCommandLine(const std::vector<std::string>& args) {
  const std::unique_ptr<Parsed> p = MakeApp();
  CLI::App& app = *p->app;
  if (args.empty()) {
    std::cerr << "hevsize-engine: missing COMMAND (see hevsize-engine --help)\n";
    return kExitBadInput;
  }
  if (args[0] == "help") {
    std::cout << app.help();
    return kExitOk;
  }
  if (!args[0].empty() && args[0][0] != '-') {
    bool known = false;
    for (const auto& [sub, run] : p->commands) known = known || sub->get_name() == args[0];
    if (!known) {
      std::cerr << "hevsize-engine: unknown command '" << args[0] << "' (see hevsize-engine --help)\n";
      return kExitBadInput;
    }
  }
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 takes the arguments in reverse
  try {
    app.parse(reversed);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string what = e.what();
    for (char& c : what) {
      if (c == '\n') c = ' ';
    }
    std::cerr << "hevsize-engine: " << what << "\n";
    return kExitBadInput;
  }
  if (!app.remaining().empty()) {
    std::cerr << "hevsize-engine: " << ExtrasMessage("", app.remaining()) << "\n";
    return kExitBadInput;
  }
  for (const auto& [sub, run] : p->commands) {
    if (!sub->parsed()) continue;
    if (!sub->remaining().empty()) {
      std::cerr << "hevsize-engine: " << ExtrasMessage(sub->get_name(), sub->remaining()) << "\n";
      return kExitBadInput;
    }
    return run();
  }
  std::cerr << "hevsize-engine: missing COMMAND (see hevsize-engine --help)\n";
  return kExitBadInput;
}

}  // namespace hevsize::tool
