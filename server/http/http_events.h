// Copyright 2026 The hevsize Authors.
//
// The dashboard's live feed: a study's events as server-sent events
// (text/event-stream), fed by the same event stream as WatchStudy -- the
// events table, read after a sequence number, and StudyManager::Subscribe's
// notification of each newly stored event -- so a browser sees exactly what
// a WatchStudy client sees:
//
//   retry: 2000
//
//   id: 17                       the StudyEvent's sequence
//   data: {                      its proto3 JSON (api::MessageToJsonText),
//   data:   "sequence": "17",    one `data:` line per line of that text
//   data:   ...                  (an SSE client joins them with "\n")
//   data: }
//
//   : heartbeat                  every heartbeat_ms without an event
//
//   event: end                   the study is finished and every event sent
//   data: {"state": "STUDY_STATE_SUCCEEDED", "lastSequence": "42"}
//
// Resuming: a stream starts after `after` (the Last-Event-ID header or
// ?after=), so a client that reconnects with the last id it saw gets every
// later event once: no gaps and no duplicates (sequences are 1, 2, ... per
// study and never rewritten, also across a server restart's replay).
//
// Limits: at most EventFeedOptions::max_streams open at once (each holds one
// of the HTTP server's threads), and each stream also takes a slot of the
// gRPC service's watch limits (SizingServiceImpl::AcquireWatch: the same
// --max-watch-streams and --max-watch-streams-per-caller as WatchStudy);
// beyond either, Open is RESOURCE_EXHAUSTED naming the limit.
//
// Thread-safe. A Stream runs on the caller's thread (blocking between
// events, holding no lock the writer or gRPC need).
#ifndef HEVSIZE_SERVER_HTTP_HTTP_EVENTS_H_
#define HEVSIZE_SERVER_HTTP_HTTP_EVENTS_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <string_view>

#include <grpcpp/grpcpp.h>

#include "absl/base/thread_annotations.h"
#include "server/common/mutex.h"
#include "server/rpc/sizing_service.h"
#include "server/store/store.h"
#include "server/study/study_manager.h"

namespace hevsize::server {

struct EventFeedOptions {
  // SSE streams open at once (--http-max-event-streams), [1, 10000]; default 32.
  int max_streams = 32;
  // A comment line is sent after this long without an event [ms], [10, 600000];
  // default 15000. It keeps proxies from closing an idle stream and finds a
  // gone client.
  int heartbeat_ms = 15000;
};

class StudyEventFeed {
 public:
  class Stream;

  // `store` reads the study and its events (a read-only Store, see
  // Store::OpenReadOnly), `manager` notifies new events, `limits` owns the
  // watch slots. All outlive the feed and every stream.
  StudyEventFeed(Store* store, StudyManager* manager, SizingServiceImpl* limits, EventFeedOptions options = {});
  ~StudyEventFeed();

  // Opens a stream of study `id`'s events after sequence `after` for
  // `caller` (as SizingServiceImpl::AcquireWatch). INVALID_ARGUMENT for an
  // empty or too long id or a negative `after`, NOT_FOUND for an unknown
  // study, RESOURCE_EXHAUSTED beyond a limit, UNAVAILABLE after Shutdown.
  grpc::Status Open(const std::string& id, std::int64_t after, const std::string& caller,
                    std::unique_ptr<Stream>* out) ABSL_LOCKS_EXCLUDED(mu_);

  // Ends every stream (each returns from Run within one wake-up) and
  // refuses new ones. Idempotent.
  void Shutdown() ABSL_LOCKS_EXCLUDED(mu_);

  int OpenStreams() const ABSL_LOCKS_EXCLUDED(mu_);

  // The SSE text of one stored event: "id: N\n" and its JSON as data lines,
  // ending in a blank line. DATA_LOSS when the payload does not parse.
  static grpc::Status EventText(const StoredEvent& event, std::string* out);

 private:
  friend class Stream;
  void Remove(Stream* s) ABSL_LOCKS_EXCLUDED(mu_);

  Store* const store_;
  StudyManager* const manager_;
  SizingServiceImpl* const limits_;
  const EventFeedOptions options_;

  mutable Mutex mu_;
  std::set<Stream*> open_ ABSL_GUARDED_BY(mu_);
  bool stopping_ ABSL_GUARDED_BY(mu_) = false;
};

class StudyEventFeed::Stream {
 public:
  ~Stream();  // unsubscribes and gives both slots back

  // Writes the stream (see the file comment) through `write`, which returns
  // false when the client went away. Returns when the study is finished and
  // every event was written (after "event: end"), the client went away, the
  // manager or the feed shuts down, or a read fails (after an "event: error"
  // whose data is the JSON error of server/http/http_api.h). Call once.
  void Run(const std::function<bool(std::string_view)>& write) ABSL_LOCKS_EXCLUDED(mu_);

  // Events written so far (tests).
  std::int64_t last_sequence() const { return after_; }

 private:
  friend class StudyEventFeed;
  Stream(StudyEventFeed* feed, std::string id, std::int64_t after, std::string caller);
  void Wake(bool stop) ABSL_LOCKS_EXCLUDED(mu_);

  StudyEventFeed* const feed_;
  const std::string id_;
  std::int64_t after_;
  const std::string caller_;
  std::int64_t subscription_ = 0;

  Mutex mu_;
  CondVar cv_;
  bool woken_ ABSL_GUARDED_BY(mu_) = false;
  bool stop_ ABSL_GUARDED_BY(mu_) = false;
};

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_HTTP_HTTP_EVENTS_H_
