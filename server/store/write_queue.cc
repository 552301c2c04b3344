// Copyright 2026 The hevsize Authors.
#include "server/store/write_queue.h"

#include <algorithm>
#include <chrono>
#include <string>
#include <utility>

#include "absl/strings/str_cat.h"
#include "engine/common/check.h"
#include "engine/common/log.h"

namespace hevsize::server {

WriteQueue::WriteQueue(sql::Connection* connection, int max_batch, CommitObserver observer)
    : connection_(connection), max_batch_(static_cast<std::size_t>(max_batch)), observer_(std::move(observer)) {
  HEVSIZE_CHECK(connection != nullptr);
  HEVSIZE_CHECK(max_batch >= 1) << "max_batch = " << max_batch;
  thread_ = std::thread([this] { Loop(); });
}

WriteQueue::~WriteQueue() { Stop(); }

Status WriteQueue::Write(const char* operation, Body body) {
  auto write = std::make_unique<PendingWrite>();
  write->operation = operation;
  write->body = std::move(body);
  std::future<Status> done = write->done.get_future();
  {
    MutexLock lock(&mu_);
    if (stopping_) return Status(StatusCode::kUnavailable, absl::StrCat(operation, ": the store is closing"));
    queue_.push_back(std::move(write));
  }
  cv_.Signal();
  return done.get();
}

void WriteQueue::Stop() {
  if (!thread_.joinable()) return;
  {
    MutexLock lock(&mu_);
    stopping_ = true;
  }
  cv_.SignalAll();
  thread_.join();  // drains the queue first
}

void WriteQueue::Loop() {
  std::vector<std::unique_ptr<PendingWrite>> batch;
  for (;;) {
    {
      MutexLock lock(&mu_);
      while (!stopping_ && queue_.empty()) cv_.Wait(&mu_);
      if (queue_.empty()) return;  // stopping, and every queued write is done
      const std::size_t n = std::min(queue_.size(), max_batch_);
      for (std::size_t i = 0; i < n; ++i) {
        batch.push_back(std::move(queue_.front()));
        queue_.pop_front();
      }
    }
    RunBatch(batch);
    batch.clear();
  }
}

// BEGIN IMMEDIATE; each write in SAVEPOINT w ... RELEASE w (ROLLBACK TO w when
// it fails, so that it alone is undone and returns its own status); COMMIT;
// then every caller gets its status.
void WriteQueue::RunBatch(std::vector<std::unique_ptr<PendingWrite>>& batch) {
  sql::Connection& c = *connection_;
  const auto start = std::chrono::steady_clock::now();
  std::vector<Status> results(batch.size());
  Status batch_status;
  std::size_t culprit = batch.size();  // the write whose failure ended the transaction
  {
    sql::ScopedOperation op(c, "write batch");
    batch_status = c.Execute("BEGIN IMMEDIATE");
  }
  for (std::size_t i = 0; i < batch.size() && batch_status.ok(); ++i) {
    sql::ScopedOperation op(c, batch[i]->operation);
    Status s = c.Execute("SAVEPOINT w");
    if (s.ok()) {
      s = batch[i]->body(c);
      if (s.ok()) s = c.Execute("RELEASE w");
      if (!s.ok() && !c.autocommit()) {
        Status undo = c.Execute("ROLLBACK TO w");
        if (undo.ok()) undo = c.Execute("RELEASE w");
        if (!undo.ok()) {
          batch_status = undo;
          culprit = i;
        }
      }
    }
    results[i] = s;
    if (batch_status.ok() && c.autocommit()) {
      batch_status =
          s.ok() ? InternalError(absl::StrCat(batch[i]->operation, ": the write batch's transaction ended")) : s;
      culprit = i;
    }
  }
  if (batch_status.ok()) {
    sql::ScopedOperation op(c, "write batch");
    batch_status = c.Execute("COMMIT");
  }
  if (!batch_status.ok()) {
    if (!c.autocommit()) {
      sql::ScopedOperation op(c, "write batch");
      const Status rollback = c.Execute("ROLLBACK");
      if (!rollback.ok()) {
        log::Logger("store").Error("rollback of a write batch failed", {{"error", rollback.ToString()}});
      }
    }
    for (std::size_t i = 0; i < batch.size(); ++i) {
      if (i == culprit) {
        results[i] = batch_status;
      } else {
        results[i] = Status(batch_status.code(), absl::StrCat(batch[i]->operation,
                                                              ": not stored, its write batch was rolled back: ",
                                                              batch_status.message()));
      }
    }
  }
  if (observer_) {
    observer_(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), batch.size(),
              batch_status.ok());
  }
  for (std::size_t i = 0; i < batch.size(); ++i) {
    // The promise moves out first, so that the PendingWrite is never touched
    // after its caller may have returned.
    std::promise<Status> done = std::move(batch[i]->done);
    done.set_value(std::move(results[i]));
  }
}

}  // namespace hevsize::server
