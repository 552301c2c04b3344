// Copyright 2026 The hevsize Authors.
//
// server/observability/metrics.cc: the exposition of hand-fed recordings, and the real
// hevsize-server's /metrics (--metrics-listen 127.0.0.1:0) scraped with a
// plain HTTP/1.0 GET on 127.0.0.1 before and after a small study.
#include "server/observability/metrics.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/server/server_process.h"
#include "tests/test_support.h"

namespace hevsize::testing {
namespace {

using ::hevsize::testing::StatusIs;
using ::testing::HasSubstr;
using ::testing::Not;
namespace v1 = hevsize::v1;
using server::MetricsSources;
using server::ServerMetrics;
using Dp = engine::DpOutcome::Status;

TEST(ServerMetricsTest, EvaluationsAreCountedByOutcomeAndStatusWithTheirDpTime) {
  ServerMetrics m;
  m.RecordEvaluation(true, Dp::kOptimal, 0.02);
  m.RecordEvaluation(true, Dp::kInfeasible, 0.2);
  m.RecordEvaluation(false, Dp::kOptimal, 99);  // a hit: its time is not a DP run
  m.RecordEvaluation(false, Dp::kOptimal, 0);
  const std::string t = m.Text();
  EXPECT_EQ(MetricSample(t, R"(hevsize_evaluations_total{outcome="computed",status="optimal"})"), 1);
  EXPECT_EQ(MetricSample(t, R"(hevsize_evaluations_total{outcome="computed",status="infeasible"})"), 1);
  EXPECT_EQ(MetricSample(t, R"(hevsize_evaluations_total{outcome="cache_hit",status="optimal"})"), 2);
  EXPECT_EQ(MetricSample(t, "hevsize_evaluation_dp_seconds_count"), 2);
  EXPECT_NEAR(MetricSample(t, "hevsize_evaluation_dp_seconds_sum"), 0.22, 1e-12);
  EXPECT_EQ(MetricSample(t, R"(hevsize_evaluation_dp_seconds_bucket{le="0.01"})"), 0);
  EXPECT_EQ(MetricSample(t, R"(hevsize_evaluation_dp_seconds_bucket{le="0.025"})"), 1);
  EXPECT_EQ(MetricSample(t, R"(hevsize_evaluation_dp_seconds_bucket{le="0.25"})"), 2);
  EXPECT_THAT(t, HasSubstr("# TYPE hevsize_evaluations_total counter"));
  EXPECT_THAT(t, HasSubstr("# TYPE hevsize_evaluation_dp_seconds histogram"));
  EXPECT_EQ(MetricSample(t, R"(hevsize_build_info{version="0.1.0"})"), 1);
}

TEST(ServerMetricsTest, RpcsAreCountedByMethodAndCodeAndWatchStreamsWhileOpen) {
  ServerMetrics m;
  const std::string get = "/hevsize.v1.SizingService/GetStudy";
  m.RpcStarted(get);
  m.RecordRpc(get, 0, 0.003);
  m.RecordRpc(get, 5, 0.0002);  // NOT_FOUND
  m.RpcStarted(server::kWatchStudyMethod);
  m.RpcStarted(server::kWatchStudyMethod);
  m.RpcEnded(server::kWatchStudyMethod);
  const std::string t = m.Text();
  EXPECT_EQ(MetricSample(t, R"(hevsize_rpcs_total{code="OK",method="/hevsize.v1.SizingService/GetStudy"})"), 1);
  EXPECT_EQ(MetricSample(t, R"(hevsize_rpcs_total{code="NOT_FOUND",method="/hevsize.v1.SizingService/GetStudy"})"), 1);
  EXPECT_EQ(MetricSample(t, R"(hevsize_rpc_duration_seconds_count{method="/hevsize.v1.SizingService/GetStudy"})"), 2);
  EXPECT_EQ(
      MetricSample(t, R"(hevsize_rpc_duration_seconds_bucket{method="/hevsize.v1.SizingService/GetStudy",le="0.0005"})"), 1);
  EXPECT_EQ(
      MetricSample(t, R"(hevsize_rpc_duration_seconds_bucket{method="/hevsize.v1.SizingService/GetStudy",le="0.005"})"), 2);
  EXPECT_EQ(MetricSample(t, R"(hevsize_rpcs_in_flight{method="/hevsize.v1.SizingService/GetStudy"})"), 1);
  EXPECT_EQ(MetricSample(t, R"(hevsize_rpcs_in_flight{method="/hevsize.v1.SizingService/WatchStudy"})"), 1);
  EXPECT_EQ(MetricSample(t, "hevsize_watch_streams_open"), 1);
}

TEST(ServerMetricsTest, MethodLabelsStopAtTheCapAndTheRestCountAsOther) {
  ServerMetrics m;
  const int n = static_cast<int>(server::kMaxMethodLabels) + 6;
  for (int i = 0; i < n; ++i) m.RecordRpc("/x/M" + std::to_string(i), 12, 0.001);  // UNIMPLEMENTED
  const std::string t = m.Text();
  EXPECT_EQ(MetricSum(t, "hevsize_rpcs_total{"), n);
  EXPECT_EQ(MetricSample(t, R"(hevsize_rpcs_total{code="UNIMPLEMENTED",method="other"})"), 6);
  EXPECT_EQ(MetricSample(t, R"(hevsize_rpcs_total{code="UNIMPLEMENTED",method="/x/M63"})"), 1);
  EXPECT_EQ(MetricSample(t, R"(hevsize_rpcs_total{code="UNIMPLEMENTED",method="/x/M64"})"), 0);
}

TEST(ServerMetricsTest, CommitsAndTheScrapeTimeGaugesAreExposed) {
  const std::string dir = MakeTempDir();
  const std::string db = dir + "/db.sqlite";
  std::ofstream(db) << std::string(1000, 'x');
  ServerMetrics m;
  m.RecordCommit(0.002, 3, true);
  m.RecordCommit(0.004, 1, false);
  MetricsSources sources;
  sources.study_queue_depth = [] { return std::int64_t{7}; };
  sources.evaluations_in_flight = [] { return std::int64_t{2}; };
  sources.studies_by_state = [] { return StatusOr<std::map<int, std::int64_t>>(std::map<int, std::int64_t>{{3, 2}, {5, 1}}); };
  sources.database_path = db;
  m.SetSources(sources);
  const std::string t = m.Text();
  EXPECT_EQ(MetricSample(t, "hevsize_store_commit_seconds_count"), 2);
  EXPECT_NEAR(MetricSample(t, "hevsize_store_commit_seconds_sum"), 0.006, 1e-12);
  EXPECT_EQ(MetricSample(t, R"(hevsize_store_commit_seconds_bucket{le="0.0025"})"), 1);
  EXPECT_EQ(MetricSample(t, "hevsize_store_commit_batch_size_sum"), 4);
  EXPECT_EQ(MetricSample(t, R"(hevsize_store_commit_batch_size_bucket{le="2"})"), 1);
  EXPECT_EQ(MetricSample(t, "hevsize_store_commit_failures_total"), 1);
  EXPECT_EQ(MetricSample(t, "hevsize_study_queue_depth"), 7);
  EXPECT_EQ(MetricSample(t, "hevsize_evaluations_in_flight"), 2);
  EXPECT_EQ(MetricSample(t, R"(hevsize_studies{state="SUCCEEDED"})"), 2);
  EXPECT_EQ(MetricSample(t, R"(hevsize_studies{state="CANCELLED"})"), 1);
  EXPECT_THAT(t, HasSubstr(R"(hevsize_studies{state="QUEUED"} 0)"));
  EXPECT_EQ(MetricSample(t, R"(hevsize_database_size_bytes{file="db"})"), 1000);
  EXPECT_THAT(t, HasSubstr(R"(hevsize_database_size_bytes{file="wal"} 0)"));
  // The process's own figures (process_metrics_test checks their values).
  EXPECT_THAT(t, HasSubstr("# TYPE process_cpu_seconds_total counter"));
  EXPECT_GT(MetricSample(t, "process_resident_memory_bytes"), 0);
  EXPECT_GT(MetricSample(t, "process_open_fds"), 2);
  EXPECT_GT(MetricSample(t, "process_start_time_seconds"), 1.7e9);  // after November 2023
}

TEST(ServerMetricsTest, ListenRejectsAnAddressWithoutAPortAndServesOnAFreePort) {
  ServerMetrics m;
  EXPECT_THAT(m.Listen("127.0.0.1"), StatusIs(StatusCode::kInvalidArgument, HasSubstr("--metrics-listen")));
  EXPECT_THAT(m.Listen("127.0.0.1:x"), StatusIs(StatusCode::kInvalidArgument, HasSubstr("HOST:PORT")));
  EXPECT_THAT(m.Listen("127.0.0.1:65536"), StatusIs(StatusCode::kInvalidArgument));
  EXPECT_THAT(m.Listen(":9464"), StatusIs(StatusCode::kInvalidArgument));
  EXPECT_TRUE(server::CheckMetricsAddress("[::1]:9464").ok());
  ASSERT_TRUE(m.Listen("127.0.0.1:0").ok());
  ASSERT_GT(m.port(), 0);
  m.RecordRpc("/a/B", 0, 0.001);
  EXPECT_EQ(MetricSample(ScrapeMetrics(m.port()), R"(hevsize_rpcs_total{code="OK",method="/a/B"})"), 1);
  ServerMetrics taken;
  EXPECT_THAT(taken.Listen("127.0.0.1:" + std::to_string(m.port())), StatusIs(StatusCode::kUnavailable));
}

// ---- the real server ----

class ServerMetricsEndpointTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server_ = std::make_unique<ServerProcess>(
        MakeTempDir(), std::vector<std::string>{"--workers", "2", "--metrics-listen", "127.0.0.1:0"});
    ASSERT_TRUE(server_->Start()) << server_->log();
    port_ = MetricsPortFromLog(server_->log());
    ASSERT_GT(port_, 0) << server_->log();
    ASSERT_TRUE(PutShortCycle(server_->stub()).ok());
  }
  void TearDown() override {
    if (server_) server_->Stop();
  }

