// Copyright 2026 The hevsize Authors.
//
// Fuzz target over the conversion seam (api/convert.h,
// api/proto_json.h, api/display.h) and the cycle parser
// (engine::ParseCycleCsv): no input may crash, throw, or come out "valid"
// with a value the engine must never see. The first byte of an input picks
// what the rest is:
//   0  a serialized EvaluateDesignRequest -> DesignFromProto, DpOptionsFromProto,
//      CyclesFromProto, ModelFromProto, CostFromProto
//   1  a serialized SubmitStudyRequest    -> StudySpecFromProto, ModelFromProto
//   2  cycle CSV text                     -> ParseCycleCsv
//   3  StudySpec JSON text                -> StudySpecFromJsonText, StudySpecFromProto
//   any: DisplayString of the bytes is printable text.
// A broken invariant aborts with a message naming it.
//
// Two drivers share LLVMFuzzerTestOneInput:
//   - libFuzzer (clang, -DHEVSIZE_LIBFUZZER=ON): fuzz_convert_libfuzzer [corpus] -max_total_time=60
//   - the seeded random-message driver (any compiler; CTest runs it):
//       fuzz_convert --seed N --runs N --max-seconds S
//     It builds random messages by reflection (edge values: NaN, +-inf,
//     1e308, 5e-324, -0, INT_MIN/MAX, long and control-byte strings, unknown
//     enum values, up to 20 repeated elements), random and mutated CSV and
//     JSON, and byte-level mutations of all of them; deterministic for a
//     seed, stops at --runs inputs or --max-seconds, prints the count.
#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>
#include <google/protobuf/reflection.h>
#include <google/protobuf/stubs/logging.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "api/convert.h"
#include "api/display.h"
#include "api/proto_json.h"
#include "engine/cycle/drive_cycle.h"
#include "engine/dp/dp_options.h"
#include "hevsize/v1/sizing_service.pb.h"

