// Copyright 2026 The hevsize Authors.
//
// Drive cycles: the speed (and grade) schedule the truck must follow, read
// from CSV, checked, and summarized. Model spec section 1.
//
//   StatusOr<DriveCycle> cycle = ReadCycleCsv("../shared/cycles/cwtvc.csv");
//   if (!cycle.ok()) return cycle.status();  // "…/cwtvc.csv:17: negative speed …"
//   CycleStats stats = ComputeCycleStats(*cycle);  // 1800 s, 20510 m, …
//
// A cycle holds samples (t_k, v_k, theta_k), k = 0 … N, at a uniform time step
// Ts; stage k = 0 … N-1 spans [t_k, t_k+1]. The model works at its own fixed
// Ts (ModelParameters::time_step_s): this module does not resample, it keeps
// the file's step in DriveCycle::time_step_s, and the caller rejects a cycle
// whose step differs from the model's.
//
// CSV format
//   Line 1 is a header, exactly `time_s,speed_mps` or `time_s,speed_mps,grade`
//   (a UTF-8 byte order mark before it is ignored). Every following line is one
//   sample with as many comma-separated fields as the header:
//     time_s     [s]      strictly increasing, uniform step
//     speed_mps  [m/s]    >= 0
//     grade      [-]      rise/run (0.02 = 2 %), |grade| <= 0.3; 0 when absent
//   Fields are decimal numbers in the std::from_chars "general" syntax ("12",
//   "-0.5", "1e-3"; no '+' sign, no hexadecimal), optionally surrounded by
//   spaces or tabs. Line endings may be LF or CRLF. Blank lines are allowed
//   only at the end of the file.
//
// Validity rules (ParseCycleCsv and ValidateCycle apply all of them; see
// docs/reference/drive-cycle-csv.md#validity-rules)
//   Sample rules, what the solvers need to compute at all (ValidateCycleSamples
//   checks only these):
//   * at least 2 samples;
//   * every value finite (no NaN, no infinity);
//   * speed >= 0 m/s; |grade| <= kCycleMaxAbsGrade (steeper is absurd for a
//     road);
//   * time strictly increasing with a uniform step: the step is t_1 - t_0, and
//     every later t_k - t_k-1 must equal it within kCycleTimeStepTolerance
//     (relative);
//   * |v_k - v_k-1| / (t_k - t_k-1) <= kCycleMaxAbsAcceleration; a larger value
//     is a unit or data error, not a vehicle (the steepest cycle in
//     ../shared/cycles, the HHDDT transient mode, has -2.43 m/s^2). When the
//     value divided by 3.6 would pass, the message suggests a km/h column.
//   Plausibility rules, what makes it a drive cycle worth sizing a truck on:
//   * the first sample is at t = 0 ("time starts at 12 s; shift it so the
//     first sample is at t = 0"): results are reported against cycle time;
//   * speed <= kCycleMaxSpeed (150 km/h), above any truck's top speed: such a
//     file is almost surely in km/h (or mph) under the speed_mps header, and
//     the message says "is the file in km/h? divide the speed column by 3.6";
//   * distance (trapezoidal, as in CycleStats) >= kCycleMinDistance (100 m).
//     Fuel per distance (L/100 km, g/km), the fuel cost and the battery life
//     all divide by the distance: an idle or near-idle cycle gives 0/0 or a
//     number dominated by the start and the end of the schedule, and in a
//     multi-cycle study it silently dilutes the weighted objective. 100 m is
//     far below the shortest real cycle (the HHDDT transient mode, 4.57 km),
//     so no real cycle is refused.
//   The first violated rule is reported, scanning the samples in order (on
//   each sample: finiteness, speed sign and bound, grade, time, acceleration);
//   the distance is checked after the last sample.
//
// Warnings (CycleWarnings): softer signs that a valid cycle is not what the
// user meant. They do not refuse the cycle; the tools print them and the
// server returns them with the cycle.
//   * idle share (CycleStats::idle_fraction) above kCycleWarnIdleFraction
//     (95 %): the results are mostly those of idling;
//   * |acceleration| above kCycleWarnAbsAcceleration (3 m/s^2), more than a
//     heavy truck does (the shipped cycles stay within 2.43 m/s^2): a km/h
//     column of a slow cycle passes the speed bound and shows here;
//   * max speed above kCycleWarnMaxSpeed (120 km/h), faster than heavy trucks
//     drive (the shipped cycles reach 104.6 km/h at most).
//   Every shipped cycle and the built-in one have no warning.
//
// Errors
//   Bad input is INVALID_ARGUMENT. From ParseCycleCsv the message is
//   "<source_name>:<line>: <problem>" with the 1-based line number counting the
//   header (e.g. "cwtvc.csv:17: negative speed -0.2 m/s"), or
//   "<source_name>: <problem>" for the distance, a property of the whole file;
//   from ValidateCycle it is "<name>: sample <k>: <problem>" with the 0-based
//   sample index, or "<name>: <problem>" for the distance. A file that cannot
//   be opened is NOT_FOUND naming the path.
//
// Thread safety: all functions are pure (no shared state); they may be called
// concurrently. DriveCycle and CycleStats are values.
#ifndef HEVSIZE_ENGINE_CYCLE_DRIVE_CYCLE_H_
#define HEVSIZE_ENGINE_CYCLE_DRIVE_CYCLE_H_

