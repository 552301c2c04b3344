// Copyright 2026 The hevsize Authors.
//
// StudySpec: what a user asks of a sizing study (model spec section 9; the
// paper's section 4 and Figure 3). Plain data with documented defaults and one
// validation function whose messages name the field and the bound.
//
// The document a user writes is the proto3 JSON of hevsize.v1.StudySpec
// (api/proto_json.h, converted by api/convert.h), the one schema of both
// tools and the API; ValidateStudySpec names its fields by their proto paths.
// (The engine-form JSON that schema 1 of the server's store wrote is read only
// by that store's migration: server/study/legacy_spec_json.h.)
#ifndef HEVSIZE_ENGINE_DESIGN_STUDY_SPEC_H_
#define HEVSIZE_ENGINE_DESIGN_STUDY_SPEC_H_

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "engine/common/status.h"
#include "engine/design/cost_model.h"
#include "engine/design/evaluator.h"
#include "engine/design/latin_hypercube.h"
#include "engine/dp/dp_options.h"
#include "engine/powertrain/design_variables.h"
#include "engine/powertrain/model_parameters.h"

namespace hevsize::engine {

// 2^53: the largest seed that JSON (IEEE doubles) carries exactly, together
// with every smaller one; StudySpec::seed's upper bound.
inline constexpr std::uint64_t kMaxStudySeed = std::uint64_t{1} << 53;

// The largest doe_size and max_evaluations: what a server runs on its default
// limits (--max-study-memory-mb = 2048: the optimal Latin hypercube keeps an
// n x n distance table, 8 n^2 bytes, 763 MiB at n = 10000; the study's
// records about 4 kB per evaluation). Measured: docs/benchmarks/study-admission.md.
inline constexpr int kMaxDoeSize = 10000;
inline constexpr int kMaxStudyEvaluations = 100000;

enum class StudyOptimizer {
  kSlsqp,   // NLopt LD_SLSQP with finite-difference gradients (default)
  kCobyla,  // NLopt LN_COBYLA, derivative-free, constraints handled
  kBobyqa,  // NLopt LN_BOBYQA, derivative-free, constraints as a penalty
  kNone,    // DOE only
};
const char* StudyOptimizerName(StudyOptimizer o);  // "slsqp", "cobyla", "bobyqa", "none"

// What a study minimizes.
enum class StudyObjective {
  kFuel,  // the weighted L/100 km of the DP (the paper's; default)
  kTco,   // TcoUsd(retail cost, weighted L/100 km) [$] (model spec section 11)
};
const char* StudyObjectiveName(StudyObjective o);  // "fuel", "tco"

// What a study computes.
enum class StudyKind {
  kSizing,  // one optimum: baseline, optimal Latin hypercube, optimizer (default)
  kPareto,  // the fuel study, then the fuel vs retail cost front (engine/design/pareto.h)
};
const char* StudyKindName(StudyKind k);  // "sizing", "pareto"

// The epsilon-constraint sweep of a kPareto study (engine/design/pareto.h).
struct ParetoOptions {
  // Epsilon values of the sweep, both ends included. Range [2, 100]; default 10.
  int points = 10;
  // SLSQP iterations (objective calls with a gradient) of each epsilon run.
  // Range [1, 10000]; default 15.
  int max_iterations_per_point = 15;
  // A constraint whose scaled value is > -binding_tolerance at a point is
  // reported as binding there (scaled as in study.h; the cost constraint as
  // (retail - eps)/eps). Range (0, 1]; default 1e-3.
  double binding_tolerance = 1e-3;
  friend bool operator==(const ParetoOptions&, const ParetoOptions&) = default;
};

// OK, or INVALID_ARGUMENT naming the field and the bound, e.g.
// "ParetoOptions.points = 1 must be in [2, 100]". `field_prefix` names the
// fields instead of "ParetoOptions." (ValidateStudySpec: "spec.pareto.").
Status ValidateParetoOptions(const ParetoOptions& o, std::string_view field_prefix = "ParetoOptions.");

struct StudyCycleSpec {
  // "builtin" (the built-in urban-delivery cycle) or a cycle reference the
  // caller resolves: a CSV path offline, a stored cycle name on the server.
  std::string cycle = "builtin";
  double weight = 1.0;  // > 0, finite; the objective is the weighted mean L/100 km
  friend bool operator==(const StudyCycleSpec&, const StudyCycleSpec&) = default;
};

struct StudyVariable {
  bool free = true;
  double lower = 0;  // free: search bounds, inside the model bounds, lower < upper
  double upper = 0;
  double value = 0;  // fixed: the value, inside the model bounds
  friend bool operator==(const StudyVariable&, const StudyVariable&) = default;
};

struct StudySpec {
  std::string name = "study";
  std::vector<StudyCycleSpec> cycles = {StudyCycleSpec{}};
  // In the canonical order of DesignVariableInfos(); default: all free over
  // the model bounds, value = baseline.
  std::array<StudyVariable, kNumDesignVariables> variables = DefaultVariables();

  // Constraint bounds, paper eq. 3.4.
  double doh_max = 0.4;               // (0, 1]
  double top_speed_min_mph = 50;      // [0, 200]
  double accel_time_max_s = 45;       // (0, 1000]; 0-50 mph
  double grade_min_percent = 20;      // [-100, 1000]; at 6 mph

