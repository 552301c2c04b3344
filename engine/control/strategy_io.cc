// Copyright 2026 The hevsize Authors.
#include "engine/control/strategy_io.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "engine/common/check.h"
#include "engine/common/format.h"
#include "engine/control/rule_controller.h"

namespace hevsize::engine {
namespace {

constexpr std::string_view kFormat = "hevsize-control-strategy";
constexpr int kVersion = 1;
constexpr int kMaxCells = 100000;
constexpr int kMaxGear = 30;

// One numeric scalar of the strategy under its dotted path.
struct Field {
  std::string key;
  double* d = nullptr;
  int* i = nullptr;
  bool* b = nullptr;
  bool rules_only = false;
};

void AddAxis(std::vector<Field>* f, const std::string& key, RuleAxis* a) {
  f->push_back({key + ".start", &a->start, nullptr, nullptr, true});
  f->push_back({key + ".step", &a->step, nullptr, nullptr, true});
  f->push_back({key + ".cells", nullptr, &a->cells, nullptr, true});
}

// The numeric scalars of `s` in file order (pointers into `s`).
std::vector<Field> Fields(ControlStrategy* s) {
  std::vector<Field> f;
  for (const DesignVariableInfo& info : DesignVariableInfos()) {
    DesignVariables* d = &s->design;
    double* p = nullptr;
    const std::string name = info.name;
    if (name == "mot_tor") p = &d->mot_tor;
    if (name == "mot_spd") p = &d->mot_spd;
    if (name == "motorp") p = &d->motorp;
    if (name == "vdscale") p = &d->vdscale;
    if (name == "sscale") p = &d->sscale;
    if (name == "bat_num") p = &d->bat_num;
    if (name == "bat_ah") p = &d->bat_ah;
    if (name == "i0") p = &d->i0;
    HEVSIZE_CHECK(p != nullptr) << name;
    f.push_back({"design." + name, p});
  }
  EcmsOptions& e = s->ecms;
  f.push_back({"ecms.s0", &e.s0});
  f.push_back({"ecms.k_p", &e.k_p});
  f.push_back({"ecms.soc_tolerance", &e.soc_tolerance});
  f.push_back({"ecms.max_tuning_iterations", nullptr, &e.max_tuning_iterations});
  f.push_back({"ecms.start_from_dp_costate", nullptr, nullptr, &e.start_from_dp_costate});
  f.push_back({"torque_controls", nullptr, &e.torque_controls});
  f.push_back({"shift_penalty_g", &e.shift_penalty_g});
  RuleMaps& r = s->rules;
  f.push_back({"rules.soc_ref", &r.soc_ref, nullptr, nullptr, true});
  f.push_back({"rules.soc_gain", &r.soc_gain, nullptr, nullptr, true});
  f.push_back({"rules.shift.hysteresis_kmh", &r.shift.hysteresis_kmh, nullptr, nullptr, true});
  AddAxis(&f, "rules.shift.speed_kmh", &r.shift.speed_kmh);
  AddAxis(&f, "rules.shift.wheel_torque_nm", &r.shift.wheel_torque_nm);
  AddAxis(&f, "rules.split.input_power_kw", &r.split.input_power_kw);
  AddAxis(&f, "rules.split.soc", &r.split.soc);
  return f;
}

bool IsRules(const ControlStrategy& s) { return s.controller == StrategyController::kRules; }

std::string Value(const Field& f) {
  if (f.d) return ShortestDouble(*f.d);
  if (f.i) return std::to_string(*f.i);
  return *f.b ? "true" : "false";
}

using Where = std::function<std::string(const std::string& field)>;

Status Bad(const Where& where, const std::string& field, const std::string& value, const std::string& bound) {
  return InvalidArgumentError((where ? where(field) : std::string()) + field + " = " + value + " " + bound);
}

Status CheckAxis(const RuleAxis& a, const std::string& key, const Where& where) {
  if (!std::isfinite(a.start)) return Bad(where, key + ".start", ShortestDouble(a.start), "must be finite");
  if (!(a.step > 0 && std::isfinite(a.step))) {
    return Bad(where, key + ".step", ShortestDouble(a.step), "must be finite and > 0");
  }
  if (a.cells < 1 || a.cells > kMaxCells) {
    return Bad(where, key + ".cells", std::to_string(a.cells), "must be in [1, 100000]");
  }
  return OkStatus();
}

template <typename T>
Status CheckSize(const std::vector<T>& v, const RuleAxis& rows, const RuleAxis& cols, const std::string& key,
                 const Where& where) {
  const size_t want = static_cast<size_t>(rows.cells) * static_cast<size_t>(cols.cells);
  if (v.size() == want) return OkStatus();
  return InvalidArgumentError((where ? where(key) : std::string()) + key + " has " + std::to_string(v.size()) +
                              " values, expected " + std::to_string(want) + " (" + std::to_string(rows.cells) +
                              " x " + std::to_string(cols.cells) + ")");
}

}  // namespace

const char* StrategyControllerName(StrategyController c) {
  return c == StrategyController::kRules ? "rules" : "ecms";
}

Status ValidateControlStrategy(const ControlStrategy& s, const Where& where) {
  if (s.controller != StrategyController::kEcms && s.controller != StrategyController::kRules) {
    return Bad(where, "controller", std::to_string(static_cast<int>(s.controller)), "is not one of ecms, rules");
  }
  if (Status d = ValidateDesign(s.design); !d.ok()) {
    // ValidateDesign names the variable first ("bat_ah = 4 is outside ...").
    const std::string m = d.message();
    const std::string name = m.substr(0, m.find(' '));
    return InvalidArgumentError((where ? where("design." + name) : std::string()) + "design." + m);
  }
  if (s.tune_cycles.empty()) {
    return InvalidArgumentError((where ? where("tune_cycles") : std::string()) +
                                "tune_cycles is empty: name the cycles the strategy was tuned on");
  }
  for (size_t i = 0; i < s.tune_cycles.size(); ++i) {
    if (s.tune_cycles[i].empty()) {
      return InvalidArgumentError((where ? where("tune_cycles") : std::string()) + "tune_cycles[" +
                                  std::to_string(i) + "] is empty");
    }
  }
  if (Status e = ValidateEcmsOptions(s.ecms, ""); !e.ok()) {
    // ValidateEcmsOptions names the field first ("k_p = -1 violates ...").
    const std::string m = e.message();
    const std::string name = m.substr(0, m.find(' '));
    const std::string key = name == "torque_controls" || name == "shift_penalty_g" ? name : "ecms." + name;
    return InvalidArgumentError((where ? where(key) : std::string()) + (key == name ? "" : "ecms.") + m);
  }
  if (!IsRules(s)) return OkStatus();
  const RuleMaps& r = s.rules;
  if (!(r.soc_ref > 0 && r.soc_ref < 1)) return Bad(where, "rules.soc_ref", ShortestDouble(r.soc_ref), "must be in (0, 1)");
  if (!(r.soc_gain >= 0 && r.soc_gain <= 1000)) {
    return Bad(where, "rules.soc_gain", ShortestDouble(r.soc_gain), "must be in [0, 1000]");
  }
  if (!(r.shift.hysteresis_kmh >= 0 && r.shift.hysteresis_kmh <= 50)) {
    return Bad(where, "rules.shift.hysteresis_kmh", ShortestDouble(r.shift.hysteresis_kmh), "must be in [0, 50]");
  }
  HEVSIZE_RETURN_IF_ERROR(CheckAxis(r.shift.speed_kmh, "rules.shift.speed_kmh", where));
  HEVSIZE_RETURN_IF_ERROR(CheckAxis(r.shift.wheel_torque_nm, "rules.shift.wheel_torque_nm", where));
  HEVSIZE_RETURN_IF_ERROR(CheckAxis(r.split.input_power_kw, "rules.split.input_power_kw", where));
  HEVSIZE_RETURN_IF_ERROR(CheckAxis(r.split.soc, "rules.split.soc", where));
  HEVSIZE_RETURN_IF_ERROR(CheckSize(r.shift.gear, r.shift.speed_kmh, r.shift.wheel_torque_nm, "rules.shift.gear", where));
  HEVSIZE_RETURN_IF_ERROR(
      CheckSize(r.shift.samples, r.shift.speed_kmh, r.shift.wheel_torque_nm, "rules.shift.samples", where));
  HEVSIZE_RETURN_IF_ERROR(
      CheckSize(r.split.motor_share, r.split.input_power_kw, r.split.soc, "rules.split.motor_share", where));
  HEVSIZE_RETURN_IF_ERROR(CheckSize(r.split.samples, r.split.input_power_kw, r.split.soc, "rules.split.samples", where));
  for (size_t i = 0; i < r.shift.gear.size(); ++i) {
    const std::string k = "rules.shift.gear[" + std::to_string(i) + "]";
    if (r.shift.gear[i] < 1 || r.shift.gear[i] > kMaxGear) {
      return Bad(where, k, std::to_string(r.shift.gear[i]), "must be in [1, 30]");
    }
    if (r.shift.samples[i] < 0) return Bad(where, k, std::to_string(r.shift.samples[i]), "samples must be >= 0");
  }
  for (size_t i = 0; i < r.split.motor_share.size(); ++i) {
    const std::string k = "rules.split.motor_share[" + std::to_string(i) + "]";
    const double u = r.split.motor_share[i];
    if (!(std::isfinite(u) && u >= -10 && u <= 10)) return Bad(where, k, ShortestDouble(u), "must be in [-10, 10]");
    if (r.split.samples[i] < 0) return Bad(where, k, std::to_string(r.split.samples[i]), "samples must be >= 0");
  }
  return OkStatus();
}

// ---------------------------------------------------------------------------
// JSON
// ---------------------------------------------------------------------------

namespace {

// The member at dotted `key` of `j` (objects created on the way).
Json& At(Json& j, std::string_view key) {
  const size_t dot = key.find('.');
  if (dot == std::string_view::npos) return j[key];
  Json& child = j[key.substr(0, dot)];
  if (child.is_null()) child = Json::Object();
  return At(child, key.substr(dot + 1));
}

// The member at dotted `key`, or null when a part is absent.
const Json* Find(const Json& j, std::string_view key) {
  if (!j.is_object()) return nullptr;
  const size_t dot = key.find('.');
  const std::string_view head = key.substr(0, dot);
  for (const auto& [k, v] : j.items()) {
    if (k != head) continue;
    return dot == std::string_view::npos ? &v : Find(v, key.substr(dot + 1));
  }
  return nullptr;
}

Json Strings(const std::vector<std::string>& v) {
  Json a = Json::Array();
  for (const std::string& s : v) a.push_back(s);
  return a;
}

template <typename T>
Json Numbers(const std::vector<T>& v) {
  Json a = Json::Array();
  for (T x : v) a.push_back(x);
  return a;
}

Status ReadStrings(const Json& j, std::string_view key, std::string_view source, std::vector<std::string>* out) {
  const Json* a = Find(j, key);
  if (a == nullptr || !a->is_array()) {
    return InvalidArgumentError(std::string(source) + ": " + std::string(key) + ": expected an array of names");
  }
  for (const Json& x : a->array()) {
    if (!x.is_string()) return InvalidArgumentError(std::string(source) + ": " + std::string(key) + ": expected strings");
    out->push_back(x.string());
  }
  return OkStatus();
}

template <typename T>
Status ReadNumbers(const Json& j, std::string_view key, std::string_view source, std::vector<T>* out) {
  const Json* a = Find(j, key);
  const std::string where = std::string(source) + ": " + std::string(key);
  if (a == nullptr || !a->is_array()) return InvalidArgumentError(where + ": expected an array of numbers");
  for (size_t i = 0; i < a->size(); ++i) {
    const Json& x = (*a)[i];
    if (!x.is_number()) return InvalidArgumentError(where + "[" + std::to_string(i) + "]: expected a number");
    if constexpr (std::is_same_v<T, int>) {
      const double v = x.number();
      if (v != std::floor(v) || std::fabs(v) > 1e9) {
        return InvalidArgumentError(where + "[" + std::to_string(i) + "]: expected an integer, got " + ShortestDouble(v));
      }
      out->push_back(static_cast<int>(v));
    } else {
      out->push_back(x.number());
    }
  }
  return OkStatus();
}

// Sets field `f` from the JSON value `v` (a number, or a bool for bool fields).
Status SetField(const Field& f, const Json& v, const std::string& where) {
  if (f.b) {
    if (!v.is_bool()) return InvalidArgumentError(where + f.key + ": expected true or false");
    *f.b = v.boolean();
    return OkStatus();
  }
  if (!v.is_number()) return InvalidArgumentError(where + f.key + ": expected a number");
  if (f.d) {
    *f.d = v.number();
  } else {
    const double x = v.number();
    if (x != std::floor(x) || std::fabs(x) > 1e9) {
      return InvalidArgumentError(where + f.key + ": expected an integer, got " + ShortestDouble(x));
    }
    *f.i = static_cast<int>(x);
  }
  return OkStatus();
}

}  // namespace

Json ControlStrategyToJson(const ControlStrategy& s) {
  ControlStrategy copy = s;
  Json j = Json::Object();
  j["format"] = kFormat;
  j["version"] = kVersion;
  j["controller"] = StrategyControllerName(s.controller);
  j["tune_cycles"] = Strings(s.tune_cycles);
  for (const Field& f : Fields(&copy)) {
    if (f.rules_only && !IsRules(s)) continue;
    if (f.d) At(j, f.key) = *f.d;
    if (f.i) At(j, f.key) = *f.i;
    if (f.b) At(j, f.key) = *f.b;
  }
  if (IsRules(s)) {
    At(j, "rules.sources") = Strings(s.rules.sources);
    At(j, "rules.shift.gear") = Numbers(s.rules.shift.gear);
    At(j, "rules.shift.samples") = Numbers(s.rules.shift.samples);
    At(j, "rules.split.motor_share") = Numbers(s.rules.split.motor_share);
    At(j, "rules.split.samples") = Numbers(s.rules.split.samples);
  }
  return j;
}

StatusOr<ControlStrategy> ControlStrategyFromJson(const Json& j, std::string_view source) {
  const std::string where = std::string(source) + ": ";
  if (!j.is_object()) return InvalidArgumentError(where + "expected a JSON object");
  const Json* format = Find(j, "format");
  if (format == nullptr || !format->is_string() || format->string() != kFormat) {
    return InvalidArgumentError(where + "format: expected \"hevsize-control-strategy\"");
  }
  const Json* version = Find(j, "version");
  if (version == nullptr || !version->is_number() || version->number() != kVersion) {
    return InvalidArgumentError(where + "version: expected 1 (the only version)");
  }
  ControlStrategy s;
  const Json* controller = Find(j, "controller");
  if (controller == nullptr || !controller->is_string() ||
      (controller->string() != "ecms" && controller->string() != "rules")) {
    return InvalidArgumentError(where + "controller: expected \"ecms\" or \"rules\"");
  }
  s.controller = controller->string() == "rules" ? StrategyController::kRules : StrategyController::kEcms;
  HEVSIZE_RETURN_IF_ERROR(ReadStrings(j, "tune_cycles", source, &s.tune_cycles));
  for (const Field& f : Fields(&s)) {
    if (f.rules_only && !IsRules(s)) continue;
    const Json* v = Find(j, f.key);
    if (v == nullptr) return InvalidArgumentError(where + f.key + ": missing");
    HEVSIZE_RETURN_IF_ERROR(SetField(f, *v, where));
  }
  if (IsRules(s)) {
    HEVSIZE_RETURN_IF_ERROR(ReadStrings(j, "rules.sources", source, &s.rules.sources));
    HEVSIZE_RETURN_IF_ERROR(ReadNumbers(j, "rules.shift.gear", source, &s.rules.shift.gear));
    HEVSIZE_RETURN_IF_ERROR(ReadNumbers(j, "rules.shift.samples", source, &s.rules.shift.samples));
    HEVSIZE_RETURN_IF_ERROR(ReadNumbers(j, "rules.split.motor_share", source, &s.rules.split.motor_share));
    HEVSIZE_RETURN_IF_ERROR(ReadNumbers(j, "rules.split.samples", source, &s.rules.split.samples));
  }
  HEVSIZE_RETURN_IF_ERROR(ValidateControlStrategy(s, [&](const std::string&) { return where; }));
  return s;
}

// ---------------------------------------------------------------------------
// CSV tables
// ---------------------------------------------------------------------------

namespace {

StatusOr<std::vector<std::string>> ReadLines(const std::string& path) {
  std::ifstream in(path);
  if (!in) return InvalidArgumentError(path + ": cannot read (is it a strategy directory written by --export-strategy?)");
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
  }
  return lines;
}

std::vector<std::string> SplitComma(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream ss(line);
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

StatusOr<double> ParseDouble(const std::string& text, const std::string& where) {
  double v = 0;
  const char* end = text.data() + text.size();
  const auto [p, ec] = std::from_chars(text.data(), end, v);
  if (text.empty() || ec != std::errc() || p != end || !std::isfinite(v)) {
    return InvalidArgumentError(where + "'" + text + "' is not a finite number");
  }
  return v;
}

StatusOr<int> ParseInt(const std::string& text, const std::string& where) {
  int v = 0;
  const char* end = text.data() + text.size();
  const auto [p, ec] = std::from_chars(text.data(), end, v);
  if (text.empty() || ec != std::errc() || p != end) return InvalidArgumentError(where + "'" + text + "' is not an integer");
  return v;
}

// A map table: header `header`, one row per cell of rows x cols, each cell
// once. `set` stores the row's value columns (after the two indexes and the
// two centres).
Status ReadMapTable(const std::string& path, const std::string& header, const RuleAxis& rows, const RuleAxis& cols,
                    const std::function<Status(size_t cell, const std::vector<std::string>& row,
                                               const std::string& where)>& set) {
  HEVSIZE_ASSIGN_OR_RETURN(std::vector<std::string> lines, ReadLines(path));
  if (lines.empty() || lines[0] != header) {
    return InvalidArgumentError(path + ":1: expected the header '" + header + "'");
  }
  const size_t cells = static_cast<size_t>(rows.cells) * static_cast<size_t>(cols.cells);
  std::vector<bool> seen(cells, false);
  const std::vector<std::string> names = SplitComma(header);
  size_t rows_read = 0;
  for (size_t n = 1; n < lines.size(); ++n) {
    if (lines[n].empty()) continue;
    const std::string at = path + ":" + std::to_string(n + 1) + ": ";
    const std::vector<std::string> row = SplitComma(lines[n]);
    if (row.size() != names.size()) {
      return InvalidArgumentError(at + "expected " + std::to_string(names.size()) + " columns (" + header + "), got " +
                                  std::to_string(row.size()));
    }
    HEVSIZE_ASSIGN_OR_RETURN(int r, ParseInt(row[0], at + names[0] + ": "));
    HEVSIZE_ASSIGN_OR_RETURN(int c, ParseInt(row[1], at + names[1] + ": "));
    if (r < 0 || r >= rows.cells) {
      return InvalidArgumentError(at + names[0] + " = " + row[0] + " must be in [0, " + std::to_string(rows.cells - 1) +
                                  "] (scalars.csv's cells)");
    }
    if (c < 0 || c >= cols.cells) {
      return InvalidArgumentError(at + names[1] + " = " + row[1] + " must be in [0, " + std::to_string(cols.cells - 1) +
                                  "] (scalars.csv's cells)");
    }
    const size_t cell = static_cast<size_t>(r) * cols.cells + c;
    if (seen[cell]) return InvalidArgumentError(at + "cell (" + row[0] + ", " + row[1] + ") appears twice");
    seen[cell] = true;
    HEVSIZE_ASSIGN_OR_RETURN(double x, ParseDouble(row[2], at + names[2] + ": "));
    HEVSIZE_ASSIGN_OR_RETURN(double y, ParseDouble(row[3], at + names[3] + ": "));
    const double cx = rows.Center(r), cy = cols.Center(c);
    if (std::fabs(x - cx) > 1e-9 * std::max(1.0, std::fabs(cx))) {
      return InvalidArgumentError(at + names[2] + " = " + row[2] + " is not the cell's centre " + ShortestDouble(cx));
    }
    if (std::fabs(y - cy) > 1e-9 * std::max(1.0, std::fabs(cy))) {
      return InvalidArgumentError(at + names[3] + " = " + row[3] + " is not the cell's centre " + ShortestDouble(cy));
    }
    HEVSIZE_RETURN_IF_ERROR(set(cell, row, at));
    ++rows_read;
  }
  if (rows_read != cells) {
    return InvalidArgumentError(path + ": " + std::to_string(rows_read) + " cells, expected " + std::to_string(cells) +
                                " (" + std::to_string(rows.cells) + " x " + std::to_string(cols.cells) + ")");
  }
  return OkStatus();
}

constexpr const char* kShiftHeader = "speed_cell,torque_cell,speed_kmh,wheel_torque_nm,gear,samples";
constexpr const char* kSplitHeader = "power_cell,soc_cell,input_power_kw,soc,motor_share,samples";

}  // namespace

Status WriteControlStrategy(const ControlStrategy& s, const std::string& dir) {
  HEVSIZE_RETURN_IF_ERROR(ValidateControlStrategy(s));
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (!std::filesystem::is_directory(dir)) return InvalidArgumentError(dir + ": not a directory and cannot be created");
  auto write = [&](const std::string& name, const std::string& text) -> Status {
    const std::string path = dir + "/" + name;
    std::ofstream out(path);
    out << text;
    if (!out) return InvalidArgumentError(path + ": write failed");
    return OkStatus();
  };
  HEVSIZE_RETURN_IF_ERROR(write("strategy.json", ControlStrategyToJson(s).Pretty() + "\n"));
  ControlStrategy copy = s;
  std::string scalars = "key,value\ncontroller," + std::string(StrategyControllerName(s.controller)) + "\n";
  for (const std::string& c : s.tune_cycles) scalars += "tune_cycles," + c + "\n";
  for (const Field& f : Fields(&copy)) {
    if (f.rules_only && !IsRules(s)) continue;
    scalars += f.key + "," + Value(f) + "\n";
  }
  if (IsRules(s)) {
    for (const std::string& c : s.rules.sources) scalars += "rules.sources," + c + "\n";
  }
  HEVSIZE_RETURN_IF_ERROR(write("scalars.csv", scalars));
  if (!IsRules(s)) return OkStatus();
  const ShiftMap& sh = s.rules.shift;
  std::string shift = std::string(kShiftHeader) + "\n";
  for (int r = 0; r < sh.speed_kmh.cells; ++r) {
    for (int c = 0; c < sh.wheel_torque_nm.cells; ++c) {
      const size_t i = static_cast<size_t>(r) * sh.wheel_torque_nm.cells + c;
      shift += std::to_string(r) + "," + std::to_string(c) + "," + ShortestDouble(sh.speed_kmh.Center(r)) + "," +
               ShortestDouble(sh.wheel_torque_nm.Center(c)) + "," + std::to_string(sh.gear[i]) + "," +
               std::to_string(sh.samples[i]) + "\n";
    }
  }
  HEVSIZE_RETURN_IF_ERROR(write("shift_map.csv", shift));
  const SplitMap& sp = s.rules.split;
  std::string split = std::string(kSplitHeader) + "\n";
  for (int r = 0; r < sp.input_power_kw.cells; ++r) {
    for (int c = 0; c < sp.soc.cells; ++c) {
      const size_t i = static_cast<size_t>(r) * sp.soc.cells + c;
      split += std::to_string(r) + "," + std::to_string(c) + "," + ShortestDouble(sp.input_power_kw.Center(r)) + "," +
               ShortestDouble(sp.soc.Center(c)) + "," + ShortestDouble(sp.motor_share[i]) + "," +
               std::to_string(sp.samples[i]) + "\n";
    }
  }
  return write("split_map.csv", split);
}

StatusOr<ControlStrategy> ReadControlStrategy(const std::string& dir) {
  const std::string path = dir + "/scalars.csv";
  HEVSIZE_ASSIGN_OR_RETURN(std::vector<std::string> lines, ReadLines(path));
  if (lines.empty() || lines[0] != "key,value") return InvalidArgumentError(path + ":1: expected the header 'key,value'");
  std::map<std::string, size_t> line_of;  // key -> 1-based line
  std::map<std::string, std::string> value_of;
  ControlStrategy s;
  for (size_t n = 1; n < lines.size(); ++n) {
    if (lines[n].empty()) continue;
    const std::string at = path + ":" + std::to_string(n + 1) + ": ";
    const size_t comma = lines[n].find(',');
    if (comma == std::string::npos) return InvalidArgumentError(at + "expected key,value");
    const std::string key = lines[n].substr(0, comma), value = lines[n].substr(comma + 1);
    if (key == "tune_cycles" || key == "rules.sources") {
      (key == "tune_cycles" ? s.tune_cycles : s.rules.sources).push_back(value);
      line_of.emplace(key, n + 1);
      continue;
    }
    if (!line_of.emplace(key, n + 1).second) {
      return InvalidArgumentError(at + key + " appears twice (first on line " + std::to_string(line_of[key]) + ")");
    }
    value_of[key] = value;
  }
  auto where = [&](const std::string& field) {
    const std::string base = field.substr(0, field.find('['));
    auto it = line_of.find(base);
    return it == line_of.end() ? path + ": " : path + ":" + std::to_string(it->second) + ": ";
  };
  if (value_of.count("controller") == 0) return InvalidArgumentError(path + ": controller: missing (ecms or rules)");
  const std::string& controller = value_of["controller"];
  if (controller != "ecms" && controller != "rules") {
    return InvalidArgumentError(where("controller") + "controller = '" + controller + "' is not one of ecms, rules");
  }
  s.controller = controller == "rules" ? StrategyController::kRules : StrategyController::kEcms;
  std::map<std::string, bool> known = {{"controller", true}};
  for (const Field& f : Fields(&s)) {
    if (f.rules_only && !IsRules(s)) continue;
    known[f.key] = true;
    auto it = value_of.find(f.key);
    if (it == value_of.end()) return InvalidArgumentError(path + ": " + f.key + ": missing");
    const std::string at = where(f.key) + f.key + ": ";
    if (f.b) {
      if (it->second != "true" && it->second != "false") {
        return InvalidArgumentError(at + "'" + it->second + "' is not true or false");
      }
      *f.b = it->second == "true";
    } else if (f.d) {
      HEVSIZE_ASSIGN_OR_RETURN(*f.d, ParseDouble(it->second, at));
    } else {
      HEVSIZE_ASSIGN_OR_RETURN(*f.i, ParseInt(it->second, at));
    }
  }
  for (const auto& [key, line] : line_of) {
    if (key == "tune_cycles" || (key == "rules.sources" && IsRules(s)) || known.count(key)) continue;
    return InvalidArgumentError(path + ":" + std::to_string(line) + ": " + key + ": unknown key");
  }
  if (IsRules(s)) {
    // The axes first (the map tables are read on them).
    RuleMaps& r = s.rules;
    HEVSIZE_RETURN_IF_ERROR(CheckAxis(r.shift.speed_kmh, "rules.shift.speed_kmh", where));
    HEVSIZE_RETURN_IF_ERROR(CheckAxis(r.shift.wheel_torque_nm, "rules.shift.wheel_torque_nm", where));
    HEVSIZE_RETURN_IF_ERROR(CheckAxis(r.split.input_power_kw, "rules.split.input_power_kw", where));
    HEVSIZE_RETURN_IF_ERROR(CheckAxis(r.split.soc, "rules.split.soc", where));
    const size_t shift_cells = static_cast<size_t>(r.shift.speed_kmh.cells) * r.shift.wheel_torque_nm.cells;
    r.shift.gear.assign(shift_cells, 0);
    r.shift.samples.assign(shift_cells, 0);
    HEVSIZE_RETURN_IF_ERROR(ReadMapTable(
        dir + "/shift_map.csv", kShiftHeader, r.shift.speed_kmh, r.shift.wheel_torque_nm,
        [&](size_t cell, const std::vector<std::string>& row, const std::string& at) -> Status {
          HEVSIZE_ASSIGN_OR_RETURN(r.shift.gear[cell], ParseInt(row[4], at + "gear: "));
          HEVSIZE_ASSIGN_OR_RETURN(r.shift.samples[cell], ParseInt(row[5], at + "samples: "));
          if (r.shift.gear[cell] < 1 || r.shift.gear[cell] > kMaxGear) {
            return InvalidArgumentError(at + "gear = " + row[4] + " must be in [1, 30]");
          }
          if (r.shift.samples[cell] < 0) return InvalidArgumentError(at + "samples = " + row[5] + " must be >= 0");
          return OkStatus();
        }));
    const size_t split_cells = static_cast<size_t>(r.split.input_power_kw.cells) * r.split.soc.cells;
    r.split.motor_share.assign(split_cells, 0.0);
    r.split.samples.assign(split_cells, 0);
    HEVSIZE_RETURN_IF_ERROR(ReadMapTable(
        dir + "/split_map.csv", kSplitHeader, r.split.input_power_kw, r.split.soc,
        [&](size_t cell, const std::vector<std::string>& row, const std::string& at) -> Status {
          HEVSIZE_ASSIGN_OR_RETURN(r.split.motor_share[cell], ParseDouble(row[4], at + "motor_share: "));
          HEVSIZE_ASSIGN_OR_RETURN(r.split.samples[cell], ParseInt(row[5], at + "samples: "));
          const double u = r.split.motor_share[cell];
          if (!(u >= -10 && u <= 10)) return InvalidArgumentError(at + "motor_share = " + row[4] + " must be in [-10, 10]");
          if (r.split.samples[cell] < 0) return InvalidArgumentError(at + "samples = " + row[5] + " must be >= 0");
          return OkStatus();
        }));
  }
  HEVSIZE_RETURN_IF_ERROR(ValidateControlStrategy(s, where));
  return s;
}

StatusOr<ControlStrategy> ReadControlStrategyJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) return InvalidArgumentError(path + ": cannot read");
  std::ostringstream text;
  text << in.rdbuf();
  HEVSIZE_ASSIGN_OR_RETURN(Json j, ParseJson(text.str(), path));
  return ControlStrategyFromJson(j, path);
}

ControlResult RunControlStrategy(const Powertrain& pt, const DriveCycle& trace, const ControlStrategy& s) {
  if (s.controller == StrategyController::kRules) return RunRules(pt, trace, s.rules, s.ecms.torque_controls);
  return RunEcms(pt, trace, s.ecms, s.ecms.s0);
}

}  // namespace hevsize::engine
