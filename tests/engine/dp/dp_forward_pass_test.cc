// Copyright 2026 The hevsize Authors.
//
// The DP's forward pass (engine/dp/dp_forward_pass.h): the scalar control
// choice on a hand-made battery step, the trajectory's bookkeeping after a
// real backward pass (it matches DpSolver::Solve bit for bit), and both
// failure checks on hand-written tables.
#include "engine/dp/dp_forward_pass.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "engine/cycle/drive_cycle.h"
#include "engine/dp/dp_backward_pass.h"
#include "engine/dp/dp_options.h"
#include "engine/dp/dp_solver.h"
#include "engine/dp/dp_workspace.h"
#include "engine/powertrain/design_variables.h"
#include "engine/powertrain/model_parameters.h"
#include "engine/powertrain/powertrain.h"
#include "tests/test_support.h"

namespace hevsize::engine {
namespace {

Powertrain Baseline() { return testing::BaselinePowertrain(); }

// Launch at 1 m/s^2 to 8 m/s, cruise, stop: 30 samples at Ts = 1 s.
DriveCycle Trip() {
  std::vector<double> v;
  for (int k = 0; k < 30; ++k) v.push_back(k == 0 || k == 29 ? 0.0 : std::min(8.0, 1.0 * k) - (k > 24 ? 1.6 * (k - 24) : 0));
  return testing::FlatCycle(v, "forward");
}

DpOptions Coarse() {
  DpOptions o;
  o.soc_step = 0.01;
  o.torque_controls = 5;
  o.min_span_cells = 0;  // the passes of one grid, as the solver without its span refinement
  return o;
}

// [0.4, 0.8] in 4 intervals; 600 A discharge, 360 A charge; 1e-3 SOC per A.
DpGrid FiveNodes() {
  DpGrid g;
  g.nodes = 5;
  g.soc_min = 0.4;
  g.soc_max = 0.8;
  g.step = 0.1;
  g.inv_step = 10;
  g.current_max = 600;
  g.current_min = -360;
  g.soc_per_amp = 1e-3;
  return g;
}

TEST(DpBestControlTest, LevelSetPrefersTheFeasibleControlNaiveTheCheapest) {
  const DpGrid g = FiveNodes();
  const double j_next[5] = {0, 1, 2, 3, 4};
  const double l_next[5] = {1, 1, -1, -1, -1};  // feasible from SOC 0.6 up
  // V_oc = 300 V, R = 0.1 Ohm. Control 0: P = 0 (I = 0, SOC stays 0.6), 5 g.
  // Control 1: P = 29 kW: disc = 300^2 - 4*0.1*29000 = 280^2, I = 58000/580
  // = 100 A, SOC 0.6 - 0.1 = 0.5 (J = 1, L = 1), 0 g. Control 2: P = 200 kW:
  // disc = 100^2, I = 400000/400 = 1000 A > 600 A: skipped.
  const double fuel[3] = {5, 0, 0};
  const double power[3] = {0, 29000, 200000};
  int chosen = -7;
  double current = -7;
  const DpCandidate ls = DpBestControl(true, fuel, power, 3, j_next, l_next, g, 0.6, 300, 0.1, 0.1, &chosen, &current);
  EXPECT_EQ(chosen, 0);
  EXPECT_EQ(current, 0.0);
  EXPECT_NEAR(ls.cost, 5 + 2, 1e-12);
  EXPECT_NEAR(ls.level, -1, 1e-12);  // the least level of all candidates
  const DpCandidate nv = DpBestControl(false, fuel, power, 3, j_next, l_next, g, 0.6, 300, 0.1, 0.1, &chosen, &current);
  EXPECT_EQ(chosen, 1);
  EXPECT_NEAR(current, 100, 1e-9);
  EXPECT_NEAR(nv.cost, 0 + 1, 1e-9);
  EXPECT_EQ(nv.level, -1.0);
}

TEST(DpBestControlTest, NoFeasibleControlFallsBackToTheLeastLevel) {
  const DpGrid g = FiveNodes();
  const double j_next[5] = {0, 0, 0, 0, 0};
  const double l_next[5] = {0.4, 0.3, 0.2, 0.1, 0.05};  // nothing feasible
  const double fuel[2] = {1, 2};
  const double power[2] = {29000, 0};  // to SOC 0.5 (L = 0.3), stay at 0.6 (L = 0.2)
  int chosen;
  double current;
  const DpCandidate c = DpBestControl(true, fuel, power, 2, j_next, l_next, g, 0.6, 300, 0.1, 0.1, &chosen, &current);
  EXPECT_EQ(chosen, 1);
  EXPECT_NEAR(c.cost, 2, 1e-12);
  EXPECT_NEAR(c.level, 0.2, 1e-12);
  // No control at all within the limits: unreachable, hard-infeasible level.
  const double too_much[1] = {200000};
  const DpCandidate none = DpBestControl(true, fuel, too_much, 1, j_next, l_next, g, 0.6, 300, 0.1, 0.1, &chosen,
                                         &current);
  EXPECT_EQ(chosen, -1);
  EXPECT_EQ(none.cost, kDpUnreachableCost);
  EXPECT_EQ(none.level, kDpHardInfeasibleLevel);
}

TEST(DpForwardPassTest, MatchesTheSolverAndKeepsItsBooks) {
  const Powertrain pt = Baseline();
  const DriveCycle cycle = Trip();
  const DpOptions o = Coarse();
  DpWorkspace ws;
  ws.Prepare(pt, cycle, o);
  RunDpBackwardPass(pt, cycle, o, ws, nullptr);
  DpResult r;
  ASSERT_TRUE(RunDpForwardPass(pt, cycle, o, ws, kDpInitialGear, &r)) << r.message;
  const DpTrajectory& tr = r.trajectory;
  const int n = ws.stages();
  ASSERT_EQ(tr.size(), n);
  ASSERT_EQ(static_cast<int>(tr.soc.size()), n + 1);
  EXPECT_EQ(tr.soc[0], 0.6);
  EXPECT_EQ(tr.gear[0] - tr.shift[0], 1);  // starts in gear 1
  double fuel = 0;
  int shifts = 0;
  for (int k = 0; k < n; ++k) {
    fuel += tr.fuel_rate_g_s[k] * 1.0;  // Ts = 1 s
    shifts += std::abs(tr.shift[k]);
    EXPECT_LE(std::abs(tr.shift[k]), 1);
    EXPECT_EQ(tr.soc[k + 1], tr.soc[k] - tr.battery_current_a[k] * ws.grid().soc_per_amp);
  }
  EXPECT_NEAR(r.fuel_g, fuel, 1e-9 * fuel);
  EXPECT_EQ(r.shifts, shifts);
  EXPECT_EQ(r.final_soc, tr.soc[n]);
  EXPECT_GE(r.final_soc, 0.6 - 1e-9);
  // The solver's orchestration gives the same numbers bit for bit.
  DpSolver solver(o);
  const DpResult s = solver.Solve(pt, cycle);
  ASSERT_EQ(s.termination, DpTermination::kOptimal);
  EXPECT_EQ(s.fuel_g, r.fuel_g);
  EXPECT_EQ(s.final_soc, r.final_soc);
  EXPECT_EQ(s.trajectory.soc, tr.soc);
  EXPECT_EQ(s.trajectory.gear, tr.gear);
}

TEST(DpForwardPassTest, InfeasibleTablesStopAtTheFirstStage) {
  const Powertrain pt = Baseline();
  const DriveCycle cycle = Trip();
  const DpOptions o = Coarse();
  DpWorkspace ws;
  ws.Prepare(pt, cycle, o);
  ws.controls().BuildStages(pt, cycle, 0, ws.stages());
  const size_t cells = (ws.stages() + 1) * ws.layer();
  std::fill(ws.value(0), ws.value(0) + cells, 0.0);
  std::fill(ws.level(0), ws.level(0) + cells, 0.5);  // every node infeasible
  DpResult r;
  EXPECT_FALSE(RunDpForwardPass(pt, cycle, o, ws, kDpInitialGear, &r));
  EXPECT_EQ(r.termination, DpTermination::kInfeasible);
  EXPECT_EQ(r.infeasible_stage, 0);
  EXPECT_EQ(r.message,
            "forward pass: no feasible control at stage 0 (t = 0 s) from SOC 0.6000 in gear 1 "
            "(grid too coarse near the boundary; refine soc_step)");
}

TEST(DpForwardPassTest, AFinalSocBelowTheStartFailsTheTerminalCheck) {
  // J = 0 and L = -1 everywhere: the pass takes the least fuel at every
  // stage, drives electrically and ends below SOC_0.
  const Powertrain pt = Baseline();
  const DriveCycle cycle = Trip();
  const DpOptions o = Coarse();
  DpWorkspace ws;
  ws.Prepare(pt, cycle, o);
  ws.controls().BuildStages(pt, cycle, 0, ws.stages());
  const size_t cells = (ws.stages() + 1) * ws.layer();
  std::fill(ws.value(0), ws.value(0) + cells, 0.0);
  std::fill(ws.level(0), ws.level(0) + cells, -1.0);
  DpResult r;
  EXPECT_FALSE(RunDpForwardPass(pt, cycle, o, ws, kDpInitialGear, &r));
  EXPECT_EQ(r.termination, DpTermination::kInfeasible);
  EXPECT_EQ(r.infeasible_stage, ws.stages() - 1);
  EXPECT_LT(r.final_soc, 0.6 - 1e-9);
  EXPECT_EQ(r.trajectory.size(), 0);  // cleared
  EXPECT_EQ(r.message.rfind("forward pass ends at SOC ", 0), 0u) << r.message;
  EXPECT_NE(r.message.find(" < SOC_0 = 0.6 (grid too coarse"), std::string::npos) << r.message;
}

}  // namespace
}  // namespace hevsize::engine
