// Copyright 2026 The hevsize Authors.
//
// The row codec of the store (internal to server/store/): one field table
// per row struct, VisitColumns(), lists the table's columns in their order
// with the member each one holds and how it is encoded, and everything the
// store does with a row's columns is generated from it: the column list of
// SELECT and INSERT, the binding of a row to ?1..?n, the reading of a result
// row and the progress UPDATE of a study. A column is added to its struct and
// to its struct's VisitColumns (and, with a migration step, to the table:
// store_schema.cc), nowhere else; tests/server/store/store_rows_test.cc holds
// each field table equal to the columns that the migrations create (name,
// order, declared type and NOT NULL) and to its struct's member count.
//
// Thread safety: pure functions (a Statement is used as its Connection is).
#ifndef HEVSIZE_SERVER_STORE_STORE_ROWS_H_
#define HEVSIZE_SERVER_STORE_STORE_ROWS_H_

#include <cstdint>
#include <string>
#include <string_view>
#include <type_traits>

#include "server/store/sql/statement.h"
#include "server/store/store.h"

namespace hevsize::server {

// How a column's value is written and read, beyond what its member's type
// says. By type (kValue): int, bool and the enums of store.h but
// StoredTermination are INTEGER (their numbers), std::int64_t INTEGER, double
// ANY (bit-exact; see store.cc), std::string TEXT, StoredTermination TEXT
// (TerminationText).
enum class ColumnCodec {
  kValue,
  kBytes,        // std::string as a BLOB of its bytes (NULs survive); NULL (a v1 row) reads as ""
  kLegacyJson,   // a schema-1 TEXT column: read into its legacy_*_json member, '' in every write
  kNullIfEmpty,  // std::string TEXT, '' written as NULL (request_id: UNIQUE admits many NULLs); NULL reads as ""
  kNowIfZero,    // std::int64_t milliseconds, 0 written as the time of the write
};

struct ColumnSpec {
  ColumnCodec codec = ColumnCodec::kValue;
  bool key = false;       // the primary key: the WHERE of the progress UPDATE
  bool progress = false;  // set by the progress UPDATE (RecordStudyEvaluation, UpdateStudy)
};

inline constexpr ColumnSpec kPlainColumn{};
inline constexpr ColumnSpec kKeyColumn{.key = true};
inline constexpr ColumnSpec kProgressColumn{.progress = true};
inline constexpr ColumnSpec kBytesColumn{.codec = ColumnCodec::kBytes};
inline constexpr ColumnSpec kLegacyJsonColumn{.codec = ColumnCodec::kLegacyJson};
inline constexpr ColumnSpec kCreatedColumn{.codec = ColumnCodec::kNowIfZero};

// VisitColumns(row, v) calls v(name, member, spec) for every column of the
// row's table, in the table's column order: name converts to
// std::string_view (the column), member is a reference to the field that
// holds it (const when `row` is), spec its ColumnSpec. Row is the struct,
// const or not.
template <class Row, class V>
  requires std::is_same_v<std::remove_const_t<Row>, StoredEvaluation>
void VisitColumns(Row& e, V&& v) {
  v("key", e.key, kKeyColumn);
  v("fingerprint", e.fingerprint, kPlainColumn);
  // The design variables in the engine's canonical order and names
  // (DesignVariableInfos(); store_rows_test.cc checks both).
  v("mot_tor", e.design.mot_tor, kPlainColumn);
  v("mot_spd", e.design.mot_spd, kPlainColumn);
  v("motorp", e.design.motorp, kPlainColumn);
  v("vdscale", e.design.vdscale, kPlainColumn);
  v("sscale", e.design.sscale, kPlainColumn);
  v("bat_num", e.design.bat_num, kPlainColumn);
  v("bat_ah", e.design.bat_ah, kPlainColumn);
  v("i0", e.design.i0, kPlainColumn);
  v("status", e.status, kPlainColumn);
  v("message", e.message, kPlainColumn);
  v("objective", e.objective, kPlainColumn);
  v("fuel_g", e.fuel_g, kPlainColumn);
  v("detail", e.legacy_detail_json, kLegacyJsonColumn);
  v("compute_s", e.compute_s, kPlainColumn);
  v("created_ms", e.created_ms, kCreatedColumn);
  v("detail_proto", e.detail, kBytesColumn);  // schema 2
}

template <class Row, class V>
  requires std::is_same_v<std::remove_const_t<Row>, StoredStudy>
void VisitColumns(Row& s, V&& v) {
  v("id", s.id, kKeyColumn);
  v("request_id", s.request_id, ColumnSpec{.codec = ColumnCodec::kNullIfEmpty});
  v("spec", s.legacy_spec_json, kLegacyJsonColumn);
  v("state", s.state, kProgressColumn);
  v("phase", s.phase, kProgressColumn);
  v("iteration", s.iteration, kProgressColumn);
  v("planned", s.planned, kProgressColumn);
  v("done", s.done, kProgressColumn);
  v("cache_hits", s.cache_hits, kProgressColumn);
  v("computed", s.computed, kProgressColumn);
  v("infeasible", s.infeasible, kProgressColumn);
  v("failed", s.failed, kProgressColumn);
  v("has_best", s.has_best, kProgressColumn);
  v("best_key", s.best_key, kProgressColumn);
  v("best_objective", s.best_objective, kProgressColumn);
  v("elapsed_s", s.elapsed_s, kProgressColumn);
  v("last_sequence", s.last_sequence, kProgressColumn);
  v("termination", s.termination, kProgressColumn);
  v("message", s.message, kProgressColumn);
  v("result", s.legacy_result_json, kLegacyJsonColumn);
  v("created_ms", s.created_ms, kCreatedColumn);
  v("finished_ms", s.finished_ms, kProgressColumn);
  v("spec_proto", s.spec, kBytesColumn);                                                    // schema 2
  v("result_proto", s.result, ColumnSpec{.codec = ColumnCodec::kBytes, .progress = true});  // schema 2
  v("owner", s.owner, kPlainColumn);                                                        // schema 3
}

template <class Row, class V>
  requires std::is_same_v<std::remove_const_t<Row>, StoredCycle>
void VisitColumns(Row& c, V&& v) {
  v("name", c.name, kKeyColumn);
  v("source", c.source, kPlainColumn);
  v("csv", c.csv, kPlainColumn);
  v("content_hash", c.content_hash, kPlainColumn);
  v("created_ms", c.created_ms, kCreatedColumn);
}

// ---- the codec, generated from the field tables ----
// Row is StoredEvaluation, StoredStudy or StoredCycle.

// "key, fingerprint, ..." : the columns in field-table order, each prefixed
// "<alias>." when `alias` is not empty (a join).
template <class Row>
std::string ColumnList(std::string_view alias = {}) {
  std::string out;
  const Row row{};
  VisitColumns(row, [&](std::string_view name, const auto&, ColumnSpec) {
    if (!out.empty()) out += ", ";
    if (!alias.empty()) out.append(alias).append(".");
    out.append(name);
  });
  return out;
}

template <class Row>
int ColumnCount() {
  int n = 0;
  const Row row{};
  VisitColumns(row, [&](std::string_view, const auto&, ColumnSpec) { ++n; });
  return n;
}

// "?1, ?2, ..., ?n".
std::string Placeholders(int n);

// Binds every column of `row` to ?1..?n in field-table order, for an INSERT
// of ColumnList<Row>() (`now_ms` for a created_ms of 0).
template <class Row>
void BindRow(sql::Statement& s, const Row& row, std::int64_t now_ms);

// The row whose columns ColumnList<Row>() are the result columns `first`,
// first + 1, ... of the current row of `s`.
template <class Row>
Row ReadRow(const sql::Statement& s, int first = 0);

// "UPDATE studies SET <progress column> = ?2, ... WHERE id = ?1": the
// progress columns in field-table order.
const std::string& ProgressUpdateSql();
// Binds the key and the progress columns of `progress` for ProgressUpdateSql().
void BindProgress(sql::Statement& s, const StoredStudy& progress);

// studies.termination: '' for kUnspecified, else StoredTerminationName.
std::string_view TerminationText(StoredTermination termination);
// The stored text as the enumerator: the names TerminationText writes and
// the engine's short names that schema-1 rows hold ("CONVERGED"); '' and
// any other text are kUnspecified.
StoredTermination TerminationFromText(std::string_view text);

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_STORE_STORE_ROWS_H_
