// Copyright 2026 The hevsize Authors.
#include "server/store/store_schema.h"

#include <sys/stat.h>

#include <cctype>
#include <iterator>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "engine/common/check.h"
#include "server/store/sql/statement.h"
#include "server/store/store.h"

namespace hevsize::server {
namespace {

// kMigrations[v] takes a database from user_version v to v + 1. Forward only:
// a released step is never edited; a schema change appends a step and bumps
// kStoreSchemaVersion.
//
// Indexes: every list is a keyset scan of one index (evaluations by rank,
// version 4, or by creation; studies by creation, optionally within a state); a study's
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

// Version 2: specs, results and evaluation details become serialized protos.
// The v1 TEXT columns stay (STRICT tables cannot change a column's type) and
// keep the JSON of v1 rows; new rows store '' there and the bytes here.
constexpr const char kSchemaV2[] = R"sql(
ALTER TABLE studies ADD COLUMN spec_proto BLOB;
ALTER TABLE studies ADD COLUMN result_proto BLOB;
ALTER TABLE evaluations ADD COLUMN detail_proto BLOB;
)sql";

// Version 3: a study records the NAME of the token that submitted it
// (hevsize-server --tokens); '' for studies of earlier versions and of a
// server without tokens. ListStudies filtered by owner seeks studies_by_owner.
constexpr const char kSchemaV3[] = R"sql(
ALTER TABLE studies ADD COLUMN owner TEXT NOT NULL DEFAULT '';
CREATE INDEX studies_by_owner ON studies(owner, created_ms, id);
)sql";

// Version 4: ListEvaluations by fuel ranks OPTIMAL rows by objective and puts
// every other row (objective 0: no fuel figure) after them, in key order
// (before, those zeros sorted first). The index is on that rank expression
// (kEvaluationRankSql in store.cc, spelled identically so that the planner
// uses it); the plain objective index had no other reader.
constexpr const char kSchemaV4[] = R"sql(
CREATE INDEX evaluations_by_rank ON evaluations((CASE WHEN status = 1 THEN objective ELSE 9e999 END), key);
DROP INDEX evaluations_by_objective;
)sql";

// Version 5: a request id is unique per owner, not across the store: the
// UNIQUE of studies.request_id (an inline constraint, which SQLite cannot
// drop) gives way to the index studies_by_request(owner, request_id), so the
// table is rebuilt: the documented copy, drop and rename, with the columns in
// their order (store_rows.h) and the indexes of version 3. Foreign keys are
// off around it (MigrateSchema), so dropping the old table deletes no event
// or link; every existing pair is unique because every request id was.
// Empty request ids are NULL, so studies without one never collide.
constexpr const char kSchemaV5[] = R"sql(
CREATE TABLE studies_v5(
  id TEXT PRIMARY KEY NOT NULL,
  request_id TEXT,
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
  finished_ms INTEGER NOT NULL,
  spec_proto BLOB,
  result_proto BLOB,
  owner TEXT NOT NULL DEFAULT ''
) STRICT;
INSERT INTO studies_v5 SELECT id, request_id, spec, state, phase, iteration, planned, done, cache_hits, computed,
  infeasible, failed, has_best, best_key, best_objective, elapsed_s, last_sequence, termination, message, result,
  created_ms, finished_ms, spec_proto, result_proto, owner FROM studies;
DROP TABLE studies;
ALTER TABLE studies_v5 RENAME TO studies;
CREATE INDEX studies_by_created ON studies(created_ms, id);
CREATE INDEX studies_by_state ON studies(state, created_ms, id);
CREATE INDEX studies_by_owner ON studies(owner, created_ms, id);
CREATE UNIQUE INDEX studies_by_request ON studies(owner, request_id);
)sql";

// Version 6: each start of a study's run, recorded (durably) before the run
// computes anything, with the time, the server's pid and version; ended_ms
// is set when a graceful shutdown interrupts the run (0: it never ended, the
// server died). Start-up fails, instead of replaying, a study whose run
// started --max-study-restarts times without ending (docs/design/reliability.md).
// A new table: studies of earlier versions have no run starts.
constexpr const char kSchemaV6[] = R"sql(
CREATE TABLE study_runs(
  study_id TEXT NOT NULL REFERENCES studies(id) ON DELETE CASCADE,
  start INTEGER NOT NULL,
  started_ms INTEGER NOT NULL,
  pid INTEGER NOT NULL,
  version TEXT NOT NULL,
  ended_ms INTEGER NOT NULL DEFAULT 0,
  PRIMARY KEY(study_id, start)
) STRICT, WITHOUT ROWID;
)sql";

