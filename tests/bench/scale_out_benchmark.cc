// Copyright 2026 The hevsize Authors.
//
// Scale-out benchmark (docs/benchmarks/scaling.md): the wall time of one sizing study
// on the real binaries -- the server alone, and a coordinator with 1, 2, 4
// evaluator processes (hevsize-server --role evaluator --workers 1) -- plus
// the cost of one remote evaluation (serialization + loopback gRPC) and the
// coordinator's per-evaluation costs that bound the speed-up. Prints tables;
// not part of CTest. Run:
//
//   build/tests/scale_out_benchmark [--cycle builtin|short] [--doe N]
//       [--max-iterations N] [--evaluators 1,2,4] [--calls 40]
//
// Pinning: every process is pinned (sched_setaffinity on each of its
// threads, right after start-up, and so on the threads it creates later) to
// one core: evaluator i to core i mod ncores, the coordinator to the last
// core; the single-process runs to core 0 (--workers 1) or to no core
// (--workers ncores). On a machine with fewer cores than processes, cores
// are shared and the table says so.
#include <dirent.h>
#include <sched.h>
#include <sys/types.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "api/convert.h"
#include "api/evaluator_convert.h"
#include "engine/cycle/builtin_cycle.h"
#include "engine/cycle/drive_cycle.h"
#include "engine/design/evaluator.h"
#include "hevsize/v1/evaluator.grpc.pb.h"
#include "server/evaluation/evaluation_cache.h"
#include "server/evaluation/fingerprint.h"
#include "tests/server/server_process.h"
#include "tests/test_support.h"

namespace hevsize {
namespace {

using Clock = std::chrono::steady_clock;
using testing::ServerProcess;
namespace v1 = hevsize::v1;

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }
int Cores() { return std::max(1, static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN))); }

// Pins every thread of `pid` to `core` (new threads inherit the mask).
bool Pin(pid_t pid, int core) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(core, &set);
  const std::string dir = "/proc/" + std::to_string(pid) + "/task";
  DIR* d = opendir(dir.c_str());
  if (d == nullptr) return false;
  bool ok = true;
  while (dirent* e = readdir(d)) {
    if (e->d_name[0] == '.') continue;
    ok = sched_setaffinity(static_cast<pid_t>(std::atoi(e->d_name)), sizeof set, &set) == 0 && ok;
  }
  closedir(d);
  return ok;
}

struct Options {
  std::string cycle = "builtin";
  int doe = 40;
  int max_iterations = 50;
  std::vector<int> evaluators = {1, 2, 4};
  int calls = 40;
};

v1::StudySpec Spec(const Options& o) {
  v1::StudySpec s;
  s.set_name("scale-out-benchmark");
  v1::CycleRef* c = s.add_cycles();
  c->set_name(o.cycle);
  c->set_weight(1);
  s.set_doe_size(o.doe);
  s.set_max_iterations(o.max_iterations);
  return s;
}

struct Run {
  std::string what;
  int processes = 0;  // DP-computing processes
  std::string pinning;
  double wall_s = 0;        // submit to finished, seen by the client
  double study_wall_s = 0;  // the study's own
  int dp_runs = 0;
  int batches = 0;          // evaluation rounds that computed at least one DP
  int largest_batch = 0;
  std::vector<int> batch_sizes;  // DP runs per round, in order
  std::string optimum;      // l_per_100km with 17 digits, to compare the runs
  double remote = 0, fallback = 0;
  double commit_s_per_write = 0;
  double commit_s_per_commit = 0, writes_per_commit = 0;
  std::vector<double> served;  // per evaluator
};

// DP rounds from the points: consecutive DP-computing points of the DOE, or
// of one gradient (same phase and iteration, gradient points), are one batch.
void CountBatches(const v1::StudyResult& r, Run* run) {
  std::string last;
  int size = 0;
  for (const v1::StudyPoint& p : r.evaluations()) {
    if (!p.dp_run() || p.cache_hit()) continue;
    std::string group;
    if (p.phase() == v1::STUDY_PHASE_DOE) {
      group = "doe";
    } else if (p.gradient_point()) {
      group = "grad " + std::to_string(p.phase()) + " " + std::to_string(p.iteration());
    } else {
      group = "single " + std::to_string(p.index());
    }
    if (group != last || group.rfind("single", 0) == 0) {
      ++run->batches;
      run->batch_sizes.push_back(0);
      size = 0;
      last = group;
    }
    ++run->batch_sizes.back();
    run->largest_batch = std::max(run->largest_batch, ++size);
  }
}

