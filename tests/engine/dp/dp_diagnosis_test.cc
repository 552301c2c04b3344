// Copyright 2026 The hevsize Authors.
//
// Start feasibility and the infeasibility diagnosis of the DP
// (engine/dp/dp_diagnosis.h) on hand-written value and level tables: the
// feasible band of a layer, the last stage without a feasible node and its
// message, an empty band after it, the terminal-constraint case, and the
// initial-gear case (SOC_0 feasible only in gears other than the fixed gear 1,
// on a cycle at rest and on one that starts at 25 m/s).
#include "engine/dp/dp_diagnosis.h"
#include "engine/dp/dp_solver.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/cycle/drive_cycle.h"
#include "engine/dp/dp_options.h"
#include "engine/powertrain/design_variables.h"
#include "engine/powertrain/model_parameters.h"
#include "engine/powertrain/powertrain.h"
#include "tests/test_support.h"

namespace hevsize::engine {
namespace {

Powertrain Baseline() { return testing::BaselinePowertrain(); }

// 5 samples at 0, 2, 4, 2, 0 m/s, Ts = 1 s: 4 stages at t = 0, 1, 2, 3 s.
DriveCycle FourStages() { return testing::FlatCycle({0, 2, 4, 2, 0}, "diag"); }

// A workspace with 5 SOC nodes (0.4 .. 0.8) whose tables the tests write:
// every node feasible (J = 0, L = -1) until a test says otherwise.
class DpDiagnosisTest : public ::testing::Test {
 protected:
  DpDiagnosisTest() : pt_(Baseline()), cycle_(FourStages()) {
    DpOptions o;
    o.soc_step = 0.1;
    ws_.Prepare(pt_, cycle_, o);
    ws_.controls().BuildStages(pt_, cycle_, 0, ws_.stages());  // for the stage speeds
    for (int k = 0; k <= ws_.stages(); ++k) SetLayer(k, 0.0, -1.0);
  }
  void SetLayer(int k, double j, double l) {
    std::fill(ws_.value(k), ws_.value(k) + ws_.layer(), j);
    std::fill(ws_.level(k), ws_.level(k) + ws_.layer(), l);
  }
  // Node i of gear g (0-based) in layer k.
  void SetNode(int k, int g, int i, double j, double l) {
    ws_.value(k)[g * ws_.nodes() + i] = j;
    ws_.level(k)[g * ws_.nodes() + i] = l;
  }

