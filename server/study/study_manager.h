// Copyright 2026 The hevsize Authors.
//
// Runs sizing studies for the server: a bounded queue (RESOURCE_EXHAUSTED
// when full), `max_concurrent` studies at once, all sharing one
// EvaluationCache (cache first, one worker pool, single flight).
//
// Every event of a study (evaluation done, phase, optimizer step, finished)
// is persisted with its sequence number in the same transaction as the
// study's progress summary (and, for an evaluation, the evaluation row and
// the study link), so GetStudy is O(1) and a watcher can resume from any
// sequence number.
//
// Restart replay: Start() re-queues the studies that were QUEUED or RUNNING.
// A study is always driven from the start; the cache answers every finished
// point, and since the study is deterministic, its first `last_sequence`
// events are the ones already stored: they are not written again, so no
// event is duplicated and no finished evaluation is computed twice.
//
// Run starts: each run of a study records its start in the store (durably,
// before it computes anything: Store::RecordRunStart) and a graceful stop
// records its end. At Start(), a study whose run started
// `max_study_restarts` times without ending (the server died each time:
// a crash, an abort, SIGKILL, the OOM killer) is not replayed: it is marked
// FAILED with the reason, so that a study that crashes the server cannot
// keep it from coming back (docs/design/reliability.md).
//
// Shutdown(): stops accepting, cancels the running studies' tokens without
// marking them cancelled (they stay RUNNING in the store and are replayed by
// the next start; their run starts are marked ended), and joins the runners.
//
// Thread-safe.
#ifndef HEVSIZE_SERVER_STUDY_STUDY_MANAGER_H_
#define HEVSIZE_SERVER_STUDY_STUDY_MANAGER_H_

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "engine/common/cancellation.h"
#include "engine/design/study_spec.h"
#include "server/evaluation/cycle_registry.h"
#include "server/evaluation/evaluation_cache.h"
#include "server/evaluation/request_pricing.h"
#include "server/common/mutex.h"
#include "hevsize/v1/sizing_service.pb.h"
#include "server/store/store.h"
#include "server/study/study_record.h"

namespace hevsize::server {

struct StudyManagerOptions {
  int max_concurrent = 1;   // studies running at once, [1, 64]
  int queue_capacity = 64;  // queued studies, [1, 100000]
  // Queued studies of one owner (--max-queued-studies-per-owner), [1, 100000];
  // the owner is the token NAME, "" without tokens (then all queued studies
  // count together).
  int max_queued_per_owner = 64;
  // Starts of a study's run that did not end (the server died) after which
  // Start() marks it FAILED instead of replaying it (--max-study-restarts),
  // [1, 1000].
  int max_study_restarts = 2;
  // Seconds a running study waits for a store that answers RESOURCE_EXHAUSTED
  // (disk full) or UNAVAILABLE before it gives up and ends FAILED in memory,
  // [1, 86400].
  int storage_give_up_s = 300;
  // Test seam (HEVSIZE_TEST_ABORT_AFTER_EVALUATIONS, read by the server at
  // start-up, server/app/coordinator.cc): > 0 aborts the process (std::abort)
  // after that many evaluations of one run of a study; 0: never.
  int abort_after_evaluations = 0;
  // The server's limits: a stored study is priced again before it runs
  // (AdmitStudy, server/evaluation/request_pricing.h); one over today's
  // limits (a restart with lower flags) is FAILED with the reason.
  RequestLimits limits;
};

// INVALID_ARGUMENT naming the field and its range, or OK.
Status ValidateStudyManagerOptions(const StudyManagerOptions& options);

class StudyManager {
 public:
  // Each study's model comes from its spec (StudySpec.model).
  StudyManager(Store* store, EvaluationCache* cache, const CycleRegistry* cycles, const StudyManagerOptions& options);
  ~StudyManager();  // Shutdown()

  // Fails the unfinished studies whose run started max_study_restarts times
  // without ending, re-queues the others and starts the runners. The options'
  // error (ValidateStudyManagerOptions) when they are out of range.
  Status Start();
  void Shutdown();

