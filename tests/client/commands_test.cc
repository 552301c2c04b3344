// Copyright 2026 The hevsize Authors.
//
// Unit tests of client/commands.h: the command line and the local inputs (no network).
#include "client/commands.h"

#include "api/convert.h"
#include "api/proto_json.h"
#include "engine/common/json.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <set>
#include <sstream>

#include "tests/test_support.h"

namespace hevsize::client {
namespace {

using ::hevsize::testing::StatusIs;

namespace v1 = hevsize::v1;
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
// Design lists and other inputs

TEST(ParseDesign, NamesAndOverrides) {
  auto b = ParseDesign("baseline");
  ASSERT_TRUE(b.ok());
  EXPECT_DOUBLE_EQ(b->mot_tor(), 1);
  EXPECT_DOUBLE_EQ(b->i0(), 4.769);
  auto p = ParseDesign("paper-optimum");
  ASSERT_TRUE(p.ok());
  EXPECT_DOUBLE_EQ(p->bat_ah(), 0.5);
  EXPECT_DOUBLE_EQ(p->i0(), 3.3);
  auto o = ParseDesign("bat_ah=2, i0=3.5");
  ASSERT_TRUE(o.ok()) << o.status().ToString();
  EXPECT_DOUBLE_EQ(o->bat_ah(), 2);
  EXPECT_DOUBLE_EQ(o->i0(), 3.5);
  EXPECT_DOUBLE_EQ(o->mot_spd(), 1);
  EXPECT_FALSE(ParseDesign("bat_ah=4").ok());  // outside [0.5, 3]
  EXPECT_FALSE(ParseDesign("nonsense=1").ok());
}

TEST(ParseDesignList, FlagsThenFileLinesInOrder) {
  const std::string file =
      "# designs to look up\n"
      "bat_ah=0.5\r\n"
      "\n"
      "   \n"
      "  mot_tor=1.5,i0=4  \n"
      "paper-optimum";  // no final newline
  auto list = ParseDesignList({"baseline", "bat_num=2"}, file, "d.txt");
  ASSERT_TRUE(list.ok()) << list.status().ToString();
  ASSERT_EQ(list->size(), 5u);
  EXPECT_DOUBLE_EQ((*list)[0].bat_num(), 1);
  EXPECT_DOUBLE_EQ((*list)[1].bat_num(), 2);
  EXPECT_DOUBLE_EQ((*list)[2].bat_ah(), 0.5);
  EXPECT_DOUBLE_EQ((*list)[3].mot_tor(), 1.5);
  EXPECT_DOUBLE_EQ((*list)[3].i0(), 4);
  EXPECT_DOUBLE_EQ((*list)[4].i0(), 3.3);
}

TEST(ParseDesignList, ErrorsNameTheFlagOrTheLine) {
  auto bad_flag = ParseDesignList({"baseline", "bat_ah=9"}, "", "");
  ASSERT_FALSE(bad_flag.ok());
  EXPECT_THAT(bad_flag.status().message(), StartsWith("--design 'bat_ah=9': "));
  EXPECT_THAT(bad_flag.status().message(), HasSubstr("bat_ah"));

  auto bad_line = ParseDesignList({}, "baseline\n# x\nmot_tor=0.1\n", "d.txt");
  ASSERT_FALSE(bad_line.ok());
  EXPECT_THAT(bad_line.status().message(), StartsWith("d.txt:3: "));

  auto empty = ParseDesignList({}, "# only a comment\n\n", "d.txt");
  ASSERT_FALSE(empty.ok());
  EXPECT_THAT(empty.status().message(), HasSubstr("no design"));
}

TEST(ParseCycleFlags, NamesAndWeights) {
  auto none = ParseCycleFlags({});
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->empty());
  auto c = ParseCycleFlags({"builtin", "cwtvc:2.5", "my-route_1"});
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  ASSERT_EQ(c->size(), 3u);
  EXPECT_EQ((*c)[0].name(), "builtin");
  EXPECT_DOUBLE_EQ((*c)[0].weight(), 1);
  EXPECT_EQ((*c)[1].name(), "cwtvc");
  EXPECT_DOUBLE_EQ((*c)[1].weight(), 2.5);
  EXPECT_EQ((*c)[2].name(), "my-route_1");
  for (const char* bad : {"cwtvc:0", "cwtvc:-1", "cwtvc:", "cwtvc:x", "cwtvc:nan", "Big", "../x.csv", ""}) {
    EXPECT_FALSE(ParseCycleFlags({bad}).ok()) << bad;
  }
}

TEST(ParseStudyState, AllStates) {
  EXPECT_EQ(*ParseStudyState("queued"), v1::STUDY_STATE_QUEUED);
  EXPECT_EQ(*ParseStudyState("RUNNING"), v1::STUDY_STATE_RUNNING);
  EXPECT_EQ(*ParseStudyState("succeeded"), v1::STUDY_STATE_SUCCEEDED);
  EXPECT_EQ(*ParseStudyState("failed"), v1::STUDY_STATE_FAILED);
  EXPECT_EQ(*ParseStudyState("cancelled"), v1::STUDY_STATE_CANCELLED);
  EXPECT_FALSE(ParseStudyState("done").ok());
}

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

TEST(GenerateRequestId, UuidV4ShapeAndDistinct) {
  std::set<std::string> seen;
  for (int i = 0; i < 100; ++i) {
    const std::string id = GenerateRequestId();
    ASSERT_EQ(id.size(), 36u) << id;
    for (size_t k : {8u, 13u, 18u, 23u}) EXPECT_EQ(id[k], '-') << id;
    EXPECT_EQ(id[14], '4') << id;
    EXPECT_NE(std::string("89ab").find(id[19]), std::string::npos) << id;
    seen.insert(id);
  }
  EXPECT_EQ(seen.size(), 100u);
}

TEST(CheckSpecForService, RejectsCyclePathsWithTheUploadHint) {
  v1::StudySpec spec;
  EXPECT_TRUE(CheckSpecForService(spec, "spec.json").ok());
  spec.add_cycles()->set_name("builtin");
  spec.add_cycles()->set_name("../shared/cycles/cwtvc.csv");
  const Status s = CheckSpecForService(spec, "spec.json");
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), StartsWith("spec.json: cycles[1].name = '../shared/cycles/cwtvc.csv'"));
  EXPECT_THAT(s.message(), HasSubstr("upload-cycle"));
  EXPECT_THAT(s.message(), HasSubstr("\"cwtvc\""));
  spec.mutable_cycles(1)->set_name("cwtvc");
  EXPECT_TRUE(CheckSpecForService(spec, "spec.json").ok());
}

