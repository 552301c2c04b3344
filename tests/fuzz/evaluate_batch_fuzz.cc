// Copyright 2026 The hevsize Authors.
//
// Fuzz target over the evaluator role's admission
// (server/evaluation/evaluator_service.h AdmitEvaluateBatch: the decoding of
// api/evaluator_convert.h, then the coordinator's own AdmitEvaluation of
// server/evaluation/request_pricing.h, then the fingerprint). An input is a
// serialized hevsize.v1.EvaluateBatchRequest. No input may crash or throw;
// a request that is admitted satisfies what the engine relies on (a valid
// model, DP options, cycles and designs; finite positive weights of finite
// sum; samples and DP memory within the limits; the evaluator's own
// fingerprint), and a refusal's message is bounded and never shows the
// evaluator's fingerprint. Nothing is computed (no DP runs). A broken
// invariant aborts with a message naming it.
//
// Two drivers share LLVMFuzzerTestOneInput:
//   - libFuzzer (clang, -DHEVSIZE_LIBFUZZER=ON):
//       fuzz_evaluate_batch_libfuzzer tests/fuzz/corpus/fuzz_evaluate_batch -max_total_time=60
//   - the seeded driver (any compiler; CTest runs it):
//       fuzz_evaluate_batch --corpus DIR --seed N --runs N --max-seconds S
//     It runs every corpus file, then mutations of them: one to three
//     structured edits (a model or DP field set to an edge value, a cycle
//     sample, weight, time step or length changed, a cycle duplicated or
//     dropped, a design field, the fingerprint cut, lengthened or replaced)
//     then, one time in two, the fingerprint of what the request decodes
//     to (so that the edit reaches the pricing) and, one time in three,
//     byte-level edits of the serialized request;
//     deterministic for a seed, stops at --runs inputs or --max-seconds.
//   - fuzz_evaluate_batch --write-corpus DIR writes the seed corpus (the
//     committed tests/fuzz/corpus/fuzz_evaluate_batch/ is its output).
#include <google/protobuf/stubs/logging.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "api/convert.h"
#include "api/evaluator_convert.h"
#include "engine/cycle/builtin_cycle.h"
#include "engine/cycle/drive_cycle.h"
#include "engine/dp/dp_options.h"
#include "engine/powertrain/design_variables.h"
#include "engine/powertrain/model_parameters.h"
#include "hevsize/v1/evaluator.pb.h"
#include "server/evaluation/evaluation_cache.h"
#include "server/evaluation/evaluator_service.h"
#include "server/evaluation/request_pricing.h"
#include "tests/fuzz/fuzz_checks.h"

