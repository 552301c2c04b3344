// Copyright 2026 The hevsize Authors.
//
// The study figures (figures/figures.cc): axis mapping, downsampling counts,
// infeasible classes, the spec's variable ranges, deterministic bytes and XML
// well-formedness (of every figure, the response-surface ones of
// surface_figures_test.cc too).
#include "figures/figures.h"

#include <cmath>
#include <regex>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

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
using test_views::Point;
using test_views::Spec;

TEST(FigureOptionsTest, ValidationNamesTheField) {
  FigureOptions o;
  EXPECT_TRUE(ValidateFigureOptions(o).ok());
  o.width_px = 50;
  EXPECT_THAT(ValidateFigureOptions(o), StatusIs(StatusCode::kInvalidArgument,
                                                 "FigureOptions.width_px = 50 is outside [160, 4000]"));
  o = {};
  o.max_points = 5;
  EXPECT_THAT(ValidateFigureOptions(o), StatusIs(StatusCode::kInvalidArgument, HasSubstr("max_points")));
}

TEST(HistoryFigureTest, MapsEvaluationsOntoTheAxes) {
  const std::string s = HistoryFigure(FiveView());
  EXPECT_THAT(s, HasSubstr("data-figure=\"history\""));
  EXPECT_THAT(s, HasSubstr("data-points=\"5\" data-total=\"5\""));
  EXPECT_EQ(CountSubstring(s, "class=\"pt\""), 4);
  EXPECT_EQ(CountSubstring(s, "class=\"pt infeasible\""), 1);
  // Frame: left 64, width 640 - 64 - 20 = 556, top 40, height 400 - 88 = 312.
  // x(k) = 64 + k * 556/4: x(2) = 342. Objectives 17..20 padded by 6 %:
  // 16.82..20.18, y(v) = 352 - (v - 16.82) * 312/3.36: y(18.5) = 196.
  EXPECT_THAT(s, HasSubstr("cx=\"342.00\" cy=\"196.00\""));
  // The infeasible point sits on the top edge (y = 40 + 5).
  EXPECT_THAT(s, HasSubstr("<circle class=\"pt infeasible\" cx=\"481.00\" cy=\"45.00\""));
  // Best so far: 20 at 0, 19 at 1, 18.5 at 2, 17 at 4, then to the last index.
  EXPECT_THAT(s, HasSubstr("data-series=\"best\""));
  // y(19) = 352 - 2.18 * 312/3.36 = 149.57; y(17) = 335.29.
  EXPECT_THAT(s, HasSubstr("d=\"M64.00 56.71H203.00V149.57H342.00V196.00H620.00V335.29H620.00\""));
  EXPECT_THAT(s, Not(HasSubstr("shown")));  // nothing downsampled
}

TEST(HistoryFigureTest, TheBestSoFarLeavesTheBaselineOut) {
  // A baseline at 16 L/100 km, better than every searched point: the study's
  // best (StudyProgress) is over the searched designs, and so is the line.
  StudyView v = FiveView();
  v.evaluations.insert(v.evaluations.begin(), Point(0, true, 16, 1, 1, v1::STUDY_PHASE_BASELINE));
  for (int k = 0; k < static_cast<int>(v.evaluations.size()); ++k) v.evaluations[k].set_index(k);
  const std::string s = HistoryFigure(v);
  // Objectives 16..20 padded by 6 %: 15.76..20.24, y(v) = 352 - (v - 15.76) * 312/4.48;
  // x(k) = 64 + k * 556/5. The line starts at the first DOE point (k = 1, 20):
  // x = 175.20, y(20) = 56.71; it ends at 17 (k = 5): y(17) = 265.64.
  EXPECT_THAT(s, HasSubstr("d=\"M175.20 56.71H"));
  EXPECT_THAT(s, HasSubstr("V265.64H620.00\""));
}

