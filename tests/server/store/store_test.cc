// Copyright 2026 The hevsize Authors.
//
// The storage suite: real files in a fresh temporary directory, real closes
// and reopens, concurrent writers and readers, and damaged storage (random
// bytes, a newer schema, read-only files and directories, a truncated file, a
// torn WAL), and the migration of a file that version 1 wrote. The store is
// inspected through its API and the database header bytes
// (https://sqlite.org/fileformat2.html#the_database_header); SQL runs
// directly (through server/sql, never sqlite3.h) only to write the version-1
// fixture.
#include "server/store/store.h"

#include <fcntl.h>
#include <grp.h>
#include <stdlib.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "absl/strings/str_cat.h"
#include "engine/powertrain/design_variables.h"
#include "server/common/sha256.h"
#include "server/store/sql/connection.h"
#include "server/store/sql/statement.h"
#include "tests/test_support.h"

namespace hevsize::server {
namespace {

using ::hevsize::testing::StatusIs;

namespace fs = std::filesystem;

// ---- status helpers ----

#define HEVSIZE_EXPECT_OK(expr)                          \
  do {                                                   \
    const ::hevsize::Status status_ = (expr);            \
    EXPECT_TRUE(status_.ok()) << status_.ToString();     \
  } while (false)
#define HEVSIZE_ASSERT_OK(expr)                          \
  do {                                                   \
    const ::hevsize::Status status_ = (expr);            \
    ASSERT_TRUE(status_.ok()) << status_.ToString();     \
  } while (false)

template <typename T>
T ValueOrDie(StatusOr<T> s) {
  EXPECT_TRUE(s.ok()) << s.status().ToString();
  if (!s.ok()) std::abort();
  return std::move(s).value();
}

bool Contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

// ---- files ----

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

struct timespec MTime(const std::string& path) {
  struct stat st {};
  EXPECT_EQ(::stat(path.c_str(), &st), 0) << path;
  return st.st_mtim;
}

bool SameTime(const struct timespec& a, const struct timespec& b) {
  return a.tv_sec == b.tv_sec && a.tv_nsec == b.tv_nsec;
}

// Big-endian 32-bit field of the database header.
std::uint32_t HeaderU32(const std::string& bytes, std::size_t offset) {
  return (std::uint32_t{static_cast<unsigned char>(bytes[offset])} << 24) |
         (std::uint32_t{static_cast<unsigned char>(bytes[offset + 1])} << 16) |
         (std::uint32_t{static_cast<unsigned char>(bytes[offset + 2])} << 8) |
         std::uint32_t{static_cast<unsigned char>(bytes[offset + 3])};
}

// Runs an SQL script on the database file `path` (created if absent), the
// way an older version of the store would have written it.
Status ExecuteSqlScript(const std::string& path, const std::string& sql) {
  HEVSIZE_ASSIGN_OR_RETURN(std::unique_ptr<sql::Connection> c,
                           sql::Connection::Open(path, {sql::OpenMode::kReadWriteCreate}));
  return c->ExecuteScript("PRAGMA journal_mode = WAL;" + sql);
}

void PatchUserVersion(const std::string& path, std::uint32_t version) {
  std::string bytes = ReadBytes(path);
  ASSERT_GE(bytes.size(), 100u);
  for (int i = 0; i < 4; ++i) bytes[60 + i] = static_cast<char>(version >> (24 - 8 * i));
  WriteBytes(path, bytes);
}

std::uint64_t Bits(double v) { return std::bit_cast<std::uint64_t>(v); }

// ---- rows ----

constexpr char kFingerprint[] = "f00dfeedf00dfeedf00dfeedf00dfeedf00dfeedf00dfeedf00dfeedf00dfeed";

StoredEvaluation MakeEvaluation(int i, const std::string& tag = "eval") {
  StoredEvaluation e;
  e.key = Sha256Hex(tag + std::to_string(i));
  e.fingerprint = kFingerprint;
  e.design.mot_tor = 0.3 + 0.001 * i;
  e.design.mot_spd = 1.1;
  e.design.motorp = 0.75;
  e.design.vdscale = 1.05;
  e.design.sscale = 1.0;
  e.design.bat_num = 1.26;
  e.design.bat_ah = 0.5;
  e.design.i0 = 3.3;
  e.status = (i % 3 == 0) ? StoredEvaluationStatus::kDpInfeasible : StoredEvaluationStatus::kOptimal;
  e.message = e.status == StoredEvaluationStatus::kOptimal ? "" : "no feasible control";
  e.objective = e.status == StoredEvaluationStatus::kOptimal ? 30.0 + 0.5 * (i % 97) : 0.0;  // ties on purpose
  e.fuel_g = 1234.5 + i;
  // Proto bytes: binary, with NUL bytes inside.
  e.detail = std::string("\x0a\x05" "cwtvc" "\x10\x00\xff", 10) + std::to_string(i);
  e.compute_s = 0.25;
  e.created_ms = 1700000000000 + (i % 250);  // ties on purpose
  return e;
}

StoredStudy MakeStudy(const std::string& id, std::int64_t created_ms,
                      StoredStudyState state = StoredStudyState::kQueued) {
  StoredStudy s;
  s.id = id;
  s.spec = std::string("\x08\x01\x00\x12\x00spec\xfe", 10);  // proto bytes with NULs
  s.state = state;
  s.created_ms = created_ms;
  return s;
}

void ExpectSameEvaluation(const StoredEvaluation& a, const StoredEvaluation& b) {
  EXPECT_EQ(a.key, b.key);
  EXPECT_EQ(a.fingerprint, b.fingerprint);
  EXPECT_EQ(Bits(a.design.mot_tor), Bits(b.design.mot_tor));
  EXPECT_EQ(Bits(a.design.mot_spd), Bits(b.design.mot_spd));
  EXPECT_EQ(Bits(a.design.motorp), Bits(b.design.motorp));
  EXPECT_EQ(Bits(a.design.vdscale), Bits(b.design.vdscale));
  EXPECT_EQ(Bits(a.design.sscale), Bits(b.design.sscale));
  EXPECT_EQ(Bits(a.design.bat_num), Bits(b.design.bat_num));
  EXPECT_EQ(Bits(a.design.bat_ah), Bits(b.design.bat_ah));
  EXPECT_EQ(Bits(a.design.i0), Bits(b.design.i0));
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.message, b.message);
  EXPECT_EQ(Bits(a.objective), Bits(b.objective));
  EXPECT_EQ(Bits(a.fuel_g), Bits(b.fuel_g));
  EXPECT_EQ(a.detail, b.detail);
  EXPECT_EQ(a.legacy_detail_json, b.legacy_detail_json);
  EXPECT_EQ(Bits(a.compute_s), Bits(b.compute_s));
  EXPECT_EQ(a.created_ms, b.created_ms);
}

void ExpectSameStudy(const StoredStudy& a, const StoredStudy& b) {
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.request_id, b.request_id);
  EXPECT_EQ(a.spec, b.spec);
  EXPECT_EQ(a.legacy_spec_json, b.legacy_spec_json);
  EXPECT_EQ(a.state, b.state);
  EXPECT_EQ(a.phase, b.phase);
  EXPECT_EQ(a.iteration, b.iteration);
  EXPECT_EQ(a.planned, b.planned);
  EXPECT_EQ(a.done, b.done);
  EXPECT_EQ(a.cache_hits, b.cache_hits);
  EXPECT_EQ(a.computed, b.computed);
  EXPECT_EQ(a.infeasible, b.infeasible);
  EXPECT_EQ(a.failed, b.failed);
  EXPECT_EQ(a.has_best, b.has_best);
  EXPECT_EQ(a.best_key, b.best_key);
  EXPECT_EQ(Bits(a.best_objective), Bits(b.best_objective));
  EXPECT_EQ(Bits(a.elapsed_s), Bits(b.elapsed_s));
  EXPECT_EQ(a.last_sequence, b.last_sequence);
  EXPECT_EQ(a.termination, b.termination);
  EXPECT_EQ(a.message, b.message);
  EXPECT_EQ(a.result, b.result);
  EXPECT_EQ(a.legacy_result_json, b.legacy_result_json);
  EXPECT_EQ(a.created_ms, b.created_ms);
  EXPECT_EQ(a.finished_ms, b.finished_ms);
  EXPECT_EQ(a.owner, b.owner);
}

// Quotes, SQL metacharacters and multi-byte UTF-8 (no NUL: TEXT columns).
const std::string kAwkwardText = "it's \"quoted\"; DROP TABLE studies; -- Grüße, ✓, 燃費, 🚚 \\ % _ ?1";

class StoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::hevsize::testing::MakeTempDir();
    ASSERT_FALSE(dir_.empty()) << "mkdtemp failed";
    path_ = dir_ + "/store.db";
  }
  void TearDown() override {
    std::error_code ignored;
    fs::permissions(dir_, fs::perms::owner_all, fs::perm_options::add, ignored);
    fs::remove_all(dir_, ignored);
  }

  std::unique_ptr<Store> OpenOrDie(const StoreOptions& options = {}) {
    auto store = Store::Open(path_, options);
    EXPECT_TRUE(store.ok()) << store.status().ToString();
    if (!store.ok()) return nullptr;
    return std::move(store).value();
  }

  // A store holding the model row that evaluations refer to.
  std::unique_ptr<Store> OpenWithModel(const StoreOptions& options = {}) {
    auto store = OpenOrDie(options);
    if (store != nullptr) HEVSIZE_EXPECT_OK(store->PutModel(kFingerprint, "truck v1"));
    return store;
  }

  std::string dir_;
  std::string path_;
};

// ---------------------------------------------------------------------------
// Open, close, reopen
// ---------------------------------------------------------------------------

TEST_F(StoreTest, CreatesWalDatabaseAtSchemaVersionTwoAndKeepsDataAcrossReopen) {
  const StoredEvaluation evaluation = MakeEvaluation(1);
  StoredStudy study = MakeStudy("study-1", 1700000000123);
  study.request_id = "req-1";
  {
    auto store = OpenWithModel();
    ASSERT_NE(store, nullptr);
    EXPECT_EQ(store->path(), path_);
    HEVSIZE_ASSERT_OK(store->PutEvaluation(evaluation));
    HEVSIZE_ASSERT_OK(store->InsertStudy(study));
    HEVSIZE_ASSERT_OK(store->PutCycle(StoredCycle{"hill", "uploaded", "t,v\n0,0\n", "abc", 5}));
  }  // a real close: drains, checkpoints (TRUNCATE), closes every connection

  EXPECT_FALSE(fs::exists(path_ + "-wal")) << "the WAL is checkpointed and removed at close";
  EXPECT_FALSE(fs::exists(path_ + "-shm"));
  const std::string header = ReadBytes(path_);
  ASSERT_GE(header.size(), 100u);
  EXPECT_EQ(header.substr(0, 16), std::string("SQLite format 3\0", 16));
  EXPECT_EQ(header[18], 2) << "file format write version 2 = WAL";
  EXPECT_EQ(header[19], 2) << "file format read version 2 = WAL";
  EXPECT_EQ(HeaderU32(header, 60), 6u) << "user_version";
  EXPECT_EQ(HeaderU32(header, 60), static_cast<std::uint32_t>(kStoreSchemaVersion));

  auto store = OpenOrDie();
  ASSERT_NE(store, nullptr);
  auto got = ValueOrDie(store->GetEvaluation(evaluation.key));
  ASSERT_TRUE(got.has_value());
  ExpectSameEvaluation(*got, evaluation);
  auto got_study = ValueOrDie(store->GetStudy("study-1"));
  ASSERT_TRUE(got_study.has_value());
  ExpectSameStudy(*got_study, study);
  auto cycle = ValueOrDie(store->GetCycle("hill"));
  ASSERT_TRUE(cycle.has_value());
  EXPECT_EQ(cycle->csv, "t,v\n0,0\n");
  EXPECT_EQ(ValueOrDie(store->CountEvaluations()), 1);
  EXPECT_TRUE(ValueOrDie(store->IntegrityCheck()));
}

TEST_F(StoreTest, ReopeningManyTimesKeepsEveryWrite) {
  for (int round = 0; round < 5; ++round) {
    auto store = OpenWithModel();
    ASSERT_NE(store, nullptr);
    EXPECT_EQ(ValueOrDie(store->CountEvaluations()), round);
    HEVSIZE_ASSERT_OK(store->PutEvaluation(MakeEvaluation(round)));
  }
  auto store = OpenOrDie();
  EXPECT_EQ(ValueOrDie(store->CountEvaluations()), 5);
  EXPECT_EQ(HeaderU32(ReadBytes(path_), 60), 6u);
}

