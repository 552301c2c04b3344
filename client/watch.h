// Copyright 2026 The hevsize Authors.
//
// `hevsize watch`: the reconnecting WatchStudy loop (RunWatchLoop, pure over
// its seams: the stream, the clock, the sleep) and the progress display on
// stderr (ProgressPrinter). WatchStudy has no deadline: a study may run for
// hours; a watch that sees no new event for 60 s gives up (exit 5).
//
// Thread safety: RunWatchLoop is reentrant; a ProgressPrinter is for one
// thread.
#ifndef HEVSIZE_CLIENT_WATCH_H_
#define HEVSIZE_CLIENT_WATCH_H_

#include <grpcpp/grpcpp.h>

#include <cstdint>
#include <functional>
#include <ostream>
#include <string>

#include "hevsize/v1/sizing_service.grpc.pb.h"
#include "hevsize/v1/sizing_service.pb.h"

namespace hevsize::client {

struct WatchPolicy {
  double initial_backoff_s = 0.2;  // first wait before a reconnect
  double max_backoff_s = 5;        // the wait doubles up to this
  double give_up_s = 60;           // without a new event for this long: give up
};

// One WatchStudy stream from `after_sequence`: calls `on_event` for every
// event read and returns the stream's final status. The seam that tests
// replace (the real one opens a stream on the stub).
using WatchAttempt = std::function<grpc::Status(int64_t after_sequence,
                                                const std::function<void(const hevsize::v1::StudyEvent&)>& on_event)>;

struct WatchOutcome {
  bool finished = false;            // a TYPE_FINISHED event arrived
  hevsize::v1::StudyState state = hevsize::v1::STUDY_STATE_UNSPECIFIED;  // its final state
  int64_t last_sequence = 0;        // of the last event shown
  grpc::Status error;               // when !finished: why the watch stopped
  bool gave_up = false;             // stopped after give_up_s without progress
  int attempts = 0;                 // streams opened
};

// Watches until a TYPE_FINISHED event. Each event whose sequence is greater
// than the last one shown goes to `on_event` (so no event is shown twice,
// even if a server re-sends). When a stream ends without TYPE_FINISHED -- an
// OK end (dropped), UNAVAILABLE, CANCELLED, ABORTED, RESOURCE_EXHAUSTED or
// DEADLINE_EXCEEDED -- it reconnects from the last sequence seen after a
// backoff (initial_backoff_s doubling to max_backoff_s, reset by every new
// event), until give_up_s pass without a new event (gave_up, error = the
// last status, UNAVAILABLE if that was OK). Any other code (NOT_FOUND,
// INVALID_ARGUMENT, INTERNAL, ...) stops at once. `now_s` is a monotonic
// clock in seconds and `sleep_s` waits; both are seams for tests.
// `on_reconnect` (may be empty) is told before each wait: the status that
// ended the stream, the sequence it resumes after, and the wait in seconds.
using WatchReconnectNotice = std::function<void(const grpc::Status& why, int64_t after_sequence, double wait_s)>;
WatchOutcome RunWatchLoop(const WatchAttempt& attempt, const WatchPolicy& policy,
                          const std::function<void(const hevsize::v1::StudyEvent&)>& on_event,
                          const std::function<double()>& now_s, const std::function<void(double)>& sleep_s,
                          const WatchReconnectNotice& on_reconnect = {});

// The real WatchAttempt: one WatchStudy stream of study `id` on `stub`, no
// deadline, cancelled as soon as the TYPE_FINISHED event is read.
WatchAttempt StreamAttempt(hevsize::v1::SizingService::StubInterface& stub, const std::string& id);

// The progress display of `watch` on stderr: one line redrawn with '\r' on a
// terminal (a phase change keeps the previous line), plain lines otherwise
// (phases, optimizer steps, the end, every 25th evaluation).
class ProgressPrinter {
 public:
  ProgressPrinter(std::ostream& err, bool tty) : err_(err), tty_(tty) {}

  // Shows one event.
  void Event(const hevsize::v1::StudyEvent& ev);
  // A line that stays (a reconnect notice), below the current bar.
  void Note(const std::string& text);
  // Ends the redrawn line, if one is open.
  void EndLine();

 private:
  std::ostream& err_;
  const bool tty_;
  size_t drawn_ = 0;
  bool open_ = false;
};

}  // namespace hevsize::client

#endif  // HEVSIZE_CLIENT_WATCH_H_
