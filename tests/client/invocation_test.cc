// Copyright 2026 The hevsize Authors.
//
// Unit tests of client/invocation.h: exit codes, error lines, retryable codes (no network).
#include "client/invocation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <set>
#include <sstream>

namespace hevsize::client {
namespace {

namespace v1 = hevsize::v1;
using ::testing::HasSubstr;
using ::testing::StartsWith;

// ---------------------------------------------------------------------------
// Exit codes and error lines

TEST(ExitCodeForStatus, MapsEveryGrpcCode) {
  EXPECT_EQ(ExitCodeForStatus(grpc::StatusCode::OK), kExitOk);
  EXPECT_EQ(ExitCodeForStatus(grpc::StatusCode::UNAVAILABLE), kExitUnreachable);
  EXPECT_EQ(ExitCodeForStatus(grpc::StatusCode::DEADLINE_EXCEEDED), kExitUnreachable);
  for (grpc::StatusCode c :
       {grpc::StatusCode::CANCELLED, grpc::StatusCode::UNKNOWN, grpc::StatusCode::INVALID_ARGUMENT,
        grpc::StatusCode::NOT_FOUND, grpc::StatusCode::ALREADY_EXISTS, grpc::StatusCode::PERMISSION_DENIED,
        grpc::StatusCode::RESOURCE_EXHAUSTED, grpc::StatusCode::FAILED_PRECONDITION, grpc::StatusCode::ABORTED,
        grpc::StatusCode::OUT_OF_RANGE, grpc::StatusCode::UNIMPLEMENTED, grpc::StatusCode::INTERNAL,
        grpc::StatusCode::DATA_LOSS, grpc::StatusCode::UNAUTHENTICATED}) {
    EXPECT_EQ(ExitCodeForStatus(c), kExitServerError) << GrpcCodeName(c);
  }
}

TEST(ExitCodes, AreTheDocumentedNumbers) {
  EXPECT_EQ(kExitOk, 0);
  EXPECT_EQ(kExitBadInput, 2);
  EXPECT_EQ(kExitStudyFailed, 3);
  EXPECT_EQ(kExitServerError, 4);
  EXPECT_EQ(kExitUnreachable, 5);
}

TEST(UnaryCaller, RetryPolicyConstants) {
  // 3 tries, 0.5 s then 1 s apart; 30 s per try by default.
  EXPECT_EQ(kUnaryTries, 3);
  EXPECT_EQ(kRetryDelaysS[0], 0.5);
  EXPECT_EQ(kRetryDelaysS[1], 1.0);
  EXPECT_EQ(kDefaultTimeoutS, 30);
  EXPECT_STREQ(kDefaultServer, "127.0.0.1:50051");
}

TEST(GrpcCodeName, CanonicalNames) {
  EXPECT_EQ(GrpcCodeName(grpc::StatusCode::INVALID_ARGUMENT), "INVALID_ARGUMENT");
  EXPECT_EQ(GrpcCodeName(grpc::StatusCode::FAILED_PRECONDITION), "FAILED_PRECONDITION");
  EXPECT_EQ(GrpcCodeName(grpc::StatusCode::UNAUTHENTICATED), "UNAUTHENTICATED");
  EXPECT_EQ(GrpcCodeName(static_cast<grpc::StatusCode>(42)), "CODE_42");
}

TEST(FormatRpcError, OneLineWithCodeAndMessage) {
  EXPECT_EQ(FormatRpcError(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                                        "spec.variables.mot_tor.lower = 0.2 is below the model bound 0.3")),
            "hevsize: INVALID_ARGUMENT: spec.variables.mot_tor.lower = 0.2 is below the model bound 0.3");
  EXPECT_EQ(FormatRpcError(grpc::Status(grpc::StatusCode::NOT_FOUND, "")), "hevsize: NOT_FOUND");
  EXPECT_EQ(FormatRpcError(grpc::Status(grpc::StatusCode::INTERNAL, "a\nb\r\nc")), "hevsize: INTERNAL: a b  c");
}

TEST(IsRetryableCode, OnlyTransportFailures) {
  EXPECT_TRUE(IsRetryableCode(grpc::StatusCode::UNAVAILABLE));
  EXPECT_TRUE(IsRetryableCode(grpc::StatusCode::DEADLINE_EXCEEDED));
  EXPECT_FALSE(IsRetryableCode(grpc::StatusCode::RESOURCE_EXHAUSTED));
  EXPECT_FALSE(IsRetryableCode(grpc::StatusCode::INVALID_ARGUMENT));
  EXPECT_FALSE(IsRetryableCode(grpc::StatusCode::OK));
}

}  // namespace
}  // namespace hevsize::client
