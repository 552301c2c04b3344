// Copyright 2026 The hevsize Authors.
#include "server/store/sql/connection.h"

#include <fcntl.h>
#include <sqlite3.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "engine/common/check.h"
#include "engine/common/log.h"
#include "server/store/sql/statement.h"

namespace hevsize::server::sql {
namespace {

// `sql` on one line (whitespace runs collapsed), cut after max_chars.
std::string Abbreviate(std::string_view sql, std::size_t max_chars = 72) {
  std::string out = absl::StrJoin(absl::StrSplit(absl::string_view(sql.data(), sql.size()), absl::ByAnyChar(" \n\t"), absl::SkipEmpty()), " ");
  if (out.size() > max_chars) out = absl::StrCat(out.substr(0, max_chars), "...");
  return out;
}

// True when `path` (an existing file) cannot be opened for writing because
// its file system is read-only (EROFS).
bool IsOnReadOnlyFileSystem(const char* path) {
  if (path == nullptr || *path == '\0') return false;
  const int fd = ::open(path, O_WRONLY | O_CLOEXEC);
  if (fd >= 0) {
    ::close(fd);
    return false;
  }
  return errno == EROFS;
}

}  // namespace

StatusCode StatusCodeForSqlite(int rc) {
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
    case SQLITE_FULL: return StatusCode::kResourceExhausted;  // disk full: not retryable until space is freed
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

std::string SqliteErrorText(int result_code) { return sqlite3_errstr(result_code); }

StatusOr<std::unique_ptr<Connection>> Connection::Open(const std::string& filename, const OpenOptions& options) {
  int flags = SQLITE_OPEN_NOMUTEX;
  flags |= options.mode == OpenMode::kReadOnly ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE;
  if (options.uri) flags |= SQLITE_OPEN_URI;
  sqlite3* db = nullptr;
  const int rc = sqlite3_open_v2(filename.c_str(), &db, flags, nullptr);
  if (rc != SQLITE_OK) {
    const std::string message = db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
    const int code = db != nullptr ? sqlite3_extended_errcode(db) : rc;
    sqlite3_close_v2(db);  // a handle is returned even on failure (or nullptr: a no-op)
    return Status(StatusCodeForSqlite(code), absl::StrCat("cannot open: ", message, " [sqlite code ", code, "]"));
  }
  sqlite3_extended_result_codes(db, 1);
  sqlite3_busy_timeout(db, options.busy_timeout_ms);
  return std::unique_ptr<Connection>(new Connection(db));
}

Connection::~Connection() {
  for (auto& [sql, cached] : statements_) sqlite3_finalize(cached.stmt);
  const int rc = sqlite3_close_v2(db_);
  if (rc != SQLITE_OK) log::Logger("store").Warning("closing a connection failed", {{"error", sqlite3_errstr(rc)}});
}

bool Connection::autocommit() const { return sqlite3_get_autocommit(db_) != 0; }

Status Connection::Error(int rc, std::string_view sql) const {
  const char* specific = sqlite3_errmsg(db_);
  const char* generic = sqlite3_errstr(rc);
  std::string message = absl::StrCat(operation_, ": ");
  // A full disk names the file's disk and the fix first: the rest of the
  // message is for the log (DiskFullSentence in server/store/store.h finds it).
  if ((rc & 0xff) == SQLITE_FULL) {
    const char* file = sqlite3_db_filename(db_, "main");
    absl::StrAppend(&message, kDiskFullPrefix, file != nullptr && *file != '\0' ? file : "the database",
                    kDiskFullSuffix, "; ");
  }
  absl::StrAppend(&message, specific);
  if (std::strcmp(specific, generic) != 0) absl::StrAppend(&message, " (", generic, ")");
  absl::StrAppend(&message, " [sqlite code ", rc, "]");
  if (!sql.empty()) absl::StrAppend(&message, " in `", Abbreviate(sql), "`");
  StatusCode code = StatusCodeForSqlite(rc);
  // An I/O error on a file system that went read-only under the open file
  // (the kernel's remount after a disk error) will not pass on a retry: it is
  // FAILED_PRECONDITION ("cannot be written"), not UNAVAILABLE. SQLite does
  // not keep the errno of the failed write (sqlite3_system_errno is 0), so
  // the file is opened for writing once more to tell.
  if ((rc & 0xff) == SQLITE_IOERR && IsOnReadOnlyFileSystem(sqlite3_db_filename(db_, "main"))) {
    code = StatusCode::kFailedPrecondition;
    absl::StrAppend(&message, " (", std::strerror(EROFS), ")");
  }
  return Status(code, std::move(message));
}

Status Connection::Execute(std::string_view sql) {
  Statement statement(*this, sql);
  return statement.Run();
}

Status Connection::ExecuteScript(const std::string& sql) {
  char* error = nullptr;
  const int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &error);
  sqlite3_free(error);  // the same text as sqlite3_errmsg, which Error reads
  if (rc == SQLITE_OK) return OkStatus();
  return Error(sqlite3_extended_errcode(db_), "");
}

Connection::Entry* Connection::Borrow(std::string_view sql, Status* status, int* error_code) {
  auto it = statements_.find(std::string(sql));
  if (it == statements_.end()) {
    sqlite3_stmt* stmt = nullptr;
    const char* tail = nullptr;
    const int rc = sqlite3_prepare_v3(db_, sql.data(), static_cast<int>(sql.size()), SQLITE_PREPARE_PERSISTENT, &stmt,
                                      &tail);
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

}  // namespace hevsize::server::sql
