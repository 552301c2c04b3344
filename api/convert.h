// Copyright 2026 The hevsize Authors.
//
// The one seam between the wire types (hevsize.v1 protos) and the engine's
// structs, shared by the server, the client and hevsize-engine (library
// hevsize_api; it links no server code). Everything that comes in is validated before it reaches the
// engine: a request that fails gets INVALID_ARGUMENT whose message names the
// field path and the bound ("spec.variables.bat_ah.lower = 0.2 is below the
// model bound 0.5", "design.bat_ah = nan is not a finite number"), so that
// NaN, Inf, out-of-bounds and unknown values never reach it. A StudySpec is
// only converted here (enums, names, finite numbers: what only the wire can
// get wrong); its ranges and rules are engine::ValidateStudySpec's, whose
// messages name the same proto paths.
//
// Pure functions; thread-safe.
#ifndef HEVSIZE_API_CONVERT_H_
#define HEVSIZE_API_CONVERT_H_

#include <array>
#include <string>
#include <vector>

#include "engine/common/status.h"
#include "engine/design/cost_model.h"
#include "engine/design/evaluator.h"
#include "engine/design/pareto.h"
#include "engine/design/response_surface.h"
#include "engine/design/study.h"
#include "engine/design/study_spec.h"
#include "engine/dp/dp_options.h"
#include "engine/powertrain/component_mass.h"
#include "engine/powertrain/model_parameters.h"
#include "engine/powertrain/design_variables.h"
#include "engine/report/table3.h"
#include "hevsize/v1/sizing_service.pb.h"

