// Copyright 2026 The hevsize Authors.
//
// The study figures of figures.h: history, scatter, parallel coordinates,
// slice, iterations, the fuel-cost front and Table 3, and the pieces the
// figures share (figure_parts.h). The response-surface figures are in
// surface_figures.cc.
#include "figures/figures.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>

#include "api/convert.h"
#include "engine/common/check.h"
#include "engine/common/format.h"
#include "engine/powertrain/design_variables.h"
#include "engine/report/table3.h"
#include "figures/figure_parts.h"
#include "figures/svg.h"

namespace hevsize::figures {

namespace v1 = hevsize::v1;

using internal::Attr;
using internal::BestDesign;
using internal::kInfeasibleStyle;
using internal::Marker;
using internal::PlotFrame;
using internal::RangeOf;
using internal::UnknownVariable;
using internal::VariableIndex;
using internal::VariableLabel;
using internal::VariableRange;
using internal::VariableValue;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr const char* kFeasibleColor = "#1f77b4";
constexpr const char* kBestColor = "#ff7f0e";

Status RangeError(const std::string& field, double v, double lo, double hi) {
  return InvalidArgumentError("FigureOptions." + field + " = " + ShortestDouble(v) + " is outside [" +
                              ShortestDouble(lo) + ", " + ShortestDouble(hi) + "]");
}

// Each point's fuel [L/100 km], NaN when infeasible.
std::vector<double> FuelValues(const std::vector<v1::StudyPoint>& points) {
  std::vector<double> v(points.size(), kNaN);
  for (size_t k = 0; k < points.size(); ++k) {
    if (points[k].feasible()) v[k] = points[k].l_per_100km();
  }
  return v;
}

// What a study's objective axis shows: the points' values of the objective
// the study minimizes (NaN when infeasible) and the axis label.
struct ObjectiveAxis {
  std::vector<double> values;
  std::string label;   // "objective: TCO [$]"
  std::string unit;    // "$"
};

// The objective of each point: its fuel (a fuel study), or its TCO [$] from
// its design and fuel under the spec's model and cost (api::SetMassAndCost,
// as the study computes it) in a TCO study. A spec whose model or cost does
// not convert falls back to the fuel, labelled as such.
ObjectiveAxis ObjectiveValues(const StudyView& view) {
  const engine::StudyObjective objective = api::ObjectiveFromProto(view.spec.objective());
  ObjectiveAxis a;
  a.values = FuelValues(view.evaluations);
  auto label = [&a](engine::StudyObjective o) {
    a.unit = report::ObjectiveUnit(o);
    a.label = std::string("objective: ") + report::ObjectiveLabel(o) + " [" + a.unit + "]";
  };
  label(engine::StudyObjective::kFuel);
  if (objective != engine::StudyObjective::kTco) return a;
  auto model = api::ModelFromProto(view.spec.model(), "spec.model");
  auto cost = api::CostFromProto(view.spec.cost(), "spec.cost");
  if (!model.ok() || !cost.ok()) return a;
  for (size_t k = 0; k < a.values.size(); ++k) {
    if (std::isnan(a.values[k])) continue;
    auto design = api::DesignFromProto(view.evaluations[k].design(), "design");
    if (!design.ok()) {
      a.values[k] = kNaN;
      continue;
    }
    v1::DesignEvaluation e;
    api::SetMassAndCost(*model, *cost, *design, true, a.values[k], view.evaluations[k].battery_life_km(), &e);
    a.values[k] = e.tco_usd();
  }
  label(engine::StudyObjective::kTco);
  return a;
}

// min/max of the finite values (kInf/-kInf when none).
void ValueRange(const std::vector<double>& values, double* lo, double* hi) {
  *lo = kInf;
  *hi = -kInf;
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    *lo = std::min(*lo, v);
    *hi = std::max(*hi, v);
  }
}

// min/max of the feasible fuel over all points (kInf/-kInf when none).
void ObjectiveRange(const std::vector<v1::StudyPoint>& points, double* lo, double* hi) {
  ValueRange(FuelValues(points), lo, hi);
}

// The objective axis' domain: the range of `values` padded by `pad` of its
// width, [0, 1] padded when none is finite. Returns whether one is.
bool ObjectiveDomain(const std::vector<double>& values, double pad, double* lo, double* hi) {
  ValueRange(values, lo, hi);
  const bool any = *lo <= *hi;
  if (!any) {
    *lo = 0;
    *hi = 1;
  }
  PadDomain(lo, hi, pad);
  return any;
}

std::string ShownCaption(int shown, int total) {
  return std::to_string(shown) + " of " + std::to_string(total) + " shown";
}

// A colour bar at the right of the frame for objective values [lo, hi].
void ColorBar(SvgWriter* svg, const Frame& f, double lo, double hi, const std::string& label) {
  svg->OpenGroup("colorbar");
  const int steps = 16;
  const double x = f.right() + 12, w = 10;
  for (int k = 0; k < steps; ++k) {
    const double h = f.height / steps;
    // Top is high (yellow), bottom low (dark).
    const double t = 1.0 - (k + 0.5) / steps;
    svg->Rect(x, f.top + k * h, w, h + 0.5, "fill=\"" + ColorMap(t) + "\"");
  }
  double step = 0;
  NiceTicks(lo, hi, 4, &step);
  svg->Text(x + w + 3, f.top + 8, TickLabel(hi, step / 10), "start", 9);
  svg->Text(x + w + 3, f.bottom(), TickLabel(lo, step / 10), "start", 9);
  svg->Text(x + 5, f.top - 6, label, "middle", 9);
  svg->CloseGroup();
}

double ColorT(double v, double lo, double hi) { return hi > lo ? (v - lo) / (hi - lo) : 0.5; }

