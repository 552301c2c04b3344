// Copyright 2026 The hevsize Authors.
//
// The threads of one DP solve (engine/dp/dp_backward_pass.cc): the barrier
// that ends each stage, and a placement hint for the helper threads.
// Internal to engine/dp/.
#ifndef HEVSIZE_ENGINE_DP_DP_THREADS_H_
#define HEVSIZE_ENGINE_DP_DP_THREADS_H_

#include <atomic>
#include <thread>

namespace hevsize::engine {

// The barrier of the `n` threads of one solve: one Wait() per stage, ~10 us
// of work each at the default grid (C-WTVC, 2 threads). It spins first, then
// sleeps on a futex (std::atomic::wait).
//
// Why not spin only (with a yield, as before 2026-12-22): when the OS starts
// the second thread on the first one's CPU, two spinning threads stay there —
// the scheduler does not move a task that ran a moment ago ("cache hot") —
// and yield to each other at every stage, so they run one after the other: a
// C-WTVC backward pass took 57-60 ms on 2 threads instead of 24 ms, with both
// threads on one CPU for all 1 800 stages (sched_getcpu() per stage). A
// thread that sleeps is woken onto an idle CPU (the scheduler's wake-up
// placement), so the pair spreads out at the first long wait. Why not sleep
// only: a wake-up takes a few microseconds even on an idle machine, as long
// as a stage.
//
// Thread safety: Wait() is called by exactly `n` threads per round; rounds
// may follow each other at once (the generation tells them apart). Memory
// order: everything a thread wrote before Wait() is visible to every thread
// after it. The releaser's generation increment and its read of `sleepers_`,
// and a sleeper's increment of `sleepers_` and its read of the generation,
// are seq_cst, so at least one of the two sees the other: either the
// releaser notifies, or the sleeper sees the new generation and does not
// sleep (std::atomic::wait also re-checks the value in the kernel).
class SpinBarrier {
 public:
  explicit SpinBarrier(int n) : n_(n) {}
  SpinBarrier(const SpinBarrier&) = delete;
  SpinBarrier& operator=(const SpinBarrier&) = delete;

  void Wait() {
    const int gen = generation_.load(std::memory_order_acquire);
    if (count_.fetch_add(1, std::memory_order_acq_rel) + 1 == n_) {
      count_.store(0, std::memory_order_relaxed);
      generation_.fetch_add(1, std::memory_order_seq_cst);
      if (sleepers_.load(std::memory_order_seq_cst) > 0) generation_.notify_all();
      return;
    }
    // kSpins pauses: 40-100 us (PAUSE is 20-50 ns on current x86 cores),
    // longer than a stage's imbalance when each thread has a CPU, short
    // enough that a thread sharing its CPU soon lets go of it.
    for (int spins = 0; spins < kSpins; ++spins) {
      if (generation_.load(std::memory_order_acquire) != gen) return;
      CpuRelax();
    }
    sleepers_.fetch_add(1, std::memory_order_seq_cst);
    sleeps_.fetch_add(1, std::memory_order_relaxed);
    while (generation_.load(std::memory_order_seq_cst) == gen) generation_.wait(gen, std::memory_order_acquire);
    sleepers_.fetch_sub(1, std::memory_order_relaxed);
  }

  // Threads that went to sleep in Wait() so far (for tests).
  long sleeps() const { return sleeps_.load(std::memory_order_relaxed); }

 private:
  static constexpr int kSpins = 2048;
  static void CpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
  }

  const int n_;
  alignas(64) std::atomic<int> count_{0};
  alignas(64) std::atomic<int> generation_{0};
  alignas(64) std::atomic<int> sleepers_{0};
  std::atomic<long> sleeps_{0};
};

// Waits until done() is true: spins, and after 4 096 checks yields between
// them (for waits that end within about a stage when each thread has a CPU,
// and that must not starve the awaited thread when they share one). done()
// does its own loads, acquire where the wait publishes data.
template <class Done>
void SpinUntil(Done&& done) {
  for (int spins = 0; !done();) {
    if (++spins > 4096) std::this_thread::yield();
  }
}

// The CPU the calling thread runs on; -1 where unknown (not Linux).
int CurrentCpu();

// A placement hint for a solve's helper thread, called by the helper first
// thing: when the OS started it on `cpu` (thread 0's), move it once to
// another CPU the process may use, then allow every CPU again (it is not
// pinned). Without it the pair can share one CPU for a whole solve while
// another idles: the error estimate's coarse solve on the second thread has
// no barrier that would spread them, and the scheduler does not move a
// thread that ran a moment ago. A no-op with fewer than 2 allowed CPUs, when
// `cpu` is -1 or not allowed, or off Linux. Results never depend on where
// threads run. Returns true when it moved the thread.
bool LeaveCpu(int cpu);

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_DP_DP_THREADS_H_
