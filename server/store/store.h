// Copyright 2026 The hevsize Authors.
//
// The durable store of the sizing server: SQLite in WAL mode with
// synchronous=FULL and foreign keys, the schema version in PRAGMA
// user_version with forward-only migrations (store_schema.h). It includes
// no SQLite header: only the SQL layer (server/store/sql/) does.
//
// Concurrency: one writer thread owns the only read-write connection and
// commits queued writes in batches (BEGIN IMMEDIATE ... COMMIT); a write call
// blocks until its batch is durable and returns that batch's status. Reads
// use a small pool of read-only connections and never wait for the writer
// (WAL). No "database is locked" reaches a caller: busy_timeout covers the
// rare checkpoint contention.
//
// Tables (the SQL: the migrations in store_schema.cc)
//   models(fingerprint PK, description, created_ms)
//   evaluations(key PK, fingerprint FK, ...)     one StoredEvaluation
//   studies(id PK, request_id, ..., owner)       one StoredStudy; (owner, request_id) unique
//   study_evaluations(study_id FK, ordinal, key FK, cache_hit, PK(study_id, ordinal))
//   events(study_id FK, sequence, payload, PK(study_id, sequence))
//   cycles(name PK, ...)                         one StoredCycle
//   study_runs(study_id FK, start, started_ms, pid, version, ended_ms,
//              PK(study_id, start))              one StoredRunStart (schema 6)
// The columns of the three row tables, their names, order and codec, are
// listed once, by the field tables VisitColumns (store_rows.h): the column
// lists of SELECT and INSERT, the binding and reading of a row and the
// progress UPDATE are generated from them, and a test holds them equal to
// the columns that the migrations create. States, phases, terminations and
// statuses are the Stored* enums below: INTEGER columns hold their values,
// studies.termination their names (StoredTerminationName; '' for
// kUnspecified).
// Indexes (schema 5): evaluations_by_rank(kEvaluationRankSql, key; the
// expression is in store_schema.h) and evaluations_by_created(created_ms,
// key); studies_by_created(created_ms, id), studies_by_state(state,
// created_ms, id) and studies_by_owner(owner, created_ms, id). Every list is
// a keyset scan of one of them; a study's evaluations and events are
// prefixes of their primary keys. studies_by_request(owner, request_id) is
// UNIQUE: the idempotency key of SubmitStudy (NULL request ids, stored for
// '', never collide).
// A study's progress columns are updated in the same transaction as each of
// its evaluations and events, so reading a study is O(1) at any size;
// deleting a study never deletes shared evaluation rows.
//
// Schema versions. 1: specs, results and evaluation details as JSON text
// (columns spec, result, detail). 2: they are serialized protobuf messages in
// the nullable BLOB columns spec_proto, result_proto and detail_proto, added
// by ALTER TABLE, so a v1 file migrates in place and keeps every row. The
// store never parses these bytes (it includes no protobuf header). A row
// written by version 1 has NULL there (read as empty bytes) and keeps its
// JSON text, exposed read-only as legacy_*_json; rows written since store ''
// in the text columns. 3: studies.owner (TEXT NOT NULL DEFAULT '', the token
// NAME that submitted the study) and the index studies_by_owner(owner,
// created_ms, id); rows of earlier versions get ''. 4: the index
// evaluations_by_rank on (kEvaluationRankSql, key), the fuel rank that
// ListEvaluations orders by (order_by_fuel): an OPTIMAL row's objective, any
// other row after every OPTIMAL one, in key order (before, their objective 0
// sorted them first); it replaces evaluations_by_objective. No column
// changed, so a v3 file migrates by building the index. 5: a request id is
// unique per owner: the UNIQUE constraint of studies.request_id becomes the
// unique index studies_by_request(owner, request_id). SQLite cannot drop a
// column constraint, so the studies table is rebuilt (copied, the old one
// dropped with foreign keys off, renamed) keeping every row, column and
// index. 6: the table study_runs, one row per start of a study's run
// (RecordRunStart, RecordRunEnd); a new table, so a v5 file migrates by
// creating it and every study keeps its row (with no run starts).
//
// Thread safety: every method is safe for concurrent use without external
// synchronization.
#ifndef HEVSIZE_SERVER_STORE_STORE_H_
#define HEVSIZE_SERVER_STORE_STORE_H_

