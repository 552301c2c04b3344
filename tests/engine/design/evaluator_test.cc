// Copyright 2026 The hevsize Authors.
//
// The study's evaluator seam (engine/design/evaluator.h): MakeLocalEvaluator
// returns one outcome per design in order, bit-identical for any thread
// count and equal to EvaluateDesignDp; the objective is the weighted mean of
// the cycles' L/100 km (weights normalized by their sum), checked by hand
// from the per-cycle DP results; a design the DP cannot drive is kInfeasible
// with a message naming the cycle; an invalid design is kFailed. With a
// causal controller (ControllerKind kEcms / kRules) each cycle's fuel is the
// controller's corrected fuel, bit for bit what TuneEcms / ExtractRules +
// RunRules give on the same trace, and the DP path is the default.
//
// Cycles are short slices of the built-in cycle (a few hundred 1 s stages
// each) so that the whole file runs in a few seconds.
#include "engine/design/evaluator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/common/check.h"
#include "engine/control/ecms.h"
#include "engine/control/rule_controller.h"
#include "engine/control/rule_extraction.h"
#include "engine/cycle/builtin_cycle.h"
#include "engine/cycle/drive_cycle.h"
#include "engine/dp/dp_options.h"
#include "engine/dp/dp_solver.h"
#include "engine/powertrain/design_variables.h"
#include "engine/powertrain/model_parameters.h"
#include "engine/powertrain/powertrain.h"
#include "engine/powertrain/achievable_trace.h"
#include "engine/powertrain/performance.h"
#include "tests/test_support.h"

