// Copyright 2026 The hevsize Authors.
#include "engine/powertrain/design_variables.h"

#include <charconv>
#include <cmath>
#include <cstring>

#include "engine/common/format.h"

namespace hevsize::engine {

std::array<double, kNumDesignVariables> DesignVariables::ToArray() const {
  return {mot_tor, mot_spd, motorp, vdscale, sscale, bat_num, bat_ah, i0};
}

DesignVariables DesignVariables::FromArray(const std::array<double, kNumDesignVariables>& v) {
  return DesignVariables{v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7]};
}

const std::array<DesignVariableInfo, kNumDesignVariables>& DesignVariableInfos() {
  static const std::array<DesignVariableInfo, kNumDesignVariables> kInfos = {{
      {"mot_tor", "motor torque scale (Mt = mot_tor * 600 N*m)", 0.3, 2.0, 1.0},
      {"mot_spd", "motor speed scale (Ms = mot_spd * 2400 rpm)", 0.9, 2.0, 1.0},
      {"motorp", "motor power scale (Mp = motorp * 94 kW)", 0.5, 1.5, 1.0},
      {"vdscale", "engine displacement scale (Vd = vdscale * 7.0 L)", 0.7, 1.5, 1.0},
      {"sscale", "engine stroke scale (S = sscale * 0.125 m)", 0.9, 1.2, 1.0},
      {"bat_num", "battery module-count scale (n = bat_num * 25)", 0.5, 3.0, 1.0},
      {"bat_ah", "battery capacity scale (C = bat_ah * 60 Ah)", 0.5, 3.0, 1.0},
      {"i0", "final-drive ratio", 2.0, 8.0, 4.769},
  }};
  return kInfos;
}

int DesignVariableIndex(std::string_view name) {
  const auto& infos = DesignVariableInfos();
  for (int i = 0; i < kNumDesignVariables; ++i) {
    if (name == infos[i].name) return i;
  }
  return -1;
}

std::string DesignVariableNames(std::string_view separator) {
  std::string out;
  for (const DesignVariableInfo& info : DesignVariableInfos()) {
    if (!out.empty()) out += separator;
    out += info.name;
  }
  return out;
}

DesignVariables PaperOptimumDesign() {
  DesignVariables d;
  d.bat_ah = 0.5;
  d.bat_num = 1.26;
  d.i0 = 3.3;
  d.mot_tor = 1.63;
  d.motorp = 0.883;
  d.vdscale = 1.05;
  return d;
}

Status ValidateDesign(const DesignVariables& d) {
  const auto values = d.ToArray();
  const auto& infos = DesignVariableInfos();
  for (int i = 0; i < kNumDesignVariables; ++i) {
    const double v = values[i];
    if (!std::isfinite(v)) {
      return InvalidArgumentError(std::string(infos[i].name) + " = " + ShortestDouble(v) +
                                  " is not a finite number");
    }
    if (v < infos[i].lower || v > infos[i].upper) {
      return InvalidArgumentError(std::string(infos[i].name) + " = " + ShortestDouble(v) +
                                  " is outside its bounds [" + ShortestDouble(infos[i].lower) + ", " +
                                  ShortestDouble(infos[i].upper) + "]");
    }
  }
  return OkStatus();
}

namespace {
std::string_view Trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}
}  // namespace

StatusOr<DesignVariables> ParseDesignArgument(std::string_view text) {
  if (text == "baseline") return BaselineDesign();
  if (text == "paper-optimum") return PaperOptimumDesign();
  return ParseDesignOverrides(text);
}

StatusOr<DesignVariables> ParseDesignOverrides(std::string_view text, const DesignVariables& base) {
  auto values = base.ToArray();
  std::array<bool, kNumDesignVariables> seen{};
  std::string_view rest = text;
  const std::string known = DesignVariableNames();
  while (!Trim(rest).empty()) {
    const size_t comma = rest.find(',');
    const std::string_view token = Trim(rest.substr(0, comma));
    rest = comma == std::string_view::npos ? std::string_view() : rest.substr(comma + 1);
    const size_t eq = token.find('=');
    if (token.empty() || eq == std::string_view::npos) {
      return InvalidArgumentError("design: '" + std::string(token) + "' is not of the form key=value");
    }
    const std::string_view key = Trim(token.substr(0, eq));
    const std::string_view val = Trim(token.substr(eq + 1));
    const int index = DesignVariableIndex(key);
    if (index < 0) {
      return InvalidArgumentError("design: unknown variable '" + std::string(key) + "' (known: " + known + ")");
    }
    if (seen[index]) {
      return InvalidArgumentError("design: variable '" + std::string(key) + "' is given twice");
    }
    seen[index] = true;
    double parsed = 0;
    const auto r = std::from_chars(val.data(), val.data() + val.size(), parsed);
    if (val.empty() || r.ec != std::errc() || r.ptr != val.data() + val.size()) {
      return InvalidArgumentError("design: value '" + std::string(val) + "' of '" + std::string(key) +
                                  "' is not a number");
    }
    values[index] = parsed;
  }
  const DesignVariables d = DesignVariables::FromArray(values);
  const Status s = ValidateDesign(d);
  if (!s.ok()) return InvalidArgumentError("design: " + s.message());
  return d;
}

std::string FormatDesign(const DesignVariables& d) {
  const auto values = d.ToArray();
  std::string out;
  for (int i = 0; i < kNumDesignVariables; ++i) {
    if (i > 0) out += ',';
    out += DesignVariableInfos()[i].name;
    out += '=';
    out += ShortestDouble(values[i]);
  }
  return out;
}

DesignBits BitsOf(const DesignVariables& d) {
  DesignBits k;
  const auto v = d.ToArray();
  for (int i = 0; i < kNumDesignVariables; ++i) {
    const double x = v[i] == 0 ? 0.0 : v[i];  // -0 -> 0
    std::memcpy(&k[i], &x, sizeof(double));
  }
  return k;
}

}  // namespace hevsize::engine
