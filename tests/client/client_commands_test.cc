// Copyright 2026 The hevsize Authors.
//
// Unit tests of the client's pure parts: no server, no network.
#include "client/client_commands.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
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
  EXPECT_THAT(kUsage, HasSubstr("exit codes:"));
  for (const char* line : {"  0  ok", "  2  bad local input", "  3  the watched study", "  4  the server answered",
                           "  5  the server cannot be reached"}) {
    EXPECT_THAT(kUsage, HasSubstr(line));
  }
}

TEST(GrpcCodeName, CanonicalNames) {
  EXPECT_EQ(GrpcCodeName(grpc::StatusCode::INVALID_ARGUMENT), "INVALID_ARGUMENT");
  EXPECT_EQ(GrpcCodeName(grpc::StatusCode::FAILED_PRECONDITION), "FAILED_PRECONDITION");
  EXPECT_EQ(GrpcCodeName(grpc::StatusCode::UNAUTHENTICATED), "UNAUTHENTICATED");
  EXPECT_EQ(GrpcCodeName(static_cast<grpc::StatusCode>(42)), "CODE_42");
}

TEST(FormatRpcError, OneLineWithCodeAndMessage) {
  EXPECT_EQ(FormatRpcError(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                                        "spec.variables[0].lower = 0.2 is below the model bound 0.3")),
            "hevsize: INVALID_ARGUMENT: spec.variables[0].lower = 0.2 is below the model bound 0.3");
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

// ---------------------------------------------------------------------------
// Argument parsing

TEST(ParseInvocation, GlobalFlagsBeforeOrAfterTheCommand) {
  auto a = ParseInvocation({"--server", "h:1", "--json", "status", "s1"}, nullptr);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_EQ(a->command, "status");
  EXPECT_EQ(a->server, "h:1");
  EXPECT_TRUE(a->json);
  ASSERT_EQ(a->flags.positional().size(), 1u);
  EXPECT_EQ(a->flags.positional()[0], "s1");

  auto b = ParseInvocation({"status", "s1", "--server=h:2", "--json", "--timeout", "2.5"}, nullptr);
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  EXPECT_EQ(b->server, "h:2");
  EXPECT_TRUE(b->json);
  EXPECT_DOUBLE_EQ(b->timeout_s, 2.5);
}

TEST(ParseInvocation, ServerFromEnvironmentThenDefault) {
  auto env = ParseInvocation({"cycles"}, "env:7");
  ASSERT_TRUE(env.ok());
  EXPECT_EQ(env->server, "env:7");
  auto flag_wins = ParseInvocation({"cycles", "--server", "flag:8"}, "env:7");
  ASSERT_TRUE(flag_wins.ok());
  EXPECT_EQ(flag_wins->server, "flag:8");
  auto dflt = ParseInvocation({"cycles"}, "");
  ASSERT_TRUE(dflt.ok());
  EXPECT_EQ(dflt->server, "127.0.0.1:50051");
  EXPECT_DOUBLE_EQ(dflt->timeout_s, 30);
  EXPECT_FALSE(dflt->json);
}

TEST(ParseInvocation, CommandFlagsAndRepeats) {
  auto e = ParseInvocation({"evaluate", "--design", "paper-optimum", "--cycle", "builtin", "--cycle=cwtvc:2",
                            "--soc-step", "0.005", "--trajectory", "t.csv"},
                           nullptr);
  ASSERT_TRUE(e.ok()) << e.status().ToString();
  EXPECT_EQ(e->flags.Get("design"), "paper-optimum");
  EXPECT_EQ(e->flags.All("cycle"), (std::vector<std::string>{"builtin", "cwtvc:2"}));
  EXPECT_EQ(e->flags.Get("trajectory"), "t.csv");

  auto s = ParseInvocation({"submit", "spec.json", "--watch", "--request-id", "r1"}, nullptr);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_TRUE(s->flags.Has("watch"));
  EXPECT_EQ(s->flags.Get("request-id"), "r1");
}