bool RunStudy(ServerProcess& server, const Options& o, int metrics_port, Run* run) {
  if (o.cycle == "short" && !testing::PutShortCycle(server.stub()).ok()) return false;
  v1::SubmitStudyRequest req;
  *req.mutable_spec() = Spec(o);
  v1::Study study;
  const auto t0 = Clock::now();
  if (!server.stub()->SubmitStudy(testing::Deadline().get(), req, &study).ok()) return false;
  const v1::Study done = testing::WaitFinished(server.stub(), study.id(), 3600);
  run->wall_s = Seconds(Clock::now() - t0);
  if (done.state() != v1::STUDY_STATE_SUCCEEDED) {
    std::fprintf(stderr, "study %s: state %d %s\n", run->what.c_str(), done.state(), done.message().c_str());
    return false;
  }
  run->study_wall_s = done.result().wall_s();
  run->dp_runs = done.result().counts().dp_runs();
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", done.result().optimum().l_per_100km());
  run->optimum = buf;
  CountBatches(done.result(), run);
  const std::string m = testing::ScrapeMetrics(metrics_port);
  run->remote = testing::MetricSample(m, R"(hevsize_remote_evaluations_total{outcome="remote"})");
  run->fallback = testing::MetricSample(m, R"(hevsize_remote_evaluations_total{outcome="fallback"})");
  const double commit_sum = testing::MetricSample(m, "hevsize_store_commit_seconds_sum");
  const double writes = testing::MetricSample(m, "hevsize_store_commit_batch_size_sum");
  run->commit_s_per_write = writes > 0 ? commit_sum / writes : 0;
  const double commits = testing::MetricSample(m, "hevsize_store_commit_seconds_count");
  run->commit_s_per_commit = commits > 0 ? commit_sum / commits : 0;
  run->writes_per_commit = commits > 0 ? writes / commits : 0;
  return true;
}

bool Alone(const Options& o, int workers, Run* run) {
  const int cores = Cores();
  run->what = "server alone, --workers " + std::to_string(workers);
  run->processes = 1;
  ServerProcess server(testing::MakeTempDir(),
                       {"--workers", std::to_string(workers), "--metrics-listen", "127.0.0.1:0"});
  if (!server.Start()) return false;
  const int port = testing::MetricsPortFromLog(server.log());
  if (workers == 1) {
    run->pinning = Pin(server.pid(), 0) ? "core 0" : "pinning failed";
  } else {
    run->pinning = "cores 0-" + std::to_string(cores - 1) + " (not pinned)";
  }
  return RunStudy(server, o, port, run);
}

bool Distributed(const Options& o, int n, Run* run) {
  const int cores = Cores();
  run->what = "coordinator + " + std::to_string(n) + " evaluator" + (n > 1 ? "s" : "");
  run->processes = n;
  std::vector<std::unique_ptr<ServerProcess>> evaluators;
  std::vector<int> metrics;
  std::string target = "ipv4:";
  std::string pinning;
  for (int i = 0; i < n; ++i) {
    evaluators.push_back(std::make_unique<ServerProcess>(
        testing::MakeTempDir(), std::vector<std::string>{"--role", "evaluator", "--workers", "1", "--metrics-listen",
                                                         "127.0.0.1:0"}));
    if (!evaluators.back()->Start()) return false;
    metrics.push_back(testing::MetricsPortFromLog(evaluators.back()->log()));
    if (!Pin(evaluators.back()->pid(), i % cores)) return false;
    if (i > 0) target.append(",");
    target.append(evaluators.back()->address());
    pinning.append(i > 0 ? "," : "evaluators on cores ").append(std::to_string(i % cores));
  }
  ServerProcess coordinator(testing::MakeTempDir(),
                            {"--workers", "1", "--evaluators", target, "--evaluator-concurrency", std::to_string(n),
                             "--metrics-listen", "127.0.0.1:0"});
  if (!coordinator.Start()) return false;
  if (!Pin(coordinator.pid(), cores - 1)) return false;
  run->pinning = pinning + "; coordinator on core " + std::to_string(cores - 1) +
                 (n + 1 > cores ? " (shared: " + std::to_string(n + 1) + " processes, " + std::to_string(cores) +
                                      " cores)"
                                : "");
  const bool ok = RunStudy(coordinator, o, testing::MetricsPortFromLog(coordinator.log()), run);
  for (int port : metrics) {
    run->served.push_back(testing::MetricSum(testing::ScrapeMetrics(port), "hevsize_evaluator_evaluations_total{"));
  }
  return ok;
}

// The context of the benchmark's cycle, as the server builds it.
server::EvaluationContext Context(const Options& o) {
  engine::DriveCycle cycle;
  if (o.cycle == "short") {
    cycle = *engine::ParseCycleCsv(testing::ShortCycleCsv(), "short");
    cycle.name = "short";
  } else {
    cycle = engine::BuiltinUrbanDeliveryCycle();
  }
  return server::MakeEvaluationContext(engine::DefaultModel(), {{cycle, 1.0}}, engine::DpOptions{});
}

