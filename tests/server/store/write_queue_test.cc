// Copyright 2026 The hevsize Authors.
//
// Unit tests of the store's writer (server/store/write_queue.h) on a real file:
// every write lands exactly once, a failing write undoes only itself, a write
// that ends the batch's transaction fails the batch without stopping the
// writer, and a stopped queue refuses writes.
#include "server/store/write_queue.h"


#include <atomic>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "server/store/sql/connection.h"
#include "server/store/sql/statement.h"
#include "tests/test_support.h"

namespace hevsize::server {
namespace {

using ::hevsize::testing::StatusIs;

class WriteQueueTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::hevsize::testing::MakeTempDir();
    ASSERT_FALSE(dir_.empty()) << "mkdtemp failed";
    auto c = sql::Connection::Open(dir_ + "/db.sqlite", {sql::OpenMode::kReadWriteCreate});
    ASSERT_TRUE(c.ok()) << c.status().ToString();
    c_ = std::move(c).value();
    ASSERT_TRUE(c_->ExecuteScript("PRAGMA journal_mode = WAL; CREATE TABLE t(k INTEGER PRIMARY KEY) STRICT;").ok());
  }
  void TearDown() override {
    c_.reset();
    std::filesystem::remove_all(dir_);
  }

  static WriteQueue::Body Insert(int k) {
    return [k](sql::Connection& c) {
      sql::Statement insert(c, "INSERT INTO t(k) VALUES(?1)");
      insert.BindInt(1, k);
      return insert.Run();
    };
  }

  int Count() {  // only after Stop: the connection is the writer's until then
    sql::Statement count(*c_, "SELECT count(*) FROM t");
    return count.Step() ? count.ColumnInt(0) : -1;
  }

  std::string dir_;
  std::unique_ptr<sql::Connection> c_;
};

TEST_F(WriteQueueTest, ConcurrentWritesAllLandOnce) {
  WriteQueue queue(c_.get(), 16);
  std::vector<std::thread> threads;
  std::atomic<int> failures{0};
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < 50; ++i) {
        if (!queue.Write("test insert", Insert(t * 1000 + i)).ok()) ++failures;
      }
    });
  }
  for (std::thread& t : threads) t.join();
  queue.Stop();
  EXPECT_EQ(failures.load(), 0);
  EXPECT_EQ(Count(), 400);
}

TEST_F(WriteQueueTest, AFailingWriteUndoesOnlyItselfAndReturnsItsStatus) {
  WriteQueue queue(c_.get(), 100);
  ASSERT_TRUE(queue.Write("first", Insert(1)).ok());
  const Status s = queue.Write("half done", [](sql::Connection& c) -> Status {
    sql::Statement insert(c, "INSERT INTO t(k) VALUES(2)");
    HEVSIZE_RETURN_IF_ERROR(insert.Run());
    return NotFoundError("changed my mind");  // the insert above is undone
  });
  EXPECT_THAT(s, StatusIs(StatusCode::kNotFound));
  EXPECT_EQ(s.message(), "changed my mind");
  const Status duplicate = queue.Write("duplicate", Insert(1));
  EXPECT_THAT(duplicate, StatusIs(StatusCode::kAlreadyExists)) << duplicate.ToString();
  EXPECT_EQ(duplicate.message().rfind("duplicate: ", 0), 0u) << "the operation names the error: " << duplicate.ToString();
  ASSERT_TRUE(queue.Write("third", Insert(3)).ok());
  queue.Stop();
  EXPECT_EQ(Count(), 2);
}

TEST_F(WriteQueueTest, AWriteThatEndsTheTransactionFailsAndTheWriterGoesOn) {
  WriteQueue queue(c_.get(), 100);
  const Status s = queue.Write("rogue", [](sql::Connection& c) { return c.Execute("COMMIT"); });
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("rogue"), std::string::npos) << s.ToString();
  ASSERT_TRUE(queue.Write("after", Insert(7)).ok());
  queue.Stop();
  EXPECT_EQ(Count(), 1);
  EXPECT_TRUE(c_->autocommit());
}

TEST_F(WriteQueueTest, TheObserverSeesEachBatchItsWritesAndWhetherItCommitted) {
  struct Seen {
    double seconds;
    std::size_t writes;
    bool committed;
  };
  std::vector<Seen> seen;  // written by the writer thread, read after Stop
  WriteQueue queue(c_.get(), 100, [&seen](double s, std::size_t n, bool ok) { seen.push_back({s, n, ok}); });
  ASSERT_TRUE(queue.Write("one", Insert(1)).ok());  // one write: a batch of 1
  EXPECT_FALSE(queue.Write("rogue", [](sql::Connection& c) { return c.Execute("COMMIT"); }).ok());
  queue.Stop();
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen[0].writes, 1u);
  EXPECT_TRUE(seen[0].committed);
  EXPECT_GE(seen[0].seconds, 0.0);
  EXPECT_LT(seen[0].seconds, 10.0);
  EXPECT_EQ(seen[1].writes, 1u);
  EXPECT_FALSE(seen[1].committed);  // the write ended the transaction: the batch failed
}

TEST_F(WriteQueueTest, AStoppedQueueRefusesWrites) {
  WriteQueue queue(c_.get(), 1);
  ASSERT_TRUE(queue.Write("before", Insert(1)).ok());
  queue.Stop();
  queue.Stop();  // idempotent
  const Status s = queue.Write("Store::PutModel", Insert(2));
  EXPECT_THAT(s, StatusIs(StatusCode::kUnavailable));
  EXPECT_EQ(s.message(), "Store::PutModel: the store is closing");
  EXPECT_EQ(Count(), 1);
}

}  // namespace
}  // namespace hevsize::server