namespace hevsize::engine {
namespace {

using ::testing::HasSubstr;
using ::testing::IsEmpty;
using ::testing::Not;
using ::hevsize::testing::IsOk;

bool Same(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Samples [first, last] of the built-in cycle, where `first` is the first
// standstill sample at or after t = t_from (0: the start) and `last` the first
// standstill sample at or after t = t_to; re-timed to start at 0.
DriveCycle BuiltinSlice(double t_from, double t_to, const std::string& name) {
  const DriveCycle full = BuiltinUrbanDeliveryCycle();
  const size_t n = full.time_s.size();
  size_t first = 0;
  while (first + 1 < n && (full.time_s[first] < t_from || full.speed_mps[first] != 0.0)) ++first;
  size_t last = first;
  while (last + 1 < n && (full.time_s[last] < t_to || full.speed_mps[last] != 0.0)) ++last;
  HEVSIZE_CHECK(full.speed_mps[first] == 0.0 && full.speed_mps[last] == 0.0);
  DriveCycle c;
  c.name = name;
  c.source = "builtin";
  c.time_step_s = full.time_step_s;
  for (size_t k = first; k <= last; ++k) {
    c.time_s.push_back(full.time_s[k] - full.time_s[first]);
    c.speed_mps.push_back(full.speed_mps[k]);
    c.grade.push_back(full.grade[k]);
  }
  HEVSIZE_CHECK(ValidateCycle(c).ok());
  return c;
}

// The dp_solver_test's electric-only cruise: with mot_spd 2 and i0 8 no gear
// can run the engine at 18 m/s, and 900 s at 18 m/s drain more than the SOC
// window; the baseline drives it on the engine.
DriveCycle ElectricOnlyCruise() {
  DriveCycle c;
  c.name = "cruise-18";
  c.source = "test";
  c.time_step_s = 1.0;
  std::vector<double> v;
  for (int k = 0; k <= 40; ++k) v.push_back(0.4 * k);
  for (int k = 1; k <= 20; ++k) v.push_back(16.0 + 0.1 * k);
  for (int k = 0; k < 900; ++k) v.push_back(18.0);
  for (int k = 1; k <= 36; ++k) v.push_back(std::max(0.0, 18.0 - 0.5 * k));
  for (int k = 0; k < 5; ++k) v.push_back(0.0);
  for (size_t k = 0; k < v.size(); ++k) c.time_s.push_back(static_cast<double>(k));
  c.speed_mps = v;
  c.grade.assign(v.size(), 0.0);
  HEVSIZE_CHECK(ValidateCycle(c).ok());
  return c;
}

std::vector<DesignVariables> SomeDesigns() {
  std::vector<DesignVariables> d;
  d.push_back(BaselineDesign());
  d.push_back(PaperOptimumDesign());
  DesignVariables a = BaselineDesign();
  a.motorp = 1.3;
  a.i0 = 3.8;
  d.push_back(a);
  DesignVariables b = BaselineDesign();
  b.bat_ah = 2.0;
  b.vdscale = 0.9;
  d.push_back(b);
  DesignVariables c = BaselineDesign();
  c.mot_tor = 1.5;
  c.i0 = 6.0;
  d.push_back(c);
  return d;
}

void ExpectSameOutcome(const DpOutcome& a, const DpOutcome& b, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.message, b.message);
  EXPECT_TRUE(Same(a.objective, b.objective)) << a.objective << " vs " << b.objective;
  EXPECT_TRUE(Same(a.fuel_g, b.fuel_g)) << a.fuel_g << " vs " << b.fuel_g;
  EXPECT_EQ(a.cache_hit, b.cache_hit);
  ASSERT_EQ(a.cycles.size(), b.cycles.size());
  for (size_t i = 0; i < a.cycles.size(); ++i) {
    EXPECT_EQ(a.cycles[i].cycle, b.cycles[i].cycle);
    EXPECT_TRUE(Same(a.cycles[i].fuel_g, b.cycles[i].fuel_g));
    EXPECT_TRUE(Same(a.cycles[i].l_per_100km, b.cycles[i].l_per_100km));
    EXPECT_TRUE(Same(a.cycles[i].distance_km, b.cycles[i].distance_km));
    EXPECT_EQ(a.cycles[i].shifts, b.cycles[i].shifts);
    EXPECT_TRUE(Same(a.cycles[i].final_soc, b.cycles[i].final_soc));
  }
}

class EvaluatorTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    cycles_ = new std::vector<WeightedCycle>{{BuiltinSlice(0, 300, "builtin-0-300"), 1.0},
                                             {BuiltinSlice(300, 560, "builtin-300-560"), 3.0}};
    designs_ = new std::vector<DesignVariables>(SomeDesigns());
    const BatchEvaluator ev = MakeLocalEvaluator(PaperModel(), *cycles_, DpOptions{}, 1);
    serial_ = new std::vector<DpOutcome>(ev(*designs_));
  }
  static void TearDownTestSuite() {
    delete cycles_;
    delete designs_;
    delete serial_;
  }
  static std::vector<WeightedCycle>* cycles_;
  static std::vector<DesignVariables>* designs_;
  static std::vector<DpOutcome>* serial_;  // threads = 1
};
std::vector<WeightedCycle>* EvaluatorTest::cycles_ = nullptr;
std::vector<DesignVariables>* EvaluatorTest::designs_ = nullptr;
std::vector<DpOutcome>* EvaluatorTest::serial_ = nullptr;

TEST_F(EvaluatorTest, OneOptimalOutcomePerDesignInOrder) {
  const std::vector<DpOutcome>& out = *serial_;
  ASSERT_EQ(out.size(), designs_->size());
  std::printf("[evaluator] cycles %s (%zu samples, w 1) and %s (%zu samples, w 3)\n",
              (*cycles_)[0].cycle.name.c_str(), (*cycles_)[0].cycle.time_s.size(), (*cycles_)[1].cycle.name.c_str(),
              (*cycles_)[1].cycle.time_s.size());
  for (size_t i = 0; i < out.size(); ++i) {
    const DpOutcome& o = out[i];
    std::printf("[evaluator] %s: %s, %.6f L/100km (%.6f, %.6f), %.3f g, %.3f s\n",
                FormatDesign((*designs_)[i]).c_str(), DpOutcomeStatusName(o.status), o.objective,
                o.cycles.size() > 0 ? o.cycles[0].l_per_100km : 0.0, o.cycles.size() > 1 ? o.cycles[1].l_per_100km : 0.0,
                o.fuel_g, o.compute_s);
    ASSERT_EQ(o.status, DpOutcome::Status::kOptimal) << i << ": " << o.message;
    EXPECT_TRUE(o.message.empty());
    EXPECT_FALSE(o.cache_hit);
    EXPECT_GT(o.compute_s, 0);
    ASSERT_EQ(o.cycles.size(), 2u);
    EXPECT_EQ(o.cycles[0].cycle, "builtin-0-300");
    EXPECT_EQ(o.cycles[1].cycle, "builtin-300-560");
    EXPECT_GT(o.objective, 0);
  }
  // "In order": the outcomes differ between designs, and each is the one of
  // its own design (checked against EvaluateDesignDp in another test).
  for (size_t i = 1; i < out.size(); ++i) EXPECT_NE(out[i].objective, out[0].objective) << i;
}