#include <cstdint>
#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/common/status.h"
#include "engine/powertrain/design_variables.h"

namespace hevsize::server {

inline constexpr int kStoreSchemaVersion = 6;

// The codes that the rows hold. Their values are those of the hevsize.v1
// enums of the same names (StudyState, StudyPhase, StudyTermination,
// EvaluationStatus), which the store cannot include; the seams that convert
// (server/evaluation/evaluation_cache.h, server/study/study_record.h) check
// that every enumerator agrees. A row read back keeps any stored number,
// named or not.
enum class StoredStudyState : int {
  kUnspecified = 0,
  kQueued = 1,
  kRunning = 2,
  kSucceeded = 3,
  kFailed = 4,
  kCancelled = 5,
};
enum class StoredStudyPhase : int {
  kUnspecified = 0,
  kBaseline = 1,
  kDoe = 2,
  kOptimizer = 3,
  kFinalCheck = 4,
};
enum class StoredTermination : int {
  kUnspecified = 0,  // not finished, or failed before the optimizer
  kConverged = 1,
  kStalled = 2,
  kIterationLimit = 3,
  kEvaluationLimit = 4,
  kDoeOnly = 5,
  kNoFeasiblePoint = 6,
  kCancelled = 7,
  kOptimizerFailed = 8,
  kNoImprovement = 9,
};
enum class StoredEvaluationStatus : int {
  kUnspecified = 0,
  kOptimal = 1,
  kPerformanceInfeasible = 2,
  kDpInfeasible = 3,
  kFailed = 4,
};

// The enumerator names of the hevsize.v1 enums ("STUDY_STATE_RUNNING",
// "STUDY_TERMINATION_CONVERGED", "EVALUATION_STATUS_OPTIMAL", ...; each
// kUnspecified is "..._UNSPECIFIED"); "" for a number that no enumerator has.
// The Parse functions take exactly these names; nullopt for any other text.
// (Defined with the row codec, store_rows.cc.)
std::string_view StoredStudyStateName(StoredStudyState state);
std::string_view StoredStudyPhaseName(StoredStudyPhase phase);
std::string_view StoredTerminationName(StoredTermination termination);
std::string_view StoredEvaluationStatusName(StoredEvaluationStatus status);
std::optional<StoredStudyState> ParseStoredStudyState(std::string_view name);
std::optional<StoredStudyPhase> ParseStoredStudyPhase(std::string_view name);
std::optional<StoredTermination> ParseStoredTermination(std::string_view name);
std::optional<StoredEvaluationStatus> ParseStoredEvaluationStatus(std::string_view name);

// The evaluations row; its columns: VisitColumns (store_rows.h).
struct StoredEvaluation {
  std::string key;          // 64 hex chars (SHA-256 of fingerprint and variable bits)
  std::string fingerprint;  // 64 hex chars
  engine::DesignVariables design;  // one column per variable, named as DesignVariableInfos()
  StoredEvaluationStatus status = StoredEvaluationStatus::kUnspecified;
  std::string message;
  double objective = 0;     // weighted L/100 km
  double fuel_g = 0;
  // Serialized proto bytes (detail_proto; may contain NUL): per-cycle
  // figures and constraint values. Empty for rows written by schema v1.
  std::string detail;
  // Rows written by schema v1 only: the old `detail` TEXT column (JSON).
  // Read-only: writes ignore it and store ''.
  std::string legacy_detail_json;
  double compute_s = 0;
  std::int64_t created_ms = 0;  // 0 in a write: now
};

// The studies row; its columns: VisitColumns (store_rows.h). Progress
// fields mirror hevsize.v1.StudyProgress.
struct StoredStudy {
  std::string id;
  std::string request_id;   // may be empty (stored as NULL)
  // Serialized hevsize.v1.StudySpec (spec_proto; may contain NUL). Empty for
  // rows written by schema v1.
  std::string spec;
  // Rows written by schema v1 only: the old `spec` TEXT column (engine JSON).
  // Read-only: writes ignore it and store ''.
  std::string legacy_spec_json;
  StoredStudyState state = StoredStudyState::kUnspecified;
  StoredStudyPhase phase = StoredStudyPhase::kUnspecified;
  int iteration = 0;
  int planned = 0;
  int done = 0;
  int cache_hits = 0;
  int computed = 0;
  int infeasible = 0;
  int failed = 0;
  bool has_best = false;
  std::string best_key;
  double best_objective = 0;
  double elapsed_s = 0;
  std::int64_t last_sequence = 0;
  // Stored as its name ('' for kUnspecified). v1 rows hold the engine's
  // short names ("CONVERGED"), which read as the same enumerator; "FAILED",
  // which v1 wrote for a study that never ran, and any other text read as
  // kUnspecified. (Only unfinished studies are ever written again, and their
  // termination is '' in every version.)
  StoredTermination termination = StoredTermination::kUnspecified;
  std::string message;
  // Serialized hevsize.v1.StudyResult (result_proto; may contain NUL). Empty
  // until the study finishes, and for rows written by schema v1.
  std::string result;
  // Rows written by schema v1 only: the old `result` TEXT column (JSON).
  // Read-only: writes ignore it (and store '' for new rows).
  std::string legacy_result_json;
  std::int64_t created_ms = 0;  // 0 in InsertStudy: now
  std::int64_t finished_ms = 0;
  // The token NAME that submitted the study (schema 3); '' without tokens
  // and for older rows. Written by InsertStudy only.
  std::string owner;
};

struct StoredEvent {
  std::int64_t sequence = 0;
  std::string payload;      // serialized hevsize.v1.StudyEvent
};

// One start of a study's run (study_runs, schema 6).
struct StoredRunStart {
  int start = 0;                // 1, 2, ... per study
  std::int64_t started_ms = 0;  // Unix ms
  std::int64_t pid = 0;         // the server process that started it
  std::string version;          // that server's version (hevsize::kVersion)
  // When a graceful shutdown interrupted the run (RecordRunEnd); 0: the run
  // never ended: it is running, or its server died.
  std::int64_t ended_ms = 0;
};

// The cycles row; its columns: VisitColumns (store_rows.h).
struct StoredCycle {
  std::string name;
  std::string source;       // "uploaded"
  std::string csv;
  std::string content_hash;
  std::int64_t created_ms = 0;  // 0 in PutCycle: now
};

// What ListEvaluations lists, in which order, and which page of it. Every
// member has an initializer, so that a designated initializer may leave any
// out ({.study_id = id, .order_by_fuel = true}) without a
// -Wmissing-field-initializers warning.
struct EvaluationListing {
  // The evaluations of this study, in ordinal order; empty: every stored
  // evaluation, in creation order (created_ms, then key). NOT_FOUND for a
  // study that does not exist.
  std::string study_id{};
  // Only OPTIMAL rows.
  bool feasible_only = false;
  // By fuel rank instead (kEvaluationRankSql, store_schema.h): OPTIMAL rows
  // by objective, then every other row; ties by key, then (a study that
  // reached one design twice) by ordinal.
  bool order_by_fuel = false;
  int page_size = 0;         // 0: 100; else [1, 1000]
  std::string page_token{};  // '': the first page; else the token of the page before (same study and order)
};

// What ListStudies lists (newest first) and which page of it (initializers:
// as EvaluationListing).
struct StudyListing {
  StoredStudyState state = StoredStudyState::kUnspecified;  // kUnspecified: every state
  std::string owner{};       // '': every owner's studies
  int page_size = 0;         // 0: 50; else [1, 1000]
  std::string page_token{};  // '': the first page; else the token of the page before
};

// Converters of the JSON that schema-1 rows hold into the bytes schema 2
// stores, supplied by the server (the store knows no protobuf). The migration
// from schema 1 to 2 applies them once, inside its transaction, to every row
// whose proto column is still NULL; a row whose converter fails (or with no
// converter) is read from its legacy JSON (legacy_*_json) as before. The JSON
// itself is never changed or deleted.
struct LegacyRowUpgrade {
  // studies.spec (engine-form StudySpec JSON) -> serialized hevsize.v1.StudySpec
  std::function<StatusOr<std::string>(const std::string& spec_json)> spec;
  // evaluations.detail (JSON) -> serialized hevsize.v1.EvaluationDetail
  std::function<StatusOr<std::string>(const std::string& detail_json)> detail;
};

struct StoreOptions {
  int read_connections = 4;      // [1, 64]
  int max_batch = 256;           // writes per transaction, [1, 100000]
  int busy_timeout_ms = 5000;
  // > 0: the database may grow to at most this many pages (PRAGMA
  // max_page_count on the writer, set after the schema's migration; a value
  // below the file's size then is that size); a write beyond it fails as on
  // a full disk (RESOURCE_EXHAUSTED, see DiskFullSentence). 0 (the default):
  // SQLite's own limit, i.e. the disk's free space. The tests use it to make
  // a full disk deterministic.
  std::int64_t max_page_count = 0;
  LegacyRowUpgrade legacy_upgrade;  // default: none (legacy rows stay JSON)
  // Called on the writer thread after each write batch (WriteQueue::
  // CommitObserver: seconds, writes, committed); default: none. Metrics.
  std::function<void(double seconds, std::size_t writes, bool committed)> on_commit;
  // Hold an advisory lock (flock LOCK_EX) on the database file while open,
  // so that a second exclusive Store on it, in this process or another,
  // fails at once with FAILED_PRECONDITION "<path> is in use by another
  // process (a running hevsize-server?) ...". The server and the offline
  // `hevsize-server admin` set it (docs/operations/backup-and-recovery.md);
  // the kernel releases it when the process dies. Default: off.
  bool exclusive = false;
};

// The sentence of a store error that a full disk caused, naming the disk by
// the database path: "the disk holding /var/lib/hevsize/db.sqlite is full
// (SQLITE_FULL)"; "" for any other status. Such an error is
// RESOURCE_EXHAUSTED and its message holds this sentence after the
// operation's name (server/store/sql/connection.h); the service passes the
// sentence on to clients (the rest of the message is for the log). See
// docs/reference/errors.md and docs/operations/troubleshooting.md.
std::string DiskFullSentence(const Status& status);

class Store {
 public:
  // Opens (creating the file and schema if absent) and migrates forward.
  // Errors, the file left untouched: a newer schema version than
  // kStoreSchemaVersion (FAILED_PRECONDITION naming both versions), a file
  // that is not an SQLite database (DATA_LOSS naming the path), a read-only
  // file or directory (FAILED_PRECONDITION "... is read-only"), a failed
  // integrity check on open (DATA_LOSS). ":memory:" is not supported (readers
  // need the file); use a temporary file.
  static StatusOr<std::unique_ptr<Store>> Open(const std::string& path, const StoreOptions& options = {});
  // A read-only store on a database that another Store (the server's, in
  // this process or another) writes: `options.read_connections` read-only
  // connections and no writer thread; it never migrates, checks or
  // checkpoints the file. The dashboard (server/http/http_server.h) reads
  // through one so that its reads never queue behind the gRPC service's
  // (they share no connection) and never block the writer (WAL). Every
  // write method returns FAILED_PRECONDITION "<operation>: this store was
  // opened read-only". Errors: a missing file (NOT_FOUND naming the path),
  // a schema version other than kStoreSchemaVersion (FAILED_PRECONDITION
  // naming both: open the read-write Store first, it migrates), a file that
  // is not an SQLite database (DATA_LOSS). options.on_commit,
  // legacy_upgrade and max_batch are not used.
  static StatusOr<std::unique_ptr<Store>> OpenReadOnly(const std::string& path, const StoreOptions& options = {});
  ~Store();  // drains pending writes, stops the writer, closes every connection
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  const std::string& path() const;

