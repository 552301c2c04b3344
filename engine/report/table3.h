// Copyright 2026 The hevsize Authors.
//
// The paper's Table 3 (baseline beside optimum) as rows in physical units:
// the one source of the table for every view (library hevsize_report). The
// text table of `hevsize-engine study` renders these rows; api::Table3Rows
// converts them to the wire's Table3Row, which the CLI, the report and the
// dashboard render (docs/reference/figures.md#table-3).
//
// Rows, in order (group, name, unit):
//   variable     motor_max_torque_nm N m, motor_max_speed_rpm rpm,
//                motor_max_power_kw kW, engine_displacement_l L,
//                engine_stroke_mm mm, battery_modules -, pack_capacity_ah Ah,
//                final_drive_ratio -   (one per design variable, canonical
//                order; the scale factor is the secondary `scale` column)
//   component    engine_max_power_kw kW, motor_peak_power_kw kW,
//                pack_energy_kwh kWh, pack_nominal_voltage_v V,
//                vehicle_mass_kg kg
//   performance  doh -, top_speed_mph mph, accel_0_50mph_s s,
//                grade_6mph_percent %, cycle (kN or %): the value beside its
//                bound ("<= 45")
//   fuel         fuel_g g, l_per_100km L/100 km
//   cost         retail_usd $, fuel_cost_usd $, tco_usd $
// Physical values come from engine::Powertrain::Figures() and
// vehicle_mass_kg() under the study's model, as `hevsize-engine performance`
// prints them.
//
// Markers (a column's `*_marker`; empty when none):
//   "lower bound" / "upper bound"  a free variable within kBoundTolerance of
//                 the range of its study bound: |x - bound| <= 1e-3 (upper - lower)
//   "active"      a constraint whose scaled value c (engine/design/study.h,
//                 c <= 0 holds) is in (-kActiveTolerance, 0], 1e-3
//   "violated"    a failed constraint (c > 0)
//   "infeasible"  the design has no value here (no fuel, no TCO): it failed a
//                 constraint or the DP could not drive the cycle
//   "unavailable" there is no such design (an optimum when no point was feasible)
// The scaled constraint values come from the study's evaluation record of
// the same design; without one (a constructed result) no "active" marker.
//
// Pure functions; thread-safe.
#ifndef HEVSIZE_ENGINE_REPORT_TABLE3_H_
#define HEVSIZE_ENGINE_REPORT_TABLE3_H_

#include <optional>
#include <string>
#include <vector>

#include "engine/design/study.h"
#include "engine/design/study_spec.h"
#include "engine/powertrain/model_parameters.h"

namespace hevsize::report {

inline constexpr double kBoundTolerance = 1e-3;   // share of a variable's study range
inline constexpr double kActiveTolerance = 1e-3;  // scaled constraint

inline constexpr const char* kMarkerInfeasible = "infeasible";
inline constexpr const char* kMarkerUnavailable = "unavailable";

struct Table3Line {
  std::string group;   // "variable", "component", "performance", "fuel", "cost"
  std::string name;    // stable key, e.g. "motor_max_torque_nm"
  std::string label;   // for people, e.g. "motor max torque (mot_tor)"
  std::string unit;    // "N m", "kW", "-", ...
  int decimals = 3;    // to print the values with
  std::optional<double> baseline;  // none: the design has no such value (see the markers)
  std::optional<double> optimum;
  std::string baseline_marker;
  std::string optimum_marker;
  std::optional<double> baseline_scale;  // variable rows: the scale factor
  std::optional<double> optimum_scale;
  std::string bound;   // performance rows "<= 45"; variable rows "[0.3, 2]" or "fixed"
};

// "fuel" or "TCO", and "L/100 km" or "$".
const char* ObjectiveLabel(engine::StudyObjective o);
const char* ObjectiveUnit(engine::StudyObjective o);

// The rows above of `r`, a result of `spec` under `params`.
std::vector<Table3Line> Table3Lines(const engine::StudySpec& spec, const engine::ModelParameters& params,
                                    const engine::StudyResult& r);

// What one design's fuel and TCO are, for the change line.
struct ObjectiveFigures {
  bool feasible = false;     // false: "infeasible" instead of numbers
  double l_per_100km = 0;
  double tco_usd = 0;        // 0: unknown (not printed)
};

// "fuel 17.440 -> 17.938 L/100 km (+2.86 %), TCO 96 100 -> 86 780 $
// (-9.70 %)": fuel and TCO each with its own change (optimum - baseline)
// / baseline; an infeasible design reads "infeasible" and the change is
// left out.
std::string ChangeText(const ObjectiveFigures& baseline, const ObjectiveFigures& optimum);

// A value with its row's decimals; "inf" / "-inf" for infinities; thousands
// grouped by spaces for "$" ("96 100").
std::string Table3Value(const Table3Line& line, double v);

// The rows as text: quantity, unit, baseline, optimum, change [%], bound,
// scale (baseline -> optimum); a marker follows its value in brackets; after
// the rows, `notes` (e.g. the baseline's violations), one per line.
std::string Table3Text(const std::vector<Table3Line>& lines, const std::string& title,
                       const std::vector<std::string>& notes);

// Why a design has no fuel: "infeasible: <violations>" or, without
// violations, "infeasible: <the DP's message>"; "unavailable" when there is
// no such design; empty when it is feasible.
std::string InfeasibleNote(bool available, bool feasible, const std::string& violations,
                           const std::string& dp_message);

// A value of the objective with its unit: "17.938 L/100 km" or "86 780 $".
std::string FormatObjective(engine::StudyObjective o, double v);

// The whole text Table 3 of `hevsize-engine study`: a title naming the
// objective and its unit, the change line (ChangeText), the rows, and the
// baseline's and optimum's InfeasibleNote when not feasible.
std::string StudyTable3(const engine::StudySpec& spec, const engine::ModelParameters& params,
                        const engine::StudyResult& r);

}  // namespace hevsize::report

#endif  // HEVSIZE_ENGINE_REPORT_TABLE3_H_
