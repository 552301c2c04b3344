// Copyright 2026 The hevsize Authors.
//
// The one evaluations table and the one trajectory table: their columns
// (name, unit, meaning) and row formatters from the wire types. Every tabular
// view of evaluations uses them: `hevsize-engine study --out DIR`
// (evaluations.csv), `hevsize export --csv`, the dashboard's evaluation table
// (GET /api/v1/studies/ID/evaluations.csv) and, mirrored by one constant,
// the Python client's to_pandas(); `hevsize-engine evaluate --trajectory`
// and `hevsize evaluate --trajectory` write the one trajectory table. The
// columns are documented in docs/reference/tables.md.
//
// CSV conventions (the same in every source):
//   - a header line, then one line per row, '\n' line ends;
//   - numbers in shortest round-trip form ("0.1", "16000", "-1.5e-05");
//     "inf" for an unreachable constraint (e.g. a 0-50 mph time when 50 mph
//     is never reached); booleans "true" / "false";
//   - an empty cell where the source has no value: fuel, objective, fuel
//     cost, TCO and grid error unless OPTIMAL; mass and cost when the source
//     carries none (the listing of all stored rows); phase, iteration and the
//     scaled constraints when the row does not come from a study's point list;
//     key when the row is not a stored one (hevsize-engine); never a different
//     column set;
//   - text (status, phase, violations) escaped for display (api/display.h)
//     and quoted when it holds a comma, a double quote or a line end.
//
// Pure functions; thread-safe.
#ifndef HEVSIZE_API_EVALUATION_TABLE_H_
#define HEVSIZE_API_EVALUATION_TABLE_H_

#include <string>
#include <vector>

#include "engine/design/study.h"
#include "engine/dp/dp_solver.h"
#include "engine/powertrain/model_parameters.h"
#include "hevsize/v1/sizing_service.pb.h"

namespace hevsize::api {

// One column of a table: its CSV name, its unit ("-" for none, "$", "kg",
// "L/100 km", ...) and what it holds.
struct TableColumn {
  const char* name;
  const char* unit;
  const char* meaning;
};

// The evaluations table, in order: the 8 design variables
// (engine::DesignVariableInfos() order), status, objective, l_per_100km,
// fuel_g, vehicle_mass_kg, the 4 component mass deltas, the 3 component
// costs and retail_usd, tco_usd, fuel_cost_usd, the 5 scaled constraints
// c_doh .. c_cycle, violations, phase, iteration, grid_error_g, key,
// cache_hit (34 columns).
const std::vector<TableColumn>& EvaluationColumns();
// The column names joined by ',' and a '\n'.
std::string EvaluationTableHeader();

// What a row knows beyond its DesignEvaluation.
struct EvaluationRowContext {
  // The row's point in its study (phase, iteration, scaled constraints,
  // violations, cache_hit); nullptr when the row comes from no study's point
  // list.
  const hevsize::v1::StudyPoint* point = nullptr;
  // The study's objective: objective is tco_usd for TCO, else l_per_100km.
  hevsize::v1::StudyObjective objective = hevsize::v1::STUDY_OBJECTIVE_UNSPECIFIED;
};

// One row's cells, EvaluationColumns().size() of them, as above.
std::vector<std::string> EvaluationTableCells(const hevsize::v1::DesignEvaluation& e,
                                              const EvaluationRowContext& context);
// The cells joined by ',' and a '\n'.
std::string EvaluationTableRow(const hevsize::v1::DesignEvaluation& e, const EvaluationRowContext& context);

// Stored evaluations (ListEvaluations) as the table. With `study` (a
// GetStudy answer, full view), each row gets the study's objective and the
// first of the study's points with the same design (phase, iteration, scaled
// constraints); without, those cells are empty and objective is L/100 km.
std::string EvaluationTableCsv(const google::protobuf::RepeatedPtrField<hevsize::v1::DesignEvaluation>& evaluations,
                               const hevsize::v1::Study* study);

// A study's evaluation record as the wire's DesignEvaluation (no key: the
// offline study has no cache), with its mass under `model` and its cost and
// TCO with `cost` (SetMassAndCost).
hevsize::v1::DesignEvaluation EvaluationRecordToProto(const engine::EvaluationRecord& r,
                                                      const engine::ModelParameters& model,
                                                      const engine::CostParameters& cost);
// Every evaluation of an offline study (`hevsize-engine study --out DIR`
// evaluations.csv), one row per record, in evaluation order.
std::string StudyEvaluationTableCsv(const engine::StudySpec& spec, const engine::StudyResult& r,
                                    const engine::ModelParameters& model);

// The trajectory table, in order: stage, time_s, speed_mps, gear, shift, soc,
// input_speed_rad_s, input_torque_nm, engine_speed_rad_s, engine_torque_nm,
// motor_torque_nm, brake_torque_nm, battery_power_w, battery_current_a,
// fuel_rate_g_s (15 columns; stage is the row's index from 0).
const std::vector<TableColumn>& TrajectoryColumns();
std::string TrajectoryTableHeader();
// The engine's per-stage trajectory as the wire's points (k = 0 .. N-1; the
// final SOC_N is not a stage).
void TrajectoryToProto(const engine::DpTrajectory& t,
                       google::protobuf::RepeatedPtrField<hevsize::v1::TrajectoryPoint>* out);
// The header and one line per point.
std::string TrajectoryTableCsv(const google::protobuf::RepeatedPtrField<hevsize::v1::TrajectoryPoint>& points);

}  // namespace hevsize::api

#endif  // HEVSIZE_API_EVALUATION_TABLE_H_
