// Copyright 2026 The hevsize Authors.
//
// The coordinator's side of scale-out (hevsize-server --evaluators TARGET;
// docs/design/scale-out.md): a RemoteExecutor that sends each cache miss to the
// evaluator replicas (hevsize-server --role evaluator, EvaluatorService in
// proto/hevsize/v1/evaluator.proto) on ONE gRPC channel whose service config
// asks for
//   * the round_robin load-balancing policy over every address the target
//     resolves to (a static list "ipv4:127.0.0.1:50061,127.0.0.1:50062" or a
//     Kubernetes headless Service "dns:///hevsize-evaluators.NS.svc.cluster.local:50052");
//   * client-side health checking (grpc.health.v1 Watch on
//     kEvaluatorHealthService): a replica that is not SERVING gets no calls;
//   * retries of UNAVAILABLE and RESOURCE_EXHAUSTED (up to 5 attempts, 50 ms
//     to 1 s backoff; an evaluation is a pure function of its key, so a
//     retry is always safe); the evaluators' max connection age makes the
//     channel re-resolve and find new replicas.
// One call per design (EvaluateBatch with one design), so that round_robin
// spreads a study's batch over the replicas; at most `concurrency` calls are
// in flight (the cache's remote threads).
//
// Model versions: the request carries the coordinator's model fingerprint;
// an evaluator refuses a request whose fingerprint differs from its own
// computation (FAILED_PRECONDITION), and the coordinator checks the
// fingerprint in every result again. A refusal is logged with the
// evaluator's address, counted (hevsize_remote_evaluations_total{outcome=
// "refused"}) and the design is tried again (the next pick is another
// replica), up to kRefusalAttempts (16) times, then computed locally. A refused
// outcome is never used.
//
// Busy: RESOURCE_EXHAUSTED after the channel's retries (every replica tried
// runs its --workers designs) is asked again after 50 ms .. 1 s (doubling)
// until the deadline: the evaluators answer, they are only full.
//
// Fallback: when no evaluator answers (UNAVAILABLE, DEADLINE_EXCEEDED; also
// INVALID_ARGUMENT or INTERNAL, which mean a bug or version skew), Evaluate
// returns nullopt and the cache
// computes the design locally; the first fallback after a remote success
// logs a warning, the first remote success after fallbacks an info line, and
// every one counts in hevsize_remote_evaluations_total{outcome="fallback"}.
//
// Thread-safe: Evaluate is called from the cache's remote threads at once.
#ifndef HEVSIZE_SERVER_EVALUATION_REMOTE_EVALUATOR_H_
#define HEVSIZE_SERVER_EVALUATION_REMOTE_EVALUATOR_H_

#include <atomic>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <utility>

#include <grpcpp/grpcpp.h>

#include "absl/base/thread_annotations.h"
#include "client/credentials.h"
#include "engine/common/status.h"
#include "hevsize/v1/evaluator.grpc.pb.h"
#include "server/evaluation/evaluation_cache.h"
#include "server/observability/metrics.h"
#include "server/common/mutex.h"

namespace hevsize::server {

// The health service name evaluators report and coordinators watch.
inline constexpr char kEvaluatorHealthService[] = "hevsize.v1.EvaluatorService";
inline constexpr int kRefusalAttempts = 16;

struct RemoteEvaluatorOptions {
  // --evaluators: a gRPC target (see above); required.
  std::string target;
  // --evaluator-tls-ca, --evaluator-tls-cert, --evaluator-tls-key and the
  // token of --evaluator-token-file: the evaluator channel's credentials,
  // as the client's (client/credentials.h). Default: plaintext, no token.
  client::ChannelSecurity security;
  // --evaluator-concurrency: remote evaluations in flight at once, [1, 1024].
  // Set it to the evaluators' slots in total (their --workers); beyond, they
  // answer RESOURCE_EXHAUSTED and the calls are retried. Default 16.
  int concurrency = 16;
  // --evaluator-deadline-s: one remote evaluation, retries included
  // [s], [1, 86400]; a design not answered by then is computed locally.
  // Default 600.
  double deadline_s = 600;
};

// OK, or INVALID_ARGUMENT naming the flag.
Status ValidateRemoteEvaluatorOptions(const RemoteEvaluatorOptions& options);

// The channel's service config (JSON), as described above.
std::string EvaluatorServiceConfigJson();

class RemoteEvaluator final : public RemoteExecutor {
 public:
  // INVALID_ARGUMENT for bad options or unreadable credential files.
  // `metrics` (not owned; may be null).
  static StatusOr<std::unique_ptr<RemoteEvaluator>> Create(const RemoteEvaluatorOptions& options,
                                                           ServerMetrics* metrics);
  ~RemoteEvaluator() override;

  std::optional<engine::DpOutcome> Evaluate(const EvaluationContext& context, const engine::DesignVariables& design,
                                            const CancellationToken& cancel) override ABSL_LOCKS_EXCLUDED(mu_);
  int concurrency() const override { return options_.concurrency; }

  std::int64_t remote() const { return remote_.load(); }
  std::int64_t fallbacks() const { return fallbacks_.load(); }
  std::int64_t refusals() const { return refusals_.load(); }

 private:
  RemoteEvaluator(RemoteEvaluatorOptions options, std::shared_ptr<grpc::Channel> channel, ServerMetrics* metrics);
  // The request's model for `context` (built once per fingerprint).
  std::shared_ptr<const hevsize::v1::EvaluationModel> ModelFor(const EvaluationContext& context)
      ABSL_LOCKS_EXCLUDED(mu_);
  void Fallback(const std::string& why, const std::string& peer);
  void CancelWatchLoop() ABSL_LOCKS_EXCLUDED(mu_);

  const RemoteEvaluatorOptions options_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<hevsize::v1::EvaluatorService::Stub> stub_;
  ServerMetrics* const metrics_;
  std::atomic<std::int64_t> remote_{0}, fallbacks_{0}, refusals_{0};
  std::atomic<bool> falling_back_{false};

  Mutex mu_;
  CondVar stop_cv_;
  bool stopping_ ABSL_GUARDED_BY(mu_) = false;
  std::map<std::string, std::shared_ptr<const hevsize::v1::EvaluationModel>> models_ ABSL_GUARDED_BY(mu_);
  // Calls in flight and their computations' tokens: the watcher cancels a
  // call whose token fired (polled every 50 ms).
  std::set<std::pair<grpc::ClientContext*, const CancellationToken*>> calls_ ABSL_GUARDED_BY(mu_);
  std::set<std::string> refused_peers_ ABSL_GUARDED_BY(mu_);  // logged once each
  std::thread cancel_watch_;
};

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_EVALUATION_REMOTE_EVALUATOR_H_
