// Copyright 2026 The hevsize Authors.
//
// Unit tests of client/commands.cc (client/commands.h): the command line and
// the cycle name of upload-cycle (no network).
#include "client/commands.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <sstream>

#include "tests/test_support.h"

namespace hevsize::client {
namespace {

using ::hevsize::testing::StatusIs;

using ::testing::HasSubstr;
using ::testing::StartsWith;

// ---------------------------------------------------------------------------
// Argument parsing

TEST(ParseCommandLine, GlobalFlagsBeforeOrAfterTheCommand) {
  auto a = ParseCommandLine({"--server", "h:1", "--json", "status", "s1"}, nullptr);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_EQ(a->command, "status");
  EXPECT_EQ(a->server, "h:1");
  EXPECT_TRUE(a->json);
  EXPECT_EQ(a->args, std::vector<std::string>{"s1"});

  auto b = ParseCommandLine({"status", "s1", "--server=h:2", "--json", "--timeout", "2.5"}, nullptr);
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  EXPECT_EQ(b->server, "h:2");
  EXPECT_TRUE(b->json);
  EXPECT_DOUBLE_EQ(b->timeout_s, 2.5);
}

TEST(ParseCommandLine, TlsAndTokenFileFlagsAreGlobalAndTheOwnerFilterIsList) {
  auto a = ParseCommandLine({"--tls-ca", "ca.pem", "--token-file", "t.txt", "--tls-cert", "c.pem", "--tls-key",
                             "k.pem", "list", "--owner", "alice"},
                            nullptr);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_EQ(a->tls_ca, "ca.pem");
  EXPECT_EQ(a->tls_cert, "c.pem");
  EXPECT_EQ(a->tls_key, "k.pem");
  EXPECT_EQ(a->token_file, std::optional<std::string>("t.txt"));
  EXPECT_EQ(a->owner, "alice");
  auto b = ParseCommandLine({"info", "--tls-ca=ca.pem"}, nullptr);
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  EXPECT_EQ(b->tls_ca, "ca.pem");
  EXPECT_EQ(b->token_file, std::nullopt);
  EXPECT_THAT(ParseCommandLine({"info", "--token", "secret"}, nullptr),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("unknown flag --token")))
      << "no flag takes the token itself";
}

TEST(ParseCommandLine, ServerFromEnvironmentThenDefault) {
  auto env = ParseCommandLine({"cycles"}, "env:7");
  ASSERT_TRUE(env.ok());
  EXPECT_EQ(env->server, "env:7");
  auto flag_wins = ParseCommandLine({"cycles", "--server", "flag:8"}, "env:7");
  ASSERT_TRUE(flag_wins.ok());
  EXPECT_EQ(flag_wins->server, "flag:8");
  auto dflt = ParseCommandLine({"cycles"}, "");
  ASSERT_TRUE(dflt.ok());
  EXPECT_EQ(dflt->server, "127.0.0.1:50051");
  EXPECT_DOUBLE_EQ(dflt->timeout_s, 30);
  EXPECT_FALSE(dflt->json);
}

TEST(ParseCommandLine, CommandFlagsAndRepeats) {
  auto e = ParseCommandLine({"evaluate", "--design", "paper-optimum", "--cycle", "builtin", "--cycle=cwtvc:2",
                            "--soc-step", "0.005", "--trajectory", "t.csv"},
                           nullptr);
  ASSERT_TRUE(e.ok()) << e.status().ToString();
  EXPECT_EQ(e->design, "paper-optimum");
  EXPECT_EQ(e->cycles, (std::vector<std::string>{"builtin", "cwtvc:2"}));
  EXPECT_EQ(e->trajectory, "t.csv");
  EXPECT_EQ(e->soc_step, 0.005);
  EXPECT_FALSE(e->controls.has_value());  // unset: the server's default
  EXPECT_FALSE(e->beta.has_value());
  EXPECT_FALSE(e->min_span_cells.has_value());  // unset: the server's default (16)
  auto fixed = ParseCommandLine({"evaluate", "--min-span-cells", "0"}, nullptr);
  ASSERT_TRUE(fixed.ok()) << fixed.status().ToString();
  EXPECT_EQ(fixed->min_span_cells, 0);  // given: the fixed grid, sent as DpSettings.min_span_cells = 0

  auto s = ParseCommandLine({"submit", "spec.json", "--watch", "--request-id", "r1"}, nullptr);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_TRUE(s->watch);
  EXPECT_EQ(s->request_id, "r1");
  EXPECT_EQ(s->args, std::vector<std::string>{"spec.json"});

  auto l = ParseCommandLine({"lookup", "--design", "baseline", "--design=i0=4", "--designs-file", "d.txt"}, nullptr);
  ASSERT_TRUE(l.ok()) << l.status().ToString();
  EXPECT_EQ(l->designs, (std::vector<std::string>{"baseline", "i0=4"}));
  EXPECT_EQ(l->designs_file, "d.txt");
  EXPECT_FALSE(l->trajectory.has_value());
}

TEST(ParseCommandLine, ExportJsonIsTheGlobalFlag) {
  auto e = ParseCommandLine({"export", "s1", "--json", "--out", "x.json"}, nullptr);
  ASSERT_TRUE(e.ok()) << e.status().ToString();
  EXPECT_TRUE(e->json);
  EXPECT_FALSE(e->csv);
  EXPECT_EQ(e->out, "x.json");
  auto c = ParseCommandLine({"export", "s1", "--csv"}, nullptr);
  ASSERT_TRUE(c.ok());
  EXPECT_TRUE(c->csv);
  EXPECT_EQ(c->out, "-");
}

TEST(ParseCommandLine, ReportFlags) {
  auto r = ParseCommandLine({"report", "s1", "--out", "/tmp/r", "--contour-x", "i0", "--contour-y", "motorp",
                             "--max-points", "500", "--no-trajectories"},
                            nullptr);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->command, "report");
  EXPECT_EQ(r->report_dir, "/tmp/r");
  EXPECT_EQ(r->report.contour_x, "i0");
  EXPECT_EQ(r->report.contour_y, "motorp");
  EXPECT_EQ(r->report.scatter_x, "motorp");  // default
  EXPECT_EQ(r->report.max_points, 500);
  EXPECT_TRUE(r->no_trajectories);
  const std::string help = HelpText("report");
  EXPECT_THAT(help, HasSubstr("--out TEXT REQUIRED"));
  EXPECT_THAT(help, HasSubstr("=motorp"));
  EXPECT_THAT(help, HasSubstr("--max-points INT:[10, 1000000]=2000"));
}

