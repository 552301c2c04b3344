// Copyright 2026 The hevsize Authors.
#include "server/store/store_rows.h"

#include <cstddef>
#include <iterator>
#include <optional>
#include <string>

#include "server/store/sql/statement.h"

namespace hevsize::server {
namespace {

using sql::Statement;

// ---- the names of the enums (index = number: every enum is 0..n-1) ----

constexpr std::string_view kStudyStateNames[] = {
    "STUDY_STATE_UNSPECIFIED", "STUDY_STATE_QUEUED", "STUDY_STATE_RUNNING",
    "STUDY_STATE_SUCCEEDED",   "STUDY_STATE_FAILED", "STUDY_STATE_CANCELLED",
};
static_assert(std::size(kStudyStateNames) == static_cast<std::size_t>(StoredStudyState::kCancelled) + 1);

constexpr std::string_view kStudyPhaseNames[] = {
    "STUDY_PHASE_UNSPECIFIED", "STUDY_PHASE_BASELINE",    "STUDY_PHASE_DOE",
    "STUDY_PHASE_OPTIMIZER",   "STUDY_PHASE_FINAL_CHECK",
};
static_assert(std::size(kStudyPhaseNames) == static_cast<std::size_t>(StoredStudyPhase::kFinalCheck) + 1);

constexpr std::string_view kTerminationNames[] = {
    "STUDY_TERMINATION_UNSPECIFIED",      "STUDY_TERMINATION_CONVERGED",
    "STUDY_TERMINATION_STALLED",          "STUDY_TERMINATION_ITERATION_LIMIT",
    "STUDY_TERMINATION_EVALUATION_LIMIT", "STUDY_TERMINATION_DOE_ONLY",
    "STUDY_TERMINATION_NO_FEASIBLE_POINT", "STUDY_TERMINATION_CANCELLED",
    "STUDY_TERMINATION_OPTIMIZER_FAILED", "STUDY_TERMINATION_NO_IMPROVEMENT",
};
static_assert(std::size(kTerminationNames) == static_cast<std::size_t>(StoredTermination::kNoImprovement) + 1);

constexpr std::string_view kEvaluationStatusNames[] = {
    "EVALUATION_STATUS_UNSPECIFIED",   "EVALUATION_STATUS_OPTIMAL",
    "EVALUATION_STATUS_PERFORMANCE_INFEASIBLE", "EVALUATION_STATUS_DP_INFEASIBLE",
    "EVALUATION_STATUS_FAILED",
};
static_assert(std::size(kEvaluationStatusNames) == static_cast<std::size_t>(StoredEvaluationStatus::kFailed) + 1);

template <class E, std::size_t N>
std::string_view NameOf(E value, const std::string_view (&names)[N]) {
  const int i = static_cast<int>(value);
  return i >= 0 && static_cast<std::size_t>(i) < N ? names[i] : std::string_view();
}

template <class E, std::size_t N>
std::optional<E> Parse(std::string_view name, const std::string_view (&names)[N]) {
  for (std::size_t i = 0; i < N; ++i) {
    if (names[i] == name) return static_cast<E>(i);
  }
  return std::nullopt;
}

// ---- one column's value, by member type and codec ----

template <class T>
void BindValue(Statement& s, int index, const T& value, ColumnCodec codec, std::int64_t now_ms) {
  if constexpr (std::is_same_v<T, std::string>) {
    switch (codec) {
      case ColumnCodec::kBytes: s.BindBlob(index, value); break;
      case ColumnCodec::kLegacyJson: s.BindText(index, ""); break;
      case ColumnCodec::kNullIfEmpty:
        if (value.empty()) {
          s.BindNull(index);
        } else {
          s.BindText(index, value);
        }
        break;
      default: s.BindText(index, value); break;
    }
  } else if constexpr (std::is_same_v<T, StoredTermination>) {
    s.BindText(index, TerminationText(value));
  } else if constexpr (std::is_enum_v<T>) {
    s.BindInt(index, static_cast<int>(value));
  } else if constexpr (std::is_same_v<T, bool>) {
    s.BindBool(index, value);
  } else if constexpr (std::is_same_v<T, int>) {
    s.BindInt(index, value);
  } else if constexpr (std::is_same_v<T, std::int64_t>) {
    s.BindInt64(index, codec == ColumnCodec::kNowIfZero && value == 0 ? now_ms : value);
  } else {
    static_assert(std::is_same_v<T, double>, "a member type without a column codec");
    s.BindDouble(index, value);
  }
}

template <class T>
void ReadValue(const Statement& s, int column, ColumnCodec codec, T& out) {
  if constexpr (std::is_same_v<T, std::string>) {
    out = codec == ColumnCodec::kBytes ? s.ColumnBlob(column) : s.ColumnText(column);  // NULL reads as ""
  } else if constexpr (std::is_same_v<T, StoredTermination>) {
    out = TerminationFromText(s.ColumnText(column));
  } else if constexpr (std::is_enum_v<T>) {
    out = static_cast<T>(s.ColumnInt(column));
  } else if constexpr (std::is_same_v<T, bool>) {
    out = s.ColumnBool(column);
  } else if constexpr (std::is_same_v<T, int>) {
    out = s.ColumnInt(column);
  } else if constexpr (std::is_same_v<T, std::int64_t>) {
    out = s.ColumnInt64(column);
  } else {
    static_assert(std::is_same_v<T, double>, "a member type without a column codec");
    out = s.ColumnDouble(column);
  }
}

}  // namespace

std::string_view StoredStudyStateName(StoredStudyState state) { return NameOf(state, kStudyStateNames); }
std::string_view StoredStudyPhaseName(StoredStudyPhase phase) { return NameOf(phase, kStudyPhaseNames); }
std::string_view StoredTerminationName(StoredTermination termination) {
  return NameOf(termination, kTerminationNames);
}
std::string_view StoredEvaluationStatusName(StoredEvaluationStatus status) {
  return NameOf(status, kEvaluationStatusNames);
}
std::optional<StoredStudyState> ParseStoredStudyState(std::string_view name) {
  return Parse<StoredStudyState>(name, kStudyStateNames);
}
std::optional<StoredStudyPhase> ParseStoredStudyPhase(std::string_view name) {
  return Parse<StoredStudyPhase>(name, kStudyPhaseNames);
}
std::optional<StoredTermination> ParseStoredTermination(std::string_view name) {
  return Parse<StoredTermination>(name, kTerminationNames);
}
std::optional<StoredEvaluationStatus> ParseStoredEvaluationStatus(std::string_view name) {
  return Parse<StoredEvaluationStatus>(name, kEvaluationStatusNames);
}

std::string_view TerminationText(StoredTermination termination) {
  return termination == StoredTermination::kUnspecified ? std::string_view() : StoredTerminationName(termination);
}

StoredTermination TerminationFromText(std::string_view text) {
  if (text.empty()) return StoredTermination::kUnspecified;
  if (const auto t = ParseStoredTermination(text)) return *t;
  constexpr std::string_view kPrefix = "STUDY_TERMINATION_";
  if (const auto t = ParseStoredTermination(std::string(kPrefix) + std::string(text))) return *t;  // v1 rows
  return StoredTermination::kUnspecified;
}

std::string Placeholders(int n) {
  std::string out;
  for (int i = 1; i <= n; ++i) {
    if (i > 1) out += ", ";
    out += '?';
    out += std::to_string(i);
  }
  return out;
}

template <class Row>
void BindRow(Statement& s, const Row& row, std::int64_t now_ms) {
  int index = 1;
  VisitColumns(row, [&](std::string_view, const auto& member, ColumnSpec spec) {
    BindValue(s, index++, member, spec.codec, now_ms);
  });
}

template <class Row>
Row ReadRow(const Statement& s, int first) {
  Row row;
  int column = first;
  VisitColumns(row, [&](std::string_view, auto& member, ColumnSpec spec) {
    ReadValue(s, column++, spec.codec, member);
  });
  return row;
}

template void BindRow<StoredEvaluation>(Statement&, const StoredEvaluation&, std::int64_t);
template void BindRow<StoredStudy>(Statement&, const StoredStudy&, std::int64_t);
template void BindRow<StoredCycle>(Statement&, const StoredCycle&, std::int64_t);
template StoredEvaluation ReadRow<StoredEvaluation>(const Statement&, int);
template StoredStudy ReadRow<StoredStudy>(const Statement&, int);
template StoredCycle ReadRow<StoredCycle>(const Statement&, int);

const std::string& ProgressUpdateSql() {
  static const std::string sql = [] {
    std::string set, key;
    int index = 2;
    const StoredStudy row{};
    VisitColumns(row, [&](std::string_view name, const auto&, ColumnSpec spec) {
      if (spec.key) key = std::string(name);
      if (!spec.progress) return;
      if (!set.empty()) set += ", ";
      set += std::string(name) + " = ?" + std::to_string(index++);
    });
    return "UPDATE studies SET " + set + " WHERE " + key + " = ?1";
  }();
  return sql;
}

void BindProgress(Statement& s, const StoredStudy& progress) {
  int index = 2;
  VisitColumns(progress, [&](std::string_view, const auto& member, ColumnSpec spec) {
    // A progress column is never created_ms (now_ms is not used).
    if (spec.key) BindValue(s, 1, member, spec.codec, 0);
    if (spec.progress) BindValue(s, index++, member, spec.codec, 0);
  });
}

}  // namespace hevsize::server
