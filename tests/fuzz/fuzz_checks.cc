// Copyright 2026 The hevsize Authors.
#include "tests/fuzz/fuzz_checks.h"

#include <google/protobuf/stubs/logging.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "api/convert.h"
#include "api/display.h"
#include "api/proto_json.h"
#include "engine/cycle/drive_cycle.h"
#include "engine/dp/dp_options.h"
#include "hevsize/v1/sizing_service.pb.h"

namespace hevsize::fuzz {
namespace {

namespace v1 = hevsize::v1;
using hevsize::api::IsPrintableText;

#define FUZZ_CHECK HEVSIZE_FUZZ_CHECK

void CheckDesign(const v1::DesignVariables& p) {
  auto d = hevsize::api::DesignFromProto(p, "design");
  if (!d.ok()) return;
  ++accepted().designs;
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

void CheckMessage(const std::string& m) {
  // Every message the seam makes is bounded (echoes are cut to 64 bytes).
  FUZZ_CHECK(m.size() < 64 * 1024);
}

void CheckSpec(const v1::StudySpec& p) {
  auto s = hevsize::api::StudySpecFromProto(p);
  if (s.ok()) {
    ++accepted().specs;
    FUZZ_CHECK(IsPrintableText(s->name));
    FUZZ_CHECK(hevsize::engine::ValidateDpOptions(s->dp).ok());
  } else {
    CheckMessage(s.status().message());
  }
  (void)hevsize::api::ModelFromProto(p.model(), "spec.model");
  CheckCycles(p.cycles());
}

}  // namespace

Accepted& accepted() {
  static Accepted a;
  return a;
}

void CheckDisplay(std::string_view bytes) {
  const std::string shown = hevsize::api::DisplayString(bytes, 256);
  FUZZ_CHECK(shown.empty() || IsPrintableText(shown));
}

void CheckCycleCsv(std::string_view csv) {
  auto c = hevsize::engine::ParseCycleCsv(csv, "fuzz.csv");
  if (!c.ok()) {
    CheckMessage(c.status().message());
    return;
  }
  ++accepted().cycles;
  FUZZ_CHECK(c->speed_mps.size() >= 2);
  FUZZ_CHECK(std::isfinite(c->time_step_s) && c->time_step_s > 0);
  for (double v : c->speed_mps) FUZZ_CHECK(std::isfinite(v) && v >= 0);
}

void CheckSpecJson(std::string_view json) {
  auto spec = hevsize::api::StudySpecFromJsonText(json, "fuzz.json");
  if (spec.ok()) {
    CheckSpec(*spec);
  } else {
    CheckMessage(spec.status().message());
  }
}

void CheckEvaluateDesignRequest(std::string_view bytes) {
  v1::EvaluateDesignRequest req;
  if (!req.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) return;
  CheckDesign(req.design());
  CheckDp(req.dp());
  CheckCycles(req.cycles());
  auto m = hevsize::api::ModelFromProto(req.model(), "model");
  if (!m.ok()) CheckMessage(m.status().message());
  (void)hevsize::api::CostFromProto(req.cost(), "cost");
}

void CheckSubmitStudyRequest(std::string_view bytes) {
  v1::SubmitStudyRequest req;
  if (!req.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) return;
  CheckSpec(req.spec());
}

void Broken(const char* what) {
  std::fprintf(stderr, "fuzz: invariant broken: %s\n", what);
  std::abort();
}

bool TakeSeededFlag(std::string_view flag, const char* value, SeededRun* run) {
  if (flag == "--seed") {
    run->seed = std::strtoull(value, nullptr, 10);
  } else if (flag == "--runs") {
    run->runs = std::strtoll(value, nullptr, 10);
  } else if (flag == "--max-seconds") {
    run->max_seconds = std::strtod(value, nullptr);
  } else {
    return false;
  }
  return true;
}

void QuietProtobuf() {
  google::protobuf::SetLogHandler([](google::protobuf::LogLevel, const char*, int, const std::string&) {});
}

}  // namespace hevsize::fuzz