  // Submits SmallSpec and polls GetStudy until it is finished (<= 120 s);
  // *get_calls counts the GetStudy calls made.
  v1::Study RunStudy(const std::string& request_id, int* get_calls) {
    v1::SubmitStudyRequest req;
    *req.mutable_spec() = SmallSpec();
    req.set_request_id(request_id);
    v1::Study study;
    EXPECT_TRUE(server_->stub()->SubmitStudy(Deadline().get(), req, &study).ok());
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (std::chrono::steady_clock::now() < deadline) {
      v1::GetStudyRequest get;
      get.set_id(study.id());
      v1::Study s;
      ++*get_calls;
      if (server_->stub()->GetStudy(Deadline().get(), get, &s).ok() && s.state() >= v1::STUDY_STATE_SUCCEEDED) {
        return s;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ADD_FAILURE() << "study " << study.id() << " did not finish";
    return study;
  }

  std::unique_ptr<ServerProcess> server_;
  int port_ = 0;
};

constexpr char kComputed[] = R"(hevsize_evaluations_total{outcome="computed",)";
constexpr char kHit[] = R"(hevsize_evaluations_total{outcome="cache_hit",)";
constexpr char kGetOk[] = R"(hevsize_rpcs_total{code="OK",method="/hevsize.v1.SizingService/GetStudy"})";
constexpr char kSubmitOk[] = R"(hevsize_rpcs_total{code="OK",method="/hevsize.v1.SizingService/SubmitStudy"})";

TEST_F(ServerMetricsEndpointTest, AStudyMovesTheCountersByItsOwnFigures) {
  const std::string before = ScrapeMetrics(port_);
  ASSERT_THAT(before, HasSubstr("hevsize_build_info"));
  EXPECT_EQ(MetricSum(before, kComputed), 0);
  EXPECT_EQ(MetricSample(before, R"(hevsize_studies{state="SUCCEEDED"})"), 0);
  EXPECT_EQ(MetricSample(before, "hevsize_watch_streams_open"), 0);

  int gets = 0;
  const v1::Study a = RunStudy("metrics-a", &gets);
  ASSERT_EQ(a.state(), v1::STUDY_STATE_SUCCEEDED) << a.message();
  ASSERT_GT(a.progress().computed(), 0);
  const std::string after = ScrapeMetrics(port_);
  // Every DP run of the study, and nothing else, was computed; each one has
  // its DP time observed.
  EXPECT_EQ(MetricSum(after, kComputed) - MetricSum(before, kComputed), a.progress().computed());
  EXPECT_EQ(MetricSum(after, kHit) - MetricSum(before, kHit), a.progress().cache_hits());
  EXPECT_EQ(MetricSample(after, "hevsize_evaluation_dp_seconds_count") - MetricSample(before, "hevsize_evaluation_dp_seconds_count"),
            a.progress().computed());
  EXPECT_GT(MetricSample(after, "hevsize_evaluation_dp_seconds_sum"), 0);
  EXPECT_EQ(MetricSample(after, kSubmitOk) - MetricSample(before, kSubmitOk), 1);
  EXPECT_EQ(MetricSample(after, kGetOk) - MetricSample(before, kGetOk), gets);
  EXPECT_EQ(MetricSample(after, R"(hevsize_studies{state="SUCCEEDED"})"), 1);
  EXPECT_EQ(MetricSample(after, R"(hevsize_studies{state="QUEUED"})"), 0);
  EXPECT_EQ(MetricSample(after, "hevsize_study_queue_depth"), 0);
  EXPECT_EQ(MetricSample(after, "hevsize_evaluations_in_flight"), 0);
  // Each computed point is stored once by the cache and linked once to the
  // study: at least that many writes were committed, none rolled back.
  EXPECT_GE(MetricSample(after, "hevsize_store_commit_batch_size_sum") - MetricSample(before, "hevsize_store_commit_batch_size_sum"),
            a.progress().computed() + a.progress().done());
  EXPECT_GT(MetricSample(after, "hevsize_store_commit_seconds_count"), MetricSample(before, "hevsize_store_commit_seconds_count"));
  EXPECT_EQ(MetricSample(after, "hevsize_store_commit_failures_total"), 0);
  EXPECT_GT(MetricSample(after, R"(hevsize_database_size_bytes{file="db"})") +
                MetricSample(after, R"(hevsize_database_size_bytes{file="wal"})"),
            0);

  // The same study again: all cache hits, nothing computed.
  gets = 0;
  const v1::Study b = RunStudy("metrics-b", &gets);
  ASSERT_EQ(b.state(), v1::STUDY_STATE_SUCCEEDED) << b.message();
  EXPECT_EQ(b.progress().computed(), 0);
  const std::string again = ScrapeMetrics(port_);
  EXPECT_EQ(MetricSum(again, kComputed), MetricSum(after, kComputed));
  EXPECT_EQ(MetricSum(again, kHit) - MetricSum(after, kHit), b.progress().cache_hits());
  EXPECT_EQ(MetricSample(again, kGetOk) - MetricSample(after, kGetOk), gets);
  EXPECT_EQ(MetricSample(again, R"(hevsize_studies{state="SUCCEEDED"})"), 2);
}

TEST_F(ServerMetricsEndpointTest, AnOpenWatchStreamIsCountedUntilItCloses) {
  // A study of 2000 DOE points (~10 s on 2 workers) stays RUNNING while the
  // stream is watched; it is cancelled at the end.
  v1::SubmitStudyRequest submit;
  *submit.mutable_spec() = SmallSpec();
  submit.mutable_spec()->set_doe_size(2000);
  v1::Study study;
  ASSERT_TRUE(server_->stub()->SubmitStudy(Deadline().get(), submit, &study).ok());
  {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
    v1::WatchStudyRequest req;
    req.set_id(study.id());
    auto reader = server_->stub()->WatchStudy(&ctx, req);
    v1::StudyEvent event;
    ASSERT_TRUE(reader->Read(&event));  // the stream is open on the server
    EXPECT_EQ(MetricSample(ScrapeMetrics(port_), "hevsize_watch_streams_open"), 1);
    ctx.TryCancel();
    while (reader->Read(&event)) {
    }
    reader->Finish();
  }
  // The server tears the call down shortly after the client cancels it.
  double open = 1;
  for (int i = 0; i < 200 && open != 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    open = MetricSample(ScrapeMetrics(port_), "hevsize_watch_streams_open");
  }
  EXPECT_EQ(open, 0);
  v1::CancelStudyRequest cancel;
  cancel.set_id(study.id());
  v1::Study cancelled;
  EXPECT_TRUE(server_->stub()->CancelStudy(Deadline().get(), cancel, &cancelled).ok());
}

TEST(ServerMetricsEndpointOffTest, ABadAddressExitsTwoNamingTheFlag) {
  ServerProcess server(MakeTempDir(), {"--metrics-listen", "localhost"});
  EXPECT_FALSE(server.Start());
  EXPECT_EQ(server.WaitExit(10000), 2);
  EXPECT_THAT(server.log(), HasSubstr("--metrics-listen"));
}

TEST(ServerMetricsEndpointOffTest, WithoutTheFlagNoMetricsPortIsOpened) {
  ServerProcess server(MakeTempDir());
  ASSERT_TRUE(server.Start()) << server.log();
  EXPECT_THAT(server.log(), Not(HasSubstr("metrics listening")));
  EXPECT_EQ(server.Stop(), 0);
}

}  // namespace
}  // namespace hevsize::testing
