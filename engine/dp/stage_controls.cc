// Copyright 2026 The hevsize Authors.
#include "engine/dp/stage_controls.h"

#include <algorithm>
#include <cmath>
#include <new>

#include "engine/powertrain/driveline.h"
#include "engine/powertrain/vehicle.h"

namespace hevsize::engine {

size_t StageControls::memory_bytes() const { return tables_.capacity() * sizeof(double); }

void StageControls::Build(const Powertrain& pt, const DriveCycle& cycle, int torque_controls) {
  Resize(pt, cycle, torque_controls);
  BuildStages(pt, cycle, 0, num_stages_);
}

void StageControls::Resize(const Powertrain& pt, const DriveCycle& cycle, int torque_controls) {
  HEVSIZE_CHECK(torque_controls >= 2);
  torque_controls_ = torque_controls;
  num_stages_ = cycle.num_stages();
  num_gears_ = pt.num_gears();
  slots_ = SlotsPerGear(torque_controls);
  const size_t cells = static_cast<size_t>(num_stages_) * num_gears_;
  const size_t controls = cells * slots_;
  static_assert(sizeof(StageGear) % sizeof(double) == 0 && alignof(StageGear) <= alignof(double));
  constexpr size_t kGearDoubles = sizeof(StageGear) / sizeof(double);
  tables_.Resize(3 * controls + kGearDoubles * cells + 3 * static_cast<size_t>(num_stages_));  // grows only
  double* p = tables_.data();
  motor_torque_ = p;
  fuel_g_ = p + controls;
  power_w_ = p + 2 * controls;
  // Storage for StageGear objects, which BuildStages creates (placement new).
  gears_ = reinterpret_cast<StageGear*>(p + 3 * controls);
  wheel_torque_ = p + 3 * controls + kGearDoubles * cells;
  wheel_speed_ = wheel_torque_ + num_stages_;
  mean_speed_ = wheel_speed_ + num_stages_;
}

void StageControls::BuildStages(const Powertrain& pt, const DriveCycle& cycle, int first, int last) {
  HEVSIZE_CHECK(first >= 0 && last <= num_stages_ && cycle.num_stages() == num_stages_);
  const int torque_controls = torque_controls_;
  const ModelParameters& p = pt.params();
  const WillansEngine& engine = pt.engine();
  const Motor& motor = pt.motor();
  const double ts = p.time_step_s;
  for (int k = first; k < last; ++k) {
    const double v = 0.5 * (cycle.speed_mps[k] + cycle.speed_mps[k + 1]);
    const double a = (cycle.speed_mps[k + 1] - cycle.speed_mps[k]) / ts;
    const WheelDemand d = ComputeWheelDemand(p.vehicle, v, a, cycle.grade[k]);
    wheel_torque_[k] = d.torque_nm;
    wheel_speed_[k] = d.speed_rad_s;
    mean_speed_[k] = v;
    for (int g = 0; g < num_gears_; ++g) {
      StageGear& sg = *new (&gears_[Index(k, g)]) StageGear{};
      double* tm = motor_torque_ + Index(k, g) * slots_;
      double* fuel = fuel_g_ + Index(k, g) * slots_;
      double* power = power_w_ + Index(k, g) * slots_;
      if (v <= 0) {  // standstill: engine off, no torque, no fuel, no battery power
        sg.num_controls = 1;
        tm[0] = 0.0;
        fuel[0] = 0.0;
        power[0] = 0.0;
        continue;
      }
      const double ratio = pt.Ratio(g + 1);
      const double w = ratio * d.speed_rad_s;
      sg.input_speed_rad_s = w;
      if (motor.OverSpeed(w)) continue;  // infeasible gear
      const double t_in = InputTorqueForWheelTorque(p.driveline, d.torque_nm, w, ratio);
      sg.input_torque_nm = t_in;
      const double tm_max = motor.MaxTorque(w);
      double lo, hi;
      bool engine_on = false;
      if (t_in > 0) {
        engine_on = w <= engine.max_speed_rad_s();
        sg.engine_speed_rad_s = engine_on ? std::max(w, engine.idle_speed_rad_s()) : 0.0;
        const double te_max = engine_on ? engine.MaxTorque(sg.engine_speed_rad_s) : 0.0;
        lo = std::max(-tm_max, t_in - te_max);
        hi = std::min(tm_max, t_in);
      } else {
        lo = std::max(t_in, -tm_max);
        hi = 0.0;
      }
      if (lo > hi) continue;  // the machines cannot deliver T_in
      int n = 0;
      auto add = [&](double torque) {
        const double te = t_in > 0 ? std::max(t_in - torque, 0.0) : 0.0;
        const double rate = engine_on ? engine.FuelRate(te, sg.engine_speed_rad_s) : 0.0;
        if (!std::isfinite(rate)) return;  // outside the Willans domain
        tm[n] = torque;
        fuel[n] = rate * ts * 1000.0;
        power[n] = motor.ElectricalPower(torque, w);
        ++n;
      };
      if (hi - lo <= 1e-9 * std::max(1.0, std::abs(hi))) {
        add(hi);
      } else {
        for (int c = 0; c < torque_controls; ++c) {
          // Endpoints exactly: lo at c = 0, hi at c = n-1.
          const double torque = c + 1 == torque_controls ? hi : lo + (hi - lo) * c / (torque_controls - 1);
          add(torque);
        }
        if (t_in > 0 && lo < 0 && hi > 0) add(0.0);  // engine only
      }
      sg.num_controls = n;
    }
  }
}

}  // namespace hevsize::engine
