// Copyright 2026 The hevsize Authors.
//
// The store's schema and its forward-only migrations (tables: store.h). The
// schema version lives in PRAGMA user_version; kStoreSchemaVersion (store.h)
// is the version this build writes. A released migration step is never
// edited: a schema change appends a step and bumps kStoreSchemaVersion.
//
// Thread safety: functions of one connection, used by one thread at a time.
#ifndef HEVSIZE_SERVER_STORE_STORE_SCHEMA_H_
#define HEVSIZE_SERVER_STORE_STORE_SCHEMA_H_

#include <string>
#include <string_view>

#include "engine/common/status.h"
#include "server/store/sql/connection.h"
#include "server/store/store.h"

namespace hevsize::server {

// The fuel rank of an evaluations row, as ListEvaluations orders by it
// (order_by_fuel): the objective of an OPTIMAL row (status 1), +infinity
// (9e999) for any other. Schema 4's index evaluations_by_rank is on
// (this, key); a query must spell it exactly so for SQLite to use the index.
inline constexpr char kEvaluationRankSql[] = "(CASE WHEN status = 1 THEN objective ELSE 9e999 END)";

// The SQL script that takes a database from user_version `from_version` to
// from_version + 1, for from_version in [0, kStoreSchemaVersion).
std::string_view MigrationSql(int from_version);

// Reads the schema version of the existing database file `path` without
// changing anything on disk: no -wal, -shm or journal is created and nothing
// is written (with a -wal file beside it SQLite may create the missing -shm,
// as any open does). Errors: DATA_LOSS "<path> is not an SQLite database
// (...)" or "<path> is damaged: ...", FAILED_PRECONDITION when it cannot be
// opened for reading.
StatusOr<int> InspectSchemaVersion(const std::string& path, int busy_timeout_ms);

// On a read-write connection outside any transaction: in one BEGIN
// IMMEDIATE ... COMMIT, reads user_version and applies every missing step up
// to kStoreSchemaVersion. FAILED_PRECONDITION (nothing changed) for a newer
// version ("schema version N, newer than this server's M; upgrade the
// server") or for a database with tables but user_version 0 ("not a hevsize
// store"); a failing step names its version and rolls everything back.
// Migrating from schema 1 also applies `upgrade` to the schema-1 rows (see
// LegacyRowUpgrade in store.h), in the same transaction. Foreign keys are
// off during the migration (a rebuilt table's old copy is dropped without
// cascading) and back to the connection's setting after it; with them on, a
// migration whose result fails PRAGMA foreign_key_check is rolled back
// (FAILED_PRECONDITION naming the row).
Status MigrateSchema(sql::Connection& connection, const LegacyRowUpgrade& upgrade = {});

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_STORE_STORE_SCHEMA_H_
