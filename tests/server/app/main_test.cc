// Copyright 2026 The hevsize Authors.
//
// hevsize-server's command line (server/app/main.cc): --help, --version and the
// exit code and message of bad flags, over the real binary (none of these
// listens on a port).
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/common/version.h"
#include "tests/server/server_process.h"
#include "tests/test_support.h"

namespace hevsize::testing {
namespace {

using ::testing::HasSubstr;

int RunServer(const std::string& args, std::string* out) {
  std::string command = "'";  // built by appends: GCC 12 warns (-Wrestrict, a false positive) on "'" + string
  command.append(ServerProcess::Binary()).append("' ").append(args).append(" </dev/null");
  return RunCommand(command, out, /*merge_stderr=*/true);
}

TEST(ServerFlags, HelpListsEveryFlagWithItsDefaultAndRange) {
  for (const char* help : {"--help", "-h"}) {
    SCOPED_TRACE(help);
    std::string out;
    EXPECT_EQ(RunServer(help, &out), 0) << out;
    for (const char* flag : {"--listen", "--db", "--workers", "--concurrent-studies", "--queue-size", "--cycles-dir",
                             "--port-file", "--log-format", "--log-level", "--version", "--help", "--tls-cert",
                             "--tls-key", "--tls-client-ca", "--tls-reload-s", "--tokens"}) {
      EXPECT_THAT(out, HasSubstr(flag)) << out;
    }
    EXPECT_THAT(out, HasSubstr("--listen TEXT=127.0.0.1:50051")) << out;
    EXPECT_THAT(out, HasSubstr("[1, 256]=")) << out;  // --workers, default: the number of cores
    EXPECT_THAT(out, HasSubstr("--concurrent-studies INT:[1, 64]=1")) << out;
    EXPECT_THAT(out, HasSubstr("--queue-size INT:[1, 100000]=64")) << out;
    EXPECT_THAT(out, HasSubstr("--log-format TEXT:{logfmt, json}=logfmt")) << out;
    EXPECT_THAT(out, HasSubstr("--log-level TEXT:{debug, info, warning, error}=info")) << out;
    EXPECT_THAT(out, HasSubstr("hevsize.db")) << out;  // the --db default
    EXPECT_THAT(out, HasSubstr("--tls-reload-s INT:[1, 86400]=60")) << out;
  }
}

TEST(ServerFlags, VersionPrintsTheReleaseVersion) {
  std::string out;
  EXPECT_EQ(RunServer("--version", &out), 0) << out;
  EXPECT_EQ(out, std::string("hevsize-server ") + kVersion + "\n");
}

TEST(ServerFlags, BadFlagsExitTwoNamingTheFlag) {
  struct Case {
    const char* args;
    const char* named;
  };
  const std::vector<Case> cases = {
      {"--workers 0", "--workers"},           {"--workers 257", "--workers"},
      {"--workers abc", "--workers"},         {"--concurrent-studies 65", "--concurrent-studies"},
      {"--queue-size 0", "--queue-size"},     {"--queue-size", "--queue-size"},
      {"--log-format xml", "--log-format"},   {"--log-format=text", "--log-format"},
      {"--log-level loud", "--log-level"},    {"--no-such-flag", "--no-such-flag"},
      {"stray-positional", "stray-positional"},  {"--workers 1 --workers 2", "--workers"},
      {"--listen", "--listen"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args);
    std::string out;
    EXPECT_EQ(RunServer(c.args, &out), 2) << out;
    EXPECT_THAT(out, HasSubstr(c.named)) << out;
    EXPECT_THAT(out, HasSubstr("hevsize-server: ")) << out;
    EXPECT_THAT(out, ::testing::Not(HasSubstr("listening"))) << out;
  }
  std::string out;
  EXPECT_EQ(RunServer("--workers abc", &out), 2);
  EXPECT_THAT(out, HasSubstr("--workers: 'abc' is not an integer")) << out;
}

TEST(ServerFlags, TheScaleOutFlagsAreCheckedAgainstTheRole) {
  struct Case {
    const char* args;
    const char* message;
  };
  const std::vector<Case> cases = {
      {"--role worker", "--role"},
      {"--role evaluator --db /tmp/x.db", "--db: not a flag of --role evaluator"},
      {"--role evaluator --evaluators ipv4:127.0.0.1:1", "--evaluators: not a flag of --role evaluator"},
      {"--role evaluator --cycles-dir /tmp", "--cycles-dir: not a flag of --role evaluator"},
      {"--max-connection-age-s 10", "--max-connection-age-s: only for --role evaluator"},
      {"--role evaluator --max-connection-age-s 0", "--max-connection-age-s"},
      {"--evaluator-tls-ca /tmp/ca.pem", "--evaluator-tls-ca needs --evaluators"},
      {"--evaluators ipv4:127.0.0.1:1 --evaluator-concurrency 0", "--evaluator-concurrency"},
      {"--evaluators ipv4:127.0.0.1:1 --evaluator-deadline-s 0.5", "--evaluator-deadline-s"},
      {"--evaluators ipv4:127.0.0.1:1 --evaluator-tls-ca /nonexistent/ca.pem",
       "--evaluator-tls-ca: cannot read /nonexistent/ca.pem"},
      {"--evaluators ipv4:127.0.0.1:1 --evaluator-tls-cert /tmp/c.pem", "--evaluator-tls-cert needs --evaluator-tls-key"},
      {"--evaluators ipv4:127.0.0.1:1 --evaluator-token-file /nonexistent/token", "--evaluator-token-file: cannot read"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args);
    std::string out;
    EXPECT_EQ(RunServer(c.args, &out), 2) << out;
    EXPECT_THAT(out, HasSubstr(c.message)) << out;
    EXPECT_THAT(out, ::testing::Not(HasSubstr("listening"))) << out;
  }
  std::string out;
  EXPECT_EQ(RunServer("--help", &out), 0);
  for (const char* flag : {"--role", "--evaluators", "--evaluator-concurrency", "--evaluator-deadline-s",
                           "--evaluator-tls-ca", "--evaluator-tls-cert", "--evaluator-tls-key",
                           "--evaluator-token-file", "--max-connection-age-s"}) {
    EXPECT_THAT(out, HasSubstr(flag)) << out;
  }
  EXPECT_THAT(out, HasSubstr("--role TEXT:{server, evaluator}=server")) << out;
}

}  // namespace
}  // namespace hevsize::testing