TEST(ParseInvocation, ExportJsonIsTheGlobalFlag) {
  auto e = ParseInvocation({"export", "s1", "--json", "--out", "x.json"}, nullptr);
  ASSERT_TRUE(e.ok()) << e.status().ToString();
  EXPECT_TRUE(e->json);
  EXPECT_FALSE(e->flags.Has("csv"));
  auto c = ParseInvocation({"export", "s1", "--csv"}, nullptr);
  ASSERT_TRUE(c.ok());
  EXPECT_TRUE(c->flags.Has("csv"));
}

TEST(ParseInvocation, Help) {
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {"--help"}, {"help"}, {"-h"}, {"submit", "--help"}, {"status", "-h"}, {"--json", "help"}}) {
    auto h = ParseInvocation(args, nullptr);
    ASSERT_TRUE(h.ok()) << args[0] << ": " << h.status().ToString();
    EXPECT_TRUE(h->help) << args[0];
  }
}

TEST(ParseInvocation, ErrorsNameTheProblem) {
  auto expect_error = [](const std::vector<std::string>& args, const std::string& part) {
    auto r = ParseInvocation(args, nullptr);
    ASSERT_FALSE(r.ok()) << "accepted: " << ::testing::PrintToString(args);
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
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
  expect_error({"cycles", "--server"}, "needs a value");
  expect_error({"--server"}, "needs a value");
  expect_error({"cycles", "--timeout", "0"}, "--timeout");
  expect_error({"cycles", "--timeout", "abc"}, "--timeout");
  expect_error({"cycles", "--server", ""}, "--server is empty");
  expect_error({"list", "--all=1"}, "takes no value");
  expect_error({"evaluate", "--design", "a", "--design", "b"}, "given twice");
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

TEST(CheckSpecForService, RejectsCyclePathsAndWarnsAboutDroppedSettings) {
  engine::StudySpec spec;
  std::vector<std::string> warnings;
  EXPECT_TRUE(CheckSpecForService(spec, "spec.json", &warnings).ok());
  EXPECT_TRUE(warnings.empty());

  spec.cycles = {{"builtin", 1}, {"../shared/cycles/cwtvc.csv", 1}};
  const Status s = CheckSpecForService(spec, "spec.json", &warnings);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), StartsWith("spec.json: cycles[1].cycle = '../shared/cycles/cwtvc.csv'"));
  EXPECT_THAT(s.message(), HasSubstr("upload-cycle"));
  EXPECT_THAT(s.message(), HasSubstr("\"cwtvc\""));

  spec.cycles = {{"cwtvc", 1}};
  spec.xtol = 1e-4;
  spec.dp.threads = 8;  // a local choice: no warning
  warnings.clear();
  EXPECT_TRUE(CheckSpecForService(spec, "spec.json", &warnings).ok());
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_THAT(warnings[0], HasSubstr("optimizer.xtol = 1e-04 is not carried"));
}

// ---------------------------------------------------------------------------
// Progress line

v1::StudyProgress Progress(v1::StudyPhase phase, int iteration, int done, int planned) {
  v1::StudyProgress p;
  p.set_phase(phase);
  p.set_iteration(iteration);
  p.set_done(done);
  p.set_planned(planned);
  p.set_elapsed_s(62);
  p.set_remaining_s(192);
  return p;
}

TEST(FormatDuration, Units) {
  EXPECT_EQ(FormatDuration(0), "0s");
  EXPECT_EQ(FormatDuration(42.4), "42s");
  EXPECT_EQ(FormatDuration(59.6), "1m00s");
  EXPECT_EQ(FormatDuration(192), "3m12s");
  EXPECT_EQ(FormatDuration(3725), "1h02m");
  EXPECT_EQ(FormatDuration(-1), "--");
  EXPECT_EQ(FormatDuration(std::nan("")), "--");
}