TEST(HistoryFigureTest, DownsamplesAHundredThousandEvaluations) {
  StudyView v;
  v.spec = Spec();
  for (int k = 0; k < 100000; ++k) {
    // Feasible except every 7th; the objective improves at every 1000th point.
    v.evaluations.push_back(Point(k, k % 7 != 3, 30 - k / 1000 * 0.1, 1, 1, v1::STUDY_PHASE_DOE));
  }
  FigureOptions o;
  o.max_points = 2000;
  const std::string s = HistoryFigure(v, o);
  EXPECT_THAT(s, HasSubstr("data-points=\"2000\" data-total=\"100000\""));
  EXPECT_THAT(s, HasSubstr(">2000 of 100000 shown</text>"));
  EXPECT_EQ(CountSubstring(s, "<circle class=\"pt"), 2000);
  EXPECT_GT(CountSubstring(s, "class=\"pt infeasible\""), 0);
  EXPECT_LT(s.size(), 400000u);  // ~100 bytes a point
}

TEST(HistoryFigureTest, EmptyViewSaysSo) {
  const std::string s = HistoryFigure(StudyView{});
  EXPECT_THAT(s, HasSubstr("data-points=\"0\" data-total=\"0\""));
  EXPECT_THAT(s, HasSubstr(">no evaluation yet</text>"));
}

TEST(FiguresTest, SameInputSameBytes) {
  StudyView v = FiveView();
  AddPlaneSurface(&v);
  EXPECT_EQ(HistoryFigure(v), HistoryFigure(v));
  EXPECT_EQ(ScatterFigure(v, "motorp", "vdscale").value(), ScatterFigure(v, "motorp", "vdscale").value());
  EXPECT_EQ(ResponseContourFigure(v, "motorp", "vdscale").value(), ResponseContourFigure(v, "motorp", "vdscale").value());
  EXPECT_EQ(ParallelCoordinatesFigure(v), ParallelCoordinatesFigure(v));
}

TEST(ScatterFigureTest, MarksInfeasibleAndSplitsByPhase) {
  StudyView v = FiveView();
  const std::string s = ScatterFigure(v, "motorp", "vdscale").value();
  EXPECT_THAT(s, HasSubstr("data-figure=\"scatter\""));
  EXPECT_THAT(s, HasSubstr("data-x=\"motorp\" data-y=\"vdscale\""));
  EXPECT_EQ(CountSubstring(s, "class=\"pt\""), 4);
  EXPECT_EQ(CountSubstring(s, "class=\"pt infeasible\""), 1);
  EXPECT_THAT(s, HasSubstr("data-series=\"doe\""));
  EXPECT_THAT(s, HasSubstr("data-series=\"optimizer\""));
  // No optimum in the view: the best feasible evaluation (index 4) is marked.
  EXPECT_EQ(CountSubstring(s, "class=\"marker optimum\""), 1);
  // x: motorp [0.5, 1.5] padded 4 % -> [0.46, 1.54] over 64..566 (width 640-64-74 = 502):
  // x(1.4) = 64 + 0.94/1.08 * 502 = 500.93.
  EXPECT_THAT(s, HasSubstr("cx=\"500.93\""));
}

TEST(ScatterFigureTest, UnknownVariableIsNamed) {
  EXPECT_THAT(ScatterFigure(FiveView(), "motor", "vdscale"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("x variable 'motor' is not a design variable")));
  EXPECT_THAT(SliceFigure(FiveView(), "bogus"), StatusIs(StatusCode::kInvalidArgument, HasSubstr("'bogus'")));
}

TEST(ParallelCoordinatesFigureTest, OnePolylinePerEvaluation) {
  const std::string s = ParallelCoordinatesFigure(FiveView());
  EXPECT_EQ(CountSubstring(s, "<polyline class=\"pc\""), 4);
  EXPECT_EQ(CountSubstring(s, "<polyline class=\"pc infeasible\""), 1);
  // 9 axes: the 8 variables and the objective; the fixed ones say so.
  EXPECT_EQ(CountSubstring(s, ">(fixed)</text>"), 5);
  EXPECT_THAT(s, HasSubstr(">L/100 km</text>"));
}