  // Queues a validated spec. A non-empty request_id is an idempotency key
  // scoped to `owner`: when `owner` already submitted a study with it, the
  // same spec (compared as stored: SerializeSpec, every default filled in)
  // returns that study without queueing anything, and a different spec is
  // ALREADY_EXISTS ("request_id 'r' was used for study '<id>' with a
  // different spec; use a new request id"). Another owner's request ids are
  // never seen: the same id from another owner is a new study of its own.
  // RESOURCE_EXHAUSTED when the queue is full or `owner` has
  // max_queued_per_owner studies queued, UNAVAILABLE when shutting down,
  // INVALID_ARGUMENT for unknown cycles.
  // `model` (api::ModelFromProto) is stored with the spec and evaluates it.
  // `owner`: the submitting token's NAME ("" without tokens), stored with the
  // study.
  StatusOr<StoredStudy> Submit(const std::string& request_id, const engine::StudySpec& spec,
                               const engine::ModelParameters& model, const std::string& owner = "");
  // NOT_FOUND, or the study after cancellation (a queued study is cancelled
  // at once, a running one within one evaluation batch; a finished one is
  // returned unchanged).
  StatusOr<StoredStudy> Cancel(const std::string& id);

  // Blocks until the study has an event with sequence > `after`, the study
  // is finished, `timeout_ms` passes, or the manager shuts down.
  void WaitForEvents(const std::string& id, std::int64_t after, int timeout_ms);

  // Non-blocking watch (the callback WatchStudy): `on_sequence` is called
  // with the study's newest stored event sequence each time one is stored
  // (or the study is cancelled before it started), and once with -1 when the
  // manager shuts down (at once when it already has). It is called with the
  // manager's lock held, from the thread that stored the event: it must be
  // quick and must not call back into the manager. Returns the subscription
  // id for Unsubscribe(); after Unsubscribe returns, the callback is not
  // running and is never called again.
  using SequenceCallback = std::function<void(std::int64_t sequence)>;
  std::int64_t Subscribe(const std::string& id, SequenceCallback on_sequence) ABSL_LOCKS_EXCLUDED(mu_);
  void Unsubscribe(std::int64_t subscription) ABSL_LOCKS_EXCLUDED(mu_);
  // Open subscriptions (tests).
  std::size_t SubscriptionCount() const ABSL_LOCKS_EXCLUDED(mu_);
  bool shutting_down() const;
  // Studies waiting for a runner (metrics).
  std::int64_t QueueDepth() const ABSL_LOCKS_EXCLUDED(mu_);

  // Storage faults surfaced: a running study whose progress cannot
  // be written pauses (RESOURCE_EXHAUSTED: disk full; UNAVAILABLE: store
  // busy or I/O error), retrying every second, and resumes when the write
  // succeeds; one that cannot be written at all (FAILED_PRECONDITION: the
  // file is read-only, deleted or replaced) gives up and ends FAILED in
  // memory. Either way the study's problem is kept here, in a plain
  // sentence ("paused: the server's storage is full; ..."), for GetStudy to
  // show while the store cannot; nullopt when it has none.
  std::optional<std::string> StorageProblem(const std::string& id) const ABSL_LOCKS_EXCLUDED(mu_);

  // A running study whose store is gone (StoreLost, or a write that fails
  // for good: FAILED_PRECONDITION, or disk full / I/O errors for
  // storage_give_up_s) ends FAILED in memory: its run is cancelled, the
  // manager keeps its final row (state FAILED, the reason in message) and
  // its TYPE_FINISHED event, which the store could not take. GetStudy,
  // ListStudies and WatchStudy show them (UnstoredEnd); one log line per
  // study. nullopt for any other study. On disk the study stays RUNNING with
  // a run start that never ended: the next start of a server on that file
  // replays it, or fails it once it has max_study_restarts such starts.
  struct UnstoredEnd {
    StoredStudy row;       // as stored when it failed, with state, message, finished_ms and last_sequence
    StoredEvent finished;  // the TYPE_FINISHED event (sequence row.last_sequence)
  };
  std::optional<UnstoredEnd> UnstoredEndOf(const std::string& id) const ABSL_LOCKS_EXCLUDED(mu_);
  // The database file is lost (deleted, replaced: Store::CheckFileIdentity):
  // every running and queued study ends FAILED in memory with `problem` in
  // its reason, at once.
  void StoreLost(const Status& problem) ABSL_LOCKS_EXCLUDED(mu_);

