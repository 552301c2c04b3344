// Copyright 2026 The hevsize Authors.
//
// Unit tests of the SQL layer's connection (server/store/sql/connection.h): opening
// modes, error codes and messages, scripts, the operation name. Real files in
// a fresh temporary directory; the test includes no sqlite3.h (result codes
// are written as their documented numbers, https://sqlite.org/rescode.html).
#include "server/store/sql/connection.h"


#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "server/store/sql/statement.h"
#include "tests/test_support.h"

namespace hevsize::server::sql {
namespace {

using ::hevsize::testing::StatusIs;

bool Contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

class ConnectionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::hevsize::testing::MakeTempDir();
    ASSERT_FALSE(dir_.empty()) << "mkdtemp failed";
    path_ = dir_ + "/db.sqlite";
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::unique_ptr<Connection> OpenOrDie(OpenMode mode = OpenMode::kReadWriteCreate) {
    auto c = Connection::Open(path_, {mode});
    EXPECT_TRUE(c.ok()) << c.status().ToString();
    return c.ok() ? std::move(c).value() : nullptr;
  }

  std::string dir_;
  std::string path_;
};

TEST(StatusCodeForSqliteTest, OneMeaningPerCode) {
  EXPECT_EQ(StatusCodeForSqlite(2067), StatusCode::kAlreadyExists);  // SQLITE_CONSTRAINT_UNIQUE
  EXPECT_EQ(StatusCodeForSqlite(1555), StatusCode::kAlreadyExists);  // SQLITE_CONSTRAINT_PRIMARYKEY
  EXPECT_EQ(StatusCodeForSqlite(787), StatusCode::kNotFound);        // SQLITE_CONSTRAINT_FOREIGNKEY
  EXPECT_EQ(StatusCodeForSqlite(1299), StatusCode::kInternal);       // SQLITE_CONSTRAINT_NOTNULL: a bug
  EXPECT_EQ(StatusCodeForSqlite(11), StatusCode::kDataLoss);         // SQLITE_CORRUPT
  EXPECT_EQ(StatusCodeForSqlite(26), StatusCode::kDataLoss);         // SQLITE_NOTADB
  EXPECT_EQ(StatusCodeForSqlite(13), StatusCode::kResourceExhausted);  // SQLITE_FULL: disk full, not UNAVAILABLE
  EXPECT_EQ(StatusCodeForSqlite(10), StatusCode::kUnavailable);      // SQLITE_IOERR
  EXPECT_EQ(StatusCodeForSqlite(1546), StatusCode::kUnavailable);    // SQLITE_IOERR_FSYNC
  EXPECT_EQ(StatusCodeForSqlite(5), StatusCode::kUnavailable);       // SQLITE_BUSY
  EXPECT_EQ(StatusCodeForSqlite(7), StatusCode::kUnavailable);       // SQLITE_NOMEM
  EXPECT_EQ(StatusCodeForSqlite(9), StatusCode::kCancelled);         // SQLITE_INTERRUPT
  EXPECT_EQ(StatusCodeForSqlite(8), StatusCode::kFailedPrecondition);   // SQLITE_READONLY
  EXPECT_EQ(StatusCodeForSqlite(14), StatusCode::kFailedPrecondition);  // SQLITE_CANTOPEN
  EXPECT_EQ(StatusCodeForSqlite(18), StatusCode::kInvalidArgument);     // SQLITE_TOOBIG
  EXPECT_EQ(StatusCodeForSqlite(1), StatusCode::kInternal);             // SQLITE_ERROR
  EXPECT_EQ(SqliteErrorText(26), "file is not a database");
}

TEST_F(ConnectionTest, CreatesAFileAndRunsStatementsAndScripts) {
  auto c = OpenOrDie();
  ASSERT_NE(c, nullptr);
  EXPECT_TRUE(std::filesystem::exists(path_));
  EXPECT_TRUE(c->autocommit());
  ASSERT_TRUE(c->ExecuteScript("CREATE TABLE t(x INTEGER) STRICT; INSERT INTO t VALUES(1), (2);").ok());
  ASSERT_TRUE(c->Execute("BEGIN").ok());
  EXPECT_FALSE(c->autocommit());
  ASSERT_TRUE(c->Execute("INSERT INTO t VALUES(3)").ok());
  ASSERT_TRUE(c->Execute("COMMIT").ok());
  EXPECT_TRUE(c->autocommit());
  Statement count(*c, "SELECT count(*), sum(x) FROM t");
  ASSERT_TRUE(count.Step());
  EXPECT_EQ(count.ColumnInt(0), 3);
  EXPECT_EQ(count.ColumnInt64(1), 6);
}

TEST_F(ConnectionTest, ReadOnlyOpenOfAMissingFileIsFailedPrecondition) {
  auto c = Connection::Open(path_, {OpenMode::kReadOnly});
  ASSERT_FALSE(c.ok());
  EXPECT_THAT(c.status(), StatusIs(StatusCode::kFailedPrecondition)) << c.status().ToString();
  EXPECT_TRUE(Contains(c.status().message(), "cannot open")) << c.status().ToString();
  EXPECT_TRUE(Contains(c.status().message(), "[sqlite code 14]")) << c.status().ToString();
  EXPECT_FALSE(std::filesystem::exists(path_));
}

TEST_F(ConnectionTest, WritingThroughAReadOnlyConnectionIsFailedPrecondition) {
  { ASSERT_TRUE(OpenOrDie()->Execute("CREATE TABLE t(x)").ok()); }
  auto c = OpenOrDie(OpenMode::kReadOnly);
  ASSERT_NE(c, nullptr);
  const Status s = c->Execute("INSERT INTO t VALUES(1)");
  EXPECT_THAT(s, StatusIs(StatusCode::kFailedPrecondition)) << s.ToString();
  EXPECT_TRUE(Contains(s.message(), "readonly")) << s.ToString();
}

TEST_F(ConnectionTest, AFileThatIsNotADatabaseIsDataLoss) {
  std::ofstream(path_) << std::string(4096, 'x');
  auto c = OpenOrDie();  // SQLite reads the header lazily
  ASSERT_NE(c, nullptr);
  Statement s(*c, "SELECT count(*) FROM sqlite_schema");
  EXPECT_FALSE(s.Step());
  EXPECT_THAT(s.status(), StatusIs(StatusCode::kDataLoss)) << s.status().ToString();
  EXPECT_EQ(s.error_kind(), ErrorKind::kNotADatabase);
}

TEST_F(ConnectionTest, MessagesNameTheOperationTheCodeAndTheSql) {
  auto c = OpenOrDie();
  ASSERT_NE(c, nullptr);
  EXPECT_STREQ(c->operation(), "Store");
  {
    ScopedOperation op(*c, "Test::Op");
    EXPECT_STREQ(c->operation(), "Test::Op");
    const Status s = c->Execute("SELECT\n\n   nope   FROM\tnowhere");
    EXPECT_THAT(s, StatusIs(StatusCode::kInternal)) << s.ToString();
    EXPECT_EQ(s.message().rfind("Test::Op: no such table: nowhere", 0), 0u) << s.ToString();
    EXPECT_TRUE(Contains(s.message(), "[sqlite code 1] in `SELECT nope FROM nowhere`")) << s.ToString();
  }
  EXPECT_STREQ(c->operation(), "Store") << "the scope restores the previous name";

  // Long SQL is cut after 72 characters.
  const std::string long_sql = "SELECT " + std::string(100, 'a') + " FROM t";
  const Status s = c->Execute(long_sql);
  EXPECT_TRUE(Contains(s.message(), "in `SELECT " + std::string(65, 'a') + "...`")) << s.ToString();
}

TEST_F(ConnectionTest, AFailingScriptStopsAndNamesTheError) {
  auto c = OpenOrDie();
  ASSERT_NE(c, nullptr);
  const Status s = c->ExecuteScript("CREATE TABLE a(x); CREATE TABLE a(x); CREATE TABLE b(x);");
  EXPECT_THAT(s, StatusIs(StatusCode::kInternal));
  EXPECT_TRUE(Contains(s.message(), "table a already exists")) << s.ToString();
  Statement tables(*c, "SELECT count(*) FROM sqlite_schema WHERE name = 'b'");
  ASSERT_TRUE(tables.Step());
  EXPECT_EQ(tables.ColumnInt(0), 0) << "statements after the failing one did not run";
}

TEST_F(ConnectionTest, UriOpenTakesQueryParameters) {
  { ASSERT_TRUE(OpenOrDie()->Execute("CREATE TABLE t(x)").ok()); }
  auto c = Connection::Open("file://" + path_ + "?immutable=1", {OpenMode::kReadOnly, /*uri=*/true});
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  Statement s(**c, "SELECT count(*) FROM sqlite_schema");
  ASSERT_TRUE(s.Step()) << s.status().ToString();
  EXPECT_EQ(s.ColumnInt(0), 1);
}

}  // namespace
}  // namespace hevsize::server::sql
