// Copyright 2026 The hevsize Authors.
//
// The evaluator role as a library (server/app/evaluator.h), in this process
// on a free loopback port: SERVING for itself and for the EvaluatorService
// health name coordinators watch, then NOT_SERVING after Shutdown.
#include "server/app/evaluator.h"

#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "server/evaluation/remote_evaluator.h"
#include "server/observability/health_probe.h"
#include "tests/test_support.h"

namespace hevsize::server {
namespace {

TEST(EvaluatorTest, StartsServingBothHealthNamesAndShutsDown) {
  ServerConfig config;
  config.role = ServerRole::kEvaluator;
  config.listen = "127.0.0.1:0";
  config.workers = 1;
  ASSERT_THAT(ValidateServerConfig(&config), testing::IsOk());
  auto started = Evaluator::Start(config);
  ASSERT_THAT(started, testing::IsOk());
  Evaluator& e = **started;
  ASSERT_GT(e.port(), 0);
  const std::string address = "127.0.0.1:" + std::to_string(e.port());
  {
    auto health = ProbeHealth(address, "", 5.0);
    ASSERT_THAT(health, testing::IsOk());
    EXPECT_EQ(*health, "SERVING");
  }
  {
    auto health = ProbeHealth(address, kEvaluatorHealthService, 5.0);
    ASSERT_THAT(health, testing::IsOk());
    EXPECT_EQ(*health, "SERVING");
  }
  e.Shutdown();
  EXPECT_FALSE(ProbeHealth(address, "", 2.0).ok());
}

TEST(EvaluatorTest, AnUnwritablePortFileIsAnError) {
  ServerConfig config;
  config.role = ServerRole::kEvaluator;
  config.listen = "127.0.0.1:0";
  config.workers = 1;
  config.port_file = hevsize::testing::MakeTempDir() + "/absent-dir/port";
  auto started = Evaluator::Start(config);
  ASSERT_FALSE(started.ok());
  EXPECT_THAT(started.status().message(), ::testing::HasSubstr("absent-dir/port"));
}

}  // namespace
}  // namespace hevsize::server