TEST(FormatProgressLine, DoeWithBest) {
  v1::StudyProgress p = Progress(v1::STUDY_PHASE_DOE, 0, 20, 40);
  p.set_has_best(true);
  p.set_best_l_per_100km(31.5234);
  EXPECT_EQ(FormatProgressLine(p, v1::STUDY_STATE_RUNNING),
            "DOE         [########--------]   20/40    best 31.523 L/100km  ETA 3m12s");
}

TEST(FormatProgressLine, OptimizerWithoutBestAndNothingDone) {
  EXPECT_EQ(FormatProgressLine(Progress(v1::STUDY_PHASE_OPTIMIZER, 3, 130, 600), v1::STUDY_STATE_RUNNING),
            "optimizer 3 [###-------------]  130/600   best --  ETA 3m12s");
  EXPECT_EQ(FormatProgressLine(Progress(v1::STUDY_PHASE_BASELINE, 0, 0, 0), v1::STUDY_STATE_RUNNING),
            "baseline    [----------------]    0/0     best --  ETA --");
}

TEST(FormatProgressLine, QueuedFinishedAndOverfull) {
  EXPECT_EQ(FormatProgressLine(Progress(v1::STUDY_PHASE_UNSPECIFIED, 0, 0, 0), v1::STUDY_STATE_QUEUED), "queued");
  v1::StudyProgress p = Progress(v1::STUDY_PHASE_FINAL_CHECK, 7, 130, 130);
  p.set_has_best(true);
  p.set_best_l_per_100km(28.9);
  EXPECT_EQ(FormatProgressLine(p, v1::STUDY_STATE_SUCCEEDED),
            "SUCCEEDED   [################]  130/130   best 28.900 L/100km  in 1m02s");
  // The optimizer's plan is an upper bound; more done than planned fills the bar.
  const std::string over = FormatProgressLine(Progress(v1::STUDY_PHASE_OPTIMIZER, 12, 700, 600), v1::STUDY_STATE_RUNNING);
  EXPECT_THAT(over, HasSubstr("[################]  700/600"));
}

TEST(FormatProgressLine, FitsEightyColumns) {
  v1::StudyProgress p = Progress(v1::STUDY_PHASE_OPTIMIZER, 999, 99999, 99999);
  p.set_has_best(true);
  p.set_best_l_per_100km(123.456);
  p.set_remaining_s(100 * 3600);
  EXPECT_LE(FormatProgressLine(p, v1::STUDY_STATE_RUNNING).size(), 80u);
}

// ---------------------------------------------------------------------------
// CSV export

v1::ListEvaluationsResponse HandMadeResponse() {
  v1::ListEvaluationsResponse r;
  v1::DesignEvaluation* a = r.add_evaluations();
  a->set_key("ab12");
  a->set_status(v1::EVALUATION_STATUS_OPTIMAL);
  v1::DesignVariables* d = a->mutable_design();
  d->set_mot_tor(1.63);
  d->set_mot_spd(1);
  d->set_motorp(0.883);
  d->set_vdscale(1.05);
  d->set_sscale(1);
  d->set_bat_num(1.26);
  d->set_bat_ah(0.5);
  d->set_i0(3.3);
  a->set_l_per_100km(28.934);
  a->set_fuel_g(3571.25);
  a->set_cache_hit(true);
  a->set_compute_s(0.1);

  v1::DesignEvaluation* b = r.add_evaluations();
  b->set_key("cd34");
  b->set_status(v1::EVALUATION_STATUS_PERFORMANCE_INFEASIBLE);
  v1::DesignVariables* e = b->mutable_design();
  e->set_mot_tor(0.3);
  e->set_mot_spd(0.9);
  e->set_motorp(0.5);
  e->set_vdscale(0.7);
  e->set_sscale(0.9);
  e->set_bat_num(0.5);
  e->set_bat_ah(0.5);
  e->set_i0(2);
  b->set_message("top_speed_mph = 41.2 < 50, \"slow\"");
  b->set_compute_s(0.002);
  r.set_next_page_token("");
  return r;
}

