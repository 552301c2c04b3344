// Copyright 2026 The hevsize Authors.
//
// The SOC-independent part of the DP (model spec sections 2-6 and 8): for
// every stage k and gear g, the input-shaft demand and the motor-torque
// control grid with, for each control, its fuel and its battery power.
// Everything here is computed once per design and cycle; the DP's inner loop
// then only steps the battery (eq. 2.6) and interpolates the cost-to-go.
//
// Control grid of a driving stage (T_in > 0) in gear g, with
// omega_in = i*omega_wheel, omega_e = max(omega_in, idle) (launch with a
// slipping clutch below idle), T_e,max = 0 when omega_in > omega_e,max:
//   T_m in [lo, hi],  lo = max(-T_m,max(omega_in), T_in - T_e,max(omega_e)),
//                     hi = min(T_m,max(omega_in), T_in)
//   `torque_controls` equally spaced points from lo to hi, plus T_m = 0
//   (engine only) when lo < 0 < hi. hi = T_in is pure electric drive; lo is
//   the maximum charging (or the minimum assist) the engine allows.
//   T_e = T_in - T_m >= 0 and mdot_f = WillansEngine::FuelRate(T_e, omega_e).
// Braking stage (T_in <= 0, v > 0): engine off, T_m from
//   lo = max(T_in, -T_m,max(omega_in)) to 0; the friction brake takes
//   T_in - T_m. Standstill (v = 0): one control, everything zero.
// A gear whose omega_in exceeds the motor's Ms, or whose range is empty
// (lo > hi: the machines cannot deliver T_in), has no control at that stage.
//
// The battery's SOC-dependent limits (eq. 2.5's T_bat terms, via the current
// limits -6C..10C and the root of eq. 2.6) are applied per SOC node by the
// DP; the grid itself spans the motor's and the engine's limits.
//
// Immutable after Build(); thread-safe for concurrent reads.
#ifndef HEVSIZE_ENGINE_DP_STAGE_CONTROLS_H_
#define HEVSIZE_ENGINE_DP_STAGE_CONTROLS_H_

#include <memory>
#include <vector>

#include "engine/cycle/drive_cycle.h"
#include "engine/dp/dp_buffer.h"
#include "engine/powertrain/powertrain.h"

namespace hevsize::engine {

// What one stage asks of the input shaft in one gear.
struct StageGear {
  int num_controls = 0;            // 0: gear infeasible at this stage
  double input_speed_rad_s = 0;    // omega_in = omega_m
  double engine_speed_rad_s = 0;   // omega_e (idle during launch; 0 when off)
  double input_torque_nm = 0;      // T_in
};

class StageControls {
 public:
  // Control count per gear slot: torque_controls + 1 (the engine-only point).
  static int SlotsPerGear(int torque_controls) { return torque_controls + 1; }

  // Fills the tables for every stage of `cycle`. Reuses its storage when
  // called again with dimensions that fit (no reallocation).
  void Build(const Powertrain& pt, const DriveCycle& cycle, int torque_controls);

  // Build() in two steps, so that threads can share the work: Resize() once,
  // then BuildStages() on disjoint stage ranges [first, last) concurrently.
  // Resize() leaves the storage uninitialized: a stage's accessors may be
  // used only after BuildStages() has covered it (a reader on another thread
  // needs a happens-before edge to that call, e.g. a release/acquire flag).
  void Resize(const Powertrain& pt, const DriveCycle& cycle, int torque_controls);
  void BuildStages(const Powertrain& pt, const DriveCycle& cycle, int first, int last);

  int num_stages() const { return num_stages_; }
  int torque_controls() const { return torque_controls_; }
  int num_gears() const { return num_gears_; }
  int slots() const { return slots_; }

  const StageGear& gear(int stage, int g) const { return gears_[Index(stage, g)]; }
  // Control c of gear g (0-based gear index) at `stage`, c < num_controls.
  const double* motor_torque(int stage, int g) const { return motor_torque_ + Index(stage, g) * slots_; }
  const double* fuel_g(int stage, int g) const { return fuel_g_ + Index(stage, g) * slots_; }
  const double* battery_power_w(int stage, int g) const { return power_w_ + Index(stage, g) * slots_; }

  // Wheel demand of the stage (eq. 2.9).
  double wheel_torque_nm(int stage) const { return wheel_torque_[stage]; }
  double wheel_speed_rad_s(int stage) const { return wheel_speed_[stage]; }
  double mean_speed_mps(int stage) const { return mean_speed_[stage]; }

  size_t memory_bytes() const;

 private:
  size_t Index(int stage, int g) const { return static_cast<size_t>(stage) * num_gears_ + g; }

  int num_stages_ = 0;
  int num_gears_ = 0;
  int slots_ = 0;
  int torque_controls_ = 0;
  // Everything per stage in one buffer, uninitialized (BuildStages writes
  // every value that is read, and creates each StageGear), so that Resize()
  // neither zero-fills nor faults in ~5 MB serially before the threads build
  // their stages (0.5 MB of StageGear alone took ~1.3 ms of 4 KiB faults on a
  // VM); in huge pages when large. Grown only, like the workspace's tables:
  //   motor torque, fuel, battery power   stages x gears x slots_ doubles each
  //   gears_                              stages x gears StageGear
  //   wheel torque, speed, mean speed     stages doubles each
  DpBuffer tables_;
  double* motor_torque_ = nullptr;
  double* fuel_g_ = nullptr;
  double* power_w_ = nullptr;
  StageGear* gears_ = nullptr;
  double* wheel_torque_ = nullptr;
  double* wheel_speed_ = nullptr;
  double* mean_speed_ = nullptr;
};

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_DP_STAGE_CONTROLS_H_
