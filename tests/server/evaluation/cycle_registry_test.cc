// Copyright 2026 The hevsize Authors.
//
// Unit tests of the server's cycle registry (server/evaluation/cycle_registry.h): the
// built-in cycle, shipped CSV files written into a fresh temporary directory,
// uploads validated and persisted in a real SQLite store, and reloaded by a
// new registry on the reopened store.
#include "server/evaluation/cycle_registry.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/cycle/builtin_cycle.h"
#include "engine/cycle/drive_cycle.h"
#include "server/store/store.h"
#include "tests/test_support.h"

namespace hevsize::server {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::hevsize::testing::IsOk;
using ::hevsize::testing::StatusIs;

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  ASSERT_TRUE(out.good()) << path;
}

// time_s,speed_mps rows at step `step` with the given speeds.
std::string Csv(const std::vector<double>& speeds, double step = 1.0, bool grade = false) {
  std::string s = grade ? "time_s,speed_mps,grade\n" : "time_s,speed_mps\n";
  for (size_t i = 0; i < speeds.size(); ++i) {
    char row[96];
    if (grade) {
      std::snprintf(row, sizeof row, "%g,%g,0.01\n", step * static_cast<double>(i), speeds[i]);
    } else {
      std::snprintf(row, sizeof row, "%g,%g\n", step * static_cast<double>(i), speeds[i]);
    }
    s += row;
  }
  return s;
}

// Valid cycles (at least 100 m, drive_cycle.h). kTrip: launch at 5 m/s^2 to
// 15 m/s, 4 s cruise, stop; 11 samples, 10 s, trapezoids 2.5 + 7.5 + 12.5 +
// 4 * 15 + 12.5 + 7.5 + 2.5 = 105 m. kOtherTrip: one sample differs (16 m/s),
// 106 m. kLongTrip: to 20 m/s, 11 samples, 120 m.
const std::vector<double> kTrip = {0, 5, 10, 15, 15, 15, 15, 15, 10, 5, 0};
const std::vector<double> kOtherTrip = {0, 5, 10, 15, 15, 16, 15, 15, 10, 5, 0};
const std::vector<double> kLongTrip = {0, 5, 10, 15, 20, 20, 20, 15, 10, 5, 0};

std::map<std::string, CycleInfo> ByName(const std::vector<CycleInfo>& list) {
  std::map<std::string, CycleInfo> m;
  for (const CycleInfo& c : list) m[c.name] = c;
  return m;
}

class CycleRegistryTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = hevsize::testing::MakeTempDir();
    ASSERT_FALSE(dir_.empty());
    shipped_ = dir_ + "/shipped";
    fs::create_directory(shipped_);
    OpenStore();
  }
  void TearDown() override {
    store_.reset();
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  void OpenStore() {
    auto store = Store::Open(dir_ + "/store.db");
    ASSERT_THAT(store, IsOk());
    store_ = std::move(store).value();
  }
  std::unique_ptr<CycleRegistry> Create(const std::string& shipped) {
    auto r = CycleRegistry::Create(store_.get(), shipped, 1.0);
    EXPECT_THAT(r, IsOk());
    if (!r.ok()) return nullptr;
    return std::move(r).value();
  }

  std::string dir_, shipped_;
  std::unique_ptr<Store> store_;
};

TEST_F(CycleRegistryTest, AnEmptyShippedDirHasOnlyTheBuiltinCycle) {
  auto r = Create(shipped_);
  ASSERT_NE(r, nullptr);
  const std::vector<CycleInfo> list = r->List();
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0].name, "builtin");
  EXPECT_EQ(list[0].source, "builtin");
  EXPECT_EQ(list[0].content_hash.size(), 64u);
  // The statistics of the built-in cycle (builtin_cycle.h).
  EXPECT_EQ(list[0].stats.num_samples, 1827);
  EXPECT_DOUBLE_EQ(list[0].stats.duration_s, 1826.0);
  EXPECT_NEAR(list[0].stats.distance_m, 14842.99763, 1e-6 * 14842.99763);

  auto c = r->Get("builtin");
  ASSERT_THAT(c, IsOk());
  EXPECT_EQ(c->name, "builtin");
  EXPECT_EQ(c->speed_mps, engine::BuiltinUrbanDeliveryCycle().speed_mps);
}

