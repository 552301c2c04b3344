// Copyright 2026 The hevsize Authors.
//
// The files of `hevsize report` (client/report.cc) from hand-built studies:
// which studies are reportable, the file list, inline figures, left-out
// figures with their reason, the fallback to stored rows, same bytes.
#include "client/report.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "api/convert.h"
#include "engine/powertrain/design_variables.h"
#include "tests/test_support.h"

namespace hevsize::client {
namespace {

namespace v1 = hevsize::v1;
using ::hevsize::testing::CountSubstring;
using ::hevsize::testing::StatusIs;
using ::testing::HasSubstr;
using ::testing::Not;

v1::DesignVariables Baseline() { return api::DesignToProto(engine::BaselineDesign()); }

// A finished study: motorp and vdscale free, three evaluations (one
// infeasible), a linear response surface, Table 3.
v1::Study FinishedStudy() {
  v1::Study s;
  s.set_id("st-abc");
  s.set_state(v1::STUDY_STATE_SUCCEEDED);
  s.set_termination(v1::STUDY_TERMINATION_CONVERGED);
  s.set_created_unix_s(1766372069);  // 2025-12-22 02:54:29 UTC
  s.set_finished_unix_s(1766372079);
  v1::StudySpec& spec = *s.mutable_spec();
  spec.set_name("unit");
  spec.add_cycles()->set_name("builtin");
  for (const char* name : {"mot_tor", "mot_spd", "sscale", "bat_num", "bat_ah", "i0"}) {
    v1::VariableSpec* v = spec.add_variables();
    v->set_name(name);
    v->set_fixed(true);
    v->set_value(name == std::string("i0") ? 4.769 : 1);
  }
  for (const char* name : {"motorp", "vdscale"}) {
    v1::VariableSpec* v = spec.add_variables();
    v->set_name(name);
    v->set_lower(0.7);
    v->set_upper(1.3);
  }
  v1::StudyResult& r = *s.mutable_result();
  r.add_free_variables("motorp");
  r.add_free_variables("vdscale");
  for (int k = 0; k < 3; ++k) {
    v1::StudyPoint* p = r.add_evaluations();
    p->set_index(k);
    *p->mutable_design() = Baseline();
    p->mutable_design()->set_motorp(0.8 + 0.2 * k);
    p->set_feasible(k != 1);
    if (k != 1) p->set_l_per_100km(18 - 0.5 * k);
  }
  v1::ResponseSurface& rs = *r.mutable_response_surface();
  rs.set_model(v1::ResponseSurface::MODEL_LINEAR);
  rs.add_variable_names("motorp");
  rs.add_variable_names("vdscale");
  auto term = [&](v1::ResponseTerm* t, const char* name, int i, double b, double pct) {
    t->set_name(name), t->set_i(i), t->set_j(-1), t->set_coefficient(b), t->set_effect_percent(pct);
  };
  term(rs.add_terms(), "1", -1, 17.5, 0);
  term(rs.add_terms(), "motorp", 0, -0.4, 80);
  term(rs.add_terms(), "vdscale", 1, 0.1, 20);
  term(rs.add_pareto(), "motorp", 0, -0.4, 80);
  term(rs.add_pareto(), "vdscale", 1, 0.1, 20);
  *r.mutable_baseline()->mutable_design() = Baseline();
  r.mutable_baseline()->set_status(v1::EVALUATION_STATUS_OPTIMAL);
  r.mutable_baseline()->set_l_per_100km(18);
  *r.mutable_optimum()->mutable_design() = r.evaluations(2).design();
  r.mutable_optimum()->set_status(v1::EVALUATION_STATUS_OPTIMAL);
  r.mutable_optimum()->set_l_per_100km(17);
  r.set_improvement_percent(5.5556);
  v1::Table3Row* row = r.add_table3();
  row->set_name("l_per_100km"), row->set_unit("L/100 km"), row->set_baseline(18), row->set_optimum(17),
      row->set_has_optimum(true);
  return s;
}

ReportDesign Design(const char* name, const v1::DesignVariables& d) {
  ReportDesign out;
  out.name = name;
  *out.evaluation.mutable_design() = d;
  out.evaluation.set_status(v1::EVALUATION_STATUS_OPTIMAL);
  for (int k = 0; k < 20; ++k) {
    v1::TrajectoryPoint* p = out.evaluation.add_trajectory();
    p->set_time_s(k), p->set_speed_mps(k), p->set_gear(1 + k / 5), p->set_soc(0.6);
    p->set_engine_speed_rad_s(120 + k), p->set_engine_torque_nm(300 + 10 * k), p->set_fuel_rate_g_s(1.5);
  }
  return out;
}

std::vector<std::string> Names(const std::vector<ReportFile>& files) {
  std::vector<std::string> out;
  for (const ReportFile& f : files) out.push_back(f.name);
  return out;
}

TEST(CheckReportableTest, FinishedWithResultOnly) {
  v1::Study s = FinishedStudy();
  EXPECT_TRUE(CheckReportable(s).ok());
  s.set_state(v1::STUDY_STATE_RUNNING);
  EXPECT_THAT(CheckReportable(s), StatusIs(StatusCode::kFailedPrecondition,
                                           HasSubstr("study st-abc is RUNNING: a report needs a finished study")));
  s.set_state(v1::STUDY_STATE_FAILED);
  s.clear_result();
  s.set_message("baseline failed");
  EXPECT_THAT(CheckReportable(s), StatusIs(StatusCode::kFailedPrecondition,
                                           HasSubstr("is FAILED without a stored result (baseline failed)")));
}

TEST(BuildReportTest, EveryFigureAsAFileAndInline) {
  std::vector<std::string> notes;
  const v1::Study s = FinishedStudy();
  const auto files = BuildReport(s, {}, {Design("baseline", Baseline()), Design("optimum", s.result().optimum().design())},
                                 ReportOptions(), &notes);
  ASSERT_TRUE(files.ok()) << files.status().ToString();
  EXPECT_THAT(Names(*files), ::testing::ElementsAre("index.html", "cycle.svg", "history.svg", "scatter.svg",
                                                    "parallel.svg", "slice-motorp.svg", "slice-vdscale.svg",
                                                    "iterations.svg", "effects.svg", "contour.svg",
                                                    "design-baseline.svg", "engine-map-baseline.svg",
                                                    "design-optimum.svg", "engine-map-optimum.svg",
                                                    "near-optimal.svg"));
  // i0 is fixed: Fig. 7 (i0 x DOH) is left out, with its reason on the page.
  EXPECT_THAT(notes, ::testing::ElementsAre(
                         "contour-doh: i0 is fixed in this study; the i0 x DOH contour needs it free"));
  const std::string& index = (*files)[0].content;
  EXPECT_THAT(index, HasSubstr("<p class=\"caption\">not drawn: i0 is fixed in this study"));
  for (std::size_t k = 1; k < files->size(); ++k) {
    EXPECT_NE(index.find((*files)[k].content), std::string::npos) << (*files)[k].name << " is inline";
  }
  EXPECT_THAT(index, HasSubstr("<tr><td>created</td><td>2025-12-22 02:54Z</td></tr>"));
  EXPECT_THAT(index, HasSubstr("<tr><td>objective</td><td>fuel [L/100 km]</td></tr>"));
  // (17 - 18) / 18 = -5.56 %; no TCO in the summaries (0): the fuel only.
  EXPECT_THAT(index, HasSubstr("<tr><td>change</td><td>fuel 18.000 -&gt; 17.000 L/100 km (-5.56 %)</td></tr>"));
  EXPECT_THAT(index, HasSubstr("<tr><td>termination</td><td>CONVERGED</td></tr>"));
  EXPECT_THAT(index, HasSubstr("data-name=\"l_per_100km\""));
  EXPECT_THAT(index, Not(HasSubstr("<script")));
  // Same input, same bytes.
  std::vector<std::string> again_notes;
  const auto again = BuildReport(s, {}, {Design("baseline", Baseline()), Design("optimum", s.result().optimum().design())},
                                 ReportOptions(), &again_notes);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ((*again)[0].content, index);
  // The page is well-formed XML too (polyglot).
  const std::string path = ::hevsize::testing::WriteTempFile("index.html", index);
  const std::string xml = ::hevsize::testing::XmlWellFormedError({path});
  if (xml != "python3 is absent") {
    EXPECT_EQ(xml, "");
  }
}

TEST(BuildReportTest, ParetoFrontWithItsMergedCountAndGapsListed) {
  v1::Study s = FinishedStudy();
  s.mutable_spec()->set_kind(v1::STUDY_KIND_PARETO);
  v1::ParetoFront& f = *s.mutable_result()->mutable_pareto();
  f.set_ok(true);
  for (int k = 0; k < 2; ++k) {
    v1::ParetoPoint* p = f.add_front();
    p->set_feasible(true);
    p->set_retail_cost_usd(26688.73 + 3311.27 * k);  // 26 688.73 $, 30 000 $
    p->set_l_per_100km(21 - 0.5 * k);
  }
  f.mutable_counts()->set_points_merged(1);
  v1::ParetoGap* g = f.add_gaps();
  g->set_from_usd(26688.73);
  g->set_to_usd(30000);
  g->set_stalled(2);
  g->set_reason("2 epsilon runs stalled (eps 28500 ... 29000 $)");
  std::vector<std::string> notes;
  const auto files = BuildReport(s, {}, {}, ReportOptions(), &notes);
  ASSERT_TRUE(files.ok()) << files.status().ToString();
  const std::string& index = (*files)[0].content;
  EXPECT_THAT(index, HasSubstr("1 near-duplicate point merged into a neighbour of less fuel."));
  EXPECT_THAT(index, HasSubstr("Not explored (shaded): 26689 ... 30000 $, 2 epsilon runs stalled (eps 28500 ... 29000 $)."));
  EXPECT_THAT(index, HasSubstr("class=\"gap\""));
}

TEST(BuildReportTest, TcoStudyWithAnInfeasibleBaselineNamesTcoAndDollars) {
  v1::Study s = FinishedStudy();
  s.mutable_spec()->set_objective(v1::STUDY_OBJECTIVE_TCO);
  v1::StudyResult& r = *s.mutable_result();
  r.mutable_baseline()->set_status(v1::EVALUATION_STATUS_PERFORMANCE_INFEASIBLE);
  r.mutable_baseline()->set_violations("accel_0_50mph_s = 50 violates <= 45");
  r.mutable_optimum()->set_tco_usd(86780);
  v1::Table3Row& row = *r.mutable_table3(0);
  row.set_group("fuel");
  row.set_baseline(0);
  row.set_baseline_missing(true);
  row.set_baseline_marker("infeasible");
  std::vector<std::string> notes;
  const auto files = BuildReport(s, {}, {}, ReportOptions(), &notes);
  ASSERT_TRUE(files.ok()) << files.status().ToString();
  const std::string& index = (*files)[0].content;
  EXPECT_THAT(index, HasSubstr("<tr><td>objective</td><td>TCO [$]</td></tr>"));
  EXPECT_THAT(index, HasSubstr("fuel infeasible -&gt; 17.000 L/100 km, TCO infeasible -&gt; 86 780 $"));
  EXPECT_THAT(index, HasSubstr("baseline infeasible: accel_0_50mph_s = 50 violates &lt;= 45"));
  // Table 3: the missing baseline is its marker, not 0 and no percent change.
  EXPECT_THAT(index, HasSubstr("<span class=\"marker\" data-marker=\"infeasible\">infeasible</span>"));
  EXPECT_THAT(index, ::testing::Not(HasSubstr("<td>0.000</td>")));
  EXPECT_THAT(index, HasSubstr("objective: TCO [$]"));  // the history chart's axis
}

TEST(BuildReportTest, WithoutTrajectoriesTheDesignFiguresAreNamedAsMissing) {
  std::vector<std::string> notes;
  const auto files = BuildReport(FinishedStudy(), {}, {}, ReportOptions(), &notes);
  ASSERT_TRUE(files.ok());
  // index, cycle (built-in), history, scatter, parallel, 2 slices, iterations,
  // effects, contour (contour-doh is left out: i0 is fixed), near-optimal.
  EXPECT_EQ(files->size(), 11u);
  EXPECT_THAT(notes, ::testing::Contains("design-optimum: the optimum's trajectory was not fetched"));
  EXPECT_THAT(notes, ::testing::Contains("engine-map-baseline: the baseline's trajectory was not fetched"));
}

TEST(BuildReportTest, StoredRowsWhenTheResultHoldsNoEvaluations) {
  v1::Study s = FinishedStudy();
  s.mutable_result()->clear_evaluations();
  std::vector<v1::DesignEvaluation> rows(5);
  for (int k = 0; k < 5; ++k) {
    *rows[k].mutable_design() = Baseline();
    rows[k].set_status(k == 0 ? v1::EVALUATION_STATUS_PERFORMANCE_INFEASIBLE : v1::EVALUATION_STATUS_OPTIMAL);
    rows[k].set_l_per_100km(18 - 0.1 * k);
  }
  std::vector<std::string> notes;
  const auto files = BuildReport(s, rows, {}, ReportOptions(), &notes);
  ASSERT_TRUE(files.ok());
  EXPECT_THAT((*files)[0].content, HasSubstr("<td>5 (stored rows: the result holds none)</td>"));
  EXPECT_EQ((*files)[2].name, "history.svg");
  EXPECT_THAT((*files)[2].content, HasSubstr("data-points=\"5\" data-total=\"5\""));
  EXPECT_EQ(CountSubstring((*files)[2].content, "class=\"pt infeasible\""), 1);
}

TEST(BuildReportTest, BadOptionsAndUnreportableStudies) {
  std::vector<std::string> notes;
  ReportOptions o;
  o.max_points = 3;
  EXPECT_THAT(BuildReport(FinishedStudy(), {}, {}, o, &notes),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("max_points = 3")));
  v1::Study queued = FinishedStudy();
  queued.set_state(v1::STUDY_STATE_QUEUED);
  EXPECT_THAT(BuildReport(queued, {}, {}, ReportOptions(), &notes),
              StatusIs(StatusCode::kFailedPrecondition, HasSubstr("is QUEUED")));
}


}  // namespace
}  // namespace hevsize::client