// The two tick labels of the parallel-coordinates axis `name` (its ends).
std::pair<std::string, std::string> AxisEnds(const std::string& svg, const std::string& name) {
  const std::regex ends(">" + name + R"(</text>\n<text class="tick"[^>]*>([^<]*)</text>\n<text class="tick"[^>]*>([^<]*)</text>)");
  std::smatch m;
  if (!std::regex_search(svg, m, ends)) return {};
  return {m[1], m[2]};
}

// An unset bound is the model's, as the study reads the spec
// (api::VariablesFromProto): motorp with only upper = 1.2 spans [0.5, 1.2].
TEST(ParallelCoordinatesFigureTest, AnUnsetBoundIsTheModelBound) {
  StudyView v = FiveView();
  EXPECT_EQ(AxisEnds(ParallelCoordinatesFigure(v), "motorp"), std::make_pair(std::string("0.50"), std::string("1.50")));
  EXPECT_EQ(AxisEnds(ParallelCoordinatesFigure(v), "vdscale"), std::make_pair(std::string("0.70"), std::string("1.50")));
  for (v1::VariableSpec& var : *v.spec.mutable_variables()) {
    if (var.name() != "motorp") continue;
    var.set_lower(0);
    var.set_upper(1.2);
  }
  EXPECT_EQ(AxisEnds(ParallelCoordinatesFigure(v), "motorp"), std::make_pair(std::string("0.50"), std::string("1.20")));
  // A spec that does not convert (a repeated name) draws over the model
  // bounds: vdscale 0.7 .. 1.5, i0 2 .. 8 as before, motorp 0.5 .. 1.5.
  v.spec.add_variables()->set_name("motorp");
  EXPECT_EQ(AxisEnds(ParallelCoordinatesFigure(v), "motorp"), std::make_pair(std::string("0.50"), std::string("1.50")));
  EXPECT_EQ(AxisEnds(ParallelCoordinatesFigure(v), "i0"), std::make_pair(std::string("2.0"), std::string("8.0")));
}

TEST(SliceFigureTest, FeasibleAgainstTheVariable) {
  const std::string s = SliceFigure(FiveView(), "vdscale").value();
  EXPECT_EQ(CountSubstring(s, "class=\"pt\""), 4);
  EXPECT_EQ(CountSubstring(s, "class=\"pt infeasible\""), 1);
}

TEST(IterationsFigureTest, CompleteAndRunningViews) {
  StudyView v = FiveView();
  for (int k = 1; k <= 3; ++k) {
    v1::OptimizerIteration it;
    it.set_iteration(k);
    it.set_objective(18 - 0.1 * k);
    it.set_best_objective(18 - 0.1 * k);
    it.set_max_violation(0.01 * (3 - k));
    v.iterations.push_back(it);
  }
  v.iterations_complete = true;
  std::string s = IterationsFigure(v);
  EXPECT_THAT(s, HasSubstr("data-series=\"objective\""));
  EXPECT_THAT(s, HasSubstr("data-series=\"violation\""));
  EXPECT_THAT(s, HasSubstr("data-points=\"9\" data-total=\"3\""));
  EXPECT_THAT(s, Not(HasSubstr("pt clipped")));
  // A penalized step far above the best (100 against 17.9): on the top edge.
  v.iterations[1].set_objective(100);
  s = IterationsFigure(v);
  EXPECT_EQ(CountSubstring(s, "class=\"pt clipped\""), 1);
  // The axis stops at 1.25 x the largest best 17.9 = 22.375.
  EXPECT_THAT(s, HasSubstr("objectives above 22.375 L/100 km (penalized steps) on the top edge"));
  v.iterations_complete = false;
  s = IterationsFigure(v);
  EXPECT_THAT(s, Not(HasSubstr("data-series=\"objective\"")));
  EXPECT_THAT(s, HasSubstr("data-points=\"3\""));
  EXPECT_THAT(s, HasSubstr("running: best so far only"));
}

