// Copyright 2026 The hevsize Authors.
#include "client/watch.h"

#include <algorithm>
#include <memory>

#include "client/render.h"

namespace hevsize::client {

namespace v1 = hevsize::v1;

namespace {

bool IsReconnectableCode(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK:  // the stream ended without TYPE_FINISHED: dropped
    case grpc::StatusCode::UNAVAILABLE:
    case grpc::StatusCode::CANCELLED:
    case grpc::StatusCode::ABORTED:
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
    case grpc::StatusCode::DEADLINE_EXCEEDED: return true;
    default: return false;
  }
}

}  // namespace

WatchOutcome RunWatchLoop(const WatchAttempt& attempt, const WatchPolicy& policy,
                          const std::function<void(const v1::StudyEvent&)>& on_event,
                          const std::function<double()>& now_s, const std::function<void(double)>& sleep_s,
                          const WatchReconnectNotice& on_reconnect) {
  WatchOutcome o;
  double last_progress_s = now_s();
  double backoff_s = policy.initial_backoff_s;
  const auto filter = [&](const v1::StudyEvent& ev) {
    if (o.finished || ev.sequence() <= o.last_sequence) return;
    o.last_sequence = ev.sequence();
    last_progress_s = now_s();
    backoff_s = policy.initial_backoff_s;
    on_event(ev);
    if (ev.type() == v1::StudyEvent::TYPE_FINISHED) {
      o.finished = true;
      o.state = ev.state();
    }
  };
  while (true) {
    ++o.attempts;
    grpc::Status s = attempt(o.last_sequence, filter);
    if (o.finished) {
      o.error = grpc::Status::OK;
      return o;
    }
    if (!IsReconnectableCode(s.error_code())) {
      o.error = s;
      return o;
    }
    if (s.ok()) s = grpc::Status(grpc::StatusCode::UNAVAILABLE, "the event stream ended before the study finished");
    const double quiet_s = now_s() - last_progress_s;
    if (quiet_s >= policy.give_up_s) {
      o.error = s;
      o.gave_up = true;
      return o;
    }
    const double wait_s = std::min(backoff_s, policy.give_up_s - quiet_s);
    if (on_reconnect) on_reconnect(s, o.last_sequence, wait_s);
    sleep_s(wait_s);
    backoff_s = std::min(backoff_s * 2, policy.max_backoff_s);
  }
}

WatchAttempt StreamAttempt(v1::SizingService::StubInterface& stub, const std::string& id) {
  return [&stub, id](int64_t after, const std::function<void(const v1::StudyEvent&)>& on_event) {
    grpc::ClientContext context;  // no deadline: a study may run for hours
    v1::WatchStudyRequest request;
    request.set_id(id);
    request.set_after_sequence(after);
    std::unique_ptr<grpc::ClientReaderInterface<v1::StudyEvent>> reader = stub.WatchStudy(&context, request);
    v1::StudyEvent event;
    while (reader->Read(&event)) {
      on_event(event);
      if (event.type() == v1::StudyEvent::TYPE_FINISHED) {
        context.TryCancel();  // nothing follows; do not wait for the server to close
        break;
      }
    }
    return reader->Finish();
  };
}

void ProgressPrinter::Event(const v1::StudyEvent& ev) {
  const v1::StudyState state = ev.type() == v1::StudyEvent::TYPE_FINISHED ? ev.state() : v1::STUDY_STATE_RUNNING;
  const std::string line = FormatProgressLine(ev.progress(), state);
  if (!tty_) {
    // A log, not an animation: phases, optimizer steps, the end, and every
    // 25th evaluation.
    if (ev.type() == v1::StudyEvent::TYPE_EVALUATION && ev.progress().done() % 25 != 0) return;
    err_ << line;
    if (ev.type() != v1::StudyEvent::TYPE_EVALUATION && !ev.message().empty()) err_ << "  " << OneLine(ev.message());
    err_ << "\n" << std::flush;
    return;
  }
  if (ev.type() == v1::StudyEvent::TYPE_PHASE) EndLine();
  err_ << "\r" << line;
  if (line.size() < drawn_) err_ << std::string(drawn_ - line.size(), ' ');
  err_ << std::flush;
  drawn_ = line.size();
  open_ = true;
}

void ProgressPrinter::Note(const std::string& text) {
  EndLine();
  err_ << text << "\n" << std::flush;
}

void ProgressPrinter::EndLine() {
  if (open_) err_ << "\n" << std::flush;
  open_ = false;
  drawn_ = 0;
}

}  // namespace hevsize::client