TEST(EvaluationsToCsv, HeaderAndRows) {
  const std::string csv = EvaluationsToCsv(HandMadeResponse().evaluations());
  EXPECT_EQ(csv,
            "key,status,mot_tor,mot_spd,motorp,vdscale,sscale,bat_num,bat_ah,i0,l_per_100km,fuel_g,cache_hit,"
            "compute_s,message\n"
            "ab12,OPTIMAL,1.63,1,0.883,1.05,1,1.26,0.5,3.3,28.934,3571.25,true,0.1,\n"
            "cd34,PERFORMANCE_INFEASIBLE,0.3,0.9,0.5,0.7,0.9,0.5,0.5,2,,,false,0.002,"
            "\"top_speed_mph = 41.2 < 50, \"\"slow\"\"\"\n");
}

TEST(EvaluationsToCsv, EmptyIsTheHeaderOnly) {
  EXPECT_EQ(EvaluationsToCsv({}), EvaluationsCsvHeader());
  const std::string header = EvaluationsCsvHeader();
  EXPECT_EQ(std::count(header.begin(), header.end(), ','), 14);
}

TEST(EvaluationsToCsv, NumbersAreExact) {
  v1::DesignEvaluation e;
  e.set_status(v1::EVALUATION_STATUS_OPTIMAL);
  e.mutable_design()->set_mot_tor(0.1 + 0.2);  // 0.30000000000000004
  e.set_l_per_100km(1.0 / 3.0);
  const std::string row = EvaluationCsvRow(e);
  EXPECT_THAT(row, HasSubstr(",0.30000000000000004,"));
  EXPECT_THAT(row, HasSubstr(",0.3333333333333333,"));
}

TEST(TrajectoryCsv, HeaderAndOneRow) {
  v1::DesignEvaluation e;
  v1::TrajectoryPoint* t = e.add_trajectory();
  t->set_time_s(1);
  t->set_speed_mps(2.5);
  t->set_gear(3);
  t->set_soc(0.6);
  t->set_engine_speed_rad_s(100);
  t->set_engine_torque_nm(200);
  t->set_motor_torque_nm(-50);
  t->set_brake_torque_nm(0);
  t->set_battery_power_w(-1000);
  t->set_battery_current_a(-3.5);
  t->set_fuel_rate_g_s(1.25);
  EXPECT_EQ(TrajectoryCsv(e),
            "time_s,speed_mps,gear,soc,engine_speed_rad_s,engine_torque_nm,motor_torque_nm,brake_torque_nm,"
            "battery_power_w,battery_current_a,fuel_rate_g_s\n"
            "1,2.5,3,0.6,100,200,-50,0,-1000,-3.5,1.25\n");
}

// ---------------------------------------------------------------------------
// Text and JSON

