// Copyright 2026 The hevsize Authors.
//
// The subcommands of hevsize-engine, the offline tool (links the engine, the
// renderings of engine/report and, for the proto3 JSON of `study`, api/). command_line.h parses
// the command line (CLI11) into the argument structs below; each Run* takes
// its struct, prints to stdout (results) and stderr (errors, progress), and
// returns the process exit code:
//   0  success (for `performance`: the report was produced, feasible or not)
//   2  bad input: a flag, a file, a value; a one-line message on stderr
//
// The defaults of the structs are the defaults of the flags (the help text
// prints them); ranges are checked by the command line (CLI11 validators)
// and again by the engine where it owns the rule (ValidateDpOptions,
// ValidateStudySpec, ValidateDesign).
//
// Thread safety: each Run* is for one thread (it writes std::cout/std::cerr).
#ifndef HEVSIZE_TOOLS_HEVSIZE_ENGINE_COMMANDS_H_
#define HEVSIZE_TOOLS_HEVSIZE_ENGINE_COMMANDS_H_

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/common/json.h"
#include "engine/common/status.h"
#include "engine/control/ecms.h"
#include "engine/control/rule_extraction.h"
#include "engine/cycle/drive_cycle.h"
#include "engine/design/evaluator.h"
#include "engine/design/pareto.h"
#include "engine/design/study_spec.h"
#include "engine/dp/dp_options.h"
#include "engine/powertrain/design_variables.h"
#include "engine/powertrain/model_parameters.h"
#include "engine/powertrain/powertrain.h"

