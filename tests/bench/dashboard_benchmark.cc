// Copyright 2026 The hevsize Authors.
//
// Benchmark of the dashboard (docs/benchmarks/dashboard.md): a study of
// 100 000 stored evaluations, written directly through the store API, and
// the real hevsize-server --http-listen on loopback.
//
//   1. Runs the default study once on a fresh server (its result: the
//      response surface, iterations, Table 3, the baseline and optimum).
//   2. Stops the server and writes a second, finished study into the same
//      database with Store::RecordStudyEvaluation: N evaluations (default
//      100 000; the first study's points, repeated with a deterministic
//      jitter of +-2 % of each free variable's range, fixed seed), each with
//      its evaluation row, study link and TYPE_EVALUATION event, then its
//      StudyResult with the N points and the first study's surface.
//   3. Restarts the server and times every request the page makes for that
//      study (the same list as server/http/dashboard/dashboard.js on open): the
//      client's time and the server's (Server-Timing), cold (the first
//      request builds the study's view) and warm, and the whole page's
//      requests 6 at a time (a browser's connections per host) on a
//      freshly started server.
//   4. With --browser SCRIPT (tests/bench/dashboard_browser_benchmark.py),
//      loads the page in headless Chromium and prints its time to fully
//      drawn and each request's server time.
//   5. Live: submits the default study with seed 2 (new designs) and reads
//      its event stream; for each computed evaluation the delay from the
//      evaluation's creation (its row's created_ms, the moment the result
//      was handed to the store) to the event's arrival at the SSE client.
//
// Not a CTest test: run by hand,
//   build/tests/dashboard_benchmark [--evaluations 100000] [--browser tests/bench/dashboard_browser_benchmark.py]
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "api/convert.h"
#include "api/proto_json.h"
#include "server/evaluation/fingerprint.h"
#include "server/store/store.h"
#include "server/study/study_record.h"
#include "tests/server/http/http_client.h"
#include "tests/server/server_process.h"
#include "tests/test_support.h"

