// Copyright 2026 The hevsize Authors.
//
// The seeded random-message driver of the fuzz checks (tests/fuzz/
// fuzz_checks.h), any compiler; CTest runs it (fuzz_convert_seeded):
//   fuzz_convert --seed N --runs N --max-seconds S
// Each input is one of: a serialized EvaluateDesignRequest, a serialized
// SubmitStudyRequest, cycle CSV text, StudySpec JSON text, built by
// reflection (edge values: NaN, +-inf, 1e308, 5e-324, -0, INT_MIN/MAX, long
// and control-byte strings, unknown enum values, up to 20 repeated
// elements), random and mutated CSV and JSON, and byte-level mutations of
// all of them; deterministic for a seed, stops at --runs inputs or
// --max-seconds, prints the count. The coverage-guided libFuzzer targets
// (fuzz_*_libfuzzer, clang, -DHEVSIZE_LIBFUZZER=ON) run the same checks.
//
//   fuzz_convert --write-proto-corpus DIR
// writes the serialized requests of the proto target's seed corpus
// (tests/fuzz/corpus/fuzz_proto_convert/).
#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>
#include <google/protobuf/reflection.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "api/proto_json.h"
#include "hevsize/v1/sizing_service.pb.h"
#include "tests/fuzz/fuzz_checks.h"

namespace {

namespace v1 = hevsize::v1;

// One input: the kind, then its bytes.
void CheckOne(int kind, std::string_view body) {
  hevsize::fuzz::CheckDisplay(body);
  switch (kind) {
    case 0: hevsize::fuzz::CheckEvaluateDesignRequest(body); break;
    case 1: hevsize::fuzz::CheckSubmitStudyRequest(body); break;
    case 2: hevsize::fuzz::CheckCycleCsv(body); break;
    default: hevsize::fuzz::CheckSpecJson(body); break;
  }
}

}  // namespace