namespace {

namespace v1 = hevsize::v1;
using hevsize::api::DisplayString;
using hevsize::api::IsPrintableText;

// Inputs the seam accepted (the driver prints them: the fuzzing reaches
// past the first check).
std::int64_t g_accepted_designs = 0, g_accepted_specs = 0, g_accepted_cycles = 0;

[[noreturn]] void Broken(const char* what) {
  std::fprintf(stderr, "fuzz_convert: invariant broken: %s\n", what);
  std::abort();
}
#define FUZZ_CHECK(cond) \
  do {                   \
    if (!(cond)) Broken(#cond); \
  } while (false)

void CheckDesign(const v1::DesignVariables& p) {
  auto d = hevsize::api::DesignFromProto(p, "design");
  if (!d.ok()) return;
  ++g_accepted_designs;
  for (double v : {d->mot_tor, d->mot_spd, d->motorp, d->vdscale, d->sscale, d->bat_num, d->bat_ah, d->i0}) {
    FUZZ_CHECK(std::isfinite(v));
  }
}

void CheckDp(const v1::DpSettings& p) {
  auto d = hevsize::api::DpOptionsFromProto(p, "dp");
  if (d.ok()) FUZZ_CHECK(hevsize::engine::ValidateDpOptions(*d).ok());
}

void CheckCycles(const google::protobuf::RepeatedPtrField<v1::CycleRef>& p) {
  auto c = hevsize::api::CyclesFromProto(p, "cycles");
  if (!c.ok()) return;
  FUZZ_CHECK(!c->empty() && c->size() <= static_cast<size_t>(hevsize::api::kMaxCyclesPerRequest));
  double sum = 0;
  for (const auto& s : *c) {
    FUZZ_CHECK(std::isfinite(s.weight) && s.weight > 0);
    sum += s.weight;
  }
  FUZZ_CHECK(std::isfinite(sum) && sum > 0);
}

void CheckSpec(const v1::StudySpec& p) {
  auto s = hevsize::api::StudySpecFromProto(p);
  if (s.ok()) {
    ++g_accepted_specs;
    FUZZ_CHECK(IsPrintableText(s->name));
    FUZZ_CHECK(hevsize::engine::ValidateDpOptions(s->dp).ok());
  }
  (void)hevsize::api::ModelFromProto(p.model(), "spec.model");
  CheckCycles(p.cycles());
}

void CheckMessage(const std::string& m) {
  // Every message the seam makes is bounded (echoes are cut to 64 bytes).
  FUZZ_CHECK(m.size() < 64 * 1024);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string_view all(reinterpret_cast<const char*>(data), size);
  const std::string shown = DisplayString(all, 256);
  FUZZ_CHECK(shown.empty() || IsPrintableText(shown));
  if (size == 0) return 0;
  const std::string_view rest = all.substr(1);
  switch (data[0] % 4) {
    case 0: {
      v1::EvaluateDesignRequest req;
      if (!req.ParseFromArray(rest.data(), static_cast<int>(rest.size()))) return 0;
      CheckDesign(req.design());
      CheckDp(req.dp());
      CheckCycles(req.cycles());
      auto m = hevsize::api::ModelFromProto(req.model(), "model");
      if (!m.ok()) CheckMessage(m.status().message());
      (void)hevsize::api::CostFromProto(req.cost(), "cost");
      break;
    }
    case 1: {
      v1::SubmitStudyRequest req;
      if (!req.ParseFromArray(rest.data(), static_cast<int>(rest.size()))) return 0;
      CheckSpec(req.spec());
      break;
    }
    case 2: {
      auto c = hevsize::engine::ParseCycleCsv(rest, "fuzz.csv");
      if (c.ok()) {
        ++g_accepted_cycles;
        FUZZ_CHECK(c->speed_mps.size() >= 2);
        FUZZ_CHECK(std::isfinite(c->time_step_s) && c->time_step_s > 0);
        for (double v : c->speed_mps) FUZZ_CHECK(std::isfinite(v) && v >= 0);
      }
      break;
    }
    default: {
      auto spec = hevsize::api::StudySpecFromJsonText(rest, "fuzz.json");
      if (spec.ok()) CheckSpec(*spec);
      break;
    }
  }
  return 0;
}

#ifndef HEVSIZE_LIBFUZZER
namespace {

using Rng = std::mt19937_64;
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
          for (auto set : {&v1::DesignVariables::set_mot_tor, &v1::DesignVariables::set_mot_spd,
                           &v1::DesignVariables::set_motorp, &v1::DesignVariables::set_vdscale,
                           &v1::DesignVariables::set_sscale, &v1::DesignVariables::set_bat_num,
                           &v1::DesignVariables::set_bat_ah}) {
            (d->*set)(1.0);
          }
          d->set_i0(4.769);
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
    std::string input(1, static_cast<char>(kind));
    input += body;
    LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(input.data()), input.size());
    ++by_kind[kind];
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("[measure] fuzz_convert: seed %llu, %lld inputs without a crash in %.1f s (EvaluateDesignRequest %lld, "
              "SubmitStudyRequest %lld, cycle CSV %lld, StudySpec JSON %lld; accepted: %lld designs, %lld specs, "
              "%lld cycles)\n",
              static_cast<unsigned long long>(seed), static_cast<long long>(done), s,
              static_cast<long long>(by_kind[0]), static_cast<long long>(by_kind[1]),
              static_cast<long long>(by_kind[2]), static_cast<long long>(by_kind[3]),
              static_cast<long long>(g_accepted_designs), static_cast<long long>(g_accepted_specs),
              static_cast<long long>(g_accepted_cycles));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // Protobuf logs every invalid-UTF-8 string field it meets; not news here.
  google::protobuf::SetLogHandler([](google::protobuf::LogLevel, const char*, int, const std::string&) {});
  std::uint64_t seed = 1;
  std::int64_t runs = 100000;
  double max_seconds = 20;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--seed") {
      seed = std::strtoull(argv[i + 1], nullptr, 10);
    } else if (flag == "--runs") {
      runs = std::strtoll(argv[i + 1], nullptr, 10);
    } else if (flag == "--max-seconds") {
      max_seconds = std::strtod(argv[i + 1], nullptr);
    } else {
      std::fprintf(stderr, "usage: fuzz_convert [--seed N] [--runs N] [--max-seconds S]\n");
      return 2;
    }
  }
  return Run(seed, runs, max_seconds);
}
#endif  // HEVSIZE_LIBFUZZER