TEST(ParetoFrontFigureTest, FrontSweepAndTcoOptimum) {
  StudyView v;
  v.kind = v1::STUDY_KIND_PARETO;
  v.has_pareto = true;
  for (int k = 0; k < 3; ++k) {
    v1::ParetoPoint* p = v.pareto.add_front();
    p->set_feasible(true);
    p->set_retail_cost_usd(30000 + 1000 * k);
    p->set_l_per_100km(18 - 0.3 * k);
    p->set_tco_usd(90000 - 100 * k);
  }
  v1::ParetoPoint* sw = v.pareto.add_sweep();
  sw->set_feasible(true);
  sw->set_retail_cost_usd(31500);
  sw->set_l_per_100km(17.9);
  v.pareto.add_sweep()->set_feasible(false);
  v.pareto.set_tco_index(2);
  const std::string s = ParetoFrontFigure(v);
  EXPECT_EQ(CountSubstring(s, "class=\"pt\""), 3);
  EXPECT_EQ(CountSubstring(s, "class=\"pt sweep\""), 1);
  EXPECT_EQ(CountSubstring(s, "class=\"marker optimum\""), 1);
  EXPECT_THAT(s, HasSubstr("least TCO 89800 $"));
  EXPECT_THAT(ParetoFrontFigure(FiveView()), HasSubstr("not a Pareto study"));
  EXPECT_THAT(s, Not(HasSubstr("class=\"gap\"")));
  EXPECT_THAT(s, Not(HasSubstr("not explored")));
}

TEST(ParetoTcoFigureTest, StackedBarsOfRetailFuelAndReplacements) {
  StudyView v;
  v.kind = v1::STUDY_KIND_PARETO;
  v.has_pareto = true;
  // Point 0 replaces its pack (net +3 962.84 $), point 1 outlives the truck
  // (a credit, net -500 $), point 2 has no wear (another profile).
  const double net[] = {3962.84, -500, 0};
  for (int k = 0; k < 3; ++k) {
    v1::ParetoPoint* p = v.pareto.add_front();
    p->set_feasible(true);
    p->set_retail_cost_usd(30000 + 1000 * k);
    p->set_fuel_cost_usd(60000 - 2000 * k);
    p->set_tco_usd(90000 - 1000 * k + net[k]);
    if (k < 2) {
      p->set_battery_life_km(k == 0 ? 300000 : 900000);
      p->mutable_replacement()->set_net_usd(net[k]);
    }
  }
  v.pareto.set_tco_index(1);
  const std::string s = ParetoTcoFigure(v);
  EXPECT_EQ(CountSubstring(s, "class=\"bar\""), 3);
  EXPECT_EQ(CountSubstring(s, "class=\"retail\""), 3);
  EXPECT_EQ(CountSubstring(s, "class=\"fuel\""), 3);
  EXPECT_EQ(CountSubstring(s, "class=\"replacement\""), 1);
  EXPECT_EQ(CountSubstring(s, "class=\"credit\""), 1);
  EXPECT_EQ(CountSubstring(s, "class=\"tco\""), 3);
  EXPECT_THAT(s, HasSubstr("data-replacement=\"3962.84\" data-tco=\"93962.84\" data-life-km=\"3e+05\""));
  EXPECT_THAT(s, HasSubstr("least TCO 88500 $"));  // 90 000 - 1 000 - 500
  EXPECT_THAT(s, HasSubstr("data-points=\"3\""));
  EXPECT_THAT(ParetoTcoFigure(FiveView()), HasSubstr("not a Pareto study"));
  // The front in numbers: the pack life of each point, "-" without one.
  const std::string table = ParetoFrontTableHtml(v);
  EXPECT_EQ(CountSubstring(table, "<tr class=\"row"), 3);
  EXPECT_THAT(table, HasSubstr("<td>3963</td><td>93963</td><td>300000</td>"));
  EXPECT_THAT(table, HasSubstr("<tr class=\"row best\" data-index=\"1\">"));
  EXPECT_THAT(table, HasSubstr("<td>-</td><td>88000</td><td>-</td><td>-</td></tr>"));
}