#include <string>
#include <string_view>
#include <vector>

#include "engine/common/status.h"

namespace hevsize::engine {

// Bounds of the validity rules above.
inline constexpr double kCycleMaxAbsAcceleration = 5.0;  // [m/s^2]
inline constexpr double kCycleMaxAbsGrade = 0.3;         // [-] rise/run
inline constexpr double kCycleTimeStepTolerance = 1e-6;  // [-] relative to the step
inline constexpr double kCycleMaxSpeed = 150.0 / 3.6;    // [m/s] 150 km/h = 41.67 m/s
inline constexpr double kCycleMinDistance = 100.0;       // [m]
// Bounds of the warnings above.
inline constexpr double kCycleWarnIdleFraction = 0.95;       // [-] share of samples
inline constexpr double kCycleWarnAbsAcceleration = 3.0;     // [m/s^2]
inline constexpr double kCycleWarnMaxSpeed = 120.0 / 3.6;    // [m/s] 120 km/h
// Speeds below this count as standstill in CycleStats::idle_fraction.
inline constexpr double kCycleIdleSpeed = 0.01;  // [m/s]

struct DriveCycle {
  // "cwtvc" (the file stem) or "builtin-urban-delivery".
  std::string name;
  // The file path, or "builtin".
  std::string source;
  // Uniform time step Ts = t_1 - t_0 [s], > 0.
  double time_step_s = 1.0;
  // t_0 … t_N [s], strictly increasing with step time_step_s.
  std::vector<double> time_s;
  // v_0 … v_N [m/s], >= 0. Same size as time_s.
  std::vector<double> speed_mps;
  // theta_0 … theta_N [-] (rise/run); zeros when the file has no grade column.
  // Same size as time_s.
  std::vector<double> grade;

  // N, the number of stages [t_k, t_k+1].
  int num_stages() const { return static_cast<int>(speed_mps.size()) - 1; }
};

// Summary of a valid cycle, as in the table of ../shared/cycles/README.md.
struct CycleStats {
  double duration_s = 0.0;      // t_N - t_0.
  double distance_m = 0.0;      // Trapezoidal: sum of (v_k + v_k+1)/2 * (t_k+1 - t_k).
  double mean_speed_mps = 0.0;  // distance / duration, stops included.
  double max_speed_mps = 0.0;   // max v_k.
  double idle_fraction = 0.0;   // Share of samples with v_k < kCycleIdleSpeed, in [0, 1].
  // Largest forward difference (v_k+1 - v_k) / (t_k+1 - t_k), or 0 when the
  // speed never rises [m/s^2, >= 0].
  double max_accel_mps2 = 0.0;
  // Most negative forward difference, or 0 when the speed never falls
  // [m/s^2, <= 0: a deceleration of 1 m/s^2 is reported as -1].
  double max_decel_mps2 = 0.0;
  int num_samples = 0;  // N + 1.
};

// Parses CSV text in the format above. `source_name` (usually the path)
// prefixes the error messages and becomes `source`; `name` is its file stem
// ("../shared/cycles/cwtvc.csv" -> "cwtvc"). time_step_s is t_1 - t_0.
StatusOr<DriveCycle> ParseCycleCsv(std::string_view text, std::string_view source_name);

// Reads the file at `path` and parses it with ParseCycleCsv(text, path).
// NOT_FOUND naming the path when it cannot be opened or is a directory;
// DATA_LOSS when reading fails midway.
StatusOr<DriveCycle> ReadCycleCsv(const std::string& path);

// Checks an in-memory cycle with all the rules above, plus: time_s, speed_mps
// and grade have the same size, and time_step_s equals t_1 - t_0 (within the
// relative tolerance). INVALID_ARGUMENT "<name>: sample <k>: <problem>" (or
// "<name>: <problem>" for the sizes and the distance), naming the first
// offending sample. Use it on any cycle that comes from a user.
Status ValidateCycle(const DriveCycle& cycle);

// ValidateCycle with the sample rules only (no plausibility rule): what the
// DP solver and the achievable trace need to compute. Not for user input; it
// lets solver tests use cycles of a few metres.
Status ValidateCycleSamples(const DriveCycle& cycle);

// The warnings above for a cycle that passes ValidateCycleSamples, in the
// order listed there; empty when none applies. Each names the quantity, its
// bound and what to check, e.g. "idle share 97.5 % is above 95 %: ...".
std::vector<std::string> CycleWarnings(const DriveCycle& cycle);

// Statistics of a cycle. Precondition: ValidateCycle(cycle) is OK; sizes that
// differ or fewer than 2 samples are a bug (HEVSIZE_CHECK).
CycleStats ComputeCycleStats(const DriveCycle& cycle);

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_CYCLE_DRIVE_CYCLE_H_
