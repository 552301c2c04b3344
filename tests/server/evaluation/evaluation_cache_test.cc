// Copyright 2026 The hevsize Authors.
//
// Unit tests of the server's evaluator (server/evaluation/evaluation_cache.h) over a
// real SQLite store in a fresh temporary directory and a short in-code drive
// cycle: compute once, answer from the store afterwards, single flight under
// concurrency, the stored-row conversions and the compute log test seam.
#include "server/evaluation/evaluation_cache.h"

#include <stdlib.h>

#include <atomic>
#include <bit>
#include <chrono>
#include <optional>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <latch>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "absl/strings/str_cat.h"
#include "engine/cycle/builtin_cycle.h"
#include "engine/cycle/drive_cycle.h"
#include "engine/design/evaluator.h"
#include "engine/dp/dp_options.h"
#include "engine/powertrain/design_variables.h"
#include "engine/powertrain/model_parameters.h"
#include "server/evaluation/fingerprint.h"
#include "server/store/sql/connection.h"
#include "server/store/store.h"
#include "server/store/store_schema.h"
#include "tests/test_support.h"

namespace hevsize::server {
namespace {

namespace fs = std::filesystem;

std::uint64_t Bits(double v) { return std::bit_cast<std::uint64_t>(v); }

// A 60-sample launch / cruise / stop cycle at Ts = 1 s: 2 s idle, 0.5 m/s^2 to
// 10 m/s, cruise, 1 m/s^2 to a stop, idle to t = 59 s.
engine::DriveCycle ShortCycle() {
  engine::DriveCycle c;
  c.name = "short";
  c.source = "test";
  c.time_step_s = 1.0;
  for (int k = 0; k < 60; ++k) {
    double v = 0;
    if (k >= 2 && k <= 22) v = 0.5 * (k - 2);
    else if (k > 22 && k <= 40) v = 10.0;
    else if (k > 40 && k <= 50) v = 10.0 - (k - 40);
    c.time_s.push_back(k);
    c.speed_mps.push_back(v);
    c.grade.push_back(0.0);
  }
  return c;
}

EvaluationContext ShortContext() {
  return MakeEvaluationContext(engine::PaperModel(), {{ShortCycle(), 1.0}}, engine::DpOptions{});
}

std::vector<engine::DesignVariables> ThreeDesigns() {
  engine::DesignVariables third;
  third.mot_tor = 1.2;
  third.bat_ah = 1.5;
  third.i0 = 4.0;
  return {engine::BaselineDesign(), engine::PaperOptimumDesign(), third};
}

std::vector<std::string> ReadLines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

class EvaluationCacheTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = hevsize::testing::MakeTempDir();
    ASSERT_FALSE(dir_.empty());
    auto store = Store::Open(dir_ + "/store.db");
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    store_ = std::move(store).value();
  }
  void TearDown() override {
    store_.reset();
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  std::string dir_;
  std::unique_ptr<Store> store_;
};

TEST(MakeEvaluationContextTest, FingerprintsTheContextAndIgnoresDpThreads) {
  engine::DpOptions dp;
  dp.threads = 6;
  const EvaluationContext c = MakeEvaluationContext(engine::PaperModel(), {{ShortCycle(), 1.0}}, dp);
  EXPECT_EQ(c.dp.threads, 1);
  EXPECT_EQ(c.fingerprint, ModelFingerprint(c.params, c.cycles, c.dp));
  EXPECT_EQ(c.fingerprint, ShortContext().fingerprint);
  EXPECT_EQ(c.fingerprint.size(), 64u);
}

TEST(ShortCycleTest, IsAValidCycle) {
  const Status s = engine::ValidateCycle(ShortCycle());
  EXPECT_TRUE(s.ok()) << s.ToString();
}

// Finding: with the disk full, an evaluation of a model not stored yet said
// "the record does not exist (NOT_FOUND)": the model's row failed
// (SQLITE_FULL, only logged), then the evaluation's row failed on its
// foreign key. The store error is now the full disk's. The disk is made full
// deterministically: max_page_count = 1 keeps the file at its migrated size,
// and models rows fill the models table until one does not fit, so the
// context's model (a longer description) cannot be stored while the empty
// evaluations table would still take a row.
TEST_F(EvaluationCacheTest, AFullDiskIsReportedAsSuchNotAsAMissingModel) {
  store_.reset();
  StoreOptions capped;
  capped.max_page_count = 1;
  auto store = Store::Open(dir_ + "/store.db", capped);
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  store_ = std::move(store).value();
  Status filler;
  for (int i = 0; i < 10000 && filler.ok(); ++i) {
    filler = store_->PutModel(absl::StrCat("filler-", i, std::string(56, 'f')), "x");
  }
  ASSERT_EQ(filler.code(), StatusCode::kResourceExhausted) << filler.ToString();

  const EvaluationContext ctx = ShortContext();
  EvaluationCache cache(store_.get(), 1);
  std::vector<Status> store_errors;
  const std::vector<engine::DpOutcome> out =
      cache.Evaluate(ctx, {engine::BaselineDesign()}, nullptr, {}, &store_errors);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].status, engine::DpOutcome::Status::kOptimal) << out[0].message;  // computed all the same
  ASSERT_EQ(store_errors.size(), 1u);
  EXPECT_EQ(store_errors[0].code(), StatusCode::kResourceExhausted) << store_errors[0].ToString();
  EXPECT_EQ(DiskFullSentence(store_errors[0]), "the disk holding " + dir_ + "/store.db is full (SQLITE_FULL)");
}

