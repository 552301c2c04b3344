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
#include "engine/design/study_spec.h"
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
  // --max-study-memory-mb: the estimated memory of one study (PriceStudy
  // below: its Latin hypercube, its records, its response surface fit),
  // [16, 1048576] MiB; default 2048.
  std::int64_t max_study_memory_mb = 2048;
  // --max-study-evaluations: DP-evaluated designs one study may plan at most
  // (PriceStudy's upper bound), [1, 10^8]; default 100000.
  std::int64_t max_study_evaluations = 100000;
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

// The admission of an evaluation, the one check that the coordinator
// (SizingService SubmitStudy, EvaluateDesign) and the evaluator role
// (EvaluatorService EvaluateBatch) both run on the decoded context before
// anything is computed (docs/reference/errors.md):
//   * INVALID_ARGUMENT: the model (ValidateModelParameters), the DP options
//     (ValidateDpOptions), every cycle (ValidateCycle: all the rules of
//     docs/reference/drive-cycle-csv.md#validity-rules, so an all-zero or
//     idle cycle is refused), its time step equal to the model's Ts, every
//     weight finite and > 0 and their sum finite ("the weights sum to inf");
//   * RESOURCE_EXHAUSTED: PriceEvaluation (samples and DP memory).
// Messages name the cycle by DisplayString (api/display.h), never more than
// a bounded prefix of what the caller sent.
Status AdmitEvaluation(const EvaluationContext& context, const RequestLimits& limits);

// The cost of a study spec, estimated before it is stored (floating point:
// finite or +inf for any spec). engine/design/latin_hypercube.h and study.h:
//   LHS        n = effective_doe_size, d = free variables:
//              8 n^2 (the n x n distance table) + 8 min(d (n-1)^2 + 1, 2^20)
//              (the phi_p table) + 12 n d (the permutations, the points) bytes;
//              work: n (n-1) d / 2 (the table) + 2 n lhs.iterations (the
//              exchanges) integer operations, timed at kLhsOperationsPerSecond
//   evaluations  sizing: min(max_evaluations, 1 + n + starts x (max_iterations
//              x stencil + 20 max_iterations + 100)) (optimizer none: 1 + n),
//              stencil = 2 d + 1 (central differences) or d + 1; kPareto adds
//              pareto.points x (max_iterations_per_point x stencil +
//              20 max_iterations_per_point + 100)
//   records    evaluations x kStudyRecordBytes (the study's record lists,
//              its events and its stored result)
//   surface    the response surface fit: n x (1 + 2d + d(d-1)/2) doubles, 3 copies
//   DP time    evaluations x the DP seconds of one design (PriceDpSolve of
//              every cycle; docs/benchmarks/study-admission.md)
struct StudyPrice {
  double doe_points = 0;
  double lhs_bytes = 0;
  double lhs_seconds = 0;
  double evaluations = 0;         // every DP-evaluated design planned
  double pareto_evaluations = 0;  // of which the Pareto sweep's (kPareto)
  double record_bytes = 0;
  double surface_bytes = 0;
  double memory_bytes = 0;  // lhs + records + surface
  double dp_seconds = 0;    // evaluations x dp_seconds_per_design (one core)
};

// Bytes of one evaluation record (EvaluationRecord with its checks and
// per-cycle outcome, its StudyEvent, its stored row and result entry): a
// conservative figure (the EvaluationRecord itself is 384 B, its 5 checks
// 88 B each plus their strings, each cycle's outcome 112 B;
// docs/benchmarks/study-admission.md).
inline constexpr double kStudyRecordBytes = 4096;
// Operations per second of the LHS search: a conservative figure of the
// measured 0.07 G/s (n = 10000 and 20000 on the shared 2-core development
// machine, docs/benchmarks/study-admission.md).
inline constexpr double kLhsOperationsPerSecond = 0.05e9;

// `dp_seconds_per_design`: the DP time of one design (sum over the cycles).
StudyPrice PriceStudySpec(const engine::StudySpec& spec, double dp_seconds_per_design);

// OK, or RESOURCE_EXHAUSTED naming the spec's field, the estimate, the limit
// and its flag, e.g. "spec.doe_size = 10000 implies ~772 MiB for the Latin
// hypercube's 10000 x 10000 distance table (about 9 s of work) and ~19 MiB
// for the study's records and response surface; the limit is
// --max-study-memory-mb = 512 (doe_size <= 7991 on it)" or
// "spec.max_evaluations = 100000 (with spec.doe_size = 6, spec.starts = 4,
// spec.max_iterations = 10000) implies up to 100000 DP evaluations (about
// 58 min of DP work on one core); the limit is --max-study-evaluations =
// 5000" (the planned evaluations are checked first: they size the records).
// The DP of the context is priced too (AdmitEvaluation). The same call guards SubmitStudy and a stored study
// before it runs (StudyManager: a study over today's limits is FAILED with
// the message).
Status AdmitStudy(const engine::StudySpec& spec, const EvaluationContext& context, const RequestLimits& limits);

// RESOURCE_EXHAUSTED when `samples` exceeds limits.max_cycle_samples
// (PutCycle: a CSV of more lines than that is refused before it is parsed).
Status CheckCycleSamples(const std::string& cycle, double samples, const RequestLimits& limits);

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_EVALUATION_REQUEST_PRICING_H_