namespace hevsize {
namespace {

namespace v1 = hevsize::v1;
using Clock = std::chrono::steady_clock;
using testing::HttpGet;
using testing::ServerProcess;

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

std::int64_t NowMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

// Server-Timing "app;dur=12.345" -> 12.345 (-1 when absent).
double ServerMs(const testing::HttpResult& r) {
  const std::string t = r.header("Server-Timing");
  const std::size_t at = t.find("dur=");
  return at == std::string::npos ? -1 : std::atof(t.c_str() + at + 4);
}

[[noreturn]] void Die(const std::string& m) {
  std::fprintf(stderr, "dashboard_benchmark: %s\n", m.c_str());
  std::exit(1);
}

v1::StudySpec DefaultSpec(std::uint64_t seed) {
  v1::StudySpec spec;
  spec.set_name(seed == 1 ? "default" : "default-seed-" + std::to_string(seed));
  v1::CycleRef* c = spec.add_cycles();
  c->set_name("builtin");
  c->set_weight(1);
  spec.set_seed(seed);
  return spec;
}

// Writes study `id`: `n` evaluations derived from `real`'s points, then its
// finished state with the result. Returns the seconds it took.
double WriteBigStudy(const std::string& db, const v1::Study& real, const std::string& id, int n) {
  auto opened = server::Store::Open(db);
  if (!opened.ok()) Die(opened.status().ToString());
  server::Store& store = **opened;
  auto row = store.GetStudy(real.id());
  if (!row.ok() || !*row) Die("the default study's row is missing");
  auto some = store.ListEvaluations({.study_id = real.id(), .page_size = 1});
  if (!some.ok() || some->first.empty()) Die("the default study has no evaluation row");
  const std::string fingerprint = some->first[0].fingerprint;

  const auto& points = real.result().evaluations();
  std::vector<std::pair<double, double>> bounds;  // per variable, the spec's (lower, upper)
  for (const auto& v : real.spec().variables()) bounds.push_back({v.lower(), v.upper()});
  if (bounds.size() != 8) Die("the spec does not list the 8 variables");

  server::StoredStudy base = **row;
  base.id = id;
  base.request_id = "";
  base.state = server::StoredStudyState::kRunning;
  base.result.clear();
  base.created_ms = NowMs();
  base.finished_ms = 0;
  base.planned = n;
  if (!store.InsertStudy(base).ok()) Die("InsertStudy failed");

  std::vector<v1::StudyPoint> synthetic(static_cast<std::size_t>(n));
  const auto t0 = Clock::now();
  constexpr int kThreads = 32;  // concurrent writers: the store batches them into transactions
  std::atomic<int> next{0};
  std::mutex error_mu;
  std::string error;
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      std::mt19937_64 rng(1000 + t);  // fixed seeds: the same database every run
      std::uniform_real_distribution<double> jitter(-0.02, 0.02);
      for (int i = next.fetch_add(1); i < n; i = next.fetch_add(1)) {
        const v1::StudyPoint& src = points[i % points.size()];
        v1::StudyPoint p = src;
        p.set_index(i);
        v1::DesignVariables* d = p.mutable_design();
        const double values[8] = {d->mot_tor(), d->mot_spd(), d->motorp(), d->vdscale(),
                                  d->sscale(),  d->bat_num(), d->bat_ah(),  d->i0()};
        double jittered[8];
        for (int k = 0; k < 8; ++k) {
          const auto [lo, hi] = bounds[k];
          jittered[k] = hi > lo ? std::clamp(values[k] + jitter(rng) * (hi - lo), lo, hi) : values[k];
        }
        d->set_mot_tor(jittered[0]);
        d->set_mot_spd(jittered[1]);
        d->set_motorp(jittered[2]);
        d->set_vdscale(jittered[3]);
        d->set_sscale(jittered[4]);
        d->set_bat_num(jittered[5]);
        d->set_bat_ah(jittered[6]);
        d->set_i0(jittered[7]);
        if (p.feasible()) p.set_l_per_100km(src.l_per_100km() * (1 + 0.3 * jitter(rng)));
        auto design = api::DesignFromProto(*d, "design");
        if (!design.ok()) {
          std::lock_guard<std::mutex> l(error_mu);
          error = design.status().ToString();
          return;
        }
        server::StoredEvaluation e;
        e.key = server::EvaluationKey(fingerprint, *design);
        e.fingerprint = fingerprint;
        e.design = *design;
        e.status = server::FromProto(p.status());
        e.message = p.violations();
        e.objective = p.l_per_100km();
        e.fuel_g = p.fuel_g();
        e.compute_s = 0.05;
        server::StoredStudy progress = base;
        progress.done = i + 1;
        progress.last_sequence = i + 1;
        v1::StudyEvent event;
        event.set_sequence(i + 1);
        event.set_type(v1::StudyEvent::TYPE_EVALUATION);
        server::FillProgress(progress, event.mutable_progress());
        v1::DesignEvaluation* ev = event.mutable_evaluation();
        ev->set_key(e.key);
        *ev->mutable_design() = *d;
        ev->set_status(static_cast<v1::EvaluationStatus>(p.status()));
        ev->set_l_per_100km(p.l_per_100km());
        ev->set_fuel_g(p.fuel_g());
        ev->set_violations(p.violations());
        const Status s =
            store.RecordStudyEvaluation(e, i, false, progress, server::StoredEvent{i + 1, event.SerializeAsString()});
        if (!s.ok()) {
          std::lock_guard<std::mutex> l(error_mu);
          error = s.ToString();
          return;
        }
        synthetic[static_cast<std::size_t>(i)] = std::move(p);
      }
    });
  }
  for (auto& t : threads) t.join();
  if (!error.empty()) Die(error);

  v1::StudyResult result = real.result();
  result.clear_evaluations();
  for (auto& p : synthetic) *result.add_evaluations() = std::move(p);
  result.mutable_counts()->set_evaluated(n);
  server::StoredStudy done = **row;
  done.id = id;
  done.request_id = "";
  done.created_ms = base.created_ms;
  done.state = server::StoredStudyState::kSucceeded;
  done.done = n;
  done.planned = n;
  done.last_sequence = n + 1;
  done.result = result.SerializeAsString();
  done.finished_ms = NowMs();
  const v1::StudyEvent finished = server::FinishedEvent(done, "synthetic: " + real.message());
  if (!store.UpdateStudy(done, server::StoredEvent{n + 1, finished.SerializeAsString()}).ok()) Die("UpdateStudy failed");
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The requests dashboard.js makes when it opens a study (its MAX_POINTS).
std::vector<std::string> PageRequests(const std::string& id) {
  const std::string s = "/api/v1/studies/" + id;
  return {"/",
          "/dashboard.js",
          "/dashboard.css",
          "/api/v1/info",
          "/api/v1/studies?page_size=100",
          s + "?view=summary",
          s + "/figures/history.svg?max_points=1500",
          s + "/figures/iterations.svg",
          s + "/figures/scatter.svg?x=motorp&y=vdscale&max_points=1500",
          s + "/figures/parallel.svg?max_points=600",
          s + "/figures/effects.svg",
          s + "/figures/contour.svg?x=motorp&y=vdscale&max_points=1000",
          s + "/figures/contour-doh.svg",
          s + "/figures/table3.html",
          s + "/designs/baseline/figures/design.svg",
          s + "/designs/baseline/figures/engine-map.svg"};
}

