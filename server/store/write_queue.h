// Copyright 2026 The hevsize Authors.
//
// The store's writer: one thread that owns the read-write connection and
// commits queued writes in batches. A write validates its arguments in the
// caller's thread, then Write queues its body and blocks until the batch
// holding it is durable (or failed), returning that write's status.
//
// A batch is up to max_batch queued bodies in one BEGIN IMMEDIATE ... COMMIT,
// each in its own SAVEPOINT, so one body failing (ALREADY_EXISTS, NOT_FOUND)
// undoes only itself; one fsync'd commit then serves the whole batch. When
// the transaction itself fails (BEGIN or COMMIT fails, or SQLite ends it
// after SQLITE_FULL / SQLITE_IOERR / SQLITE_NOMEM), nothing of the batch is
// stored and every caller gets the failure: a write that "succeeded"
// relative to an uncommitted state must not report that.
//
// Thread safety: Write may be called from any number of threads; the
// connection is used only by the writer thread between construction and
// Stop.
#ifndef HEVSIZE_SERVER_STORE_WRITE_QUEUE_H_
#define HEVSIZE_SERVER_STORE_WRITE_QUEUE_H_

#include <deque>
#include <functional>
#include <future>
#include <memory>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "engine/common/status.h"
#include "server/common/mutex.h"
#include "server/store/sql/connection.h"

namespace hevsize::server {

class WriteQueue {
 public:
  // Runs inside the batch's transaction on the writer thread. It may refer to
  // the caller's arguments: the caller waits until it has run.
  using Body = std::function<Status(sql::Connection&)>;
  // Called on the writer thread after each batch: its wall time from BEGIN
  // to the end of COMMIT (or ROLLBACK) [s], its number of writes, and whether
  // it committed. Must not call Write.
  using CommitObserver = std::function<void(double seconds, std::size_t writes, bool committed)>;

  // Starts the writer thread on `connection` (not owned; it must outlive
  // Stop). max_batch in [1, 100000]. `observer` may be empty.
  WriteQueue(sql::Connection* connection, int max_batch, CommitObserver observer = {});
  ~WriteQueue();  // Stop()
  WriteQueue(const WriteQueue&) = delete;
  WriteQueue& operator=(const WriteQueue&) = delete;

  // Queues `body`, waits until its batch has committed (or failed), and
  // returns its status. `operation` (a string literal) names the write in
  // error messages. UNAVAILABLE "<operation>: the store is closing" after
  // Stop.
  Status Write(const char* operation, Body body) ABSL_LOCKS_EXCLUDED(mu_);

  // Refuses new writes, runs every queued one, joins the writer thread.
  // Idempotent; afterwards the caller may use the connection again.
  void Stop() ABSL_LOCKS_EXCLUDED(mu_);

 private:
  struct PendingWrite {
    const char* operation;
    Body body;
    std::promise<Status> done;
  };

  void Loop() ABSL_LOCKS_EXCLUDED(mu_);
  void RunBatch(std::vector<std::unique_ptr<PendingWrite>>& batch);

  sql::Connection* const connection_;  // used only by the writer thread
  const std::size_t max_batch_;
  const CommitObserver observer_;  // called by the writer thread only

  Mutex mu_;
  CondVar cv_;  // signalled on push and on stop
  std::deque<std::unique_ptr<PendingWrite>> queue_ ABSL_GUARDED_BY(mu_);
  bool stopping_ ABSL_GUARDED_BY(mu_) = false;
  std::thread thread_;  // joined by Stop (called by one thread)
};

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_STORE_WRITE_QUEUE_H_