TEST_F(CycleRegistryTest, NoShippedDirOrAMissingOneIsOnlyTheBuiltinCycle) {
  for (const std::string& shipped : {std::string(), dir_ + "/does-not-exist"}) {
    auto r = Create(shipped);
    ASSERT_NE(r, nullptr);
    ASSERT_EQ(r->List().size(), 1u) << shipped;
    EXPECT_EQ(r->List()[0].name, "builtin");
  }
}

TEST_F(CycleRegistryTest, ShippedCsvsAreRegisteredAndABadOneIsSkipped) {
  WriteFile(shipped_ + "/alpha.csv", Csv(kTrip));
  WriteFile(shipped_ + "/beta_2.csv", Csv(kLongTrip, 1.0, true));
  WriteFile(shipped_ + "/broken.csv", "time_s,speed_mps\n0,0\n1,-1\n2,0\n");  // negative speed
  WriteFile(shipped_ + "/idle.csv", Csv(std::vector<double>(601, 0.0)));       // 0 m
  WriteFile(shipped_ + "/readme.txt", "not a cycle\n");
  auto r = Create(shipped_);
  ASSERT_NE(r, nullptr);
  const auto m = ByName(r->List());
  ASSERT_EQ(m.size(), 3u);
  ASSERT_TRUE(m.count("alpha"));
  ASSERT_TRUE(m.count("beta_2"));
  ASSERT_TRUE(m.count("builtin"));
  EXPECT_FALSE(m.count("broken"));
  EXPECT_FALSE(m.count("idle"));
  EXPECT_EQ(m.at("alpha").source, "shipped");
  EXPECT_EQ(m.at("beta_2").source, "shipped");
  EXPECT_EQ(m.at("alpha").stats.num_samples, 11);
  EXPECT_DOUBLE_EQ(m.at("alpha").stats.duration_s, 10.0);
  EXPECT_DOUBLE_EQ(m.at("alpha").stats.distance_m, 105.0);  // kTrip
  EXPECT_DOUBLE_EQ(m.at("alpha").stats.max_speed_mps, 15.0);
  // kTrip's 5 m/s^2 launch is above the 3 m/s^2 warning: kept, with the warning.
  ASSERT_EQ(m.at("alpha").warnings.size(), 1u);
  EXPECT_THAT(m.at("alpha").warnings[0], HasSubstr("acceleration of 5 m/s^2 is above 3 m/s^2"));
  EXPECT_TRUE(m.at("builtin").warnings.empty());
  EXPECT_NE(m.at("alpha").content_hash, m.at("beta_2").content_hash);

  auto beta = r->Get("beta_2");
  ASSERT_THAT(beta, IsOk());
  EXPECT_EQ(beta->name, "beta_2");
  EXPECT_EQ(beta->speed_mps, kLongTrip);
  EXPECT_EQ(beta->grade, std::vector<double>(11, 0.01));

  auto broken = r->Get("broken");
  EXPECT_THAT(broken, StatusIs(StatusCode::kNotFound));
}

TEST_F(CycleRegistryTest, ShippedFilesWithABadNameOrTheWrongStepAreSkipped) {
  WriteFile(shipped_ + "/Upper.csv", Csv(kTrip));
  WriteFile(shipped_ + "/two_second.csv", Csv(kTrip, 2.0));
  WriteFile(shipped_ + "/good.csv", Csv(kTrip));
  auto r = Create(shipped_);
  ASSERT_NE(r, nullptr);
  const auto m = ByName(r->List());
  EXPECT_EQ(m.size(), 2u);
  EXPECT_TRUE(m.count("good"));
  EXPECT_TRUE(m.count("builtin"));
}

TEST_F(CycleRegistryTest, PutValidatesTheCsvNamingTheLine) {
  auto r = Create(shipped_);
  ASSERT_NE(r, nullptr);
  const auto s = r->Put("neg", "time_s,speed_mps\n0,0\n1,2\n2,-0.5\n3,0\n");
  ASSERT_THAT(s, StatusIs(StatusCode::kInvalidArgument));
  // Line 4 counts the header: "<name>:<line>: <problem>".
  EXPECT_THAT(s.status().message(), HasSubstr("neg:4:"));
  EXPECT_THAT(s.status().message(), HasSubstr("-0.5"));
  EXPECT_THAT(r->Get("neg"), StatusIs(StatusCode::kNotFound));
  auto stored = store_->ListCycles();
  ASSERT_THAT(stored, IsOk());
  EXPECT_TRUE(stored->empty());

  const auto header = r->Put("hdr", "t,v\n0,0\n1,1\n");
  ASSERT_THAT(header, StatusIs(StatusCode::kInvalidArgument, HasSubstr("hdr:1:")));
}

