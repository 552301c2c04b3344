// Copyright 2026 The hevsize Authors.
//
// The epsilon-constraint Pareto study (engine/design/pareto.h) through its
// seams: RunParetoWith with an analytic constraint evaluator, an analytic
// cost model and a fake BatchEvaluator, as study_test.cc does for
// RunStudyWith; plus NonDominated and ValidateParetoOptions by hand.
//
// The analytic problem: free a = bat_num, b = bat_ah, both in [0.5, 3]
// (every other variable fixed at its baseline);
//   fuel   f(a, b) = 1/a + 4/b                 ("L/100 km")
//   retail C(a, b) = 1000 (a + b) $            (exact gradient (1000, 1000))
//   constraint a + b >= 1.5, scaled (1.5 - (a + b)) / 1.5 <= 0.
// Fuel optimum: the corner (3, 3), f = 5/3, C = 6000 $. Cheapest feasible
// design: any point of a + b = 1.5, C = 1500 $. With E = eps/1000 the front is
//   min f s.t. a + b <= E:  b = 2a, a = E/3, f = 9/E          for E <= 4.5,
//                           b = 3,  a = E - 3, f = 1/(E-3) + 4/3  for E >= 4.5
// (Lagrange: 1/a^2 = 4/b^2). 10 points: E = 1.5, 2, ..., 6.
#include "engine/design/pareto.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <set>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/design/study.h"
#include "engine/design/study_spec.h"

