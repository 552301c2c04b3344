// Copyright 2026 The hevsize Authors.
//
// The SQLite store (contract in store.h). The only file that includes
// sqlite3.h; every SQLite result code becomes a Status here.
//
// Layout of this file:
//   1. Errors: SQLite result codes -> StatusCode, messages naming the operation.
//   2. Connection and Statement: a connection with a cache of prepared
//      statements, and a non-throwing RAII statement with typed binds (the
//      shape of Chromium's sql::Statement).
//   3. The schema and its forward-only migrations.
//   4. Row codecs and page tokens.
//   5. Store::Impl: the writer thread with its queue, the reader pool, Open.
//   6. The public methods.
//
// Doubles. The columns holding doubles are declared ANY in STRICT tables. A
// REAL column would not do: SQLite stores an integral REAL value as an integer
// (datatype3.html, "REAL values stored as integers"), so -0.0 would come back
// as +0.0. An ANY column keeps the 8-byte IEEE value as given, so every double
// round-trips bit-exactly, including -0.0, subnormals and +-Inf. SQLite cannot
// store NaN (sqlite3_bind_double turns it into NULL), so a NaN is rejected up
// front with INVALID_ARGUMENT naming the field.
//
// created_ms. A created_ms of 0 in a write means "now": it is stored as the
// current wall-clock time in milliseconds (the cycle registry passes 0).
//
// Writes. A write validates its arguments in the caller's thread, queues a
// closure and blocks on a future. The writer thread takes up to max_batch
// queued closures and runs them in one BEGIN IMMEDIATE ... COMMIT, each in
// its own SAVEPOINT, so one write failing (ALREADY_EXISTS, NOT_FOUND) undoes
// only itself; one fsync'd commit then serves the whole batch. Foreign keys
// are enforced: an evaluation needs its model row (PutModel) first.
//
// Reads. Each read borrows one of `read_connections` read-only connections
// (waiting when all are busy) and wraps multi-statement reads in BEGIN ...
// COMMIT for one snapshot. Page sizes: 0 means 50 (ListStudies) or 100
// (ListEvaluations), else [1, 1000]; ListEvents takes limit in [1, 10000].
#include "server/store.h"

#include <sqlite3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <filesystem>
#include <functional>
#include <future>
#include <limits>
#include <mutex>
#include <string_view>
#include <thread>
#include <unordered_map>
#include <utility>

#include "engine/common/check.h"
#include "engine/common/log.h"

namespace hevsize::server {
namespace {

// ---------------------------------------------------------------------------
// 1. Errors
// ---------------------------------------------------------------------------

Status AlreadyExistsError(std::string m) { return Status(StatusCode::kAlreadyExists, std::move(m)); }
Status UnavailableError(std::string m) { return Status(StatusCode::kUnavailable, std::move(m)); }

// One meaning per code (status.h): damaged data is DATA_LOSS; a full disk, an
// I/O error, lock contention or memory exhaustion is UNAVAILABLE (retry once
// the condition clears); a file we may not write is FAILED_PRECONDITION;
// anything else is a bug in this file (INTERNAL).
StatusCode CodeForSqlite(int rc) {
  switch (rc) {
    case SQLITE_IOERR_CORRUPTFS: return StatusCode::kDataLoss;
    case SQLITE_CONSTRAINT_UNIQUE:
    case SQLITE_CONSTRAINT_PRIMARYKEY: return StatusCode::kAlreadyExists;
    case SQLITE_CONSTRAINT_FOREIGNKEY: return StatusCode::kNotFound;
    default: break;
  }
  switch (rc & 0xff) {
    case SQLITE_CORRUPT:
    case SQLITE_NOTADB: return StatusCode::kDataLoss;
    case SQLITE_FULL:
    case SQLITE_IOERR:
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
    case SQLITE_NOMEM:
    case SQLITE_PROTOCOL: return StatusCode::kUnavailable;
    case SQLITE_INTERRUPT: return StatusCode::kCancelled;
    case SQLITE_READONLY:
    case SQLITE_CANTOPEN:
    case SQLITE_PERM:
    case SQLITE_AUTH: return StatusCode::kFailedPrecondition;
    case SQLITE_TOOBIG: return StatusCode::kInvalidArgument;
    default: return StatusCode::kInternal;
  }
}

std::string Abbreviate(std::string_view sql, std::size_t max_chars = 72) {
  std::string out;
  bool space = false;
  for (char ch : sql) {  // collapse whitespace so that messages stay on one line
    if (ch == ' ' || ch == '\n' || ch == '\t') {
      space = !out.empty();
      continue;
    }
    if (space) out += ' ';
    space = false;
    out += ch;
    if (out.size() >= max_chars) return out + "...";
  }
  return out;
}

// Prefixes a Status's message with "<path>: " (every error of Open names the file).
Status AtPath(const std::string& path, const Status& s) {
  if (s.ok()) return s;
  return Status(s.code(), path + ": " + s.message());
}

std::int64_t NowMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// ---------------------------------------------------------------------------
// 2. Connection and Statement
// ---------------------------------------------------------------------------

// One sqlite3 handle and its prepared statements. Not thread-safe: a connection
// is used by one thread at a time (the writer thread, or the reader that took
// it from the pool), so it is opened with SQLITE_OPEN_NOMUTEX.
class Connection {
 public:
  // `filename` is a path, or a file: URI when `flags` has SQLITE_OPEN_URI.
  static StatusOr<std::unique_ptr<Connection>> Open(const std::string& filename, int flags, int busy_timeout_ms) {
    sqlite3* db = nullptr;
    const int rc = sqlite3_open_v2(filename.c_str(), &db, flags | SQLITE_OPEN_NOMUTEX, nullptr);
    if (rc != SQLITE_OK) {
      const std::string message = db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
      const int code = db != nullptr ? sqlite3_extended_errcode(db) : rc;
      sqlite3_close_v2(db);  // a handle is returned even on failure (or nullptr: a no-op)
      return Status(CodeForSqlite(code), "cannot open: " + message + " [sqlite code " + std::to_string(code) + "]");
    }
    sqlite3_extended_result_codes(db, 1);
    sqlite3_busy_timeout(db, busy_timeout_ms);
    return std::unique_ptr<Connection>(new Connection(db));
  }

  ~Connection() {
    for (auto& [sql, cached] : statements_) sqlite3_finalize(cached.stmt);
    const int rc = sqlite3_close_v2(db_);
    if (rc != SQLITE_OK) log::Logger("store").Warning("closing a connection failed", {{"error", sqlite3_errstr(rc)}});
  }
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  sqlite3* db() const { return db_; }
  // False inside an explicit transaction. SQLite ends a transaction by itself
  // after some errors (SQLITE_FULL, SQLITE_IOERR, SQLITE_NOMEM): this tells.
  bool autocommit() const { return sqlite3_get_autocommit(db_) != 0; }

  // The name that error messages start with ("Store::PutCycle").
  const char* operation() const { return operation_; }
  void set_operation(const char* operation) { operation_ = operation; }

  // The Status for result code `rc` of `sql` on this connection.
  Status Error(int rc, std::string_view sql) const {
    const char* specific = sqlite3_errmsg(db_);
    const char* generic = sqlite3_errstr(rc);
    std::string message = std::string(operation_) + ": " + specific;
    if (std::strcmp(specific, generic) != 0) message += std::string(" (") + generic + ")";
    message += " [sqlite code " + std::to_string(rc) + "]";
    if (!sql.empty()) message += " in `" + Abbreviate(sql) + "`";
    return Status(CodeForSqlite(rc), std::move(message));
  }

  // Runs one statement without parameters, skipping any rows it returns.
  Status Execute(std::string_view sql);

  // Runs a script of several statements (migrations), not cached.
  Status ExecuteScript(const char* sql) {
    char* error = nullptr;
    const int rc = sqlite3_exec(db_, sql, nullptr, nullptr, &error);
    if (rc == SQLITE_OK) return OkStatus();
    Status s = Error(sqlite3_extended_errcode(db_), "");
    sqlite3_free(error);
    return s;
  }

