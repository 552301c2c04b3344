// Copyright 2026 The hevsize Authors.
//
// server/http/http_server.h through the real hevsize-server --http-listen: the
// embedded page and its headers, the JSON endpoints equal to the gRPC
// messages' proto3 JSON, errors as JSON with the parameter named, tokens,
// and the flags' start-up errors.
#include "server/http/http_server.h"

#include <fstream>
#include <string>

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
using ::hevsize::testing::ServerProcess;
using ::hevsize::testing::StatusIs;
using ::testing::HasSubstr;

TEST(CheckHttpAddress, NamesTheFlag) {
  EXPECT_TRUE(CheckHttpAddress("127.0.0.1:8080").ok());
  EXPECT_TRUE(CheckHttpAddress("localhost:0").ok());
  EXPECT_THAT(CheckHttpAddress("8080"), StatusIs(StatusCode::kInvalidArgument, "--http-listen = '8080' is not HOST:PORT"));
  EXPECT_THAT(CheckHttpAddress("127.0.0.1:99999"),
              StatusIs(StatusCode::kInvalidArgument, "--http-listen = '127.0.0.1:99999': port '99999' is not in [0, 65535]"));
  EXPECT_THAT(CheckHttpAddress("127.0.0.1:x"), StatusIs(StatusCode::kInvalidArgument, HasSubstr("port 'x'")));
}

class DashboardServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server_ = std::make_unique<ServerProcess>(MakeTempDir(), std::vector<std::string>{"--workers", "2"});
    server_->enable_dashboard();
    ASSERT_TRUE(server_->Start()) << server_->log();
    ASSERT_GT(server_->http_port(), 0);
  }
  std::unique_ptr<ServerProcess> server_;
};

TEST_F(DashboardServerTest, ServesTheEmbeddedPageThatLoadsNothingFromElsewhere) {
  const auto page = HttpGet(server_->http_port(), "/");
  ASSERT_EQ(page.status, 200) << server_->log();
  EXPECT_EQ(page.header("Content-Type"), "text/html; charset=utf-8");
  EXPECT_THAT(page.header("Content-Security-Policy"), HasSubstr("default-src 'self'"));
  EXPECT_EQ(page.header("X-Content-Type-Options"), "nosniff");
  EXPECT_THAT(page.body, HasSubstr("<script src=\"/dashboard.js\""));
  EXPECT_EQ(HttpGet(server_->http_port(), "/index.html").body, page.body);
  const auto js = HttpGet(server_->http_port(), "/dashboard.js");
  EXPECT_EQ(js.status, 200);
  EXPECT_EQ(js.header("Content-Type"), "text/javascript; charset=utf-8");
  const auto css = HttpGet(server_->http_port(), "/dashboard.css");
  EXPECT_EQ(css.status, 200);
  EXPECT_EQ(css.header("Content-Type"), "text/css; charset=utf-8");
  // No URL of another origin anywhere in the page's files.
  for (const std::string* body : {&page.body, &js.body, &css.body}) {
    EXPECT_EQ(body->find("http://"), std::string::npos);
    EXPECT_EQ(body->find("https://"), std::string::npos);
    EXPECT_EQ(body->find("src=\"//"), std::string::npos);
  }
  const auto missing = HttpGet(server_->http_port(), "/nothing.js");
  EXPECT_EQ(missing.status, 404);
  EXPECT_THAT(missing.body, HasSubstr("\"status\": \"NOT_FOUND\""));
  EXPECT_THAT(missing.body, HasSubstr("no page at '/nothing.js'"));
  const auto deep = HttpGet(server_->http_port(), "/a/b/c");
  EXPECT_EQ(deep.status, 404);
  EXPECT_THAT(deep.body, HasSubstr("\"status\": \"NOT_FOUND\""));
}

TEST_F(DashboardServerTest, EndpointsAnswerExactlyTheGrpcMessagesInProto3Json) {
  ASSERT_TRUE(testing::PutShortCycle(server_->stub()).ok());
  const v1::Study finished = testing::SubmitAndWait(server_->stub(), testing::SmallSpec());
  ASSERT_EQ(finished.state(), v1::STUDY_STATE_SUCCEEDED) << server_->log();
  const int port = server_->http_port();

  v1::GetStudyRequest get;
  get.set_id(finished.id());
  v1::Study study;
  ASSERT_TRUE(server_->stub()->GetStudy(Deadline().get(), get, &study).ok());
  const auto http_study = HttpGet(port, "/api/v1/studies/" + finished.id());
  ASSERT_EQ(http_study.status, 200);
  EXPECT_EQ(http_study.header("Content-Type"), "application/json");
  EXPECT_EQ(http_study.body, api::MessageToJsonText(study));

  // view=summary: the same Study without the result's per-evaluation lists.
  v1::Study summary = study;
  summary.mutable_result()->clear_evaluations();
  summary.mutable_result()->clear_iterations();
  EXPECT_GT(study.result().evaluations_size(), 0);
  EXPECT_EQ(HttpGet(port, "/api/v1/studies/" + finished.id() + "?view=summary").body, api::MessageToJsonText(summary));

  v1::ListStudiesResponse studies;
  ASSERT_TRUE(server_->stub()->ListStudies(Deadline().get(), v1::ListStudiesRequest{}, &studies).ok());
  EXPECT_EQ(HttpGet(port, "/api/v1/studies").body, api::MessageToJsonText(studies));
  // ListStudies reads only the result's summary fields (baseline, optimum,
  // improvement) from the stored bytes: the same as GetStudy's full parse.
  ASSERT_EQ(studies.studies_size(), 1);
  v1::Study without_result = study;
  without_result.clear_result();
  EXPECT_EQ(studies.studies(0).SerializeAsString(), without_result.SerializeAsString());
  EXPECT_TRUE(studies.studies(0).has_optimum());
  EXPECT_NE(studies.studies(0).improvement_percent(), 0);

  v1::ServerInfo info;
  ASSERT_TRUE(server_->stub()->GetServerInfo(Deadline().get(), v1::GetServerInfoRequest{}, &info).ok());
  EXPECT_EQ(HttpGet(port, "/api/v1/info").body, api::MessageToJsonText(info));

  // Pages of evaluations: the same pages and tokens as ListEvaluations.
  v1::ListEvaluationsRequest list;
  list.set_study_id(finished.id());
  list.set_page_size(3);
  v1::ListEvaluationsResponse page;
  ASSERT_TRUE(server_->stub()->ListEvaluations(Deadline().get(), list, &page).ok());
  ASSERT_FALSE(page.next_page_token().empty());
  const auto http_page = HttpGet(port, "/api/v1/studies/" + finished.id() + "/evaluations?page_size=3");
  EXPECT_EQ(http_page.body, api::MessageToJsonText(page));
  list.set_page_token(page.next_page_token());
  v1::ListEvaluationsResponse page2;
  ASSERT_TRUE(server_->stub()->ListEvaluations(Deadline().get(), list, &page2).ok());
  EXPECT_EQ(HttpGet(port, "/api/v1/studies/" + finished.id() + "/evaluations?page_size=3&page_token=" +
                              page.next_page_token())
                .body,
            api::MessageToJsonText(page2));
}