TEST(WearTableHtmlTest, BaselineBesideOptimumAndDashesWithoutWear) {
  StudyView v;
  EXPECT_THAT(WearTableHtml(v), HasSubstr("class=\"wear empty\""));
  v.has_baseline = v.has_optimum = true;
  v.baseline.set_status(v1::EVALUATION_STATUS_OPTIMAL);
  v.baseline.mutable_wear()->set_battery_life_km(414000);
  v.baseline.mutable_wear()->set_battery_damage_per_100km(100.0 / 414000);
  v.baseline.mutable_replacement()->set_life_years(9.6);
  v.baseline.mutable_replacement()->set_replacements(1);
  v.baseline.mutable_replacement()->set_net_usd(300);
  v.optimum.set_status(v1::EVALUATION_STATUS_OPTIMAL);  // no wear
  const std::string h = WearTableHtml(v);
  EXPECT_EQ(CountSubstring(h, "<tr class=\"row\""), 10);
  EXPECT_THAT(h, HasSubstr("data-name=\"battery_life_km\"><td>pack life</td><td>km</td><td>414000</td><td>-</td>"));
  EXPECT_THAT(h, HasSubstr("data-name=\"battery_life_years\"><td>pack life</td><td>years</td><td>9.60</td><td>-</td>"));
  // 100 / 414 000 of the pack per 100 km = 0.02415 %.
  EXPECT_THAT(h, HasSubstr("<td>%</td><td>0.02415</td>"));
  EXPECT_THAT(h, HasSubstr("data-name=\"replacement_net_usd\"><td>replacements, net (in the TCO)</td><td>$</td>"
                           "<td>300</td><td>-</td>"));
}

TEST(ParetoFrontFigureTest, GapsShadedAndStalledSweepPointsMarked) {
  StudyView v;
  v.kind = v1::STUDY_KIND_PARETO;
  v.has_pareto = true;
  for (int k = 0; k < 2; ++k) {
    v1::ParetoPoint* p = v.pareto.add_front();
    p->set_feasible(true);
    p->set_retail_cost_usd(26688.73 + 3311.27 * k);  // 26 688.73 $, 30 000 $
    p->set_l_per_100km(21 - 0.5 * k);
  }
  v1::ParetoPoint* sw = v.pareto.add_sweep();
  sw->set_feasible(true);
  sw->set_retail_cost_usd(26688.73);
  sw->set_l_per_100km(21);
  sw->set_run_outcome(v1::PARETO_RUN_OUTCOME_STALLED);
  v1::ParetoGap* g = v.pareto.add_gaps();
  g->set_from_usd(26688.73);
  g->set_to_usd(30000);
  g->set_stalled(1);
  v.pareto.set_tco_index(-1);
  const std::string s = ParetoFrontFigure(v);
  EXPECT_EQ(CountSubstring(s, "class=\"gap\""), 1);
  EXPECT_THAT(s, HasSubstr("data-from=\"26688.73\" data-to=\"30000\""));
  EXPECT_THAT(s, HasSubstr("not explored (stalled)"));
  EXPECT_EQ(CountSubstring(s, "class=\"pt sweep stalled\""), 1);
  EXPECT_THAT(s, HasSubstr(">stalled run<"));
}

TEST(Table3HtmlTest, RowsWithChangeAndEscaping) {
  StudyView v;
  v1::Table3Row r;
  r.set_name("l_per_100km");
  r.set_unit("L/100 km");
  r.set_baseline(17.448);
  r.set_optimum(17.085);
  r.set_has_optimum(true);
  v.table3.push_back(r);
  r.set_name("doh <margin>");
  r.set_unit("-");
  r.set_has_optimum(false);
  v.table3.push_back(r);
  const std::string h = Table3Html(v);
  // A row stored before labels and decimals: its name, 4 decimals.
  // 100 (17.085 - 17.448)/17.448 = -2.0805 %.
  EXPECT_THAT(h, HasSubstr("<tr class=\"row\" data-name=\"l_per_100km\"><td>l_per_100km</td><td>L/100 km</td>"
                           "<td>17.4480</td><td>17.0850</td><td>-2.08</td><td></td><td></td></tr>"));
  EXPECT_THAT(h, HasSubstr("<td>doh &lt;margin&gt;</td>"));
  EXPECT_THAT(h, HasSubstr("<td>-</td><td>-</td><td></td><td></td></tr>"));
  EXPECT_THAT(h, HasSubstr("<caption>Table 3 (baseline vs optimum); objective fuel [L/100 km]"));
  EXPECT_THAT(Table3Html(StudyView{}), HasSubstr("no result yet"));
}