 private:
  friend class Statement;
  struct CachedStatement {
    sqlite3_stmt* stmt = nullptr;
    bool in_use = false;
  };

  explicit Connection(sqlite3* db) : db_(db) {}

  // Borrows the cached entry for `sql`, preparing it on first use. The entry
  // (and its key, which names the SQL in messages) lives as long as the
  // connection. Returns nullptr with *status and *error_code set when `sql`
  // cannot be prepared.
  std::pair<const std::string, CachedStatement>* Borrow(std::string_view sql, Status* status, int* error_code) {
    auto it = statements_.find(std::string(sql));
    if (it == statements_.end()) {
      sqlite3_stmt* stmt = nullptr;
      const char* tail = nullptr;
      const int rc = sqlite3_prepare_v3(db_, sql.data(), static_cast<int>(sql.size()), SQLITE_PREPARE_PERSISTENT,
                                        &stmt, &tail);
      if (rc != SQLITE_OK) {
        *error_code = sqlite3_extended_errcode(db_);
        *status = Error(*error_code, sql);
        return nullptr;
      }
      HEVSIZE_CHECK(stmt != nullptr) << "empty SQL statement: " << sql;
      HEVSIZE_CHECK(std::string_view(tail).find_first_not_of(" \n\t;") == std::string_view::npos)
          << "one Statement runs one SQL statement: " << sql;
      it = statements_.emplace(std::string(sql), CachedStatement{stmt, false}).first;
    }
    // Two live Statements sharing one sqlite3_stmt would corrupt each other.
    HEVSIZE_CHECK(!it->second.in_use) << "statement already in use: " << sql;
    it->second.in_use = true;
    return &*it;
  }

  sqlite3* const db_;
  const char* operation_ = "Store";
  std::unordered_map<std::string, CachedStatement> statements_;
};

// A prepared statement borrowed from a connection's cache for one use: bind,
// step, read columns; reset when it goes out of scope. Never throws: the first
// failure (prepare, bind or step) is kept in status() and later calls are
// no-ops, so a sequence of binds needs one check at the end (via Step/Run).
class Statement {
 public:
  Statement(Connection& connection, std::string_view sql) : connection_(connection) {
    entry_ = connection_.Borrow(sql, &status_, &error_code_);
    if (entry_ != nullptr) stmt_ = entry_->second.stmt;
  }
  ~Statement() {
    if (entry_ == nullptr) return;
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
    entry_->second.in_use = false;
  }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  // Parameters are numbered from 1 (?1, ?2, ...).
  void BindInt64(int index, std::int64_t value) {
    if (usable()) Check(sqlite3_bind_int64(stmt_, index, value));
  }
  void BindInt(int index, int value) { BindInt64(index, value); }
  void BindBool(int index, bool value) { BindInt64(index, value ? 1 : 0); }
  // NaN never gets here (the writes reject it): SQLite would store NULL.
  void BindDouble(int index, double value) {
    if (usable()) Check(sqlite3_bind_double(stmt_, index, value));
  }
  void BindText(int index, std::string_view value) {
    if (!usable()) return;
    // A null pointer would bind NULL; an empty string must stay ''.
    Check(sqlite3_bind_text64(stmt_, index, value.empty() ? "" : value.data(), value.size(), SQLITE_TRANSIENT,
                              SQLITE_UTF8));
  }
  void BindBlob(int index, std::string_view value) {
    if (!usable()) return;
    Check(value.empty() ? sqlite3_bind_zeroblob(stmt_, index, 0)
                        : sqlite3_bind_blob64(stmt_, index, value.data(), value.size(), SQLITE_TRANSIENT));
  }
  void BindNull(int index) {
    if (usable()) Check(sqlite3_bind_null(stmt_, index));
  }

  // True when a row is available; false when done or failed (see status()).
  bool Step() {
    if (!usable()) return false;
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    done_ = true;
    if (rc != SQLITE_DONE) Fail(rc);
    return false;
  }
  // Steps to the end, skipping rows.
  Status Run() {
    while (Step()) {
    }
    return status_;
  }

  std::int64_t ColumnInt64(int column) const { return sqlite3_column_int64(stmt_, column); }
  int ColumnInt(int column) const { return sqlite3_column_int(stmt_, column); }
  bool ColumnBool(int column) const { return sqlite3_column_int64(stmt_, column) != 0; }
  double ColumnDouble(int column) const { return sqlite3_column_double(stmt_, column); }
  bool ColumnIsNull(int column) const { return sqlite3_column_type(stmt_, column) == SQLITE_NULL; }
  std::string ColumnText(int column) const {
    const unsigned char* text = sqlite3_column_text(stmt_, column);  // before _bytes, as documented
    const int size = sqlite3_column_bytes(stmt_, column);
    return text == nullptr ? std::string() : std::string(reinterpret_cast<const char*>(text), size);
  }
  std::string ColumnBlob(int column) const {
    const void* data = sqlite3_column_blob(stmt_, column);
    const int size = sqlite3_column_bytes(stmt_, column);
    return data == nullptr ? std::string() : std::string(static_cast<const char*>(data), size);
  }

  bool ok() const { return status_.ok(); }
  const Status& status() const { return status_; }
  // The extended result code of the failure, SQLITE_OK when none.
  int error_code() const { return error_code_; }
  // Rows changed by the last INSERT/UPDATE/DELETE run on this connection.
  int changes() const { return sqlite3_changes(connection_.db()); }

 private:
  bool usable() const { return stmt_ != nullptr && status_.ok() && !done_; }
  void Check(int rc) {
    if (rc != SQLITE_OK) Fail(rc);
  }
  void Fail(int rc) {
    if (!status_.ok()) return;
    error_code_ = sqlite3_extended_errcode(connection_.db());
    if ((error_code_ & 0xff) != (rc & 0xff)) error_code_ = rc;
    status_ = connection_.Error(error_code_, entry_->first);
  }

  Connection& connection_;
  std::pair<const std::string, Connection::CachedStatement>* entry_ = nullptr;  // the SQL and its statement
  sqlite3_stmt* stmt_ = nullptr;
  Status status_;
  int error_code_ = SQLITE_OK;
  bool done_ = false;
};

Status Connection::Execute(std::string_view sql) {
  Statement statement(*this, sql);
  return statement.Run();
}

// Names the operation in this connection's error messages for a scope.
class ScopedOperation {
 public:
  ScopedOperation(Connection& connection, const char* operation)
      : connection_(connection), previous_(connection.operation()) {
    connection_.set_operation(operation);
  }
  ~ScopedOperation() { connection_.set_operation(previous_); }