// The shown points against their objective: feasible dots (series
// "feasible") at (px(k), y(objective)), infeasible rings (series
// "infeasible") at (px(k), top_y). Returns the number drawn.
int DrawObjectivePoints(SvgWriter* svg, const std::vector<v1::StudyPoint>& pts, const std::vector<double>& values,
                        const std::vector<int>& shown,
                        const std::function<double(int)>& px, const LinearScale& y, double top_y) {
  int drawn = 0;
  // The style is the group's (inherited), so that a point costs ~60 bytes.
  for (const bool feasible : {true, false}) {
    svg->OpenGroup("series", feasible ? std::string(" data-series=\"feasible\" fill=\"") + kFeasibleColor +
                                            "\" fill-opacity=\"0.7\""
                                      : std::string(" data-series=\"infeasible\" ") + kInfeasibleStyle);
    for (int k : shown) {
      if (pts[k].feasible() != feasible) continue;
      const std::string index = " data-index=\"" + std::to_string(k) + "\"";
      if (feasible) {
        svg->Circle(px(k), y(values[k]), 2.6, "", "pt", index);
      } else {
        svg->Circle(px(k), top_y, 2.6, "", "pt infeasible", index);
      }
      ++drawn;
    }
    svg->CloseGroup();
  }
  return drawn;
}

}  // namespace

