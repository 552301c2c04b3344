// Copyright 2026 The hevsize Authors.
//
// Integration-test harness: starts the real hevsize-server binary on a free
// loopback port (--listen 127.0.0.1:0 --port-file), with its own database,
// and gives a channel and a stub. Network traffic goes only to 127.0.0.1.
#ifndef HEVSIZE_TESTS_SERVER_SERVER_PROCESS_H_
#define HEVSIZE_TESTS_SERVER_SERVER_PROCESS_H_

#include <sys/types.h>

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "hevsize/v1/sizing_service.grpc.pb.h"

namespace hevsize::testing {

class ServerProcess {
 public:
  // `dir` holds the database (db.sqlite), the port file and the log. With
  // "--role evaluator" among `extra_args` no --db is passed (the evaluator
  // role has none) and channel()/stub() talk to its port all the same.
  // `env`: extra "NAME=value" entries for the child's environment (added to,
  // or overriding, the test's own), e.g. HEVSIZE_COMPUTE_LOG=<file>.
  explicit ServerProcess(std::string dir, std::vector<std::string> extra_args = {},
                         std::vector<std::string> env = {});
  ~ServerProcess();  // SIGTERM and wait, if still running

  // The credentials of channel() and NewStub() (default: plaintext), for a
  // server started with --tls-cert; set before Start().
  void set_channel_credentials(std::shared_ptr<grpc::ChannelCredentials> credentials) {
    credentials_ = std::move(credentials);
  }

  // Serve the dashboard too (before Start): --http-listen 127.0.0.1:P
  // --http-port-file DIR/http_port, P = 0 at the first Start and the same
  // port at every later Start (a restart keeps the page's origin).
  void enable_dashboard() { dashboard_ = true; }
  // The dashboard's port after Start (0 without enable_dashboard).
  int http_port() const { return http_port_; }
  std::string http_address() const { return "127.0.0.1:" + std::to_string(http_port_); }

  // Starts and waits (up to 20 s) until the port file appears and the
  // server answers (and, with the dashboard, until its port file appears).
  // False if it exited (see exit_code() and log()).
  bool Start();
  // Sends SIGTERM and waits; returns the exit code.
  int Stop();
  // Sends SIGKILL and reaps.
  void Kill();
  // Waits for an exit that the server does on its own (bad start-up).
  int WaitExit(int timeout_ms);

  bool running() const { return pid_ > 0; }
  pid_t pid() const { return pid_; }  // while running (benchmarks pin it to cores)
  int port() const { return port_; }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  std::string db_path() const { return db_path_.empty() ? dir_ + "/db.sqlite" : db_path_; }
  // Another database path (before Start), e.g. on a small tmpfs; the log
  // and the port file stay in `dir`.
  void set_db_path(std::string path) { db_path_ = std::move(path); }
  std::string log() const;
  std::shared_ptr<grpc::Channel> channel() const { return channel_; }
  hevsize::v1::SizingService::Stub* stub() const { return stub_.get(); }
  std::unique_ptr<hevsize::v1::SizingService::Stub> NewStub() const;

  static std::string Binary();

 private:
  std::string dir_;
  std::vector<std::string> extra_args_;
  std::vector<std::string> env_;
  std::string db_path_;
  std::shared_ptr<grpc::ChannelCredentials> credentials_ = grpc::InsecureChannelCredentials();
  pid_t pid_ = -1;
  int port_ = 0;
  bool dashboard_ = false;
  int http_port_ = 0;
  int exit_code_ = -1;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<hevsize::v1::SizingService::Stub> stub_;
};

// Shared inputs of the server tests and benchmark.
// A 101 s cycle: launch to 40 km/h, cruise, stop (a DP run takes ~10 ms);
// the tests upload it as "short".
std::string ShortCycleCsv();
// Uploads ShortCycleCsv() as "short" (PutCycle, 30 s deadline).
grpc::Status PutShortCycle(hevsize::v1::SizingService::Stub* stub);
// The baseline design (all scales 1, i0 = 4.769).
hevsize::v1::DesignVariables BaselineDesignProto();
// Two free variables (motorp, i0) on the "short" cycle, DOE 6, 3 optimizer
// steps: a study of ~30 DP runs.
hevsize::v1::StudySpec SmallSpec();

// Submits `spec` and polls GetStudy every 50 ms until the study is finished
// (at most `timeout_s`); the finished study (with its result), or the last
// one read with a test failure when it did not finish.
hevsize::v1::Study SubmitAndWait(hevsize::v1::SizingService::Stub* stub, const hevsize::v1::StudySpec& spec,
                                 double timeout_s = 120);
// Polls GetStudy of `id` until it is finished (at most `timeout_s`); a test
// failure naming the cause when it did not finish, or as soon as the server
// has answered UNAVAILABLE for 15 s in a row (it died: no waiting for the
// whole timeout).
hevsize::v1::Study WaitFinished(hevsize::v1::SizingService::Stub* stub, const std::string& id,
                                double timeout_s = 120);

// A context with a deadline of `seconds`.
std::unique_ptr<grpc::ClientContext> Deadline(double seconds = 30);

// Every stored evaluation of a study, in ordinal order (all pages).
std::vector<hevsize::v1::DesignEvaluation> ListStudyEvaluations(hevsize::v1::SizingService::Stub* stub,
                                                               const std::string& id);
// Polls until `pred` holds (every 50 ms, <= timeout_s); its last value.
bool WaitUntil(const std::function<bool()>& pred, double timeout_s);

// The number after "`field`:" in /proc/PID/status (benchmarks: "VmRSS" in
// kB, "Threads"), or -1 when the process or the line is not there.
double ProcStatus(pid_t pid, const std::string& field);
// The resident set of `pid` in MB (VmRSS / 1024), or < 0.
double RssMb(pid_t pid);
// The largest RssMb(pid) seen by a thread that samples it every 50 ms from
// construction until Stop() (the memory benchmarks' "peak during the load").
class RssPeak {
 public:
  explicit RssPeak(pid_t pid);
  ~RssPeak() { Stop(); }
  RssPeak(const RssPeak&) = delete;
  RssPeak& operator=(const RssPeak&) = delete;
  // Stops the sampling (once; later calls return the same figure).
  double Stop();

 private:
  std::atomic<bool> stop_{false};
  double peak_ = -1;  // written by thread_ until it is joined
  std::thread thread_;
};

// ---- Prometheus scrapes of a server's --metrics-listen ----
// The metrics port that the server logged ("metrics listening
// address=HOST:PORT"), 0 when it did not.
int MetricsPortFromLog(const std::string& log);
// GET /metrics from 127.0.0.1:port (HTTP/1.0: the server closes after the
// body). The body, or "" with a test failure.
std::string ScrapeMetrics(int port);
// The value of the sample whose name-and-labels are exactly `series`
// (e.g. `hevsize_studies{state="QUEUED"}`); 0 when absent.
double MetricSample(const std::string& text, const std::string& series);
// The sum of the samples whose line starts with `prefix`.
double MetricSum(const std::string& text, const std::string& prefix);

}  // namespace hevsize::testing

#endif  // HEVSIZE_TESTS_SERVER_SERVER_PROCESS_H_