  int doe_size = 0;                   // 0: 5 x free variables; else [2, kMaxDoeSize = 10000]
  std::uint64_t seed = 1;             // [0, kMaxStudySeed] (exact in JSON)
  LhsOptions lhs;

  StudyOptimizer optimizer = StudyOptimizer::kSlsqp;
  int max_iterations = 30;            // optimizer iterations, [1, 10000]
  // DP-evaluated designs in total (the DOE, every start and the near-optimal
  // analysis), [1, kMaxStudyEvaluations = 100000].
  int max_evaluations = 2000;
  double xtol = 1e-3;                 // on the normalized variables, (0, 1]
  double ftol = 1e-5;                 // relative, [0, 1]
  // Finite-difference step on the normalized variables, (0, 0.25]. Chosen
  // from the measured DP grid noise (docs/design/study.md#finite-difference-step).
  double fd_step = 0.05;
  bool central_differences = true;    // else forward differences
  double penalty = 10;                // [0, 1e6] L/100 km per unit normalized violation
  // Multi-start: the optimizer runs from this many starts, the best feasible
  // DOE points (and the baseline) that are far apart, each to its own end
  // (engine/design/study.h; docs/design/study.md#multi-start). Range [1, 16];
  // default 4. 1 is the single run from the best DOE point.
  int starts = 4;
  // The near-optimal set: every feasible design evaluated within
  // max(grid error, near_optimal_percent % of the best) of the best
  // (engine/design/study.h). Range [0, 100] %; default 0.25.
  double near_optimal_percent = 0.25;

  // The minimized figure. kFuel reproduces the fuel-only study bit for bit.
  // kTco minimizes retail + lifetime fuel cost; the optimizer sees it in
  // fuel-equivalent units (TCO / (d fuel cost / d L/100 km)), so `penalty`,
  // `ftol` and the SLSQP scaling keep their meaning (engine/design/study.h).
  StudyObjective objective = StudyObjective::kFuel;
  // Prices, mileage, life and discount rate (model spec section 11; the
  // spec's defaults). Used for the cost figures of every evaluation and for
  // the kTco objective. Validated by ValidateStudySpec.
  CostParameters cost;

  // kSizing (default) or kPareto; `pareto` is used by kPareto only (and
  // validated always). RunStudy ignores both; RunPareto runs a kPareto spec.
  StudyKind kind = StudyKind::kSizing;
  ParetoOptions pareto;

  DpOptions dp;

  // What a design's fuel is: the DP's bound (kDp, the default), or what the
  // causal controller kEcms / kRules tuned on the study's cycles burns, its
  // corrected fuel (engine/design/evaluator.h; docs/design/control.md). The
  // offline tool's `study --controller`; the proto does not carry it yet.
  ControllerKind controller = ControllerKind::kDp;

  static std::array<StudyVariable, kNumDesignVariables> DefaultVariables();
  int num_free() const;
  int effective_doe_size() const { return doe_size > 0 ? doe_size : 5 * num_free(); }
  // The model's PerformanceBounds with this spec's constraint bounds.
  PerformanceBounds performance_bounds() const;
};

bool operator==(const StudySpec& a, const StudySpec& b);

// The root of the field paths in ValidateStudySpec's messages.
inline constexpr std::string_view kStudySpecPath = "spec";

// The one validation of a study spec, whatever it came from (the API, a file
// of hevsize-engine, a stored row): OK, or INVALID_ARGUMENT naming the field
// and the bound. The field is named by its path in hevsize.v1.StudySpec
// (proto/hevsize/v1/sizing_service.proto), rooted at "spec"; a design
// variable by its VariableSpec.name; a nested message's field by its path in
// that message. The engine names the proto's fields as plain strings:
//   "spec.doe_size = 1 must be 0 (5 x free variables) or in [2, 10000]"
//   "spec.variables.bat_ah.lower = 0.2 is below the model bound 0.5"
//   "spec.cycles[1].weight = 0 must be finite and > 0"
//   "spec.dp.soc_step = 0.5 violates 0 < soc_step <= 0.1"
//   "spec.cost.life_years = 0 must be in [1, 50]"
// StudyCycleSpec::cycle is CycleRef.name, StudyVariable::free is the negation
// of VariableSpec.fixed; the DP's thread count, which the proto does not
// carry (a server setting), is named spec.dp.threads.
Status ValidateStudySpec(const StudySpec& spec);

// The DP options of a study's evaluations: spec.dp, plus the wear price of
// model spec section 13.2 when the study minimizes TCO (objective kTco)
// under a profile with battery wear (hevsize-2027) and spec.dp names none
// (pack_wear_g_per_kwh == 0): pack_wear_g_per_kwh =
// PackWearWeightGPerKwh(spec.cost, model), so its DP minimizes fuel + w*dd.
// A fuel study, a Pareto study and the other profiles keep spec.dp.
DpOptions StudyDpOptions(const StudySpec& spec, const ModelParameters& model);

// OK, or INVALID_ARGUMENT "<prefix>pack_wear_g_per_kwh = 5 needs a profile
// with battery wear (hevsize-2027); the model is hevsize-2026" when the DP
// is asked to price wear that the model does not have.
Status ValidateDpOptionsForModel(const DpOptions& dp, const ModelParameters& model,
                                 std::string_view field_prefix = "dp.");

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_DESIGN_STUDY_SPEC_H_
