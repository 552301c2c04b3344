// Copyright 2026 The hevsize Authors.
//
// The RPC log lines (server/rpc/rpc_logging.cc) and the study lifecycle lines,
// over the real hevsize-server on 127.0.0.1 (tests/server/server_process.h).
#include <chrono>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/common/json.h"
#include "tests/server/server_process.h"
#include "tests/test_support.h"

namespace hevsize::testing {
namespace {

using ::testing::HasSubstr;
using ::testing::MatchesRegex;
using ::testing::Not;
namespace v1 = hevsize::v1;

constexpr char kGetStudy[] = "/hevsize.v1.SizingService/GetStudy";

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty()) lines.push_back(line);
  }
  return lines;
}

// The lines of `log` that contain every one of `parts`.
std::vector<std::string> LinesWith(const std::string& log, const std::vector<std::string>& parts) {
  std::vector<std::string> out;
  for (const std::string& l : Lines(log)) {
    bool all = true;
    for (const std::string& p : parts) all = all && l.find(p) != std::string::npos;
    if (all) out.push_back(l);
  }
  return out;
}

// The server's x-request-id answer (initial metadata), or "".
std::string EchoedRequestId(const grpc::ClientContext& ctx) {
  const auto& md = ctx.GetServerInitialMetadata();
  const auto it = md.find("x-request-id");
  return it == md.end() ? "" : std::string(it->second.data(), it->second.size());
}

