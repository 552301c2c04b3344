// Copyright 2026 The hevsize Authors.
//
// Unit tests of client/commands_study.cc: the study commands' local inputs
// (client/commands.h): the --state value, request ids, the spec file of
// submit (no network).
#include "client/commands.h"

#include "api/convert.h"
#include "api/proto_json.h"
#include "engine/common/json.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "tests/test_support.h"

namespace hevsize::client {
namespace {

using ::hevsize::testing::StatusIs;

namespace v1 = hevsize::v1;
using ::testing::HasSubstr;
using ::testing::StartsWith;

TEST(ParseStudyState, AllStates) {
  EXPECT_EQ(*ParseStudyState("queued"), v1::STUDY_STATE_QUEUED);
  EXPECT_EQ(*ParseStudyState("RUNNING"), v1::STUDY_STATE_RUNNING);
  EXPECT_EQ(*ParseStudyState("succeeded"), v1::STUDY_STATE_SUCCEEDED);
  EXPECT_EQ(*ParseStudyState("failed"), v1::STUDY_STATE_FAILED);
  EXPECT_EQ(*ParseStudyState("cancelled"), v1::STUDY_STATE_CANCELLED);
  EXPECT_FALSE(ParseStudyState("done").ok());
}

TEST(GenerateRequestId, UuidV4ShapeAndDistinct) {
  std::set<std::string> seen;
  for (int i = 0; i < 100; ++i) {
    const std::string id = GenerateRequestId();
    ASSERT_EQ(id.size(), 36u) << id;
    for (size_t k : {8u, 13u, 18u, 23u}) EXPECT_EQ(id[k], '-') << id;
    EXPECT_EQ(id[14], '4') << id;
    EXPECT_NE(std::string("89ab").find(id[19]), std::string::npos) << id;
    seen.insert(id);
  }
  EXPECT_EQ(seen.size(), 100u);
}

TEST(CheckSpecForService, RejectsCyclePathsWithTheUploadHint) {
  v1::StudySpec spec;
  EXPECT_TRUE(CheckSpecForService(spec, "spec.json").ok());
  spec.add_cycles()->set_name("builtin");
  spec.add_cycles()->set_name("../shared/cycles/cwtvc.csv");
  const Status s = CheckSpecForService(spec, "spec.json");
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), StartsWith("spec.json: cycles[1].name = '../shared/cycles/cwtvc.csv'"));
  EXPECT_THAT(s.message(), HasSubstr("upload-cycle"));
  EXPECT_THAT(s.message(), HasSubstr("\"cwtvc\""));
  spec.mutable_cycles(1)->set_name("cwtvc");
  EXPECT_TRUE(CheckSpecForService(spec, "spec.json").ok());
}

TEST(ReadSpecForService, GrpcurlStyleProto3Json) {
  auto spec = ReadSpecForService(R"({"cycles":[{"name":"builtin"}],"doeSize":8})", "spec.json");
  ASSERT_TRUE(spec.ok()) << spec.status().ToString();
  ASSERT_EQ(spec->cycles_size(), 1);
  EXPECT_EQ(spec->cycles(0).name(), "builtin");
  EXPECT_EQ(spec->doe_size(), 8);
  // The proto field names are accepted too.
  auto snake = ReadSpecForService(R"({"name":"s","doe_size":10,"max_iterations":5})", "spec.json");
  ASSERT_TRUE(snake.ok()) << snake.status().ToString();
  EXPECT_EQ(snake->doe_size(), 10);
  EXPECT_EQ(snake->max_iterations(), 5);
}

TEST(ReadSubmitDocument, ABareSpecHasNoRequestId) {
  auto doc = ReadSubmitDocument(R"({"doeSize": 8})", "spec.json");
  ASSERT_TRUE(doc.ok()) << doc.status().ToString();
  EXPECT_EQ(doc->spec.doe_size(), 8);
  EXPECT_EQ(doc->request_id, "");
}