void TimeRequests(int port, const std::vector<std::string>& paths, const char* label) {
  std::printf("\n%s: each request alone (client ms / server ms / bytes)\n", label);
  double total = 0, server_total = 0;
  for (const std::string& p : paths) {
    const auto t0 = Clock::now();
    const auto r = HttpGet(port, p);
    const double ms = Ms(Clock::now() - t0);
    if (r.status != 200) Die(p + ": HTTP " + std::to_string(r.status) + " " + r.body);
    total += ms;
    server_total += std::max(0.0, ServerMs(r));
    std::printf("  %8.1f %8.1f %9zu  %s\n", ms, ServerMs(r), r.body.size(), p.c_str());
  }
  std::printf("  %8.1f %8.1f            sum\n", total, server_total);
}

double ParallelPage(int port, const std::vector<std::string>& paths, int connections) {
  std::atomic<std::size_t> next{0};
  const auto t0 = Clock::now();
  std::vector<std::thread> threads;
  for (int c = 0; c < connections; ++c) {
    threads.emplace_back([&] {
      for (std::size_t i = next.fetch_add(1); i < paths.size(); i = next.fetch_add(1)) {
        if (HttpGet(port, paths[i]).status != 200) Die(paths[i] + " failed");
      }
    });
  }
  for (auto& t : threads) t.join();
  return Ms(Clock::now() - t0);
}

