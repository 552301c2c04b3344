// Copyright 2026 The hevsize Authors.
//
// server/http/http_events.h through the real server: a study's server-sent
// events are WatchStudy's events (same sequences, same messages), resume
// after Last-Event-ID or ?after= without a duplicate, survive a server
// restart, send heartbeats, and are bounded by their own limit and by the
// shared watch limits.
#include "server/http/http_events.h"

#include <unistd.h>

#include <atomic>
#include <string>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "api/proto_json.h"
#include "tests/server/http/http_client.h"
#include "tests/server/server_process.h"
#include "tests/test_support.h"

namespace hevsize::server {
namespace {

namespace v1 = hevsize::v1;
using ::hevsize::testing::Deadline;
using ::hevsize::testing::HttpGet;
using ::hevsize::testing::MakeTempDir;
using ::hevsize::testing::ReadSse;
using ::hevsize::testing::ServerProcess;
using ::hevsize::testing::SseResult;
using ::hevsize::testing::StatusIs;
using ::testing::HasSubstr;

// Every event of a finished study through WatchStudy.
std::vector<v1::StudyEvent> WatchAll(v1::SizingService::Stub* stub, const std::string& id, std::int64_t after = 0) {
  v1::WatchStudyRequest req;
  req.set_id(id);
  req.set_after_sequence(after);
  auto context = Deadline(120);
  auto reader = stub->WatchStudy(context.get(), req);
  std::vector<v1::StudyEvent> out;
  v1::StudyEvent e;
  while (reader->Read(&e)) out.push_back(e);
  EXPECT_TRUE(reader->Finish().ok());
  return out;
}

// A study that runs for a while (a 2000-point DOE on the short cycle, one
// worker: ~20 s); the tests cancel it.
v1::StudySpec LongSpec() {
  v1::StudySpec spec = testing::SmallSpec();
  spec.set_doe_size(2000);
  spec.set_max_evaluations(5000);
  spec.mutable_lhs()->set_iterations(0);  // no exchange search: the DOE starts at once
  return spec;
}

class DashboardEventsTest : public ::testing::Test {
 protected:
  void Start(std::vector<std::string> args = {"--workers", "2"}) {
    server_ = std::make_unique<ServerProcess>(MakeTempDir(), std::move(args));
    server_->enable_dashboard();
    ASSERT_TRUE(server_->Start()) << server_->log();
    ASSERT_TRUE(testing::PutShortCycle(server_->stub()).ok());
  }
  std::string Submit(const v1::StudySpec& spec) {
    v1::SubmitStudyRequest req;
    *req.mutable_spec() = spec;
    v1::Study study;
    EXPECT_TRUE(server_->stub()->SubmitStudy(Deadline().get(), req, &study).ok());
    return study.id();
  }
  void Cancel(const std::string& id) {
    v1::CancelStudyRequest req;
    req.set_id(id);
    v1::Study s;
    EXPECT_TRUE(server_->stub()->CancelStudy(Deadline().get(), req, &s).ok());
  }
  std::unique_ptr<ServerProcess> server_;
};

// The data of each event parsed back into a StudyEvent.
std::vector<v1::StudyEvent> Parse(const SseResult& r) {
  std::vector<v1::StudyEvent> out;
  for (const auto& e : r.events) {
    if (e.event != "message") continue;
    v1::StudyEvent parsed;
    EXPECT_TRUE(api::MessageFromJsonText(e.data, "sse", &parsed).ok()) << e.data;
    EXPECT_EQ(e.id, std::to_string(parsed.sequence())) << "id: is the event's sequence";
    out.push_back(parsed);
  }
  return out;
}

TEST_F(DashboardEventsTest, StreamsWatchStudysEventsOnceEachThenEnds) {
  Start();
  const std::string id = Submit(testing::SmallSpec());
  const SseResult live = ReadSse(server_->http_port(), "/api/v1/studies/" + id + "/events", {}, nullptr);
  ASSERT_EQ(live.status, 200) << live.error_body;
  ASSERT_TRUE(live.ended);
  EXPECT_EQ(live.events.back().event, "end");
  EXPECT_THAT(live.events.back().data, HasSubstr("\"state\": \"STUDY_STATE_SUCCEEDED\""));
  const std::vector<v1::StudyEvent> sse = Parse(live);
  const std::vector<v1::StudyEvent> grpc = WatchAll(server_->stub(), id);
  ASSERT_EQ(sse.size(), grpc.size());
  ASSERT_FALSE(sse.empty());
  for (std::size_t i = 0; i < sse.size(); ++i) {
    EXPECT_EQ(sse[i].sequence(), static_cast<std::int64_t>(i + 1)) << "1, 2, ... without gaps or repeats";
    EXPECT_EQ(sse[i].SerializeAsString(), grpc[i].SerializeAsString()) << "event " << i + 1;
  }
  EXPECT_EQ(sse.back().type(), v1::StudyEvent::TYPE_FINISHED);
  EXPECT_THAT(live.events.back().data, HasSubstr("\"lastSequence\": \"" + std::to_string(sse.size()) + "\""));
}

TEST_F(DashboardEventsTest, ResumesAfterLastEventIdOrAfterWithoutARepeat) {
  Start();
  const v1::Study done = testing::SubmitAndWait(server_->stub(), testing::SmallSpec());
  const std::int64_t n = done.progress().last_sequence();
  ASSERT_GT(n, 10);
  const std::string path = "/api/v1/studies/" + done.id() + "/events";
  const auto by_query = Parse(ReadSse(server_->http_port(), path + "?after=7", {}, nullptr));
  ASSERT_EQ(static_cast<std::int64_t>(by_query.size()), n - 7);
  EXPECT_EQ(by_query.front().sequence(), 8);
  // A reconnecting EventSource sends Last-Event-ID and its original URL:
  // the header wins.
  const auto by_header = Parse(ReadSse(server_->http_port(), path + "?after=2", {{"Last-Event-ID", "9"}}, nullptr));
  ASSERT_EQ(static_cast<std::int64_t>(by_header.size()), n - 9);
  EXPECT_EQ(by_header.front().sequence(), 10);
  const SseResult none = ReadSse(server_->http_port(), path + "?after=" + std::to_string(n), {}, nullptr);
  EXPECT_TRUE(none.ended);
  EXPECT_EQ(none.events.size(), 1u) << "only the end";
}

TEST_F(DashboardEventsTest, BadRequestsAreJsonErrors) {
  Start();
  const int port = server_->http_port();
  auto r = HttpGet(port, "/api/v1/studies/st-none/events");
  EXPECT_EQ(r.status, 404);
  EXPECT_THAT(r.body, HasSubstr("study 'st-none' does not exist"));
  r = HttpGet(port, "/api/v1/studies/st-none/events?after=-1");
  EXPECT_EQ(r.status, 400);
  EXPECT_THAT(r.body, HasSubstr("query parameter after = -1 is outside"));
  r = HttpGet(port, "/api/v1/studies/st-none/events", {{"Last-Event-ID", "abc"}});
  EXPECT_EQ(r.status, 400);
  EXPECT_THAT(r.body, HasSubstr("query parameter Last-Event-ID = 'abc' is not an integer"));
  r = HttpGet(port, "/api/v1/studies/st-none/events?since=3");
  EXPECT_EQ(r.status, 400);
  EXPECT_THAT(r.body, HasSubstr("unknown query parameter 'since' (known: after)"));
}

TEST_F(DashboardEventsTest, AServerRestartMidStudyResumesWithoutADuplicateOrAGap) {
  Start({"--workers", "1"});
  v1::StudySpec spec = testing::SmallSpec();
  spec.set_doe_size(60);  // ~80 events: long enough to stop the server in the middle
  const std::string id = Submit(spec);
  const std::string path = "/api/v1/studies/" + id + "/events";
  const SseResult first =
      ReadSse(server_->http_port(), path, {}, [](const SseResult& r) { return r.events.size() >= 5; });
  // (A chunk may carry more than 5 events: the reader keeps every one it parsed.)
  ASSERT_GE(first.events.size(), 5u) << first.error_body;
  std::vector<v1::StudyEvent> seen = Parse(first);
  EXPECT_EQ(server_->Stop(), 0);
  ASSERT_TRUE(server_->Start()) << server_->log();  // same database, same dashboard port
  const SseResult rest = ReadSse(server_->http_port(), path, {{"Last-Event-ID", first.events.back().id}}, nullptr);
  ASSERT_TRUE(rest.ended) << rest.error_body;
  for (const auto& e : Parse(rest)) seen.push_back(e);
  const v1::Study done = testing::WaitFinished(server_->stub(), id);
  ASSERT_EQ(static_cast<std::int64_t>(seen.size()), done.progress().last_sequence());
  for (std::size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(seen[i].sequence(), static_cast<std::int64_t>(i + 1));
}

TEST_F(DashboardEventsTest, HeartbeatsKeepAQuietStreamAlive) {
  // One study runs (a 150-point DOE, ~2 s); a second one waits in the queue
  // meanwhile and has no event to send.
  Start({"--workers", "1", "--http-heartbeat-ms", "50"});
  v1::StudySpec first = testing::SmallSpec();
  first.set_doe_size(150);
  Submit(first);
  const std::string queued = Submit(testing::SmallSpec());
  const SseResult r = ReadSse(server_->http_port(), "/api/v1/studies/" + queued + "/events", {},
                              [](const SseResult& s) { return s.comments >= 3; }, 60);
  EXPECT_EQ(r.status, 200);
  EXPECT_GE(r.comments, 3) << "a heartbeat every 50 ms";
}

TEST_F(DashboardEventsTest, StreamsAreBoundedByTheirLimitAndTheWatchLimits) {
  Start({"--workers", "1", "--http-max-event-streams", "1", "--max-watch-streams", "2"});
  const std::string id = Submit(LongSpec());
  const std::string path = "/api/v1/studies/" + id + "/events";
  std::atomic<bool> release{false};
  std::atomic<int> open_status{0};
  std::thread holder([&] {
    const SseResult r = ReadSse(server_->http_port(), path, {}, [&](const SseResult& s) {
      open_status = s.status;
      return release.load();
    });
    open_status = r.status;
  });
  for (int i = 0; i < 600 && open_status.load() != 200; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_EQ(open_status.load(), 200);
  auto r = HttpGet(server_->http_port(), path);
  EXPECT_EQ(r.status, 429);
  EXPECT_THAT(r.body, HasSubstr("\"status\": \"RESOURCE_EXHAUSTED\""));
  EXPECT_THAT(r.body, HasSubstr("the limit --http-max-event-streams = 1"));
  // The open SSE stream holds one of the two gRPC watch slots: one WatchStudy
  // still opens, a second is RESOURCE_EXHAUSTED.
  v1::WatchStudyRequest req;
  req.set_id(id);
  auto c1 = Deadline(30);
  auto w1 = server_->stub()->WatchStudy(c1.get(), req);
  v1::StudyEvent e;
  EXPECT_TRUE(w1->Read(&e));
  auto c2 = Deadline(30);
  auto w2 = server_->stub()->WatchStudy(c2.get(), req);
  EXPECT_FALSE(w2->Read(&e));
  EXPECT_THAT(w2->Finish(), StatusIs(grpc::StatusCode::RESOURCE_EXHAUSTED, HasSubstr("--max-watch-streams = 2")));
  c1->TryCancel();
  w1->Finish();
  release = true;
  // SIGKILL: a cancel would wait for the running 2000-design DOE batch; the
  // open stream ends with the connection.
  server_->Kill();
  holder.join();
}

// A study that ends FAILED because its database file was deleted ends in
// memory only (StudyManager::UnstoredEndOf): its stream still gets the
// final TYPE_FINISHED event and an end of state FAILED, as WatchStudy does.
TEST_F(DashboardEventsTest, AStudyEndedByItsDatabasesLossEndsItsStreamFailed) {
  Start({"--workers", "1"});
  const std::string id = Submit(LongSpec());
  std::atomic<bool> opened{false};
  SseResult live;
  std::thread reader([&] {
    live = ReadSse(server_->http_port(), "/api/v1/studies/" + id + "/events", {}, [&](const SseResult& r) {
      if (!r.events.empty()) opened = true;  // the stream is open and has sent its first event
      return false;
    });
  });
  for (int i = 0; i < 600 && !opened.load(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(opened.load());
  ASSERT_EQ(::unlink(server_->db_path().c_str()), 0);
  reader.join();  // ends by itself: no cancel, no kill
  ASSERT_EQ(live.status, 200) << live.error_body;
  ASSERT_TRUE(live.ended);
  EXPECT_EQ(live.events.back().event, "end");
  EXPECT_THAT(live.events.back().data, HasSubstr("\"state\": \"STUDY_STATE_FAILED\""));
  const std::vector<v1::StudyEvent> sse = Parse(live);
  ASSERT_FALSE(sse.empty());
  EXPECT_EQ(sse.back().type(), v1::StudyEvent::TYPE_FINISHED);
  EXPECT_EQ(sse.back().state(), v1::STUDY_STATE_FAILED);
  EXPECT_THAT(sse.back().message(), HasSubstr("was deleted while open"));
  server_->Kill();
}

}  // namespace
}  // namespace hevsize::server
