// Copyright 2026 The hevsize Authors.
//
// Integration tests of hevsize-server over gRPC: the real binary on a free
// loopback port, with its own database in a fresh temporary directory.
#include <sys/stat.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/common/version.h"

#include "grpc/health/v1/health.grpc.pb.h"
#include "grpc/reflection/v1alpha/reflection.grpc.pb.h"
#include "tests/server/server_process.h"
#include "tests/test_support.h"

namespace hevsize::testing {
namespace {

using ::hevsize::testing::StatusIs;

using ::testing::HasSubstr;
namespace v1 = hevsize::v1;

class ServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeTempDir();
    server_ = std::make_unique<ServerProcess>(dir_, std::vector<std::string>{"--workers", "2"});
    ASSERT_TRUE(server_->Start()) << server_->log();
    ASSERT_TRUE(PutShortCycle(server_->stub()).ok());
  }
  void TearDown() override {
    if (server_) server_->Stop();
  }

  v1::Study Submit(const v1::StudySpec& spec, const std::string& request_id = "") {
    v1::SubmitStudyRequest req;
    *req.mutable_spec() = spec;
    req.set_request_id(request_id);
    v1::Study study;
    const grpc::Status s = server_->stub()->SubmitStudy(Deadline().get(), req, &study);
    EXPECT_TRUE(s.ok()) << s.error_message();
    return study;
  }