 private:
  Connection& connection_;
  const char* previous_;
};

// ---------------------------------------------------------------------------
// 3. Schema and migrations
// ---------------------------------------------------------------------------

// kMigrations[v] takes a database from user_version v to v + 1. Forward only:
// a released step is never edited; a schema change appends a step and bumps
// kStoreSchemaVersion.
//
// Indexes: every list is a keyset scan of one index (evaluations by objective
// or by creation; studies by creation, optionally within a state); a study's
// evaluations and events are prefixes of their primary keys. There is no
// index on study_evaluations(key): evaluation rows are never deleted, so the
// foreign key never has to find the links of an evaluation.
constexpr const char kSchemaV1[] = R"sql(
CREATE TABLE models(
  fingerprint TEXT PRIMARY KEY NOT NULL,
  description TEXT NOT NULL,
  created_ms INTEGER NOT NULL
) STRICT;

CREATE TABLE evaluations(
  key TEXT PRIMARY KEY NOT NULL,
  fingerprint TEXT NOT NULL REFERENCES models(fingerprint),
  mot_tor ANY NOT NULL,
  mot_spd ANY NOT NULL,
  motorp ANY NOT NULL,
  vdscale ANY NOT NULL,
  sscale ANY NOT NULL,
  bat_num ANY NOT NULL,
  bat_ah ANY NOT NULL,
  i0 ANY NOT NULL,
  status INTEGER NOT NULL,
  message TEXT NOT NULL,
  objective ANY NOT NULL,
  fuel_g ANY NOT NULL,
  detail TEXT NOT NULL,
  compute_s ANY NOT NULL,
  created_ms INTEGER NOT NULL
) STRICT;
CREATE INDEX evaluations_by_objective ON evaluations(objective, key);
CREATE INDEX evaluations_by_created ON evaluations(created_ms, key);

CREATE TABLE studies(
  id TEXT PRIMARY KEY NOT NULL,
  request_id TEXT UNIQUE,
  spec TEXT NOT NULL,
  state INTEGER NOT NULL,
  phase INTEGER NOT NULL,
  iteration INTEGER NOT NULL,
  planned INTEGER NOT NULL,
  done INTEGER NOT NULL,
  cache_hits INTEGER NOT NULL,
  computed INTEGER NOT NULL,
  infeasible INTEGER NOT NULL,
  failed INTEGER NOT NULL,
  has_best INTEGER NOT NULL,
  best_key TEXT NOT NULL,
  best_objective ANY NOT NULL,
  elapsed_s ANY NOT NULL,
  last_sequence INTEGER NOT NULL,
  termination TEXT NOT NULL,
  message TEXT NOT NULL,
  result TEXT NOT NULL,
  created_ms INTEGER NOT NULL,
  finished_ms INTEGER NOT NULL
) STRICT;
CREATE INDEX studies_by_created ON studies(created_ms, id);
CREATE INDEX studies_by_state ON studies(state, created_ms, id);

CREATE TABLE study_evaluations(
  study_id TEXT NOT NULL REFERENCES studies(id) ON DELETE CASCADE,
  ordinal INTEGER NOT NULL,
  key TEXT NOT NULL REFERENCES evaluations(key),
  cache_hit INTEGER NOT NULL,
  PRIMARY KEY(study_id, ordinal)
) STRICT, WITHOUT ROWID;

CREATE TABLE events(
  study_id TEXT NOT NULL REFERENCES studies(id) ON DELETE CASCADE,
  sequence INTEGER NOT NULL,
  payload BLOB NOT NULL,
  PRIMARY KEY(study_id, sequence)
) STRICT, WITHOUT ROWID;

CREATE TABLE cycles(
  name TEXT PRIMARY KEY NOT NULL,
  source TEXT NOT NULL,
  csv TEXT NOT NULL,
  content_hash TEXT NOT NULL,
  created_ms INTEGER NOT NULL
) STRICT;
)sql";

constexpr const char* kMigrations[] = {kSchemaV1};
static_assert(std::size(kMigrations) == kStoreSchemaVersion, "one migration step per schema version");

// ---------------------------------------------------------------------------
// 4. Row codecs and page tokens
// ---------------------------------------------------------------------------

constexpr const char* kEvaluationColumnNames[] = {
    "key",    "fingerprint", "mot_tor",   "mot_spd", "motorp",    "vdscale",   "sscale",  "bat_num", "bat_ah",
    "i0",     "status",      "message",   "objective", "fuel_g",  "detail",    "compute_s", "created_ms"};
constexpr int kEvaluationColumnCount = static_cast<int>(std::size(kEvaluationColumnNames));

constexpr const char* kStudyColumnNames[] = {
    "id",        "request_id", "spec",     "state",          "phase",     "iteration",     "planned",
    "done",      "cache_hits", "computed", "infeasible",     "failed",    "has_best",      "best_key",
    "best_objective", "elapsed_s", "last_sequence", "termination", "message", "result", "created_ms",
    "finished_ms"};
constexpr int kStudyColumnCount = static_cast<int>(std::size(kStudyColumnNames));

// "a.x, a.y, ..." for a table alias ("" for none).
template <std::size_t N>
std::string ColumnList(const char* const (&names)[N], std::string_view alias) {
  std::string out;
  for (std::size_t i = 0; i < N; ++i) {
    if (i > 0) out += ", ";
    if (!alias.empty()) out.append(alias).append(".");
    out += names[i];
  }
  return out;
}

// "?1, ?2, ..., ?n".
std::string Placeholders(int n) {
  std::string out;
  for (int i = 1; i <= n; ++i) out += (i > 1 ? ", ?" : "?") + std::to_string(i);
  return out;
}

const std::string& EvaluationColumns() {
  static const std::string columns = ColumnList(kEvaluationColumnNames, "");
  return columns;
}
const std::string& StudyColumns() {
  static const std::string columns = ColumnList(kStudyColumnNames, "");
  return columns;
}

// Binds an evaluation to ?1..?17 in kEvaluationColumnNames order.
void BindEvaluation(Statement& s, const StoredEvaluation& e) {
  s.BindText(1, e.key);
  s.BindText(2, e.fingerprint);
  s.BindDouble(3, e.design.mot_tor);
  s.BindDouble(4, e.design.mot_spd);
  s.BindDouble(5, e.design.motorp);
  s.BindDouble(6, e.design.vdscale);
  s.BindDouble(7, e.design.sscale);
  s.BindDouble(8, e.design.bat_num);
  s.BindDouble(9, e.design.bat_ah);
  s.BindDouble(10, e.design.i0);
  s.BindInt(11, e.status);
  s.BindText(12, e.message);
  s.BindDouble(13, e.objective);
  s.BindDouble(14, e.fuel_g);
  s.BindText(15, e.detail);
  s.BindDouble(16, e.compute_s);
  s.BindInt64(17, e.created_ms != 0 ? e.created_ms : NowMs());
}

// Reads the columns kEvaluationColumnNames starting at `first`.
StoredEvaluation ReadEvaluation(const Statement& s, int first = 0) {
  StoredEvaluation e;
  e.key = s.ColumnText(first + 0);
  e.fingerprint = s.ColumnText(first + 1);
  e.design.mot_tor = s.ColumnDouble(first + 2);
  e.design.mot_spd = s.ColumnDouble(first + 3);
  e.design.motorp = s.ColumnDouble(first + 4);
  e.design.vdscale = s.ColumnDouble(first + 5);
  e.design.sscale = s.ColumnDouble(first + 6);
  e.design.bat_num = s.ColumnDouble(first + 7);
  e.design.bat_ah = s.ColumnDouble(first + 8);
  e.design.i0 = s.ColumnDouble(first + 9);
  e.status = s.ColumnInt(first + 10);
  e.message = s.ColumnText(first + 11);
  e.objective = s.ColumnDouble(first + 12);
  e.fuel_g = s.ColumnDouble(first + 13);
  e.detail = s.ColumnText(first + 14);
  e.compute_s = s.ColumnDouble(first + 15);
  e.created_ms = s.ColumnInt64(first + 16);
  return e;
}

// Binds a study to ?1..?22 in kStudyColumnNames order. An empty request_id
// is stored as NULL, so that UNIQUE(request_id) admits any number of studies
// without one.
void BindStudy(Statement& s, const StoredStudy& st) {
  s.BindText(1, st.id);
  if (st.request_id.empty()) {
    s.BindNull(2);
  } else {
    s.BindText(2, st.request_id);
  }
  s.BindText(3, st.spec);
  s.BindInt(4, st.state);
  s.BindInt(5, st.phase);
  s.BindInt(6, st.iteration);
  s.BindInt(7, st.planned);
  s.BindInt(8, st.done);
  s.BindInt(9, st.cache_hits);
  s.BindInt(10, st.computed);
  s.BindInt(11, st.infeasible);
  s.BindInt(12, st.failed);
  s.BindBool(13, st.has_best);
  s.BindText(14, st.best_key);
  s.BindDouble(15, st.best_objective);
  s.BindDouble(16, st.elapsed_s);
  s.BindInt64(17, st.last_sequence);
  s.BindText(18, st.termination);
  s.BindText(19, st.message);
  s.BindText(20, st.result);
  s.BindInt64(21, st.created_ms != 0 ? st.created_ms : NowMs());
  s.BindInt64(22, st.finished_ms);
}

StoredStudy ReadStudy(const Statement& s, int first = 0) {
  StoredStudy st;
  st.id = s.ColumnText(first + 0);
  st.request_id = s.ColumnText(first + 1);  // NULL reads as ""
  st.spec = s.ColumnText(first + 2);
  st.state = s.ColumnInt(first + 3);
  st.phase = s.ColumnInt(first + 4);
  st.iteration = s.ColumnInt(first + 5);
  st.planned = s.ColumnInt(first + 6);
  st.done = s.ColumnInt(first + 7);
  st.cache_hits = s.ColumnInt(first + 8);
  st.computed = s.ColumnInt(first + 9);
  st.infeasible = s.ColumnInt(first + 10);
  st.failed = s.ColumnInt(first + 11);
  st.has_best = s.ColumnBool(first + 12);
  st.best_key = s.ColumnText(first + 13);
  st.best_objective = s.ColumnDouble(first + 14);
  st.elapsed_s = s.ColumnDouble(first + 15);
  st.last_sequence = s.ColumnInt64(first + 16);
  st.termination = s.ColumnText(first + 17);
  st.message = s.ColumnText(first + 18);
  st.result = s.ColumnText(first + 19);
  st.created_ms = s.ColumnInt64(first + 20);
  st.finished_ms = s.ColumnInt64(first + 21);
  return st;
}

constexpr const char kCycleColumns[] = "name, source, csv, content_hash, created_ms";

StoredCycle ReadCycle(const Statement& s) {
  StoredCycle c;
  c.name = s.ColumnText(0);
  c.source = s.ColumnText(1);
  c.csv = s.ColumnText(2);
  c.content_hash = s.ColumnText(3);
  c.created_ms = s.ColumnInt64(4);
  return c;
}

// A page token is the keyset position after the last row of a page:
// hex("<kind>:<a>:<b>:<text>"), where the kind names the listing (so that a
// token of one listing is rejected by another) and a, b, text are that
// listing's sort key. Objectives travel as their 64 IEEE bits, so resuming is
// exact.
struct PageToken {
  char kind = 0;
  std::int64_t a = 0;
  std::int64_t b = 0;
  std::string text;
};
constexpr char kStudiesToken = 'S';              // a = created_ms, text = id
constexpr char kStudyByOrdinalToken = 'O';       // a = ordinal
constexpr char kStudyByObjectiveToken = 'Q';     // a = objective bits, b = ordinal, text = key
constexpr char kAllByCreationToken = 'C';        // a = created_ms, text = key
constexpr char kAllByObjectiveToken = 'V';       // a = objective bits, text = key

std::string EncodePageToken(const PageToken& t) {
  static constexpr char kHex[] = "0123456789abcdef";
  const std::string raw = std::string(1, t.kind) + ":" + std::to_string(t.a) + ":" + std::to_string(t.b) + ":" + t.text;
  std::string out;
  out.reserve(2 * raw.size());
  for (unsigned char ch : raw) {
    out += kHex[ch >> 4];
    out += kHex[ch & 0xf];
  }
  return out;
}

Status MalformedTokenError() { return InvalidArgumentError("page_token is malformed"); }

StatusOr<PageToken> DecodePageToken(std::string_view token, char expected_kind) {
  if (token.size() % 2 != 0 || token.size() < 12) return MalformedTokenError();
  auto nibble = [](char ch) -> int {
    if (ch >= '0' && ch <= '9') return ch - '0';
    if (ch >= 'a' && ch <= 'f') return ch - 'a' + 10;
    return -1;
  };
  std::string raw;
  raw.reserve(token.size() / 2);
  for (std::size_t i = 0; i < token.size(); i += 2) {
    const int hi = nibble(token[i]);
    const int lo = nibble(token[i + 1]);
    if (hi < 0 || lo < 0) return MalformedTokenError();
    raw += static_cast<char>(hi * 16 + lo);
  }
  if (raw.size() < 6 || raw[0] != expected_kind || raw[1] != ':') return MalformedTokenError();
  PageToken t;
  t.kind = raw[0];
  const char* p = raw.data() + 2;
  const char* end = raw.data() + raw.size();
  for (std::int64_t* field : {&t.a, &t.b}) {
    const auto [next, ec] = std::from_chars(p, end, *field);
    if (ec != std::errc() || next == end || *next != ':') return MalformedTokenError();
    p = next + 1;
  }
  t.text.assign(p, end);
  return t;
}

std::int64_t DoubleBits(double v) { return std::bit_cast<std::int64_t>(v); }
double BitsDouble(std::int64_t bits) { return std::bit_cast<double>(bits); }

// page_size 0 means `default_size`; otherwise it must lie in [1, 1000].
StatusOr<int> ResolvePageSize(int page_size, int default_size) {
  constexpr int kMaxPageSize = 1000;
  if (page_size == 0) return default_size;
  if (page_size < 0 || page_size > kMaxPageSize) {
    return InvalidArgumentError("page_size = " + std::to_string(page_size) + " is outside [0, " +
                                std::to_string(kMaxPageSize) + "] (0 means the default, " +
                                std::to_string(default_size) + ")");
  }
  return page_size;
}

// ---- validation of writes (in the caller's thread, before queueing) ----

Status CheckNotNaN(double v, const std::string& field) {
  if (std::isnan(v)) return InvalidArgumentError(field + " is NaN, which the store cannot hold");
  return OkStatus();
}

Status ValidateEvaluation(const StoredEvaluation& e) {
  if (e.key.empty()) return InvalidArgumentError("evaluation.key is empty");
  if (e.fingerprint.empty()) return InvalidArgumentError("evaluation.fingerprint is empty");
  const std::pair<const char*, double> fields[] = {
      {"design.mot_tor", e.design.mot_tor}, {"design.mot_spd", e.design.mot_spd},
      {"design.motorp", e.design.motorp},   {"design.vdscale", e.design.vdscale},
      {"design.sscale", e.design.sscale},   {"design.bat_num", e.design.bat_num},
      {"design.bat_ah", e.design.bat_ah},   {"design.i0", e.design.i0},
      {"objective", e.objective},           {"fuel_g", e.fuel_g},
      {"compute_s", e.compute_s}};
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
                                 Placeholders(kEvaluationColumnCount) + ")";
  Statement insert(c, sql);
  BindEvaluation(insert, e);
  Status s = insert.Run();
  if (insert.error_code() == SQLITE_CONSTRAINT_FOREIGNKEY) {
    return NotFoundError(std::string(c.operation()) + ": model fingerprint '" + e.fingerprint +
                         "' of evaluation " + e.key + " is not stored (call PutModel first)");
  }
  return s;
}

// Writes the progress columns (every column except id, request_id, spec,
// created_ms); NOT_FOUND when the study does not exist.
Status UpdateProgress(Connection& c, const StoredStudy& p) {
  Statement update(c,
                   "UPDATE studies SET state = ?2, phase = ?3, iteration = ?4, planned = ?5, done = ?6, "
                   "cache_hits = ?7, computed = ?8, infeasible = ?9, failed = ?10, has_best = ?11, best_key = ?12, "
                   "best_objective = ?13, elapsed_s = ?14, last_sequence = ?15, termination = ?16, message = ?17, "
                   "result = ?18, finished_ms = ?19 WHERE id = ?1");
  update.BindText(1, p.id);
  update.BindInt(2, p.state);
  update.BindInt(3, p.phase);
  update.BindInt(4, p.iteration);
  update.BindInt(5, p.planned);
  update.BindInt(6, p.done);
  update.BindInt(7, p.cache_hits);
  update.BindInt(8, p.computed);
  update.BindInt(9, p.infeasible);
  update.BindInt(10, p.failed);
  update.BindBool(11, p.has_best);
  update.BindText(12, p.best_key);
  update.BindDouble(13, p.best_objective);
  update.BindDouble(14, p.elapsed_s);
  update.BindInt64(15, p.last_sequence);
  update.BindText(16, p.termination);
  update.BindText(17, p.message);
  update.BindText(18, p.result);
  update.BindInt64(19, p.finished_ms);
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

// ---- files ----

bool FileExists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

// A file: URI for `path` (percent-encoding everything but unreserved
// characters and '/'), for the query parameters of the inspection open.
std::string FileUri(const std::string& path) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string out = path.starts_with("/") ? "file://" : "file:";
  for (unsigned char ch : path) {
    if (std::isalnum(ch) || ch == '-' || ch == '.' || ch == '_' || ch == '~' || ch == '/') {
      out += static_cast<char>(ch);
    } else {
      out += '%';
      out += kHex[ch >> 4];
      out += kHex[ch & 0xf];
    }
  }
  return out;
}

// Reads the schema version of an existing file without changing anything on
// disk: no -wal, -shm or journal is created and nothing is written. With no
// -wal file beside it the database is opened immutable=1 (no locks, no shared
// memory); with one, a previous process may have committed transactions that
// live only in the WAL, so it is opened read-only the normal way (SQLite may
// then create the missing -shm, which a read-write open does anyway).
StatusOr<int> InspectExistingFile(const std::string& path, int busy_timeout_ms) {
  const bool has_wal = FileExists(path + "-wal");
  const std::string uri = FileUri(path) + (has_wal ? "" : "?immutable=1");
  auto opened = Connection::Open(uri, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, busy_timeout_ms);
  if (!opened.ok()) {
    if (opened.status().code() == StatusCode::kDataLoss) {
      return DataLossError(path + " is not an SQLite database (" + opened.status().message() + ")");
    }
    return FailedPreconditionError(path + " cannot be opened for reading: " + opened.status().message());
  }
  Connection& c = **opened;
  ScopedOperation op(c, "inspect");
  // A file that is not a database fails at the first statement (prepare
  // reads the header); a damaged one at the latest when the schema is parsed.
  auto damaged = [&](const Statement& s) -> Status {
    if ((s.error_code() & 0xff) == SQLITE_NOTADB) {
      return DataLossError(path + " is not an SQLite database (" + sqlite3_errstr(SQLITE_NOTADB) + ")");
    }
    if ((s.error_code() & 0xff) == SQLITE_CORRUPT) {
      return DataLossError(path + " is damaged: " + s.status().message());
    }
    return AtPath(path, s.status());
  };
  int version = 0;
  {
    Statement pragma(c, "PRAGMA user_version");
    if (pragma.Step()) version = pragma.ColumnInt(0);
    if (!pragma.ok()) return damaged(pragma);
  }
  {
    Statement schema(c, "SELECT count(*) FROM sqlite_schema");
    if (!schema.Run().ok()) return damaged(schema);
  }
  return version;
}

// FAILED_PRECONDITION "<path> is read-only ..." unless this process may write
// the file (when it exists) and its directory (WAL mode creates <path>-wal and
// <path>-shm beside it).
Status CheckWritable(const std::string& path, bool exists) {
  if (exists && ::access(path.c_str(), W_OK) != 0) {
    return FailedPreconditionError(path + " is read-only (" + std::strerror(errno) + ")");
  }
  std::string dir = std::filesystem::path(path).parent_path().string();
  if (dir.empty()) dir = ".";
  if (::access(dir.c_str(), W_OK) != 0) {
    const int error = errno;
    if (error == ENOENT) return NotFoundError(path + ": directory '" + dir + "' does not exist");
    return FailedPreconditionError(path + " is read-only: its directory '" + dir + "' is not writable (" +
                                   std::strerror(error) + "), and WAL mode creates " + path + "-wal and " + path +
                                   "-shm there");
  }
  return OkStatus();
}

}  // namespace

