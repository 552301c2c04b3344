// Copyright 2026 The hevsize Authors.
//
// Internal to the store library: Store::Impl (the writer connection and its
// queue, the reader pool), shared by the reads and lifecycle in store.cc and
// the writes in store_writes.cc. Not part of the store's contract (store.h).
#ifndef HEVSIZE_SERVER_STORE_STORE_IMPL_H_
#define HEVSIZE_SERVER_STORE_STORE_IMPL_H_

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/strings/str_cat.h"
#include "server/common/mutex.h"
#include "server/store/sql/connection.h"
#include "server/store/sql/statement.h"
#include "server/store/store.h"
#include "server/store/store_rows.h"
#include "server/store/write_queue.h"

namespace hevsize::server {
namespace store_internal {

using sql::Connection;
using sql::ScopedOperation;
using sql::Statement;

// The column lists of the field tables (store_rows.h), built once.
inline const std::string& EvaluationColumns() {
  static const std::string columns = ColumnList<StoredEvaluation>();
  return columns;
}
inline const std::string& StudyColumns() {
  static const std::string columns = ColumnList<StoredStudy>();
  return columns;
}
inline const std::string& CycleColumns() {
  static const std::string columns = ColumnList<StoredCycle>();
  return columns;
}

// The advisory lock of StoreOptions::exclusive: an fd of the database file
// holding flock(LOCK_EX). It must be closed only after every SQLite
// connection of the file (closing any descriptor of a file drops the
// process's POSIX locks on it, which SQLite's are), so Impl declares it first
// and it goes last.
struct FileLock {
  int fd = -1;
  FileLock() = default;
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;
  ~FileLock() {
    if (fd >= 0) ::close(fd);
  }
  // FAILED_PRECONDITION naming the path when another holder has it.
  Status Acquire(const std::string& path) {
    fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) return FailedPreconditionError(path + " cannot be opened to lock it (" + std::strerror(errno) + ")");
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return OkStatus();
    const int error = errno;
    if (error == EWOULDBLOCK) {
      return FailedPreconditionError(path +
                                     " is in use by another process (a running hevsize-server?): stop it first, "
                                     "or work on a copy (docs/operations/backup-and-recovery.md)");
    }
    return FailedPreconditionError(path + " cannot be locked (" + std::strerror(error) + ")");
  }
};

}  // namespace store_internal

using store_internal::Connection;
using store_internal::FileLock;
using store_internal::ScopedOperation;

struct Store::Impl {
  Impl(std::string p, const StoreOptions& o) : path(std::move(p)), options(o) {}

  // Queues `body` on the writer thread and waits for its batch; refused
  // once the file is lost (CheckFileIdentity).
  Status Write(const char* operation, WriteQueue::Body body) ABSL_LOCKS_EXCLUDED(lost_mu) {
    {
      MutexLock lock(&lost_mu);
      if (!lost.ok()) return Status(lost.code(), absl::StrCat(operation, ": ", lost.message()));
    }
    if (writes == nullptr) return FailedPreconditionError(absl::StrCat(operation, ": this store was opened read-only"));
    return writes->Write(operation, std::move(body));
  }
  // Runs `body` on a pooled read-only connection.
  template <typename F>
  auto Read(const char* operation, F&& body) -> decltype(body(std::declval<Connection&>()));

  // Opens the read-write connection, configures it, checks and migrates.
  Status OpenWriter(bool existed);
  // Opens the options.read_connections read-only connections of the pool.
  Status OpenReaders();
  void Close();

  // Declared first, destroyed last: after every connection (FileLock).
  FileLock lock;
  const std::string path;
  const StoreOptions options;

  // The writer connection: used by Open before `writes` starts, by the
  // writer thread while it runs, and by Close after it stops.
  std::unique_ptr<Connection> writer_connection;
  std::unique_ptr<WriteQueue> writes;

  // The file's identity when opened (CheckFileIdentity); fixed after Open.
  dev_t device = 0;
  ino_t inode = 0;
  Mutex lost_mu;
  Status lost ABSL_GUARDED_BY(lost_mu);  // sticky: the file was deleted or replaced

  std::vector<std::unique_ptr<Connection>> readers;  // owns the pool; fixed after Open
  Mutex pool_mu;
  CondVar pool_cv;  // signalled when a reader is returned
  std::vector<Connection*> free_readers ABSL_GUARDED_BY(pool_mu);  // readers not in use
};

template <typename F>
auto Store::Impl::Read(const char* operation, F&& body) -> decltype(body(std::declval<Connection&>())) {
  Connection* c = nullptr;
  {
    MutexLock lock(&pool_mu);
    while (free_readers.empty()) pool_cv.Wait(&pool_mu);
    c = free_readers.back();
    free_readers.pop_back();
  }
  auto result = [&] {
    ScopedOperation op(*c, operation);
    return body(*c);
  }();
  // A body that returned early from inside BEGIN ... COMMIT leaves its read
  // transaction open; end it so that the connection holds no old snapshot
  // (which would also keep checkpoints from finishing).
  if (!c->autocommit()) (void)c->Execute("ROLLBACK");
  {
    MutexLock lock(&pool_mu);
    free_readers.push_back(c);
  }
  pool_cv.Signal();
  return result;
}

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_STORE_STORE_IMPL_H_