  // OK while path() is still the file this store opened (same device and
  // inode). Otherwise FAILED_PRECONDITION "the database file ... was deleted
  // while open" / "... was replaced while open (device:inode a:b -> c:d)",
  // and from then on every write fails with that status (sticky): nothing is
  // written into a file that no longer has the path. The server polls it
  // (server/app/coordinator.h). Reads keep working on the opened file.
  Status CheckFileIdentity();

  // ---- reads ----
  StatusOr<std::optional<StoredEvaluation>> GetEvaluation(const std::string& key);
  // One entry per key, same order; nullopt where absent.
  StatusOr<std::vector<std::optional<StoredEvaluation>>> GetEvaluations(const std::vector<std::string>& keys);
  StatusOr<std::optional<StoredStudy>> GetStudy(const std::string& id);
  // A study's state and last event sequence only (no spec or result bytes:
  // a finished study's result can be megabytes), for callers that poll.
  struct StudyState {
    StoredStudyState state = StoredStudyState::kUnspecified;
    std::int64_t last_sequence = 0;
  };
  StatusOr<std::optional<StudyState>> GetStudyState(const std::string& id);
  // The study that `owner` (StoredStudy::owner) submitted with `request_id`;
  // nullopt when there is none or request_id is empty. A request id is
  // unique per owner only: another owner's study with the same id is never
  // found.
  StatusOr<std::optional<StoredStudy>> FindStudyByRequestId(const std::string& owner, const std::string& request_id);
  // A page of studies, newest first (created_ms desc, id desc), and the
  // token of the next page (opaque; empty after the last page).
  // INVALID_ARGUMENT for a page size or token out of range.
  StatusOr<std::pair<std::vector<StoredStudy>, std::string>> ListStudies(const StudyListing& listing = {});
  // A page of evaluations (see EvaluationListing) and the token of the next
  // page (opaque; empty after the last page). INVALID_ARGUMENT for a page
  // size out of range or a token of another listing.
  StatusOr<std::pair<std::vector<StoredEvaluation>, std::string>> ListEvaluations(
      const EvaluationListing& listing = {});
  // Events with sequence > after, ascending, at most `limit`.
  StatusOr<std::vector<StoredEvent>> ListEvents(const std::string& study_id, std::int64_t after, int limit);
  // Studies in state QUEUED or RUNNING, oldest first (for restart replay).
  StatusOr<std::vector<StoredStudy>> ListUnfinishedStudies();
  // The starts of a study's run, oldest first (empty for a study that never
  // ran, a missing study, and studies of schema versions before 6).
  StatusOr<std::vector<StoredRunStart>> ListRunStarts(const std::string& study_id);
  StatusOr<std::optional<StoredCycle>> GetCycle(const std::string& name);
  StatusOr<std::vector<StoredCycle>> ListCycles();
  StatusOr<std::int64_t> CountEvaluations();
  // StoredStudyState value (= hevsize.v1.StudyState number) -> stored
  // studies in that state (states with no study are absent). Numbers, for
  // the metrics, which know no store type.
  StatusOr<std::map<int, std::int64_t>> CountStudiesByState();
  // PRAGMA integrity_check == "ok".
  StatusOr<bool> IntegrityCheck();