// Run starts (schema 6): numbered 1, 2, ... per study, durable when the
// call returns (read back after a reopen), the end recorded on its start
// only; a missing study or start is NOT_FOUND.
TEST_F(StoreTest, RunStartsAreNumberedPerStudyAndKeepTheirEnd) {
  {
    auto store = OpenOrDie();
    ASSERT_NE(store, nullptr);
    StoredStudy st;
    st.id = "st-a";
    st.state = StoredStudyState::kRunning;
    HEVSIZE_ASSERT_OK(store->InsertStudy(st));
    auto first = store->RecordRunStart("st-a", 100, "0.1.0");
    auto second = store->RecordRunStart("st-a", 200, "0.2.0");
    ASSERT_TRUE(first.ok() && second.ok());
    EXPECT_EQ(*first, 1);
    EXPECT_EQ(*second, 2);
    HEVSIZE_EXPECT_OK(store->RecordRunEnd("st-a", 1));
    EXPECT_THAT(store->RecordRunEnd("st-a", 3), StatusIs(StatusCode::kNotFound, "Store::RecordRunEnd: study 'st-a' has no run start 3"));
    EXPECT_THAT(store->RecordRunStart("st-none", 1, "0.1.0").status(),
                StatusIs(StatusCode::kNotFound, "Store::RecordRunStart: study 'st-none' not found"));
  }
  auto store = OpenOrDie();
  ASSERT_NE(store, nullptr);
  auto starts = store->ListRunStarts("st-a");
  ASSERT_TRUE(starts.ok()) << starts.status().ToString();
  ASSERT_EQ(starts->size(), 2u);
  EXPECT_EQ((*starts)[0].start, 1);
  EXPECT_EQ((*starts)[0].pid, 100);
  EXPECT_EQ((*starts)[0].version, "0.1.0");
  EXPECT_GT((*starts)[0].ended_ms, 0) << "ended by RecordRunEnd";
  EXPECT_GE((*starts)[0].ended_ms, (*starts)[0].started_ms);
  EXPECT_EQ((*starts)[1].start, 2);
  EXPECT_EQ((*starts)[1].pid, 200);
  EXPECT_EQ((*starts)[1].ended_ms, 0) << "never ended";
  auto none = store->ListRunStarts("st-none");
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->empty());
}

// StoreOptions::exclusive: a second exclusive store on the file is refused
// while the first is open, whatever process holds it; a plain one is not;
// the lock goes with the first store.
TEST_F(StoreTest, AnExclusiveStoreRefusesASecondExclusiveOneUntilItCloses) {
  StoreOptions exclusive;
  exclusive.exclusive = true;
  auto first = OpenOrDie(exclusive);
  ASSERT_NE(first, nullptr);
  EXPECT_THAT(Store::Open(path_, exclusive).status(),
              StatusIs(StatusCode::kFailedPrecondition,
                       path_ + " is in use by another process (a running hevsize-server?): stop it first, or work on a "
                               "copy (docs/operations/backup-and-recovery.md)"));
  first.reset();
  auto again = OpenOrDie(exclusive);
  EXPECT_NE(again, nullptr);
}

// The dashboard's read-only store (Store::OpenReadOnly) beside the writer:
// it sees every committed write, never writes, and refuses a missing file
// and another schema version.
TEST_F(StoreTest, ReadOnlyStoreSeesTheWritersCommitsAndRefusesWrites) {
  auto writer = OpenWithModel();
  ASSERT_NE(writer, nullptr);
  StoreOptions ro_options;
  ro_options.read_connections = 2;
  auto ro = Store::OpenReadOnly(path_, ro_options);
  ASSERT_TRUE(ro.ok()) << ro.status().ToString();
  EXPECT_EQ(ValueOrDie((*ro)->CountEvaluations()), 0);
  HEVSIZE_ASSERT_OK(writer->PutEvaluation(MakeEvaluation(7)));  // committed when it returns
  EXPECT_EQ(ValueOrDie((*ro)->CountEvaluations()), 1) << "WAL: a reader sees the last commit";
  auto got = ValueOrDie((*ro)->GetEvaluation(MakeEvaluation(7).key));
  ASSERT_TRUE(got.has_value());
  ExpectSameEvaluation(*got, MakeEvaluation(7));
  EXPECT_THAT((*ro)->PutEvaluation(MakeEvaluation(8)),
              StatusIs(StatusCode::kFailedPrecondition, "Store::PutEvaluation: this store was opened read-only"));
  EXPECT_THAT((*ro)->InsertStudy(MakeStudy("s", 1)), StatusIs(StatusCode::kFailedPrecondition, ::testing::HasSubstr("read-only")));
  EXPECT_EQ(ValueOrDie(writer->CountEvaluations()), 1) << "the refused write wrote nothing";
  ro->reset();  // closing the reader does not checkpoint or touch the writer's file
  EXPECT_EQ(ValueOrDie(writer->CountEvaluations()), 1);

  EXPECT_THAT(Store::OpenReadOnly(dir_ + "/absent.db"),
              StatusIs(StatusCode::kNotFound, dir_ + "/absent.db: no database file to open read-only"));
  ro_options.read_connections = 0;
  EXPECT_THAT(Store::OpenReadOnly(path_, ro_options),
              StatusIs(StatusCode::kInvalidArgument, "StoreOptions::read_connections = 0 is outside [1, 64]"));
}

TEST_F(StoreTest, StudyStateReadsOnlyTheStateAndTheLastSequence) {
  auto store = OpenWithModel();
  ASSERT_NE(store, nullptr);
  EXPECT_FALSE(ValueOrDie(store->GetStudyState("absent")).has_value());
  StoredStudy study = MakeStudy("study-s", 1);
  HEVSIZE_ASSERT_OK(store->InsertStudy(study));
  study.state = StoredStudyState::kSucceeded;
  study.last_sequence = 42;
  study.result = std::string(1 << 20, 'r');  // a large result the state read leaves alone
  HEVSIZE_ASSERT_OK(store->UpdateStudy(study, StoredEvent{}));
  const auto got = ValueOrDie(store->GetStudyState("study-s"));
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->state, StoredStudyState::kSucceeded);
  EXPECT_EQ(got->last_sequence, 42);
}

TEST_F(StoreTest, ReadOnlyStoreRefusesAnotherSchemaVersion) {
  { auto writer = OpenOrDie(); }
  {
    // user_version 2: an older file a read-only store must not migrate.
    auto c = sql::Connection::Open(path_, {sql::OpenMode::kReadWriteCreate, false, 5000});
    ASSERT_TRUE(c.ok()) << c.status().ToString();
    HEVSIZE_ASSERT_OK((*c)->Execute("PRAGMA user_version = 2"));
  }
  EXPECT_THAT(Store::OpenReadOnly(path_),
              StatusIs(StatusCode::kFailedPrecondition,
                       path_ + " has schema version 2, not this server's 6; a read-only store does not migrate "
                               "(open it read-write first)"));
}

TEST_F(StoreTest, StudiesAreCountedByStateAndEveryBatchIsObserved) {
  std::atomic<int> batches{0};
  StoreOptions options;
  options.on_commit = [&batches](double, std::size_t, bool) { ++batches; };
  auto store = OpenOrDie(options);
  ASSERT_NE(store, nullptr);
  EXPECT_TRUE(ValueOrDie(store->CountStudiesByState()).empty());
  const int before = batches.load();
  HEVSIZE_ASSERT_OK(store->InsertStudy(MakeStudy("q1", 1, StoredStudyState::kQueued)));
  HEVSIZE_ASSERT_OK(store->InsertStudy(MakeStudy("q2", 2, StoredStudyState::kQueued)));
  HEVSIZE_ASSERT_OK(store->InsertStudy(MakeStudy("done", 3, StoredStudyState::kSucceeded)));
  EXPECT_EQ(batches.load() - before, 3);  // one caller at a time: one batch each
  const std::map<int, std::int64_t> counts = ValueOrDie(store->CountStudiesByState());
  EXPECT_EQ(counts, (std::map<int, std::int64_t>{{1, 2}, {3, 1}}));  // QUEUED 2, SUCCEEDED 1
}

TEST_F(StoreTest, RejectsBadOptionsAndPaths) {
  StoreOptions options;
  options.read_connections = 0;
  auto s = Store::Open(path_, options);
  EXPECT_THAT(s.status(), StatusIs(StatusCode::kInvalidArgument));
  EXPECT_TRUE(Contains(s.status().message(), "read_connections")) << s.status().ToString();
  options = {};
  options.max_batch = 0;
  EXPECT_THAT(Store::Open(path_, options).status(), StatusIs(StatusCode::kInvalidArgument));
  options = {};
  options.read_connections = 65;
  EXPECT_THAT(Store::Open(path_, options).status(), StatusIs(StatusCode::kInvalidArgument));

  EXPECT_THAT(Store::Open(":memory:").status(), StatusIs(StatusCode::kInvalidArgument));
  EXPECT_THAT(Store::Open("").status(), StatusIs(StatusCode::kInvalidArgument));

  auto missing = Store::Open(dir_ + "/no/such/dir/store.db");
  EXPECT_THAT(missing.status(), StatusIs(StatusCode::kNotFound)) << missing.status().ToString();
  auto directory = Store::Open(dir_);
  EXPECT_THAT(directory.status(), StatusIs(StatusCode::kFailedPrecondition)) << directory.status().ToString();
  EXPECT_FALSE(fs::exists(path_)) << "nothing was created";
}

// ---------------------------------------------------------------------------
// Round trips
// ---------------------------------------------------------------------------

TEST_F(StoreTest, EvaluationRoundTripsEveryFieldBitExactly) {
  auto store = OpenWithModel();
  ASSERT_NE(store, nullptr);
  StoredEvaluation e = MakeEvaluation(7);
  e.design.mot_tor = -0.0;  // a REAL column would return +0.0
  e.design.mot_spd = std::numeric_limits<double>::denorm_min();
  e.design.motorp = std::numeric_limits<double>::max();
  e.design.vdscale = 0.1 + 0.2;
  e.design.sscale = -1e-300;
  e.design.bat_num = 9007199254740993.0;  // 2^53 + 1 rounds to 2^53: integral, stored as a double
  e.design.bat_ah = 1e308;
  e.design.i0 = std::nextafter(4.769, 5.0);
  e.objective = std::numeric_limits<double>::infinity();
  e.fuel_g = -std::numeric_limits<double>::infinity();
  e.compute_s = -0.0;
  e.status = StoredEvaluationStatus::kFailed;
  e.message = kAwkwardText;
  e.detail = std::string(1, '\0') + kAwkwardText + std::string(100000, 'x') + std::string(3, '\0');
  e.created_ms = std::numeric_limits<std::int64_t>::max();
  HEVSIZE_ASSERT_OK(store->PutEvaluation(e));

  auto got = ValueOrDie(store->GetEvaluation(e.key));
  ASSERT_TRUE(got.has_value());
  ExpectSameEvaluation(*got, e);
  EXPECT_TRUE(std::signbit(got->design.mot_tor));
  EXPECT_TRUE(std::signbit(got->compute_s));

  const StoredEvaluation other = MakeEvaluation(8);
  HEVSIZE_ASSERT_OK(store->PutEvaluation(other));
  auto many = ValueOrDie(store->GetEvaluations({other.key, "absent", e.key, other.key, ""}));
  ASSERT_EQ(many.size(), 5u);
  ASSERT_TRUE(many[0].has_value());
  ExpectSameEvaluation(*many[0], other);
  EXPECT_FALSE(many[1].has_value());
  ASSERT_TRUE(many[2].has_value());
  ExpectSameEvaluation(*many[2], e);
  ASSERT_TRUE(many[3].has_value());
  EXPECT_FALSE(many[4].has_value());
  EXPECT_TRUE(ValueOrDie(store->GetEvaluations({})).empty());
  EXPECT_FALSE(ValueOrDie(store->GetEvaluation("absent")).has_value());

  // And after a reopen.
  store.reset();
  store = OpenOrDie();
  got = ValueOrDie(store->GetEvaluation(e.key));
  ASSERT_TRUE(got.has_value());
  ExpectSameEvaluation(*got, e);
}

TEST_F(StoreTest, NaNIsRejectedNamingTheField) {
  auto store = OpenWithModel();
  StoredEvaluation e = MakeEvaluation(1);
  e.objective = std::nan("");
  const Status s = store->PutEvaluation(e);
  EXPECT_THAT(s, StatusIs(StatusCode::kInvalidArgument));
  EXPECT_TRUE(Contains(s.message(), "objective")) << s.ToString();
  e = MakeEvaluation(1);
  e.design.bat_ah = std::nan("");
  EXPECT_TRUE(Contains(store->PutEvaluation(e).message(), "bat_ah"));
  StoredStudy study = MakeStudy("s", 1);
  study.best_objective = std::nan("");
  EXPECT_THAT(store->InsertStudy(study), StatusIs(StatusCode::kInvalidArgument));
  EXPECT_EQ(ValueOrDie(store->CountEvaluations()), 0);
}

TEST_F(StoreTest, EvaluationNeedsItsModel) {
  auto store = OpenOrDie();
  const Status s = store->PutEvaluation(MakeEvaluation(1));
  EXPECT_THAT(s, StatusIs(StatusCode::kNotFound)) << s.ToString();
  EXPECT_TRUE(Contains(s.message(), kFingerprint)) << s.ToString();
  EXPECT_TRUE(Contains(s.message(), "PutModel")) << s.ToString();
  HEVSIZE_EXPECT_OK(store->PutModel(kFingerprint, "truck"));
  HEVSIZE_EXPECT_OK(store->PutModel(kFingerprint, "truck again"));  // idempotent
  HEVSIZE_EXPECT_OK(store->PutEvaluation(MakeEvaluation(1)));
  EXPECT_THAT(store->PutModel("", "x"), StatusIs(StatusCode::kInvalidArgument));
}

TEST_F(StoreTest, StoredEvaluationIsNeverOverwritten) {
  auto store = OpenWithModel();
  const StoredEvaluation first = MakeEvaluation(1);
  HEVSIZE_ASSERT_OK(store->PutEvaluation(first));
  StoredEvaluation second = first;
  second.objective = 99.0;
  second.detail = "{}";
  HEVSIZE_ASSERT_OK(store->PutEvaluation(second));  // OK: the stored row wins
  auto got = ValueOrDie(store->GetEvaluation(first.key));
  ASSERT_TRUE(got.has_value());
  ExpectSameEvaluation(*got, first);
  EXPECT_EQ(ValueOrDie(store->CountEvaluations()), 1);
}

