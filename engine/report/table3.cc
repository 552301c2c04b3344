// Copyright 2026 The hevsize Authors.
#include "engine/report/table3.h"

#include <cmath>
#include <cstdio>
#include <functional>

#include "engine/common/format.h"
#include "engine/powertrain/powertrain.h"

namespace hevsize::report {

using engine::ConstraintCheck;
using engine::DesignSummary;

const char* ObjectiveLabel(engine::StudyObjective o) { return o == engine::StudyObjective::kTco ? "TCO" : "fuel"; }
const char* ObjectiveUnit(engine::StudyObjective o) { return o == engine::StudyObjective::kTco ? "$" : "L/100 km"; }

namespace {

// What Table3Lines knows of one column's design.
struct Column {
  const DesignSummary* s = nullptr;
  std::optional<engine::ComponentFigures> figures;
  std::optional<double> vehicle_mass_kg;
  const engine::EvaluationRecord* record = nullptr;  // of the same design, if any
};

Column MakeColumn(const DesignSummary& s, const engine::ModelParameters& params, const engine::StudyResult& r) {
  Column c;
  c.s = &s;
  if (!s.available) return c;
  if (auto pt = engine::Powertrain::Create(params, s.design); pt.ok()) {
    c.figures = pt->Figures();
    c.vehicle_mass_kg = pt->vehicle_mass_kg();
  }
  for (const engine::EvaluationRecord& e : r.evaluations) {
    if (e.design.ToArray() == s.design.ToArray()) {
      c.record = &e;
      break;
    }
  }
  return c;
}

// The marker of a column without a value.
std::string MissingMarker(const DesignSummary& s) { return s.available ? kMarkerInfeasible : kMarkerUnavailable; }

std::string BoundMarker(const engine::StudyVariable& v, double x) {
  if (!v.free) return "";
  const double tol = kBoundTolerance * (v.upper - v.lower);
  if (std::fabs(x - v.lower) <= tol) return "lower bound";
  if (std::fabs(v.upper - x) <= tol) return "upper bound";
  return "";
}

std::string ConstraintMarker(const Column& c, size_t index) {
  if (!c.s->available || index >= c.s->checks.size()) return "";
  if (!c.s->checks[index].ok) return "violated";
  if (c.record != nullptr && index < c.record->constraints.size()) {
    const double scaled = c.record->constraints[index];
    if (scaled > -kActiveTolerance && scaled <= 0) return "active";
  }
  return "";
}

std::string Sense(ConstraintCheck::Sense s) { return s == ConstraintCheck::Sense::kUpper ? "<= " : ">= "; }

}  // namespace

std::vector<Table3Line> Table3Lines(const engine::StudySpec& spec, const engine::ModelParameters& params,
                                    const engine::StudyResult& r) {
  const Column base = MakeColumn(r.baseline, params, r), opt = MakeColumn(r.optimum, params, r);
  std::vector<Table3Line> lines;
  // A row whose value is `get` of a column, when the column has it.
  auto add = [&](std::string group, std::string name, std::string label, std::string unit, int decimals,
                 const std::function<std::optional<double>(const Column&)>& get) {
    Table3Line l;
    l.group = std::move(group);
    l.name = std::move(name);
    l.label = std::move(label);
    l.unit = std::move(unit);
    l.decimals = decimals;
    l.baseline = get(base);
    l.optimum = get(opt);
    if (!l.baseline) l.baseline_marker = MissingMarker(r.baseline);
    if (!l.optimum) l.optimum_marker = MissingMarker(r.optimum);
    lines.push_back(std::move(l));
    return &lines.back();
  };
  using F = engine::ComponentFigures;
  auto figure = [](double F::*field, double factor = 1.0) {
    return [field, factor](const Column& c) -> std::optional<double> {
      if (!c.figures) return std::nullopt;
      return (*c.figures).*field * factor;
    };
  };

  // The design variables in physical units, canonical order.
  struct Physical {
    const char* name;
    const char* quantity;
    const char* unit;
    int decimals;
    double F::*field;
    double factor;
  };
  static const Physical kPhysical[engine::kNumDesignVariables] = {
      {"motor_max_torque_nm", "motor max torque", "N m", 0, &F::motor_max_torque_nm, 1.0},
      {"motor_max_speed_rpm", "motor max speed", "rpm", 0, &F::motor_max_speed_rpm, 1.0},
      {"motor_max_power_kw", "motor max power", "kW", 1, &F::motor_max_power_kw, 1.0},
      {"engine_displacement_l", "engine displacement", "L", 2, &F::engine_displacement_l, 1.0},
      {"engine_stroke_mm", "engine stroke", "mm", 1, &F::engine_stroke_m, 1000.0},
      {"battery_modules", "battery modules", "-", 2, &F::battery_modules, 1.0},
      {"pack_capacity_ah", "pack capacity", "Ah", 1, &F::pack_capacity_ah, 1.0},
      {"final_drive_ratio", "final drive ratio", "-", 3, &F::final_drive_ratio, 1.0},
  };
  const auto b = r.baseline.design.ToArray(), o = r.optimum.design.ToArray();
  for (int i = 0; i < engine::kNumDesignVariables; ++i) {
    const Physical& p = kPhysical[i];
    const char* var = engine::DesignVariableInfos()[i].name;
    Table3Line* l = add("variable", p.name, std::string(p.quantity).append(" (").append(var).append(")"), p.unit, p.decimals,
                        figure(p.field, p.factor));
    const engine::StudyVariable& sv = spec.variables[static_cast<size_t>(i)];
    l->bound = "fixed";
    if (sv.free) l->bound = std::string("[").append(ShortestDouble(sv.lower)).append(", ").append(ShortestDouble(sv.upper)).append("]");
    if (r.baseline.available) {
      l->baseline_scale = b[i];
      if (l->baseline_marker.empty()) l->baseline_marker = BoundMarker(sv, b[i]);
    }
    if (r.optimum.available) {
      l->optimum_scale = o[i];
      if (l->optimum_marker.empty()) l->optimum_marker = BoundMarker(sv, o[i]);
    }
  }

  add("component", "engine_max_power_kw", "engine rated power", "kW", 1, figure(&F::engine_max_power_kw));
  add("component", "motor_peak_power_kw", "motor peak power min(Mp, Mt Ms)", "kW", 1,
      figure(&F::motor_peak_power_kw));
  add("component", "pack_energy_kwh", "pack energy", "kWh", 2, figure(&F::pack_energy_kwh));
  add("component", "pack_nominal_voltage_v", "pack nominal voltage", "V", 1, figure(&F::pack_nominal_voltage_v));
  add("component", "vehicle_mass_kg", "vehicle mass", "kg", 0,
      [](const Column& c) { return c.vehicle_mass_kg; });

  for (size_t k = 0; k < r.baseline.checks.size(); ++k) {
    const ConstraintCheck& cb = r.baseline.checks[k];
    auto value = [k](const Column& c) -> std::optional<double> {
      if (!c.s->available || k >= c.s->checks.size()) return std::nullopt;
      return c.s->checks[k].value;
    };
    Table3Line* l = add("performance", cb.name, cb.name, cb.unit, cb.name == "doh" ? 4 : 2, value);
    l->bound = Sense(cb.sense) + ShortestDouble(cb.bound);
    if (l->baseline) l->baseline_marker = ConstraintMarker(base, k);
    if (l->optimum) l->optimum_marker = ConstraintMarker(opt, k);
  }

  auto when_feasible = [](double DesignSummary::*field) {
    return [field](const Column& c) -> std::optional<double> {
      if (!c.s->available || !c.s->feasible) return std::nullopt;
      return c.s->*field;
    };
  };
  add("fuel", "fuel_g", "fuel", "g", 1, when_feasible(&DesignSummary::fuel_g));
  add("fuel", "l_per_100km", "fuel", "L/100 km", 3, when_feasible(&DesignSummary::objective));
  add("cost", "retail_usd", "retail cost", "$", 0, [](const Column& c) -> std::optional<double> {
    if (!c.s->available) return std::nullopt;
    return c.s->cost.retail_usd;
  });
  add("cost", "fuel_cost_usd", "lifetime fuel cost", "$", 0, when_feasible(&DesignSummary::fuel_cost_usd));
  add("cost", "tco_usd", "TCO", "$", 0, when_feasible(&DesignSummary::tco_usd));
  return lines;
}

namespace {

std::string Percent(double base, double opt) {
  if (base == 0 || !std::isfinite(base) || !std::isfinite(opt)) return "";
  const double p = 100 * (opt - base) / std::fabs(base);
  std::string out = p >= 0 ? "+" : "";
  out.append(FixedDouble(p, 2)).append(" %");
  return out;
}

std::string Grouped(double v) {
  const std::string digits = FixedDouble(std::fabs(v), 0);
  std::string s = v < 0 && digits != "0" ? "-" : "";
  for (size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) s.push_back(' ');
    s.push_back(digits[i]);
  }
  return s;
}

}  // namespace

