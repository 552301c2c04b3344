// Copyright 2026 The hevsize Authors.
#include "server/http/http_events.h"

#include <chrono>
#include <utility>
#include <vector>

#include "api/display.h"
#include "api/proto_json.h"
#include "engine/common/check.h"
#include "hevsize/v1/sizing_service.pb.h"
#include "server/http/http_api.h"
#include "server/study/study_record.h"

namespace hevsize::server {

namespace {
constexpr int kEventsPerRead = 500;
}  // namespace

StudyEventFeed::StudyEventFeed(Store* store, StudyManager* manager, SizingServiceImpl* limits,
                               EventFeedOptions options)
    : store_(store), manager_(manager), limits_(limits), options_(options) {
  HEVSIZE_CHECK(options_.max_streams >= 1 && options_.heartbeat_ms >= 10) << "EventFeedOptions out of range";
}

StudyEventFeed::~StudyEventFeed() {
  Shutdown();
  MutexLock lock(&mu_);
  HEVSIZE_CHECK(open_.empty()) << "a dashboard event stream outlived its feed";
}

int StudyEventFeed::OpenStreams() const {
  MutexLock lock(&mu_);
  return static_cast<int>(open_.size());
}

grpc::Status StudyEventFeed::EventText(const StoredEvent& event, std::string* out) {
  hevsize::v1::StudyEvent e;
  if (!e.ParseFromString(event.payload)) {
    return grpc::Status(grpc::StatusCode::DATA_LOSS, "event " + std::to_string(event.sequence) + " is damaged");
  }
  const std::string json = api::MessageToJsonText(e);
  out->clear();
  out->reserve(json.size() + json.size() / 8 + 32);
  *out += "id: " + std::to_string(event.sequence) + "\n";
  std::size_t at = 0;
  while (at < json.size()) {
    std::size_t nl = json.find('\n', at);
    if (nl == std::string::npos) nl = json.size();
    *out += "data: ";
    out->append(json, at, nl - at);
    *out += '\n';
    at = nl + 1;
  }
  *out += '\n';
  return grpc::Status::OK;
}

grpc::Status StudyEventFeed::Open(const std::string& id, std::int64_t after, const std::string& caller,
                                  std::unique_ptr<Stream>* out) {
  if (id.empty()) return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "study id is empty");
  if (id.size() > kMaxIdBytes) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "study id has " + std::to_string(id.size()) +
                                                                " bytes; at most " + std::to_string(kMaxIdBytes));
  }
  if (after < 0) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                        "after = " + std::to_string(after) + " (Last-Event-ID or ?after=) must be >= 0");
  }
  auto row = store_->GetStudyState(id);
  if (!row.ok()) return ClientMessage("DashboardEvents", ToGrpc(row.status()));
  if (!*row) return grpc::Status(grpc::StatusCode::NOT_FOUND, "study '" + api::DisplayString(id) + "' does not exist");
  {
    MutexLock lock(&mu_);
    if (stopping_) return grpc::Status(grpc::StatusCode::UNAVAILABLE, "the server is shutting down");
    if (static_cast<int>(open_.size()) >= options_.max_streams) {
      return grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                          "the dashboard has " + std::to_string(open_.size()) +
                              " open event streams, the limit --http-max-event-streams = " +
                              std::to_string(options_.max_streams) + "; retry later");
    }
    if (grpc::Status s = limits_->AcquireWatch(caller); !s.ok()) return s;
    std::unique_ptr<Stream> stream(new Stream(this, id, after, caller));
    open_.insert(stream.get());
    *out = std::move(stream);
  }
  Stream* s = out->get();
  s->subscription_ = manager_->Subscribe(id, [s](std::int64_t sequence) { s->Wake(sequence < 0); });
  return grpc::Status::OK;
}

void StudyEventFeed::Shutdown() {
  MutexLock lock(&mu_);
  stopping_ = true;
  for (Stream* s : open_) s->Wake(true);
}

void StudyEventFeed::Remove(Stream* s) {
  MutexLock lock(&mu_);
  open_.erase(s);
}

StudyEventFeed::Stream::Stream(StudyEventFeed* feed, std::string id, std::int64_t after, std::string caller)
    : feed_(feed), id_(std::move(id)), after_(after), caller_(std::move(caller)) {}

