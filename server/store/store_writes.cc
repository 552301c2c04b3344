// Copyright 2026 The hevsize Authors.
//
// The store's writes (contract in store.h; the codec and batching notes at
// the top of store.cc): each validates its arguments in the caller's thread
// and hands its body to the WriteQueue through Store::Impl::Write.
#include <cmath>
#include <string>

#include "absl/strings/str_cat.h"
#include "server/common/clock.h"
#include "server/store/store.h"
#include "server/store/store_impl.h"

namespace hevsize::server {
namespace {

using store_internal::CycleColumns;
using store_internal::EvaluationColumns;
using store_internal::Statement;
using store_internal::StudyColumns;

Status AlreadyExistsError(std::string m) { return Status(StatusCode::kAlreadyExists, std::move(m)); }

// ---- validation of writes (in the caller's thread, before queueing) ----

Status CheckNotNaN(double v, const std::string& field) {
  if (std::isnan(v)) return InvalidArgumentError(field + " is NaN, which the store cannot hold");
  return OkStatus();
}

Status ValidateEvaluation(const StoredEvaluation& e) {
  if (e.key.empty()) return InvalidArgumentError("evaluation.key is empty");
  if (e.fingerprint.empty()) return InvalidArgumentError("evaluation.fingerprint is empty");
  const auto design = e.design.ToArray();
  for (int i = 0; i < engine::kNumDesignVariables; ++i) {
    HEVSIZE_RETURN_IF_ERROR(CheckNotNaN(
        design[i], absl::StrCat("evaluation ", e.key, ": design.", engine::DesignVariableInfos()[i].name)));
  }
  const std::pair<const char*, double> fields[] = {
      {"objective", e.objective}, {"fuel_g", e.fuel_g}, {"compute_s", e.compute_s}};
  for (const auto& [name, value] : fields) {
    HEVSIZE_RETURN_IF_ERROR(CheckNotNaN(value, "evaluation " + e.key + ": " + name));
  }
  return OkStatus();
}

Status ValidateStudy(const StoredStudy& s, const char* what) {
  if (s.id.empty()) return InvalidArgumentError(std::string(what) + ".id is empty");
  HEVSIZE_RETURN_IF_ERROR(CheckNotNaN(s.best_objective, std::string(what) + ".best_objective"));
  HEVSIZE_RETURN_IF_ERROR(CheckNotNaN(s.elapsed_s, std::string(what) + ".elapsed_s"));
  return OkStatus();
}

// ---- statements shared by several writes ----

// Stores `e` unless its key exists (the stored row wins).
Status InsertEvaluationIfAbsent(Connection& c, const StoredEvaluation& e) {
  static const std::string sql = "INSERT OR IGNORE INTO evaluations(" + EvaluationColumns() + ") VALUES(" +
                                 Placeholders(ColumnCount<StoredEvaluation>()) + ")";
  Statement insert(c, sql);
  BindRow(insert, e, NowUnixMs());
  Status s = insert.Run();
  if (insert.error_kind() == sql::ErrorKind::kForeignKey) {
    return NotFoundError(absl::StrCat(c.operation(), ": model fingerprint '", e.fingerprint, "' of evaluation ", e.key,
                                      " is not stored (call PutModel first)"));
  }
  return s;
}

// Writes the progress columns (ColumnSpec::progress); NOT_FOUND when the
// study does not exist.
Status UpdateProgress(Connection& c, const StoredStudy& p) {
  Statement update(c, ProgressUpdateSql());
  BindProgress(update, p);
  HEVSIZE_RETURN_IF_ERROR(update.Run());
  if (update.changes() == 0) return NotFoundError(std::string(c.operation()) + ": study '" + p.id + "' not found");
  return OkStatus();
}

Status InsertEventIfAbsent(Connection& c, const std::string& study_id, std::int64_t sequence,
                           const std::string& payload) {
  Statement insert(c, "INSERT OR IGNORE INTO events(study_id, sequence, payload) VALUES(?1, ?2, ?3)");
  insert.BindText(1, study_id);
  insert.BindInt64(2, sequence);
  insert.BindBlob(3, payload);
  return insert.Run();
}

}  // namespace

// ---- writes ----

Status Store::PutModel(const std::string& fingerprint, const std::string& description) {
  if (fingerprint.empty()) return InvalidArgumentError("fingerprint is empty");
  return impl_->Write("Store::PutModel", [&](Connection& c) -> Status {
    Statement insert(c, "INSERT OR IGNORE INTO models(fingerprint, description, created_ms) VALUES(?1, ?2, ?3)");
    insert.BindText(1, fingerprint);
    insert.BindText(2, description);
    insert.BindInt64(3, NowUnixMs());
    return insert.Run();
  });
}

Status Store::InsertStudy(const StoredStudy& study) {
  HEVSIZE_RETURN_IF_ERROR(ValidateStudy(study, "study"));
  return impl_->Write("Store::InsertStudy", [&](Connection& c) -> Status {
    if (!study.request_id.empty()) {
      Statement taken(c, "SELECT id FROM studies WHERE owner = ?1 AND request_id = ?2");
      taken.BindText(1, study.owner);
      taken.BindText(2, study.request_id);
      if (taken.Step()) {
        return AlreadyExistsError("request_id '" + study.request_id + "' is taken by study '" + taken.ColumnText(0) +
                                  "'");
      }
      HEVSIZE_RETURN_IF_ERROR(taken.status());
    }
    {
      Statement exists(c, "SELECT 1 FROM studies WHERE id = ?1");
      exists.BindText(1, study.id);
      if (exists.Step()) return AlreadyExistsError("study '" + study.id + "' already exists");
      HEVSIZE_RETURN_IF_ERROR(exists.status());
    }
    static const std::string sql =
        "INSERT INTO studies(" + StudyColumns() + ") VALUES(" + Placeholders(ColumnCount<StoredStudy>()) + ")";
    Statement insert(c, sql);
    BindRow(insert, study, NowUnixMs());
    return insert.Run();
  });
}

Status Store::RecordStudyEvaluation(const StoredEvaluation& evaluation, int ordinal, bool cache_hit,
                                    const StoredStudy& progress, const StoredEvent& event) {
  HEVSIZE_RETURN_IF_ERROR(ValidateEvaluation(evaluation));
  HEVSIZE_RETURN_IF_ERROR(ValidateStudy(progress, "progress"));
  if (progress.last_sequence < 1) {
    return InvalidArgumentError(absl::StrCat("progress.last_sequence = ", progress.last_sequence,
                                             " must be >= 1 (it is the sequence of the event)"));
  }
  if (event.sequence != 0 && event.sequence != progress.last_sequence) {
    return InvalidArgumentError(absl::StrCat("event.sequence = ", event.sequence,
                                             " differs from progress.last_sequence = ", progress.last_sequence));
  }
  return impl_->Write("Store::RecordStudyEvaluation", [&](Connection& c) -> Status {
    HEVSIZE_RETURN_IF_ERROR(UpdateProgress(c, progress));  // NOT_FOUND first, before anything is written
    HEVSIZE_RETURN_IF_ERROR(InsertEvaluationIfAbsent(c, evaluation));
    {
      Statement link(c,
                     "INSERT OR IGNORE INTO study_evaluations(study_id, ordinal, key, cache_hit) "
                     "VALUES(?1, ?2, ?3, ?4)");
      link.BindText(1, progress.id);
      link.BindInt(2, ordinal);
      link.BindText(3, evaluation.key);
      link.BindBool(4, cache_hit);
      HEVSIZE_RETURN_IF_ERROR(link.Run());
    }
    return InsertEventIfAbsent(c, progress.id, progress.last_sequence, event.payload);
  });
}

Status Store::UpdateStudy(const StoredStudy& progress, const StoredEvent& event) {
  HEVSIZE_RETURN_IF_ERROR(ValidateStudy(progress, "progress"));
  return impl_->Write("Store::UpdateStudy", [&](Connection& c) -> Status {
    HEVSIZE_RETURN_IF_ERROR(UpdateProgress(c, progress));
    if (event.sequence <= 0) return OkStatus();
    return InsertEventIfAbsent(c, progress.id, event.sequence, event.payload);
  });
}

StatusOr<int> Store::RecordRunStart(const std::string& study_id, std::int64_t pid, const std::string& version) {
  int start = 0;
  HEVSIZE_RETURN_IF_ERROR(impl_->Write("Store::RecordRunStart", [&](Connection& c) -> Status {
    {
      Statement exists(c, "SELECT 1 FROM studies WHERE id = ?1");
      exists.BindText(1, study_id);
      const bool found = exists.Step();
      HEVSIZE_RETURN_IF_ERROR(exists.status());
      if (!found) return NotFoundError(std::string(c.operation()) + ": study '" + study_id + "' not found");
    }
    {
      Statement last(c, "SELECT coalesce(max(start), 0) FROM study_runs WHERE study_id = ?1");
      last.BindText(1, study_id);
      if (last.Step()) start = last.ColumnInt(0) + 1;
      HEVSIZE_RETURN_IF_ERROR(last.status());
    }
    Statement insert(c,
                     "INSERT INTO study_runs(study_id, start, started_ms, pid, version, ended_ms) "
                     "VALUES(?1, ?2, ?3, ?4, ?5, 0)");
    insert.BindText(1, study_id);
    insert.BindInt(2, start);
    insert.BindInt64(3, NowUnixMs());
    insert.BindInt64(4, pid);
    insert.BindText(5, version);
    return insert.Run();
  }));
  return start;
}

Status Store::RecordRunEnd(const std::string& study_id, int start) {
  return impl_->Write("Store::RecordRunEnd", [&](Connection& c) -> Status {
    Statement update(c, "UPDATE study_runs SET ended_ms = ?3 WHERE study_id = ?1 AND start = ?2");
    update.BindText(1, study_id);
    update.BindInt(2, start);
    update.BindInt64(3, NowUnixMs());
    HEVSIZE_RETURN_IF_ERROR(update.Run());
    if (update.changes() == 0) {
      return NotFoundError(absl::StrCat(c.operation(), ": study '", study_id, "' has no run start ", start));
    }
    return OkStatus();
  });
}

Status Store::PutEvaluation(const StoredEvaluation& evaluation) {
  HEVSIZE_RETURN_IF_ERROR(ValidateEvaluation(evaluation));
  return impl_->Write("Store::PutEvaluation",
                      [&](Connection& c) -> Status { return InsertEvaluationIfAbsent(c, evaluation); });
}

Status Store::PutCycle(const StoredCycle& cycle) {
  if (cycle.name.empty()) return InvalidArgumentError("cycle.name is empty");
  return impl_->Write("Store::PutCycle", [&](Connection& c) -> Status {
    {
      Statement existing(c, "SELECT content_hash FROM cycles WHERE name = ?1");
      existing.BindText(1, cycle.name);
      if (existing.Step()) {
        if (existing.ColumnText(0) == cycle.content_hash) return OkStatus();
        return AlreadyExistsError("cycle '" + cycle.name + "' exists with different contents");
      }
      HEVSIZE_RETURN_IF_ERROR(existing.status());
    }
    static const std::string sql =
        "INSERT INTO cycles(" + CycleColumns() + ") VALUES(" + Placeholders(ColumnCount<StoredCycle>()) + ")";
    Statement insert(c, sql);
    BindRow(insert, cycle, NowUnixMs());
    return insert.Run();
  });
}

std::string DiskFullSentence(const Status& status) {
  if (status.code() != StatusCode::kResourceExhausted) return "";
  const std::string& m = status.message();
  const std::size_t begin = m.find(sql::kDiskFullPrefix);
  if (begin == std::string::npos) return "";
  const std::size_t end = m.find(sql::kDiskFullSuffix, begin);
  if (end == std::string::npos) return "";
  return m.substr(begin, end + std::string_view(sql::kDiskFullSuffix).size() - begin);
}

}  // namespace hevsize::server
