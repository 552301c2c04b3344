// Copyright 2026 The hevsize Authors.
#include "api/evaluation_table.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "api/convert.h"
#include "engine/powertrain/model_parameters.h"

namespace hevsize::api {
namespace {

namespace v1 = hevsize::v1;

const char kHeader[] =
    "mot_tor,mot_spd,motorp,vdscale,sscale,bat_num,bat_ah,i0,status,objective,l_per_100km,fuel_g,"
    "vehicle_mass_kg,battery_kg,motor_kg,inverter_kg,engine_kg,battery_usd,motor_usd,engine_usd,retail_usd,"
    "tco_usd,fuel_cost_usd,battery_life_km,battery_life_years,battery_damage_per_100km,peak_c_rate,rms_c_rate,"
    "equivalent_full_cycles,battery_replacements,replacement_net_usd,c_doh,c_top_speed,c_accel,c_grade,c_cycle,violations,phase,iteration,grid_error_g,"
    "key,cache_hit\n";

TEST(EvaluationTable, HeaderIsTheDocumentedColumnsInOrder) {
  EXPECT_EQ(EvaluationTableHeader(), kHeader);
  // 8 variables + status, objective, 2 fuel + 5 mass + 6 cost + 8 wear + 5
  // + 1 constraints + phase, iteration, grid error, key, cache_hit = 42.
  EXPECT_EQ(EvaluationColumns().size(), 42u);
  for (const TableColumn& c : EvaluationColumns()) {
    EXPECT_STRNE(c.unit, "") << c.name;
    EXPECT_STRNE(c.meaning, "") << c.name;
  }
}

v1::DesignEvaluation Optimal() {
  v1::DesignEvaluation e;
  e.set_key("ab12");
  e.set_status(v1::EVALUATION_STATUS_OPTIMAL);
  v1::DesignVariables* d = e.mutable_design();
  d->set_mot_tor(1.63);
  d->set_mot_spd(1);
  d->set_motorp(0.883);
  d->set_vdscale(1.05);
  d->set_sscale(1);
  d->set_bat_num(1.26);
  d->set_bat_ah(0.5);
  d->set_i0(3.3);
  e.set_l_per_100km(28.934);
  e.set_fuel_g(3571.25);
  e.set_grid_error_estimate_g(0.5);
  e.set_cache_hit(true);
  e.set_vehicle_mass_kg(16100);
  e.mutable_component_mass()->set_battery_kg(60);
  e.mutable_component_mass()->set_motor_kg(40);
  e.mutable_component_mass()->set_inverter_kg(0);
  e.mutable_component_mass()->set_engine_kg(0);
  e.mutable_cost()->set_battery_usd(1000);
  e.mutable_cost()->set_motor_usd(2000);
  e.mutable_cost()->set_engine_usd(3000);
  e.mutable_cost()->set_retail_usd(7200);  // 1.2 x 6000
  e.set_fuel_cost_usd(90000);
  e.set_tco_usd(97200);                    // 7200 + 90000
  return e;
}

TEST(EvaluationTable, OptimalRowWithoutAStudy) {
  EXPECT_EQ(EvaluationTableRow(Optimal(), {}),
            "1.63,1,0.883,1.05,1,1.26,0.5,3.3,EVALUATION_STATUS_OPTIMAL,28.934,28.934,3571.25,"
            "16100,60,40,0,0,1000,2000,3000,7200,97200,90000,,,,,,,,,,,,,,,,,0.5,ab12,true\n");
}

TEST(EvaluationTable, TcoStudyPointGivesObjectivePhaseIterationAndConstraints) {
  v1::StudyPoint p;
  p.set_phase(v1::STUDY_PHASE_OPTIMIZER);
  p.set_iteration(3);
  for (double c : {-0.5, -0.25, 1e300, -1.0, 0.0}) p.add_scaled_constraints(c);
  p.set_cache_hit(false);
  EvaluationRowContext context{.point = &p, .objective = v1::STUDY_OBJECTIVE_TCO};
  const std::vector<std::string> cells = EvaluationTableCells(Optimal(), context);
  ASSERT_EQ(cells.size(), EvaluationColumns().size());
  EXPECT_EQ(cells[9], "97200");  // objective = tco_usd
  EXPECT_EQ(cells[31], "-0.5");
  EXPECT_EQ(cells[33], "inf");   // the wire's 1e300: unreachable
  EXPECT_EQ(cells[35], "0");
  EXPECT_EQ(cells[37], "STUDY_PHASE_OPTIMIZER");
  EXPECT_EQ(cells[38], "3");
  EXPECT_EQ(cells[41], "false");  // the point's cache_hit
}

TEST(EvaluationTable, InfeasibleRowWithoutMassHasEmptyCellsAndQuotedText) {
  v1::DesignEvaluation e;
  e.set_key("cd34");
  e.set_status(v1::EVALUATION_STATUS_PERFORMANCE_INFEASIBLE);
  *e.mutable_design() = DesignArrayToProto({0.3, 0.9, 0.5, 0.7, 0.9, 0.5, 0.5, 2});
  e.set_l_per_100km(99);  // not OPTIMAL: not shown
  e.set_violations("top_speed_mph = 41.2 < 50, \"slow\"");
  EXPECT_EQ(EvaluationTableRow(e, {}),
            "0.3,0.9,0.5,0.7,0.9,0.5,0.5,2,EVALUATION_STATUS_PERFORMANCE_INFEASIBLE" +
                // objective, 2 fuel, 5 mass, 6 cost, 8 wear, 5 constraints: 27 empty cells
                std::string(28, ',') + "\"top_speed_mph = 41.2 < 50, \"\"slow\"\"\",,,,cd34,false\n");
}

TEST(EvaluationTable, StoredRowsJoinTheFirstStudyPointOfTheirDesign) {
  google::protobuf::RepeatedPtrField<v1::DesignEvaluation> rows;
  *rows.Add() = Optimal();
  v1::Study study;
  study.mutable_spec()->set_objective(v1::STUDY_OBJECTIVE_FUEL);
  v1::StudyPoint* first = study.mutable_result()->add_evaluations();
  *first->mutable_design() = Optimal().design();
  first->set_phase(v1::STUDY_PHASE_DOE);
  v1::StudyPoint* again = study.mutable_result()->add_evaluations();
  *again->mutable_design() = Optimal().design();
  again->set_phase(v1::STUDY_PHASE_OPTIMIZER);
  again->set_iteration(2);
  const std::string csv = EvaluationTableCsv(rows, &study);
  ASSERT_EQ(csv.substr(0, sizeof(kHeader) - 1), kHeader);
  EXPECT_THAT(csv, testing::HasSubstr(",STUDY_PHASE_DOE,0,0.5,ab12,false\n"));
  EXPECT_EQ(EvaluationTableCsv({}, nullptr), kHeader);
}

TEST(EvaluationTable, OfflineStudyRecordsAsRows) {
  engine::StudySpec spec;
  spec.objective = engine::StudyObjective::kFuel;
  engine::StudyResult r;
  engine::EvaluationRecord e;
  e.phase = engine::StudyPhase::kDoe;
  e.performance_ok = false;
  e.violations = "doh \"too\" high";
  e.constraints = {0.5, -1, -1, -1, -1};
  r.evaluations.push_back(e);
  const engine::ModelParameters model = engine::DefaultModel();
  const std::string csv = StudyEvaluationTableCsv(spec, r, model);
  ASSERT_EQ(csv.substr(0, sizeof(kHeader) - 1), kHeader);
  const std::string row = csv.substr(sizeof(kHeader) - 1);
  // The baseline design (every scale 1, i0 = 4.769) weighs 16 000 kg with no
  // component change; the fuel and TCO cells are empty (not feasible).
  EXPECT_THAT(row, testing::StartsWith("1,1,1,1,1,1,1,4.769,EVALUATION_STATUS_PERFORMANCE_INFEASIBLE,,,,16000,0,0,0,0,"));
  EXPECT_THAT(row, testing::EndsWith(",,0.5,-1,-1,-1,-1,\"doh \"\"too\"\" high\",STUDY_PHASE_DOE,0,,,false\n"));
  EXPECT_EQ(std::count(row.begin(), row.end(), ','), 41);  // 42 cells; no comma in the violations
}

TEST(TrajectoryTable, EngineTrajectoryThroughTheWireHasTheHeaderAndExactRows) {
  engine::DpTrajectory t;
  t.time_s = {0, 1};
  t.speed_mps = {0.1, 2.5};
  t.gear = {1, 2};
  t.shift = {0, 1};
  t.soc = {0.6, 0.59, 0.58};  // N + 1 entries; SOC_N is not a stage
  t.input_speed_rad_s = {1, 2};
  t.input_torque_nm = {3, 4};
  t.engine_speed_rad_s = {0, 100};
  t.engine_torque_nm = {0, 250};
  t.motor_torque_nm = {-5, 6};
  t.brake_torque_nm = {0, -1};
  t.battery_power_w = {1000, -2000};
  t.battery_current_a = {3.2, -6.4};
  t.fuel_rate_g_s = {0, 1.25};
  google::protobuf::RepeatedPtrField<v1::TrajectoryPoint> points;
  TrajectoryToProto(t, &points);
  EXPECT_EQ(TrajectoryTableCsv(points),
            "stage,time_s,speed_mps,gear,shift,soc,input_speed_rad_s,input_torque_nm,engine_speed_rad_s,"
            "engine_torque_nm,motor_torque_nm,brake_torque_nm,battery_power_w,battery_current_a,fuel_rate_g_s\n"
            "0,0,0.1,1,0,0.6,1,3,0,0,-5,0,1000,3.2,0\n"
            "1,1,2.5,2,1,0.59,2,4,100,250,6,-1,-2000,-6.4,1.25\n");
  EXPECT_EQ(TrajectoryColumns().size(), 15u);
  EXPECT_EQ(TrajectoryTableCsv({}), TrajectoryTableHeader());
}

TEST(TrajectoryTable, NumbersAreExact) {
  google::protobuf::RepeatedPtrField<v1::TrajectoryPoint> points;
  points.Add()->set_soc(0.1 + 0.2);  // 0.30000000000000004
  EXPECT_THAT(TrajectoryTableCsv(points), testing::HasSubstr(",0.30000000000000004,"));
}

}  // namespace
}  // namespace hevsize::api