TEST_F(EvaluatorTest, ObjectiveIsTheWeightedMeanOfTheCycles) {
  // Weights 1 and 3 are normalized by their sum: 1/4 and 3/4. By hand from
  // each cycle's own DP solve (same options, one solver per cycle).
  for (size_t i = 0; i < designs_->size(); ++i) {
    SCOPED_TRACE(i);
    const DpOutcome& o = (*serial_)[i];
    ASSERT_EQ(o.cycles.size(), 2u);
    StatusOr<Powertrain> pt = Powertrain::Create(PaperModel(), (*designs_)[i]);
    ASSERT_THAT(pt, IsOk());
    for (int c = 0; c < 2; ++c) {
      DpSolver solver(DpOptions{});
      const DpResult r = solver.Solve(*pt, (*cycles_)[c].cycle);
      ASSERT_EQ(r.termination, DpTermination::kOptimal);
      EXPECT_TRUE(Same(o.cycles[c].fuel_g, r.fuel_g));
      EXPECT_TRUE(Same(o.cycles[c].l_per_100km, r.l_per_100km));
      EXPECT_TRUE(Same(o.cycles[c].distance_km, r.distance_km));
      EXPECT_EQ(o.cycles[c].shifts, r.shifts);
      EXPECT_TRUE(Same(o.cycles[c].final_soc, r.final_soc));
      EXPECT_GT(r.distance_km, 1.0);
    }
    const double l0 = o.cycles[0].l_per_100km, l1 = o.cycles[1].l_per_100km;
    EXPECT_NEAR(o.objective, 0.25 * l0 + 0.75 * l1, 1e-12 * o.objective);
    EXPECT_NEAR(o.fuel_g, 0.25 * o.cycles[0].fuel_g + 0.75 * o.cycles[1].fuel_g, 1e-12 * o.fuel_g);
    // Not the plain mean (the cycles differ enough for that to show).
    EXPECT_GT(std::abs(o.objective - 0.5 * (l0 + l1)), 1e-6);
    // L/100 km per g of fuel per km is the same constant on both cycles (1 / density).
    const double k0 = l0 * o.cycles[0].distance_km / o.cycles[0].fuel_g;
    const double k1 = l1 * o.cycles[1].distance_km / o.cycles[1].fuel_g;
    EXPECT_NEAR(k0, k1, 1e-12 * k0);
  }
}

TEST_F(EvaluatorTest, IdenticalForOneAndThreeThreads) {
  const BatchEvaluator ev3 = MakeLocalEvaluator(PaperModel(), *cycles_, DpOptions{}, 3);
  const std::vector<DpOutcome> out3 = ev3(*designs_);
  ASSERT_EQ(out3.size(), serial_->size());
  for (size_t i = 0; i < out3.size(); ++i) ExpectSameOutcome(out3[i], (*serial_)[i], "design " + std::to_string(i));
  // A batch smaller than the thread count (the DP gets the spare threads),
  // in reversed order: still the same outcomes, in the new order.
  const std::vector<DesignVariables> two = {(*designs_)[2], (*designs_)[0]};
  const std::vector<DpOutcome> out2 = ev3(two);
  ASSERT_EQ(out2.size(), 2u);
  ExpectSameOutcome(out2[0], (*serial_)[2], "small batch 0");
  ExpectSameOutcome(out2[1], (*serial_)[0], "small batch 1");
  // An empty batch is an empty answer.
  EXPECT_TRUE(ev3({}).empty());
}