std::string ChangeText(const ObjectiveFigures& baseline, const ObjectiveFigures& optimum) {
  auto figure = [](const ObjectiveFigures& f, bool tco) {
    if (!f.feasible) return std::string(kMarkerInfeasible);
    return tco ? Grouped(f.tco_usd) : FixedDouble(f.l_per_100km, 3);
  };
  auto change = [](const ObjectiveFigures& b, const ObjectiveFigures& o, bool tco) {
    if (!b.feasible || !o.feasible) return std::string();
    const std::string p = tco ? Percent(b.tco_usd, o.tco_usd) : Percent(b.l_per_100km, o.l_per_100km);
    return p.empty() ? p : " (" + p + ")";
  };
  std::string out = "fuel " + figure(baseline, false) + " -> " + figure(optimum, false) + " L/100 km" +
                    change(baseline, optimum, false);
  const bool tco_known = (!baseline.feasible || baseline.tco_usd > 0) && (!optimum.feasible || optimum.tco_usd > 0) &&
                         (baseline.feasible || optimum.feasible);
  if (tco_known) {
    out += ", TCO " + figure(baseline, true) + " -> " + figure(optimum, true) + " $" + change(baseline, optimum, true);
  }
  return out;
}

std::string Table3Value(const Table3Line& line, double v) {
  if (!std::isfinite(v)) return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
  return line.unit == "$" ? Grouped(v) : FixedDouble(v, line.decimals);
}