namespace {

namespace v1 = hevsize::v1;
namespace server = hevsize::server;
namespace engine = hevsize::engine;

// The limits the target admits under: small, so that the fuzzer reaches
// both sides of them (a 2000-sample cycle, a 64 MiB DP).
server::RequestLimits Limits() {
  server::RequestLimits l;
  l.max_dp_memory_mb = 64;
  l.max_cycle_samples = 2000;
  return l;
}

std::int64_t g_admitted = 0, g_refused[4] = {0, 0, 0, 0};  // invalid, limit, fingerprint, other

#define FUZZ_CHECK HEVSIZE_FUZZ_CHECK

void CheckAdmitted(const v1::EvaluateBatchRequest& request, const server::AdmittedBatch& b,
                   const server::RequestLimits& limits) {
  ++g_admitted;
  FUZZ_CHECK(engine::ValidateModelParameters(b.inputs.params).ok());
  FUZZ_CHECK(engine::ValidateDpOptions(b.inputs.dp).ok());
  FUZZ_CHECK(b.inputs.dp.threads == 1);
  FUZZ_CHECK(!b.inputs.cycles.empty());
  double sum = 0;
  for (const engine::WeightedCycle& c : b.inputs.cycles) {
    FUZZ_CHECK(std::isfinite(c.weight) && c.weight > 0);
    sum += c.weight;
    FUZZ_CHECK(engine::ValidateCycle(c.cycle).ok());
    FUZZ_CHECK(c.cycle.speed_mps.size() <= static_cast<size_t>(limits.max_cycle_samples));
    const server::DpPrice p =
        server::PriceDpSolve(b.inputs.params, b.inputs.dp, static_cast<double>(c.cycle.speed_mps.size()));
    FUZZ_CHECK(p.memory_bytes <= static_cast<double>(limits.max_dp_memory_mb) * 1024 * 1024);
  }
  FUZZ_CHECK(std::isfinite(sum));
  FUZZ_CHECK(static_cast<int>(b.designs.size()) == request.designs_size());
  for (const engine::DesignVariables& d : b.designs) FUZZ_CHECK(engine::ValidateDesign(d).ok());
  FUZZ_CHECK(b.fingerprint == request.model().fingerprint());
  FUZZ_CHECK(b.fingerprint == server::EvaluatorFingerprint(b.inputs, ""));
}

void CheckRefused(const v1::EvaluateBatchRequest& request, const hevsize::Status& s) {
  const std::string& m = s.message();
  // Bounded: a field or cycle name, a profile or a fingerprint is echoed by
  // 64 characters at most.
  if (m.empty() || m.size() >= 2048) {
    std::fprintf(stderr, "fuzz_evaluate_batch: a %zu-byte message: %.300s\n", m.size(), m.c_str());
    hevsize::fuzz::Broken("a refusal's message is not empty and shorter than 2048 bytes");
  }
  switch (s.code()) {
    case hevsize::StatusCode::kInvalidArgument: ++g_refused[0]; break;
    case hevsize::StatusCode::kResourceExhausted: ++g_refused[1]; break;
    case hevsize::StatusCode::kFailedPrecondition: {
      ++g_refused[2];
      FUZZ_CHECK(m.size() < 512);
      // The evaluator's own fingerprint is never shown.
      auto in = hevsize::api::EvaluationModelFromProto(request.model());
      FUZZ_CHECK(in.ok());
      FUZZ_CHECK(m.find(server::EvaluatorFingerprint(*in, "")) == std::string::npos);
      break;
    }
    default: ++g_refused[3]; hevsize::fuzz::Broken("a refusal other than INVALID_ARGUMENT, RESOURCE_EXHAUSTED, FAILED_PRECONDITION");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  v1::EvaluateBatchRequest request;
  if (!request.ParseFromArray(data, static_cast<int>(size))) return 0;
  const server::RequestLimits limits = Limits();
  auto admitted = server::AdmitEvaluateBatch(request, limits, "");
  if (admitted.ok()) {
    CheckAdmitted(request, *admitted, limits);
  } else {
    CheckRefused(request, admitted.status());
  }
  return 0;
}

#ifndef HEVSIZE_LIBFUZZER
namespace {

using Rng = std::mt19937_64;

// A 1 Hz cycle: 0 -> 15 m/s at 0.5 m/s^2, a cruise, and back to 0 (about 1.2 km).
engine::DriveCycle RampCycle(const std::string& name, int cruise_s) {
  engine::DriveCycle c;
  c.name = name;
  c.time_step_s = 1;
  std::vector<double> v;
  for (int k = 0; k <= 30; ++k) v.push_back(0.5 * k);
  for (int k = 0; k < cruise_s; ++k) v.push_back(15);
  for (int k = 29; k >= 0; --k) v.push_back(0.5 * k);
  for (size_t k = 0; k < v.size(); ++k) {
    c.time_s.push_back(static_cast<double>(k));
    c.speed_mps.push_back(v[k]);
    c.grade.push_back(k % 40 < 20 ? 0.01 : -0.01);
  }
  return c;
}

v1::EvaluateBatchRequest ValidRequest(const engine::ModelParameters& params,
                                      const std::vector<engine::WeightedCycle>& cycles, const engine::DpOptions& dp,
                                      const std::vector<engine::DesignVariables>& designs) {
  const server::EvaluationContext ctx = server::MakeEvaluationContext(params, cycles, dp);
  v1::EvaluateBatchRequest r;
  *r.mutable_model() = hevsize::api::EvaluationModelToProto(ctx.params, ctx.cycles, ctx.dp, ctx.fingerprint);
  for (const engine::DesignVariables& d : designs) *r.add_designs() = hevsize::api::DesignToProto(d);
  return r;
}

// The seed corpus: valid requests of both profiles, one and several cycles
// and designs, the default and a coarse DP grid.
std::vector<std::string> SeedCorpus() {
  const engine::DesignVariables base = engine::BaselineDesign();
  engine::DesignVariables small = base;
  small.bat_num = 0.5;
  small.mot_tor = 0.3;
  engine::DpOptions coarse;
  coarse.soc_step = 0.01;
  coarse.torque_controls = 5;
  std::vector<std::string> out;
  const engine::ModelParameters model = engine::DefaultModel();
  out.push_back(ValidRequest(model, {{RampCycle("ramp", 60), 1}}, engine::DpOptions{}, {base}).SerializeAsString());
  out.push_back(ValidRequest(model, {{RampCycle("ramp", 60), 2}, {RampCycle("long-cruise", 300), 0.5}}, coarse,
                             {base, small})
                    .SerializeAsString());
  auto paper = engine::ModelForProfile("paper-2012");
  if (paper.ok()) {
    out.push_back(ValidRequest(*paper, {{RampCycle("ramp", 20), 1}}, coarse, {small}).SerializeAsString());
  }
  return out;
}

double EdgeDouble(Rng& r) {
  static const double kEdges[] = {0.0, -0.0, 1.0, -1.0, 0.5, 2.0, 1e-6, 5e-324, 1e-300, 1e308, -1e308,
                                  std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                                  std::numeric_limits<double>::quiet_NaN(), 0.0025, 0.1, 1e-4, 15, 30, 100};
  if (r() % 3 == 0) return std::uniform_real_distribution<double>(-10, 50)(r);
  return kEdges[r() % (sizeof kEdges / sizeof kEdges[0])];
}

void EditField(v1::ModelField* f, Rng& r) {
  switch (f->value_case()) {
    case v1::ModelField::kNumber: f->set_number(EdgeDouble(r)); break;
    case v1::ModelField::kInteger: {
      static const std::int64_t kInts[] = {0, 1, -1, 2, 1001, 100000, std::numeric_limits<std::int32_t>::max(),
                                           std::numeric_limits<std::int64_t>::min()};
      f->set_integer(kInts[r() % (sizeof kInts / sizeof kInts[0])]);
      break;
    }
    case v1::ModelField::kNumbers:
      if (f->numbers().values_size() > 0) {
        f->mutable_numbers()->set_values(static_cast<int>(r() % f->numbers().values_size()), EdgeDouble(r));
      }
      break;
    case v1::ModelField::kTable:
      if (f->table().y_size() > 0) f->mutable_table()->set_y(static_cast<int>(r() % f->table().y_size()), EdgeDouble(r));
      if (r() % 4 == 0) f->mutable_table()->add_x(EdgeDouble(r));
      break;
    default: f->set_text(r() % 2 ? "level-set" : std::string(r() % 2 ? 70 : 3, 'z')); break;
  }
}

void EditCycle(v1::CycleSamples* c, Rng& r) {
  const int n = c->speed_mps_size();
  switch (r() % 9) {
    case 0: if (n > 0) c->set_speed_mps(static_cast<int>(r() % n), EdgeDouble(r)); break;
    case 1: if (c->time_s_size() > 0) c->set_time_s(static_cast<int>(r() % c->time_s_size()), EdgeDouble(r)); break;
    case 2: if (c->grade_size() > 0) c->set_grade(static_cast<int>(r() % c->grade_size()), EdgeDouble(r)); break;
    case 3: c->set_weight(EdgeDouble(r)); break;
    case 4: c->set_time_step_s(EdgeDouble(r)); break;
    case 5:  // all zero: an idle cycle
      for (int k = 0; k < n; ++k) c->set_speed_mps(k, 0);
      break;
    case 6: {  // longer than the sample limit (2000), at a uniform step
      const int extra = 1800 + static_cast<int>(r() % 400);
      for (int k = 0; k < extra; ++k) {
        c->add_time_s(static_cast<double>(c->time_s_size()));
        c->add_speed_mps(15);
        c->add_grade(0);
      }
      break;
    }
    case 7: if (n > 2) { c->mutable_speed_mps()->RemoveLast(); } break;  // sizes differ
    default: c->set_name(r() % 2 ? std::string(10000, 'n') : std::string("a\nb\x1b[2J"));
  }
}

void EditRequest(v1::EvaluateBatchRequest* q, Rng& r) {
  v1::EvaluationModel* m = q->mutable_model();
  switch (r() % 11) {
    case 0: case 1:
      if (m->params_size() > 0) EditField(m->mutable_params(static_cast<int>(r() % m->params_size())), r);
      break;
    case 2: case 3:
      if (m->dp_size() > 0) EditField(m->mutable_dp(static_cast<int>(r() % m->dp_size())), r);
      break;
    case 4: case 5:
      if (m->cycles_size() > 0) EditCycle(m->mutable_cycles(static_cast<int>(r() % m->cycles_size())), r);
      break;
    case 6:  // a cycle twice (weights 1e308: an overflowing sum), or none
      if (m->cycles_size() > 0 && r() % 3) {
        *m->add_cycles() = m->cycles(0);
        if (r() % 2) {
          m->mutable_cycles(0)->set_weight(1e308);
          m->mutable_cycles(m->cycles_size() - 1)->set_weight(1e308);
        }
      } else {
        m->clear_cycles();
      }
      break;
    case 7: {  // the fingerprint
      static const char* kWhat[] = {"", "0", "short"};
      const int w = static_cast<int>(r() % 4);
      m->set_fingerprint(w < 3 ? std::string(kWhat[w]) : std::string(10000, 'f'));
      break;
    }
    case 8:
      if (q->designs_size() > 0) {
        v1::DesignVariables* d = q->mutable_designs(static_cast<int>(r() % q->designs_size()));
        const double v = EdgeDouble(r);
        switch (r() % 4) {
          case 0: d->set_bat_ah(v); break;
          case 1: d->set_i0(v); break;
          case 2: d->set_motorp(v); break;
          default: d->set_bat_num(v);
        }
      } else {
        *q->add_designs() = hevsize::api::DesignToProto(engine::BaselineDesign());
      }
      break;
    case 9:  // a field renamed: unknown, or 10 kB long
      if (m->params_size() > 0) {
        m->mutable_params(static_cast<int>(r() % m->params_size()))->set_name(r() % 2 ? std::string(10000, 'p')
                                                                                       : std::string("engine.e99"));
      }
      break;
    default:  // a field dropped or given twice
      if (m->params_size() > 0) {
        if (r() % 2) {
          m->mutable_params()->SwapElements(static_cast<int>(r() % m->params_size()), m->params_size() - 1);
          m->mutable_params()->RemoveLast();
        } else {
          *m->add_params() = m->params(static_cast<int>(r() % m->params_size()));
        }
      }
  }
}

// The fingerprint of what the request decodes to, so that an edit reaches
// the admission past the fingerprint check.
void Refingerprint(v1::EvaluateBatchRequest* q) {
  auto in = hevsize::api::EvaluationModelFromProto(q->model());
  if (in.ok()) q->mutable_model()->set_fingerprint(server::EvaluatorFingerprint(*in, ""));
}

void MutateBytes(std::string& s, Rng& r) {
  const int n = 1 + static_cast<int>(r() % 4);
  for (int k = 0; k < n; ++k) {
    if (s.empty()) return;
    if (r() % 3 == 0) {
      s.erase(r() % s.size(), 1 + r() % 8);
    } else {
      s[r() % s.size()] ^= static_cast<char>(1 << (r() % 8));
    }
  }
}

void Feed(const std::string& input) {
  LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(input.data()), input.size());
}

int Run(const std::string& corpus_dir, std::uint64_t seed, std::int64_t runs, double max_seconds) {
  std::vector<std::string> corpus;
  if (!corpus_dir.empty()) {
    for (const auto& e : std::filesystem::directory_iterator(corpus_dir)) {
      std::ifstream in(e.path(), std::ios::binary);
      corpus.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    std::sort(corpus.begin(), corpus.end());  // the directory's order is not fixed
  }
  if (corpus.empty()) corpus = SeedCorpus();
  for (const std::string& c : corpus) {
    v1::EvaluateBatchRequest q;
    if (!q.ParseFromString(c)) {
      std::fprintf(stderr, "fuzz_evaluate_batch: a corpus file is not an EvaluateBatchRequest\n");
      return 1;
    }
    Feed(c);
  }
  const std::int64_t seeds_admitted = g_admitted;
  Rng r(seed);
  const auto t0 = std::chrono::steady_clock::now();
  std::int64_t done = 0;
  for (; done < runs; ++done) {
    if (done % 64 == 0 && std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > max_seconds) {
      break;
    }
    v1::EvaluateBatchRequest q;
    q.ParseFromString(corpus[r() % corpus.size()]);
    const int edits = 1 + static_cast<int>(r() % 3);
    for (int k = 0; k < edits; ++k) EditRequest(&q, r);
    if (r() % 2) Refingerprint(&q);
    std::string body = q.SerializeAsString();
    if (r() % 3 == 0) MutateBytes(body, r);
    Feed(body);
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("[measure] fuzz_evaluate_batch: seed %llu, %zu corpus files (%lld admitted), %lld mutated inputs "
              "without a crash in %.1f s (admitted %lld; refused: invalid %lld, limit %lld, fingerprint %lld)\n",
              static_cast<unsigned long long>(seed), corpus.size(), static_cast<long long>(seeds_admitted),
              static_cast<long long>(done), s, static_cast<long long>(g_admitted - seeds_admitted),
              static_cast<long long>(g_refused[0]), static_cast<long long>(g_refused[1]),
              static_cast<long long>(g_refused[2]));
  if (seeds_admitted != static_cast<std::int64_t>(corpus.size())) {
    std::fprintf(stderr, "fuzz_evaluate_batch: a corpus request is not admitted (regenerate with --write-corpus)\n");
    return 1;
  }
  return 0;
}

int WriteCorpus(const std::string& dir) {
  std::filesystem::create_directories(dir);
  const std::vector<std::string> corpus = SeedCorpus();
  for (size_t i = 0; i < corpus.size(); ++i) {
    std::ofstream out(dir + "/seed-" + std::to_string(i + 1) + ".pb", std::ios::binary);
    out << corpus[i];
    if (!out) {
      std::fprintf(stderr, "fuzz_evaluate_batch: cannot write %s\n", dir.c_str());
      return 1;
    }
  }
  std::printf("wrote %zu requests to %s\n", corpus.size(), dir.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  hevsize::fuzz::QuietProtobuf();
  std::string corpus, write;
  hevsize::fuzz::SeededRun run;
  run.runs = 50000;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--corpus") {
      corpus = argv[i + 1];
    } else if (flag == "--write-corpus") {
      write = argv[i + 1];
    } else if (!hevsize::fuzz::TakeSeededFlag(flag, argv[i + 1], &run)) {
      std::fprintf(stderr,
                   "usage: fuzz_evaluate_batch [--corpus DIR] [--seed N] [--runs N] [--max-seconds S] | "
                   "--write-corpus DIR\n");
      return 2;
    }
  }
  if (!write.empty()) return WriteCorpus(write);
  return Run(corpus, run.seed, run.runs, run.max_seconds);
}
#endif  // HEVSIZE_LIBFUZZER