  Powertrain pt_;
  DriveCycle cycle_;
  DpWorkspace ws_;
};

TEST_F(DpDiagnosisTest, StartFeasibility) {
  EXPECT_TRUE(DpStartIsFeasible(ws_, true, 0.6));
  EXPECT_TRUE(DpStartIsFeasible(ws_, false, 0.6));
  SetLayer(0, kDpUnreachableCost, 0.5);
  EXPECT_FALSE(DpStartIsFeasible(ws_, true, 0.6));
  EXPECT_FALSE(DpStartIsFeasible(ws_, false, 0.6));
  // Only gear 1 counts: a feasible gear 2 does not help.
  for (int i = 0; i < 5; ++i) SetNode(0, 1, i, 0.0, -1.0);
  EXPECT_FALSE(DpStartIsFeasible(ws_, true, 0.6));
  EXPECT_FALSE(DpStartIsFeasibleInGear(ws_, true, 0.6, 1));
  EXPECT_TRUE(DpStartIsFeasibleInGear(ws_, true, 0.6, 2));
  EXPECT_TRUE(DpStartIsFeasibleInGear(ws_, false, 0.6, 2));
  EXPECT_FALSE(DpStartIsFeasibleInGear(ws_, true, 0.6, 3));
  // Level set: L interpolated at SOC_0; naive: J below the feasible limit.
  SetNode(0, 0, 2, 0.0, -1e-3);  // node 2 is SOC 0.6
  EXPECT_TRUE(DpStartIsFeasible(ws_, true, 0.6));
  EXPECT_TRUE(DpStartIsFeasible(ws_, false, 0.6));
}

TEST_F(DpDiagnosisTest, FeasibleBandSpansEveryGear) {
  SetLayer(2, kDpUnreachableCost, 1.0);
  double low, high;
  EXPECT_FALSE(DpFeasibleSocBand(ws_, true, 2, &low, &high));
  EXPECT_FALSE(DpFeasibleSocBand(ws_, false, 2, &low, &high));
  EXPECT_EQ(low, kDpInf);
  EXPECT_EQ(high, -kDpInf);
  SetNode(2, 3, 1, 5.0, 0.0);   // gear 4 at SOC 0.5 (L = 0 is feasible)
  SetNode(2, 7, 3, 5.0, -0.2);  // gear 8 at SOC 0.7
  ASSERT_TRUE(DpFeasibleSocBand(ws_, true, 2, &low, &high));
  EXPECT_EQ(low, ws_.node_soc()[1]);
  EXPECT_EQ(high, ws_.node_soc()[3]);
  ASSERT_TRUE(DpFeasibleSocBand(ws_, false, 2, &low, &high));
  EXPECT_EQ(low, ws_.node_soc()[1]);
  EXPECT_EQ(high, ws_.node_soc()[3]);
}

TEST_F(DpDiagnosisTest, NamesTheLastStageWithoutAFeasibleNode) {
  SetLayer(1, kDpUnreachableCost, 1.0);  // stage 1 (t = 1 s): nothing feasible
  SetLayer(0, kDpUnreachableCost, 1.0);
  SetLayer(2, kDpUnreachableCost, 1.0);  // layer 2: feasible in [0.5, 0.7] only
  for (int i = 1; i <= 3; ++i) SetNode(2, 0, i, 1.0, -0.1);
  const DpInfeasibility d = DiagnoseDpInfeasibility(ws_, true, 0.6, cycle_);
  EXPECT_EQ(d.stage, 1);
  EXPECT_NEAR(d.soc_low, 0.5, 1e-15);
  EXPECT_NEAR(d.soc_high, 0.7, 1e-15);
  // Stage 1's mean speed is (2 + 4)/2 = 3 m/s = 10.8 km/h.
  EXPECT_EQ(d.message,
            "no control is feasible at stage 1 (t = 1 s, v = 10.8 km/h) from any SOC in [0.4, 0.8]; "
            "the feasible SOC band after it is [0.500, 0.700]");
}

TEST_F(DpDiagnosisTest, AnEmptyBandAfterTheStageIsNaN) {
  SetLayer(4, kDpUnreachableCost, 1.0);  // the terminal layer
  SetLayer(3, kDpUnreachableCost, 1.0);
  const DpInfeasibility d = DiagnoseDpInfeasibility(ws_, false, 0.6, cycle_);
  EXPECT_EQ(d.stage, 3);
  EXPECT_TRUE(std::isnan(d.soc_low));
  EXPECT_TRUE(std::isnan(d.soc_high));
  // Stage 3: (2 + 0)/2 = 1 m/s = 3.6 km/h; no band clause.
  EXPECT_EQ(d.message, "no control is feasible at stage 3 (t = 3 s, v = 3.6 km/h) from any SOC in [0.4, 0.8]");
}

TEST_F(DpDiagnosisTest, EveryStageFeasibleSomewhereNamesTheTerminalConstraint) {
  // Layer 0 feasible only at SOC 0.7 and 0.8: the start at 0.6 is not.
  SetLayer(0, kDpUnreachableCost, 1.0);
  SetNode(0, 2, 3, 0.0, -0.1);
  SetNode(0, 2, 4, 0.0, -0.2);
  ASSERT_FALSE(DpStartIsFeasible(ws_, true, 0.6));
  const DpInfeasibility d = DiagnoseDpInfeasibility(ws_, true, 0.6, cycle_);
  EXPECT_EQ(d.stage, -1);
  EXPECT_NEAR(d.soc_low, 0.7, 1e-15);
  EXPECT_EQ(d.soc_high, 0.8);
  EXPECT_EQ(d.message,
            "the terminal constraint SOC_N >= 0.6 cannot be met from SOC_0 = 0.6 in gear 1; "
            "feasible initial SOC band [0.700, 0.800]");
}

TEST_F(DpDiagnosisTest, FeasibleOnlyInOtherGearsNamesTheInitialGear) {
  // Layer 0: gear 1 infeasible everywhere, SOC 0.6 feasible in gears 3 and 9
  // (node 2) and gear 5 feasible at 0.8 only (not at 0.6).
  SetLayer(0, kDpUnreachableCost, 1.0);
  SetNode(0, 2, 2, 1.0, -0.1);
  SetNode(0, 8, 2, 1.0, -0.1);
  SetNode(0, 4, 4, 1.0, -0.1);
  ASSERT_FALSE(DpStartIsFeasible(ws_, true, 0.6));
  const DpInfeasibility d = DiagnoseDpInfeasibility(ws_, true, 0.6, cycle_);
  EXPECT_EQ(d.stage, -1);
  EXPECT_NEAR(d.soc_low, 0.6, 1e-15);
  EXPECT_EQ(d.soc_high, 0.8);
  // Stage 0 (0 -> 2 m/s, 1 m/s mean) has controls in gear 1 (omega_in =
  // 1/0.5*12.11*4.769 = 115.5 rad/s < Ms = 251.3 rad/s), so the message
  // blames the shift sequence, not stage 0.
  ASSERT_GT(ws_.controls().gear(0, 0).num_controls, 0);
  EXPECT_EQ(d.message,
            "no feasible start from SOC_0 = 0.6 in gear 1, the DP's initial gear (model spec section 3): "
            "no shift sequence from gear 1 reaches a feasible end; SOC_0 would be feasible with initial gears 3, 9");
  // Naive: the same by J alone.
  const DpInfeasibility n = DiagnoseDpInfeasibility(ws_, false, 0.6, cycle_);
  EXPECT_THAT(n.message, ::testing::EndsWith("SOC_0 would be feasible with initial gears 3, 9"));
}

// A cycle that starts moving starts in the best gear at SOC_0 (DpInitialGear;
// model spec section 3's gear 1 cannot drive it). 25 m/s from t = 0:
// omega_wheel = 50 rad/s, gear 1 turns at 50*12.11*4.769 = 2888 rad/s and
// gear 2 at 50*8.08*4.769 = 1927 rad/s, both above the motor's 2400 rpm =
// 251.3 rad/s: no control in either.
class DpDiagnosisMovingStartTest : public ::testing::Test {
 protected:
  void SetUp() override {
    DpOptions o;
    o.soc_step = 0.1;  // nodes 0.4, 0.5, 0.6, 0.7, 0.8
    ws_.Prepare(pt_, cycle_, o);
    ws_.controls().BuildStages(pt_, cycle_, 0, ws_.stages());
    for (int k = 0; k <= ws_.stages(); ++k) {
      std::fill(ws_.value(k), ws_.value(k) + ws_.layer(), kDpUnreachableCost);
      std::fill(ws_.level(k), ws_.level(k) + ws_.layer(), 1.0);
    }
  }
  // Layer 0, gear g (1-based): every node feasible with cost j.
  void FeasibleGear(int g, double j) {
    for (int i = 0; i < ws_.nodes(); ++i) {
      ws_.value(0)[(g - 1) * ws_.nodes() + i] = j;
      ws_.level(0)[(g - 1) * ws_.nodes() + i] = -1.0;
    }
  }
  const Powertrain pt_ = Baseline();
  const DriveCycle cycle_ = testing::FlatCycle(std::vector<double>(31, 25.0), "cruise");
  DpWorkspace ws_;
};

TEST_F(DpDiagnosisMovingStartTest, TheInitialGearIsTheBestAtSoc0) {
  ASSERT_TRUE(DpStartsMoving(cycle_));
  ASSERT_EQ(ws_.controls().gear(0, 0).num_controls, 0);
  ASSERT_EQ(ws_.controls().gear(0, 1).num_controls, 0);
  FeasibleGear(9, 3.0);
  EXPECT_EQ(DpInitialGear(ws_, true, 0.6, cycle_), 9);
  EXPECT_EQ(DpInitialGear(ws_, false, 0.6, cycle_), 9);
  EXPECT_TRUE(DpStartIsFeasibleInGear(ws_, true, 0.6, 9));
  FeasibleGear(8, 5.0);
  EXPECT_EQ(DpInitialGear(ws_, true, 0.6, cycle_), 9) << "the cheaper of the feasible gears";
  FeasibleGear(8, 3.0);
  EXPECT_EQ(DpInitialGear(ws_, true, 0.6, cycle_), 8) << "a tie: the lower gear";
  // From standstill the rule is the spec's, whatever layer 0 holds.
  const DriveCycle from_rest = testing::FlatCycle({0.0, 1.0, 2.0}, "launch");
  EXPECT_FALSE(DpStartsMoving(from_rest));
  EXPECT_EQ(DpInitialGear(ws_, true, 0.6, from_rest), kDpInitialGear);
}

TEST_F(DpDiagnosisMovingStartTest, NoFeasibleGearAtSoc0NamesTheTerminalConstraintForAnyGear) {
  // Gear 9 feasible at SOC 0.8 only: SOC_0 = 0.6 (level 1.0 interpolated)
  // is feasible in no gear; every stage has a feasible node.
  for (int k = 0; k <= ws_.stages(); ++k) {
    ws_.value(k)[8 * ws_.nodes() + 4] = 0.0;
    ws_.level(k)[8 * ws_.nodes() + 4] = -1.0;
  }
  const int g = DpInitialGear(ws_, true, 0.6, cycle_);
  EXPECT_FALSE(DpStartIsFeasibleInGear(ws_, true, 0.6, g));
  const DpInfeasibility d = DiagnoseDpInfeasibility(ws_, true, 0.6, cycle_);
  EXPECT_EQ(d.stage, -1);
  EXPECT_EQ(d.soc_low, 0.8);
  EXPECT_EQ(d.soc_high, 0.8);
  EXPECT_EQ(d.message,
            "the terminal constraint SOC_N >= 0.6 cannot be met from SOC_0 = 0.6 in any initial gear; "
            "feasible initial SOC band [0.800, 0.800]");
}

}  // namespace
}  // namespace hevsize::engine
