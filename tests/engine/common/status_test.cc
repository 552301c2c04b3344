// Copyright 2026 The hevsize Authors.
//
// Status and StatusOr (engine/common/status.h), and the StatusIs/IsOk
// matchers of tests/test_support.h over them.
#include "engine/common/status.h"

#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/test_support.h"

namespace hevsize {
namespace {

using ::hevsize::testing::IsOk;
using ::hevsize::testing::StatusIs;
using ::testing::AnyOf;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

// A status type shaped like grpc::Status (error_code(), error_message()),
// standing in for it: the engine tests do not link gRPC.
enum class OtherCode { OK = 0, NOT_FOUND = 5, RESOURCE_EXHAUSTED = 8 };
struct OtherStatus {
  OtherCode code;
  std::string message;
  OtherCode error_code() const { return code; }
  std::string error_message() const { return message; }
};

std::string Explain(const ::testing::Matcher<const Status&>& m, const Status& s) {
  ::testing::StringMatchResultListener listener;
  m.MatchAndExplain(s, &listener);
  return listener.str();
}

TEST(StatusTest, OkDropsTheMessageAndPrintsOk) {
  const Status s(StatusCode::kOk, "ignored");
  EXPECT_TRUE(s.ok());
  EXPECT_EQ(s.message(), "");
  EXPECT_EQ(s.ToString(), "OK");
  EXPECT_EQ(InvalidArgumentError("x = 3 is outside [0, 1]").ToString(), "INVALID_ARGUMENT: x = 3 is outside [0, 1]");
  EXPECT_STREQ(StatusCodeName(StatusCode::kResourceExhausted), "RESOURCE_EXHAUSTED");
}

TEST(StatusMatchersTest, StatusIsOnStatus) {
  const Status s = InvalidArgumentError("design.bat_ah = 4 is outside [0.5, 3]");
  EXPECT_THAT(s, StatusIs(StatusCode::kInvalidArgument));
  EXPECT_THAT(s, StatusIs(StatusCode::kInvalidArgument, HasSubstr("bat_ah")));
  EXPECT_THAT(s, StatusIs(StatusCode::kInvalidArgument, "design.bat_ah = 4 is outside [0.5, 3]"));
  EXPECT_THAT(s, Not(StatusIs(StatusCode::kNotFound)));
  EXPECT_THAT(s, Not(StatusIs(StatusCode::kInvalidArgument, HasSubstr("mot_tor"))));
  EXPECT_THAT(s, StatusIs(AnyOf(StatusCode::kInvalidArgument, StatusCode::kOutOfRange), StartsWith("design.")));
  EXPECT_THAT(s, Not(IsOk()));
  EXPECT_THAT(OkStatus(), IsOk());
  EXPECT_THAT(OkStatus(), StatusIs(StatusCode::kOk, ""));
}

TEST(StatusMatchersTest, StatusIsOnStatusOr) {
  const StatusOr<int> bad = NotFoundError("study 'x' does not exist");
  const StatusOr<int> good = 7;
  EXPECT_THAT(bad, StatusIs(StatusCode::kNotFound, HasSubstr("'x'")));
  EXPECT_THAT(bad, Not(IsOk()));
  EXPECT_THAT(good, IsOk());
  EXPECT_THAT(good, StatusIs(StatusCode::kOk));
  EXPECT_THAT(good, Not(StatusIs(StatusCode::kNotFound)));
  StatusOr<std::string> mutable_value = std::string("v");
  EXPECT_THAT(mutable_value, IsOk());
}

TEST(StatusMatchersTest, StatusIsOnAGrpcShapedStatus) {
  const OtherStatus s{OtherCode::RESOURCE_EXHAUSTED, "the study queue is full"};
  EXPECT_THAT(s, StatusIs(OtherCode::RESOURCE_EXHAUSTED, HasSubstr("queue")));
  EXPECT_THAT(s, StatusIs(StatusCode::kResourceExhausted));  // the same numbers
  EXPECT_THAT(s, Not(IsOk()));
  EXPECT_THAT((OtherStatus{OtherCode::OK, ""}), IsOk());
}

TEST(StatusMatchersTest, DescriptionsAndExplanationsNameCodeAndMessage) {
  const ::testing::Matcher<const Status&> m = StatusIs(StatusCode::kNotFound, HasSubstr("x"));
  EXPECT_EQ(::testing::DescribeMatcher<const Status&>(m),
            "has a status code that is equal to NOT_FOUND, and a message that has substring \"x\"");
  EXPECT_EQ(Explain(m, InvalidArgumentError("bad y")), "which is INVALID_ARGUMENT: bad y");
  const ::testing::Matcher<const Status&> ok = IsOk();
  EXPECT_EQ(::testing::DescribeMatcher<const Status&>(ok), "is OK");
  EXPECT_EQ(Explain(ok, DataLossError("torn page")), "which is DATA_LOSS: torn page");
  EXPECT_EQ(::testing::PrintToString(InvalidArgumentError("q")), "INVALID_ARGUMENT: q");
  EXPECT_EQ(::testing::PrintToString(StatusOr<int>(3)), "OK: 3");
}

}  // namespace
}  // namespace hevsize
