// Copyright 2026 The hevsize Authors.
#include "engine/powertrain/component_mass.h"

#include <cmath>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/powertrain/design_variables.h"
#include "engine/powertrain/model_parameters.h"
#include "tests/test_support.h"

namespace hevsize::engine {
namespace {

using ::hevsize::testing::IsOk;
using ::hevsize::testing::StatusIs;
using ::testing::HasSubstr;

// Model spec section 10:
//   dM = 13.4*25*(bat_num*bat_ah - 1) + 0.156*600*(mot_tor - 1)
//      + 0.159*94*(motorp - 1) + 3.6*155*(Vdscale - 1)          [kg]
// Per-unit coefficients used below:
//   battery   13.4*25  = 335     kg per unit of bat_num*bat_ah
//   motor     0.156*600 = 93.6   kg per unit of mot_tor
//   inverter  0.159*94  = 14.946 kg per unit of motorp
//   engine    3.6*155   = 558    kg per unit of Vdscale
constexpr double kTol = 1e-9;  // [kg] double rounding of 5-digit products only

TEST(MassParametersTest, DefaultsAreTheSpecSection10Table) {
  const MassParameters p;
  EXPECT_EQ(p.base_vehicle_mass_kg, 16000.0);
  EXPECT_EQ(p.battery_module_mass_kg, 13.4);
  EXPECT_EQ(p.baseline_battery_modules, 25.0);
  EXPECT_EQ(p.motor_mass_kg_per_nm, 0.156);
  EXPECT_EQ(p.baseline_motor_torque_nm, 600.0);
  EXPECT_EQ(p.inverter_mass_kg_per_kw, 0.159);
  EXPECT_EQ(p.baseline_motor_power_kw, 94.0);
  EXPECT_EQ(p.engine_mass_kg_per_kw, 3.6);
  EXPECT_EQ(p.baseline_engine_power_kw, 155.0);
  EXPECT_THAT(ValidateMassParameters(p), IsOk());
}

// Congruence: the baseline sizes of the mass model are those of the paper
// model's baseline components.
TEST(MassParametersTest, BaselinesAgreeWithThePaperModel) {
  const MassParameters p;
  const ModelParameters m = PaperModel();
  EXPECT_EQ(p.base_vehicle_mass_kg, m.vehicle.curb_mass_kg);
  EXPECT_EQ(p.baseline_battery_modules, m.battery.modules);
  EXPECT_EQ(p.baseline_motor_torque_nm, m.motor.max_torque_nm);
  EXPECT_EQ(p.baseline_motor_power_kw, m.motor.max_power_w / 1000.0);
  EXPECT_EQ(p.baseline_engine_power_kw, m.engine.rated_power_w / 1000.0);
}

TEST(ComponentMassTest, BaselineChangesNothing) {
  const MassParameters p;
  const ComponentMass m = ComputeComponentMass(p, BaselineDesign());
  // Every factor (x - 1) is exactly 0 at the baseline.
  EXPECT_EQ(m.battery_kg, 0.0);
  EXPECT_EQ(m.motor_kg, 0.0);
  EXPECT_EQ(m.inverter_kg, 0.0);
  EXPECT_EQ(m.engine_kg, 0.0);
  EXPECT_EQ(m.delta_kg(), 0.0);
  // M = 16000 + payload + 0.
  EXPECT_EQ(VehicleMassKg(p, BaselineDesign(), 0.0), 16000.0);
  EXPECT_EQ(VehicleMassKg(p, BaselineDesign(), 5000.0), 21000.0);
}

TEST(ComponentMassTest, HandComputedDesign) {
  DesignVariables d;
  d.mot_tor = 1.5;
  d.mot_spd = 1.2;
  d.motorp = 1.2;
  d.vdscale = 0.9;
  d.sscale = 1.1;
  d.bat_num = 2.0;
  d.bat_ah = 1.5;
  d.i0 = 3.3;
  const MassParameters p;
  const ComponentMass m = ComputeComponentMass(p, d);
  // battery  = 335*(2*1.5 - 1)   = 335*2      = 670 kg
  // motor    = 93.6*(1.5 - 1)    = 93.6*0.5   = 46.8 kg
  // inverter = 14.946*(1.2 - 1)  = 14.946*0.2 = 2.9892 kg
  // engine   = 558*(0.9 - 1)     = 558*(-0.1) = -55.8 kg
  // dM       = 670 + 46.8 + 2.9892 - 55.8    = 663.9892 kg
  EXPECT_NEAR(m.battery_kg, 670.0, kTol);
  EXPECT_NEAR(m.motor_kg, 46.8, kTol);
  EXPECT_NEAR(m.inverter_kg, 2.9892, kTol);
  EXPECT_NEAR(m.engine_kg, -55.8, kTol);
  EXPECT_NEAR(m.delta_kg(), 663.9892, kTol);
  // M = 16000 + 5000 + 663.9892 = 21663.9892 kg
  EXPECT_NEAR(VehicleMassKg(p, d, 5000.0), 21663.9892, kTol);
}

TEST(ComponentMassTest, SmallestAndLargestDesignsOfTheBounds) {
  const MassParameters p;
  DesignVariables lo;  // lower bounds of spec section 7
  lo.mot_tor = 0.3;
  lo.mot_spd = 0.9;
  lo.motorp = 0.5;
  lo.vdscale = 0.7;
  lo.sscale = 0.9;
  lo.bat_num = 0.5;
  lo.bat_ah = 0.5;
  lo.i0 = 2.0;
  // battery  = 335*(0.25 - 1)  = -251.25
  // motor    = 93.6*(-0.7)     = -65.52
  // inverter = 14.946*(-0.5)   = -7.473
  // engine   = 558*(-0.3)      = -167.4
  // dM       = -491.643 kg;  M = 16000 - 491.643 = 15508.357 kg
  const ComponentMass mlo = ComputeComponentMass(p, lo);
  EXPECT_NEAR(mlo.battery_kg, -251.25, kTol);
  EXPECT_NEAR(mlo.motor_kg, -65.52, kTol);
  EXPECT_NEAR(mlo.inverter_kg, -7.473, kTol);
  EXPECT_NEAR(mlo.engine_kg, -167.4, kTol);
  EXPECT_NEAR(mlo.delta_kg(), -491.643, kTol);
  EXPECT_NEAR(VehicleMassKg(p, lo, 0.0), 15508.357, kTol);

  DesignVariables hi;  // upper bounds
  hi.mot_tor = 2.0;
  hi.mot_spd = 2.0;
  hi.motorp = 1.5;
  hi.vdscale = 1.5;
  hi.sscale = 1.2;
  hi.bat_num = 3.0;
  hi.bat_ah = 3.0;
  hi.i0 = 8.0;
  // battery  = 335*(9 - 1)  = 2680
  // motor    = 93.6*1       = 93.6
  // inverter = 14.946*0.5   = 7.473
  // engine   = 558*0.5      = 279
  // dM       = 3060.073 kg;  M = 16000 + 20000 + 3060.073 = 39060.073 kg
  const ComponentMass mhi = ComputeComponentMass(p, hi);
  EXPECT_NEAR(mhi.battery_kg, 2680.0, kTol);
  EXPECT_NEAR(mhi.motor_kg, 93.6, kTol);
  EXPECT_NEAR(mhi.inverter_kg, 7.473, kTol);
  EXPECT_NEAR(mhi.engine_kg, 279.0, kTol);
  EXPECT_NEAR(mhi.delta_kg(), 3060.073, kTol);
  EXPECT_NEAR(VehicleMassKg(p, hi, kMaxPayloadKg), 39060.073, kTol);
}

TEST(ComponentMassTest, SpeedStrokeAndFinalDriveChangeNoMass) {
  DesignVariables d;
  d.mot_spd = 2.0;
  d.sscale = 0.9;
  d.i0 = 8.0;
  EXPECT_EQ(ComputeComponentMass(MassParameters{}, d).delta_kg(), 0.0);
}

TEST(ComponentMassTest, UsesTheGivenParameters) {
  MassParameters p;
  p.base_vehicle_mass_kg = 10000.0;
  p.battery_module_mass_kg = 10.0;
  p.baseline_battery_modules = 20.0;
  DesignVariables d;
  d.bat_num = 1.5;
  // battery = 10*20*(1.5*1 - 1) = 100 kg;  M = 10000 + 0 + 100 = 10100 kg
  EXPECT_NEAR(ComputeComponentMass(p, d).battery_kg, 100.0, kTol);
  EXPECT_NEAR(VehicleMassKg(p, d, 0.0), 10100.0, kTol);
}

TEST(ValidateMassParametersTest, NamesTheFieldAndTheBound) {
  {
    MassParameters p;
    p.motor_mass_kg_per_nm = -1.0;
    EXPECT_THAT(ValidateMassParameters(p),
                StatusIs(StatusCode::kInvalidArgument,
                         "MassParameters.motor_mass_kg_per_nm = -1 must be in [0, 10]"));
  }
  {
    MassParameters p;
    p.base_vehicle_mass_kg = 0.0;
    EXPECT_THAT(ValidateMassParameters(p),
                StatusIs(StatusCode::kInvalidArgument,
                         "MassParameters.base_vehicle_mass_kg = 0 must be in (0, 100000]"));
  }
  {
    MassParameters p;
    p.baseline_engine_power_kw = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THAT(ValidateMassParameters(p),
                StatusIs(StatusCode::kInvalidArgument,
                         HasSubstr("MassParameters.baseline_engine_power_kw = nan must be in")));
  }
  {
    MassParameters p;
    p.battery_module_mass_kg = 2000.0;
    EXPECT_THAT(ValidateMassParameters(p),
                StatusIs(StatusCode::kInvalidArgument,
                         "MassParameters.battery_module_mass_kg = 2000 must be in [0, 1000]"));
  }
  {
    // Zero mass rates are allowed (a part that weighs nothing).
    MassParameters p;
    p.inverter_mass_kg_per_kw = 0.0;
    EXPECT_THAT(ValidateMassParameters(p), IsOk());
  }
}

TEST(ValidatePayloadKgTest, SpecRangeZeroTo20000) {
  EXPECT_THAT(ValidatePayloadKg(0.0), IsOk());
  EXPECT_THAT(ValidatePayloadKg(kMaxPayloadKg), IsOk());
  EXPECT_THAT(ValidatePayloadKg(-1.0),
              StatusIs(StatusCode::kInvalidArgument, "payload_kg = -1 must be in [0, 20000]"));
  EXPECT_THAT(ValidatePayloadKg(20000.5),
              StatusIs(StatusCode::kInvalidArgument, "payload_kg = 20000.5 must be in [0, 20000]"));
  EXPECT_THAT(ValidatePayloadKg(std::numeric_limits<double>::infinity()),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("payload_kg = inf")));
}

TEST(ComponentMassDeathTest, VehicleMassChecksThePayload) {
  EXPECT_DEATH(VehicleMassKg(MassParameters{}, BaselineDesign(), -1.0), "ValidatePayloadKg");
  EXPECT_DEATH(VehicleMassKg(MassParameters{}, BaselineDesign(), std::nan("")), "ValidatePayloadKg");
}

}  // namespace
}  // namespace hevsize::engine
