// Copyright 2026 The hevsize Authors.
//
// Every request priced before it runs: from the cycle
// length, the SOC nodes, the torque controls and the gears, the DP's working
// memory and work are estimated in floating point (so that no derived
// quantity overflows an integer: soc_step = 5e-324 gives an infinite node
// count, not 2 nodes), and a request beyond the server's limits is refused
// with RESOURCE_EXHAUSTED naming the estimate and the limit before anything
// is allocated.
//
// The estimate of one solve (engine/dp/dp_workspace.h, stage_controls.h):
//   nodes   n = (soc_max - soc_min) / soc_step + 1
//   J, L    2 (N+1) G n doubles           (N stages = samples - 1, G gears)
//   stages  N G (controls + 1) x 3 doubles + N G x 32 B + 3 N doubles
//   other   per thread 2 G n + 4 n doubles, 7 n node doubles, and the
//           trajectory's 14 (N+1) doubles
//   work    N G n (controls + 1) state-control evaluations, timed at
//           kDpEvaluationsPerSecond (a conservative figure of docs/benchmarks/dp-speed.md)
// It is within a few percent of DpResult::memory_bytes for the default grid.
//
// Thread safety: pure functions.
#ifndef HEVSIZE_SERVER_EVALUATION_REQUEST_PRICING_H_
#define HEVSIZE_SERVER_EVALUATION_REQUEST_PRICING_H_

#include <cstdint>
#include <string>

#include "engine/common/status.h"
#include "engine/dp/dp_options.h"
#include "engine/powertrain/model_parameters.h"
#include "server/evaluation/evaluation_cache.h"

namespace hevsize::server {

// The server's request limits (hevsize-server flags; GetServerInfo reports them).
struct RequestLimits {
  // --max-dp-memory-mb: working memory of one DP solve, [1, 1048576] MiB; default 1024.
  std::int64_t max_dp_memory_mb = 1024;
  // --max-cycle-samples: samples of one cycle (uploaded or used), [2, 10^8]; default 100000 (27.8 h at 1 Hz).
  std::int64_t max_cycle_samples = 100000;
};

// State-control evaluations per second assumed by the time estimate (the
// benchmark measures 89 M/s per core on the development machine).
inline constexpr double kDpEvaluationsPerSecond = 50e6;

struct DpPrice {
  double soc_nodes = 0;     // may be +inf (soc_step too small to count)
  double stages = 0;
  int gears = 0;
  int controls = 0;         // slots per gear: torque_controls + 1
  double memory_bytes = 0;  // one solve's working memory
  double evaluations = 0;   // state-control evaluations of the backward pass
  double seconds = 0;       // evaluations / kDpEvaluationsPerSecond
};

// The estimate of one solve on a cycle of `samples` samples (floating point
// throughout: any input gives finite or +inf figures, never an overflow).
DpPrice PriceDpSolve(const engine::ModelParameters& params, const engine::DpOptions& dp, double samples);

// OK, or RESOURCE_EXHAUSTED naming the cycle, the estimate and the limit, e.g.
// "cycle 'big' has 390512 samples; the limit is --max-cycle-samples = 100000" or
// "the DP of cycle 'cwtvc' needs an estimated 9046 MiB (161 SOC nodes x 1800
// stages x 9 gears x 12 controls, about 31 s of work); the limit is
// --max-dp-memory-mb = 1024". Every cycle of the context is priced (the
// solves of one evaluation run one after the other: the largest counts).
Status PriceEvaluation(const EvaluationContext& context, const RequestLimits& limits);

// RESOURCE_EXHAUSTED when `samples` exceeds limits.max_cycle_samples
// (PutCycle: a CSV of more lines than that is refused before it is parsed).
Status CheckCycleSamples(const std::string& cycle, double samples, const RequestLimits& limits);

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_EVALUATION_REQUEST_PRICING_H_