  // ---- writes (batched by the writer thread) ----
  Status PutModel(const std::string& fingerprint, const std::string& description);
  // Inserts the study; ALREADY_EXISTS when its id is taken or its owner has
  // a study with its (non-empty) request_id ("request_id '<r>' is taken by
  // study '<id>'").
  Status InsertStudy(const StoredStudy& study);
  // Stores the evaluation unless its key exists (the stored row wins: a
  // finished evaluation is never overwritten), links it to the study at
  // `ordinal` (ignored if that link exists), updates the study's progress
  // columns from `progress` (the fields marked progress in the field table,
  // store_rows.h: every field except id, request_id, spec, created_ms, owner
  // and the legacy_* fields; `result` included; NOT_FOUND when no study has
  // progress.id) and appends `event` at progress.last_sequence (ignored if
  // that sequence exists): all in one transaction.
  Status RecordStudyEvaluation(const StoredEvaluation& evaluation, int ordinal, bool cache_hit,
                               const StoredStudy& progress, const StoredEvent& event);
  // Updates the progress/state columns (as above) and appends `event` when
  // its sequence > 0.
  Status UpdateStudy(const StoredStudy& progress, const StoredEvent& event);
  // Records one more start of the study's run (start = the number of its
  // earlier starts + 1, started_ms = now, `pid`, `version`) and returns that
  // number; durable when it returns (the write is committed). NOT_FOUND when
  // no study has `study_id`.
  StatusOr<int> RecordRunStart(const std::string& study_id, std::int64_t pid, const std::string& version);
  // Marks that start ended (ended_ms = now): a graceful shutdown interrupted
  // it. NOT_FOUND when the study has no such start.
  Status RecordRunEnd(const std::string& study_id, int start);
  // Stores an evaluation outside any study (unless the key exists).
  Status PutEvaluation(const StoredEvaluation& evaluation);
  // ALREADY_EXISTS when the name holds a different content hash; OK when
  // identical.
  Status PutCycle(const StoredCycle& cycle);

 private:
  struct Impl;
  explicit Store(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_STORE_STORE_H_
