// Copyright 2026 The hevsize Authors.
#include "engine/powertrain/model_parameters.h"

#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/test_support.h"

namespace hevsize::engine {
namespace {

using ::hevsize::testing::StatusIs;

using ::testing::HasSubstr;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------- LinearTable

TEST(LinearTableTest, InterpolatesLinearlyBetweenBreakpoints) {
  const LinearTable t{{0, 1, 3}, {10, 20, 0}};
  constexpr double kTol = 1e-12;
  // At the breakpoints the values themselves.
  EXPECT_NEAR(t(0), 10, kTol);
  EXPECT_NEAR(t(1), 20, kTol);
  EXPECT_NEAR(t(3), 0, kTol);
  // y(0.25) = 10 + 0.25/1*(20-10) = 12.5
  EXPECT_NEAR(t(0.25), 12.5, kTol);
  // y(2.5) = 20 + (2.5-1)/(3-1)*(0-20) = 20 - 15 = 5
  EXPECT_NEAR(t(2.5), 5, kTol);
}

TEST(LinearTableTest, ClampsToTheEndValuesOutsideTheRange) {
  const LinearTable t{{0, 1, 3}, {10, 20, 0}};
  EXPECT_EQ(t(-1), 10);    // below x.front(): y.front()
  EXPECT_EQ(t(-1e300), 10);
  EXPECT_EQ(t(3.5), 0);    // above x.back(): y.back()
  EXPECT_EQ(t(1e300), 0);
  EXPECT_EQ(t(-kInf), 10);
  EXPECT_EQ(t(kInf), 0);
}

TEST(LinearTableTest, PaperBatteryTableAtHandPoints) {
  const BatteryParameters b;
  constexpr double kTol = 1e-12;
  // V_oc,module(0.5) = (12.215 + 12.556)/2 = 12.3855 V
  EXPECT_NEAR(b.module_voc_v(0.5), 12.3855, kTol);
  // V_oc,module(0.05) = 10.847 + 0.5*(11.628 - 10.847) = 11.2375 V
  EXPECT_NEAR(b.module_voc_v(0.05), 11.2375, kTol);
  // R_dis,module(0.7) = (0.00206 + 0.00225)/2 = 0.002155 Ohm
  EXPECT_NEAR(b.module_r_discharge_ohm(0.7), 0.002155, kTol);
  // R_chg,module(0.9) = (0.00237 + 0.00237)/2 = 0.00237 Ohm
  EXPECT_NEAR(b.module_r_charge_ohm(0.9), 0.00237, kTol);
  // Clamped: SOC 1.2 -> 13.535 V, SOC -0.1 -> 10.847 V.
  EXPECT_EQ(b.module_voc_v(1.2), 13.535);
  EXPECT_EQ(b.module_voc_v(-0.1), 10.847);
}

TEST(LinearTableTest, PaperFullLoadTableAtHandPoints) {
  const EngineParameters e;
  constexpr double kTol = 1e-9;
  // 1900 rpm: (822.3 + 740.1)/2 = 781.2 N*m
  EXPECT_NEAR(e.full_load_torque_nm(1900 * kRpmToRadPerS), 781.2, kTol);
  // 700 rpm: (450 + 627)/2 = 538.5 N*m
  EXPECT_NEAR(e.full_load_torque_nm(700 * kRpmToRadPerS), 538.5, kTol);
  // 2550 rpm: (532.8 + 0)/2 = 266.4 N*m
  EXPECT_NEAR(e.full_load_torque_nm(2550 * kRpmToRadPerS), 266.4, kTol);
  // Plateau 1200-1600 rpm: 900 N*m.
  EXPECT_NEAR(e.full_load_torque_nm(1500 * kRpmToRadPerS), 900, kTol);
  // Outside: held end values (450 below idle, 0 above 2600 rpm).
  EXPECT_EQ(e.full_load_torque_nm(100 * kRpmToRadPerS), 450);
  EXPECT_EQ(e.full_load_torque_nm(3000 * kRpmToRadPerS), 0);
}

// Regression: LinearTable::operator()(NaN) once fell through both end
// comparisons (false for NaN); std::upper_bound then returned x.end() and
// x[hi], y[hi] were read one past the end (AddressSanitizer:
// heap-buffer-overflow). Now NaN in, NaN out, with no out-of-bounds read.
TEST(LinearTableTest, NaNGivesNaNWithoutReadingOutOfBounds) {
  const LinearTable t{{0, 1, 3}, {10, 20, 0}};
  EXPECT_TRUE(std::isnan(t(kNaN)));
}

// ------------------------------------------------------------- the defaults

TEST(ModelParametersTest, PaperModelHasTheSpecValues) {
  const ModelParameters p = PaperModel();
  EXPECT_EQ(p.profile, "paper-2012");
  EXPECT_EQ(p.time_step_s, 1.0);
  // Section 2.
  EXPECT_EQ(p.vehicle.curb_mass_kg, 16000.0);
  EXPECT_EQ(p.vehicle.wheel_inertia_kg_m2, 30.0);
  EXPECT_EQ(p.vehicle.wheel_radius_m, 0.5);
  EXPECT_EQ(p.vehicle.drag_coefficient, 0.70);
  EXPECT_EQ(p.vehicle.frontal_area_m2, 8.0);
  EXPECT_EQ(p.vehicle.rolling_resistance, 0.008);
  EXPECT_EQ(p.vehicle.air_density_kg_m3, 1.2);
  EXPECT_EQ(p.vehicle.gravity_m_s2, 9.81);
  // M_r = 16000 + 30/0.5^2 = 16120 kg
  EXPECT_NEAR(p.vehicle.effective_mass_kg(), 16120.0, 1e-9);
  // Section 3.
  EXPECT_EQ(p.driveline.gear_ratios,
            (std::vector<double>{12.11, 8.08, 5.93, 4.42, 3.36, 2.41, 1.76, 1.32, 1.00}));
  EXPECT_EQ(p.driveline.num_gears(), 9);
  EXPECT_EQ(p.driveline.gear_efficiency, 0.97);
  EXPECT_EQ(p.driveline.final_drive_efficiency, 0.97);
  EXPECT_EQ(p.driveline.viscous_loss_nms, 0.05);
  // Section 5.
  EXPECT_EQ(p.engine.displacement_m3, 7.0e-3);
  EXPECT_EQ(p.engine.stroke_m, 0.125);
  EXPECT_EQ(p.engine.e00, 0.2052);
  EXPECT_EQ(p.engine.e01, 0.07450);
  EXPECT_EQ(p.engine.e02, -0.004538);
  EXPECT_EQ(p.engine.e10, -2.508e-9);
  EXPECT_EQ(p.engine.e11, 2.128e-9);
  EXPECT_EQ(p.engine.pmloss0_pa, 48490.0);
  EXPECT_EQ(p.engine.pmloss2_pa_s2_m2, 774.6);
  EXPECT_EQ(p.engine.lower_heating_value_j_kg, 43.1e6);
  // 600 rpm = 600*pi/30 = 62.83185 rad/s; 2600 rpm = 272.2714 rad/s
  EXPECT_NEAR(p.engine.idle_speed_rad_s, 62.831853071795865, 1e-12);
  EXPECT_NEAR(p.engine.max_speed_rad_s, 272.27136331111541, 1e-12);
  EXPECT_EQ(p.engine.full_load_torque_nm.y,
            (std::vector<double>{450, 627, 802.1, 900, 900, 900, 822.3, 740.1, 672.8, 611, 532.8, 0}));
  // Section 6.
  EXPECT_EQ(p.motor.max_torque_nm, 600.0);
  // 2400 rpm = 80*pi = 251.3274 rad/s
  EXPECT_NEAR(p.motor.max_speed_rad_s, 251.32741228718345, 1e-12);
  EXPECT_EQ(p.motor.max_power_w, 94000.0);
  EXPECT_EQ(p.motor.efficiency, 0.90);
  EXPECT_EQ(p.battery.modules, 25.0);
  EXPECT_EQ(p.battery.module_capacity_ah, 60.0);
  EXPECT_EQ(p.battery.terminal_resistance_ohm, 0.0002);
  EXPECT_EQ(p.battery.soc_min, 0.4);
  EXPECT_EQ(p.battery.soc_max, 0.8);
  EXPECT_EQ(p.battery.soc_initial, 0.6);
  EXPECT_EQ(p.battery.max_discharge_c_rate, 10.0);
  EXPECT_EQ(p.battery.max_charge_c_rate, 6.0);
  // Section 7: 50 mph = 50*0.44704 = 22.352 m/s; 6 mph = 2.68224 m/s.
  EXPECT_NEAR(p.bounds.top_speed_min_m_s, 22.352, 1e-12);
  EXPECT_NEAR(p.bounds.grade_speed_m_s, 2.68224, 1e-12);
  EXPECT_EQ(p.bounds.doh_max, 0.4);
  EXPECT_EQ(p.bounds.accel_time_max_s, 45.0);
  EXPECT_EQ(p.bounds.grade_min, 0.20);
}

// ----------------------------------------------------------------- validation

TEST(ValidateModelParametersTest, AcceptsThePaperModel) {
  const Status s = ValidateModelParameters(PaperModel());
  EXPECT_TRUE(s.ok()) << s.ToString();
}

// Expects INVALID_ARGUMENT whose message contains `field`.
void ExpectRejected(const ModelParameters& p, const std::string& field) {
  const Status s = ValidateModelParameters(p);
  EXPECT_THAT(s, StatusIs(StatusCode::kInvalidArgument)) << "field " << field << ": " << s.ToString();
  EXPECT_THAT(s.message(), HasSubstr(field));
}

TEST(ValidateModelParametersTest, RejectsNegativeMassNamingTheField) {
  ModelParameters p = PaperModel();
  p.vehicle.curb_mass_kg = -1;
  ExpectRejected(p, "vehicle.curb_mass_kg");
  EXPECT_THAT(ValidateModelParameters(p).message(), HasSubstr("-1"));
  p = PaperModel();
  p.vehicle.curb_mass_kg = 0;  // must be > 0
  ExpectRejected(p, "vehicle.curb_mass_kg");
  p = PaperModel();
  p.vehicle.payload_kg = -100;  // payload may be 0 but not negative
  ExpectRejected(p, "vehicle.payload_kg");
}

TEST(ValidateModelParametersTest, RejectsNaNAndInfinityNamingTheField) {
  ModelParameters p = PaperModel();
  p.engine.e00 = kNaN;
  ExpectRejected(p, "engine.e00");
  p = PaperModel();
  p.engine.e11 = kInf;
  ExpectRejected(p, "engine.e11");
  p = PaperModel();
  p.vehicle.wheel_radius_m = kNaN;
  ExpectRejected(p, "vehicle.wheel_radius_m");
  p = PaperModel();
  p.vehicle.drag_coefficient = kNaN;  // NaN fails ">= 0" checks too
  ExpectRejected(p, "vehicle.drag_coefficient");
  p = PaperModel();
  p.motor.max_power_w = kInf;
  ExpectRejected(p, "motor.max_power_w");
  p = PaperModel();
  p.time_step_s = kNaN;
  ExpectRejected(p, "time_step_s");
}

TEST(ValidateModelParametersTest, RejectsNaNInsideATable) {
  ModelParameters p = PaperModel();
  p.battery.module_r_charge_ohm.y[3] = kNaN;
  ExpectRejected(p, "battery.module_r_charge_ohm[3]");
  p = PaperModel();
  p.engine.full_load_torque_nm.x[0] = kNaN;
  ExpectRejected(p, "engine.full_load_torque_nm[0]");
}

TEST(ValidateModelParametersTest, RejectsNonIncreasingTables) {
  ModelParameters p = PaperModel();
  p.battery.module_voc_v.x[2] = p.battery.module_voc_v.x[1];  // 0.1, 0.1: not strictly increasing
  ExpectRejected(p, "battery.module_voc_v");
  EXPECT_THAT(ValidateModelParameters(p).message(), HasSubstr("index 2"));
  p = PaperModel();
  std::swap(p.engine.full_load_torque_nm.x[4], p.engine.full_load_torque_nm.x[5]);  // decreasing
  ExpectRejected(p, "engine.full_load_torque_nm");
  p = PaperModel();
  p.battery.module_r_discharge_ohm.y.pop_back();  // size mismatch
  ExpectRejected(p, "battery.module_r_discharge_ohm");
  p = PaperModel();
  p.battery.module_voc_v = LinearTable{{0.5}, {12}};  // fewer than 2 breakpoints
  ExpectRejected(p, "battery.module_voc_v");
}

TEST(ValidateModelParametersTest, RejectsNonPositiveBatteryTableValues) {
  ModelParameters p = PaperModel();
  p.battery.module_r_discharge_ohm.y[0] = 0;
  ExpectRejected(p, "battery.module_r_discharge_ohm[0]");
  p = PaperModel();
  p.battery.module_voc_v.y[6] = -13;
  ExpectRejected(p, "battery.module_voc_v[6]");
}

TEST(ValidateModelParametersTest, RejectsGearRatiosThatDoNotDecrease) {
  ModelParameters p = PaperModel();
  p.driveline.gear_ratios[3] = 6.0;  // 5.93 -> 6.0 rises
  ExpectRejected(p, "driveline.gear_ratios");
  p = PaperModel();
  p.driveline.gear_ratios[8] = -1;
  ExpectRejected(p, "driveline.gear_ratios[8]");
  p = PaperModel();
  p.driveline.gear_ratios.clear();
  ExpectRejected(p, "driveline.gear_ratios");
}

TEST(ValidateModelParametersTest, RejectsEfficienciesOutsideZeroOne) {
  ModelParameters p = PaperModel();
  p.driveline.gear_efficiency = 1.01;
  ExpectRejected(p, "driveline.gear_efficiency");
  p = PaperModel();
  p.driveline.final_drive_efficiency = 0;
  ExpectRejected(p, "driveline.final_drive_efficiency");
  p = PaperModel();
  p.motor.efficiency = -0.9;
  ExpectRejected(p, "motor.efficiency");
  // 1 itself is allowed (lossless).
  p = PaperModel();
  p.motor.efficiency = 1.0;
  EXPECT_TRUE(ValidateModelParameters(p).ok());
}

TEST(ValidateModelParametersTest, RejectsSocWindowProblems) {
  ModelParameters p = PaperModel();
  p.battery.soc_min = 0.8;  // soc_min >= soc_max
  ExpectRejected(p, "soc_min");
  p = PaperModel();
  p.battery.soc_min = 0.9;
  p.battery.soc_max = 0.5;
  ExpectRejected(p, "soc_max");
  p = PaperModel();
  p.battery.soc_max = 1.1;
  ExpectRejected(p, "soc_max");
  p = PaperModel();
  p.battery.soc_initial = 0.3;  // outside [0.4, 0.8]
  ExpectRejected(p, "battery.soc_initial");
  p = PaperModel();
  p.battery.soc_initial = kNaN;
  ExpectRejected(p, "battery.soc_initial");
}

TEST(ValidateModelParametersTest, RejectsIdleAtOrAboveMaxSpeed) {
  ModelParameters p = PaperModel();
  p.engine.idle_speed_rad_s = p.engine.max_speed_rad_s;
  ExpectRejected(p, "engine.max_speed_rad_s");
  p = PaperModel();
  p.engine.idle_speed_rad_s = -1;
  ExpectRejected(p, "engine.idle_speed_rad_s");
  EXPECT_THAT(ValidateModelParameters(p).message(), HasSubstr("-1"));
}

TEST(ValidateModelParametersTest, RejectsBadBounds) {
  ModelParameters p = PaperModel();
  p.bounds.doh_max = 1.5;
  ExpectRejected(p, "bounds.doh_max");
  p = PaperModel();
  p.bounds.accel_time_max_s = 0;
  ExpectRejected(p, "bounds.accel_time_max_s");
  p = PaperModel();
  p.bounds.grade_min = kNaN;
  ExpectRejected(p, "bounds.grade_min");
}

TEST(ValidateModelParametersTest, RejectsBadMotorAndBatteryScalars) {
  ModelParameters p = PaperModel();
  p.motor.max_torque_nm = 0;
  ExpectRejected(p, "motor.max_torque_nm");
  p = PaperModel();
  p.battery.module_capacity_ah = -60;
  ExpectRejected(p, "battery.module_capacity_ah");
  p = PaperModel();
  p.battery.terminal_resistance_ohm = -1e-4;
  ExpectRejected(p, "battery.terminal_resistance_ohm");
  p = PaperModel();
  p.battery.max_charge_c_rate = 0;
  ExpectRejected(p, "battery.max_charge_c_rate");
  p = PaperModel();
  p.engine.lower_heating_value_j_kg = 0;
  ExpectRejected(p, "engine.lower_heating_value_j_kg");
}

TEST(ValidateModelParametersTest, MessagesOfEveryRangeKind) {
  auto message = [](auto&& edit) {
    ModelParameters p = PaperModel();
    edit(p);
    return std::string(ValidateModelParameters(p).message());
  };
  EXPECT_EQ(message([](ModelParameters& p) { p.vehicle.curb_mass_kg = -1; }),
            "vehicle.curb_mass_kg = -1 must be finite and > 0");
  EXPECT_EQ(message([](ModelParameters& p) { p.vehicle.payload_kg = -100; }),
            "vehicle.payload_kg = -100 must be finite and >= 0");
  EXPECT_EQ(message([](ModelParameters& p) { p.driveline.gear_efficiency = 1.01; }),
            "driveline.gear_efficiency = 1.01 must be in (0, 1]");
  EXPECT_EQ(message([](ModelParameters& p) { p.bounds.doh_max = 1.5; }), "bounds.doh_max = 1.5 must be in (0, 1]");
  EXPECT_EQ(message([](ModelParameters& p) { p.engine.idle_speed_rad_s = p.engine.max_speed_rad_s; }),
            "engine.max_speed_rad_s must exceed engine.idle_speed_rad_s");
  EXPECT_EQ(message([](ModelParameters& p) { p.battery.soc_max = 1.1; }),
            "battery.soc_min/soc_max must satisfy 0 <= soc_min < soc_max <= 1");
  EXPECT_EQ(message([](ModelParameters& p) { p.battery.soc_initial = 0.3; }),
            "battery.soc_initial = 0.3 must be in [soc_min, soc_max]");
  EXPECT_EQ(message([](ModelParameters& p) { p.driveline.gear_ratios[3] = 6.0; }),
            "driveline.gear_ratios must decrease strictly (index 3)");
  EXPECT_EQ(message([](ModelParameters& p) { p.driveline.gear_ratios[8] = -1; }),
            "driveline.gear_ratios[8] must be > 0");
  EXPECT_EQ(message([](ModelParameters& p) { p.driveline.gear_ratios.clear(); }),
            "driveline.gear_ratios must not be empty");
  EXPECT_EQ(message([](ModelParameters& p) { p.battery.module_voc_v.x[2] = p.battery.module_voc_v.x[1]; }),
            "battery.module_voc_v breakpoints must increase strictly (index 2)");
  EXPECT_EQ(message([](ModelParameters& p) { p.battery.module_r_discharge_ohm.y[0] = 0; }),
            "battery.module_r_discharge_ohm[0] = 0 must be > 0");
  EXPECT_EQ(message([](ModelParameters& p) { p.engine.full_load_torque_nm.y[11] = -1; }),
            "engine.full_load_torque_nm[11] = -1 must be >= 0");
  EXPECT_EQ(message([](ModelParameters& p) { p.battery.module_voc_v = LinearTable{{0.5}, {12}}; }),
            "battery.module_voc_v must have >= 2 breakpoints and as many values");
}

TEST(ValidateModelParametersTest, TheFirstViolationInDeclarationOrderIsReported) {
  ModelParameters p = PaperModel();
  p.engine.idle_speed_rad_s = -1;  // declared after e00
  p.engine.e00 = kNaN;
  p.bounds.grade_min = kNaN;
  ExpectRejected(p, "engine.e00");
  p.engine.e00 = 0.2;
  ExpectRejected(p, "engine.idle_speed_rad_s");
}

// ------------------------------------------------------------ field visitor

// The number of fields of an aggregate: the largest N for which T{a_1..a_N}
// compiles, each a_i converting to any field type. A field added to a struct
// changes this count, and FieldCountGuard then fails until the struct's
// VisitFields lists the field too.
struct AnyField {
  template <class T>
  operator T() const;  // declared only: used in unevaluated contexts
};
template <class T, class... A>
constexpr int AggregateFieldCount() {
  if constexpr (requires { T{A{}..., AnyField{}}; }) {
    return AggregateFieldCount<T, A..., AnyField>();
  } else {
    return static_cast<int>(sizeof...(A));
  }
}

template <class S>
int VisitedFieldCount() {
  const S s{};
  int n = 0;
  VisitFields(s, [&](std::string_view, const auto&, const FieldCheck&) { ++n; });
  return n;
}

TEST(VisitFieldsTest, FieldCountGuard) {
  // Hand-counted from the struct definitions.
  static_assert(AggregateFieldCount<LinearTable>() == 2);
  static_assert(AggregateFieldCount<VehicleParameters>() == 9);
  static_assert(AggregateFieldCount<DrivelineParameters>() == 4);
  static_assert(AggregateFieldCount<EngineParameters>() == 15);
  static_assert(AggregateFieldCount<MotorParameters>() == 4);
  static_assert(AggregateFieldCount<BatteryParameters>() == 12);
  static_assert(AggregateFieldCount<PerformanceBounds>() == 7);
  static_assert(AggregateFieldCount<MassParameters>() == 9);
  static_assert(AggregateFieldCount<BatteryWearParameters>() == 8);
  static_assert(AggregateFieldCount<TractionParameters>() == 2);
  // profile, version, time_step_s and the nine sections.
  static_assert(AggregateFieldCount<ModelParameters>() == 12);
  // The visitor yields every field of every section.
  EXPECT_EQ(VisitedFieldCount<VehicleParameters>(), AggregateFieldCount<VehicleParameters>());
  EXPECT_EQ(VisitedFieldCount<DrivelineParameters>(), AggregateFieldCount<DrivelineParameters>());
  EXPECT_EQ(VisitedFieldCount<EngineParameters>(), AggregateFieldCount<EngineParameters>());
  EXPECT_EQ(VisitedFieldCount<MotorParameters>(), AggregateFieldCount<MotorParameters>());
  EXPECT_EQ(VisitedFieldCount<BatteryParameters>(), AggregateFieldCount<BatteryParameters>());
  EXPECT_EQ(VisitedFieldCount<PerformanceBounds>(), AggregateFieldCount<PerformanceBounds>());
  EXPECT_EQ(VisitedFieldCount<MassParameters>(), AggregateFieldCount<MassParameters>());
  EXPECT_EQ(VisitedFieldCount<BatteryWearParameters>(), AggregateFieldCount<BatteryWearParameters>());
  EXPECT_EQ(VisitedFieldCount<TractionParameters>(), AggregateFieldCount<TractionParameters>());
  // paper-2012 (the default) leaves out the fields it does not use:
  // bounds.trace_shortfall_max_percent and mass.* (its field list stays the
  // 53 of before the profiles).
  EXPECT_EQ(VisitedFieldCount<ModelParameters>(),
            3 + VisitedFieldCount<VehicleParameters>() + VisitedFieldCount<DrivelineParameters>() +
                VisitedFieldCount<EngineParameters>() + VisitedFieldCount<MotorParameters>() +
                VisitedFieldCount<BatteryParameters>() + VisitedFieldCount<PerformanceBounds>() - 1);
  // hevsize-2026 visits every field up to mass.* (63), hevsize-2027 every field.
  ModelParameters p = PaperModel();
  p.profile = kHevsize2026Profile;
  int n = 0;
  VisitFields(p, [&](std::string_view, const auto&, const FieldCheck&) { ++n; });
  EXPECT_EQ(n, 3 + VisitedFieldCount<VehicleParameters>() + VisitedFieldCount<DrivelineParameters>() +
                   VisitedFieldCount<EngineParameters>() + VisitedFieldCount<MotorParameters>() +
                   VisitedFieldCount<BatteryParameters>() + VisitedFieldCount<PerformanceBounds>() +
                   VisitedFieldCount<MassParameters>());
  EXPECT_EQ(n, 63);
  p.profile = kHevsize2027Profile;
  n = 0;
  VisitFields(p, [&](std::string_view, const auto&, const FieldCheck&) { ++n; });
  EXPECT_EQ(n, 63 + VisitedFieldCount<BatteryWearParameters>() + VisitedFieldCount<TractionParameters>());
  EXPECT_EQ(n, 73);
}

TEST(ModelForProfileTest, Hevsize2027IsTheDefaultWithSection13) {
  StatusOr<ModelParameters> p = ModelForProfile("hevsize-2027");
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  EXPECT_EQ(std::string(kDefaultProfile), "hevsize-2027");
  EXPECT_EQ(DefaultModel().profile, "hevsize-2027");
  EXPECT_TRUE(HasBatteryWear(*p));
  EXPECT_FALSE(HasBatteryWear(*ModelForProfile("hevsize-2026")));
  EXPECT_FALSE(HasBatteryWear(PaperModel()));
  // The spec's constants (section 13).
  EXPECT_EQ(p->wear.severity_factor.y, (std::vector<double>{31630, 21681, 12934, 15512}));
  EXPECT_EQ(p->wear.activation_energy_j_mol, 31700.0);
  EXPECT_EQ(p->wear.activation_energy_per_c_rate_j_mol, 370.3);
  EXPECT_EQ(p->wear.throughput_exponent, 0.55);
  EXPECT_EQ(p->wear.end_of_life_loss_percent, 20.0);
  EXPECT_EQ(p->traction.friction_coefficient, 0.8);
  EXPECT_EQ(p->traction.drive_axle_load_share, 0.65);
  EXPECT_THAT(ValidateModelParameters(*p), ::hevsize::testing::IsOk());
  // Its new inputs are validated by name; hevsize-2026 ignores them.
  ModelParameters q = *p;
  q.wear.end_of_life_loss_percent = 120;
  EXPECT_THAT(ValidateModelParameters(q),
              StatusIs(StatusCode::kInvalidArgument, "wear.end_of_life_loss_percent = 120 must be in (0, 100]"));
  q = *p;
  q.traction.drive_axle_load_share = 1.5;
  EXPECT_THAT(ValidateModelParameters(q),
              StatusIs(StatusCode::kInvalidArgument, "traction.drive_axle_load_share = 1.5 must be in (0, 1]"));
  q = *p;
  q.wear.severity_factor.y[2] = -1;
  EXPECT_THAT(ValidateModelParameters(q), StatusIs(StatusCode::kInvalidArgument, HasSubstr("wear.severity_factor[2]")));
  q.profile = kHevsize2026Profile;
  EXPECT_THAT(ValidateModelParameters(q), ::hevsize::testing::IsOk());
}

// ------------------------------------------------------------------ profiles

TEST(ModelForProfileTest, Paper2012IsThePaperModel) {
  StatusOr<ModelParameters> p = ModelForProfile("paper-2012");
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  EXPECT_EQ(p->profile, "paper-2012");
  EXPECT_TRUE(IsPaper2012(*p));
  EXPECT_TRUE(IsPaper2012(PaperModel()));  // the default profile
  EXPECT_THAT(ValidateModelParameters(*p), ::hevsize::testing::IsOk());
}

TEST(ModelForProfileTest, Hevsize2026HasTheSpecDefaults) {
  StatusOr<ModelParameters> p = ModelForProfile("hevsize-2026");
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  EXPECT_EQ(p->profile, "hevsize-2026");
  EXPECT_FALSE(IsPaper2012(*p));
  EXPECT_EQ(p->vehicle.curb_mass_kg, 16000.0);
  EXPECT_EQ(p->vehicle.payload_kg, 0.0);
  EXPECT_EQ(p->mass.base_vehicle_mass_kg, 16000.0);
  EXPECT_EQ(p->mass.battery_module_mass_kg, 13.4);
  EXPECT_EQ(p->bounds.trace_shortfall_max_percent, 1.0);
  EXPECT_THAT(ValidateModelParameters(*p), ::hevsize::testing::IsOk());
}

TEST(ModelForProfileTest, UnknownProfileIsANamedError) {
  EXPECT_THAT(ModelForProfile("paper-2013"),
              StatusIs(StatusCode::kInvalidArgument,
                       "profile 'paper-2013' is unknown; known profiles: paper-2012, hevsize-2026, hevsize-2027"));
  EXPECT_THAT(ModelForProfile(""), StatusIs(StatusCode::kInvalidArgument, HasSubstr("profile '' is unknown")));
  ModelParameters p = PaperModel();
  p.profile = "other";
  EXPECT_THAT(ValidateModelParameters(p),
              StatusIs(StatusCode::kInvalidArgument,
                       "profile = 'other' is unknown; known profiles: paper-2012, hevsize-2026, hevsize-2027"));
}

TEST(ModelForProfileTest, Hevsize2026ValidatesTheNewInputs) {
  ModelParameters p = *ModelForProfile("hevsize-2026");
  p.vehicle.payload_kg = 20001;
  EXPECT_THAT(ValidateModelParameters(p),
              StatusIs(StatusCode::kInvalidArgument, "payload_kg = 20001 must be in [0, 20000]"));
  p = *ModelForProfile("hevsize-2026");
  p.bounds.trace_shortfall_max_percent = 101;
  EXPECT_THAT(ValidateModelParameters(p),
              StatusIs(StatusCode::kInvalidArgument,
                       "bounds.trace_shortfall_max_percent = 101 must be in [0, 100]"));
  p = *ModelForProfile("hevsize-2026");
  p.mass.motor_mass_kg_per_nm = -1;
  EXPECT_THAT(ValidateModelParameters(p),
              StatusIs(StatusCode::kInvalidArgument, "mass.motor_mass_kg_per_nm = -1 must be finite and >= 0"));
  p = *ModelForProfile("hevsize-2026");
  p.mass.engine_mass_kg_per_kw = 51;  // the visitor's sign rule passes, the spec's [0, 50] does not
  EXPECT_THAT(ValidateModelParameters(p), StatusIs(StatusCode::kInvalidArgument,
                                                   "MassParameters.engine_mass_kg_per_kw = 51 must be in [0, 50]"));
  p = *ModelForProfile("hevsize-2026");
  p.vehicle.curb_mass_kg = 15000;
  EXPECT_THAT(ValidateModelParameters(p),
              StatusIs(StatusCode::kInvalidArgument,
                       "mass.base_vehicle_mass_kg = 16000 must equal vehicle.curb_mass_kg = 15000 (profile "
                       "hevsize-2026)"));
  // paper-2012 does not use them: the same values pass there.
  ModelParameters q = PaperModel();
  q.bounds.trace_shortfall_max_percent = 101;
  q.mass.motor_mass_kg_per_nm = -1;
  q.vehicle.payload_kg = 25000;
  EXPECT_THAT(ValidateModelParameters(q), ::hevsize::testing::IsOk());
}

TEST(VisitFieldsTest, Hevsize2026AppendsTheTraceBoundAndTheMassModel) {
  ModelParameters p = *ModelForProfile("hevsize-2026");
  std::vector<std::string> names;
  VisitFields(p, [&](std::string_view name, const auto&, const FieldCheck&) { names.emplace_back(name); });
  ASSERT_EQ(names.size(), 63u);
  EXPECT_EQ(names[52], "bounds.grade_min");
  EXPECT_EQ(names[53], "bounds.trace_shortfall_max_percent");
  EXPECT_EQ(names[54], "mass.base_vehicle_mass_kg");
  EXPECT_EQ(names[62], "mass.baseline_engine_power_kw");
  // The trace bound and the mass model are DP inputs (in the fingerprint).
  VisitFields(p, [](std::string_view name, const auto&, const FieldCheck& c) {
    if (name == "bounds.trace_shortfall_max_percent" || name.rfind("mass.", 0) == 0) EXPECT_TRUE(c.dp_input) << name;
  });
}

TEST(VisitFieldsTest, NamesAreDottedUniqueAndInDeclarationOrder) {
  std::vector<std::string> names;
  const ModelParameters p = PaperModel();
  VisitFields(p, [&](std::string_view name, const auto&, const FieldCheck&) { names.emplace_back(name); });
  ASSERT_EQ(names.size(), 53u);
  EXPECT_EQ(names[0], "profile");
  EXPECT_EQ(names[1], "version");
  EXPECT_EQ(names[2], "time_step_s");
  EXPECT_EQ(names[3], "vehicle.curb_mass_kg");
  EXPECT_EQ(names[12], "driveline.gear_ratios");
  EXPECT_EQ(names[16], "engine.displacement_m3");
  EXPECT_EQ(names[30], "engine.full_load_torque_nm");
  EXPECT_EQ(names[31], "motor.max_torque_nm");
  EXPECT_EQ(names[35], "battery.modules");
  EXPECT_EQ(names[46], "battery.module_nominal_voltage_v");
  EXPECT_EQ(names[47], "bounds.doh_max");
  EXPECT_EQ(names[52], "bounds.grade_min");
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), names.size());
}

