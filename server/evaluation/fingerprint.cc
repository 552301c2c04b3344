// Copyright 2026 The hevsize Authors.
#include "server/evaluation/fingerprint.h"

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "engine/common/format.h"
#include "engine/dp/dp_solver.h"
#include "server/common/sha256.h"

namespace hevsize::server {
namespace {

// One "key=value" line of the fingerprint text per field, by type.
void Put(std::ostringstream& o, std::string_view key, double v) { o << key << '=' << ShortestDouble(v) << '\n'; }
void Put(std::ostringstream& o, std::string_view key, int v) { o << key << '=' << v << '\n'; }
void Put(std::ostringstream& o, std::string_view key, const std::string& v) { o << key << '=' << v << '\n'; }
void Put(std::ostringstream& o, std::string_view key, engine::DpBoundaryMethod m) {
  o << key << '=' << engine::DpBoundaryMethodName(m) << '\n';
}
void Put(std::ostringstream& o, std::string_view key, const std::vector<double>& v) {
  o << key << '=';
  for (double r : v) o << ShortestDouble(r) << ';';
  o << '\n';
}
void Put(std::ostringstream& o, std::string_view key, const engine::LinearTable& t) {
  o << key << '=';
  for (size_t i = 0; i < t.x.size(); ++i) o << ShortestDouble(t.x[i]) << ':' << ShortestDouble(t.y[i]) << ';';
  o << '\n';
}

std::string Bits(double v) {
  if (v == 0) v = 0.0;  // -0 -> 0
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(b));
  return buf;
}

}  // namespace

std::string DpOptionsFingerprintText(const engine::DpOptions& dp) {
  std::ostringstream o;
  engine::VisitFields(dp, [&](std::string_view name, const auto& field, const engine::DpOptionRange& range) {
    if (!range.affects_result) return;
    if constexpr (std::is_same_v<std::decay_t<decltype(field)>, double>) {
      if (!range.keyed_at_zero && field == 0) return;
    }
    Put(o, "dp." + std::string(name), field);
  });
  return o.str();
}

std::string ModelFingerprintText(const engine::ModelParameters& p, const std::vector<engine::WeightedCycle>& cycles,
                                 const engine::DpOptions& dp) {
  std::ostringstream o;
  o << "hevsize-model-fingerprint 1\n";
  // Every field the DP result depends on, in VisitFields order (the
  // performance bounds are not: PerformanceRecordKey covers them).
  engine::VisitFields(p, [&](std::string_view name, const auto& field, const engine::FieldCheck& check) {
    if (check.dp_input) Put(o, name, field);
  });
  o << DpOptionsFingerprintText(dp);
  // The DP algorithm's version (engine/dp/dp_options.h): a DP that gives
  // other results for the same options must not reuse cached rows.
  o << "dp.algorithm=" << engine::kDpAlgorithmVersion << '\n';
  // A cycle that starts moving starts in the best gear at SOC_0 since
  // 2026-12-22 (engine/dp/dp_diagnosis.h, DpInitialGear), where gear 1 made
  // it infeasible before: its rows of the old rule must not be reused. Only
  // such cycles name the rule, so every other key stays what it was.
  bool moving_start = false;
  for (const engine::WeightedCycle& c : cycles) moving_start = moving_start || engine::DpStartsMoving(c.cycle);
  if (moving_start) o << "dp.moving_start=best_initial_gear\n";
  for (const engine::WeightedCycle& c : cycles) {
    o << "cycle=" << c.cycle.name << " weight=" << ShortestDouble(c.weight) << " step=" << ShortestDouble(c.cycle.time_step_s)
      << " samples=" << c.cycle.speed_mps.size() << " content=";
    Sha256 h;
    for (size_t i = 0; i < c.cycle.speed_mps.size(); ++i) {
      const std::string row = Bits(c.cycle.time_s[i]) + Bits(c.cycle.speed_mps[i]) + Bits(c.cycle.grade[i]);
      h.Update(row);
    }
    o << DigestHex(h.Finish()) << '\n';
  }
  return o.str();
}

std::string ModelFingerprint(const engine::ModelParameters& params, const std::vector<engine::WeightedCycle>& cycles,
                             const engine::DpOptions& dp) {
  return Sha256Hex(ModelFingerprintText(params, cycles, dp));
}

std::string EvaluationKey(const std::string& fingerprint, const engine::DesignVariables& design) {
  std::string text = "eval " + fingerprint;
  for (double v : design.ToArray()) text.append(" ").append(Bits(v));
  return Sha256Hex(text);
}

std::string PerformanceRecordKey(const std::string& fingerprint, const engine::PerformanceBounds& b,
                                 const engine::DesignVariables& design) {
  std::string text = "perf " + fingerprint;
  // The six bounds of section 7, without trace_shortfall_max_percent: the
  // model fingerprint covers that one for the profiles that use it (it is a
  // dp_input field there), and paper-2012's keys stay byte-identical.
  engine::VisitFields(
      b, [&](std::string_view, double v, const engine::FieldCheck&) { text.append(" ").append(Bits(v)); },
      /*with_trace_bound=*/false);
  for (double v : design.ToArray()) text.append(" ").append(Bits(v));
  return Sha256Hex(text);
}

}  // namespace hevsize::server
