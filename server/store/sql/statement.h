// Copyright 2026 The hevsize Authors.
//
// The SQL layer of the store, part 2: a prepared statement borrowed from a
// Connection's cache for one use (the shape of Chromium's sql::Statement).
// Never throws: the first failure (prepare, bind or step) is kept in
// status() and later calls are no-ops, so a run of binds needs one check at
// the end (via Step/Run).
//
//   sql::Statement q(c, "SELECT csv FROM cycles WHERE name = ?1");
//   q.BindText(1, name);
//   while (q.Step()) rows.push_back(q.ColumnText(0));
//   HEVSIZE_RETURN_IF_ERROR(q.status());
//
// Parameters are numbered from 1 (?1, ?2, ...), columns from 0. Text and
// blobs are copied at bind time (SQLITE_TRANSIENT) with their explicit
// length, so NUL bytes survive; Column* copy out. The statement is reset and
// its bindings cleared when it goes out of scope.
//
// Thread safety: as its Connection (one thread at a time).
#ifndef HEVSIZE_SERVER_STORE_SQL_STATEMENT_H_
#define HEVSIZE_SERVER_STORE_SQL_STATEMENT_H_

#include <cstdint>
#include <string>
#include <string_view>

#include "engine/common/status.h"
#include "server/store/sql/connection.h"

namespace hevsize::server::sql {

// What a failure was, for the callers that react to one kind.
enum class ErrorKind {
  kNone,           // no failure
  kForeignKey,     // SQLITE_CONSTRAINT_FOREIGNKEY
  kConstraint,     // any other constraint (UNIQUE, PRIMARY KEY, NOT NULL, ...)
  kNotADatabase,   // SQLITE_NOTADB: the file is not SQLite
  kCorrupt,        // SQLITE_CORRUPT: the file is damaged
  kOther,
};

class Statement {
 public:
  Statement(Connection& connection, std::string_view sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  void BindInt64(int index, std::int64_t value);
  void BindInt(int index, int value) { BindInt64(index, value); }
  void BindBool(int index, bool value) { BindInt64(index, value ? 1 : 0); }
  // SQLite stores NaN as NULL: callers reject NaN first.
  void BindDouble(int index, double value);
  // An empty string binds '' (not NULL).
  void BindText(int index, std::string_view value);
  // An empty value binds a zero-length blob (not NULL).
  void BindBlob(int index, std::string_view value);
  void BindNull(int index);

  // True when a row is available; false when done or failed (see status()).
  bool Step();
  // Steps to the end, skipping rows; returns status().
  Status Run();

  std::int64_t ColumnInt64(int column) const;
  int ColumnInt(int column) const;
  bool ColumnBool(int column) const { return ColumnInt64(column) != 0; }
  double ColumnDouble(int column) const;
  bool ColumnIsNull(int column) const;
  // NULL reads as "".
  std::string ColumnText(int column) const;
  std::string ColumnBlob(int column) const;

  bool ok() const { return status_.ok(); }
  const Status& status() const { return status_; }
  // The extended result code of the failure, 0 (SQLITE_OK) when none.
  int error_code() const { return error_code_; }
  ErrorKind error_kind() const;
  // Rows changed by the last INSERT/UPDATE/DELETE run on this connection.
  int changes() const;

 private:
  bool usable() const { return stmt_ != nullptr && status_.ok() && !done_; }
  void Check(int rc);
  void Fail(int rc);

  Connection& connection_;
  Connection::Entry* entry_ = nullptr;  // the SQL and its statement
  sqlite3_stmt* stmt_ = nullptr;
  Status status_;
  int error_code_ = 0;
  bool done_ = false;
};

}  // namespace hevsize::server::sql

#endif  // HEVSIZE_SERVER_STORE_SQL_STATEMENT_H_