TEST_F(StoreTest, StudyRoundTripsEveryFieldAndUpdateKeepsIdentity) {
  auto store = OpenWithModel();
  StoredStudy study;
  study.id = "st-" + kAwkwardText;
  study.request_id = "req-" + kAwkwardText;
  study.spec = "{\"doe\":{\"points\":40},\"note\":\"" + kAwkwardText + "\"}";
  study.state = StoredStudyState::kRunning;
  study.phase = StoredStudyPhase::kOptimizer;
  study.iteration = 17;
  study.planned = 80;
  study.done = 41;
  study.cache_hits = 5;
  study.computed = 36;
  study.infeasible = 3;
  study.failed = 1;
  study.has_best = true;
  study.best_key = Sha256Hex("best");
  study.best_objective = -0.0;
  study.elapsed_s = 1234.5678901234567;
  study.last_sequence = 9000000000;
  study.termination = StoredTermination::kUnspecified;
  study.message = kAwkwardText;
  study.result = "";
  study.created_ms = 1700000000001;
  study.finished_ms = -5;
  StoredStudy with_legacy = study;  // writes ignore the read-only legacy fields
  with_legacy.legacy_spec_json = "{\"ignored\":1}";
  with_legacy.legacy_result_json = "{\"ignored\":2}";
  HEVSIZE_ASSERT_OK(store->InsertStudy(with_legacy));

  auto got = ValueOrDie(store->GetStudy(study.id));
  ASSERT_TRUE(got.has_value());
  ExpectSameStudy(*got, study);
  EXPECT_TRUE(std::signbit(got->best_objective));
  auto by_request = ValueOrDie(store->FindStudyByRequestId("", study.request_id));
  ASSERT_TRUE(by_request.has_value());
  ExpectSameStudy(*by_request, study);
  EXPECT_FALSE(ValueOrDie(store->FindStudyByRequestId("", "other")).has_value());
  EXPECT_FALSE(ValueOrDie(store->GetStudy("other")).has_value());

  // UpdateStudy writes every progress column but never id, request_id, spec
  // or created_ms.
  StoredStudy progress = study;
  progress.request_id = "ignored";
  progress.spec = "ignored";
  progress.created_ms = 1;
  progress.state = StoredStudyState::kSucceeded;
  progress.phase = StoredStudyPhase::kFinalCheck;
  progress.iteration = 20;
  progress.done = 80;
  progress.cache_hits = 6;
  progress.computed = 74;
  progress.infeasible = 4;
  progress.failed = 2;
  progress.has_best = false;
  progress.best_key = "";
  progress.best_objective = 31.25;
  progress.elapsed_s = 2000;
  progress.last_sequence = 9000000001;
  progress.termination = StoredTermination::kConverged;
  progress.message = "done";
  progress.result = std::string("\x09\x00\x00\x00\x00\x00@?@\x00", 10);  // serialized bytes with NULs
  progress.finished_ms = 1700000009999;
  progress.legacy_result_json = "ignored";
  HEVSIZE_ASSERT_OK(store->UpdateStudy(progress, StoredEvent{0, "not stored"}));
  got = ValueOrDie(store->GetStudy(study.id));
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->result.size(), 10u);
  StoredStudy expected = progress;
  expected.legacy_result_json = "";
  expected.request_id = study.request_id;
  expected.spec = study.spec;
  expected.created_ms = study.created_ms;
  ExpectSameStudy(*got, expected);
  EXPECT_TRUE(ValueOrDie(store->ListEvents(study.id, 0, 100)).empty()) << "sequence 0: no event";

  HEVSIZE_ASSERT_OK(store->UpdateStudy(progress, StoredEvent{9000000001, "finished"}));
  auto events = ValueOrDie(store->ListEvents(study.id, 0, 100));
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].sequence, 9000000001);
  EXPECT_EQ(events[0].payload, "finished");

  StoredStudy unknown = MakeStudy("nope", 1);
  EXPECT_THAT(store->UpdateStudy(unknown, StoredEvent{}), StatusIs(StatusCode::kNotFound));
  EXPECT_THAT(store->UpdateStudy(MakeStudy("", 1), StoredEvent{}), StatusIs(StatusCode::kInvalidArgument));
}

TEST_F(StoreTest, EventPayloadsAreBinarySafe) {
  auto store = OpenWithModel();
  HEVSIZE_ASSERT_OK(store->InsertStudy(MakeStudy("s", 1)));
  std::string payload("\0\x01\xff\x80proto\0tail", 13);
  StoredStudy progress = MakeStudy("s", 1);
  progress.last_sequence = 1;
  HEVSIZE_ASSERT_OK(store->UpdateStudy(progress, StoredEvent{1, payload}));
  HEVSIZE_ASSERT_OK(store->UpdateStudy(progress, StoredEvent{2, ""}));
  auto events = ValueOrDie(store->ListEvents("s", 0, 10));
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].payload, payload);
  EXPECT_EQ(events[0].payload.size(), 13u);
  EXPECT_EQ(events[1].payload, "");
}

TEST_F(StoreTest, RequestIdIsUniquePerOwnerAndStudyIdIsUnique) {
  auto store = OpenWithModel();
  StoredStudy a = MakeStudy("a", 1);
  a.request_id = "r1";
  HEVSIZE_ASSERT_OK(store->InsertStudy(a));
  StoredStudy b = MakeStudy("b", 2);
  b.request_id = "r1";
  Status s = store->InsertStudy(b);
  EXPECT_THAT(s, StatusIs(StatusCode::kAlreadyExists)) << s.ToString();
  EXPECT_TRUE(Contains(s.message(), "r1") && Contains(s.message(), "'a'")) << s.ToString();
  EXPECT_FALSE(ValueOrDie(store->GetStudy("b")).has_value());

  StoredStudy a2 = MakeStudy("a", 3);
  s = store->InsertStudy(a2);
  EXPECT_THAT(s, StatusIs(StatusCode::kAlreadyExists)) << s.ToString();

  // Studies without a request id do not collide.
  HEVSIZE_EXPECT_OK(store->InsertStudy(MakeStudy("c", 4)));
  HEVSIZE_EXPECT_OK(store->InsertStudy(MakeStudy("d", 5)));
  EXPECT_FALSE(ValueOrDie(store->FindStudyByRequestId("", "")).has_value());
  auto found = ValueOrDie(store->FindStudyByRequestId("", "r1"));
  ASSERT_TRUE(found.has_value());
  EXPECT_EQ(found->id, "a");
  EXPECT_EQ(ValueOrDie(store->GetStudy("c"))->request_id, "");
}

// The key is (owner, request_id): alice's r1, bob's r1 and the tokenless
// owner ''s r1 are three studies; each owner finds only its own, and a
// second r1 of alice is ALREADY_EXISTS naming alice's study only.
TEST_F(StoreTest, RequestIdsOfDifferentOwnersAreIndependent) {
  auto store = OpenWithModel();
  StoredStudy none = MakeStudy("st-none", 1);
  none.request_id = "r1";
  StoredStudy alice = MakeStudy("st-alice", 2);
  alice.request_id = "r1";
  alice.owner = "alice";
  StoredStudy bob = MakeStudy("st-bob", 3);
  bob.request_id = "r1";
  bob.owner = "bob";
  HEVSIZE_ASSERT_OK(store->InsertStudy(none));
  HEVSIZE_ASSERT_OK(store->InsertStudy(alice));
  HEVSIZE_ASSERT_OK(store->InsertStudy(bob));
  EXPECT_EQ(ValueOrDie(store->FindStudyByRequestId("", "r1"))->id, "st-none");
  EXPECT_EQ(ValueOrDie(store->FindStudyByRequestId("alice", "r1"))->id, "st-alice");
  EXPECT_EQ(ValueOrDie(store->FindStudyByRequestId("bob", "r1"))->id, "st-bob");
  EXPECT_FALSE(ValueOrDie(store->FindStudyByRequestId("carol", "r1")).has_value());
  EXPECT_FALSE(ValueOrDie(store->FindStudyByRequestId("alice", "r2")).has_value());

  StoredStudy again = MakeStudy("st-alice-2", 4);
  again.request_id = "r1";
  again.owner = "alice";
  const Status s = store->InsertStudy(again);
  EXPECT_THAT(s, StatusIs(StatusCode::kAlreadyExists, "request_id 'r1' is taken by study 'st-alice'"));
  EXPECT_FALSE(ValueOrDie(store->GetStudy("st-alice-2")).has_value());
  EXPECT_EQ(ValueOrDie(store->ListStudies({.page_size = 10})).first.size(), 3u);
}

// Writes that land in one batch are isolated: the failing ones (duplicate
// request ids) roll back alone and report ALREADY_EXISTS; the rest commit.
TEST_F(StoreTest, OneFailingWriteInABatchRollsBackOnlyItself) {
  auto store = OpenWithModel();
  constexpr int kThreads = 24;
  std::atomic<int> ready{0};
  std::vector<Status> results(kThreads);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      StoredStudy s = MakeStudy("s" + std::to_string(t), 100 + t);
      s.request_id = t % 2 == 0 ? "shared" : "own-" + std::to_string(t);
      ready.fetch_add(1);
      while (ready.load() < kThreads) std::this_thread::yield();
      results[t] = store->InsertStudy(s);
    });
  }
  for (auto& th : threads) th.join();
  int shared_ok = 0;
  for (int t = 0; t < kThreads; ++t) {
    if (t % 2 == 1) {
      EXPECT_TRUE(results[t].ok()) << t << ": " << results[t].ToString();
    } else if (results[t].ok()) {
      ++shared_ok;
    } else {
      EXPECT_THAT(results[t], StatusIs(StatusCode::kAlreadyExists)) << results[t].ToString();
    }
  }
  EXPECT_EQ(shared_ok, 1);
  auto page = ValueOrDie(store->ListStudies({.page_size = 100}));
  EXPECT_EQ(page.first.size(), static_cast<std::size_t>(kThreads / 2 + 1));
}

// A full disk (made deterministic with max_page_count = 1: the file may not
// grow past its size after migration) is RESOURCE_EXHAUSTED naming the
// database's path and SQLITE_FULL, for the write that failed and, through
// DiskFullSentence, in the words the service passes on; a write that fits
// in the file's free pages still succeeds, and StoreOptions refuses a
// negative limit.
TEST_F(StoreTest, AFullDiskIsResourceExhaustedNamingTheDatabasesDisk) {
  StoreOptions negative;
  negative.max_page_count = -1;
  EXPECT_THAT(Store::Open(path_, negative).status(),
              StatusIs(StatusCode::kInvalidArgument, ::testing::HasSubstr("max_page_count = -1 is negative")));
  StoreOptions capped;
  capped.max_page_count = 1;
  auto store = OpenOrDie(capped);
  ASSERT_NE(store, nullptr);
  // 64 KiB of text needs 16+ new 4096-byte pages: none may be added.
  const std::string csv = "t,v\n" + std::string(64 * 1024, '1');
  const Status full = store->PutCycle(StoredCycle{"big", "uploaded", csv, Sha256Hex("big"), 5});
  EXPECT_THAT(full, StatusIs(StatusCode::kResourceExhausted,
                             ::testing::StartsWith("Store::PutCycle: the disk holding " + path_ +
                                                   " is full (SQLITE_FULL); ")));
  EXPECT_THAT(full.message(), ::testing::HasSubstr("[sqlite code 13]"));
  EXPECT_EQ(DiskFullSentence(full), "the disk holding " + path_ + " is full (SQLITE_FULL)");
  // Other errors have no such sentence.
  EXPECT_EQ(DiskFullSentence(Status(StatusCode::kUnavailable, full.message())), "");
  EXPECT_EQ(DiskFullSentence(Status(StatusCode::kResourceExhausted, "queue full")), "");
  // Nothing was stored, and the store still answers.
  auto cycle = store->GetCycle("big");
  ASSERT_TRUE(cycle.ok()) << cycle.status().ToString();
  EXPECT_FALSE(cycle->has_value());
}

TEST_F(StoreTest, PutCycleIsIdempotentForSameContentsAndRefusesOthers) {
  auto store = OpenWithModel();
  const StoredCycle cycle{"hill", "uploaded", "t,v\n0,0\n1," + kAwkwardText + "\n", Sha256Hex("hill-1"), 1234};
  HEVSIZE_ASSERT_OK(store->PutCycle(cycle));
  HEVSIZE_ASSERT_OK(store->PutCycle(cycle));
  StoredCycle changed = cycle;
  changed.csv = "t,v\n0,1\n";
  changed.content_hash = Sha256Hex("hill-2");
  const Status s = store->PutCycle(changed);
  EXPECT_THAT(s, StatusIs(StatusCode::kAlreadyExists));
  EXPECT_EQ(s.message(), "cycle 'hill' exists with different contents");
  auto got = ValueOrDie(store->GetCycle("hill"));
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->name, cycle.name);
  EXPECT_EQ(got->source, cycle.source);
  EXPECT_EQ(got->csv, cycle.csv);
  EXPECT_EQ(got->content_hash, cycle.content_hash);
  EXPECT_EQ(got->created_ms, 1234);

  const auto before = std::chrono::duration_cast<std::chrono::milliseconds>(
                          std::chrono::system_clock::now().time_since_epoch())
                          .count();
  HEVSIZE_ASSERT_OK(store->PutCycle(StoredCycle{"alpine", "uploaded", "x", "h", 0}));
  auto alpine = ValueOrDie(store->GetCycle("alpine"));
  ASSERT_TRUE(alpine.has_value());
  EXPECT_GE(alpine->created_ms, before) << "created_ms 0 is stored as now";
  auto all = ValueOrDie(store->ListCycles());
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].name, "alpine");
  EXPECT_EQ(all[1].name, "hill");
  EXPECT_FALSE(ValueOrDie(store->GetCycle("none")).has_value());
}

