// Copyright 2026 The hevsize Authors.
//
// server/http/http_api.h: the HTTP status of every gRPC code, the JSON error
// shape, the query parameter checks, and DashboardApi over a real service
// in process (a temporary store; no network): routes, proto3 JSON equal to
// the gRPC handler's message, the token check.
#include "server/http/http_api.h"

#include <memory>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "api/proto_json.h"
#include "engine/powertrain/model_parameters.h"
#include "server/evaluation/cycle_registry.h"
#include "server/evaluation/evaluation_cache.h"
#include "server/store/store.h"
#include "server/study/study_manager.h"
#include "tests/test_support.h"

namespace hevsize::server {
namespace {

using ::hevsize::testing::StatusIs;
using ::testing::HasSubstr;

TEST(HttpStatusFor, MapsEveryGrpcCodeAsGrpcGatewayDoes) {
  // The grpc-gateway table (runtime/errors.go HTTPStatusFromCode).
  const std::pair<grpc::StatusCode, int> table[] = {
      {grpc::StatusCode::OK, 200},
      {grpc::StatusCode::CANCELLED, 499},
      {grpc::StatusCode::UNKNOWN, 500},
      {grpc::StatusCode::INVALID_ARGUMENT, 400},
      {grpc::StatusCode::DEADLINE_EXCEEDED, 504},
      {grpc::StatusCode::NOT_FOUND, 404},
      {grpc::StatusCode::ALREADY_EXISTS, 409},
      {grpc::StatusCode::PERMISSION_DENIED, 403},
      {grpc::StatusCode::RESOURCE_EXHAUSTED, 429},
      {grpc::StatusCode::FAILED_PRECONDITION, 400},
      {grpc::StatusCode::ABORTED, 409},
      {grpc::StatusCode::OUT_OF_RANGE, 400},
      {grpc::StatusCode::UNIMPLEMENTED, 501},
      {grpc::StatusCode::INTERNAL, 500},
      {grpc::StatusCode::UNAVAILABLE, 503},
      {grpc::StatusCode::DATA_LOSS, 500},
      {grpc::StatusCode::UNAUTHENTICATED, 401},
  };
  for (const auto& [code, status] : table) EXPECT_EQ(HttpStatusFor(code), status) << GrpcCodeName(code);
  EXPECT_EQ(GrpcCodeName(grpc::StatusCode::RESOURCE_EXHAUSTED), "RESOURCE_EXHAUSTED");
}

TEST(ErrorReply, IsTheGoogleApiErrorShapeWithTheMessageEscaped) {
  const HttpReply r = ErrorReply(grpc::Status(grpc::StatusCode::NOT_FOUND, "study 'a\"b' does not exist"));
  EXPECT_EQ(r.status, 404);
  EXPECT_EQ(r.content_type, "application/json");
  EXPECT_EQ(r.body,
            "{\n  \"error\": {\n    \"code\": 404,\n    \"status\": \"NOT_FOUND\",\n    \"message\": \"study 'a\\\"b' "
            "does not exist\"\n  }\n}\n");
  const Json parsed = ParseJson(r.body).value();
  EXPECT_EQ(parsed["error"]["message"].string(), "study 'a\"b' does not exist");
}

TEST(QueryParams, IntegersBooleansAndNamesAreCheckedWithTheParameterNamed) {
  long long x = -1;
  EXPECT_TRUE(IntParam({}, "page_size", 0, 1000, 7, &x).ok());
  EXPECT_EQ(x, 7) << "absent: the fallback";
  EXPECT_TRUE(IntParam({{"page_size", "12"}}, "page_size", 0, 1000, 7, &x).ok());
  EXPECT_EQ(x, 12);
  for (const char* bad : {"", "1x", " 1", "+1", "1.5", "99999999999999999999"}) {
    EXPECT_THAT(IntParam({{"page_size", bad}}, "page_size", 0, 1000, 7, &x),
                StatusIs(grpc::StatusCode::INVALID_ARGUMENT,
                         "query parameter page_size = '" + std::string(bad) + "' is not an integer"))
        << bad;
  }
  EXPECT_THAT(IntParam({{"page_size", "1001"}}, "page_size", 0, 1000, 7, &x),
              StatusIs(grpc::StatusCode::INVALID_ARGUMENT, "query parameter page_size = 1001 is outside [0, 1000]"));
  EXPECT_THAT(IntParam({{"after", "-1"}}, "after", 0, 100, 0, &x),
              StatusIs(grpc::StatusCode::INVALID_ARGUMENT, "query parameter after = -1 is outside [0, 100]"));

  bool b = false;
  EXPECT_TRUE(BoolParam({{"feasible_only", "true"}}, "feasible_only", false, &b).ok());
  EXPECT_TRUE(b);
  EXPECT_TRUE(BoolParam({{"feasible_only", "0"}}, "feasible_only", true, &b).ok());
  EXPECT_FALSE(b);
  EXPECT_THAT(BoolParam({{"feasible_only", "yes"}}, "feasible_only", false, &b),
              StatusIs(grpc::StatusCode::INVALID_ARGUMENT, "query parameter feasible_only = 'yes' is not true or false"));

  EXPECT_TRUE(CheckKnownParams({{"a", "1"}}, "a,b").ok());
  EXPECT_THAT(CheckKnownParams({{"ab", "1"}}, "a,b"),
              StatusIs(grpc::StatusCode::INVALID_ARGUMENT, "unknown query parameter 'ab' (known: a,b)"));
  EXPECT_THAT(CheckKnownParams({{"x", "1"}}, ""),
              StatusIs(grpc::StatusCode::INVALID_ARGUMENT, "unknown query parameter 'x' (this endpoint takes none)"));
}

// A real service in process over a temporary store (no study runs).
class DashboardApiTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir();
    auto store = Store::Open(dir_ + "/db.sqlite");
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    store_ = std::move(store).value();
    cache_ = std::make_unique<EvaluationCache>(store_.get(), 1);
    auto cycles = CycleRegistry::Create(store_.get(), "", engine::DefaultModel().time_step_s);
    ASSERT_TRUE(cycles.ok()) << cycles.status().ToString();
    cycles_ = std::move(cycles).value();
    manager_ = std::make_unique<StudyManager>(store_.get(), cache_.get(), cycles_.get(), StudyManagerOptions{});
    info_.set_version("test-version");
    info_.set_workers(1);
    service_ = std::make_unique<SizingServiceImpl>(store_.get(), cache_.get(), cycles_.get(), manager_.get(), info_);
  }

