// Copyright 2026 The hevsize Authors.
//
// Unit tests of client/render.h: progress line, CSV, text and JSON of replies.
#include "client/render.h"

#include "client/commands.h"
#include "api/convert.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <set>
#include <sstream>

namespace hevsize::client {
namespace {

namespace v1 = hevsize::v1;
using ::testing::HasSubstr;
using ::testing::StartsWith;

// ---------------------------------------------------------------------------
// Progress line

v1::StudyProgress Progress(v1::StudyPhase phase, int iteration, int done, int planned) {
  v1::StudyProgress p;
  p.set_phase(phase);
  p.set_iteration(iteration);
  p.set_done(done);
  p.set_planned(planned);
  p.set_elapsed_s(62);
  p.set_remaining_s(192);
  return p;
}

TEST(FormatDuration, Units) {
  EXPECT_EQ(FormatDuration(0), "0s");
  EXPECT_EQ(FormatDuration(42.4), "42s");
  EXPECT_EQ(FormatDuration(59.6), "1m00s");
  EXPECT_EQ(FormatDuration(192), "3m12s");
  EXPECT_EQ(FormatDuration(3725), "1h02m");
  EXPECT_EQ(FormatDuration(-1), "--");
  EXPECT_EQ(FormatDuration(std::nan("")), "--");
}

TEST(FormatProgressLine, DoeWithBest) {
  v1::StudyProgress p = Progress(v1::STUDY_PHASE_DOE, 0, 20, 40);
  p.set_has_best(true);
  p.set_best_l_per_100km(31.5234);
  EXPECT_EQ(FormatProgressLine(p, v1::STUDY_STATE_RUNNING),
            "DOE         [########--------]   20/40    best 31.523 L/100 km  ETA 3m12s");
}

TEST(FormatProgressLine, OptimizerWithoutBestAndNothingDone) {
  EXPECT_EQ(FormatProgressLine(Progress(v1::STUDY_PHASE_OPTIMIZER, 3, 130, 600), v1::STUDY_STATE_RUNNING),
            "optimizer 3 [###-------------]  130/600   best --  ETA 3m12s");
  EXPECT_EQ(FormatProgressLine(Progress(v1::STUDY_PHASE_BASELINE, 0, 0, 0), v1::STUDY_STATE_RUNNING),
            "baseline    [----------------]    0/0     best --  ETA --");
}

TEST(FormatProgressLine, QueuedFinishedAndOverfull) {
  EXPECT_EQ(FormatProgressLine(Progress(v1::STUDY_PHASE_UNSPECIFIED, 0, 0, 0), v1::STUDY_STATE_QUEUED), "queued");
  v1::StudyProgress p = Progress(v1::STUDY_PHASE_FINAL_CHECK, 7, 130, 130);
  p.set_has_best(true);
  p.set_best_l_per_100km(28.9);
  EXPECT_EQ(FormatProgressLine(p, v1::STUDY_STATE_SUCCEEDED),
            "SUCCEEDED   [################]  130/130   best 28.900 L/100 km  in 1m02s");
  // The optimizer's plan is an upper bound; more done than planned fills the bar.
  const std::string over = FormatProgressLine(Progress(v1::STUDY_PHASE_OPTIMIZER, 12, 700, 600), v1::STUDY_STATE_RUNNING);
  EXPECT_THAT(over, HasSubstr("[################]  700/600"));
}

TEST(FormatProgressLine, FitsEightyColumns) {
  v1::StudyProgress p = Progress(v1::STUDY_PHASE_OPTIMIZER, 999, 99999, 99999);
  p.set_has_best(true);
  p.set_best_l_per_100km(123.456);
  p.set_remaining_s(100 * 3600);
  EXPECT_LE(FormatProgressLine(p, v1::STUDY_STATE_RUNNING).size(), 80u);
  p.set_objective(v1::STUDY_OBJECTIVE_TCO);
  p.set_objective_unit("$");
  p.set_best_objective(12345678);
  EXPECT_LE(FormatProgressLine(p, v1::STUDY_STATE_RUNNING).size(), 80u);
}

// ---------------------------------------------------------------------------
// CSV export

v1::ListEvaluationsResponse HandMadeResponse() {
  v1::ListEvaluationsResponse r;
  v1::DesignEvaluation* a = r.add_evaluations();
  a->set_key("ab12");
  a->set_status(v1::EVALUATION_STATUS_OPTIMAL);
  v1::DesignVariables* d = a->mutable_design();
  d->set_mot_tor(1.63);
  d->set_mot_spd(1);
  d->set_motorp(0.883);
  d->set_vdscale(1.05);
  d->set_sscale(1);
  d->set_bat_num(1.26);
  d->set_bat_ah(0.5);
  d->set_i0(3.3);
  a->set_l_per_100km(28.934);
  a->set_fuel_g(3571.25);
  a->set_cache_hit(true);
  a->set_compute_s(0.1);

  v1::DesignEvaluation* b = r.add_evaluations();
  b->set_key("cd34");
  b->set_status(v1::EVALUATION_STATUS_PERFORMANCE_INFEASIBLE);
  v1::DesignVariables* e = b->mutable_design();
  e->set_mot_tor(0.3);
  e->set_mot_spd(0.9);
  e->set_motorp(0.5);
  e->set_vdscale(0.7);
  e->set_sscale(0.9);
  e->set_bat_num(0.5);
  e->set_bat_ah(0.5);
  e->set_i0(2);
  b->set_message("top_speed_mph = 41.2 < 50, \"slow\"");
  b->set_compute_s(0.002);
  r.set_next_page_token("");
  return r;
}

// ---------------------------------------------------------------------------
// Text and JSON

// LookupText: one line per design with its status, fuel, mass, retail price
// and TCO (the last only with a fuel figure), and the count found.
TEST(LookupText, FoundAndMissingDesignsWithMassAndCost) {
  const v1::DesignVariables d = api::DesignToProto(engine::DesignVariables{});  // the baseline
  v1::LookupDesignsResponse r;
  v1::DesignEvaluation* a = r.add_evaluations();
  *a->mutable_design() = d;
  a->set_status(v1::EVALUATION_STATUS_OPTIMAL);
  a->set_l_per_100km(17.4594);
  a->set_fuel_g(2156.12);
  a->set_vehicle_mass_kg(16000);
  a->mutable_cost()->set_retail_usd(21450.4);
  a->set_tco_usd(143210.6);
  a->set_key("k1");
  r.add_found(true);
  v1::DesignEvaluation* b = r.add_evaluations();
  *b->mutable_design() = d;
  b->set_vehicle_mass_kg(18680);
  b->mutable_cost()->set_retail_usd(40000);
  r.add_found(false);
  const std::string text = LookupText({d, d}, r);
  EXPECT_THAT(text, HasSubstr("  found  OPTIMAL  17.459 L/100 km  2156.1 g  16000 kg  retail 21450 $  TCO 143211 $  key k1\n"));
  EXPECT_THAT(text, HasSubstr("  not found  18680 kg  retail 40000 $\n"));
  EXPECT_THAT(text, HasSubstr("found 1 of 2\n"));
}

TEST(StudyStatusText, RunningAndFinishedWithTable3) {
  v1::Study s;
  s.set_id("st-1");
  s.mutable_spec()->set_name("demo");
  s.set_state(v1::STUDY_STATE_RUNNING);
  *s.mutable_progress() = Progress(v1::STUDY_PHASE_OPTIMIZER, 3, 50, 600);
  s.mutable_progress()->set_cache_hits(7);
  std::string text = StudyStatusText(s);
  EXPECT_THAT(text, HasSubstr("study        st-1  (demo)\n"));
  EXPECT_THAT(text, HasSubstr("state        RUNNING\n"));
  EXPECT_THAT(text, HasSubstr("phase        OPTIMIZER, iteration 3\n"));
  EXPECT_THAT(text, HasSubstr("50 done of 600 planned (7 cache hits"));
  EXPECT_THAT(text, HasSubstr("ETA          3m12s\n"));
  EXPECT_THAT(text, ::testing::Not(HasSubstr("Table 3")));

  s.set_state(v1::STUDY_STATE_SUCCEEDED);
  s.set_termination(v1::STUDY_TERMINATION_CONVERGED);
  v1::DesignEvaluation* b = s.mutable_baseline();
  b->set_status(v1::EVALUATION_STATUS_OPTIMAL);
  b->mutable_design()->set_i0(4.769);
  b->set_fuel_g(4000);
  b->set_l_per_100km(32.5);
  v1::DesignEvaluation* o = s.mutable_optimum();
  o->set_status(v1::EVALUATION_STATUS_OPTIMAL);
  o->mutable_design()->set_i0(3.3);
  o->set_fuel_g(3600);
  o->set_l_per_100km(29.25);
  s.set_improvement_percent(10);
  // The rows come from result.table3 (api::Table3Rows); a hand-made one here.
  v1::Table3Row* row = s.mutable_result()->add_table3();
  row->set_group("variable");
  row->set_name("final_drive_ratio");
  row->set_label("final drive ratio (i0)");
  row->set_unit("-");
  row->set_decimals(3);
  row->set_baseline(4.769);
  row->set_has_optimum(true);
  row->set_optimum(3.3);
  row->set_optimum_marker("lower bound");
  text = StudyStatusText(s);
  EXPECT_THAT(text, HasSubstr("termination  CONVERGED\n"));
  EXPECT_THAT(text, ::testing::Not(HasSubstr("ETA")));
  EXPECT_THAT(text, HasSubstr("Table 3 (baseline vs optimum); objective fuel [L/100 km]\n"));
  // (29.25 - 32.5) / 32.5 = -10 %.
  EXPECT_THAT(text, HasSubstr("  fuel 32.500 -> 29.250 L/100 km (-10.00 %)\n"));
  EXPECT_THAT(text, ::testing::ContainsRegex("final drive ratio \\(i0\\) +- +4.769 +3.300 \\[lower bound\\] +-30.80 %"));
}

TEST(StudyStatusText, TcoStudyWithInfeasibleBaseline) {
  v1::Study s;
  s.set_id("st-2");
  s.set_state(v1::STUDY_STATE_SUCCEEDED);
  s.mutable_spec()->set_objective(v1::STUDY_OBJECTIVE_TCO);
  v1::StudyProgress* p = s.mutable_progress();
  p->set_has_best(true);
  p->set_best_l_per_100km(17.938);
  p->set_best_objective(86780.4);
  p->set_objective(v1::STUDY_OBJECTIVE_TCO);
  p->set_objective_unit("$");
  v1::DesignEvaluation* b = s.mutable_baseline();
  b->set_status(v1::EVALUATION_STATUS_PERFORMANCE_INFEASIBLE);
  b->set_violations("accel_0_50mph_s = 50 violates <= 45");
  v1::DesignEvaluation* o = s.mutable_optimum();
  o->set_status(v1::EVALUATION_STATUS_OPTIMAL);
  o->set_l_per_100km(17.938);
  o->set_tco_usd(86780.4);
  v1::Table3Row* row = s.mutable_result()->add_table3();
  row->set_group("fuel");
  row->set_name("l_per_100km");
  row->set_label("fuel");
  row->set_unit("L/100 km");
  row->set_decimals(3);
  row->set_baseline_missing(true);
  row->set_baseline_marker("infeasible");
  row->set_has_optimum(true);
  row->set_optimum(17.938);
  const std::string text = StudyStatusText(s);
  EXPECT_THAT(text, HasSubstr("best         TCO 86 780 $, fuel 17.938 L/100 km"));
  EXPECT_THAT(text, HasSubstr("objective TCO [$]"));
  EXPECT_THAT(text, HasSubstr("fuel infeasible -> 17.938 L/100 km, TCO infeasible -> 86 780 $\n"));
  EXPECT_THAT(text, ::testing::ContainsRegex("fuel +L/100 km +\\[infeasible\\] +17.938\n"));
  EXPECT_THAT(text, HasSubstr("baseline infeasible: accel_0_50mph_s = 50 violates <= 45\n"));
  EXPECT_THAT(text, ::testing::Not(HasSubstr("0.000 ->")));
  EXPECT_THAT(text, ::testing::Not(HasSubstr("%)")));
}

TEST(StudiesTable, NamesTheObjectiveAndItsUnit) {
  std::vector<v1::Study> studies(2);
  studies[0].set_id("st-tco");
  studies[0].mutable_progress()->set_has_best(true);
  studies[0].mutable_progress()->set_best_l_per_100km(17.938);
  studies[0].mutable_progress()->set_best_objective(86780);
  studies[0].mutable_progress()->set_objective(v1::STUDY_OBJECTIVE_TCO);
  studies[0].mutable_progress()->set_objective_unit("$");
  studies[1].set_id("st-fuel");
  studies[1].mutable_progress()->set_has_best(true);
  studies[1].mutable_progress()->set_best_l_per_100km(17.44);
  studies[1].mutable_progress()->set_best_objective(17.44);
  studies[1].mutable_progress()->set_objective(v1::STUDY_OBJECTIVE_FUEL);
  studies[1].mutable_progress()->set_objective_unit("L/100 km");
  const std::string out = StudiesTable(studies);
  EXPECT_THAT(out, HasSubstr("BEST (OBJECTIVE)"));
  EXPECT_THAT(out, HasSubstr("TCO 86 780 $"));
  EXPECT_THAT(out, HasSubstr("fuel 17.440 L/100 km"));
  EXPECT_THAT(FormatProgressLine(studies[0].progress(), v1::STUDY_STATE_RUNNING), HasSubstr("best TCO 86 780 $"));
}

TEST(EvaluationText, ConstraintsAndUnreachable) {
  v1::DesignEvaluation e = HandMadeResponse().evaluations(0);
  v1::ConstraintValue* c = e.add_constraints();
  c->set_name("accel_0_50mph_s");
  c->set_unit("s");
  c->set_value(1e300);
  c->set_bound(45);
  c->set_ok(false);
  const std::string text = EvaluationText(e);
  EXPECT_THAT(text, HasSubstr("status       OPTIMAL\n"));
  EXPECT_THAT(text, HasSubstr("fuel         28.934 L/100 km, 3571.2 g\n"));
  EXPECT_THAT(text, HasSubstr("accel_0_50mph_s [s]"));
  EXPECT_THAT(text, HasSubstr("unreachable / 45"));
  EXPECT_THAT(text, HasSubstr("VIOLATED"));
  EXPECT_THAT(text, HasSubstr("cache hit    yes\n"));
}

TEST(EvaluationText, MassCostAndPerCycleLines) {
  v1::DesignEvaluation e = HandMadeResponse().evaluations(0);
  e.clear_cycles();
  e.set_vehicle_mass_kg(16335);
  e.mutable_component_mass()->set_battery_kg(335);
  e.mutable_cost()->set_battery_usd(16500);
  e.mutable_cost()->set_motor_usd(2662);
  e.mutable_cost()->set_engine_usd(14000);
  e.mutable_cost()->set_retail_usd(39794.4);  // 1.2 x 33 162
  e.set_fuel_cost_usd(60000);
  e.set_tco_usd(99794.4);
  v1::CycleResult* c = e.add_cycles();
  c->set_cycle("uddshdv");
  c->set_fuel_g(1710.34);
  c->set_l_per_100km(23.0154);
  c->set_distance_km(8.9);
  c->set_shifts(120);
  c->set_distance_shortfall_percent(0.0366);
  c->set_max_speed_deficit_kmh(2.12);
  c->set_full_power_s(16);
  c->set_soc_step(0.000155);  // span-refined
  v1::CycleResult* d = e.add_cycles();
  d->set_cycle("cwtvc");
  d->set_fuel_g(3242.04);
  d->set_l_per_100km(18.999);
  d->set_distance_km(20.5);
  d->set_shifts(80);
  const std::string text = EvaluationText(e);
  EXPECT_THAT(text, HasSubstr("mass         16335.0 kg (change: battery 335.0, motor 0.0, inverter 0.0, engine 0.0 kg)\n"));
  EXPECT_THAT(text, HasSubstr("cost         39794 $ retail (battery 16500, motor 2662, engine 14000 $); fuel 60000 $, "
                              "TCO 99794 $\n"));
  EXPECT_THAT(text, HasSubstr("cycle        uddshdv: 1710.3 g, 23.015 L/100 km over 8.900 km, 120 shifts, SOC step "
                              "0.000155; trace shortfall 0.037 %, max deficit 2.12 km/h, 16 s at full power\n"));
  EXPECT_THAT(text, HasSubstr("cycle        cwtvc: 3242.0 g, 18.999 L/100 km over 20.500 km, 80 shifts\n"))
      << "no trace part when the cycle is followed exactly, no step in a row stored without one";
}

TEST(EvaluationText, BatteryWearAndReplacementLines) {
  v1::DesignEvaluation e = HandMadeResponse().evaluations(0);
  e.set_status(v1::EVALUATION_STATUS_OPTIMAL);
  e.clear_cycles();
  e.mutable_cost()->set_retail_usd(29894.4);
  e.set_fuel_cost_usd(60000);
  e.set_tco_usd(93857.24);  // 29 894.4 + 60 000 + 3 962.84
  // A pack of 300 000 km (damage 1/3000 per km: 0.03333 % per 100 km).
  e.mutable_wear()->set_battery_life_km(300000);
  e.mutable_wear()->set_battery_damage_per_100km(100.0 / 300000);
  e.mutable_wear()->set_peak_c_rate(3.125);
  e.mutable_wear()->set_rms_c_rate(0.875);
  v1::PackReplacement* r = e.mutable_replacement();
  r->set_life_km(300000);
  r->set_life_years(6.1513);
  r->add_times_years(6.1513);
  r->set_replacements(1);
  r->set_replacement_cost_usd(8254.09);
  r->set_credit_usd(4291.25);
  r->set_net_usd(3962.84);
  // One cycle of 20 km: 0.2 full cycles and 20/300 000 of the pack per pass,
  // so 0.2 / (1/15 000) = 3 000 full cycles per pack.
  v1::CycleResult* c = e.add_cycles();
  c->set_cycle("cwtvc");
  c->set_distance_km(20);
  c->set_has_wear(true);
  c->set_battery_damage(20.0 / 300000);
  c->set_battery_damage_per_100km(100.0 / 300000);
  c->set_peak_c_rate(3.125);
  c->set_rms_c_rate(0.875);
  c->set_equivalent_full_cycles(0.2);
  const std::string text = EvaluationText(e);
  EXPECT_THAT(text, HasSubstr("; fuel 60000 $, pack replacements 3963 $ (net), TCO 93857 $\n"));
  EXPECT_THAT(text, HasSubstr("battery      pack life 300000 km (6.15 years), damage 0.03333 %/100 km, peak 3.12 C, "
                              "RMS 0.88 C, 3000 full cycles per pack\n"));
  EXPECT_THAT(text, HasSubstr("replacement  1 replacement (at 6.15 years): 8254 $, credit 4291 $, net 3963 $\n"));
  EXPECT_THAT(text, HasSubstr("; wear 0.03333 %/100 km, peak 3.12 C, RMS 0.88 C, 0.2 full cycles\n"));
  // No wear (another profile): no battery lines.
  e.clear_wear();
  e.clear_replacement();
  EXPECT_THAT(EvaluationText(e), ::testing::Not(HasSubstr("battery  ")));
  EXPECT_EQ(WearText(e), "");
  EXPECT_EQ(ReplacementText(e), "");
}

TEST(ParetoFrontText, OneLinePerPointAndTheTcoMark) {
  v1::ParetoFront f;
  f.set_ok(true);
  f.set_message("2 non-dominated points of 3");
  v1::ParetoPoint* a = f.add_front();
  a->set_retail_cost_usd(20651);
  a->set_l_per_100km(20.4727);
  a->set_tco_usd(85368);
  a->add_binding("retail_cost <= eps");
  a->add_binding("bat_ah = lower");
  v1::ParetoPoint* b = f.add_front();
  b->set_retail_cost_usd(24606);
  b->set_l_per_100km(18.9408);
  b->set_tco_usd(84480);
  b->set_tco_optimal(true);
  f.mutable_counts()->set_evaluated(57);
  f.mutable_counts()->set_dp_runs(53);
  f.mutable_counts()->set_cache_hits(4);
  f.set_wall_s(2.04);
  const std::string text = ParetoFrontText(f);
  EXPECT_THAT(text, HasSubstr("Pareto front (fuel vs retail component cost): 2 non-dominated points of 3\n"));
  EXPECT_THAT(text, HasSubstr("    0     20651   20.4727     85368  "));
  EXPECT_THAT(text, HasSubstr("; retail_cost <= eps, bat_ah = lower\n"));
  EXPECT_THAT(text, HasSubstr("    1     24606   18.9408     84480        --  "))
      << "no pack life: not hevsize-2027";
  EXPECT_THAT(text, HasSubstr("<- TCO optimum\n"));
  EXPECT_THAT(text, HasSubstr("evaluations 57, DP runs 53 (4 cache hits)"));
  EXPECT_THAT(text, HasSubstr("wall 2.0 s\n"));
  EXPECT_THAT(text, ::testing::Not(HasSubstr("gap ")));
  EXPECT_THAT(text, ::testing::Not(HasSubstr("stalled)")));
}

TEST(ParetoFrontText, ListsGapsStalledPointsAndMergedCount) {
  v1::ParetoFront f;
  v1::ParetoPoint* a = f.add_front();
  a->set_retail_cost_usd(26688.73);
  a->set_l_per_100km(20.9996);
  a->set_run_outcome(v1::PARETO_RUN_OUTCOME_STALLED);
  v1::ParetoGap* g = f.add_gaps();
  g->set_from_usd(26688.73);
  g->set_to_usd(30000);
  g->set_reason("2 epsilon runs stalled (eps 28500 ... 29000 $)");
  f.mutable_counts()->set_points_dominated(2);
  f.mutable_counts()->set_points_merged(1);
  f.mutable_counts()->set_points_stalled(2);
  const std::string text = ParetoFrontText(f);
  EXPECT_THAT(text, HasSubstr("  (its run stalled)\n"));
  EXPECT_THAT(text, HasSubstr("  gap 26689 ... 30000 $: 2 epsilon runs stalled (eps 28500 ... 29000 $); the front is "
                              "not explored there\n"));
  EXPECT_THAT(text, HasSubstr("points dropped 2 dominated + 1 merged + 0 infeasible, 2 runs stalled, wall"));
}

TEST(StateNames, StripPrefixes) {
  EXPECT_EQ(StateName(v1::STUDY_STATE_CANCELLED), "CANCELLED");
  EXPECT_EQ(PhaseName(v1::STUDY_PHASE_FINAL_CHECK), "FINAL_CHECK");
  EXPECT_EQ(EvaluationStatusName(v1::EVALUATION_STATUS_DP_INFEASIBLE), "DP_INFEASIBLE");
  EXPECT_EQ(StateName(static_cast<v1::StudyState>(77)), "77");
}

TEST(CompactDesign, FourSignificantDigits) {
  auto d = ParseDesign("paper-optimum");
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(CompactDesign(*d), "mot_tor=1.63,mot_spd=1,motorp=0.883,vdscale=1.05,sscale=1,bat_num=1.26,bat_ah=0.5,i0=3.3");
}

TEST(ServerInfoText, OneLabelledLineEach) {
  v1::ServerInfo info;
  info.set_version("0.1.0");
  info.set_model_profile("paper-2012");
  info.set_model_version("1");
  info.set_workers(2);
  info.set_max_page_size(1000);
  const std::string text = ServerInfoText(info);
  EXPECT_THAT(text, HasSubstr("version               0.1.0\n"));
  EXPECT_THAT(text, HasSubstr("model                 paper-2012 v1\n"));
  EXPECT_THAT(text, HasSubstr("workers               2\n"));
  EXPECT_THAT(text, HasSubstr("page size             1000\n"));
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 13);
}

}  // namespace
}  // namespace hevsize::client

