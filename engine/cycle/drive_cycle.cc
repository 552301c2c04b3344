// Copyright 2026 The hevsize Authors.
#include "engine/cycle/drive_cycle.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "engine/common/check.h"
#include "engine/common/format.h"

namespace hevsize::engine {
namespace {

constexpr std::string_view kColumnNames[] = {"time_s", "speed_mps", "grade"};
constexpr std::string_view kExpectedHeaders = "'time_s,speed_mps' or 'time_s,speed_mps,grade'";
constexpr std::string_view kUtf8Bom = "\xEF\xBB\xBF";

// A quantity computed from the data (a step, an acceleration) for a message,
// to 6 significant digits: the step 0.3 - 0.2 prints as "0.1", not as
// "0.09999999999999998".
std::string Derived(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

// Which validity rules of drive_cycle.h to apply.
enum class Rules { kSamples, kAll };

std::string Kmh(double mps) { return Derived(mps * 3.6) + " km/h"; }

// The validity rules of drive_cycle.h for sample k, given samples 0 … k of the
// three columns (the uniform step is t_1 - t_0). Returns the problem, or
// nothing when sample k is fine. Shared by ParseCycleCsv, which calls it as
// each row arrives, ValidateCycle and ValidateCycleSamples.
std::optional<std::string> SampleProblem(const std::vector<double>& t, const std::vector<double>& v,
                                         const std::vector<double>& g, size_t k, Rules rules) {
  const bool all = rules == Rules::kAll;
  if (!std::isfinite(t[k])) return "time_s = " + ShortestDouble(t[k]) + " is not finite (NaN/Inf)";
  if (!std::isfinite(v[k])) {
    return "speed_mps = " + ShortestDouble(v[k]) + " is not finite (NaN/Inf)";
  }
  if (!std::isfinite(g[k])) return "grade = " + ShortestDouble(g[k]) + " is not finite (NaN/Inf)";
  if (v[k] < 0.0) return "negative speed " + ShortestDouble(v[k]) + " m/s";
  if (all && v[k] > kCycleMaxSpeed) {
    return "speed " + ShortestDouble(v[k]) + " m/s (" + Kmh(v[k]) + ") is above 150 km/h (" +
           Derived(kCycleMaxSpeed) +
           " m/s), faster than any truck: is the file in km/h? divide the speed column by 3.6 "
           "(from mph: multiply by 0.44704)";
  }
  if (std::abs(g[k]) > kCycleMaxAbsGrade) {
    return "absurd grade " + ShortestDouble(g[k]) + " (|grade| must be <= " +
           ShortestDouble(kCycleMaxAbsGrade) + ")";
  }
  if (k == 0) {
    if (all && t[0] != 0.0) {
      return "time starts at " + ShortestDouble(t[0]) +
             " s; shift it so the first sample is at t = 0 (subtract " + ShortestDouble(t[0]) +
             " s from every time)";
    }
    return std::nullopt;
  }

  const double dt = t[k] - t[k - 1];
  if (!(dt > 0.0)) {
    return "time " + ShortestDouble(t[k]) + " s is not after the previous time " +
           ShortestDouble(t[k - 1]) + " s (time must be strictly increasing)";
  }
  const double step = t[1] - t[0];
  if (std::abs(dt - step) > kCycleTimeStepTolerance * step) {
    return "time step " + Derived(dt) + " s differs from the cycle's uniform step " +
           Derived(step) + " s (set by the first two samples)";
  }
  const double accel = (v[k] - v[k - 1]) / dt;
  if (std::abs(accel) > kCycleMaxAbsAcceleration) {
    std::string problem = "absurd acceleration " + Derived(accel) + " m/s^2 (|dv/dt| must be <= " +
                          ShortestDouble(kCycleMaxAbsAcceleration) + ")";
    if (std::abs(accel) / 3.6 <= kCycleMaxAbsAcceleration) {
      problem += ": is the file in km/h? divide the speed column by 3.6";
    }
    return problem;
  }
  return std::nullopt;
}

// The distance rule of drive_cycle.h, on the whole cycle (samples valid).
std::optional<std::string> DistanceProblem(const DriveCycle& cycle) {
  const CycleStats stats = ComputeCycleStats(cycle);
  if (stats.distance_m >= kCycleMinDistance) return std::nullopt;
  return "distance " + Derived(stats.distance_m) + " m over " + Derived(stats.duration_s) + " s (" +
         std::to_string(stats.num_samples) + " samples, " + Derived(stats.idle_fraction * 100) +
         " % idle) is below the " + ShortestDouble(kCycleMinDistance) +
         " m minimum: fuel per distance is undefined for a cycle that barely moves; use a cycle "
         "that drives (or check the speed column)";
}

std::optional<std::string> CountProblem(size_t num_samples) {
  if (num_samples >= 2) return std::nullopt;
  return "fewer than 2 samples (found " + std::to_string(num_samples) + ")";
}

std::string_view Trim(std::string_view s) {
  const size_t first = s.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  const size_t last = s.find_last_not_of(" \t");
  return s.substr(first, last - first + 1);
}

// Splits on ',' and trims every field.
std::vector<std::string_view> SplitFields(std::string_view line) {
  std::vector<std::string_view> fields;
  size_t begin = 0;
  while (true) {
    const size_t comma = line.find(',', begin);
    fields.push_back(Trim(line.substr(begin, comma - begin)));
    if (comma == std::string_view::npos) break;
    begin = comma + 1;
  }
  return fields;
}

// Lines of `text` without their "\n" or "\r\n", trailing blank lines dropped.
std::vector<std::string_view> SplitLines(std::string_view text) {
  std::vector<std::string_view> lines;
  size_t begin = 0;
  while (begin < text.size()) {
    size_t end = text.find('\n', begin);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(begin, end - begin);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    begin = end + 1;
  }
  while (!lines.empty() && Trim(lines.back()).empty()) lines.pop_back();
  return lines;
}

// Parses the whole (trimmed) token of column `column` into `*value`, or
// returns the problem. Accepts "nan" and "inf": the validity rules reject
// them later with a clearer message.
std::optional<std::string> ParseNumber(std::string_view token, std::string_view column,
                                       double* value) {
  const std::string quoted = std::string(column) + " value '" + std::string(token) + "'";
  if (token.empty()) return quoted + " is not a number";
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, *value, std::chars_format::general);
  if (ptr != end || (ec != std::errc() && ec != std::errc::result_out_of_range)) {
    return quoted + " is not a number";
  }
  if (ec == std::errc::result_out_of_range) return quoted + " is out of the double range";
  return std::nullopt;
}

Status LineError(std::string_view source_name, size_t line, std::string_view problem) {
  return InvalidArgumentError(std::string(source_name) + ":" + std::to_string(line) + ": " +
                              std::string(problem));
}

}  // namespace

StatusOr<DriveCycle> ParseCycleCsv(std::string_view text, std::string_view source_name) {
  if (text.substr(0, kUtf8Bom.size()) == kUtf8Bom) text.remove_prefix(kUtf8Bom.size());
  const std::vector<std::string_view> lines = SplitLines(text);
  if (lines.empty()) {
    return LineError(source_name, 1,
                     "empty file (expected the header " + std::string(kExpectedHeaders) + ")");
  }

  // Line 1: the header.
  const std::vector<std::string_view> header = SplitFields(lines[0]);
  const size_t num_columns = header.size();
  bool header_ok = num_columns == 2 || num_columns == 3;
  for (size_t c = 0; header_ok && c < num_columns; ++c) header_ok = header[c] == kColumnNames[c];
  if (!header_ok) {
    return LineError(source_name, 1,
                     "missing or wrong header '" + std::string(Trim(lines[0])) + "' (expected " +
                         std::string(kExpectedHeaders) + ")");
  }

  DriveCycle cycle;
  cycle.source = std::string(source_name);
  cycle.name = std::filesystem::path(cycle.source).stem().string();
  const size_t num_rows = lines.size() - 1;
  cycle.time_s.reserve(num_rows);
  cycle.speed_mps.reserve(num_rows);
  cycle.grade.reserve(num_rows);

  // Lines 2 …: one sample each.
  for (size_t i = 1; i < lines.size(); ++i) {
    const size_t line_number = i + 1;
    if (Trim(lines[i]).empty()) {
      return LineError(source_name, line_number,
                       "blank line inside the data (only trailing blank lines are allowed)");
    }
    const std::vector<std::string_view> fields = SplitFields(lines[i]);
    if (fields.size() != num_columns) {
      return LineError(source_name, line_number,
                       (fields.size() < num_columns ? "missing column: " : "extra column: ") +
                           std::string("expected ") + std::to_string(num_columns) +
                           " columns as in the header, found " + std::to_string(fields.size()));
    }
    double values[3] = {0.0, 0.0, 0.0};  // time, speed, grade (0 when absent)
    for (size_t c = 0; c < num_columns; ++c) {
      if (const std::optional<std::string> problem =
              ParseNumber(fields[c], kColumnNames[c], &values[c])) {
        return LineError(source_name, line_number, *problem);
      }
    }
    cycle.time_s.push_back(values[0]);
    cycle.speed_mps.push_back(values[1]);
    cycle.grade.push_back(values[2]);
    if (const std::optional<std::string> problem =
            SampleProblem(cycle.time_s, cycle.speed_mps, cycle.grade, cycle.time_s.size() - 1,
                          Rules::kAll)) {
      return LineError(source_name, line_number, *problem);
    }
  }

  if (const std::optional<std::string> problem = CountProblem(cycle.time_s.size())) {
    return LineError(source_name, lines.size(), *problem);
  }
  cycle.time_step_s = cycle.time_s[1] - cycle.time_s[0];
  if (const std::optional<std::string> problem = DistanceProblem(cycle)) {
    return InvalidArgumentError(std::string(source_name) + ": " + *problem);
  }
  return cycle;
}

StatusOr<DriveCycle> ReadCycleCsv(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    return NotFoundError("cannot read cycle file '" + path + "': it is a directory");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in.is_open()) return NotFoundError("cannot open cycle file '" + path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return DataLossError("error while reading cycle file '" + path + "'");
  return ParseCycleCsv(text.str(), path);
}

namespace {

Status CheckCycle(const DriveCycle& cycle, Rules rules) {
  const std::string prefix = (cycle.name.empty() ? std::string("cycle") : cycle.name) + ": ";
  const size_t n = cycle.time_s.size();
  if (cycle.speed_mps.size() != n || cycle.grade.size() != n) {
    return InvalidArgumentError(prefix + "column sizes differ: time_s has " + std::to_string(n) +
                                " samples, speed_mps " + std::to_string(cycle.speed_mps.size()) +
                                ", grade " + std::to_string(cycle.grade.size()));
  }
  if (const std::optional<std::string> problem = CountProblem(n)) {
    return InvalidArgumentError(prefix + *problem);
  }
  for (size_t k = 0; k < n; ++k) {
    if (const std::optional<std::string> problem =
            SampleProblem(cycle.time_s, cycle.speed_mps, cycle.grade, k, rules)) {
      return InvalidArgumentError(prefix + "sample " + std::to_string(k) + ": " + *problem);
    }
  }
  const double step = cycle.time_s[1] - cycle.time_s[0];
  if (!(std::abs(cycle.time_step_s - step) <= kCycleTimeStepTolerance * step)) {
    return InvalidArgumentError(prefix + "time_step_s = " + ShortestDouble(cycle.time_step_s) +
                                " differs from the step t_1 - t_0 = " + Derived(step) + " s");
  }
  if (rules == Rules::kAll) {
    if (const std::optional<std::string> problem = DistanceProblem(cycle)) {
      return InvalidArgumentError(prefix + *problem);
    }
  }
  return OkStatus();
}

}  // namespace

Status ValidateCycle(const DriveCycle& cycle) { return CheckCycle(cycle, Rules::kAll); }

Status ValidateCycleSamples(const DriveCycle& cycle) { return CheckCycle(cycle, Rules::kSamples); }

std::vector<std::string> CycleWarnings(const DriveCycle& cycle) {
  const CycleStats stats = ComputeCycleStats(cycle);
  std::vector<std::string> warnings;
  if (stats.idle_fraction > kCycleWarnIdleFraction) {
    warnings.push_back("idle share " + Derived(stats.idle_fraction * 100) + " % is above " +
                       ShortestDouble(kCycleWarnIdleFraction * 100) +
                       " %: the results are mostly those of standing still; trim the idle or "
                       "check the speed column");
  }
  const double accel = std::max(stats.max_accel_mps2, -stats.max_decel_mps2);
  if (accel > kCycleWarnAbsAcceleration) {
    warnings.push_back("acceleration of " + Derived(accel) + " m/s^2 is above " +
                       ShortestDouble(kCycleWarnAbsAcceleration) +
                       " m/s^2, more than a heavy truck does: is the file in km/h? then divide "
                       "the speed column by 3.6");
  }
  if (stats.max_speed_mps > kCycleWarnMaxSpeed) {
    warnings.push_back("max speed " + Kmh(stats.max_speed_mps) +
                       " is above 120 km/h, faster than heavy trucks drive: check the speed "
                       "column's unit (m/s)");
  }
  return warnings;
}

CycleStats ComputeCycleStats(const DriveCycle& cycle) {
  const std::vector<double>& t = cycle.time_s;
  const std::vector<double>& v = cycle.speed_mps;
  HEVSIZE_CHECK(t.size() == v.size() && t.size() >= 2)
      << "ComputeCycleStats needs a valid cycle; time_s has " << t.size() << " samples, speed_mps "
      << v.size();
  CycleStats stats;
  stats.num_samples = static_cast<int>(v.size());
  stats.duration_s = t.back() - t.front();
  int idle = 0;
  for (size_t k = 0; k < v.size(); ++k) {
    stats.max_speed_mps = std::max(stats.max_speed_mps, v[k]);
    if (v[k] < kCycleIdleSpeed) ++idle;
    if (k + 1 == v.size()) break;
    const double dt = t[k + 1] - t[k];
    stats.distance_m += 0.5 * (v[k] + v[k + 1]) * dt;
    const double accel = (v[k + 1] - v[k]) / dt;
    stats.max_accel_mps2 = std::max(stats.max_accel_mps2, accel);
    stats.max_decel_mps2 = std::min(stats.max_decel_mps2, accel);
  }
  stats.mean_speed_mps = stats.distance_m / stats.duration_s;
  stats.idle_fraction = static_cast<double>(idle) / stats.num_samples;
  return stats;
}

}  // namespace hevsize::engine
