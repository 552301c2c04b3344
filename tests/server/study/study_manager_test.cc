// Copyright 2026 The hevsize Authors.
//
// Unit tests of StudyManager::Submit's request ids (server/study/study_manager.h):
// an idempotency key scoped to its owner and its spec. The manager is never
// started, so every submitted study stays QUEUED and nothing is computed:
// the tests read the store and the queue depth only (one test starts it to
// see a stored study over the limits FAILED before it runs).
#include "server/study/study_manager.h"

#include <chrono>
#include <filesystem>
#include <thread>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "api/convert.h"
#include "engine/design/study_spec.h"
#include "engine/powertrain/model_parameters.h"
#include "server/evaluation/cycle_registry.h"
#include "server/evaluation/evaluation_cache.h"
#include "server/store/store.h"
#include "server/study/study_record.h"
#include "tests/test_support.h"

namespace hevsize::server {
namespace {

using ::hevsize::testing::StatusIs;

class StudyManagerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::hevsize::testing::MakeTempDir();
    ASSERT_FALSE(dir_.empty()) << "mkdtemp failed";
    auto store = Store::Open(dir_ + "/db.sqlite");
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    store_ = std::move(store).value();
    cache_ = std::make_unique<EvaluationCache>(store_.get(), 1);
    auto cycles = CycleRegistry::Create(store_.get(), "", engine::DefaultModel().time_step_s);
    ASSERT_TRUE(cycles.ok()) << cycles.status().ToString();
    cycles_ = std::move(cycles).value();
    manager_ = std::make_unique<StudyManager>(store_.get(), cache_.get(), cycles_.get(), StudyManagerOptions{});
  }
  void TearDown() override {
    manager_.reset();
    cycles_.reset();
    cache_.reset();
    store_.reset();
    std::filesystem::remove_all(dir_);
  }

  // The default spec (the built-in cycle) with `seed`.
  static engine::StudySpec Spec(std::uint64_t seed = 1) {
    engine::StudySpec spec;
    spec.seed = seed;
    return spec;
  }

  std::size_t StoredStudies() {
    auto page = store_->ListStudies({.page_size = 100});
    EXPECT_TRUE(page.ok()) << page.status().ToString();
    return page.ok() ? page->first.size() : 0;
  }

  std::string dir_;
  std::unique_ptr<Store> store_;
  std::unique_ptr<EvaluationCache> cache_;
  std::unique_ptr<CycleRegistry> cycles_;
  std::unique_ptr<StudyManager> manager_;
};

