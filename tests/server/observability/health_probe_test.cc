// Copyright 2026 The hevsize Authors.
//
// server/observability/health_probe.cc: the hand-encoded grpc.health.v1 reply parser, and
// the probe (function and `hevsize-server --probe`) against the real server
// on 127.0.0.1 and against a closed loopback port.
#include "server/observability/health_probe.h"

#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/server/server_process.h"
#include "tests/test_support.h"

namespace hevsize::testing {
namespace {

using ::hevsize::testing::StatusIs;
using ::testing::HasSubstr;
using server::ParseHealthCheckResponse;

// A loopback port that nothing listens on (bound, then closed).
int ClosedPort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
  socklen_t len = sizeof addr;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  ::close(fd);
  return ntohs(addr.sin_port);
}

int ExitCodeOf(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(HealthProbeTest, RepliesParseToTheirServingStatus) {
  EXPECT_EQ(ParseHealthCheckResponse("").value(), 0);             // UNKNOWN: field 1 absent
  EXPECT_EQ(ParseHealthCheckResponse("\x08\x01").value(), 1);     // status = SERVING
  EXPECT_EQ(ParseHealthCheckResponse("\x08\x02").value(), 2);     // NOT_SERVING
  // An unknown field 2 (length 1, "x") before field 1 is skipped.
  EXPECT_EQ(ParseHealthCheckResponse(std::string("\x12\x01x\x08\x01", 5)).value(), 1);
  EXPECT_THAT(ParseHealthCheckResponse("\x08"), StatusIs(StatusCode::kInternal, HasSubstr("truncated")));
  EXPECT_THAT(ParseHealthCheckResponse("\x12\x05x"), StatusIs(StatusCode::kInternal, HasSubstr("truncated")));
  EXPECT_THAT(ParseHealthCheckResponse("\x0b"), StatusIs(StatusCode::kInternal, HasSubstr("wire type 3")));
  EXPECT_EQ(server::ServingStatusName(1), "SERVING");
  EXPECT_EQ(server::ServingStatusName(3), "SERVICE_UNKNOWN");
  EXPECT_EQ(server::ServingStatusName(9), "9");
}

TEST(HealthProbeTest, TheRunningServerIsServingAndAClosedPortIsUnavailable) {
  ServerProcess server(MakeTempDir());
  ASSERT_TRUE(server.Start()) << server.log();
  EXPECT_EQ(server::ProbeHealth(server.address(), "", 5.0).value(), "SERVING");
  // gRPC's health service answers NOT_FOUND for a service it does not know.
  EXPECT_THAT(server::ProbeHealth(server.address(), "no.such.Service", 5.0),
              StatusIs(StatusCode::kNotFound, HasSubstr(server.address())));
  const std::string closed = "127.0.0.1:" + std::to_string(ClosedPort());
  EXPECT_THAT(server::ProbeHealth(closed, "", 2.0),
              StatusIs(StatusCode::kUnavailable, HasSubstr(closed)));
  // The command line of container health checks.
  EXPECT_EQ(ExitCodeOf(ServerProcess::Binary() + " --probe " + server.address() + " >/dev/null"), 0);
  EXPECT_EQ(ExitCodeOf(ServerProcess::Binary() + " --probe " + closed + " >/dev/null"), 1);
  EXPECT_EQ(server.Stop(), 0);
}

}  // namespace
}  // namespace hevsize::testing
