// Copyright 2026 The hevsize Authors.
//
// DpWorkspace (engine/dp/dp_workspace.h): the grid of the paper battery, the
// sizes and node arrays after Prepare(), the working-memory figure, reuse
// without reallocation when the dimensions fit, fresh tables and their
// parallel first touch.
#include "engine/dp/dp_workspace.h"

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

#include <gtest/gtest.h>

#include "engine/cycle/drive_cycle.h"
#include "engine/dp/dp_backward_pass.h"
#include "engine/dp/dp_options.h"
#include "engine/powertrain/design_variables.h"
#include "engine/powertrain/model_parameters.h"
#include "engine/powertrain/powertrain.h"
#include "tests/test_support.h"

namespace hevsize::engine {
namespace {

Powertrain Baseline() { return testing::BaselinePowertrain(); }

// A launch to 5 m/s and a stop, `n` samples at Ts = 1 s.
DriveCycle Cycle(int n) {
  std::vector<double> v;
  for (int k = 0; k < n; ++k) {
    v.push_back(k == 0 || k == n - 1 ? 0.0 : 5.0 * (k < n / 2 ? static_cast<double>(k) / (n / 2) : 1.0));
  }
  return testing::FlatCycle(v, "ws");
}

TEST(DpWorkspaceTest, GridOfThePaperBattery) {
  const Powertrain pt = Baseline();
  const DpGrid g = DpWorkspace::MakeGrid(pt, DpOptions{});
  EXPECT_EQ(g.nodes, 161);  // 0.4/0.0025 + 1
  EXPECT_EQ(g.soc_min, 0.4);
  EXPECT_EQ(g.soc_max, 0.8);
  EXPECT_NEAR(g.step, 0.0025, 1e-15);
  EXPECT_NEAR(g.inv_step, 400, 1e-9);
  // 60 Ah: 10C = 600 A discharge, 6C = 360 A charge; Ts/C_b = 1/(60*3600) per A.
  EXPECT_NEAR(g.current_max, 600, 1e-9);
  EXPECT_NEAR(g.current_min, -360, 1e-9);
  EXPECT_NEAR(g.soc_per_amp, 1.0 / 216000.0, 1e-18);
  DpOptions coarse;
  coarse.soc_step = 0.1;
  EXPECT_EQ(DpWorkspace::MakeGrid(pt, coarse).nodes, 5);
}

TEST(DpWorkspaceTest, PrepareSizesAndFillsTheNodeArrays) {
  const Powertrain pt = Baseline();
  const DriveCycle cycle = Cycle(20);
  DpOptions o;
  o.soc_step = 0.1;  // 5 nodes
  o.threads = 8;     // more than nodes: capped
  DpWorkspace ws;
  ws.Prepare(pt, cycle, o);
  EXPECT_EQ(ws.stages(), 19);
  EXPECT_EQ(ws.gears(), 9);
  EXPECT_EQ(ws.nodes(), 5);
  EXPECT_EQ(ws.threads(), 5);
  EXPECT_EQ(ws.layer(), 45u);
  EXPECT_EQ(ws.controls().num_stages(), 19);
  EXPECT_EQ(ws.controls().slots(), o.torque_controls + 1);
  // Layers are `layer` doubles apart.
  EXPECT_EQ(ws.value(1) - ws.value(0), 45);
  EXPECT_EQ(ws.level(19) - ws.level(0), 19 * 45);

  const DpNodeArrays na = ws.node_arrays();
  const Battery& b = pt.battery();
  const std::vector<double> expected_soc = {0.4, 0.5, 0.6, 0.7, 0.8};
  ASSERT_EQ(ws.node_soc().size(), 5u);
  for (int i = 0; i < 5; ++i) {
    SCOPED_TRACE(i);
    EXPECT_NEAR(na.soc[i], expected_soc[i], 1e-15);
    EXPECT_EQ(na.voc[i], b.OpenCircuitVoltage(na.soc[i]));
    EXPECT_EQ(na.voc2[i], na.voc[i] * na.voc[i]);
    EXPECT_EQ(na.r4_dis[i], 4 * b.Resistance(na.soc[i], 1.0));
    EXPECT_EQ(na.r4_chg[i], 4 * b.Resistance(na.soc[i], -1.0));
  }
  EXPECT_EQ(na.soc[4], 0.8);  // the last node exactly
  // 25 modules at SOC 0.6: V_oc = 25 * 12.556 V.
  EXPECT_NEAR(na.voc[2], 25 * 12.556, 1e-9);
}

TEST(DpWorkspaceTest, MemoryBytesCountsTablesNodesAndThreadArrays) {
  const Powertrain pt = Baseline();
  const DriveCycle cycle = Cycle(20);
  DpOptions o;
  o.soc_step = 0.1;
  o.threads = 2;
  DpWorkspace ws;
  ws.Prepare(pt, cycle, o);
  // J and L: 2 x 20 layers x 45; nodes: 4 x 5; per thread q, lq, the shifted
  // and the extended layer: 6 x 2 threads x 45; the cubic cells: 2 slots x
  // 2 x 45.
  const size_t doubles = 2 * 20 * 45 + 4 * 5 + 6 * 2 * 45 + 4 * 45;
  EXPECT_EQ(ws.memory_bytes(), ws.controls().memory_bytes() + doubles * sizeof(double));
}

TEST(DpWorkspaceTest, ReusesItsTablesWhenTheDimensionsFit) {
  const Powertrain pt = Baseline();
  DpOptions o;
  o.soc_step = 0.1;
  DpWorkspace ws;
  ws.Reserve(40, 9, 5);
  const double* value = ws.value(0);
  const double* level = ws.level(0);
  ws.Prepare(pt, Cycle(41), o);  // 40 stages: fits the reservation
  EXPECT_EQ(ws.value(0), value);
  EXPECT_EQ(ws.level(0), level);
  const size_t bytes = ws.memory_bytes();
  ws.Prepare(pt, Cycle(21), o);  // smaller: same tables, same capacity
  EXPECT_EQ(ws.value(0), value);
  EXPECT_EQ(ws.stages(), 20);
  EXPECT_EQ(ws.memory_bytes(), bytes);
  ws.Prepare(pt, Cycle(81), o);  // larger: grows
  EXPECT_EQ(ws.stages(), 80);
  EXPECT_GT(ws.memory_bytes(), bytes);
}

TEST(DpWorkspaceTest, SharedStageTablesAreReadFromTheOwnerNotCopied) {
  // The 2-thread error estimate's coarse solve reads the main solve's stage
  // tables (DpSolver::Solve): same tables, none of its own, same bits.
  const Powertrain pt = Baseline();
  const DriveCycle cycle = Cycle(30);
  DpOptions fine;
  fine.soc_step = 0.05;
  DpWorkspace owner;
  owner.Prepare(pt, cycle, fine);
  RunDpBackwardPass(pt, cycle, fine, owner, nullptr);  // builds the stage tables
  ASSERT_TRUE(owner.stage_tables_ready());
  DpOptions coarse = fine;
  coarse.soc_step = 0.1;
  DpWorkspace reader, alone;
  reader.Prepare(pt, cycle, coarse, /*keep_stage_tables=*/false, &std::as_const(owner).controls());
  alone.Prepare(pt, cycle, coarse);
  EXPECT_TRUE(reader.stage_tables_ready());
  EXPECT_FALSE(alone.stage_tables_ready());
  EXPECT_EQ(&std::as_const(reader).controls(), &std::as_const(owner).controls());
  // Its memory excludes the tables it does not own: 9 gears, 5 nodes.
  EXPECT_EQ(alone.memory_bytes() - reader.memory_bytes(), alone.controls().memory_bytes());
  RunDpBackwardPass(pt, cycle, coarse, reader, nullptr);
  RunDpBackwardPass(pt, cycle, coarse, alone, nullptr);
  const size_t cells = (reader.stages() + 1) * reader.layer();
  EXPECT_TRUE(std::equal(reader.value(0), reader.value(0) + cells, alone.value(0)));
  EXPECT_TRUE(std::equal(reader.level(0), reader.level(0) + cells, alone.level(0)));
  // A later Prepare without them builds its own again.
  reader.Prepare(pt, cycle, coarse);
  EXPECT_FALSE(reader.stage_tables_ready());
  EXPECT_NE(&std::as_const(reader).controls(), &std::as_const(owner).controls());
}

TEST(DpWorkspaceDeathTest, SharedStageTablesCannotBeWritten) {
  const Powertrain pt = Baseline();
  const DriveCycle cycle = Cycle(10);
  DpOptions o;
  o.soc_step = 0.1;
  DpWorkspace owner, reader;
  owner.Prepare(pt, cycle, o);
  RunDpBackwardPass(pt, cycle, o, owner, nullptr);
  reader.Prepare(pt, cycle, o, false, &std::as_const(owner).controls());
  EXPECT_DEATH(reader.controls(), "the stage tables are another workspace's");
}

TEST(DpWorkspaceTest, TablesAreFreshUntilTouchedAndAfterGrowing) {
  const Powertrain pt = Baseline();
  DpOptions o;
  o.soc_step = 0.1;  // 5 nodes
  DpWorkspace ws;
  EXPECT_FALSE(ws.tables_fresh());
  ws.Prepare(pt, Cycle(41), o);
  EXPECT_TRUE(ws.tables_fresh());
  // Two shares cover every 4 KiB page of both tables: 41 x 9 x 5 doubles
  // = 14760 bytes, pages at cells 0, 512, 1024, 1536; TouchTables writes 0.
  ws.value(0)[512] = 1.0;
  ws.level(0)[1536] = 1.0;
  ws.TouchTables(0, 2);
  ws.TouchTables(1, 2);
  EXPECT_EQ(ws.value(0)[512], 0.0);
  EXPECT_EQ(ws.level(0)[1536], 0.0);
  ws.ClearTablesFresh();
  ws.Prepare(pt, Cycle(21), o);  // fits: the pages are mapped already
  EXPECT_FALSE(ws.tables_fresh());
  ws.Prepare(pt, Cycle(81), o);  // grows: new pages
  EXPECT_TRUE(ws.tables_fresh());
}

#if defined(__linux__) && defined(MADV_POPULATE_WRITE)
// Resident 4 KiB pages of [p, p + bytes) (p page-aligned), by mincore().
size_t ResidentPages(const void* p, size_t bytes) {
  const size_t pages = (bytes + 4095) / 4096;
  std::vector<unsigned char> in(pages);
  EXPECT_EQ(mincore(const_cast<void*>(p), pages * 4096, in.data()), 0);
  return static_cast<size_t>(std::count_if(in.begin(), in.end(), [](unsigned char c) { return (c & 1) != 0; }));
}

// PopulateTables maps the pages of the layers it is given without changing a
// value: 400 stages x 9 gears x 161 nodes = 4.6 MB per table (2 MiB-aligned,
// so populated). The tables' pages are dropped first (MADV_DONTNEED), so that
// the test sees the mapping happen.
TEST(DpWorkspaceTest, PopulateTablesMapsThePagesAndKeepsTheValues) {
  {
    void* probe = mmap(nullptr, 4096, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    ASSERT_NE(probe, MAP_FAILED);
    const bool supported = madvise(probe, 4096, MADV_POPULATE_WRITE) == 0;
    munmap(probe, 4096);
    if (!supported) GTEST_SKIP() << "this kernel has no MADV_POPULATE_WRITE (Linux < 5.14)";
  }
  const Powertrain pt = Baseline();
  DpOptions o;  // 161 nodes
  DpWorkspace ws;
  ws.Prepare(pt, Cycle(401), o);
  ASSERT_EQ(ws.stages(), 400);
  const size_t layer_bytes = ws.layer() * sizeof(double);
  const size_t bytes = 401 * layer_bytes;  // layers 0 .. 400
  ASSERT_GE(bytes, size_t{2} << 20);
  for (double* t : {ws.value(0), ws.level(0)}) {
    ASSERT_EQ(reinterpret_cast<std::uintptr_t>(t) % (size_t{2} << 20), 0u);
    ASSERT_EQ(madvise(t, bytes / 4096 * 4096, MADV_DONTNEED), 0);
    EXPECT_EQ(ResidentPages(t, bytes / 4096 * 4096), 0u);
  }
  ws.value(10)[7] = 3.25;
  ws.level(10)[7] = -1.5;
  // Layers [100, 200) only: from the page holding layer 100's first cell to
  // the one holding layer 199's last.
  ws.PopulateTables(100, 200);
  for (const double* t : {ws.value(0), ws.level(0)}) {
    const auto* first = reinterpret_cast<const unsigned char*>(t) + 100 * layer_bytes / 4096 * 4096;
    const size_t span = (200 * layer_bytes + 4095) / 4096 * 4096 - 100 * layer_bytes / 4096 * 4096;
    EXPECT_EQ(ResidentPages(first, span), span / 4096);
    // Layer 380 is outside: still not mapped (a 2 MiB huge page holds 180.9
    // layers, so the populated range's reach layers 0 .. 361 at most).
    EXPECT_EQ(ResidentPages(reinterpret_cast<const unsigned char*>(t) + (380 * layer_bytes + 4095) / 4096 * 4096, 4096),
              0u);
  }
  ws.PopulateTables(0, ws.stages() + 1);
  EXPECT_EQ(ws.value(10)[7], 3.25);
  EXPECT_EQ(ws.level(10)[7], -1.5);
  for (const double* t : {ws.value(0), ws.level(0)}) EXPECT_EQ(ResidentPages(t, bytes / 4096 * 4096), bytes / 4096);
}
#endif

}  // namespace
}  // namespace hevsize::engine
