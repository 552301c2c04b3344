// Copyright 2026 The hevsize Authors.
//
// The evaluator role (hevsize-server --role evaluator; docs/design/scale-out.md):
// EvaluatorService.EvaluateBatch of proto/hevsize/v1/evaluator.proto. A
// stateless replica: no database, no cycle registry, no studies; each
// request brings its model, DP options and cycles.
//
//   * Slots: at most `slots` designs run at once (--workers, default the
//     number of cores); a batch that does not fit in the free slots is
//     RESOURCE_EXHAUSTED at once ("busy: N of M slots in use, the batch
//     needs K"), which the coordinator's retry policy sends elsewhere.
//   * Fingerprint: the evaluator computes ModelFingerprint (server/
//     fingerprint.h) of the decoded request and refuses a request whose
//     fingerprint differs with FAILED_PRECONDITION (another model version:
//     the coordinator must not mix its results in); every result carries the
//     evaluator's fingerprint so that the coordinator checks it too.
//   * The designs of a batch run concurrently on the evaluator's `slots`
//     long-lived worker threads (the DP single-threaded: its result does not
//     depend on the thread count; long-lived threads keep their malloc arena
//     warm, a thread per design made each DP several times slower) and
//     their results are streamed as they finish. A cancelled call (the
//     coordinator gave up or its deadline passed) stops its DPs within a
//     stage.
//   * Metrics: hevsize_evaluator_evaluations_total{status},
//     hevsize_evaluator_refused_total{reason}, hevsize_evaluation_dp_seconds
//     (server/observability/metrics.h).
//
// Test seam: $HEVSIZE_TEST_FINGERPRINT_SALT, when set and not empty, is
// appended to the evaluator's fingerprint text before hashing, so that a
// test can run an evaluator "of another model version" (the integration
// test of the coordinator's refusal). Never set it in production.
//
// Thread-safe (gRPC calls EvaluateBatch from its threads at once).
#ifndef HEVSIZE_SERVER_EVALUATION_EVALUATOR_SERVICE_H_
#define HEVSIZE_SERVER_EVALUATION_EVALUATOR_SERVICE_H_

#include <atomic>
#include <deque>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "api/evaluator_convert.h"
#include "hevsize/v1/evaluator.grpc.pb.h"
#include "server/common/mutex.h"
#include "server/evaluation/request_pricing.h"
#include "server/observability/metrics.h"

namespace hevsize::server {

struct EvaluatorOptions {
  int slots = 1;             // designs computed at once, >= 1
  std::string name;          // reported in every result (the host name)
  std::string fingerprint_salt;  // the test seam above; empty in production
  // --max-dp-memory-mb, --max-cycle-samples of the evaluator role: the same
  // admission as the coordinator's (AdmitEvaluation).
  RequestLimits limits;
};

// The fingerprint an evaluator computes for decoded inputs: ModelFingerprint,
// or with a salt the SHA-256 of its text followed by "test-salt=<salt>\n".
std::string EvaluatorFingerprint(const api::EvaluationInputs& inputs, const std::string& salt);

// What EvaluateBatch computes once admitted.
struct AdmittedBatch {
  api::EvaluationInputs inputs;
  std::vector<engine::DesignVariables> designs;
  std::string fingerprint;  // the evaluator's own (EvaluatorFingerprint)
};

// The admission of an EvaluateBatch request, before anything is computed:
// decoding (api::EvaluationModelFromProto, api::DesignFromProto), the
// coordinator's own AdmitEvaluation (server/evaluation/request_pricing.h:
// model, DP options, cycles, weights, samples and DP memory under `limits`),
// then the fingerprint. INVALID_ARGUMENT or RESOURCE_EXHAUSTED as the
// coordinator answers the same input; FAILED_PRECONDITION "model.fingerprint
// '<the caller's, at most 64 characters>' differs from this evaluator's ..."
// (the evaluator's own fingerprint is never in the message). Pure; the
// libFuzzer target tests/fuzz/evaluate_batch_fuzz.cc drives it.
StatusOr<AdmittedBatch> AdmitEvaluateBatch(const hevsize::v1::EvaluateBatchRequest& request,
                                           const RequestLimits& limits, const std::string& salt);

class EvaluatorServiceImpl final : public hevsize::v1::EvaluatorService::Service {
 public:
  // `metrics` (not owned; may be null).
  EvaluatorServiceImpl(EvaluatorOptions options, ServerMetrics* metrics);
  ~EvaluatorServiceImpl() override;  // joins the workers (after the gRPC server stopped)

  grpc::Status EvaluateBatch(grpc::ServerContext* context, const hevsize::v1::EvaluateBatchRequest* request,
                             grpc::ServerWriter<hevsize::v1::EvaluateBatchResult>* writer) override;

  // Designs running now; designs computed since the start.
  std::int64_t InFlight() const { return in_flight_.load(); }
  std::int64_t served() const { return served_.load(); }

 private:
  void Submit(std::function<void()> task) ABSL_LOCKS_EXCLUDED(mu_);
  void WorkerLoop() ABSL_LOCKS_EXCLUDED(mu_);

  const EvaluatorOptions options_;
  ServerMetrics* const metrics_;
  std::atomic<std::int64_t> in_flight_{0}, served_{0};
  Mutex mu_;
  CondVar cv_;
  std::deque<std::function<void()>> queue_ ABSL_GUARDED_BY(mu_);
  bool stopping_ ABSL_GUARDED_BY(mu_) = false;
  std::vector<std::thread> workers_;  // `slots` of them, fixed after the constructor
};

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_EVALUATION_EVALUATOR_SERVICE_H_