TEST(Table3HtmlTest, InfeasibleBaselineMarkersGroupsAndScale) {
  StudyView v;
  v.spec.set_objective(v1::STUDY_OBJECTIVE_TCO);
  v.has_baseline = true;
  v.baseline.set_status(v1::EVALUATION_STATUS_DP_INFEASIBLE);
  v.baseline.set_message("the DP cannot drive stage 12");
  v.has_optimum = true;
  v.optimum.set_status(v1::EVALUATION_STATUS_OPTIMAL);
  v.optimum.set_l_per_100km(17.938);
  v.optimum.set_tco_usd(86780);
  v1::Table3Row t;
  t.set_group("variable"), t.set_name("motor_max_torque_nm"), t.set_label("motor max torque (mot_tor)");
  t.set_unit("N m"), t.set_decimals(0), t.set_baseline(600), t.set_has_optimum(true), t.set_optimum(1200);
  t.set_optimum_marker("upper bound"), t.set_has_scale(true), t.set_baseline_scale(1), t.set_optimum_scale(2);
  t.set_bound("[0.3, 2]");
  v.table3.push_back(t);
  v1::Table3Row f;
  f.set_group("cost"), f.set_name("tco_usd"), f.set_label("TCO"), f.set_unit("$");
  f.set_baseline_missing(true), f.set_baseline_marker("infeasible"), f.set_has_optimum(true), f.set_optimum(86780);
  v.table3.push_back(f);
  const std::string h = Table3Html(v);
  EXPECT_THAT(h, HasSubstr("objective TCO [$]<br/>fuel infeasible -&gt; 17.938 L/100 km, TCO infeasible -&gt; 86 780 $"));
  EXPECT_THAT(h, HasSubstr("<tr class=\"group\"><th colspan=\"7\">variable</th></tr>"));
  // (1200 - 600) / 600 = +100 %.
  EXPECT_THAT(h, HasSubstr("<td>600</td><td>1200 <span class=\"marker\" data-marker=\"upper bound\">upper bound</span>"
                           "</td><td>100.00</td><td>[0.3, 2]</td><td>1 &#8594; 2</td>"));
  EXPECT_THAT(h, HasSubstr("<td><span class=\"marker\" data-marker=\"infeasible\">infeasible</span></td>"
                           "<td>86 780</td><td>-</td>"));
  EXPECT_THAT(h, HasSubstr("<p class=\"table3-note\">baseline infeasible: the DP cannot drive stage 12</p>"));
}

TEST(StudyFigureTest, DispatchesByName) {
  StudyView v = FiveView();
  AddPlaneSurface(&v);
  for (const std::string& name : StudyFigureNames()) {
    auto svg = StudyFigure(v, name, {"motorp", "vdscale", 15});
    ASSERT_TRUE(svg.ok()) << name << ": " << svg.status().ToString();
    EXPECT_THAT(*svg, HasSubstr("data-figure=\"" + name + "\"")) << name;
  }
  EXPECT_EQ(StudyFigure(v, "history").value(), HistoryFigure(v));
  EXPECT_THAT(StudyFigure(v, "pie"), StatusIs(StatusCode::kNotFound, HasSubstr("figure 'pie' is unknown; known figures: history, ")));
  EXPECT_THAT(StudyFigure(v, "effects", {"motorp", "vdscale", 0}),
              StatusIs(StatusCode::kInvalidArgument, "max_terms = 0 is outside [1, 45]"));
  EXPECT_THAT(StudyFigure(v, "slice", {"nope", "vdscale", 15}), StatusIs(StatusCode::kInvalidArgument, HasSubstr("'nope'")));
}

