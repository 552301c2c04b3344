// Copyright 2026 The hevsize Authors.
#include "server/store/store_rows.h"

#include <string>

#include "server/store/sql/statement.h"

namespace hevsize::server {
namespace {

using sql::Statement;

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