// ---------------------------------------------------------------------------
// RecordStudyEvaluation
// ---------------------------------------------------------------------------

StoredStudy Progress(const std::string& id, int done, std::int64_t sequence) {
  StoredStudy p = MakeStudy(id, 1, StoredStudyState::kRunning);
  p.done = done;
  p.computed = done;
  p.last_sequence = sequence;
  p.spec = "not a progress column";
  p.result = std::string("result\0", 7) + std::to_string(done);
  return p;
}

TEST_F(StoreTest, RecordStudyEvaluationIsAtomicAndIdempotent) {
  auto store = OpenWithModel();
  HEVSIZE_ASSERT_OK(store->InsertStudy(MakeStudy("s", 10)));
  const StoredEvaluation e = MakeEvaluation(1);
  HEVSIZE_ASSERT_OK(store->RecordStudyEvaluation(e, 0, false, Progress("s", 1, 1), StoredEvent{1, "ev1"}));

  // Replaying ordinal 0 (a restarted study): one link, one event, and the
  // evaluation row is not overwritten.
  StoredEvaluation replay = e;
  replay.objective = 1.0;
  HEVSIZE_ASSERT_OK(store->RecordStudyEvaluation(replay, 0, true, Progress("s", 1, 1), StoredEvent{1, "other"}));
  auto page = ValueOrDie(store->ListEvaluations({.study_id = "s", .page_size = 100}));
  ASSERT_EQ(page.first.size(), 1u);
  ExpectSameEvaluation(page.first[0], e);
  EXPECT_EQ(page.second, "");
  auto events = ValueOrDie(store->ListEvents("s", 0, 100));
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].payload, "ev1");
  EXPECT_EQ(ValueOrDie(store->CountEvaluations()), 1);
  auto study = ValueOrDie(store->GetStudy("s"));
  ASSERT_TRUE(study.has_value());
  EXPECT_EQ(study->done, 1);
  EXPECT_EQ(study->state, StoredStudyState::kRunning);
  EXPECT_EQ(study->spec, MakeStudy("s", 10).spec) << "spec is not a progress column";
  EXPECT_EQ(study->result, Progress("s", 1, 1).result) << "result is a progress column";
  EXPECT_EQ(study->created_ms, 10);

  // A second ordinal with the same design links the shared row again.
  HEVSIZE_ASSERT_OK(store->RecordStudyEvaluation(e, 1, true, Progress("s", 2, 2), StoredEvent{2, "ev2"}));
  page = ValueOrDie(store->ListEvaluations({.study_id = "s", .page_size = 100}));
  EXPECT_EQ(page.first.size(), 2u);
  EXPECT_EQ(ValueOrDie(store->CountEvaluations()), 1);
  EXPECT_EQ(ValueOrDie(store->GetStudy("s"))->done, 2);
  EXPECT_EQ(ValueOrDie(store->GetStudy("s"))->result, Progress("s", 2, 2).result);
}

TEST_F(StoreTest, RecordStudyEvaluationWritesNothingWhenAnyPartFails) {
  auto store = OpenWithModel();
  HEVSIZE_ASSERT_OK(store->InsertStudy(MakeStudy("s", 10)));

  // Unknown study: NOT_FOUND, and the evaluation is not stored either.
  Status s = store->RecordStudyEvaluation(MakeEvaluation(1), 0, false, Progress("missing", 1, 1), StoredEvent{});
  EXPECT_THAT(s, StatusIs(StatusCode::kNotFound)) << s.ToString();
  EXPECT_TRUE(Contains(s.message(), "missing")) << s.ToString();
  EXPECT_EQ(ValueOrDie(store->CountEvaluations()), 0);

  // Unknown model: the progress update made before the failure is rolled back.
  StoredEvaluation orphan = MakeEvaluation(2);
  orphan.fingerprint = "unknown-model";
  s = store->RecordStudyEvaluation(orphan, 0, false, Progress("s", 1, 1), StoredEvent{1, "x"});
  EXPECT_THAT(s, StatusIs(StatusCode::kNotFound)) << s.ToString();
  auto study = ValueOrDie(store->GetStudy("s"));
  EXPECT_EQ(study->done, 0);
  EXPECT_EQ(study->state, StoredStudyState::kQueued);
  EXPECT_EQ(study->last_sequence, 0);
  EXPECT_TRUE(ValueOrDie(store->ListEvents("s", 0, 10)).empty());
  EXPECT_TRUE(ValueOrDie(store->ListEvaluations({.study_id = "s", .page_size = 10})).first.empty());
  EXPECT_EQ(ValueOrDie(store->CountEvaluations()), 0);

  // Bad arguments never reach the database.
  EXPECT_EQ(store->RecordStudyEvaluation(MakeEvaluation(3), 0, false, Progress("s", 1, 0), StoredEvent{}).code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(store->RecordStudyEvaluation(MakeEvaluation(3), 0, false, Progress("s", 1, 2), StoredEvent{5, ""}).code(),
            StatusCode::kInvalidArgument);
}

// ---------------------------------------------------------------------------
// Paging
// ---------------------------------------------------------------------------

// Runs fn(i) for i in [0, n) on `threads` threads (so the writes batch).
void ParallelFor(int n, int threads, const std::function<void(int)>& fn) {
  std::vector<std::thread> pool;
  std::atomic<int> next{0};
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&] {
      for (int i = next.fetch_add(1); i < n; i = next.fetch_add(1)) fn(i);
    });
  }
  for (auto& th : pool) th.join();
}

class StorePagingTest : public StoreTest {
 protected:
  static constexpr int kCount = 2500;

  void SetUp() override {
    StoreTest::SetUp();
    store_ = OpenWithModel();
    ASSERT_NE(store_, nullptr);
    HEVSIZE_ASSERT_OK(store_->InsertStudy(MakeStudy("big", 1)));
    HEVSIZE_ASSERT_OK(store_->InsertStudy(MakeStudy("empty", 2)));
    for (int i = 0; i < kCount; ++i) all_.push_back(MakeEvaluation(i));
    std::atomic<int> failures{0};
    ParallelFor(kCount, 16, [&](int i) {
      const Status s =
          store_->RecordStudyEvaluation(all_[i], i, false, Progress("big", i + 1, i + 1), StoredEvent{i + 1, "e"});
      if (!s.ok()) {
        failures.fetch_add(1);
        ADD_FAILURE() << s.ToString();
      }
    });
    ASSERT_EQ(failures.load(), 0);
  }

  // Pages through a listing, checking page sizes and tokens.
  std::vector<StoredEvaluation> Collect(const std::string& study, bool feasible, bool by_fuel, int page_size,
                                        std::vector<std::size_t>* sizes = nullptr) {
    std::vector<StoredEvaluation> out;
    std::string token;
    for (int page = 0; page < 10000; ++page) {
      auto got = store_->ListEvaluations({.study_id = study,
                                          .feasible_only = feasible,
                                          .order_by_fuel = by_fuel,
                                          .page_size = page_size,
                                          .page_token = token});
      EXPECT_TRUE(got.ok()) << got.status().ToString();
      if (!got.ok()) break;
      if (sizes != nullptr) sizes->push_back(got->first.size());
      out.insert(out.end(), got->first.begin(), got->first.end());
      token = got->second;
      if (token.empty()) break;
    }
    return out;
  }

  static std::vector<std::string> Keys(const std::vector<StoredEvaluation>& v) {
    std::vector<std::string> keys;
    for (const auto& e : v) keys.push_back(e.key);
    return keys;
  }

  std::unique_ptr<Store> store_;
  std::vector<StoredEvaluation> all_;
};

TEST_F(StorePagingTest, AllEvaluationsByCreationInPagesOf1000) {
  std::vector<std::size_t> sizes;
  const auto got = Collect("", false, false, 1000, &sizes);
  EXPECT_EQ(sizes, (std::vector<std::size_t>{1000, 1000, 500}));
  std::vector<StoredEvaluation> expected = all_;
  std::sort(expected.begin(), expected.end(), [](const auto& a, const auto& b) {
    return std::tie(a.created_ms, a.key) < std::tie(b.created_ms, b.key);
  });
  EXPECT_EQ(Keys(got), Keys(expected)) << "no duplicates, no gaps, (created_ms, key) order";
  const std::vector<std::string> got_keys = Keys(got);
  const std::set<std::string> unique(got_keys.begin(), got_keys.end());
  EXPECT_EQ(unique.size(), static_cast<std::size_t>(kCount));
  for (std::size_t i = 0; i < got.size(); i += 397) ExpectSameEvaluation(got[i], expected[i]);
  EXPECT_EQ(ValueOrDie(store_->CountEvaluations()), kCount);
  EXPECT_TRUE(ValueOrDie(store_->IntegrityCheck()));
}

// The fuel ranking: OPTIMAL rows by objective, every other row (objective 0
// in MakeEvaluation: no fuel figure) after them by key.
double Rank(const StoredEvaluation& e) {
  return e.status == StoredEvaluationStatus::kOptimal ? e.objective : std::numeric_limits<double>::infinity();
}

TEST_F(StorePagingTest, AllEvaluationsByObjectiveAndFeasibleOnly) {
  std::vector<StoredEvaluation> expected = all_;
  std::sort(expected.begin(), expected.end(), [](const auto& a, const auto& b) {
    return std::make_pair(Rank(a), a.key) < std::make_pair(Rank(b), b.key);
  });
  const auto ranked = Collect("", false, true, 333);
  EXPECT_EQ(Keys(ranked), Keys(expected));
  // Hand-checked: 834 of the 2500 rows (i % 3 == 0) are DP_INFEASIBLE with
  // objective 0; they come last, the best OPTIMAL row (objective 30.0) first.
  ASSERT_EQ(ranked.size(), static_cast<std::size_t>(kCount));
  EXPECT_EQ(ranked.front().status, StoredEvaluationStatus::kOptimal);
  EXPECT_EQ(ranked.front().objective, 30.0);
  EXPECT_EQ(ranked[kCount - 834 - 1].status, StoredEvaluationStatus::kOptimal);
  for (std::size_t i = kCount - 834; i < ranked.size(); ++i) {
    ASSERT_EQ(ranked[i].status, StoredEvaluationStatus::kDpInfeasible) << i;
  }

  std::vector<StoredEvaluation> feasible;
  for (const auto& e : expected) {
    if (e.status == StoredEvaluationStatus::kOptimal) feasible.push_back(e);
  }
  ASSERT_EQ(feasible.size(), static_cast<std::size_t>(kCount - (kCount + 2) / 3));
  const auto got = Collect("", true, true, 250);
  EXPECT_EQ(Keys(got), Keys(feasible));
  for (const auto& e : got) EXPECT_EQ(e.status, StoredEvaluationStatus::kOptimal);
  std::vector<StoredEvaluation> feasible_by_creation = Collect("", true, false, 1000);
  EXPECT_EQ(feasible_by_creation.size(), feasible.size());
}

TEST_F(StorePagingTest, StudyEvaluationsByOrdinalAndByObjective) {
  std::vector<std::size_t> sizes;
  const auto by_ordinal = Collect("big", false, false, 1000, &sizes);
  EXPECT_EQ(sizes, (std::vector<std::size_t>{1000, 1000, 500}));
  EXPECT_EQ(Keys(by_ordinal), Keys(all_)) << "ordinal order is insertion index order here";

  std::vector<StoredEvaluation> expected = all_;
  std::stable_sort(expected.begin(), expected.end(), [](const auto& a, const auto& b) {
    return std::make_pair(Rank(a), a.key) < std::make_pair(Rank(b), b.key);
  });
  EXPECT_EQ(Keys(Collect("big", false, true, 77)), Keys(expected)) << "OPTIMAL by objective, then the rest";

  std::vector<StoredEvaluation> feasible;
  for (const auto& e : all_) {
    if (e.status == StoredEvaluationStatus::kOptimal) feasible.push_back(e);
  }
  EXPECT_EQ(Keys(Collect("big", true, false, 1000)), Keys(feasible));

  EXPECT_TRUE(Collect("empty", false, false, 10).empty());
  auto missing = store_->ListEvaluations({.study_id = "missing", .page_size = 10});
  EXPECT_THAT(missing.status(), StatusIs(StatusCode::kNotFound));

  // The study's progress was updated in the same transactions.
  auto big = ValueOrDie(store_->GetStudy("big"));
  ASSERT_TRUE(big.has_value());
  EXPECT_GE(big->done, 1);
  auto events = ValueOrDie(store_->ListEvents("big", 0, 10000));
  ASSERT_EQ(events.size(), static_cast<std::size_t>(kCount));
  for (int i = 0; i < kCount; ++i) EXPECT_EQ(events[i].sequence, i + 1);
}

TEST_F(StorePagingTest, PageSizeBoundsAndDefaults) {
  auto page = ValueOrDie(store_->ListEvaluations({.page_size = 0}));
  EXPECT_EQ(page.first.size(), 100u) << "0 means the default page of 100";
  EXPECT_FALSE(page.second.empty());
  for (int bad : {-1, 1001, 1 << 30}) {
    auto s = store_->ListEvaluations({.page_size = bad});
    EXPECT_THAT(s.status(), StatusIs(StatusCode::kInvalidArgument));
    EXPECT_TRUE(Contains(s.status().message(), "page_size")) << s.status().ToString();
    EXPECT_THAT(store_->ListStudies({.page_size = bad}).status(), StatusIs(StatusCode::kInvalidArgument));
  }
  EXPECT_EQ(ValueOrDie(store_->ListEvaluations({.page_size = 1})).first.size(), 1u);
  EXPECT_EQ(ValueOrDie(store_->ListEvaluations({.page_size = 1000})).first.size(), 1000u);
}

