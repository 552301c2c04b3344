// Copyright 2026 The hevsize Authors.
#include "server/evaluation/request_pricing.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "api/display.h"
#include "engine/common/format.h"
#include "engine/cycle/drive_cycle.h"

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

// "512 MiB", "74.5 GiB", "inf".
std::string Bytes(double b) {
  if (!std::isfinite(b)) return "inf";
  char buf[32];
  if (b >= 1024.0 * 1024 * 1024) {
    std::snprintf(buf, sizeof buf, "%.1f GiB", b / (1024.0 * 1024 * 1024));
  } else {
    std::snprintf(buf, sizeof buf, "%.0f MiB", std::ceil(b / (1024.0 * 1024)));
  }
  return buf;
}

// "45 s", "12 min", "35 h".
std::string Duration(double s) {
  if (!std::isfinite(s)) return "inf s";
  if (s < 120) return Count(std::ceil(s)) + " s";
  if (s < 7200) return Count(std::ceil(s / 60)) + " min";
  return Count(std::ceil(s / 3600)) + " h";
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
    const std::string name = api::DisplayString(c.cycle.name, 64);
    HEVSIZE_RETURN_IF_ERROR(CheckCycleSamples(name, samples, limits));
    const DpPrice p = PriceDpSolve(context.params, context.dp, samples);
    if (!(p.memory_bytes <= limit_bytes)) {  // also +inf and NaN
      return Status(StatusCode::kResourceExhausted, 
          "the DP of cycle '" + name + "' needs an estimated " + Count(p.memory_bytes / (1024 * 1024)) +
          " MiB (" + Count(p.soc_nodes) + " SOC nodes (soc_step = " + ShortestDouble(context.dp.soc_step) + ") x " +
          Count(p.stages) + " stages x " + std::to_string(p.gears) + " gears x " + std::to_string(p.controls) +
          " controls, about " + Count(std::ceil(p.seconds)) + " s of work); the limit is --max-dp-memory-mb = " +
          std::to_string(limits.max_dp_memory_mb));
    }
  }
  return OkStatus();
}

Status AdmitEvaluation(const EvaluationContext& context, const RequestLimits& limits) {
  if (Status s = engine::ValidateModelParameters(context.params); !s.ok()) {
    return InvalidArgumentError("model: " + s.message());
  }
  if (Status s = engine::ValidateDpOptions(context.dp, "dp."); !s.ok()) return InvalidArgumentError(s.message());
  if (context.cycles.empty()) return InvalidArgumentError("cycles: at least one cycle is needed");
  double weight_sum = 0;
  const double ts = context.params.time_step_s;
  for (const engine::WeightedCycle& c : context.cycles) {
    const std::string name = "cycle '" + api::DisplayString(c.cycle.name, 64) + "'";
    if (!std::isfinite(c.weight) || c.weight <= 0) {
      return InvalidArgumentError(name + ": weight = " + ShortestDouble(c.weight) + " must be finite and > 0");
    }
    weight_sum += c.weight;
    // The sample limit before the per-sample checks (a bounded cost).
    HEVSIZE_RETURN_IF_ERROR(
        CheckCycleSamples(api::DisplayString(c.cycle.name, 64), static_cast<double>(c.cycle.speed_mps.size()), limits));
    engine::DriveCycle shown = c.cycle;
    shown.name = api::DisplayString(c.cycle.name, 64);
    if (Status s = engine::ValidateCycle(shown); !s.ok()) {
      std::string m = s.message();
      if (m.rfind(shown.name + ": ", 0) == 0) m = m.substr(shown.name.size() + 2);
      return InvalidArgumentError(name + ": " + m + " (docs/reference/drive-cycle-csv.md#validity-rules)");
    }
    if (!(std::abs(c.cycle.time_step_s - ts) <= 1e-9 * ts)) {
      return InvalidArgumentError(name + ": time step " + ShortestDouble(c.cycle.time_step_s) +
                                  " s differs from the model's Ts = " + ShortestDouble(ts) + " s");
    }
  }
  if (!std::isfinite(weight_sum)) {
    return InvalidArgumentError("cycles: the weights sum to " + ShortestDouble(weight_sum) +
                                " (overflow); the weights are normalized by their sum, so their sum must be finite");
  }
  return PriceEvaluation(context, limits);
}

