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
// Validity rules (ParseCycleCsv and ValidateCycle apply the same ones)
//   * at least 2 samples;
//   * every value finite (no NaN, no infinity);
//   * speed >= 0 m/s; |grade| <= kCycleMaxAbsGrade (steeper is absurd for a
//     road);
//   * time strictly increasing with a uniform step: the step is t_1 - t_0, and
//     every later t_k - t_k-1 must equal it within kCycleTimeStepTolerance
//     (relative);
//   * |v_k - v_k-1| / (t_k - t_k-1) <= kCycleMaxAbsAcceleration; a larger value
//     is a unit or data error, not a vehicle (the steepest cycle in
//     ../shared/cycles, the HHDDT transient mode, has -2.43 m/s^2).
//   The first violated rule is reported, scanning the samples in order.
//
// Errors
//   Bad input is INVALID_ARGUMENT. From ParseCycleCsv the message is
//   "<source_name>:<line>: <problem>" with the 1-based line number counting the
//   header (e.g. "cwtvc.csv:17: negative speed -0.2 m/s"); from ValidateCycle it
//   is "<name>: sample <k>: <problem>" with the 0-based sample index. A file
//   that cannot be opened is NOT_FOUND naming the path.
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

// Checks an in-memory cycle with the rules above, plus: time_s, speed_mps and
// grade have the same size, and time_step_s equals t_1 - t_0 (within the
// relative tolerance). INVALID_ARGUMENT "<name>: sample <k>: <problem>" (or
// "<name>: <problem>" for the sizes), naming the first offending sample.
Status ValidateCycle(const DriveCycle& cycle);

// Statistics of a cycle. Precondition: ValidateCycle(cycle) is OK; sizes that
// differ or fewer than 2 samples are a bug (HEVSIZE_CHECK).
CycleStats ComputeCycleStats(const DriveCycle& cycle);

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_CYCLE_DRIVE_CYCLE_H_
