// Copyright 2026 The hevsize Authors.
#include "engine/control/rule_extraction.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <utility>

#include "engine/common/format.h"
#include "engine/dp/stage_controls.h"

namespace hevsize::engine {
namespace {

Status RangeError(std::string_view prefix, const char* name, double v, const char* range) {
  return InvalidArgumentError(std::string(prefix) + name + " = " + ShortestDouble(v) + " violates " + range);
}

// Equal cells over [lo, hi]: `cells` of them, one of width 1 when hi <= lo.
RuleAxis SpanAxis(double lo, double hi, int cells) {
  RuleAxis a;
  if (!(hi > lo)) return RuleAxis{lo - 0.5, 1.0, 1};
  a.start = lo;
  a.cells = cells;
  a.step = (hi - lo) / cells;
  return a;
}

// Fills the empty cells (count 0) of a rows x cols table from their filled
// 4-neighbours, pass after pass: `merge` combines the neighbours' values.
template <class T, class Merge>
void FillFromNeighbours(int rows, int cols, std::vector<T>* value, const std::vector<int>& count, Merge merge) {
  std::vector<char> filled(count.size());
  for (size_t i = 0; i < count.size(); ++i) filled[i] = count[i] > 0;
  bool any = false;
  for (char f : filled) any = any || f;
  if (!any) return;
  for (bool changed = true; changed;) {
    changed = false;
    std::vector<char> next = filled;
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        const int i = r * cols + c;
        if (filled[i]) continue;
        std::vector<T> around;
        const int nb[4][2] = {{r - 1, c}, {r + 1, c}, {r, c - 1}, {r, c + 1}};
        for (const auto& [rr, cc] : nb) {
          if (rr >= 0 && rr < rows && cc >= 0 && cc < cols && filled[rr * cols + cc]) {
            around.push_back((*value)[rr * cols + cc]);
          }
        }
        if (around.empty()) continue;
        (*value)[i] = merge(around);
        next[i] = 1;
        changed = true;
      }
    }
    filled = std::move(next);
  }
}

// The most frequent value, the lowest on a tie.
int Mode(const std::vector<int>& v) {
  std::map<int, int> n;
  for (int x : v) ++n[x];
  int best = 0, best_n = -1;
  for (const auto& [x, c] : n) {
    if (c > best_n) {
      best = x;
      best_n = c;
    }
  }
  return best;
}

}  // namespace

int RuleAxis::Cell(double x) const {
  const double f = std::floor((x - start) / step);
  if (!(f >= 0)) return 0;
  return f >= cells - 1 ? cells - 1 : static_cast<int>(f);
}

int ShiftMap::Lookup(double speed, double torque) const {
  return gear[static_cast<size_t>(speed_kmh.Cell(speed)) * wheel_torque_nm.cells + wheel_torque_nm.Cell(torque)];
}

double SplitMap::Lookup(double power, double s) const {
  return motor_share[static_cast<size_t>(input_power_kw.Cell(power)) * soc.cells + soc.Cell(s)];
}

Status ValidateRuleExtractionOptions(const RuleExtractionOptions& o, std::string_view p) {
  if (!(o.speed_bin_kmh > 0 && o.speed_bin_kmh <= 50)) {
    return RangeError(p, "speed_bin_kmh", o.speed_bin_kmh, "0 < speed_bin_kmh <= 50");
  }
  if (!(o.torque_bins >= 1 && o.torque_bins <= 1000)) {
    return RangeError(p, "torque_bins", o.torque_bins, "1 <= torque_bins <= 1000");
  }
  if (!(o.power_bins >= 1 && o.power_bins <= 1000)) {
    return RangeError(p, "power_bins", o.power_bins, "1 <= power_bins <= 1000");
  }
  if (!(o.soc_bin > 0 && o.soc_bin <= 0.4)) return RangeError(p, "soc_bin", o.soc_bin, "0 < soc_bin <= 0.4");
  if (!(o.hysteresis_kmh >= 0 && o.hysteresis_kmh <= 50)) {
    return RangeError(p, "hysteresis_kmh", o.hysteresis_kmh, "0 <= hysteresis_kmh <= 50");
  }
  if (!(o.soc_gain >= 0 && o.soc_gain <= 1000)) return RangeError(p, "soc_gain", o.soc_gain, "0 <= soc_gain <= 1000");
  return OkStatus();
}