StudyPrice PriceStudySpec(const engine::StudySpec& spec, double dp_seconds_per_design) {
  StudyPrice p;
  const double n = spec.effective_doe_size();
  const double d = spec.num_free();
  p.doe_points = n;
  p.lhs_bytes = 8 * n * n + 8 * std::min(d * (n - 1) * (n - 1) + 1, 1048576.0) + 12 * n * d;
  p.lhs_seconds = (n * (n - 1) * d / 2 + 2 * n * spec.lhs.iterations) / kLhsOperationsPerSecond;
  const double stencil = spec.central_differences ? 2 * d + 1 : d + 1;
  double sizing = 1 + n;
  if (spec.optimizer != engine::StudyOptimizer::kNone) {
    const double it = spec.max_iterations;
    sizing += spec.starts * (it * stencil + 20 * it + 100);
  }
  p.evaluations = std::min(static_cast<double>(spec.max_evaluations), sizing);
  if (spec.kind == engine::StudyKind::kPareto) {
    const double it = spec.pareto.max_iterations_per_point;
    p.pareto_evaluations = spec.pareto.points * (it * stencil + 20 * it + 100);
    p.evaluations += p.pareto_evaluations;
  }
  p.record_bytes = p.evaluations * kStudyRecordBytes;
  const double terms = 1 + 2 * d + d * (d - 1) / 2;
  p.surface_bytes = 3 * 8 * n * terms;
  p.memory_bytes = p.lhs_bytes + p.record_bytes + p.surface_bytes;
  p.dp_seconds = p.evaluations * dp_seconds_per_design;
  return p;
}

Status AdmitStudy(const engine::StudySpec& spec, const EvaluationContext& context, const RequestLimits& limits) {
  HEVSIZE_RETURN_IF_ERROR(AdmitEvaluation(context, limits));
  double per_design = 0;
  for (const engine::WeightedCycle& c : context.cycles) {
    per_design += PriceDpSolve(context.params, context.dp, static_cast<double>(c.cycle.speed_mps.size())).seconds;
  }
  const StudyPrice p = PriceStudySpec(spec, per_design);
  // The fields that plan the evaluations: the Pareto sweep's when it plans
  // most of them.
  const std::string planned =
      p.pareto_evaluations > p.evaluations - p.pareto_evaluations
          ? "spec.pareto.points x spec.pareto.max_iterations_per_point = " + std::to_string(spec.pareto.points) +
                " x " + std::to_string(spec.pareto.max_iterations_per_point)
          : "spec.max_evaluations = " + std::to_string(spec.max_evaluations) + " (with spec.doe_size = " +
                std::to_string(spec.effective_doe_size()) + ", spec.starts = " + std::to_string(spec.starts) +
                ", spec.max_iterations = " + std::to_string(spec.max_iterations) + ")";
  if (!(p.evaluations <= static_cast<double>(limits.max_study_evaluations))) {
    return Status(StatusCode::kResourceExhausted,
                  planned + " implies up to " + Count(p.evaluations) + " DP evaluations (about " +
                      Duration(p.dp_seconds) + " of DP work on one core); the limit is --max-study-evaluations = " +
                      std::to_string(limits.max_study_evaluations) + " (docs/reference/study-spec.md#limits)");
  }
  const double limit_bytes = static_cast<double>(limits.max_study_memory_mb) * 1024 * 1024;
  if (p.memory_bytes <= limit_bytes) return OkStatus();
  if (p.lhs_bytes < p.record_bytes) {
    return Status(StatusCode::kResourceExhausted,
                  planned + " implies up to " + Count(p.evaluations) + " evaluation records, ~" +
                      Bytes(p.record_bytes) + "; the limit is --max-study-memory-mb = " +
                      std::to_string(limits.max_study_memory_mb) + " (docs/reference/study-spec.md#limits)");
  }
  // The largest doe_size that fits, the rest of the spec unchanged.
  engine::StudySpec smaller = spec;
  int lo = 0, hi = std::max(2, spec.effective_doe_size());
  while (hi - lo > 1) {
    const int mid = lo + (hi - lo) / 2;
    smaller.doe_size = mid;
    (PriceStudySpec(smaller, per_design).memory_bytes <= limit_bytes ? lo : hi) = mid;
  }
  return Status(StatusCode::kResourceExhausted,
                "spec.doe_size = " + std::to_string(spec.effective_doe_size()) + " implies ~" + Bytes(p.lhs_bytes) +
                    " for the Latin hypercube's " + Count(p.doe_points) + " x " + Count(p.doe_points) +
                    " distance table (about " + Duration(p.lhs_seconds) + " of work) and ~" +
                    Bytes(p.record_bytes + p.surface_bytes) +
                    " for the study's records and response surface; the limit is --max-study-memory-mb = " +
                    std::to_string(limits.max_study_memory_mb) +
                    (lo >= 2 ? " (doe_size <= " + std::to_string(lo) + " on it)" : std::string()) +
                    " (docs/reference/study-spec.md#limits)");
}

}  // namespace hevsize::server