TEST_F(CycleRegistryTest, PutValidatesTheName) {
  auto r = Create(shipped_);
  ASSERT_NE(r, nullptr);
  for (const std::string& bad : {std::string("Mixed"), std::string("with space"), std::string(""),
                                 std::string(65, 'a')}) {
    const auto s = r->Put(bad, Csv(kTrip));
    // The echo is cut to 64 bytes: 65 'a' show as 64 and "...(+1 bytes)".
    const std::string shown = bad.size() > 64 ? bad.substr(0, 64) + "...(+1 bytes)" : bad;
    ASSERT_THAT(s, StatusIs(StatusCode::kInvalidArgument, HasSubstr("name = '" + shown + "'"))) << bad;
  }
}

TEST_F(CycleRegistryTest, PutRejectsBuiltinAndShippedNames) {
  WriteFile(shipped_ + "/alpha.csv", Csv(kTrip));
  auto r = Create(shipped_);
  ASSERT_NE(r, nullptr);
  const auto b = r->Put("builtin", Csv(kOtherTrip));
  ASSERT_THAT(b, StatusIs(StatusCode::kAlreadyExists, HasSubstr("'builtin'")));
  // Even with the shipped file's exact contents.
  const auto a = r->Put("alpha", Csv(kTrip));
  ASSERT_THAT(a, StatusIs(StatusCode::kAlreadyExists, HasSubstr("'alpha'")));
  EXPECT_EQ(ByName(r->List()).at("alpha").source, "shipped");
  auto stored = store_->ListCycles();
  ASSERT_THAT(stored, IsOk());
  EXPECT_TRUE(stored->empty());
}

TEST_F(CycleRegistryTest, PutSameContentsTwiceIsOkDifferentContentsAlreadyExists) {
  auto r = Create(shipped_);
  ASSERT_NE(r, nullptr);
  const std::string csv = Csv(kTrip);
  const auto first = r->Put("mine", csv);
  ASSERT_THAT(first, IsOk());
  EXPECT_EQ(first->name, "mine");
  EXPECT_EQ(first->source, "uploaded");
  EXPECT_EQ(first->stats.num_samples, 11);
  EXPECT_EQ(first->content_hash.size(), 64u);

  const auto again = r->Put("mine", csv);
  ASSERT_THAT(again, IsOk());
  EXPECT_EQ(again->content_hash, first->content_hash);
  // Same samples, different bytes (CRLF): the same cycle.
  std::string crlf;
  for (char c : csv) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  EXPECT_THAT(r->Put("mine", crlf), IsOk());

  const auto other = r->Put("mine", Csv(kOtherTrip));
  ASSERT_THAT(other, StatusIs(StatusCode::kAlreadyExists, HasSubstr("'mine'")));
  // The first upload is kept.
  auto c = r->Get("mine");
  ASSERT_THAT(c, IsOk());
  EXPECT_EQ(c->speed_mps, kTrip);
  auto stored = store_->ListCycles();
  ASSERT_THAT(stored, IsOk());
  ASSERT_EQ(stored->size(), 1u);
  EXPECT_EQ((*stored)[0].csv, csv);
}

TEST_F(CycleRegistryTest, PutRejectsACycleWhoseStepIsNotTheModelsTs) {
  auto r = Create(shipped_);
  ASSERT_NE(r, nullptr);
  const auto s = r->Put("slow", Csv(kTrip, 2.0));
  ASSERT_THAT(s, StatusIs(StatusCode::kInvalidArgument, HasSubstr("time step 2 s")));
  EXPECT_THAT(s.status().message(), HasSubstr("model's Ts = 1 s"));
  EXPECT_THAT(r->Get("slow"), StatusIs(StatusCode::kNotFound));
  auto stored = store_->ListCycles();
  ASSERT_THAT(stored, IsOk());
  EXPECT_TRUE(stored->empty());
}