TEST_F(EvaluationCacheTest, FirstEvaluateComputesSecondAnswersFromTheStore) {
  const EvaluationContext ctx = ShortContext();
  const std::vector<engine::DesignVariables> designs = ThreeDesigns();
  EvaluationCache cache(store_.get(), 2);

  std::vector<std::string> keys;
  const std::vector<engine::DpOutcome> first = cache.Evaluate(ctx, designs, &keys);
  ASSERT_EQ(first.size(), 3u);
  ASSERT_EQ(keys.size(), 3u);
  EXPECT_EQ(cache.computed(), 3);
  EXPECT_EQ(cache.hits(), 0);
  for (size_t i = 0; i < 3; ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(keys[i], EvaluationKey(ctx.fingerprint, designs[i]));
    EXPECT_FALSE(first[i].cache_hit);
    EXPECT_EQ(first[i].status, engine::DpOutcome::Status::kOptimal) << first[i].message;
    EXPECT_GT(first[i].objective, 0);
    ASSERT_EQ(first[i].cycles.size(), 1u);
    EXPECT_EQ(first[i].cycles[0].cycle, "short");
    // One cycle of weight 1: the objective is the cycle's figure.
    EXPECT_EQ(Bits(first[i].objective), Bits(first[i].cycles[0].l_per_100km));
  }
  // The DP is deterministic: the same design on a fresh solver gives the same bits.
  const engine::DpOutcome direct = engine::EvaluateDesignDp(ctx.params, ctx.cycles, ctx.dp, designs[0]);
  EXPECT_EQ(Bits(direct.objective), Bits(first[0].objective));

  std::vector<std::string> keys2;
  const std::vector<engine::DpOutcome> second = cache.Evaluate(ctx, designs, &keys2);
  EXPECT_EQ(keys2, keys);
  EXPECT_EQ(cache.computed(), 3);
  EXPECT_EQ(cache.hits(), 3);
  ASSERT_EQ(second.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    SCOPED_TRACE(i);
    EXPECT_TRUE(second[i].cache_hit);
    EXPECT_EQ(second[i].status, first[i].status);
    EXPECT_EQ(Bits(second[i].objective), Bits(first[i].objective));
    EXPECT_EQ(Bits(second[i].fuel_g), Bits(first[i].fuel_g));
    EXPECT_EQ(Bits(second[i].compute_s), Bits(first[i].compute_s));
    ASSERT_EQ(second[i].cycles.size(), 1u);
    EXPECT_EQ(second[i].cycles[0].cycle, first[i].cycles[0].cycle);
    EXPECT_EQ(Bits(second[i].cycles[0].fuel_g), Bits(first[i].cycles[0].fuel_g));
    EXPECT_EQ(Bits(second[i].cycles[0].l_per_100km), Bits(first[i].cycles[0].l_per_100km));
    EXPECT_EQ(Bits(second[i].cycles[0].distance_km), Bits(first[i].cycles[0].distance_km));
    EXPECT_EQ(second[i].cycles[0].shifts, first[i].cycles[0].shifts);
    EXPECT_EQ(Bits(second[i].cycles[0].final_soc), Bits(first[i].cycles[0].final_soc));
  }
  auto count = store_->CountEvaluations();
  ASSERT_TRUE(count.ok()) << count.status().ToString();
  EXPECT_EQ(*count, 3);
}

TEST_F(EvaluationCacheTest, ANewCacheOnTheSameStoreStartsWarm) {
  const EvaluationContext ctx = ShortContext();
  const std::vector<engine::DesignVariables> designs = {engine::BaselineDesign()};
  double objective = 0;
  {
    EvaluationCache cache(store_.get(), 1);
    objective = cache.Evaluate(ctx, designs)[0].objective;
    EXPECT_EQ(cache.computed(), 1);
  }
  EvaluationCache cache(store_.get(), 1);
  const auto out = cache.Evaluate(ctx, designs);
  EXPECT_EQ(cache.computed(), 0);
  EXPECT_EQ(cache.hits(), 1);
  EXPECT_TRUE(out[0].cache_hit);
  EXPECT_EQ(Bits(out[0].objective), Bits(objective));
}

