// Copyright 2026 The hevsize Authors.
//
// server/http/http_figures.h through the real server: every study figure and
// Table 3 of a finished study, the figures of a running study growing with
// its events, the design figures of the baseline, the optimum and a clicked
// point (point-K), and the errors naming the figure or parameter.
#include "server/http/http_figures.h"

#include <regex>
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
using ::hevsize::testing::HttpResult;
using ::hevsize::testing::MakeTempDir;
using ::hevsize::testing::ServerProcess;
using ::hevsize::testing::StatusIs;
using ::testing::HasSubstr;

// data-points="N" of an SVG's root (-1 when absent).
int DataPoints(const std::string& svg) {
  std::smatch m;
  if (!std::regex_search(svg, m, std::regex("data-points=\"([0-9]+)\""))) return -1;
  return std::stoi(m[1]);
}

class DashboardFiguresTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    server_ = new ServerProcess(MakeTempDir(), {"--workers", "2"});
    server_->enable_dashboard();
    ASSERT_TRUE(server_->Start()) << server_->log();
    ASSERT_TRUE(testing::PutShortCycle(server_->stub()).ok());
    study_ = new v1::Study(testing::SubmitAndWait(server_->stub(), testing::SmallSpec()));
    ASSERT_EQ(study_->state(), v1::STUDY_STATE_SUCCEEDED) << server_->log();
  }
  static void TearDownTestSuite() {
    delete study_;
    delete server_;
  }
  static HttpResult Get(const std::string& rest) {
    return HttpGet(server_->http_port(), "/api/v1/studies/" + study_->id() + rest);
  }
  static ServerProcess* server_;
  static v1::Study* study_;
};
ServerProcess* DashboardFiguresTest::server_ = nullptr;
v1::Study* DashboardFiguresTest::study_ = nullptr;

TEST_F(DashboardFiguresTest, EveryStudyFigureOfAFinishedStudyIsSvgWithItsData) {
  // SmallSpec: motorp and i0 free, DOE 6, 3 optimizer steps.
  const int evaluations = study_->result().evaluations_size();
  ASSERT_GT(evaluations, 6);
  for (const std::string name : {"history", "iterations", "parallel", "effects", "contour-doh", "pareto-front"}) {
    const HttpResult r = Get("/figures/" + name + ".svg");
    ASSERT_EQ(r.status, 200) << name << ": " << r.body;
    EXPECT_EQ(r.header("Content-Type"), "image/svg+xml") << name;
    EXPECT_THAT(r.body, HasSubstr("<svg xmlns=\"http://www.w3.org/2000/svg\"")) << name;
    EXPECT_THAT(r.body, HasSubstr("data-figure=\"" + name + "\"")) << name;
  }
  // The history draws one element per evaluation (no downsampling below
  // max_points = 2000), the scatter over the two free variables too.
  EXPECT_EQ(DataPoints(Get("/figures/history.svg").body), evaluations);
  // max_points = 10: a downsampled history of at most 10 elements that says so.
  const HttpResult sampled = Get("/figures/history.svg?max_points=10");
  ASSERT_EQ(sampled.status, 200) << sampled.body;
  EXPECT_LE(DataPoints(sampled.body), 10);
  EXPECT_THAT(sampled.body, HasSubstr("data-total=\"" + std::to_string(evaluations) + "\""));
  const HttpResult scatter = Get("/figures/scatter.svg?x=motorp&y=i0");
  ASSERT_EQ(scatter.status, 200) << scatter.body;
  EXPECT_EQ(DataPoints(scatter.body), evaluations);
  EXPECT_GT(DataPoints(Get("/figures/parallel.svg").body), 0);
  // Three series (the step's objective, the best, the violation), one
  // point each per optimizer iteration.
  EXPECT_EQ(DataPoints(Get("/figures/iterations.svg").body), 3 * study_->result().iterations_size());
  const HttpResult slice = Get("/figures/slice.svg?var=i0&width=400&height=300");
  ASSERT_EQ(slice.status, 200) << slice.body;
  EXPECT_THAT(slice.body, HasSubstr("width=\"400.00\" height=\"300.00\""));
  const HttpResult table = Get("/figures/table3.html");
  ASSERT_EQ(table.status, 200);
  EXPECT_EQ(table.header("Content-Type"), "text/html; charset=utf-8");
  EXPECT_THAT(table.body, HasSubstr("<table class=\"table3\""));
  EXPECT_THAT(table.body, HasSubstr("data-name=\"final_drive_ratio\""));
}

