// Copyright 2026 The hevsize Authors.
//
// End-to-end tests of the hevsize binary against a real hevsize-server: the
// proto3 JSON round trip of a study spec (status --json -> submit).
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/common/format.h"
#include "engine/common/json.h"
#include "tests/server/server_process.h"
#include "tests/server/test_certificates.h"
#include "tests/test_support.h"

namespace hevsize {
namespace {

using ::hevsize::testing::MakeTempDir;
using ::hevsize::testing::WriteFile;
using ::hevsize::testing::RunCommand;
using ::hevsize::testing::ServerProcess;
using ::testing::HasSubstr;
using ::testing::Not;


class HevsizeClientTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeTempDir();
    server_ = std::make_unique<ServerProcess>(dir_);
    ASSERT_TRUE(server_->Start()) << server_->log();
  }

  // Runs `hevsize --server ADDR <args>`; stdout in *out (stderr too when `merge`).
  int Client(const std::string& args, std::string* out, bool merge = false) {
    return RunCommand(std::string(HEVSIZE_CLIENT_BIN) + " --server " + server_->address() + " " + args, out, merge);
  }

  std::string FirstLine(const std::string& s) { return s.substr(0, s.find('\n')); }

  std::string dir_;
  std::unique_ptr<ServerProcess> server_;
};

TEST_F(HevsizeClientTest, StatusJsonSpecIsAcceptedBySubmit) {
  // grpcurl-style proto3 JSON (lowerCamelCase), a small study on the built-in cycle.
  const std::string spec =
      WriteFile(dir_, "spec.json", R"({"name":"rt","cycles":[{"name":"builtin"}],"doeSize":8,"maxEvaluations":12})");
  std::string out;
  ASSERT_EQ(Client("submit " + spec + " --watch", &out), 0) << out;
  const std::string id = FirstLine(out);
  ASSERT_FALSE(id.empty());

  ASSERT_EQ(Client("status " + id + " --json", &out), 0) << out;
  StatusOr<Json> status = ParseJson(out, "status --json");
  ASSERT_TRUE(status.ok()) << status.status().ToString() << "\n" << out;
  ASSERT_TRUE(status->Contains("spec"));
  EXPECT_EQ((*status)["state"].string(), "STUDY_STATE_SUCCEEDED");
  const Json& printed = (*status)["spec"];
  EXPECT_EQ(printed["doeSize"].number(), 8);

  // The printed spec (every default filled in) goes back in unchanged.
  const std::string again = WriteFile(dir_, "again.json", printed.Pretty());
  ASSERT_EQ(Client("submit " + again + " --watch", &out), 0) << out;
  const std::string id2 = FirstLine(out);
  ASSERT_NE(id2, id);
  ASSERT_EQ(Client("--json status " + id2, &out), 0) << out;
  StatusOr<Json> status2 = ParseJson(out, "status --json");
  ASSERT_TRUE(status2.ok()) << out;
  EXPECT_EQ((*status2)["spec"].Dump(), printed.Dump());
  // Same spec: the same optimum, bit for bit (now from the cache).
  const Json& o1 = (*status)["optimum"];
  const Json& o2 = (*status2)["optimum"];
  EXPECT_EQ(o2["design"].Dump(), o1["design"].Dump());
  EXPECT_EQ(o2["fuelG"].number(), o1["fuelG"].number());
  EXPECT_EQ(o2["lPer100km"].number(), o1["lPer100km"].number());
  EXPECT_TRUE(o2["cacheHit"].boolean());

  // The whole `status --json` document, edited in nothing, is accepted too:
  // its requestId makes the submit idempotent, so it is the same study.
  ASSERT_EQ(Client("status " + id + " --json", &out), 0) << out;
  const std::string whole = WriteFile(dir_, "status.json", out);
  ASSERT_EQ(Client("submit " + whole + " --json", &out), 0) << out;
  StatusOr<Json> same = ParseJson(out, "submit --json");
  ASSERT_TRUE(same.ok()) << out;
  EXPECT_EQ((*same)["id"].string(), id);
}