TEST_F(EvaluationCacheTest, ADifferentDpGridIsADifferentKey) {
  const EvaluationContext ctx = ShortContext();
  engine::DpOptions coarse;
  coarse.soc_step = 0.01;
  const EvaluationContext other = MakeEvaluationContext(engine::PaperModel(), {{ShortCycle(), 1.0}}, coarse);
  EvaluationCache cache(store_.get(), 1);
  cache.Evaluate(ctx, {engine::BaselineDesign()});
  const auto out = cache.Evaluate(other, {engine::BaselineDesign()});
  EXPECT_EQ(cache.computed(), 2);
  EXPECT_EQ(cache.hits(), 0);
  EXPECT_FALSE(out[0].cache_hit);
}

TEST_F(EvaluationCacheTest, DuplicateDesignsInOneBatchAreComputedOnce) {
  const EvaluationContext ctx = ShortContext();
  EvaluationCache cache(store_.get(), 2);
  const engine::DesignVariables d = engine::PaperOptimumDesign();
  const auto out = cache.Evaluate(ctx, {d, d, d});
  EXPECT_EQ(cache.computed(), 1);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(Bits(out[1].objective), Bits(out[0].objective));
  EXPECT_EQ(Bits(out[2].objective), Bits(out[0].objective));
}

TEST_F(EvaluationCacheTest, SingleFlightComputesEachKeyOnceAcrossThreads) {
  const EvaluationContext ctx = ShortContext();
  const std::vector<engine::DesignVariables> designs = ThreeDesigns();
  EvaluationCache cache(store_.get(), 2);
  constexpr int kThreads = 8;
  std::vector<std::vector<engine::DpOutcome>> results(kThreads);
  std::latch start(kThreads);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      start.arrive_and_wait();
      results[t] = cache.Evaluate(ctx, designs);
    });
  }
  for (std::thread& t : threads) t.join();

  EXPECT_EQ(cache.computed(), 3);
  EXPECT_EQ(cache.hits() + cache.joined(), kThreads * 3 - 3);
  int paid = 0;
  for (int t = 0; t < kThreads; ++t) {
    ASSERT_EQ(results[t].size(), 3u) << t;
    for (size_t i = 0; i < 3; ++i) {
      EXPECT_EQ(results[t][i].status, engine::DpOutcome::Status::kOptimal) << t << " " << i;
      EXPECT_EQ(Bits(results[t][i].objective), Bits(results[0][i].objective)) << t << " " << i;
      EXPECT_EQ(Bits(results[t][i].fuel_g), Bits(results[0][i].fuel_g)) << t << " " << i;
      if (!results[t][i].cache_hit) ++paid;
    }
  }
  EXPECT_EQ(paid, 3);  // exactly one caller paid for each key
  auto count = store_->CountEvaluations();
  ASSERT_TRUE(count.ok()) << count.status().ToString();
  EXPECT_EQ(*count, 3);
}

TEST_F(EvaluationCacheTest, LookupReturnsNulloptForUnknownAndTheRowForKnown) {
  const EvaluationContext ctx = ShortContext();
  EvaluationCache cache(store_.get(), 1);
  const engine::DesignVariables known = engine::BaselineDesign();
  const engine::DesignVariables unknown = engine::PaperOptimumDesign();

  auto before = cache.Lookup(ctx, {known, unknown});
  ASSERT_TRUE(before.ok()) << before.status().ToString();
  ASSERT_EQ(before->size(), 2u);
  EXPECT_FALSE((*before)[0].has_value());
  EXPECT_FALSE((*before)[1].has_value());
  EXPECT_EQ(cache.computed(), 0);  // Lookup never computes

  const engine::DpOutcome computed = cache.Evaluate(ctx, {known})[0];
  auto after = cache.Lookup(ctx, {known, unknown});
  ASSERT_TRUE(after.ok()) << after.status().ToString();
  ASSERT_EQ(after->size(), 2u);
  ASSERT_TRUE((*after)[0].has_value());
  EXPECT_FALSE((*after)[1].has_value());
  const StoredEvaluation& row = *(*after)[0];
  EXPECT_EQ(row.key, EvaluationKey(ctx.fingerprint, known));
  EXPECT_EQ(row.fingerprint, ctx.fingerprint);
  EXPECT_EQ(row.design, known);
  EXPECT_EQ(row.status, StoredEvaluationStatus::kOptimal);
  EXPECT_EQ(Bits(row.objective), Bits(computed.objective));
  EXPECT_EQ(Bits(row.fuel_g), Bits(computed.fuel_g));
  EXPECT_GT(row.created_ms, 0);
  EXPECT_EQ(cache.computed(), 1);
  EXPECT_EQ(cache.hits(), 0);  // Lookup does not count as a hit
}