v1::Study WaitFinished(ServerProcess& server, const std::string& id) {
  v1::Study study;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline) {
    v1::GetStudyRequest req;
    req.set_id(id);
    if (server.stub()->GetStudy(Deadline().get(), req, &study).ok() && study.state() >= v1::STUDY_STATE_SUCCEEDED) {
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return study;
}

grpc::Status PutShortCycle(ServerProcess& server) {
  v1::PutCycleRequest req;
  req.set_name("short");
  req.set_csv(ShortCycleCsv());
  v1::Cycle resp;
  return server.stub()->PutCycle(Deadline().get(), req, &resp);
}

TEST(RpcLogging, AFailedRpcIsOneWarningLineWithItsMethodCodeAndEscapedError) {
  ServerProcess server(MakeTempDir(), {"--workers", "1"});
  ASSERT_TRUE(server.Start()) << server.log();
  auto ctx = Deadline();
  ctx->AddMetadata("x-request-id", "req 7 \"quoted\"");
  v1::GetStudyRequest req;
  req.set_id("no-such\"study");
  v1::Study study;
  const grpc::Status s = server.stub()->GetStudy(ctx.get(), req, &study);
  ASSERT_THAT(s, StatusIs(grpc::StatusCode::NOT_FOUND));
  EXPECT_EQ(EchoedRequestId(*ctx), "req 7 \"quoted\"");
  const std::string log = server.log();  // written before the status was sent
  const std::vector<std::string> lines = LinesWith(log, {std::string("method=") + kGetStudy});
  ASSERT_EQ(lines.size(), 1u) << log;
  EXPECT_THAT(lines[0], HasSubstr(" level=warning component=rpc msg=\"rpc\" ")) << lines[0];
  EXPECT_THAT(lines[0], HasSubstr(" code=NOT_FOUND ")) << lines[0];
  EXPECT_THAT(lines[0], MatchesRegex(".* duration_ms=[0-9.e-]+ .*")) << lines[0];
  EXPECT_THAT(lines[0], HasSubstr(" request_id=\"req 7 \\\"quoted\\\"\" ")) << lines[0];
  EXPECT_THAT(lines[0], HasSubstr(" peer=ipv4:127.0.0.1:")) << lines[0];
  EXPECT_THAT(lines[0], HasSubstr(" error=\"study 'no-such\\\"study' does not exist\"")) << lines[0];
  EXPECT_EQ(server.Stop(), 0);
}

TEST(RpcLogging, ASucceededRpcIsAnInfoLineWithAGeneratedRequestId) {
  ServerProcess server(MakeTempDir(), {"--workers", "1"});
  ASSERT_TRUE(server.Start()) << server.log();
  auto ctx = Deadline();
  v1::ListCyclesRequest req;
  v1::ListCyclesResponse resp;
  ASSERT_THAT(server.stub()->ListCycles(ctx.get(), req, &resp), IsOk());
  const std::string id = EchoedRequestId(*ctx);
  EXPECT_THAT(id, MatchesRegex("r-[0-9a-f]{16}"));
  const std::vector<std::string> lines = LinesWith(server.log(), {"method=/hevsize.v1.SizingService/ListCycles"});
  ASSERT_EQ(lines.size(), 1u) << server.log();
  EXPECT_THAT(lines[0], HasSubstr(" level=info component=rpc msg=\"rpc\" ")) << lines[0];
  EXPECT_THAT(lines[0], HasSubstr(" code=OK ")) << lines[0];
  EXPECT_THAT(lines[0], HasSubstr(" request_id=" + id + " ")) << lines[0];
  EXPECT_THAT(lines[0], Not(HasSubstr("error="))) << lines[0];
  EXPECT_EQ(server.Stop(), 0);
}

TEST(RpcLogging, AnOverlongClientRequestIdIsCut) {
  ServerProcess server(MakeTempDir(), {"--workers", "1"});
  ASSERT_TRUE(server.Start()) << server.log();
  auto ctx = Deadline();
  ctx->AddMetadata("x-request-id", std::string(300, 'a'));
  v1::ListCyclesRequest req;
  v1::ListCyclesResponse resp;
  ASSERT_THAT(server.stub()->ListCycles(ctx.get(), req, &resp), IsOk());
  EXPECT_EQ(EchoedRequestId(*ctx), std::string(128, 'a'));
  EXPECT_EQ(LinesWith(server.log(), {" request_id=" + std::string(128, 'a') + " "}).size(), 1u) << server.log();
  EXPECT_EQ(server.Stop(), 0);
}

// --log-format=json: every line of the server's log is one JSON object with
// ts, level, component and msg; the RPC and study lifecycle records carry
// their fields with their types.
TEST(RpcLogging, JsonFormatLinesParseAndCarryTheStudyLifecycle) {
  ServerProcess server(MakeTempDir(), {"--workers", "2", "--concurrent-studies", "1", "--log-format=json"});
  ASSERT_TRUE(server.Start()) << server.log();
  ASSERT_THAT(PutShortCycle(server), IsOk());
  {
    v1::GetStudyRequest req;
    req.set_id("absent\nid");
    v1::Study study;
    ASSERT_THAT(server.stub()->GetStudy(Deadline().get(), req, &study), StatusIs(grpc::StatusCode::NOT_FOUND));
  }
  v1::SubmitStudyRequest submit;
  *submit.mutable_spec() = SmallSpec();
  v1::Study a, b;
  ASSERT_THAT(server.stub()->SubmitStudy(Deadline().get(), submit, &a), IsOk());
  ASSERT_THAT(server.stub()->SubmitStudy(Deadline().get(), submit, &b), IsOk());
  {
    v1::CancelStudyRequest req;
    req.set_id(b.id());
    v1::Study cancelled;
    ASSERT_THAT(server.stub()->CancelStudy(Deadline().get(), req, &cancelled), IsOk());
  }
  const v1::Study fa = WaitFinished(server, a.id());
  ASSERT_EQ(fa.state(), v1::STUDY_STATE_SUCCEEDED) << fa.message();
  const v1::Study fb = WaitFinished(server, b.id());
  ASSERT_EQ(fb.state(), v1::STUDY_STATE_CANCELLED) << fb.message();
  EXPECT_EQ(server.Stop(), 0);

  int rpc_lines = 0, failed_get = 0, submitted = 0, started = 0, finished_a = 0, cancelled_b = 0;
  const std::vector<std::string> lines = Lines(server.log());
  ASSERT_FALSE(lines.empty());
  for (const std::string& line : lines) {
    SCOPED_TRACE(line);
    StatusOr<Json> j = ParseJson(line);
    ASSERT_THAT(j, IsOk());
    ASSERT_TRUE(j->is_object());
    for (const char* key : {"ts", "level", "component", "msg"}) {
      ASSERT_TRUE(j->Contains(key)) << key;
      EXPECT_TRUE((*j)[key].is_string()) << key;
    }
    const std::string component = (*j)["component"].string();
    const std::string msg = (*j)["msg"].string();
    if (component == "rpc") {
      ++rpc_lines;
      ASSERT_TRUE(j->Contains("duration_ms"));
      EXPECT_TRUE((*j)["duration_ms"].is_number());
      EXPECT_TRUE((*j)["request_id"].is_string());
      if ((*j)["method"].string() == kGetStudy && (*j)["code"].string() == "NOT_FOUND") {
        ++failed_get;
        EXPECT_EQ((*j)["level"].string(), "warning");
        // The echoed id is escaped by the server (api/display.h)
        // before the log line escapes the message once more for JSON.
        EXPECT_EQ((*j)["error"].string(), "study 'absent\\nid' does not exist");
      }
    }
    if (component != "studies") continue;
    const Json* study = j->Find("study");
    if (msg == "study submitted") {
      ++submitted;
      EXPECT_EQ((*j)["name"].string(), "small");
      EXPECT_TRUE((*j)["planned"].is_number());
    }
    if (msg == "study started" && study != nullptr && study->string() == a.id()) {
      ++started;
      EXPECT_FALSE((*j)["resumed"].boolean());
    }
    if (msg == "study finished" && study != nullptr && study->string() == a.id()) {
      ++finished_a;
      EXPECT_EQ((*j)["state"].string(), "STUDY_STATE_SUCCEEDED");
      EXPECT_EQ("STUDY_TERMINATION_" + (*j)["termination"].string(), v1::StudyTermination_Name(fa.termination()));
      EXPECT_EQ((*j)["best_l_per_100km"].number(), fa.progress().best_l_per_100km());  // shortest round trip
      EXPECT_EQ((*j)["evaluations"].number(), fa.progress().done());
    }
    if (msg == "study cancelled" && study != nullptr && study->string() == b.id()) ++cancelled_b;
  }
  EXPECT_GE(rpc_lines, 6);
  EXPECT_EQ(failed_get, 1);
  EXPECT_EQ(submitted, 2);
  EXPECT_EQ(started, 1);
  EXPECT_EQ(finished_a, 1);
  EXPECT_EQ(cancelled_b, 1);
}

}  // namespace
}  // namespace hevsize::testing