TEST_F(StorePagingTest, MalformedTokensAreInvalidArgument) {
  const std::string evaluations_token = ValueOrDie(store_->ListEvaluations({.page_size = 10})).second;
  const std::string objective_token =
      ValueOrDie(store_->ListEvaluations({.order_by_fuel = true, .page_size = 10})).second;
  ASSERT_FALSE(evaluations_token.empty());
  const std::vector<std::string> bad = {
      "zz",
      "abc",                              // odd length
      "00",                               // too short
      "ABCDEF0123456789",                 // upper case is not ours
      std::string(64, '0'),               // hex of NULs
      "583a313a323a61",                   // "X:1:2:a", unknown kind
      "433a78793a303a6b",                 // "C:xy:0:k", not a number
      evaluations_token + "0",            // odd length
      evaluations_token.substr(2),        // shifted
  };
  for (const std::string& token : bad) {
    auto s = store_->ListEvaluations({.page_size = 10, .page_token = token});
    EXPECT_THAT(s.status(), StatusIs(StatusCode::kInvalidArgument)) << "token " << token;
    EXPECT_EQ(s.status().message(), "page_token is malformed");
  }
  // A token of one listing is refused by another.
  EXPECT_EQ(store_->ListEvaluations({.order_by_fuel = true, .page_size = 10, .page_token = evaluations_token})
                .status()
                .code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(
      store_->ListEvaluations({.study_id = "big", .page_size = 10, .page_token = objective_token}).status().code(),
      StatusCode::kInvalidArgument);
  EXPECT_THAT(store_->ListStudies({.page_size = 10, .page_token = evaluations_token}).status(),
              StatusIs(StatusCode::kInvalidArgument));
  EXPECT_EQ(store_->ListStudies({.page_size = 10, .page_token = "nothex"}).status().message(),
            "page_token is malformed");
}

TEST_F(StoreTest, StudiesNewestFirstByStateWithKeysetTokens) {
  auto store = OpenWithModel();
  std::vector<StoredStudy> studies;
  for (int i = 0; i < 37; ++i) {
    char id[16];
    std::snprintf(id, sizeof id, "study-%02d", i);
    // created_ms ties in threes; states QUEUED (1) to CANCELLED (5) in turn
    studies.push_back(MakeStudy(id, 1000 + i / 3, static_cast<StoredStudyState>(1 + i % 5)));
    HEVSIZE_ASSERT_OK(store->InsertStudy(studies.back()));
  }
  auto collect = [&](StoredStudyState state, int page_size) {
    std::vector<std::string> ids;
    std::string token;
    do {
      auto page = store->ListStudies({.state = state, .page_size = page_size, .page_token = token});
      EXPECT_TRUE(page.ok()) << page.status().ToString();
      if (!page.ok()) break;
      EXPECT_LE(page->first.size(), static_cast<std::size_t>(page_size));
      for (const auto& s : page->first) ids.push_back(s.id);
      token = page->second;
    } while (!token.empty());
    return ids;
  };
  auto expected = [&](StoredStudyState state) {
    std::vector<StoredStudy> v;
    for (const auto& s : studies) {
      if (state == StoredStudyState::kUnspecified || s.state == state) v.push_back(s);
    }
    std::sort(v.begin(), v.end(), [](const auto& a, const auto& b) {
      return std::tie(a.created_ms, a.id) > std::tie(b.created_ms, b.id);
    });
    std::vector<std::string> ids;
    for (const auto& s : v) ids.push_back(s.id);
    return ids;
  };
  EXPECT_EQ(collect(StoredStudyState::kUnspecified, 5), expected(StoredStudyState::kUnspecified));
  EXPECT_EQ(collect(StoredStudyState::kUnspecified, 1000), expected(StoredStudyState::kUnspecified));
  EXPECT_EQ(collect(StoredStudyState::kRunning, 2), expected(StoredStudyState::kRunning));
  EXPECT_EQ(collect(StoredStudyState::kCancelled, 3), expected(StoredStudyState::kCancelled));
  EXPECT_TRUE(collect(static_cast<StoredStudyState>(9), 3).empty()) << "a number no enumerator has";
  auto first = ValueOrDie(store->ListStudies({.page_size = 0}));
  EXPECT_EQ(first.first.size(), 37u) << "default page of 50";
  EXPECT_EQ(first.second, "");
  ExpectSameStudy(first.first[0], studies[36]);

  auto unfinished = ValueOrDie(store->ListUnfinishedStudies());
  std::vector<std::string> ids;
  for (const auto& s : unfinished) {
    EXPECT_TRUE(s.state == StoredStudyState::kQueued || s.state == StoredStudyState::kRunning);
    ids.push_back(s.id);
  }
  std::vector<std::string> want;
  for (const auto& s : studies) {
    if (s.state == StoredStudyState::kQueued || s.state == StoredStudyState::kRunning) {
      want.push_back(s.id);  // inserted oldest first
    }
  }
  EXPECT_EQ(ids, want);
}

TEST_F(StoreTest, ListEventsAfterSequenceWithLimit) {
  auto store = OpenWithModel();
  HEVSIZE_ASSERT_OK(store->InsertStudy(MakeStudy("s", 1)));
  HEVSIZE_ASSERT_OK(store->InsertStudy(MakeStudy("t", 1)));
  for (int i = 1; i <= 30; ++i) {
    HEVSIZE_ASSERT_OK(store->UpdateStudy(Progress("s", i, i), StoredEvent{i, "e" + std::to_string(i)}));
  }
  HEVSIZE_ASSERT_OK(store->UpdateStudy(Progress("t", 1, 1), StoredEvent{1, "t1"}));
  auto events = ValueOrDie(store->ListEvents("s", 10, 5));
  ASSERT_EQ(events.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(events[i].sequence, 11 + i);
    EXPECT_EQ(events[i].payload, "e" + std::to_string(11 + i));
  }
  EXPECT_EQ(ValueOrDie(store->ListEvents("s", 28, 100)).size(), 2u);
  EXPECT_TRUE(ValueOrDie(store->ListEvents("s", 30, 100)).empty());
  EXPECT_TRUE(ValueOrDie(store->ListEvents("unknown", 0, 100)).empty());
  EXPECT_THAT(store->ListEvents("s", 0, 0).status(), StatusIs(StatusCode::kInvalidArgument));
  EXPECT_THAT(store->ListEvents("s", 0, 10001).status(), StatusIs(StatusCode::kInvalidArgument));
}

// ---------------------------------------------------------------------------
// Concurrency
// ---------------------------------------------------------------------------

// 16 threads, each doing 200 mixed writes (RecordStudyEvaluation on its own
// study; PutEvaluation with keys shared by every thread) interleaved with
// reads. Every call succeeds (no "database is locked"), the counts are exact
// and every study's events are contiguous.
TEST_F(StoreTest, SixteenThreadsOfMixedWritesAndReads) {
  StoreOptions options;
  options.read_connections = 4;
  auto store = OpenWithModel(options);
  ASSERT_NE(store, nullptr);
  constexpr int kThreads = 16;
  constexpr int kOps = 200;
  constexpr int kSharedKeys = 50;
  for (int t = 0; t < kThreads; ++t) {
    HEVSIZE_ASSERT_OK(
        store->InsertStudy(MakeStudy("study-" + std::to_string(t), 100 + t, StoredStudyState::kRunning)));
  }
  std::atomic<int> failures{0};
  std::vector<int> records(kThreads, 0);
  std::vector<std::vector<double>> read_us(kThreads);
  std::atomic<int> write_calls{0};
  auto fail = [&](const std::string& what, const Status& s) {
    failures.fetch_add(1);
    ADD_FAILURE() << what << ": " << s.ToString();
    EXPECT_FALSE(Contains(s.message(), "locked")) << s.ToString();
  };
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      std::mt19937 rng(1234 + t);
      const std::string study = "study-" + std::to_string(t);
      int done = 0;
      for (int op = 0; op < kOps; ++op) {
        Status s;
        if (op % 4 == 3) {
          s = store->PutEvaluation(MakeEvaluation(static_cast<int>(rng() % kSharedKeys), "shared"));
        } else {
          // Every fifth record reuses a shared design, the others are the thread's own.
          const StoredEvaluation e = (op % 5 == 0) ? MakeEvaluation(static_cast<int>(rng() % kSharedKeys), "shared")
                                                   : MakeEvaluation(op, "own-" + std::to_string(t));
          ++done;
          s = store->RecordStudyEvaluation(e, done - 1, op % 5 == 0, Progress(study, done, done),
                                           StoredEvent{done, "event " + std::to_string(done)});
        }
        write_calls.fetch_add(1);
        if (!s.ok()) fail("write", s);
        const auto r0 = std::chrono::steady_clock::now();
        switch (op % 4) {
          case 0: {
            auto got = store->GetStudy(study);
            if (!got.ok()) fail("GetStudy", got.status());
            else if (!got->has_value() || (*got)->done != done) fail("GetStudy", InternalError("stale progress"));
            break;
          }
          case 1: {
            auto got = store->ListEvents(study, done > 5 ? done - 5 : 0, 100);
            if (!got.ok()) fail("ListEvents", got.status());
            break;
          }
          case 2: {
            auto got = store->GetEvaluations({Sha256Hex("shared1"), Sha256Hex("shared2"), "absent"});
            if (!got.ok()) fail("GetEvaluations", got.status());
            break;
          }
          default: {
            auto got = store->ListEvaluations({.study_id = study, .order_by_fuel = true, .page_size = 20});
            if (!got.ok()) fail("ListEvaluations", got.status());
            break;
          }
        }
        read_us[t].push_back(
            std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - r0).count());
      }
      records[t] = done;
    });
  }
  for (auto& th : threads) th.join();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(failures.load(), 0);

  std::set<std::string> keys;
  for (int t = 0; t < kThreads; ++t) {
    const std::string study = "study-" + std::to_string(t);
    auto got = ValueOrDie(store->GetStudy(study));
    ASSERT_TRUE(got.has_value());
    EXPECT_EQ(got->done, records[t]);
    EXPECT_EQ(got->last_sequence, records[t]);
    std::vector<StoredEvaluation> linked;
    std::string token;
    do {
      auto page = ValueOrDie(store->ListEvaluations({.study_id = study, .page_size = 1000, .page_token = token}));
      linked.insert(linked.end(), page.first.begin(), page.first.end());
      token = page.second;
    } while (!token.empty());
    EXPECT_EQ(static_cast<int>(linked.size()), records[t]);
    for (const auto& e : linked) keys.insert(e.key);
    auto events = ValueOrDie(store->ListEvents(study, 0, 10000));
    ASSERT_EQ(static_cast<int>(events.size()), records[t]);
    for (int i = 0; i < records[t]; ++i) {
      EXPECT_EQ(events[i].sequence, i + 1) << study;
      EXPECT_EQ(events[i].payload, "event " + std::to_string(i + 1));
    }
  }
  // PutEvaluation only ever touched the shared keys; the records touched the
  // own keys plus some shared ones (all seen through the links).
  std::set<std::string> all_keys = keys;
  for (int k = 0; k < kSharedKeys; ++k) {
    if (ValueOrDie(store->GetEvaluation(Sha256Hex("shared" + std::to_string(k)))).has_value()) {
      all_keys.insert(Sha256Hex("shared" + std::to_string(k)));
    }
  }
  EXPECT_EQ(ValueOrDie(store->CountEvaluations()), static_cast<std::int64_t>(all_keys.size()));
  EXPECT_TRUE(ValueOrDie(store->IntegrityCheck()));

  std::vector<double> all_reads;
  for (const auto& v : read_us) all_reads.insert(all_reads.end(), v.begin(), v.end());
  std::sort(all_reads.begin(), all_reads.end());
  std::cout << "[ measure  ] " << write_calls.load() << " writes from " << kThreads << " threads in " << seconds
            << " s = " << write_calls.load() / seconds << " writes/s; read latency p50 "
            << all_reads[all_reads.size() / 2] << " us, p99 " << all_reads[all_reads.size() * 99 / 100]
            << " us, max " << all_reads.back() << " us\n";
}

// Readers share a pool smaller than the number of reading threads: they wait
// for a free connection, never fail.
TEST_F(StoreTest, MoreReadersThanConnections) {
  StoreOptions options;
  options.read_connections = 1;
  auto store = OpenWithModel(options);
  HEVSIZE_ASSERT_OK(store->PutEvaluation(MakeEvaluation(1)));
  std::atomic<int> failures{0};
  ParallelFor(800, 8, [&](int i) {
    auto got = store->GetEvaluation(MakeEvaluation(1).key);
    if (!got.ok() || !got->has_value()) failures.fetch_add(1);
    if (i % 10 == 0 && !store->PutEvaluation(MakeEvaluation(1000 + i)).ok()) failures.fetch_add(1);
  });
  EXPECT_EQ(failures.load(), 0);
  EXPECT_EQ(ValueOrDie(store->CountEvaluations()), 81);
}

// ---------------------------------------------------------------------------
// Schema migrations
// ---------------------------------------------------------------------------

// The exact schema that version 1 of the store created (frozen here: a
// released schema is never edited, so this is what files in the field hold).
constexpr char kSchemaV1Sql[] = R"sql(
CREATE TABLE models(
  fingerprint TEXT PRIMARY KEY NOT NULL,
  description TEXT NOT NULL,
  created_ms INTEGER NOT NULL
) STRICT;

