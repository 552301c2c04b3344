// Copyright 2026 The hevsize Authors.
//
// Unit tests of the store's schema and migrations (server/store/store_schema.h) on
// real files: a new file gets every step, a newer or foreign file is refused
// unchanged, a failing step rolls everything back, and the inspection of a
// file writes nothing.
#include "server/store/store_schema.h"


#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "server/store/sql/connection.h"
#include "server/store/sql/statement.h"
#include "server/store/store.h"
#include "tests/test_support.h"

namespace hevsize::server {
namespace {

using ::hevsize::testing::StatusIs;

bool Contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

class StoreSchemaTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::hevsize::testing::MakeTempDir();
    ASSERT_FALSE(dir_.empty()) << "mkdtemp failed";
    path_ = dir_ + "/store.db";
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::unique_ptr<sql::Connection> Open() {
    auto c = sql::Connection::Open(path_, {sql::OpenMode::kReadWriteCreate});
    EXPECT_TRUE(c.ok()) << c.status().ToString();
    return c.ok() ? std::move(c).value() : nullptr;
  }
  static int UserVersion(sql::Connection& c) {
    sql::Statement pragma(c, "PRAGMA user_version");
    return pragma.Step() ? pragma.ColumnInt(0) : -1;
  }
  static std::set<std::string> Columns(sql::Connection& c, const std::string& table) {
    sql::Statement info(c, "SELECT name FROM pragma_table_info(?1)");
    info.BindText(1, table);
    std::set<std::string> out;
    while (info.Step()) out.insert(info.ColumnText(0));
    return out;
  }

