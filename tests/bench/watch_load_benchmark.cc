// Copyright 2026 The hevsize Authors.
//
// Load benchmark of the sizing server (docs/benchmarks/watch-load.md): the real hevsize-server on
// loopback, one long study running, N concurrent open WatchStudy streams on
// it (spread over a few channels; the client side uses the callback API, so
// the benchmark itself holds no thread per stream), and E clients calling
// EvaluateDesign in a loop (each a new design on the "short" cycle: a DP run
// each, ~10 ms). Meanwhile it times GetStudy and grpc.health.v1 Check, one call at a
// time, and prints p50/p99/max of each and the server's thread count
// (/proc/PID/status Threads). Then it ends the load (the evaluating clients
// stop, the study is cancelled and finishes, every watch closes) and prints
// the server's resident set (VmRSS) idle before the load, its peak, right
// after the load and 5 s later: with the malloc trim off
// (HEVSIZE_MALLOC_TRIM=0 in the server's environment), then on
// (server/common/memory.h), each on a fresh server. Not a timed test; run by hand:
//   build/tests/watch_load_benchmark [--watches 1000] [--evaluators 16]
//                                    [--calls 300] [--channels 8] [--doe 10000]
//                                    [--builtin-study 1] [--malloc-trim both|on|off]
// A command that prints figures (docs/benchmarks/watch-load.md: the latency figures, before and
// after WatchStudy moved to the callback API; docs/benchmarks/memory.md: the RSS figures).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "grpc/health/v1/health.grpc.pb.h"
#include "tests/server/server_process.h"
#include "tests/test_support.h"

namespace hevsize {
namespace {

namespace v1 = hevsize::v1;
using Clock = std::chrono::steady_clock;

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

struct Figures {
  double p50, p99, max;
};
Figures Of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return {v[v.size() / 2], v[std::min(v.size() - 1, v.size() * 99 / 100)], v.back()};
}

int Threads(pid_t pid) { return static_cast<int>(testing::ProcStatus(pid, "Threads")); }

// One open WatchStudy stream (client callback API).
class Watcher : public grpc::ClientReadReactor<v1::StudyEvent> {
 public:
  Watcher(v1::SizingService::Stub* stub, const std::string& id, std::atomic<int>* open, std::atomic<long>* events)
      : open_(open), events_(events) {
    req_.set_id(id);
    stub->async()->WatchStudy(&ctx_, &req_, this);
    StartRead(&event_);
    StartCall();
  }
  void OnReadInitialMetadataDone(bool ok) override {
    if (ok) open_->fetch_add(1);
    counted_ = ok;
  }
  void OnReadDone(bool ok) override {
    if (!ok) return;
    events_->fetch_add(1);
    StartRead(&event_);
  }
  void OnDone(const grpc::Status& s) override {
    if (counted_) open_->fetch_sub(1);
    std::lock_guard<std::mutex> lock(mu_);
    status_ = s;
    done_ = true;
    cv_.notify_all();
  }
  void Cancel() { ctx_.TryCancel(); }
  grpc::Status Wait() {
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait(lock, [&] { return done_; });
    return status_;
  }

 private:
  grpc::ClientContext ctx_;
  v1::WatchStudyRequest req_;
  v1::StudyEvent event_;
  std::atomic<int>* open_;
  std::atomic<long>* events_;
  bool counted_ = false;
  std::mutex mu_;
  std::condition_variable cv_;
  bool done_ = false;
  grpc::Status status_;
};

int Flag(int argc, char** argv, const char* name, int fallback) {
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], name) == 0) return std::atoi(argv[i + 1]);
  }
  return fallback;
}

