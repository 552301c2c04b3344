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
// Writes. A write validates its arguments in the caller's thread and hands
// its body to the WriteQueue, which runs it in a batch transaction on the
// writer thread. Foreign keys are enforced: an evaluation needs its model row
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
#include "server/store/store_rows.h"
#include "server/store/store_schema.h"
#include "server/store/write_queue.h"
#include "engine/common/log.h"

namespace hevsize::server {
namespace {

using sql::Connection;
using sql::ScopedOperation;
using sql::Statement;

Status AlreadyExistsError(std::string m) { return Status(StatusCode::kAlreadyExists, std::move(m)); }

// Prefixes a Status's message with "<path>: " (every error of Open names the file).
Status AtPath(const std::string& path, const Status& s) {
  if (s.ok()) return s;
  return Status(s.code(), absl::StrCat(path, ": ", s.message()));
}

// The column lists of the field tables (store_rows.h), built once.
const std::string& EvaluationColumns() {
  static const std::string columns = ColumnList<StoredEvaluation>();
  return columns;
}
const std::string& StudyColumns() {
  static const std::string columns = ColumnList<StoredStudy>();
  return columns;
}
const std::string& CycleColumns() {
  static const std::string columns = ColumnList<StoredCycle>();
  return columns;
}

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

// The advisory lock of StoreOptions::exclusive: an fd of the database file
// holding flock(LOCK_EX). It must be closed only after every SQLite
// connection of the file (closing any descriptor of a file drops the
// process's POSIX locks on it, which SQLite's are), so Impl declares it first
// and it goes last.
struct FileLock {
  int fd = -1;
  FileLock() = default;
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;
  ~FileLock() {
    if (fd >= 0) ::close(fd);
  }
  // FAILED_PRECONDITION naming the path when another holder has it.
  Status Acquire(const std::string& path) {
    fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) return FailedPreconditionError(path + " cannot be opened to lock it (" + std::strerror(errno) + ")");
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return OkStatus();
    const int error = errno;
    if (error == EWOULDBLOCK) {
      return FailedPreconditionError(path +
                                     " is in use by another process (a running hevsize-server?): stop it first, "
                                     "or work on a copy (docs/operations/backup-and-recovery.md)");
    }
    return FailedPreconditionError(path + " cannot be locked (" + std::strerror(error) + ")");
  }
};

}  // namespace

// ---------------------------------------------------------------------------
// Store::Impl: the writer connection and its queue, the reader pool
// ---------------------------------------------------------------------------

struct Store::Impl {
  Impl(std::string p, const StoreOptions& o) : path(std::move(p)), options(o) {}

  // Queues `body` on the writer thread and waits for its batch; refused
  // once the file is lost (CheckFileIdentity).
  Status Write(const char* operation, WriteQueue::Body body) ABSL_LOCKS_EXCLUDED(lost_mu) {
    {
      MutexLock lock(&lost_mu);
      if (!lost.ok()) return Status(lost.code(), absl::StrCat(operation, ": ", lost.message()));
    }
    if (writes == nullptr) return FailedPreconditionError(absl::StrCat(operation, ": this store was opened read-only"));
    return writes->Write(operation, std::move(body));
  }
  // Runs `body` on a pooled read-only connection.
  template <typename F>
  auto Read(const char* operation, F&& body) -> decltype(body(std::declval<Connection&>()));

  // Opens the read-write connection, configures it, checks and migrates.
  Status OpenWriter(bool existed);
  // Opens the options.read_connections read-only connections of the pool.
  Status OpenReaders();
  void Close();

  // Declared first, destroyed last: after every connection (FileLock).
  FileLock lock;
  const std::string path;
  const StoreOptions options;

  // The writer connection: used by Open before `writes` starts, by the
  // writer thread while it runs, and by Close after it stops.
  std::unique_ptr<Connection> writer_connection;
  std::unique_ptr<WriteQueue> writes;

  // The file's identity when opened (CheckFileIdentity); fixed after Open.
  dev_t device = 0;
  ino_t inode = 0;
  Mutex lost_mu;
  Status lost ABSL_GUARDED_BY(lost_mu);  // sticky: the file was deleted or replaced

  std::vector<std::unique_ptr<Connection>> readers;  // owns the pool; fixed after Open
  Mutex pool_mu;
  CondVar pool_cv;  // signalled when a reader is returned
  std::vector<Connection*> free_readers ABSL_GUARDED_BY(pool_mu);  // readers not in use
};

template <typename F>
auto Store::Impl::Read(const char* operation, F&& body) -> decltype(body(std::declval<Connection&>())) {
  Connection* c = nullptr;
  {
    MutexLock lock(&pool_mu);
    while (free_readers.empty()) pool_cv.Wait(&pool_mu);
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
    MutexLock lock(&pool_mu);
    free_readers.push_back(c);
  }
  pool_cv.Signal();
  return result;
}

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