  std::string dir_;
  std::string path_;
};

TEST_F(StoreSchemaTest, ANewFileGetsEveryStep) {
  auto c = Open();
  ASSERT_NE(c, nullptr);
  ASSERT_TRUE(MigrateSchema(*c).ok());
  EXPECT_EQ(UserVersion(*c), kStoreSchemaVersion);
  EXPECT_EQ(UserVersion(*c), 6);
  const auto studies = Columns(*c, "studies");
  EXPECT_TRUE(studies.count("spec") && studies.count("spec_proto") && studies.count("result_proto"));
  EXPECT_TRUE(studies.count("owner"));
  EXPECT_EQ(studies.size(), 25u);
  const auto evaluations = Columns(*c, "evaluations");
  EXPECT_TRUE(evaluations.count("detail") && evaluations.count("detail_proto"));
  EXPECT_EQ(evaluations.size(), 18u);
  EXPECT_TRUE(c->autocommit()) << "the transaction is closed";
  ASSERT_TRUE(MigrateSchema(*c).ok()) << "a current file needs nothing";
  EXPECT_EQ(UserVersion(*c), 6);
}

TEST_F(StoreSchemaTest, StepsAreForwardOnlyScripts) {
  EXPECT_TRUE(Contains(std::string(MigrationSql(0)), "CREATE TABLE studies("));
  EXPECT_TRUE(Contains(std::string(MigrationSql(1)), "ALTER TABLE studies ADD COLUMN spec_proto BLOB;"));
  EXPECT_TRUE(Contains(std::string(MigrationSql(1)), "ALTER TABLE evaluations ADD COLUMN detail_proto BLOB;"));
  EXPECT_TRUE(Contains(std::string(MigrationSql(2)), "ALTER TABLE studies ADD COLUMN owner TEXT NOT NULL DEFAULT '';"));
  EXPECT_TRUE(Contains(std::string(MigrationSql(3)), std::string("CREATE INDEX evaluations_by_rank ON evaluations(") +
                                                         kEvaluationRankSql + ", key);"));
  EXPECT_TRUE(Contains(std::string(MigrationSql(4)),
                       "CREATE UNIQUE INDEX studies_by_request ON studies(owner, request_id);"));
  EXPECT_TRUE(Contains(std::string(MigrationSql(5)), "CREATE TABLE study_runs("));
}

// A version-5 file with a running study and its events (as a server of
// schema 5 left it) migrates to 6 in place: the study keeps its row and its
// events, the new table study_runs exists and holds no start for it, and a
// start recorded afterwards is start 1.
TEST_F(StoreSchemaTest, AVersion5FileGainsTheRunStartsTableAndKeepsEveryStudy) {
  {
    auto c = Open();
    ASSERT_NE(c, nullptr);
    std::string script;
    for (int v = 0; v < 5; ++v) script += std::string(MigrationSql(v));
    ASSERT_TRUE(c->ExecuteScript(
                     script + "PRAGMA user_version = 5;" +
                     "INSERT INTO studies(id, request_id, spec, state, phase, iteration, planned, done, cache_hits, "
                     "computed, infeasible, failed, has_best, best_key, best_objective, elapsed_s, last_sequence, "
                     "termination, message, result, created_ms, finished_ms, spec_proto, result_proto, owner) "
                     "VALUES('st-old', NULL, '', 2, 2, 0, 31, 4, 0, 4, 0, 0, 0, '', 0, 1.5, 4, '', '', '', 1000, 0, "
                     "x'0a00', NULL, 'alice');" +
                     "INSERT INTO events VALUES('st-old', 1, x'01'), ('st-old', 4, x'04');")
                    .ok());
    EXPECT_EQ(Columns(*c, "study_runs").size(), 0u) << "no such table before the step";
  }
  auto store = Store::Open(path_);
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  auto row = (*store)->GetStudy("st-old");
  ASSERT_TRUE(row.ok() && row->has_value()) << row.status().ToString();
  EXPECT_EQ((*row)->state, StoredStudyState::kRunning);
  EXPECT_EQ((*row)->done, 4);
  EXPECT_EQ((*row)->owner, "alice");
  auto events = (*store)->ListEvents("st-old", 0, 10);
  ASSERT_TRUE(events.ok());
  EXPECT_EQ(events->size(), 2u);
  auto unfinished = (*store)->ListUnfinishedStudies();
  ASSERT_TRUE(unfinished.ok());
  EXPECT_EQ(unfinished->size(), 1u);
  auto starts = (*store)->ListRunStarts("st-old");
  ASSERT_TRUE(starts.ok()) << starts.status().ToString();
  EXPECT_TRUE(starts->empty()) << "a study of schema 5 has no recorded start";
  auto first = (*store)->RecordRunStart("st-old", 4242, "0.1.0");
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  EXPECT_EQ(*first, 1);
  store->reset();
  auto c = Open();
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(UserVersion(*c), 6);
  EXPECT_EQ(Columns(*c, "study_runs"),
            (std::set<std::string>{"study_id", "start", "started_ms", "pid", "version", "ended_ms"}));
}

// Foreign keys are off during the migration (schema 5 drops the old studies
// table) and the connection's setting afterwards: on stays on, off stays off.
TEST_F(StoreSchemaTest, TheMigrationLeavesTheForeignKeySettingAsItFoundIt) {
  auto c = Open();
  ASSERT_NE(c, nullptr);
  auto foreign_keys = [&] {
    sql::Statement pragma(*c, "PRAGMA foreign_keys");
    return pragma.Step() ? pragma.ColumnInt(0) : -1;
  };
  ASSERT_TRUE(c->Execute("PRAGMA foreign_keys = ON").ok());
  ASSERT_TRUE(MigrateSchema(*c).ok());
  EXPECT_EQ(foreign_keys(), 1);
  EXPECT_EQ(UserVersion(*c), 6);

  auto other = sql::Connection::Open(dir_ + "/other.db", {sql::OpenMode::kReadWriteCreate});
  ASSERT_TRUE(other.ok()) << other.status().ToString();
  c = std::move(other).value();
  ASSERT_TRUE(c->Execute("PRAGMA foreign_keys = OFF").ok());
  ASSERT_TRUE(MigrateSchema(*c).ok());
  EXPECT_EQ(foreign_keys(), 0);
}

// A version-4 file holding an event of a study that does not exist (written
// with foreign keys off): the migration with them on refuses to commit, names
// the row and leaves the file at version 4 with the old table.
TEST_F(StoreSchemaTest, AMigrationThatFailsTheForeignKeyCheckChangesNothing) {
  auto c = Open();
  ASSERT_NE(c, nullptr);
  std::string script;
  for (int v = 0; v < 4; ++v) script += std::string(MigrationSql(v));
  ASSERT_TRUE(c->ExecuteScript(script + "PRAGMA user_version = 4;" +
                               "INSERT INTO events VALUES('st-gone', 1, x'00');")
                  .ok());
  ASSERT_TRUE(c->Execute("PRAGMA foreign_keys = ON").ok());
  const Status s = MigrateSchema(*c);
  EXPECT_THAT(s, StatusIs(StatusCode::kFailedPrecondition));
  EXPECT_TRUE(Contains(s.message(), "migration to schema version 6 failed the foreign key check: row ")) << s.message();
  EXPECT_TRUE(Contains(s.message(), " of events references a missing row of studies; nothing was changed")) << s.message();
  EXPECT_EQ(UserVersion(*c), 4);
  sql::Statement index(*c, "SELECT count(*) FROM sqlite_schema WHERE name = 'studies_by_request'");
  ASSERT_TRUE(index.Step());
  EXPECT_EQ(index.ColumnInt(0), 0) << "the step was rolled back";
  EXPECT_TRUE(c->autocommit());
}

// The fuel ranking (ListEvaluations with order_by_fuel) is a keyset scan of
// schema 4's index, in order, with no sort of its own: the query spells the
// rank as the index does. On a schema-3 file with rows, the step builds it.
TEST_F(StoreSchemaTest, TheFuelRankingReadsItsIndexWithoutSorting) {
  auto c = Open();
  std::string script;
  for (int v = 0; v < 3; ++v) script += std::string(MigrationSql(v));
  ASSERT_TRUE(c->ExecuteScript(script + "PRAGMA user_version = 3;").ok());
  ASSERT_TRUE(c->Execute("INSERT INTO models VALUES ('f', 'm', 0)").ok());
  for (int i = 0; i < 5; ++i) {
    // Rows 0 and 3 are DP_INFEASIBLE (status 3, objective 0).
    const std::string status = i % 3 == 0 ? "3" : "1", objective = i % 3 == 0 ? "0" : std::to_string(30 - i);
    ASSERT_TRUE(c->Execute("INSERT INTO evaluations VALUES ('k" + std::to_string(i) + "', 'f', 1, 1, 1, 1, 1, 1, 1, 3, " +
                           status + ", '', " + objective + ", 0, '', 0, 0, NULL)")
                    .ok());
  }
  ASSERT_TRUE(MigrateSchema(*c).ok());
  const std::string order = std::string(" ORDER BY ") + kEvaluationRankSql + ", key LIMIT 10";
  std::string plan;
  {
    sql::Statement q(*c, std::string("EXPLAIN QUERY PLAN SELECT key FROM evaluations WHERE 1 AND (") +
                             kEvaluationRankSql + ", key) > (28.5, '')" + order);
    while (q.Step()) plan += q.ColumnText(3) + "\n";
  }
  EXPECT_TRUE(Contains(plan, "INDEX evaluations_by_rank")) << plan;
  EXPECT_FALSE(Contains(plan, "TEMP B-TREE")) << plan;
  std::vector<std::string> keys;
  sql::Statement q(*c, "SELECT key FROM evaluations" + order);
  while (q.Step()) keys.push_back(q.ColumnText(0));
  // Objectives 26 (k4), 28 (k2), 29 (k1); then k0 and k3 by key.
  EXPECT_EQ(keys, (std::vector<std::string>{"k4", "k2", "k1", "k0", "k3"}));
}

TEST_F(StoreSchemaTest, ANewerVersionIsRefusedUnchanged) {
  auto c = Open();
  ASSERT_TRUE(c->Execute("PRAGMA user_version = 7").ok());
  const Status s = MigrateSchema(*c);
  EXPECT_THAT(s, StatusIs(StatusCode::kFailedPrecondition));
  EXPECT_EQ(s.message(), "schema version 7, newer than this server's 6; upgrade the server");
  EXPECT_EQ(UserVersion(*c), 7);
  EXPECT_TRUE(c->autocommit());
}

TEST_F(StoreSchemaTest, TablesWithoutAVersionAreNotAStore) {
  auto c = Open();
  ASSERT_TRUE(c->Execute("CREATE TABLE foreign_table(x)").ok());
  const Status s = MigrateSchema(*c);
  EXPECT_THAT(s, StatusIs(StatusCode::kFailedPrecondition));
  EXPECT_EQ(s.message(), "holds 1 schema objects but user_version 0: not a hevsize store");
}

TEST_F(StoreSchemaTest, AFailingStepRollsEverythingBack) {
  auto c = Open();
  // A version-1 file that (wrongly) already has a v2 column: step 1 fails.
  ASSERT_TRUE(c->ExecuteScript(std::string(MigrationSql(0)) + "ALTER TABLE studies ADD COLUMN result_proto BLOB;" +
                               "PRAGMA user_version = 1;")
                  .ok());
  const Status s = MigrateSchema(*c);
  EXPECT_FALSE(s.ok());
  EXPECT_TRUE(Contains(s.message(), "migration from schema version 1 failed")) << s.ToString();
  EXPECT_TRUE(Contains(s.message(), "duplicate column name: result_proto")) << s.ToString();
  EXPECT_EQ(UserVersion(*c), 1);
  EXPECT_EQ(Columns(*c, "studies").count("spec_proto"), 0u) << "the step's first ALTER was rolled back";
}

TEST_F(StoreSchemaTest, InspectionReadsTheVersionAndWritesNothing) {
  {
    auto c = Open();
    ASSERT_TRUE(MigrateSchema(*c).ok());
  }
  const auto before = std::filesystem::last_write_time(path_);
  auto version = InspectSchemaVersion(path_, 1000);
  ASSERT_TRUE(version.ok()) << version.status().ToString();
  EXPECT_EQ(*version, 6);
  EXPECT_FALSE(std::filesystem::exists(path_ + "-wal"));
  EXPECT_FALSE(std::filesystem::exists(path_ + "-shm"));
  EXPECT_EQ(std::filesystem::last_write_time(path_), before);

  const std::string odd = dir_ + "/odd name %?#.db";  // percent-encoded in the URI
  std::filesystem::copy_file(path_, odd);
  version = InspectSchemaVersion(odd, 1000);
  ASSERT_TRUE(version.ok()) << version.status().ToString();
  EXPECT_EQ(*version, 6);
}

TEST_F(StoreSchemaTest, InspectionOfAForeignFileIsDataLoss) {
  std::ofstream(path_) << std::string(4096, 'x');
  auto version = InspectSchemaVersion(path_, 1000);
  EXPECT_THAT(version.status(), StatusIs(StatusCode::kDataLoss));
  EXPECT_EQ(version.status().message(), path_ + " is not an SQLite database (file is not a database)");
}

}  // namespace
}  // namespace hevsize::server