TEST(StudyStatusText, RunningAndFinishedWithTable3) {
  v1::Study s;
  s.set_id("st-1");
  s.mutable_spec()->set_name("demo");
  s.set_state(v1::STUDY_STATE_RUNNING);
  *s.mutable_progress() = Progress(v1::STUDY_PHASE_OPTIMIZER, 3, 50, 600);
  s.mutable_progress()->set_cache_hits(7);
  std::string text = StudyStatusText(s);
  EXPECT_THAT(text, HasSubstr("study        st-1  (demo)\n"));
  EXPECT_THAT(text, HasSubstr("state        RUNNING\n"));
  EXPECT_THAT(text, HasSubstr("phase        OPTIMIZER, iteration 3\n"));
  EXPECT_THAT(text, HasSubstr("50 done of 600 planned (7 cache hits"));
  EXPECT_THAT(text, HasSubstr("ETA          3m12s\n"));
  EXPECT_THAT(text, ::testing::Not(HasSubstr("Table 3")));

  s.set_state(v1::STUDY_STATE_SUCCEEDED);
  s.set_termination(v1::STUDY_TERMINATION_CONVERGED);
  v1::DesignEvaluation* b = s.mutable_baseline();
  b->set_status(v1::EVALUATION_STATUS_OPTIMAL);
  b->mutable_design()->set_i0(4.769);
  b->set_fuel_g(4000);
  b->set_l_per_100km(32.5);
  v1::DesignEvaluation* o = s.mutable_optimum();
  o->set_status(v1::EVALUATION_STATUS_OPTIMAL);
  o->mutable_design()->set_i0(3.3);
  o->set_fuel_g(3600);
  o->set_l_per_100km(29.25);
  s.set_improvement_percent(10);
  text = StudyStatusText(s);
  EXPECT_THAT(text, HasSubstr("termination  CONVERGED\n"));
  EXPECT_THAT(text, ::testing::Not(HasSubstr("ETA")));
  EXPECT_THAT(text, HasSubstr("Table 3"));
  EXPECT_THAT(text, HasSubstr("  i0                       4.769       3.300\n"));
  EXPECT_THAT(text, HasSubstr("  fuel [g]                4000.0      3600.0\n"));
  EXPECT_THAT(text, HasSubstr("  fuel [L/100 km]         32.500      29.250\n"));
  EXPECT_THAT(text, HasSubstr("  improvement [%]                      10.00\n"));
}

TEST(EvaluationText, ConstraintsAndUnreachable) {
  v1::DesignEvaluation e = HandMadeResponse().evaluations(0);
  v1::ConstraintValue* c = e.add_constraints();
  c->set_name("accel_0_50mph_s");
  c->set_unit("s");
  c->set_value(1e300);
  c->set_bound(45);
  c->set_ok(false);
  const std::string text = EvaluationText(e);
  EXPECT_THAT(text, HasSubstr("status       OPTIMAL\n"));
  EXPECT_THAT(text, HasSubstr("fuel         28.934 L/100 km, 3571.2 g\n"));
  EXPECT_THAT(text, HasSubstr("accel_0_50mph_s [s]"));
  EXPECT_THAT(text, HasSubstr("unreachable / 45"));
  EXPECT_THAT(text, HasSubstr("VIOLATED"));
  EXPECT_THAT(text, HasSubstr("cache hit    yes\n"));
}

TEST(ToJson, ProtoFieldNamesAndDefaults) {
  v1::Study s;
  s.set_id("st-1");
  s.set_state(v1::STUDY_STATE_QUEUED);
  s.mutable_progress()->set_last_sequence(5);
  const std::string j = ToJson(s, /*pretty=*/false);
  EXPECT_THAT(j, HasSubstr("\"id\":\"st-1\""));
  EXPECT_THAT(j, HasSubstr("\"state\":\"STUDY_STATE_QUEUED\""));
  EXPECT_THAT(j, HasSubstr("\"last_sequence\":\"5\""));       // proto name, int64 as a string
  EXPECT_THAT(j, HasSubstr("\"improvement_percent\":0"));    // primitives always printed
  EXPECT_THAT(j, HasSubstr("\"request_id\":\"\""));
}

TEST(StateNames, StripPrefixes) {
  EXPECT_EQ(StateName(v1::STUDY_STATE_CANCELLED), "CANCELLED");
  EXPECT_EQ(PhaseName(v1::STUDY_PHASE_FINAL_CHECK), "FINAL_CHECK");
  EXPECT_EQ(EvaluationStatusName(v1::EVALUATION_STATUS_DP_INFEASIBLE), "DP_INFEASIBLE");
  EXPECT_EQ(StateName(static_cast<v1::StudyState>(77)), "77");
}

