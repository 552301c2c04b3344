// Copyright 2026 The hevsize Authors.
//
// The evaluator role (server/evaluation/evaluator_service.cc) over the real binary:
// hevsize-server --role evaluator on a free loopback port, called with the
// internal EvaluatorService. Its outcomes are bit-identical to the engine's
// EvaluateDesignDp in this process; it refuses another fingerprint
// (FAILED_PRECONDITION), a batch beyond its slots (RESOURCE_EXHAUSTED) and a
// malformed request (INVALID_ARGUMENT naming the field); it reports health
// under kEvaluatorHealthService and counts what it served in its metrics.
#include "server/evaluation/evaluator_service.h"

#include <algorithm>
#include <chrono>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "api/convert.h"
#include "api/evaluator_convert.h"
#include "engine/cycle/drive_cycle.h"
#include "engine/design/evaluator.h"
#include "hevsize/v1/evaluator.grpc.pb.h"
#include "server/evaluation/evaluation_cache.h"
#include "server/observability/health_probe.h"
#include "server/evaluation/remote_evaluator.h"
#include "tests/server/server_process.h"
#include "tests/test_support.h"

namespace hevsize::testing {
namespace {

using ::testing::HasSubstr;
namespace v1 = hevsize::v1;

server::EvaluationContext ShortContext() {
  auto cycle = engine::ParseCycleCsv(ShortCycleCsv(), "short");
  HEVSIZE_CHECK(cycle.ok());
  cycle->name = "short";
  return server::MakeEvaluationContext(engine::DefaultModel(), {{*cycle, 1.0}}, engine::DpOptions{});
}

std::vector<engine::DesignVariables> ThreeDesigns() {
  engine::DesignVariables a = engine::BaselineDesign();
  engine::DesignVariables b = a;
  b.motorp = 1.1;
  b.i0 = 3.9;
  engine::DesignVariables c = a;
  c.bat_num = 0.5;  // a small pack
  c.mot_tor = 0.3;
  return {a, b, c};
}

v1::EvaluateBatchRequest Request(const server::EvaluationContext& ctx,
                                 const std::vector<engine::DesignVariables>& designs) {
  v1::EvaluateBatchRequest r;
  *r.mutable_model() = api::EvaluationModelToProto(ctx.params, ctx.cycles, ctx.dp, ctx.fingerprint);
  for (const engine::DesignVariables& d : designs) *r.add_designs() = api::DesignToProto(d);
  return r;
}

// Calls EvaluateBatch; the results by index and the status.
grpc::Status Call(v1::EvaluatorService::Stub* stub, const v1::EvaluateBatchRequest& request,
                  std::map<int, v1::EvaluateBatchResult>* results) {
  auto ctx = Deadline(120);
  auto reader = stub->EvaluateBatch(ctx.get(), request);
  for (v1::EvaluateBatchResult r; reader->Read(&r);) (*results)[r.index()] = r;
  return reader->Finish();
}

// An outcome's wire bytes without its timing (compute_s).
std::string Untimed(v1::DpOutcomeMessage m) {
  m.clear_compute_s();
  return m.SerializeAsString();
}

class EvaluatorServiceTest : public ::testing::Test {
 protected:
  void Start(std::vector<std::string> env = {}) {
    process_ = std::make_unique<ServerProcess>(
        MakeTempDir(), std::vector<std::string>{"--role", "evaluator", "--workers", "2", "--metrics-listen", "127.0.0.1:0"},
        std::move(env));
    ASSERT_TRUE(process_->Start()) << process_->log();
    metrics_port_ = MetricsPortFromLog(process_->log());
    ASSERT_GT(metrics_port_, 0) << process_->log();
    stub_ = v1::EvaluatorService::NewStub(process_->channel());
  }
  std::unique_ptr<ServerProcess> process_;
  std::unique_ptr<v1::EvaluatorService::Stub> stub_;
  int metrics_port_ = 0;
};

TEST_F(EvaluatorServiceTest, OutcomesAreBitIdenticalToTheLocalDpAndCountedInTheMetrics) {
  Start();
  const server::EvaluationContext ctx = ShortContext();
  const auto designs = ThreeDesigns();
  // Two designs (its two slots), then the third alone.
  std::map<int, v1::EvaluateBatchResult> results;
  ASSERT_TRUE(Call(stub_.get(), Request(ctx, {designs[0], designs[1]}), &results).ok());
  std::map<int, v1::EvaluateBatchResult> third;
  ASSERT_TRUE(Call(stub_.get(), Request(ctx, {designs[2]}), &third).ok());
  results[2] = third.at(0);
  ASSERT_EQ(results.size(), 3u);
  std::map<std::string, double> by_status;
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE(i);
    const engine::DpOutcome local = engine::EvaluateDesignDp(ctx.params, ctx.cycles, ctx.dp, designs[i]);
    EXPECT_EQ(Untimed(results[i].outcome()), Untimed(api::DpOutcomeToProto(local)));
    EXPECT_EQ(results[i].fingerprint(), ctx.fingerprint);
    EXPECT_FALSE(results[i].evaluator().empty());
    by_status[local.status == engine::DpOutcome::Status::kOptimal ? "optimal" : "other"] += 1;
  }
  const std::string text = ScrapeMetrics(metrics_port_);
  EXPECT_EQ(MetricSum(text, "hevsize_evaluator_evaluations_total{"), 3) << text;
  EXPECT_EQ(MetricSample(text, R"(hevsize_evaluator_evaluations_total{status="optimal"})"), by_status["optimal"]);
  EXPECT_EQ(MetricSample(text, "hevsize_evaluation_dp_seconds_count"), 3);
  EXPECT_EQ(MetricSample(text, "hevsize_evaluations_in_flight"), 0);
}

TEST_F(EvaluatorServiceTest, ReportsHealthUnderItsServiceName) {
  Start();
  for (const std::string& service : {std::string(server::kEvaluatorHealthService), std::string()}) {
    auto status = server::ProbeHealth(process_->address(), service, 10);
    ASSERT_TRUE(status.ok()) << status.status().ToString();
    EXPECT_EQ(*status, "SERVING") << service;
  }
}

TEST_F(EvaluatorServiceTest, RefusesAnotherFingerprintABatchBeyondItsSlotsAndMalformedRequests) {
  Start();
  const server::EvaluationContext ctx = ShortContext();
  std::map<int, v1::EvaluateBatchResult> results;
  auto wrong = Request(ctx, {engine::BaselineDesign()});
  wrong.mutable_model()->set_fingerprint(std::string(64, '0'));
  EXPECT_THAT(Call(stub_.get(), wrong, &results),
              StatusIs(grpc::StatusCode::FAILED_PRECONDITION,
                       ::testing::AllOf(HasSubstr("model.fingerprint '" + std::string(64, '0') +
                                                  "' differs from this evaluator's for the same model"),
                                        ::testing::Not(HasSubstr(ctx.fingerprint)))));
  EXPECT_THAT(Call(stub_.get(), Request(ctx, ThreeDesigns()), &results),
              StatusIs(grpc::StatusCode::RESOURCE_EXHAUSTED, "busy: 0 of 2 slots in use, the batch needs 3; retry "
                                                              "(another replica)"));
  auto bad_design = Request(ctx, {engine::BaselineDesign()});
  bad_design.mutable_designs(0)->set_bat_ah(9);
  EXPECT_THAT(Call(stub_.get(), bad_design, &results),
              StatusIs(grpc::StatusCode::INVALID_ARGUMENT, HasSubstr("designs[0].bat_ah = 9 is outside its bounds")));
  auto no_cycles = Request(ctx, {engine::BaselineDesign()});
  no_cycles.mutable_model()->clear_cycles();
  EXPECT_THAT(Call(stub_.get(), no_cycles, &results),
              StatusIs(grpc::StatusCode::INVALID_ARGUMENT, "model.cycles: at least one cycle is needed"));
  EXPECT_THAT(Call(stub_.get(), Request(ctx, {}), &results),
              StatusIs(grpc::StatusCode::INVALID_ARGUMENT, "designs: at least one design is needed"));
  EXPECT_TRUE(results.empty());
  const std::string text = ScrapeMetrics(metrics_port_);
  EXPECT_EQ(MetricSample(text, R"(hevsize_evaluator_refused_total{reason="fingerprint"})"), 1) << text;
  EXPECT_EQ(MetricSample(text, R"(hevsize_evaluator_refused_total{reason="busy"})"), 1) << text;
  EXPECT_EQ(MetricSample(text, R"(hevsize_evaluator_refused_total{reason="invalid"})"), 3) << text;
  EXPECT_EQ(MetricSum(text, "hevsize_evaluator_evaluations_total{"), 0) << text;
}

TEST_F(EvaluatorServiceTest, AnEvaluatorOfAnotherModelVersionRefusesTheCoordinatorsFingerprint) {
  Start({"HEVSIZE_TEST_FINGERPRINT_SALT=other-build"});
  const server::EvaluationContext ctx = ShortContext();
  std::map<int, v1::EvaluateBatchResult> results;
  EXPECT_THAT(Call(stub_.get(), Request(ctx, {engine::BaselineDesign()}), &results),
              StatusIs(grpc::StatusCode::FAILED_PRECONDITION, HasSubstr("it runs another model version")));
  EXPECT_THAT(process_->log(), HasSubstr("HEVSIZE_TEST_FINGERPRINT_SALT is set"));
}

// A cycle CSV of `samples` samples at 1 Hz, 10 m/s throughout.
std::string SteadyCycleCsv(int samples) {
  std::string csv = "time_s,speed_mps\n";
  for (int k = 0; k < samples; ++k) csv += std::to_string(k) + ",10\n";
  return csv;
}

engine::DriveCycle CycleOf(const std::string& csv, const std::string& name) {
  auto c = engine::ParseCycleCsv(csv, name);
  HEVSIZE_CHECK(c.ok()) << c.status().ToString();
  c->name = name;
  return *c;
}

// The review's inputs, each refused by the coordinator (SubmitStudy and
// EvaluateDesign) and by an evaluator (EvaluateBatch) with the same code:
// both run AdmitEvaluation (server/evaluation/request_pricing.h). The
// coordinator resolves cycles by name: "long" (174 000 samples) is shipped
// with --cycles-dir, the all-zero cycle cannot even be uploaded.
TEST(AdmissionTest, TheCoordinatorAndAnEvaluatorRefuseTheSameInputsWithTheSameCode) {
  const std::string cycles_dir = MakeTempDir();
  const std::string long_csv = SteadyCycleCsv(174000);
  WriteFile(cycles_dir, "long.csv", long_csv);
  ServerProcess coordinator(MakeTempDir(), {"--workers", "1", "--cycles-dir", cycles_dir});
  ASSERT_TRUE(coordinator.Start()) << coordinator.log();
  ASSERT_TRUE(PutShortCycle(coordinator.stub()).ok());
  ServerProcess evaluator(MakeTempDir(), {"--role", "evaluator", "--workers", "1"});
  ASSERT_TRUE(evaluator.Start()) << evaluator.log();
  auto stub = v1::EvaluatorService::NewStub(evaluator.channel());

  const engine::DriveCycle short_cycle = CycleOf(ShortCycleCsv(), "short");
  const engine::DriveCycle long_cycle = CycleOf(long_csv, "long");
  engine::DriveCycle zero = short_cycle;
  zero.name = "zero";
  std::fill(zero.speed_mps.begin(), zero.speed_mps.end(), 0.0);
  std::string zero_csv = "time_s,speed_mps\n";
  for (size_t k = 0; k < zero.time_s.size(); ++k) zero_csv += std::to_string(k) + ",0\n";

  struct Row {
    std::string what;
    std::vector<std::pair<std::string, double>> refs;  // the coordinator's cycles by name
    std::vector<engine::WeightedCycle> cycles;         // the evaluator's samples
    double soc_step = 0.0025;
    std::string upload;  // non-empty: the coordinator is given this CSV (PutCycle) instead
    grpc::StatusCode code;
    std::string text;  // in both messages
  };
  const std::vector<Row> rows = {
      {"soc_step 5e-324", {{"short", 1}}, {{short_cycle, 1}}, 5e-324, "", grpc::StatusCode::RESOURCE_EXHAUSTED,
       "inf SOC nodes"},
      {"weights 1e308", {{"short", 1e308}, {"short", 1e308}}, {{short_cycle, 1e308}, {short_cycle, 1e308}}, 0.0025,
       "", grpc::StatusCode::INVALID_ARGUMENT, "the weights sum to inf"},
      {"an all-zero cycle", {}, {{zero, 1}}, 0.0025, zero_csv, grpc::StatusCode::INVALID_ARGUMENT, "distance"},
      {"174 000 samples", {{"long", 1}}, {{long_cycle, 1}}, 0.0025, "", grpc::StatusCode::RESOURCE_EXHAUSTED,
       "cycle 'long' has 174000 samples; the limit is --max-cycle-samples = 100000"},
  };
  for (const Row& row : rows) {
    SCOPED_TRACE(row.what);
    std::vector<grpc::Status> coordinator_said;
    if (!row.upload.empty()) {
      v1::PutCycleRequest put;
      put.set_name("zero");
      put.set_csv(row.upload);
      v1::Cycle cycle;
      coordinator_said.push_back(coordinator.stub()->PutCycle(Deadline().get(), put, &cycle));
    } else {
      v1::EvaluateDesignRequest req;
      *req.mutable_design() = BaselineDesignProto();
      v1::SubmitStudyRequest submit;
      *submit.mutable_spec() = SmallSpec();
      submit.mutable_spec()->clear_cycles();
      for (const auto& [name, weight] : row.refs) {
        v1::CycleRef* c = req.add_cycles();
        c->set_name(name);
        c->set_weight(weight);
        *submit.mutable_spec()->add_cycles() = *c;
      }
      req.mutable_dp()->set_soc_step(row.soc_step);
      submit.mutable_spec()->mutable_dp()->set_soc_step(row.soc_step);
      v1::DesignEvaluation evaluation;
      coordinator_said.push_back(coordinator.stub()->EvaluateDesign(Deadline().get(), req, &evaluation));
      v1::Study study;
      coordinator_said.push_back(coordinator.stub()->SubmitStudy(Deadline().get(), submit, &study));
    }
    for (const grpc::Status& s : coordinator_said) {
      EXPECT_THAT(s, StatusIs(row.code, HasSubstr(row.text))) << "coordinator";
    }
    engine::DpOptions dp;
    dp.soc_step = row.soc_step;
    const server::EvaluationContext ctx = server::MakeEvaluationContext(engine::DefaultModel(), row.cycles, dp);
    std::map<int, v1::EvaluateBatchResult> results;
    EXPECT_THAT(Call(stub.get(), Request(ctx, {engine::BaselineDesign()}), &results),
                StatusIs(row.code, HasSubstr(row.text)))
        << "evaluator";
    EXPECT_TRUE(results.empty());
  }
  // A 10 kB fingerprint: refused, and neither it nor the evaluator's own is
  // echoed (the caller's first 64 characters only).
  const server::EvaluationContext ctx = server::MakeEvaluationContext(engine::DefaultModel(), {{short_cycle, 1}}, {});
  auto request = Request(ctx, {engine::BaselineDesign()});
  request.mutable_model()->set_fingerprint(std::string(10000, 'f'));
  std::map<int, v1::EvaluateBatchResult> results;
  const grpc::Status s = Call(stub.get(), request, &results);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_LT(s.error_message().size(), 300u) << s.error_message();
  EXPECT_THAT(s.error_message(), ::testing::Not(HasSubstr(ctx.fingerprint)));
  EXPECT_THAT(s.error_message(), ::testing::Not(HasSubstr(std::string(65, 'f'))));
  EXPECT_THAT(evaluator.log(), ::testing::Not(HasSubstr(std::string(65, 'f'))));
}

// --max-dp-memory-mb and --max-cycle-samples bound an evaluator as they bound
// the coordinator. The short cycle has 101 samples.
TEST(AdmissionTest, AnEvaluatorAppliesItsOwnDpLimits) {
  ServerProcess evaluator(MakeTempDir(), {"--role", "evaluator", "--workers", "1", "--max-cycle-samples", "100"});
  ASSERT_TRUE(evaluator.Start()) << evaluator.log();
  auto stub = v1::EvaluatorService::NewStub(evaluator.channel());
  std::map<int, v1::EvaluateBatchResult> results;
  EXPECT_THAT(Call(stub.get(), Request(ShortContext(), {engine::BaselineDesign()}), &results),
              StatusIs(grpc::StatusCode::RESOURCE_EXHAUSTED,
                       "cycle 'short' has 101 samples; the limit is --max-cycle-samples = 100"));
}

TEST(EvaluatorFingerprintTest, IsTheModelFingerprintWithoutASaltAndAnotherOneWithIt) {
  const server::EvaluationContext ctx = ShortContext();
  api::EvaluationInputs in{ctx.params, ctx.cycles, ctx.dp, ""};
  EXPECT_EQ(server::EvaluatorFingerprint(in, ""), ctx.fingerprint);
  EXPECT_NE(server::EvaluatorFingerprint(in, "x"), ctx.fingerprint);
  EXPECT_EQ(server::EvaluatorFingerprint(in, "x").size(), 64u);
}

}  // namespace
}  // namespace hevsize::testing