struct Overhead {
  double local_ms = 0;       // EvaluateDesignDp in this process, median
  double remote_ms = 0;      // one EvaluateBatch round trip, median
  double remote_dp_ms = 0;   // the evaluator's own DP time in it, median
  double overhead_ms = 0;    // median of (round trip - the evaluator's DP time)
  double encode_ms = 0;      // request: model to proto + serialize
  double decode_ms = 0;      // evaluator side: parse + decode + fingerprint
  double request_kib = 0;
  double refused_ms = 0;     // a round trip the evaluator refuses (fingerprint) after decoding: no DP
};

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

bool MeasureOverhead(const Options& o, Overhead* out) {
  const server::EvaluationContext ctx = Context(o);
  const engine::DesignVariables design = engine::BaselineDesign();
  const int cores = Cores();
  ServerProcess evaluator(testing::MakeTempDir(), {"--role", "evaluator", "--workers", "1"});
  if (!evaluator.Start()) return false;
  Pin(evaluator.pid(), cores > 1 ? 1 : 0);
  cpu_set_t set;  // this process on core 0
  CPU_ZERO(&set);
  CPU_SET(0, &set);
  sched_setaffinity(0, sizeof set, &set);
  auto stub = v1::EvaluatorService::NewStub(evaluator.channel());
  std::vector<double> local, remote, remote_dp, overhead, encode, decode, refused;
  for (int i = 0; i < o.calls; ++i) {
    auto t0 = Clock::now();
    engine::EvaluateDesignDp(ctx.params, ctx.cycles, ctx.dp, design);
    local.push_back(Seconds(Clock::now() - t0) * 1000);

    t0 = Clock::now();
    v1::EvaluateBatchRequest req;
    *req.mutable_model() = api::EvaluationModelToProto(ctx.params, ctx.cycles, ctx.dp, ctx.fingerprint);
    *req.add_designs() = api::DesignToProto(design);
    const std::string bytes = req.SerializeAsString();
    encode.push_back(Seconds(Clock::now() - t0) * 1000);
    out->request_kib = bytes.size() / 1024.0;

    t0 = Clock::now();
    v1::EvaluateBatchRequest parsed;
    parsed.ParseFromString(bytes);
    auto inputs = api::EvaluationModelFromProto(parsed.model());
    if (!inputs.ok()) return false;
    const std::string fp = server::ModelFingerprint(inputs->params, inputs->cycles, inputs->dp);
    decode.push_back(Seconds(Clock::now() - t0) * 1000);
    if (fp != ctx.fingerprint) return false;

    grpc::ClientContext call;
    t0 = Clock::now();
    auto reader = stub->EvaluateBatch(&call, req);
    v1::EvaluateBatchResult result;
    const bool got = reader->Read(&result);
    const grpc::Status status = reader->Finish();
    const double rt = Seconds(Clock::now() - t0) * 1000;
    if (!got || !status.ok()) {
      std::fprintf(stderr, "EvaluateBatch: %s\n", status.error_message().c_str());
      return false;
    }
    remote.push_back(rt);
    remote_dp.push_back(result.outcome().compute_s() * 1000);
    overhead.push_back(rt - result.outcome().compute_s() * 1000);

    // The same request with another fingerprint: decoded, fingerprinted and
    // refused by the evaluator, no DP: the protocol's cost alone.
    v1::EvaluateBatchRequest wrong = req;
    wrong.mutable_model()->set_fingerprint(std::string(64, '0'));
    grpc::ClientContext refused_call;
    t0 = Clock::now();
    auto refused_reader = stub->EvaluateBatch(&refused_call, wrong);
    while (refused_reader->Read(&result)) {
    }
    if (refused_reader->Finish().error_code() != grpc::StatusCode::FAILED_PRECONDITION) return false;
    refused.push_back(Seconds(Clock::now() - t0) * 1000);
  }
  out->refused_ms = Median(refused);
  out->local_ms = Median(local);
  out->remote_ms = Median(remote);
  out->remote_dp_ms = Median(remote_dp);
  out->overhead_ms = Median(overhead);
  out->encode_ms = Median(encode);
  out->decode_ms = Median(decode);
  return true;
}

