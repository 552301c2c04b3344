// Copyright 2026 The hevsize Authors.
//
// The pieces that the study figures share (figures.cc, which defines them,
// and surface_figures.cc): the plot frame, a view's design variables and
// their ranges, the optimum and its marker. Internal to hevsize_figures.
#ifndef HEVSIZE_FIGURES_FIGURE_PARTS_H_
#define HEVSIZE_FIGURES_FIGURE_PARTS_H_

#include <string>

#include "engine/common/status.h"
#include "figures/figures.h"
#include "figures/svg.h"
#include "hevsize/v1/sizing_service.pb.h"

namespace hevsize::figures::internal {

// The style of an infeasible point: a hollow red ring.
inline constexpr const char* kInfeasibleStyle = R"(fill="none" stroke="#d62728" stroke-width="1.2")";

// The plot frame of a figure with the usual margins; `right_axis` leaves
// room for a second axis or a colour bar.
Frame PlotFrame(const FigureOptions& o, bool right_axis, double left = 64);

// A variable's index in canonical order, or -1.
int VariableIndex(const std::string& name);
// INVALID_ARGUMENT: the `role` argument ("x variable") names no design variable.
Status UnknownVariable(const char* role, const std::string& name);
// Design variable `index` (canonical order) of a design (api::DesignValue).
double VariableValue(const hevsize::v1::DesignVariables& d, int index);
// "motorp [-] (scale)", "i0 [-] (final drive)": an axis label.
std::string VariableLabel(int index);

// A variable's range in the study: the spec's [lower, upper] when free,
// [value, value] when fixed, else the model bounds.
struct VariableRange {
  double lower = 0, upper = 0;
  bool fixed = false;
};
// The spec's variables as the study reads them (api::VariablesFromProto); a
// spec that does not convert (a damaged row) draws over the model bounds.
VariableRange RangeOf(const hevsize::v1::StudySpec& spec, int index);

// ` name="value"`, the value escaped.
std::string Attr(const char* name, const std::string& value);

// The optimum (or, without one, the best feasible evaluation) of a view;
// false when there is neither.
bool BestDesign(const StudyView& view, hevsize::v1::DesignVariables* out);
// The marker of the optimum ("optimum", a black ring) or of the baseline
// (any other kind, a grey square) at (x, y).
void Marker(SvgWriter* svg, double x, double y, const char* kind);

}  // namespace hevsize::figures::internal

#endif  // HEVSIZE_FIGURES_FIGURE_PARTS_H_
