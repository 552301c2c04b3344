// Copyright 2026 The hevsize Authors.
//
// hevsize-server's flags as a library (server/app/server_config.h): the
// defaults, --help and --version, the exit code 2 and the flag named for bad
// values, the checks of each role's flags and the loading of token files.
// No port is opened.
#include "server/app/server_config.h"

#include <cstdlib>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/common/version.h"
#include "tests/test_support.h"

namespace hevsize::server {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

CommandLine Parse(const std::vector<std::string>& args) { return ParseServerCommandLine(args, /*hardware_threads=*/6); }

TEST(ServerConfigTest, NoFlagsGiveTheDocumentedDefaults) {
  const CommandLine cl = Parse({});
  ASSERT_EQ(cl.exit_code, -1) << cl.text;
  const ServerConfig& c = cl.config;
  EXPECT_EQ(c.role, ServerRole::kServer);
  EXPECT_EQ(c.listen, "127.0.0.1:50051");
  EXPECT_EQ(c.workers, 6);  // the hardware threads passed in
  EXPECT_EQ(c.concurrent_studies, 1);
  EXPECT_EQ(c.queue_size, 64);
  EXPECT_EQ(c.max_queued_studies_per_owner, 64);
  EXPECT_EQ(c.max_message_bytes, 16 * 1024 * 1024);
  EXPECT_EQ(c.max_connection_age_s, 300);
  EXPECT_EQ(c.log_format, "logfmt");
  EXPECT_EQ(c.log_level, "info");
  EXPECT_EQ(c.db, DefaultDbPath());
  EXPECT_TRUE(c.given.empty());
  EXPECT_EQ(c.tokens, nullptr);
  EXPECT_EQ(c.http.limits.header_timeout_s, 10);
  EXPECT_EQ(c.http.limits.idle_timeout_s, 5);
  EXPECT_EQ(c.http.limits.max_connections, 256);
  EXPECT_EQ(c.http.limits.max_unauthenticated, 64);
  EXPECT_EQ(c.limits.max_dp_memory_mb, 1024);
  EXPECT_EQ(c.limits.max_cycle_samples, 100000);
  EXPECT_EQ(c.limits.max_study_memory_mb, 2048);
  EXPECT_EQ(c.limits.max_study_evaluations, 100000);
  EXPECT_FALSE(c.allow_insecure_listen);
}

TEST(ServerConfigTest, StudyLimitsAreServerFlagsWithRanges) {
  CommandLine cl = Parse({"--max-study-memory-mb", "512", "--max-study-evaluations", "1000"});
  ASSERT_EQ(cl.exit_code, -1) << cl.text;
  EXPECT_EQ(cl.config.limits.max_study_memory_mb, 512);
  EXPECT_EQ(cl.config.limits.max_study_evaluations, 1000);
  for (const std::vector<std::string>& bad : std::vector<std::vector<std::string>>{
           {"--max-study-memory-mb", "15"}, {"--max-study-memory-mb", "1048577"},
           {"--max-study-evaluations", "0"}, {"--max-study-evaluations", "100000001"}}) {
    cl = Parse(bad);
    EXPECT_EQ(cl.exit_code, 2) << bad[0] << " " << bad[1];
    EXPECT_THAT(cl.text, HasSubstr(bad[0]));
  }
  cl = Parse({"--role", "evaluator", "--max-study-memory-mb", "512"});
  EXPECT_EQ(cl.exit_code, 2);
  EXPECT_THAT(cl.text, HasSubstr("--max-study-memory-mb: not a flag of --role evaluator"));
  // The DP limits are the evaluator's too.
  cl = Parse({"--role", "evaluator", "--max-dp-memory-mb", "64", "--max-cycle-samples", "1000"});
  ASSERT_EQ(cl.exit_code, -1) << cl.text;
  EXPECT_EQ(cl.config.limits.max_dp_memory_mb, 64);
  EXPECT_EQ(cl.config.limits.max_cycle_samples, 1000);
}

// An evaluator is a trust boundary: on a non-loopback --listen it refuses to
// start (exit 2, one line naming --listen, --tokens and
// --allow-insecure-listen) unless tokens are on or the risk is explicit.
TEST(ServerConfigTest, AnEvaluatorBeyondLoopbackNeedsTokensOrAllowInsecureListen) {
  CommandLine cl = Parse({"--role", "evaluator", "--listen", "0.0.0.0:50052"});
  EXPECT_EQ(cl.exit_code, 2);
  EXPECT_EQ(cl.text,
            "hevsize-server: --listen 0.0.0.0:50052: an evaluator listening beyond loopback needs --tokens FILE "
            "(its callers' bearer tokens), or --allow-insecure-listen to run it open to anyone who reaches the "
            "port\n");
  cl = Parse({"--role", "evaluator", "--listen", "[::]:50052"});
  EXPECT_EQ(cl.exit_code, 2) << cl.text;
  cl = Parse({"--role", "evaluator", "--listen", "0.0.0.0:50052", "--allow-insecure-listen"});
  EXPECT_EQ(cl.exit_code, -1) << cl.text;
  EXPECT_TRUE(cl.config.allow_insecure_listen);
  const std::string dir = hevsize::testing::MakeTempDir();
  const std::string tokens = hevsize::testing::WriteFile(
      dir, "tokens", "alice submitter 2bb80d537b1da3e38bd30361aa855686bde0eacd7162fef6a25fe97bf527a25b\n");
  cl = Parse({"--role", "evaluator", "--listen", "0.0.0.0:50052", "--tokens", tokens});
  EXPECT_EQ(cl.exit_code, -1) << cl.text;
  for (const char* loopback : {"127.0.0.1:0", "localhost:0", "[::1]:0"}) {
    cl = Parse({"--role", "evaluator", "--listen", loopback});
    EXPECT_EQ(cl.exit_code, -1) << loopback << ": " << cl.text;
  }
  // The server role keeps its warning at start (server/app/coordinator.cc).
  cl = Parse({"--listen", "0.0.0.0:50051"});
  EXPECT_EQ(cl.exit_code, -1) << cl.text;
}

TEST(ServerConfigTest, WorkersDefaultIsAtLeastOne) {
  EXPECT_EQ(ParseServerCommandLine({}, 0).config.workers, 1);
}

TEST(ServerConfigTest, DefaultDbPathFollowsXdgDataHome) {
  const char* old = std::getenv("XDG_DATA_HOME");
  const std::string saved = old ? old : "";
  ::setenv("XDG_DATA_HOME", "/srv/data", 1);
  EXPECT_EQ(DefaultDbPath(), "/srv/data/hevsize/hevsize.db");
  if (old) {
    ::setenv("XDG_DATA_HOME", saved.c_str(), 1);
  } else {
    ::unsetenv("XDG_DATA_HOME");
  }
}

TEST(ServerConfigTest, FlagsFillTheConfigAndAreRecordedAsGiven) {
  const CommandLine cl = Parse({"--listen", "127.0.0.1:0", "--db", "/tmp/x.db", "--workers", "3", "--queue-size", "5",
                                "--max-dp-memory-mb", "100", "--log-format", "json", "--http-listen", "127.0.0.1:0"});
  ASSERT_EQ(cl.exit_code, -1) << cl.text;
  EXPECT_EQ(cl.config.listen, "127.0.0.1:0");
  EXPECT_EQ(cl.config.db, "/tmp/x.db");
  EXPECT_EQ(cl.config.workers, 3);
  EXPECT_EQ(cl.config.queue_size, 5);
  EXPECT_EQ(cl.config.limits.max_dp_memory_mb, 100);
  EXPECT_EQ(cl.config.log_format, "json");
  EXPECT_EQ(cl.config.http.listen, "127.0.0.1:0");
  EXPECT_EQ(cl.config.given.count("--db"), 1u);
  EXPECT_EQ(cl.config.given.count("--http-listen"), 1u);
  EXPECT_EQ(cl.config.given.count("--tokens"), 0u);
}

TEST(ServerConfigTest, HelpAndVersionExitZeroWithTheirText) {
  const CommandLine help = Parse({"--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_THAT(help.text, HasSubstr("--listen TEXT=127.0.0.1:50051"));
  EXPECT_THAT(help.text, HasSubstr("--queue-size INT:[1, 100000]=64"));
  const CommandLine version = Parse({"--version"});
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_EQ(version.text, std::string("hevsize-server ") + kVersion + "\n");
}

TEST(ServerConfigTest, BadValuesExitTwoNamingTheFlag) {
  struct Case {
    std::vector<std::string> args;
    const char* named;
  };
  const std::vector<Case> cases = {
      {{"--workers", "0"}, "--workers"},
      {{"--workers", "257"}, "--workers"},
      {{"--log-format", "xml"}, "--log-format"},
      {{"--role", "worker"}, "--role"},
      {{"--metrics-listen", "nohostport"}, "--metrics-listen"},
      {{"--no-such-flag"}, "--no-such-flag"},
      {{"--http-header-timeout-s", "0"}, "--http-header-timeout-s"},
      {{"--http-max-connections", "1"}, "--http-max-connections"},
      // At most --http-max-connections (the check of the two together).
      {{"--http-max-connections", "50", "--http-max-unauthenticated", "51"}, "--http-max-unauthenticated = 51"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args.front());
    const CommandLine cl = Parse(c.args);
    EXPECT_EQ(cl.exit_code, 2);
    EXPECT_THAT(cl.text, StartsWith("hevsize-server: "));
    EXPECT_THAT(cl.text, HasSubstr(c.named));
  }
}

TEST(ServerConfigTest, EachRoleRefusesTheOtherRolesFlags) {
  CommandLine cl = Parse({"--role", "evaluator", "--db", "/tmp/x.db"});
  EXPECT_EQ(cl.exit_code, 2);
  EXPECT_EQ(cl.text, "hevsize-server: --db: not a flag of --role evaluator (it has no database and no studies)\n");
  cl = Parse({"--role", "evaluator", "--http-listen", "127.0.0.1:0"});
  EXPECT_EQ(cl.exit_code, 2);
  EXPECT_THAT(cl.text, HasSubstr("--http-listen: not a flag of --role evaluator"));
  cl = Parse({"--max-connection-age-s", "5"});
  EXPECT_EQ(cl.exit_code, 2);
  EXPECT_EQ(cl.text, "hevsize-server: --max-connection-age-s: only for --role evaluator\n");
  cl = Parse({"--evaluator-tls-ca", "/tmp/ca.pem"});
  EXPECT_EQ(cl.exit_code, 2);
  EXPECT_EQ(cl.text, "hevsize-server: --evaluator-tls-ca needs --evaluators\n");
  cl = Parse({"--role", "evaluator", "--max-connection-age-s", "5", "--workers", "2"});
  ASSERT_EQ(cl.exit_code, -1) << cl.text;
  EXPECT_EQ(cl.config.role, ServerRole::kEvaluator);
  EXPECT_EQ(cl.config.max_connection_age_s, 5);
}

TEST(ServerConfigTest, ValidateChecksAConfigBuiltInCode) {
  ServerConfig c;
  EXPECT_THAT(ValidateServerConfig(&c), testing::IsOk());
  c.role = ServerRole::kEvaluator;
  c.given = {"--cycles-dir"};
  EXPECT_THAT(ValidateServerConfig(&c),
              testing::StatusIs(StatusCode::kInvalidArgument, HasSubstr("--cycles-dir: not a flag of --role evaluator")));
  ServerConfig tls;
  tls.tls.cert = "/tmp/cert.pem";  // a certificate without its key
  EXPECT_FALSE(ValidateServerConfig(&tls).ok());
}

TEST(ServerConfigTest, TokenFilesAreLoadedOrNamed) {
  // "alice submitter SHA256(secret)"; the SHA-256 of "secret" is
  // 2bb80d537b1da3e38bd30361aa855686bde0eacd7162fef6a25fe97bf527a25b.
  const std::string dir = hevsize::testing::MakeTempDir();
  const std::string tokens = hevsize::testing::WriteFile(
      dir, "tokens", "alice submitter 2bb80d537b1da3e38bd30361aa855686bde0eacd7162fef6a25fe97bf527a25b\n");
  CommandLine cl = Parse({"--tokens", tokens});
  ASSERT_EQ(cl.exit_code, -1) << cl.text;
  ASSERT_NE(cl.config.tokens, nullptr);
  EXPECT_EQ(cl.config.tokens->entries().size(), 1u);
  cl = Parse({"--tokens", dir + "/absent"});
  EXPECT_EQ(cl.exit_code, 2);
  EXPECT_THAT(cl.text, HasSubstr("--tokens"));
  const std::string token = hevsize::testing::WriteFile(dir, "evaluator-token", "secret\n");
  cl = Parse({"--evaluators", "ipv4:127.0.0.1:1", "--evaluator-token-file", token});
  ASSERT_EQ(cl.exit_code, -1) << cl.text;
  EXPECT_EQ(cl.config.remote.security.token, "secret");
  cl = Parse({"--evaluators", "ipv4:127.0.0.1:1", "--evaluator-token-file", dir + "/absent"});
  EXPECT_EQ(cl.exit_code, 2);
  EXPECT_THAT(cl.text, StartsWith("hevsize-server: --evaluator-token-file: "));
}

}  // namespace
}  // namespace hevsize::server
