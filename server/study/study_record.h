// Copyright 2026 The hevsize Authors.
//
// The recording of one run of a study into the store: the wire forms of a
// stored study's spec, state and termination, and StudyRecorder, which turns
// the engine's progress events into the study's progress columns, its event
// sequence and its evaluation rows, and writes the final state with the typed
// StudyResult.
//
// Restart replay: a study is always driven from the start. The recorder
// numbers events 1, 2, ...; those with a sequence <= the stored
// last_sequence were written before the restart and are skipped, so no event
// is stored twice.
//
// Thread safety: StudyRecorder is used by the one runner thread that drives
// its study; the free functions are pure.
#ifndef HEVSIZE_SERVER_STUDY_STUDY_RECORD_H_
#define HEVSIZE_SERVER_STUDY_STUDY_RECORD_H_

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "engine/common/status.h"
#include "engine/design/pareto.h"
#include "engine/design/study.h"
#include "engine/design/study_spec.h"
#include "hevsize/v1/sizing_service.pb.h"
#include "server/evaluation/evaluation_cache.h"
#include "server/store/store.h"

namespace hevsize::server {

// The stored spec, read with one parse of its bytes: the serialized proto
// (schema v2) or, for a row stored by schema v1, the engine-form JSON; and the
// model it selects (StudySpec.model; paper-2012 for schema-1 rows). INTERNAL
// when it does not parse or no longer validates (a damaged row; the message
// names the study).
struct StoredStudySpec {
  engine::StudySpec spec;
  engine::ModelParameters model;
};
StatusOr<StoredStudySpec> ReadStoredSpec(const StoredStudy& s);

// The serialized spec proto for a new row (every default filled in), with the
// model selection of `model`.
std::string SerializeSpec(const engine::StudySpec& spec,
                          const engine::ModelParameters& model = engine::PaperModel());
// A schema-1 spec (engine-form JSON) as SerializeSpec bytes
// (LegacyRowUpgrade::spec); the JSON's error when it does not parse.
StatusOr<std::string> UpgradeLegacySpecJson(const std::string& json);

// A stored study's state, phase and termination as the wire's enums and
// back (the same numbers; any number converts). The stored termination's
// text, with the short names of schema-1 rows, is the store's (store.h).
hevsize::v1::StudyState ToProto(StoredStudyState state);
hevsize::v1::StudyPhase ToProto(StoredStudyPhase phase);
hevsize::v1::StudyTermination ToProto(StoredTermination termination);
StoredStudyState FromProto(hevsize::v1::StudyState state);
StoredStudyPhase FromProto(hevsize::v1::StudyPhase phase);
StoredTermination FromProto(hevsize::v1::StudyTermination termination);

// SUCCEEDED, FAILED or CANCELLED.
bool IsFinished(StoredStudyState state);

// The state a finished run leaves: CANCELLED, FAILED (the optimizer failed or
// no DOE point is feasible) or SUCCEEDED.
StoredStudyState FinalState(engine::StudyTermination t);

// The wire progress summary of a stored study row (O(1): no other read).
// best_objective is best_l_per_100km (right for a fuel study) until
// FillObjective sets it.
void FillProgress(const StoredStudy& s, hevsize::v1::StudyProgress* p);

// The study's objective and unit into `p`, and best_objective when
// p->has_best(): best_l_per_100km (fuel) or, with `best` known, the best
// design's TCO [$] under spec.cost and `model`, its pack replacements
// included when `best_battery_life_km` > 0 (its DP outcome's
// battery_life_km) (tco; 0 when `best` is not known).
void FillObjective(const engine::StudySpec& spec, const engine::ModelParameters& model,
                   const std::optional<engine::DesignVariables>& best, hevsize::v1::StudyProgress* p,
                   double best_battery_life_km = 0);

// The TYPE_FINISHED event of `s` (sequence s.last_sequence).
hevsize::v1::StudyEvent FinishedEvent(const StoredStudy& s, const std::string& message);

class StudyRecorder {
 public:
  // `row` is the study as stored; `on_sequence` is told each stored event's
  // sequence (the manager wakes watchers with it). `ctx` must outlive this.
  //
  // `on_store_error` (optional) is called when a write of the
  // study's progress fails, with the error: true means "wait and retry" (it
  // waits itself: the study pauses inside the engine's progress callback),
  // false gives up on that write (the first such error is persist_error()).
  // After a write succeeds that had failed, it is called once with OK (the
  // study resumed).
  StudyRecorder(Store* store, StoredStudy row, const EvaluationContext* ctx, engine::PerformanceBounds bounds,
                std::function<void(std::int64_t)> on_sequence,
                std::function<bool(const Status&)> on_store_error = {});

  // Marks the row RUNNING (counters of this run restart at 0).
  void Start();
  // The engine's progress callback.
  void OnEngineEvent(const engine::StudyEvent& e);
  // Writes the final state, termination, message and the typed result. A
  // run whose progress could not be stored (persist_error()) ends FAILED with
  // "storing the study's progress failed (<CODE>; details in the server
  // log)" before the engine's message.
  void Finish(const engine::StudySpec& spec, const engine::StudyResult& result);
  // The same for a kPareto study: the fuel study's termination (CANCELLED
  // when the sweep was cancelled) and the result with its front.
  void Finish(const engine::StudySpec& spec, const engine::ParetoResult& result);

  const StoredStudy& row() const { return st_; }
  // The first store error of this run (OK when none).
  const Status& persist_error() const { return persist_error_; }

 private:
  void Persist(hevsize::v1::StudyEvent& event, const engine::EvaluationRecord* record);
  // Runs one store write with on_store_error_'s retries; records the first
  // final failure in persist_error_.
  void StoreWrite(const std::function<Status()>& write);
  void FinishWith(engine::StudyTermination termination, const std::string& message,
                  const hevsize::v1::StudyResult& result);
  double Elapsed() const;
  void CountEvaluation(const engine::StudyEvent& e, const engine::EvaluationRecord& r);

  Store* store_;
  StoredStudy st_;
  const EvaluationContext* ctx_;
  const engine::PerformanceBounds bounds_;
  std::function<void(std::int64_t)> on_sequence_;
  std::function<bool(const Status&)> on_store_error_;
  const std::int64_t stored_sequence_;
  const double prior_elapsed_;
  std::int64_t sequence_ = 0;
  Status persist_error_;
  std::optional<engine::DesignVariables> best_design_;
  double best_battery_life_km_ = 0;  // best_design_'s DP outcome's
  std::optional<StoredStudySpec> spec_;  // the row's spec, when it reads (FillObjective)
  std::chrono::steady_clock::time_point t0_;
};

// The stored row of one study record: the DP row for designs that reached
// the evaluator (the store keeps the cache's row when the key exists), a
// performance record otherwise.
StoredEvaluation RecordRow(const engine::EvaluationRecord& rec, const EvaluationContext& ctx,
                           const engine::PerformanceBounds& bounds);

// The wire form of one study record (the TYPE_EVALUATION event payload).
hevsize::v1::DesignEvaluation RecordToProto(const engine::EvaluationRecord& rec, const StoredEvaluation& row);

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_STUDY_STUDY_RECORD_H_
