// Copyright 2026 The hevsize Authors.
//
// The robustness of a study's answer: the near-optimal set (figure and
// table), the multi-start's starts and the run's warnings. What the set
// means: docs/design/study.md#the-near-optimal-set.
#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "engine/common/format.h"
#include "figures/figure_parts.h"
#include "figures/figures.h"
#include "figures/svg.h"

namespace hevsize::figures {

namespace v1 = ::hevsize::v1;
using internal::Attr;

namespace {

// The unit of the set's figures: the study's objective.
std::string UnitOf(const StudyView& view) {
  if (!view.near_optimal.unit().empty()) return view.near_optimal.unit();
  return view.spec.objective() == v1::STUDY_OBJECTIVE_TCO ? "$" : "L/100 km";
}

// A figure in the objective's unit: $ without decimals, L/100 km with 4.
std::string ObjectiveText(double v, const std::string& unit) {
  return unit == "$" ? FixedDouble(v, 0) + " $" : FixedDouble(v, 4) + " " + unit;
}

double Minimized(const v1::DesignEvaluation& e, const std::string& unit) {
  return unit == "$" ? e.tco_usd() : e.l_per_100km();
}

std::string FlagOf(const v1::NearOptimalVariable& v) {
  if (!v.sensitivity_known()) return "unknown";
  if (v.zero_sensitivity()) return "no effect: its value is arbitrary";
  if (v.below_grid_error()) return "below the grid error";
  return "";
}

}  // namespace

std::string NearOptimalFigure(const StudyView& view, const FigureOptions& o) {
  const v1::NearOptimalSet& n = view.near_optimal;
  const int rows = n.variables_size();
  SvgWriter svg(o.width_px, o.height_px, "near-optimal", "Near-optimal set: each variable's range");
  const Frame f = internal::PlotFrame(o, false, 150);
  svg.SetCounts(rows, rows);
  if (!n.available() || rows == 0) {
    svg.Axes(f, LinearScale(0, 1, f.left, f.right()), LinearScale(0, 1, f.bottom(), f.top),
             "position within the study bounds [-]", "");
    svg.Message(f, "no near-optimal set (no feasible design)");
    return svg.Finish();
  }
  const LinearScale x(0, 1, f.left, f.right());
  const double row_h = f.height / rows;
  svg.Axes(f, x, LinearScale(0, 1, f.bottom(), f.top), "position within the study bounds [-] (0 lower, 1 upper)", "",
           6, 0);
  for (int k = 0; k < rows; ++k) {
    const v1::NearOptimalVariable& v = n.variables(k);
    const double span = v.bound_upper() - v.bound_lower();
    auto pos = [&](double value) { return span > 0 ? std::clamp((value - v.bound_lower()) / span, 0.0, 1.0) : 0.5; };
    const double cy = f.top + (k + 0.5) * row_h;
    const double h = std::min(14.0, 0.5 * row_h);
    svg.OpenGroup("series", Attr("data-series", v.name()));
    svg.Text(f.left - 8, cy + 4, v.name() + (v.zero_sensitivity() ? " (no effect)" : ""), "end", 11);
    svg.Rect(x(0), cy - h / 2, x(1) - x(0), h, R"(fill="#eeeeee")", "track");
    const char* fill = v.zero_sensitivity()   ? R"(fill="#ff7f0e" fill-opacity="0.8")"
                       : v.below_grid_error() ? R"(fill="#9ecae1" fill-opacity="0.9")"
                                              : R"(fill="#1f77b4" fill-opacity="0.8")";
    const double x0 = x(pos(v.lower())), x1 = x(pos(v.upper()));
    svg.Rect(x0, cy - h / 2, std::max(x1 - x0, 1.5), h, fill, "bar",
             Attr("data-lower", ShortestDouble(v.lower())) + Attr("data-upper", ShortestDouble(v.upper())));
    svg.Text(x(0) + 2, cy - h / 2 - 2, FixedDouble(v.bound_lower(), 2), "start", 9);
    svg.Text(x(1) - 2, cy - h / 2 - 2, FixedDouble(v.bound_upper(), 2), "end", 9);
    internal::Marker(&svg, x(pos(v.optimum())), cy, "optimum");
    const double rx = x(pos(v.recommended()));
    svg.Path("M" + Num(rx) + "," + Num(cy - 5) + " L" + Num(rx + 5) + "," + Num(cy) + " L" + Num(rx) + "," +
                 Num(cy + 5) + " L" + Num(rx - 5) + "," + Num(cy) + " Z",
             R"(fill="#2ca02c" stroke="#ffffff" stroke-width="0.8")", "marker recommended");
    svg.CloseGroup();
  }
  const std::string unit = UnitOf(view);
  svg.Legend(f, {{R"(fill="#1f77b4")", "range over the set"},
                 {R"(fill="#ff7f0e")", "no effect"},
                 {R"(fill="#2ca02c")", "recommended (cheapest)"}});
  svg.Caption(std::to_string(n.members_size()) + " designs within " + ObjectiveText(n.tolerance(), unit) +
              " of the optimum");
  return svg.Finish();
}

std::string NearOptimalTableHtml(const StudyView& view) {
  const v1::NearOptimalSet& n = view.near_optimal;
  if (!n.available() || n.variables_size() == 0) {
    return "<p class=\"near-optimal empty\">no near-optimal set (no feasible design)</p>\n";
  }
  const std::string unit = UnitOf(view);
  std::string h = "<table class=\"near-optimal\">\n<caption>" + std::to_string(n.members_size()) +
                  " feasible designs within " + XmlEscape(ObjectiveText(n.tolerance(), unit)) +
                  " of the optimum (max of the grid error " + XmlEscape(ObjectiveText(n.grid_error(), unit)) +
                  " and " + FixedDouble(n.delta_percent(), 2) + " %): objective at most " +
                  XmlEscape(ObjectiveText(n.threshold(), unit)) + "; scale factors (i0: the ratio)</caption>\n";
  h += "<thead><tr><th>variable</th><th>bounds</th><th>range over the set</th><th>optimum</th>"
       "<th>recommended</th><th>sensitivity [" +
       XmlEscape(unit) + " per step]</th><th>note</th></tr></thead>\n<tbody>\n";
  for (const v1::NearOptimalVariable& v : n.variables()) {
    const std::string flag = FlagOf(v);
    h += "<tr class=\"row" + std::string(v.zero_sensitivity() ? " zero" : "") + "\"" + Attr("data-name", v.name()) +
         "><td>" + XmlEscape(v.name()) + "</td><td>" + FixedDouble(v.bound_lower(), 3) + " – " +
         FixedDouble(v.bound_upper(), 3) + "</td><td>" + FixedDouble(v.lower(), 3) + " – " +
         FixedDouble(v.upper(), 3) + "</td><td>" + FixedDouble(v.optimum(), 4) + "</td><td>" +
         FixedDouble(v.recommended(), 4) + "</td><td>" +
         (v.sensitivity_known() ? (unit == "$" ? FixedDouble(v.sensitivity(), 0) : FixedDouble(v.sensitivity(), 5))
                                : std::string("-")) +
         "</td><td>" + XmlEscape(flag) + "</td></tr>\n";
  }
  h += "</tbody>\n</table>\n";
  if (n.has_recommended()) {
    const v1::DesignEvaluation& r = n.recommended();
    h += "<p class=\"recommended\">Recommended design (the cheapest of the set): retail " +
         FixedDouble(r.cost().retail_usd(), 0) + " $, " + FixedDouble(r.l_per_100km(), 4) + " L/100 km";
    if (r.tco_usd() > 0) h += ", TCO " + FixedDouble(r.tco_usd(), 0) + " $";
    if (view.has_optimum) {
      h += " (the optimum: retail " + FixedDouble(view.optimum.cost().retail_usd(), 0) + " $, " +
           FixedDouble(view.optimum.l_per_100km(), 4) + " L/100 km)";
    }
    h += ".</p>\n";
  }
  return h;
}

std::string StartsTableHtml(const StudyView& view) {
  if (view.starts.empty()) return "<p class=\"starts empty\">no optimizer start (DOE only or no feasible design)</p>\n";
  const std::string unit = UnitOf(view);
  std::string h = "<table class=\"starts\">\n<thead><tr><th>start</th><th>from [" + XmlEscape(unit) +
                  "]</th><th>end [" + XmlEscape(unit) +
                  "]</th><th>termination</th><th>steps</th><th>new designs</th><th></th></tr></thead>\n<tbody>\n";
  for (const v1::StudyStart& st : view.starts) {
    // The start's objective: the baseline's from its evaluation, a DOE
    // point's from the point (which carries fuel only, no TCO).
    double from = 0;
    bool has_from = false;
    if (st.start_evaluation() >= 0 && st.start_evaluation() < static_cast<int>(view.evaluations.size())) {
      const v1::StudyPoint& p = view.evaluations[st.start_evaluation()];
      if (p.phase() == v1::STUDY_PHASE_BASELINE && view.has_baseline) {
        has_from = p.feasible();
        from = Minimized(view.baseline, unit);
      } else if (unit != "$") {
        has_from = p.feasible();
        from = p.l_per_100km();
      }
    }
    std::string termination = v1::StudyTermination_Name(st.termination());
    const std::string prefix = "STUDY_TERMINATION_";
    if (termination.rfind(prefix, 0) == 0) termination = termination.substr(prefix.size());
    h += "<tr class=\"row" + std::string(st.best() ? " best" : "") + "\"" +
         Attr("data-start", std::to_string(st.start())) + "><td>" + std::to_string(st.start()) + "</td><td>" +
         (has_from ? XmlEscape(ObjectiveText(from, unit)) : std::string("-")) + "</td><td>" +
         XmlEscape(ObjectiveText(Minimized(st.end(), unit), unit)) + "</td><td title=\"" + XmlEscape(st.message()) +
         "\">" + XmlEscape(termination) + "</td><td>" + std::to_string(st.iterations()) + "</td><td>" +
         std::to_string(st.evaluations()) + "</td><td>" + (st.best() ? "the optimum" : "") + "</td></tr>\n";
  }
  h += "</tbody>\n</table>\n";
  return h;
}

std::string WarningsHtml(const StudyView& view) {
  if (view.warnings.empty()) return "<p class=\"warnings empty\">no warnings</p>\n";
  // Identical messages once, in first-seen order, with their count.
  std::vector<std::string> order;
  std::map<std::string, int> count;
  for (const std::string& w : view.warnings) {
    if (count[w]++ == 0) order.push_back(w);
  }
  std::string h = "<ul class=\"warnings\">\n";
  for (const std::string& w : order) {
    h += "<li>" + XmlEscape(w) + (count[w] > 1 ? " (" + std::to_string(count[w]) + " times)" : "") + "</li>\n";
  }
  h += "</ul>\n";
  return h;
}

}  // namespace hevsize::figures
