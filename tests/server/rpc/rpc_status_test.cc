// Copyright 2026 The hevsize Authors.
//
// server/rpc/rpc_status.h: the statuses the RPC handlers share.
#include "server/rpc/rpc_status.h"

#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "server/rpc/sizing_service.h"

namespace hevsize::server {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

TEST(RpcStatus, InvalidIsInvalidArgumentWithTheMessage) {
  const grpc::Status s = Invalid("page_size = -1 is outside [0, 1000]");
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(s.error_message(), "page_size = -1 is outside [0, 1000]");
}

TEST(RpcStatus, CheckIdRefusesAnEmptyOrLongIdWithoutEchoingIt) {
  EXPECT_TRUE(CheckId("st-1", "id").ok());
  EXPECT_TRUE(CheckId(std::string(kMaxIdBytes, 'x'), "id").ok());
  const grpc::Status empty = CheckId("", "study_id");
  EXPECT_EQ(empty.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(empty.error_message(), "study_id is empty");
  const grpc::Status longer = CheckId(std::string(kMaxIdBytes + 1, 'x'), "id");
  EXPECT_EQ(longer.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(longer.error_message(), "id has 129 bytes; at most 128");
  EXPECT_THAT(longer.error_message(), Not(HasSubstr("xx")));
}

TEST(RpcStatus, StudyNotFoundNamesTheEscapedId) {
  const grpc::Status s = StudyNotFound("st-1");
  EXPECT_EQ(s.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(s.error_message(), "study 'st-1' does not exist");
  EXPECT_THAT(StudyNotFound(std::string("a\nb", 3)).error_message(), Not(HasSubstr("\n")));
}

}  // namespace
}  // namespace hevsize::server
