// Copyright 2026 The hevsize Authors.
//
// The SQLite store (contract in store.h): the queries and the reader pool.
// The seams live beside it: the SQL layer (server/store/sql/, the only code
// that sees sqlite3.h), the row codec generated from the field tables
// (store_rows.h), the schema and its migrations (store_schema.h), page tokens
// (page_token.h) and the writer thread with its batches (write_queue.h).
//
// Doubles. The columns holding doubles are declared ANY in STRICT tables. A
// REAL column would not do: SQLite stores an integral REAL value as an integer
// (datatype3.html, "REAL values stored as integers"), so -0.0 would come back
// as +0.0. An ANY column keeps the 8-byte IEEE value as given, so every double
// round-trips bit-exactly, including -0.0, subnormals and +-Inf. SQLite cannot
// store NaN (sqlite3_bind_double turns it into NULL), so a NaN is rejected up
// front with INVALID_ARGUMENT naming the field.
//
// Bytes. Specs, results and evaluation details are bound as blobs with their
// explicit length and read back with their byte count, so NUL bytes survive.
//
// created_ms. A created_ms of 0 in a write means "now": it is stored as the
// current wall-clock time in milliseconds (the cycle registry passes 0;
// ColumnCodec::kNowIfZero).
//
// Writes (store_writes.cc; Store::Impl, shared by both files, is in
// store_impl.h). A write validates its arguments in the caller's thread and
// hands its body to the WriteQueue, which runs it in a batch transaction on
// the writer thread. Foreign keys are enforced: an evaluation needs its model row
// (PutModel) first.
//
// Reads. Each read borrows one of `read_connections` read-only connections
// (waiting when all are busy) and wraps multi-statement reads in BEGIN ...
// COMMIT for one snapshot. Page sizes: 0 means 50 (ListStudies) or 100
// (ListEvaluations), else [1, 1000]; ListEvents takes limit in [1, 10000].
#include "server/store/store.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <utility>

#include "absl/base/thread_annotations.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_replace.h"
#include "server/common/clock.h"
#include "server/common/mutex.h"
#include "server/store/page_token.h"
#include "server/store/sql/connection.h"
#include "server/store/sql/statement.h"
#include "server/store/store_impl.h"
#include "server/store/store_rows.h"
#include "server/store/store_schema.h"
#include "server/store/write_queue.h"
#include "engine/common/log.h"