TEST(CompactDesign, FourSignificantDigits) {
  auto d = ParseDesign("paper-optimum");
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(CompactDesign(*d), "mot_tor=1.63,mot_spd=1,motorp=0.883,vdscale=1.05,sscale=1,bat_num=1.26,bat_ah=0.5,i0=3.3");
}

// ---------------------------------------------------------------------------
// Watch reconnect loop, with a scripted server and a fake clock

v1::StudyEvent Event(int64_t seq, v1::StudyEvent::Type type = v1::StudyEvent::TYPE_EVALUATION,
                     v1::StudyState state = v1::STUDY_STATE_UNSPECIFIED) {
  v1::StudyEvent e;
  e.set_sequence(seq);
  e.set_type(type);
  e.set_state(state);
  return e;
}

struct FakeClock {
  double t = 0;
  std::vector<double> sleeps;
  std::function<double()> now() {
    return [this] { return t; };
  }
  std::function<void(double)> sleep() {
    return [this](double s) {
      sleeps.push_back(s);
      t += s;
    };
  }
};

// A server that answers each attempt with a scripted list of events (taken
// after the requested sequence, as a real one does, unless `replay_all`) and
// then a status.
struct ScriptedStream {
  std::vector<v1::StudyEvent> events;
  grpc::Status end;
  bool replay_all = false;  // misbehave: re-send from the start
};

