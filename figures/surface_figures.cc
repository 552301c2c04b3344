// Copyright 2026 The hevsize Authors.
//
// The response-surface figures of figures.h: the effects Pareto chart
// (Fig. 5), the fuel contour over two free variables (Fig. 6) and over i0 x
// DOH (Fig. 7).
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "api/convert.h"
#include "engine/common/check.h"
#include "engine/common/format.h"
#include "engine/design/response_surface.h"
#include "engine/powertrain/design_variables.h"
#include "engine/powertrain/model_parameters.h"
#include "engine/powertrain/powertrain.h"
#include "figures/contour.h"
#include "figures/figure_parts.h"
#include "figures/figures.h"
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

// The study's response surface (empty when it has none).
engine::ResponseSurface SurfaceOf(const StudyView& view) {
  return view.has_response_surface ? api::ResponseSurfaceFromProto(view.response_surface) : engine::ResponseSurface{};
}

// The surface's terms must index inside its variables (a stored result is
// trusted, but a figure must not read out of bounds on a corrupt one).
bool SurfaceUsable(const engine::ResponseSurface& rs) {
  if (rs.dimension == 0 || rs.terms.empty()) return false;
  for (const engine::ResponseTerm& t : rs.terms) {
    if (t.i < -1 || t.i >= rs.dimension || t.j < -1 || t.j >= rs.dimension) return false;
  }
  return true;
}

double Predict(const engine::ResponseSurface& rs, const Eigen::VectorXd& z) {
  double y = 0;
  for (const engine::ResponseTerm& t : rs.terms) {
    double v = t.coefficient;
    if (t.i >= 0) v *= z(t.i);
    if (t.j >= 0) v *= z(t.j);
    y += v;
  }
  return y;
}

int SurfaceIndex(const engine::ResponseSurface& rs, const std::string& name) {
  for (int k = 0; k < rs.dimension; ++k) {
    if (rs.variable_names[k] == name) return k;
  }
  return -1;
}

// z of `design` on the spec's bounds for each surface variable (clamped to
// [-1, 1]); 0 for a variable without a range.
Eigen::VectorXd SurfaceAt(const StudyView& view, const engine::ResponseSurface& rs, bool has_design,
                          const v1::DesignVariables& design) {
  Eigen::VectorXd z = Eigen::VectorXd::Zero(rs.dimension);
  if (!has_design) return z;
  for (int k = 0; k < rs.dimension; ++k) {
    const int index = VariableIndex(rs.variable_names[k]);
    if (index < 0) continue;
    const VariableRange r = RangeOf(view.spec, index);
    if (r.upper <= r.lower) continue;
    z(k) = std::clamp(2 * (VariableValue(design, index) - r.lower) / (r.upper - r.lower) - 1, -1.0, 1.0);
  }
  return z;
}

