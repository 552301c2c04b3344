// Copyright 2026 The hevsize Authors.
//
// The DP's backward pass (engine/dp/dp_backward_pass.h): the terminal layer,
// a standstill stage by hand, the block kernel against the scalar one of the
// forward pass at every node, the AVX2 kernel against the portable block
// kernel bit for bit, bit-identical tables for any thread count, the
// evaluation count and cancellation.
#include "engine/dp/dp_backward_pass.h"

#include <algorithm>
#include <cstring>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "engine/common/cancellation.h"
#include "engine/cycle/drive_cycle.h"
#include "engine/dp/dp_forward_pass.h"
#include "engine/dp/dp_options.h"
#include "engine/dp/dp_workspace.h"
#include "engine/powertrain/design_variables.h"
#include "engine/powertrain/model_parameters.h"
#include "engine/powertrain/powertrain.h"
#include "tests/test_support.h"

namespace hevsize::engine {
namespace {

Powertrain Baseline() { return testing::BaselinePowertrain(); }

DriveCycle MakeCycle(const std::vector<double>& speed) { return testing::FlatCycle(speed, "backward"); }

// Launch, cruise at 8 m/s, stop: 30 samples.
DriveCycle Trip() {
  std::vector<double> v;
  for (int k = 0; k < 30; ++k) v.push_back(k == 0 || k == 29 ? 0.0 : std::min(8.0, 1.0 * k) - (k > 24 ? 1.6 * (k - 24) : 0));
  return MakeCycle(v);
}

DpOptions Coarse(DpBoundaryMethod boundary = DpBoundaryMethod::kLevelSet, int threads = 1) {
  DpOptions o;
  o.soc_step = 0.01;  // 41 nodes
  o.torque_controls = 5;
  o.boundary = boundary;
  o.threads = threads;
  return o;
}

TEST(DpBackwardPassTest, TerminalLayer) {
  const Powertrain pt = Baseline();
  const DriveCycle cycle = Trip();
  const double soc0 = PaperModel().battery.soc_initial;  // 0.6
  for (DpBoundaryMethod m : {DpBoundaryMethod::kLevelSet, DpBoundaryMethod::kNaive}) {
    SCOPED_TRACE(DpBoundaryMethodName(m));
    DpWorkspace ws;
    ws.Prepare(pt, cycle, Coarse(m));
    ASSERT_FALSE(RunDpBackwardPass(pt, cycle, Coarse(m), ws, nullptr).cancelled);
    const double* j = ws.value(ws.stages());
    const double* l = ws.level(ws.stages());
    for (int g = 0; g < ws.gears(); ++g) {
      for (int i = 0; i < ws.nodes(); ++i) {
        const double soc = ws.node_soc()[i];
        const bool ok = soc >= soc0 - kDpSocTolerance;
        const size_t at = static_cast<size_t>(g) * ws.nodes() + i;
        if (m == DpBoundaryMethod::kLevelSet) {
          EXPECT_EQ(j[at], 0.0);
          EXPECT_EQ(l[at], soc0 - soc);  // L_N = SOC_0 - SOC
        } else {
          EXPECT_EQ(j[at], ok ? 0.0 : kDpUnreachableCost);
          EXPECT_EQ(l[at], ok ? -1.0 : 1.0);
        }
      }
    }
  }
}

TEST(DpBackwardPassTest, StandstillStageCarriesTheTerminalLayerOver) {
  // One stage at v = 0: one control (no fuel, no battery power), so
  // J_0 = J_1 = 0 and L_0 = L_1 = SOC_0 - SOC in every gear (staying in gear
  // costs nothing, shifting costs beta).
  const Powertrain pt = Baseline();
  const DriveCycle cycle = MakeCycle({0.0, 0.0});
  DpWorkspace ws;
  ws.Prepare(pt, cycle, Coarse());
  const DpBackwardPassResult r = RunDpBackwardPass(pt, cycle, Coarse(), ws, nullptr);
  ASSERT_FALSE(r.cancelled);
  for (int g = 0; g < ws.gears(); ++g) {
    ASSERT_EQ(ws.controls().gear(0, g).num_controls, 1);
    ASSERT_EQ(ws.controls().fuel_g(0, g)[0], 0.0);
    ASSERT_EQ(ws.controls().battery_power_w(0, g)[0], 0.0);
  }
  EXPECT_EQ(r.evaluations, 9 * 41);  // 9 gears x 1 control x 41 nodes
  for (size_t at = 0; at < ws.layer(); ++at) {
    EXPECT_EQ(ws.value(0)[at], 0.0);
    EXPECT_NEAR(ws.level(0)[at], ws.level(1)[at], 1e-15);  // L_1 interpolated at the node
  }
}

TEST(DpBackwardPassTest, BlockKernelMatchesTheScalarKernelAtEveryNode) {
  const Powertrain pt = Baseline();
  const DriveCycle cycle = Trip();
  for (DpBoundaryMethod m : {DpBoundaryMethod::kLevelSet, DpBoundaryMethod::kNaive}) {
    SCOPED_TRACE(DpBoundaryMethodName(m));
    const bool level_set = m == DpBoundaryMethod::kLevelSet;
    DpWorkspace ws;
    ws.Prepare(pt, cycle, Coarse(m));
    RunDpBackwardPass(pt, cycle, Coarse(m), ws, nullptr);
    const DpNodeArrays na = ws.node_arrays();
    const int n = ws.nodes();
    std::vector<double> q(n), lq(n), scratch(4 * n);
    int compared = 0;
    for (int k = 0; k < ws.stages(); ++k) {
      for (int g = 0; g < ws.gears(); ++g) {
        const StageGear& sg = ws.controls().gear(k, g);
        if (sg.num_controls == 0) continue;
        const double* fuel = ws.controls().fuel_g(k, g);
        const double* power = ws.controls().battery_power_w(k, g);
        const double* jn = ws.value(k + 1) + g * n;
        const double* ln = ws.level(k + 1) + g * n;
        std::vector<double> ab(2 * n);
        DpCubicRow(jn, ln, n, 0, n, ab.data(), scratch.data());  // the cubic cells DpBestControl computes on the fly
        DpBestControlBlock(level_set, fuel, power, sg.num_controls, jn, ln, ab.data(), ws.grid(), na, 0, n, q.data(),
                           lq.data(), scratch.data());
        for (int i = 0; i < n; ++i) {
          int chosen;
          double current;
          const DpCandidate c = DpBestControl(level_set, fuel, power, sg.num_controls, jn, ln, ws.grid(), na.soc[i],
                                              na.voc[i], na.r4_dis[i] / 4, na.r4_chg[i] / 4, &chosen, &current);
          ASSERT_EQ(q[i], c.cost) << "stage " << k << " gear " << g << " node " << i;
          ASSERT_EQ(lq[i], c.level) << "stage " << k << " gear " << g << " node " << i;
          ++compared;
        }
      }
    }
    EXPECT_GT(compared, 1000);
  }
}

TEST(DpBackwardPassTest, KernelSelection) {
  EXPECT_STREQ(DpKernelName(DpKernel::kScalar), "scalar");
  EXPECT_STREQ(DpKernelName(DpKernel::kAvx2), "avx2");
  EXPECT_TRUE(DpKernelAvailable(DpKernel::kScalar));
  EXPECT_TRUE(DpKernelAvailable(DpActiveKernel()));
}

// Bitwise equality (tells -0 from +0, unlike ==).
bool SameBits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

TEST(DpBackwardPassTest, Avx2KernelMatchesThePortableKernelBitForBit) {
  if (!DpKernelAvailable(DpKernel::kAvx2)) GTEST_SKIP() << "this CPU has no AVX2";
  // The default grid (161 nodes), the coarse one (41), and a small battery
  // (bat_ah 0.5: many candidates beyond the current limits or the window);
  // the layers of a real backward pass, then the same layers with
  // unreachable cells, hard levels and signed zeros mixed in; blocks of every
  // alignment, including ones shorter than a vector (the AVX2 kernel falls
  // back) and ones that end inside a vector.
  DesignVariables small = BaselineDesign();
  small.bat_ah = 0.5;
  // The wear cost of model spec 13.2 (hevsize-2027, the TCO study's price)
  // adds a table interpolation per candidate to both kernels.
  struct Case {
    const char* label;
    Powertrain pt;
    double soc_step;
    double pack_wear_g_per_kwh = 0;
  };
  const ModelParameters wear_model = *ModelForProfile(kHevsize2027Profile);
  const Case cases[] = {{"baseline, default grid", Baseline(), 0.0025},
                        {"baseline, coarse grid", Baseline(), 0.01},
                        {"bat_ah 0.5, default grid", Powertrain::Create(PaperModel(), small).value(), 0.0025},
                        {"baseline, wear cost", Powertrain::Create(wear_model, BaselineDesign()).value(), 0.0025,
                         529272.0},
                        {"bat_ah 0.5, wear cost", Powertrain::Create(wear_model, small).value(), 0.0025, 529272.0}};
  const DriveCycle cycle = Trip();
  int compared = 0;
  for (const Case& cs : cases) {
    for (DpBoundaryMethod m : {DpBoundaryMethod::kLevelSet, DpBoundaryMethod::kNaive}) {
      SCOPED_TRACE(std::string(cs.label) + ", " + DpBoundaryMethodName(m));
      const bool level_set = m == DpBoundaryMethod::kLevelSet;
      DpOptions o = Coarse(m);
      o.soc_step = cs.soc_step;
      o.torque_controls = 11;
      o.pack_wear_g_per_kwh = cs.pack_wear_g_per_kwh;
      DpWorkspace ws;
      ws.Prepare(cs.pt, cycle, o);
      ASSERT_EQ(ws.grid().wear_g != nullptr, cs.pack_wear_g_per_kwh > 0);
      RunDpBackwardPass(cs.pt, cycle, o, ws, nullptr);
      const DpNodeArrays na = ws.node_arrays();
      const int n = ws.nodes();
      std::vector<double> scratch(4 * n);
      for (int variant = 0; variant < 2; ++variant) {
        for (int k = 0; k < ws.stages(); ++k) {
          for (int g = 0; g < ws.gears(); ++g) {
            const StageGear& sg = ws.controls().gear(k, g);
            if (sg.num_controls == 0) continue;
            std::vector<double> jn(ws.value(k + 1) + g * n, ws.value(k + 1) + (g + 1) * n);
            std::vector<double> ln(ws.level(k + 1) + g * n, ws.level(k + 1) + (g + 1) * n);
            if (variant == 1) {
              for (int i = 0; i < n; ++i) {
                if (i % 7 == 3) jn[i] = kDpUnreachableCost;
                if (i % 5 == 1) ln[i] = kDpHardInfeasibleLevel;
                if (i % 11 == 4) ln[i] = -0.0;
                if (i % 13 == 6) ln[i] = 0.0;
              }
            }
            std::vector<double> ab(2 * n);
            DpCubicRow(jn.data(), ln.data(), n, 0, n, ab.data(), scratch.data());
            const std::pair<int, int> blocks[] = {{0, n}, {1, n}, {3, n - 2}, {0, 4}, {5, 9}, {2, 5}, {n - 6, n}};
            for (const auto& [i0, i1] : blocks) {
              std::vector<double> q_ref(n, 7.0), l_ref(n, 7.0), q(n, 7.0), l(n, 7.0);
              DpBestControlBlockWith(DpKernel::kScalar, level_set, ws.controls().fuel_g(k, g),
                                     ws.controls().battery_power_w(k, g), sg.num_controls, jn.data(), ln.data(),
                                     ab.data(), ws.grid(), na, i0, i1, q_ref.data(), l_ref.data(), scratch.data());
              DpBestControlBlockWith(DpKernel::kAvx2, level_set, ws.controls().fuel_g(k, g),
                                     ws.controls().battery_power_w(k, g), sg.num_controls, jn.data(), ln.data(),
                                     ab.data(), ws.grid(), na, i0, i1, q.data(), l.data(), scratch.data());
              // Equal inside the block, untouched (7) outside it.
              ASSERT_TRUE(SameBits(q, q_ref)) << "stage " << k << " gear " << g << " block " << i0 << ".." << i1;
              ASSERT_TRUE(SameBits(l, l_ref)) << "stage " << k << " gear " << g << " block " << i0 << ".." << i1;
              ++compared;
            }
          }
        }
      }
    }
  }
  EXPECT_GT(compared, 5000);
}

// The cubic cells of every layer of a real backward pass, and of the same
// layers with unreachable and infeasible nodes mixed in, in blocks of every
// alignment: the AVX2 row equals the portable one bit for bit.
TEST(DpBackwardPassTest, Avx2CubicRowMatchesThePortableOneBitForBit) {
  if (!DpKernelAvailable(DpKernel::kAvx2)) GTEST_SKIP() << "this CPU has no AVX2";
  const Powertrain pt = Baseline();
  const DriveCycle cycle = Trip();
  DpOptions o = Coarse();
  o.soc_step = 0.0025;
  DpWorkspace ws;
  ws.Prepare(pt, cycle, o);
  RunDpBackwardPass(pt, cycle, o, ws, nullptr);
  const int n = ws.nodes();
  std::vector<double> scratch(3 * n);
  int compared = 0;
  for (int variant = 0; variant < 2; ++variant) {
    for (int k = 0; k <= ws.stages(); ++k) {
      for (int g = 0; g < ws.gears(); ++g) {
        std::vector<double> jn(ws.value(k) + g * n, ws.value(k) + (g + 1) * n);
        std::vector<double> ln(ws.level(k) + g * n, ws.level(k) + (g + 1) * n);
        if (variant == 1) {
          for (int i = 0; i < n; ++i) {
            if (i % 17 == 3) jn[i] = kDpUnreachableCost;
            if (i % 13 == 5) ln[i] = 0.001;
            if (i % 11 == 4) ln[i] = -0.0;
          }
        }
        const std::pair<int, int> blocks[] = {{0, n}, {1, n}, {3, n - 2}, {0, 5}, {5, 12}, {2, 4}, {n - 7, n}};
        for (const auto& [c0, c1] : blocks) {
          std::vector<double> ref(2 * n, 7.0), avx(2 * n, 7.0);
          DpCubicRowWith(DpKernel::kScalar, jn.data(), ln.data(), n, c0, c1, ref.data(), scratch.data());
          DpCubicRowWith(DpKernel::kAvx2, jn.data(), ln.data(), n, c0, c1, avx.data(), scratch.data());
          ASSERT_TRUE(SameBits(avx, ref)) << "layer " << k << " gear " << g << " cells " << c0 << ".." << c1;
          ++compared;
        }
      }
    }
  }
  EXPECT_GT(compared, 1000);
}

TEST(DpBackwardPassTest, TablesAreBitIdenticalForAnyThreadCount) {
  const Powertrain pt = Baseline();
  const DriveCycle cycle = Trip();
  DpWorkspace one;
  one.Prepare(pt, cycle, Coarse());
  const DpBackwardPassResult r1 = RunDpBackwardPass(pt, cycle, Coarse(), one, nullptr);
  const size_t cells = (one.stages() + 1) * one.layer();
  for (int threads : {2, 3, 7}) {
    SCOPED_TRACE(threads);
    DpWorkspace ws;
    ws.Prepare(pt, cycle, Coarse(DpBoundaryMethod::kLevelSet, threads));
    ASSERT_EQ(ws.threads(), threads);
    const DpBackwardPassResult r = RunDpBackwardPass(pt, cycle, Coarse(DpBoundaryMethod::kLevelSet, threads), ws, nullptr);
    EXPECT_EQ(r.evaluations, r1.evaluations);
    EXPECT_TRUE(std::equal(ws.value(0), ws.value(0) + cells, one.value(0)));
    EXPECT_TRUE(std::equal(ws.level(0), ws.level(0) + cells, one.level(0)));
  }
}

// A late joiner (the second thread runs other work first, then shares the
// remaining stages) leaves the same tables as one thread, whether it joins
// at once, somewhere in the middle (after a whole backward pass of its own)
// or never (after thread 0 has finished).
TEST(DpBackwardPassTest, LateJoinerGivesTheSameTables) {
  const Powertrain pt = Baseline();
  const DriveCycle cycle = Trip();
  DpWorkspace one;
  one.Prepare(pt, cycle, Coarse());
  RunDpBackwardPass(pt, cycle, Coarse(), one, nullptr);
  const size_t cells = (one.stages() + 1) * one.layer();
  const DpOptions two = Coarse(DpBoundaryMethod::kLevelSet, 2);
  DpWorkspace other;
  other.Prepare(pt, cycle, Coarse());
  const std::function<void()> nothing = [] {};
  const std::function<void()> a_pass = [&] { RunDpBackwardPass(pt, cycle, Coarse(), other, nullptr); };
  const std::function<void()> three_passes = [&] {
    for (int i = 0; i < 3; ++i) RunDpBackwardPass(pt, cycle, Coarse(), other, nullptr);
  };
  for (const std::function<void()>* before : {&nothing, &a_pass, &three_passes}) {
    DpWorkspace ws;
    ws.Prepare(pt, cycle, two);
    ASSERT_EQ(ws.threads(), 2);
    const DpBackwardPassResult r = RunDpBackwardPass(pt, cycle, two, ws, nullptr, before);
    EXPECT_FALSE(r.cancelled);
    EXPECT_TRUE(r.joined_at_stage == -2 || (r.joined_at_stage >= 0 && r.joined_at_stage < ws.stages()))
        << r.joined_at_stage;
    EXPECT_TRUE(std::equal(ws.value(0), ws.value(0) + cells, one.value(0)));
    EXPECT_TRUE(std::equal(ws.level(0), ws.level(0) + cells, one.level(0)));
  }
}

// The late joiner's setup (thread 1 maps the fresh pages and builds the
// stage tables chunk by chunk from the top, 32 layers at a time, while thread
// 0 runs the stages): on 300 stages at the default grid (161 nodes: 3.5 MB
// per table, so the pages are populated, and 10 chunks) the tables equal the
// one-thread pass's bit for bit, whether thread 1 joins at once or after a
// backward pass of its own.
TEST(DpBackwardPassTest, LateJoinerSetupOnALongCycleGivesTheSameTables) {
  const Powertrain pt = Baseline();
  std::vector<double> v;
  for (int rep = 0; rep < 10; ++rep) {
    for (int k = 0; k < 30; ++k) v.push_back(k == 0 ? 0.0 : std::min(8.0, 1.0 * k) - (k > 24 ? 1.6 * (k - 24) : 0));
  }
  v.push_back(0.0);
  const DriveCycle cycle = MakeCycle(v);
  DpOptions o;  // the default grid and controls
  DpWorkspace one;
  one.Prepare(pt, cycle, o);
  ASSERT_EQ(one.stages(), 300);
  ASSERT_EQ(one.nodes(), 161);
  RunDpBackwardPass(pt, cycle, o, one, nullptr);
  const size_t cells = (one.stages() + 1) * one.layer();
  DpOptions two = o;
  two.threads = 2;
  DpWorkspace other;
  other.Prepare(pt, cycle, o);
  const std::function<void()> nothing = [] {};
  const std::function<void()> a_pass = [&] { RunDpBackwardPass(pt, cycle, o, other, nullptr); };
  for (const std::function<void()>* before : {&nothing, &a_pass}) {
    DpWorkspace ws;
    ws.Prepare(pt, cycle, two);
    ASSERT_TRUE(ws.tables_fresh());
    ASSERT_FALSE(ws.stage_tables_ready());
    const DpBackwardPassResult r = RunDpBackwardPass(pt, cycle, two, ws, nullptr, before);
    EXPECT_FALSE(r.cancelled);
    EXPECT_TRUE(std::equal(ws.value(0), ws.value(0) + cells, one.value(0)));
    EXPECT_TRUE(std::equal(ws.level(0), ws.level(0) + cells, one.level(0)));
    for (int k = 0; k < ws.stages(); k += 37) {
      for (int g = 0; g < ws.gears(); ++g) {
        ASSERT_EQ(ws.controls().gear(k, g).num_controls, one.controls().gear(k, g).num_controls) << k << " " << g;
      }
    }
  }
}

TEST(DpBackwardPassTest, EvaluationsCountControlsTimesNodes) {
  const Powertrain pt = Baseline();
  const DriveCycle cycle = Trip();
  DpWorkspace ws;
  ws.Prepare(pt, cycle, Coarse());
  const DpBackwardPassResult r = RunDpBackwardPass(pt, cycle, Coarse(), ws, nullptr);
  std::int64_t controls = 0;
  for (int k = 0; k < ws.stages(); ++k) {
    for (int g = 0; g < ws.gears(); ++g) controls += ws.controls().gear(k, g).num_controls;
  }
  EXPECT_GT(controls, ws.stages());
  EXPECT_EQ(r.evaluations, controls * 41);
}

TEST(DpBackwardPassTest, ACancelledTokenIsReported) {
  const Powertrain pt = Baseline();
  const DriveCycle cycle = Trip();
  CancellationToken token;
  token.Cancel();
  for (int threads : {1, 2}) {
    DpWorkspace ws;
    ws.Prepare(pt, cycle, Coarse(DpBoundaryMethod::kLevelSet, threads));
    EXPECT_TRUE(RunDpBackwardPass(pt, cycle, Coarse(DpBoundaryMethod::kLevelSet, threads), ws, &token).cancelled);
  }
}

}  // namespace
}  // namespace hevsize::engine