TEST_F(EvaluatorTest, EvaluateDesignDpEqualsTheEvaluator) {
  for (size_t i = 0; i < designs_->size(); ++i) {
    const DpOutcome one = EvaluateDesignDp(PaperModel(), *cycles_, DpOptions{}, (*designs_)[i]);
    ExpectSameOutcome(one, (*serial_)[i], "design " + std::to_string(i));
  }
}

TEST(EvaluatorInfeasibleTest, DpInfeasibleDesignIsInfeasibleWithAMessage) {
  const std::vector<WeightedCycle> cycles = {{BuiltinSlice(0, 300, "builtin-0-300"), 1.0},
                                             {ElectricOnlyCruise(), 3.0}};
  DesignVariables fast = BaselineDesign();
  fast.mot_spd = 2.0;
  fast.i0 = 8.0;
  const std::vector<DesignVariables> designs = {BaselineDesign(), fast};
  const BatchEvaluator ev = MakeLocalEvaluator(PaperModel(), cycles, DpOptions{}, 2);
  const std::vector<DpOutcome> out = ev(designs);
  ASSERT_EQ(out.size(), 2u);
  std::printf("[evaluator infeasible] baseline %s %.6f; fast motor %s: %s\n", DpOutcomeStatusName(out[0].status),
              out[0].objective, DpOutcomeStatusName(out[1].status), out[1].message.c_str());
  EXPECT_EQ(out[0].status, DpOutcome::Status::kOptimal) << out[0].message;
  EXPECT_EQ(out[0].cycles.size(), 2u);
  EXPECT_EQ(out[1].status, DpOutcome::Status::kInfeasible);
  EXPECT_THAT(out[1].message, HasSubstr("cruise-18: "));
  EXPECT_GT(out[1].message.size(), std::string("cruise-18: ").size());
  EXPECT_EQ(out[1].objective, 0);
  EXPECT_EQ(out[1].fuel_g, 0);
  EXPECT_TRUE(out[1].cycles.empty());
  const DpOutcome one = EvaluateDesignDp(PaperModel(), cycles, DpOptions{}, fast);
  ExpectSameOutcome(one, out[1], "EvaluateDesignDp");
}

TEST(EvaluatorInfeasibleTest, InvalidDesignIsFailedWithAMessage) {
  const std::vector<WeightedCycle> cycles = {{BuiltinSlice(0, 60, "builtin-0-60"), 1.0}};
  DesignVariables bad = BaselineDesign();
  bad.i0 = 100;  // outside [2, 8]
  const BatchEvaluator ev = MakeLocalEvaluator(PaperModel(), cycles, DpOptions{}, 1);
  const std::vector<DpOutcome> out = ev({bad, BaselineDesign()});
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].status, DpOutcome::Status::kFailed);
  EXPECT_THAT(out[0].message, HasSubstr("i0"));
  EXPECT_TRUE(out[0].cycles.empty());
  EXPECT_EQ(out[1].status, DpOutcome::Status::kOptimal) << out[1].message;
}

TEST(EvaluatorNamesTest, DpOutcomeStatusName) {
  EXPECT_STREQ(DpOutcomeStatusName(DpOutcome::Status::kOptimal), "OPTIMAL");
  EXPECT_STREQ(DpOutcomeStatusName(DpOutcome::Status::kInfeasible), "INFEASIBLE");
  EXPECT_STREQ(DpOutcomeStatusName(DpOutcome::Status::kFailed), "FAILED");
  EXPECT_STREQ(DpOutcomeStatusName(static_cast<DpOutcome::Status>(42)), "FAILED");
}


// ------------------------------------------------------------------ profiles

ModelParameters Hevsize2026() {
  StatusOr<ModelParameters> p = ModelForProfile("hevsize-2026");
  HEVSIZE_CHECK(p.ok()) << p.status().ToString();
  return *p;
}