CREATE TABLE evaluations(
  key TEXT PRIMARY KEY NOT NULL,
  fingerprint TEXT NOT NULL REFERENCES models(fingerprint),
  mot_tor ANY NOT NULL,
  mot_spd ANY NOT NULL,
  motorp ANY NOT NULL,
  vdscale ANY NOT NULL,
  sscale ANY NOT NULL,
  bat_num ANY NOT NULL,
  bat_ah ANY NOT NULL,
  i0 ANY NOT NULL,
  status INTEGER NOT NULL,
  message TEXT NOT NULL,
  objective ANY NOT NULL,
  fuel_g ANY NOT NULL,
  detail TEXT NOT NULL,
  compute_s ANY NOT NULL,
  created_ms INTEGER NOT NULL
) STRICT;
CREATE INDEX evaluations_by_objective ON evaluations(objective, key);
CREATE INDEX evaluations_by_created ON evaluations(created_ms, key);

CREATE TABLE studies(
  id TEXT PRIMARY KEY NOT NULL,
  request_id TEXT UNIQUE,
  spec TEXT NOT NULL,
  state INTEGER NOT NULL,
  phase INTEGER NOT NULL,
  iteration INTEGER NOT NULL,
  planned INTEGER NOT NULL,
  done INTEGER NOT NULL,
  cache_hits INTEGER NOT NULL,
  computed INTEGER NOT NULL,
  infeasible INTEGER NOT NULL,
  failed INTEGER NOT NULL,
  has_best INTEGER NOT NULL,
  best_key TEXT NOT NULL,
  best_objective ANY NOT NULL,
  elapsed_s ANY NOT NULL,
  last_sequence INTEGER NOT NULL,
  termination TEXT NOT NULL,
  message TEXT NOT NULL,
  result TEXT NOT NULL,
  created_ms INTEGER NOT NULL,
  finished_ms INTEGER NOT NULL
) STRICT;
CREATE INDEX studies_by_created ON studies(created_ms, id);
CREATE INDEX studies_by_state ON studies(state, created_ms, id);

CREATE TABLE study_evaluations(
  study_id TEXT NOT NULL REFERENCES studies(id) ON DELETE CASCADE,
  ordinal INTEGER NOT NULL,
  key TEXT NOT NULL REFERENCES evaluations(key),
  cache_hit INTEGER NOT NULL,
  PRIMARY KEY(study_id, ordinal)
) STRICT, WITHOUT ROWID;

CREATE TABLE events(
  study_id TEXT NOT NULL REFERENCES studies(id) ON DELETE CASCADE,
  sequence INTEGER NOT NULL,
  payload BLOB NOT NULL,
  PRIMARY KEY(study_id, sequence)
) STRICT, WITHOUT ROWID;

CREATE TABLE cycles(
  name TEXT PRIMARY KEY NOT NULL,
  source TEXT NOT NULL,
  csv TEXT NOT NULL,
  content_hash TEXT NOT NULL,
  created_ms INTEGER NOT NULL
) STRICT;
)sql";

// Rows as version 1 wrote them: JSON text in spec, result and detail (a
// finished study with its result JSON and the engine's short termination
// name), doubles that are exact in binary, NULL-free TEXT, event payloads as
// blobs.
constexpr char kV1Rows[] = R"sql(
PRAGMA user_version = 1;
INSERT INTO models VALUES('f00dfeedf00dfeedf00dfeedf00dfeedf00dfeedf00dfeedf00dfeedf00dfeed', 'truck v1', 1700000000000);
INSERT INTO evaluations VALUES(
  'b5d4045c3f466fa91fe2cc6abe79232a1a57cdf104f7a26e716e0a1e2789df78',
  'f00dfeedf00dfeedf00dfeedf00dfeedf00dfeedf00dfeedf00dfeedf00dfeed',
  0.375, 1.125, 0.75, 1.0625, 1.0, 1.25, 0.5, 3.25,
  1, '', 31.5, 1234.5, '{"cycles":[{"name":"cwtvc","fuel_g":1234.5}]}', 0.25, 1700000000100);
INSERT INTO studies VALUES(
  'study-v1', 'req-v1', '{"cycles":[{"cycle":"builtin"}],"doe":{"size":40}}',
  3, 4, 12, 40, 40, 3, 37, 2, 0, 1,
  'b5d4045c3f466fa91fe2cc6abe79232a1a57cdf104f7a26e716e0a1e2789df78', 31.5, 12.75, 2,
  'CONVERGED', '', '{"optimum":{"objective":31.5}}', 1700000000050, 1700000000900);
INSERT INTO study_evaluations VALUES('study-v1', 0,
  'b5d4045c3f466fa91fe2cc6abe79232a1a57cdf104f7a26e716e0a1e2789df78', 0);
INSERT INTO events VALUES('study-v1', 1, x'0801'), ('study-v1', 2, x'080200ff');
INSERT INTO cycles VALUES('hill', 'uploaded', 't,v
0,0
', 'abc', 1700000000007);
)sql";

TEST_F(StoreTest, MigrationToTwoAppliesTheLegacyConvertersOnceAndKeepsTheJson) {
  HEVSIZE_ASSERT_OK(ExecuteSqlScript(path_, std::string(kSchemaV1Sql) + kV1Rows));
  const std::string key = "b5d4045c3f466fa91fe2cc6abe79232a1a57cdf104f7a26e716e0a1e2789df78";
  int spec_calls = 0, detail_calls = 0;
  StoreOptions options;
  // Stand-ins for the server's converters: tag the JSON so the test sees
  // which bytes came from where. The detail converter refuses, so that row
  // stays legacy.
  options.legacy_upgrade.spec = [&](const std::string& json) -> StatusOr<std::string> {
    ++spec_calls;
    return "spec-bytes:" + json;
  };
  options.legacy_upgrade.detail = [&](const std::string&) -> StatusOr<std::string> {
    ++detail_calls;
    return InvalidArgumentError("not convertible");
  };
  {
    auto store = OpenOrDie(options);
    ASSERT_NE(store, nullptr);
    auto study = ValueOrDie(store->GetStudy("study-v1"));
    ASSERT_TRUE(study.has_value());
    EXPECT_EQ(study->spec, "spec-bytes:{\"cycles\":[{\"cycle\":\"builtin\"}],\"doe\":{\"size\":40}}");
    EXPECT_EQ(study->legacy_spec_json, "{\"cycles\":[{\"cycle\":\"builtin\"}],\"doe\":{\"size\":40}}")
        << "the JSON is kept";
    auto evaluation = ValueOrDie(store->GetEvaluation(key));
    ASSERT_TRUE(evaluation.has_value());
    EXPECT_EQ(evaluation->detail, "") << "a refused conversion leaves the row legacy";
    EXPECT_EQ(evaluation->legacy_detail_json, "{\"cycles\":[{\"name\":\"cwtvc\",\"fuel_g\":1234.5}]}");
  }
  EXPECT_EQ(spec_calls, 1);
  EXPECT_EQ(detail_calls, 1);
  // Reopening a schema-2 file converts nothing again.
  auto again = OpenOrDie(options);
  ASSERT_NE(again, nullptr);
  EXPECT_EQ(spec_calls, 1);
  EXPECT_EQ(detail_calls, 1);
}

TEST_F(StoreTest, VersionOneFileMigratesToTwoKeepingEveryRow) {
  HEVSIZE_ASSERT_OK(ExecuteSqlScript(path_, std::string(kSchemaV1Sql) + kV1Rows));
  ASSERT_EQ(HeaderU32(ReadBytes(path_), 60), 1u) << "the fixture is a version 1 file";
  const std::string key = "b5d4045c3f466fa91fe2cc6abe79232a1a57cdf104f7a26e716e0a1e2789df78";
  {
    auto store = OpenOrDie();
    ASSERT_NE(store, nullptr);

    // Every v1 row is there, its JSON in the legacy fields, no proto bytes.
    auto study = ValueOrDie(store->GetStudy("study-v1"));
    ASSERT_TRUE(study.has_value());
    EXPECT_EQ(study->request_id, "req-v1");
    EXPECT_EQ(study->spec, "");
    EXPECT_EQ(study->legacy_spec_json, "{\"cycles\":[{\"cycle\":\"builtin\"}],\"doe\":{\"size\":40}}");
    EXPECT_EQ(study->result, "");
    EXPECT_EQ(study->legacy_result_json, "{\"optimum\":{\"objective\":31.5}}");
    EXPECT_EQ(study->state, StoredStudyState::kSucceeded);
    EXPECT_EQ(study->phase, StoredStudyPhase::kFinalCheck);
    EXPECT_EQ(study->iteration, 12);
    EXPECT_EQ(study->planned, 40);
    EXPECT_EQ(study->done, 40);
    EXPECT_EQ(study->cache_hits, 3);
    EXPECT_EQ(study->computed, 37);
    EXPECT_EQ(study->infeasible, 2);
    EXPECT_EQ(study->failed, 0);
    EXPECT_TRUE(study->has_best);
    EXPECT_EQ(study->best_key, key);
    EXPECT_EQ(Bits(study->best_objective), Bits(31.5));
    EXPECT_EQ(Bits(study->elapsed_s), Bits(12.75));
    EXPECT_EQ(study->last_sequence, 2);
    EXPECT_EQ(study->termination, StoredTermination::kConverged) << "v1's short name 'CONVERGED'";
    EXPECT_EQ(study->created_ms, 1700000000050);
    EXPECT_EQ(study->finished_ms, 1700000000900);
    ASSERT_TRUE(ValueOrDie(store->FindStudyByRequestId("", "req-v1")).has_value());

    auto evaluation = ValueOrDie(store->GetEvaluation(key));
    ASSERT_TRUE(evaluation.has_value());
    EXPECT_EQ(evaluation->detail, "");
    EXPECT_EQ(evaluation->legacy_detail_json, "{\"cycles\":[{\"name\":\"cwtvc\",\"fuel_g\":1234.5}]}");
    EXPECT_EQ(Bits(evaluation->design.mot_tor), Bits(0.375));
    EXPECT_EQ(Bits(evaluation->design.i0), Bits(3.25));
    EXPECT_EQ(evaluation->status, StoredEvaluationStatus::kOptimal);
    EXPECT_EQ(Bits(evaluation->objective), Bits(31.5));
    EXPECT_EQ(Bits(evaluation->fuel_g), Bits(1234.5));
    EXPECT_EQ(evaluation->created_ms, 1700000000100);

    auto linked = ValueOrDie(store->ListEvaluations({.study_id = "study-v1", .page_size = 10}));
    ASSERT_EQ(linked.first.size(), 1u);
    EXPECT_EQ(linked.first[0].key, key);
    auto events = ValueOrDie(store->ListEvents("study-v1", 0, 10));
    ASSERT_EQ(events.size(), 2u);
    EXPECT_EQ(events[1].payload, std::string("\x08\x02\x00\xff", 4));
    auto cycle = ValueOrDie(store->GetCycle("hill"));
    ASSERT_TRUE(cycle.has_value());
    EXPECT_EQ(cycle->csv, "t,v\n0,0\n");
    EXPECT_EQ(ValueOrDie(store->CountEvaluations()), 1);
    EXPECT_TRUE(ValueOrDie(store->IntegrityCheck()));

    // New rows are accepted beside the old ones: proto bytes, '' legacy text.
    HEVSIZE_ASSERT_OK(store->InsertStudy(MakeStudy("study-v2", 1700000001000)));
    const StoredEvaluation fresh = MakeEvaluation(5);
    HEVSIZE_ASSERT_OK(store->RecordStudyEvaluation(fresh, 0, false, Progress("study-v2", 1, 1),
                                                   StoredEvent{1, std::string("\0\1", 2)}));
    auto v2 = ValueOrDie(store->GetStudy("study-v2"));
    ASSERT_TRUE(v2.has_value());
    EXPECT_EQ(v2->spec, MakeStudy("study-v2", 0).spec);
    EXPECT_EQ(v2->result, Progress("study-v2", 1, 1).result);
    EXPECT_EQ(v2->legacy_spec_json, "");
    EXPECT_EQ(v2->legacy_result_json, "");
    auto stored_fresh = ValueOrDie(store->GetEvaluation(fresh.key));
    ASSERT_TRUE(stored_fresh.has_value());
    ExpectSameEvaluation(*stored_fresh, fresh);

    // An old study can take progress: result_proto is written, its legacy
    // JSON is left as it was.
    StoredStudy progress = *study;
    progress.result = std::string("\x0a\x00", 2);
    HEVSIZE_ASSERT_OK(store->UpdateStudy(progress, StoredEvent{3, "again"}));
    study = ValueOrDie(store->GetStudy("study-v1"));
    ASSERT_TRUE(study.has_value());
    EXPECT_EQ(study->result, std::string("\x0a\x00", 2));
    EXPECT_EQ(study->legacy_result_json, "{\"optimum\":{\"objective\":31.5}}");
    EXPECT_EQ(study->legacy_spec_json, "{\"cycles\":[{\"cycle\":\"builtin\"}],\"doe\":{\"size\":40}}");
  }
  EXPECT_EQ(HeaderU32(ReadBytes(path_), 60), 6u) << "user_version after the migration";

  // Reopening a migrated file runs no migration again and keeps everything.
  auto store = OpenOrDie();
  ASSERT_NE(store, nullptr);
  EXPECT_EQ(ValueOrDie(store->CountEvaluations()), 2);
  auto listed = ValueOrDie(store->ListStudies({.page_size = 10}));
  EXPECT_EQ(listed.first.size(), 2u);
  EXPECT_TRUE(ValueOrDie(store->IntegrityCheck()));
  EXPECT_EQ(HeaderU32(ReadBytes(path_), 60), 6u);
}