// ---------------------------------------------------------------------------
// 5. Store::Impl
// ---------------------------------------------------------------------------

struct Store::Impl {
  // One queued write: its body runs on the writer thread inside the batch's
  // transaction, in its own savepoint. The caller blocks on `done`.
  struct PendingWrite {
    const char* operation;
    std::function<Status(Connection&)> body;  // refers to the caller's arguments; the caller waits
    std::promise<Status> done;
  };

  Impl(std::string p, const StoreOptions& o) : path(std::move(p)), options(o) {}

  // Queues `body`, waits until its batch has committed (or failed), and
  // returns its status.
  Status Write(const char* operation, std::function<Status(Connection&)> body);
  // Runs `body` on a pooled read-only connection.
  template <typename F>
  auto Read(const char* operation, F&& body) -> decltype(body(std::declval<Connection&>()));

  void WriterLoop();
  void RunBatch(std::vector<std::unique_ptr<PendingWrite>>& batch);
  // Opens the read-write connection, configures it, checks and migrates.
  Status OpenWriter(bool existed);
  void Close();

  const std::string path;
  const StoreOptions options;

  // Used only by the writer thread while it runs (and by Open before it
  // starts, by Close after it is joined).
  std::unique_ptr<Connection> writer_connection;
  std::thread writer_thread;

