// Copyright 2026 The hevsize Authors.
//
// The response-surface figures (figures/surface_figures.cc): the effects
// chart's bars, the contours of an analytic surface (a plane), the i0 x DOH
// contour's axis from the engine's degree of hybridization, and the
// arguments they refuse.
#include <regex>
#include <string>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "figures/figures.h"
#include "tests/figures/study_views.h"
#include "tests/test_support.h"

namespace hevsize::figures {
namespace {

namespace v1 = hevsize::v1;
using ::hevsize::testing::CountSubstring;
using ::hevsize::testing::StatusIs;
using ::testing::HasSubstr;
using ::testing::Not;
using test_views::AddPlaneSurface;
using test_views::Design;
using test_views::FiveView;

TEST(EffectsParetoFigureTest, BarsByEffectWithOther) {
  StudyView v = FiveView();
  AddPlaneSurface(&v);
  std::string s = EffectsParetoFigure(v);
  EXPECT_EQ(CountSubstring(s, "<rect class=\"bar\""), 3);
  // Frame left 120, width 640 - 140 = 500: 57.14 % is 285.71 px.
  EXPECT_THAT(s, HasSubstr("width=\"285.71\""));
  EXPECT_THAT(s, HasSubstr("data-term=\"vdscale\""));
  s = EffectsParetoFigure(v, 2);
  EXPECT_THAT(s, HasSubstr("data-term=\"other (1 terms)\""));
  EXPECT_THAT(s, HasSubstr("data-points=\"3\" data-total=\"3\""));
  EXPECT_THAT(EffectsParetoFigure(FiveView()), HasSubstr("the response surface is fitted when the study finishes"));
}

// The pixel coordinates of the first contour path of `svg` whose
// data-level is `level` (as written), as (x, y) pairs.
std::vector<std::pair<double, double>> ContourPoints(const std::string& svg, const std::string& level) {
  std::vector<std::pair<double, double>> out;
  const std::string tag = "data-level=\"" + level + "\"";
  const std::size_t at = svg.find(tag);
  if (at == std::string::npos) return out;
  const std::size_t start = svg.rfind("<path", at);
  const std::string path = svg.substr(start, at - start);
  const std::regex num(R"([ML](-?[0-9.]+) (-?[0-9.]+))");
  for (auto it = std::sregex_iterator(path.begin(), path.end(), num); it != std::sregex_iterator(); ++it) {
    out.push_back({std::stod((*it)[1]), std::stod((*it)[2])});
  }
  return out;
}

TEST(ResponseContourFigureTest, IsoLinesOfAPlane) {
  StudyView v = FiveView();
  AddPlaneSurface(&v);
  v.has_optimum = true;
  *v.optimum.mutable_design() = Design(1, 1.1, 5);  // z_i0 = 2 (5 - 2)/6 - 1 = 0
  FigureOptions o;
  o.grid = 21;
  o.contour_levels = 4;
  const std::string s = ResponseContourFigure(v, "motorp", "vdscale", o).value();
  // y = 10 + z_m + 2 z_v (+ 0.5 * 0) over [-1, 1]^2: 7..13; levels at
  // 7 + (k + 0.5) * 6/4 = 7.75, 9.25, 10.75, 12.25.
  EXPECT_THAT(s, HasSubstr("data-points=\"4\""));
  const auto pts = ContourPoints(s, "9.25");
  ASSERT_FALSE(pts.empty());
  // Frame: left 64, width 556, top 40, height 312. z_m = 2 (px - 64)/556 - 1,
  // z_v = 2 (352 - py)/312 - 1; on the line z_m + 2 z_v = -0.75 (to the
  // 0.01 px rounding of the coordinates).
  for (const auto& [px, py] : pts) {
    const double zm = 2 * (px - 64) / 556 - 1, zv = 2 * (352 - py) / 312 - 1;
    EXPECT_NEAR(zm + 2 * zv, -0.75, 2e-4) << px << " " << py;
  }
  EXPECT_EQ(CountSubstring(s, "class=\"marker optimum\""), 1);
  EXPECT_GT(CountSubstring(s, "<rect class=\"cell\""), 0);
  EXPECT_EQ(CountSubstring(s, "class=\"pt infeasible\""), 1);
}

TEST(ResponseContourFigureTest, ArgumentsAreChecked) {
  StudyView v = FiveView();
  AddPlaneSurface(&v);
  EXPECT_THAT(ResponseContourFigure(v, "motorp", "motorp"), StatusIs(StatusCode::kInvalidArgument, HasSubstr("both 'motorp'")));
  EXPECT_THAT(ResponseContourFigure(v, "bat_ah", "motorp"), StatusIs(StatusCode::kInvalidArgument, HasSubstr("'bat_ah' is fixed")));
  // Without a surface: a valid figure that says why it is empty.
  const std::string s = ResponseContourFigure(FiveView(), "motorp", "vdscale").value();
  EXPECT_THAT(s, HasSubstr("data-points=\"0\""));
  EXPECT_THAT(s, HasSubstr("fitted when the study finishes"));
}

TEST(DohContourFigureTest, DohThroughMotorPower) {
  StudyView v = FiveView();
  AddPlaneSurface(&v);
  v.has_optimum = true;
  *v.optimum.mutable_design() = Design(1, 1, 5);
  const std::string s = DohContourFigure(v).value();
  EXPECT_THAT(s, HasSubstr("data-figure=\"contour-doh\""));
  EXPECT_GT(CountSubstring(s, "class=\"contour\""), 0);
  // At vdscale 1 (P_e = 155 kW, Mt Ms = 600 N m * 251.33 rad/s = 150.8 kW):
  // motorp 0.5 -> 47 kW, DOH 47/202 = 0.2327; motorp 1.5 -> 141 kW < 150.8 kW,
  // DOH 141/296 = 0.4764: the y axis spans [0.2327, 0.4764], ticks 0.25 .. 0.45.
  EXPECT_THAT(s, HasSubstr(">0.25</text>"));
  EXPECT_THAT(s, HasSubstr(">0.45</text>"));
  EXPECT_THAT(s, Not(HasSubstr(">0.50</text>")));
  EXPECT_EQ(CountSubstring(s, "class=\"marker optimum\""), 1);
}

TEST(DohContourFigureTest, ATorqueLimitedMotorCapsTheDoh) {
  StudyView v = FiveView();
  AddPlaneSurface(&v);
  v.has_optimum = true;
  v1::DesignVariables d = Design(1, 1, 5);
  d.set_mot_tor(0.5);
  *v.optimum.mutable_design() = d;
  const std::string s = DohContourFigure(v).value();
  // Mt Ms = 300 N m * 251.33 rad/s = 75.40 kW, P_e = 155 kW: motorp 0.5 ->
  // 47 kW, DOH 47/202 = 0.2327; motorp 1.5 -> min(141, 75.40) kW, DOH
  // 75.40/230.40 = 0.3273 (not 141/296 = 0.4764): ticks 0.24 .. 0.32.
  EXPECT_THAT(s, HasSubstr(">0.24</text>"));
  EXPECT_THAT(s, HasSubstr(">0.32</text>"));
  EXPECT_THAT(s, Not(HasSubstr(">0.34</text>")));
  EXPECT_THAT(s, Not(HasSubstr(">0.45</text>")));
  // The optimum (motorp 1: 94 kW, capped to 75.40 kW) is at the top of the
  // DOH axis, the frame's top edge (y = 40).
  EXPECT_THAT(s, HasSubstr("cy=\"40.00\" r=\"7.00\""));
}

}  // namespace
}  // namespace hevsize::figures
