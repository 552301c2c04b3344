// Copyright 2026 The hevsize Authors.
//
// The server's mutex, scoped lock and condition variable: std::mutex and
// std::condition_variable behind Abseil's names and its thread-safety
// annotations, so that clang's -Wthread-safety checks every ABSL_GUARDED_BY
// (deploy/test.sh builds the server libraries that way).
//
//   Mutex mu_;
//   std::deque<Task> queue_ ABSL_GUARDED_BY(mu_);
//   CondVar cv_;
//   ...
//   MutexLock lock(&mu_);
//   while (queue_.empty()) cv_.Wait(&mu_);
//
// Why not absl::Mutex itself: Debian's Abseil is not built with
// -fsanitize=thread, so absl::Mutex synchronizes through futexes that
// ThreadSanitizer cannot see, and the TSAN stage of deploy/test.sh then
// reports every access to guarded data as a race (it did, in WriteQueue).
// std::mutex goes through pthread, which TSAN intercepts. The API is
// absl::Mutex's subset that the server uses, so switching back is a type
// alias away once an instrumented Abseil is available.
//
// Thread safety: these are the synchronization primitives. Not reentrant
// (locking a Mutex twice from one thread deadlocks); CondVar::Wait may wake
// spuriously, so wait in a loop on the condition.
#ifndef HEVSIZE_SERVER_COMMON_MUTEX_H_
#define HEVSIZE_SERVER_COMMON_MUTEX_H_

#include <chrono>
#include <condition_variable>
#include <mutex>

#include "absl/base/thread_annotations.h"

namespace hevsize::server {

class ABSL_LOCKABLE Mutex {
 public:
  Mutex() = default;
  Mutex(const Mutex&) = delete;
  Mutex& operator=(const Mutex&) = delete;

  void Lock() ABSL_EXCLUSIVE_LOCK_FUNCTION() { mu_.lock(); }
  void Unlock() ABSL_UNLOCK_FUNCTION() { mu_.unlock(); }

 private:
  friend class CondVar;
  std::mutex mu_;
};

// Holds *mu for its scope.
class ABSL_SCOPED_LOCKABLE MutexLock {
 public:
  explicit MutexLock(Mutex* mu) ABSL_EXCLUSIVE_LOCK_FUNCTION(mu) : mu_(mu) { mu_->Lock(); }
  ~MutexLock() ABSL_UNLOCK_FUNCTION() { mu_->Unlock(); }
  MutexLock(const MutexLock&) = delete;
  MutexLock& operator=(const MutexLock&) = delete;

 private:
  Mutex* const mu_;
};

class CondVar {
 public:
  CondVar() = default;
  CondVar(const CondVar&) = delete;
  CondVar& operator=(const CondVar&) = delete;

  // Releases *mu, waits for a Signal/SignalAll (or a spurious wake-up), and
  // holds *mu again on return.
  void Wait(Mutex* mu) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu) {
    std::unique_lock<std::mutex> lock(mu->mu_, std::adopt_lock);
    cv_.wait(lock);
    lock.release();  // still held: the caller's scope unlocks it
  }
  // Like Wait, but returns after `timeout` at the latest; true when it timed
  // out.
  bool WaitWithTimeout(Mutex* mu, std::chrono::milliseconds timeout) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu) {
    std::unique_lock<std::mutex> lock(mu->mu_, std::adopt_lock);
    const bool timed_out = cv_.wait_for(lock, timeout) == std::cv_status::timeout;
    lock.release();
    return timed_out;
  }
  void Signal() { cv_.notify_one(); }     // wakes one waiter
  void SignalAll() { cv_.notify_all(); }  // wakes every waiter

 private:
  std::condition_variable cv_;
};

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_COMMON_MUTEX_H_
