// Copyright 2026 The hevsize Authors.
//
// The server's evaluator: answers from the store first, computes the rest on
// a shared pool of worker threads, and stores what it computed. Single
// flight: concurrent requests (two studies, a study and an EvaluateDesign)
// that need the same key at the same time compute it once; the others wait
// for that computation.
//
// Scale-out (docs/design/scale-out.md): with a RemoteExecutor (the coordinator's
// --evaluators, server/evaluation/remote_evaluator.h) a miss is computed by an
// evaluator replica instead of this process's workers, on up to
// RemoteExecutor::concurrency() threads of its own; the single flight, the
// store and the metrics are the same as for a local computation. When the
// executor declines (no evaluator answers), the miss is queued on the local
// workers instead, so nothing is lost.
//
// Test seam: when $HEVSIZE_COMPUTE_LOG names a file, the key of every DP
// computation is appended to it (and fsync'd) as it finishes, so crash tests
// can prove that no finished evaluation is computed twice.
//
// Thread-safe.
#ifndef HEVSIZE_SERVER_EVALUATION_EVALUATION_CACHE_H_
#define HEVSIZE_SERVER_EVALUATION_EVALUATION_CACHE_H_

#include <atomic>
#include <cstdio>
#include <deque>
#include <functional>
#include <future>
#include <map>
#include <optional>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "engine/common/cancellation.h"
#include "engine/design/evaluator.h"
#include "engine/dp/dp_solver.h"
#include "hevsize/v1/sizing_service.pb.h"
#include "server/observability/metrics.h"
#include "server/common/mutex.h"
#include "server/store/store.h"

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

// The stored status <-> the wire's (the same numbers; any number converts).
hevsize::v1::EvaluationStatus ToProto(StoredEvaluationStatus status);
StoredEvaluationStatus FromProto(hevsize::v1::EvaluationStatus status);

// Engine outcome <-> stored row.
StoredEvaluation OutcomeToStored(const std::string& key, const std::string& fingerprint,
                                 const engine::DesignVariables& design, const engine::DpOutcome& outcome);
engine::DpOutcome StoredToOutcome(const StoredEvaluation& stored);

// A schema-1 evaluation detail (JSON) as a serialized hevsize.v1.EvaluationDetail
// (LegacyRowUpgrade::detail); INVALID_ARGUMENT when it does not parse.
StatusOr<std::string> UpgradeLegacyDetailJson(const std::string& json);

// Where cache misses are computed when not on the local workers.
// Implementations are thread-safe (called from concurrency() threads at once).
class RemoteExecutor {
 public:
  virtual ~RemoteExecutor() = default;
  // The DP outcome of `design` under `context`, computed elsewhere; blocks.
  // nullopt: not computed there (no evaluator answers, or none of this model
  // version): the caller computes it locally. `cancel` is the computation's
  // token: once it fires the call may return early with a kFailed outcome.
  virtual std::optional<engine::DpOutcome> Evaluate(const EvaluationContext& context,
                                                    const engine::DesignVariables& design,
                                                    const CancellationToken& cancel) = 0;
  // Remote computations in flight at most (>= 1).
  virtual int concurrency() const = 0;
};

class EvaluationCache {
 public:
  // `metrics` (not owned; may be null) counts every design answered.
  // `remote` (not owned; may be null; outlives the cache): computes the
  // misses, with the local workers as the fallback.
  EvaluationCache(Store* store, int worker_threads, ServerMetrics* metrics = nullptr,
                  RemoteExecutor* remote = nullptr);
  ~EvaluationCache();  // finishes queued work (remote first), joins the threads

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

  // Counts `o` (a row a caller found with Lookup and answers with) as a
  // cache hit in hits() and the metrics.
  void CountHit(const engine::DpOutcome& o);

  std::int64_t computed() const { return computed_.load(); }
  std::int64_t hits() const { return hits_.load(); }
  std::int64_t joined() const { return joined_.load(); }  // single-flight waits
  // Misses computed by the RemoteExecutor / declined by it and computed here.
  std::int64_t computed_remotely() const { return computed_remotely_.load(); }
  std::int64_t remote_fallbacks() const { return remote_fallbacks_.load(); }
  // DP computations queued or running.
  std::int64_t InFlight() ABSL_LOCKS_EXCLUDED(flight_mu_);

  // One pool of threads and its FIFO queue (the local workers; the remote
  // callers).
  struct Pool {
    Mutex mu;
    CondVar cv;  // signalled on push and on stop
    std::deque<std::function<void()>> queue ABSL_GUARDED_BY(mu);
    bool stopping ABSL_GUARDED_BY(mu) = false;
    std::vector<std::thread> threads;  // fixed after the constructor
  };

 private:
  template <class T>
  struct Flight;
  struct Miss;
  static void Submit(Pool* pool, std::function<void()> task);
  static void WorkerLoop(Pool* pool);
  static void StopPool(Pool* pool);
  // Computes a miss (remotely when miss->remote and a RemoteExecutor is set;
  // a declined one is queued on the local workers) and finishes its flight.
  void ComputeMiss(std::shared_ptr<Miss> miss) ABSL_LOCKS_EXCLUDED(flight_mu_);
  void LogComputation(const std::string& key) ABSL_LOCKS_EXCLUDED(log_mu_);

  Store* store_;
  ServerMetrics* const metrics_;  // may be null
  RemoteExecutor* const remote_;  // may be null
  std::atomic<std::int64_t> computed_{0}, hits_{0}, joined_{0}, computed_remotely_{0}, remote_fallbacks_{0};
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

  Pool local_;   // --workers threads: the DP runs here
  Pool remote_pool_;  // RemoteExecutor::concurrency() threads, each waiting for one remote outcome
};

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_EVALUATION_EVALUATION_CACHE_H_
