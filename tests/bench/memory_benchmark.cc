// Copyright 2026 The hevsize Authors.
//
// The server's resident set (RSS, /proc/PID/status VmRSS) idle, after a load
// of EvaluateDesign calls, and a few seconds later, with and without the
// return of freed memory (server/common/memory.h; HEVSIZE_MALLOC_TRIM=0 turns
// it off). The load: --designs (8) distinct designs on one long cycle
// (--cycle, default hhddt_cruise.csv from shared/cycles, 2 085 s), --clients
// (8) at once, on a server with --workers (2) DP workers. Prints one line per
// run; not a test (docs/benchmarks/memory.md).
//
//   memory_benchmark [--designs 8] [--clients 8] [--workers 2] [--cycle NAME.csv]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/server/server_process.h"
#include "tests/test_support.h"

namespace hevsize {
namespace {

namespace v1 = hevsize::v1;
using testing::Deadline;
using testing::RssMb;
using testing::ServerProcess;

std::string Flag(int argc, char** argv, const char* name, const char* fallback) {
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], name) == 0) return argv[i + 1];
  }
  return fallback;
}

// One run; false when the server or a call failed (printed).
bool RunOnce(bool trim, const std::string& csv, int designs, int clients, int workers) {
  std::vector<std::string> env;
  if (!trim) env.push_back("HEVSIZE_MALLOC_TRIM=0");
  ServerProcess server(testing::MakeTempDir(), {"--workers", std::to_string(workers)}, env);
  if (!server.Start()) {
    std::fprintf(stderr, "the server did not start:\n%s\n", server.log().c_str());
    return false;
  }
  v1::PutCycleRequest put;
  put.set_name("long");
  put.set_csv(csv);
  v1::Cycle cycle;
  if (grpc::Status s = server.stub()->PutCycle(Deadline(60).get(), put, &cycle); !s.ok()) {
    std::fprintf(stderr, "PutCycle: %s\n", s.error_message().c_str());
    return false;
  }
  std::this_thread::sleep_for(std::chrono::seconds(1));
  const double idle = RssMb(server.pid());
  testing::RssPeak sampler(server.pid());
  std::vector<std::thread> threads;
  std::vector<int> failures(clients, 0);
  for (int c = 0; c < clients; ++c) {
    threads.emplace_back([&, c] {
      for (int i = c; i < designs; i += clients) {
        v1::EvaluateDesignRequest req;
        *req.mutable_design() = testing::BaselineDesignProto();
        req.mutable_design()->set_i0(4.0 + 0.1 * i);  // distinct designs: no cache hit
        req.add_cycles()->set_name("long");
        v1::DesignEvaluation resp;
        if (!server.stub()->EvaluateDesign(Deadline(600).get(), req, &resp).ok()) ++failures[c];
      }
    });
  }
  for (auto& t : threads) t.join();
  const double peak = sampler.Stop();
  const double after = RssMb(server.pid());
  std::this_thread::sleep_for(std::chrono::seconds(5));
  const double later = RssMb(server.pid());
  int failed = 0;
  for (int f : failures) failed += f;
  std::printf("[measure] memory: trim %s: RSS idle %.0f MB, peak during the load %.0f MB, right after %.0f MB, "
              "5 s later %.0f MB (%d EvaluateDesign, %d clients, %d workers, %d failed)\n",
              trim ? "on " : "off", idle, peak, after, later, designs, clients, workers, failed);
  std::fflush(stdout);
  server.Stop();
  return failed == 0;
}

int Run(int argc, char** argv) {
  const int designs = std::atoi(Flag(argc, argv, "--designs", "8").c_str());
  const int clients = std::atoi(Flag(argc, argv, "--clients", "8").c_str());
  const int workers = std::atoi(Flag(argc, argv, "--workers", "2").c_str());
  const std::string name = Flag(argc, argv, "--cycle", "hhddt_cruise.csv");
  const std::string path = testing::SharedFile("cycles/" + name);
  if (path.empty()) {
    std::fprintf(stderr, "memory_benchmark: shared/cycles/%s not found (set HEVSIZE_SHARED_DIR)\n", name.c_str());
    return 2;
  }
  std::ifstream in(path);
  std::stringstream csv;
  csv << in.rdbuf();
  bool ok = RunOnce(false, csv.str(), designs, clients, workers);
  ok = RunOnce(true, csv.str(), designs, clients, workers) && ok;
  return ok ? 0 : 1;
}

}  // namespace
}  // namespace hevsize

int main(int argc, char** argv) { return hevsize::Run(argc, argv); }