TEST_F(EvaluationCacheTest, EnsureModelIsIdempotent) {
  const EvaluationContext ctx = ShortContext();
  {
    EvaluationCache cache(store_.get(), 1);
    for (int i = 0; i < 3; ++i) {
      const Status s = cache.EnsureModel(ctx);
      EXPECT_TRUE(s.ok()) << s.ToString();
    }
  }
  // A second process-lifetime (a new cache) on a store that has the row.
  EvaluationCache cache(store_.get(), 1);
  const Status s = cache.EnsureModel(ctx);
  EXPECT_TRUE(s.ok()) << s.ToString();
  // The model row satisfies the foreign key of a stored evaluation.
  const engine::DpOutcome o = {engine::DpOutcome::Status::kOptimal, "", 31.5, 120.25, {}, false, 0.01};
  const engine::DesignVariables d = engine::PaperOptimumDesign();
  const std::string key = EvaluationKey(ctx.fingerprint, d);
  const Status put = store_->PutEvaluation(OutcomeToStored(key, ctx.fingerprint, d, o));
  EXPECT_TRUE(put.ok()) << put.ToString();
}

TEST(OutcomeConversionTest, RoundTripForEveryStatus) {
  const std::string fingerprint(64, 'f');
  const std::string key(64, 'a');
  engine::DesignVariables d = engine::PaperOptimumDesign();
  d.sscale = std::nextafter(1.0, 2.0);

  struct Case {
    engine::DpOutcome::Status status;
    int stored;  // the number the row holds (hevsize.v1.EvaluationStatus)
  };
  for (const Case& c : {Case{engine::DpOutcome::Status::kOptimal, 1}, Case{engine::DpOutcome::Status::kInfeasible, 3},
                        Case{engine::DpOutcome::Status::kFailed, 4}}) {
    SCOPED_TRACE(engine::DpOutcomeStatusName(c.status));
    engine::DpOutcome o;
    o.status = c.status;
    o.message = c.status == engine::DpOutcome::Status::kOptimal ? "" : "short: no feasible \"path\"\n";
    o.objective = 0.1 + 0.2;  // 0.30000000000000004
    o.fuel_g = 1234.5678901234567;
    o.compute_s = 0.0123456789;
    o.cycles.push_back({"short", 1000.0 / 3.0, 28.123456789012345, 0.185, 7, 0.6000000000000001});
    o.cycles.push_back({"cwtvc", 5e-324, 1e300, 20.51, 0, 0.4});
    o.cache_hit = true;  // not stored
    o.cycles[0].grid_error_estimate_g = 2.5;
    o.grid_error_estimate_g = 1.75;
    o.objective_error_estimate = 0.0125;

    const StoredEvaluation s = OutcomeToStored(key, fingerprint, d, o);
    EXPECT_EQ(s.key, key);
    EXPECT_EQ(s.fingerprint, fingerprint);
    EXPECT_EQ(s.design, d);
    EXPECT_EQ(static_cast<int>(s.status), c.stored);
    EXPECT_EQ(s.message, o.message);
    EXPECT_EQ(Bits(s.objective), Bits(o.objective));
    EXPECT_EQ(Bits(s.fuel_g), Bits(o.fuel_g));
    EXPECT_EQ(Bits(s.compute_s), Bits(o.compute_s));
    EXPECT_GT(s.created_ms, 0);

    const engine::DpOutcome back = StoredToOutcome(s);
    EXPECT_EQ(back.status, c.status);
    EXPECT_EQ(back.message, o.message);
    EXPECT_EQ(Bits(back.objective), Bits(o.objective));
    EXPECT_EQ(Bits(back.fuel_g), Bits(o.fuel_g));
    EXPECT_EQ(Bits(back.compute_s), Bits(o.compute_s));
    EXPECT_FALSE(back.cache_hit);
    // The grid error estimates come back from the detail proto.
    EXPECT_EQ(back.grid_error_estimate_g, 1.75);
    EXPECT_EQ(back.objective_error_estimate, 0.0125);
    ASSERT_EQ(back.cycles.size(), 2u);
    EXPECT_EQ(back.cycles[0].grid_error_estimate_g, 2.5);
    for (size_t i = 0; i < 2; ++i) {
      SCOPED_TRACE(i);
      EXPECT_EQ(back.cycles[i].cycle, o.cycles[i].cycle);
      EXPECT_EQ(Bits(back.cycles[i].fuel_g), Bits(o.cycles[i].fuel_g));
      EXPECT_EQ(Bits(back.cycles[i].l_per_100km), Bits(o.cycles[i].l_per_100km));
      EXPECT_EQ(Bits(back.cycles[i].distance_km), Bits(o.cycles[i].distance_km));
      EXPECT_EQ(back.cycles[i].shifts, o.cycles[i].shifts);
      EXPECT_EQ(Bits(back.cycles[i].final_soc), Bits(o.cycles[i].final_soc));
    }
  }
}