TEST_F(CycleRegistryTest, UploadsPersistAcrossARegistryOnTheReopenedStore) {
  const std::string csv = Csv(kLongTrip, 1.0, true);
  std::string hash;
  {
    auto r = Create(shipped_);
    ASSERT_NE(r, nullptr);
    const auto info = r->Put("persisted", csv);
    ASSERT_THAT(info, IsOk());
    hash = info->content_hash;
  }
  store_.reset();
  OpenStore();
  auto r = Create(shipped_);
  ASSERT_NE(r, nullptr);
  const auto m = ByName(r->List());
  ASSERT_EQ(m.size(), 2u);
  ASSERT_TRUE(m.count("persisted"));
  EXPECT_EQ(m.at("persisted").source, "uploaded");
  EXPECT_EQ(m.at("persisted").content_hash, hash);
  EXPECT_EQ(m.at("persisted").stats.num_samples, 11);
  auto c = r->Get("persisted");
  ASSERT_THAT(c, IsOk());
  EXPECT_EQ(c->name, "persisted");
  EXPECT_EQ(c->speed_mps, kLongTrip);
  EXPECT_EQ(c->grade, std::vector<double>(11, 0.01));
  // Same contents again: still fine; different: still refused.
  EXPECT_THAT(r->Put("persisted", csv), IsOk());
  EXPECT_THAT(r->Put("persisted", Csv(kOtherTrip)), StatusIs(StatusCode::kAlreadyExists));
}

// Regression (fixed): CycleRegistry::Create registers every shipped *.csv with
// Add(stem, "shipped", ...), and Add assigns cycles_[name] unconditionally, so
// a shipped "builtin.csv" silently replaces the built-in cycle (source becomes
// "shipped", Get("builtin") returns the file). "builtin" is reserved for the
// built-in cycle (convert.h) and names are unique across the sources
// (cycle_registry.h): the file must be skipped.
TEST_F(CycleRegistryTest, AShippedBuiltinCsvDoesNotReplaceTheBuiltinCycle) {
  WriteFile(shipped_ + "/builtin.csv", Csv(kTrip));
  auto r = Create(shipped_);
  ASSERT_NE(r, nullptr);
  const auto m = ByName(r->List());
  ASSERT_TRUE(m.count("builtin"));
  EXPECT_EQ(m.at("builtin").source, "builtin");
  EXPECT_EQ(m.at("builtin").stats.num_samples, 1827);
  auto c = r->Get("builtin");
  ASSERT_THAT(c, IsOk());
  EXPECT_EQ(c->speed_mps, engine::BuiltinUrbanDeliveryCycle().speed_mps);
}

// Regression (fixed): CycleRegistry::Create adds the store's uploaded cycles after the
// shipped ones through the same unconditional cycles_[name] assignment, so an
// upload named like a shipped file (uploaded before the file appeared in the
// shipped directory) replaces the shipped cycle at the next start. The header
// says uploads cannot replace a built-in or shipped name: the shipped cycle
// must stay (the stored upload skipped with a warning, as bad shipped files are).
TEST_F(CycleRegistryTest, AnUploadDoesNotReplaceAShippedCycleOfTheSameNameAfterARestart) {
  // Uploaded first, then a shipped file of the same name appears.
  {
    auto r = Create(shipped_);
    ASSERT_NE(r, nullptr);
    ASSERT_THAT(r->Put("gamma", Csv(kOtherTrip)), IsOk());
  }
  WriteFile(shipped_ + "/gamma.csv", Csv(kTrip));
  auto r = CycleRegistry::Create(store_.get(), shipped_, 1.0);
  ASSERT_THAT(r, IsOk());
  const auto m = ByName((*r)->List());
  ASSERT_TRUE(m.count("gamma"));
  EXPECT_EQ(m.at("gamma").source, "shipped");
  auto c = (*r)->Get("gamma");
  ASSERT_THAT(c, IsOk());
  EXPECT_EQ(c->speed_mps, kTrip);
}

TEST_F(CycleRegistryTest, PutRejectsACsvLargerThan4MiB) {
  auto r = Create(shipped_);
  ASSERT_NE(r, nullptr);
  std::string csv = Csv(kTrip);
  csv.append(4 * 1024 * 1024, '\n');  // trailing blank lines would parse
  const auto s = r->Put("big", csv);
  ASSERT_THAT(s, StatusIs(StatusCode::kInvalidArgument, "csv is larger than 4 MiB"));
}

