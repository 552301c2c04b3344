// Copyright 2026 The hevsize Authors.
#include "engine/dp/dp_workspace.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <utility>

#if defined(__linux__)
#include <sys/mman.h>
#endif

#include "engine/common/check.h"
#include "engine/powertrain/battery_wear.h"


namespace hevsize::engine {

DpGrid DpWorkspace::MakeGrid(const Powertrain& pt, const DpOptions& options, const DpSocWindow& window) {
  const BatteryParameters& bp = pt.params().battery;
  const Battery& battery = pt.battery();
  DpGrid grid;
  grid.soc_min = window.empty() ? bp.soc_min : window.low;
  grid.soc_max = window.empty() ? bp.soc_max : window.high;
  HEVSIZE_CHECK(grid.soc_min >= bp.soc_min - kDpSocTolerance && grid.soc_max <= bp.soc_max + kDpSocTolerance)
      << "SOC window [" << grid.soc_min << ", " << grid.soc_max << "] outside the battery's";
  grid.nodes = DpNodeCount(options.soc_step, grid.soc_min, grid.soc_max);
  grid.step = (grid.soc_max - grid.soc_min) / (grid.nodes - 1);
  grid.inv_step = 1.0 / grid.step;
  grid.current_max = battery.max_discharge_current_a();
  grid.current_min = -battery.max_charge_current_a();
  grid.soc_per_amp = pt.params().time_step_s / battery.capacity_c();
  return grid;
}

void DpWorkspace::Prepare(const Powertrain& pt, const DriveCycle& cycle, const DpOptions& options,
                          bool keep_stage_tables, const StageControls* shared_stage_tables,
                          const DpSocWindow& window) {
  const Battery& battery = pt.battery();
  grid_ = MakeGrid(pt, options, window);
  if (options.pack_wear_g_per_kwh > 0 && HasBatteryWear(pt.params())) {
    // w = pack_wear_g_per_kwh * E_pack [g per pack life] (model spec 13.2).
    const double weight_g = options.pack_wear_g_per_kwh * battery.energy_kwh();
    const double i_max = std::max(battery.max_discharge_current_a(), battery.max_charge_current_a());
    WearCostTable table =
        MakeWearCostTable(pt.params().wear, battery.capacity_ah(), pt.params().time_step_s, i_max, weight_g);
    wear_g_ = std::move(table.cost_g);
    grid_.wear_g = wear_g_.data();
    grid_.wear_last = kWearTableIntervals - 1;
    grid_.wear_inv_step = table.inv_step_per_a;
  }
  stages_ = cycle.num_stages();
  gears_ = pt.num_gears();
  const int n_nodes = grid_.nodes;
  shared_controls_ = shared_stage_tables;
  if (shared_stage_tables != nullptr) {
    HEVSIZE_CHECK(!keep_stage_tables && shared_stage_tables->num_stages() == stages_ &&
                  shared_stage_tables->torque_controls() == options.torque_controls)
        << "shared stage tables do not fit the problem";
    stage_tables_ready_ = false;  // the own tables (none are built here)
  } else if (keep_stage_tables) {
    HEVSIZE_CHECK(stage_tables_ready_ && controls_.num_stages() == stages_ &&
                  controls_.torque_controls() == options.torque_controls)
        << "kept stage tables do not fit the problem";
  } else {
    controls_.Resize(pt, cycle, options.torque_controls);
    stage_tables_ready_ = false;
  }
  const size_t cells = (stages_ + 1) * layer();
  tables_fresh_ = tables_fresh_ || cells > value_.capacity() || cells > level_.capacity();
  value_.Resize(cells);
  level_.Resize(cells);
  soc_.resize(n_nodes);
  voc_.resize(n_nodes);
  r_dis_.resize(n_nodes);
  r_chg_.resize(n_nodes);
  voc2_.resize(n_nodes);
  r4_dis_.resize(n_nodes);
  r4_chg_.resize(n_nodes);
  for (int i = 0; i < n_nodes; ++i) {
    const double s = DpNodeSoc(grid_, i);
    soc_[i] = s;
    voc_[i] = battery.OpenCircuitVoltage(s);
    r_dis_[i] = battery.Resistance(s, 1.0);
    r_chg_[i] = battery.Resistance(s, -1.0);
    voc2_[i] = voc_[i] * voc_[i];
    r4_dis_[i] = 4 * r_dis_[i];
    r4_chg_[i] = 4 * r_chg_[i];
  }
  ab_[0].resize(2 * layer());
  ab_[1].resize(2 * layer());
  threads_ = std::min(options.threads, n_nodes);
  for (auto* v : {&q_, &lq_, &sj_, &sl_, &xj_, &xl_, &scratch_}) v->resize(threads_);
  for (int t = 0; t < threads_; ++t) {
    for (auto* v : {&q_, &lq_, &sj_, &sl_, &xj_, &xl_}) (*v)[t].resize(layer());
    scratch_[t].resize(4 * static_cast<size_t>(n_nodes));
  }
}

void DpWorkspace::TouchTables(int t, int threads) {
  constexpr size_t kStride = 4096 / sizeof(double);
  const size_t cells = (stages_ + 1) * layer();
  const size_t pages = (cells + kStride - 1) / kStride;
  const size_t first = pages * t / threads, last = pages * (t + 1) / threads;
  for (size_t p = first; p < last; ++p) {
    value_[p * kStride] = 0.0;
    level_[p * kStride] = 0.0;
  }
}

void DpWorkspace::PopulateTables(int first, int last) {
#if defined(__linux__) && defined(MADV_POPULATE_WRITE)
  constexpr std::uintptr_t kPage = 4096;
  for (const DpBuffer* b : {&value_, &level_}) {
    if (b->capacity() * sizeof(double) < (std::size_t{2} << 20) || last <= first) continue;
    // Rounded out to whole pages: inside the buffer, which is 2 MiB-aligned
    // and a multiple of 2 MiB long (DpBuffer::Resize).
    const auto begin = reinterpret_cast<std::uintptr_t>(b->data() + first * layer()) / kPage * kPage;
    const auto end = (reinterpret_cast<std::uintptr_t>(b->data() + last * layer()) + kPage - 1) / kPage * kPage;
    madvise(reinterpret_cast<void*>(begin), end - begin, MADV_POPULATE_WRITE);  // advisory: failure is harmless
  }
#else
  (void)first;
  (void)last;
#endif
}

void DpWorkspace::Reserve(int stages, int gears, int nodes) {
  const size_t cells = static_cast<size_t>(stages + 1) * gears * nodes;
  tables_fresh_ = tables_fresh_ || cells > value_.capacity() || cells > level_.capacity();
  value_.Resize(cells);
  level_.Resize(cells);
}

size_t DpWorkspace::memory_bytes() const {
  const size_t n_nodes = static_cast<size_t>(grid_.nodes);
  return (shared_controls_ != nullptr ? 0 : controls_.memory_bytes()) + (value_.capacity() + level_.capacity() + 4 * n_nodes) * sizeof(double) +
         (6 * static_cast<size_t>(threads_) + 4) * layer() * sizeof(double);
}

}  // namespace hevsize::engine