TEST(StoredStatusSeamTest, EveryStatusIsTheWiresOfTheSameNumber) {
  EXPECT_EQ(ToProto(StoredEvaluationStatus::kOptimal), hevsize::v1::EVALUATION_STATUS_OPTIMAL);
  EXPECT_EQ(ToProto(StoredEvaluationStatus::kPerformanceInfeasible),
            hevsize::v1::EVALUATION_STATUS_PERFORMANCE_INFEASIBLE);
  EXPECT_EQ(FromProto(hevsize::v1::EVALUATION_STATUS_DP_INFEASIBLE), StoredEvaluationStatus::kDpInfeasible);
  EXPECT_EQ(FromProto(hevsize::v1::EVALUATION_STATUS_FAILED), StoredEvaluationStatus::kFailed);
  for (int i = hevsize::v1::EvaluationStatus_MIN; i <= hevsize::v1::EvaluationStatus_MAX; ++i) {
    const auto wire = static_cast<hevsize::v1::EvaluationStatus>(i);
    EXPECT_EQ(StoredEvaluationStatusName(FromProto(wire)), hevsize::v1::EvaluationStatus_Name(wire)) << i;
    EXPECT_EQ(ToProto(FromProto(wire)), wire);
  }
}

TEST(OutcomeConversionTest, UnknownStoredStatusIsFailedAndBadDetailHasNoCycles) {
  StoredEvaluation s;
  s.status = StoredEvaluationStatus::kPerformanceInfeasible;  // never comes from the DP
  s.detail = "not json";
  s.objective = 3;
  const engine::DpOutcome o = StoredToOutcome(s);
  EXPECT_EQ(o.status, engine::DpOutcome::Status::kFailed);
  EXPECT_TRUE(o.cycles.empty());
  EXPECT_EQ(o.objective, 3);
}

TEST(OutcomeConversionTest, ASchemaOneDetailReadsTheSameAsItsUpgradedBytes) {
  const std::string json =
      R"({"cycles":[{"cycle":"cwtvc","fuel_g":3242.5,"l_per_100km":19,"distance_km":20.5,"shifts":37,)"
      R"("final_soc":0.6}]})";
  StoredEvaluation legacy;
  legacy.status = StoredEvaluationStatus::kOptimal;
  legacy.legacy_detail_json = json;
  const auto bytes = UpgradeLegacyDetailJson(json);
  ASSERT_TRUE(bytes.ok()) << bytes.status().ToString();
  StoredEvaluation upgraded;
  upgraded.status = StoredEvaluationStatus::kOptimal;
  upgraded.detail = *bytes;
  const engine::DpOutcome a = StoredToOutcome(legacy), b = StoredToOutcome(upgraded);
  ASSERT_EQ(a.cycles.size(), 1u);
  ASSERT_EQ(b.cycles.size(), 1u);
  EXPECT_EQ(b.cycles[0].cycle, "cwtvc");
  EXPECT_EQ(b.cycles[0].fuel_g, 3242.5);
  EXPECT_EQ(b.cycles[0].shifts, 37);
  EXPECT_EQ(a.cycles[0].fuel_g, b.cycles[0].fuel_g);
  EXPECT_EQ(a.cycles[0].final_soc, b.cycles[0].final_soc);
  EXPECT_FALSE(UpgradeLegacyDetailJson("not json").ok());
  const auto empty = UpgradeLegacyDetailJson("{}");  // a performance record
  ASSERT_TRUE(empty.ok());
  EXPECT_EQ(*empty, "");
}

TEST_F(EvaluationCacheTest, StoredRowRoundTripsThroughTheStore) {
  const EvaluationContext ctx = ShortContext();
  EvaluationCache cache(store_.get(), 1);
  ASSERT_TRUE(cache.EnsureModel(ctx).ok());
  const engine::DesignVariables d = engine::PaperOptimumDesign();
  engine::DpOutcome o;
  o.status = engine::DpOutcome::Status::kInfeasible;
  o.message = "short: SOC window too narrow";
  o.compute_s = 0.5;
  const std::string key = EvaluationKey(ctx.fingerprint, d);
  ASSERT_TRUE(store_->PutEvaluation(OutcomeToStored(key, ctx.fingerprint, d, o)).ok());
  // Evaluate answers from that row without computing.
  const auto out = cache.Evaluate(ctx, {d});
  EXPECT_EQ(cache.computed(), 0);
  EXPECT_TRUE(out[0].cache_hit);
  EXPECT_EQ(out[0].status, engine::DpOutcome::Status::kInfeasible);
  EXPECT_EQ(out[0].message, o.message);
  EXPECT_EQ(out[0].compute_s, 0.5);
}