int Run(int argc, char** argv) {
  int n = 100000;
  std::string browser;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--evaluations") == 0) {
      n = std::atoi(argv[i + 1]);
    } else if (std::strcmp(argv[i], "--browser") == 0) {
      browser = argv[i + 1];
    } else {
      Die(std::string("unknown flag ") + argv[i] + " (--evaluations N, --browser SCRIPT)");
    }
  }
  if (n < 1) Die("--evaluations must be >= 1");
  const std::string dir = testing::MakeTempDir();
  ServerProcess server(dir, {"--workers", "2", "--log-level", "warning"});
  server.enable_dashboard();
  if (!server.Start()) Die("the server did not start:\n" + server.log());

  std::printf("dashboard_benchmark: %d stored evaluations, db %s\n", n, server.db_path().c_str());
  const auto t_real = Clock::now();
  const v1::Study real = testing::SubmitAndWait(server.stub(), DefaultSpec(1), 600);
  if (real.state() != v1::STUDY_STATE_SUCCEEDED) Die("the default study did not succeed");
  std::printf("default study: %d evaluations in %.1f s\n", real.result().evaluations_size(),
              std::chrono::duration<double>(Clock::now() - t_real).count());
  server.Stop();

  const std::string big = "st-bench-" + std::to_string(n);
  const double write_s = WriteBigStudy(server.db_path(), real, big, n);
  std::printf("wrote study %s: %d evaluations, rows + links + events, in %.1f s (%.0f /s)\n", big.c_str(), n, write_s,
              n / write_s);

  if (!server.Start()) Die("the server did not restart:\n" + server.log());
  const int port = server.http_port();
  const std::vector<std::string> paths = PageRequests(big);
  TimeRequests(port, paths, "cold (the first request builds the study's view)");
  TimeRequests(port, paths, "warm");
  server.Stop();
  if (!server.Start()) Die("the server did not restart:\n" + server.log());
  const double parallel_cold = ParallelPage(server.http_port(), paths, 6);
  const double parallel_warm = ParallelPage(server.http_port(), paths, 6);
  std::printf("\nthe page's %zu requests, 6 at a time: cold %.0f ms, warm %.0f ms\n", paths.size(), parallel_cold,
              parallel_warm);

  if (!browser.empty()) {
    server.Stop();
    if (!server.Start()) Die("the server did not restart:\n" + server.log());
    const std::string cmd = "/usr/bin/python3 " + browser + " http://127.0.0.1:" +
                            std::to_string(server.http_port()) + " " + big + " 3";
    std::string out;
    const int rc = testing::RunCommand(cmd, &out, true);
    std::printf("\nheadless Chromium (%s):\n%s", rc == 0 ? "ok" : "FAILED", out.c_str());
  }

  // Live: a study with new designs (seed 2), read at once through the SSE
  // stream and through gRPC WatchStudy. Per event: its delay from the
  // event's own time (the run's start + the event's progress.elapsed_s,
  // taken when the recorder stores it; the run's start anchored at the
  // event that arrived soonest, so the figure is the delay beyond the
  // fastest delivery), the delay of the SSE copy behind the WatchStudy
  // copy, and for computed evaluations the delay from the evaluation's
  // creation (its row's created_ms, the moment its DP result was handed to
  // the store, before the engine's batch finished) to the SSE client.
  v1::SubmitStudyRequest req;
  *req.mutable_spec() = DefaultSpec(2);
  v1::Study live;
  if (!server.stub()->SubmitStudy(testing::Deadline().get(), req, &live).ok()) Die("SubmitStudy failed");
  auto ro = server::Store::OpenReadOnly(server.db_path());
  if (!ro.ok()) Die(ro.status().ToString());
  std::mutex grpc_mu;
  std::map<std::int64_t, std::int64_t> grpc_arrival;  // sequence -> ms
  std::thread watcher([&] {
    v1::WatchStudyRequest w;
    w.set_id(live.id());
    auto context = testing::Deadline(600);
    auto reader = server.stub()->WatchStudy(context.get(), w);
    v1::StudyEvent e;
    while (reader->Read(&e)) {
      std::lock_guard<std::mutex> l(grpc_mu);
      grpc_arrival[e.sequence()] = NowMs();
    }
    reader->Finish();
  });
  struct Arrival {
    std::int64_t sequence, ms;
    double elapsed_s;
    std::string computed_key;  // a computed evaluation's key, else empty
  };
  std::vector<Arrival> arrivals;
  std::size_t seen = 0;
  const testing::SseResult sse = testing::ReadSse(
      server.http_port(), "/api/v1/studies/" + live.id() + "/events", {},
      [&](const testing::SseResult& r) {
        const std::int64_t now = NowMs();
        for (; seen < r.events.size(); ++seen) {
          if (r.events[seen].event != "message") continue;
          v1::StudyEvent e;
          if (!api::MessageFromJsonText(r.events[seen].data, "sse", &e).ok()) Die("an event does not parse");
          const bool computed = e.type() == v1::StudyEvent::TYPE_EVALUATION && !e.evaluation().cache_hit();
          arrivals.push_back({e.sequence(), now, e.progress().elapsed_s(), computed ? e.evaluation().key() : ""});
        }
        return false;
      },
      600);
  watcher.join();
  if (!sse.ended || arrivals.empty()) Die("the live study's stream did not end");
  double anchor = 1e300;
  for (const Arrival& a : arrivals) anchor = std::min(anchor, static_cast<double>(a.ms) - 1000 * a.elapsed_s);
  std::vector<double> from_event, behind_grpc, from_creation;
  for (const Arrival& a : arrivals) {
    from_event.push_back(static_cast<double>(a.ms) - 1000 * a.elapsed_s - anchor);
    if (auto it = grpc_arrival.find(a.sequence); it != grpc_arrival.end()) {
      behind_grpc.push_back(static_cast<double>(a.ms - it->second));
    }
    if (a.computed_key.empty()) continue;
    auto row = (*ro)->GetEvaluation(a.computed_key);
    if (row.ok() && *row) from_creation.push_back(static_cast<double>(a.ms - (*row)->created_ms));
  }
  auto print = [](const char* what, const std::vector<double>& v) {
    std::printf("  %-58s n %4zu  p50 %5.0f  p95 %5.0f  max %5.0f ms\n", what, v.size(), Percentile(v, 0.5),
                Percentile(v, 0.95), v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()));
  };
  std::printf("\nlive (the default study, seed 2, running beside the stream):\n");
  print("event (elapsed_s) -> SSE client, beyond the fastest", from_event);
  print("SSE client behind the WatchStudy client (same event)", behind_grpc);
  print("computed evaluation created -> SSE client", from_creation);
  server.Stop();
  return 0;
}

}  // namespace
}  // namespace hevsize

int main(int argc, char** argv) { return hevsize::Run(argc, argv); }