// The plausibility rules of drive_cycle.h at upload: 601 samples at 0 m/s
// (0 m) and a file in km/h (a 1 m/s^2 ramp 0 … 60 "m/s", i.e. 0 … 216 km/h
// written as m/s: the first speed above 150 km/h = 41.67 m/s is 42 at t = 42 s,
// line 44) are refused naming the rule and the fix, and nothing is stored.
TEST_F(CycleRegistryTest, PutRefusesAnIdleCycleAndAKmhFileNamingTheRuleAndTheFix) {
  auto r = Create(shipped_);
  ASSERT_NE(r, nullptr);
  const auto idle = r->Put("idle", Csv(std::vector<double>(601, 0.0)));
  EXPECT_THAT(idle, StatusIs(StatusCode::kInvalidArgument,
                             "idle: distance 0 m over 600 s (601 samples, 100 % idle) is below the 100 m "
                             "minimum: fuel per distance is undefined for a cycle that barely moves; use a "
                             "cycle that drives (or check the speed column)"));
  std::vector<double> ramp;
  for (int k = 0; k <= 60; ++k) ramp.push_back(k);
  const auto kmh = r->Put("kmh", Csv(ramp));
  EXPECT_THAT(kmh, StatusIs(StatusCode::kInvalidArgument,
                            "kmh:44: speed 42 m/s (151.2 km/h) is above 150 km/h (41.6667 m/s), faster than "
                            "any truck: is the file in km/h? divide the speed column by 3.6 (from mph: "
                            "multiply by 0.44704)"));
  EXPECT_THAT(r->Get("idle"), StatusIs(StatusCode::kNotFound));
  EXPECT_THAT(r->Get("kmh"), StatusIs(StatusCode::kNotFound));
  auto stored = store_->ListCycles();
  ASSERT_THAT(stored, IsOk());
  EXPECT_TRUE(stored->empty());
}

// A valid but implausible upload is accepted with its warnings, in Put's
// answer and in List: 1000 samples, 960 at 0 m/s then 40 at 5 m/s (96 %
// idle, a 5 m/s^2 step, 197.5 m).
TEST_F(CycleRegistryTest, PutAcceptsAnImplausibleCycleWithItsWarnings) {
  auto r = Create(shipped_);
  ASSERT_NE(r, nullptr);
  std::vector<double> v(960, 0.0);
  v.resize(1000, 5.0);
  const auto info = r->Put("parked", Csv(v));
  ASSERT_THAT(info, IsOk());
  ASSERT_EQ(info->warnings.size(), 2u);
  EXPECT_THAT(info->warnings[0], HasSubstr("idle share 96 % is above 95 %"));
  EXPECT_THAT(info->warnings[1], HasSubstr("acceleration of 5 m/s^2 is above 3 m/s^2"));
  EXPECT_EQ(ByName(r->List()).at("parked").warnings, info->warnings);
  EXPECT_TRUE(ByName(r->List()).at("builtin").warnings.empty());
}

// An upload stored by an older version whose rules were looser (here an idle
// cycle) no longer parses: the server still starts, without that cycle.
TEST_F(CycleRegistryTest, AStoredUploadTheRulesNowRefuseIsSkippedAtStart) {
  const std::string idle = Csv(std::vector<double>(601, 0.0));
  ASSERT_THAT(store_->PutCycle(StoredCycle{"old_idle", "uploaded", idle, std::string(64, '0'), 0}), IsOk());
  ASSERT_THAT(store_->PutCycle(StoredCycle{"old_trip", "uploaded", Csv(kTrip), std::string(64, '1'), 0}), IsOk());
  auto r = Create(shipped_);
  ASSERT_NE(r, nullptr);
  const auto m = ByName(r->List());
  EXPECT_FALSE(m.count("old_idle"));
  EXPECT_TRUE(m.count("old_trip"));
  EXPECT_THAT(r->Get("old_idle"), StatusIs(StatusCode::kNotFound));
}

TEST_F(CycleRegistryTest, GetUnknownIsNotFoundNamingTheCycle) {
  auto r = Create(shipped_);
  ASSERT_NE(r, nullptr);
  const auto c = r->Get("nope");
  ASSERT_THAT(c, StatusIs(StatusCode::kNotFound, HasSubstr("'nope'")));
}

}  // namespace
}  // namespace hevsize::server
