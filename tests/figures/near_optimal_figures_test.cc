// Copyright 2026 The hevsize Authors.
//
// The near-optimal set's figure and table, the multi-start table and the
// warnings list (figures/near_optimal_figures.cc) on a hand-made view: two
// variables (mot_spd with no effect, i0), two starts, three warnings.
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "figures/figures.h"
#include "hevsize/v1/sizing_service.pb.h"
#include "tests/test_support.h"

namespace hevsize::figures {
namespace {

namespace v1 = hevsize::v1;
using ::testing::HasSubstr;
using ::testing::Not;

StudyView RobustView() {
  StudyView view;
  view.finished = true;
  view.spec.set_objective(v1::STUDY_OBJECTIVE_FUEL);
  v1::NearOptimalSet& n = view.near_optimal;
  n.set_available(true);
  n.set_unit("L/100 km");
  n.set_delta_percent(0.25);
  n.set_grid_error(0.0117);
  n.set_tolerance(0.0426);
  n.set_threshold(17.081);
  for (int m : {5, 2, 9}) n.add_members(m);
  v1::NearOptimalVariable* a = n.add_variables();
  a->set_name("mot_spd");
  a->set_bound_lower(0.9);
  a->set_bound_upper(2.0);
  a->set_lower(1.209);
  a->set_upper(2.0);
  a->set_optimum(1.2959);
  a->set_recommended(1.2959);
  a->set_sensitivity_known(true);
  a->set_zero_sensitivity(true);
  v1::NearOptimalVariable* b = n.add_variables();
  b->set_name("i0");
  b->set_bound_lower(2);
  b->set_bound_upper(8);
  b->set_lower(2);
  b->set_upper(3.714);
  b->set_optimum(3.4496);
  b->set_recommended(3.2);
  b->set_sensitivity_known(true);
  b->set_sensitivity(0.0586);
  n.mutable_recommended()->mutable_cost()->set_retail_usd(33348);
  n.mutable_recommended()->set_l_per_100km(17.0638);
  view.has_optimum = true;
  view.optimum.mutable_cost()->set_retail_usd(34776);
  view.optimum.set_l_per_100km(17.0384);
  // Two starts: the baseline (point 0) and a DOE point (1).
  view.has_baseline = true;
  view.baseline.set_l_per_100km(17.4594);
  for (int k = 0; k < 2; ++k) {
    v1::StudyPoint p;
    p.set_index(k);
    p.set_phase(k == 0 ? v1::STUDY_PHASE_BASELINE : v1::STUDY_PHASE_DOE);
    p.set_feasible(true);
    p.set_l_per_100km(k == 0 ? 17.4594 : 17.5142);
    view.evaluations.push_back(p);
    v1::StudyStart st;
    st.set_start(k + 1);
    st.set_start_evaluation(k);
    st.mutable_end()->set_l_per_100km(k == 0 ? 17.1893 : 17.0384);
    st.set_termination(v1::STUDY_TERMINATION_CONVERGED);
    st.set_message("NLopt FTOL_REACHED");
    st.set_iterations(k == 0 ? 8 : 21);
    st.set_evaluations(k == 0 ? 141 : 352);
    st.set_best(k == 1);
    view.starts.push_back(st);
  }
  view.warnings = {"grid noise <a>", "fewer starts", "grid noise <a>"};
  return view;
}

TEST(NearOptimalFigureTest, OneBarPerVariableTheOptimumAndTheRecommendedDesign) {
  const std::string svg = NearOptimalFigure(RobustView());
  EXPECT_THAT(svg, HasSubstr("data-figure=\"near-optimal\""));
  EXPECT_THAT(svg, HasSubstr("data-points=\"2\""));
  EXPECT_EQ(testing::CountSubstring(svg, "class=\"bar\""), 2);
  EXPECT_EQ(testing::CountSubstring(svg, "class=\"marker optimum\""), 2);
  EXPECT_EQ(testing::CountSubstring(svg, "class=\"marker recommended\""), 2);
  EXPECT_THAT(svg, HasSubstr("mot_spd (no effect)"));
  EXPECT_THAT(svg, HasSubstr("data-lower=\"1.209\" data-upper=\"2\""));
  EXPECT_THAT(svg, HasSubstr("3 designs within 0.0426 L/100 km of the optimum"));
  const std::string path = testing::WriteTempFile("near-optimal.svg", svg);
  const std::string xml = testing::XmlWellFormedError({path});
  if (xml != "python3 is absent") EXPECT_EQ(xml, "");
}

TEST(NearOptimalFigureTest, WithoutASetTheFigureSaysSo) {
  const std::string svg = NearOptimalFigure(StudyView());
  EXPECT_THAT(svg, HasSubstr("data-points=\"0\""));
  EXPECT_THAT(svg, HasSubstr("no near-optimal set (no feasible design)"));
}

TEST(NearOptimalTableHtmlTest, RangesSensitivitiesFlagsAndTheRecommendedDesign) {
  const std::string h = NearOptimalTableHtml(RobustView());
  EXPECT_THAT(h, HasSubstr("<caption>3 feasible designs within 0.0426 L/100 km of the optimum (max of the grid error "
                           "0.0117 L/100 km and 0.25 %): objective at most 17.0810 L/100 km"));
  EXPECT_THAT(h, HasSubstr("<tr class=\"row zero\" data-name=\"mot_spd\"><td>mot_spd</td><td>0.900 – 2.000</td>"
                           "<td>1.209 – 2.000</td><td>1.2959</td><td>1.2959</td><td>0.00000</td>"
                           "<td>no effect: its value is arbitrary</td></tr>"));
  EXPECT_THAT(h, HasSubstr("<td>0.05860</td><td></td></tr>"));
  EXPECT_THAT(h, HasSubstr("retail 33348 $, 17.0638 L/100 km (the optimum: retail 34776 $, 17.0384 L/100 km)"));
  EXPECT_THAT(NearOptimalTableHtml(StudyView()), HasSubstr("no near-optimal set"));
}

TEST(StartsTableHtmlTest, EachStartFromAndToAndTheBestMarked) {
  const std::string h = StartsTableHtml(RobustView());
  EXPECT_THAT(h, HasSubstr("<tr class=\"row\" data-start=\"1\"><td>1</td><td>17.4594 L/100 km</td>"
                           "<td>17.1893 L/100 km</td><td title=\"NLopt FTOL_REACHED\">CONVERGED</td><td>8</td>"
                           "<td>141</td><td></td></tr>"));
  EXPECT_THAT(h, HasSubstr("<tr class=\"row best\" data-start=\"2\"><td>2</td><td>17.5142 L/100 km</td>"
                           "<td>17.0384 L/100 km</td>"));
  EXPECT_THAT(h, HasSubstr("<td>the optimum</td>"));
  EXPECT_THAT(StartsTableHtml(StudyView()), HasSubstr("no optimizer start"));
}

TEST(WarningsHtmlTest, IdenticalWarningsOnceWithTheirCountAndEscaped) {
  const std::string h = WarningsHtml(RobustView());
  EXPECT_EQ(h, "<ul class=\"warnings\">\n<li>grid noise &lt;a&gt; (2 times)</li>\n<li>fewer starts</li>\n</ul>\n");
  EXPECT_THAT(WarningsHtml(StudyView()), HasSubstr("no warnings"));
  EXPECT_THAT(h, Not(HasSubstr("<a>")));
}

}  // namespace
}  // namespace hevsize::figures