TEST(ReadSpecForService, GrpcurlStyleProto3Json) {
  auto spec = ReadSpecForService(R"({"cycles":[{"name":"builtin"}],"doeSize":8})", "spec.json");
  ASSERT_TRUE(spec.ok()) << spec.status().ToString();
  ASSERT_EQ(spec->cycles_size(), 1);
  EXPECT_EQ(spec->cycles(0).name(), "builtin");
  EXPECT_EQ(spec->doe_size(), 8);
  // The proto field names are accepted too.
  auto snake = ReadSpecForService(R"({"name":"s","doe_size":10,"max_iterations":5})", "spec.json");
  ASSERT_TRUE(snake.ok()) << snake.status().ToString();
  EXPECT_EQ(snake->doe_size(), 10);
  EXPECT_EQ(snake->max_iterations(), 5);
}

TEST(ReadSubmitDocument, ABareSpecHasNoRequestId) {
  auto doc = ReadSubmitDocument(R"({"doeSize": 8})", "spec.json");
  ASSERT_TRUE(doc.ok()) << doc.status().ToString();
  EXPECT_EQ(doc->spec.doe_size(), 8);
  EXPECT_EQ(doc->request_id, "");
}

TEST(ReadSubmitDocument, AStudyAsStatusJsonPrintsItIsAcceptedUnedited) {
  // What `hevsize status ID --json` prints: the whole Study, result included.
  v1::Study study;
  study.set_id("st-0123456789abcdef");
  study.set_request_id("req-7");
  study.set_state(v1::STUDY_STATE_SUCCEEDED);
  study.set_termination(v1::STUDY_TERMINATION_CONVERGED);
  study.mutable_spec()->set_name("printed");
  study.mutable_spec()->set_doe_size(12);
  study.mutable_spec()->add_cycles()->set_name("cwtvc");
  study.mutable_result()->set_wall_s(3.5);
  study.mutable_progress()->set_done(40);
  const std::string text = api::MessageToJsonText(study);
  auto doc = ReadSubmitDocument(text, "status.json");
  ASSERT_TRUE(doc.ok()) << doc.status().ToString();
  EXPECT_EQ(doc->request_id, "req-7") << "the request id makes the resubmit return the same study";
  EXPECT_EQ(doc->spec.name(), "printed");
  EXPECT_EQ(doc->spec.doe_size(), 12);
  // A SubmitStudyRequest document works the same way.
  auto request = ReadSubmitDocument(R"({"requestId": "r1", "spec": {"doeSize": 6}})", "req.json");
  ASSERT_TRUE(request.ok()) << request.status().ToString();
  EXPECT_EQ(request->request_id, "r1");
  EXPECT_EQ(request->spec.doe_size(), 6);
}

