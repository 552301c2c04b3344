// Copyright 2026 The hevsize Authors.
//
// Unit tests of the SQL layer's statement (server/store/sql/statement.h): typed
// binds and columns round-trip bit-exactly (text and blobs with NUL bytes,
// -0.0 in an ANY column), the first failure sticks, statements are cached and
// reset, constraint failures are classified. No sqlite3.h.
#include "server/store/sql/statement.h"


#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "server/store/sql/connection.h"
#include "tests/test_support.h"

namespace hevsize::server::sql {
namespace {

using ::hevsize::testing::StatusIs;

std::uint64_t Bits(double v) { return std::bit_cast<std::uint64_t>(v); }

class StatementTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::hevsize::testing::MakeTempDir();
    ASSERT_FALSE(dir_.empty()) << "mkdtemp failed";
    auto c = Connection::Open(dir_ + "/db.sqlite", {OpenMode::kReadWriteCreate});
    ASSERT_TRUE(c.ok()) << c.status().ToString();
    c_ = std::move(c).value();
    ASSERT_TRUE(c_->ExecuteScript(R"sql(
      PRAGMA foreign_keys = ON;
      CREATE TABLE v(id INTEGER PRIMARY KEY, i ANY, d ANY, t TEXT, b BLOB) STRICT;
      CREATE TABLE parent(k TEXT PRIMARY KEY NOT NULL) STRICT;
      CREATE TABLE child(k TEXT NOT NULL REFERENCES parent(k)) STRICT;
    )sql").ok());
  }
  void TearDown() override {
    c_.reset();
    std::filesystem::remove_all(dir_);
  }