// Bands (filled, as horizontal runs of equal band per grid row) and iso
// lines of a grid of values over the frame; NaN cells blank. Returns the
// number of contour paths drawn.
int DrawContourField(SvgWriter* svg, const Frame& f, const std::vector<double>& values, int nx, int ny,
                     int level_count, bool fill, const std::vector<double>* fixed_levels = nullptr) {
  std::vector<double> levels = fixed_levels != nullptr ? *fixed_levels : ContourLevels(values, level_count);
  double lo = kInf, hi = -kInf;
  for (double v : values) {
    if (std::isfinite(v)) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  if (!(lo <= hi)) return 0;
  const double cw = f.width / (nx - 1), ch = f.height / (ny - 1);
  auto px = [&](double i) { return f.left + i * cw; };
  auto py = [&](double j) { return f.bottom() - j * ch; };
  if (fill) {
    // Cell (i, j) is centred on grid point (i, j), clipped to the frame;
    // its band is the number of levels at or below the value.
    svg->OpenGroup("bands", " shape-rendering=\"crispEdges\"");
    const int bands = static_cast<int>(levels.size()) + 1;
    for (int j = 0; j < ny; ++j) {
      int i = 0;
      while (i < nx) {
        const double v = values[static_cast<std::size_t>(j) * nx + i];
        if (!std::isfinite(v)) {
          ++i;
          continue;
        }
        const int band = static_cast<int>(std::upper_bound(levels.begin(), levels.end(), v) - levels.begin());
        int end = i + 1;
        while (end < nx) {
          const double w = values[static_cast<std::size_t>(j) * nx + end];
          if (!std::isfinite(w)) break;
          if (static_cast<int>(std::upper_bound(levels.begin(), levels.end(), w) - levels.begin()) != band) break;
          ++end;
        }
        const double x0 = std::max(f.left, px(i - 0.5)), x1 = std::min(f.right(), px(end - 0.5));
        const double y0 = std::max(f.top, py(j + 0.5)), y1 = std::min(f.bottom(), py(j - 0.5));
        const double t = bands > 1 ? (band + 0.5) / bands : 0.5;
        svg->Rect(x0, y0, x1 - x0, y1 - y0, "fill=\"" + ColorMap(t) + "\" fill-opacity=\"0.85\"", "cell",
                  " data-band=\"" + std::to_string(band) + "\"");
        i = end;
      }
    }
    svg->CloseGroup();
  }
  int drawn = 0;
  svg->OpenGroup("contours");
  for (double level : levels) {
    const std::vector<ContourSegment> segs = MarchingSquares(values, nx, ny, level);
    if (segs.empty()) continue;
    std::string d;
    d.reserve(segs.size() * 28);
    for (const ContourSegment& s : segs) {
      PathTo(&d, 'M', px(s.x0), py(s.y0));
      PathTo(&d, 'L', px(s.x1), py(s.y1));
    }
    svg->Path(d, R"(fill="none" stroke="#222222" stroke-width="0.8" stroke-opacity="0.8")", "contour",
              " data-level=\"" + ShortestDouble(level) + "\"");
    // The level's value at the middle segment.
    const ContourSegment& m = segs[segs.size() / 2];
    svg->Text(px((m.x0 + m.x1) / 2), py((m.y0 + m.y1) / 2) - 2, TickLabel(level, (hi - lo) / 100), "middle", 8, 0,
              "contour-label");
    ++drawn;
  }
  svg->CloseGroup();
  return drawn;
}

// Why a view has no response surface to draw.
const char* NoSurfaceText(const StudyView& view) {
  return view.finished ? "no response surface (see the study's response_surface_message)"
                       : "the response surface is fitted when the study finishes";
}

// The end of a contour figure: the frame over the bands (or the message
// when there is no surface), the counts, the document.
std::string FinishContour(SvgWriter* svg, const Frame& f, const StudyView& view, bool usable, int contours) {
  if (usable) {
    svg->Rect(f.left, f.top, f.width, f.height, R"(stroke="#333333" stroke-width="1" fill="none")", "frame");
  } else {
    svg->Message(f, NoSurfaceText(view));
  }
  svg->SetCounts(contours, contours);
  return svg->Finish();
}

}  // namespace

std::string EffectsParetoFigure(const StudyView& view, int max_terms, const FigureOptions& o) {
  HEVSIZE_CHECK(ValidateFigureOptions(o).ok());
  HEVSIZE_CHECK(max_terms >= 1 && max_terms <= 45);
  SvgWriter svg(o.width_px, o.height_px, "effects", "Pareto chart of standardized effects (Fig. 5)");
  const Frame f = PlotFrame(o, false, 120);
  const auto& terms = view.response_surface.pareto();
  const int total = view.has_response_surface ? terms.size() : 0;
  struct Bar {
    std::string name;
    double percent;
    double coefficient;
  };
  std::vector<Bar> bars;
  double other = 0;
  for (int k = 0; k < total; ++k) {
    if (k < max_terms) {
      bars.push_back({terms[k].name(), terms[k].effect_percent(), terms[k].coefficient()});
    } else {
      other += terms[k].effect_percent();
    }
  }
  if (total > max_terms) bars.push_back({"other (" + std::to_string(total - max_terms) + " terms)", other, 0});
  double top = 0;
  for (const Bar& b : bars) top = std::max(top, b.percent);
  const LinearScale x(0, 100, f.left, f.right());
  const LinearScale y(0, 1, f.top, f.bottom());
  svg.OpenGroup("axes");
  double step = 0;
  for (double v : NiceTicks(0, 100, 5, &step)) {
    svg.Line(x(v), f.top, x(v), f.bottom(), R"(stroke="#e6e6e6" stroke-width="1")", "grid");
    svg.Text(x(v), f.bottom() + 15, TickLabel(v, step), "middle", 10, 0, "tick");
  }
  svg.Rect(f.left, f.top, f.width, f.height, R"(stroke="#333333" stroke-width="1" fill="none")", "frame");
  svg.Text(f.left + f.width / 2, f.bottom() + 32, "effect [% of sum |b|] (bars), cumulative [%] (line)", "middle", 11, 0,
           "axis-label");
  svg.CloseGroup();
  const int m = static_cast<int>(bars.size());
  const double row = m > 0 ? f.height / m : f.height;
  svg.OpenGroup("series", " data-series=\"effects\"");
  for (int k = 0; k < m; ++k) {
    const Bar& b = bars[k];
    const char* color = b.coefficient > 0 ? "#d62728" : (b.coefficient < 0 ? "#1f77b4" : "#999999");
    svg.Rect(f.left, f.top + k * row + row * 0.15, x(b.percent) - f.left, row * 0.7, std::string("fill=\"") + color + "\"",
             "bar", Attr("data-term", b.name) + " data-percent=\"" + ShortestDouble(b.percent) + "\"");
    svg.Text(f.left - 6, f.top + k * row + row * 0.5 + 3.5, b.name, "end", std::min(10.0, row * 0.8));
  }
  svg.CloseGroup();
  svg.OpenGroup("series", " data-series=\"cumulative\"");
  std::string d;
  double cumulative = 0;
  for (int k = 0; k < m; ++k) {
    cumulative += bars[k].percent;
    PathTo(&d, k == 0 ? 'M' : 'L', x(cumulative), f.top + k * row + row * 0.5);
  }
  if (!d.empty()) svg.Path(d, R"(fill="none" stroke="#333333" stroke-width="1.2")", "line");
  svg.CloseGroup();
  if (m == 0) {
    svg.Message(f, NoSurfaceText(view));
  } else {
    svg.Legend(f, {{R"(fill="#d62728")", "raises fuel (b > 0)", false}, {R"(fill="#1f77b4")", "lowers fuel (b < 0)", false}});
    const auto& rs = view.response_surface;
    svg.Caption("R2 = " + FixedDouble(rs.r_squared(), 4) + ", RMS residual " + FixedDouble(rs.rms_residual(), 4) +
                " L/100 km, " + std::to_string(rs.points()) + " points");
  }
  svg.SetCounts(m, total);
  return svg.Finish();
}

StatusOr<std::string> ResponseContourFigure(const StudyView& view, const std::string& x_var, const std::string& y_var,
                                            const FigureOptions& o) {
  HEVSIZE_RETURN_IF_ERROR(ValidateFigureOptions(o));
  const int xi = VariableIndex(x_var), yi = VariableIndex(y_var);
  if (xi < 0) return UnknownVariable("x variable", x_var);
  if (yi < 0) return UnknownVariable("y variable", y_var);
  if (xi == yi) return InvalidArgumentError("x and y variable are both '" + x_var + "'; choose two different variables");
  SvgWriter svg(o.width_px, o.height_px, "contour", "Response surface of fuel over " + x_var + " x " + y_var);
  svg.RootAttribute("data-x", x_var);
  svg.RootAttribute("data-y", y_var);
  const Frame f = PlotFrame(o, false);
  const VariableRange rx = RangeOf(view.spec, xi), ry = RangeOf(view.spec, yi);
  if (rx.fixed) return InvalidArgumentError("x variable '" + x_var + "' is fixed in this study; a contour needs a free variable");
  if (ry.fixed) return InvalidArgumentError("y variable '" + y_var + "' is fixed in this study; a contour needs a free variable");
  const LinearScale x(rx.lower, rx.upper, f.left, f.right());
  const LinearScale y(ry.lower, ry.upper, f.bottom(), f.top);
  int contours = 0;
  const engine::ResponseSurface rs = SurfaceOf(view);
  const bool usable = view.has_response_surface && SurfaceUsable(rs);
  svg.Axes(f, x, y, VariableLabel(xi), VariableLabel(yi));
  if (usable) {
    const int a = SurfaceIndex(rs, x_var), b = SurfaceIndex(rs, y_var);
    if (a < 0) return InvalidArgumentError("x variable '" + x_var + "' is not in the study's response surface");
    if (b < 0) return InvalidArgumentError("y variable '" + y_var + "' is not in the study's response surface");
    v1::DesignVariables best;
    const bool has_best = BestDesign(view, &best);
    Eigen::VectorXd z = SurfaceAt(view, rs, has_best, best);
    const int g = o.grid;
    std::vector<double> values(static_cast<std::size_t>(g) * g);
    for (int j = 0; j < g; ++j) {
      for (int i = 0; i < g; ++i) {
        z(a) = -1 + 2.0 * i / (g - 1);
        z(b) = -1 + 2.0 * j / (g - 1);
        values[static_cast<std::size_t>(j) * g + i] = Predict(rs, z);
      }
    }
    contours = DrawContourField(&svg, f, values, g, g, o.contour_levels, true);
    // The evaluated designs (projected), sampled.
    const std::vector<int> shown = SamplePoints(view.evaluations, o.max_points);
    svg.OpenGroup("series", " data-series=\"evaluations\"");
    for (const bool feasible : {true, false}) {
      svg.OpenGroup("", std::string(" ") + (feasible ? R"(fill="#ffffff" stroke="#000000" stroke-width="0.4")" : kInfeasibleStyle));
      for (int k : shown) {
        const v1::StudyPoint& p = view.evaluations[k];
        if (p.feasible() != feasible) continue;
        svg.Circle(x(VariableValue(p.design(), xi)), y(VariableValue(p.design(), yi)), feasible ? 1.6 : 1.8, "",
                   feasible ? "pt" : "pt infeasible");
      }
      svg.CloseGroup();
    }
    svg.CloseGroup();
    if (has_best) Marker(&svg, x(VariableValue(best, xi)), y(VariableValue(best, yi)), "optimum");
    svg.Caption("fitted response (L/100 km); other variables at the optimum");
  }
  return FinishContour(&svg, f, view, usable, contours);
}

StatusOr<std::string> DohContourFigure(const StudyView& view, const FigureOptions& o) {
  HEVSIZE_RETURN_IF_ERROR(ValidateFigureOptions(o));
  auto model = api::ModelFromProto(view.spec.model(), "spec.model");
  if (!model.ok()) return model.status();
  const engine::ModelParameters& params = model.value();
  SvgWriter svg(o.width_px, o.height_px, "contour-doh", "Response surface of fuel over i0 x DOH (Fig. 7)");
  const Frame f = PlotFrame(o, false);
  const int kMotorp = VariableIndex("motorp"), kI0 = VariableIndex("i0");
  const VariableRange ri = RangeOf(view.spec, kI0), rm = RangeOf(view.spec, kMotorp);
  if (ri.fixed) return InvalidArgumentError("i0 is fixed in this study; the i0 x DOH contour needs it free");
  if (rm.fixed) return InvalidArgumentError("motorp is fixed in this study; the i0 x DOH contour varies DOH through it");
  v1::DesignVariables best;
  const bool has_best = BestDesign(view, &best);
  if (!has_best) best = api::DesignToProto(engine::BaselineDesign());
  // The engine's DOH (engine/powertrain/powertrain.h) of the optimum with
  // motorp varied.
  const engine::DesignVariables at = engine::DesignVariables::FromArray(api::DesignArrayFromProto(best));
  auto doh_of = [&](double motorp) {
    engine::DesignVariables d = at;
    d.motorp = motorp;
    return engine::DegreeOfHybridization(params, d);
  };
  double d_lo = doh_of(rm.lower), d_hi = doh_of(rm.upper);
  if (d_hi <= d_lo) d_hi = d_lo + 1e-3;
  const LinearScale x(ri.lower, ri.upper, f.left, f.right());
  const LinearScale y(d_lo, d_hi, f.bottom(), f.top);
  int contours = 0;
  const engine::ResponseSurface rs = SurfaceOf(view);
  const bool usable = view.has_response_surface && SurfaceUsable(rs);
  svg.Axes(f, x, y, "i0 [-] (final drive)", "DOH [-] = Pm/(Pe + Pm)");
  if (usable) {
    const int a = SurfaceIndex(rs, "i0"), b = SurfaceIndex(rs, "motorp");
    if (a < 0) return InvalidArgumentError("i0 is not in the study's response surface");
    if (b < 0) return InvalidArgumentError("motorp is not in the study's response surface");
    Eigen::VectorXd z = SurfaceAt(view, rs, true, best);
    const int g = o.grid;
    std::vector<double> values(static_cast<std::size_t>(g) * g);
    for (int j = 0; j < g; ++j) {
      const double doh = d_lo + (d_hi - d_lo) * j / (g - 1);
      // Blank where the torque x speed limit caps the motor power below Mp.
      const std::optional<double> motorp = engine::MotorpForDegreeOfHybridization(params, at, doh);
      for (int i = 0; i < g; ++i) {
        double v = std::numeric_limits<double>::quiet_NaN();
        if (motorp && *motorp >= rm.lower - 1e-12 && *motorp <= rm.upper + 1e-12) {
          z(a) = -1 + 2.0 * i / (g - 1);
          z(b) = std::clamp(2 * (*motorp - rm.lower) / (rm.upper - rm.lower) - 1, -1.0, 1.0);
          v = Predict(rs, z);
        }
        values[static_cast<std::size_t>(j) * g + i] = v;
      }
    }
    contours = DrawContourField(&svg, f, values, g, g, o.contour_levels, true);
    Marker(&svg, x(best.i0()), y(doh_of(best.motorp())), "optimum");
    svg.Caption("DOH through motorp at the optimum's vdscale " + FixedDouble(best.vdscale(), 3) + ", mot_tor " +
                FixedDouble(best.mot_tor(), 3) + ", mot_spd " + FixedDouble(best.mot_spd(), 3));
  }
  return FinishContour(&svg, f, view, usable, contours);
}

}  // namespace hevsize::figures