int Main(int argc, char** argv) {
  Options o;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i], value = argv[i + 1];
    if (flag == "--cycle") {
      o.cycle = value;
    } else if (flag == "--doe") {
      o.doe = std::atoi(value.c_str());
    } else if (flag == "--max-iterations") {
      o.max_iterations = std::atoi(value.c_str());
    } else if (flag == "--calls") {
      o.calls = std::max(1, std::atoi(value.c_str()));
    } else if (flag == "--evaluators") {
      o.evaluators.clear();
      std::stringstream ss(value);
      for (std::string n; std::getline(ss, n, ',');) o.evaluators.push_back(std::max(1, std::atoi(n.c_str())));
    } else {
      std::fprintf(stderr, "scale_out_benchmark: unknown flag %s\n", flag.c_str());
      return 2;
    }
  }
  if (o.cycle != "builtin" && o.cycle != "short") {
    std::fprintf(stderr, "scale_out_benchmark: --cycle builtin|short\n");
    return 2;
  }
  const int cores = Cores();
  std::printf("scale-out benchmark: study on cycle %s, DOE %d, at most %d SQP iterations; %d cores\n\n",
              o.cycle.c_str(), o.doe, o.max_iterations, cores);
  std::vector<Run> runs;
  {
    Run r;
    if (!Alone(o, 1, &r)) return 1;
    runs.push_back(r);
  }
  if (cores > 1) {
    Run r;
    if (!Alone(o, cores, &r)) return 1;
    runs.push_back(r);
  }
  for (int n : o.evaluators) {
    Run r;
    if (!Distributed(o, n, &r)) return 1;
    runs.push_back(r);
  }
  const double base = runs[0].wall_s;
  std::printf("| setup | pinning | study wall [s] | speed-up vs alone/1 | DP runs | DP rounds (largest) | remote / "
              "fallback | per evaluator | optimum L/100 km |\n|---|---|---|---|---|---|---|---|---|\n");
  for (const Run& r : runs) {
    std::string per;
    for (double s : r.served) per += (per.empty() ? "" : " / ") + std::to_string(static_cast<int>(s));
    std::printf("| %s | %s | %.2f | %.2fx | %d | %d (%d) | %.0f / %.0f | %s | %s |\n", r.what.c_str(), r.pinning.c_str(),
                r.wall_s, base / r.wall_s, r.dp_runs, r.batches, r.largest_batch, r.remote, r.fallback,
                per.empty() ? "-" : per.c_str(), r.optimum.c_str());
  }
  bool same = true;
  for (const Run& r : runs) same = same && r.optimum == runs[0].optimum && r.dp_runs == runs[0].dp_runs;
  std::printf("\nevery run found the same optimum with the same DP runs: %s\n", same ? "yes" : "NO");
  std::printf("coordinator store (alone/1): %.3f ms per commit, %.1f writes per commit, %.3f ms per write\n",
              runs[0].commit_s_per_commit * 1000, runs[0].writes_per_commit, runs[0].commit_s_per_write * 1000);
  std::string sizes;
  for (int b : runs[0].batch_sizes) sizes += (sizes.empty() ? "" : " ") + std::to_string(b);
  std::printf("DP runs per round (the study's sequential steps): %s\n\n", sizes.c_str());

  Overhead oh;
  if (!MeasureOverhead(o, &oh)) return 1;
  std::printf("one evaluation of the baseline on %s, medians of %d (client on core 0, evaluator on core %d):\n",
              o.cycle.c_str(), o.calls, cores > 1 ? 1 : 0);
  std::printf("| local DP in process [ms] | remote round trip [ms] | its DP on the evaluator [ms] | overhead per remote "
              "evaluation [ms] | refused round trip, no DP [ms] | request encode [ms] | evaluator decode + fingerprint [ms] | "
              "request [KiB] |\n|---|---|---|---|---|---|---|---|\n");
  std::printf("| %.2f | %.2f | %.2f | %.2f | %.2f | %.3f | %.3f | %.1f |\n", oh.local_ms, oh.remote_ms, oh.remote_dp_ms,
              oh.overhead_ms, oh.refused_ms, oh.encode_ms, oh.decode_ms, oh.request_kib);

  // On paper: N evaluators, each round of b DP runs takes ceil(b/N) DP times
  // plus the overhead; the coordinator's own work (performance constraints,
  // SQP, response surface, commits) is what alone/1 spent beyond its DPs.
  const double t_dp = oh.local_ms / 1000, t_oh = oh.overhead_ms / 1000;
  const double t_coord = std::max(0.0, runs[0].wall_s - runs[0].dp_runs * t_dp);
  std::printf("\nmodel: wall(N) = t_coord + sum over rounds of ceil(b/N) (t_dp + t_oh), t_dp = %.1f ms, t_oh = %.1f "
              "ms, t_coord = %.2f s (alone/1 wall - DP runs x t_dp)\n",
              t_dp * 1000, t_oh * 1000, t_coord);
  std::printf("| N | predicted wall [s] | speed-up vs alone/1 |\n|---|---|---|\n");
  for (int n : {1, 2, 4, 8, 16, 32}) {
    double w = t_coord;
    for (int b : runs[0].batch_sizes) w += ((b + n - 1) / n) * (t_dp + t_oh);
    std::printf("| %d | %.2f | %.2fx |\n", n, w, runs[0].wall_s / w);
  }
  return same ? 0 : 1;
}

}  // namespace
}  // namespace hevsize

int main(int argc, char** argv) { return hevsize::Main(argc, argv); }
