// Copyright 2026 The hevsize Authors.
#include "server/study_manager.h"

#include <chrono>
#include <limits>
#include <optional>
#include <random>

#include "engine/cli/reports.h"
#include "engine/common/format.h"
#include "engine/common/log.h"
#include "engine/design/study.h"
#include "server/convert.h"
#include "server/fingerprint.h"

namespace hevsize::server {
namespace {

std::int64_t NowMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string NewStudyId() {
  std::random_device rd;
  const std::uint64_t a = (static_cast<std::uint64_t>(rd()) << 32) ^ rd();
  char buf[24];
  std::snprintf(buf, sizeof buf, "st-%016llx", static_cast<unsigned long long>(a));
  return buf;
}

bool Finished(int state) { return state == kStateSucceeded || state == kStateFailed || state == kStateCancelled; }


// The stored row of one study record: the DP row for designs that reached
// the evaluator (INSERT OR IGNORE keeps the cache's row), a performance
// record otherwise.
StoredEvaluation RecordRow(const engine::EvaluationRecord& rec, const EvaluationContext& ctx,
                           const engine::PerformanceBounds& bounds) {
  if (rec.dp_run) {
    return OutcomeToStored(EvaluationKey(ctx.fingerprint, rec.design), ctx.fingerprint, rec.design, rec.dp);
  }
  StoredEvaluation s;
  s.key = PerformanceRecordKey(ctx.fingerprint, bounds, rec.design);
  s.fingerprint = ctx.fingerprint;
  s.design = rec.design;
  s.status = 2;  // EVALUATION_STATUS_PERFORMANCE_INFEASIBLE
  s.message = rec.violations;
  s.detail = "{}";
  s.created_ms = NowMs();
  return s;
}

}  // namespace

void FillProgress(const StoredStudy& s, hevsize::v1::StudyProgress* p) {
  p->set_phase(static_cast<hevsize::v1::StudyPhase>(s.phase));
  p->set_iteration(s.iteration);
  p->set_planned(s.planned);
  p->set_done(s.done);
  p->set_cache_hits(s.cache_hits);
  p->set_computed(s.computed);
  p->set_infeasible(s.infeasible);
  p->set_failed(s.failed);
  p->set_has_best(s.has_best);
  p->set_best_l_per_100km(s.best_objective);
  p->set_elapsed_s(s.elapsed_s);
  p->set_remaining_s(s.done > 0 && s.planned > s.done ? s.elapsed_s * (s.planned - s.done) / s.done : 0.0);
  p->set_last_sequence(s.last_sequence);
}

StudyManager::StudyManager(Store* store, EvaluationCache* cache, const CycleRegistry* cycles,
                           const engine::ModelParameters& params, const StudyManagerOptions& options)
    : store_(store), cache_(cache), cycles_(cycles), params_(params), options_(options) {}

StudyManager::~StudyManager() { Shutdown(); }

bool StudyManager::shutting_down() const {
  std::lock_guard<std::mutex> lock(mu_);
  return stopping_;
}

Status StudyManager::Start() {
  HEVSIZE_ASSIGN_OR_RETURN(std::vector<StoredStudy> unfinished, store_->ListUnfinishedStudies());
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (started_) return FailedPreconditionError("StudyManager already started");
    started_ = true;
    // Running ones first (they were ahead), then the queued, each oldest first.
    for (int pass = 0; pass < 2; ++pass) {
      for (const StoredStudy& s : unfinished) {
        if ((pass == 0) == (s.state == kStateRunning)) queue_.push_back(s.id);
      }
    }
  }
  if (!unfinished.empty()) {
    log::Logger("studies").Info("replaying unfinished studies", {{"count", unfinished.size()}});
    for (const StoredStudy& s : unfinished) log::Logger("studies").Info("study replayed after restart", {{"study", s.id}, {"state", hevsize::v1::StudyState_Name(static_cast<hevsize::v1::StudyState>(s.state))}, {"evaluations", s.done}});
  }
  for (int i = 0; i < options_.max_concurrent; ++i) runners_.emplace_back([this] { RunnerLoop(); });
  return OkStatus();
}

void StudyManager::Shutdown() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (stopping_) return;
    stopping_ = true;
    for (auto& [id, token] : running_) token->Cancel();
  }
  queue_cv_.notify_all();
  events_cv_.notify_all();
  for (std::thread& t : runners_) t.join();
  runners_.clear();
}