namespace hevsize::tool {

inline constexpr int kExitOk = 0;
inline constexpr int kExitBadInput = 2;

// Prints "hevsize-engine: <message>" on stderr and returns kExitBadInput.
int Fail(const Status& s);

// "builtin" (or empty) gives the built-in cycle; anything else is a CSV path.
// The cycle's step must equal the model's Ts. A cycle file is refused by the
// validity rules of engine/cycle/drive_cycle.h; its warnings (CycleWarnings)
// are printed on stderr as "hevsize-engine: warning: <path>: <warning>".
StatusOr<engine::DriveCycle> LoadCycle(const std::string& spec, const engine::ModelParameters& params);

// --profile and --payload-kg: the model of every command that evaluates a
// design (performance, evaluate, trace, convergence, line-scan, study).
struct ModelArgs {
  std::string profile = engine::kDefaultProfile;  // paper-2012 | hevsize-2026 (engine::ModelForProfile)
  double payload_kg = 0;               // [0, 20000] kg, added to M in both profiles
  bool given = false;                  // either flag is on the command line (study, pareto: it
                                       // replaces the spec's `model`)
};
// Sets "cost_usd": {"battery", "motor", "engine", "retail"} (model spec
// section 11 at the spec's default prices) on `j`, and, when `l_per_100km` is
// finite and >= 0, "fuel_cost_usd" and "tco_usd", with "battery_replacement"
// (ReplacementJson) when battery_life_km > 0 (hevsize-2027: model spec 13.2).
void SetCostJson(const engine::ModelParameters& params, const engine::DesignVariables& design, double l_per_100km,
                 Json* j, double battery_life_km = 0.0);
// {"pack_price_usd", "life_km", "life_years", "replacements", "times_years",
// "replacement_cost_usd", "used_fraction_at_end", "credit_usd", "net_usd"}.
Json ReplacementJson(const engine::PackReplacement& r);
// The wear of one cycle (CycleFuel::has_wear): {"damage", "damage_per_100km",
// "life_km", "life_years" (default mileage schedule), "peak_c_rate",
// "rms_c_rate", "throughput_ah", "equivalent_full_cycles" (one pass),
// "lifetime_equivalent_full_cycles" (over the default 10-year life)}; and
// the same as text lines.
Json BatteryWearJson(const engine::CycleFuel& w);
std::string BatteryWearText(const engine::CycleFuel& w);

// ModelForProfile(profile) with vehicle.payload_kg = payload_kg, validated
// (the errors name --profile / --payload-kg).
StatusOr<engine::ModelParameters> ReadModel(const ModelArgs& m);

// --soc-step, --controls, --beta, --threads, --boundary (DpOptions' fields,
// defaults and ranges).
struct DpArgs {
  engine::DpOptions options;           // soc_step, torque_controls, shift_penalty_g, threads, pack_wear_g_per_kwh
  std::string boundary = "level-set";  // "level-set" | "naive"
  // --tco-wear: pack_wear_g_per_kwh = PackWearWeightGPerKwh(the default
  // prices, model) (the TCO study's DP; hevsize-2027 only).
  bool tco_wear = false;
};

// What the DP commands start from: the model, the design, the cycle, the DP
// options and the design's powertrain under the model.
struct DpSetup {
  engine::ModelParameters params;
  engine::DpOptions options;
  engine::DriveCycle cycle;
  engine::DesignVariables design;
  std::optional<engine::Powertrain> powertrain;  // always set by ReadDpSetup
};
StatusOr<DpSetup> ReadDpSetup(const ModelArgs& model, const DpArgs& dp, const std::string& design,
                              const std::string& cycle);

struct PerformanceArgs {
  ModelArgs model;
  std::vector<std::string> designs;  // --design, repeatable; none: "baseline"
  std::string cycle = "builtin";
  bool json = false;
};
int RunPerformance(const PerformanceArgs& a);

struct CycleStatsArgs {
  std::vector<std::string> files;  // exactly one FILE or "builtin"
  bool json = false;
};
int RunCycleStats(const CycleStatsArgs& a);

struct FitEngineArgs {
  std::vector<std::string> files;        // exactly one MAP.csv
  std::optional<double> displacement_l;  // required, (0, 100] L
  double stroke_m = 0.125;               // (0, 10] m
  double lhv_mj_kg = 43.1;               // (0, 1000] MJ/kg
  bool json = false;
};
int RunFitEngine(const FitEngineArgs& a);

struct EvaluateArgs {
  ModelArgs model;
  DpArgs dp;
  std::string design = "baseline";
  std::string cycle = "builtin";
  std::string trajectory;  // empty: none
  bool json = false;
  bool error_estimate = true;  // DpOptions::error_estimate (--error-estimate / --no-error-estimate)
  // --controller ecms | rules: after the DP, the causal controller tuned on
  // --tune-cycle(s) (default: --cycle) as `control` tunes it, run on --cycle;
  // its fuel, corrected fuel, final SOC, shifts, engine starts, parameters
  // and its gap to the DP. --export-strategy DIR writes the strategy
  // (engine/control/strategy_io.h); --import-strategy DIR runs a stored one
  // unchanged (no tuning; --controller must then be dp, the default, or the
  // strategy's own).
  std::string controller = "dp";
  std::vector<std::string> tune_cycles;
  std::string export_strategy;
  std::string import_strategy;
};
int RunEvaluate(const EvaluateArgs& a);

// trace: the achievable trace (model spec section 12) of one design on one
// cycle: distance shortfall, largest speed deficit, seconds at full power and
// whether the shortfall is within the model's bounds.trace_shortfall_max_percent (1 %); exit 0
// whether within or not. --trajectory writes time_s,scheduled_speed_mps,
// achieved_speed_mps.
struct TraceArgs {
  ModelArgs model;
  std::string design = "baseline";
  std::string cycle = "builtin";
  std::string trajectory;  // empty: none
  bool json = false;
};
int RunTrace(const TraceArgs& a);

// control: the causal controllers (engine/control/control_comparison.h)
// against the DP for one design: DP, ECMS and rule fuel on each --cycle, their
// gaps, final SOC, shifts and engine starts, with ECMS's s0 tuned and the rules
// extracted on the --tune-cycle(s) (default: the first --cycle) and run
// unchanged on every --cycle.
struct ControlArgs {
  ModelArgs model;
  std::string design = "baseline";
  std::vector<std::string> cycles;       // --cycle, repeatable; none: builtin
  std::vector<std::string> tune_cycles;  // --tune-cycle, repeatable; none: the first cycle
  std::string controller = "all";        // ecms | rules | all
  double k_p = engine::EcmsOptions{}.k_p;                  // EcmsOptions::k_p
  double soc_gain = engine::RuleExtractionOptions{}.soc_gain;  // RuleExtractionOptions::soc_gain
  bool json = false;
};
int RunControl(const ControlArgs& a);

struct ConvergenceArgs {
  ModelArgs model;
  DpArgs dp;
  std::string design = "baseline";
  std::string cycle = "builtin";
  std::string soc_steps = "0.02,0.01,0.005,0.0025,0.00125";
  std::string control_counts;  // empty: --controls
  bool json = false;
};
int RunConvergence(const ConvergenceArgs& a);

struct LineScanArgs {
  ModelArgs model;
  DpArgs dp;
  std::string design = "baseline";
  std::string cycle = "builtin";
  std::string variable = "motorp";
  int points = 41;       // [5, 100001]
  double step = 0.0005;  // (0, 0.1] normalized
  bool json = false;
};
int RunLineScan(const LineScanArgs& a);

// A `study --spec` file: a hevsize.v1.StudySpec in proto3 JSON (the schema of
// `hevsize submit`; api::StudySpecFromJsonText, an unknown field is an error
// naming it), values checked by api::StudySpecFromProto; errors start with
// `source`. Unlike the service, cycles[i].name may be a CSV path ("builtin"
// or a file, as --cycle); weight 0 means 1. No cycles: the built-in one.
// When `model` is not null it receives the spec's `model` (ModelSelection, read
// by api::ModelFromProto as the server reads it; errors name `source: model`)
// when the spec sets that field, else nullopt.
StatusOr<engine::StudySpec> ReadStudySpecFile(std::string_view text, std::string_view source,
                                              std::optional<engine::ModelParameters>* model = nullptr);

struct StudyArgs {
  ModelArgs model;
  std::string spec;    // a StudySpec file (proto3 JSON); empty: the defaults
  std::string cycle;   // empty: the spec's cycles
  // Where a spec's cycle names resolve, as the server's --cycles-dir: a name
  // ([a-z0-9_-]{1,64}) other than builtin is DIR/NAME.csv. Empty: names are
  // file paths.
  std::string cycles_dir;
  // Unset: the spec's value.
  std::optional<int> doe;                // [0, 100000]
  std::optional<std::uint64_t> seed;     // [0, 2^53]
  std::optional<std::string> optimizer;  // slsqp | cobyla | bobyqa | none
  std::optional<int> max_iterations;     // [1, 10000]
  std::optional<std::string> objective;  // fuel | tco
  // StudySpec::controller: dp | ecms | rules (the spec JSON, proto3, does not
  // carry it: this flag is its only source offline).
  std::string controller = "dp";
  int threads = 1;                       // [1, 256]; the command line defaults it to the cores
  std::string out;                       // empty: no directory
  bool json = false;
  bool quiet = false;
};
int RunStudyCommand(const StudyArgs& a);

// A study spec and its cycles, loaded as `study` does: --spec (or the
// defaults), --cycle replacing the spec's cycles, names under --cycles-dir;
// the model: --profile / --payload-kg (ReadModel) when either is given
// (model.given; it replaces the spec's whole model, as --doe or --seed replace
// the spec's values), else the spec's `model` when it sets one (as on the
// server), else the default profile (hevsize-2026). Errors name the flag or the file.
struct StudySetup {
  engine::StudySpec spec;
  engine::ModelParameters params;
  std::vector<engine::DriveCycle> cycles;
  std::vector<engine::WeightedCycle> weighted;
};
StatusOr<StudySetup> LoadStudySetup(const std::string& spec_file, const std::string& cycle,
                                    const std::string& cycles_dir, const ModelArgs& model);

// hevsize-engine pareto: the fuel-cost Pareto front (engine/design/pareto.h).
struct ParetoArgs {
  ModelArgs model;
  std::string spec;                  // as StudyArgs
  std::string cycle;
  std::string cycles_dir;
  // Override the spec's `pareto` settings (default 10 points, 15 iterations).
  std::optional<int> points;                    // ParetoOptions::points, [2, 100]
  std::optional<int> max_iterations_per_point;  // [1, 10000]
  int threads = 1;                   // [1, 256]; the command line defaults it to the cores
  bool json = false;                 // {"front": [...], ...} on stdout
  bool quiet = false;
};
int RunParetoCommand(const ParetoArgs& a);
// The front as a text table (one line per point, the TCO optimum marked).
std::string ParetoFrontTable(const engine::ParetoResult& r);

// The file a spec's cycle name stands for: "builtin" stays; with a non-empty
// `cycles_dir`, a stored-cycle name ([a-z0-9_-]{1,64}) is cycles_dir/NAME.csv
// (so one spec file runs on the server and offline); anything else is a path.
std::string ResolveCycleName(const std::string& name, const std::string& cycles_dir);

}  // namespace hevsize::tool

#endif  // HEVSIZE_TOOLS_HEVSIZE_ENGINE_COMMANDS_H_
