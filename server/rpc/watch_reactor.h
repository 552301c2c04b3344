// Copyright 2026 The hevsize Authors.
//
// The WatchStudy stream of SizingServiceImpl (sizing_service.h) on gRPC's
// callback API: one reactor per stream, which subscribes to the study's new
// events (StudyManager::Subscribe) and holds no thread while it waits; its
// store reads run on the one thread of a WatchPumpPool, its writes complete
// on gRPC's callback threads.
//
//   WatchPumpPool pool;  // outlives every stream (the service owns it)
//   return NewWatchReactor(store, manager, &pool, *request, /*throw_in=*/false,
//                          [&] { return AcquireWatch(caller); }, [=] { ReleaseWatch(caller); });
//
// Thread safety: WatchPumpPool::Post and WatchCaller are thread-safe; a
// reactor is driven by gRPC.
#ifndef HEVSIZE_SERVER_RPC_WATCH_REACTOR_H_
#define HEVSIZE_SERVER_RPC_WATCH_REACTOR_H_

#include <grpcpp/grpcpp.h>

#include <deque>
#include <functional>
#include <string>
#include <thread>

#include "hevsize/v1/sizing_service.pb.h"
#include "server/common/mutex.h"
#include "server/security/auth.h"
#include "server/store/store.h"
#include "server/study/study_manager.h"

namespace hevsize::server {

// The thread that runs the watch streams' store reads (the reactor's Pump),
// so that gRPC's callback threads, which also serve the health service, only
// ever do cheap completions. One thread for every stream: the reads queue
// here instead of competing with GetStudy for the store; each read takes up
// to kEventsPerRead events (watch_reactor.cc), so a busy study's watchers
// batch themselves.
class WatchPumpPool {
 public:
  WatchPumpPool() : thread_([this] { Loop(); }) {}
  ~WatchPumpPool() {  // runs what is queued, then stops
    {
      MutexLock lock(&mu_);
      stopping_ = true;
    }
    cv_.SignalAll();
    thread_.join();
  }
  // Queues `task`; tasks run one at a time, in the order posted.
  void Post(std::function<void()> task) {
    {
      MutexLock lock(&mu_);
      tasks_.push_back(std::move(task));
    }
    cv_.Signal();
  }

 private:
  void Loop() {
    while (true) {
      std::function<void()> task;
      {
        MutexLock lock(&mu_);
        while (!stopping_ && tasks_.empty()) cv_.Wait(&mu_);
        if (tasks_.empty()) return;
        task = std::move(tasks_.front());
        tasks_.pop_front();
      }
      task();
    }
  }

  Mutex mu_;
  CondVar cv_;
  std::deque<std::function<void()>> tasks_ ABSL_GUARDED_BY(mu_);
  bool stopping_ ABSL_GUARDED_BY(mu_) = false;
  std::thread thread_;
};

// The reactor of one WatchStudy stream for `req`: sends the stored events
// after req.after_sequence, then each new one as it is stored; finishes OK
// when the study is finished and every event was sent (or the client went
// away), CANCELLED when the client cancels, UNAVAILABLE when the server shuts
// down, NOT_FOUND for an unknown study, INVALID_ARGUMENT for a bad id or a
// negative after_sequence. Every status leaves through ClientMessage
// (sizing_service.h).
//   throw_in  the test seam ($HEVSIZE_TEST_THROW_IN=WatchStudy): answer
//             INTERNAL with the seam's log line
//   admit     the watch-limit check, after the request's checks: OK takes
//             a slot, and `release` gives it back when the call is done;
//             any other status finishes the stream with it
// `store`, `manager` and `pool` outlive the stream. The reactor deletes
// itself when the call is done (OnDone).
grpc::ServerWriteReactor<hevsize::v1::StudyEvent>* NewWatchReactor(Store* store, StudyManager* manager,
                                                                   WatchPumpPool* pool,
                                                                   const hevsize::v1::WatchStudyRequest& req,
                                                                   bool throw_in,
                                                                   const std::function<grpc::Status()>& admit,
                                                                   std::function<void()> release);

// The caller a watch limit counts against: "token:NAME" under --tokens
// (`tokens` not null), else "peer:" and the peer's address without its port
// ("peer:ipv4:127.0.0.1").
std::string WatchCaller(const TokenTable* tokens, const grpc::ServerContextBase& context);

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_RPC_WATCH_REACTOR_H_