StatusOr<EvaluationContext> StudyManager::ContextFor(const std::vector<engine::StudyCycleSpec>& cycles,
                                                     const engine::DpOptions& dp) const {
  // A cycle name never changes contents (uploads cannot replace one), so the
  // context (and its fingerprint, a hash over every sample) is memoized.
  std::string memo_key = ShortestDouble(dp.soc_step) + "/" + std::to_string(dp.torque_controls) + "/" +
                         ShortestDouble(dp.shift_penalty_g) + "/" + engine::DpBoundaryMethodName(dp.boundary);
  for (const engine::StudyCycleSpec& c : cycles) memo_key += "|" + c.cycle + "*" + ShortestDouble(c.weight);
  {
    std::lock_guard<std::mutex> lock(contexts_mu_);
    if (auto it = contexts_.find(memo_key); it != contexts_.end()) return *it->second;
  }
  std::vector<engine::WeightedCycle> weighted;
  for (const engine::StudyCycleSpec& c : cycles) {
    auto cycle = cycles_->Get(c.cycle);
    if (!cycle.ok()) return InvalidArgumentError(cycle.status().message());
    weighted.push_back({std::move(*cycle), c.weight});
  }
  auto context = std::make_shared<const EvaluationContext>(MakeEvaluationContext(params_, std::move(weighted), dp));
  std::lock_guard<std::mutex> lock(contexts_mu_);
  if (contexts_.size() > 256) contexts_.clear();  // bounded
  contexts_[memo_key] = context;
  return *context;
}

StatusOr<StoredStudy> StudyManager::Submit(const std::string& request_id, const engine::StudySpec& spec) {
  if (shutting_down()) return Status(StatusCode::kUnavailable, "the server is shutting down");
  if (!request_id.empty()) {
    HEVSIZE_ASSIGN_OR_RETURN(std::optional<StoredStudy> existing, store_->FindStudyByRequestId(request_id));
    if (existing) return *existing;
  }
  HEVSIZE_RETURN_IF_ERROR(ContextFor(spec.cycles, spec.dp).status());  // unknown cycles fail now
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (static_cast<int>(queue_.size()) >= options_.queue_capacity) {
      return Status(StatusCode::kResourceExhausted, "the study queue is full (" +
                                                        std::to_string(options_.queue_capacity) +
                                                        " queued); retry later");
    }
  }
  StoredStudy s;
  s.id = NewStudyId();
  s.request_id = request_id;
  s.spec = engine::StudySpecToJson(spec).Dump();
  s.state = kStateQueued;
  s.planned = 1 + spec.effective_doe_size();
  s.created_ms = NowMs();
  const Status inserted = store_->InsertStudy(s);
  if (inserted.code() == StatusCode::kAlreadyExists && !request_id.empty()) {
    HEVSIZE_ASSIGN_OR_RETURN(std::optional<StoredStudy> existing, store_->FindStudyByRequestId(request_id));
    if (existing) return *existing;
  }
  HEVSIZE_RETURN_IF_ERROR(inserted);
  {
    std::lock_guard<std::mutex> lock(mu_);
    queue_.push_back(s.id);
  }
  queue_cv_.notify_one();
  log::Logger("studies").Info("study submitted", {{"study", s.id}, {"name", spec.name}, {"request_id", request_id}, {"planned", s.planned}});
  return s;
}

StatusOr<StoredStudy> StudyManager::Cancel(const std::string& id) {
  HEVSIZE_ASSIGN_OR_RETURN(std::optional<StoredStudy> row, store_->GetStudy(id));
  if (!row) return NotFoundError("study '" + id + "' does not exist");
  if (Finished(row->state)) return *row;
  {
    // Exactly one side writes the final state: a running study's runner, or
    // this call for a study no runner has taken (RunOne checks
    // cancel_requested_ under the same lock before it starts).
    std::lock_guard<std::mutex> lock(mu_);
    cancel_requested_.insert(id);
    if (auto it = running_.find(id); it != running_.end()) {
      it->second->Cancel();  // the runner records CANCELLED within one batch
      log::Logger("studies").Info("study cancelled", {{"study", id}, {"was", "running"}});
      return *row;
    }
    for (auto q = queue_.begin(); q != queue_.end(); ++q) {
      if (*q == id) {
        queue_.erase(q);
        break;
      }
    }
  }
  HEVSIZE_ASSIGN_OR_RETURN(row, store_->GetStudy(id));  // a runner may have finished it meanwhile
  if (Finished(row->state)) return *row;
  StoredStudy s = *row;
  s.state = kStateCancelled;
  s.termination = "CANCELLED";
  s.message = "cancelled before it started";
  s.finished_ms = NowMs();
  s.last_sequence += 1;
  hevsize::v1::StudyEvent event;
  event.set_sequence(s.last_sequence);
  event.set_type(hevsize::v1::StudyEvent::TYPE_FINISHED);
  event.set_state(hevsize::v1::STUDY_STATE_CANCELLED);
  event.set_message(s.message);
  FillProgress(s, event.mutable_progress());
  HEVSIZE_RETURN_IF_ERROR(store_->UpdateStudy(s, StoredEvent{s.last_sequence, event.SerializeAsString()}));
  {
    std::lock_guard<std::mutex> lock(mu_);
    last_sequence_[id] = s.last_sequence;
  }
  events_cv_.notify_all();
  log::Logger("studies").Info("study cancelled", {{"study", id}, {"was", "queued"}});
  return s;
}