// The replay rule at Start(): a RUNNING study with two run starts that never
// ended (the server died twice; max_study_restarts = 2) is FAILED with the
// reason and its TYPE_FINISHED event, not replayed; one with a start that a
// graceful stop ended and one that did not end is replayed (1 < 2).
TEST_F(StudyManagerTest, AStudyTheServerDidNotSurviveTwiceIsFailedAtStart) {
  // st-stopped names a cycle that does not exist: its replay records its
  // start, then fails at once (no DP run in this test).
  engine::StudySpec unknown_cycle = Spec();
  unknown_cycle.cycles = {engine::StudyCycleSpec{.cycle = "no-such-cycle"}};
  for (const char* id : {"st-crashes", "st-stopped"}) {
    StoredStudy st;
    st.id = id;
    st.spec = SerializeSpec(std::string(id) == "st-stopped" ? unknown_cycle : Spec());
    st.state = StoredStudyState::kRunning;
    ASSERT_TRUE(store_->InsertStudy(st).ok());
    ASSERT_TRUE(store_->RecordRunStart(id, 1, "0.1.0").ok());
    ASSERT_TRUE(store_->RecordRunStart(id, 2, "0.1.0").ok());
  }
  ASSERT_TRUE(store_->RecordRunEnd("st-stopped", 1).ok());
  EXPECT_THAT(ValidateStudyManagerOptions({.max_study_restarts = 0}),
              StatusIs(StatusCode::kInvalidArgument, "StudyManagerOptions::max_study_restarts = 0 is outside [1, 1000]"));
  ASSERT_TRUE(manager_->Start().ok());
  auto crashed = store_->GetStudy("st-crashes");
  ASSERT_TRUE(crashed.ok() && crashed->has_value());
  EXPECT_EQ((*crashed)->state, StoredStudyState::kFailed);
  EXPECT_TRUE((*crashed)->message.starts_with("the server stopped 2 times while running this study (last at 20"))
      << (*crashed)->message;
  EXPECT_TRUE((*crashed)->message.ends_with(
      "); it was not replayed (--max-study-restarts 2); see "
      "docs/operations/backup-and-recovery.md#a-study-that-crashes-the-server"))
      << (*crashed)->message;
  auto events = store_->ListEvents("st-crashes", 0, 10);
  ASSERT_TRUE(events.ok());
  ASSERT_EQ(events->size(), 1u);
  hevsize::v1::StudyEvent finished;
  ASSERT_TRUE(finished.ParseFromString((*events)[0].payload));
  EXPECT_EQ(finished.type(), hevsize::v1::StudyEvent::TYPE_FINISHED);
  auto starts = store_->ListRunStarts("st-crashes");
  ASSERT_TRUE(starts.ok());
  EXPECT_EQ(starts->size(), 2u) << "a failed study is not started again";
  // The other one was replayed: a third start was recorded for its run.
  EXPECT_TRUE([&] {
    for (int i = 0; i < 200; ++i) {
      auto s = store_->ListRunStarts("st-stopped");
      if (s.ok() && s->size() == 3u) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }()) << "st-stopped was not replayed";
}

TEST_F(StudyManagerTest, SameOwnerIdAndSpecReturnsTheFirstStudy) {
  const engine::ModelParameters model = engine::DefaultModel();
  auto first = manager_->Submit("rq-1", Spec(), model, "alice");
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  auto retry = manager_->Submit("rq-1", Spec(), model, "alice");
  ASSERT_TRUE(retry.ok()) << retry.status().ToString();
  EXPECT_EQ(retry->id, first->id);
  EXPECT_EQ(retry->owner, "alice");
  EXPECT_EQ(retry->request_id, "rq-1");
  EXPECT_EQ(StoredStudies(), 1u);
  EXPECT_EQ(manager_->QueueDepth(), 1) << "the retry queued nothing";
}

TEST_F(StudyManagerTest, SameOwnerAndIdWithADifferentSpecIsAlreadyExistsNamingTheFirstStudy) {
  const engine::ModelParameters model = engine::DefaultModel();
  auto first = manager_->Submit("rq-1", Spec(1), model, "alice");
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  const std::string expected = "request_id 'rq-1' was used for study '" + first->id +
                               "' with a different spec; use a new request id";
  // Another seed: another spec.
  EXPECT_THAT(manager_->Submit("rq-1", Spec(2), model, "alice").status(),
              StatusIs(StatusCode::kAlreadyExists, expected));
  // The same spec under another model (payload 5000 kg instead of the
  // default's): the model is part of the stored spec.
  engine::ModelParameters heavier = model;
  heavier.vehicle.payload_kg = 5000;
  ASSERT_NE(heavier.vehicle.payload_kg, model.vehicle.payload_kg);
  EXPECT_THAT(manager_->Submit("rq-1", Spec(1), heavier, "alice").status(),
              StatusIs(StatusCode::kAlreadyExists, expected));
  EXPECT_EQ(StoredStudies(), 1u);
  EXPECT_EQ(manager_->QueueDepth(), 1);
}

TEST_F(StudyManagerTest, AnotherOwnersRequestIdIsAnIndependentStudy) {
  const engine::ModelParameters model = engine::DefaultModel();
  auto alice = manager_->Submit("rq-1", Spec(1), model, "alice");
  ASSERT_TRUE(alice.ok()) << alice.status().ToString();
  // bob's rq-1, with alice's spec and with another: bob's own studies.
  auto bob = manager_->Submit("rq-1", Spec(1), model, "bob");
  ASSERT_TRUE(bob.ok()) << bob.status().ToString();
  EXPECT_NE(bob->id, alice->id);
  EXPECT_EQ(bob->owner, "bob");
  auto bob_retry = manager_->Submit("rq-1", Spec(1), model, "bob");
  ASSERT_TRUE(bob_retry.ok()) << bob_retry.status().ToString();
  EXPECT_EQ(bob_retry->id, bob->id);
  // Without tokens the owner is "": a third key space.
  auto nobody = manager_->Submit("rq-1", Spec(3), model, "");
  ASSERT_TRUE(nobody.ok()) << nobody.status().ToString();
  EXPECT_NE(nobody->id, alice->id);
  EXPECT_NE(nobody->id, bob->id);
  // bob's conflicting spec names bob's study, never alice's.
  const Status conflict = manager_->Submit("rq-1", Spec(2), model, "bob").status();
  EXPECT_THAT(conflict, StatusIs(StatusCode::kAlreadyExists, ::testing::HasSubstr("'" + bob->id + "'")));
  EXPECT_THAT(conflict.message(), ::testing::Not(::testing::HasSubstr(alice->id)));
  EXPECT_EQ(StoredStudies(), 3u);
  EXPECT_EQ(manager_->QueueDepth(), 3);
}

TEST_F(StudyManagerTest, SubmissionsWithoutARequestIdAreNeverMerged) {
  const engine::ModelParameters model = engine::DefaultModel();
  auto a = manager_->Submit("", Spec(), model, "alice");
  auto b = manager_->Submit("", Spec(), model, "alice");
  ASSERT_TRUE(a.ok() && b.ok()) << a.status().ToString() << " " << b.status().ToString();
  EXPECT_NE(a->id, b->id);
  EXPECT_EQ(StoredStudies(), 2u);
}

// A study stored by an earlier server: its spec bytes lack max_iterations
// (0 on the wire, which reads as the default 30), so they differ from this
// server's bytes of the same spec, yet it is the same spec.
TEST_F(StudyManagerTest, TheStoredSpecIsComparedAsThisServerReadsIt) {
  const engine::ModelParameters model = engine::DefaultModel();
  hevsize::v1::StudySpec old = api::StudySpecToProto(Spec());
  *old.mutable_model() = api::ModelToProto(model);
  ASSERT_EQ(old.max_iterations(), 30) << "the default the old bytes leave out";
  old.clear_max_iterations();
  StoredStudy row;
  row.id = "st-old";
  row.request_id = "rq-old";
  row.owner = "alice";
  row.spec = old.SerializeAsString();
  row.state = StoredStudyState::kSucceeded;
  row.created_ms = 1;
  ASSERT_TRUE(store_->InsertStudy(row).ok());
  ASSERT_NE(row.spec, SerializeSpec(Spec(), model)) << "the bytes differ";

  auto retry = manager_->Submit("rq-old", Spec(), model, "alice");
  ASSERT_TRUE(retry.ok()) << retry.status().ToString();
  EXPECT_EQ(retry->id, "st-old");
  engine::StudySpec fewer = Spec();
  fewer.max_iterations = 29;
  EXPECT_THAT(manager_->Submit("rq-old", fewer, model, "alice").status(),
              StatusIs(StatusCode::kAlreadyExists, "request_id 'rq-old' was used for study 'st-old' with a "
                                                   "different spec; use a new request id"));
  EXPECT_EQ(StoredStudies(), 1u);
  EXPECT_EQ(manager_->QueueDepth(), 0);
}

// A stored study is priced again before it runs (AdmitStudy): one that the
// server's limits no longer admit (a restart with a lower
// --max-study-evaluations) is FAILED with the reason instead of run. The
// default spec plans min(2000, 1 + 40 + 4 x 1210) = 2000 DP evaluations.
TEST_F(StudyManagerTest, AStoredStudyOverTodaysLimitsFailsWithTheReasonInsteadOfRunning) {
  auto queued = manager_->Submit("", Spec(), engine::DefaultModel(), "");
  ASSERT_TRUE(queued.ok()) << queued.status().ToString();
  manager_.reset();  // the server stops with the study queued
  StudyManagerOptions options;
  options.limits.max_study_evaluations = 100;
  manager_ = std::make_unique<StudyManager>(store_.get(), cache_.get(), cycles_.get(), options);
  ASSERT_TRUE(manager_->Start().ok());
  std::optional<StoredStudy> row;
  for (int i = 0; i < 2000; ++i) {  // polled (at most 20 s), not timed
    auto r = store_->GetStudy(queued->id);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    row = *r;
    if (row && row->state == StoredStudyState::kFailed) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(row.has_value());
  EXPECT_EQ(row->state, StoredStudyState::kFailed);
  EXPECT_THAT(row->message, ::testing::HasSubstr("not run: spec.max_evaluations = 2000"));
  EXPECT_THAT(row->message, ::testing::HasSubstr("the limit is --max-study-evaluations = 100"));
  EXPECT_EQ(cache_->computed(), 0) << "nothing was computed";
}

}  // namespace
}  // namespace hevsize::server