TEST(FiguresTest, CorruptValuesNeverStopTheProgram) {
  // A stored result is trusted, but a dashboard drawing a damaged one must
  // not abort the server: NaN and infinities everywhere still give figures.
  const double nan = std::nan(""), inf = INFINITY;
  StudyView v = FiveView();
  AddPlaneSurface(&v);
  v.evaluations[0].set_l_per_100km(inf);
  v.evaluations[1].mutable_design()->set_motorp(nan);
  v.evaluations[2].mutable_design()->set_vdscale(-inf);
  v.response_surface.mutable_terms(1)->set_coefficient(nan);
  v.response_surface.mutable_pareto(0)->set_effect_percent(inf);
  v1::OptimizerIteration it;
  it.set_iteration(1);
  it.set_objective(inf);
  it.set_best_objective(inf);
  it.set_max_violation(nan);
  v.iterations.push_back(it);
  v.iterations_complete = true;
  v.has_pareto = true;
  v1::ParetoPoint* p = v.pareto.add_front();
  p->set_feasible(true);
  p->set_retail_cost_usd(nan);
  p->set_l_per_100km(inf);
  v.has_optimum = true;
  *v.optimum.mutable_design() = Design(nan, inf, 5);
  const std::string dir = ::hevsize::testing::MakeTempDir();
  std::vector<std::string> files;
  for (const std::string& name : StudyFigureNames()) {
    auto svg = StudyFigure(v, name);
    ASSERT_TRUE(svg.ok()) << name << ": " << svg.status().ToString();
    EXPECT_THAT(*svg, Not(HasSubstr("nan"))) << name;
    files.push_back(::hevsize::testing::WriteFile(dir, name + ".svg", *svg));
  }
  const std::string error = ::hevsize::testing::XmlWellFormedError(files);
  if (error != "python3 is absent") {
    EXPECT_EQ(error, "");
  }
}

TEST(FiguresTest, EveryFigureIsWellFormedXml) {
  StudyView v = FiveView();
  AddPlaneSurface(&v);
  v.has_optimum = true;
  *v.optimum.mutable_design() = Design(1, 1, 5);
  v.table3.push_back(v1::Table3Row());
  const std::string dir = ::hevsize::testing::MakeTempDir();
  std::vector<std::string> files = {
      ::hevsize::testing::WriteFile(dir, "history.svg", HistoryFigure(v)),
      ::hevsize::testing::WriteFile(dir, "scatter.svg", ScatterFigure(v, "motorp", "vdscale").value()),
      ::hevsize::testing::WriteFile(dir, "parallel.svg", ParallelCoordinatesFigure(v)),
      ::hevsize::testing::WriteFile(dir, "slice.svg", SliceFigure(v, "i0").value()),
      ::hevsize::testing::WriteFile(dir, "iterations.svg", IterationsFigure(v)),
      ::hevsize::testing::WriteFile(dir, "effects.svg", EffectsParetoFigure(v)),
      ::hevsize::testing::WriteFile(dir, "contour.svg", ResponseContourFigure(v, "motorp", "vdscale").value()),
      ::hevsize::testing::WriteFile(dir, "contour-doh.svg", DohContourFigure(v).value()),
      ::hevsize::testing::WriteFile(dir, "pareto.svg", ParetoFrontFigure(v)),
      ::hevsize::testing::WriteFile(dir, "empty.svg", HistoryFigure(StudyView{})),
      ::hevsize::testing::WriteFile(dir, "table3.html", "<div>" + Table3Html(v) + "</div>")};
  const std::string error = ::hevsize::testing::XmlWellFormedError(files);
  if (error == "python3 is absent") GTEST_SKIP() << error;
  EXPECT_EQ(error, "");
}

}  // namespace
}  // namespace hevsize::figures