// The battery wear of model spec section 13 (hevsize-2027) is in the stored
// row's detail: through the store and back bit for bit, so that a cache hit
// reports it; a row written before it (a detail without wear) reads back
// with has_wear false.
TEST_F(EvaluationCacheTest, TheWearFiguresRoundTripThroughTheStoreAndOldRowsHaveNone) {
  const EvaluationContext ctx = ShortContext();
  EvaluationCache cache(store_.get(), 1);
  ASSERT_TRUE(cache.EnsureModel(ctx).ok());
  engine::DesignVariables d = engine::PaperOptimumDesign();
  engine::DpOutcome o;
  o.status = engine::DpOutcome::Status::kOptimal;
  o.objective = 19.25;
  o.fuel_g = 3000.5;
  o.cycles.push_back({"short", 3000.5, 19.25, 0.185, 7, 0.6});
  o.cycles[0].has_wear = true;
  o.cycles[0].battery_damage = 1.0 / 3e6;
  o.cycles[0].battery_damage_per_100km = 100.0 / 3e6 / 0.185;
  o.cycles[0].peak_c_rate = 8.3;
  o.cycles[0].rms_c_rate = 0.1 + 0.2;
  o.cycles[0].battery_throughput_ah = 12.345678901234567;
  o.cycles[0].equivalent_full_cycles = 0.0625;
  o.cycles[0].wear_cost_g = 2.0 / 3;
  o.has_wear = true;
  o.battery_damage_per_100km = o.cycles[0].battery_damage_per_100km;
  o.battery_life_km = 100 / o.battery_damage_per_100km;
  o.peak_c_rate = 8.3;
  o.rms_c_rate = 0.1 + 0.2;
  o.wear_cost_g = 2.0 / 3;
  const std::string key = EvaluationKey(ctx.fingerprint, d);
  ASSERT_TRUE(store_->PutEvaluation(OutcomeToStored(key, ctx.fingerprint, d, o)).ok());
  const auto row = store_->GetEvaluation(key);
  ASSERT_TRUE(row.ok() && row->has_value());
  const engine::DpOutcome back = StoredToOutcome(**row);
  EXPECT_TRUE(back.has_wear);
  EXPECT_EQ(Bits(back.battery_damage_per_100km), Bits(o.battery_damage_per_100km));
  EXPECT_EQ(Bits(back.battery_life_km), Bits(o.battery_life_km));
  EXPECT_EQ(Bits(back.peak_c_rate), Bits(o.peak_c_rate));
  EXPECT_EQ(Bits(back.rms_c_rate), Bits(o.rms_c_rate));
  EXPECT_EQ(Bits(back.wear_cost_g), Bits(o.wear_cost_g));
  ASSERT_EQ(back.cycles.size(), 1u);
  const engine::CycleFuel& c = back.cycles[0];
  EXPECT_TRUE(c.has_wear);
  EXPECT_EQ(Bits(c.battery_damage), Bits(o.cycles[0].battery_damage));
  EXPECT_EQ(Bits(c.battery_damage_per_100km), Bits(o.cycles[0].battery_damage_per_100km));
  EXPECT_EQ(Bits(c.peak_c_rate), Bits(o.cycles[0].peak_c_rate));
  EXPECT_EQ(Bits(c.rms_c_rate), Bits(o.cycles[0].rms_c_rate));
  EXPECT_EQ(Bits(c.battery_throughput_ah), Bits(o.cycles[0].battery_throughput_ah));
  EXPECT_EQ(Bits(c.equivalent_full_cycles), Bits(o.cycles[0].equivalent_full_cycles));
  EXPECT_EQ(Bits(c.wear_cost_g), Bits(o.cycles[0].wear_cost_g));
  // The cache answers the same figures.
  const auto hit = cache.Evaluate(ctx, {d});
  EXPECT_EQ(cache.computed(), 0);
  EXPECT_TRUE(hit[0].cache_hit);
  EXPECT_EQ(Bits(hit[0].battery_life_km), Bits(o.battery_life_km));

  // A row of an earlier version: its detail has the cycles and the grid
  // error estimates only (fields 1-3 of EvaluationDetail).
  hevsize::v1::EvaluationDetail old_detail;
  hevsize::v1::CycleResult* old_cycle = old_detail.add_cycles();
  old_cycle->set_cycle("short");
  old_cycle->set_fuel_g(3000.5);
  old_detail.set_grid_error_estimate_g(1.5);
  d.bat_ah = 1.5;
  StoredEvaluation old_row = OutcomeToStored(EvaluationKey(ctx.fingerprint, d), ctx.fingerprint, d, engine::DpOutcome{});
  old_row.status = StoredEvaluationStatus::kOptimal;
  old_row.detail = old_detail.SerializeAsString();
  ASSERT_TRUE(store_->PutEvaluation(old_row).ok());
  const auto old_back = store_->GetEvaluation(old_row.key);
  ASSERT_TRUE(old_back.ok() && old_back->has_value());
  const engine::DpOutcome old_outcome = StoredToOutcome(**old_back);
  EXPECT_FALSE(old_outcome.has_wear);
  EXPECT_EQ(old_outcome.battery_life_km, 0);
  ASSERT_EQ(old_outcome.cycles.size(), 1u);
  EXPECT_FALSE(old_outcome.cycles[0].has_wear);
  EXPECT_EQ(old_outcome.grid_error_estimate_g, 1.5);
}