// UDDSHDV asks 278 kW at t = 95 s, more than the baseline's ~234 kW: paper-2012
// refuses the baseline (exact following), hevsize-2026 drives its achievable
// trace (0.037 % short) and the DP runs on it. Fuel measured at this commit
// (`hevsize-engine evaluate --profile hevsize-2026 --cycle uddshdv.csv`).
TEST(EvaluatorProfileTest, Hevsize2026DrivesTheBaselineOnUddshdv) {
  HEVSIZE_REQUIRE_SHARED_FILE(path, "cycles/uddshdv.csv");
  StatusOr<DriveCycle> cycle = ReadCycleCsv(path);
  ASSERT_TRUE(cycle.ok()) << cycle.status().ToString();
  // paper-2012: infeasible before the DP.
  const Powertrain paper = *Powertrain::Create(PaperModel(), BaselineDesign());
  EXPECT_FALSE(EvaluatePerformance(paper, &*cycle).feasible);
  // hevsize-2026: feasible, within 1 %.
  const ModelParameters p = Hevsize2026();
  const Powertrain pt = *Powertrain::Create(p, BaselineDesign());
  const PerformanceReport perf = EvaluatePerformance(pt, &*cycle);
  EXPECT_TRUE(perf.feasible);
  ASSERT_TRUE(perf.trace.has_value());
  EXPECT_NEAR(perf.trace->distance_shortfall_percent, 0.0366, 0.0001);
  EXPECT_NEAR(perf.trace->max_speed_deficit_kmh, 2.12, 0.005);
  EXPECT_EQ(perf.trace->full_power_s, 16.0);

  const DpOutcome out = EvaluateDesignDp(p, {{*cycle, 1.0}}, DpOptions{}, BaselineDesign());
  ASSERT_EQ(out.status, DpOutcome::Status::kOptimal) << out.message;
  ASSERT_EQ(out.cycles.size(), 1u);
  const CycleFuel& c = out.cycles[0];
  // The cubic cost-to-go (DP algorithm 3): 1708.7749111203862 g
  // before (algorithm 2, the boundary extension), 1710.3448220820092 g
  // before that.
  EXPECT_NEAR(c.fuel_g, 1706.497362777334, 1e-6);
  // Fuel per the achieved distance: 1706.4974 g / 832 g/L / 8.931837 km * 100.
  EXPECT_NEAR(c.distance_km, perf.trace->achieved_distance_m / 1000, 1e-9);
  EXPECT_NEAR(c.distance_km, 8.931836814133499, 1e-9);
  EXPECT_NEAR(c.l_per_100km, c.fuel_g / 1000 / 0.832 / c.distance_km * 100, 1e-9);
  EXPECT_NEAR(c.l_per_100km, 22.963681532838553, 1e-6);  // 22.994329628737379, 23.015455319373636 before
  // DpOptions{} runs without the second solve: the estimate is the
  // backward/forward gap alone, >= 0, and the outcome's is its weighted mean.
  EXPECT_GE(c.grid_error_estimate_g, 0);
  EXPECT_EQ(out.grid_error_estimate_g, c.grid_error_estimate_g);
  EXPECT_NEAR(out.objective_error_estimate, c.l_per_100km * c.grid_error_estimate_g / c.fuel_g, 1e-12);
  EXPECT_EQ(c.distance_shortfall_percent, perf.trace->distance_shortfall_percent);
  EXPECT_EQ(c.max_speed_deficit_kmh, perf.trace->max_speed_deficit_kmh);
  EXPECT_EQ(c.full_power_s, 16.0);
  // The same as the DP solved on the achieved cycle by hand.
  DpSolver solver(DpOptions{});
  const DpResult r = solver.Solve(pt, AchievedCycle(*cycle, *perf.trace));
  EXPECT_EQ(r.fuel_g, c.fuel_g);
}

