// Copyright 2026 The hevsize Authors.
#include "server/study/study_record.h"

#include <algorithm>
#include <chrono>

#include "api/convert.h"
#include "server/common/clock.h"
#include "server/evaluation/fingerprint.h"
#include "server/study/legacy_spec_json.h"

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>

namespace hevsize::server {
StatusOr<StoredStudySpec> ReadStoredSpec(const StoredStudy& s) {
  hevsize::v1::StudySpec p;  // stays empty for a schema-1 row: model paper-2012
  if (!s.spec.empty() && !p.ParseFromString(s.spec)) {
    return InternalError("study " + s.id + ": the stored spec does not parse");
  }
  StoredStudySpec out;
  if (!s.spec.empty()) {
    auto spec = api::StudySpecFromProto(p);
    if (!spec.ok()) return InternalError("study " + s.id + ": the stored spec is invalid: " + spec.status().message());
    out.spec = *std::move(spec);
  } else {
    // Schema v1 rows keep the engine-form JSON (legacy_spec_json.h).
    auto spec = ParseLegacySpecJson(s.legacy_spec_json, "stored spec");
    if (!spec.ok()) {
      return InternalError("study " + s.id + ": the stored spec does not parse: " + spec.status().message());
    }
    out.spec = *std::move(spec);
  }
  // A schema-1 row predates the profiles: it ran paper-2012 (an empty
  // ModelSelection now means the default profile, hevsize-2026).
  if (s.spec.empty()) p.mutable_model()->set_profile(engine::kPaper2012Profile);
  auto model = api::ModelFromProto(p.model(), "spec.model");
  if (!model.ok()) return InternalError("study " + s.id + ": the stored model is invalid: " + model.status().message());
  out.model = *std::move(model);
  return out;
}

std::string SerializeSpec(const engine::StudySpec& spec, const engine::ModelParameters& model) {
  std::string out;
  // Deterministic bytes: the same spec is stored identically.
  google::protobuf::io::StringOutputStream stream(&out);
  google::protobuf::io::CodedOutputStream coded(&stream);
  coded.SetSerializationDeterministic(true);
  hevsize::v1::StudySpec p = api::StudySpecToProto(spec);
  *p.mutable_model() = api::ModelToProto(model);
  p.SerializeToCodedStream(&coded);
  coded.Trim();
  return out;
}

StatusOr<std::string> UpgradeLegacySpecJson(const std::string& json) {
  HEVSIZE_ASSIGN_OR_RETURN(const engine::StudySpec spec, ParseLegacySpecJson(json, "stored spec"));
  return SerializeSpec(spec);
}

// The stored enums are the wire's, enumerator by enumerator.
static_assert(static_cast<int>(StoredStudyState::kUnspecified) == hevsize::v1::STUDY_STATE_UNSPECIFIED);
static_assert(static_cast<int>(StoredStudyState::kQueued) == hevsize::v1::STUDY_STATE_QUEUED);
static_assert(static_cast<int>(StoredStudyState::kRunning) == hevsize::v1::STUDY_STATE_RUNNING);
static_assert(static_cast<int>(StoredStudyState::kSucceeded) == hevsize::v1::STUDY_STATE_SUCCEEDED);
static_assert(static_cast<int>(StoredStudyState::kFailed) == hevsize::v1::STUDY_STATE_FAILED);
static_assert(static_cast<int>(StoredStudyState::kCancelled) == hevsize::v1::STUDY_STATE_CANCELLED);
static_assert(hevsize::v1::StudyState_MAX == hevsize::v1::STUDY_STATE_CANCELLED,
              "a new hevsize.v1.StudyState needs its StoredStudyState (server/store/store.h)");
static_assert(static_cast<int>(StoredStudyPhase::kUnspecified) == hevsize::v1::STUDY_PHASE_UNSPECIFIED);
static_assert(static_cast<int>(StoredStudyPhase::kBaseline) == hevsize::v1::STUDY_PHASE_BASELINE);
static_assert(static_cast<int>(StoredStudyPhase::kDoe) == hevsize::v1::STUDY_PHASE_DOE);
static_assert(static_cast<int>(StoredStudyPhase::kOptimizer) == hevsize::v1::STUDY_PHASE_OPTIMIZER);
static_assert(static_cast<int>(StoredStudyPhase::kFinalCheck) == hevsize::v1::STUDY_PHASE_FINAL_CHECK);
static_assert(hevsize::v1::StudyPhase_MAX == hevsize::v1::STUDY_PHASE_FINAL_CHECK,
              "a new hevsize.v1.StudyPhase needs its StoredStudyPhase (server/store/store.h)");
static_assert(static_cast<int>(StoredTermination::kUnspecified) == hevsize::v1::STUDY_TERMINATION_UNSPECIFIED);
static_assert(static_cast<int>(StoredTermination::kConverged) == hevsize::v1::STUDY_TERMINATION_CONVERGED);
static_assert(static_cast<int>(StoredTermination::kStalled) == hevsize::v1::STUDY_TERMINATION_STALLED);
static_assert(static_cast<int>(StoredTermination::kIterationLimit) == hevsize::v1::STUDY_TERMINATION_ITERATION_LIMIT);
static_assert(static_cast<int>(StoredTermination::kEvaluationLimit) ==
              hevsize::v1::STUDY_TERMINATION_EVALUATION_LIMIT);
static_assert(static_cast<int>(StoredTermination::kDoeOnly) == hevsize::v1::STUDY_TERMINATION_DOE_ONLY);
static_assert(static_cast<int>(StoredTermination::kNoFeasiblePoint) ==
              hevsize::v1::STUDY_TERMINATION_NO_FEASIBLE_POINT);
static_assert(static_cast<int>(StoredTermination::kCancelled) == hevsize::v1::STUDY_TERMINATION_CANCELLED);
static_assert(static_cast<int>(StoredTermination::kOptimizerFailed) ==
              hevsize::v1::STUDY_TERMINATION_OPTIMIZER_FAILED);
static_assert(static_cast<int>(StoredTermination::kNoImprovement) == hevsize::v1::STUDY_TERMINATION_NO_IMPROVEMENT);
static_assert(hevsize::v1::StudyTermination_MAX == hevsize::v1::STUDY_TERMINATION_NO_IMPROVEMENT,
              "a new hevsize.v1.StudyTermination needs its StoredTermination (server/store/store.h)");

hevsize::v1::StudyState ToProto(StoredStudyState state) { return static_cast<hevsize::v1::StudyState>(state); }
hevsize::v1::StudyPhase ToProto(StoredStudyPhase phase) { return static_cast<hevsize::v1::StudyPhase>(phase); }
hevsize::v1::StudyTermination ToProto(StoredTermination termination) {
  return static_cast<hevsize::v1::StudyTermination>(termination);
}
StoredStudyState FromProto(hevsize::v1::StudyState state) { return static_cast<StoredStudyState>(state); }
StoredStudyPhase FromProto(hevsize::v1::StudyPhase phase) { return static_cast<StoredStudyPhase>(phase); }
StoredTermination FromProto(hevsize::v1::StudyTermination termination) {
  return static_cast<StoredTermination>(termination);
}

bool IsFinished(StoredStudyState state) {
  return state == StoredStudyState::kSucceeded || state == StoredStudyState::kFailed ||
         state == StoredStudyState::kCancelled;
}

StoredStudyState FinalState(engine::StudyTermination t) {
  switch (t) {
    case engine::StudyTermination::kCancelled: return StoredStudyState::kCancelled;
    case engine::StudyTermination::kOptimizerFailed:
    case engine::StudyTermination::kNoFeasiblePoint: return StoredStudyState::kFailed;
    default: return StoredStudyState::kSucceeded;
  }
}

void FillProgress(const StoredStudy& s, hevsize::v1::StudyProgress* p) {
  p->set_phase(ToProto(s.phase));
  p->set_iteration(s.iteration);
  p->set_planned(s.planned);
  p->set_done(s.done);
  p->set_cache_hits(s.cache_hits);
  p->set_computed(s.computed);
  p->set_infeasible(s.infeasible);
  p->set_failed(s.failed);
  p->set_has_best(s.has_best);
  p->set_best_l_per_100km(s.best_objective);
  p->set_best_objective(s.best_objective);
  p->set_elapsed_s(s.elapsed_s);
  p->set_remaining_s(s.done > 0 && s.planned > s.done ? s.elapsed_s * (s.planned - s.done) / s.done : 0.0);
  p->set_last_sequence(s.last_sequence);
}

void FillObjective(const engine::StudySpec& spec, const engine::ModelParameters& model,
                   const std::optional<engine::DesignVariables>& best, hevsize::v1::StudyProgress* p,
                   double best_battery_life_km) {
  const bool tco = spec.objective == engine::StudyObjective::kTco;
  p->set_objective(tco ? hevsize::v1::STUDY_OBJECTIVE_TCO : hevsize::v1::STUDY_OBJECTIVE_FUEL);
  p->set_objective_unit(report::ObjectiveUnit(spec.objective));
  if (!tco || !p->has_best()) return;
  p->set_best_objective(0);
  if (!best) return;
  hevsize::v1::DesignEvaluation e;
  api::SetMassAndCost(model, spec.cost, *best, true, p->best_l_per_100km(), best_battery_life_km, &e);
  p->set_best_objective(e.tco_usd());
}

hevsize::v1::StudyEvent FinishedEvent(const StoredStudy& s, const std::string& message) {
  hevsize::v1::StudyEvent event;
  event.set_sequence(s.last_sequence);
  event.set_type(hevsize::v1::StudyEvent::TYPE_FINISHED);
  event.set_state(ToProto(s.state));
  event.set_message(message);
  FillProgress(s, event.mutable_progress());
  if (auto spec = ReadStoredSpec(s); spec.ok()) FillObjective(spec->spec, spec->model, std::nullopt, event.mutable_progress());
  return event;
}

StoredEvaluation RecordRow(const engine::EvaluationRecord& rec, const EvaluationContext& ctx,
                           const engine::PerformanceBounds& bounds) {
  if (rec.dp_run) {
    return OutcomeToStored(EvaluationKey(ctx.fingerprint, rec.design), ctx.fingerprint, rec.design, rec.dp);
  }
  StoredEvaluation s;
  s.key = PerformanceRecordKey(ctx.fingerprint, bounds, rec.design);
  s.fingerprint = ctx.fingerprint;
  s.design = rec.design;
  s.status = StoredEvaluationStatus::kPerformanceInfeasible;
  s.message = rec.violations;
  s.detail = hevsize::v1::EvaluationDetail().SerializeAsString();
  s.created_ms = NowUnixMs();
  return s;
}

hevsize::v1::DesignEvaluation RecordToProto(const engine::EvaluationRecord& r, const StoredEvaluation& row) {
  hevsize::v1::DesignEvaluation de;
  de.set_key(row.key);
  *de.mutable_design() = api::DesignToProto(r.design);
  de.set_status(ToProto(row.status));
  de.set_message(r.feasible ? "" : r.violations);
  de.set_violations(r.violations);
  de.set_l_per_100km(r.objective);
  de.set_fuel_g(r.dp.fuel_g);
  de.set_cache_hit(r.dp.cache_hit);
  de.set_compute_s(r.dp.compute_s);
  api::ChecksToProto(r.checks, de.mutable_constraints());
  for (const engine::CycleFuel& c : r.dp.cycles) *de.add_cycles() = api::CycleFuelToProto(c);
  if (r.feasible && r.dp.has_wear) api::OutcomeWearToProto(r.dp, de.mutable_wear());
  return de;
}

StudyRecorder::StudyRecorder(Store* store, StoredStudy row, const EvaluationContext* ctx,
                             engine::PerformanceBounds bounds, std::function<void(std::int64_t)> on_sequence,
                             std::function<bool(const Status&)> on_store_error)
    : store_(store),
      st_(std::move(row)),
      ctx_(ctx),
      bounds_(bounds),
      on_sequence_(std::move(on_sequence)),
      on_store_error_(std::move(on_store_error)),
      stored_sequence_(st_.last_sequence),
      prior_elapsed_(st_.elapsed_s),
      t0_(std::chrono::steady_clock::now()) {
  if (auto spec = ReadStoredSpec(st_); spec.ok()) spec_ = *std::move(spec);
}

void StudyRecorder::StoreWrite(const std::function<Status()>& write) {
  bool failed_before = false;
  while (true) {
    const Status s = write();
    if (s.ok()) {
      if (failed_before && on_store_error_) on_store_error_(s);  // resumed
      return;
    }
    failed_before = true;
    if (!on_store_error_ || !on_store_error_(s)) {
      if (persist_error_.ok()) persist_error_ = s;
      return;
    }
  }
}

void StudyRecorder::Start() {
  st_.state = StoredStudyState::kRunning;
  st_.cache_hits = st_.computed = st_.infeasible = st_.failed = 0;
  StoreWrite([&] { return store_->UpdateStudy(st_, StoredEvent{0, ""}); });
}

double StudyRecorder::Elapsed() const {
  return std::max(prior_elapsed_, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count());
}

void StudyRecorder::Persist(hevsize::v1::StudyEvent& event, const engine::EvaluationRecord* rec) {
  ++sequence_;
  if (sequence_ <= stored_sequence_) return;  // already stored before a restart
  st_.last_sequence = sequence_;
  st_.elapsed_s = Elapsed();
  event.set_sequence(sequence_);
  FillProgress(st_, event.mutable_progress());
  if (best_design_) *event.mutable_progress()->mutable_best_design() = api::DesignToProto(*best_design_);
  if (spec_) FillObjective(spec_->spec, spec_->model, best_design_, event.mutable_progress(), best_battery_life_km_);
  const StoredEvent stored{sequence_, event.SerializeAsString()};
  StoreWrite([&] {
    return rec != nullptr ? store_->RecordStudyEvaluation(RecordRow(*rec, *ctx_, bounds_), rec->index,
                                                          rec->dp.cache_hit, st_, stored)
                          : store_->UpdateStudy(st_, stored);
  });
  on_sequence_(sequence_);
}

void StudyRecorder::CountEvaluation(const engine::StudyEvent& e, const engine::EvaluationRecord& r) {
  if (r.dp.cache_hit) ++st_.cache_hits;
  if (r.dp_run && !r.dp.cache_hit) ++st_.computed;
  if (!r.performance_ok || (r.dp_run && r.dp.status == engine::DpOutcome::Status::kInfeasible)) ++st_.infeasible;
  if (r.dp_run && r.dp.status == engine::DpOutcome::Status::kFailed) ++st_.failed;
  if (r.feasible && e.has_best && r.objective == e.best_objective) {
    st_.best_key = EvaluationKey(ctx_->fingerprint, r.design);
    best_design_ = r.design;
    best_battery_life_km_ = r.dp.battery_life_km;
  }
}

void StudyRecorder::OnEngineEvent(const engine::StudyEvent& e) {
  st_.phase = FromProto(api::PhaseToProto(e.phase));
  st_.iteration = e.iteration;
  st_.planned = e.evaluations_planned;
  st_.done = e.evaluations_done;
  st_.has_best = e.has_best;
  st_.best_objective = e.best_objective;
  if (e.type == engine::StudyEvent::Type::kFinished) return;  // written with the final state by Finish()
  hevsize::v1::StudyEvent event;
  event.set_message(e.message);
  if (e.type == engine::StudyEvent::Type::kEvaluation) {
    const engine::EvaluationRecord& r = *e.evaluation;
    CountEvaluation(e, r);
    event.set_type(hevsize::v1::StudyEvent::TYPE_EVALUATION);
    *event.mutable_evaluation() = RecordToProto(r, RecordRow(r, *ctx_, bounds_));
    Persist(event, &r);
    return;
  }
  event.set_type(e.type == engine::StudyEvent::Type::kPhase ? hevsize::v1::StudyEvent::TYPE_PHASE
                                                            : hevsize::v1::StudyEvent::TYPE_ITERATION);
  Persist(event, nullptr);
}

void StudyRecorder::Finish(const engine::StudySpec& spec, const engine::StudyResult& result) {
  FinishWith(result.termination, result.message, api::StudyResultToProto(spec, result, ctx_->params));
}

void StudyRecorder::Finish(const engine::StudySpec& spec, const engine::ParetoResult& result) {
  const bool cancelled = result.cancelled;
  const engine::StudyTermination t = cancelled ? engine::StudyTermination::kCancelled : result.study.termination;
  FinishWith(t, "pareto: " + result.message + "; fuel study: " + result.study.message,
             api::ParetoStudyResultToProto(spec, result, ctx_->params));
}

void StudyRecorder::FinishWith(engine::StudyTermination t, const std::string& message,
                               const hevsize::v1::StudyResult& result) {
  st_.state = FinalState(t);
  st_.termination = FromProto(api::TerminationToProto(t));
  st_.message = message;
  if (!persist_error_.ok()) {
    // Progress that could not be stored fails the study, with a plain reason
    // (the store's own message, with its internals, is in the server log).
    st_.state = StoredStudyState::kFailed;
    st_.message = std::string("storing the study's progress failed (") + StatusCodeName(persist_error_.code()) +
                  "; details in the server log); " + message;
  }
  st_.result = result.SerializeAsString();
  st_.finished_ms = NowUnixMs();
  hevsize::v1::StudyEvent finished =
      FinishedEvent(st_, engine::StudyTerminationName(t) + std::string(": ") + st_.message);
  Persist(finished, nullptr);
  if (sequence_ <= stored_sequence_) {  // every event was already stored: write the final state
    st_.last_sequence = stored_sequence_;
    StoreWrite([&] { return store_->UpdateStudy(st_, StoredEvent{0, ""}); });
  }
}

}  // namespace hevsize::server
