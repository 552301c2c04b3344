// Copyright 2026 The hevsize Authors.
//
// The scaled powertrain of one design: the fixed model parameters plus the 8
// design variables turned into components (paper eq. 3.1), and the
// input-shaft torque balance of the pre-transmission parallel topology
// (model spec section 4):
//
//   engine -> automatic clutch -> motor -> AMT;  omega_m = omega_in
//   T_in = T_e + T_m + T_brake,  T_brake <= 0 only when T_in < 0
//   clutch locked:  omega_e = omega_in, needs idle <= omega_in <= max
//   launch:         0 < omega_in < idle: engine at idle, slipping clutch passes T_e
//   omega_in > omega_e,max: electric drive only;  omega_in > Ms: gear infeasible
//
// Usage:
//   ASSIGN_OR_RETURN(Powertrain pt, Powertrain::Create(PaperModel(), BaselineDesign()));
//   GearCapability cap = pt.Capability(/*gear=*/3, /*wheel_speed=*/10.0, /*soc=*/0.6);
//
// Mass (model spec section 10). Under paper-2012 params().vehicle is the
// model's (M = curb + payload for every design). Under the other profiles
// Create() replaces params().vehicle.curb_mass_kg by the design's curb mass
// mass.base_vehicle_mass_kg + dM(x), so eq. 2.9 (vehicle.h), the performance
// constraints, the achievable trace and the DP, which all read
// params().vehicle, use M(x) = that + payload and M_r(x) = M(x) + J_r/r_w^2.
//
// Immutable after Create(); thread-safe. Copies are cheap enough to pass around
// (a few small tables).
#ifndef HEVSIZE_ENGINE_POWERTRAIN_POWERTRAIN_H_
#define HEVSIZE_ENGINE_POWERTRAIN_POWERTRAIN_H_

#include <optional>

#include "engine/powertrain/battery.h"
#include "engine/powertrain/component_mass.h"
#include "engine/powertrain/design_variables.h"
#include "engine/powertrain/model_parameters.h"
#include "engine/powertrain/motor.h"
#include "engine/powertrain/willans_engine.h"

namespace hevsize::engine {

// Derived component figures of a design (model spec section 8 "performance figures").
struct ComponentFigures {
  double engine_displacement_l = 0;
  double engine_stroke_m = 0;
  double engine_max_power_kw = 0;   // P_e,max = 155 kW * Vdscale
  double motor_max_torque_nm = 0;   // Mt
  double motor_max_speed_rpm = 0;   // Ms
  double motor_max_power_kw = 0;    // Mp
  double motor_peak_power_kw = 0;   // P_m,max = min(Mp, Mt*Ms)
  double total_power_kw = 0;        // P_e,max + P_m,max
  double doh = 0;                   // x_h = P_m,max/(P_e,max + P_m,max), eq. 3.2
  double battery_modules = 0;       // n (continuous)
  double pack_nominal_voltage_v = 0;  // n * 12.5 V
  double pack_ocv_at_soc0_v = 0;    // V_oc(SOC_0)
  double pack_capacity_ah = 0;      // C_b
  double pack_energy_kwh = 0;       // nominal voltage * capacity
  double final_drive_ratio = 0;
};

// What one gear can do at one wheel speed with both machines at full torque.
struct GearCapability {
  bool feasible = false;          // false on motor over-speed.
  bool engine_available = false;  // false when omega_in > omega_e,max.
  double input_speed_rad_s = 0;   // omega_in
  double engine_speed_rad_s = 0;  // omega_e (idle during launch; 0 if unavailable)
  double max_engine_torque_nm = 0;
  double max_motor_torque_nm = 0;  // motor and battery (at the given SOC) limits
  double max_input_torque_nm = 0;  // sum of the two
  double max_wheel_torque_nm = 0;  // forward eq. 2.7
};

class Powertrain {
 public:
  // Validates both arguments (INVALID_ARGUMENT naming the field or variable).
  static StatusOr<Powertrain> Create(const ModelParameters& params, const DesignVariables& design);

  // The model of this design (see "Mass" above: the vehicle carries the
  // design's mass under profiles other than paper-2012).
  const ModelParameters& params() const { return params_; }
  // The change of each component's mass against the baseline [kg] as applied
  // to M: ComputeComponentMass(params.mass, design) under profiles other than
  // paper-2012, all zero under paper-2012 (its mass is fixed).
  const ComponentMass& component_mass() const { return component_mass_; }
  // M [kg]: params().vehicle.mass_kg() (curb + payload, + dM(x) when used).
  double vehicle_mass_kg() const { return params_.vehicle.mass_kg(); }
  const DesignVariables& design() const { return design_; }
  const WillansEngine& engine() const { return engine_; }
  const Motor& motor() const { return motor_; }
  const Battery& battery() const { return battery_; }
  int num_gears() const { return params_.driveline.num_gears(); }
  // i_g(gear) * i_0.
  double Ratio(int gear) const;

  ComponentFigures Figures() const;

  // Full-torque capability of `gear` at wheel speed `wheel_speed_rad_s` >= 0,
  // battery at `soc`.
  GearCapability Capability(int gear, double wheel_speed_rad_s, double soc) const;

  // Largest motor torque [N*m] at omega > 0 allowed by the battery at `soc`
  // (discharge) and the most negative one (charge), as eq. 2.5's T_bat terms.
  double BatteryMotorTorqueMax(double omega_rad_s, double soc) const;
  double BatteryMotorTorqueMin(double omega_rad_s, double soc) const;

 private:
  Powertrain(const ModelParameters& params, const DesignVariables& design);

  ModelParameters params_;
  DesignVariables design_;
  ComponentMass component_mass_;
  WillansEngine engine_;
  Motor motor_;
  Battery battery_;
};

// The degree of hybridization x_h = P_m,max / (P_e,max + P_m,max) (eq. 3.2)
// of the motor's peak power P_m,max = min(Mp, Mt*Ms) and the engine's maximum
// power P_e,max [W]; ComponentFigures::doh, bit for bit (the sum is formed in
// kW, as the figures are).
double DegreeOfHybridization(double motor_peak_power_w, double engine_max_power_w);
// x_h of `design` under `params` without building its powertrain:
// Powertrain::Create(params, design)->Figures().doh, bit for bit, for a valid
// design; any other gives a number (NaN for NaN), never an abort.
double DegreeOfHybridization(const ModelParameters& params, const DesignVariables& design);
// The motorp at which the DOH of `design` (its other variables as they are)
// is `doh` in [0, 1): P_m = doh P_e,max / (1 - doh), motorp = P_m / Mp_bas;
// nullopt when P_m exceeds Mt*Ms by more than a relative 1e-12 (the torque x
// speed limit caps P_m,max below P_m: no motorp reaches that DOH). The result
// is not checked against motorp's bounds; `design` is not validated.
std::optional<double> MotorpForDegreeOfHybridization(const ModelParameters& params, const DesignVariables& design,
                                                     double doh);

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_POWERTRAIN_POWERTRAIN_H_