TEST(EvaluatorProfileTest, Paper2012OutcomeCarriesNoTrace) {
  const std::vector<WeightedCycle> cycles = {{BuiltinSlice(0, 120, "builtin-0-120"), 1.0}};
  const DpOutcome paper = EvaluateDesignDp(PaperModel(), cycles, DpOptions{}, BaselineDesign());
  ASSERT_EQ(paper.status, DpOutcome::Status::kOptimal) << paper.message;
  EXPECT_EQ(paper.cycles[0].distance_shortfall_percent, 0.0);
  EXPECT_EQ(paper.cycles[0].full_power_s, 0.0);
  // The baseline follows this slice exactly, and dM = 0: hevsize-2026 gives the same fuel bit for bit.
  const DpOutcome next = EvaluateDesignDp(Hevsize2026(), cycles, DpOptions{}, BaselineDesign());
  ASSERT_EQ(next.status, DpOutcome::Status::kOptimal) << next.message;
  EXPECT_EQ(next.fuel_g, paper.fuel_g);
  // A heavier pack burns more under hevsize-2026, not under paper-2012... at
  // least it is not the same number.
  DesignVariables heavy = BaselineDesign();
  heavy.bat_num = 2;
  const DpOutcome a = EvaluateDesignDp(PaperModel(), cycles, DpOptions{}, heavy);
  const DpOutcome b = EvaluateDesignDp(Hevsize2026(), cycles, DpOptions{}, heavy);
  ASSERT_EQ(a.status, DpOutcome::Status::kOptimal);
  ASSERT_EQ(b.status, DpOutcome::Status::kOptimal);
  EXPECT_GT(b.fuel_g, a.fuel_g);
}

TEST(EvaluatorProfileTest, Hevsize2026CannotMoveIsInfeasibleNamingTheStage) {
  DriveCycle wall = hevsize::testing::FlatCycle({0, 0, 0, 0.5, 1, 1.5, 2, 2}, "wall");
  for (double& g : wall.grade) g = 0.3;
  DesignVariables weak = BaselineDesign();
  weak.i0 = 2;
  weak.vdscale = 0.7;
  weak.mot_tor = 0.3;
  const DpOutcome out = EvaluateDesignDp(Hevsize2026(), {{wall, 1.0}}, DpOptions{}, weak);
  EXPECT_EQ(out.status, DpOutcome::Status::kInfeasible);
  EXPECT_THAT(out.message, HasSubstr("wall: stage 2 (t = 2 s, grade 30.0 %): the truck cannot move"));
  EXPECT_TRUE(out.cycles.empty());
}

}  // namespace
}  // namespace hevsize::engine