TEST(VisitFieldsTest, YieldsReferencesToTheFields) {
  ModelParameters p = PaperModel();
  VisitFields(p, [](std::string_view name, auto& field, const FieldCheck&) {
    if constexpr (std::is_same_v<std::remove_reference_t<decltype(field)>, double>) {
      if (name == "motor.efficiency") field = 0.5;
    }
  });
  EXPECT_EQ(p.motor.efficiency, 0.5);
  // Only the performance bounds are not inputs of the DP.
  VisitFields(p, [](std::string_view name, const auto&, const FieldCheck& c) {
    EXPECT_EQ(c.dp_input, name.rfind("bounds.", 0) != 0) << name;
  });
}

TEST(VisitFieldsTest, EveryRangedNumberRejectsNaNNamingTheField) {
  int checked = 0;
  for (int index = 0; index < 53; ++index) {
    ModelParameters p = PaperModel();
    std::string name;
    FieldRange range = FieldRange::kAny;
    int i = 0;
    VisitFields(p, [&](std::string_view field_name, auto& field, const FieldCheck& c) {
      if (i++ != index) return;
      using T = std::remove_reference_t<decltype(field)>;
      if constexpr (std::is_same_v<T, double>) {
        field = kNaN;
        name = std::string(field_name);
        range = c.range;
      } else if constexpr (std::is_same_v<T, LinearTable> || std::is_same_v<T, std::vector<double>>) {
        if constexpr (std::is_same_v<T, LinearTable>) {
          field.y.back() = kNaN;
        } else {
          field.back() = kNaN;
        }
        name = std::string(field_name);
        range = c.range;
      }
    });
    if (range == FieldRange::kAny) continue;  // soc_min is checked with soc_max; strings and ints have no range
    SCOPED_TRACE(name);
    ++checked;
    // The window's message names both ends ("battery.soc_min/soc_max ...").
    ExpectRejected(p, range == FieldRange::kUnitWindowUpper ? "soc_max" : name);
  }
  EXPECT_EQ(checked, 50);  // 53 fields less profile, version and battery.soc_min
}

}  // namespace
}  // namespace hevsize::engine