namespace hevsize::api {

// Cycles of one request or study at most.
inline constexpr int kMaxCyclesPerRequest = 16;

// The design variable `index` of a DesignVariables message, in the canonical
// order of engine::DesignVariableInfos() (whose names are the message's
// field names), all 8 of them, and back. No validation.
double DesignValue(const hevsize::v1::DesignVariables& p, int index);
std::array<double, engine::kNumDesignVariables> DesignArrayFromProto(const hevsize::v1::DesignVariables& p);
hevsize::v1::DesignVariables DesignArrayToProto(const std::array<double, engine::kNumDesignVariables>& v);

// Design variables: every value finite and inside the model bounds. `field`
// prefixes the messages ("design", "designs[3]").
StatusOr<engine::DesignVariables> DesignFromProto(const hevsize::v1::DesignVariables& p, const std::string& field);
hevsize::v1::DesignVariables DesignToProto(const engine::DesignVariables& d);

// StudySpec.variables as the engine's 8 variables in canonical order: each
// VariableSpec by its name, the unlisted ones free over the model bounds; an
// unset (zero) lower or upper is the model bound, an unset value the
// baseline. INVALID_ARGUMENT for an unknown or repeated name
// ("spec.variables[2].name = 'battery' is not a design variable (...)") or a
// non-finite number, used or not ("spec.variables.bat_ah.lower = nan is not
// a finite number"); the bounds are engine::ValidateStudySpec's.
StatusOr<std::array<engine::StudyVariable, engine::kNumDesignVariables>> VariablesFromProto(
    const google::protobuf::RepeatedPtrField<hevsize::v1::VariableSpec>& p, const std::string& field);
// The 8 variables as StudySpec.variables, canonical order, every field set.
void VariablesToProto(const std::array<engine::StudyVariable, engine::kNumDesignVariables>& v,
                      google::protobuf::RepeatedPtrField<hevsize::v1::VariableSpec>* out);

// DP settings over the engine defaults (zero = default).
StatusOr<engine::DpOptions> DpOptionsFromProto(const hevsize::v1::DpSettings& p, const std::string& field);

// A CycleRef's weight: finite and >= 0, 0 meaning 1 (INVALID_ARGUMENT naming
// `field`, "spec.cycles[1].weight = -1 must be >= 0 (0 means 1)").
StatusOr<double> CycleWeightFromProto(double weight, const std::string& field);

// Cycle references: names only ([a-z0-9_-]{1,64} or "builtin"), weights as
// CycleWeightFromProto; an empty list is the built-in cycle.
StatusOr<std::vector<engine::StudyCycleSpec>> CyclesFromProto(
    const google::protobuf::RepeatedPtrField<hevsize::v1::CycleRef>& p, const std::string& field);

// The whole spec: converted here (the enums, the variables' names, the
// cycles as CyclesFromProto, every number finite; messages "spec.optimizer =
// 99 is not an Optimizer value"), then validated by engine::ValidateStudySpec,
// whose messages name the same proto paths ("spec.doe_size = 1 must be 0 (5 x
// free variables) or in [2, 10000]").
StatusOr<engine::StudySpec> StudySpecFromProto(const hevsize::v1::StudySpec& p);
hevsize::v1::StudySpec StudySpecToProto(const engine::StudySpec& s);

hevsize::v1::StudyPhase PhaseToProto(engine::StudyPhase p);
hevsize::v1::Optimizer OptimizerToProto(engine::StudyOptimizer o);

// The model a request selects: ModelForProfile(profile, or engine::kDefaultProfile,
// "hevsize-2027", when empty) with
// the payload, validated; INVALID_ARGUMENT naming `field` ("spec.model.profile").
StatusOr<engine::ModelParameters> ModelFromProto(const hevsize::v1::ModelSelection& p, const std::string& field);
hevsize::v1::ModelSelection ModelToProto(const engine::ModelParameters& params);

hevsize::v1::StudyTermination TerminationToProto(engine::StudyTermination t);

// One cycle's DP figures, both ways.
hevsize::v1::CycleResult CycleFuelToProto(const engine::CycleFuel& c);
engine::CycleFuel CycleFuelFromProto(const hevsize::v1::CycleResult& c);

// The wire status of a study record: PERFORMANCE_INFEASIBLE when a
// performance constraint fails (no DP), else the DP's status.
hevsize::v1::EvaluationStatus EvaluationStatusToProto(bool performance_ok, const engine::DpOutcome& dp);

// A study's baseline / best DOE point / optimum as a DesignEvaluation (no key:
// the study result does not depend on the cache), with its mass under
// `model` and the summary's cost figures.
hevsize::v1::DesignEvaluation DesignSummaryToProto(const engine::DesignSummary& s,
                                                   const engine::ModelParameters& model);

// Mass and cost of `design` (model spec sections 10, 11) into `out`:
// vehicle_mass_kg and component_mass under `model`, cost with `cost`, and,
// when `feasible` with a finite l_per_100km >= 0, fuel_cost_usd and tco_usd
// (engine::ComputeTco), and with a `battery_life_km` > 0 (the DP outcome's,
// hevsize-2027; 0: no wear) the pack replacements (model spec section 13.2)
// in `replacement` and in tco_usd. `design` must be valid (DesignFromProto)
// and `model` and `cost` validated.
void SetMassAndCost(const engine::ModelParameters& model, const engine::CostParameters& cost,
                    const engine::DesignVariables& design, bool feasible, double l_per_100km,
                    double battery_life_km, hevsize::v1::DesignEvaluation* out);

// Pack replacements (engine::PackReplacement), both ways.
hevsize::v1::PackReplacement PackReplacementToProto(const engine::PackReplacement& r);
engine::PackReplacement PackReplacementFromProto(const hevsize::v1::PackReplacement& p);

// A DP outcome's battery wear (DpOutcome::battery_damage_per_100km ...
// wear_cost_g) into `p`, and back: FromProto sets o->has_wear (the message's
// presence is has_wear).
void OutcomeWearToProto(const engine::DpOutcome& o, hevsize::v1::OutcomeWear* p);
void OutcomeWearFromProto(const hevsize::v1::OutcomeWear& p, engine::DpOutcome* o);

// The equivalent full cycles of one pack life of `e`: the cycles' full
// cycles per pass over their damage per pass, sum(equivalent_full_cycles) /
// sum(battery_damage) (exact for one cycle; for several, each driven once in
// turn); 0 when no cycle wears the pack.
double PackLifeFullCycles(const hevsize::v1::DesignEvaluation& e);

// CostSettings: unset fields keep the spec's defaults; the result is
// validated (INVALID_ARGUMENT naming `field`.name and the bound).
StatusOr<engine::CostParameters> CostFromProto(const hevsize::v1::CostSettings& p, const std::string& field);
hevsize::v1::CostSettings CostToProto(const engine::CostParameters& c);
hevsize::v1::ComponentCost ComponentCostToProto(const engine::ComponentCost& c);

// A Pareto study's front (StudyResult.pareto).
hevsize::v1::ParetoFront ParetoFrontToProto(const engine::ParetoResult& r);

hevsize::v1::ResponseSurface ResponseSurfaceToProto(const engine::ResponseSurface& rs);
// Its inverse for drawing a stored surface (figures): the terms, variables
// and fit figures; MODEL_UNSPECIFIED reads as the full quadratic; `pareto`
// is not read (engine::ResponseSurface::Pareto() derives it from the terms).
// No validation: the caller checks the term indices before use.
engine::ResponseSurface ResponseSurfaceFromProto(const hevsize::v1::ResponseSurface& p);

// The paper's Table 3 rows in physical units (report::Table3Lines of `r`, a
// result of `spec` under `model`), and a wire row back as a line to render
// (a missing baseline or optimum is none).
std::vector<hevsize::v1::Table3Row> Table3Rows(const engine::StudySpec& spec, const engine::ModelParameters& model,
                                               const engine::StudyResult& r);
report::Table3Line Table3LineFromProto(const hevsize::v1::Table3Row& row);

// A study summary's fuel and TCO for report::ChangeText: feasible iff
// status OPTIMAL; an unset design reads as infeasible.
report::ObjectiveFigures ObjectiveFiguresFromProto(const hevsize::v1::DesignEvaluation& e);
// report::InfeasibleNote of a study summary's design (`has`: it is set).
std::string InfeasibleNoteFromProto(bool has, const hevsize::v1::DesignEvaluation& e);
// The title, change line and notes of a finished study's Table 3 for
// report::Table3Text (CLI, report, dashboard): "Table 3 (baseline vs
// optimum); objective TCO [$]", "fuel ... L/100 km (+2.86 %), TCO ... $
// (-9.70 %)", and "baseline infeasible: ..." / "optimum unavailable".
struct Table3Heading {
  std::string title;
  std::string change;
  std::vector<std::string> notes;
};
Table3Heading Table3HeadingFromProto(hevsize::v1::StudyObjective objective, bool has_baseline,
                                     const hevsize::v1::DesignEvaluation& baseline, bool has_optimum,
                                     const hevsize::v1::DesignEvaluation& optimum);
// The engine's objective of a wire value (UNSPECIFIED: fuel).
engine::StudyObjective ObjectiveFromProto(hevsize::v1::StudyObjective o);

// The whole typed result of a study (Study.result; `hevsize-engine study
// --json`). Deterministic: the same result gives the same bytes.
// `model` gives the summaries' masses.
hevsize::v1::StudyResult StudyResultToProto(const engine::StudySpec& spec, const engine::StudyResult& r,
                                            const engine::ModelParameters& model);
// A kPareto study: its fuel study's result with `pareto` set to the front.
hevsize::v1::StudyResult ParetoStudyResultToProto(const engine::StudySpec& spec, const engine::ParetoResult& r,
                                                  const engine::ModelParameters& model);

// One evaluation record of a study as StudyResult.evaluations lists it (a
// non-finite scaled constraint as 1e300).
hevsize::v1::StudyPoint StudyPointToProto(const engine::EvaluationRecord& e);

// Constraint checks (engine) to wire values.
void ChecksToProto(const std::vector<engine::ConstraintCheck>& checks,
                   google::protobuf::RepeatedPtrField<hevsize::v1::ConstraintValue>* out);

// Cycle names are [a-z0-9_-]{1,64}; "builtin" is reserved for the built-in cycle.
Status ValidateCycleName(const std::string& name, const std::string& field);

}  // namespace hevsize::api

#endif  // HEVSIZE_API_CONVERT_H_