namespace hevsize::engine {
namespace {

TEST(EvaluatorControllerTest, ControllerKindNamesRoundTrip) {
  for (ControllerKind k : {ControllerKind::kDp, ControllerKind::kEcms, ControllerKind::kRules}) {
    ControllerKind parsed = ControllerKind::kDp;
    ASSERT_TRUE(ParseControllerKind(ControllerKindName(k), &parsed)) << ControllerKindName(k);
    EXPECT_EQ(parsed, k);
  }
  EXPECT_STREQ(ControllerKindName(ControllerKind::kEcms), "ecms");
  ControllerKind parsed = ControllerKind::kEcms;
  EXPECT_FALSE(ParseControllerKind("ECMS", &parsed));
  EXPECT_EQ(parsed, ControllerKind::kEcms);  // untouched
}

class EvaluatorControllerRunTest : public ::testing::Test {
 protected:
  EvaluatorControllerRunTest()
      : params_(ModelForProfile("hevsize-2027").value()),
        cycles_{{BuiltinSlice(0, 300, "builtin-0-300"), 1.0}, {BuiltinSlice(300, 560, "builtin-300-560"), 3.0}} {}
  ModelParameters params_;
  std::vector<WeightedCycle> cycles_;
};

// kDp given explicitly is the default path, bit for bit.
TEST_F(EvaluatorControllerRunTest, DpIsTheDefault) {
  const DpOutcome a = EvaluateDesignDp(params_, cycles_, DpOptions{}, BaselineDesign());
  const DpOutcome b = EvaluateDesignDp(params_, cycles_, DpOptions{}, BaselineDesign(), nullptr, ControllerKind::kDp);
  ASSERT_EQ(a.status, DpOutcome::Status::kOptimal) << a.message;
  ExpectSameOutcome(a, b, "dp");
}

// ECMS: each cycle's fuel is TuneEcms's corrected fuel on DpCycle of the
// cycle (the same trace), the objective the weighted mean (weights 1 and 3:
// shares 1/4 and 3/4) of its L/100 km, the wear that of its trajectory.
TEST_F(EvaluatorControllerRunTest, EcmsFuelIsTheTunedRunsCorrectedFuel) {
  const DpOutcome o = EvaluateDesignDp(params_, cycles_, DpOptions{}, BaselineDesign(), nullptr, ControllerKind::kEcms);
  ASSERT_EQ(o.status, DpOutcome::Status::kOptimal) << o.message;
  ASSERT_EQ(o.cycles.size(), 2u);
  const Powertrain pt = Powertrain::Create(params_, BaselineDesign()).value();
  double objective = 0;
  for (size_t i = 0; i < 2; ++i) {
    const ControlResult r = TuneEcms(pt, DpCycle(pt, cycles_[i].cycle), EcmsOptions{});
    ASSERT_EQ(r.status, ControlStatus::kOk) << r.message;
    EXPECT_EQ(o.cycles[i].fuel_g, r.corrected_fuel_g);
    EXPECT_EQ(o.cycles[i].l_per_100km, r.l_per_100km);
    EXPECT_EQ(o.cycles[i].shifts, r.shifts);
    EXPECT_EQ(o.cycles[i].final_soc, r.final_soc);
    EXPECT_EQ(o.cycles[i].grid_error_estimate_g, 0.0);
    ASSERT_TRUE(o.cycles[i].has_wear);
    EXPECT_EQ(o.cycles[i].battery_throughput_ah, r.wear.throughput_ah);
    objective += (i == 0 ? 0.25 : 0.75) * r.l_per_100km;
  }
  EXPECT_NEAR(o.objective, objective, 1e-12 * objective);
}

// Rules: extracted from the DP trajectories of both cycles together, then run
// on each; the fuel is RunRules's corrected fuel.
TEST_F(EvaluatorControllerRunTest, RulesFuelIsTheExtractedRulesCorrectedFuel) {
  const DpOutcome o = EvaluateDesignDp(params_, cycles_, DpOptions{}, BaselineDesign(), nullptr, ControllerKind::kRules);
  ASSERT_EQ(o.status, DpOutcome::Status::kOptimal) << o.message;
  ASSERT_EQ(o.cycles.size(), 2u);
  const Powertrain pt = Powertrain::Create(params_, BaselineDesign()).value();
  std::vector<DriveCycle> traces;
  for (const WeightedCycle& c : cycles_) traces.push_back(DpCycle(pt, c.cycle));
  DpSolver solver(DpOptions{});
  std::vector<DpResult> dps;
  for (const DriveCycle& t : traces) dps.push_back(solver.Solve(pt, t));
  const RuleMaps maps = ExtractRules(pt, {{&traces[0], &dps[0]}, {&traces[1], &dps[1]}}).value();
  for (size_t i = 0; i < 2; ++i) {
    const ControlResult r = RunRules(pt, traces[i], maps);
    ASSERT_EQ(r.status, ControlStatus::kOk) << r.message;
    EXPECT_EQ(o.cycles[i].fuel_g, r.corrected_fuel_g);
    EXPECT_EQ(o.cycles[i].shifts, r.shifts);
    // A causal controller burns at least the DP's bound, less a grid cell's
    // worth of SOC (the DP's SOC_N is on its grid): 1 % of tolerance.
    EXPECT_GT(r.corrected_fuel_g, 0.99 * dps[i].fuel_g);
  }
}

// A design the controller cannot drive is kInfeasible, the message naming the
// cycle and the controller.
TEST(EvaluatorControllerInfeasibleTest, InfeasibleControllerIsInfeasibleNamingTheCycle) {
  DesignVariables d = BaselineDesign();
  d.mot_spd = 2.0;
  d.i0 = 8.0;
  const DpOutcome o =
      EvaluateDesignDp(PaperModel(), {{ElectricOnlyCruise(), 1.0}}, DpOptions{}, d, nullptr, ControllerKind::kEcms);
  EXPECT_EQ(o.status, DpOutcome::Status::kInfeasible);
  EXPECT_THAT(o.message, HasSubstr("cruise-18"));
  EXPECT_TRUE(o.cycles.empty());
  EXPECT_EQ(o.objective, 0.0);
}

}  // namespace
}  // namespace hevsize::engine