TEST(ParseCommandLine, Help) {
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {"--help"}, {"help"}, {"-h"}, {"submit", "--help"}, {"status", "-h"}, {"--json", "help"}}) {
    auto h = ParseCommandLine(args, nullptr);
    ASSERT_TRUE(h.ok()) << args[0] << ": " << h.status().ToString();
    EXPECT_TRUE(h->help) << args[0];
    EXPECT_THAT(h->text, HasSubstr("Usage: hevsize")) << args[0];
  }
  // A command's help lists its flags with defaults and ranges.
  auto e = ParseCommandLine({"evaluate", "--help"}, nullptr);
  ASSERT_TRUE(e.ok());
  EXPECT_THAT(e->text, HasSubstr("Usage: hevsize evaluate"));
  EXPECT_THAT(e->text, HasSubstr("--design TEXT=baseline"));
  EXPECT_THAT(e->text, HasSubstr("--soc-step FLOAT:(0, 0.1]"));
  EXPECT_THAT(e->text, HasSubstr("--controls INT:[2, 1001]"));
  EXPECT_THAT(e->text, HasSubstr("--beta FLOAT:[0, 1000]"));
  auto v = ParseCommandLine({"--version"}, nullptr);
  ASSERT_TRUE(v.ok());
  EXPECT_TRUE(v->help);
  EXPECT_EQ(v->text, "hevsize 0.1.0\n");
}

TEST(HelpText, ListsTheExitCodes) {
  const std::string h = HelpText("");
  EXPECT_THAT(h, HasSubstr("exit codes:"));
  for (const char* line : {"  0  ok", "  2  bad local input", "  3  the watched study", "  4  the server answered",
                           "  5  the server cannot be reached"}) {
    EXPECT_THAT(h, HasSubstr(line));
  }
}