  // The evaluation context of a model, cycles and DP options (cycles
  // resolved), for studies, EvaluateDesign and LookupDesigns. Memoized by
  // profile, payload, DP options and cycles (the other model parameters are
  // the profile's).
  StatusOr<EvaluationContext> ContextFor(const engine::ModelParameters& model,
                                         const std::vector<engine::StudyCycleSpec>& cycles,
                                         const engine::DpOptions& dp) const;

 private:
  void RunnerLoop();
  void RunOne(const std::string& id) ABSL_LOCKS_EXCLUDED(mu_);
  // Records a study that cannot run (its spec or cycles are unusable) as FAILED.
  void MarkFailed(StoredStudy st, const std::string& message);
  // Ends a study FAILED in memory (UnstoredEnd) because of the store error
  // `s`: cancels its run, keeps its final row and event, wakes its
  // watchers, logs once. False when it had already ended so.
  bool FailUnstored(const std::string& id, const Status& s) ABSL_LOCKS_EXCLUDED(mu_);
  // Publishes a study's newest stored event sequence and wakes watchers.
  void NotifySequence(const std::string& id, std::int64_t sequence);
  // Queue bookkeeping of the per-owner limit.
  void Enqueue(const std::string& id, const std::string& owner) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  void Dequeued(const std::string& id) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // Calls the study's subscribers with `sequence`.
  void CallSubscribers(const std::string& id, std::int64_t sequence) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  Store* store_;
  EvaluationCache* cache_;
  const CycleRegistry* cycles_;
  const StudyManagerOptions options_;

  mutable Mutex mu_;
  CondVar queue_cv_;   // runners wait for queue_ or stopping_
  CondVar events_cv_;  // watchers wait for last_sequence_ or stopping_
  std::deque<std::string> queue_ ABSL_GUARDED_BY(mu_);
  std::map<std::string, std::string> queued_owner_ ABSL_GUARDED_BY(mu_);  // queued study id -> owner
  std::map<std::string, int> queued_by_owner_ ABSL_GUARDED_BY(mu_);
  std::map<std::string, std::shared_ptr<CancellationToken>> running_ ABSL_GUARDED_BY(mu_);
  // Each running study's row as read when its run started: FailUnstored's
  // row when the lost file no longer answers reads.
  std::map<std::string, StoredStudy> run_rows_ ABSL_GUARDED_BY(mu_);
  std::set<std::string> cancel_requested_ ABSL_GUARDED_BY(mu_);
  std::map<std::string, std::int64_t> last_sequence_ ABSL_GUARDED_BY(mu_);
  std::map<std::string, std::string> storage_problems_ ABSL_GUARDED_BY(mu_);
  std::map<std::string, UnstoredEnd> unstored_ends_ ABSL_GUARDED_BY(mu_);
  // Subscribe(): study id -> subscription id -> callback.
  std::map<std::string, std::map<std::int64_t, SequenceCallback>> subscribers_ ABSL_GUARDED_BY(mu_);
  std::map<std::int64_t, std::string> subscription_study_ ABSL_GUARDED_BY(mu_);
  std::int64_t next_subscription_ ABSL_GUARDED_BY(mu_) = 1;
  bool started_ ABSL_GUARDED_BY(mu_) = false;
  bool stopping_ ABSL_GUARDED_BY(mu_) = false;
  std::vector<std::thread> runners_;  // Start() and Shutdown() only (one caller)

  mutable Mutex contexts_mu_;
  mutable std::map<std::string, std::shared_ptr<const EvaluationContext>> contexts_ ABSL_GUARDED_BY(contexts_mu_);
};

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_STUDY_STUDY_MANAGER_H_
