// Copyright 2026 The hevsize Authors.
#include "engine/powertrain/driveline.h"

#include <algorithm>

namespace hevsize::engine {

double TotalRatio(const DrivelineParameters& d, int gear, double final_drive_ratio) {
  HEVSIZE_CHECK(gear >= 1 && gear <= d.num_gears()) << "gear " << gear;
  return d.gear_ratios[gear - 1] * final_drive_ratio;
}

double InputTorqueForWheelTorque(const DrivelineParameters& d, double wheel_torque_nm,
                                 double input_speed_rad_s, double ratio) {
  const double eta = d.gear_efficiency * d.final_drive_efficiency;
  const double t_prime = wheel_torque_nm + d.viscous_loss_nms * input_speed_rad_s;
  return t_prime >= 0 ? t_prime / (eta * ratio) : t_prime * eta / ratio;
}

double WheelTorqueForInputTorque(const DrivelineParameters& d, double input_torque_nm,
                                 double input_speed_rad_s, double ratio) {
  const double eta = d.gear_efficiency * d.final_drive_efficiency;
  return eta * ratio * input_torque_nm - d.viscous_loss_nms * input_speed_rad_s;
}

int NextGear(int gear, int shift, int num_gears) { return std::clamp(gear + shift, 1, num_gears); }

}  // namespace hevsize::engine