TEST(RunWatchLoop, ResumesFromTheLastSequenceWithoutDuplicates) {
  FakeClock clock;
  std::vector<ScriptedStream> script = {
      {{Event(1), Event(2), Event(3)}, grpc::Status(grpc::StatusCode::UNAVAILABLE, "gone")},
      {{Event(1), Event(2), Event(3), Event(4)}, grpc::Status::OK, /*replay_all=*/true},  // dropped, re-sends
      {{}, grpc::Status(grpc::StatusCode::UNAVAILABLE, "still down")},
      {{Event(5), Event(6, v1::StudyEvent::TYPE_FINISHED, v1::STUDY_STATE_SUCCEEDED)}, grpc::Status::OK},
  };
  std::vector<int64_t> asked;
  size_t next = 0;
  const WatchAttempt attempt = [&](int64_t after, const std::function<void(const v1::StudyEvent&)>& on_event) {
    asked.push_back(after);
    const ScriptedStream& s = script.at(next++);
    for (const v1::StudyEvent& e : s.events) {
      if (s.replay_all || e.sequence() > after) on_event(e);
    }
    return s.end;
  };
  std::vector<int64_t> shown;
  std::vector<int64_t> notices;
  const WatchOutcome o = RunWatchLoop(
      attempt, WatchPolicy{}, [&](const v1::StudyEvent& e) { shown.push_back(e.sequence()); }, clock.now(),
      clock.sleep(), [&](const grpc::Status&, int64_t after, double) { notices.push_back(after); });
  EXPECT_TRUE(o.finished);
  EXPECT_EQ(o.state, v1::STUDY_STATE_SUCCEEDED);
  EXPECT_EQ(o.last_sequence, 6);
  EXPECT_EQ(o.attempts, 4);
  EXPECT_TRUE(o.error.ok());
  EXPECT_EQ(shown, (std::vector<int64_t>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(asked, (std::vector<int64_t>{0, 3, 4, 4}));
  EXPECT_EQ(notices, (std::vector<int64_t>{3, 4, 4}));
  // Every stream brought a new event except the third: the backoff restarts
  // at 0.2 s after progress and doubles without it.
  EXPECT_EQ(clock.sleeps, (std::vector<double>{0.2, 0.2, 0.4}));
}

TEST(RunWatchLoop, BackoffDoublesToFiveSecondsAndGivesUpAfterSixty) {
  FakeClock clock;
  int attempts = 0;
  const WatchAttempt attempt = [&](int64_t, const std::function<void(const v1::StudyEvent&)>&) {
    ++attempts;
    return grpc::Status(grpc::StatusCode::UNAVAILABLE, "connection refused");
  };
  const WatchOutcome o = RunWatchLoop(attempt, WatchPolicy{}, [](const v1::StudyEvent&) {}, clock.now(), clock.sleep());
  EXPECT_FALSE(o.finished);
  EXPECT_TRUE(o.gave_up);
  EXPECT_EQ(o.error.error_code(), grpc::StatusCode::UNAVAILABLE);
  ASSERT_GE(clock.sleeps.size(), 7u);
  const std::vector<double> head(clock.sleeps.begin(), clock.sleeps.begin() + 7);
  EXPECT_EQ(head, (std::vector<double>{0.2, 0.4, 0.8, 1.6, 3.2, 5, 5}));
  EXPECT_DOUBLE_EQ(clock.t, 60);  // the last wait is cut to end exactly at the limit
  EXPECT_EQ(attempts, static_cast<int>(clock.sleeps.size()) + 1);
  for (double s : clock.sleeps) EXPECT_LE(s, 5);
}

TEST(RunWatchLoop, ProgressResetsTheGiveUpClock) {
  FakeClock clock;
  int64_t seq = 0;
  int attempts = 0;
  // Each stream delivers one event after 50 s and then drops: never 60 s
  // without progress, so it keeps going until the study finishes.
  const WatchAttempt attempt = [&](int64_t after, const std::function<void(const v1::StudyEvent&)>& on_event) {
    EXPECT_EQ(after, seq);
    ++attempts;
    clock.t += 50;
    ++seq;
    on_event(attempts == 5 ? Event(seq, v1::StudyEvent::TYPE_FINISHED, v1::STUDY_STATE_FAILED) : Event(seq));
    clock.t += 5;
    return grpc::Status(grpc::StatusCode::UNAVAILABLE, "");
  };
  const WatchOutcome o = RunWatchLoop(attempt, WatchPolicy{}, [](const v1::StudyEvent&) {}, clock.now(), clock.sleep());
  EXPECT_TRUE(o.finished);
  EXPECT_FALSE(o.gave_up);
  EXPECT_EQ(o.state, v1::STUDY_STATE_FAILED);
  EXPECT_EQ(attempts, 5);
}

TEST(RunWatchLoop, StopsAtOnceOnAnAnswer) {
  FakeClock clock;
  const WatchAttempt attempt = [&](int64_t, const std::function<void(const v1::StudyEvent&)>&) {
    return grpc::Status(grpc::StatusCode::NOT_FOUND, "study st-9 does not exist");
  };
  const WatchOutcome o = RunWatchLoop(attempt, WatchPolicy{}, [](const v1::StudyEvent&) {}, clock.now(), clock.sleep());
  EXPECT_FALSE(o.finished);
  EXPECT_FALSE(o.gave_up);
  EXPECT_EQ(o.attempts, 1);
  EXPECT_EQ(o.error.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_TRUE(clock.sleeps.empty());
}

TEST(RunWatchLoop, IgnoresEventsAfterFinished) {
  FakeClock clock;
  const WatchAttempt attempt = [&](int64_t, const std::function<void(const v1::StudyEvent&)>& on_event) {
    on_event(Event(1, v1::StudyEvent::TYPE_FINISHED, v1::STUDY_STATE_CANCELLED));
    on_event(Event(2));
    return grpc::Status(grpc::StatusCode::CANCELLED, "");  // the client cancels after FINISHED
  };
  int shown = 0;
  const WatchOutcome o = RunWatchLoop(attempt, WatchPolicy{}, [&](const v1::StudyEvent&) { ++shown; }, clock.now(),
                                      clock.sleep());
  EXPECT_TRUE(o.finished);
  EXPECT_EQ(o.state, v1::STUDY_STATE_CANCELLED);
  EXPECT_EQ(shown, 1);
  EXPECT_TRUE(o.error.ok());
}

}  // namespace
}  // namespace hevsize::client
