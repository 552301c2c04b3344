// Copyright 2026 The hevsize Authors.
//
// The SQL layer of the store, part 1: one SQLite connection with a cache of
// prepared statements. With server/store/sql/statement.h these are the only files
// that see SQLite; their headers include no sqlite3.h (the handles are
// forward-declared) and every SQLite result code becomes a Status here.
//
//   HEVSIZE_ASSIGN_OR_RETURN(std::unique_ptr<sql::Connection> c,
//                            sql::Connection::Open(path, {sql::OpenMode::kReadWriteCreate}));
//   sql::ScopedOperation op(*c, "Store::PutCycle");  // names errors of this scope
//   HEVSIZE_RETURN_IF_ERROR(c->Execute("BEGIN IMMEDIATE"));
//
// Errors. One meaning per code (status.h): damaged data is DATA_LOSS; a full
// disk (SQLITE_FULL) is RESOURCE_EXHAUSTED, its message starting
// "<operation>: the disk holding <db path> is full (SQLITE_FULL); ..."; an
// I/O error, lock contention or memory exhaustion is UNAVAILABLE (retry once
// the condition clears); a file that may not be written is
// FAILED_PRECONDITION; a UNIQUE or PRIMARY KEY violation is ALREADY_EXISTS; a
// foreign key violation is NOT_FOUND; anything else is a bug (INTERNAL).
// Messages read "<operation>: <sqlite message> [sqlite code N] in `<sql>`".
//
// Thread safety: none. A connection is used by one thread at a time (it is
// opened with SQLITE_OPEN_NOMUTEX); hand it between threads with external
// synchronization (the store's reader pool, its writer thread).
#ifndef HEVSIZE_SERVER_STORE_SQL_CONNECTION_H_
#define HEVSIZE_SERVER_STORE_SQL_CONNECTION_H_

#include <memory>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>

#include "engine/common/status.h"

struct sqlite3;
struct sqlite3_stmt;

namespace hevsize::server::sql {

enum class OpenMode {
  kReadWriteCreate,  // SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE
  kReadOnly,         // SQLITE_OPEN_READONLY
};

struct OpenOptions {
  OpenMode mode = OpenMode::kReadWriteCreate;
  // The filename is a file: URI (https://sqlite.org/uri.html), e.g. with
  // ?immutable=1.
  bool uri = false;
  int busy_timeout_ms = 5000;  // >= 0; how long a statement waits for a lock
};

// The words around the database path in a full disk's message (see the
// file comment).
inline constexpr char kDiskFullPrefix[] = "the disk holding ";
inline constexpr char kDiskFullSuffix[] = " is full (SQLITE_FULL)";

// The status code for an SQLite (extended) result code; see the file comment.
StatusCode StatusCodeForSqlite(int extended_result_code);

// SQLite's English text for a result code ("file is not a database").
std::string SqliteErrorText(int result_code);

class Connection {
 public:
  // Opens `filename` (a path, or a file: URI when options.uri) with extended
  // result codes on. The error names SQLite's message and code.
  static StatusOr<std::unique_ptr<Connection>> Open(const std::string& filename, const OpenOptions& options);
  // Finalizes every cached statement and closes the handle (a failure is
  // printed to stderr: there is nobody to return it to).
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  // False inside an explicit transaction. SQLite ends a transaction by itself
  // after some errors (SQLITE_FULL, SQLITE_IOERR, SQLITE_NOMEM): this tells.
  bool autocommit() const;

  // The name that error messages start with ("Store::PutCycle"); "Store"
  // until set. The pointer must outlive its use (a string literal).
  const char* operation() const { return operation_; }
  void set_operation(const char* operation) { operation_ = operation; }

  // Runs one statement (cached) without parameters, skipping any rows.
  Status Execute(std::string_view sql);
  // Runs a script of several statements (migrations), not cached.
  Status ExecuteScript(const std::string& sql);

  // The Status for extended result code `rc` of `sql` on this connection
  // (sql may be empty).
  Status Error(int rc, std::string_view sql) const;

 private:
  friend class Statement;
  struct CachedStatement {
    sqlite3_stmt* stmt = nullptr;
    bool in_use = false;
  };
  using Entry = std::pair<const std::string, CachedStatement>;

  explicit Connection(sqlite3* db) : db_(db) {}

  // Borrows the cached entry for `sql`, preparing it on first use. The entry
  // (and its key, which names the SQL in messages) lives as long as the
  // connection. Returns nullptr with *status and *error_code set when `sql`
  // cannot be prepared. Two live borrows of one SQL text are a bug (CHECK).
  Entry* Borrow(std::string_view sql, Status* status, int* error_code);

  sqlite3* const db_;
  const char* operation_ = "Store";
  std::unordered_map<std::string, CachedStatement> statements_;
};

// Names the operation in a connection's error messages for a scope, then
// restores the previous name.
class ScopedOperation {
 public:
  ScopedOperation(Connection& connection, const char* operation)
      : connection_(connection), previous_(connection.operation()) {
    connection_.set_operation(operation);
  }
  ~ScopedOperation() { connection_.set_operation(previous_); }
  ScopedOperation(const ScopedOperation&) = delete;
  ScopedOperation& operator=(const ScopedOperation&) = delete;

 private:
  Connection& connection_;
  const char* previous_;
};

}  // namespace hevsize::server::sql

#endif  // HEVSIZE_SERVER_STORE_SQL_CONNECTION_H_
