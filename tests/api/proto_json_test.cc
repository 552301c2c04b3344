// Copyright 2026 The hevsize Authors.
//
// The one text schema (api/proto_json.h): proto3 JSON in both spellings,
// unknown fields as named errors, and a spec printed by one tool accepted by
// the other.
#include "api/proto_json.h"

#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "api/convert.h"
#include "engine/design/study_spec.h"
#include "tests/test_support.h"

namespace hevsize::api {
namespace {

using ::hevsize::testing::StatusIs;

using ::testing::HasSubstr;

TEST(StudySpecFromJsonTextTest, GrpcurlStyleCamelCaseIsAccepted) {
  const auto p = StudySpecFromJsonText(R"({"name": "x", "cycles": [{"name": "builtin"}], "doeSize": 8,
                                          "optimizer": "OPTIMIZER_COBYLA", "fdStep": 0.04,
                                          "dp": {"socStep": 0.005, "boundary": "DP_BOUNDARY_NAIVE"},
                                          "lhs": {"phiP": 10}})",
                                       "spec.json");
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  EXPECT_EQ(p->doe_size(), 8);
  EXPECT_EQ(p->optimizer(), hevsize::v1::OPTIMIZER_COBYLA);
  EXPECT_EQ(p->fd_step(), 0.04);
  EXPECT_EQ(p->dp().soc_step(), 0.005);
  EXPECT_EQ(p->dp().boundary(), hevsize::v1::DP_BOUNDARY_NAIVE);
  EXPECT_EQ(p->lhs().phi_p(), 10);
  const auto spec = StudySpecFromProto(*p);
  ASSERT_TRUE(spec.ok()) << spec.status().ToString();
  EXPECT_EQ(spec->doe_size, 8);
  EXPECT_EQ(spec->optimizer, engine::StudyOptimizer::kCobyla);
  EXPECT_EQ(spec->lhs.phi_p, 10);
}

TEST(StudySpecFromJsonTextTest, ProtoFieldNamesAreAcceptedToo) {
  const auto p = StudySpecFromJsonText(R"({"doe_size": 12, "max_iterations": 4, "dp": {"torque_controls": 21}})",
                                       "spec.json");
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  EXPECT_EQ(p->doe_size(), 12);
  EXPECT_EQ(p->max_iterations(), 4);
  EXPECT_EQ(p->dp().torque_controls(), 21);
}

TEST(StudySpecFromJsonTextTest, UnknownFieldsAreANamedErrorNotIgnored) {
  // The old engine form ({"doe": {"size": 40}}) is not the schema any more.
  const auto p = StudySpecFromJsonText(R"({"doe": {"size": 40}})", "old.json");
  ASSERT_FALSE(p.ok());
  EXPECT_THAT(p.status(), StatusIs(StatusCode::kInvalidArgument));
  EXPECT_THAT(p.status().message(), HasSubstr("old.json"));
  EXPECT_THAT(p.status().message(), HasSubstr("doe"));
  const auto q = StudySpecFromJsonText(R"({"cycles": [{"cycle": "builtin"}]})", "old.json");
  ASSERT_FALSE(q.ok());
  EXPECT_THAT(q.status().message(), HasSubstr("cycle"));
}

TEST(StudySpecFromJsonTextTest, SyntaxAndTypeErrorsAreNamed) {
  for (const char* text : {"{", "[]", R"({"doeSize": "many"})", R"({"optimizer": "OPTIMIZER_NEWTON"})", ""}) {
    SCOPED_TRACE(text);
    const auto p = StudySpecFromJsonText(text, "bad.json");
    ASSERT_FALSE(p.ok());
    EXPECT_THAT(p.status(), StatusIs(StatusCode::kInvalidArgument));
    EXPECT_THAT(p.status().message(), HasSubstr("bad.json: not a valid hevsize.v1.StudySpec in proto3 JSON"));
  }
}

TEST(MessageToJsonTextTest, PrintedSpecParsesBackToTheSameEngineSpec) {
  engine::StudySpec spec;
  spec.name = "round trip";
  spec.cycles = {{"cwtvc", 2}, {"builtin", 1}};
  spec.variables[7].free = false;
  spec.variables[7].value = 3.3;
  spec.fd_step = 0.07;
  spec.central_differences = false;
  spec.seed = 9007199254740992u;  // 2^53: a uint64 is a JSON string in proto3 JSON, exact
  spec.dp.shift_penalty_g = 0;
  const std::string text = MessageToJsonText(StudySpecToProto(spec));
  EXPECT_THAT(text, HasSubstr("\"fdStep\": 0.07"));
  EXPECT_THAT(text, HasSubstr("\"seed\": \"9007199254740992\""));
  EXPECT_EQ(text.back(), '\n');
  const auto p = StudySpecFromJsonText(text, "printed");
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  const auto back = StudySpecFromProto(*p);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_TRUE(*back == spec);
}

TEST(MessageFromJsonTextTest, ClearsTheOutputOnError) {
  hevsize::v1::StudySpec spec;
  spec.set_name("kept?");
  EXPECT_FALSE(MessageFromJsonText("{\"nope\": 1}", "x", &spec).ok());
  EXPECT_EQ(spec.name(), "");
}

}  // namespace
}  // namespace hevsize::api