TEST_F(DashboardFiguresTest, DesignFiguresOfBaselineOptimumAndAClickedPoint) {
  const HttpResult json = Get("/designs/baseline");
  ASSERT_EQ(json.status, 200) << json.body;
  v1::DesignEvaluation baseline;
  ASSERT_TRUE(api::MessageFromJsonText(json.body, "baseline", &baseline).ok());
  EXPECT_EQ(baseline.status(), v1::EVALUATION_STATUS_OPTIMAL);
  EXPECT_EQ(baseline.trajectory_size(), 100) << "the short cycle: 101 samples, 100 stages";
  EXPECT_EQ(baseline.design().i0(), 4.769) << "the study's first evaluation is the baseline";
  for (const std::string which : {"baseline", "optimum", "point-0", "point-3"}) {
    const HttpResult design = Get("/designs/" + which + "/figures/design.svg");
    ASSERT_EQ(design.status, 200) << which << ": " << design.body;
    EXPECT_THAT(design.body, HasSubstr("data-figure=\"design\""));
    EXPECT_GT(DataPoints(design.body), 0) << which;
    const HttpResult map = Get("/designs/" + which + "/figures/engine-map.svg");
    ASSERT_EQ(map.status, 200) << which << ": " << map.body;
    EXPECT_THAT(map.body, HasSubstr("data-figure=\"engine-map\""));
    EXPECT_GT(DataPoints(map.body), 0) << which;
  }
  EXPECT_EQ(Get("/designs/optimum").body, Get("/designs/optimum").body) << "cached: the same answer";
  v1::DesignEvaluation optimum;
  ASSERT_TRUE(api::MessageFromJsonText(Get("/designs/optimum").body, "optimum", &optimum).ok());
  EXPECT_EQ(optimum.design().SerializeAsString(), study_->optimum().design().SerializeAsString());
}

TEST_F(DashboardFiguresTest, ErrorsNameTheFigureThePointOrTheParameter) {
  HttpResult r = Get("/figures/nope.svg");
  EXPECT_EQ(r.status, 404);
  EXPECT_THAT(r.body, HasSubstr("no figure 'nope.svg' (figures: history.svg"));
  r = Get("/figures/history.svg?width=10");
  EXPECT_EQ(r.status, 400);
  EXPECT_THAT(r.body, HasSubstr("query parameter width = 10 is outside [160, 4000]"));
  r = Get("/figures/scatter.svg?x=motor");
  EXPECT_EQ(r.status, 400);
  EXPECT_THAT(r.body, HasSubstr("motor"));
  r = Get("/figures/history.svg?x=motorp");
  EXPECT_EQ(r.status, 400);
  EXPECT_THAT(r.body, HasSubstr("unknown query parameter 'x' (known: width,height,max_points)"));
  r = Get("/figures/history.svg?max_points=5");
  EXPECT_EQ(r.status, 400);
  EXPECT_THAT(r.body, HasSubstr("query parameter max_points = 5 is outside [10, 1000000]"));
  const int n = study_->result().evaluations_size();
  r = Get("/designs/point-" + std::to_string(n) + "/figures/design.svg");
  EXPECT_EQ(r.status, 404);
  EXPECT_THAT(r.body, HasSubstr("has " + std::to_string(n) + " evaluations; point-" + std::to_string(n) +
                                " is not one of them"));
  r = Get("/designs/best");
  EXPECT_EQ(r.status, 400);
  EXPECT_THAT(r.body, HasSubstr("design 'best' is not baseline, optimum or an evaluation key"));
  r = Get("/designs/" + std::string(64, 'a'));
  EXPECT_EQ(r.status, 404);
  EXPECT_THAT(r.body, HasSubstr("no stored evaluation has key"));
  r = Get("/designs/baseline/figures/fuel.svg");
  EXPECT_EQ(r.status, 404);
  EXPECT_THAT(r.body, HasSubstr("no design figure 'fuel.svg'"));
}

TEST(DashboardFiguresLive, ARunningStudysFiguresGrowWithItsEvents) {
  ServerProcess server(MakeTempDir(), {"--workers", "1"});
  server.enable_dashboard();
  ASSERT_TRUE(server.Start()) << server.log();
  ASSERT_TRUE(testing::PutShortCycle(server.stub()).ok());
  v1::StudySpec spec = testing::SmallSpec();
  spec.set_doe_size(40);
  v1::SubmitStudyRequest req;
  *req.mutable_spec() = spec;
  v1::Study study;
  ASSERT_TRUE(server.stub()->SubmitStudy(Deadline().get(), req, &study).ok());
  // Polls the history while the study runs: its point count never drops
  // and ends at the finished study's evaluation count.
  const std::string path = "/api/v1/studies/" + study.id() + "/figures/history.svg";
  int last = 0, distinct = 0;
  v1::Study done;
  for (int i = 0; i < 2400; ++i) {
    const HttpResult r = HttpGet(server.http_port(), path);
    ASSERT_EQ(r.status, 200) << r.body;
    const int points = DataPoints(r.body);
    EXPECT_GE(points, last) << "the view only grows";
    if (points != last) ++distinct;
    last = points;
    v1::GetStudyRequest get;
    get.set_id(study.id());
    ASSERT_TRUE(server.stub()->GetStudy(Deadline().get(), get, &done).ok());
    if (done.state() >= v1::STUDY_STATE_SUCCEEDED) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  }
  ASSERT_EQ(done.state(), v1::STUDY_STATE_SUCCEEDED);
  EXPECT_GE(distinct, 1);
  const HttpResult final_history = HttpGet(server.http_port(), path);
  EXPECT_EQ(DataPoints(final_history.body), done.result().evaluations_size()) << "the finished view is the result's";
}

}  // namespace
}  // namespace hevsize::server
