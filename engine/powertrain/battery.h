// Copyright 2026 The hevsize Authors.
//
// Scalable battery pack, paper eq. 2.6 and eq. 3.1. Model spec section 6.
//
//   n = bat_num*25 modules in series (continuous),  C_b = bat_ah*60 Ah
//   V_oc(SOC) = n*V_oc,module(SOC)
//   R(SOC) = (bat_num/bat_ah)*25*(R_module(SOC) + R_t)   (R_dis for P_b > 0, R_chg otherwise)
//   I = (V_oc - sqrt(V_oc^2 - 4*R*P_b)) / (2*R)           computed as 2*P_b/(V_oc + sqrt(...))
//   SOC_k+1 = SOC_k - I*Ts/C_b
//   feasible iff V_oc^2 >= 4*R*P_b and -6*C_rate <= I <= 10*C_rate  (C_rate = bat_ah*60 A)
//
// The current uses the algebraically identical form 2*P/(V + sqrt(V^2 - 4RP)),
// which does not cancel at small power. The SOC window [0.4, 0.8] is checked
// by the caller (the DP), not here. Immutable; thread-safe.
#ifndef HEVSIZE_ENGINE_POWERTRAIN_BATTERY_H_
#define HEVSIZE_ENGINE_POWERTRAIN_BATTERY_H_

#include "engine/powertrain/model_parameters.h"

namespace hevsize::engine {

struct BatteryStep {
  bool feasible = false;  // Root exists and the current is within its limits.
  double current_a = 0;   // I [A], positive = discharge.
  double soc_next = 0;    // SOC after Ts.
};

class Battery {
 public:
  Battery(const BatteryParameters& p, double bat_num, double bat_ah);

  double modules() const { return modules_; }                   // n
  double capacity_ah() const { return capacity_ah_; }           // C_b [Ah]
  double capacity_c() const { return capacity_ah_ * 3600.0; }   // C_b [C]
  double nominal_voltage_v() const { return modules_ * p_.module_nominal_voltage_v; }
  double energy_kwh() const { return nominal_voltage_v() * capacity_ah_ / 1000.0; }
  double max_discharge_current_a() const { return p_.max_discharge_c_rate * capacity_ah_; }
  double max_charge_current_a() const { return p_.max_charge_c_rate * capacity_ah_; }  // > 0 magnitude
  const BatteryParameters& parameters() const { return p_; }

  double OpenCircuitVoltage(double soc) const { return modules_ * p_.module_voc_v(soc); }
  // Pack resistance [Ohm]: discharge table when power_w > 0, charge table otherwise.
  double Resistance(double soc, double power_w) const;
  // Current [A] and the next SOC for battery power P_b [W] over `time_step_s`.
  BatteryStep Step(double soc, double power_w, double time_step_s) const;
  // Largest discharge power [W] > 0 and most negative charge power [W] < 0
  // that the current and root limits allow at `soc`.
  double MaxDischargePower(double soc) const;
  double MaxChargePower(double soc) const;

 private:
  BatteryParameters p_;
  double modules_;
  double capacity_ah_;
  double resistance_scale_;  // (bat_num/bat_ah) * N_bas
};

// Current [A] for power P [W] at open-circuit voltage V [V] and resistance R
// [Ohm]; NaN when V^2 < 4*R*P. Shared by Battery and the DP's inner loop.
inline double BatteryCurrent(double voc, double r, double power_w);

}  // namespace hevsize::engine

#include <cmath>
#include <limits>

namespace hevsize::engine {
inline double BatteryCurrent(double voc, double r, double power_w) {
  const double disc = voc * voc - 4 * r * power_w;
  if (!(disc >= 0)) return std::numeric_limits<double>::quiet_NaN();
  return 2 * power_w / (voc + std::sqrt(disc));
}
}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_POWERTRAIN_BATTERY_H_
