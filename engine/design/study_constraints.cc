// Copyright 2026 The hevsize Authors.
//
// The study's cheap half (engine/design/study.h): the truck's performance
// constraints on the study's cycles, scaled so that <= 0 holds, and the
// study's cost model.
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "engine/design/study.h"
#include "engine/powertrain/powertrain.h"

namespace hevsize::engine {

namespace {

constexpr double kCycleDeficitScaleN = 10000.0;

// The scaled cycle constraint of one cycle's report (<= 0 holds). paper-2012
// (no trace): the largest force deficit / 10 kN, as always. Other profiles
// (model spec section 12): the achievable trace's distance shortfall over its
// bound, relative to the bound (at least 0.1 %): (shortfall - bound) /
// max(bound, 0.1); 1 when the truck cannot move at some stage; and the
// achieved trace's own force deficit when that is positive (a braking stage
// that over-speeds the motor in every gear), whichever is worse.
double ScaledCycleConstraint(const PerformanceReport& r, const PerformanceBounds& b) {
  const double force = r.cycle.max_force_deficit_n / kCycleDeficitScaleN;
  if (!r.trace) return force;
  if (r.trace->cannot_move) return std::max(1.0, force);
  const double shortfall = (r.trace->distance_shortfall_percent - b.trace_shortfall_max_percent) /
                           std::max(b.trace_shortfall_max_percent, 0.1);
  return force > 0 ? std::max(shortfall, force) : shortfall;
}

ConstraintEvaluation CheckTruck(const ModelParameters& params, const std::vector<DriveCycle>& cycles,
                                const DesignVariables& d) {
  ConstraintEvaluation e;
  auto pt = Powertrain::Create(params, d);
  HEVSIZE_CHECK(pt.ok()) << pt.status().ToString();  // the spec keeps designs inside the model bounds
  const PerformanceBounds& b = params.bounds;
  std::vector<PerformanceReport> reports;
  reports.reserve(cycles.size());
  for (const DriveCycle& c : cycles) reports.push_back(EvaluatePerformance(*pt, &c));
  // The worst cycle's followability stands for all.
  size_t worst = 0;
  for (size_t i = 1; i < reports.size(); ++i) {
    if (ScaledCycleConstraint(reports[i], b) > ScaledCycleConstraint(reports[worst], b)) worst = i;
  }
  const PerformanceReport& r = reports[worst];
  e.checks = r.checks;
  e.ok = true;
  for (const PerformanceReport& rep : reports) e.ok = e.ok && rep.feasible;
  std::vector<std::string> v;
  for (const PerformanceReport& rep : reports) {
    for (const std::string& s : rep.violations) {
      if (std::find(v.begin(), v.end(), s) == v.end()) v.push_back(s);
    }
  }
  for (size_t i = 0; i < v.size(); ++i) e.violations += (i ? "; " : "") + v[i];
  const double accel = std::isfinite(r.accel_time_s) ? r.accel_time_s : 3 * b.accel_time_max_s;
  e.scaled[0] = (r.doh - b.doh_max) / b.doh_max;
  e.scaled[1] = (b.top_speed_min_m_s - r.top_speed_m_s) / std::max(b.top_speed_min_m_s, 1.0);
  e.scaled[2] = (std::min(accel, 3 * b.accel_time_max_s) - b.accel_time_max_s) / b.accel_time_max_s;
  e.scaled[3] = (b.grade_min - r.grade) / std::max(std::abs(b.grade_min), 0.01);
  e.scaled[4] = ScaledCycleConstraint(r, b);
  return e;
}

}  // namespace

ConstraintEvaluator MakePerformanceConstraints(const ModelParameters& params, std::vector<DriveCycle> cycles) {
  auto shared = std::make_shared<const std::pair<ModelParameters, std::vector<DriveCycle>>>(params, std::move(cycles));
  return [shared](const DesignVariables& d) { return CheckTruck(shared->first, shared->second, d); };
}

StudyCostModel MakeStudyCostModel(const CostParameters& p, const ModelParameters& model) {
  auto shared = std::make_shared<const std::pair<CostParameters, ModelParameters>>(p, model);
  StudyCostModel m;
  m.cost = [shared](const DesignVariables& d) { return ComputeComponentCost(shared->first, shared->second, d); };
  m.retail_gradient = [shared](const DesignVariables& d) {
    return RetailCostGradient(shared->first, shared->second, d);
  };
  return m;
}

double FuelCostPerLPer100Km(const CostParameters& p) {
  return DiscountedLifetimeDistanceKm(p) / 100 * p.diesel_usd_per_l;
}

}  // namespace hevsize::engine