StatusOr<RuleMaps> ExtractRules(const Powertrain& pt, const std::vector<RuleSource>& sources,
                                const RuleExtractionOptions& o) {
  HEVSIZE_RETURN_IF_ERROR(ValidateRuleExtractionOptions(o));
  if (sources.empty()) return InvalidArgumentError("rule extraction: no DP trajectory given (need at least one)");
  // The samples of every source: (v [km/h], T_w, gear) and (P_in [kW], SOC, u).
  struct ShiftSample { double v, t; int gear; };
  struct SplitSample { double p, soc, u; };
  std::vector<ShiftSample> shift;
  std::vector<SplitSample> split;
  RuleMaps maps;
  for (const RuleSource& s : sources) {
    if (s.cycle == nullptr || s.dp == nullptr) return InvalidArgumentError("rule extraction: a source without cycle or DP result");
    const DpTrajectory& tr = s.dp->trajectory;
    if (s.dp->termination != DpTermination::kOptimal || tr.size() != s.cycle->num_stages()) {
      return InvalidArgumentError("rule extraction: the DP result on " + s.cycle->name +
                                  " is not an optimal trajectory of its " + std::to_string(s.cycle->num_stages()) +
                                  " stages (" + DpTerminationName(s.dp->termination) +
                                  "); solve the DP on the same cycle first");
    }
    maps.sources.push_back(s.cycle->name);
    StageControls sc;
    sc.Build(pt, *s.cycle, 2);  // the wheel demand of each stage, as the DP's tables
    for (int k = 0; k < tr.size(); ++k) {
      shift.push_back({3.6 * sc.mean_speed_mps(k), sc.wheel_torque_nm(k), tr.gear[k]});
      const double t_in = tr.input_torque_nm[k];
      if (std::abs(t_in) > 1.0 && sc.mean_speed_mps(k) > 0) {
        split.push_back({t_in * tr.input_speed_rad_s[k] / 1000.0, tr.soc[k], tr.motor_torque_nm[k] / t_in});
      }
    }
  }
  const BatteryParameters& bp = pt.params().battery;
  maps.soc_ref = bp.soc_initial;
  maps.soc_gain = o.soc_gain;

  ShiftMap& sm = maps.shift;
  double v_max = 0, t_lo = shift[0].t, t_hi = shift[0].t;
  for (const ShiftSample& x : shift) {
    v_max = std::max(v_max, x.v);
    t_lo = std::min(t_lo, x.t);
    t_hi = std::max(t_hi, x.t);
  }
  sm.speed_kmh = RuleAxis{0.0, o.speed_bin_kmh, static_cast<int>(std::floor(v_max / o.speed_bin_kmh)) + 1};
  sm.wheel_torque_nm = SpanAxis(t_lo, t_hi, o.torque_bins);
  sm.hysteresis_kmh = o.hysteresis_kmh;
  const int rows = sm.speed_kmh.cells, cols = sm.wheel_torque_nm.cells;
  std::vector<std::vector<int>> gears(static_cast<size_t>(rows) * cols);
  for (const ShiftSample& x : shift) {
    gears[static_cast<size_t>(sm.speed_kmh.Cell(x.v)) * cols + sm.wheel_torque_nm.Cell(x.t)].push_back(x.gear);
  }
  sm.gear.assign(gears.size(), 0);
  sm.samples.assign(gears.size(), 0);
  for (size_t i = 0; i < gears.size(); ++i) {
    sm.samples[i] = static_cast<int>(gears[i].size());
    if (!gears[i].empty()) sm.gear[i] = Mode(gears[i]);
  }
  FillFromNeighbours(rows, cols, &sm.gear, sm.samples, Mode);

  SplitMap& pm = maps.split;
  const int soc_cells = std::max(1, static_cast<int>(std::lround((bp.soc_max - bp.soc_min) / o.soc_bin)));
  pm.soc = RuleAxis{bp.soc_min, (bp.soc_max - bp.soc_min) / soc_cells, soc_cells};
  double p_lo = 0, p_hi = 0;
  for (size_t i = 0; i < split.size(); ++i) {
    p_lo = i == 0 ? split[i].p : std::min(p_lo, split[i].p);
    p_hi = i == 0 ? split[i].p : std::max(p_hi, split[i].p);
  }
  pm.input_power_kw = SpanAxis(p_lo, p_hi, o.power_bins);
  const int prow = pm.input_power_kw.cells, pcol = pm.soc.cells;
  pm.motor_share.assign(static_cast<size_t>(prow) * pcol, 0.0);
  pm.samples.assign(pm.motor_share.size(), 0);
  for (const SplitSample& x : split) {
    const size_t i = static_cast<size_t>(pm.input_power_kw.Cell(x.p)) * pcol + pm.soc.Cell(x.soc);
    pm.motor_share[i] += x.u;
    ++pm.samples[i];
  }
  for (size_t i = 0; i < pm.motor_share.size(); ++i) {
    if (pm.samples[i] > 0) pm.motor_share[i] /= pm.samples[i];
  }
  FillFromNeighbours(prow, pcol, &pm.motor_share, pm.samples, [](const std::vector<double>& v) {
    double sum = 0;
    for (double x : v) sum += x;
    return sum / v.size();
  });
  return maps;
}

}  // namespace hevsize::engine
