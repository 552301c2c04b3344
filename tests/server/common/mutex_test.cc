// Copyright 2026 The hevsize Authors.
//
// Unit tests of the server's annotated mutex (server/common/mutex.h): mutual
// exclusion under contention, and a CondVar hand-off that wakes one waiter
// or all of them. Run under the TSAN build too (std::mutex is visible there).
#include "server/common/mutex.h"

#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace hevsize::server {
namespace {

struct Counter {
  Mutex mu;
  long value ABSL_GUARDED_BY(mu) = 0;
};

TEST(MutexTest, MutualExclusionUnderContention) {
  Counter c;
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&c] {
      for (int i = 0; i < 10000; ++i) {
        MutexLock lock(&c.mu);
        ++c.value;
      }
    });
  }
  for (std::thread& t : threads) t.join();
  MutexLock lock(&c.mu);
  EXPECT_EQ(c.value, 80000);
}

struct Gate {
  Mutex mu;
  CondVar cv;
  int tickets ABSL_GUARDED_BY(mu) = 0;
  int passed ABSL_GUARDED_BY(mu) = 0;
};

TEST(MutexTest, CondVarWakesWaitersThatThenHoldTheMutex) {
  Gate g;
  std::vector<std::thread> waiters;
  for (int t = 0; t < 4; ++t) {
    waiters.emplace_back([&g] {
      MutexLock lock(&g.mu);
      while (g.tickets == 0) g.cv.Wait(&g.mu);
      --g.tickets;  // held again after Wait
      ++g.passed;
    });
  }
  {
    MutexLock lock(&g.mu);
    g.tickets = 1;
  }
  g.cv.Signal();
  {
    MutexLock lock(&g.mu);
    g.tickets += 3;
  }
  g.cv.SignalAll();
  for (std::thread& t : waiters) t.join();
  MutexLock lock(&g.mu);
  EXPECT_EQ(g.passed, 4);
  EXPECT_EQ(g.tickets, 0);
}

}  // namespace
}  // namespace hevsize::server
