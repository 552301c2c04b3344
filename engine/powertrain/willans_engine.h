// Copyright 2026 The hevsize Authors.
//
// Scalable diesel engine: the Willans line, paper eqs. 2.1-2.4, scaled by
// eq. 3.1 (V_d = Vdscale * V_d,bas, S = Sscale * S_bas). Model spec section 5.
//
//   c_m = S*omega_e/pi                       mean piston speed [m/s]      (2.1)
//   p_me = 4*pi*T_e/V_d                      brake mean effective pressure [Pa]
//   p_ma = 4*pi*H_LHV*mdot_f/(V_d*omega_e)   available mean pressure [Pa]
//   p_me = e*p_ma - p_mloss,  e = e_0(c_m) - e_1(c_m)*p_ma                (2.3, 2.4)
//   e_0 = e00 + e01*c_m + e02*c_m^2,  e_1 = e10 + e11*c_m,  p_mloss = p_mloss0 + p_mloss2*c_m^2
//
// Solved for p_ma with the stable root (no division by e_1; it is the root
// that is 0 at p_me = -p_mloss):
//   p_ma = 2*(p_me + p_mloss) / (e_0 + sqrt(e_0^2 - 4*e_1*(p_me + p_mloss)))
//   mdot_f = p_ma*V_d*omega_e / (4*pi*H_LHV)   for T_e > 0;  0 for T_e <= 0 (fuel cut)
//
// Full-load torque: the baseline table (900 N*m plateau, 155 kW) times
// Vdscale; the speed range (idle 600 rpm, max 2600 rpm) does not scale. The
// overrun bound is T_e,min = -p_mloss*V_d/(4*pi).
//
// Immutable after construction; thread-safe.
#ifndef HEVSIZE_ENGINE_POWERTRAIN_WILLANS_ENGINE_H_
#define HEVSIZE_ENGINE_POWERTRAIN_WILLANS_ENGINE_H_

#include "engine/powertrain/model_parameters.h"

namespace hevsize::engine {

class WillansEngine {
 public:
  // `vdscale` and `sscale` are the design variables (checked by the caller).
  WillansEngine(const EngineParameters& p, double vdscale, double sscale);

  double displacement_m3() const { return displacement_m3_; }
  double stroke_m() const { return stroke_m_; }
  double idle_speed_rad_s() const { return p_.idle_speed_rad_s; }
  double max_speed_rad_s() const { return p_.max_speed_rad_s; }
  // P_e,max = rated_power_w * Vdscale [W].
  double max_power_w() const { return p_.rated_power_w * vdscale_; }
  const EngineParameters& parameters() const { return p_; }

  // c_m [m/s] at engine speed omega [rad/s].
  double MeanPistonSpeed(double omega_rad_s) const { return stroke_m_ * omega_rad_s / kPi; }
  // p_me [Pa] for torque T_e [N*m].
  double MeanEffectivePressure(double torque_nm) const { return 4 * kPi * torque_nm / displacement_m3_; }
  // p_mloss [Pa] at c_m.
  double FrictionPressure(double mean_piston_speed) const;

  // Full-load torque [N*m] at speed omega; speeds outside [idle, max] clamp to
  // the table ends (the caller decides whether the engine can run there).
  double MaxTorque(double omega_rad_s) const;
  // Overrun torque bound T_e,min [N*m] (negative).
  double MinTorque(double omega_rad_s) const;

  // p_ma [Pa] for given p_me and c_m; NaN when the Willans quadratic has no
  // real root (outside the model's domain).
  double AvailablePressure(double p_me, double mean_piston_speed) const;

  // Fuel mass flow [kg/s] at torque T_e [N*m] and speed omega [rad/s]; 0 for
  // T_e <= 0. NaN outside the Willans domain (see AvailablePressure).
  double FuelRate(double torque_nm, double omega_rad_s) const;

 private:
  EngineParameters p_;
  double vdscale_;
  double displacement_m3_;
  double stroke_m_;
};

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_POWERTRAIN_WILLANS_ENGINE_H_