TEST(ReadSubmitDocument, UnknownFieldsOfTheWrapperAndOfItsSpecAreNamed) {
  auto outer = ReadSubmitDocument(R"({"spec": {}, "colour": "red"})", "s.json");
  ASSERT_FALSE(outer.ok());
  EXPECT_THAT(outer.status().message(), HasSubstr("colour"));
  auto inner = ReadSubmitDocument(R"({"spec": {"doe": {"size": 8}}})", "s.json");
  ASSERT_FALSE(inner.ok());
  EXPECT_THAT(inner.status().message(), HasSubstr("doe"));
  auto bad_cycle = ReadSubmitDocument(R"({"spec": {"cycles": [{"name": "/tmp/x.csv"}]}})", "s.json");
  ASSERT_FALSE(bad_cycle.ok());
  EXPECT_THAT(bad_cycle.status().message(), HasSubstr("s.json: spec"));
}

TEST(ReadSpecForService, ErrorsNameTheFieldAndTheFile) {
  // An unknown field (the old engine-JSON "doe" object) is a named error, never ignored.
  auto unknown = ReadSpecForService(R"({"doe":{"size":8}})", "spec.json");
  ASSERT_FALSE(unknown.ok());
  EXPECT_THAT(unknown.status(), StatusIs(StatusCode::kInvalidArgument));
  EXPECT_THAT(unknown.status().message(), HasSubstr("spec.json"));
  EXPECT_THAT(unknown.status().message(), HasSubstr("doe"));
  // Bad JSON, a bad value, a cycle path.
  EXPECT_FALSE(ReadSpecForService("{", "spec.json").ok());
  auto bad = ReadSpecForService(R"({"doeSize":1})", "spec.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.status().message(), StartsWith("spec.json: "));
  auto path = ReadSpecForService(R"({"cycles":[{"name":"/tmp/x.csv"}]})", "spec.json");
  ASSERT_FALSE(path.ok());
  EXPECT_THAT(path.status().message(), HasSubstr("upload-cycle"));
}

// The "spec" object that `hevsize status ID --json` prints is accepted by
// `hevsize submit` and gives the same spec back.
TEST(ReadSpecForService, RoundTripOfTheStatusJsonSpec) {
  engine::StudySpec e;
  e.name = "round-trip";
  e.doe_size = 12;
  e.seed = 9007199254740992ull;  // 2^53: a 64-bit integer, a string in proto3 JSON
  e.xtol = 1e-4;
  e.cycles = {{"builtin", 1}, {"cwtvc", 2.5}};
  v1::Study study;
  study.set_id("st-1");
  study.set_state(v1::STUDY_STATE_SUCCEEDED);
  *study.mutable_spec() = api::StudySpecToProto(e);
  const std::string status_json = api::MessageToJsonText(study);
  StatusOr<Json> j = ParseJson(status_json, "status --json");
  ASSERT_TRUE(j.ok()) << j.status().ToString();
  ASSERT_TRUE(j->Contains("spec"));
  const std::string spec_text = (*j)["spec"].Pretty();
  auto back = ReadSpecForService(spec_text, "spec.json");
  ASSERT_TRUE(back.ok()) << back.status().ToString() << "\n" << spec_text;
  EXPECT_EQ(back->SerializeAsString(), study.spec().SerializeAsString()) << spec_text;
  EXPECT_EQ(back->seed(), 9007199254740992ull);
  EXPECT_THAT(spec_text, HasSubstr("\"9007199254740992\""));
}

}  // namespace
}  // namespace hevsize::client