// A PARETO study through the server, watched to the end by the
// client, has the front of the offline tool on the same spec, bit for bit
// (both print doubles shortest-round-trip, so equal text is equal bits).
TEST_F(HevsizeClientTest, ParetoStudyThroughTheServerEqualsTheOfflineFront) {
  // Small: two free variables, a coarse DP grid, four epsilon points.
  const std::string spec = WriteFile(dir_, "pareto.json", R"({
    "name": "pareto-small", "kind": "STUDY_KIND_PARETO", "cycles": [{"name": "builtin"}],
    "variables": [{"name": "mot_tor", "fixed": true}, {"name": "mot_spd", "fixed": true},
                  {"name": "vdscale", "fixed": true}, {"name": "sscale", "fixed": true},
                  {"name": "bat_num", "fixed": true}, {"name": "i0", "fixed": true}],
    "doeSize": 4, "maxIterations": 4, "dp": {"socStep": 0.01},
    "pareto": {"points": 4, "maxIterationsPerPoint": 3}})");
  std::string out;
  ASSERT_EQ(Client("submit " + spec + " --watch", &out), 0) << out;
  const std::string id = FirstLine(out);
  EXPECT_THAT(out, HasSubstr("Pareto front")) << "the watch ends with the front";
  EXPECT_THAT(out, HasSubstr("<- TCO optimum"));
  ASSERT_EQ(Client("status " + id + " --json", &out), 0) << out;
  StatusOr<Json> status = ParseJson(out, "status --json");
  ASSERT_TRUE(status.ok()) << status.status().ToString() << "\n" << out;
  EXPECT_EQ((*status)["state"].string(), "STUDY_STATE_SUCCEEDED") << out;
  const Json& pareto = (*status)["result"]["pareto"];
  ASSERT_TRUE(pareto["ok"].boolean()) << out;
  const Json& served = pareto["front"];

  const Json offline = testing::RunEngineJson("pareto --spec " + spec + " --threads 2 --json --quiet");
  const Json& front = offline["front"];
  ASSERT_GE(front.size(), 2u) << offline.Pretty();
  ASSERT_EQ(served.size(), front.size()) << pareto.Pretty() << "\n" << offline.Pretty();
  static const char* kVariables[] = {"mot_tor", "mot_spd", "motorp", "vdscale", "sscale", "bat_num", "bat_ah", "i0"};
  static const char* kJsonNames[] = {"motTor", "motSpd", "motorp", "vdscale", "sscale", "batNum", "batAh", "i0"};
  int tco_marks = 0;
  for (size_t i = 0; i < front.size(); ++i) {
    const Json& a = served[i];
    const Json& b = front[i];
    SCOPED_TRACE("front point " + std::to_string(i));
    for (int v = 0; v < 8; ++v) {
      // proto3 JSON leaves a field out when it is 0; no design variable is 0.
      EXPECT_EQ(a["design"][kJsonNames[v]].number(), b["design"][kVariables[v]].number()) << kVariables[v];
    }
    EXPECT_EQ(a["lPer100km"].number(), b["l_per_100km"].number());
    EXPECT_EQ(a["retailCostUsd"].number(), b["retail_cost_usd"].number());
    EXPECT_EQ(a["tcoUsd"].number(), b["tco_usd"].number());
    EXPECT_EQ(a["fuelG"].number(), b["fuel_g"].number());
    EXPECT_TRUE(a["feasible"].boolean());
    EXPECT_TRUE(b["feasible"].boolean());
    const bool marked = a.Contains("tcoOptimal") && a["tcoOptimal"].boolean();
    EXPECT_EQ(marked, b["tco_optimal"].boolean());
    tco_marks += marked;
    if (i > 0) {  // non-dominated, by increasing cost
      EXPECT_GT(a["retailCostUsd"].number(), served[i - 1]["retailCostUsd"].number());
      EXPECT_LT(a["lPer100km"].number(), served[i - 1]["lPer100km"].number());
    }
  }
  EXPECT_EQ(tco_marks, 1);
  // Evaluating a sweep design runs its DP again with the grid error
  // estimate (EvaluateDesign's own key): the same fuel and cost,
  // and a repeat of that evaluation is a cache hit.
  const Json& d = served[0]["design"];
  std::string design = "--design ";
  for (int v = 0; v < 8; ++v) {
    design += std::string(kVariables[v]) + "=" + ShortestDouble(d[kJsonNames[v]].number()) + ",";
  }
  design.pop_back();
  ASSERT_EQ(Client("evaluate " + design + " --soc-step 0.01 --json", &out), 0) << out;
  StatusOr<Json> e = ParseJson(out, "evaluate --json");
  ASSERT_TRUE(e.ok()) << out;
  EXPECT_TRUE((*e)["cacheHit"].boolean()) << out;
  EXPECT_EQ((*e)["lPer100km"].number(), served[0]["lPer100km"].number());
  EXPECT_EQ((*e)["cost"]["retailUsd"].number(), served[0]["retailCostUsd"].number());

  // Its report has the front: one point per front design, the
  // least-TCO design marked.
  ASSERT_EQ(Client("report " + id + " --out " + dir_ + "/pareto-report --no-trajectories", &out, true), 0) << out;
  std::ifstream f(dir_ + "/pareto-report/pareto-front.svg");
  const std::string svg((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  EXPECT_EQ(testing::CountSubstring(svg, "<circle class=\"pt\""), static_cast<int>(served.size())) << svg;
  EXPECT_EQ(testing::CountSubstring(svg, "class=\"marker optimum\""), 1);
}

// `submit A --request-id rq-1` then `submit B --request-id rq-1`: B is not
// silently answered with A's study; the second submit fails naming A's study,
// and A again is A's study.
TEST_F(HevsizeClientTest, ARequestIdReusedForAnotherSpecIsAnErrorNamingTheFirstStudy) {
  const std::string a =
      WriteFile(dir_, "a.json", R"({"name":"a","cycles":[{"name":"builtin"}],"doeSize":8,"maxEvaluations":12})");
  const std::string b = WriteFile(
      dir_, "b.json", R"({"name":"a","cycles":[{"name":"builtin"}],"doeSize":8,"maxEvaluations":12,"seed":"2"})");
  std::string out;
  ASSERT_EQ(Client("submit " + a + " --request-id rq-1", &out), 0) << out;
  const std::string id = FirstLine(out);
  ASSERT_FALSE(id.empty());
  EXPECT_EQ(Client("submit " + b + " --request-id rq-1", &out, /*merge=*/true), 4) << out;  // kExitServerError
  EXPECT_THAT(out, HasSubstr("request_id 'rq-1' was used for study '" + id +
                             "' with a different spec; use a new request id"));
  ASSERT_EQ(Client("submit " + a + " --request-id rq-1", &out), 0) << out;
  EXPECT_EQ(FirstLine(out), id);
}

// The plausibility rules at upload, end to end (client -> server -> registry):
// an idle cycle (601 samples at 0 m/s, 0 m) and a file in km/h (a ramp of
// 1 "m/s" per second to 60, i.e. 0 … 216 km/h written as m/s; the first
// speed above 150 km/h = 41.67 m/s is 42 at t = 42 s, line 44) are refused,
// exit 4 with the rule and the fix; a valid cycle that is 96 % idle is
// uploaded, exit 0, with its warning on stderr.
TEST_F(HevsizeClientTest, UploadCycleRefusesAnIdleCycleAndAKmhFileByName) {
  std::string idle = "time_s,speed_mps\n", kmh = "time_s,speed_mps\n", parked = "time_s,speed_mps\n";
  for (int t = 0; t <= 600; ++t) idle += std::to_string(t) + ",0\n";
  for (int t = 0; t <= 60; ++t) kmh += std::to_string(t) + "," + std::to_string(t) + "\n";
  for (int t = 0; t < 1000; ++t) parked += std::to_string(t) + (t < 960 ? ",0\n" : ",5\n");
  std::string out;
  EXPECT_EQ(Client("upload-cycle " + WriteFile(dir_, "idle.csv", idle), &out, /*merge=*/true), 4) << out;
  EXPECT_EQ(out,
            "hevsize: INVALID_ARGUMENT: idle: distance 0 m over 600 s (601 samples, 100 % idle) is below the 100 m "
            "minimum: fuel per distance is undefined for a cycle that barely moves; use a cycle that drives (or "
            "check the speed column)\n");
  EXPECT_EQ(Client("upload-cycle " + WriteFile(dir_, "kmh.csv", kmh), &out, /*merge=*/true), 4) << out;
  EXPECT_EQ(out,
            "hevsize: INVALID_ARGUMENT: kmh:44: speed 42 m/s (151.2 km/h) is above 150 km/h (41.6667 m/s), faster "
            "than any truck: is the file in km/h? divide the speed column by 3.6 (from mph: multiply by 0.44704)\n");
  ASSERT_EQ(Client("cycles", &out), 0) << out;
  EXPECT_THAT(out, Not(HasSubstr("idle")));
  EXPECT_THAT(out, Not(HasSubstr("kmh")));

  std::string err;
  ASSERT_EQ(Client("upload-cycle " + WriteFile(dir_, "parked.csv", parked) + " 2>&1 >/dev/null", &err), 0) << err;
  EXPECT_THAT(err, HasSubstr("hevsize: warning: cycle parked: idle share 96 % is above 95 %"));
  EXPECT_THAT(err, HasSubstr("hevsize: warning: cycle parked: acceleration of 5 m/s^2 is above 3 m/s^2"));
  ASSERT_EQ(Client("upload-cycle --json " + dir_ + "/parked.csv", &out), 0) << out;
  StatusOr<Json> j = ParseJson(out, "upload-cycle --json");
  ASSERT_TRUE(j.ok()) << out;
  ASSERT_TRUE(j->Contains("warnings")) << out;
  EXPECT_EQ((*j)["warnings"].size(), 2u) << out;
}

TEST_F(HevsizeClientTest, OldSpecFormatIsANamedError) {
  const std::string old = WriteFile(dir_, "old.json", R"({"name":"x","doe":{"size":8}})");
  std::string err;
  EXPECT_EQ(Client("submit " + old + " 2>&1 >/dev/null", &err), 2) << err;
  EXPECT_THAT(err, HasSubstr(old));
  EXPECT_THAT(err, HasSubstr("doe"));
}

TEST_F(HevsizeClientTest, InfoShowsTheServersVersionAndModel) {
  std::string out;
  ASSERT_EQ(Client("info", &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("version               0.1.0"));
  EXPECT_THAT(out, HasSubstr("hevsize-2027"));
  ASSERT_EQ(Client("info --json", &out), 0) << out;
  StatusOr<Json> info = ParseJson(out, "info --json");
  ASSERT_TRUE(info.ok()) << out;
  EXPECT_EQ((*info)["modelFingerprint"].string().size(), 64u);
}

TEST_F(HevsizeClientTest, VersionAndHelpNeedNoServer) {
  std::string out;
  EXPECT_EQ(RunCommand(std::string(HEVSIZE_CLIENT_BIN) + " --version", &out), 0);
  EXPECT_EQ(out, "hevsize 0.1.0\n");
  EXPECT_EQ(RunCommand(std::string(HEVSIZE_CLIENT_BIN) + " submit --help", &out), 0);
  EXPECT_THAT(out, HasSubstr("Usage: hevsize submit"));
}

// TLS and tokens end to end: the server with --tls-cert/--tls-key and
// --tokens, the client with --tls-ca and the token from HEVSIZE_TOKEN or
// --token-file (tokens "hello" and "world", whose SHA-256 the file holds).
TEST(HevsizeSecureClientTest, TlsAndTokensFromTheEnvironmentOrAFile) {
  const std::string dir = MakeTempDir();
  testing::TestCa ca("client test CA");
  const testing::PemPair pair = ca.Issue("server", /*server=*/true);
  const std::string cert = WriteFile(dir, "server.pem", pair.cert);
  const std::string key = WriteFile(dir, "server.key", pair.key);
  const std::string ca_file = WriteFile(dir, "ca.pem", ca.cert_pem());
  const std::string tokens = WriteFile(
      dir, "tokens",
      "alice submitter 2cf24dba5fb0a30e26e83b2ac5b9e29e1b161e5c1fa7425e73043362938b9824\n"
      "viewer reader 486ea46224d1bb4fb680f34f7c9ad96a8f24ec88be73ea8e5a6c65260e9cb8a7\n");
  ServerProcess server(dir, {"--tls-cert", cert, "--tls-key", key, "--tokens", tokens});
  grpc::SslCredentialsOptions tls;
  tls.pem_root_certs = ca.cert_pem();
  server.set_channel_credentials(grpc::SslCredentials(tls));
  ASSERT_TRUE(server.Start()) << server.log();
  const std::string client =
      std::string(HEVSIZE_CLIENT_BIN) + " --server " + server.address() + " --tls-ca " + ca_file + " ";
  std::string out;
  EXPECT_EQ(RunCommand("env -u HEVSIZE_TOKEN " + client + "info", &out, true), 4) << out;
  EXPECT_THAT(out, HasSubstr("hevsize: UNAUTHENTICATED: missing bearer token")) << out;
  EXPECT_EQ(RunCommand("HEVSIZE_TOKEN=world " + client + "info", &out, true), 0) << out;
  EXPECT_THAT(out, HasSubstr("hevsize-2027"));
  const std::string token_file = WriteFile(dir, "alice.token", "hello\n");
  EXPECT_EQ(RunCommand("env -u HEVSIZE_TOKEN " + client + "--token-file " + token_file + " cycles", &out, true), 0)
      << out;
  EXPECT_EQ(RunCommand("HEVSIZE_TOKEN=wrong-token " + client + "info", &out, true), 4) << out;
  EXPECT_THAT(out, HasSubstr("hevsize: UNAUTHENTICATED: unknown bearer token")) << out;
  EXPECT_THAT(out, ::testing::Not(HasSubstr("wrong-token"))) << "the token is never echoed";
  EXPECT_EQ(RunCommand("HEVSIZE_TOKEN=world " + client + "list --owner alice", &out, true), 0) << out;
  // Plaintext to the TLS port cannot connect (exit 5 after the retries).
  EXPECT_EQ(RunCommand("HEVSIZE_TOKEN=world " + std::string(HEVSIZE_CLIENT_BIN) + " --timeout 2 --server " +
                           server.address() + " info",
                       &out, true),
            5)
      << out;
  // Local input errors exit 2.
  EXPECT_EQ(RunCommand(client + "--token-file " + dir + "/missing info", &out, true), 2) << out;
  EXPECT_THAT(out, HasSubstr("hevsize: --token-file: cannot read the file")) << out;
  EXPECT_EQ(RunCommand(client + "--tls-cert " + cert + " info", &out, true), 2) << out;
  EXPECT_THAT(out, HasSubstr("hevsize: --tls-cert needs --tls-key")) << out;
}


// `hevsize report` of a small study on a real server writes one
// self-contained index.html and one well-formed SVG per figure, the same bytes
// twice; unknown, unfinished and unwritable are named errors.
TEST_F(HevsizeClientTest, ReportWritesTheFiguresOfAFinishedStudy) {
  // Three free variables (motorp, vdscale, i0), a coarse DP grid: 16 DOE
  // points are enough for a linear-plus-squares response surface.
  const std::string spec = WriteFile(dir_, "small.json", R"({
    "name": "report-small", "cycles": [{"name": "builtin"}],
    "variables": [{"name": "mot_tor", "fixed": true}, {"name": "mot_spd", "fixed": true},
                  {"name": "sscale", "fixed": true}, {"name": "bat_num", "fixed": true},
                  {"name": "bat_ah", "fixed": true}],
    "doeSize": 16, "maxIterations": 3, "dp": {"socStep": 0.01}})");
  std::string out;
  ASSERT_EQ(Client("submit " + spec + " --watch", &out), 0) << out;
  const std::string id = FirstLine(out);
  ASSERT_EQ(Client("status " + id + " --json", &out), 0) << out;
  StatusOr<Json> status = ParseJson(out, "status --json");
  ASSERT_TRUE(status.ok()) << out;
  const int evaluations = static_cast<int>((*status)["result"]["evaluations"].size());
  ASSERT_GT(evaluations, 16);

  const std::string report = dir_ + "/report";
  ASSERT_EQ(Client("report " + id + " --out " + report, &out, true), 0) << out;
  EXPECT_THAT(out, HasSubstr("hevsize: wrote "));
  const std::vector<std::string> svgs = {"cycle", "history", "scatter", "parallel", "slice-motorp", "slice-vdscale",
                                         "slice-i0", "iterations", "effects", "contour", "contour-doh",
                                         "design-baseline", "engine-map-baseline", "design-optimum",
                                         "engine-map-optimum", "near-optimal"};
  std::vector<std::string> paths;
  for (const std::string& name : svgs) {
    paths.push_back(report + "/" + name + ".svg");
    EXPECT_THAT(out, HasSubstr(report + "/" + name + ".svg\n")) << name;
  }
  auto read = [](const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  };
  const std::string index = read(report + "/index.html");
  // Self-contained: every figure inline, Table 3, no script or external URL
  // (the only "http" is the SVG namespace name).
  EXPECT_EQ(testing::CountSubstring(index, "<svg xmlns="), static_cast<int>(svgs.size()));
  EXPECT_EQ(testing::CountSubstring(index, "http"), testing::CountSubstring(index, "http://www.w3.org/2000/svg"));
  EXPECT_THAT(index, Not(HasSubstr("<script")));
  EXPECT_THAT(index, HasSubstr("<table class=\"table3\">"));
  EXPECT_THAT(index, HasSubstr("<tr class=\"row\" data-name=\"l_per_100km\" data-group=\"fuel\">"));
  EXPECT_THAT(index, HasSubstr(id));
  // The history draws every evaluation of the result (below max_points).
  const std::string history = read(report + "/history.svg");
  EXPECT_THAT(history, HasSubstr("data-points=\"" + std::to_string(evaluations) + "\" data-total=\"" +
                                     std::to_string(evaluations) + "\""));
  // proto3 JSON leaves zero counts out.
  auto count = [&](const char* name) {
    const Json* v = (*status)["result"]["counts"].Find(name);
    return v != nullptr ? static_cast<int>(v->number()) : 0;
  };
  const int infeasible = count("performanceInfeasible") + count("dpInfeasible");
  if (infeasible > 0) {
    EXPECT_THAT(history, HasSubstr("class=\"pt infeasible\""));
  }
  EXPECT_GT(testing::CountSubstring(read(report + "/contour.svg"), "class=\"contour\""), 0);
  EXPECT_GT(testing::CountSubstring(read(report + "/engine-map-optimum.svg"), "<circle class=\"pt\""), 0);
  paths.push_back(report + "/index.html");
  const std::string xml = testing::XmlWellFormedError(paths);
  if (xml != "python3 is absent") {
    EXPECT_EQ(xml, "");
  }

  // Reproducible: the same database, the same bytes (the trajectories now
  // come through the cache, the DP is deterministic).
  const std::string again = dir_ + "/again";
  ASSERT_EQ(Client("report " + id + " --out " + again + " --json", &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("\"files\":[\"index.html\",\"cycle.svg\""));
  for (const std::string& name : svgs) EXPECT_EQ(read(again + "/" + name + ".svg"), read(report + "/" + name + ".svg")) << name;
  EXPECT_EQ(read(again + "/index.html"), index);

  // --no-trajectories: no EvaluateDesign, the design figures are named as left out.
  ASSERT_EQ(Client("report " + id + " --out " + dir_ + "/light --no-trajectories", &out, true), 0) << out;
  EXPECT_THAT(out, HasSubstr("not drawn: design-optimum: the optimum's trajectory was not fetched"));

  // Errors: an unknown study, an unwritable directory, a contour over a fixed variable.
  EXPECT_EQ(Client("report st-nope --out " + dir_ + "/x", &out, true), 4) << out;
  EXPECT_THAT(out, HasSubstr("NOT_FOUND"));
  WriteFile(dir_, "file", "not a directory");
  EXPECT_EQ(Client("report " + id + " --out " + dir_ + "/file/sub", &out, true), 2) << out;
  EXPECT_THAT(out, HasSubstr("--out: cannot create directory '" + dir_ + "/file/sub'"));
  ASSERT_EQ(Client("report " + id + " --out " + dir_ + "/fixed --no-trajectories --contour-x bat_ah", &out, true), 0) << out;
  EXPECT_THAT(out, HasSubstr("not drawn: contour: x variable 'bat_ah' is fixed in this study"));
}

TEST_F(HevsizeClientTest, ReportRefusesAStudyThatIsNotFinished) {
  // A study of 400 DP runs (~15 s here) that cannot finish between the submit
  // and the report call (cancelled at the end); no LHS search, so that it
  // starts at once and the cancel stops it at the next evaluation.
  const std::string spec =
      WriteFile(dir_, "big.json", R"({"name": "big", "doeSize": 400, "lhs": {"iterations": 0}, "optimizer": "OPTIMIZER_NONE"})");
  std::string out;
  ASSERT_EQ(Client("submit " + spec, &out), 0) << out;
  const std::string id = FirstLine(out);
  EXPECT_EQ(Client("report " + id + " --out " + dir_ + "/r", &out, true), 4) << out;
  EXPECT_THAT(out, HasSubstr("FAILED_PRECONDITION: study " + id + " is "));
  EXPECT_THAT(out, HasSubstr("a report needs a finished study"));
  ASSERT_EQ(Client("cancel " + id, &out), 0) << out;
}

}  // namespace
}  // namespace hevsize