  std::mutex queue_mu;
  std::condition_variable queue_cv;                  // signalled on push and on stop
  std::deque<std::unique_ptr<PendingWrite>> queue;   // GUARDED_BY(queue_mu)
  bool stopping = false;                             // GUARDED_BY(queue_mu)

  std::vector<std::unique_ptr<Connection>> readers;  // owns the pool; fixed after Open
  std::mutex pool_mu;
  std::condition_variable pool_cv;                   // signalled when a reader is returned
  std::vector<Connection*> free_readers;             // GUARDED_BY(pool_mu): readers not in use
};

Status Store::Impl::Write(const char* operation, std::function<Status(Connection&)> body) {
  auto write = std::make_unique<PendingWrite>();
  write->operation = operation;
  write->body = std::move(body);
  std::future<Status> done = write->done.get_future();
  {
    std::lock_guard<std::mutex> lock(queue_mu);
    if (stopping) return UnavailableError(std::string(operation) + ": the store is closing");
    queue.push_back(std::move(write));
  }
  queue_cv.notify_one();
  return done.get();
}

template <typename F>
auto Store::Impl::Read(const char* operation, F&& body) -> decltype(body(std::declval<Connection&>())) {
  Connection* c = nullptr;
  {
    std::unique_lock<std::mutex> lock(pool_mu);
    pool_cv.wait(lock, [this] { return !free_readers.empty(); });
    c = free_readers.back();
    free_readers.pop_back();
  }
  auto result = [&] {
    ScopedOperation op(*c, operation);
    return body(*c);
  }();
  // A body that returned early from inside BEGIN ... COMMIT leaves its read
  // transaction open; end it so that the connection holds no old snapshot
  // (which would also keep checkpoints from finishing).
  if (!c->autocommit()) (void)c->Execute("ROLLBACK");
  {
    std::lock_guard<std::mutex> lock(pool_mu);
    free_readers.push_back(c);
  }
  pool_cv.notify_one();
  return result;
}

void Store::Impl::WriterLoop() {
  std::vector<std::unique_ptr<PendingWrite>> batch;
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(queue_mu);
      queue_cv.wait(lock, [this] { return stopping || !queue.empty(); });
      if (queue.empty()) return;  // stopping, and every queued write is done
      const std::size_t n = std::min(queue.size(), static_cast<std::size_t>(options.max_batch));
      for (std::size_t i = 0; i < n; ++i) {
        batch.push_back(std::move(queue.front()));
        queue.pop_front();
      }
    }
    RunBatch(batch);
    batch.clear();
  }
}