TEST(HelpText, EveryCommandAndGlobalFlag) {
  const std::string top = HelpText("");
  for (const char* c : {"submit", "status", "list", "watch", "cancel", "evaluate", "lookup", "export", "report", "cycles",
                        "upload-cycle", "--server", "--json", "--timeout FLOAT:(0, 86400]=30", "--version",
                        "exit codes:"}) {
    EXPECT_THAT(top, HasSubstr(c)) << c;
  }
  EXPECT_THAT(HelpText("list"), HasSubstr("--page-size INT:[1, 1000]"));
  EXPECT_THAT(HelpText("export"), HasSubstr("--out TEXT=-"));
  EXPECT_THAT(HelpText("submit"), HasSubstr("--request-id"));
  EXPECT_THAT(HelpText("upload-cycle"), HasSubstr("--name"));
}

TEST(ParseCommandLine, ErrorsNameTheProblem) {
  auto expect_error = [](const std::vector<std::string>& args, const std::string& part) {
    auto r = ParseCommandLine(args, nullptr);
    ASSERT_FALSE(r.ok()) << "accepted: " << ::testing::PrintToString(args);
    EXPECT_THAT(r.status(), StatusIs(StatusCode::kInvalidArgument));
    EXPECT_THAT(r.status().message(), HasSubstr(part)) << ::testing::PrintToString(args);
  };
  expect_error({}, "missing COMMAND");
  expect_error({"--json"}, "missing COMMAND");
  expect_error({"frobnicate"}, "unknown command 'frobnicate'");
  expect_error({"status"}, "status: missing ID");
  expect_error({"status", "a", "b"}, "unexpected argument 'b'");
  expect_error({"status", ""}, "ID is empty");
  expect_error({"submit"}, "missing SPEC.json");
  expect_error({"status", "a", "--bogus"}, "unknown flag --bogus");
  expect_error({"--watch", "submit", "x"}, "before the command");
  expect_error({"cycles", "--server"}, "--server");
  expect_error({"--server"}, "--server");
  expect_error({"cycles", "--timeout", "0"}, "--timeout");
  expect_error({"cycles", "--timeout", "abc"}, "--timeout");
  expect_error({"cycles", "--server", ""}, "--server is empty");
  expect_error({"cycles", "--timeout", "0"}, "--timeout: 0 is outside (0, 86400]");
  expect_error({"evaluate", "--design", "a", "--design", "b"}, "--design");
  expect_error({"evaluate", "--soc-step", "0.2"}, "--soc-step: 0.2 is outside (0, 0.1]");
  expect_error({"evaluate", "--controls", "1"}, "--controls: 1 is outside [2, 1001]");
  expect_error({"lookup", "--beta", "-1"}, "--beta");
  expect_error({"evaluate", "--min-span-cells", "1001"}, "--min-span-cells: 1001 is outside [0, 1000]");
  expect_error({"list", "--page-size", "0"}, "--page-size: 0 is outside [1, 1000]");
  expect_error({"report", "s1"}, "--out is required");
  expect_error({"report", "--out", "d"}, "report: missing ID");
  expect_error({"report", "s1", "--out", "d", "--max-points", "5"}, "--max-points: 5 is outside [10, 1000000]");
  expect_error({"report", "s1", "--out", "d", "--contour-x", "doh"}, "--contour-x");
}

// ---------------------------------------------------------------------------
// Inputs: the cycle name of upload-cycle (the study's inputs in
// commands_study_test.cc, the evaluations' in commands_evaluations_test.cc)

TEST(DeriveCycleName, FromAPath) {
  EXPECT_EQ(DeriveCycleName("../shared/cycles/cwtvc.csv"), "cwtvc");
  EXPECT_EQ(DeriveCycleName("CWTVC.CSV"), "cwtvc");
  EXPECT_EQ(DeriveCycleName("/tmp/My Route 2.csv"), "my_route_2");
  EXPECT_EQ(DeriveCycleName("dir.d/route.v2.csv"), "route_v2");
  EXPECT_EQ(DeriveCycleName("noext"), "noext");
  EXPECT_EQ(DeriveCycleName("a-b_c.csv"), "a-b_c");
  EXPECT_EQ(DeriveCycleName("weg\xc3\xa4.csv"), "weg__");  // UTF-8 bytes become '_'
  EXPECT_EQ(DeriveCycleName(".hidden"), "_hidden");
  EXPECT_EQ(DeriveCycleName("dir/"), "cycle");
  EXPECT_EQ(DeriveCycleName(""), "cycle");
  EXPECT_EQ(DeriveCycleName(std::string(100, 'x') + ".csv"), std::string(64, 'x'));
}

}  // namespace
}  // namespace hevsize::client