// The cache keys of a file written by a version-1 server: the row of the
// paper's baseline design on the built-in cycle, stored under the key that the
// hand-written SHA-256 computed (pinned in sha256_test.cc), is found by
// today's key computation under its model's fingerprint. Today's fingerprint
// of that model is another one since the boundary extension (dp.algorithm=2: the DP's
// results changed), so the older DP's row is not reused for today's DP.
TEST(VersionOneCacheKeysTest, StayValid) {
  constexpr char kFingerprintV1[] = "13d873c93810657345fd554d5dfd3ce622a8add36c15a59a4d63ba968dbd4627";
  constexpr char kKeyV1[] = "2da31330520e479f99dbfd08e0413b5121ba0891d407189151d1fa22a3fe2898";
  const std::string dir = hevsize::testing::MakeTempDir();
  ASSERT_FALSE(dir.empty());
  const std::string path = dir + "/v1.db";
  {
    // The file as a version-1 server wrote it: schema step 1 (never edited)
    // and one row.
    auto c = sql::Connection::Open(path, {sql::OpenMode::kReadWriteCreate});
    ASSERT_TRUE(c.ok()) << c.status().ToString();
    const Status written = (*c)->ExecuteScript(absl::StrCat(
        "PRAGMA journal_mode = WAL;", std::string(MigrationSql(0)), "PRAGMA user_version = 1;",
        "INSERT INTO models VALUES('", kFingerprintV1, "', 'paper model', 1700000000000);",
        "INSERT INTO evaluations VALUES('", kKeyV1, "', '", kFingerprintV1,
        "', 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 4.769, 1, '', 30.25, 2000.5, '{}', 1.5, 1700000000001);"));
    ASSERT_TRUE(written.ok()) << written.ToString();
  }
  auto store = Store::Open(path);
  ASSERT_TRUE(store.ok()) << store.status().ToString();

  engine::DriveCycle builtin = engine::BuiltinUrbanDeliveryCycle();
  builtin.name = "builtin";  // as CycleRegistry names it
  const EvaluationContext context = MakeEvaluationContext(engine::PaperModel(), {{builtin, 1.0}}, engine::DpOptions{});
  EXPECT_NE(context.fingerprint, kFingerprintV1);
  {
    EvaluationCache cache(store->get(), 1);
    auto today = cache.Lookup(context, {engine::BaselineDesign()});
    ASSERT_TRUE(today.ok()) << today.status().ToString();
    ASSERT_EQ(today->size(), 1u);
    EXPECT_FALSE((*today)[0].has_value()) << "a row of the older DP is reused by today's";
    EvaluationContext v1 = context;
    v1.fingerprint = kFingerprintV1;
    auto found = cache.Lookup(v1, {engine::BaselineDesign()});
    ASSERT_TRUE(found.ok()) << found.status().ToString();
    ASSERT_EQ(found->size(), 1u);
    ASSERT_TRUE((*found)[0].has_value()) << "the v1 row is not found under its model's key";
    EXPECT_EQ((*found)[0]->key, kKeyV1);
    EXPECT_EQ(Bits((*found)[0]->objective), Bits(30.25));
    EXPECT_EQ(cache.computed(), 0);
  }
  store->reset();
  std::error_code ec;
  fs::remove_all(dir, ec);
}

TEST_F(EvaluationCacheTest, ComputeLogHasExactlyOneLinePerComputedKey) {
  const std::string log = dir_ + "/compute.log";
  const EvaluationContext ctx = ShortContext();
  const std::vector<engine::DesignVariables> designs = ThreeDesigns();
  std::vector<std::string> keys;
  ASSERT_EQ(setenv("HEVSIZE_COMPUTE_LOG", log.c_str(), 1), 0);
  {
    EvaluationCache cache(store_.get(), 2);
    unsetenv("HEVSIZE_COMPUTE_LOG");  // read at construction only
    cache.Evaluate(ctx, {designs[0], designs[1]}, &keys);
    cache.Evaluate(ctx, {designs[0], designs[1]});  // hits: no lines
    EXPECT_EQ(cache.computed(), 2);
    // Lines are fsync'd as computations finish, before the cache closes.
    std::vector<std::string> lines = ReadLines(log);
    EXPECT_EQ(lines.size(), 2u);
    std::vector<std::string> third_key;
    cache.Evaluate(ctx, designs, &third_key);  // one more computation
    EXPECT_EQ(cache.computed(), 3);
    keys.push_back(third_key[2]);
  }
  std::vector<std::string> lines = ReadLines(log);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(std::multiset<std::string>(lines.begin(), lines.end()),
            std::multiset<std::string>(keys.begin(), keys.end()));
  // The first two lines are the first batch's keys (in some order).
  EXPECT_EQ(std::set<std::string>(lines.begin(), lines.begin() + 2),
            std::set<std::string>(keys.begin(), keys.begin() + 2));
  EXPECT_EQ(lines[2], keys[2]);

  // Without the variable nothing is logged.
  {
    EvaluationCache cache(store_.get(), 1);
    engine::DesignVariables d;
    d.bat_num = 2.0;
    cache.Evaluate(ctx, {d});
    EXPECT_EQ(cache.computed(), 1);
  }
  EXPECT_EQ(ReadLines(log).size(), 3u);
}

