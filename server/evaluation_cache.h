// Copyright 2026 The hevsize Authors.
//
// The server's evaluator: answers from the store first, computes the rest on
// a shared pool of worker threads, and stores what it computed. Single
// flight: concurrent requests (two studies, a study and an EvaluateDesign)
// that need the same key at the same time compute it once; the others wait
// for that computation.
//
// Test seam: when $HEVSIZE_COMPUTE_LOG names a file, the key of every DP
// computation is appended to it (and fsync'd) as it finishes, so crash tests
// can prove that no finished evaluation is computed twice.
//
// Thread-safe.
#ifndef HEVSIZE_SERVER_EVALUATION_CACHE_H_
#define HEVSIZE_SERVER_EVALUATION_CACHE_H_

#include <atomic>
#include <cstdio>
#include <deque>
#include <functional>
#include <future>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "engine/common/cancellation.h"
#include "engine/design/evaluator.h"
#include "engine/dp/dp_solver.h"
#include "server/metrics.h"
#include "server/mutex.h"
#include "server/store.h"

namespace hevsize::server {

// What a set of evaluations is computed under.
struct EvaluationContext {
  engine::ModelParameters params;
  std::vector<engine::WeightedCycle> cycles;
  engine::DpOptions dp;
  std::string fingerprint;  // ModelFingerprint(params, cycles, dp)
};
EvaluationContext MakeEvaluationContext(const engine::ModelParameters& params,
                                        std::vector<engine::WeightedCycle> cycles, const engine::DpOptions& dp);

// Engine outcome <-> stored row (status numbers of hevsize.v1.EvaluationStatus).
StoredEvaluation OutcomeToStored(const std::string& key, const std::string& fingerprint,
                                 const engine::DesignVariables& design, const engine::DpOutcome& outcome);
engine::DpOutcome StoredToOutcome(const StoredEvaluation& stored);

// A schema-1 evaluation detail (JSON) as a serialized hevsize.v1.EvaluationDetail
// (LegacyRowUpgrade::detail); INVALID_ARGUMENT when it does not parse.
StatusOr<std::string> UpgradeLegacyDetailJson(const std::string& json);

class EvaluationCache {
 public:
  // `metrics` (not owned; may be null) counts every design answered.
  EvaluationCache(Store* store, int worker_threads, ServerMetrics* metrics = nullptr);
  ~EvaluationCache();  // finishes queued work, joins the workers

  // Polled by a waiting caller about every 20 ms; true: the caller gives up
  // (its deadline passed or its client cancelled). Empty: never.
  using CancelledFn = std::function<bool()>;

  // Outcomes in order; cache hits are marked cache_hit. Blocks until every
  // design is answered. `keys` (optional) receives the evaluation keys.
  //
  // Cancellation: when `cancelled` fires, the call stops waiting and answers
  // the designs it has no result for with kFailed "cancelled: ..."; a
  // computation that no caller waits for any more is cancelled (its DP
  // stops within one stage, engine/common/cancellation.h) and is not stored.
  // A computation that another caller still waits for runs on.
  //
  // `store_errors` (optional) receives, per design, the status of storing a
  // result computed for this call (OK for hits and stored results): a
  // result that could not be stored is still correct, but is not cached.
  std::vector<engine::DpOutcome> Evaluate(const EvaluationContext& context,
                                          const std::vector<engine::DesignVariables>& designs,
                                          std::vector<std::string>* keys = nullptr,
                                          const CancelledFn& cancelled = {},
                                          std::vector<Status>* store_errors = nullptr);

  // The DP result (with its trajectory) of `design` on the context's first
  // cycle (its DP cycle: the achieved trace under profiles with one), solved
  // on the worker pool -- never on the caller's thread, so --workers bounds
  // it -- with single flight (concurrent callers of the same key share one
  // solve). CANCELLED when `cancelled` fires first (the solve is cancelled
  // when no caller waits for it any more); the design must be valid.
  StatusOr<std::shared_ptr<const engine::DpResult>> SolveTrajectory(const EvaluationContext& context,
                                                                    const engine::DesignVariables& design,
                                                                    const CancelledFn& cancelled = {})
      ABSL_LOCKS_EXCLUDED(flight_mu_);

  // Stores the context's model fingerprint (once per process and
  // fingerprint); evaluation rows reference it.
  Status EnsureModel(const EvaluationContext& context) ABSL_LOCKS_EXCLUDED(models_mu_);

  // Look-up only: nullopt where the store has no row.
  StatusOr<std::vector<std::optional<StoredEvaluation>>> Lookup(const EvaluationContext& context,
                                                                const std::vector<engine::DesignVariables>& designs);

  std::int64_t computed() const { return computed_.load(); }
  std::int64_t hits() const { return hits_.load(); }
  std::int64_t joined() const { return joined_.load(); }  // single-flight waits
  // DP computations queued or running.
  std::int64_t InFlight() ABSL_LOCKS_EXCLUDED(flight_mu_);

 private:
  void Submit(std::function<void()> task) ABSL_LOCKS_EXCLUDED(queue_mu_);
  void WorkerLoop() ABSL_LOCKS_EXCLUDED(queue_mu_);
  void LogComputation(const std::string& key) ABSL_LOCKS_EXCLUDED(log_mu_);

  Store* store_;
  ServerMetrics* const metrics_;  // may be null
  std::atomic<std::int64_t> computed_{0}, hits_{0}, joined_{0};
  Mutex models_mu_;
  std::set<std::string> models_ ABSL_GUARDED_BY(models_mu_);
  Mutex log_mu_;
  // Set by the constructor, closed by the destructor; the file it points to
  // is written under log_mu_.
  std::FILE* compute_log_ ABSL_PT_GUARDED_BY(log_mu_) = nullptr;

  // One computation in flight: its result, its token, and how many callers
  // still wait for it (the last one to give up cancels it).
  template <class T>
  struct Flight {
    std::shared_future<T> result;
    std::shared_ptr<CancellationToken> token = std::make_shared<CancellationToken>();
    int waiters = 1;
    Status store_status;  // written by the task before `result` is ready
  };
  // Waits for `flight` (an entry of `map` under `key`) until it is ready or
  // `cancelled` fires; false when the caller gave up (then the flight is
  // cancelled and forgotten if no one else waits for it).
  template <class T>
  bool Await(std::map<std::string, std::shared_ptr<Flight<T>>>* map, const std::string& key,
             const std::shared_ptr<Flight<T>>& flight, const CancelledFn& cancelled)
      ABSL_LOCKS_EXCLUDED(flight_mu_);

  Mutex flight_mu_;
  std::map<std::string, std::shared_ptr<Flight<engine::DpOutcome>>> in_flight_ ABSL_GUARDED_BY(flight_mu_);
  std::map<std::string, std::shared_ptr<Flight<std::shared_ptr<const engine::DpResult>>>> trajectories_in_flight_
      ABSL_GUARDED_BY(flight_mu_);

  Mutex queue_mu_;
  CondVar queue_cv_;  // signalled on push and on stop
  std::deque<std::function<void()>> queue_ ABSL_GUARDED_BY(queue_mu_);
  bool stopping_ ABSL_GUARDED_BY(queue_mu_) = false;
  std::vector<std::thread> workers_;  // fixed after the constructor
};

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_EVALUATION_CACHE_H_
