// Copyright 2026 The hevsize Authors.
//
// A cancellation token shared between the caller that wants to stop work and
// the solver that polls it. Thread-safe: Cancel() may be called from any
// thread at any time; solvers poll cancelled() at their own granularity (the
// DP once per stage, a study once per evaluation batch).
#ifndef HEVSIZE_ENGINE_COMMON_CANCELLATION_H_
#define HEVSIZE_ENGINE_COMMON_CANCELLATION_H_

#include <atomic>

namespace hevsize {

class CancellationToken {
 public:
  void Cancel() { cancelled_.store(true, std::memory_order_relaxed); }
  bool cancelled() const { return cancelled_.load(std::memory_order_relaxed); }

 private:
  std::atomic<bool> cancelled_{false};
};

}  // namespace hevsize

#endif  // HEVSIZE_ENGINE_COMMON_CANCELLATION_H_