// The step that took a file from version 1 to 2, frozen here (see
// kSchemaV1Sql), and a row that a version-2 server wrote: spec and result as
// proto bytes (with NULs), '' in the legacy text columns.
constexpr char kSchemaV2StepSql[] = R"sql(
ALTER TABLE studies ADD COLUMN spec_proto BLOB;
ALTER TABLE studies ADD COLUMN result_proto BLOB;
ALTER TABLE evaluations ADD COLUMN detail_proto BLOB;
PRAGMA user_version = 2;
INSERT INTO studies VALUES(
  'study-v2', NULL, '', 1, 0, 0, 7, 0, 0, 0, 0, 0, 0, '', 0.0, 0.5, 0,
  '', 'queued', '', 1700000001000, 0, x'0a0073', x'');
)sql";

TEST_F(StoreTest, VersionTwoFileMigratesToThreeKeepingEveryRowWithoutOwners) {
  HEVSIZE_ASSERT_OK(ExecuteSqlScript(path_, std::string(kSchemaV1Sql) + kV1Rows + kSchemaV2StepSql));
  ASSERT_EQ(HeaderU32(ReadBytes(path_), 60), 2u) << "the fixture is a version 2 file";
  {
    auto store = OpenOrDie();
    ASSERT_NE(store, nullptr);
    auto v1 = ValueOrDie(store->GetStudy("study-v1"));
    ASSERT_TRUE(v1.has_value());
    EXPECT_EQ(v1->request_id, "req-v1");
    EXPECT_EQ(v1->state, StoredStudyState::kSucceeded);
    EXPECT_EQ(v1->done, 40);
    EXPECT_EQ(v1->last_sequence, 2);
    EXPECT_EQ(v1->legacy_result_json, "{\"optimum\":{\"objective\":31.5}}");
    EXPECT_EQ(v1->owner, "") << "rows of earlier versions have no owner";
    auto v2 = ValueOrDie(store->GetStudy("study-v2"));
    ASSERT_TRUE(v2.has_value());
    EXPECT_EQ(v2->spec, std::string("\x0a\x00\x73", 3));
    EXPECT_EQ(v2->planned, 7);
    EXPECT_EQ(v2->message, "queued");
    EXPECT_EQ(v2->created_ms, 1700000001000);
    EXPECT_EQ(v2->owner, "");
    EXPECT_EQ(ValueOrDie(store->CountEvaluations()), 1);
    EXPECT_EQ(ValueOrDie(store->ListEvents("study-v1", 0, 10)).size(), 2u);
    EXPECT_TRUE(ValueOrDie(store->GetCycle("hill")).has_value());
    EXPECT_EQ(ValueOrDie(store->ListStudies({.page_size = 10})).first.size(), 2u);
    EXPECT_TRUE(ValueOrDie(store->ListStudies({.owner = "alice", .page_size = 10})).first.empty());

    // A study written now keeps its owner; the owner filter finds it.
    StoredStudy mine = MakeStudy("study-v3", 1700000002000);
    mine.owner = "alice";
    HEVSIZE_ASSERT_OK(store->InsertStudy(mine));
    HEVSIZE_ASSERT_OK(store->UpdateStudy(Progress("study-v3", 1, 1), StoredEvent{1, "e"}));
    auto page = ValueOrDie(store->ListStudies({.owner = "alice", .page_size = 10}));
    ASSERT_EQ(page.first.size(), 1u);
    EXPECT_EQ(page.first[0].id, "study-v3");
    EXPECT_EQ(page.first[0].owner, "alice") << "progress updates leave the owner alone";
    EXPECT_EQ(
        ValueOrDie(store->ListStudies({.state = StoredStudyState::kRunning, .owner = "alice", .page_size = 10}))
            .first.size(),
        1u)
        << "state (RUNNING) and owner";
    EXPECT_TRUE(
        ValueOrDie(store->ListStudies({.state = StoredStudyState::kQueued, .owner = "alice", .page_size = 10}))
            .first.empty());
    EXPECT_EQ(ValueOrDie(store->ListStudies({.page_size = 10})).first.size(), 3u);
    EXPECT_TRUE(ValueOrDie(store->IntegrityCheck()));
  }
  EXPECT_EQ(HeaderU32(ReadBytes(path_), 60), 6u) << "user_version after the migration";
}

// The steps that took a file from version 2 to 4, frozen here (see
// kSchemaV1Sql), and rows that a version-4 server wrote: alice's RUNNING
// study with request id rq-1, an event and an evaluation link.
constexpr char kSchemaV3AndV4StepsSql[] = R"sql(
ALTER TABLE studies ADD COLUMN owner TEXT NOT NULL DEFAULT '';
CREATE INDEX studies_by_owner ON studies(owner, created_ms, id);
CREATE INDEX evaluations_by_rank ON evaluations((CASE WHEN status = 1 THEN objective ELSE 9e999 END), key);
DROP INDEX evaluations_by_objective;
PRAGMA user_version = 4;
INSERT INTO studies VALUES(
  'study-alice', 'rq-1', '', 2, 1, 0, 9, 1, 1, 0, 0, 0, 0, '', 0.0, 0.25, 1,
  '', '', '', 1700000002000, 0, x'0a0161', x'', 'alice');
INSERT INTO study_evaluations VALUES('study-alice', 0,
  'b5d4045c3f466fa91fe2cc6abe79232a1a57cdf104f7a26e716e0a1e2789df78', 1);
INSERT INTO events VALUES('study-alice', 1, x'0803');
)sql";

// Schema 5 rebuilds the studies table (its request_id UNIQUE becomes the
// index studies_by_request on (owner, request_id)): every study, event and
// link stays (dropping the old table cascades nothing), the unfinished
// studies are still listed for replay, and afterwards bob may use alice's
// request id while alice may not use hers twice.
TEST_F(StoreTest, VersionFourFileMigratesToFiveScopingRequestIdsToOwners) {
  HEVSIZE_ASSERT_OK(ExecuteSqlScript(
      path_, std::string(kSchemaV1Sql) + kV1Rows + kSchemaV2StepSql + kSchemaV3AndV4StepsSql));
  ASSERT_EQ(HeaderU32(ReadBytes(path_), 60), 4u) << "the fixture is a version 4 file";
  {
    auto store = OpenOrDie();
    ASSERT_NE(store, nullptr);
    EXPECT_EQ(ValueOrDie(store->ListStudies({.page_size = 10})).first.size(), 3u);
    auto v1 = ValueOrDie(store->GetStudy("study-v1"));
    ASSERT_TRUE(v1.has_value());
    EXPECT_EQ(v1->request_id, "req-v1");
    EXPECT_EQ(v1->legacy_spec_json, "{\"cycles\":[{\"cycle\":\"builtin\"}],\"doe\":{\"size\":40}}");
    EXPECT_EQ(v1->last_sequence, 2);
    auto alice = ValueOrDie(store->GetStudy("study-alice"));
    ASSERT_TRUE(alice.has_value());
    EXPECT_EQ(alice->owner, "alice");
    EXPECT_EQ(alice->request_id, "rq-1");
    EXPECT_EQ(alice->spec, std::string("\x0a\x01\x61", 3));
    EXPECT_EQ(alice->state, StoredStudyState::kRunning);
    EXPECT_EQ(alice->planned, 9);
    EXPECT_EQ(alice->created_ms, 1700000002000);
    EXPECT_EQ(ValueOrDie(store->GetStudy("study-v2"))->request_id, "") << "NULL stays NULL";
    // No cascade: study-v1's 2 events and link, study-alice's 1 and 1.
    EXPECT_EQ(ValueOrDie(store->ListEvents("study-v1", 0, 10)).size(), 2u);
    EXPECT_EQ(ValueOrDie(store->ListEvents("study-alice", 0, 10)).size(), 1u);
    EXPECT_EQ(ValueOrDie(store->ListEvaluations({.study_id = "study-v1", .page_size = 10})).first.size(), 1u);
    EXPECT_EQ(ValueOrDie(store->ListEvaluations({.study_id = "study-alice", .page_size = 10})).first.size(), 1u);
    // Replay at start-up: study-v2 (QUEUED) and study-alice (RUNNING), oldest first.
    const auto unfinished = ValueOrDie(store->ListUnfinishedStudies());
    ASSERT_EQ(unfinished.size(), 2u);
    EXPECT_EQ(unfinished[0].id, "study-v2");
    EXPECT_EQ(unfinished[1].id, "study-alice");
    EXPECT_EQ(ValueOrDie(store->FindStudyByRequestId("", "req-v1"))->id, "study-v1");
    EXPECT_EQ(ValueOrDie(store->FindStudyByRequestId("alice", "rq-1"))->id, "study-alice");
    EXPECT_FALSE(ValueOrDie(store->FindStudyByRequestId("bob", "rq-1")).has_value());

    StoredStudy bob = MakeStudy("study-bob", 1700000003000);
    bob.owner = "bob";
    bob.request_id = "rq-1";
    HEVSIZE_EXPECT_OK(store->InsertStudy(bob));
    StoredStudy alice_again = MakeStudy("study-alice-2", 1700000004000);
    alice_again.owner = "alice";
    alice_again.request_id = "rq-1";
    EXPECT_THAT(store->InsertStudy(alice_again),
                StatusIs(StatusCode::kAlreadyExists, "request_id 'rq-1' is taken by study 'study-alice'"));
    // Progress still reaches the rebuilt table (its foreign keys too).
    HEVSIZE_EXPECT_OK(store->UpdateStudy(Progress("study-bob", 1, 1), StoredEvent{1, "e"}));
    EXPECT_EQ(ValueOrDie(store->ListEvents("study-bob", 0, 10)).size(), 1u);
    EXPECT_TRUE(ValueOrDie(store->IntegrityCheck()));
  }
  EXPECT_EQ(HeaderU32(ReadBytes(path_), 60), 6u) << "user_version after the migration";

  // The rebuilt table: no UNIQUE column; its four indexes; no dangling key.
  auto c = sql::Connection::Open(path_, {sql::OpenMode::kReadOnly});
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  {
    sql::Statement table(**c, "SELECT sql FROM sqlite_schema WHERE type = 'table' AND name = 'studies'");
    ASSERT_TRUE(table.Step()) << table.status().ToString();
    EXPECT_FALSE(Contains(table.ColumnText(0), "UNIQUE")) << table.ColumnText(0);
  }
  std::map<std::string, std::string> indexes;
  {
    sql::Statement q(**c, "SELECT name, sql FROM sqlite_schema WHERE type = 'index' AND tbl_name = 'studies' AND "
                          "sql IS NOT NULL");
    while (q.Step()) indexes[q.ColumnText(0)] = q.ColumnText(1);
  }
  EXPECT_EQ(indexes.size(), 4u);
  EXPECT_EQ(indexes["studies_by_request"], "CREATE UNIQUE INDEX studies_by_request ON studies(owner, request_id)");
  EXPECT_TRUE(indexes.count("studies_by_created") && indexes.count("studies_by_state") &&
              indexes.count("studies_by_owner"));
  sql::Statement check(**c, "PRAGMA foreign_key_check");
  EXPECT_FALSE(check.Step()) << "a row of " << check.ColumnText(0) << " references a missing row";
  EXPECT_TRUE(check.ok()) << check.status().ToString();
}

TEST_F(StoreTest, OwnerFilterPagesThroughOneOwnersStudies) {
  auto store = OpenOrDie();
  ASSERT_NE(store, nullptr);
  for (int i = 0; i < 7; ++i) {
    StoredStudy s = MakeStudy(absl::StrCat("s", i), 1000 + i);
    s.owner = i % 2 == 0 ? "alice" : "bob";  // alice: s0 s2 s4 s6
    HEVSIZE_ASSERT_OK(store->InsertStudy(s));
  }
  std::vector<std::string> ids;
  std::string token;
  do {
    auto page = ValueOrDie(store->ListStudies({.owner = "alice", .page_size = 3, .page_token = token}));
    for (const StoredStudy& s : page.first) ids.push_back(s.id);
    token = page.second;
  } while (!token.empty());
  EXPECT_EQ(ids, (std::vector<std::string>{"s6", "s4", "s2", "s0"}));
}

TEST_F(StoreTest, VersionSevenFileIsRefusedNamingBothVersions) {
  { auto store = OpenWithModel(); }
  PatchUserVersion(path_, 7);
  const std::string before = ReadBytes(path_);
  auto s = Store::Open(path_);
  EXPECT_THAT(s.status(), StatusIs(StatusCode::kFailedPrecondition)) << s.status().ToString();
  EXPECT_TRUE(Contains(s.status().message(), "schema version 7")) << s.status().ToString();
  EXPECT_TRUE(Contains(s.status().message(), "newer than this server's 6")) << s.status().ToString();
  EXPECT_EQ(ReadBytes(path_), before) << "the file is left untouched";
}

// ---------------------------------------------------------------------------
// Damaged storage
// ---------------------------------------------------------------------------

void ExpectNoSideFiles(const std::string& path) {
  EXPECT_FALSE(fs::exists(path + "-wal")) << path;
  EXPECT_FALSE(fs::exists(path + "-shm")) << path;
  EXPECT_FALSE(fs::exists(path + "-journal")) << path;
}

