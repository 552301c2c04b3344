// Copyright 2026 The hevsize Authors.
#include "server/study/legacy_spec_json.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

#include "engine/powertrain/design_variables.h"

namespace hevsize::server {

namespace {

// The JSON path of the top-level object in the reader's messages.
constexpr std::string_view kRoot = "study";

const char* DifferencesName(bool central) { return central ? "central" : "forward"; }

// The reading helpers: each leaves *out unchanged when the key is absent.

Status ReadNumber(const Json& obj, std::string_view key, std::string_view path, double* out) {
  if (!obj.Contains(key)) return OkStatus();
  HEVSIZE_ASSIGN_OR_RETURN(*out, GetNumber(obj, key, path));
  return OkStatus();
}

Status ReadBool(const Json& obj, std::string_view key, std::string_view path, bool* out) {
  if (!obj.Contains(key)) return OkStatus();
  HEVSIZE_ASSIGN_OR_RETURN(*out, GetBool(obj, key, path));
  return OkStatus();
}

Status ReadString(const Json& obj, std::string_view key, std::string_view path, std::string* out) {
  if (!obj.Contains(key)) return OkStatus();
  HEVSIZE_ASSIGN_OR_RETURN(*out, GetString(obj, key, path));
  return OkStatus();
}

// An integral number that fits T; the documented range is checked later by
// engine::ValidateStudySpec.
template <typename T>
Status ReadInt(const Json& obj, std::string_view key, std::string_view path, T* out) {
  static_assert(std::is_integral_v<T> && std::is_signed_v<T>);
  if (!obj.Contains(key)) return OkStatus();
  HEVSIZE_ASSIGN_OR_RETURN(const int64_t v, GetInteger(obj, key, path));
  if (v < static_cast<int64_t>(std::numeric_limits<T>::min()) ||
      v > static_cast<int64_t>(std::numeric_limits<T>::max())) {
    return InvalidArgumentError(JsonFieldPath(path, key) + ": " + std::to_string(v) +
                                " is outside the range of an int");
  }
  *out = static_cast<T>(v);
  return OkStatus();
}

Status ReadSeed(const Json& obj, std::string_view key, std::string_view path, std::uint64_t* out) {
  if (!obj.Contains(key)) return OkStatus();
  HEVSIZE_ASSIGN_OR_RETURN(const double x, GetNumber(obj, key, path));
  const std::string field = JsonFieldPath(path, key);
  if (x != std::trunc(x)) {
    return InvalidArgumentError(field + ": expected an integer, got " + Json(x).Dump());
  }
  if (!(x >= 0 && x <= static_cast<double>(engine::kMaxStudySeed))) {
    return InvalidArgumentError(field + ": " + Json(x).Dump() +
                                " is outside [0, 2^53] (seeds must be exact in JSON)");
  }
  *out = static_cast<std::uint64_t>(x);
  return OkStatus();
}

// A string member that must be one of the names in `names`; *out = its value.
template <typename E, size_t N>
Status ReadEnum(const Json& obj, std::string_view key, std::string_view path,
                const std::array<std::pair<const char*, E>, N>& names, E* out) {
  if (!obj.Contains(key)) return OkStatus();
  HEVSIZE_ASSIGN_OR_RETURN(const std::string s, GetString(obj, key, path));
  std::string allowed;
  for (const auto& [name, value] : names) {
    if (s == name) {
      *out = value;
      return OkStatus();
    }
    if (!allowed.empty()) allowed += ", ";
    allowed += '"';
    allowed += name;
    allowed += '"';
  }
  return InvalidArgumentError(JsonFieldPath(path, key) + ": unknown value " + Json(s).Dump() +
                              " (allowed: " + allowed + ")");
}

constexpr std::array<std::pair<const char*, engine::StudyOptimizer>, 4> kOptimizerNames = {{
    {"slsqp", engine::StudyOptimizer::kSlsqp},
    {"cobyla", engine::StudyOptimizer::kCobyla},
    {"bobyqa", engine::StudyOptimizer::kBobyqa},
    {"none", engine::StudyOptimizer::kNone},
}};
constexpr std::array<std::pair<const char*, bool>, 2> kDifferencesNames = {{
    {"central", true},
    {"forward", false},
}};
constexpr std::array<std::pair<const char*, engine::DpBoundaryMethod>, 2> kBoundaryNames = {{
    {"level-set", engine::DpBoundaryMethod::kLevelSet},
    {"naive", engine::DpBoundaryMethod::kNaive},
}};

// A number member; JSON cannot hold NaN or infinities, so a non-finite value
// (only in an invalid spec) is written as null, which FromJson rejects.
Json Number(double x) { return std::isfinite(x) ? Json(x) : Json(); }

// The design variables' names, the keys of "variables".
const std::array<std::string_view, engine::kNumDesignVariables>& VariableNames() {
  static const std::array<std::string_view, engine::kNumDesignVariables> names = [] {
    std::array<std::string_view, engine::kNumDesignVariables> n{};
    for (int i = 0; i < engine::kNumDesignVariables; ++i) n[i] = engine::DesignVariableInfos()[i].name;
    return n;
  }();
  return names;
}

}  // namespace

Json LegacySpecToJson(const engine::StudySpec& s) {
  Json out = Json::Object();
  out["name"] = s.name;

  Json cycles = Json::Array();
  for (const engine::StudyCycleSpec& c : s.cycles) {
    Json e = Json::Object();
    e["cycle"] = c.cycle;
    e["weight"] = Number(c.weight);
    cycles.push_back(std::move(e));
  }
  out["cycles"] = std::move(cycles);

  Json variables = Json::Object();
  const auto& infos = engine::DesignVariableInfos();
  for (int i = 0; i < engine::kNumDesignVariables; ++i) {
    const engine::StudyVariable& v = s.variables[i];
    Json e = Json::Object();
    e["free"] = v.free;
    e["lower"] = Number(v.lower);
    e["upper"] = Number(v.upper);
    e["value"] = Number(v.value);
    variables[infos[i].name] = std::move(e);
  }
  out["variables"] = std::move(variables);

  Json constraints = Json::Object();
  constraints["doh_max"] = Number(s.doh_max);
  constraints["top_speed_min_mph"] = Number(s.top_speed_min_mph);
  constraints["accel_0_50mph_max_s"] = Number(s.accel_time_max_s);
  constraints["grade_6mph_min_percent"] = Number(s.grade_min_percent);
  out["constraints"] = std::move(constraints);

  Json doe = Json::Object();
  doe["size"] = s.doe_size;
  doe["seed"] = s.seed;  // Exact up to 2^53, the validated range.
  doe["lhs_iterations"] = s.lhs.iterations;
  doe["phi_p"] = s.lhs.phi_p;
  out["doe"] = std::move(doe);

  Json opt = Json::Object();
  opt["method"] = engine::StudyOptimizerName(s.optimizer);
  opt["max_iterations"] = s.max_iterations;
  opt["max_evaluations"] = s.max_evaluations;
  opt["xtol"] = Number(s.xtol);
  opt["ftol"] = Number(s.ftol);
  opt["fd_step"] = Number(s.fd_step);
  opt["differences"] = DifferencesName(s.central_differences);
  opt["penalty"] = Number(s.penalty);
  out["optimizer"] = std::move(opt);

  Json dp = Json::Object();
  dp["soc_step"] = Number(s.dp.soc_step);
  dp["torque_controls"] = s.dp.torque_controls;
  dp["shift_penalty_g"] = Number(s.dp.shift_penalty_g);
  dp["threads"] = s.dp.threads;
  dp["boundary"] = engine::DpBoundaryMethodName(s.dp.boundary);
  out["dp"] = std::move(dp);
  return out;
}

StatusOr<engine::StudySpec> LegacySpecFromJson(const Json& json) {
  engine::StudySpec s;
  HEVSIZE_RETURN_IF_ERROR(CheckKnownKeys(
      json, {"name", "cycles", "variables", "constraints", "doe", "optimizer", "dp"}, kRoot));
  HEVSIZE_RETURN_IF_ERROR(ReadString(json, "name", kRoot, &s.name));

  if (json.Contains("cycles")) {
    HEVSIZE_ASSIGN_OR_RETURN(const Json* cycles, GetArray(json, "cycles", kRoot));
    const std::string path = JsonFieldPath(kRoot, "cycles");
    s.cycles.clear();
    for (size_t i = 0; i < cycles->size(); ++i) {
      const Json& e = (*cycles)[i];
      const std::string epath = JsonElementPath(path, i);
      HEVSIZE_RETURN_IF_ERROR(CheckKnownKeys(e, {"cycle", "weight"}, epath));
      engine::StudyCycleSpec c;
      HEVSIZE_RETURN_IF_ERROR(ReadString(e, "cycle", epath, &c.cycle));
      HEVSIZE_RETURN_IF_ERROR(ReadNumber(e, "weight", epath, &c.weight));
      s.cycles.push_back(std::move(c));
    }
  }

  if (json.Contains("variables")) {
    HEVSIZE_ASSIGN_OR_RETURN(const Json* vars, GetObject(json, "variables", kRoot));
    const std::string path = JsonFieldPath(kRoot, "variables");
    HEVSIZE_RETURN_IF_ERROR(CheckKnownKeys(*vars, VariableNames(), path));
    const auto& infos = engine::DesignVariableInfos();
    for (int i = 0; i < engine::kNumDesignVariables; ++i) {
      if (!vars->Contains(infos[i].name)) continue;
      HEVSIZE_ASSIGN_OR_RETURN(const Json* v, GetObject(*vars, infos[i].name, path));
      const std::string vpath = JsonFieldPath(path, infos[i].name);
      HEVSIZE_RETURN_IF_ERROR(CheckKnownKeys(*v, {"free", "lower", "upper", "value"}, vpath));
      engine::StudyVariable& sv = s.variables[i];
      HEVSIZE_RETURN_IF_ERROR(ReadBool(*v, "free", vpath, &sv.free));
      HEVSIZE_RETURN_IF_ERROR(ReadNumber(*v, "lower", vpath, &sv.lower));
      HEVSIZE_RETURN_IF_ERROR(ReadNumber(*v, "upper", vpath, &sv.upper));
      HEVSIZE_RETURN_IF_ERROR(ReadNumber(*v, "value", vpath, &sv.value));
    }
  }

  if (json.Contains("constraints")) {
    HEVSIZE_ASSIGN_OR_RETURN(const Json* c, GetObject(json, "constraints", kRoot));
    const std::string path = JsonFieldPath(kRoot, "constraints");
    HEVSIZE_RETURN_IF_ERROR(CheckKnownKeys(
        *c, {"doh_max", "top_speed_min_mph", "accel_0_50mph_max_s", "grade_6mph_min_percent"},
        path));
    HEVSIZE_RETURN_IF_ERROR(ReadNumber(*c, "doh_max", path, &s.doh_max));
    HEVSIZE_RETURN_IF_ERROR(ReadNumber(*c, "top_speed_min_mph", path, &s.top_speed_min_mph));
    HEVSIZE_RETURN_IF_ERROR(ReadNumber(*c, "accel_0_50mph_max_s", path, &s.accel_time_max_s));
    HEVSIZE_RETURN_IF_ERROR(
        ReadNumber(*c, "grade_6mph_min_percent", path, &s.grade_min_percent));
  }

  if (json.Contains("doe")) {
    HEVSIZE_ASSIGN_OR_RETURN(const Json* d, GetObject(json, "doe", kRoot));
    const std::string path = JsonFieldPath(kRoot, "doe");
    HEVSIZE_RETURN_IF_ERROR(CheckKnownKeys(*d, {"size", "seed", "lhs_iterations", "phi_p"}, path));
    HEVSIZE_RETURN_IF_ERROR(ReadInt(*d, "size", path, &s.doe_size));
    HEVSIZE_RETURN_IF_ERROR(ReadSeed(*d, "seed", path, &s.seed));
    HEVSIZE_RETURN_IF_ERROR(ReadInt(*d, "lhs_iterations", path, &s.lhs.iterations));
    HEVSIZE_RETURN_IF_ERROR(ReadInt(*d, "phi_p", path, &s.lhs.phi_p));
  }

  if (json.Contains("optimizer")) {
    HEVSIZE_ASSIGN_OR_RETURN(const Json* o, GetObject(json, "optimizer", kRoot));
    const std::string path = JsonFieldPath(kRoot, "optimizer");
    HEVSIZE_RETURN_IF_ERROR(CheckKnownKeys(*o,
                                           {"method", "max_iterations", "max_evaluations", "xtol",
                                            "ftol", "fd_step", "differences", "penalty"},
                                           path));
    HEVSIZE_RETURN_IF_ERROR(ReadEnum(*o, "method", path, kOptimizerNames, &s.optimizer));
    HEVSIZE_RETURN_IF_ERROR(ReadInt(*o, "max_iterations", path, &s.max_iterations));
    HEVSIZE_RETURN_IF_ERROR(ReadInt(*o, "max_evaluations", path, &s.max_evaluations));
    HEVSIZE_RETURN_IF_ERROR(ReadNumber(*o, "xtol", path, &s.xtol));
    HEVSIZE_RETURN_IF_ERROR(ReadNumber(*o, "ftol", path, &s.ftol));
    HEVSIZE_RETURN_IF_ERROR(ReadNumber(*o, "fd_step", path, &s.fd_step));
    HEVSIZE_RETURN_IF_ERROR(
        ReadEnum(*o, "differences", path, kDifferencesNames, &s.central_differences));
    HEVSIZE_RETURN_IF_ERROR(ReadNumber(*o, "penalty", path, &s.penalty));
  }

  if (json.Contains("dp")) {
    HEVSIZE_ASSIGN_OR_RETURN(const Json* d, GetObject(json, "dp", kRoot));
    const std::string path = JsonFieldPath(kRoot, "dp");
    HEVSIZE_RETURN_IF_ERROR(CheckKnownKeys(
        *d, {"soc_step", "torque_controls", "shift_penalty_g", "threads", "boundary"}, path));
    HEVSIZE_RETURN_IF_ERROR(ReadNumber(*d, "soc_step", path, &s.dp.soc_step));
    HEVSIZE_RETURN_IF_ERROR(ReadInt(*d, "torque_controls", path, &s.dp.torque_controls));
    HEVSIZE_RETURN_IF_ERROR(ReadNumber(*d, "shift_penalty_g", path, &s.dp.shift_penalty_g));
    HEVSIZE_RETURN_IF_ERROR(ReadInt(*d, "threads", path, &s.dp.threads));
    HEVSIZE_RETURN_IF_ERROR(ReadEnum(*d, "boundary", path, kBoundaryNames, &s.dp.boundary));
  }

  HEVSIZE_RETURN_IF_ERROR(engine::ValidateStudySpec(s));
  return s;
}

StatusOr<engine::StudySpec> ParseLegacySpecJson(std::string_view text, std::string_view source) {
  HEVSIZE_ASSIGN_OR_RETURN(const Json json, ParseJson(text, source));
  return LegacySpecFromJson(json);
}

}  // namespace hevsize::server