constexpr const char* kMigrations[] = {kSchemaV1, kSchemaV2, kSchemaV3, kSchemaV4, kSchemaV5, kSchemaV6};
static_assert(std::size(kMigrations) == kStoreSchemaVersion, "one migration step per schema version");

bool FileExists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

// A file: URI for `path` (percent-encoding everything but unreserved
// characters and '/'), for the query parameters of the inspection open.
std::string FileUri(const std::string& path) {
  std::string out = path.starts_with("/") ? "file://" : "file:";
  for (const char ch : path) {
    const unsigned char u = static_cast<unsigned char>(ch);
    if (std::isalnum(u) || ch == '-' || ch == '.' || ch == '_' || ch == '~' || ch == '/') {
      out += ch;
    } else {
      absl::StrAppend(&out, "%", absl::BytesToHexString(absl::string_view(&ch, 1)));
    }
  }
  return out;
}

}  // namespace

std::string_view MigrationSql(int from_version) {
  HEVSIZE_CHECK(from_version >= 0 && from_version < kStoreSchemaVersion) << "from_version = " << from_version;
  return kMigrations[from_version];
}

StatusOr<int> InspectSchemaVersion(const std::string& path, int busy_timeout_ms) {
  // With no -wal file the database is opened immutable=1 (no locks, no shared
  // memory); with one, a previous process may have committed transactions
  // that live only in the WAL, so it is opened read-only the normal way.
  const bool has_wal = FileExists(path + "-wal");
  const std::string uri = FileUri(path) + (has_wal ? "" : "?immutable=1");
  auto opened = sql::Connection::Open(uri, {sql::OpenMode::kReadOnly, /*uri=*/true, busy_timeout_ms});
  if (!opened.ok()) {
    if (opened.status().code() == StatusCode::kDataLoss) {
      return DataLossError(absl::StrCat(path, " is not an SQLite database (", opened.status().message(), ")"));
    }
    return FailedPreconditionError(absl::StrCat(path, " cannot be opened for reading: ", opened.status().message()));
  }
  sql::Connection& c = **opened;
  sql::ScopedOperation op(c, "inspect");
  // A file that is not a database fails at the first statement (prepare
  // reads the header); a damaged one at the latest when the schema is parsed.
  auto damaged = [&](const sql::Statement& s) -> Status {
    if (s.error_kind() == sql::ErrorKind::kNotADatabase) {
      return DataLossError(absl::StrCat(path, " is not an SQLite database (", sql::SqliteErrorText(s.error_code()),
                                        ")"));
    }
    if (s.error_kind() == sql::ErrorKind::kCorrupt) {
      return DataLossError(absl::StrCat(path, " is damaged: ", s.status().message()));
    }
    return Status(s.status().code(), absl::StrCat(path, ": ", s.status().message()));
  };
  int version = 0;
  {
    sql::Statement pragma(c, "PRAGMA user_version");
    if (pragma.Step()) version = pragma.ColumnInt(0);
    if (!pragma.ok()) return damaged(pragma);
  }
  {
    sql::Statement schema(c, "SELECT count(*) FROM sqlite_schema");
    if (!schema.Run().ok()) return damaged(schema);
  }
  return version;
}