// ---- The client prints untrusted strings escaped ----
namespace hevsize::client {
namespace {

// Finding: study names with NUL and newlines were printed raw by `hevsize
// list` (a stored row from before the server refused them, or a hostile
// server). Escaped now: one row per study, no control byte on the terminal.
TEST(StudiesTable, HostileNamesAndIdsArePrintedEscaped) {
  std::vector<v1::Study> studies(1);
  studies[0].set_id("st-1\x1b[2J");
  studies[0].mutable_spec()->set_name(std::string("evil\nst-2  FAKE ROW\0x", 21));
  const std::string out = StudiesTable(studies);
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 2) << out;  // header + one row
  EXPECT_THAT(out, HasSubstr("st-1\\x1b[2J"));
  EXPECT_THAT(out, HasSubstr("evil\\nst-2  FAKE ROW\\x00x"));
  EXPECT_EQ(out.find('\x1b'), std::string::npos);
  EXPECT_EQ(out.find('\0'), std::string::npos);
}

TEST(StudyStatusText, HostileMessageIsOneEscapedLine) {
  v1::Study study;
  study.set_id("st-1");
  study.mutable_spec()->set_name("a\tb");
  study.set_message("line1\nline2\x07\x1b]0;title\x07");
  const std::string out = StudyStatusText(study);
  EXPECT_THAT(out, HasSubstr("(a\\tb)"));
  EXPECT_THAT(out, HasSubstr("line1 line2\\x07\\x1b]0;title\\x07"));
  EXPECT_EQ(out.find('\x1b'), std::string::npos);
  EXPECT_EQ(out.find('\x07'), std::string::npos);
}

TEST(OneLine, IsCutToTheShownLimit) {
  EXPECT_EQ(OneLine(std::string(5000, 'm')), std::string(kMaxShownBytes, 'm') + "...(+904 bytes)");
}

}  // namespace
}  // namespace hevsize::client
