// Copyright 2026 The hevsize Authors.
//
// Component mass of a design: model spec section 10 (profile `hevsize-2026`;
// the `paper-2012` profile keeps M fixed at 16 000 kg). The baseline
// components are inside the 16 000 kg curb mass, so a design adds (or
// removes) only the change of each part against the baseline:
//
//   M(x) = 16 000 kg + payload + dM(x)
//   dM   = 13.4*25*(bat_num*bat_ah - 1)      battery   [kg]
//        + 0.156*600*(mot_tor - 1)          motor     [kg]
//        + 0.159*94*(motorp - 1)            inverter  [kg]
//        + 3.6*155*(Vdscale - 1)            engine    [kg]
//
// mot_spd, Sscale and i_0 change no mass (spec: estimate). At the baseline
// design every term is 0 and M = 16 000 kg + payload.
//
// Use: under the profile hevsize-2026 (model_parameters.h) Powertrain::Create
// puts base_vehicle_mass_kg + dM(x) into the design's vehicle, so the DP, the
// performance constraints and the achievable trace use M(x); the parameters
// are ModelParameters::mass (validated and fingerprinted for that profile).
// The profile paper-2012 keeps the fixed mass of ModelParameters::vehicle
// and does not use this file. The API reports it (DesignEvaluation
// .vehicle_mass_kg, .component_mass; api/convert.h SetMassAndCost).
//
// Usage:
//   const MassParameters mp;                       // the spec's defaults
//   HEVSIZE_RETURN_IF_ERROR(ValidateMassParameters(mp));
//   HEVSIZE_RETURN_IF_ERROR(ValidatePayloadKg(payload_kg));
//   const ComponentMass dm = ComputeComponentMass(mp, design);
//   const double m_kg = VehicleMassKg(mp, design, payload_kg);  // 16000 + payload + dm.delta_kg()
//
// Pure functions of plain data; thread-safe.
#ifndef HEVSIZE_ENGINE_POWERTRAIN_COMPONENT_MASS_H_
#define HEVSIZE_ENGINE_POWERTRAIN_COMPONENT_MASS_H_

#include "engine/common/status.h"
#include "engine/powertrain/design_variables.h"

namespace hevsize::engine {

// Payload range of the spec (section 10): [0, 20 000] kg, default 0.
inline constexpr double kMaxPayloadKg = 20000.0;

// The mass model's numbers, model spec section 10. Plain data with the spec's
// defaults; validate with ValidateMassParameters. The baseline sizes below
// (25 modules, 600 N*m, 94 kW, 155 kW) are those of ModelParameters' baseline
// components (PaperModel()); they are repeated here so that the mass model is
// self-contained, and a test checks that the defaults agree.
struct MassParameters {
  // M at the baseline design without payload [kg], baseline components
  // included. Paper Table 1 (curb weight). Range (0, 100 000].
  double base_vehicle_mass_kg = 16000.0;
  // Mass of one 12.5 V / 60 Ah module [kg] (scales with bat_ah): cells 11.2 kg
  // x 1.2 packaging. ADVISOR ESS_LI7_temp.m (ess_module_mass,
  // ess_mass_scale_coef); FASTSim/T3CO heavy-duty comp_mass_multiplier 1.2.
  // Range [0, 1000].
  double battery_module_mass_kg = 13.4;
  // Modules of the baseline pack (bat_num = 1). Range (0, 1000].
  double baseline_battery_modules = 25.0;
  // Motor mass per N*m of peak torque Mt [kg/(N*m)]. ADVISOR MC_PM100_UQM.m
  // (mc_mass: 86 kg motor at 550 N*m). Range [0, 10].
  double motor_mass_kg_per_nm = 0.156;
  // Mt of the baseline motor (mot_tor = 1) [N*m]. Range (0, 100 000].
  double baseline_motor_torque_nm = 600.0;
  // Inverter (controller) mass per kW of motor power Mp [kg/kW]. Same ADVISOR
  // file (15.9 kg controller, 100 kW). Range [0, 10].
  double inverter_mass_kg_per_kw = 0.159;
  // Mp of the baseline motor (motorp = 1) [kW]. Range (0, 10 000].
  double baseline_motor_power_kw = 94.0;
  // Engine mass per kW of rated power P_e,max [kg/kW] (about 80 kg/L).
  // ADVISOR FC_CI205*.m (fc_base_mass + fc_acc_mass); Cat 3126E 7.2 L 588 kg.
  // Range [0, 50].
  double engine_mass_kg_per_kw = 3.6;
  // P_e,max of the baseline engine (Vdscale = 1) [kW]. Range (0, 10 000].
  double baseline_engine_power_kw = 155.0;
};

// OK when every field of `p` is finite and inside the range its comment
// gives; otherwise INVALID_ARGUMENT naming the first offending field and the
// bound, e.g. "MassParameters.motor_mass_kg_per_nm = -1 must be in [0, 10]".
Status ValidateMassParameters(const MassParameters& p);

// OK when 0 <= payload_kg <= kMaxPayloadKg (and finite); otherwise
// INVALID_ARGUMENT "payload_kg = 25000 must be in [0, 20000]". Call it where a
// payload enters (flag, spec, request) before VehicleMassKg.
Status ValidatePayloadKg(double payload_kg);

// The change of each part's mass against the baseline design [kg]; each may
// be negative (a smaller part than the baseline's).
struct ComponentMass {
  double battery_kg = 0;   // battery_module_mass_kg*baseline_battery_modules*(bat_num*bat_ah - 1)
  double motor_kg = 0;     // motor_mass_kg_per_nm*baseline_motor_torque_nm*(mot_tor - 1)
  double inverter_kg = 0;  // inverter_mass_kg_per_kw*baseline_motor_power_kw*(motorp - 1)
  double engine_kg = 0;    // engine_mass_kg_per_kw*baseline_engine_power_kw*(vdscale - 1)

  // dM = battery + motor + inverter + engine [kg]; 0 at the baseline design.
  double delta_kg() const { return battery_kg + motor_kg + inverter_kg + engine_kg; }
};

// The terms of dM for `design`. Preconditions (not re-checked): `p` passes
// ValidateMassParameters and `design` ValidateDesign.
ComponentMass ComputeComponentMass(const MassParameters& p, const DesignVariables& design);

// M(x) = base_vehicle_mass_kg + payload_kg + dM(x) [kg]: the curb-plus-payload
// mass of the design (eq. 2.9's M; M_r adds J_r/r_w^2 as before).
// HEVSIZE_CHECKs that payload_kg is in [0, kMaxPayloadKg] (validate it with
// ValidatePayloadKg first); same preconditions as ComputeComponentMass.
double VehicleMassKg(const MassParameters& p, const DesignVariables& design, double payload_kg);

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_POWERTRAIN_COMPONENT_MASS_H_