// BEGIN IMMEDIATE; each write in SAVEPOINT w ... RELEASE w (ROLLBACK TO w when
// it fails, so that it alone is undone and returns its own status); COMMIT;
// then every caller gets its status. When the transaction itself fails (BEGIN
// or COMMIT fails, or SQLite ends it after SQLITE_FULL / SQLITE_IOERR /
// SQLITE_NOMEM), nothing of the batch is stored and every caller gets the
// failure: a write that "succeeded" or "already existed" relative to an
// uncommitted state must not report that.
void Store::Impl::RunBatch(std::vector<std::unique_ptr<PendingWrite>>& batch) {
  Connection& c = *writer_connection;
  std::vector<Status> results(batch.size());
  Status batch_status;
  std::size_t culprit = batch.size();  // the write whose failure ended the transaction
  {
    ScopedOperation op(c, "write batch");
    batch_status = c.Execute("BEGIN IMMEDIATE");
  }
  for (std::size_t i = 0; i < batch.size() && batch_status.ok(); ++i) {
    ScopedOperation op(c, batch[i]->operation);
    Status s = c.Execute("SAVEPOINT w");
    if (s.ok()) {
      s = batch[i]->body(c);
      if (s.ok()) s = c.Execute("RELEASE w");
      if (!s.ok() && !c.autocommit()) {
        Status undo = c.Execute("ROLLBACK TO w");
        if (undo.ok()) undo = c.Execute("RELEASE w");
        if (!undo.ok()) {
          batch_status = undo;
          culprit = i;
        }
      }
    }
    results[i] = s;
    if (batch_status.ok() && c.autocommit()) {
      batch_status = s.ok() ? InternalError(std::string(batch[i]->operation) + ": the write batch's transaction ended")
                            : s;
      culprit = i;
    }
  }
  if (batch_status.ok()) {
    ScopedOperation op(c, "write batch");
    batch_status = c.Execute("COMMIT");
  }
  if (!batch_status.ok()) {
    if (!c.autocommit()) {
      ScopedOperation op(c, "write batch");
      const Status rollback = c.Execute("ROLLBACK");
      if (!rollback.ok()) {
        log::Logger("store").Error("rollback of a write batch failed", {{"error", rollback.ToString()}});
      }
    }
    for (std::size_t i = 0; i < batch.size(); ++i) {
      if (i == culprit) {
        results[i] = batch_status;
      } else {
        results[i] = Status(batch_status.code(), std::string(batch[i]->operation) +
                                                     ": not stored, its write batch was rolled back: " +
                                                     batch_status.message());
      }
    }
  }
  for (std::size_t i = 0; i < batch.size(); ++i) {
    // The promise moves out first, so that the PendingWrite is never touched
    // after its caller may have returned.
    std::promise<Status> done = std::move(batch[i]->done);
    done.set_value(std::move(results[i]));
  }
}

Status Store::Impl::OpenWriter(bool existed) {
  HEVSIZE_ASSIGN_OR_RETURN(writer_connection,
                           Connection::Open(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, options.busy_timeout_ms));
  Connection& c = *writer_connection;
  ScopedOperation op(c, "Open");
  {
    Statement journal(c, "PRAGMA journal_mode = WAL");
    std::string mode;
    if (journal.Step()) mode = journal.ColumnText(0);
    HEVSIZE_RETURN_IF_ERROR(journal.status());
    if (mode != "wal") {
      return FailedPreconditionError("journal_mode = WAL is not available (SQLite answered '" + mode +
                                     "'); the store needs a local file system");
    }
  }
  HEVSIZE_RETURN_IF_ERROR(c.Execute("PRAGMA synchronous = FULL"));
  HEVSIZE_RETURN_IF_ERROR(c.Execute("PRAGMA foreign_keys = ON"));
  HEVSIZE_RETURN_IF_ERROR(c.Execute("PRAGMA journal_size_limit = 67108864"));  // 64 MiB kept after a checkpoint
  if (existed) {
    Statement check(c, "PRAGMA quick_check(5)");
    std::string problems;
    while (check.Step()) {
      const std::string row = check.ColumnText(0);
      if (row == "ok") continue;
      problems += (problems.empty() ? "" : "; ") + row;
    }
    if (!check.ok()) return Status(StatusCode::kDataLoss, "quick_check failed: " + check.status().message());
    if (!problems.empty()) return DataLossError("quick_check failed: " + problems);
  }

  // Forward-only migrations, all in one transaction.
  HEVSIZE_RETURN_IF_ERROR(c.Execute("BEGIN IMMEDIATE"));
  int version = 0;
  {
    Statement pragma(c, "PRAGMA user_version");
    if (pragma.Step()) version = pragma.ColumnInt(0);
    HEVSIZE_RETURN_IF_ERROR(pragma.status());
  }
  // Checked again under the write lock: the inspection may have seen a stale
  // header (transactions still in the WAL) or another process may have
  // migrated since.
  if (version > kStoreSchemaVersion) {
    (void)c.Execute("ROLLBACK");
    return FailedPreconditionError("schema version " + std::to_string(version) + ", newer than this server's " +
                                   std::to_string(kStoreSchemaVersion) + "; upgrade the server");
  }
  if (version == 0) {
    Statement tables(c, "SELECT count(*) FROM sqlite_schema");
    int count = 0;
    if (tables.Step()) count = tables.ColumnInt(0);
    HEVSIZE_RETURN_IF_ERROR(tables.status());
    if (count > 0) {
      (void)c.Execute("ROLLBACK");
      return FailedPreconditionError("holds " + std::to_string(count) +
                                     " schema objects but user_version 0: not a hevsize store");
    }
  }
  for (int v = version; v < kStoreSchemaVersion; ++v) {
    const Status s = c.ExecuteScript(kMigrations[v]);
    if (!s.ok()) {
      (void)c.Execute("ROLLBACK");
      return Status(s.code(), "migration from schema version " + std::to_string(v) + " failed: " + s.message());
    }
  }
  if (version != kStoreSchemaVersion) {
    HEVSIZE_RETURN_IF_ERROR(c.Execute("PRAGMA user_version = " + std::to_string(kStoreSchemaVersion)));
  }
  const Status commit = c.Execute("COMMIT");
  if (!commit.ok() && !c.autocommit()) (void)c.Execute("ROLLBACK");
  return commit;
}

void Store::Impl::Close() {
  if (writer_thread.joinable()) {
    {
      std::lock_guard<std::mutex> lock(queue_mu);
      stopping = true;
    }
    queue_cv.notify_all();
    writer_thread.join();  // drains the queue first
  }
  {
    std::lock_guard<std::mutex> lock(pool_mu);
    free_readers.clear();
  }
  readers.clear();
  if (writer_connection != nullptr) {
    {
      ScopedOperation op(*writer_connection, "Close");
      // Readers are closed: the checkpoint copies the whole WAL back and
      // truncates it, and the last close removes -wal and -shm.
      const Status s = writer_connection->Execute("PRAGMA wal_checkpoint(TRUNCATE)");
      if (!s.ok()) log::Logger("store").Warning("checkpoint at close failed", {{"db", path}, {"error", s.ToString()}});
    }  // before the connection goes
    writer_connection.reset();
  }
}

// ---------------------------------------------------------------------------
// 6. Store
// ---------------------------------------------------------------------------

