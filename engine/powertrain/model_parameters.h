// Copyright 2026 The hevsize Authors.
//
// The fixed parameters of the truck model: everything that is not one of the 8
// design variables. The profile `paper-2012` is the reference model of
// docs/model-spec.md (../shared/docs/model-spec.md), sections 2 to 6, which
// follows Zou, Li, Hu (2012), sections 2 and 3. Every value below carries its
// source in the comment.
//
// Model profiles (ModelParameters::profile; ModelForProfile() builds them):
//   paper-2012    (kPaper2012Profile, PaperModel()): sections 1-9;
//                 M = vehicle.curb_mass_kg + vehicle.payload_kg whatever the
//                 design, and the cycle must be followed exactly (the "cycle"
//                 constraint is the largest force deficit, <= 0).
//   hevsize-2027  (kHevsize2027Profile, THE DEFAULT of the tools and the API:
//                 kDefaultProfile, DefaultModel()): hevsize-2026 plus section
//                 13: battery wear per stage (`wear`, battery_wear.h), pack
//                 replacement in the TCO (cost_model.h) and the traction limit
//                 (`traction`, performance.h MaxTractiveForce).
//   hevsize-2026  (kHevsize2026Profile): sections 1-12. The design's mass
//                 M(x) = mass.base_vehicle_mass_kg + vehicle.payload_kg + dM(x)
//                 (section 10, component_mass.h) is eq. 2.9's M and M_r
//                 everywhere (cycle loads, the DP, every performance
//                 constraint: Powertrain::Create puts it into the design's
//                 vehicle); the truck follows the achievable trace of section
//                 12 (achievable_trace.h): the "cycle" constraint is the
//                 distance shortfall <= bounds.trace_shortfall_max_percent, the
//                 DP runs on the achieved trace and fuel per distance uses the
//                 achieved distance. The new inputs are `mass` (MassParameters)
//                 and bounds.trace_shortfall_max_percent; the payload is
//                 vehicle.payload_kg in both profiles (range [0, 20 000] kg
//                 under hevsize-2026, ValidatePayloadKg).
// The struct's own defaults (ModelParameters{}, PaperModel()) are the
// paper-2012 profile, the reference the golden tests pin; what a user gets
// without naming a profile (hevsize-engine without --profile, an empty
// hevsize.v1.ModelSelection, hevsize-server's GetServerInfo) is
// kDefaultProfile, hevsize-2026 (docs/reference/model-profiles.md).
//
// Units: SI (m, s, kg, N, N*m, rad/s, W, J, Pa, A, V, C) unless a name carries
// a suffix (_rpm, _kw, _ah, _l, ...).
//
// This is plain data. A profile is identified by `profile` and `version`; the
// server fingerprints the whole struct, so any change to a value
// must bump `version`.
//
// Fields are enumerated once, by VisitFields() below: the validation, the
// server's model fingerprint and the field-count guard of the tests all run
// over it, so a new field is added to its struct and to its struct's
// VisitFields, nowhere else.
#ifndef HEVSIZE_ENGINE_POWERTRAIN_MODEL_PARAMETERS_H_
#define HEVSIZE_ENGINE_POWERTRAIN_MODEL_PARAMETERS_H_

#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "engine/common/status.h"
#include "engine/powertrain/component_mass.h"

namespace hevsize::engine {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kRpmToRadPerS = kPi / 30.0;
inline constexpr double kMphToMps = 0.44704;  // exact

// Piecewise-linear table y(x), x strictly increasing. Outside [x.front(),
// x.back()] the end values are held (no extrapolation).
struct LinearTable {
  std::vector<double> x;
  std::vector<double> y;