namespace hevsize::engine {
namespace {

using ::testing::HasSubstr;

constexpr int kBatNum = 5;
constexpr int kBatAh = 6;

StudySpec TwoVariableSpec() {
  StudySpec s;
  const auto& infos = DesignVariableInfos();
  for (int i = 0; i < kNumDesignVariables; ++i) {
    s.variables[i].free = i == kBatNum || i == kBatAh;
    s.variables[i].lower = infos[i].lower;
    s.variables[i].upper = infos[i].upper;
    s.variables[i].value = infos[i].baseline;
  }
  s.doe_size = 12;
  s.seed = 3;
  s.max_iterations = 200;
  s.max_evaluations = kMaxStudyEvaluations;
  s.xtol = 1e-9;
  s.ftol = 1e-12;
  s.fd_step = 1e-6;
  return s;
}

double Fuel(const DesignVariables& d) { return 1 / d.bat_num + 4 / d.bat_ah; }

ConstraintEvaluator Constraints() {
  return [](const DesignVariables& d) {
    ConstraintEvaluation e;
    const double v = (1.5 - (d.bat_num + d.bat_ah)) / 1.5;
    e.scaled = {-1.0, -1.0, -1.0, -1.0, v};
    e.ok = v <= 0;
    if (!e.ok) e.violations = "a + b < 1.5";
    return e;
  };
}

StudyCostModel Cost() {
  StudyCostModel m;
  m.cost = [](const DesignVariables& d) {
    ComponentCost c;
    c.battery_usd = 1000 * (d.bat_num + d.bat_ah);
    c.retail_usd = c.battery_usd;
    return c;
  };
  m.retail_gradient = [](const DesignVariables&) {
    std::array<double, kNumDesignVariables> g{};
    g[kBatNum] = 1000;
    g[kBatAh] = 1000;
    return g;
  };
  return m;
}

struct Fake {
  std::vector<std::vector<DesignVariables>> batches;
  bool mark_cache_hits = false;
  double (*fuel)(const DesignVariables&) = Fuel;
  BatchEvaluator AsEvaluator() {
    return [this](const std::vector<DesignVariables>& designs) {
      batches.push_back(designs);
      std::vector<DpOutcome> out;
      for (const DesignVariables& d : designs) {
        DpOutcome o;
        o.status = DpOutcome::Status::kOptimal;
        o.objective = fuel(d);
        o.fuel_g = 100 * o.objective;
        o.cache_hit = mark_cache_hits;
        out.push_back(o);
      }
      return out;
    };
  }
  int designs() const {
    int n = 0;
    for (const auto& b : batches) n += static_cast<int>(b.size());
    return n;
  }
};

double FrontFuel(double eps_usd) {
  const double e = eps_usd / 1000;
  return e <= 4.5 ? 9 / e : 1 / (e - 3) + 4.0 / 3;
}

bool BitwiseEqual(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool BitwiseEqual(const DesignVariables& a, const DesignVariables& b) {
  const auto x = a.ToArray(), y = b.ToArray();
  return std::memcmp(x.data(), y.data(), sizeof(double) * x.size()) == 0;
}

ParetoResult RunFake(Fake& fake, const ParetoOptions& options = {}) {
  const BatchEvaluator ev = fake.AsEvaluator();
  const ConstraintEvaluator c = Constraints();
  const StudyCostModel cost = Cost();
  return RunParetoWith(TwoVariableSpec(), options, c, cost, ev);
}

TEST(ParetoTest, AnalyticTwoVariableFront) {
  Fake fake;
  const ParetoResult r = RunFake(fake);
  ASSERT_TRUE(r.ok) << r.message;
  // Fuel optimum (3, 3): f = 5/3, C = 6000.
  EXPECT_NEAR(r.fuel_optimum.l_per_100km, 5.0 / 3, 1e-6);
  EXPECT_NEAR(r.fuel_optimum.retail_cost_usd, 6000, 1e-3);
  // Cheapest: a + b = 1.5 (SLSQP keeps a 1e-6 scaled margin).
  EXPECT_NEAR(r.cheapest.retail_cost_usd, 1500, 1e-2);
  EXPECT_TRUE(r.cheapest.feasible);
  ASSERT_EQ(r.sweep.size(), 10u);
  ASSERT_EQ(r.front.size(), 10u);  // f strictly decreasing in eps: nothing dominated
  EXPECT_EQ(r.counts.points_dominated, 0);
  EXPECT_EQ(r.counts.points_infeasible, 0);
  // Every run gains far more than 0.001 L/100 km (9/E falls by >= 0.2 per
  // step): none stalled, nothing merged, no gap.
  EXPECT_EQ(r.counts.points_merged, 0);
  EXPECT_EQ(r.counts.points_stalled, 0);
  EXPECT_TRUE(r.gaps.empty());
  for (const ParetoPoint& p : r.sweep) EXPECT_EQ(p.run_outcome, ParetoRunOutcome::kOk) << p.outcome_detail;
  for (size_t k = 0; k < r.front.size(); ++k) {
    const ParetoPoint& p = r.front[k];
    const double eps = r.cheapest.retail_cost_usd + k * (6000 - r.cheapest.retail_cost_usd) / 9;
    EXPECT_NEAR(p.epsilon_usd, eps, 1e-3) << k;
    EXPECT_LE(p.retail_cost_usd, p.epsilon_usd * (1 + 1e-9)) << k;
    // Within 0.1 % of the analytic front (FD gradients, SLSQP tolerances).
    EXPECT_NEAR(p.l_per_100km, FrontFuel(p.epsilon_usd), 1e-3 * FrontFuel(p.epsilon_usd)) << k;
    EXPECT_TRUE(p.feasible);
    if (k > 0) {
      EXPECT_LT(p.l_per_100km, r.front[k - 1].l_per_100km);
      EXPECT_GT(p.retail_cost_usd, r.front[k - 1].retail_cost_usd);
    }
    if (k < 9) EXPECT_THAT(p.binding, ::testing::Contains("retail_cost <= eps")) << k;
    // TCO = retail + lifetime fuel cost of the spec's defaults.
    EXPECT_DOUBLE_EQ(p.tco_usd, p.retail_cost_usd + LifetimeFuelCostUsd(CostParameters{}, p.l_per_100km));
  }
  // E = 3 (k = 3): a = 1, b = 2.
  EXPECT_NEAR(r.front[3].design.bat_num, 1.0, 2e-3);
  EXPECT_NEAR(r.front[3].design.bat_ah, 2.0, 2e-3);
  // The last point is the fuel optimum, both variables at their upper bound.
  EXPECT_THAT(r.front[9].binding, ::testing::Contains("bat_num = upper"));
  // TCO-optimal point: the least tco_usd on the front, marked once.
  ASSERT_GE(r.tco_index, 0);
  int marked = 0;
  for (size_t k = 0; k < r.front.size(); ++k) {
    marked += r.front[k].tco_optimal;
    EXPECT_GE(r.front[k].tco_usd, r.front[r.tco_index].tco_usd);
  }
  EXPECT_EQ(marked, 1);
  EXPECT_TRUE(r.front[r.tco_index].tco_optimal);
  // Counts: every DP run went through the one evaluator.
  EXPECT_EQ(r.counts.dp_runs, fake.designs());
  EXPECT_GT(r.counts.evaluated, r.study.counts.evaluated);
}

TEST(ParetoTest, WarmStartsEachRunFromItsNeighbour) {
  Fake fake;
  const ParetoResult r = RunFake(fake);
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_EQ(r.sweep.size(), 10u);
  EXPECT_TRUE(BitwiseEqual(r.sweep[0].start, r.cheapest.design));
  for (size_t k = 1; k < r.sweep.size(); ++k) {
    EXPECT_TRUE(BitwiseEqual(r.sweep[k].start, r.sweep[k - 1].design)) << k;
  }
  // A warm start is already on the previous front point: its own evaluation
  // is answered from the memo, never sent to the evaluator twice.
  EXPECT_GT(r.counts.repeated, r.study.counts.repeated);
  std::set<std::array<double, kNumDesignVariables>> seen;
  for (const auto& b : fake.batches) {
    for (const DesignVariables& d : b) EXPECT_TRUE(seen.insert(d.ToArray()).second) << "a design sent twice";
  }
}

TEST(ParetoTest, DeterministicBitForBitAndCacheHitsCounted) {
  Fake a, b;
  b.mark_cache_hits = true;
  const ParetoResult ra = RunFake(a);
  const ParetoResult rb = RunFake(b);
  ASSERT_EQ(ra.front.size(), rb.front.size());
  for (size_t k = 0; k < ra.front.size(); ++k) {
    EXPECT_TRUE(BitwiseEqual(ra.front[k].design, rb.front[k].design)) << k;
    EXPECT_TRUE(BitwiseEqual(ra.front[k].l_per_100km, rb.front[k].l_per_100km)) << k;
    EXPECT_TRUE(BitwiseEqual(ra.front[k].retail_cost_usd, rb.front[k].retail_cost_usd)) << k;
    EXPECT_TRUE(BitwiseEqual(ra.front[k].tco_usd, rb.front[k].tco_usd)) << k;
  }
  EXPECT_EQ(ra.counts.dp_runs, rb.counts.dp_runs);
  EXPECT_EQ(ra.counts.cache_hits, 0);
  EXPECT_EQ(rb.counts.cache_hits, rb.counts.dp_runs);
  EXPECT_EQ(ra.tco_index, rb.tco_index);
}

TEST(ParetoTest, FewerPointsKeepTheEnds) {
  Fake fake;
  ParetoOptions o;
  o.points = 3;
  const ParetoResult r = RunFake(fake, o);
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_EQ(r.front.size(), 3u);
  EXPECT_NEAR(r.front[0].l_per_100km, 6.0, 6e-3);        // E = 1.5: (0.5, 1.0)
  EXPECT_NEAR(r.front[1].l_per_100km, 9 / 3.75, 2.4e-3);  // E = 3.75
  EXPECT_NEAR(r.front[2].l_per_100km, 5.0 / 3, 1e-6);     // the fuel optimum
}

TEST(ParetoTest, ProgressHasOnePhaseEventPerSweepPoint) {
  Fake fake;
  const BatchEvaluator ev = fake.AsEvaluator();
  ParetoOptions o;
  o.points = 4;
  int points = 0, study_finished = 0;
  const ParetoResult r =
      RunParetoWith(TwoVariableSpec(), o, Constraints(), Cost(), ev, [&](const StudyEvent& e) {
        if (e.type == StudyEvent::Type::kFinished) ++study_finished;
        if (e.type == StudyEvent::Type::kPhase && e.message.rfind("pareto point ", 0) == 0) ++points;
      });
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(points, 4);
  EXPECT_EQ(study_finished, 1);
}

TEST(ParetoTest, CancelledBeforeTheStartReturnsNotOk) {
  Fake fake;
  const BatchEvaluator ev = fake.AsEvaluator();
  CancellationToken token;
  token.Cancel();
  const ParetoResult r = RunParetoWith(TwoVariableSpec(), {}, Constraints(), Cost(), ev, nullptr, &token);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.message, "cancelled");
  EXPECT_TRUE(r.front.empty());
}

// A plateau: below a + b = 4.2 no design has less than 3 "L/100 km"
// (fuel = max(f, 3) there). The front reaches f = 3 at E = 3 (a = 1, b = 2,
// 9/E = 3). The runs of E = 3.5 and 4 (eps_k = 1500 + 500 k, k = 4, 5) allow
// only a + b <= 4 < 4.2, where nothing is below 3: they cannot gain and
// stall at their start, the E = 3 point. E = 4.5 lets the run leave the
// plateau (a + b up to 4.5 > 4.2) and reach the analytic front again,
// f = 9/4.5 = 2 at 4500 $. So the one gap runs from the E = 3 point (3000 $)
// to the E = 4.5 point (4500 $) and names the bounds 3500 ... 4000 $.
double PlateauFuel(const DesignVariables& d) {
  const double f = Fuel(d);
  return d.bat_num + d.bat_ah < 4.2 ? std::max(f, 3.0) : f;
}

TEST(ParetoTest, StalledRunsLeaveAGapNamingTheirEpsilonRange) {
  Fake fake;
  fake.fuel = PlateauFuel;
  const ParetoResult r = RunFake(fake);
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_EQ(r.sweep.size(), 10u);
  for (int k : {4, 5}) {
    EXPECT_EQ(r.sweep[k].run_outcome, ParetoRunOutcome::kStalled) << k;
    EXPECT_THAT(r.sweep[k].outcome_detail, HasSubstr("ended at its start (3.0000 L/100 km)")) << k;
    EXPECT_NEAR(r.sweep[k].retail_cost_usd, 3000, 1e-2) << k;  // still the E = 3 design
  }
  for (int k : {0, 1, 2, 3, 6, 7, 8, 9}) EXPECT_EQ(r.sweep[k].run_outcome, ParetoRunOutcome::kOk) << k;
  EXPECT_EQ(r.counts.points_stalled, 2);
  EXPECT_EQ(r.counts.points_dominated, 2);  // both equal to the E = 3 point
  EXPECT_EQ(r.counts.points_merged, 0);
  ASSERT_EQ(r.front.size(), 8u);
  ASSERT_EQ(r.gaps.size(), 1u);
  const ParetoGap& g = r.gaps[0];
  EXPECT_NEAR(g.from_usd, 3000, 1e-2);
  EXPECT_NEAR(g.to_usd, 4500, 1e-2);
  EXPECT_NEAR(g.epsilon_from_usd, 3500, 1e-2);
  EXPECT_NEAR(g.epsilon_to_usd, 4000, 1e-2);
  EXPECT_EQ(g.stalled, 2);
  EXPECT_EQ(g.infeasible, 0);
  EXPECT_EQ(g.reason, "2 epsilon runs stalled (eps 3500 ... 4000 $)");
  EXPECT_THAT(r.message, HasSubstr(", 1 gap (stalled or infeasible epsilon runs)"));
  EXPECT_NEAR(r.front[4].l_per_100km, 2.0, 2e-3);  // the E = 4.5 point, past the gap
}

ParetoPoint Point(double eps, double retail, double fuel, double tco,
                  ParetoRunOutcome outcome = ParetoRunOutcome::kOk) {
  ParetoPoint p;
  p.epsilon_usd = eps;
  p.feasible = true;
  p.retail_cost_usd = retail;
  p.cost.retail_usd = retail;
  p.l_per_100km = fuel;
  p.tco_usd = tco;
  p.run_outcome = outcome;
  return p;
}

TEST(ParetoWithinResolutionTest, BothObjectivesWithinTheirResolution) {
  // At 26 688 $ the cost resolution is max(1, 1e-4 * 26688.73) = 2.67 $; the
  // fuel resolution is max(0.001, the points' grid error estimates).
  const ParetoPoint a = Point(26688.64, 26688.64, 21.0, 0);
  EXPECT_TRUE(ParetoWithinResolution(a, Point(27000, 26688.73, 20.9996, 0)));   // 0.09 $, 0.0004 L/100 km
  EXPECT_TRUE(ParetoWithinResolution(a, Point(27000, 26691.20, 20.9996, 0)));   // 2.56 $
  EXPECT_FALSE(ParetoWithinResolution(a, Point(27000, 26691.40, 20.9996, 0)));  // 2.76 $ > 2.67 $
  EXPECT_FALSE(ParetoWithinResolution(a, Point(27000, 26688.73, 20.9980, 0)));  // 0.002 L/100 km
  ParetoPoint coarse = Point(27000, 26688.73, 20.9980, 0);
  coarse.objective_error_estimate = 0.005;  // the DP's own error is larger
  EXPECT_TRUE(ParetoWithinResolution(a, coarse));
  // Below 10 000 $ the 1 $ floor: 0.9 $ apart is within, 1.1 $ not.
  EXPECT_TRUE(ParetoWithinResolution(Point(500, 500, 5, 0), Point(501, 500.9, 5, 0)));
  EXPECT_FALSE(ParetoWithinResolution(Point(500, 500, 5, 0), Point(501, 501.1, 5, 0)));
  ParetoPoint infeasible = a;
  infeasible.feasible = false;
  EXPECT_FALSE(ParetoWithinResolution(a, infeasible));
}

TEST(AssembleParetoFrontTest, MergesTheNearDuplicatePairAndListsTheStalledGap) {
  // The users' sweep: the 26 688.64 $ and 26 688.73 $ points (0.09 $ and
  // 0.0004 L/100 km apart) are one design at the front's resolution; keep
  // the one of less fuel (26 688.73 $). The runs of 28 500 $ and 29 000 $
  // stalled on it (equal to it: dropped as duplicates, outcome stalled), so
  // the front between 26 688.73 $ and the 30 000 $ point is unexplored.
  ParetoResult r;
  r.sweep = {Point(20000, 20000, 22.0, 85000),
             Point(26688.64, 26688.64, 21.0, 84500),
             Point(27000, 26688.73, 20.9996, 84000),
             Point(28500, 26688.73, 20.9996, 84000, ParetoRunOutcome::kStalled),
             Point(29000, 26688.73, 20.9996, 84000, ParetoRunOutcome::kStalled),
             Point(30000, 30000, 20.5, 86000)};
  AssembleParetoFront(&r);
  ASSERT_EQ(r.front.size(), 3u);
  EXPECT_EQ(r.front[0].retail_cost_usd, 20000);
  EXPECT_EQ(r.front[1].retail_cost_usd, 26688.73);
  EXPECT_EQ(r.front[2].retail_cost_usd, 30000);
  EXPECT_EQ(r.sweep[1].run_outcome, ParetoRunOutcome::kMerged);
  EXPECT_EQ(r.sweep[1].outcome_detail, "merged into the point of eps 27000 $ (0.09 $ and 0.0004 L/100 km apart)");
  EXPECT_EQ(r.sweep[0].run_outcome, ParetoRunOutcome::kOk);
  EXPECT_EQ(r.sweep[2].run_outcome, ParetoRunOutcome::kOk);
  EXPECT_EQ(r.sweep[3].run_outcome, ParetoRunOutcome::kStalled);
  EXPECT_EQ(r.sweep[5].run_outcome, ParetoRunOutcome::kOk);
  EXPECT_EQ(r.counts.points_merged, 1);
  EXPECT_EQ(r.counts.points_dominated, 2);
  EXPECT_EQ(r.counts.points_stalled, 2);
  EXPECT_EQ(r.counts.points_infeasible, 0);
  ASSERT_EQ(r.gaps.size(), 1u);
  EXPECT_EQ(r.gaps[0].from_usd, 26688.73);
  EXPECT_EQ(r.gaps[0].to_usd, 30000);
  EXPECT_EQ(r.gaps[0].epsilon_from_usd, 28500);
  EXPECT_EQ(r.gaps[0].epsilon_to_usd, 29000);
  EXPECT_EQ(r.gaps[0].reason, "2 epsilon runs stalled (eps 28500 ... 29000 $)");
  // TCO: 85 000, 84 000, 86 000 on the front: the second.
  EXPECT_EQ(r.tco_index, 1);
  EXPECT_TRUE(r.front[1].tco_optimal);
}

TEST(AssembleParetoFrontTest, InfeasibleBoundsBelowTheFrontAndAMixedGap) {
  // 1 000 $: no feasible design (below the first front point, 2 000 $): a gap
  // from the bound itself to 2 000 $. 3 500 $ infeasible and 4 000 $ stalled
  // both fall between the 3 000 $ and 5 000 $ points: one gap of both.
  ParetoResult r;
  ParetoPoint none = Point(1000, 0, 0, 0, ParetoRunOutcome::kInfeasible);
  none.feasible = false;
  ParetoPoint none2 = none;
  none2.epsilon_usd = 3500;
  r.sweep = {none, Point(2000, 2000, 6, 0), Point(3000, 3000, 5, 0), none2,
             Point(4000, 3000, 5, 0, ParetoRunOutcome::kStalled), Point(5000, 5000, 4, 0)};
  AssembleParetoFront(&r);
  ASSERT_EQ(r.front.size(), 3u);
  EXPECT_EQ(r.counts.points_infeasible, 2);
  EXPECT_EQ(r.counts.points_dominated, 1);
  ASSERT_EQ(r.gaps.size(), 2u);
  EXPECT_EQ(r.gaps[0].from_usd, 1000);
  EXPECT_EQ(r.gaps[0].to_usd, 2000);
  EXPECT_EQ(r.gaps[0].reason, "1 epsilon bound without a feasible design (eps 1000 $)");
  EXPECT_EQ(r.gaps[1].from_usd, 3000);
  EXPECT_EQ(r.gaps[1].to_usd, 5000);
  EXPECT_EQ(r.gaps[1].stalled, 1);
  EXPECT_EQ(r.gaps[1].infeasible, 1);
  EXPECT_EQ(r.gaps[1].reason, "1 epsilon run stalled, 1 epsilon bound without a feasible design (eps 3500 ... 4000 $)");
}

TEST(NonDominatedTest, DropsDominatedDuplicateAndNonFinite) {
  //            0    1    2    3    4    5    6
  const std::vector<double> cost = {3, 1, 2, 2, 4, 2, NAN};
  const std::vector<double> fuel = {1, 3, 2, 2.5, 1, 2, 0};
  // By cost: 1 (1, 3), 2 (2, 2), 5 (2, 2) duplicate, 3 (2, 2.5) dominated by 2,
  // 0 (3, 1), 4 (4, 1) dominated by 0; 6 not finite.
  EXPECT_EQ(NonDominated(cost, fuel), (std::vector<int>{1, 2, 0}));
  EXPECT_TRUE(NonDominated({}, {}).empty());
  EXPECT_EQ(NonDominated({5}, {7}), (std::vector<int>{0}));
}

TEST(ValidateParetoOptionsTest, NamesFieldAndBound) {
  EXPECT_TRUE(ValidateParetoOptions({}).ok());
  ParetoOptions o;
  o.points = 1;
  EXPECT_THAT(ValidateParetoOptions(o).message(), HasSubstr("ParetoOptions.points = 1 must be in [2, 100]"));
  o = {};
  o.max_iterations_per_point = 0;
  EXPECT_THAT(ValidateParetoOptions(o).message(), HasSubstr("ParetoOptions.max_iterations_per_point = 0"));
  o = {};
  o.binding_tolerance = 0;
  EXPECT_THAT(ValidateParetoOptions(o).message(), HasSubstr("ParetoOptions.binding_tolerance = 0 must be in (0, 1]"));
}

}  // namespace
}  // namespace hevsize::engine