Store::Store(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Store::~Store() { impl_->Close(); }

const std::string& Store::path() const { return impl_->path; }

StatusOr<std::unique_ptr<Store>> Store::Open(const std::string& path, const StoreOptions& options) {
  if (options.read_connections < 1 || options.read_connections > 64) {
    return InvalidArgumentError("StoreOptions::read_connections = " + std::to_string(options.read_connections) +
                                " is outside [1, 64]");
  }
  if (options.max_batch < 1 || options.max_batch > 100000) {
    return InvalidArgumentError("StoreOptions::max_batch = " + std::to_string(options.max_batch) +
                                " is outside [1, 100000]");
  }
  if (options.busy_timeout_ms < 0) {
    return InvalidArgumentError("StoreOptions::busy_timeout_ms = " + std::to_string(options.busy_timeout_ms) +
                                " is negative");
  }
  if (path.empty() || path == ":memory:" || path.starts_with("file:")) {
    return InvalidArgumentError("store path '" + path +
                                "' is not supported: give a file path (the readers need a file; use a temporary "
                                "file instead of :memory:)");
  }

  struct stat st;
  const bool exists = ::stat(path.c_str(), &st) == 0;
  if (exists) {
    if (!S_ISREG(st.st_mode)) return FailedPreconditionError(path + " is not a regular file");
    HEVSIZE_ASSIGN_OR_RETURN(const int version, InspectExistingFile(path, options.busy_timeout_ms));
    if (version > kStoreSchemaVersion) {
      return FailedPreconditionError(path + " has schema version " + std::to_string(version) +
                                     ", newer than this server's " + std::to_string(kStoreSchemaVersion) +
                                     "; upgrade the server");
    }
  } else if (errno != ENOENT) {
    return FailedPreconditionError(path + " cannot be examined (" + std::strerror(errno) + ")");
  }
  HEVSIZE_RETURN_IF_ERROR(CheckWritable(path, exists));

  auto impl = std::make_unique<Impl>(path, options);
  HEVSIZE_RETURN_IF_ERROR(AtPath(path, impl->OpenWriter(exists)));
  for (int i = 0; i < options.read_connections; ++i) {
    auto reader = Connection::Open(path, SQLITE_OPEN_READONLY, options.busy_timeout_ms);
    if (!reader.ok()) return AtPath(path, reader.status());
    impl->free_readers.push_back(reader->get());
    impl->readers.push_back(std::move(reader).value());
  }
  Impl* raw = impl.get();
  impl->writer_thread = std::thread([raw] { raw->WriterLoop(); });
  return std::unique_ptr<Store>(new Store(std::move(impl)));
}

// ---- reads ----

StatusOr<std::optional<StoredEvaluation>> Store::GetEvaluation(const std::string& key) {
  return impl_->Read("Store::GetEvaluation", [&](Connection& c) -> StatusOr<std::optional<StoredEvaluation>> {
    static const std::string sql = "SELECT " + EvaluationColumns() + " FROM evaluations WHERE key = ?1";
    Statement query(c, sql);
    query.BindText(1, key);
    if (query.Step()) return std::optional<StoredEvaluation>(ReadEvaluation(query));
    if (!query.ok()) return query.status();
    return std::optional<StoredEvaluation>();
  });
}

StatusOr<std::vector<std::optional<StoredEvaluation>>> Store::GetEvaluations(const std::vector<std::string>& keys) {
  using Result = std::vector<std::optional<StoredEvaluation>>;
  return impl_->Read("Store::GetEvaluations", [&](Connection& c) -> StatusOr<Result> {
    static const std::string sql = "SELECT " + EvaluationColumns() + " FROM evaluations WHERE key = ?1";
    Result out(keys.size());
    HEVSIZE_RETURN_IF_ERROR(c.Execute("BEGIN"));  // one snapshot for every key
    for (std::size_t i = 0; i < keys.size(); ++i) {
      Statement query(c, sql);
      query.BindText(1, keys[i]);
      if (query.Step()) out[i] = ReadEvaluation(query);
      HEVSIZE_RETURN_IF_ERROR(query.status());
    }
    HEVSIZE_RETURN_IF_ERROR(c.Execute("COMMIT"));
    return out;
  });
}

StatusOr<std::optional<StoredStudy>> Store::GetStudy(const std::string& id) {
  return impl_->Read("Store::GetStudy", [&](Connection& c) -> StatusOr<std::optional<StoredStudy>> {
    static const std::string sql = "SELECT " + StudyColumns() + " FROM studies WHERE id = ?1";
    Statement query(c, sql);
    query.BindText(1, id);
    if (query.Step()) return std::optional<StoredStudy>(ReadStudy(query));
    if (!query.ok()) return query.status();
    return std::optional<StoredStudy>();
  });
}

StatusOr<std::optional<StoredStudy>> Store::FindStudyByRequestId(const std::string& request_id) {
  if (request_id.empty()) return std::optional<StoredStudy>();  // studies without one store NULL
  return impl_->Read("Store::FindStudyByRequestId", [&](Connection& c) -> StatusOr<std::optional<StoredStudy>> {
    static const std::string sql = "SELECT " + StudyColumns() + " FROM studies WHERE request_id = ?1";
    Statement query(c, sql);
    query.BindText(1, request_id);
    if (query.Step()) return std::optional<StoredStudy>(ReadStudy(query));
    if (!query.ok()) return query.status();
    return std::optional<StoredStudy>();
  });
}

StatusOr<std::pair<std::vector<StoredStudy>, std::string>> Store::ListStudies(int state, int page_size,
                                                                              const std::string& page_token) {
  using Result = std::pair<std::vector<StoredStudy>, std::string>;
  HEVSIZE_ASSIGN_OR_RETURN(const int size, ResolvePageSize(page_size, 50));
  std::optional<PageToken> after;
  if (!page_token.empty()) {
    HEVSIZE_ASSIGN_OR_RETURN(after, DecodePageToken(page_token, kStudiesToken));
  }
  // Newest first; (created_ms, id) < token is a keyset seek on
  // studies_by_state or studies_by_created.
  std::string sql = "SELECT " + StudyColumns() + " FROM studies WHERE 1";
  if (state != 0) sql += " AND state = ?1";
  if (after) sql += " AND (created_ms, id) < (?2, ?3)";
  sql += " ORDER BY created_ms DESC, id DESC LIMIT ?4";
  return impl_->Read("Store::ListStudies", [&](Connection& c) -> StatusOr<Result> {
    Statement query(c, sql);
    if (state != 0) query.BindInt(1, state);
    if (after) {
      query.BindInt64(2, after->a);
      query.BindText(3, after->text);
    }
    query.BindInt(4, size + 1);  // one more row tells whether another page follows
    Result out;
    while (query.Step()) out.first.push_back(ReadStudy(query));
    HEVSIZE_RETURN_IF_ERROR(query.status());
    if (static_cast<int>(out.first.size()) > size) {
      out.first.pop_back();
      const StoredStudy& last = out.first.back();
      out.second = EncodePageToken({kStudiesToken, last.created_ms, 0, last.id});
    }
    return out;
  });
}

StatusOr<std::pair<std::vector<StoredEvaluation>, std::string>> Store::ListEvaluations(
    const std::string& study_id, bool feasible_only, bool order_by_objective, int page_size,
    const std::string& page_token) {
  using Result = std::pair<std::vector<StoredEvaluation>, std::string>;
  constexpr int kOptimal = 1;  // hevsize.v1.EVALUATION_STATUS_OPTIMAL
  HEVSIZE_ASSIGN_OR_RETURN(const int size, ResolvePageSize(page_size, 100));
  const bool of_study = !study_id.empty();
  const char kind = of_study ? (order_by_objective ? kStudyByObjectiveToken : kStudyByOrdinalToken)
                             : (order_by_objective ? kAllByObjectiveToken : kAllByCreationToken);
  std::optional<PageToken> after;
  if (!page_token.empty()) {
    HEVSIZE_ASSIGN_OR_RETURN(after, DecodePageToken(page_token, kind));
  }

  // Parameters: ?1 study id, ?2..?4 the token's position, ?5 the limit.
  static const std::string kAliased = ColumnList(kEvaluationColumnNames, "e");
  std::string sql;
  if (of_study) {
    sql = "SELECT " + kAliased +
          ", l.ordinal FROM study_evaluations AS l JOIN evaluations AS e ON e.key = l.key WHERE l.study_id = ?1";
    if (feasible_only) sql += " AND e.status = " + std::to_string(kOptimal);
    if (order_by_objective) {
      if (after) sql += " AND (e.objective, e.key, l.ordinal) > (?2, ?3, ?4)";
      // A study may reach the same design at two ordinals: the ordinal breaks the tie.
      sql += " ORDER BY e.objective, e.key, l.ordinal";
    } else {
      if (after) sql += " AND l.ordinal > ?2";
      sql += " ORDER BY l.ordinal";
    }
  } else {
    sql = "SELECT " + EvaluationColumns() + ", 0 FROM evaluations WHERE 1";
    if (feasible_only) sql += " AND status = " + std::to_string(kOptimal);
    if (order_by_objective) {
      if (after) sql += " AND (objective, key) > (?2, ?3)";
      sql += " ORDER BY objective, key";
    } else {
      if (after) sql += " AND (created_ms, key) > (?2, ?3)";
      sql += " ORDER BY created_ms, key";
    }
  }
  sql += " LIMIT ?5";

  return impl_->Read("Store::ListEvaluations", [&](Connection& c) -> StatusOr<Result> {
    HEVSIZE_RETURN_IF_ERROR(c.Execute("BEGIN"));  // the existence check and the page see one snapshot
    if (of_study) {
      Statement exists(c, "SELECT 1 FROM studies WHERE id = ?1");
      exists.BindText(1, study_id);
      const bool found = exists.Step();
      HEVSIZE_RETURN_IF_ERROR(exists.status());
      if (!found) return NotFoundError("study '" + study_id + "' not found");
    }
    Result out;
    {
    Statement query(c, sql);
    if (of_study) query.BindText(1, study_id);
    if (after) {
      switch (kind) {
        case kStudyByObjectiveToken:
          query.BindDouble(2, BitsDouble(after->a));
          query.BindText(3, after->text);
          query.BindInt64(4, after->b);
          break;
        case kStudyByOrdinalToken: query.BindInt64(2, after->a); break;
        case kAllByObjectiveToken:
          query.BindDouble(2, BitsDouble(after->a));
          query.BindText(3, after->text);
          break;
        default:
          query.BindInt64(2, after->a);
          query.BindText(3, after->text);
          break;
      }
    }
    query.BindInt(5, size + 1);
    std::int64_t last_ordinal = 0;
    while (query.Step()) {
      if (static_cast<int>(out.first.size()) == size) {  // the extra row: another page follows
        const StoredEvaluation& last = out.first.back();
        switch (kind) {
          case kStudyByObjectiveToken:
            out.second = EncodePageToken({kind, DoubleBits(last.objective), last_ordinal, last.key});
            break;
          case kStudyByOrdinalToken: out.second = EncodePageToken({kind, last_ordinal, 0, ""}); break;
          case kAllByObjectiveToken:
            out.second = EncodePageToken({kind, DoubleBits(last.objective), 0, last.key});
            break;
          default: out.second = EncodePageToken({kind, last.created_ms, 0, last.key}); break;
        }
        break;
      }
      out.first.push_back(ReadEvaluation(query));
      last_ordinal = query.ColumnInt64(kEvaluationColumnCount);
    }
    HEVSIZE_RETURN_IF_ERROR(query.status());
    }  // the query is reset before COMMIT
    HEVSIZE_RETURN_IF_ERROR(c.Execute("COMMIT"));
    return out;
  });
}

StatusOr<std::vector<StoredEvent>> Store::ListEvents(const std::string& study_id, std::int64_t after, int limit) {
  constexpr int kMaxEvents = 10000;
  if (limit < 1 || limit > kMaxEvents) {
    return InvalidArgumentError("limit = " + std::to_string(limit) + " is outside [1, " + std::to_string(kMaxEvents) +
                                "]");
  }
  return impl_->Read("Store::ListEvents", [&](Connection& c) -> StatusOr<std::vector<StoredEvent>> {
    Statement query(c,
                    "SELECT sequence, payload FROM events WHERE study_id = ?1 AND sequence > ?2 "
                    "ORDER BY sequence LIMIT ?3");
    query.BindText(1, study_id);
    query.BindInt64(2, after);
    query.BindInt(3, limit);
    std::vector<StoredEvent> out;
    while (query.Step()) out.push_back(StoredEvent{query.ColumnInt64(0), query.ColumnBlob(1)});
    HEVSIZE_RETURN_IF_ERROR(query.status());
    return out;
  });
}

StatusOr<std::vector<StoredStudy>> Store::ListUnfinishedStudies() {
  return impl_->Read("Store::ListUnfinishedStudies", [&](Connection& c) -> StatusOr<std::vector<StoredStudy>> {
    // STUDY_STATE_QUEUED = 1, STUDY_STATE_RUNNING = 2.
    static const std::string sql =
        "SELECT " + StudyColumns() + " FROM studies WHERE state IN (1, 2) ORDER BY created_ms, id";
    Statement query(c, sql);
    std::vector<StoredStudy> out;
    while (query.Step()) out.push_back(ReadStudy(query));
    HEVSIZE_RETURN_IF_ERROR(query.status());
    return out;
  });
}

StatusOr<std::optional<StoredCycle>> Store::GetCycle(const std::string& name) {
  return impl_->Read("Store::GetCycle", [&](Connection& c) -> StatusOr<std::optional<StoredCycle>> {
    Statement query(c, std::string("SELECT ") + kCycleColumns + " FROM cycles WHERE name = ?1");
    query.BindText(1, name);
    if (query.Step()) return std::optional<StoredCycle>(ReadCycle(query));
    if (!query.ok()) return query.status();
    return std::optional<StoredCycle>();
  });
}

StatusOr<std::vector<StoredCycle>> Store::ListCycles() {
  return impl_->Read("Store::ListCycles", [&](Connection& c) -> StatusOr<std::vector<StoredCycle>> {
    Statement query(c, std::string("SELECT ") + kCycleColumns + " FROM cycles ORDER BY name");
    std::vector<StoredCycle> out;
    while (query.Step()) out.push_back(ReadCycle(query));
    HEVSIZE_RETURN_IF_ERROR(query.status());
    return out;
  });
}

StatusOr<std::int64_t> Store::CountEvaluations() {
  return impl_->Read("Store::CountEvaluations", [&](Connection& c) -> StatusOr<std::int64_t> {
    Statement query(c, "SELECT count(*) FROM evaluations");
    std::int64_t n = 0;
    if (query.Step()) n = query.ColumnInt64(0);
    HEVSIZE_RETURN_IF_ERROR(query.status());
    return n;
  });
}

StatusOr<bool> Store::IntegrityCheck() {
  return impl_->Read("Store::IntegrityCheck", [&](Connection& c) -> StatusOr<bool> {
    Statement query(c, "PRAGMA integrity_check");
    bool ok = true;
    while (query.Step()) {
      if (query.ColumnText(0) != "ok") ok = false;
    }
    HEVSIZE_RETURN_IF_ERROR(query.status());
    return ok;
  });
}

// ---- writes ----

Status Store::PutModel(const std::string& fingerprint, const std::string& description) {
  if (fingerprint.empty()) return InvalidArgumentError("fingerprint is empty");
  return impl_->Write("Store::PutModel", [&](Connection& c) -> Status {
    Statement insert(c, "INSERT OR IGNORE INTO models(fingerprint, description, created_ms) VALUES(?1, ?2, ?3)");
    insert.BindText(1, fingerprint);
    insert.BindText(2, description);
    insert.BindInt64(3, NowMs());
    return insert.Run();
  });
}

Status Store::InsertStudy(const StoredStudy& study) {
  HEVSIZE_RETURN_IF_ERROR(ValidateStudy(study, "study"));
  return impl_->Write("Store::InsertStudy", [&](Connection& c) -> Status {
    if (!study.request_id.empty()) {
      Statement taken(c, "SELECT id FROM studies WHERE request_id = ?1");
      taken.BindText(1, study.request_id);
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
        "INSERT INTO studies(" + StudyColumns() + ") VALUES(" + Placeholders(kStudyColumnCount) + ")";
    Statement insert(c, sql);
    BindStudy(insert, study);
    return insert.Run();
  });
}

Status Store::RecordStudyEvaluation(const StoredEvaluation& evaluation, int ordinal, bool cache_hit,
                                    const StoredStudy& progress, const StoredEvent& event) {
  HEVSIZE_RETURN_IF_ERROR(ValidateEvaluation(evaluation));
  HEVSIZE_RETURN_IF_ERROR(ValidateStudy(progress, "progress"));
  if (progress.last_sequence < 1) {
    return InvalidArgumentError("progress.last_sequence = " + std::to_string(progress.last_sequence) +
                                " must be >= 1 (it is the sequence of the event)");
  }
  if (event.sequence != 0 && event.sequence != progress.last_sequence) {
    return InvalidArgumentError("event.sequence = " + std::to_string(event.sequence) +
                                " differs from progress.last_sequence = " + std::to_string(progress.last_sequence));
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
    Statement insert(c, std::string("INSERT INTO cycles(") + kCycleColumns + ") VALUES(?1, ?2, ?3, ?4, ?5)");
    insert.BindText(1, cycle.name);
    insert.BindText(2, cycle.source);
    insert.BindText(3, cycle.csv);
    insert.BindText(4, cycle.content_hash);
    insert.BindInt64(5, cycle.created_ms != 0 ? cycle.created_ms : NowMs());
    return insert.Run();
  });
}

}  // namespace hevsize::server