  double operator()(double at) const;
};

// Vehicle, eq. 2.9. Model spec section 2.
struct VehicleParameters {
  double curb_mass_kg = 16000.0;        // M, paper Table 1.
  double payload_kg = 0.0;              // Added to M.
  double wheel_inertia_kg_m2 = 30.0;    // J_r, estimate inside 20-40 (ADVISOR WH_HEAVY: 20.5).
  double wheel_radius_m = 0.5;          // r_w, ADVISOR WH_HEAVY (295/75R22.5).
  double drag_coefficient = 0.70;       // C_d, IEA Annex VII HD reference.
  double frontal_area_m2 = 8.0;         // A, same source.
  double rolling_resistance = 0.008;    // c_r, ADVISOR VEH_KENT800 (Bosch 1993).
  double air_density_kg_m3 = 1.2;       // rho.
  double gravity_m_s2 = 9.81;           // g.

  double mass_kg() const { return curb_mass_kg + payload_kg; }
  // M_r = M + J_r / r_w^2.
  double effective_mass_kg() const {
    return mass_kg() + wheel_inertia_kg_m2 / (wheel_radius_m * wheel_radius_m);
  }
};

// Driveline, eq. 2.7; gear dynamics eq. 2.8. Model spec section 3.
struct DrivelineParameters {
  // 9-speed AMT, paper Table 1. Gear g (1-based) has ratio gear_ratios[g-1].
  std::vector<double> gear_ratios = {12.11, 8.08, 5.93, 4.42, 3.36, 2.41, 1.76, 1.32, 1.00};
  double gear_efficiency = 0.97;         // eta_gear, estimate.
  double final_drive_efficiency = 0.97;  // eta_FD, estimate.
  double viscous_loss_nms = 0.05;        // eta_t [N*m*s/rad], estimate.