namespace hevsize::server {
namespace {

using store_internal::Connection;
using store_internal::CycleColumns;
using store_internal::EvaluationColumns;
using store_internal::ScopedOperation;
using store_internal::Statement;
using store_internal::StudyColumns;

// Prefixes a Status's message with "<path>: " (every error of Open names the file).
Status AtPath(const std::string& path, const Status& s) {
  if (s.ok()) return s;
  return Status(s.code(), absl::StrCat(path, ": ", s.message()));
}

// ---- files ----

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

Status Store::Impl::OpenWriter(bool existed) {
  HEVSIZE_ASSIGN_OR_RETURN(writer_connection,
                           Connection::Open(path, {sql::OpenMode::kReadWriteCreate, false, options.busy_timeout_ms}));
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
    std::vector<std::string> problems;
    while (check.Step()) {
      std::string row = check.ColumnText(0);
      if (row != "ok") problems.push_back(std::move(row));
    }
    if (!check.ok()) return Status(StatusCode::kDataLoss, "quick_check failed: " + check.status().message());
    if (!problems.empty()) return DataLossError("quick_check failed: " + absl::StrJoin(problems, "; "));
  }
  HEVSIZE_RETURN_IF_ERROR(MigrateSchema(c, options.legacy_upgrade));  // forward-only, in one transaction
  if (options.max_page_count > 0) {
    HEVSIZE_RETURN_IF_ERROR(c.Execute(absl::StrCat("PRAGMA max_page_count = ", options.max_page_count)));
  }
  return OkStatus();
}

Status Store::Impl::OpenReaders() {
  for (int i = 0; i < options.read_connections; ++i) {
    auto reader = Connection::Open(path, {sql::OpenMode::kReadOnly, false, options.busy_timeout_ms});
    if (!reader.ok()) return AtPath(path, reader.status());
    readers.push_back(std::move(reader).value());
  }
  MutexLock lock(&pool_mu);
  for (const auto& reader : readers) free_readers.push_back(reader.get());
  return OkStatus();
}

void Store::Impl::Close() {
  if (writes != nullptr) writes->Stop();  // drains the queue first
  writes.reset();
  {
    MutexLock lock(&pool_mu);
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
// Store
// ---------------------------------------------------------------------------

Store::Store(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Store::~Store() { impl_->Close(); }

const std::string& Store::path() const { return impl_->path; }

Status Store::CheckFileIdentity() {
  {
    MutexLock lock(&impl_->lost_mu);
    if (!impl_->lost.ok()) return impl_->lost;
  }
  struct stat now;
  std::string problem;
  if (::stat(impl_->path.c_str(), &now) != 0) {
    problem = absl::StrCat("the database file ", impl_->path, " was deleted while open (", std::strerror(errno), ")");
  } else if (now.st_dev != impl_->device || now.st_ino != impl_->inode) {
    problem = absl::StrCat("the database file ", impl_->path, " was replaced while open (device:inode ",
                           impl_->device, ":", impl_->inode, " -> ", now.st_dev, ":", now.st_ino, ")");
  }
  if (problem.empty()) return OkStatus();
  MutexLock lock(&impl_->lost_mu);
  if (impl_->lost.ok()) {
    impl_->lost = FailedPreconditionError(problem + "; writes are refused until the server restarts on a good file");
  }
  return impl_->lost;
}

StatusOr<std::unique_ptr<Store>> Store::Open(const std::string& path, const StoreOptions& options) {
  if (options.read_connections < 1 || options.read_connections > 64) {
    return InvalidArgumentError(
        absl::StrCat("StoreOptions::read_connections = ", options.read_connections, " is outside [1, 64]"));
  }
  if (options.max_batch < 1 || options.max_batch > 100000) {
    return InvalidArgumentError(
        absl::StrCat("StoreOptions::max_batch = ", options.max_batch, " is outside [1, 100000]"));
  }
  if (options.max_page_count < 0) {
    return InvalidArgumentError(absl::StrCat("StoreOptions::max_page_count = ", options.max_page_count,
                                             " is negative (0: no limit but the disk's)"));
  }
  if (options.busy_timeout_ms < 0) {
    return InvalidArgumentError(
        absl::StrCat("StoreOptions::busy_timeout_ms = ", options.busy_timeout_ms, " is negative"));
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
    HEVSIZE_ASSIGN_OR_RETURN(const int version, InspectSchemaVersion(path, options.busy_timeout_ms));
    if (version > kStoreSchemaVersion) {
      return FailedPreconditionError(absl::StrCat(path, " has schema version ", version,
                                                  ", newer than this server's ", kStoreSchemaVersion,
                                                  "; upgrade the server"));
    }
  } else if (errno != ENOENT) {
    return FailedPreconditionError(path + " cannot be examined (" + std::strerror(errno) + ")");
  }
  HEVSIZE_RETURN_IF_ERROR(CheckWritable(path, exists));

  auto impl = std::make_unique<Impl>(path, options);
  if (options.exclusive) HEVSIZE_RETURN_IF_ERROR(impl->lock.Acquire(path));
  HEVSIZE_RETURN_IF_ERROR(AtPath(path, impl->OpenWriter(exists)));
  if (struct stat opened; ::stat(path.c_str(), &opened) == 0) {
    impl->device = opened.st_dev;
    impl->inode = opened.st_ino;
  }
  HEVSIZE_RETURN_IF_ERROR(impl->OpenReaders());
  impl->writes = std::make_unique<WriteQueue>(impl->writer_connection.get(), options.max_batch, options.on_commit);
  return std::unique_ptr<Store>(new Store(std::move(impl)));
}

StatusOr<std::unique_ptr<Store>> Store::OpenReadOnly(const std::string& path, const StoreOptions& options) {
  if (options.read_connections < 1 || options.read_connections > 64) {
    return InvalidArgumentError(
        absl::StrCat("StoreOptions::read_connections = ", options.read_connections, " is outside [1, 64]"));
  }
  if (options.busy_timeout_ms < 0) {
    return InvalidArgumentError(
        absl::StrCat("StoreOptions::busy_timeout_ms = ", options.busy_timeout_ms, " is negative"));
  }
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return NotFoundError(path + ": no database file to open read-only");
  if (!S_ISREG(st.st_mode)) return FailedPreconditionError(path + " is not a regular file");
  HEVSIZE_ASSIGN_OR_RETURN(const int version, InspectSchemaVersion(path, options.busy_timeout_ms));
  if (version != kStoreSchemaVersion) {
    return FailedPreconditionError(absl::StrCat(path, " has schema version ", version, ", not this server's ",
                                                kStoreSchemaVersion,
                                                "; a read-only store does not migrate (open it read-write first)"));
  }
  auto impl = std::make_unique<Impl>(path, options);
  impl->device = st.st_dev;
  impl->inode = st.st_ino;
  HEVSIZE_RETURN_IF_ERROR(impl->OpenReaders());
  return std::unique_ptr<Store>(new Store(std::move(impl)));
}

// ---- reads ----

StatusOr<std::optional<StoredEvaluation>> Store::GetEvaluation(const std::string& key) {
  return impl_->Read("Store::GetEvaluation", [&](Connection& c) -> StatusOr<std::optional<StoredEvaluation>> {
    static const std::string sql = "SELECT " + EvaluationColumns() + " FROM evaluations WHERE key = ?1";
    Statement query(c, sql);
    query.BindText(1, key);
    if (query.Step()) return std::optional<StoredEvaluation>(ReadRow<StoredEvaluation>(query));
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
      if (query.Step()) out[i] = ReadRow<StoredEvaluation>(query);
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
    if (query.Step()) return std::optional<StoredStudy>(ReadRow<StoredStudy>(query));
    if (!query.ok()) return query.status();
    return std::optional<StoredStudy>();
  });
}

StatusOr<std::optional<Store::StudyState>> Store::GetStudyState(const std::string& id) {
  return impl_->Read("Store::GetStudyState", [&](Connection& c) -> StatusOr<std::optional<StudyState>> {
    Statement query(c, "SELECT state, last_sequence FROM studies WHERE id = ?1");
    query.BindText(1, id);
    if (query.Step()) {
      return std::optional<StudyState>(
          StudyState{static_cast<StoredStudyState>(query.ColumnInt(0)), query.ColumnInt64(1)});
    }
    if (!query.ok()) return query.status();
    return std::optional<StudyState>();
  });
}

StatusOr<std::optional<StoredStudy>> Store::FindStudyByRequestId(const std::string& owner,
                                                                 const std::string& request_id) {
  if (request_id.empty()) return std::optional<StoredStudy>();  // studies without one store NULL
  return impl_->Read("Store::FindStudyByRequestId", [&](Connection& c) -> StatusOr<std::optional<StoredStudy>> {
    static const std::string sql =
        "SELECT " + StudyColumns() + " FROM studies WHERE owner = ?1 AND request_id = ?2";  // studies_by_request
    Statement query(c, sql);
    query.BindText(1, owner);
    query.BindText(2, request_id);
    if (query.Step()) return std::optional<StoredStudy>(ReadRow<StoredStudy>(query));
    if (!query.ok()) return query.status();
    return std::optional<StoredStudy>();
  });
}

StatusOr<std::pair<std::vector<StoredStudy>, std::string>> Store::ListStudies(const StudyListing& listing) {
  using Result = std::pair<std::vector<StoredStudy>, std::string>;
  HEVSIZE_ASSIGN_OR_RETURN(const int size, ResolvePageSize(listing.page_size, 50));
  std::optional<PageToken> after;
  if (!listing.page_token.empty()) {
    HEVSIZE_ASSIGN_OR_RETURN(after, DecodePageToken(listing.page_token, kStudiesToken));
  }
  const bool of_state = listing.state != StoredStudyState::kUnspecified;
  const std::string& owner = listing.owner;
  // Newest first; (created_ms, id) < token is a keyset seek on
  // studies_by_state, studies_by_owner or studies_by_created.
  std::string sql = "SELECT " + StudyColumns() + " FROM studies WHERE 1";
  if (of_state) sql += " AND state = ?1";
  if (!owner.empty()) sql += " AND owner = ?5";
  if (after) sql += " AND (created_ms, id) < (?2, ?3)";
  sql += " ORDER BY created_ms DESC, id DESC LIMIT ?4";
  return impl_->Read("Store::ListStudies", [&](Connection& c) -> StatusOr<Result> {
    Statement query(c, sql);
    if (of_state) query.BindInt(1, static_cast<int>(listing.state));
    if (!owner.empty()) query.BindText(5, owner);
    if (after) {
      query.BindInt64(2, after->a);
      query.BindText(3, after->text);
    }
    query.BindInt(4, size + 1);  // one more row tells whether another page follows
    Result out;
    while (query.Step()) out.first.push_back(ReadRow<StoredStudy>(query));
    HEVSIZE_RETURN_IF_ERROR(query.status());
    if (static_cast<int>(out.first.size()) > size) {
      out.first.pop_back();
      const StoredStudy& last = out.first.back();
      out.second = EncodePageToken({kStudiesToken, last.created_ms, 0, last.id});
    }
    return out;
  });
}

namespace {
// The fuel ranking of ListEvaluations (order_by_fuel): OPTIMAL rows by
// objective, then every other row (+infinity; 9e999 is SQLite's spelling)
// by key: kEvaluationRankSql (store_schema.h); AliasedRankSql() is the same
// expression over the table alias e of the study listing's join.
const std::string& AliasedRankSql() {
  static const std::string sql =
      absl::StrReplaceAll(kEvaluationRankSql, {{"status", "e.status"}, {"objective", "e.objective"}});
  return sql;
}
constexpr int kOptimalStatus = static_cast<int>(StoredEvaluationStatus::kOptimal);
static_assert(kOptimalStatus == 1, "kEvaluationRankSql and the index evaluations_by_rank spell OPTIMAL as 1");

double EvaluationRank(const StoredEvaluation& e) {
  return e.status == StoredEvaluationStatus::kOptimal ? e.objective : std::numeric_limits<double>::infinity();
}
}  // namespace

StatusOr<std::pair<std::vector<StoredEvaluation>, std::string>> Store::ListEvaluations(
    const EvaluationListing& listing) {
  using Result = std::pair<std::vector<StoredEvaluation>, std::string>;
  HEVSIZE_ASSIGN_OR_RETURN(const int size, ResolvePageSize(listing.page_size, 100));
  const std::string& study_id = listing.study_id;
  const bool feasible_only = listing.feasible_only;
  const bool by_fuel = listing.order_by_fuel;
  const bool of_study = !study_id.empty();
  const char kind = of_study ? (by_fuel ? kStudyByObjectiveToken : kStudyByOrdinalToken)
                             : (by_fuel ? kAllByObjectiveToken : kAllByCreationToken);
  std::optional<PageToken> after;
  if (!listing.page_token.empty()) {
    HEVSIZE_ASSIGN_OR_RETURN(after, DecodePageToken(listing.page_token, kind));
  }

  // Parameters: ?1 study id, ?2..?4 the token's position, ?5 the limit.
  static const std::string kAliased = ColumnList<StoredEvaluation>("e");
  static const int kOrdinalColumn = ColumnCount<StoredEvaluation>();  // after the row's columns
  std::string sql;
  if (of_study) {
    sql = "SELECT " + kAliased +
          ", l.ordinal FROM study_evaluations AS l JOIN evaluations AS e ON e.key = l.key WHERE l.study_id = ?1";
    if (feasible_only) sql += absl::StrCat(" AND e.status = ", kOptimalStatus);
    if (by_fuel) {
      if (after) absl::StrAppend(&sql, " AND (", AliasedRankSql(), ", e.key, l.ordinal) > (?2, ?3, ?4)");
      // A study may reach the same design at two ordinals: the ordinal breaks the tie.
      absl::StrAppend(&sql, " ORDER BY ", AliasedRankSql(), ", e.key, l.ordinal");
    } else {
      if (after) sql += " AND l.ordinal > ?2";
      sql += " ORDER BY l.ordinal";
    }
  } else {
    sql = "SELECT " + EvaluationColumns() + ", 0 FROM evaluations WHERE 1";
    if (feasible_only) sql += absl::StrCat(" AND status = ", kOptimalStatus);
    if (by_fuel) {
      if (after) absl::StrAppend(&sql, " AND (", kEvaluationRankSql, ", key) > (?2, ?3)");
      absl::StrAppend(&sql, " ORDER BY ", kEvaluationRankSql, ", key");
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
            out.second = EncodePageToken({kind, DoubleBits(EvaluationRank(last)), last_ordinal, last.key});
            break;
          case kStudyByOrdinalToken: out.second = EncodePageToken({kind, last_ordinal, 0, ""}); break;
          case kAllByObjectiveToken:
            out.second = EncodePageToken({kind, DoubleBits(EvaluationRank(last)), 0, last.key});
            break;
          default: out.second = EncodePageToken({kind, last.created_ms, 0, last.key}); break;
        }
        break;
      }
      out.first.push_back(ReadRow<StoredEvaluation>(query));
      last_ordinal = query.ColumnInt64(kOrdinalColumn);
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
    return InvalidArgumentError(absl::StrCat("limit = ", limit, " is outside [1, ", kMaxEvents, "]"));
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
    static const std::string sql =
        absl::StrCat("SELECT ", StudyColumns(), " FROM studies WHERE state IN (",
                     static_cast<int>(StoredStudyState::kQueued), ", ", static_cast<int>(StoredStudyState::kRunning),
                     ") ORDER BY created_ms, id");
    Statement query(c, sql);
    std::vector<StoredStudy> out;
    while (query.Step()) out.push_back(ReadRow<StoredStudy>(query));
    HEVSIZE_RETURN_IF_ERROR(query.status());
    return out;
  });
}

StatusOr<std::vector<StoredRunStart>> Store::ListRunStarts(const std::string& study_id) {
  return impl_->Read("Store::ListRunStarts", [&](Connection& c) -> StatusOr<std::vector<StoredRunStart>> {
    Statement query(c,
                    "SELECT start, started_ms, pid, version, ended_ms FROM study_runs WHERE study_id = ?1 "
                    "ORDER BY start");
    query.BindText(1, study_id);
    std::vector<StoredRunStart> out;
    while (query.Step()) {
      out.push_back({query.ColumnInt(0), query.ColumnInt64(1), query.ColumnInt64(2), query.ColumnText(3),
                     query.ColumnInt64(4)});
    }
    HEVSIZE_RETURN_IF_ERROR(query.status());
    return out;
  });
}

StatusOr<std::optional<StoredCycle>> Store::GetCycle(const std::string& name) {
  return impl_->Read("Store::GetCycle", [&](Connection& c) -> StatusOr<std::optional<StoredCycle>> {
    Statement query(c, "SELECT " + CycleColumns() + " FROM cycles WHERE name = ?1");
    query.BindText(1, name);
    if (query.Step()) return std::optional<StoredCycle>(ReadRow<StoredCycle>(query));
    if (!query.ok()) return query.status();
    return std::optional<StoredCycle>();
  });
}

StatusOr<std::vector<StoredCycle>> Store::ListCycles() {
  return impl_->Read("Store::ListCycles", [&](Connection& c) -> StatusOr<std::vector<StoredCycle>> {
    Statement query(c, "SELECT " + CycleColumns() + " FROM cycles ORDER BY name");
    std::vector<StoredCycle> out;
    while (query.Step()) out.push_back(ReadRow<StoredCycle>(query));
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

StatusOr<std::map<int, std::int64_t>> Store::CountStudiesByState() {
  return impl_->Read("Store::CountStudiesByState", [&](Connection& c) -> StatusOr<std::map<int, std::int64_t>> {
    Statement query(c, "SELECT state, count(*) FROM studies GROUP BY state");
    std::map<int, std::int64_t> counts;
    while (query.Step()) counts[static_cast<int>(query.ColumnInt64(0))] = query.ColumnInt64(1);
    HEVSIZE_RETURN_IF_ERROR(query.status());
    return counts;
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

}  // namespace hevsize::server