// ---- a RemoteExecutor (scale-out): the misses go to it, with the same
// single flight and store, and a declined miss is computed locally ----

// Computes with the engine like an evaluator would, counting the calls; the
// first `decline` calls return nullopt (no evaluator answers). Each call
// waits at `gate` until released, so that a test can pile up concurrent
// callers of one key.
class FakeRemote final : public RemoteExecutor {
 public:
  explicit FakeRemote(int decline = 0, int concurrency = 3) : decline_(decline), concurrency_(concurrency) {}
  std::optional<engine::DpOutcome> Evaluate(const EvaluationContext& ctx, const engine::DesignVariables& design,
                                            const CancellationToken&) override {
    gate_.wait();
    if (calls_.fetch_add(1) < decline_) return std::nullopt;
    engine::DpOutcome o = engine::EvaluateDesignDp(ctx.params, ctx.cycles, ctx.dp, design);
    o.compute_s = 42;  // marks a remote computation
    return o;
  }
  int concurrency() const override { return concurrency_; }
  int calls() const { return calls_.load(); }
  void Release() { gate_.count_down(); }

 private:
  const int decline_;
  const int concurrency_;
  std::atomic<int> calls_{0};
  std::latch gate_{1};
};

TEST_F(EvaluationCacheTest, MissesGoToTheRemoteExecutorWithSingleFlightAcrossCallers) {
  const EvaluationContext ctx = ShortContext();
  const std::vector<engine::DesignVariables> designs = ThreeDesigns();
  FakeRemote remote;
  std::vector<engine::DpOutcome> a, b;
  {
    EvaluationCache cache(store_.get(), 1, nullptr, &remote);
    // Two callers of the same three keys: each key is sent once.
    std::thread first([&] { a = cache.Evaluate(ctx, designs); });
    std::thread second([&] { b = cache.Evaluate(ctx, designs); });
    // Both callers are registered (3 flights, 3 joins) before any answer.
    for (int i = 0; i < 2000 && cache.joined() < 3; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    EXPECT_EQ(cache.joined(), 3);
    remote.Release();
    first.join();
    second.join();
    EXPECT_EQ(remote.calls(), 3);
    EXPECT_EQ(cache.computed(), 3);
    EXPECT_EQ(cache.computed_remotely(), 3);
    EXPECT_EQ(cache.remote_fallbacks(), 0);
  }
  ASSERT_EQ(a.size(), 3u);
  ASSERT_EQ(b.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    SCOPED_TRACE(i);
    const engine::DpOutcome local = engine::EvaluateDesignDp(ctx.params, ctx.cycles, ctx.dp, designs[i]);
    EXPECT_EQ(Bits(a[i].objective), Bits(local.objective));
    EXPECT_EQ(Bits(b[i].objective), Bits(local.objective));
    EXPECT_EQ(a[i].compute_s, 42);
    EXPECT_NE(a[i].cache_hit, b[i].cache_hit);  // one paid, the other joined
    // Stored like a local computation, with the remote's compute time.
    auto row = store_->GetEvaluation(EvaluationKey(ctx.fingerprint, designs[i]));
    ASSERT_TRUE(row.ok() && row->has_value());
    EXPECT_EQ(Bits((*row)->objective), Bits(local.objective));
    EXPECT_EQ((*row)->compute_s, 42);
  }
}

TEST_F(EvaluationCacheTest, AMissTheRemoteDeclinesIsComputedLocally) {
  const EvaluationContext ctx = ShortContext();
  const std::vector<engine::DesignVariables> designs = ThreeDesigns();
  FakeRemote remote(/*decline=*/2);  // the first two calls: no evaluator answers
  remote.Release();
  EvaluationCache cache(store_.get(), 1, nullptr, &remote);
  const std::vector<engine::DpOutcome> out = cache.Evaluate(ctx, designs);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(remote.calls(), 3);
  EXPECT_EQ(cache.computed(), 3);
  EXPECT_EQ(cache.computed_remotely(), 1);
  EXPECT_EQ(cache.remote_fallbacks(), 2);
  int remote_marked = 0;
  for (size_t i = 0; i < 3; ++i) {
    const engine::DpOutcome local = engine::EvaluateDesignDp(ctx.params, ctx.cycles, ctx.dp, designs[i]);
    EXPECT_EQ(Bits(out[i].objective), Bits(local.objective)) << i;
    remote_marked += out[i].compute_s == 42;
  }
  EXPECT_EQ(remote_marked, 1);
  // Nothing lost: every key is stored.
  for (const engine::DesignVariables& d : designs) {
    auto row = store_->GetEvaluation(EvaluationKey(ctx.fingerprint, d));
    EXPECT_TRUE(row.ok() && row->has_value());
  }
}

}  // namespace
}  // namespace hevsize::server