namespace {

using Rng = std::mt19937_64;

// The baseline design: every scale 1, i0 = 4.769.
void SetBaseline(v1::DesignVariables* d) {
  for (auto set : {&v1::DesignVariables::set_mot_tor, &v1::DesignVariables::set_mot_spd,
                   &v1::DesignVariables::set_motorp, &v1::DesignVariables::set_vdscale,
                   &v1::DesignVariables::set_sscale, &v1::DesignVariables::set_bat_num,
                   &v1::DesignVariables::set_bat_ah}) {
    (d->*set)(1.0);
  }
  d->set_i0(4.769);
}
namespace pb = google::protobuf;

double EdgeDouble(Rng& r) {
  static const double kEdges[] = {0.0, -0.0, 1.0, -1.0, 0.5, 2.0, 1e-6, 5e-324, 1e-300, 1e308, -1e308,
                                  std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                                  std::numeric_limits<double>::quiet_NaN(), 0.0025, 0.1, 0.1000000001, 4.769, 3.5,
                                  5.5, 0.8, 1.2, 1000, 1001, 100000, 2.2250738585072014e-308};
  if (r() % 3 == 0) return std::uniform_real_distribution<double>(-10, 10)(r);
  return kEdges[r() % (sizeof kEdges / sizeof kEdges[0])];
}

std::int64_t EdgeInt(Rng& r) {
  static const std::int64_t kEdges[] = {0, 1, -1, 2, 5, 16, 17, 100, 1000, 1001, 100000, 100001, 10000000,
                                        std::numeric_limits<std::int32_t>::max(),
                                        std::numeric_limits<std::int32_t>::min(),
                                        std::numeric_limits<std::int64_t>::max(), std::int64_t{1} << 53};
  if (r() % 3 == 0) return static_cast<std::int64_t>(r() % 2000) - 1000;
  return kEdges[r() % (sizeof kEdges / sizeof kEdges[0])];
}

std::string RandomBytes(Rng& r, size_t max_len) {
  std::string s(r() % (max_len + 1), '\0');
  for (char& c : s) c = static_cast<char>(r() % 256);
  return s;
}

std::string EdgeString(Rng& r) {
  static const char* kWords[] = {"", "builtin", "short", "cwtvc", "motorp", "i0", "bat_ah", "mot_tor", "paper-2012",
                                 "hevsize-2026", "study", "a\nb", "x\x1b[2J", "../etc", "fuel", "l_per_100km"};
  switch (r() % 6) {
    case 0: {  // control bytes and ASCII: valid UTF-8, so that the message still parses
      std::string b = RandomBytes(r, 40);
      for (char& c : b) c = static_cast<char>(static_cast<unsigned char>(c) % 128);
      return b;
    }
    case 1: return r() % 8 == 0 ? RandomBytes(r, 40) : std::string("Gr\xc3\xb6\xc3\x9f" "e \xe2\x80\x94 \xe2\x80\xa8");
    case 2: return std::string(r() % 2 ? 65 : 10000, 'a');
    default: return kWords[r() % (sizeof kWords / sizeof kWords[0])];
  }
}

void SetRandomField(pb::Message* m, const pb::FieldDescriptor* f, Rng& r, int depth, bool add) {
  const pb::Reflection* refl = m->GetReflection();
  using T = pb::FieldDescriptor;
  switch (f->cpp_type()) {
    case T::CPPTYPE_DOUBLE: add ? refl->AddDouble(m, f, EdgeDouble(r)) : refl->SetDouble(m, f, EdgeDouble(r)); break;
    case T::CPPTYPE_FLOAT:
      add ? refl->AddFloat(m, f, static_cast<float>(EdgeDouble(r))) : refl->SetFloat(m, f, static_cast<float>(EdgeDouble(r)));
      break;
    case T::CPPTYPE_INT32:
      add ? refl->AddInt32(m, f, static_cast<std::int32_t>(EdgeInt(r))) : refl->SetInt32(m, f, static_cast<std::int32_t>(EdgeInt(r)));
      break;
    case T::CPPTYPE_INT64: add ? refl->AddInt64(m, f, EdgeInt(r)) : refl->SetInt64(m, f, EdgeInt(r)); break;
    case T::CPPTYPE_UINT32:
      add ? refl->AddUInt32(m, f, static_cast<std::uint32_t>(EdgeInt(r))) : refl->SetUInt32(m, f, static_cast<std::uint32_t>(EdgeInt(r)));
      break;
    case T::CPPTYPE_UINT64:
      add ? refl->AddUInt64(m, f, static_cast<std::uint64_t>(EdgeInt(r))) : refl->SetUInt64(m, f, static_cast<std::uint64_t>(EdgeInt(r)));
      break;
    case T::CPPTYPE_BOOL: add ? refl->AddBool(m, f, r() % 2) : refl->SetBool(m, f, r() % 2); break;
    case T::CPPTYPE_ENUM: {
      const int v = static_cast<int>(r() % 12) - 1;  // unknown values too (open enums)
      add ? refl->AddEnumValue(m, f, v) : refl->SetEnumValue(m, f, v);
      break;
    }
    case T::CPPTYPE_STRING: add ? refl->AddString(m, f, EdgeString(r)) : refl->SetString(m, f, EdgeString(r)); break;
    case T::CPPTYPE_MESSAGE: {
      if (depth >= 4) break;
      pb::Message* sub = add ? refl->AddMessage(m, f) : refl->MutableMessage(m, f);
      void FillRandom(pb::Message*, Rng&, int);
      FillRandom(sub, r, depth + 1);
      break;
    }
  }
}

void FillRandom(pb::Message* m, Rng& r, int depth) {
  const pb::Descriptor* d = m->GetDescriptor();
  for (int i = 0; i < d->field_count(); ++i) {
    const pb::FieldDescriptor* f = d->field(i);
    if (r() % 10 < 4) continue;
    if (f->is_repeated()) {
      const int n = static_cast<int>(r() % (r() % 8 == 0 ? 21 : 4));
      for (int k = 0; k < n; ++k) SetRandomField(m, f, r, depth, true);
    } else {
      SetRandomField(m, f, r, depth, false);
    }
  }
}

void Mutate(std::string& s, Rng& r) {
  const int n = 1 + static_cast<int>(r() % 4);
  for (int k = 0; k < n; ++k) {
    if (s.empty() || r() % 4 == 0) {
      s.insert(s.begin() + (s.empty() ? 0 : r() % s.size()), static_cast<char>(r() % 256));
    } else if (r() % 3 == 0) {
      s.erase(r() % s.size(), 1 + r() % 4);
    } else {
      s[r() % s.size()] ^= static_cast<char>(1 << (r() % 8));
    }
  }
}

// A valid cycle (1 Hz, a random walk of speed, |a| <= 1 m/s^2) with at most one bad value.
std::string MostlyValidCsv(Rng& r) {
  std::string csv = "time_s,speed_mps\n";
  const int rows = 2 + static_cast<int>(r() % 200);  // long enough, often, for the 100 m minimum
  const int bad = r() % 2 ? static_cast<int>(r() % rows) : -1;
  double walk = 0;
  for (int i = 0; i < rows; ++i) {
    char buf[96];
    walk = std::max(0.0, walk + std::uniform_real_distribution<double>(-1, 1)(r));  // |a| <= 1 m/s^2
    const double v = i == bad ? EdgeDouble(r) : walk;
    std::snprintf(buf, sizeof buf, "%d,%.17g\n", i, v);
    csv += buf;
  }
  return csv;
}

std::string RandomCsv(Rng& r) {
  if (r() % 2) return MostlyValidCsv(r);
  static const char* kHeaders[] = {"time_s,speed_mps\n", "time_s,speed_kmh\n", "time_s,speed_mps,grade_percent\n",
                                   "t,v\n", "", "time_s,speed_mps\r\n", "\xef\xbb\xbftime_s,speed_mps\n"};
  std::string csv = kHeaders[r() % (sizeof kHeaders / sizeof kHeaders[0])];
  const int rows = static_cast<int>(r() % 40);
  double t = 0;
  for (int i = 0; i < rows; ++i) {
    if (r() % 10 == 0) {
      csv += RandomBytes(r, 12);
    } else {
      char buf[96];
      const double v = r() % 5 == 0 ? EdgeDouble(r) : std::uniform_real_distribution<double>(0, 30)(r);
      std::snprintf(buf, sizeof buf, "%.17g,%.17g", r() % 8 == 0 ? EdgeDouble(r) : t, v);
      csv += buf;
      if (r() % 6 == 0) {
        csv += ',';
        csv += std::to_string(EdgeDouble(r));
      }
    }
    csv += r() % 15 == 0 ? "\r\n" : "\n";
    t += r() % 12 == 0 ? 0.5 : 1.0;
  }
  return csv;
}

int Run(std::uint64_t seed, std::int64_t runs, double max_seconds) {
  Rng r(seed);
  const auto t0 = std::chrono::steady_clock::now();
  std::int64_t done = 0;
  std::int64_t by_kind[4] = {0, 0, 0, 0};
  for (; done < runs; ++done) {
    if (done % 256 == 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > max_seconds) {
      break;
    }
    const int kind = static_cast<int>(r() % 4);
    std::string body;
    switch (kind) {
      case 0: {
        v1::EvaluateDesignRequest m;
        FillRandom(&m, r, 0);
        if (r() % 2) {  // the baseline with at most one edge value: reaches past the bounds check
          v1::DesignVariables* d = m.mutable_design();
          SetBaseline(d);
          if (r() % 2) SetRandomField(d, d->GetDescriptor()->field(static_cast<int>(r() % 8)), r, 0, false);
        }
        body = m.SerializeAsString();
        break;
      }
      case 1: {
        v1::SubmitStudyRequest m;
        FillRandom(&m, r, 0);
        body = m.SerializeAsString();
        break;
      }
      case 2: body = RandomCsv(r); break;
      default: {
        v1::StudySpec m;
        FillRandom(&m, r, 0);
        body = hevsize::api::MessageToJsonText(m);
        break;
      }
    }
    if (r() % 3 == 0) Mutate(body, r);
    CheckOne(kind, body);
    ++by_kind[kind];
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("[measure] fuzz_convert: seed %llu, %lld inputs without a crash in %.1f s (EvaluateDesignRequest %lld, "
              "SubmitStudyRequest %lld, cycle CSV %lld, StudySpec JSON %lld; accepted: %lld designs, %lld specs, "
              "%lld cycles)\n",
              static_cast<unsigned long long>(seed), static_cast<long long>(done), s,
              static_cast<long long>(by_kind[0]), static_cast<long long>(by_kind[1]),
              static_cast<long long>(by_kind[2]), static_cast<long long>(by_kind[3]),
              static_cast<long long>(hevsize::fuzz::accepted().designs),
              static_cast<long long>(hevsize::fuzz::accepted().specs),
              static_cast<long long>(hevsize::fuzz::accepted().cycles));
  return 0;
}

// The seeds of fuzz_proto_convert_libfuzzer: the baseline design on the
// built-in cycle, with DP settings, a model override and a cost; a study of
// two free variables; a Pareto study; each a serialized request.
bool WriteSeed(const std::string& dir, const std::string& name, const google::protobuf::Message& m) {
  std::ofstream out(dir + "/" + name, std::ios::binary);
  out << m.SerializeAsString();
  return static_cast<bool>(out.flush());
}

int WriteProtoCorpus(const std::string& dir) {
  v1::EvaluateDesignRequest eval;
  SetBaseline(eval.mutable_design());
  v1::CycleRef* c = eval.add_cycles();
  c->set_name("builtin");
  c->set_weight(1);
  bool ok = WriteSeed(dir, "evaluate_baseline.pb", eval);
  eval.mutable_dp()->set_soc_step(0.005);
  eval.mutable_dp()->set_torque_controls(21);
  ok = WriteSeed(dir, "evaluate_dp.pb", eval) && ok;

  v1::SubmitStudyRequest study;
  auto spec = hevsize::api::StudySpecFromJsonText(
      R"({"name": "two", "cycles": [{"name": "builtin", "weight": 1}]})", "seed");
  if (!spec.ok()) {
    std::fprintf(stderr, "fuzz_convert: the seed spec does not parse: %s\n", spec.status().ToString().c_str());
    return 1;
  }
  *study.mutable_spec() = *spec;
  ok = WriteSeed(dir, "submit_default.pb", study) && ok;
  if (!ok) {
    std::fprintf(stderr, "fuzz_convert: cannot write the corpus in %s\n", dir.c_str());
    return 1;
  }
  std::printf("fuzz_convert: wrote 3 seeds in %s\n", dir.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  hevsize::fuzz::QuietProtobuf();
  if (argc == 3 && std::string(argv[1]) == "--write-proto-corpus") return WriteProtoCorpus(argv[2]);
  hevsize::fuzz::SeededRun run;
  run.runs = 100000;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!hevsize::fuzz::TakeSeededFlag(argv[i], argv[i + 1], &run)) {
      std::fprintf(stderr, "usage: fuzz_convert [--seed N] [--runs N] [--max-seconds S] | --write-proto-corpus DIR\n");
      return 2;
    }
  }
  return Run(run.seed, run.runs, run.max_seconds);
}