TEST(ReadSubmitDocument, AStudyAsStatusJsonPrintsItIsAcceptedUnedited) {
  // What `hevsize status ID --json` prints: the whole Study, result included.
  v1::Study study;
  study.set_id("st-0123456789abcdef");
  study.set_request_id("req-7");
  study.set_state(v1::STUDY_STATE_SUCCEEDED);
  study.set_termination(v1::STUDY_TERMINATION_CONVERGED);
  study.mutable_spec()->set_name("printed");
  study.mutable_spec()->set_doe_size(12);
  study.mutable_spec()->add_cycles()->set_name("cwtvc");
  study.mutable_result()->set_wall_s(3.5);
  study.mutable_progress()->set_done(40);
  const std::string text = api::MessageToJsonText(study);
  auto doc = ReadSubmitDocument(text, "status.json");
  ASSERT_TRUE(doc.ok()) << doc.status().ToString();
  EXPECT_EQ(doc->request_id, "req-7") << "the request id makes the resubmit return the same study";
  EXPECT_EQ(doc->spec.name(), "printed");
  EXPECT_EQ(doc->spec.doe_size(), 12);
  // A SubmitStudyRequest document works the same way.
  auto request = ReadSubmitDocument(R"({"requestId": "r1", "spec": {"doeSize": 6}})", "req.json");
  ASSERT_TRUE(request.ok()) << request.status().ToString();
  EXPECT_EQ(request->request_id, "r1");
  EXPECT_EQ(request->spec.doe_size(), 6);
}

TEST(ReadSubmitDocument, UnknownFieldsOfTheWrapperAndOfItsSpecAreNamed) {
  auto outer = ReadSubmitDocument(R"({"spec": {}, "colour": "red"})", "s.json");
  ASSERT_FALSE(outer.ok());
  EXPECT_THAT(outer.status().message(), HasSubstr("colour"));
  auto inner = ReadSubmitDocument(R"({"spec": {"doe": {"size": 8}}})", "s.json");
  ASSERT_FALSE(inner.ok());
  EXPECT_THAT(inner.status().message(), HasSubstr("doe"));
  auto bad_cycle = ReadSubmitDocument(R"({"spec": {"cycles": [{"name": "/tmp/x.csv"}]}})", "s.json");
  ASSERT_FALSE(bad_cycle.ok());
  EXPECT_THAT(bad_cycle.status().message(), HasSubstr("s.json: spec"));
}

TEST(ReadSpecForService, ErrorsNameTheFieldAndTheFile) {
  // An unknown field (the old engine-JSON "doe" object) is a named error, never ignored.
  auto unknown = ReadSpecForService(R"({"doe":{"size":8}})", "spec.json");
  ASSERT_FALSE(unknown.ok());
  EXPECT_THAT(unknown.status(), StatusIs(StatusCode::kInvalidArgument));
  EXPECT_THAT(unknown.status().message(), HasSubstr("spec.json"));
  EXPECT_THAT(unknown.status().message(), HasSubstr("doe"));
  // Bad JSON, a bad value, a cycle path.
  EXPECT_FALSE(ReadSpecForService("{", "spec.json").ok());
  auto bad = ReadSpecForService(R"({"doeSize":1})", "spec.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.status().message(), StartsWith("spec.json: "));
  auto path = ReadSpecForService(R"({"cycles":[{"name":"/tmp/x.csv"}]})", "spec.json");
  ASSERT_FALSE(path.ok());
  EXPECT_THAT(path.status().message(), HasSubstr("upload-cycle"));
}

// The "spec" object that `hevsize status ID --json` prints is accepted by
// `hevsize submit` and gives the same spec back.
TEST(ReadSpecForService, RoundTripOfTheStatusJsonSpec) {
  engine::StudySpec e;
  e.name = "round-trip";
  e.doe_size = 12;
  e.seed = 9007199254740992ull;  // 2^53: a 64-bit integer, a string in proto3 JSON
  e.xtol = 1e-4;
  e.cycles = {{"builtin", 1}, {"cwtvc", 2.5}};
  v1::Study study;
  study.set_id("st-1");
  study.set_state(v1::STUDY_STATE_SUCCEEDED);
  *study.mutable_spec() = api::StudySpecToProto(e);
  const std::string status_json = api::MessageToJsonText(study);
  StatusOr<Json> j = ParseJson(status_json, "status --json");
  ASSERT_TRUE(j.ok()) << j.status().ToString();
  ASSERT_TRUE(j->Contains("spec"));
  const std::string spec_text = (*j)["spec"].Pretty();
  auto back = ReadSpecForService(spec_text, "spec.json");
  ASSERT_TRUE(back.ok()) << back.status().ToString() << "\n" << spec_text;
  EXPECT_EQ(back->SerializeAsString(), study.spec().SerializeAsString()) << spec_text;
  EXPECT_EQ(back->seed(), 9007199254740992ull);
  EXPECT_THAT(spec_text, HasSubstr("\"9007199254740992\""));
}

}  // namespace
}  // namespace hevsize::client