std::string Table3Text(const std::vector<Table3Line>& lines, const std::string& title,
                       const std::vector<std::string>& notes) {
  std::string o = title + "\n";
  char buf[512];
  auto cell = [](const Table3Line& l, const std::optional<double>& v, const std::string& marker) {
    std::string s = v ? Table3Value(l, *v) : "";
    if (!marker.empty()) s.append(s.empty() ? "[" : " [").append(marker).append("]");
    return s;
  };
  std::snprintf(buf, sizeof(buf), "  %-36s %-9s %22s %22s %10s  %-12s %s\n", "", "unit", "baseline", "optimum",
                "change", "bound", "scale");
  o += buf;
  std::string group;
  for (const Table3Line& l : lines) {
    if (l.group != group) {
      group = l.group;
      o += " " + group + "\n";
    }
    const std::string change = l.baseline && l.optimum ? Percent(*l.baseline, *l.optimum) : "";
    std::string scale;
    if (l.baseline_scale || l.optimum_scale) {
      scale = (l.baseline_scale ? ShortestDouble(*l.baseline_scale) : "-") + " -> " +
              (l.optimum_scale ? ShortestDouble(*l.optimum_scale) : "-");
    }
    std::snprintf(buf, sizeof(buf), "  %-36s %-9s %22s %22s %10s  %-12s %s\n", l.label.c_str(), l.unit.c_str(),
                  cell(l, l.baseline, l.baseline_marker).c_str(), cell(l, l.optimum, l.optimum_marker).c_str(),
                  change.c_str(), l.bound.c_str(), scale.c_str());
    std::string row = buf;
    while (row.size() > 1 && row[row.size() - 2] == ' ') row.erase(row.size() - 2, 1);
    o += row;
  }
  for (const std::string& n : notes) o += "  " + n + "\n";
  return o;
}

std::string InfeasibleNote(bool available, bool feasible, const std::string& violations,
                           const std::string& dp_message) {
  if (!available) return kMarkerUnavailable;
  if (feasible) return "";
  std::string note = kMarkerInfeasible;
  const std::string& why = !violations.empty() ? violations : dp_message;
  if (!why.empty()) note.append(": ").append(why);
  return note;
}

std::string FormatObjective(engine::StudyObjective o, double v) {
  if (o == engine::StudyObjective::kTco) return Grouped(v) + " $";
  return FixedDouble(v, 3) + " L/100 km";
}

std::string StudyTable3(const engine::StudySpec& spec, const engine::ModelParameters& params,
                        const engine::StudyResult& r) {
  auto figures = [](const engine::DesignSummary& s) {
    return ObjectiveFigures{s.available && s.feasible, s.objective, s.tco_usd};
  };
  std::vector<std::string> notes;
  for (const auto& [name, s] : {std::pair{"baseline", &r.baseline}, std::pair{"optimum", &r.optimum}}) {
    const std::string note = InfeasibleNote(s->available, s->feasible, s->violations, s->dp.message);
    if (!note.empty()) notes.push_back(std::string(name) + " " + note);
  }
  return Table3Text(Table3Lines(spec, params, r),
                    std::string("Baseline vs optimum (the paper's Table 3); objective ") + ObjectiveLabel(r.objective) +
                        " [" + ObjectiveUnit(r.objective) + "]\n  " + ChangeText(figures(r.baseline), figures(r.optimum)),
                    notes);
}

}  // namespace hevsize::report