namespace internal {

// The plot frame of a figure with the usual margins; `right_axis` leaves
// room for a second axis or a colour bar.
Frame PlotFrame(const FigureOptions& o, bool right_axis, double left) {
  Frame f;
  f.left = left;
  f.top = 40;
  f.width = o.width_px - left - (right_axis ? 74 : 20);
  f.height = o.height_px - f.top - 48;
  return f;
}

// A variable's index in canonical order, or -1.
int VariableIndex(const std::string& name) { return engine::DesignVariableIndex(name); }

// INVALID_ARGUMENT: the `role` argument ("x variable") names no design variable.
Status UnknownVariable(const char* role, const std::string& name) {
  return InvalidArgumentError(std::string(role) + " '" + name + "' is not a design variable (" +
                              engine::DesignVariableNames() + ")");
}

double VariableValue(const v1::DesignVariables& d, int index) { return api::DesignValue(d, index); }

// The spec's variables as the study reads them (api::VariablesFromProto); a
// spec that does not convert (a damaged row) draws over the model bounds.
VariableRange RangeOf(const v1::StudySpec& spec, int index) {
  const auto variables = api::VariablesFromProto(spec.variables(), "spec.variables");
  const engine::StudyVariable v =
      variables.ok() ? (*variables)[index] : engine::StudySpec::DefaultVariables()[index];
  if (!v.free) return {v.value, v.value, true};
  return {v.lower, v.upper, false};
}

std::string Attr(const char* name, const std::string& value) {
  return std::string(" ") + name + "=\"" + XmlEscape(value) + "\"";
}

// The optimum (or, without one, the best feasible evaluation) of a view.
bool BestDesign(const StudyView& view, v1::DesignVariables* out) {
  if (view.has_optimum && view.optimum.has_design()) {
    *out = view.optimum.design();
    return true;
  }
  double best = kInf;
  bool found = false;
  for (const v1::StudyPoint& p : view.evaluations) {
    if (p.feasible() && p.l_per_100km() < best) {
      best = p.l_per_100km();
      *out = p.design();
      found = true;
    }
  }
  return found;
}

void Marker(SvgWriter* svg, double x, double y, const char* kind) {
  if (std::string_view(kind) == "optimum") {
    svg->Circle(x, y, 7, R"(fill="none" stroke="#000000" stroke-width="2")", "marker optimum");
    svg->Circle(x, y, 2, R"(fill="#000000")", "marker-dot");
  } else {
    svg->Rect(x - 4.5, y - 4.5, 9, 9, R"(fill="none" stroke="#555555" stroke-width="1.5")", "marker baseline");
  }
}

std::string VariableLabel(int index) {
  const engine::DesignVariableInfo& info = engine::DesignVariableInfos()[index];
  return std::string(info.name) + (index == 7 ? " [-] (final drive)" : " [-] (scale)");
}

}  // namespace internal

Status ValidateFigureOptions(const FigureOptions& o) {
  if (!(o.width_px >= 160 && o.width_px <= 4000)) return RangeError("width_px", o.width_px, 160, 4000);
  if (!(o.height_px >= 120 && o.height_px <= 4000)) return RangeError("height_px", o.height_px, 120, 4000);
  if (o.max_points < 10 || o.max_points > 1000000) return RangeError("max_points", o.max_points, 10, 1e6);
  if (o.grid < 5 || o.grid > 400) return RangeError("grid", o.grid, 5, 400);
  if (o.contour_levels < 2 || o.contour_levels > 50) return RangeError("contour_levels", o.contour_levels, 2, 50);
  return OkStatus();
}

// ---------------------------------------------------------------------------

std::string HistoryFigure(const StudyView& view, const FigureOptions& o) {
  HEVSIZE_CHECK(ValidateFigureOptions(o).ok());
  const std::vector<v1::StudyPoint>& pts = view.evaluations;
  const int n = static_cast<int>(pts.size());
  SvgWriter svg(o.width_px, o.height_px, "history", "Objective by evaluation");
  const Frame f = PlotFrame(o, false);
  const ObjectiveAxis axis = ObjectiveValues(view);
  const std::vector<double>& v = axis.values;
  double lo, hi;
  const bool any = ObjectiveDomain(v, 0.06, &lo, &hi);
  const LinearScale x(0, std::max(1, n - 1), f.left, f.right());
  const LinearScale y(lo, hi, f.bottom(), f.top);
  svg.Axes(f, x, y, "evaluation [-]", axis.label);
  const std::vector<int> shown = SamplePoints(pts, o.max_points);
  int drawn = 0;
  drawn += DrawObjectivePoints(&svg, pts, v, shown, [&](int k) { return x(k); }, y, f.top + 5);
  // The best so far as a step line over every point (not only the shown),
  // as the study counts it (StudyProgress.best_objective): over the
  // searched designs, so not the baseline, which is the reference.
  svg.OpenGroup("series", " data-series=\"best\"");
  std::string d;
  double best = kInf;
  for (int k = 0; k < n; ++k) {
    if (pts[k].phase() == v1::STUDY_PHASE_BASELINE) continue;
    if (!pts[k].feasible() || !(v[k] < best)) continue;
    if (best < kInf) {
      d += 'H';
      d += Num(x(k));
      d += 'V';
      d += Num(y(v[k]));
    } else {
      PathTo(&d, 'M', x(k), y(v[k]));
    }
    best = v[k];
  }
  if (!d.empty()) {
    d += 'H';
    d += Num(x(std::max(1, n - 1)));
    svg.Path(d, std::string("fill=\"none\" stroke=\"") + kBestColor + "\" stroke-width=\"2\"", "line");
  }
  svg.CloseGroup();
  if (!any) svg.Message(f, n == 0 ? "no evaluation yet" : "no feasible evaluation yet");
  svg.Legend(f, {{std::string("fill=\"") + kFeasibleColor + "\"", "feasible", false},
                 {kInfeasibleStyle, "infeasible (top edge)", false},
                 {std::string("stroke=\"") + kBestColor + "\" stroke-width=\"2\"", "best so far", true}});
  if (static_cast<int>(shown.size()) < n) svg.Caption(ShownCaption(static_cast<int>(shown.size()), n));
  svg.SetCounts(drawn, n);
  return svg.Finish();
}

StatusOr<std::string> ScatterFigure(const StudyView& view, const std::string& x_var, const std::string& y_var,
                                    const FigureOptions& o) {
  HEVSIZE_RETURN_IF_ERROR(ValidateFigureOptions(o));
  const int xi = VariableIndex(x_var), yi = VariableIndex(y_var);
  if (xi < 0) return UnknownVariable("x variable", x_var);
  if (yi < 0) return UnknownVariable("y variable", y_var);
  const std::vector<v1::StudyPoint>& pts = view.evaluations;
  const int n = static_cast<int>(pts.size());
  SvgWriter svg(o.width_px, o.height_px, "scatter", "Designs evaluated: " + x_var + " x " + y_var);
  svg.RootAttribute("data-x", x_var);
  svg.RootAttribute("data-y", y_var);
  const Frame f = PlotFrame(o, true);
  VariableRange rx = RangeOf(view.spec, xi), ry = RangeOf(view.spec, yi);
  PadDomain(&rx.lower, &rx.upper, 0.04);
  PadDomain(&ry.lower, &ry.upper, 0.04);
  const LinearScale x(rx.lower, rx.upper, f.left, f.right());
  const LinearScale y(ry.lower, ry.upper, f.bottom(), f.top);
  svg.Axes(f, x, y, VariableLabel(xi), VariableLabel(yi));
  double lo, hi;
  ObjectiveRange(pts, &lo, &hi);
  const std::vector<int> shown = SamplePoints(pts, o.max_points);
  int drawn = 0;
  for (const char* series : {"doe", "optimizer"}) {
    const bool optimizer = std::string_view(series) == "optimizer";
    svg.OpenGroup("series", std::string(" data-series=\"") + series + "\"");
    // Infeasible first, so that the feasible dots are on top; the common
    // style on an inner group.
    for (int pass = 0; pass < 2; ++pass) {
      svg.OpenGroup("", std::string(" ") + (pass == 0 ? kInfeasibleStyle : R"(stroke="#333333" stroke-width="0.3")"));
      for (int k : shown) {
        const v1::StudyPoint& p = pts[k];
        if ((p.phase() == v1::STUDY_PHASE_OPTIMIZER) != optimizer) continue;
        if (p.feasible() != (pass == 1)) continue;
        const double px = x(VariableValue(p.design(), xi)), py = y(VariableValue(p.design(), yi));
        const std::string idx = " data-index=\"" + std::to_string(k) + "\"";
        if (p.feasible()) {
          svg.Circle(px, py, 3, "fill=\"" + ColorMap(ColorT(p.l_per_100km(), lo, hi)) + "\"", "pt", idx);
        } else {
          svg.Circle(px, py, 3, "", "pt infeasible", idx);
        }
        ++drawn;
      }
      svg.CloseGroup();
    }
    svg.CloseGroup();
  }
  if (view.has_baseline && view.baseline.has_design()) {
    Marker(&svg, x(VariableValue(view.baseline.design(), xi)), y(VariableValue(view.baseline.design(), yi)), "baseline");
  }
  v1::DesignVariables best;
  if (BestDesign(view, &best)) Marker(&svg, x(VariableValue(best, xi)), y(VariableValue(best, yi)), "optimum");
  if (lo <= hi) ColorBar(&svg, f, lo, hi, "L/100 km");
  if (n == 0) svg.Message(f, "no evaluation yet");
  svg.Legend(f, {{"fill=\"" + ColorMap(0.3) + "\"", "feasible (by fuel)", false},
                 {kInfeasibleStyle, "infeasible", false}});
  if (static_cast<int>(shown.size()) < n) svg.Caption(ShownCaption(static_cast<int>(shown.size()), n));
  svg.SetCounts(drawn, n);
  return svg.Finish();
}

std::string ParallelCoordinatesFigure(const StudyView& view, const FigureOptions& o) {
  HEVSIZE_CHECK(ValidateFigureOptions(o).ok());
  const std::vector<v1::StudyPoint>& pts = view.evaluations;
  const int n = static_cast<int>(pts.size());
  SvgWriter svg(o.width_px, o.height_px, "parallel", "Parallel coordinates of the designs and the objective");
  Frame f = PlotFrame(o, false, 30);
  f.width = o.width_px - 60;
  const int axes = engine::kNumDesignVariables + 1;
  auto ax = [&](int a) { return f.left + f.width * a / (axes - 1); };
  std::array<LinearScale, engine::kNumDesignVariables + 1> scale;
  std::array<VariableRange, engine::kNumDesignVariables> range;
  for (int a = 0; a < engine::kNumDesignVariables; ++a) {
    range[a] = RangeOf(view.spec, a);
    scale[a] = LinearScale(range[a].lower, range[a].upper, f.bottom(), f.top + 10);
  }
  double lo, hi;
  ObjectiveRange(pts, &lo, &hi);
  const bool any = lo <= hi;
  if (!any) {
    lo = 0;
    hi = 1;
  }
  // The objective axis leaves its top 10 px to the infeasible designs.
  scale[axes - 1] = LinearScale(lo, hi, f.bottom(), f.top + 10);
  const std::vector<int> shown = SamplePoints(pts, o.max_points);
  // Draw order: infeasible, then feasible from worst to best (the best on top).
  std::vector<int> order(shown);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    if (pts[a].feasible() != pts[b].feasible()) return !pts[a].feasible();
    if (!pts[a].feasible()) return false;
    return pts[a].l_per_100km() > pts[b].l_per_100km();
  });
  int drawn = 0;
  svg.OpenGroup("series", R"( data-series="designs" fill="none" stroke-width="1")");
  for (int k : order) {
    const v1::StudyPoint& p = pts[k];
    std::string line;
    for (int a = 0; a < engine::kNumDesignVariables; ++a) {
      line += Num(ax(a)) + "," + Num(scale[a](VariableValue(p.design(), a))) + " ";
    }
    const double oy = p.feasible() ? scale[axes - 1](p.l_per_100km()) : f.top + 2;
    line += Num(ax(axes - 1)) + "," + Num(oy);
    const std::string idx = " data-index=\"" + std::to_string(k) + "\"";
    if (p.feasible()) {
      svg.Polyline(line, "stroke=\"" + ColorMap(ColorT(p.l_per_100km(), lo, hi)) + "\" stroke-opacity=\"0.6\"", "pc", idx);
    } else {
      svg.Polyline(line, R"(stroke="#d62728" stroke-opacity="0.35" stroke-dasharray="3 2")", "pc infeasible", idx);
    }
    ++drawn;
  }
  svg.CloseGroup();
  svg.OpenGroup("axes");
  for (int a = 0; a < axes; ++a) {
    const double xa = ax(a);
    svg.Line(xa, f.top + 10, xa, f.bottom(), R"(stroke="#333333" stroke-width="1")");
    const bool objective = a == axes - 1;
    const std::string name = objective ? "L/100 km" : engine::DesignVariableInfos()[a].name;
    svg.Text(xa, f.bottom() + 16, name, "middle", 10, 0, "axis-label");
    const double d0 = objective ? lo : range[a].lower, d1 = objective ? hi : range[a].upper;
    double step = 0;
    NiceTicks(d0, d1, 4, &step);
    if (objective && !any) continue;
    svg.Text(xa + 3, f.bottom() - 2, TickLabel(d0, step / 10), "start", 8, 0, "tick");
    if (d1 != d0) svg.Text(xa + 3, f.top + 18, TickLabel(d1, step / 10), "start", 8, 0, "tick");
    if (!objective && range[a].fixed) svg.Text(xa, f.bottom() + 28, "(fixed)", "middle", 8);
  }
  svg.Text(ax(axes - 1), f.top + 4, "infeasible", "end", 8);
  svg.CloseGroup();
  if (n == 0) svg.Message(f, "no evaluation yet");
  if (static_cast<int>(shown.size()) < n) svg.Caption(ShownCaption(static_cast<int>(shown.size()), n));
  svg.SetCounts(drawn, n);
  return svg.Finish();
}

StatusOr<std::string> SliceFigure(const StudyView& view, const std::string& var, const FigureOptions& o) {
  HEVSIZE_RETURN_IF_ERROR(ValidateFigureOptions(o));
  const int xi = VariableIndex(var);
  if (xi < 0) return UnknownVariable("slice variable", var);
  const std::vector<v1::StudyPoint>& pts = view.evaluations;
  const int n = static_cast<int>(pts.size());
  SvgWriter svg(o.width_px, o.height_px, "slice", "Objective against " + var);
  svg.RootAttribute("data-x", var);
  const Frame f = PlotFrame(o, false);
  VariableRange rx = RangeOf(view.spec, xi);
  PadDomain(&rx.lower, &rx.upper, 0.04);
  const ObjectiveAxis axis = ObjectiveValues(view);
  double lo, hi;
  const bool any = ObjectiveDomain(axis.values, 0.08, &lo, &hi);
  const LinearScale x(rx.lower, rx.upper, f.left, f.right());
  const LinearScale y(lo, hi, f.bottom(), f.top);
  svg.Axes(f, x, y, VariableLabel(xi), axis.label);
  const std::vector<int> shown = SamplePoints(pts, o.max_points);
  int drawn = 0;
  drawn += DrawObjectivePoints(&svg, pts, axis.values, shown, [&](int k) { return x(VariableValue(pts[k].design(), xi)); }, y,
                               f.top + 5);
  if (!any) svg.Message(f, n == 0 ? "no evaluation yet" : "no feasible evaluation yet");
  if (static_cast<int>(shown.size()) < n) svg.Caption(ShownCaption(static_cast<int>(shown.size()), n));
  svg.SetCounts(drawn, n);
  return svg.Finish();
}

std::string IterationsFigure(const StudyView& view, const FigureOptions& o) {
  HEVSIZE_CHECK(ValidateFigureOptions(o).ok());
  const auto& its = view.iterations;
  const int n = static_cast<int>(its.size());
  const bool complete = view.iterations_complete;
  SvgWriter svg(o.width_px, o.height_px, "iterations", "Optimizer iterations");
  const Frame f = PlotFrame(o, complete);
  double lo = kInf, hi = -kInf, vmax = 0;
  int first = 0, last = 1;
  for (int k = 0; k < n; ++k) {
    const auto& it = its[k];
    if (k == 0) first = it.iteration();
    last = std::max(last, it.iteration());
    if (it.best_objective() > 0 && std::isfinite(it.best_objective())) {
      lo = std::min(lo, it.best_objective());
      hi = std::max(hi, it.best_objective());
    }
    if (complete && std::isfinite(it.objective()) && it.objective() > 0) {
      lo = std::min(lo, it.objective());
      hi = std::max(hi, it.objective());
    }
    if (complete && std::isfinite(it.max_violation())) vmax = std::max(vmax, it.max_violation());
  }
  const bool any = lo <= hi;
  if (!any) {
    lo = 0;
    hi = 1;
  }
  // Penalized steps (an infeasible trial point) can be far above the best:
  // the axis stops at 1.25 x the largest best, higher objectives sit on the
  // top edge (class "pt clipped").
  double best_max = 0;
  for (const auto& it : its) {
    if (std::isfinite(it.best_objective())) best_max = std::max(best_max, it.best_objective());
  }
  const double cap = best_max > 0 ? 1.25 * best_max : kInf;
  const bool clipped = hi > cap;
  if (clipped) hi = cap;
  PadDomain(&lo, &hi, 0.06);
  const LinearScale x(std::min(first, last), last, f.left, f.right());
  const LinearScale y(lo, hi, f.bottom(), f.top);
  const engine::StudyObjective objective = api::ObjectiveFromProto(view.spec.objective());
  svg.Axes(f, x, y, "iteration [-]",
           std::string("objective: ") + report::ObjectiveLabel(objective) + " [" + report::ObjectiveUnit(objective) + "]");
  const LinearScale yv(0, vmax > 0 ? vmax * 1.1 : 1, f.bottom(), f.top);
  if (complete) svg.RightAxis(f, yv, "max violation [-] (scaled)");
  int drawn = 0;
  auto series = [&](const char* id, const char* color, auto value, const LinearScale& ys, bool dashed) {
    svg.OpenGroup("series", std::string(" data-series=\"") + id + "\"");
    std::string d;
    auto py = [&](double v) { return std::max(ys(v), f.top + 3); };  // clipped at the top edge
    for (const auto& it : its) {
      const double v = value(it);
      if (!std::isfinite(v)) continue;
      PathTo(&d, d.empty() ? 'M' : 'L', x(it.iteration()), py(v));
    }
    if (!d.empty()) {
      svg.Path(d, std::string("fill=\"none\" stroke=\"") + color + "\" stroke-width=\"1.6\"" +
                      (dashed ? " stroke-dasharray=\"4 3\"" : ""),
               "line");
    }
    for (const auto& it : its) {
      const double v = value(it);
      if (!std::isfinite(v)) continue;
      const bool top = ys(v) < f.top + 3;
      svg.Circle(x(it.iteration()), py(v), top ? 3.5 : 2.5,
                 top ? std::string("fill=\"#ffffff\" stroke=\"") + color + "\" stroke-width=\"1.5\""
                     : std::string("fill=\"") + color + "\"",
                 top ? "pt clipped" : "pt", " data-iteration=\"" + std::to_string(it.iteration()) + "\"" +
                                              " data-value=\"" + ShortestDouble(v) + "\"");
      ++drawn;
    }
    svg.CloseGroup();
  };
  if (complete) {
    series("objective", kFeasibleColor, [&](const v1::OptimizerIteration& it) { return it.objective() > 0 ? it.objective() : kNaN; }, y, false);
  }
  series("best", kBestColor, [&](const v1::OptimizerIteration& it) { return it.best_objective() > 0 ? it.best_objective() : kNaN; }, y, false);
  if (complete) {
    series("violation", "#d62728", [&](const v1::OptimizerIteration& it) { return it.max_violation(); }, yv, true);
  }
  if (n == 0) svg.Message(f, "no optimizer iteration yet");
  std::vector<SvgWriter::LegendEntry> legend;
  if (complete) legend.push_back({std::string("stroke=\"") + kFeasibleColor + "\" stroke-width=\"2\"", "objective", true});
  legend.push_back({std::string("stroke=\"") + kBestColor + "\" stroke-width=\"2\"", "best", true});
  if (complete) legend.push_back({"stroke=\"#d62728\" stroke-width=\"2\" stroke-dasharray=\"4 3\"", "max violation", true});
  svg.Legend(f, legend);
  if (!complete && n > 0) svg.Caption("running: best so far only");
  if (clipped) {
    svg.Caption("objectives above " + report::FormatObjective(objective, cap) + " (penalized steps) on the top edge");
  }
  svg.SetCounts(drawn, n);
  return svg.Finish();
}

constexpr const char* kGapStyle = R"(fill="#d62728" fill-opacity="0.10")";
constexpr const char* kStalledStyle = R"(fill="none" stroke="#d62728" stroke-width="1.2")";

std::string ParetoFrontFigure(const StudyView& view, const FigureOptions& o) {
  HEVSIZE_CHECK(ValidateFigureOptions(o).ok());
  SvgWriter svg(o.width_px, o.height_px, "pareto-front", "Fuel against retail cost: the Pareto front");
  const Frame f = PlotFrame(o, false, 70);
  const v1::ParetoFront& pf = view.pareto;
  double xlo = kInf, xhi = -kInf, ylo = kInf, yhi = -kInf;
  auto extend = [&](const v1::ParetoPoint& p) {
    if (!p.feasible()) return;
    xlo = std::min(xlo, p.retail_cost_usd());
    xhi = std::max(xhi, p.retail_cost_usd());
    ylo = std::min(ylo, p.l_per_100km());
    yhi = std::max(yhi, p.l_per_100km());
  };
  if (view.has_pareto) {
    for (const auto& p : pf.front()) extend(p);
    for (const auto& p : pf.sweep()) extend(p);
  }
  const bool any = xlo <= xhi;
  if (any) {
    for (const auto& g : pf.gaps()) {
      if (!std::isfinite(g.from_usd()) || !std::isfinite(g.to_usd())) continue;
      xlo = std::min(xlo, g.from_usd());
      xhi = std::max(xhi, g.to_usd());
    }
  }
  if (!any) {
    xlo = 0, xhi = 1, ylo = 0, yhi = 1;
  }
  PadDomain(&xlo, &xhi, 0.06);
  PadDomain(&ylo, &yhi, 0.08);
  const LinearScale x(xlo, xhi, f.left, f.right());
  const LinearScale y(ylo, yhi, f.bottom(), f.top);
  svg.Axes(f, x, y, "retail component cost [$]", "objective [L/100 km]");
  int drawn = 0;
  const int total = view.has_pareto ? pf.front_size() + pf.sweep_size() : 0;
  bool any_stalled = false;
  if (view.has_pareto && any && pf.gaps_size() > 0) {
    // The cost stretches no epsilon run explored (docs/how-to/pareto-front.md#merged-points-and-gaps).
    svg.OpenGroup("series", " data-series=\"gaps\"");
    for (const auto& g : pf.gaps()) {
      if (!std::isfinite(g.from_usd()) || !std::isfinite(g.to_usd())) continue;
      const double x0 = x(g.from_usd()), x1 = x(std::max(g.to_usd(), g.from_usd()));
      svg.Rect(x0, f.top, std::max(x1 - x0, 2.0), f.height, kGapStyle, "gap",
               " data-from=\"" + ShortestDouble(g.from_usd()) + "\" data-to=\"" + ShortestDouble(g.to_usd()) + "\"");
      svg.Text(0.5 * (x0 + x1), f.top + 12, g.stalled() > 0 ? "not explored (stalled)" : "not explored (infeasible)",
               "middle", 9);
    }
    svg.CloseGroup();
  }
  if (view.has_pareto) {
    svg.OpenGroup("series", " data-series=\"sweep\"");
    for (const auto& p : pf.sweep()) {
      if (!p.feasible()) continue;
      const bool stalled = p.run_outcome() == v1::PARETO_RUN_OUTCOME_STALLED;
      any_stalled = any_stalled || stalled;
      svg.Circle(x(p.retail_cost_usd()), y(p.l_per_100km()), 4,
                 stalled ? kStalledStyle : R"(fill="none" stroke="#999999" stroke-width="1")",
                 stalled ? "pt sweep stalled" : "pt sweep");
      ++drawn;
    }
    svg.CloseGroup();
    svg.OpenGroup("series", " data-series=\"front\"");
    std::string d;
    for (const auto& p : pf.front()) PathTo(&d, d.empty() ? 'M' : 'L', x(p.retail_cost_usd()), y(p.l_per_100km()));
    if (!d.empty()) svg.Path(d, std::string("fill=\"none\" stroke=\"") + kFeasibleColor + "\" stroke-width=\"1.6\"", "line");
    for (const auto& p : pf.front()) {
      svg.Circle(x(p.retail_cost_usd()), y(p.l_per_100km()), 3.2, std::string("fill=\"") + kFeasibleColor + "\"", "pt",
                 " data-tco=\"" + ShortestDouble(p.tco_usd()) + "\"");
      ++drawn;
    }
    svg.CloseGroup();
    if (pf.tco_index() >= 0 && pf.tco_index() < pf.front_size()) {
      const auto& t = pf.front(pf.tco_index());
      Marker(&svg, x(t.retail_cost_usd()), y(t.l_per_100km()), "optimum");
      svg.Text(x(t.retail_cost_usd()) + 9, y(t.l_per_100km()) - 8, "least TCO " + FixedDouble(t.tco_usd(), 0) + " $", "start", 10);
    }
  }
  if (!any) {
    svg.Message(f, !view.has_pareto ? (view.kind == v1::STUDY_KIND_PARETO ? "the front is computed when the study finishes"
                                                                           : "not a Pareto study (STUDY_KIND_PARETO)")
                                    : "no front: " + pf.message());
  } else {
    std::vector<SvgWriter::LegendEntry> legend = {{std::string("fill=\"") + kFeasibleColor + "\"", "front", false},
                                                  {R"(fill="none" stroke="#999999")", "sweep point", false}};
    if (any_stalled) legend.push_back({kStalledStyle, "stalled run", false});
    if (pf.gaps_size() > 0) legend.push_back({kGapStyle, "not explored", false});
    svg.Legend(f, legend);
  }
  svg.SetCounts(drawn, total);
  return svg.Finish();
}

std::string ParetoTcoFigure(const StudyView& view, const FigureOptions& o) {
  HEVSIZE_CHECK(ValidateFigureOptions(o).ok());
  SvgWriter svg(o.width_px, o.height_px, "pareto-tco", "TCO along the front: retail, fuel and pack replacements");
  const Frame f = PlotFrame(o, false, 70);
  const v1::ParetoFront& pf = view.pareto;
  // The points with finite figures (a damaged row draws without the others).
  std::vector<int> shown;
  for (int i = 0; view.has_pareto && i < pf.front_size(); ++i) {
    const v1::ParetoPoint& p = pf.front(i);
    if (std::isfinite(p.retail_cost_usd()) && std::isfinite(p.fuel_cost_usd()) && std::isfinite(p.tco_usd()) &&
        std::isfinite(p.replacement().net_usd())) {
      shown.push_back(i);
    }
  }
  const int n = static_cast<int>(shown.size());
  double xlo = kInf, xhi = -kInf, yhi = 0, gap = kInf;
  bool any_replacement = false, any_credit = false;
  for (int k = 0; k < n; ++k) {
    const v1::ParetoPoint& p = pf.front(shown[k]);
    xlo = std::min(xlo, p.retail_cost_usd());
    xhi = std::max(xhi, p.retail_cost_usd());
    yhi = std::max({yhi, p.retail_cost_usd() + p.fuel_cost_usd(), p.tco_usd()});
    if (k > 0) gap = std::min(gap, p.retail_cost_usd() - pf.front(shown[k - 1]).retail_cost_usd());
  }
  if (n == 0) {
    svg.Message(f, !view.has_pareto ? (view.kind == v1::STUDY_KIND_PARETO ? "the front is computed when the study finishes"
                                                                           : "not a Pareto study (STUDY_KIND_PARETO)")
                                    : pf.front_size() > 0 ? "no front point with finite costs"
                                                          : "no front: " + pf.message());
    svg.SetCounts(0, view.has_pareto ? pf.front_size() : 0);
    return svg.Finish();
  }
  PadDomain(&xlo, &xhi, 0.08);
  const LinearScale x(xlo, xhi, f.left, f.right());
  const LinearScale y(0, yhi * 1.06, f.bottom(), f.top);
  svg.Axes(f, x, y, "retail component cost [$]", "TCO [$]");
  // Bars 70 % of the closest spacing, 3 to 40 px wide.
  const double width = std::clamp(std::isfinite(gap) ? 0.7 * (x(xlo + gap) - x(xlo)) : 40.0, 3.0, 40.0);
  auto segment = [&](double x0, double from, double to, const char* style, const char* cls) {
    const double top = y(std::max(from, to)), bottom = y(std::min(from, to));
    svg.Rect(x0, top, width, std::max(bottom - top, 0.5), style, cls);
  };
  constexpr const char* kRetail = R"(fill="#9ecae1")";
  constexpr const char* kFuel = R"(fill="#1f77b4")";
  constexpr const char* kReplacement = R"(fill="#ff7f0e")";
  constexpr const char* kCredit = R"(fill="#2ca02c" fill-opacity="0.6")";
  svg.OpenGroup("series", " data-series=\"tco\"");
  for (int i : shown) {
    const v1::ParetoPoint& p = pf.front(i);
    const double x0 = x(p.retail_cost_usd()) - 0.5 * width;
    const double retail = p.retail_cost_usd(), fuel = retail + p.fuel_cost_usd();
    svg.OpenGroup("bar", " data-retail=\"" + ShortestDouble(retail) + "\" data-fuel=\"" +
                             ShortestDouble(p.fuel_cost_usd()) + "\" data-replacement=\"" +
                             ShortestDouble(p.replacement().net_usd()) + "\" data-tco=\"" + ShortestDouble(p.tco_usd()) +
                             "\" data-life-km=\"" + ShortestDouble(p.battery_life_km()) + "\"");
    segment(x0, 0, retail, kRetail, "retail");
    segment(x0, retail, fuel, kFuel, "fuel");
    if (p.has_replacement() && p.replacement().net_usd() != 0) {
      const bool credit = p.replacement().net_usd() < 0;
      any_replacement = any_replacement || !credit;
      any_credit = any_credit || credit;
      segment(x0, fuel, fuel + p.replacement().net_usd(), credit ? kCredit : kReplacement,
              credit ? "credit" : "replacement");
    }
    svg.Line(x0 - 2, y(p.tco_usd()), x0 + width + 2, y(p.tco_usd()), R"(stroke="#000000" stroke-width="1.4")", "tco");
    svg.CloseGroup();
  }
  svg.CloseGroup();
  if (std::find(shown.begin(), shown.end(), pf.tco_index()) != shown.end()) {
    const v1::ParetoPoint& t = pf.front(pf.tco_index());
    Marker(&svg, x(t.retail_cost_usd()), y(t.tco_usd()) - 8, "optimum");
    svg.Text(x(t.retail_cost_usd()) + 9, y(t.tco_usd()) - 12, "least TCO " + FixedDouble(t.tco_usd(), 0) + " $", "start",
             10);
  }
  std::vector<SvgWriter::LegendEntry> legend = {{kRetail, "retail", false}, {kFuel, "fuel", false}};
  if (any_replacement) legend.push_back({kReplacement, "pack replacements", false});
  if (any_credit) legend.push_back({kCredit, "credit (pack outlives the truck)", false});
  svg.Legend(f, legend);
  svg.SetCounts(n, pf.front_size());
  return svg.Finish();
}

const std::vector<std::string>& StudyFigureNames() {
  static const std::vector<std::string>* names = new std::vector<std::string>{
      "history", "scatter", "parallel", "slice", "iterations", "effects", "contour", "contour-doh", "pareto-front",
      "pareto-tco", "near-optimal"};
  return *names;
}

StatusOr<std::string> StudyFigure(const StudyView& view, const std::string& name, const StudyFigureArgs& args,
                                  const FigureOptions& o) {
  HEVSIZE_RETURN_IF_ERROR(ValidateFigureOptions(o));
  if (name == "history") return HistoryFigure(view, o);
  if (name == "scatter") return ScatterFigure(view, args.x, args.y, o);
  if (name == "parallel") return ParallelCoordinatesFigure(view, o);
  if (name == "slice") return SliceFigure(view, args.x, o);
  if (name == "iterations") return IterationsFigure(view, o);
  if (name == "effects") {
    if (args.max_terms < 1 || args.max_terms > 45) {
      return InvalidArgumentError("max_terms = " + std::to_string(args.max_terms) + " is outside [1, 45]");
    }
    return EffectsParetoFigure(view, args.max_terms, o);
  }
  if (name == "contour") return ResponseContourFigure(view, args.x, args.y, o);
  if (name == "contour-doh") return DohContourFigure(view, o);
  if (name == "pareto-front") return ParetoFrontFigure(view, o);
  if (name == "pareto-tco") return ParetoTcoFigure(view, o);
  if (name == "near-optimal") return NearOptimalFigure(view, o);
  std::string known;
  for (const std::string& n : StudyFigureNames()) known += (known.empty() ? "" : ", ") + n;
  return NotFoundError("figure '" + XmlEscape(name.substr(0, 64)) + "' is unknown; known figures: " + known);
}

std::string WearTableHtml(const StudyView& view) {
  const v1::DesignEvaluation* designs[] = {view.has_baseline ? &view.baseline : nullptr,
                                           view.has_optimum ? &view.optimum : nullptr};
  auto wear = [](const v1::DesignEvaluation* e) {
    return e != nullptr && e->status() == v1::EVALUATION_STATUS_OPTIMAL && e->has_wear();
  };
  if (!wear(designs[0]) && !wear(designs[1])) {
    return "<p class=\"wear empty\">no battery wear figures (profile hevsize-2027 only)</p>\n";
  }
  struct Row {
    const char* name;
    const char* label;
    const char* unit;
    int decimals;
    int needs;  // 0: wear, 1: a finite pack life, 2: a replacement schedule (a TCO)
    double (*value)(const v1::DesignEvaluation&);
  };
  static const Row kRows[] = {
      {"battery_life_km", "pack life", "km", 0, 1, [](const v1::DesignEvaluation& e) { return e.wear().battery_life_km(); }},
      {"battery_life_years", "pack life", "years", 2, 2, [](const v1::DesignEvaluation& e) { return e.replacement().life_years(); }},
      {"battery_damage_per_100km", "damage per 100 km", "%", 5, 0,
       [](const v1::DesignEvaluation& e) { return 100 * e.wear().battery_damage_per_100km(); }},
      {"peak_c_rate", "peak C-rate", "1/h", 2, 0, [](const v1::DesignEvaluation& e) { return e.wear().peak_c_rate(); }},
      {"rms_c_rate", "RMS C-rate", "1/h", 2, 0, [](const v1::DesignEvaluation& e) { return e.wear().rms_c_rate(); }},
      {"equivalent_full_cycles", "full cycles per pack", "-", 0, 1,
       [](const v1::DesignEvaluation& e) { return api::PackLifeFullCycles(e); }},
      {"battery_replacements", "pack replacements", "-", 0, 2,
       [](const v1::DesignEvaluation& e) { return static_cast<double>(e.replacement().replacements()); }},
      {"replacement_cost_usd", "replacement cost (discounted)", "$", 0, 2,
       [](const v1::DesignEvaluation& e) { return e.replacement().replacement_cost_usd(); }},
      {"replacement_credit_usd", "credit for the last pack", "$", 0, 2,
       [](const v1::DesignEvaluation& e) { return e.replacement().credit_usd(); }},
      {"replacement_net_usd", "replacements, net (in the TCO)", "$", 0, 2,
       [](const v1::DesignEvaluation& e) { return e.replacement().net_usd(); }},
  };
  std::string h = "<table class=\"wear\">\n<thead><tr><th></th><th>unit</th><th>baseline</th><th>optimum</th></tr></thead>\n<tbody>\n";
  for (const Row& row : kRows) {
    h += "<tr class=\"row\"" + Attr("data-name", row.name) + "><td>" + XmlEscape(row.label) + "</td><td>" +
         XmlEscape(row.unit) + "</td>";
    for (const v1::DesignEvaluation* e : designs) {
      const bool known = wear(e) && (row.needs == 0 || (row.needs == 1 && e->wear().battery_life_km() > 0) ||
                                     (row.needs == 2 && e->has_replacement()));
      h += "<td>" + (known ? XmlEscape(FixedDouble(row.value(*e), row.decimals)) : std::string("-")) + "</td>";
    }
    h += "</tr>\n";
  }
  h += "</tbody>\n</table>\n";
  return h;
}

std::string ParetoFrontTableHtml(const StudyView& view) {
  if (!view.has_pareto || view.pareto.front_size() == 0) return "<p class=\"pareto-front empty\">no front</p>\n";
  std::string h = "<table class=\"pareto-front\">\n<thead><tr><th>#</th><th>retail [$]</th><th>L/100 km</th>"
                  "<th>fuel [$]</th><th>replacements [$]</th><th>TCO [$]</th><th>pack life [km]</th>"
                  "<th>pack life [years]</th></tr></thead>\n<tbody>\n";
  for (int i = 0; i < view.pareto.front_size(); ++i) {
    const v1::ParetoPoint& p = view.pareto.front(i);
    const bool r = p.has_replacement();
    h += "<tr class=\"row" + std::string(i == view.pareto.tco_index() ? " best" : "") + "\"" +
         Attr("data-index", std::to_string(i)) +
         "><td>" + std::to_string(i) + "</td><td>" + FixedDouble(p.retail_cost_usd(), 0) + "</td><td>" +
         FixedDouble(p.l_per_100km(), 4) + "</td><td>" + FixedDouble(p.fuel_cost_usd(), 0) + "</td><td>" +
         (r ? FixedDouble(p.replacement().net_usd(), 0) : std::string("-")) + "</td><td>" +
         FixedDouble(p.tco_usd(), 0) + "</td><td>" +
         (p.battery_life_km() > 0 ? FixedDouble(p.battery_life_km(), 0) : std::string("-")) + "</td><td>" +
         (r ? FixedDouble(p.replacement().life_years(), 2) : std::string("-")) + "</td></tr>\n";
  }
  h += "</tbody>\n</table>\n";
  return h;
}

std::string Table3Html(const StudyView& view) {
  const api::Table3Heading heading = api::Table3HeadingFromProto(view.spec.objective(), view.has_baseline, view.baseline,
                                                                 view.has_optimum, view.optimum);
  std::string h = "<table class=\"table3\">\n<caption>" + XmlEscape(heading.title);
  if (!view.table3.empty()) h += "<br/>" + XmlEscape(heading.change);
  h += "</caption>\n<thead><tr><th>quantity</th><th>unit</th><th>baseline</th><th>optimum</th>"
       "<th>change [%]</th><th>bound</th><th>scale</th></tr></thead>\n<tbody>\n";
  if (view.table3.empty()) {
    h += "<tr class=\"empty\"><td colspan=\"7\">no result yet</td></tr>\n";
  }
  auto cell = [](const report::Table3Line& l, const std::optional<double>& v, const std::string& marker) {
    std::string c = v ? report::Table3Value(l, *v) : "";
    if (!marker.empty()) {
      c += std::string(c.empty() ? "" : " ") + "<span class=\"marker\"" + Attr("data-marker", marker) + ">" +
           XmlEscape(marker) + "</span>";
    }
    return c;
  };
  std::string group;
  for (const v1::Table3Row& row : view.table3) {
    const report::Table3Line l = api::Table3LineFromProto(row);
    if (l.group != group && !l.group.empty()) {
      group = l.group;
      h += "<tr class=\"group\"><th colspan=\"7\">" + XmlEscape(group) + "</th></tr>\n";
    }
    std::string change = "-";
    if (l.baseline && l.optimum && *l.baseline != 0 && std::isfinite(*l.baseline) && std::isfinite(*l.optimum)) {
      change = FixedDouble(100 * (*l.optimum - *l.baseline) / std::fabs(*l.baseline), 2);
    }
    std::string scale;
    if (l.baseline_scale || l.optimum_scale) {
      scale = (l.baseline_scale ? ShortestDouble(*l.baseline_scale) : "-") + " &#8594; " +
              (l.optimum_scale ? ShortestDouble(*l.optimum_scale) : "-");
    }
    h += "<tr class=\"row\"" + Attr("data-name", l.name) + (l.group.empty() ? "" : Attr("data-group", l.group)) + "><td>" +
         XmlEscape(l.label) + "</td><td>" + XmlEscape(l.unit) + "</td><td>" +
         cell(l, l.baseline, l.baseline_marker) + "</td><td>" +
         (l.optimum || !l.optimum_marker.empty() ? cell(l, l.optimum, l.optimum_marker) : "-") +
         "</td><td>" + change + "</td><td>" + XmlEscape(l.bound) + "</td><td>" + scale + "</td></tr>\n";
  }
  h += "</tbody>\n</table>\n";
  for (const std::string& n : heading.notes) h += "<p class=\"table3-note\">" + XmlEscape(n) + "</p>\n";
  return h;
}

}  // namespace hevsize::figures