void StudyManager::WaitForEvents(const std::string& id, std::int64_t after, int timeout_ms) {
  std::unique_lock<std::mutex> lock(mu_);
  events_cv_.wait_for(lock, std::chrono::milliseconds(timeout_ms), [&] {
    if (stopping_) return true;
    const auto it = last_sequence_.find(id);
    return it != last_sequence_.end() && it->second > after;
  });
}

void StudyManager::RunnerLoop() {
  while (true) {
    std::string id;
    {
      std::unique_lock<std::mutex> lock(mu_);
      queue_cv_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (stopping_) return;
      id = queue_.front();
      queue_.pop_front();
    }
    RunOne(id);
  }
}

void StudyManager::RunOne(const std::string& id) {
  auto row = store_->GetStudy(id);
  if (!row.ok() || !row->has_value()) {
    log::Logger("studies").Error("study cannot be read", {{"study", id}, {"error", row.status().ToString()}});
    return;
  }
  StoredStudy st = **row;
  if (Finished(st.state)) return;
  auto fail = [&](const std::string& message) {
    st.state = kStateFailed;
    st.termination = "FAILED";
    st.message = message;
    st.finished_ms = NowMs();
    st.last_sequence += 1;
    hevsize::v1::StudyEvent event;
    event.set_sequence(st.last_sequence);
    event.set_type(hevsize::v1::StudyEvent::TYPE_FINISHED);
    event.set_state(hevsize::v1::STUDY_STATE_FAILED);
    event.set_message(message);
    FillProgress(st, event.mutable_progress());
    const Status s = store_->UpdateStudy(st, StoredEvent{st.last_sequence, event.SerializeAsString()});
    if (!s.ok()) log::Logger("studies").Error("storing the study failed", {{"study", id}, {"error", s.ToString()}});
    std::lock_guard<std::mutex> lock(mu_);
    last_sequence_[id] = st.last_sequence;
    events_cv_.notify_all();
  };
  auto spec = engine::ParseStudySpec(st.spec, "study " + id);
  if (!spec.ok()) return fail("stored spec is invalid: " + spec.status().message());
  auto ctx = ContextFor(spec->cycles, spec->dp);
  if (!ctx.ok()) return fail(ctx.status().message());
  if (const Status s = cache_->EnsureModel(*ctx); !s.ok()) return fail("cannot store the model: " + s.message());
  std::vector<engine::DriveCycle> cycles;
  for (const engine::WeightedCycle& c : ctx->cycles) cycles.push_back(c.cycle);
  const engine::PerformanceBounds bounds = spec->performance_bounds();

  auto token = std::make_shared<CancellationToken>();
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (stopping_) return;
    if (cancel_requested_.count(id)) return;  // Cancel() records it
    running_[id] = token;
    last_sequence_[id] = st.last_sequence;
  }
  const std::int64_t stored_sequence = st.last_sequence;
  const double prior_elapsed = st.elapsed_s;
  st.state = kStateRunning;
  st.cache_hits = st.computed = st.infeasible = st.failed = 0;
  if (const Status s = store_->UpdateStudy(st, StoredEvent{0, ""}); !s.ok()) {
    log::Logger("studies").Error("storing the study failed", {{"study", id}, {"error", s.ToString()}});
  }
  log::Logger("studies").Info("study started", {{"study", id}, {"resumed", stored_sequence > 0}, {"evaluations", st.done}, {"planned", st.planned}});
  const auto t0 = std::chrono::steady_clock::now();
  std::int64_t sequence = 0;
  Status persist_error;
  std::optional<engine::DesignVariables> best_design;
  auto elapsed = [&] {
    return std::max(prior_elapsed, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  };
  auto persist = [&](hevsize::v1::StudyEvent& event, const engine::EvaluationRecord* rec) {
    ++sequence;
    if (sequence <= stored_sequence) return;  // already stored before a restart
    st.last_sequence = sequence;
    st.elapsed_s = elapsed();
    event.set_sequence(sequence);
    FillProgress(st, event.mutable_progress());
    if (best_design) *event.mutable_progress()->mutable_best_design() = DesignToProto(*best_design);
    const StoredEvent stored{sequence, event.SerializeAsString()};
    Status s = rec != nullptr
                   ? store_->RecordStudyEvaluation(RecordRow(*rec, *ctx, bounds), rec->index, rec->dp.cache_hit, st, stored)
                   : store_->UpdateStudy(st, stored);
    if (!s.ok() && persist_error.ok()) persist_error = s;
    std::lock_guard<std::mutex> lock(mu_);
    last_sequence_[id] = sequence;
    events_cv_.notify_all();
  };
  const engine::BatchEvaluator evaluator = [&](const std::vector<engine::DesignVariables>& designs) {
    return cache_->Evaluate(*ctx, designs);
  };
  const engine::StudyProgress progress = [&](const engine::StudyEvent& e) {
    st.phase = PhaseToProto(e.phase);
    st.iteration = e.iteration;
    st.planned = e.evaluations_planned;
    st.done = e.evaluations_done;
    st.has_best = e.has_best;
    st.best_objective = e.best_objective;
    if (e.type == engine::StudyEvent::Type::kFinished) return;  // written with the final state below
    hevsize::v1::StudyEvent event;
    event.set_message(e.message);
    if (e.type == engine::StudyEvent::Type::kEvaluation) {
      const engine::EvaluationRecord& r = *e.evaluation;
      if (r.dp.cache_hit) ++st.cache_hits;
      if (r.dp_run && !r.dp.cache_hit) ++st.computed;
      if (!r.performance_ok || (r.dp_run && r.dp.status == engine::DpOutcome::Status::kInfeasible)) ++st.infeasible;
      if (r.dp_run && r.dp.status == engine::DpOutcome::Status::kFailed) ++st.failed;
      if (r.feasible && e.has_best && r.objective == e.best_objective) {
        st.best_key = EvaluationKey(ctx->fingerprint, r.design);
        best_design = r.design;
      }
      event.set_type(hevsize::v1::StudyEvent::TYPE_EVALUATION);
      hevsize::v1::DesignEvaluation* de = event.mutable_evaluation();
      const StoredEvaluation row = RecordRow(r, *ctx, bounds);
      de->set_key(row.key);
      *de->mutable_design() = DesignToProto(r.design);
      de->set_status(static_cast<hevsize::v1::EvaluationStatus>(row.status));
      de->set_message(r.feasible ? "" : r.violations);
      de->set_l_per_100km(r.objective);
      de->set_fuel_g(r.dp.fuel_g);
      de->set_cache_hit(r.dp.cache_hit);
      de->set_compute_s(r.dp.compute_s);
      ChecksToProto(r.checks, de->mutable_constraints());
      persist(event, &r);
    } else {
      event.set_type(e.type == engine::StudyEvent::Type::kPhase ? hevsize::v1::StudyEvent::TYPE_PHASE
                                                                 : hevsize::v1::StudyEvent::TYPE_ITERATION);
      persist(event, nullptr);
    }
  };
  const engine::StudyResult result = engine::RunStudy(*spec, params_, cycles, evaluator, progress, token.get());

  bool user_cancelled;
  {
    std::lock_guard<std::mutex> lock(mu_);
    running_.erase(id);
    user_cancelled = cancel_requested_.count(id) > 0;
    if (stopping_ && !user_cancelled) return;  // leave RUNNING: replayed at the next start
  }
  st.state = result.termination == engine::StudyTermination::kCancelled ? kStateCancelled
             : result.termination == engine::StudyTermination::kOptimizerFailed ||
                     result.termination == engine::StudyTermination::kNoFeasiblePoint
                 ? kStateFailed
                 : kStateSucceeded;
  st.termination = engine::StudyTerminationName(result.termination);
  st.message = persist_error.ok() ? result.message : result.message + "; storing progress failed: " + persist_error.message();
  st.result = cli::StudyResultToJson(*spec, result).Dump();
  st.finished_ms = NowMs();
  hevsize::v1::StudyEvent finished;
  finished.set_type(hevsize::v1::StudyEvent::TYPE_FINISHED);
  finished.set_state(static_cast<hevsize::v1::StudyState>(st.state));
  finished.set_message(st.termination + ": " + st.message);
  persist(finished, nullptr);
  if (sequence <= stored_sequence) {  // every event was already stored: write the final state
    st.last_sequence = stored_sequence;
    const Status s = store_->UpdateStudy(st, StoredEvent{0, ""});
    if (!s.ok()) log::Logger("studies").Error("storing the study failed", {{"study", id}, {"error", s.ToString()}});
  }
  log::Logger("studies").Info("study finished", {{"study", id}, {"state", hevsize::v1::StudyState_Name(static_cast<hevsize::v1::StudyState>(st.state))}, {"termination", st.termination}, {"best_l_per_100km", st.has_best ? st.best_objective : std::numeric_limits<double>::quiet_NaN()}, {"evaluations", st.done}, {"computed", st.computed}, {"cache_hits", st.cache_hits}});
}

}  // namespace hevsize::server