// One run with the server's malloc trim on or off (HEVSIZE_MALLOC_TRIM=0);
// false when the server or a call failed (printed).
bool RunOnce(int argc, char** argv, bool trim) {
  const int watches = Flag(argc, argv, "--watches", 1000);
  const int evaluators = Flag(argc, argv, "--evaluators", 16);
  const int calls = Flag(argc, argv, "--calls", 300);
  const int channels = std::max(1, Flag(argc, argv, "--channels", 8));

  std::vector<std::string> env;
  if (!trim) env.push_back("HEVSIZE_MALLOC_TRIM=0");
  testing::ServerProcess server(testing::MakeTempDir(), {"--metrics-listen", "127.0.0.1:0"}, env);
  if (!server.Start()) {
    std::fprintf(stderr, "server did not start:\n%s\n", server.log().c_str());
    return false;
  }
  const pid_t pid = server.pid();
  if (grpc::Status s = testing::PutShortCycle(server.stub()); !s.ok()) {
    std::fprintf(stderr, "PutCycle: %s\n", s.error_message().c_str());
    return false;
  }
  std::this_thread::sleep_for(std::chrono::seconds(1));
  const double rss_idle = testing::RssMb(pid);
  testing::RssPeak rss_peak(pid);
  // A study that outlasts the measurement and streams many events: a large
  // DOE on "short" (~10 ms a design; --builtin-study: on the built-in cycle,
  // one event every few seconds). Its state during the calls is printed at
  // the end (RUNNING); then it is cancelled.
  v1::SubmitStudyRequest submit;
  *submit.mutable_spec() = testing::SmallSpec();
  if (Flag(argc, argv, "--builtin-study", 0) != 0) submit.mutable_spec()->mutable_cycles(0)->set_name("builtin");
  submit.mutable_spec()->set_doe_size(Flag(argc, argv, "--doe", 10000));  // at most 10 000 (study pricing)
  submit.mutable_spec()->set_max_iterations(50);
  v1::Study study;
  if (grpc::Status s = server.stub()->SubmitStudy(testing::Deadline(30).get(), submit, &study); !s.ok()) {
    std::fprintf(stderr, "SubmitStudy: %s\n", s.error_message().c_str());
    return false;
  }
  const int threads_idle = Threads(pid);

  // The watch streams, spread over `channels` channels (distinct channel
  // arguments so that gRPC does not share one connection).
  std::vector<std::shared_ptr<grpc::Channel>> chans;
  std::vector<std::unique_ptr<v1::SizingService::Stub>> stubs;
  for (int c = 0; c < channels; ++c) {
    grpc::ChannelArguments args;
    args.SetInt("hevsize.bench.channel", c);
    chans.push_back(grpc::CreateCustomChannel(server.address(), grpc::InsecureChannelCredentials(), args));
    stubs.push_back(v1::SizingService::NewStub(chans.back()));
  }
  std::atomic<int> open{0};
  std::atomic<long> events{0};
  std::vector<std::unique_ptr<Watcher>> watchers;
  for (int w = 0; w < watches; ++w) {
    watchers.push_back(std::make_unique<Watcher>(stubs[w % channels].get(), study.id(), &open, &events));
  }
  const auto open_deadline = Clock::now() + std::chrono::seconds(60);
  while (open.load() < watches && Clock::now() < open_deadline) std::this_thread::sleep_for(std::chrono::milliseconds(50));

  // The evaluating clients: each its own channel, a new design per call.
  std::atomic<bool> stop{false};
  std::atomic<long> evaluations{0};
  std::vector<std::thread> eval_threads;
  for (int e = 0; e < evaluators; ++e) {
    eval_threads.emplace_back([&, e] {
      grpc::ChannelArguments args;
      args.SetInt("hevsize.bench.evaluator", e);
      auto stub = v1::SizingService::NewStub(
          grpc::CreateCustomChannel(server.address(), grpc::InsecureChannelCredentials(), args));
      for (int i = 0; !stop.load(); ++i) {
        v1::EvaluateDesignRequest req;
        *req.mutable_design() = testing::BaselineDesignProto();
        req.mutable_design()->set_motorp(0.8 + 0.4 * ((e * 100003 + i) % 9973) / 9973.0);
        req.add_cycles()->set_name("short");
        v1::DesignEvaluation resp;
        if (stub->EvaluateDesign(testing::Deadline(60).get(), req, &resp).ok()) evaluations.fetch_add(1);
      }
    });
  }
  std::this_thread::sleep_for(std::chrono::seconds(2));  // let the load settle

  auto health = grpc::health::v1::Health::NewStub(server.channel());
  std::vector<double> get_ms, health_ms;
  int get_errors = 0, health_errors = 0, threads_max = 0;
  for (int i = 0; i < calls; ++i) {
    v1::GetStudyRequest req;
    req.set_id(study.id());
    v1::Study resp;
    auto t0 = Clock::now();
    if (!server.stub()->GetStudy(testing::Deadline(30).get(), req, &resp).ok()) ++get_errors;
    get_ms.push_back(Ms(Clock::now() - t0));
    grpc::health::v1::HealthCheckRequest hreq;
    grpc::health::v1::HealthCheckResponse hresp;
    t0 = Clock::now();
    if (!health->Check(testing::Deadline(30).get(), hreq, &hresp).ok()) ++health_errors;
    health_ms.push_back(Ms(Clock::now() - t0));
    if (i % 10 == 0) threads_max = std::max(threads_max, Threads(pid));
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const int open_during = open.load();
  v1::GetStudyRequest state_req;
  state_req.set_id(study.id());
  v1::Study state;
  (void)server.stub()->GetStudy(testing::Deadline(30).get(), state_req, &state);
  // The end of the load: the evaluating clients done, the study cancelled
  // and finished, every watch closed.
  stop = true;
  for (std::thread& t : eval_threads) t.join();
  v1::CancelStudyRequest cancel;
  cancel.set_id(study.id());
  v1::Study cancelled;
  if (grpc::Status s = server.stub()->CancelStudy(testing::Deadline(30).get(), cancel, &cancelled); !s.ok()) {
    std::fprintf(stderr, "CancelStudy: %s (a study that already finished)\n", s.error_message().c_str());
  }
  const v1::Study ended = testing::WaitFinished(server.stub(), study.id(), 120);
  for (auto& w : watchers) w->Cancel();
  for (auto& w : watchers) w->Wait();
  watchers.clear();
  // ... and closed on the server's side too.
  const int metrics_port = testing::MetricsPortFromLog(server.log());
  const bool all_closed = testing::WaitUntil(
      [&] { return testing::MetricSample(testing::ScrapeMetrics(metrics_port), "hevsize_watch_streams_open") == 0; },
      60);
  const double rss_peak_mb = rss_peak.Stop();
  const double rss_after = testing::RssMb(pid);
  std::this_thread::sleep_for(std::chrono::seconds(5));
  const double rss_later = testing::RssMb(pid);

  const Figures g = Of(get_ms), h = Of(health_ms);
  std::printf("watch load, malloc trim %s:\n", trim ? "on" : "off (HEVSIZE_MALLOC_TRIM=0)");
  std::printf("watch load: %d watch streams over %d channels (%d open during the calls), %d evaluating clients, "
              "study %s (%s, %d evaluations done)\n",
              watches, channels, open_during, evaluators, study.id().c_str(),
              v1::StudyState_Name(state.state()).c_str(), state.progress().done());
  std::printf("%-22s %8s %8s %8s %7s\n", "call", "p50_ms", "p99_ms", "max_ms", "errors");
  std::printf("%-22s %8.2f %8.2f %8.2f %7d\n", "GetStudy", g.p50, g.p99, g.max, get_errors);
  std::printf("%-22s %8.2f %8.2f %8.2f %7d\n", "grpc.health.v1 Check", h.p50, h.p99, h.max, health_errors);
  std::printf("server threads: %d before the streams, max %d during the calls; %ld events streamed, "
              "%ld evaluations\n",
              threads_idle, threads_max, events.load(), evaluations.load());
  std::printf("[measure] watch load memory: trim %s: RSS idle %.0f MB, peak during the load %.0f MB, "
              "right after %.0f MB (study %s, %s), 5 s later %.0f MB\n",
              trim ? "on " : "off", rss_idle, rss_peak_mb, rss_after, v1::StudyState_Name(ended.state()).c_str(),
              all_closed ? "every watch closed" : "SOME WATCHES STILL OPEN after 60 s", rss_later);
  std::fflush(stdout);
  server.Stop();
  return true;
}

int Run(int argc, char** argv) {
  std::string trim = "both";
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--malloc-trim") == 0) trim = argv[i + 1];
  }
  if (trim != "on" && trim != "off" && trim != "both") {
    std::fprintf(stderr, "watch_load_benchmark: --malloc-trim %s: expected on, off or both\n", trim.c_str());
    return 2;
  }
  bool ok = trim == "on" || RunOnce(argc, argv, /*trim=*/false);  // off first: the "before"
  ok = (trim == "off" || RunOnce(argc, argv, /*trim=*/true)) && ok;
  return ok ? 0 : 1;
}

}  // namespace
}  // namespace hevsize

int main(int argc, char** argv) { return hevsize::Run(argc, argv); }