  std::string dir_;
  std::unique_ptr<Store> store_;
  std::unique_ptr<EvaluationCache> cache_;
  std::unique_ptr<CycleRegistry> cycles_;
  std::unique_ptr<StudyManager> manager_;
  hevsize::v1::ServerInfo info_;
  std::unique_ptr<SizingServiceImpl> service_;
};

TEST_F(DashboardApiTest, AnswersWithTheServicesMessagesInProto3Json) {
  DashboardApi api(service_.get(), store_.get(), nullptr);
  HttpReply info = api.Get("/api/v1/info", {}, "");
  EXPECT_EQ(info.status, 200);
  EXPECT_EQ(info.content_type, "application/json");
  EXPECT_EQ(info.body, api::MessageToJsonText(info_)) << "exactly GetServerInfo's message";

  HttpReply list = api.Get("/api/v1/studies", {}, "");
  EXPECT_EQ(list.status, 200);
  EXPECT_EQ(list.body, api::MessageToJsonText(hevsize::v1::ListStudiesResponse{})) << "no study yet: {}";

  HttpReply missing = api.Get("/api/v1/studies/st-none", {}, "");
  EXPECT_EQ(missing.status, 404);
  EXPECT_THAT(missing.body, HasSubstr("\"message\": \"study 'st-none' does not exist\""));
  EXPECT_EQ(api.Get("/api/v1/studies/st-none/evaluations", {}, "").status, 404);
  EXPECT_EQ(api.Get("/api/v1/studies/st-none/figures/history.svg", {}, "").status, 404);
  EXPECT_EQ(api.Get("/api/v1/studies/st-none/designs/baseline", {}, "").status, 404);
}

TEST_F(DashboardApiTest, UnknownPathsAndBadParametersAreNamed) {
  DashboardApi api(service_.get(), store_.get(), nullptr);
  HttpReply r = api.Get("/api/v1/nothing", {}, "");
  EXPECT_EQ(r.status, 404);
  EXPECT_THAT(r.body, HasSubstr("no endpoint at '/api/v1/nothing'"));
  EXPECT_EQ(api.Get("/elsewhere", {}, "").status, 404);
  r = api.Get("/api/v1/studies", {{"state", "RUNNING"}}, "");
  EXPECT_EQ(r.status, 400);
  EXPECT_THAT(r.body, HasSubstr("query parameter state = 'RUNNING' is not a StudyState"));
  EXPECT_EQ(api.Get("/api/v1/studies", {{"state", "STUDY_STATE_RUNNING"}}, "").status, 200);
  EXPECT_EQ(api.Get("/api/v1/studies", {{"state", "2"}}, "").status, 200);
  r = api.Get("/api/v1/studies", {{"page_size", "5000"}}, "");
  EXPECT_EQ(r.status, 400);
  EXPECT_THAT(r.body, HasSubstr("query parameter page_size = 5000 is outside [0, 1000]"));
  r = api.Get("/api/v1/studies/x", {{"view", "tiny"}}, "");
  EXPECT_EQ(r.status, 400);
  EXPECT_THAT(r.body, HasSubstr("query parameter view = 'tiny' is not full or summary"));
  r = api.Get("/api/v1/info", {{"verbose", "1"}}, "");
  EXPECT_EQ(r.status, 400);
  EXPECT_THAT(r.body, HasSubstr("unknown query parameter 'verbose' (this endpoint takes none)"));
}

TEST_F(DashboardApiTest, TokensAreCheckedLikeGrpcAndAReaderSuffices) {
  // SHA-256 of "dashboard-reader-token" (printf %s TOKEN | sha256sum).
  auto table = TokenTable::Parse("viewer reader a4ed628977ce2a9aa7b96d294484a067494fa0ba847146ad865d9da47a48ec1e\n");
  ASSERT_TRUE(table.ok()) << table.status().ToString();
  DashboardApi api(service_.get(), store_.get(), std::make_shared<const TokenTable>(std::move(*table)));
  HttpReply r = api.Get("/api/v1/studies", {}, "");
  EXPECT_EQ(r.status, 401);
  EXPECT_THAT(r.body, HasSubstr("\"status\": \"UNAUTHENTICATED\""));
  EXPECT_EQ(api.Get("/api/v1/studies", {}, "Bearer wrong-token").status, 401);
  EXPECT_EQ(api.Get("/api/v1/studies", {}, "dashboard-reader-token").status, 401) << "not 'Bearer TOKEN'";
  EXPECT_EQ(api.Get("/api/v1/studies", {}, "Bearer dashboard-reader-token").status, 200);
  std::string caller;
  EXPECT_TRUE(api.Authorize("Bearer dashboard-reader-token", &caller).ok());
  EXPECT_EQ(caller, "token:viewer");
  DashboardApi open(service_.get(), store_.get(), nullptr);
  EXPECT_TRUE(open.Authorize("", &caller).ok()) << "without --tokens every caller may read";
}

}  // namespace
}  // namespace hevsize::server