StudyEventFeed::Stream::~Stream() {
  if (subscription_ != 0) feed_->manager_->Unsubscribe(subscription_);  // no Wake from the manager after this
  feed_->Remove(this);  // nor from Shutdown
  feed_->limits_->ReleaseWatch(caller_);
}

void StudyEventFeed::Stream::Wake(bool stop) {
  {
    MutexLock lock(&mu_);
    woken_ = true;
    stop_ = stop_ || stop;
  }
  cv_.Signal();
}

void StudyEventFeed::Stream::Run(const std::function<bool(std::string_view)>& write) {
  if (!write("retry: 2000\n\n")) return;
  Store* const store = feed_->store_;
  std::string text;
  while (true) {
    {
      MutexLock lock(&mu_);
      if (stop_) return;
      woken_ = false;
    }
    // The row first: finished, and no event after after_ read after it,
    // ends the stream (as WatchStudy).
    auto row = store->GetStudyState(id_);  // not the row's spec and result bytes
    grpc::Status failed;
    if (!row.ok()) {
      failed = ClientMessage("DashboardEvents", ToGrpc(row.status()));
    } else if (!*row) {
      failed = grpc::Status(grpc::StatusCode::NOT_FOUND, "study '" + api::DisplayString(id_) + "' does not exist");
    }
    StatusOr<std::vector<StoredEvent>> events = std::vector<StoredEvent>{};
    if (failed.ok()) {
      events = store->ListEvents(id_, after_, kEventsPerRead);
      if (!events.ok()) failed = ClientMessage("DashboardEvents", ToGrpc(events.status()));
    }
    // The end of a study that ended FAILED with its store (in memory only,
    // StudyManager::UnstoredEndOf, as WatchStudy sends it): its final event,
    // then the end. False when it has none.
    const auto lost_end = [&]() -> bool {
      auto end = feed_->manager_->UnstoredEndOf(id_);
      if (!end) return false;
      if (after_ < end->finished.sequence) {
        if (EventText(end->finished, &text).ok() && !write(text)) return true;
        after_ = end->finished.sequence;
      }
      write("event: end\ndata: {\"state\": \"" +
            hevsize::v1::StudyState_Name(static_cast<hevsize::v1::StudyState>(end->row.state)) +
            "\", \"lastSequence\": \"" + std::to_string(after_) + "\"}\n\n");
      return true;
    };
    if (!failed.ok()) {
      if (lost_end()) return;  // a lost file may refuse reads
      std::string body = ErrorReply(failed).body;
      std::string line;
      for (char c : body) {
        if (c == '\n') continue;
        line += c;
      }
      write("event: error\ndata: " + line + "\n\n");
      return;
    }
    if (!events->empty()) {
      std::string batch;
      for (const StoredEvent& e : *events) {
        if (grpc::Status s = EventText(e, &text); !s.ok()) {
          write("event: error\ndata: {\"error\": {\"code\": 500, \"status\": \"DATA_LOSS\", \"message\": \"" +
                s.error_message() + "\"}}\n\n");
          return;
        }
        batch += text;
        after_ = e.sequence;
      }
      if (!write(batch)) return;
      continue;
    }
    if (IsFinished((*row)->state) && after_ >= (*row)->last_sequence) {
      write("event: end\ndata: {\"state\": \"" +
            hevsize::v1::StudyState_Name(static_cast<hevsize::v1::StudyState>((*row)->state)) +
            "\", \"lastSequence\": \"" + std::to_string(after_) + "\"}\n\n");
      return;
    }
    if (!IsFinished((*row)->state) && lost_end()) return;
    if (feed_->manager_->shutting_down()) return;
    bool timed_out = false;
    {
      MutexLock lock(&mu_);
      if (!woken_ && !stop_) {
        timed_out = cv_.WaitWithTimeout(&mu_, std::chrono::milliseconds(feed_->options_.heartbeat_ms));
      }
      if (stop_) return;
      if (woken_) timed_out = false;
    }
    if (timed_out && !write(": heartbeat\n\n")) return;
  }
}

}  // namespace hevsize::server