  std::string dir_;
  std::unique_ptr<Connection> c_;
};

TEST_F(StatementTest, TypedValuesRoundTripExactly) {
  const std::string text = "it's \"quoted\" \xE2\x9C\x93";
  const std::string blob("\0\x01\xff\0", 4);
  const double values[] = {-0.0, 5e-324, std::numeric_limits<double>::infinity(), 0.1, 9007199254740993.0};
  for (int row = 0; row < 5; ++row) {
    Statement insert(*c_, "INSERT INTO v(id, i, d, t, b) VALUES(?1, ?2, ?3, ?4, ?5)");
    insert.BindInt(1, row);
    insert.BindInt64(2, row == 0 ? std::numeric_limits<std::int64_t>::min() : std::numeric_limits<std::int64_t>::max());
    insert.BindDouble(3, values[row]);
    insert.BindText(4, text);
    insert.BindBlob(5, blob);
    ASSERT_TRUE(insert.Run().ok()) << insert.status().ToString();
    EXPECT_EQ(insert.changes(), 1);
  }
  Statement query(*c_, "SELECT id, i, d, t, b, typeof(b) FROM v ORDER BY id");
  int rows = 0;
  while (query.Step()) {
    const int row = query.ColumnInt(0);
    EXPECT_EQ(query.ColumnInt64(1),
              row == 0 ? std::numeric_limits<std::int64_t>::min() : std::numeric_limits<std::int64_t>::max());
    EXPECT_EQ(Bits(query.ColumnDouble(2)), Bits(values[row])) << "row " << row;
    EXPECT_EQ(query.ColumnText(3), text);
    EXPECT_EQ(query.ColumnBlob(4), blob);
    EXPECT_EQ(query.ColumnText(5), "blob");
    ++rows;
  }
  ASSERT_TRUE(query.ok()) << query.status().ToString();
  EXPECT_EQ(rows, 5);
}

TEST_F(StatementTest, EmptyIsNotNullAndNullReadsAsEmpty) {
  {
    Statement insert(*c_, "INSERT INTO v(id, t, b) VALUES(?1, ?2, ?3)");
    insert.BindInt(1, 1);
    insert.BindText(2, "");
    insert.BindBlob(3, "");
    ASSERT_TRUE(insert.Run().ok());
  }
  {
    Statement insert(*c_, "INSERT INTO v(id, t, b) VALUES(?1, ?2, ?3)");
    insert.BindInt(1, 2);
    insert.BindNull(2);
    insert.BindNull(3);
    ASSERT_TRUE(insert.Run().ok());
  }
  Statement query(*c_, "SELECT t, b, typeof(t), typeof(b) FROM v ORDER BY id");
  ASSERT_TRUE(query.Step());
  EXPECT_FALSE(query.ColumnIsNull(0));
  EXPECT_FALSE(query.ColumnIsNull(1));
  EXPECT_EQ(query.ColumnText(2), "text");
  EXPECT_EQ(query.ColumnText(3), "blob");
  EXPECT_EQ(query.ColumnBlob(1), "");
  ASSERT_TRUE(query.Step());
  EXPECT_TRUE(query.ColumnIsNull(0));
  EXPECT_TRUE(query.ColumnIsNull(1));
  EXPECT_EQ(query.ColumnText(0), "");
  EXPECT_EQ(query.ColumnBlob(1), "");
  EXPECT_FALSE(query.Step());
  EXPECT_TRUE(query.ok());
}

TEST_F(StatementTest, TheFirstFailureSticksAndLaterCallsAreNoOps) {
  Statement insert(*c_, "INSERT INTO v(id, t) VALUES(?1, ?2)");
  insert.BindInt(9, 1);  // no parameter 9: SQLITE_RANGE
  EXPECT_FALSE(insert.ok());
  EXPECT_EQ(insert.error_code(), 25);
  const std::string first = insert.status().message();
  EXPECT_NE(first.find("INSERT INTO v(id, t) VALUES(?1, ?2)"), std::string::npos) << first;
  insert.BindInt(1, 1);
  insert.BindText(2, "x");
  EXPECT_FALSE(insert.Step());
  EXPECT_EQ(insert.Run().message(), first);
  Statement count(*c_, "SELECT count(*) FROM v");
  ASSERT_TRUE(count.Step());
  EXPECT_EQ(count.ColumnInt(0), 0) << "nothing was inserted";
}

TEST_F(StatementTest, APrepareErrorIsKeptInStatus) {
  Statement bad(*c_, "SELECT * FROM nowhere");
  EXPECT_FALSE(bad.ok());
  EXPECT_THAT(bad.status(), StatusIs(StatusCode::kInternal));
  EXPECT_FALSE(bad.Step());
  EXPECT_EQ(bad.error_kind(), ErrorKind::kOther);
}

TEST_F(StatementTest, AReusedStatementStartsOverAndForgetsItsBindings) {
  ASSERT_TRUE(c_->ExecuteScript("INSERT INTO v(id) VALUES(1), (2), (3);").ok());
  constexpr char kSql[] = "SELECT id FROM v WHERE id >= ?1 ORDER BY id";
  {
    Statement q(*c_, kSql);
    q.BindInt(1, 2);
    ASSERT_TRUE(q.Step());
    EXPECT_EQ(q.ColumnInt(0), 2);
  }  // left mid-way: reset and bindings cleared
  {
    Statement q(*c_, kSql);  // the cached statement again, nothing bound: id >= NULL
    EXPECT_FALSE(q.Step()) << "a row here means a stale binding: " << q.ColumnInt(0);
    EXPECT_TRUE(q.ok());
  }
  Statement q(*c_, kSql);
  q.BindInt(1, 1);
  ASSERT_TRUE(q.Step());
  EXPECT_EQ(q.ColumnInt(0), 1) << "starts from the first row";
}

TEST_F(StatementTest, ConstraintFailuresAreClassified) {
  ASSERT_TRUE(c_->Execute("INSERT INTO parent VALUES('a')").ok());
  Statement duplicate(*c_, "INSERT INTO parent VALUES('a')");
  EXPECT_FALSE(duplicate.Run().ok());
  EXPECT_THAT(duplicate.status(), StatusIs(StatusCode::kAlreadyExists));
  EXPECT_EQ(duplicate.error_kind(), ErrorKind::kConstraint);
  Statement orphan(*c_, "INSERT INTO child VALUES('b')");
  EXPECT_FALSE(orphan.Run().ok());
  EXPECT_THAT(orphan.status(), StatusIs(StatusCode::kNotFound));
  EXPECT_EQ(orphan.error_kind(), ErrorKind::kForeignKey);
  Statement fine(*c_, "INSERT INTO child VALUES('a')");
  EXPECT_TRUE(fine.Run().ok());
  EXPECT_EQ(fine.error_kind(), ErrorKind::kNone);
}

TEST_F(StatementTest, UpdateCountsChangedRows) {
  ASSERT_TRUE(c_->ExecuteScript("INSERT INTO v(id) VALUES(1), (2), (3);").ok());
  Statement update(*c_, "UPDATE v SET t = 'x' WHERE id >= ?1");
  update.BindInt(1, 2);
  ASSERT_TRUE(update.Run().ok());
  EXPECT_EQ(update.changes(), 2);
}

TEST_F(StatementTest, TwoLiveStatementsOfOneSqlAreABug) {
  EXPECT_DEATH(
      {
        Statement a(*c_, "SELECT 1");
        Statement b(*c_, "SELECT 1");
      },
      "statement already in use");
}

}  // namespace
}  // namespace hevsize::server::sql
