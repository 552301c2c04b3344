// Copyright 2026 The hevsize Authors.
#include "engine/report/table3.h"

#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/powertrain/design_variables.h"

namespace hevsize::report {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

const Table3Line& Find(const std::vector<Table3Line>& lines, const std::string& name) {
  for (const Table3Line& l : lines) {
    if (l.name == name) return l;
  }
  ADD_FAILURE() << "no row " << name;
  static const Table3Line kNone;
  return kNone;
}

engine::ConstraintCheck Check(const char* name, const char* unit, double value, double bound,
                              engine::ConstraintCheck::Sense sense) {
  engine::ConstraintCheck c;
  c.name = name;
  c.unit = unit;
  c.value = value;
  c.bound = bound;
  c.sense = sense;
  c.ok = sense == engine::ConstraintCheck::Sense::kUpper ? value <= bound : value >= bound;
  return c;
}

// The baseline (all scales 1, i0 4.769) feasible at 17.440 L/100 km and TCO
// 96 100 $; the optimum with mot_tor at its upper model bound 2, bat_ah at its
// lower bound 0.5 and the 0-50 mph constraint active (scaled -0.0005).
engine::StudyResult Result(bool baseline_feasible) {
  using S = engine::ConstraintCheck::Sense;
  engine::StudyResult r;
  r.objective = engine::StudyObjective::kTco;
  r.baseline.available = true;
  r.baseline.design = engine::BaselineDesign();
  r.baseline.feasible = baseline_feasible;
  r.baseline.objective = 17.44;
  r.baseline.fuel_g = 5000;
  r.baseline.cost.retail_usd = 40000;
  r.baseline.fuel_cost_usd = 56100;
  r.baseline.tco_usd = 96100;
  r.baseline.checks = {Check("doh", "-", 0.3775, 0.4, S::kUpper), Check("top_speed_mph", "mph", 60, 50, S::kLower),
                       Check("accel_0_50mph_s", "s", baseline_feasible ? 40 : 50, 45, S::kUpper),
                       Check("grade_6mph_percent", "%", 25, 20, S::kLower)};
  if (!baseline_feasible) r.baseline.violations = "accel_0_50mph_s = 50 violates <= 45";
  r.optimum = r.baseline;
  r.optimum.feasible = true;
  r.optimum.violations.clear();
  r.optimum.design.mot_tor = 2.0;
  r.optimum.design.bat_ah = 0.5;
  r.optimum.objective = 17.938;
  r.optimum.tco_usd = 86780;
  r.optimum.checks[2] = Check("accel_0_50mph_s", "s", 44.9775, 45, S::kUpper);
  engine::EvaluationRecord rec;
  rec.design = r.optimum.design;
  rec.constraints = {-0.05, -0.2, -0.0005, -0.25, -1};
  r.evaluations.push_back(rec);
  return r;
}

TEST(Table3LinesTest, BaselineInPhysicalUnits) {
  const std::vector<Table3Line> lines = Table3Lines(engine::StudySpec{}, engine::PaperModel(), Result(true));
  // Baseline scales 1 times the model's base values (design_variables.h):
  // Mt = 1 x 600 N m, Ms = 1 x 2400 rpm, Mp = 1 x 94 kW, Vd = 1 x 7.0 L,
  // S = 1 x 0.125 m = 125 mm, n = 1 x 25 modules, C = 1 x 60 Ah, i0 4.769.
  EXPECT_NEAR(*Find(lines, "motor_max_torque_nm").baseline, 600, 1e-9);
  EXPECT_NEAR(*Find(lines, "motor_max_speed_rpm").baseline, 2400, 1e-6);
  EXPECT_NEAR(*Find(lines, "motor_max_power_kw").baseline, 94, 1e-9);
  EXPECT_NEAR(*Find(lines, "engine_displacement_l").baseline, 7.0, 1e-9);
  EXPECT_NEAR(*Find(lines, "engine_stroke_mm").baseline, 125, 1e-9);
  EXPECT_NEAR(*Find(lines, "battery_modules").baseline, 25, 1e-9);
  EXPECT_NEAR(*Find(lines, "pack_capacity_ah").baseline, 60, 1e-9);
  EXPECT_NEAR(*Find(lines, "final_drive_ratio").baseline, 4.769, 1e-12);
  // Rated engine power 155 kW x vdscale 1; motor peak min(Mp, Mt Ms) =
  // min(94, 600 N m x 2400 x 2 pi / 60 rad/s = 150.8 kW) = 94 kW; pack
  // 25 x 12.5 V = 312.5 V, x 60 Ah = 18.75 kWh; mass 16 000 kg (paper-2012).
  EXPECT_NEAR(*Find(lines, "engine_max_power_kw").baseline, 155, 1e-9);
  EXPECT_NEAR(*Find(lines, "motor_peak_power_kw").baseline, 94, 1e-9);
  EXPECT_NEAR(*Find(lines, "pack_nominal_voltage_v").baseline, 312.5, 1e-9);
  EXPECT_NEAR(*Find(lines, "pack_energy_kwh").baseline, 18.75, 1e-9);
  EXPECT_NEAR(*Find(lines, "vehicle_mass_kg").baseline, 16000, 1e-9);
  // The optimum's torque 2 x 600 N m, with the scale as the secondary column.
  const Table3Line& torque = Find(lines, "motor_max_torque_nm");
  EXPECT_EQ(torque.unit, "N m");
  EXPECT_NEAR(*torque.optimum, 1200, 1e-9);
  EXPECT_DOUBLE_EQ(*torque.baseline_scale, 1.0);
  EXPECT_DOUBLE_EQ(*torque.optimum_scale, 2.0);
  EXPECT_EQ(torque.bound, "[0.3, 2]");
  EXPECT_NEAR(*Find(lines, "tco_usd").baseline, 96100, 1e-9);
  EXPECT_EQ(Find(lines, "tco_usd").unit, "$");
  EXPECT_NEAR(*Find(lines, "accel_0_50mph_s").baseline, 40, 1e-12);
  EXPECT_EQ(Find(lines, "accel_0_50mph_s").bound, "<= 45");
}

TEST(Table3LinesTest, MarksActiveBoundsAndConstraints) {
  const std::vector<Table3Line> lines = Table3Lines(engine::StudySpec{}, engine::PaperModel(), Result(true));
  EXPECT_EQ(Find(lines, "motor_max_torque_nm").optimum_marker, "upper bound");  // 2 = upper
  EXPECT_EQ(Find(lines, "pack_capacity_ah").optimum_marker, "lower bound");     // 0.5 = lower
  // The baseline's 1 is inside [0.3, 2] by 0.7 > 1e-3 x 1.7.
  EXPECT_EQ(Find(lines, "motor_max_torque_nm").baseline_marker, "");
  // Scaled -0.0005 is within 1e-3 of 0; -0.05 (doh) is not.
  EXPECT_EQ(Find(lines, "accel_0_50mph_s").optimum_marker, "active");
  EXPECT_EQ(Find(lines, "doh").optimum_marker, "");
  // No record of the baseline's design: no "active" marker for it.
  EXPECT_EQ(Find(lines, "accel_0_50mph_s").baseline_marker, "");
}

TEST(Table3LinesTest, InfeasibleBaselineHasNoFuelNorPercent) {
  const engine::StudyResult r = Result(false);
  const std::vector<Table3Line> lines = Table3Lines(engine::StudySpec{}, engine::PaperModel(), r);
  for (const char* name : {"fuel_g", "l_per_100km", "fuel_cost_usd", "tco_usd"}) {
    EXPECT_FALSE(Find(lines, name).baseline.has_value()) << name;
    EXPECT_EQ(Find(lines, name).baseline_marker, "infeasible") << name;
  }
  EXPECT_EQ(Find(lines, "accel_0_50mph_s").baseline_marker, "violated");
  const std::string text = StudyTable3(engine::StudySpec{}, engine::PaperModel(), r);
  EXPECT_THAT(text, HasSubstr("baseline infeasible: accel_0_50mph_s = 50 violates <= 45"));
  EXPECT_THAT(text, HasSubstr("fuel infeasible -> 17.938 L/100 km, TCO infeasible -> 86 780 $"));
  EXPECT_THAT(text, HasSubstr("objective TCO [$]"));
  EXPECT_THAT(text, Not(HasSubstr("-0.00")));
  EXPECT_THAT(text, Not(HasSubstr("nan")));
}

TEST(ChangeTextTest, FuelAndTcoEachWithItsOwnChange) {
  // (17.938 - 17.44) / 17.44 = +2.855 %; (86 780 - 96 100) / 96 100 = -9.698 %.
  EXPECT_EQ(ChangeText({true, 17.44, 96100}, {true, 17.938, 86780}),
            "fuel 17.440 -> 17.938 L/100 km (+2.86 %), TCO 96 100 -> 86 780 $ (-9.70 %)");
  // No TCO known (0): the fuel only.
  EXPECT_EQ(ChangeText({true, 20, 0}, {true, 19, 0}), "fuel 20.000 -> 19.000 L/100 km (-5.00 %)");
}

TEST(FormatObjectiveTest, UnitsOfBothObjectives) {
  EXPECT_EQ(FormatObjective(engine::StudyObjective::kTco, 1234567.4), "1 234 567 $");
  EXPECT_EQ(FormatObjective(engine::StudyObjective::kFuel, 17.9384), "17.938 L/100 km");
  EXPECT_STREQ(ObjectiveLabel(engine::StudyObjective::kTco), "TCO");
}

}  // namespace
}  // namespace hevsize::report
