// Copyright 2026 The hevsize Authors.
//
// The server role as a library (server/app/coordinator.h), in this process
// on a free loopback port: it starts SERVING with its port file written,
// shuts down to NOT_SERVING, and a database it cannot open is an error that
// names it.
#include "server/app/coordinator.h"

#include <fstream>
#include <sstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "server/observability/health_probe.h"
#include "tests/test_support.h"

namespace hevsize::server {
namespace {

using ::testing::HasSubstr;

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

ServerConfig LoopbackConfig(const std::string& dir) {
  ServerConfig c;
  c.listen = "127.0.0.1:0";
  c.db = dir + "/data/hevsize.db";  // the coordinator creates data/
  c.workers = 1;
  c.port_file = dir + "/port";
  return c;
}

TEST(CoordinatorTest, StartsServingAndShutsDown) {
  const std::string dir = hevsize::testing::MakeTempDir();
  ServerConfig config = LoopbackConfig(dir);
  config.http.listen = "127.0.0.1:0";
  config.http_port_file = dir + "/http-port";
  ASSERT_THAT(ValidateServerConfig(&config), testing::IsOk());
  auto started = Coordinator::Start(config);
  ASSERT_THAT(started, testing::IsOk());
  Coordinator& c = **started;
  ASSERT_GT(c.port(), 0);
  EXPECT_EQ(ReadFile(config.port_file), std::to_string(c.port()) + "\n");
  ASSERT_GT(c.http_port(), 0);
  EXPECT_EQ(ReadFile(config.http_port_file), std::to_string(c.http_port()) + "\n");
  const std::string address = "127.0.0.1:" + std::to_string(c.port());
  {
    auto health = ProbeHealth(address, "", 5.0);
    ASSERT_THAT(health, testing::IsOk());
    EXPECT_EQ(*health, "SERVING");
  }
  c.Shutdown();
  EXPECT_FALSE(ProbeHealth(address, "", 2.0).ok());  // the port is closed
  c.Shutdown();  // idempotent
}

TEST(CoordinatorTest, ADatabaseItCannotOpenIsAnErrorNamingIt) {
  const std::string dir = hevsize::testing::MakeTempDir();
  ServerConfig config = LoopbackConfig(dir);
  hevsize::testing::WriteFile(dir, "file", "not a directory\n");
  config.db = dir + "/file/hevsize.db";  // its directory is a file
  auto started = Coordinator::Start(config);
  ASSERT_FALSE(started.ok());
  EXPECT_THAT(started.status().message(), HasSubstr(dir + "/file"));
}

TEST(CoordinatorTest, APortInUseIsAnError) {
  const std::string dir = hevsize::testing::MakeTempDir();
  ServerConfig first = LoopbackConfig(dir);
  auto a = Coordinator::Start(first);
  ASSERT_THAT(a, testing::IsOk());
  ServerConfig second = LoopbackConfig(hevsize::testing::MakeTempDir());
  second.listen = "127.0.0.1:" + std::to_string((*a)->port());
  auto b = Coordinator::Start(second);
  ASSERT_FALSE(b.ok());
  EXPECT_THAT(b.status().message(), HasSubstr("cannot listen on " + second.listen));
}

}  // namespace
}  // namespace hevsize::server
