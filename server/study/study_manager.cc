// Copyright 2026 The hevsize Authors.
#include "server/study/study_manager.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <limits>
#include <optional>
#include <random>

#include "engine/common/format.h"
#include "engine/common/log.h"
#include "engine/common/version.h"
#include "engine/design/pareto.h"
#include "engine/design/study.h"
#include "api/convert.h"
#include "api/display.h"
#include "server/study/study_record.h"
#include "server/common/clock.h"
#include "server/evaluation/fingerprint.h"

namespace hevsize::server {
namespace {

std::string NewStudyId() {
  std::random_device rd;
  const std::uint64_t a = (static_cast<std::uint64_t>(rd()) << 32) ^ rd();
  char buf[24];
  std::snprintf(buf, sizeof buf, "st-%016llx", static_cast<unsigned long long>(a));
  return buf;
}

// The answer to a submission whose (owner, request_id) is taken by
// `existing`: that study when `spec_bytes` (SerializeSpec of the new spec)
// is its spec, ALREADY_EXISTS naming it otherwise. The stored spec is
// compared as this server serializes it (read and serialized again), so a
// study stored by an earlier version, whose bytes lack a field added since,
// still matches the same spec with that field's default.
StatusOr<StoredStudy> SameRequest(const StoredStudy& existing, const std::string& spec_bytes) {
  if (existing.spec == spec_bytes) return existing;
  const StatusOr<StoredStudySpec> stored = ReadStoredSpec(existing);
  if (stored.ok() && SerializeSpec(stored->spec, stored->model) == spec_bytes) return existing;
  return Status(StatusCode::kAlreadyExists, "request_id '" + api::DisplayString(existing.request_id) +
                                                "' was used for study '" + existing.id +
                                                "' with a different spec; use a new request id");
}

Status CheckRange(const char* field, int value, int lo, int hi) {
  if (value >= lo && value <= hi) return OkStatus();
  return InvalidArgumentError("StudyManagerOptions::" + std::string(field) + " = " + std::to_string(value) +
                              " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

}  // namespace

Status ValidateStudyManagerOptions(const StudyManagerOptions& o) {
  HEVSIZE_RETURN_IF_ERROR(CheckRange("max_concurrent", o.max_concurrent, 1, 64));
  HEVSIZE_RETURN_IF_ERROR(CheckRange("queue_capacity", o.queue_capacity, 1, 100000));
  HEVSIZE_RETURN_IF_ERROR(CheckRange("max_queued_per_owner", o.max_queued_per_owner, 1, 100000));
  HEVSIZE_RETURN_IF_ERROR(CheckRange("max_study_restarts", o.max_study_restarts, 1, 1000));
  HEVSIZE_RETURN_IF_ERROR(CheckRange("storage_give_up_s", o.storage_give_up_s, 1, 86400));
  return CheckRange("abort_after_evaluations", o.abort_after_evaluations, 0, std::numeric_limits<int>::max());
}

StudyManager::StudyManager(Store* store, EvaluationCache* cache, const CycleRegistry* cycles,
                           const StudyManagerOptions& options)
    : store_(store), cache_(cache), cycles_(cycles), options_(options) {}

StudyManager::~StudyManager() { Shutdown(); }

bool StudyManager::shutting_down() const {
  MutexLock lock(&mu_);
  return stopping_;
}

std::int64_t StudyManager::QueueDepth() const {
  MutexLock lock(&mu_);
  return static_cast<std::int64_t>(queue_.size());
}

Status StudyManager::Start() {
  HEVSIZE_RETURN_IF_ERROR(ValidateStudyManagerOptions(options_));
  HEVSIZE_ASSIGN_OR_RETURN(std::vector<StoredStudy> listed, store_->ListUnfinishedStudies());
  // A run that started max_study_restarts times and never ended took the
  // server down each time: it is failed, not replayed (docs/design/reliability.md).
  std::vector<StoredStudy> unfinished;
  for (StoredStudy& s : listed) {
    HEVSIZE_ASSIGN_OR_RETURN(const std::vector<StoredRunStart> starts, store_->ListRunStarts(s.id));
    int died = 0;
    std::int64_t last_ms = 0;
    for (const StoredRunStart& r : starts) {
      if (r.ended_ms != 0) continue;
      ++died;
      last_ms = std::max(last_ms, r.started_ms);
    }
    if (died < options_.max_study_restarts) {
      unfinished.push_back(std::move(s));
      continue;
    }
    const std::string message =
        "the server stopped " + std::to_string(died) + " times while running this study (last at " +
        UtcTimeText(last_ms) + "); it was not replayed (--max-study-restarts " +
        std::to_string(options_.max_study_restarts) +
        "); see docs/operations/backup-and-recovery.md#a-study-that-crashes-the-server";
    log::Logger("studies").Error("study not replayed: the server stopped while running it, every time",
                                 {{"study", s.id}, {"run_starts", died}, {"last_start", UtcTimeText(last_ms)}});
    MarkFailed(std::move(s), message);
  }
  {
    MutexLock lock(&mu_);
    if (started_) return FailedPreconditionError("StudyManager already started");
    started_ = true;
    // Running ones first (they were ahead), then the queued, each oldest first.
    for (int pass = 0; pass < 2; ++pass) {
      for (const StoredStudy& s : unfinished) {
        if ((pass == 0) == (s.state == StoredStudyState::kRunning)) Enqueue(s.id, s.owner);
      }
    }
  }
  if (!unfinished.empty()) {
    log::Logger("studies").Info("replaying unfinished studies", {{"count", unfinished.size()}});
    for (const StoredStudy& s : unfinished) log::Logger("studies").Info("study replayed after restart", {{"study", s.id}, {"state", std::string(StoredStudyStateName(s.state))}, {"evaluations", s.done}});
  }
  for (int i = 0; i < options_.max_concurrent; ++i) runners_.emplace_back([this] { RunnerLoop(); });
  return OkStatus();
}

void StudyManager::Shutdown() {
  {
    MutexLock lock(&mu_);
    if (stopping_) return;
    stopping_ = true;
    for (auto& [id, token] : running_) token->Cancel();
    for (auto& [id, subs] : subscribers_) {
      for (auto& [sub, cb] : subs) cb(-1);
    }
  }
  queue_cv_.SignalAll();
  events_cv_.SignalAll();
  for (std::thread& t : runners_) t.join();
  runners_.clear();
}

StatusOr<EvaluationContext> StudyManager::ContextFor(const engine::ModelParameters& model,
                                                     const std::vector<engine::StudyCycleSpec>& cycles,
                                                     const engine::DpOptions& dp) const {
  // A cycle name never changes contents (uploads cannot replace one), so the
  // context (and its fingerprint, a hash over every sample) is memoized.
  // Every DP option that changes results is in the key (error_estimate
  // too: EvaluateDesign's context must not be a study's without it).
  // The DP options as the fingerprint names them (VisitFields), so a new
  // option cannot be left out.
  std::string memo_key =
      model.profile + "/" + ShortestDouble(model.vehicle.payload_kg) + "/" + DpOptionsFingerprintText(dp);
  for (const engine::StudyCycleSpec& c : cycles) memo_key += "|" + c.cycle + "*" + ShortestDouble(c.weight);
  {
    MutexLock lock(&contexts_mu_);
    if (auto it = contexts_.find(memo_key); it != contexts_.end()) return *it->second;
  }
  std::vector<engine::WeightedCycle> weighted;
  for (const engine::StudyCycleSpec& c : cycles) {
    auto cycle = cycles_->Get(c.cycle);
    if (!cycle.ok()) return InvalidArgumentError(cycle.status().message());
    weighted.push_back({std::move(*cycle), c.weight});
  }
  auto context = std::make_shared<const EvaluationContext>(MakeEvaluationContext(model, std::move(weighted), dp));
  MutexLock lock(&contexts_mu_);
  if (contexts_.size() > 256) contexts_.clear();  // bounded
  contexts_[memo_key] = context;
  return *context;
}

StatusOr<StoredStudy> StudyManager::Submit(const std::string& request_id, const engine::StudySpec& spec,
                                           const engine::ModelParameters& model, const std::string& owner) {
  if (shutting_down()) return Status(StatusCode::kUnavailable, "the server is shutting down");
  const std::string spec_bytes = SerializeSpec(spec, model);
  if (!request_id.empty()) {
    HEVSIZE_ASSIGN_OR_RETURN(std::optional<StoredStudy> existing, store_->FindStudyByRequestId(owner, request_id));
    if (existing) return SameRequest(*existing, spec_bytes);
  }
  HEVSIZE_RETURN_IF_ERROR(ContextFor(model, spec.cycles, engine::StudyDpOptions(spec, model)).status());  // unknown cycles fail now
  {
    MutexLock lock(&mu_);
    if (static_cast<int>(queue_.size()) >= options_.queue_capacity) {
      return Status(StatusCode::kResourceExhausted, "the study queue is full (" +
                                                        std::to_string(options_.queue_capacity) +
                                                        " queued); retry later");
    }
    if (auto it = queued_by_owner_.find(owner);
        it != queued_by_owner_.end() && it->second >= options_.max_queued_per_owner) {
      return Status(StatusCode::kResourceExhausted,
                    "this owner has " + std::to_string(it->second) +
                        " studies queued, the limit --max-queued-studies-per-owner = " +
                        std::to_string(options_.max_queued_per_owner) + "; retry when one has started");
    }
  }
  StoredStudy s;
  s.id = NewStudyId();
  s.request_id = request_id;
  s.owner = owner;
  s.spec = spec_bytes;
  s.state = StoredStudyState::kQueued;
  s.planned = 1 + spec.effective_doe_size();
  s.created_ms = NowUnixMs();
  const Status inserted = store_->InsertStudy(s);
  if (inserted.code() == StatusCode::kAlreadyExists && !request_id.empty()) {  // a concurrent retry won
    HEVSIZE_ASSIGN_OR_RETURN(std::optional<StoredStudy> existing, store_->FindStudyByRequestId(owner, request_id));
    if (existing) return SameRequest(*existing, spec_bytes);
  }
  HEVSIZE_RETURN_IF_ERROR(inserted);
  {
    MutexLock lock(&mu_);
    Enqueue(s.id, owner);
  }
  queue_cv_.Signal();
  log::Logger("studies").Info("study submitted", {{"study", s.id}, {"name", spec.name}, {"request_id", request_id},
                                                 {"planned", s.planned}, {"owner", owner}});
  return s;
}

StatusOr<StoredStudy> StudyManager::Cancel(const std::string& id) {
  HEVSIZE_ASSIGN_OR_RETURN(std::optional<StoredStudy> row, store_->GetStudy(id));
  if (!row) return NotFoundError("study '" + id + "' does not exist");
  if (IsFinished(row->state)) return *row;
  {
    // Exactly one side writes the final state: a running study's runner, or
    // this call for a study no runner has taken (RunOne checks
    // cancel_requested_ under the same lock before it starts).
    MutexLock lock(&mu_);
    cancel_requested_.insert(id);
    if (auto it = running_.find(id); it != running_.end()) {
      it->second->Cancel();  // the runner records CANCELLED within one batch
      log::Logger("studies").Info("study cancelled", {{"study", id}, {"was", "running"}});
      return *row;
    }
    for (auto q = queue_.begin(); q != queue_.end(); ++q) {
      if (*q == id) {
        queue_.erase(q);
        Dequeued(id);
        break;
      }
    }
  }
  HEVSIZE_ASSIGN_OR_RETURN(row, store_->GetStudy(id));  // a runner may have finished it meanwhile
  if (IsFinished(row->state)) return *row;
  StoredStudy s = *row;
  s.state = StoredStudyState::kCancelled;
  s.termination = StoredTermination::kCancelled;
  s.message = "cancelled before it started";
  s.finished_ms = NowUnixMs();
  s.last_sequence += 1;
  const hevsize::v1::StudyEvent event = FinishedEvent(s, s.message);
  HEVSIZE_RETURN_IF_ERROR(store_->UpdateStudy(s, StoredEvent{s.last_sequence, event.SerializeAsString()}));
  {
    MutexLock lock(&mu_);
    last_sequence_[id] = s.last_sequence;
    CallSubscribers(id, s.last_sequence);
  }
  events_cv_.SignalAll();
  log::Logger("studies").Info("study cancelled", {{"study", id}, {"was", "queued"}});
  return s;
}

std::optional<std::string> StudyManager::StorageProblem(const std::string& id) const {
  MutexLock lock(&mu_);
  if (auto it = storage_problems_.find(id); it != storage_problems_.end()) return it->second;
  return std::nullopt;
}

std::optional<StudyManager::UnstoredEnd> StudyManager::UnstoredEndOf(const std::string& id) const {
  MutexLock lock(&mu_);
  if (auto it = unstored_ends_.find(id); it != unstored_ends_.end()) return it->second;
  return std::nullopt;
}

void StudyManager::StoreLost(const Status& problem) {
  std::vector<std::string> ids;
  {
    MutexLock lock(&mu_);
    for (const auto& [id, token] : running_) ids.push_back(id);
    ids.insert(ids.end(), queue_.begin(), queue_.end());
  }
  for (const std::string& id : ids) FailUnstored(id, problem);
}

bool StudyManager::FailUnstored(const std::string& id, const Status& s) {
  {
    MutexLock lock(&mu_);
    if (unstored_ends_.count(id)) return false;
  }
  // Reads mostly keep working on a deleted or replaced file (the store
  // reads the file it opened): the row is the study as last stored; where
  // the file no longer answers (SQLite's disk I/O errors), the row as its
  // run started.
  StoredStudy row;
  row.id = id;
  if (auto read = store_->GetStudy(id); read.ok() && read->has_value()) {
    row = **read;
  } else {
    MutexLock lock(&mu_);
    if (auto it = run_rows_.find(id); it != run_rows_.end()) row = it->second;
  }
  // A lost file's own sentence is plain; a write's error names store
  // internals, which go to the log only.
  const std::string reason =
      s.message().starts_with("the database file ")
          ? s.message().substr(0, s.message().find("; writes are refused"))
      : s.code() == StatusCode::kResourceExhausted
          ? "the server's storage stayed full" + (DiskFullSentence(s).empty() ? "" : ": " + DiskFullSentence(s))
      : s.code() == StatusCode::kUnavailable       ? "the server's store stayed unavailable"
                                                    : "the server's store cannot be written";
  const std::string message = "FAILED (not stored): " + reason + " (" + StatusCodeName(s.code()) +
                              "); the study was stopped; see "
                              "docs/operations/backup-and-recovery.md#a-study-that-ended-with-its-store";
  row.state = StoredStudyState::kFailed;
  row.termination = StoredTermination::kUnspecified;
  row.message = message;
  row.finished_ms = NowUnixMs();
  {
    MutexLock lock(&mu_);
    if (unstored_ends_.count(id)) return false;
    if (auto it = last_sequence_.find(id); it != last_sequence_.end()) {
      row.last_sequence = std::max(row.last_sequence, it->second);
    }
    row.last_sequence += 1;
    const hevsize::v1::StudyEvent event = FinishedEvent(row, message);
    unstored_ends_[id] = UnstoredEnd{row, StoredEvent{row.last_sequence, event.SerializeAsString()}};
    storage_problems_[id] = message;
    if (auto it = running_.find(id); it != running_.end()) it->second->Cancel();
    for (auto q = queue_.begin(); q != queue_.end(); ++q) {
      if (*q == id) {
        queue_.erase(q);
        Dequeued(id);
        break;
      }
    }
    last_sequence_[id] = row.last_sequence;
    CallSubscribers(id, row.last_sequence);
  }
  events_cv_.SignalAll();
  log::Logger("studies").Error("study failing: storing its progress failed; it was stopped and ends FAILED (not stored)",
                               {{"study", id}, {"error", s.ToString()}});
  return true;
}

void StudyManager::WaitForEvents(const std::string& id, std::int64_t after, int timeout_ms) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  MutexLock lock(&mu_);
  while (true) {
    if (stopping_) return;
    const auto it = last_sequence_.find(id);
    if (it != last_sequence_.end() && it->second > after) return;
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0 || events_cv_.WaitWithTimeout(&mu_, left)) return;
  }
}

void StudyManager::RunnerLoop() {
  while (true) {
    std::string id;
    {
      MutexLock lock(&mu_);
      while (!stopping_ && queue_.empty()) queue_cv_.Wait(&mu_);
      if (stopping_) return;
      id = queue_.front();
      queue_.pop_front();
      Dequeued(id);
    }
    RunOne(id);
  }
}

void StudyManager::MarkFailed(StoredStudy st, const std::string& message) {
  st.state = StoredStudyState::kFailed;
  st.termination = StoredTermination::kUnspecified;  // it never reached the optimizer
  st.message = message;
  st.finished_ms = NowUnixMs();
  st.last_sequence += 1;
  const hevsize::v1::StudyEvent event = FinishedEvent(st, message);
  const Status s = store_->UpdateStudy(st, StoredEvent{st.last_sequence, event.SerializeAsString()});
  if (!s.ok()) log::Logger("studies").Error("storing the study failed", {{"study", st.id}, {"error", s.ToString()}});
  NotifySequence(st.id, st.last_sequence);
}

void StudyManager::NotifySequence(const std::string& id, std::int64_t sequence) {
  {
    MutexLock lock(&mu_);
    last_sequence_[id] = sequence;
    CallSubscribers(id, sequence);
  }
  events_cv_.SignalAll();
}

void StudyManager::Enqueue(const std::string& id, const std::string& owner) {
  queue_.push_back(id);
  queued_owner_[id] = owner;
  ++queued_by_owner_[owner];
}

void StudyManager::Dequeued(const std::string& id) {
  const auto it = queued_owner_.find(id);
  if (it == queued_owner_.end()) return;
  if (auto n = queued_by_owner_.find(it->second); n != queued_by_owner_.end() && --n->second <= 0) {
    queued_by_owner_.erase(n);
  }
  queued_owner_.erase(it);
}

void StudyManager::CallSubscribers(const std::string& id, std::int64_t sequence) {
  if (auto it = subscribers_.find(id); it != subscribers_.end()) {
    for (auto& [sub, cb] : it->second) cb(sequence);
  }
}

std::int64_t StudyManager::Subscribe(const std::string& id, SequenceCallback on_sequence) {
  MutexLock lock(&mu_);
  const std::int64_t sub = next_subscription_++;
  if (stopping_) on_sequence(-1);
  subscribers_[id].emplace(sub, std::move(on_sequence));
  subscription_study_.emplace(sub, id);
  return sub;
}

void StudyManager::Unsubscribe(std::int64_t subscription) {
  MutexLock lock(&mu_);
  const auto it = subscription_study_.find(subscription);
  if (it == subscription_study_.end()) return;
  if (auto subs = subscribers_.find(it->second); subs != subscribers_.end()) {
    subs->second.erase(subscription);
    if (subs->second.empty()) subscribers_.erase(subs);
  }
  subscription_study_.erase(it);
}

std::size_t StudyManager::SubscriptionCount() const {
  MutexLock lock(&mu_);
  return subscription_study_.size();
}

void StudyManager::RunOne(const std::string& id) {
  auto row = store_->GetStudy(id);
  if (!row.ok() || !row->has_value()) {
    log::Logger("studies").Error("study cannot be read", {{"study", id}, {"error", row.status().ToString()}});
    return;
  }
  if (IsFinished((*row)->state)) return;
  {
    MutexLock lock(&mu_);
    if (stopping_ || cancel_requested_.count(id) || unstored_ends_.count(id)) return;
  }
  // Recorded (committed) before anything is computed: a run that takes the
  // server down is counted even when it dies at its first evaluation.
  const StatusOr<int> run_start = store_->RecordRunStart(id, ::getpid(), kVersion);
  if (!run_start.ok()) {
    FailUnstored(id, run_start.status());
    return;
  }
  auto stored = ReadStoredSpec(**row);
  if (!stored.ok()) return MarkFailed(**row, stored.status().message());
  const engine::StudySpec& spec = stored->spec;
  const engine::ModelParameters& model = stored->model;
  auto ctx = ContextFor(model, spec.cycles, engine::StudyDpOptions(spec, model));
  if (!ctx.ok()) return MarkFailed(**row, ctx.status().message());
  if (const Status s = AdmitStudy(spec, *ctx, options_.limits); !s.ok()) {
    return MarkFailed(**row, "not run: " + s.message());
  }
  if (const Status s = cache_->EnsureModel(*ctx); !s.ok()) {
    // The store's message (internal names, SQLite codes) goes to the log only.
    log::Logger("studies").Error("storing the study's model failed", {{"study", id}, {"error", s.ToString()}});
    const std::string disk = DiskFullSentence(s);
    return MarkFailed(**row, std::string("cannot store the model (") + StatusCodeName(s.code()) +
                                 (disk.empty() ? "" : ": " + disk + "; free space on it, then resubmit") +
                                 "; details in the server log)");
  }
  std::vector<engine::DriveCycle> cycles;
  for (const engine::WeightedCycle& c : ctx->cycles) cycles.push_back(c.cycle);

  auto token = std::make_shared<CancellationToken>();
  {
    MutexLock lock(&mu_);
    if (stopping_) return;
    if (cancel_requested_.count(id)) return;  // Cancel() records it
    running_[id] = token;
    run_rows_[id] = **row;
    last_sequence_[id] = (*row)->last_sequence;
  }
  // A write of the study's progress that fails pauses the study (the
  // engine's thread waits in the progress callback) and retries, or gives
  // up: at once on a store that cannot be written at all, after
  // storage_give_up_s on one that stays full or unavailable. Giving up ends
  // the study FAILED in memory and stops it (FailUnstored).
  std::optional<std::chrono::steady_clock::time_point> failing_since;
  const auto on_store_error = [this, &id, &token, &failing_since](const Status& s) -> bool {
    const log::Logger log("studies");
    if (s.ok()) {
      failing_since.reset();
      {
        MutexLock lock(&mu_);
        storage_problems_.erase(id);
      }
      log.Warning("study resumed: its progress is stored again", {{"study", id}});
      return false;
    }
    const bool transient = s.code() == StatusCode::kResourceExhausted || s.code() == StatusCode::kUnavailable;
    const auto now = std::chrono::steady_clock::now();
    if (!failing_since) failing_since = now;
    if (!transient || now - *failing_since >= std::chrono::seconds(options_.storage_give_up_s)) {
      FailUnstored(id, s);  // logs once; later failures of this run are quiet
      return false;
    }
    MutexLock lock(&mu_);
    if (stopping_ || token->cancelled()) return false;
    const bool first = storage_problems_.count(id) == 0;
    const std::string disk = DiskFullSentence(s);
    const std::string reason = s.code() == StatusCode::kResourceExhausted
                                   ? "the server's storage is full" + (disk.empty() ? "" : ": " + disk + ", free space on it")
                                   : "the server's store is unavailable";
    storage_problems_[id] = "paused: " + reason + " (" + StatusCodeName(s.code()) +
                            "); the study resumes when its progress can be stored";
    if (first) {
      log.Error("study paused: storing its progress failed; retrying every second",
                {{"study", id}, {"error", s.ToString()}});
    }
    events_cv_.WaitWithTimeout(&mu_, std::chrono::milliseconds(1000));  // Shutdown() wakes it
    return !stopping_ && !token->cancelled();
  };
  StudyRecorder recorder(store_, **row, &*ctx, spec.performance_bounds(),
                         [this, &id](std::int64_t sequence) { NotifySequence(id, sequence); }, on_store_error);
  recorder.Start();
  log::Logger("studies").Info("study started", {{"study", id},
                                               {"resumed", (*row)->last_sequence > 0},
                                               {"evaluations", (*row)->done},
                                               {"planned", (*row)->planned}});
  // A study that ended FAILED in memory stops its DP runs within one stage;
  // a user's cancel lets the batch finish (its results are stored).
  const auto unstored = [this, &id] {
    MutexLock lock(&mu_);
    return unstored_ends_.count(id) > 0;
  };
  const engine::BatchEvaluator evaluator = [&](const std::vector<engine::DesignVariables>& designs) {
    return cache_->Evaluate(*ctx, designs, nullptr, unstored);
  };
  int dp_runs = 0;  // of this run, for the test seam
  const engine::StudyProgress progress = [&](const engine::StudyEvent& e) {
    recorder.OnEngineEvent(e);
    if (options_.abort_after_evaluations > 0 && e.type == engine::StudyEvent::Type::kEvaluation &&
        e.evaluation->dp_run && ++dp_runs >= options_.abort_after_evaluations) {
      log::Logger("studies").Error("HEVSIZE_TEST_ABORT_AFTER_EVALUATIONS: aborting the server (a test seam)",
                                   {{"study", id}, {"dp_runs", dp_runs}});
      std::abort();
    }
  };
  std::optional<engine::StudyResult> sizing;
  std::optional<engine::ParetoResult> pareto;
  if (spec.kind == engine::StudyKind::kPareto) {
    pareto = engine::RunPareto(spec, spec.pareto, model, cycles, evaluator, progress, token.get());
  } else {
    sizing = engine::RunStudy(spec, model, cycles, evaluator, progress, token.get());
  }
  const engine::StudyResult& result = sizing ? *sizing : pareto->study;

  bool interrupted = false;
  {
    MutexLock lock(&mu_);
    running_.erase(id);
    run_rows_.erase(id);
    if (unstored_ends_.count(id)) {
      log::Logger("studies").Info("study stopped", {{"study", id}, {"state", "STUDY_STATE_FAILED"}, {"stored", false}});
      return;  // its end is in memory only; the store cannot take it
    }
    const bool user_cancelled = cancel_requested_.count(id) > 0;
    interrupted = stopping_ && !user_cancelled;
  }
  if (interrupted) {  // leave RUNNING: replayed at the next start; this start ended, the server did not die
    if (const Status s = store_->RecordRunEnd(id, *run_start); !s.ok()) {
      log::Logger("studies").Error("recording the end of the study's run failed", {{"study", id}, {"error", s.ToString()}});
    }
    return;
  }
  if (sizing) {
    recorder.Finish(spec, *sizing);
  } else {
    recorder.Finish(spec, *pareto);
  }
  const StoredStudy& st = recorder.row();
  if (!recorder.persist_error().ok()) {
    log::Logger("studies").Error("storing the study failed", {{"study", id}, {"error", recorder.persist_error().ToString()}});
    MutexLock lock(&mu_);
    storage_problems_[id] = "FAILED (not stored): " + st.message;
  }
  log::Logger("studies").Info(
      "study finished",
      {{"study", id},
       {"state", std::string(StoredStudyStateName(st.state))},
       {"termination", engine::StudyTerminationName(result.termination)},
       {"best_l_per_100km", st.has_best ? st.best_objective : std::numeric_limits<double>::quiet_NaN()},
       {"evaluations", st.done},
       {"computed", st.computed},
       {"cache_hits", st.cache_hits}});
}

}  // namespace hevsize::server