  // Polls GetStudy until the study is finished (<= 120 s).
  v1::Study WaitFinished(const std::string& id) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    v1::Study study;
    while (std::chrono::steady_clock::now() < deadline) {
      v1::GetStudyRequest req;
      req.set_id(id);
      study.Clear();
      if (server_->stub()->GetStudy(Deadline().get(), req, &study).ok() &&
          study.state() >= v1::STUDY_STATE_SUCCEEDED) {
        return study;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ADD_FAILURE() << "study " << id << " did not finish";
    return study;
  }

  v1::DesignEvaluation Evaluate(const v1::DesignVariables& d, grpc::Status* status = nullptr) {
    v1::EvaluateDesignRequest req;
    *req.mutable_design() = d;
    req.add_cycles()->set_name("short");
    v1::DesignEvaluation resp;
    const grpc::Status s = server_->stub()->EvaluateDesign(Deadline(60).get(), req, &resp);
    if (status != nullptr) *status = s;
    return resp;
  }

  std::string dir_;
  std::unique_ptr<ServerProcess> server_;
};

TEST_F(ServerTest, HealthIsServing) {
  auto health = grpc::health::v1::Health::NewStub(server_->channel());
  grpc::health::v1::HealthCheckRequest req;
  grpc::health::v1::HealthCheckResponse resp;
  ASSERT_TRUE(health->Check(Deadline().get(), req, &resp).ok());
  EXPECT_EQ(resp.status(), grpc::health::v1::HealthCheckResponse::SERVING);
}

// What grpcurl does with no proto files: list the services by reflection,
// then fetch the descriptor of the sizing service.
TEST_F(ServerTest, ReflectionListsTheServicesAndServesTheirDescriptors) {
  namespace refl = grpc::reflection::v1alpha;
  auto stub = refl::ServerReflection::NewStub(server_->channel());
  auto ctx = Deadline();
  auto stream = stub->ServerReflectionInfo(ctx.get());
  refl::ServerReflectionRequest list;
  list.set_list_services("");
  ASSERT_TRUE(stream->Write(list));
  refl::ServerReflectionResponse resp;
  ASSERT_TRUE(stream->Read(&resp));
  std::set<std::string> services;
  for (const refl::ServiceResponse& s : resp.list_services_response().service()) services.insert(s.name());
  EXPECT_TRUE(services.count("hevsize.v1.SizingService"));
  EXPECT_TRUE(services.count("grpc.health.v1.Health"));
  refl::ServerReflectionRequest symbol;
  symbol.set_file_containing_symbol("hevsize.v1.SizingService");
  ASSERT_TRUE(stream->Write(symbol));
  ASSERT_TRUE(stream->Read(&resp));
  ASSERT_GT(resp.file_descriptor_response().file_descriptor_proto_size(), 0);
  EXPECT_THAT(resp.file_descriptor_response().file_descriptor_proto(0), HasSubstr("SubmitStudy"));
  stream->WritesDone();
  EXPECT_TRUE(stream->Finish().ok());
}

TEST_F(ServerTest, LogsTheBoundLoopbackAddress) {
  EXPECT_THAT(server_->log(), HasSubstr("msg=\"listening\" address=127.0.0.1:" + std::to_string(server_->port())));
}

TEST_F(ServerTest, GetServerInfoReportsVersionModelAndLimits) {
  v1::ServerInfo info;
  ASSERT_TRUE(server_->stub()->GetServerInfo(Deadline().get(), v1::GetServerInfoRequest(), &info).ok());
  EXPECT_EQ(info.version(), hevsize::kVersion);
  EXPECT_EQ(info.model_profile(), "hevsize-2027") << "the default profile";
  EXPECT_EQ(info.model_fingerprint().size(), 64u) << "SHA-256 hex";
  EXPECT_FALSE(info.grpc_version().empty());
  EXPECT_FALSE(info.protobuf_version().empty());
  EXPECT_FALSE(info.build_type().empty());
  EXPECT_EQ(info.workers(), 2) << "--workers 2";
  EXPECT_EQ(info.concurrent_studies(), 1);
  EXPECT_EQ(info.queue_size(), 64);
  EXPECT_EQ(info.max_cycles_per_request(), 16);
  EXPECT_EQ(info.max_designs_per_lookup(), 10000);
  EXPECT_EQ(info.max_page_size(), 1000);
  EXPECT_EQ(info.max_cycle_csv_bytes(), 4 * 1024 * 1024);
  EXPECT_EQ(info.max_dp_memory_mb(), 1024) << "--max-dp-memory-mb default";
  EXPECT_EQ(info.max_cycle_samples(), 100000) << "--max-cycle-samples default";
}

// The model a request selects (ModelSelection): the baseline's component
// mass change is 0, so on a cycle it follows exactly hevsize-2026 gives the
// same fuel as paper-2012 but under another fingerprint (another key); a
// 3 x 3 pack adds 13.4 * 25 * (9 - 1) = 2 680 kg under hevsize-2026 only, so
// it burns more there.
TEST_F(ServerTest, EvaluateDesignUsesTheSelectedModelProfile) {
  auto evaluate = [&](const v1::DesignVariables& d, const std::string& profile, double payload, grpc::Status* s) {
    v1::EvaluateDesignRequest req;
    *req.mutable_design() = d;
    req.add_cycles()->set_name("short");
    req.mutable_model()->set_profile(profile);
    req.mutable_model()->set_payload_kg(payload);
    v1::DesignEvaluation resp;
    *s = server_->stub()->EvaluateDesign(Deadline(60).get(), req, &resp);
    return resp;
  };
  grpc::Status s;
  const v1::DesignEvaluation paper = evaluate(BaselineDesignProto(), "paper-2012", 0, &s);
  ASSERT_TRUE(s.ok()) << s.error_message();
  const v1::DesignEvaluation h26 = evaluate(BaselineDesignProto(), "hevsize-2026", 0, &s);
  ASSERT_TRUE(s.ok()) << s.error_message();
  const v1::DesignEvaluation unnamed = evaluate(BaselineDesignProto(), "", 0, &s);
  ASSERT_TRUE(s.ok()) << s.error_message();
  const v1::DesignEvaluation h27 = evaluate(BaselineDesignProto(), "hevsize-2027", 0, &s);
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(unnamed.key(), h27.key()) << "an empty ModelSelection is the default profile, hevsize-2027";
  EXPECT_NE(h27.key(), h26.key());
  EXPECT_FALSE(h26.has_wear()) << "hevsize-2026 has no battery wear";
  EXPECT_FALSE(h26.has_replacement());
  ASSERT_EQ(h26.status(), v1::EVALUATION_STATUS_OPTIMAL) << h26.message();
  EXPECT_EQ(h26.fuel_g(), paper.fuel_g()) << "dM = 0 and exact following: the same DP";
  EXPECT_NE(h26.key(), paper.key()) << "the profile is part of the fingerprint";
  v1::DesignVariables big = BaselineDesignProto();
  big.set_bat_num(3);
  big.set_bat_ah(3);
  const v1::DesignEvaluation big_paper = evaluate(big, "paper-2012", 0, &s);
  ASSERT_TRUE(s.ok()) << s.error_message();
  const v1::DesignEvaluation big_h26 = evaluate(big, "hevsize-2026", 0, &s);
  ASSERT_TRUE(s.ok()) << s.error_message();
  ASSERT_EQ(big_paper.status(), v1::EVALUATION_STATUS_OPTIMAL) << big_paper.message();
  ASSERT_EQ(big_h26.status(), v1::EVALUATION_STATUS_OPTIMAL) << big_h26.message();
  EXPECT_GT(big_h26.fuel_g(), big_paper.fuel_g()) << "+2 680 kg";
  // A payload is a model input too.
  const v1::DesignEvaluation loaded = evaluate(BaselineDesignProto(), "paper-2012", 5000, &s);
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_NE(loaded.key(), paper.key());
  EXPECT_GT(loaded.fuel_g(), paper.fuel_g());
  // Bad selections are named.
  evaluate(BaselineDesignProto(), "hevsize-1999", 0, &s);
  EXPECT_THAT(s, StatusIs(grpc::StatusCode::INVALID_ARGUMENT, HasSubstr("model.profile")));
  evaluate(BaselineDesignProto(), "", 30000, &s);
  EXPECT_THAT(s, StatusIs(grpc::StatusCode::INVALID_ARGUMENT, HasSubstr("payload_kg")));
}

TEST_F(ServerTest, AStudyRecordsItsModelSelection) {
  v1::StudySpec spec = SmallSpec();
  spec.mutable_model()->set_profile("hevsize-2026");
  const v1::Study a = Submit(spec, "model-a");
  EXPECT_EQ(a.spec().model().profile(), "hevsize-2026");
  const v1::Study fa = WaitFinished(a.id());
  EXPECT_EQ(fa.state(), v1::STUDY_STATE_SUCCEEDED) << fa.message();
  EXPECT_EQ(fa.spec().model().profile(), "hevsize-2026");
  v1::SubmitStudyRequest bad;
  *bad.mutable_spec() = SmallSpec();
  bad.mutable_spec()->mutable_model()->set_profile("nope");
  v1::Study out;
  EXPECT_THAT(server_->stub()->SubmitStudy(Deadline().get(), bad, &out),
              StatusIs(grpc::StatusCode::INVALID_ARGUMENT, HasSubstr("spec.model.profile")));
}

TEST_F(ServerTest, ListCyclesHasBuiltinAndUploaded) {
  v1::ListCyclesResponse resp;
  ASSERT_TRUE(server_->stub()->ListCycles(Deadline().get(), v1::ListCyclesRequest(), &resp).ok());
  std::set<std::string> names;
  for (const v1::Cycle& c : resp.cycles()) names.insert(c.name() + "/" + c.source());
  EXPECT_TRUE(names.count("builtin/builtin"));
  EXPECT_TRUE(names.count("short/uploaded"));
  for (const v1::Cycle& c : resp.cycles()) {
    if (c.name() == "short") {
      EXPECT_EQ(c.samples(), 101);
      EXPECT_DOUBLE_EQ(c.duration_s(), 100);
    }
  }
}

TEST_F(ServerTest, PutCycleErrors) {
  v1::Cycle resp;
  v1::PutCycleRequest req;
  req.set_name("short");
  req.set_csv(ShortCycleCsv());
  EXPECT_TRUE(server_->stub()->PutCycle(Deadline().get(), req, &resp).ok()) << "same contents: idempotent";
  // Other contents (valid: 10 s at 12 m/s, 120 m).
  req.set_csv("time_s,speed_mps\n0,12\n1,12\n2,12\n3,12\n4,12\n5,12\n6,12\n7,12\n8,12\n9,12\n10,12\n");
  grpc::Status s = server_->stub()->PutCycle(Deadline().get(), req, &resp);
  EXPECT_THAT(s, StatusIs(grpc::StatusCode::ALREADY_EXISTS));
  req.set_name("builtin");
  s = server_->stub()->PutCycle(Deadline().get(), req, &resp);
  EXPECT_THAT(s, StatusIs(grpc::StatusCode::ALREADY_EXISTS));
  req.set_name("bad");
  req.set_csv("time_s,speed_mps\n0,0\n1,-1\n");
  s = server_->stub()->PutCycle(Deadline().get(), req, &resp);
  EXPECT_THAT(s, StatusIs(grpc::StatusCode::INVALID_ARGUMENT));
  EXPECT_THAT(s.error_message(), HasSubstr(":3:"));  // the line of the negative speed
  req.set_name("Bad Name");
  s = server_->stub()->PutCycle(Deadline().get(), req, &resp);
  EXPECT_THAT(s, StatusIs(grpc::StatusCode::INVALID_ARGUMENT));
  EXPECT_THAT(s.error_message(), HasSubstr("name"));
}

TEST_F(ServerTest, EvaluateDesignComputesOnceThenAnswersFromTheCache) {
  grpc::Status s;
  const v1::DesignEvaluation first = Evaluate(BaselineDesignProto(), &s);
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(first.status(), v1::EVALUATION_STATUS_OPTIMAL) << first.message();
  EXPECT_FALSE(first.cache_hit());
  EXPECT_GT(first.l_per_100km(), 5);
  EXPECT_EQ(first.constraints_size(), 5);
  const v1::DesignEvaluation second = Evaluate(BaselineDesignProto(), &s);
  ASSERT_TRUE(s.ok());
  EXPECT_TRUE(second.cache_hit());
  EXPECT_EQ(second.l_per_100km(), first.l_per_100km());  // the same bits
  EXPECT_EQ(second.fuel_g(), first.fuel_g());
  EXPECT_EQ(second.key(), first.key());
  // The default profile, hevsize-2027, wears the pack (model spec section
  // 13): a finite life, its replacements in the TCO, and the cache hit (the
  // stored row) returns the same figures bit for bit.
  ASSERT_TRUE(first.has_wear());
  EXPECT_GT(first.wear().battery_life_km(), 0);
  EXPECT_GT(first.wear().battery_damage_per_100km(), 0);
  EXPECT_NEAR(first.wear().battery_life_km() * first.wear().battery_damage_per_100km(), 100, 1e-9)
      << "life = 100 / damage per 100 km";
  EXPECT_GE(first.wear().peak_c_rate(), first.wear().rms_c_rate());
  EXPECT_GT(first.wear().rms_c_rate(), 0);
  ASSERT_TRUE(first.has_replacement());
  EXPECT_EQ(first.replacement().life_km(), first.wear().battery_life_km());
  EXPECT_GT(first.replacement().life_years(), 0);
  EXPECT_NEAR(first.tco_usd(), first.cost().retail_usd() + first.fuel_cost_usd() + first.replacement().net_usd(), 1e-6);
  ASSERT_EQ(first.cycles_size(), 1);
  EXPECT_TRUE(first.cycles(0).has_wear());
  ASSERT_TRUE(second.has_wear());
  ASSERT_TRUE(second.has_replacement());
  EXPECT_EQ(second.wear().SerializeAsString(), first.wear().SerializeAsString()) << "the same bits";
  EXPECT_EQ(second.replacement().SerializeAsString(), first.replacement().SerializeAsString());
  EXPECT_EQ(second.cycles(0).SerializeAsString(), first.cycles(0).SerializeAsString());
  EXPECT_EQ(second.tco_usd(), first.tco_usd());
}

TEST_F(ServerTest, AWearPriceNeedsAProfileWithBatteryWear) {
  v1::EvaluateDesignRequest req;
  *req.mutable_design() = BaselineDesignProto();
  req.add_cycles()->set_name("short");
  req.mutable_model()->set_profile("hevsize-2026");
  req.mutable_dp()->set_pack_wear_g_per_kwh(5);
  v1::DesignEvaluation resp;
  EXPECT_THAT(server_->stub()->EvaluateDesign(Deadline(60).get(), req, &resp),
              StatusIs(grpc::StatusCode::INVALID_ARGUMENT,
                       "dp.pack_wear_g_per_kwh = 5 needs a profile with battery wear (hevsize-2027); the model is "
                       "hevsize-2026"));
  v1::SubmitStudyRequest study;
  *study.mutable_spec() = SmallSpec();
  study.mutable_spec()->mutable_model()->set_profile("hevsize-2026");
  study.mutable_spec()->mutable_dp()->set_pack_wear_g_per_kwh(5);
  v1::Study out;
  EXPECT_THAT(server_->stub()->SubmitStudy(Deadline().get(), study, &out),
              StatusIs(grpc::StatusCode::INVALID_ARGUMENT, HasSubstr("spec.dp.pack_wear_g_per_kwh = 5 needs a profile")));
  // Under hevsize-2027 the price is taken, and is part of the key.
  req.mutable_model()->set_profile("hevsize-2027");
  v1::DesignEvaluation priced;
  ASSERT_TRUE(server_->stub()->EvaluateDesign(Deadline(60).get(), req, &priced).ok());
  req.mutable_dp()->clear_pack_wear_g_per_kwh();
  v1::DesignEvaluation plain;
  ASSERT_TRUE(server_->stub()->EvaluateDesign(Deadline(60).get(), req, &plain).ok());
  EXPECT_NE(priced.key(), plain.key());
  ASSERT_EQ(priced.status(), v1::EVALUATION_STATUS_OPTIMAL) << priced.message();
  EXPECT_GT(priced.wear().wear_cost_g(), 0) << "the DP priced the wear";
  EXPECT_EQ(plain.wear().wear_cost_g(), 0);
}

TEST_F(ServerTest, EvaluateDesignTrajectory) {
  v1::EvaluateDesignRequest req;
  *req.mutable_design() = BaselineDesignProto();
  req.add_cycles()->set_name("short");
  req.set_include_trajectory(true);
  v1::DesignEvaluation resp;
  ASSERT_TRUE(server_->stub()->EvaluateDesign(Deadline(60).get(), req, &resp).ok());
  ASSERT_EQ(resp.trajectory_size(), 100);  // one point per stage
  double fuel = 0;
  for (const v1::TrajectoryPoint& p : resp.trajectory()) fuel += p.fuel_rate_g_s();  // Ts = 1 s
  EXPECT_NEAR(fuel, resp.fuel_g(), 1e-9 * resp.fuel_g());
}

TEST_F(ServerTest, BadDesignsNeverReachTheEngine) {
  struct Case {
    double v;
    const char* field;
  } cases[] = {{std::numeric_limits<double>::quiet_NaN(), "design.bat_ah"},
               {std::numeric_limits<double>::infinity(), "design.bat_ah"},
               {4.0, "design.bat_ah"},
               {0.1, "design.bat_ah"}};
  for (const Case& c : cases) {
    v1::DesignVariables d = BaselineDesignProto();
    d.set_bat_ah(c.v);
    grpc::Status s;
    Evaluate(d, &s);
    EXPECT_THAT(s, StatusIs(grpc::StatusCode::INVALID_ARGUMENT)) << c.v;
    EXPECT_THAT(s.error_message(), HasSubstr(c.field)) << c.v;
  }
  v1::EvaluateDesignRequest req;
  *req.mutable_design() = BaselineDesignProto();
  req.add_cycles()->set_name("nope");
  v1::DesignEvaluation resp;
  const grpc::Status s = server_->stub()->EvaluateDesign(Deadline().get(), req, &resp);
  EXPECT_THAT(s, StatusIs(grpc::StatusCode::INVALID_ARGUMENT));
  EXPECT_THAT(s.error_message(), HasSubstr("nope"));
}

TEST_F(ServerTest, PerformanceInfeasibleDesignIsAResultNotAnError) {
  v1::DesignVariables d = BaselineDesignProto();
  d.set_vdscale(0.7);  // DOH 0.464 > 0.4
  grpc::Status s;
  const v1::DesignEvaluation e = Evaluate(d, &s);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(e.status(), v1::EVALUATION_STATUS_PERFORMANCE_INFEASIBLE);
  EXPECT_THAT(e.message(), HasSubstr("doh"));
}

TEST_F(ServerTest, LookupDesignsNeverComputes) {
  v1::LookupDesignsRequest req;
  *req.add_designs() = BaselineDesignProto();
  v1::DesignVariables other = BaselineDesignProto();
  other.set_i0(4.0);
  *req.add_designs() = other;
  req.add_cycles()->set_name("short");
  v1::LookupDesignsResponse resp;
  ASSERT_TRUE(server_->stub()->LookupDesigns(Deadline().get(), req, &resp).ok());
  ASSERT_EQ(resp.found_size(), 2);
  EXPECT_FALSE(resp.found(0));
  EXPECT_FALSE(resp.found(1));
  // EvaluateDesign stores its row under the context with the grid error
  // estimate (another key than a study's); LookupDesigns finds those rows
  // too, and still computes nothing for the other design.
  Evaluate(BaselineDesignProto());
  resp.Clear();
  ASSERT_TRUE(server_->stub()->LookupDesigns(Deadline().get(), req, &resp).ok());
  EXPECT_TRUE(resp.found(0));
  EXPECT_FALSE(resp.found(1));
  EXPECT_EQ(resp.evaluations(0).status(), v1::EVALUATION_STATUS_OPTIMAL);
}

// Stored rows carry the mass and cost of their designs: LookupDesigns under
// the request's model and CostSettings (also for a design not found), and
// ListEvaluations of a study under the study's; the listing of all rows (of
// any model) leaves them unset. Hand-computed: under hevsize-2026 the
// baseline weighs 16 000 kg (dM = 0) and a 3 x 3 pack 16 000 + 13.4 * 25 *
// (9 - 1) = 18 680 kg; doubling battery_usd_per_kwh doubles battery_usd and
// leaves motor_usd alone.
TEST_F(ServerTest, StoredRowsCarryMassAndCostUnderTheirModel) {
  v1::DesignVariables big = BaselineDesignProto();
  big.set_bat_num(3);
  big.set_bat_ah(3);
  v1::DesignVariables other = BaselineDesignProto();
  other.set_i0(4.0);
  v1::EvaluateDesignRequest ereq;
  *ereq.mutable_design() = big;
  ereq.add_cycles()->set_name("short");
  // The hand-computed figures are hevsize-2026's (no pack replacement).
  ereq.mutable_model()->set_profile("hevsize-2026");
  v1::DesignEvaluation evaluated;
  ASSERT_TRUE(server_->stub()->EvaluateDesign(Deadline(60).get(), ereq, &evaluated).ok());
  ASSERT_EQ(evaluated.status(), v1::EVALUATION_STATUS_OPTIMAL) << evaluated.message();

  v1::LookupDesignsRequest req;
  *req.add_designs() = big;
  *req.add_designs() = other;
  req.add_cycles()->set_name("short");
  req.mutable_model()->set_profile("hevsize-2026");
  v1::LookupDesignsResponse resp;
  ASSERT_TRUE(server_->stub()->LookupDesigns(Deadline().get(), req, &resp).ok());
  ASSERT_EQ(resp.found_size(), 2);
  ASSERT_TRUE(resp.found(0));
  EXPECT_FALSE(resp.found(1));
  const v1::DesignEvaluation& found = resp.evaluations(0);
  EXPECT_NEAR(found.vehicle_mass_kg(), 18680.0, 1e-9);
  EXPECT_EQ(found.vehicle_mass_kg(), evaluated.vehicle_mass_kg());
  EXPECT_EQ(found.component_mass().battery_kg(), evaluated.component_mass().battery_kg());
  EXPECT_EQ(found.cost().retail_usd(), evaluated.cost().retail_usd());
  EXPECT_GT(found.tco_usd(), found.cost().retail_usd());
  EXPECT_EQ(found.tco_usd(), evaluated.tco_usd()) << "same fuel, same default prices";
  const v1::DesignEvaluation& missing = resp.evaluations(1);
  EXPECT_NEAR(missing.vehicle_mass_kg(), 16000.0, 1e-9) << "i0 changes no part's mass";
  EXPECT_GT(missing.cost().retail_usd(), 0);
  EXPECT_EQ(missing.tco_usd(), 0) << "no fuel figure: no TCO";

  req.mutable_cost()->set_battery_usd_per_kwh(880);
  v1::LookupDesignsResponse dear;
  ASSERT_TRUE(server_->stub()->LookupDesigns(Deadline().get(), req, &dear).ok());
  EXPECT_NEAR(dear.evaluations(0).cost().battery_usd(), 2 * found.cost().battery_usd(), 1e-9 * found.cost().battery_usd());
  EXPECT_EQ(dear.evaluations(0).cost().motor_usd(), found.cost().motor_usd());
  req.mutable_cost()->set_battery_usd_per_kwh(-1);
  EXPECT_THAT(server_->stub()->LookupDesigns(Deadline().get(), req, &dear),
              StatusIs(grpc::StatusCode::INVALID_ARGUMENT, HasSubstr("battery_usd_per_kwh = -1 must be in [0, 10000]")));

  // A study's rows (hevsize-2026, motorp and i0 free): M = 16 000 + dM.
  const v1::Study a = Submit(SmallSpec());
  ASSERT_EQ(WaitFinished(a.id()).state(), v1::STUDY_STATE_SUCCEEDED);
  v1::ListEvaluationsRequest lreq;
  lreq.set_study_id(a.id());
  lreq.set_page_size(1000);
  v1::ListEvaluationsResponse rows;
  ASSERT_TRUE(server_->stub()->ListEvaluations(Deadline().get(), lreq, &rows).ok());
  ASSERT_GT(rows.evaluations_size(), 2);
  std::set<double> masses;
  for (const v1::DesignEvaluation& e : rows.evaluations()) {
    const v1::ComponentMass& m = e.component_mass();
    EXPECT_NEAR(e.vehicle_mass_kg(), 16000 + m.battery_kg() + m.motor_kg() + m.inverter_kg() + m.engine_kg(), 1e-9);
    EXPECT_GT(e.cost().retail_usd(), 0);
    if (e.status() == v1::EVALUATION_STATUS_OPTIMAL) EXPECT_GT(e.tco_usd(), e.cost().retail_usd());
    masses.insert(e.vehicle_mass_kg());
  }
  EXPECT_NEAR(rows.evaluations(0).vehicle_mass_kg(), 16000.0, 1e-9) << "the first row is the baseline";
  EXPECT_GT(masses.size(), 1u) << "motorp moves the inverter's mass";

  lreq.clear_study_id();
  ASSERT_TRUE(server_->stub()->ListEvaluations(Deadline().get(), lreq, &rows).ok());
  ASSERT_GT(rows.evaluations_size(), 0);
  for (const v1::DesignEvaluation& e : rows.evaluations()) {
    EXPECT_EQ(e.vehicle_mass_kg(), 0) << "all rows: their models are not known here";
    EXPECT_FALSE(e.has_cost());
  }
}

// GetStudy with STUDY_VIEW_SUMMARY: the finished study's result without its
// per-evaluation lists (evaluations, iterations), every other field as in the
// full view, bit for bit; an unknown view is INVALID_ARGUMENT naming it.
TEST_F(ServerTest, GetStudySummaryViewLeavesOutThePointLists) {
  const v1::Study a = Submit(SmallSpec());
  ASSERT_EQ(WaitFinished(a.id()).state(), v1::STUDY_STATE_SUCCEEDED);
  v1::GetStudyRequest req;
  req.set_id(a.id());
  v1::Study full, summary;
  ASSERT_TRUE(server_->stub()->GetStudy(Deadline().get(), req, &full).ok());
  req.set_view(v1::STUDY_VIEW_SUMMARY);
  ASSERT_TRUE(server_->stub()->GetStudy(Deadline().get(), req, &summary).ok());
  ASSERT_GT(full.result().evaluations_size(), 0);
  ASSERT_GT(full.result().iterations_size(), 0);
  ASSERT_GT(full.result().table3_size(), 0);
  EXPECT_EQ(summary.result().evaluations_size(), 0);
  EXPECT_EQ(summary.result().iterations_size(), 0);
  EXPECT_EQ(summary.result().table3_size(), full.result().table3_size());
  v1::Study expected = full;
  expected.mutable_result()->clear_evaluations();
  expected.mutable_result()->clear_iterations();
  EXPECT_EQ(summary.SerializeAsString(), expected.SerializeAsString()) << "every other field as in the full view";
  req.set_view(static_cast<v1::StudyView>(7));
  EXPECT_THAT(server_->stub()->GetStudy(Deadline().get(), req, &summary),
              StatusIs(grpc::StatusCode::INVALID_ARGUMENT, HasSubstr("view = 7")));
}

TEST_F(ServerTest, StudyRunsToTheEndAndTheSecondIdenticalStudyComputesNothing) {
  const v1::Study a = Submit(SmallSpec(), "req-a");
  EXPECT_EQ(a.state(), v1::STUDY_STATE_QUEUED);
  const v1::Study fa = WaitFinished(a.id());
  ASSERT_EQ(fa.state(), v1::STUDY_STATE_SUCCEEDED) << fa.message();
  EXPECT_GT(fa.progress().computed(), 0);
  EXPECT_TRUE(fa.optimum().has_design());
  // The typed result: its termination agrees with the study's, its optimum
  // with the summary, and every DOE point and optimizer step is there.
  ASSERT_TRUE(fa.has_result());
  EXPECT_EQ(fa.result().termination(), fa.termination());
  EXPECT_NE(fa.termination(), v1::STUDY_TERMINATION_UNSPECIFIED);
  EXPECT_EQ(fa.result().optimum().l_per_100km(), fa.optimum().l_per_100km());
  EXPECT_EQ(fa.result().evaluations_size(), fa.progress().done());
  EXPECT_EQ(fa.result().counts().evaluated(), fa.progress().done());
  EXPECT_EQ(fa.result().table3_size(), 8 + 5 + 5 + 2 + 3)
      << "8 variables, 5 component figures, 5 constraints, 2 fuel rows, 3 costs";
  EXPECT_EQ(fa.result().table3(0).name(), "motor_max_torque_nm");
  EXPECT_EQ(fa.result().table3(18).name(), "fuel_g");
  EXPECT_EQ(fa.result().table3(18).baseline(), fa.baseline().fuel_g());
  // A fuel study's progress names its objective; best_objective is the fuel.
  EXPECT_EQ(fa.progress().objective(), v1::STUDY_OBJECTIVE_FUEL);
  EXPECT_EQ(fa.progress().objective_unit(), "L/100 km");
  EXPECT_EQ(fa.progress().best_objective(), fa.progress().best_l_per_100km());
  // ListStudies leaves the result out.
  v1::ListStudiesRequest list_req;
  v1::ListStudiesResponse list;
  ASSERT_TRUE(server_->stub()->ListStudies(Deadline().get(), list_req, &list).ok());
  ASSERT_GE(list.studies_size(), 1);
  EXPECT_FALSE(list.studies(0).has_result());

  const v1::Study b = Submit(SmallSpec(), "req-b");
  const v1::Study fb = WaitFinished(b.id());
  ASSERT_EQ(fb.state(), v1::STUDY_STATE_SUCCEEDED);
  EXPECT_EQ(fb.progress().computed(), 0) << "every design of the repeat comes from the cache";
  EXPECT_GT(fb.progress().cache_hits(), 0);
  EXPECT_EQ(fb.optimum().l_per_100km(), fa.optimum().l_per_100km());
  EXPECT_EQ(fb.optimum().design().i0(), fa.optimum().design().i0());
  EXPECT_EQ(fb.result().evaluations_size(), fa.result().evaluations_size());

  // EvaluateDesign of a study design comes straight from the study's row
  // (stored without the grid error estimate: then the estimate is the
  // backward/forward gap alone), and is never computed again.
  v1::EvaluateDesignRequest req;
  *req.mutable_design() = fa.optimum().design();
  req.add_cycles()->set_name("short");
  v1::DesignEvaluation e;
  ASSERT_TRUE(server_->stub()->EvaluateDesign(Deadline().get(), req, &e).ok());
  EXPECT_TRUE(e.cache_hit());
  EXPECT_EQ(e.l_per_100km(), fa.optimum().l_per_100km());
}

TEST_F(ServerTest, SubmitIsIdempotentByRequestId) {
  const v1::Study a = Submit(SmallSpec(), "same-id");
  const v1::Study b = Submit(SmallSpec(), "same-id");
  EXPECT_EQ(a.id(), b.id());
  WaitFinished(a.id());
}

TEST_F(ServerTest, SubmitRejectsBadSpecsNamingTheField) {
  v1::StudySpec spec = SmallSpec();
  spec.mutable_variables(6)->set_lower(0.2);  // motorp lower below 0.5
  v1::SubmitStudyRequest req;
  *req.mutable_spec() = spec;
  v1::Study study;
  grpc::Status s = server_->stub()->SubmitStudy(Deadline().get(), req, &study);
  EXPECT_THAT(s, StatusIs(grpc::StatusCode::INVALID_ARGUMENT));
  EXPECT_THAT(s.error_message(), HasSubstr("spec.variables.motorp.lower = 0.2 is below the model bound 0.5"));
  spec = SmallSpec();
  spec.mutable_variables(0)->set_name("turbo");
  *req.mutable_spec() = spec;
  s = server_->stub()->SubmitStudy(Deadline().get(), req, &study);
  EXPECT_THAT(s, StatusIs(grpc::StatusCode::INVALID_ARGUMENT));
  EXPECT_THAT(s.error_message(), HasSubstr("turbo"));
  spec = SmallSpec();
  spec.set_doh_max(std::numeric_limits<double>::quiet_NaN());
  *req.mutable_spec() = spec;
  s = server_->stub()->SubmitStudy(Deadline().get(), req, &study);
  EXPECT_THAT(s, StatusIs(grpc::StatusCode::INVALID_ARGUMENT));
  EXPECT_THAT(s.error_message(), HasSubstr("doh_max"));
}

TEST_F(ServerTest, NotFoundAndCancelIdempotence) {
  v1::GetStudyRequest get;
  get.set_id("st-0000000000000000");
  v1::Study study;
  EXPECT_THAT(server_->stub()->GetStudy(Deadline().get(), get, &study), StatusIs(grpc::StatusCode::NOT_FOUND));
  v1::CancelStudyRequest cancel;
  cancel.set_id("st-0000000000000000");
  EXPECT_THAT(server_->stub()->CancelStudy(Deadline().get(), cancel, &study), StatusIs(grpc::StatusCode::NOT_FOUND));
  const v1::Study a = Submit(SmallSpec());
  cancel.set_id(a.id());
  ASSERT_TRUE(server_->stub()->CancelStudy(Deadline().get(), cancel, &study).ok());
  const v1::Study f = WaitFinished(a.id());
  EXPECT_EQ(f.state(), v1::STUDY_STATE_CANCELLED);
  study.Clear();
  ASSERT_TRUE(server_->stub()->CancelStudy(Deadline().get(), cancel, &study).ok());  // idempotent
  EXPECT_EQ(study.state(), v1::STUDY_STATE_CANCELLED);
}

TEST_F(ServerTest, ListStudiesAndEvaluationsArePaged) {
  const v1::Study a = Submit(SmallSpec());
  WaitFinished(a.id());
  v1::ListStudiesRequest lreq;
  lreq.set_page_size(1);
  v1::ListStudiesResponse lresp;
  ASSERT_TRUE(server_->stub()->ListStudies(Deadline().get(), lreq, &lresp).ok());
  ASSERT_EQ(lresp.studies_size(), 1);
  EXPECT_EQ(lresp.studies(0).id(), a.id());
  lreq.set_page_size(5000);
  EXPECT_EQ(server_->stub()->ListStudies(Deadline().get(), lreq, &lresp).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);

  v1::ListEvaluationsRequest ereq;
  ereq.set_study_id(a.id());
  ereq.set_page_size(4);
  std::set<std::string> keys;
  int pages = 0;
  while (true) {
    v1::ListEvaluationsResponse eresp;
    ASSERT_TRUE(server_->stub()->ListEvaluations(Deadline().get(), ereq, &eresp).ok());
    for (const v1::DesignEvaluation& e : eresp.evaluations()) keys.insert(e.key());
    ++pages;
    if (eresp.next_page_token().empty()) break;
    ereq.set_page_token(eresp.next_page_token());
  }
  v1::Study f;
  v1::GetStudyRequest g;
  g.set_id(a.id());
  ASSERT_TRUE(server_->stub()->GetStudy(Deadline().get(), g, &f).ok());
  EXPECT_EQ(static_cast<int>(keys.size()), f.progress().done());
  EXPECT_GT(pages, 1);
  ereq.set_page_token("garbage!");
  v1::ListEvaluationsResponse eresp;
  EXPECT_EQ(server_->stub()->ListEvaluations(Deadline().get(), ereq, &eresp).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
}

TEST_F(ServerTest, WatchResumesWithoutGapsOrDuplicates) {
  const v1::Study a = Submit(SmallSpec());
  // First watcher: read 5 events, then drop the stream.
  std::vector<std::int64_t> seen;
  {
    grpc::ClientContext ctx;
    v1::WatchStudyRequest req;
    req.set_id(a.id());
    auto reader = server_->stub()->WatchStudy(&ctx, req);
    v1::StudyEvent e;
    while (seen.size() < 5 && reader->Read(&e)) seen.push_back(e.sequence());
    ctx.TryCancel();
    while (reader->Read(&e)) {
    }
    reader->Finish();
  }
  ASSERT_EQ(seen.size(), 5u);
  // Resume from the last sequence seen until the study finishes.
  grpc::ClientContext ctx;
  v1::WatchStudyRequest req;
  req.set_id(a.id());
  req.set_after_sequence(seen.back());
  auto reader = server_->stub()->WatchStudy(&ctx, req);
  v1::StudyEvent e;
  bool finished = false;
  while (reader->Read(&e)) {
    seen.push_back(e.sequence());
    if (e.type() == v1::StudyEvent::TYPE_FINISHED) finished = true;
  }
  EXPECT_TRUE(reader->Finish().ok());
  EXPECT_TRUE(finished);
  for (size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(seen[i], static_cast<std::int64_t>(i + 1)) << i;
}

// ---- No request may crash the server or be answered wrongly ----

// Finding: soc_step = 1e-6 (inside (0, 0.1]) threw std::bad_alloc and killed
// the server. Priced now: n = round(0.4/1e-6) + 1 = 400 001 nodes on "short"
// (101 samples, 9 gears): J and L alone are 2 * 101 * 9 * 400001 * 8 B =
// 5.82e9 B = 5549 MiB > 1024 MiB, so RESOURCE_EXHAUSTED naming both figures,
// and the server keeps serving.
TEST_F(ServerTest, SocStep1e6IsResourceExhaustedNotBadAlloc) {
  v1::EvaluateDesignRequest req;
  *req.mutable_design() = BaselineDesignProto();
  req.add_cycles()->set_name("short");
  req.mutable_dp()->set_soc_step(1e-6);
  v1::DesignEvaluation resp;
  const grpc::Status s = server_->stub()->EvaluateDesign(Deadline(60).get(), req, &resp);
  EXPECT_THAT(s, StatusIs(grpc::StatusCode::RESOURCE_EXHAUSTED));
  EXPECT_THAT(s.error_message(), HasSubstr("400001 SOC nodes"));
  EXPECT_THAT(s.error_message(), HasSubstr("the limit is --max-dp-memory-mb = 1024"));
  EXPECT_THAT(s.error_message(), HasSubstr("cycle 'short'"));
  // The same spec as a study is refused at submission, not queued.
  v1::SubmitStudyRequest submit;
  *submit.mutable_spec() = SmallSpec();
  submit.mutable_spec()->mutable_dp()->set_soc_step(1e-6);
  v1::Study study;
  EXPECT_THAT(server_->stub()->SubmitStudy(Deadline().get(), submit, &study),
              StatusIs(grpc::StatusCode::RESOURCE_EXHAUSTED));
  grpc::Status ok;
  Evaluate(BaselineDesignProto(), &ok);
  EXPECT_TRUE(ok.ok()) << "still serving: " << ok.error_message();
}

// Finding: soc_step = 5e-324 or 1e-300 was answered OPTIMAL at 19.98 L/100 km
// (the node count overflowed int, the grid collapsed to 2 nodes). Priced in
// floating point: 0.4/5e-324 = inf nodes, 0.4/1e-300 = 4e299 nodes: refused.
TEST_F(ServerTest, SocStep5e324NodeCountOverflowIsRefused) {
  for (const double step : {5e-324, 1e-300}) {
    v1::EvaluateDesignRequest req;
    *req.mutable_design() = BaselineDesignProto();
    req.add_cycles()->set_name("short");
    req.mutable_dp()->set_soc_step(step);
    v1::DesignEvaluation resp;
    const grpc::Status s = server_->stub()->EvaluateDesign(Deadline().get(), req, &resp);
    EXPECT_THAT(s, StatusIs(grpc::StatusCode::RESOURCE_EXHAUSTED)) << step;
    EXPECT_THAT(s.error_message(), HasSubstr(step == 5e-324 ? "inf SOC nodes" : "4e+299 SOC nodes")) << step;
    EXPECT_EQ(resp.status(), v1::EVALUATION_STATUS_UNSPECIFIED) << "no result at all";
  }
}

// Finding: two cycles weighted 1e308 each were answered OPTIMAL with 0.0
// L/100 km (1e308 + 1e308 = inf, every w/sum = 0). INVALID_ARGUMENT now.
TEST_F(ServerTest, Weights1e308SumOverflowIsInvalidArgument) {
  v1::EvaluateDesignRequest req;
  *req.mutable_design() = BaselineDesignProto();
  for (int i = 0; i < 2; ++i) {
    v1::CycleRef* c = req.add_cycles();
    c->set_name(i == 0 ? "short" : "builtin");
    c->set_weight(1e308);
  }
  v1::DesignEvaluation resp;
  const grpc::Status s = server_->stub()->EvaluateDesign(Deadline().get(), req, &resp);
  EXPECT_THAT(s, StatusIs(grpc::StatusCode::INVALID_ARGUMENT));
  EXPECT_THAT(s.error_message(), HasSubstr("cycles: the weights sum to inf"));
  v1::SubmitStudyRequest submit;
  *submit.mutable_spec() = SmallSpec();
  *submit.mutable_spec()->mutable_cycles() = req.cycles();
  v1::Study study;
  const grpc::Status t = server_->stub()->SubmitStudy(Deadline().get(), submit, &study);
  EXPECT_THAT(t, StatusIs(grpc::StatusCode::INVALID_ARGUMENT));
  EXPECT_THAT(t.error_message(), HasSubstr("spec.cycles: the weights sum to inf"));
}

// The seam: an exception escaping a handler (here thrown by the test seam
// $HEVSIZE_TEST_THROW_IN) is INTERNAL with a log line naming the method and
// the exception; the server keeps serving every other call.
TEST(ServerSeam, AnEscapedExceptionIsInternalWithALogLine) {
  const std::string dir = MakeTempDir();
  ServerProcess server(dir, {"--workers", "1"}, {"HEVSIZE_TEST_THROW_IN=EvaluateDesign"});
  ASSERT_TRUE(server.Start()) << server.log();
  v1::EvaluateDesignRequest req;
  *req.mutable_design() = BaselineDesignProto();
  v1::DesignEvaluation resp;
  for (int i = 0; i < 3; ++i) {
    const grpc::Status s = server.stub()->EvaluateDesign(Deadline().get(), req, &resp);
    EXPECT_THAT(s, StatusIs(grpc::StatusCode::INTERNAL));
    EXPECT_THAT(s.error_message(), HasSubstr("internal error in EvaluateDesign"));
  }
  v1::ServerInfo info;
  EXPECT_TRUE(server.stub()->GetServerInfo(Deadline().get(), v1::GetServerInfoRequest(), &info).ok());
  EXPECT_THAT(server.log(), HasSubstr("an exception escaped a handler; answered INTERNAL"));
  EXPECT_THAT(server.log(), HasSubstr("method=EvaluateDesign"));
  EXPECT_EQ(server.Stop(), 0) << "the process survived: " << server.log();
}

// --max-cycle-samples: "short" has 101 samples; with a limit of 100 an upload
// of it is refused before parsing and a request on the built-in cycle (which
// is longer) is refused too, naming the count and the limit.
TEST(ServerLimits, MaxCycleSamplesRefusesLongCycles) {
  const std::string dir = MakeTempDir();
  ServerProcess server(dir, {"--workers", "1", "--max-cycle-samples", "100", "--max-dp-memory-mb", "64"});
  ASSERT_TRUE(server.Start()) << server.log();
  v1::ServerInfo info;
  ASSERT_TRUE(server.stub()->GetServerInfo(Deadline().get(), v1::GetServerInfoRequest(), &info).ok());
  EXPECT_EQ(info.max_cycle_samples(), 100);
  EXPECT_EQ(info.max_dp_memory_mb(), 64);
  EXPECT_EQ(info.max_study_memory_mb(), 2048);
  EXPECT_EQ(info.max_study_evaluations(), 100000);
  v1::PutCycleRequest put;
  put.set_name("short");
  put.set_csv(ShortCycleCsv());
  v1::Cycle cycle;
  const grpc::Status s = server.stub()->PutCycle(Deadline().get(), put, &cycle);
  EXPECT_THAT(s, StatusIs(grpc::StatusCode::RESOURCE_EXHAUSTED));
  EXPECT_THAT(s.error_message(), HasSubstr("cycle 'short' has 101 samples; the limit is --max-cycle-samples = 100"));
  v1::EvaluateDesignRequest req;
  *req.mutable_design() = BaselineDesignProto();
  v1::DesignEvaluation resp;
  const grpc::Status e = server.stub()->EvaluateDesign(Deadline().get(), req, &resp);
  EXPECT_THAT(e, StatusIs(grpc::StatusCode::RESOURCE_EXHAUSTED));
  EXPECT_THAT(e.error_message(), HasSubstr("the limit is --max-cycle-samples = 100"));
}

// Finding: {"cycles":[{"name":"delivery"}],"doeSize":100000} was accepted
// and the server aborted in an 80 GB allocation (the Latin hypercube's
// n x n distance table), then again at every restart. Every spec is priced
// before anything is stored (server/evaluation/request_pricing.h AdmitStudy).
TEST(ServerLimits, EveryStudySpecIsPricedBeforeAnythingIsStored) {
  const std::string dir = MakeTempDir();
  ServerProcess server(dir, {"--workers", "1", "--max-study-memory-mb", "16", "--max-study-evaluations", "5000"});
  ASSERT_TRUE(server.Start()) << server.log();
  ASSERT_TRUE(PutShortCycle(server.stub()).ok());
  auto submit = [&](const v1::StudySpec& spec) {
    v1::SubmitStudyRequest req;
    *req.mutable_spec() = spec;
    v1::Study study;
    return server.stub()->SubmitStudy(Deadline().get(), req, &study);
  };
  v1::StudySpec spec = SmallSpec();
  spec.set_doe_size(100000);
  grpc::Status s = submit(spec);
  EXPECT_THAT(s, StatusIs(grpc::StatusCode::INVALID_ARGUMENT));
  EXPECT_THAT(s.error_message(), HasSubstr("spec.doe_size = 100000 must be 0 (5 x free variables) or in [2, 10000]"));
  // Valid for the engine, too large for this server: 8 x 10000^2 B = 763 MiB
  // for the distance table alone, above 16 MiB.
  spec.set_doe_size(10000);
  s = submit(spec);
  EXPECT_THAT(s, StatusIs(grpc::StatusCode::RESOURCE_EXHAUSTED));
  EXPECT_THAT(s.error_message(), HasSubstr("spec.doe_size = 10000 implies ~772 MiB for the Latin hypercube's "
                                           "10000 x 10000 distance table"));
  EXPECT_THAT(s.error_message(), HasSubstr("the limit is --max-study-memory-mb = 16 (doe_size <= "));
  // 2 free variables, central differences: 1 + 6 + 4 x (10000 x 5 + 200100)
  // planned, capped by max_evaluations = 100000.
  spec = SmallSpec();
  spec.set_max_iterations(10000);
  spec.set_max_evaluations(100000);
  s = submit(spec);
  EXPECT_THAT(s, StatusIs(grpc::StatusCode::RESOURCE_EXHAUSTED));
  EXPECT_THAT(s.error_message(), HasSubstr("spec.max_evaluations = 100000 (with spec.doe_size = 6, spec.starts = 4, "
                                           "spec.max_iterations = 10000) implies up to 100000 DP evaluations"));
  EXPECT_THAT(s.error_message(), HasSubstr("the limit is --max-study-evaluations = 5000"));
  v1::ListStudiesResponse list;
  ASSERT_TRUE(server.stub()->ListStudies(Deadline().get(), v1::ListStudiesRequest(), &list).ok());
  EXPECT_EQ(list.studies_size(), 0) << "nothing stored";
  EXPECT_TRUE(submit(SmallSpec()).ok()) << "a small study is admitted";
}

// A study that runs for ~20 s (DOE 2000 on "short", one worker; the caller
// uploaded "short"): its watches stay open while a test runs.
v1::Study SubmitLongStudy(v1::SizingService::Stub* stub) {
  v1::SubmitStudyRequest req;
  *req.mutable_spec() = SmallSpec();
  req.mutable_spec()->set_doe_size(2000);
  v1::Study study;
  EXPECT_THAT(stub->SubmitStudy(Deadline().get(), req, &study), IsOk());
  return study;
}

// A WatchStudy stream on `id` that has read its first event (open), or that
// the server ended at once (`status` set).
struct OpenWatch {
  std::unique_ptr<grpc::ClientContext> ctx = Deadline(60);
  std::unique_ptr<grpc::ClientReader<v1::StudyEvent>> reader;
  bool open = false;
  grpc::Status status;
  OpenWatch(v1::SizingService::Stub* stub, const std::string& id) {
    v1::WatchStudyRequest req;
    req.set_id(id);
    reader = stub->WatchStudy(ctx.get(), req);
    v1::StudyEvent e;
    open = reader->Read(&e);
    if (!open) status = reader->Finish();
  }
  ~OpenWatch() {
    if (open) {
      ctx->TryCancel();
      (void)reader->Finish();
    }
  }
};

// --max-watch-streams / --max-watch-streams-per-caller: the stream beyond a
// limit is RESOURCE_EXHAUSTED naming it; closing a stream frees its slot.
// All streams here come from 127.0.0.1: one caller.
TEST(ServerLimits, WatchStreamLimitsRefuseTheStreamBeyondThem) {
  for (const bool per_caller : {false, true}) {
    SCOPED_TRACE(per_caller ? "per caller" : "in total");
    const std::string dir = MakeTempDir();
    ServerProcess server(dir, {"--workers", "1", "--max-watch-streams", per_caller ? "10" : "2",
                               "--max-watch-streams-per-caller", per_caller ? "2" : "10"});
    ASSERT_TRUE(server.Start()) << server.log();
    v1::ServerInfo info;
    ASSERT_THAT(server.stub()->GetServerInfo(Deadline().get(), v1::GetServerInfoRequest(), &info), IsOk());
    EXPECT_EQ(info.max_watch_streams(), per_caller ? 10 : 2);
    EXPECT_EQ(info.max_watch_streams_per_caller(), per_caller ? 2 : 10);
    ASSERT_THAT(PutShortCycle(server.stub()), IsOk());
    const v1::Study study = SubmitLongStudy(server.stub());
    auto a = std::make_unique<OpenWatch>(server.stub(), study.id());
    OpenWatch b(server.stub(), study.id());
    ASSERT_TRUE(a->open) << a->status.error_message();
    ASSERT_TRUE(b.open) << b.status.error_message();
    OpenWatch c(server.stub(), study.id());
    ASSERT_FALSE(c.open);
    EXPECT_THAT(c.status, StatusIs(grpc::StatusCode::RESOURCE_EXHAUSTED));
    EXPECT_THAT(c.status.error_message(),
                HasSubstr(per_caller ? "the limit --max-watch-streams-per-caller = 2" : "the limit --max-watch-streams = 2"));
    // Closing one frees its slot (once the server has torn the call down).
    a.reset();
    bool reopened = false;
    for (int i = 0; i < 50 && !reopened; ++i) {
      OpenWatch d(server.stub(), study.id());
      reopened = d.open;
      if (!reopened) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    EXPECT_TRUE(reopened);
  }
}

// The release of the last open watch slot returns freed memory to the
// system (ReleaseFreedMemory, server/common/memory.h), once per return to
// zero open streams: two streams closed one after the other are one return
// to zero, a third opened and closed later a second one; so the debug log
// holds the line exactly twice (a trim at every close would log it three
// times, none at all zero times).
TEST(ServerWatch, TheLastWatchToCloseReturnsFreedMemory) {
  const std::string dir = MakeTempDir();
  ServerProcess server(dir, {"--workers", "1", "--log-level", "debug"});
  ASSERT_TRUE(server.Start()) << server.log();
  ASSERT_THAT(PutShortCycle(server.stub()), IsOk());
  // A study of ~200 DP runs (~2 s): it outlasts the opening of the
  // streams, and the server's stop waits for its batch. Should it finish
  // while a stream is open, that stream ends by itself: a close all the same.
  v1::SubmitStudyRequest submit;
  *submit.mutable_spec() = SmallSpec();
  submit.mutable_spec()->set_doe_size(200);
  v1::Study study;
  ASSERT_THAT(server.stub()->SubmitStudy(Deadline().get(), submit, &study), IsOk());
  const auto trims = [&server] {
    const std::string log = server.log();
    const std::string line = "reason=\"last watch stream closed\"";
    int n = 0;
    for (std::size_t at = log.find(line); at != std::string::npos; at = log.find(line, at + 1)) ++n;
    return n;
  };
  EXPECT_EQ(trims(), 0);
  {
    auto a = std::make_unique<OpenWatch>(server.stub(), study.id());
    auto b = std::make_unique<OpenWatch>(server.stub(), study.id());
    ASSERT_TRUE(a->open) << a->status.error_message();
    ASSERT_TRUE(b->open) << b->status.error_message();
    a.reset();
    b.reset();
  }
  EXPECT_TRUE(WaitUntil([&] { return trims() >= 1; }, 30)) << server.log();
  {
    OpenWatch c(server.stub(), study.id());
    ASSERT_TRUE(c.open) << c.status.error_message();
  }
  EXPECT_TRUE(WaitUntil([&] { return trims() >= 2; }, 30)) << server.log();
  server.Stop();  // every release done, every queued trim run
  EXPECT_EQ(trims(), 2) << server.log();
}

// A watch open when the server shuts down (SIGTERM) ends UNAVAILABLE, at
// once (the stream is woken by the shutdown, not by its 5 s poll).
TEST(ServerWatch, AnOpenWatchEndsUnavailableAtShutdown) {
  const std::string dir = MakeTempDir();
  ServerProcess server(dir, {"--workers", "1"});
  ASSERT_TRUE(server.Start()) << server.log();
  ASSERT_THAT(PutShortCycle(server.stub()), IsOk());
  const v1::Study study = SubmitLongStudy(server.stub());
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
  v1::WatchStudyRequest req;
  req.set_id(study.id());
  auto reader = server.stub()->WatchStudy(&ctx, req);
  v1::StudyEvent e;
  ASSERT_TRUE(reader->Read(&e));
  std::thread stopper([&] { server.Stop(); });
  const auto t0 = std::chrono::steady_clock::now();
  while (reader->Read(&e)) {
  }
  const grpc::Status end = reader->Finish();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  stopper.join();
  EXPECT_THAT(end, StatusIs(grpc::StatusCode::UNAVAILABLE));
  EXPECT_THAT(end.error_message(), HasSubstr("shutting down"));
  EXPECT_LT(s, 4.0);
}

// --max-queued-studies-per-owner: without tokens every study's owner is "",
// so the limit bounds all queued studies; a running one does not count, and
// cancelling a queued one frees its place.
TEST(ServerLimits, QueuedStudiesPerOwnerAreBounded) {
  const std::string dir = MakeTempDir();
  ServerProcess server(dir, {"--workers", "1", "--concurrent-studies", "1", "--queue-size", "10",
                             "--max-queued-studies-per-owner", "2"});
  ASSERT_TRUE(server.Start()) << server.log();
  v1::ServerInfo info;
  ASSERT_THAT(server.stub()->GetServerInfo(Deadline().get(), v1::GetServerInfoRequest(), &info), IsOk());
  EXPECT_EQ(info.max_queued_studies_per_owner(), 2);
  ASSERT_THAT(PutShortCycle(server.stub()), IsOk());
  const v1::Study running = SubmitLongStudy(server.stub());
  for (int i = 0; i < 100; ++i) {  // wait until a runner took it
    v1::GetStudyRequest get;
    get.set_id(running.id());
    v1::Study s;
    ASSERT_THAT(server.stub()->GetStudy(Deadline().get(), get, &s), IsOk());
    if (s.state() == v1::STUDY_STATE_RUNNING) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  const v1::Study q1 = SubmitLongStudy(server.stub());
  const v1::Study q2 = SubmitLongStudy(server.stub());
  v1::SubmitStudyRequest req;
  *req.mutable_spec() = SmallSpec();
  v1::Study third;
  const grpc::Status refused = server.stub()->SubmitStudy(Deadline().get(), req, &third);
  EXPECT_THAT(refused, StatusIs(grpc::StatusCode::RESOURCE_EXHAUSTED));
  EXPECT_THAT(refused.error_message(),
              HasSubstr("this owner has 2 studies queued, the limit --max-queued-studies-per-owner = 2"));
  v1::CancelStudyRequest cancel;
  cancel.set_id(q1.id());
  v1::Study cancelled;
  ASSERT_THAT(server.stub()->CancelStudy(Deadline().get(), cancel, &cancelled), IsOk());
  EXPECT_THAT(server.stub()->SubmitStudy(Deadline().get(), req, &third), IsOk());
}

// --max-message-bytes: gRPC's receive limit (RESOURCE_EXHAUSTED), reported
// in ServerInfo.
TEST(ServerLimits, MaxMessageBytesRefusesALargerRequest) {
  const std::string dir = MakeTempDir();
  ServerProcess server(dir, {"--workers", "1", "--max-message-bytes", "4096"});
  ASSERT_TRUE(server.Start()) << server.log();
  v1::ServerInfo info;
  ASSERT_THAT(server.stub()->GetServerInfo(Deadline().get(), v1::GetServerInfoRequest(), &info), IsOk());
  EXPECT_EQ(info.max_message_bytes(), 4096);
  v1::PutCycleRequest put;
  put.set_name("big");
  put.set_csv(std::string(8192, '#'));
  v1::Cycle cycle;
  const grpc::Status s = server.stub()->PutCycle(Deadline().get(), put, &cycle);
  EXPECT_THAT(s, StatusIs(grpc::StatusCode::RESOURCE_EXHAUSTED));
  EXPECT_THAT(s.error_message(), HasSubstr("4096"));
  // A request under the limit is served.
  put.set_name("short");
  put.set_csv(ShortCycleCsv());
  EXPECT_THAT(server.stub()->PutCycle(Deadline().get(), put, &cycle), IsOk());
}

// Finding: a 10 kB id came back in NOT_FOUND (beyond default clients'
// metadata limits). Ids over 128 bytes are refused without echo; a shorter
// hostile id is echoed cut to 64 bytes and escaped.
TEST_F(ServerTest, TenKilobyteIdIsNotEchoed) {
  v1::GetStudyRequest req;
  req.set_id(std::string(10240, 'x'));
  v1::Study study;
  grpc::Status s = server_->stub()->GetStudy(Deadline().get(), req, &study);
  EXPECT_THAT(s, StatusIs(grpc::StatusCode::INVALID_ARGUMENT));
  EXPECT_EQ(s.error_message(), "id has 10240 bytes; at most 128");
  req.set_id(std::string("a\nb\x1b[2J", 7) + std::string(100, 'y'));
  s = server_->stub()->GetStudy(Deadline().get(), req, &study);
  EXPECT_THAT(s, StatusIs(grpc::StatusCode::NOT_FOUND));
  EXPECT_THAT(s.error_message(), HasSubstr("study 'a\\nb\\x1b[2Jyyy"));
  EXPECT_THAT(s.error_message(), HasSubstr("...(+43 bytes)"));  // 107 bytes, 64 shown
  EXPECT_LT(s.error_message().size(), 120u);
  v1::ListEvaluationsRequest list;
  list.set_study_id(std::string(10240, 'x'));
  v1::ListEvaluationsResponse page;
  EXPECT_THAT(server_->stub()->ListEvaluations(Deadline().get(), list, &page),
              StatusIs(grpc::StatusCode::INVALID_ARGUMENT));
}

// Finding: study names accepted NUL and newlines (and `hevsize list` printed
// them raw). Names must be printable text now.
TEST_F(ServerTest, StudyNameWithNulOrNewlineIsRefused) {
  for (const std::string& name : {std::string("a\0b", 3), std::string("line1\nline2"), std::string("\x1b[31mred")}) {
    v1::SubmitStudyRequest submit;
    *submit.mutable_spec() = SmallSpec();
    submit.mutable_spec()->set_name(name);
    v1::Study study;
    const grpc::Status s = server_->stub()->SubmitStudy(Deadline().get(), submit, &study);
    EXPECT_THAT(s, StatusIs(grpc::StatusCode::INVALID_ARGUMENT)) << name;
    EXPECT_THAT(s.error_message(), HasSubstr("spec.name")) << name;
    EXPECT_TRUE(s.error_message().find('\n') == std::string::npos && s.error_message().find('\0') == std::string::npos);
  }
  v1::SubmitStudyRequest ok;
  *ok.mutable_spec() = SmallSpec();
  ok.mutable_spec()->set_name("Größe 1 — ok");
  v1::Study study;
  EXPECT_TRUE(server_->stub()->SubmitStudy(Deadline().get(), ok, &study).ok()) << "UTF-8 text is fine";
}

// A slow but priced-in request: the built-in cycle (1827 samples) at
// soc_step 0.0005 (801 nodes) and 101 torque controls: 1826 * 9 * 801 * 102
// = 1.34e9 state-control evaluations (~15 s on one core), 250 MB.
v1::EvaluateDesignRequest SlowRequest() {
  v1::EvaluateDesignRequest req;
  *req.mutable_design() = BaselineDesignProto();
  // Several seconds of DP even with the AVX2 kernel (the cubic cost-to-go made
  // the DP ~3x faster): 801 SOC nodes x 401 controls on the built-in cycle.
  req.mutable_dp()->set_soc_step(0.0005);
  req.mutable_dp()->set_torque_controls(401);
  return req;
}

// Polls the server's log for `text` (<= 30 s).
bool WaitForLog(const ServerProcess& server, const std::string& text) {
  for (int i = 0; i < 600; ++i) {
    if (server.log().find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

// Finding: a request ran past its deadline and kept computing. Its deadline
// now cancels its DP (polled once per stage): DEADLINE_EXCEEDED, the
// worker logs the cancelled evaluation, nothing is stored, and the single
// worker is free for the next request.
TEST(ServerDeadline, ADeadlineCancelsItsDp) {
  const std::string dir = MakeTempDir();
  ServerProcess server(dir, {"--workers", "1"});
  ASSERT_TRUE(server.Start()) << server.log();
  const v1::EvaluateDesignRequest req = SlowRequest();
  v1::DesignEvaluation resp;
  EXPECT_THAT(server.stub()->EvaluateDesign(Deadline(1).get(), req, &resp),
              StatusIs(grpc::StatusCode::DEADLINE_EXCEEDED));
  EXPECT_TRUE(WaitForLog(server, "evaluation cancelled: no caller waits for it (not stored)")) << server.log();
  v1::LookupDesignsRequest lookup;
  *lookup.add_designs() = req.design();
  *lookup.mutable_dp() = req.dp();
  v1::LookupDesignsResponse found;
  ASSERT_TRUE(server.stub()->LookupDesigns(Deadline().get(), lookup, &found).ok());
  EXPECT_FALSE(found.found(0)) << "a cancelled evaluation is not stored";
  v1::EvaluateDesignRequest quick;
  *quick.mutable_design() = BaselineDesignProto();
  EXPECT_TRUE(server.stub()->EvaluateDesign(Deadline(60).get(), quick, &resp).ok());
  EXPECT_EQ(resp.status(), v1::EVALUATION_STATUS_OPTIMAL);
}

// Finding: include_trajectory re-solved the DP on the gRPC thread even on a
// cache hit, outside --workers. It is solved on the worker pool now: with
// --workers 1 busy, a trajectory of a cached design waits for the worker
// (here past its 1.5 s deadline); a client's cancellation cancels the busy
// DP, after which the trajectory comes at once.
TEST(ServerDeadline, TrajectoriesRunOnTheWorkerPoolAndCancellationFreesIt) {
  const std::string dir = MakeTempDir();
  ServerProcess server(dir, {"--workers", "1"});
  ASSERT_TRUE(server.Start()) << server.log();
  v1::PutCycleRequest put;
  put.set_name("short");
  put.set_csv(ShortCycleCsv());
  v1::Cycle cycle;
  ASSERT_TRUE(server.stub()->PutCycle(Deadline().get(), put, &cycle).ok());
  v1::EvaluateDesignRequest traj;
  *traj.mutable_design() = BaselineDesignProto();
  traj.add_cycles()->set_name("short");
  v1::DesignEvaluation resp;
  ASSERT_TRUE(server.stub()->EvaluateDesign(Deadline(60).get(), traj, &resp).ok());  // cached now
  traj.set_include_trajectory(true);

  grpc::ClientContext slow_ctx;
  slow_ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(120));
  grpc::Status slow_status;
  std::thread slow([&] {
    v1::DesignEvaluation r;
    slow_status = server.stub()->EvaluateDesign(&slow_ctx, SlowRequest(), &r);
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the slow DP holds the one worker
  EXPECT_THAT(server.stub()->EvaluateDesign(Deadline(1.5).get(), traj, &resp),
              StatusIs(grpc::StatusCode::DEADLINE_EXCEEDED))
      << "the trajectory waited for the worker pool";
  slow_ctx.TryCancel();
  slow.join();
  EXPECT_THAT(slow_status, StatusIs(grpc::StatusCode::CANCELLED));
  EXPECT_TRUE(WaitForLog(server, "evaluation cancelled: no caller waits for it (not stored)")) << server.log();
  resp.Clear();
  ASSERT_TRUE(server.stub()->EvaluateDesign(Deadline(60).get(), traj, &resp).ok());
  EXPECT_TRUE(resp.cache_hit());
  EXPECT_EQ(resp.trajectory_size(), 100);
}

TEST_F(ServerTest, SigtermShutsDownCleanly) {
  EXPECT_EQ(server_->Stop(), 0) << server_->log();
  EXPECT_THAT(server_->log(), HasSubstr("msg=\"stopped\""));
  server_.reset();
}

}  // namespace
}  // namespace hevsize::testing