  int num_gears() const { return static_cast<int>(gear_ratios.size()); }
};

// Willans-line engine, eqs. 2.1-2.4, scaled by eq. 3.1. Model spec section 5.
// Coefficients: least-squares fit to the VECTO generic 6.87 L / 175 kW map with
// S = 0.125 m, H = 43.1 MJ/kg (`hevsize-engine fit-engine` reproduces them).
struct EngineParameters {
  double displacement_m3 = 7.0e-3;  // V_d,bas (7.0 L), paper Table 1.
  double stroke_m = 0.125;          // S_bas, estimate for a 108 x 125 mm six.
  double e00 = 0.2052;              // [-]
  double e01 = 0.07450;             // [s/m]
  double e02 = -0.004538;           // [s^2/m^2]
  double e10 = -2.508e-9;           // [1/Pa]
  double e11 = 2.128e-9;            // [s/(m*Pa)]
  double pmloss0_pa = 48490.0;      // [Pa]
  double pmloss2_pa_s2_m2 = 774.6;  // [Pa*s^2/m^2]
  double lower_heating_value_j_kg = 43.1e6;  // H_LHV, diesel.
  double fuel_density_kg_l = 0.832;          // For litres and mpg.
  double idle_speed_rad_s = 600.0 * kRpmToRadPerS;
  double max_speed_rad_s = 2600.0 * kRpmToRadPerS;
  // Rated power of the baseline engine; P_e,max = rated_power_w * Vdscale
  // (model spec section 5, paper Table 2). The full-load table peaks at 155 kW
  // at its breakpoints (1800 and 2000 rpm); its linear interpolation reaches
  // 155.46 kW near 1900 rpm, which the spec's rated value ignores.
  double rated_power_w = 155.0e3;
  // Full-load torque of the baseline engine vs speed (900 N*m plateau, 155 kW
  // cap), linear in between; scaled by Vdscale.
  LinearTable full_load_torque_nm = {
      {600 * kRpmToRadPerS, 800 * kRpmToRadPerS, 1000 * kRpmToRadPerS, 1200 * kRpmToRadPerS,
       1400 * kRpmToRadPerS, 1600 * kRpmToRadPerS, 1800 * kRpmToRadPerS, 2000 * kRpmToRadPerS,
       2200 * kRpmToRadPerS, 2400 * kRpmToRadPerS, 2500 * kRpmToRadPerS, 2600 * kRpmToRadPerS},
      {450, 627, 802.1, 900, 900, 900, 822.3, 740.1, 672.8, 611, 532.8, 0}};
};

// Motor, eq. 2.5. Model spec section 6.
struct MotorParameters {
  double max_torque_nm = 600.0;                     // Mt_bas, paper Table 1.
  double max_speed_rad_s = 2400.0 * kRpmToRadPerS;  // Ms_bas, paper Table 1.
  double max_power_w = 94.0e3;  // Mp_bas: 94 kW makes the paper's Tables 2 and 3 add up.
  double efficiency = 0.90;     // eta_m, constant.
};

// Battery pack, eq. 2.6. Model spec section 6. Per-module tables: ADVISOR
// ESS_LI7 cell at 25 C scaled to a 12.5 V / 60 Ah module.
struct BatteryParameters {
  double modules = 25.0;               // N_bas, modules in series.
  double module_capacity_ah = 60.0;    // C_b,bas.
  double terminal_resistance_ohm = 0.0002;  // R_t per module.
  LinearTable module_voc_v = {{0, 0.1, 0.2, 0.4, 0.6, 0.8, 1.0},
                              {10.847, 11.628, 11.920, 12.215, 12.556, 13.028, 13.535}};
  LinearTable module_r_discharge_ohm = {
      {0, 0.1, 0.2, 0.4, 0.6, 0.8, 1.0},
      {0.02931, 0.00617, 0.00342, 0.00201, 0.00206, 0.00225, 0.00233}};
  LinearTable module_r_charge_ohm = {
      {0, 0.1, 0.2, 0.4, 0.6, 0.8, 1.0},
      {0.00505, 0.00277, 0.00221, 0.00180, 0.00188, 0.00237, 0.00237}};
  double max_discharge_c_rate = 10.0;  // I <= 10 * C_rate (estimate).
  double max_charge_c_rate = 6.0;      // I >= -6 * C_rate (estimate).
  double soc_min = 0.4;                // Paper section 4.
  double soc_max = 0.8;
  double soc_initial = 0.6;            // SOC_0; charge sustaining: SOC_N >= SOC_0.
  double module_nominal_voltage_v = 12.5;  // For the nominal pack voltage.
};

// Bounds of the performance constraints, eq. 3.4. Model spec section 7.
struct PerformanceBounds {
  double doh_max = 0.4;                      // 0 < x_h <= 0.4.
  double top_speed_min_m_s = 50 * kMphToMps;  // >= 50 mph on a flat road.
  double accel_time_max_s = 45.0;            // 0 to accel_target in <= 45 s.
  double accel_target_m_s = 50 * kMphToMps;
  double grade_speed_m_s = 6 * kMphToMps;    // Gradeability is evaluated at 6 mph.
  double grade_min = 0.20;                   // tan(alpha) >= 20 %.
  // Largest distance shortfall of the achievable trace [%] (model spec
  // section 12), range [0, 100], default 1 %; 0 demands exact following.
  // Used by profiles other than paper-2012 only (paper-2012 demands exact
  // following by the force-deficit constraint, whatever this value).
  double trace_shortfall_max_percent = 1.0;
};

// Battery cycle wear, model spec section 13.1 (Wang et al. 2011,
// graphite/LiFePO4, J. Power Sources 196:3942), profile hevsize-2027 only.
// Capacity loss [%] after a cell-normalized throughput A [Ah of a cell of
// cell_capacity_ah] at a constant C-rate c:
//   Q_loss(c, A) = B(c) * exp(-(E_a - E_c*c) / (R*T)) * A^z
// End of life at Q_loss = end_of_life_loss_percent; damage adds up per
// stage by Miner's rule on throughput (battery_wear.h).
struct BatteryWearParameters {
  // B(c) [-]: the paper's pre-exponential factor at c = 0.5, 2, 6, 10 C,
  // linear in between, held outside (LinearTable).
  LinearTable severity_factor = {{0.5, 2.0, 6.0, 10.0}, {31630.0, 21681.0, 12934.0, 15512.0}};
  double activation_energy_j_mol = 31700.0;          // E_a [J/mol]
  double activation_energy_per_c_rate_j_mol = 370.3;  // E_c [J/mol per C]
  double gas_constant_j_mol_k = 8.314;               // R
  double temperature_k = 298.15;                     // T (25 C; no thermal model)
  double throughput_exponent = 0.55;                 // z, in (0, 1]
  double end_of_life_loss_percent = 20.0;            // in (0, 100]
  double cell_capacity_ah = 2.2;                     // the tested cell (A123 ANR26650)
};

// Traction limit, model spec section 13.3, profile hevsize-2027 only: the
// tractive force at the wheels is at most mu * phi_d * M * g * cos(alpha).
struct TractionParameters {
  double friction_coefficient = 0.8;    // mu, dry asphalt, peak; in (0, 2]
  double drive_axle_load_share = 0.65;  // phi_d, loaded 4x2 truck; in (0, 1]
};

inline constexpr char kPaper2012Profile[] = "paper-2012";
inline constexpr char kHevsize2026Profile[] = "hevsize-2026";
inline constexpr char kHevsize2027Profile[] = "hevsize-2027";
// The profile of every tool and request that names none.
inline constexpr char kDefaultProfile[] = "hevsize-2027";

struct ModelParameters {
  std::string profile = kPaper2012Profile;  // kPaper2012Profile, kHevsize2026Profile or kHevsize2027Profile
  int version = 1;
  double time_step_s = 1.0;  // Ts; must equal the drive cycle's step.
  VehicleParameters vehicle;
  DrivelineParameters driveline;
  EngineParameters engine;
  MotorParameters motor;
  BatteryParameters battery;
  PerformanceBounds bounds;
  // Component mass model (section 10); used by profiles other than
  // paper-2012 only. mass.base_vehicle_mass_kg must equal
  // vehicle.curb_mass_kg under them (ValidateModelParameters).
  MassParameters mass;
  // Battery wear and the traction limit (section 13); used by hevsize-2027
  // only (the other profiles neither visit, validate nor fingerprint them).
  BatteryWearParameters wear;
  TractionParameters traction;
};

// Whether `p` is the paper-2012 profile (fixed mass, exact cycle following).
inline bool IsPaper2012(const ModelParameters& p) { return p.profile == kPaper2012Profile; }
// Whether `p` has section 13 (battery wear, replacement, traction limit):
// hevsize-2027.
inline bool HasBatteryWear(const ModelParameters& p) { return p.profile == kHevsize2027Profile; }

// ------------------------------------------------------------ field visitor

// The constraint on one field, as ValidateModelParameters checks it (the
// messages name the field: "<section>.<field> = <value> must be ...").
enum class FieldRange {
  kAny,                 // unconstrained (profile, version)
  kPositive,            // finite and > 0
  kNonNegative,         // finite and >= 0
  kFinite,
  kFraction,            // in (0, 1]
  kTable,               // LinearTable: >= 2 breakpoints, as many values, all finite, x strictly increasing
  kTableNonNegative,    // kTable, and every y >= 0
  kTablePositive,       // kTable, and every y > 0
  kDecreasingPositive,  // vector: not empty, every value finite and > 0, strictly decreasing
  kPositiveAbove,       // kPositive, and > `other`
  kUnitWindowUpper,     // the upper end of a window: 0 <= other < value <= 1
  kWithin,              // in [other, other_high]
  kPercent,             // finite and in [0, 100]
};

struct FieldCheck {
  FieldRange range = FieldRange::kAny;
  // The related fields of the cross-field ranges, in the same struct, with
  // their names there: kPositiveAbove, kUnitWindowUpper (lower end),
  // kWithin (both ends).
  const double* other = nullptr;
  const char* other_name = nullptr;
  const double* other_high = nullptr;
  const char* other_high_name = nullptr;
  // The DP's result depends on the field (the model fingerprint covers it);
  // false for the performance bounds.
  bool dp_input = true;
};

// VisitFields(p, v) calls v(name, field, check) for every field of `p` in
// declaration order: name converts to std::string_view (the field's name;
// dotted "section.field" from the ModelParameters overload), field a reference of
// the field's type (double, int, std::string, std::vector<double>,
// LinearTable; const when `p` is), check its FieldCheck. Self is the struct,
// const or not. The field counts are guarded by
// tests/engine/powertrain/model_parameters_test.cc.
template <class Self, class V>
  requires std::is_same_v<std::remove_const_t<Self>, VehicleParameters>
void VisitFields(Self& p, V&& v) {
  v("curb_mass_kg", p.curb_mass_kg, FieldCheck{FieldRange::kPositive});
  v("payload_kg", p.payload_kg, FieldCheck{FieldRange::kNonNegative});
  v("wheel_inertia_kg_m2", p.wheel_inertia_kg_m2, FieldCheck{FieldRange::kNonNegative});
  v("wheel_radius_m", p.wheel_radius_m, FieldCheck{FieldRange::kPositive});
  v("drag_coefficient", p.drag_coefficient, FieldCheck{FieldRange::kNonNegative});
  v("frontal_area_m2", p.frontal_area_m2, FieldCheck{FieldRange::kNonNegative});
  v("rolling_resistance", p.rolling_resistance, FieldCheck{FieldRange::kNonNegative});
  v("air_density_kg_m3", p.air_density_kg_m3, FieldCheck{FieldRange::kNonNegative});
  v("gravity_m_s2", p.gravity_m_s2, FieldCheck{FieldRange::kPositive});
}

template <class Self, class V>
  requires std::is_same_v<std::remove_const_t<Self>, DrivelineParameters>
void VisitFields(Self& p, V&& v) {
  v("gear_ratios", p.gear_ratios, FieldCheck{FieldRange::kDecreasingPositive});
  v("gear_efficiency", p.gear_efficiency, FieldCheck{FieldRange::kFraction});
  v("final_drive_efficiency", p.final_drive_efficiency, FieldCheck{FieldRange::kFraction});
  v("viscous_loss_nms", p.viscous_loss_nms, FieldCheck{FieldRange::kNonNegative});
}

template <class Self, class V>
  requires std::is_same_v<std::remove_const_t<Self>, EngineParameters>
void VisitFields(Self& p, V&& v) {
  v("displacement_m3", p.displacement_m3, FieldCheck{FieldRange::kPositive});
  v("stroke_m", p.stroke_m, FieldCheck{FieldRange::kPositive});
  v("e00", p.e00, FieldCheck{FieldRange::kFinite});
  v("e01", p.e01, FieldCheck{FieldRange::kFinite});
  v("e02", p.e02, FieldCheck{FieldRange::kFinite});
  v("e10", p.e10, FieldCheck{FieldRange::kFinite});
  v("e11", p.e11, FieldCheck{FieldRange::kFinite});
  v("pmloss0_pa", p.pmloss0_pa, FieldCheck{FieldRange::kFinite});
  v("pmloss2_pa_s2_m2", p.pmloss2_pa_s2_m2, FieldCheck{FieldRange::kFinite});
  v("lower_heating_value_j_kg", p.lower_heating_value_j_kg, FieldCheck{FieldRange::kPositive});
  v("fuel_density_kg_l", p.fuel_density_kg_l, FieldCheck{FieldRange::kPositive});
  v("idle_speed_rad_s", p.idle_speed_rad_s, FieldCheck{FieldRange::kPositive});
  v("max_speed_rad_s", p.max_speed_rad_s,
    FieldCheck{.range = FieldRange::kPositiveAbove, .other = &p.idle_speed_rad_s, .other_name = "idle_speed_rad_s"});
  v("rated_power_w", p.rated_power_w, FieldCheck{FieldRange::kPositive});
  v("full_load_torque_nm", p.full_load_torque_nm, FieldCheck{FieldRange::kTableNonNegative});
}

template <class Self, class V>
  requires std::is_same_v<std::remove_const_t<Self>, MotorParameters>
void VisitFields(Self& p, V&& v) {
  v("max_torque_nm", p.max_torque_nm, FieldCheck{FieldRange::kPositive});
  v("max_speed_rad_s", p.max_speed_rad_s, FieldCheck{FieldRange::kPositive});
  v("max_power_w", p.max_power_w, FieldCheck{FieldRange::kPositive});
  v("efficiency", p.efficiency, FieldCheck{FieldRange::kFraction});
}

template <class Self, class V>
  requires std::is_same_v<std::remove_const_t<Self>, BatteryParameters>
void VisitFields(Self& p, V&& v) {
  v("modules", p.modules, FieldCheck{FieldRange::kPositive});
  v("module_capacity_ah", p.module_capacity_ah, FieldCheck{FieldRange::kPositive});
  v("terminal_resistance_ohm", p.terminal_resistance_ohm, FieldCheck{FieldRange::kNonNegative});
  v("module_voc_v", p.module_voc_v, FieldCheck{FieldRange::kTablePositive});
  v("module_r_discharge_ohm", p.module_r_discharge_ohm, FieldCheck{FieldRange::kTablePositive});
  v("module_r_charge_ohm", p.module_r_charge_ohm, FieldCheck{FieldRange::kTablePositive});
  v("max_discharge_c_rate", p.max_discharge_c_rate, FieldCheck{FieldRange::kPositive});
  v("max_charge_c_rate", p.max_charge_c_rate, FieldCheck{FieldRange::kPositive});
  v("soc_min", p.soc_min, FieldCheck{FieldRange::kAny});  // checked with soc_max
  v("soc_max", p.soc_max,
    FieldCheck{.range = FieldRange::kUnitWindowUpper, .other = &p.soc_min, .other_name = "soc_min"});
  v("soc_initial", p.soc_initial,
    FieldCheck{.range = FieldRange::kWithin,
               .other = &p.soc_min,
               .other_name = "soc_min",
               .other_high = &p.soc_max,
               .other_high_name = "soc_max"});
  v("module_nominal_voltage_v", p.module_nominal_voltage_v, FieldCheck{FieldRange::kPositive});
}

// The bounds' fields; trace_shortfall_max_percent is visited only when
// `with_trace_bound` (the ModelParameters overload passes false for
// paper-2012, which does not use it, so that the paper-2012 field list, the
// fingerprint text and the performance key stay byte-identical to those
// before the profiles; the server's PerformanceRecordKey passes false, the
// model fingerprint of the other profiles covers the field). Unlike the other
// bounds it is marked dp_input: it decides which designs get a DP, so it sits
// in the model fingerprint, not in the performance key.
template <class Self, class V>
  requires std::is_same_v<std::remove_const_t<Self>, PerformanceBounds>
void VisitFields(Self& p, V&& v, bool with_trace_bound = true) {
  v("doh_max", p.doh_max, FieldCheck{.range = FieldRange::kFraction, .dp_input = false});
  v("top_speed_min_m_s", p.top_speed_min_m_s, FieldCheck{.range = FieldRange::kNonNegative, .dp_input = false});
  v("accel_time_max_s", p.accel_time_max_s, FieldCheck{.range = FieldRange::kPositive, .dp_input = false});
  v("accel_target_m_s", p.accel_target_m_s, FieldCheck{.range = FieldRange::kPositive, .dp_input = false});
  v("grade_speed_m_s", p.grade_speed_m_s, FieldCheck{.range = FieldRange::kPositive, .dp_input = false});
  v("grade_min", p.grade_min, FieldCheck{.range = FieldRange::kFinite, .dp_input = false});
  if (with_trace_bound) {
    v("trace_shortfall_max_percent", p.trace_shortfall_max_percent, FieldCheck{FieldRange::kPercent});
  }
}

// The mass model's fields (component_mass.h). The visitor's ranges are the
// sign rules (kPositive / kNonNegative); ValidateModelParameters also runs
// ValidateMassParameters, which checks the spec's upper limits.
template <class Self, class V>
  requires std::is_same_v<std::remove_const_t<Self>, MassParameters>
void VisitFields(Self& p, V&& v) {
  v("base_vehicle_mass_kg", p.base_vehicle_mass_kg, FieldCheck{FieldRange::kPositive});
  v("battery_module_mass_kg", p.battery_module_mass_kg, FieldCheck{FieldRange::kNonNegative});
  v("baseline_battery_modules", p.baseline_battery_modules, FieldCheck{FieldRange::kPositive});
  v("motor_mass_kg_per_nm", p.motor_mass_kg_per_nm, FieldCheck{FieldRange::kNonNegative});
  v("baseline_motor_torque_nm", p.baseline_motor_torque_nm, FieldCheck{FieldRange::kPositive});
  v("inverter_mass_kg_per_kw", p.inverter_mass_kg_per_kw, FieldCheck{FieldRange::kNonNegative});
  v("baseline_motor_power_kw", p.baseline_motor_power_kw, FieldCheck{FieldRange::kPositive});
  v("engine_mass_kg_per_kw", p.engine_mass_kg_per_kw, FieldCheck{FieldRange::kNonNegative});
  v("baseline_engine_power_kw", p.baseline_engine_power_kw, FieldCheck{FieldRange::kPositive});
}

// Section 13's fields. severity_factor is a table with positive values;
// the exponent and the end-of-life loss are in (0, 1] and (0, 100]
// (ValidateModelParameters checks the upper ends).
template <class Self, class V>
  requires std::is_same_v<std::remove_const_t<Self>, BatteryWearParameters>
void VisitFields(Self& p, V&& v) {
  v("severity_factor", p.severity_factor, FieldCheck{FieldRange::kTablePositive});
  v("activation_energy_j_mol", p.activation_energy_j_mol, FieldCheck{FieldRange::kFinite});
  v("activation_energy_per_c_rate_j_mol", p.activation_energy_per_c_rate_j_mol, FieldCheck{FieldRange::kFinite});
  v("gas_constant_j_mol_k", p.gas_constant_j_mol_k, FieldCheck{FieldRange::kPositive});
  v("temperature_k", p.temperature_k, FieldCheck{FieldRange::kPositive});
  v("throughput_exponent", p.throughput_exponent, FieldCheck{FieldRange::kFraction});
  v("end_of_life_loss_percent", p.end_of_life_loss_percent, FieldCheck{FieldRange::kPositive});
  v("cell_capacity_ah", p.cell_capacity_ah, FieldCheck{FieldRange::kPositive});
}

template <class Self, class V>
  requires std::is_same_v<std::remove_const_t<Self>, TractionParameters>
void VisitFields(Self& p, V&& v) {
  v("friction_coefficient", p.friction_coefficient, FieldCheck{FieldRange::kPositive});
  v("drive_axle_load_share", p.drive_axle_load_share, FieldCheck{FieldRange::kFraction});
}

namespace model_parameters_internal {
// Forwards v(name, ...) as v(prefix + name, ...).
template <class V>
struct Prefixed {
  std::string_view prefix;
  V& v;
  template <class T>
  void operator()(std::string_view name, T& field, const FieldCheck& check) const {
    std::string full;
    full.reserve(prefix.size() + name.size());
    full.append(prefix).append(name);
    v(std::string_view(full), field, check);
  }
};
}  // namespace model_parameters_internal

// Every field of the model, sections' fields as "section.field", in
// declaration order: profile, version, time_step_s, vehicle.*, driveline.*,
// engine.*, motor.*, battery.*, bounds.*, mass.*, wear.*, traction.*.
//
// Profiles: for paper-2012 the list stops at bounds.grade_min (53 fields, no
// bounds.trace_shortfall_max_percent, no mass.*): that profile does not use
// them, and its field list, validation and model fingerprint text (the
// server's, driven by this visitor) stay byte-identical to those recorded
// before the profiles existed (the golden tests pin them). Every other
// profile visits the 63 fields up to mass.*, so its fingerprint covers the
// mass model and the trace bound, and it differs from paper-2012's at least
// by `profile`; hevsize-2027 adds wear.* and traction.* (73 fields), which
// hevsize-2026 does not visit, so its field list and fingerprint text stay
// those recorded before section 13.
template <class Self, class V>
  requires std::is_same_v<std::remove_const_t<Self>, ModelParameters>
void VisitFields(Self& p, V&& v) {
  using model_parameters_internal::Prefixed;
  v(std::string_view("profile"), p.profile, FieldCheck{FieldRange::kAny});
  v(std::string_view("version"), p.version, FieldCheck{FieldRange::kAny});
  v(std::string_view("time_step_s"), p.time_step_s, FieldCheck{FieldRange::kPositive});
  VisitFields(p.vehicle, Prefixed<V>{"vehicle.", v});
  VisitFields(p.driveline, Prefixed<V>{"driveline.", v});
  VisitFields(p.engine, Prefixed<V>{"engine.", v});
  VisitFields(p.motor, Prefixed<V>{"motor.", v});
  VisitFields(p.battery, Prefixed<V>{"battery.", v});
  const bool paper = p.profile == kPaper2012Profile;
  VisitFields(p.bounds, Prefixed<V>{"bounds.", v}, /*with_trace_bound=*/!paper);
  if (!paper) VisitFields(p.mass, Prefixed<V>{"mass.", v});
  if (p.profile == kHevsize2027Profile) {
    VisitFields(p.wear, Prefixed<V>{"wear.", v});
    VisitFields(p.traction, Prefixed<V>{"traction.", v});
  }
}

// The reference profile of the model spec (the defaults above): paper-2012.
inline ModelParameters PaperModel() { return ModelParameters{}; }

// The model of a named profile with its defaults: "paper-2012" (PaperModel()),
// "hevsize-2026" (PaperModel() with profile hevsize-2026: the same numbers
// plus the mass model and the 1 % trace bound) or "hevsize-2027"
// (hevsize-2026 plus section 13: wear, replacement, traction). Any other
// name is INVALID_ARGUMENT "profile 'x' is unknown; known profiles:
// paper-2012, hevsize-2026, hevsize-2027". Thread-safe.
StatusOr<ModelParameters> ModelForProfile(std::string_view name);

// ModelForProfile(kDefaultProfile) (which cannot fail). Thread-safe.
ModelParameters DefaultModel();

// "paper-2012, hevsize-2026, hevsize-2027": the known profiles, for messages.
std::string KnownProfiles();

// Checks that the profile is known, then every field's FieldCheck in
// VisitFields order, and returns the first violation; the message names the
// field, e.g. "engine.idle_speed_rad_s = -1 must be finite and > 0". Profiles
// other than paper-2012 also need ValidateMassParameters(mass),
// ValidatePayloadKg(vehicle.payload_kg) and mass.base_vehicle_mass_kg ==
// vehicle.curb_mass_kg; hevsize-2027 also wear.end_of_life_loss_percent <= 100
// and traction.friction_coefficient <= 2.
Status ValidateModelParameters(const ModelParameters& p);

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_POWERTRAIN_MODEL_PARAMETERS_H_
