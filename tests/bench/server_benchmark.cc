// Copyright 2026 The hevsize Authors.
//
// Latency of the sizing server over gRPC on loopback (the real hevsize-server,
// a fresh database per size). Prints one table; run:
//   build/tests/server_benchmark [--sizes 10,1000,100000] [--calls 2000]
//
//  * GetStudy p50/p99 for a study with N stored evaluations (the progress
//    summary is one row: the latency must not grow with N);
//  * LookupDesigns of 1000 keys (all present);
//  * a cache-hit EvaluateDesign round trip.
// The database is filled through the Store API by 32 writer threads (the
// store batches their commits), then the server is started on it.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "engine/cycle/builtin_cycle.h"
#include "api/convert.h"
#include "server/evaluation/fingerprint.h"
#include "server/store/store.h"
#include "server/study/study_record.h"
#include "tests/server/server_process.h"
#include "tests/test_support.h"

namespace hevsize {
namespace {

using Clock = std::chrono::steady_clock;

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

struct Percentiles {
  double p50, p99;
};
Percentiles Of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return {v[v.size() / 2], v[std::min(v.size() - 1, v.size() * 99 / 100)]};
}

engine::DesignVariables DesignNumber(int i) {
  engine::DesignVariables d;
  d.motorp = 0.5 + (i % 1000) * 0.001;
  d.i0 = 2.0 + (i / 1000) * 0.0001;
  return d;
}

// A study row with `n` evaluations linked to it, and the events.
bool Fill(const std::string& db, int n, const std::string& fingerprint) {
  auto store = server::Store::Open(db);
  if (!store.ok()) {
    std::fprintf(stderr, "open: %s\n", store.status().ToString().c_str());
    return false;
  }
  if (!(*store)->PutModel(fingerprint, "benchmark").ok()) return false;
  server::StoredStudy study;
  study.id = "st-bench";
  study.spec = server::SerializeSpec(engine::StudySpec{});
  study.state = server::StoredStudyState::kSucceeded;
  study.created_ms = 1;
  if (!(*store)->InsertStudy(study).ok()) return false;
  std::atomic<int> next{0};
  std::atomic<bool> ok{true};
  std::vector<std::thread> writers;
  for (int t = 0; t < 32; ++t) {
    writers.emplace_back([&] {
      for (int i = next++; i < n; i = next++) {
        server::StoredEvaluation e;
        e.design = DesignNumber(i);
        e.fingerprint = fingerprint;
        e.key = server::EvaluationKey(fingerprint, e.design);
        e.status = server::StoredEvaluationStatus::kOptimal;
        e.objective = 17 + i * 1e-6;
        e.fuel_g = 2000;
        e.detail = "{}";
        server::StoredStudy progress = study;
        progress.done = i + 1;
        progress.last_sequence = i + 1;
        if (!(*store)->RecordStudyEvaluation(e, i, false, progress, server::StoredEvent{i + 1, "x"}).ok()) ok = false;
      }
    });
  }
  for (std::thread& w : writers) w.join();
  return ok.load();
}

}  // namespace
}  // namespace hevsize

int main(int argc, char** argv) {
  using namespace hevsize;
  std::vector<int> sizes = {10, 1000, 100000};
  int calls = 2000;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--calls") calls = std::atoi(argv[i + 1]);
    if (a == "--sizes") {
      sizes.clear();
      std::string s = argv[i + 1];
      for (size_t p = 0; p <= s.size();) {
        const size_t c = std::min(s.find(',', p), s.size());
        sizes.push_back(std::atoi(s.substr(p, c - p).c_str()));
        p = c + 1;
      }
    }
  }
  // The fingerprint the server computes for the built-in cycle and default DP.
  const engine::ModelParameters params = engine::PaperModel();
  engine::DriveCycle builtin = engine::BuiltinUrbanDeliveryCycle();
  builtin.name = "builtin";  // the server registers it under this name
  const auto ctx_cycles = std::vector<engine::WeightedCycle>{{builtin, 1.0}};
  engine::DpOptions dp;
  dp.threads = 1;
  const std::string fingerprint = server::ModelFingerprint(params, ctx_cycles, dp);

  std::printf("%-12s %-28s %10s %10s %8s\n", "stored", "call", "p50 [ms]", "p99 [ms]", "calls");
  for (int n : sizes) {
    const std::string dir = hevsize::testing::MakeTempDir();
    const auto t0 = Clock::now();
    if (!Fill(dir + "/db.sqlite", n, fingerprint)) return 1;
    std::fprintf(stderr, "filled %d evaluations in %.1f s\n", n, Ms(Clock::now() - t0) / 1000);
    hevsize::testing::ServerProcess server(dir);
    if (!server.Start()) {
      std::fprintf(stderr, "server did not start:\n%s\n", server.log().c_str());
      return 1;
    }
    std::vector<double> lat;
    for (int i = 0; i < calls; ++i) {
      v1::GetStudyRequest req;
      req.set_id("st-bench");
      v1::Study resp;
      grpc::ClientContext ctx;
      const auto a = Clock::now();
      if (!server.stub()->GetStudy(&ctx, req, &resp).ok()) return 1;
      lat.push_back(Ms(Clock::now() - a));
    }
    const Percentiles g = Of(lat);
    std::printf("%-12d %-28s %10.3f %10.3f %8d\n", n, "GetStudy", g.p50, g.p99, calls);

    // LookupDesigns of 1000 keys (present when n >= 1000).
    v1::LookupDesignsRequest look;
    for (int i = 0; i < 1000; ++i) *look.add_designs() = api::DesignToProto(DesignNumber(i % std::max(n, 1)));
    lat.clear();
    int found = 0;
    for (int i = 0; i < 50; ++i) {
      v1::LookupDesignsResponse resp;
      grpc::ClientContext ctx;
      const auto a = Clock::now();
      if (!server.stub()->LookupDesigns(&ctx, look, &resp).ok()) return 1;
      lat.push_back(Ms(Clock::now() - a));
      found = static_cast<int>(std::count(resp.found().begin(), resp.found().end(), true));
    }
    const Percentiles l = Of(lat);
    std::printf("%-12d %-28s %10.3f %10.3f %8d  (%d of 1000 found)\n", n, "LookupDesigns x1000", l.p50, l.p99, 50,
                found);

    // Cache-hit EvaluateDesign (the design is computed once first).
    v1::EvaluateDesignRequest eval;
    *eval.mutable_design() = api::DesignToProto(engine::BaselineDesign());
    {
      v1::DesignEvaluation resp;
      grpc::ClientContext ctx;
      if (!server.stub()->EvaluateDesign(&ctx, eval, &resp).ok()) return 1;
    }
    lat.clear();
    for (int i = 0; i < 500; ++i) {
      v1::DesignEvaluation resp;
      grpc::ClientContext ctx;
      const auto a = Clock::now();
      if (!server.stub()->EvaluateDesign(&ctx, eval, &resp).ok() || !resp.cache_hit()) return 1;
      lat.push_back(Ms(Clock::now() - a));
    }
    const Percentiles e = Of(lat);
    std::printf("%-12d %-28s %10.3f %10.3f %8d\n", n, "EvaluateDesign (cache hit)", e.p50, e.p99, 500);
    server.Stop();
    std::fflush(stdout);
  }
  return 0;
}