TEST_F(DashboardServerTest, BadParametersAreJsonErrorsNamingThem) {
  const int port = server_->http_port();
  auto r = HttpGet(port, "/api/v1/studies?page_size=x");
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(r.header("Content-Type"), "application/json");
  EXPECT_THAT(r.body, HasSubstr("\"status\": \"INVALID_ARGUMENT\""));
  EXPECT_THAT(r.body, HasSubstr("query parameter page_size = 'x' is not an integer"));
  r = HttpGet(port, "/api/v1/studies?page_size=1&page_size=2");
  EXPECT_EQ(r.status, 400);
  EXPECT_THAT(r.body, HasSubstr("query parameter 'page_size' is given twice"));
  r = HttpGet(port, "/api/v1/studies?pagesize=1");
  EXPECT_EQ(r.status, 400);
  EXPECT_THAT(r.body, HasSubstr("unknown query parameter 'pagesize'"));
  r = HttpGet(port, "/api/v1/studies?page_token=garbage");
  EXPECT_EQ(r.status, 400) << r.body;
  r = HttpGet(port, "/api/v1/studies/st-none");
  EXPECT_EQ(r.status, 404);
  EXPECT_THAT(r.body, HasSubstr("study 'st-none' does not exist"));
  r = HttpGet(port, "/api/v1/studies/" + std::string(200, 'a'));
  EXPECT_EQ(r.status, 400);
  EXPECT_THAT(r.body, HasSubstr("id has 200 bytes; at most 128"));
}

TEST(DashboardServerTokens, EveryApiCallNeedsATokenAndAReaderSuffices) {
  const std::string dir = MakeTempDir();
  // SHA-256 of "dashboard-reader-token" (printf %s TOKEN | sha256sum).
  const std::string tokens = testing::WriteFile(
      dir, "tokens", "viewer reader a4ed628977ce2a9aa7b96d294484a067494fa0ba847146ad865d9da47a48ec1e\n");
  ServerProcess server(dir, {"--tokens", tokens});
  server.enable_dashboard();
  ASSERT_TRUE(server.Start()) << server.log();
  const int port = server.http_port();
  EXPECT_EQ(HttpGet(port, "/").status, 200) << "the page itself asks for the token";
  auto r = HttpGet(port, "/api/v1/studies");
  EXPECT_EQ(r.status, 401);
  EXPECT_THAT(r.body, HasSubstr("\"status\": \"UNAUTHENTICATED\""));
  EXPECT_EQ(HttpGet(port, "/api/v1/studies", {{"Authorization", "Bearer not-a-token"}}).status, 401);
  EXPECT_EQ(HttpGet(port, "/api/v1/studies", {{"Authorization", "Bearer dashboard-reader-token"}}).status, 200);
  EXPECT_EQ(HttpGet(port, "/api/v1/info", {{"Authorization", "Bearer dashboard-reader-token"}}).status, 200);
  r = HttpGet(port, "/api/v1/studies/x/events");
  EXPECT_EQ(r.status, 401) << "the event stream too";
  EXPECT_EQ(HttpGet(port, "/api/v1/studies/x/events", {{"Authorization", "Bearer dashboard-reader-token"}}).status,
            404);
}

TEST(DashboardServerFlags, BadAddressesExitWithAMessage) {
  ServerProcess bad(MakeTempDir(), {"--http-listen", "8080"});
  EXPECT_FALSE(bad.Start());
  EXPECT_EQ(bad.WaitExit(10000), 2);
  EXPECT_THAT(bad.log(), HasSubstr("--http-listen"));

  // A port in use: exit 1 naming the address.
  ServerProcess first(MakeTempDir());
  first.enable_dashboard();
  ASSERT_TRUE(first.Start()) << first.log();
  const std::string taken = "127.0.0.1:" + std::to_string(first.http_port());
  ServerProcess second(MakeTempDir(), {"--http-listen", taken});
  EXPECT_FALSE(second.Start());
  EXPECT_EQ(second.WaitExit(10000), 1);
  EXPECT_THAT(second.log(), HasSubstr("--http-listen " + taken + ": cannot bind"));
}

}  // namespace
}  // namespace hevsize::server