TEST_F(StoreTest, RandomBytesAreDataLossAndTheFileIsUntouched) {
  std::mt19937 rng(42);
  std::string garbage(8192, '\0');
  for (char& c : garbage) c = static_cast<char>(rng() & 0xff);
  WriteBytes(path_, garbage);
  const auto mtime = MTime(path_);
  auto s = Store::Open(path_);
  EXPECT_THAT(s.status(), StatusIs(StatusCode::kDataLoss)) << s.status().ToString();
  EXPECT_TRUE(Contains(s.status().message(), path_)) << s.status().ToString();
  EXPECT_TRUE(Contains(s.status().message(), "is not an SQLite database")) << s.status().ToString();
  EXPECT_EQ(ReadBytes(path_), garbage);
  EXPECT_TRUE(SameTime(MTime(path_), mtime));
  ExpectNoSideFiles(path_);

  // The right magic followed by garbage: still DATA_LOSS, still untouched.
  garbage.replace(0, 16, std::string("SQLite format 3\0", 16));
  WriteBytes(path_, garbage);
  s = Store::Open(path_);
  EXPECT_THAT(s.status(), StatusIs(StatusCode::kDataLoss)) << s.status().ToString();
  EXPECT_EQ(ReadBytes(path_), garbage);
  ExpectNoSideFiles(path_);

  // A short text file.
  WriteBytes(path_, "hello\n");
  s = Store::Open(path_);
  EXPECT_THAT(s.status(), StatusIs(StatusCode::kDataLoss)) << s.status().ToString();
  EXPECT_EQ(ReadBytes(path_), "hello\n");
}

TEST_F(StoreTest, NewerSchemaIsFailedPreconditionAndTheFileIsUntouched) {
  { auto store = OpenWithModel(); }
  PatchUserVersion(path_, 8);
  const std::string before = ReadBytes(path_);
  const auto mtime = MTime(path_);
  sleep(0);  // mtime has nanoseconds; any write would change it
  auto s = Store::Open(path_);
  EXPECT_THAT(s.status(), StatusIs(StatusCode::kFailedPrecondition)) << s.status().ToString();
  EXPECT_TRUE(Contains(s.status().message(), "schema version 8")) << s.status().ToString();
  EXPECT_TRUE(Contains(s.status().message(), "newer than this server's 6")) << s.status().ToString();
  EXPECT_TRUE(Contains(s.status().message(), path_)) << s.status().ToString();
  EXPECT_EQ(ReadBytes(path_), before);
  EXPECT_TRUE(SameTime(MTime(path_), mtime));
  ExpectNoSideFiles(path_);
}

TEST_F(StoreTest, ForeignDatabaseWithoutVersionIsRefused) {
  { auto store = OpenWithModel(); }
  PatchUserVersion(path_, 0);  // tables present, but no hevsize version
  auto s = Store::Open(path_);
  EXPECT_THAT(s.status(), StatusIs(StatusCode::kFailedPrecondition)) << s.status().ToString();
  EXPECT_TRUE(Contains(s.status().message(), "not a hevsize store")) << s.status().ToString();
}

// Runs `fn` (returning a Status's code and message) as an unprivileged user:
// directly when not root; when root (who ignores permission bits), in a forked
// child that drops to nobody (65534). Returns nullopt when that is impossible.
std::optional<std::pair<int, std::string>> RunUnprivileged(const std::function<Status()>& fn) {
  if (::geteuid() != 0) {
    const Status s = fn();
    return std::make_pair(static_cast<int>(s.code()), s.message());
  }
  int fds[2];
  if (::pipe(fds) != 0) return std::nullopt;
  const pid_t pid = ::fork();
  if (pid < 0) return std::nullopt;
  if (pid == 0) {
    ::close(fds[0]);
    if (::setgroups(0, nullptr) != 0 || ::setgid(65534) != 0 || ::setuid(65534) != 0) ::_exit(77);
    const Status s = fn();
    const std::string out = std::to_string(static_cast<int>(s.code())) + "\n" + s.message();
    if (::write(fds[1], out.data(), out.size()) < 0) ::_exit(3);
    ::_exit(0);
  }
  ::close(fds[1]);
  std::string out;
  char buf[512];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) > 0;) out.append(buf, n);
  ::close(fds[0]);
  int wstatus = 0;
  ::waitpid(pid, &wstatus, 0);
  if (!WIFEXITED(wstatus) || WEXITSTATUS(wstatus) != 0) return std::nullopt;
  const std::size_t nl = out.find('\n');
  if (nl == std::string::npos) return std::nullopt;
  return std::make_pair(std::stoi(out.substr(0, nl)), out.substr(nl + 1));
}

// Gives the file and its directory to the user RunUnprivileged runs as.
void HandToUnprivilegedUser(const std::string& dir, const std::string& path) {
  if (::geteuid() != 0) return;
  ASSERT_EQ(::chown(dir.c_str(), 65534, 65534), 0);
  ASSERT_EQ(::chown(path.c_str(), 65534, 65534), 0);
}

TEST_F(StoreTest, ReadOnlyFileIsFailedPrecondition) {
  { auto store = OpenWithModel(); }
  HandToUnprivilegedUser(dir_, path_);
  ASSERT_EQ(::chmod(dir_.c_str(), 0755), 0);
  ASSERT_EQ(::chmod(path_.c_str(), 0444), 0);
  const std::string before = ReadBytes(path_);
  const std::string path = path_;
  auto result = RunUnprivileged([path] { return Store::Open(path).status(); });
  if (!result) GTEST_SKIP() << "running as root and cannot switch to uid 65534; read-only checks skipped";
  EXPECT_EQ(result->first, static_cast<int>(StatusCode::kFailedPrecondition)) << result->second;
  EXPECT_TRUE(Contains(result->second, path_ + " is read-only")) << result->second;
  EXPECT_EQ(ReadBytes(path_), before);
  ExpectNoSideFiles(path_);
}

TEST_F(StoreTest, ReadOnlyDirectoryIsFailedPrecondition) {
  { auto store = OpenWithModel(); }
  HandToUnprivilegedUser(dir_, path_);
  ASSERT_EQ(::chmod(path_.c_str(), 0644), 0);
  ASSERT_EQ(::chmod(dir_.c_str(), 0555), 0);
  const std::string before = ReadBytes(path_);
  const std::string path = path_;
  const std::string fresh = dir_ + "/fresh.db";
  auto result = RunUnprivileged([path] { return Store::Open(path).status(); });
  auto create = RunUnprivileged([fresh] { return Store::Open(fresh).status(); });
  ASSERT_EQ(::chmod(dir_.c_str(), 0755), 0);
  if (!result || !create) GTEST_SKIP() << "running as root and cannot switch to uid 65534; read-only checks skipped";
  EXPECT_EQ(result->first, static_cast<int>(StatusCode::kFailedPrecondition)) << result->second;
  EXPECT_TRUE(Contains(result->second, path_ + " is read-only")) << result->second;
  EXPECT_TRUE(Contains(result->second, "directory")) << result->second;
  EXPECT_EQ(ReadBytes(path_), before);
  ExpectNoSideFiles(path_);
  EXPECT_EQ(create->first, static_cast<int>(StatusCode::kFailedPrecondition)) << create->second;
  EXPECT_TRUE(Contains(create->second, "is read-only")) << create->second;
  EXPECT_FALSE(fs::exists(fresh));
}

// Half of a populated file: an error (DATA_LOSS) at open or at the first
// read, never a crash and never a silently shorter store.
TEST_F(StoreTest, TruncatedFileIsDataLoss) {
  {
    auto store = OpenWithModel();
    ParallelFor(400, 8, [&](int i) {
      StoredEvaluation e = MakeEvaluation(i);
      e.detail = std::string(2000, 'd');  // many pages
      HEVSIZE_EXPECT_OK(store->PutEvaluation(e));
    });
  }
  const auto size = fs::file_size(path_);
  ASSERT_GT(size, 400u * 2000u);
  fs::resize_file(path_, size / 2);
  auto opened = Store::Open(path_);
  if (!opened.ok()) {
    EXPECT_THAT(opened.status(), StatusIs(StatusCode::kDataLoss)) << opened.status().ToString();
    EXPECT_TRUE(Contains(opened.status().message(), path_)) << opened.status().ToString();
    return;
  }
  auto store = std::move(opened).value();
  auto count = store->CountEvaluations();
  auto check = store->IntegrityCheck();
  const bool detected = (!count.ok() && count.status().code() == StatusCode::kDataLoss) ||
                        (check.ok() && !*check) || (!check.ok() && check.status().code() == StatusCode::kDataLoss);
  EXPECT_TRUE(detected) << "count " << (count.ok() ? std::to_string(*count) : count.status().ToString());
}

// A crash image: the database and its WAL copied while the store is open
// and idle (what a SIGKILL leaves). Every committed write is there; a torn
// WAL tail loses only whole trailing transactions, never integrity.
TEST_F(StoreTest, CrashImageKeepsCommittedWritesAndTornWalRecovers) {
  const std::string image_dir = dir_ + "/image";
  fs::create_directory(image_dir);
  const std::string image = image_dir + "/store.db";
  constexpr int kWrites = 300;
  auto store = OpenWithModel();
  ParallelFor(kWrites, 8, [&](int i) { HEVSIZE_EXPECT_OK(store->PutEvaluation(MakeEvaluation(i))); });
  ASSERT_TRUE(fs::exists(path_ + "-wal"));
  const std::string db_bytes = ReadBytes(path_);
  const std::string wal_bytes = ReadBytes(path_ + "-wal");
  ASSERT_GT(wal_bytes.size(), 32u);

  WriteBytes(image, db_bytes);
  WriteBytes(image + "-wal", wal_bytes);
  {
    auto recovered = Store::Open(image);
    ASSERT_TRUE(recovered.ok()) << recovered.status().ToString();
    EXPECT_EQ(ValueOrDie((*recovered)->CountEvaluations()), kWrites);
    EXPECT_TRUE(ValueOrDie((*recovered)->IntegrityCheck()));
    for (int i = 0; i < kWrites; i += 37) {
      auto got = ValueOrDie((*recovered)->GetEvaluation(MakeEvaluation(i).key));
      ASSERT_TRUE(got.has_value());
      ExpectSameEvaluation(*got, MakeEvaluation(i));
    }
  }

  for (double fraction : {0.9, 0.5, 0.1}) {
    fs::remove(image + "-shm");
    WriteBytes(image, db_bytes);
    WriteBytes(image + "-wal", wal_bytes.substr(0, static_cast<std::size_t>(wal_bytes.size() * fraction)));
    auto recovered = Store::Open(image);
    ASSERT_TRUE(recovered.ok()) << fraction << ": " << recovered.status().ToString();
    const std::int64_t count = ValueOrDie((*recovered)->CountEvaluations());
    EXPECT_GE(count, 0);
    EXPECT_LE(count, kWrites);
    EXPECT_TRUE(ValueOrDie((*recovered)->IntegrityCheck())) << fraction;
    std::cout << "[ measure  ] WAL cut to " << fraction << ": " << count << " of " << kWrites
              << " evaluations recovered\n";
  }
}

// Fault injection without an Env seam: RLIMIT_FSIZE makes every write past
// the limit fail with EFBIG (SIGXFSZ ignored), which SQLite reports as an I/O
// error. The failing writes return UNAVAILABLE naming the operation, a write
// batched with them is not stored either and says so, nothing crashes, and
// once space is back the store works on with every earlier write intact.
TEST_F(StoreTest, WriteFailureIsUnavailableAndTheStoreRecovers) {
  auto store = OpenWithModel();
  ASSERT_NE(store, nullptr);
  for (int i = 0; i < 10; ++i) HEVSIZE_ASSERT_OK(store->PutEvaluation(MakeEvaluation(i)));

  struct rlimit saved {};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
  const auto previous_handler = std::signal(SIGXFSZ, SIG_IGN);
  const std::uintmax_t used = std::max(fs::file_size(path_), fs::file_size(path_ + "-wal"));
  struct rlimit limited = saved;
  limited.rlim_cur = used + 256 * 1024;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &limited), 0);

  constexpr int kWriters = 6;
  std::vector<Status> results(kWriters);
  {
    std::vector<std::thread> threads;
    for (int t = 0; t < kWriters; ++t) {
      threads.emplace_back([&, t] {
        StoredEvaluation e = MakeEvaluation(100 + t);
        e.detail = std::string(t % 2 == 0 ? 4 << 20 : 10, 'x');  // the even ones exceed the limit alone
        results[t] = store->PutEvaluation(e);
      });
    }
    for (auto& th : threads) th.join();
  }
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &saved), 0);
  std::signal(SIGXFSZ, previous_handler);

  for (int t = 0; t < kWriters; ++t) {
    if (t % 2 == 0) {
      EXPECT_THAT(results[t], StatusIs(StatusCode::kUnavailable)) << t << ": " << results[t].ToString();
      EXPECT_TRUE(Contains(results[t].message(), "PutEvaluation")) << results[t].ToString();
    } else if (!results[t].ok()) {
      // Batched with a failing write whose error ended the transaction.
      EXPECT_THAT(results[t], StatusIs(StatusCode::kUnavailable)) << results[t].ToString();
    }
    const bool stored = ValueOrDie(store->GetEvaluation(MakeEvaluation(100 + t).key)).has_value();
    EXPECT_EQ(stored, results[t].ok()) << t << ": a write reports OK exactly when it is stored";
  }
  HEVSIZE_EXPECT_OK(store->PutEvaluation(MakeEvaluation(200)));
  EXPECT_TRUE(ValueOrDie(store->IntegrityCheck()));
  for (int i = 0; i < 10; ++i) EXPECT_TRUE(ValueOrDie(store->GetEvaluation(MakeEvaluation(i).key)).has_value());

  store.reset();
  store = OpenOrDie();
  ASSERT_NE(store, nullptr);
  EXPECT_TRUE(ValueOrDie(store->IntegrityCheck()));
  EXPECT_TRUE(ValueOrDie(store->GetEvaluation(MakeEvaluation(200).key)).has_value());
}

}  // namespace
}  // namespace hevsize::server
