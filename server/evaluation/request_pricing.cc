// Copyright 2026 The hevsize Authors.
#include "server/evaluation/request_pricing.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "engine/common/format.h"

namespace hevsize::server {
namespace {

// "1234" for finite values below 1e15, else "1.2e+20" / "inf".
std::string Count(double v) {
  if (!std::isfinite(v)) return "inf";
  char buf[32];
  if (v < 1e15) {
    std::snprintf(buf, sizeof buf, "%.0f", v);
  } else {
    std::snprintf(buf, sizeof buf, "%.3g", v);
  }
  return buf;
}

}  // namespace

DpPrice PriceDpSolve(const engine::ModelParameters& params, const engine::DpOptions& dp, double samples) {
  DpPrice p;
  const double window = params.battery.soc_max - params.battery.soc_min;
  // DpNodeCount's round(window/step) + 1, at least 2, in floating point.
  p.soc_nodes = std::max(2.0, std::round(window / dp.soc_step) + 1);
  if (std::isnan(p.soc_nodes)) p.soc_nodes = INFINITY;
  p.stages = std::max(0.0, samples - 1);
  p.gears = params.driveline.num_gears();
  p.controls = dp.torque_controls + 1;
  const double n = p.soc_nodes, N = p.stages, G = p.gears, C = p.controls;
  const double threads = std::max(1, dp.threads);
  const double doubles = 2 * (N + 1) * G * n         // J and L
                         + 3 * N * G * C + 3 * N     // stage control tables, wheel demand
                         + threads * (2 * G * n + 4 * n) + 7 * n  // per thread q/lq/scratch, node arrays
                         + 14 * (N + 1);             // the trajectory
  p.memory_bytes = doubles * 8 + N * G * 32;         // StageGear records
  p.evaluations = N * G * n * C;
  p.seconds = p.evaluations / kDpEvaluationsPerSecond;
  return p;
}

Status CheckCycleSamples(const std::string& cycle, double samples, const RequestLimits& limits) {
  if (samples > static_cast<double>(limits.max_cycle_samples)) {
    return Status(StatusCode::kResourceExhausted, "cycle '" + cycle + "' has " + Count(samples) +
                                  " samples; the limit is --max-cycle-samples = " +
                                  std::to_string(limits.max_cycle_samples));
  }
  return OkStatus();
}

Status PriceEvaluation(const EvaluationContext& context, const RequestLimits& limits) {
  const double limit_bytes = static_cast<double>(limits.max_dp_memory_mb) * 1024 * 1024;
  for (const engine::WeightedCycle& c : context.cycles) {
    const double samples = static_cast<double>(c.cycle.speed_mps.size());
    HEVSIZE_RETURN_IF_ERROR(CheckCycleSamples(c.cycle.name, samples, limits));
    const DpPrice p = PriceDpSolve(context.params, context.dp, samples);
    if (!(p.memory_bytes <= limit_bytes)) {  // also +inf and NaN
      return Status(StatusCode::kResourceExhausted, 
          "the DP of cycle '" + c.cycle.name + "' needs an estimated " + Count(p.memory_bytes / (1024 * 1024)) +
          " MiB (" + Count(p.soc_nodes) + " SOC nodes (soc_step = " + ShortestDouble(context.dp.soc_step) + ") x " +
          Count(p.stages) + " stages x " + std::to_string(p.gears) + " gears x " + std::to_string(p.controls) +
          " controls, about " + Count(std::ceil(p.seconds)) + " s of work); the limit is --max-dp-memory-mb = " +
          std::to_string(limits.max_dp_memory_mb));
    }
  }
  return OkStatus();
}

}  // namespace hevsize::server