namespace {

// Rewrites the rows of `table` whose `proto_column` is NULL from their legacy
// `json_column` with `convert`, keyed by `key_column`. Rows are read first,
// then updated (no update under an open SELECT). The JSON stays, untouched;
// a failed conversion leaves the row as it is.
Status UpgradeLegacyRows(sql::Connection& c, const char* table, const char* key_column, const char* json_column,
                         const char* proto_column,
                         const std::function<StatusOr<std::string>(const std::string&)>& convert) {
  if (!convert) return OkStatus();
  std::vector<std::pair<std::string, std::string>> rows;
  {
    sql::Statement select(c, absl::StrCat("SELECT ", key_column, ", ", json_column, " FROM ", table, " WHERE ",
                                          proto_column, " IS NULL"));
    while (select.Step()) rows.emplace_back(select.ColumnText(0), select.ColumnText(1));
    HEVSIZE_RETURN_IF_ERROR(select.status());
  }
  for (const auto& [key, json] : rows) {
    const StatusOr<std::string> bytes = convert(json);
    if (!bytes.ok()) continue;  // stays legacy; readers fall back to the JSON
    sql::Statement update(
        c, absl::StrCat("UPDATE ", table, " SET ", proto_column, " = ?1 WHERE ", key_column, " = ?2"));
    update.BindBlob(1, *bytes);
    update.BindText(2, key);
    HEVSIZE_RETURN_IF_ERROR(update.Run());
  }
  return OkStatus();
}

// MigrateSchema's transaction; `check_foreign_keys`: run foreign_key_check
// before the commit (the connection had them on, MigrateSchema turned them off).
Status MigrateInOneTransaction(sql::Connection& c, const LegacyRowUpgrade& upgrade, bool check_foreign_keys) {
  HEVSIZE_RETURN_IF_ERROR(c.Execute("BEGIN IMMEDIATE"));
  int version = 0;
  {
    sql::Statement pragma(c, "PRAGMA user_version");
    if (pragma.Step()) version = pragma.ColumnInt(0);
    HEVSIZE_RETURN_IF_ERROR(pragma.status());
  }
  // Checked under the write lock: an inspection may have seen a stale header
  // (transactions still in the WAL) or another process may have migrated
  // since.
  if (version > kStoreSchemaVersion) {
    (void)c.Execute("ROLLBACK");
    return FailedPreconditionError(absl::StrCat("schema version ", version, ", newer than this server's ",
                                                kStoreSchemaVersion, "; upgrade the server"));
  }
  if (version == 0) {
    sql::Statement tables(c, "SELECT count(*) FROM sqlite_schema");
    int count = 0;
    if (tables.Step()) count = tables.ColumnInt(0);
    HEVSIZE_RETURN_IF_ERROR(tables.status());
    if (count > 0) {
      (void)c.Execute("ROLLBACK");
      return FailedPreconditionError(
          absl::StrCat("holds ", count, " schema objects but user_version 0: not a hevsize store"));
    }
  }
  for (int v = version; v < kStoreSchemaVersion; ++v) {
    const Status s = c.ExecuteScript(kMigrations[v]);
    if (!s.ok()) {
      (void)c.Execute("ROLLBACK");
      return Status(s.code(), absl::StrCat("migration from schema version ", v, " failed: ", s.message()));
    }
    if (v == 1) {  // schema 1 -> 2: the JSON of existing rows becomes proto bytes where it converts
      Status u = UpgradeLegacyRows(c, "studies", "id", "spec", "spec_proto", upgrade.spec);
      if (u.ok()) u = UpgradeLegacyRows(c, "evaluations", "key", "detail", "detail_proto", upgrade.detail);
      if (!u.ok()) {
        (void)c.Execute("ROLLBACK");
        return Status(u.code(), absl::StrCat("upgrading the rows of schema version 1 failed: ", u.message()));
      }
    }
  }
  if (version != kStoreSchemaVersion && check_foreign_keys) {
    sql::Statement check(c, "PRAGMA foreign_key_check");
    if (check.Step()) {
      const std::string problem = absl::StrCat("row ", check.ColumnInt64(1), " of ", check.ColumnText(0),
                                               " references a missing row of ", check.ColumnText(2));
      (void)c.Execute("ROLLBACK");
      return FailedPreconditionError(
          absl::StrCat("migration to schema version ", kStoreSchemaVersion, " failed the foreign key check: ", problem,
                       "; nothing was changed (restore the backup, docs/operations/backup-and-recovery.md)"));
    }
    if (!check.ok()) {
      const Status s = check.status();
      (void)c.Execute("ROLLBACK");
      return s;
    }
  }
  if (version != kStoreSchemaVersion) {
    HEVSIZE_RETURN_IF_ERROR(c.Execute(absl::StrCat("PRAGMA user_version = ", kStoreSchemaVersion)));
  }
  const Status commit = c.Execute("COMMIT");
  if (!commit.ok() && !c.autocommit()) (void)c.Execute("ROLLBACK");
  return commit;
}

}  // namespace

Status MigrateSchema(sql::Connection& c, const LegacyRowUpgrade& upgrade) {
  // A step that rebuilds a table (version 5) drops the old one, which with
  // foreign keys on would delete the rows that reference it (ON DELETE
  // CASCADE). PRAGMA foreign_keys does nothing inside a transaction, so they
  // are turned off around it, checked before the commit and turned back on:
  // SQLite's procedure for schema changes ALTER TABLE cannot make.
  bool foreign_keys = false;
  {
    sql::Statement pragma(c, "PRAGMA foreign_keys");
    if (pragma.Step()) foreign_keys = pragma.ColumnInt(0) != 0;
    HEVSIZE_RETURN_IF_ERROR(pragma.status());
  }
  if (foreign_keys) HEVSIZE_RETURN_IF_ERROR(c.Execute("PRAGMA foreign_keys = OFF"));
  Status s = MigrateInOneTransaction(c, upgrade, foreign_keys);
  if (foreign_keys) {
    const Status on = c.Execute("PRAGMA foreign_keys = ON");
    if (s.ok()) s = on;
  }
  return s;
}

}  // namespace hevsize::server
