// Copyright 2026 The hevsize Authors.
//
// Unit tests of the store's row codec (server/store/store_rows.h): the field
// tables against the columns that the migrations create (PRAGMA table_info of
// a fresh file) and against their structs' members, the generated SQL
// spelled out by hand, the values a row is stored as (read back with plain
// SQL, typeof() included), and the names of the stored enums. Real files in
// a temporary directory; SQL through the store's SQL layer.
#include "server/store/store_rows.h"

#include <array>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <ostream>
#include <set>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <gtest/gtest.h>

#include "engine/powertrain/design_variables.h"
#include "server/store/sql/connection.h"
#include "server/store/sql/statement.h"
#include "server/store/store.h"
#include "server/store/store_schema.h"
#include "tests/test_support.h"

namespace hevsize::server {
namespace {

// ---- helpers ----

// The number of fields of an aggregate (as in model_parameters_test.cc): the
// largest N for which T{a_1..a_N} compiles, each a_i converting to any type.
struct AnyField {
  template <class T>
  operator T() const;  // declared only: used in unevaluated contexts
};
template <class T, class... A>
constexpr int AggregateFieldCount() {
  if constexpr (requires { T{A{}..., AnyField{}}; }) {
    return AggregateFieldCount<T, A..., AnyField>();
  } else {
    return static_cast<int>(sizeof...(A));
  }
}

// One row of PRAGMA table_info.
struct TableColumn {
  std::string name;
  std::string type;
  bool not_null = false;
  bool primary_key = false;
  bool operator==(const TableColumn&) const = default;
};

std::ostream& operator<<(std::ostream& os, const TableColumn& c) {
  return os << c.name << " " << c.type << (c.not_null ? " NOT NULL" : "") << (c.primary_key ? " PK" : "");
}

// What the field table says a column is: its declared type follows from the
// member's type and codec, NOT NULL from the codec (only bytes and
// NULL-for-empty columns may be NULL), the primary key from ColumnSpec::key.
template <class Row>
std::vector<TableColumn> FieldTableColumns() {
  std::vector<TableColumn> out;
  const Row row{};
  VisitColumns(row, [&](std::string_view name, const auto& member, ColumnSpec spec) {
    using T = std::remove_cvref_t<decltype(member)>;
    std::string type;
    if constexpr (std::is_same_v<T, std::string>) {
      type = spec.codec == ColumnCodec::kBytes ? "BLOB" : "TEXT";
    } else if constexpr (std::is_same_v<T, StoredTermination>) {
      type = "TEXT";
    } else if constexpr (std::is_same_v<T, double>) {
      type = "ANY";
    } else {
      type = "INTEGER";
    }
    const bool nullable = spec.codec == ColumnCodec::kBytes || spec.codec == ColumnCodec::kNullIfEmpty;
    out.push_back({std::string(name), type, !nullable, spec.key});
  });
  return out;
}

template <class Row>
int DistinctMembersVisited() {
  const Row row{};
  std::set<const void*> seen;
  VisitColumns(row, [&](std::string_view, const auto& member, ColumnSpec) { seen.insert(&member); });
  return static_cast<int>(seen.size());
}

class StoreRowsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::hevsize::testing::MakeTempDir();
    ASSERT_FALSE(dir_.empty()) << "mkdtemp failed";
    path_ = dir_ + "/store.db";
  }
  void TearDown() override {
    db_.reset();
    std::filesystem::remove_all(dir_);
  }

  // A file with the schema of kStoreSchemaVersion, as Store::Open creates it.
  void CreateDatabase() {
    auto c = sql::Connection::Open(path_, {sql::OpenMode::kReadWriteCreate});
    ASSERT_TRUE(c.ok()) << c.status().ToString();
    db_ = std::move(c).value();
    const Status migrated = MigrateSchema(*db_);
    ASSERT_TRUE(migrated.ok()) << migrated.ToString();
  }

  std::vector<TableColumn> TableInfo(const std::string& table) {
    std::vector<TableColumn> out;
    sql::Statement q(*db_, "SELECT name, type, \"notnull\", pk FROM pragma_table_info(?1) ORDER BY cid");
    q.BindText(1, table);
    while (q.Step()) out.push_back({q.ColumnText(0), q.ColumnText(1), q.ColumnBool(2), q.ColumnInt(3) == 1});
    EXPECT_TRUE(q.ok()) << q.status().ToString();
    return out;
  }

  void Exec(const std::string& sql) {
    const Status s = db_->Execute(sql);
    ASSERT_TRUE(s.ok()) << sql << ": " << s.ToString();
  }

  std::string dir_;
  std::string path_;
  std::unique_ptr<sql::Connection> db_;
};

// ---- the field tables ----

TEST_F(StoreRowsTest, FieldTablesAreTheColumnsThatTheMigrationsCreate) {
  CreateDatabase();
  // Name, order, declared type, NOT NULL and primary key of every column: a
  // column added to a migration step or to a field table alone fails here.
  EXPECT_EQ(FieldTableColumns<StoredEvaluation>(), TableInfo("evaluations"));
  EXPECT_EQ(FieldTableColumns<StoredStudy>(), TableInfo("studies"));
  EXPECT_EQ(FieldTableColumns<StoredCycle>(), TableInfo("cycles"));
  // Spot checks, hand-read from store_schema.cc.
  const auto studies = TableInfo("studies");
  ASSERT_EQ(studies.size(), 25u);
  EXPECT_EQ(studies[1], (TableColumn{"request_id", "TEXT", false, false}));
  EXPECT_EQ(studies[17], (TableColumn{"termination", "TEXT", true, false}));
  EXPECT_EQ(studies[23], (TableColumn{"result_proto", "BLOB", false, false}));
  EXPECT_EQ(studies[24], (TableColumn{"owner", "TEXT", true, false}));
  const auto evaluations = TableInfo("evaluations");
  ASSERT_EQ(evaluations.size(), 18u);
  EXPECT_EQ(evaluations[0], (TableColumn{"key", "TEXT", true, true}));
  EXPECT_EQ(evaluations[2], (TableColumn{"mot_tor", "ANY", true, false}));
  EXPECT_EQ(evaluations[10], (TableColumn{"status", "INTEGER", true, false}));
}

TEST_F(StoreRowsTest, TheComparisonSeesAColumnAddedByAMigrationOnly) {
  CreateDatabase();
  Exec("ALTER TABLE studies ADD COLUMN priority INTEGER NOT NULL DEFAULT 0");  // a step without its field
  const auto table = TableInfo("studies");
  ASSERT_EQ(table.size(), 26u);
  EXPECT_NE(FieldTableColumns<StoredStudy>(), table);
  EXPECT_EQ(table.back().name, "priority");
}

TEST(FieldTableTest, EveryMemberIsExactlyOneColumn) {
  // Hand-counted from the struct definitions in store.h: a member added to a
  // struct changes its count and fails here until its VisitColumns lists it.
  static_assert(AggregateFieldCount<StoredStudy>() == 25);
  static_assert(AggregateFieldCount<StoredEvaluation>() == 11);
  static_assert(AggregateFieldCount<StoredCycle>() == 5);
  static_assert(AggregateFieldCount<engine::DesignVariables>() == engine::kNumDesignVariables);
  EXPECT_EQ(ColumnCount<StoredStudy>(), 25);
  EXPECT_EQ(DistinctMembersVisited<StoredStudy>(), 25) << "no member visited twice";
  EXPECT_EQ(ColumnCount<StoredCycle>(), 5);
  EXPECT_EQ(DistinctMembersVisited<StoredCycle>(), 5);
  // The design is one member of 8 columns: 11 - 1 + 8.
  EXPECT_EQ(ColumnCount<StoredEvaluation>(), 18);
  EXPECT_EQ(DistinctMembersVisited<StoredEvaluation>(), 18);
}

TEST(FieldTableTest, DesignColumnsAreTheEnginesVariablesInCanonicalOrder) {
  std::vector<std::string> names;
  StoredEvaluation e;
  const double* first = &e.design.mot_tor;
  VisitColumns(e, [&](std::string_view name, const auto& member, ColumnSpec) {
    if constexpr (std::is_same_v<std::remove_cvref_t<decltype(member)>, double>) {
      const double* p = &member;
      // The members of the design, in the order the table visits them.
      if (p >= first && p < first + engine::kNumDesignVariables) names.push_back(std::string(name));
    }
  });
  ASSERT_EQ(names.size(), static_cast<std::size_t>(engine::kNumDesignVariables));
  for (int i = 0; i < engine::kNumDesignVariables; ++i) {
    EXPECT_EQ(names[i], engine::DesignVariableInfos()[i].name) << i;
  }
  // Each name holds its own member: the variable i holds ToArray()[i].
  for (int i = 0; i < engine::kNumDesignVariables; ++i) {
    std::array<double, engine::kNumDesignVariables> values{};
    values[i] = 7;
    e.design = engine::DesignVariables::FromArray(values);
    std::string holder;
    VisitColumns(e, [&](std::string_view name, const auto& member, ColumnSpec) {
      if constexpr (std::is_same_v<std::remove_cvref_t<decltype(member)>, double>) {
        if (member == 7) holder = std::string(name);
      }
    });
    EXPECT_EQ(holder, engine::DesignVariableInfos()[i].name);
  }
}

// ---- the generated SQL ----

TEST(GeneratedSqlTest, ColumnListsInTableOrder) {
  EXPECT_EQ(ColumnList<StoredEvaluation>(),
            "key, fingerprint, mot_tor, mot_spd, motorp, vdscale, sscale, bat_num, bat_ah, i0, status, message, "
            "objective, fuel_g, detail, compute_s, created_ms, detail_proto");
  EXPECT_EQ(ColumnList<StoredStudy>(),
            "id, request_id, spec, state, phase, iteration, planned, done, cache_hits, computed, infeasible, failed, "
            "has_best, best_key, best_objective, elapsed_s, last_sequence, termination, message, result, "
            "created_ms, finished_ms, spec_proto, result_proto, owner");
  EXPECT_EQ(ColumnList<StoredCycle>(), "name, source, csv, content_hash, created_ms");
  EXPECT_EQ(ColumnList<StoredCycle>("c"), "c.name, c.source, c.csv, c.content_hash, c.created_ms");
  EXPECT_EQ(Placeholders(3), "?1, ?2, ?3");
  EXPECT_EQ(Placeholders(1), "?1");
  EXPECT_EQ(Placeholders(0), "");
}

TEST(GeneratedSqlTest, TheProgressUpdateSetsTheProgressColumnsOfTheKey) {
  // Every column but id, request_id, the legacy spec and result text,
  // created_ms, spec_proto and owner.
  EXPECT_EQ(ProgressUpdateSql(),
            "UPDATE studies SET state = ?2, phase = ?3, iteration = ?4, planned = ?5, done = ?6, cache_hits = ?7, "
            "computed = ?8, infeasible = ?9, failed = ?10, has_best = ?11, best_key = ?12, best_objective = ?13, "
            "elapsed_s = ?14, last_sequence = ?15, termination = ?16, message = ?17, finished_ms = ?18, "
            "result_proto = ?19 WHERE id = ?1");
}

// ---- the stored values ----

StoredStudy AStudy() {
  StoredStudy s;
  s.id = "st-1";
  s.spec = std::string("\x0a\x00\x01", 3);
  s.legacy_spec_json = "{\"ignored\": true}";  // read-only: '' is written
  s.state = StoredStudyState::kRunning;
  s.phase = StoredStudyPhase::kOptimizer;
  s.iteration = 4;
  s.planned = 50;
  s.done = 21;
  s.cache_hits = 3;
  s.computed = 18;
  s.infeasible = 2;
  s.failed = 1;
  s.has_best = true;
  s.best_key = "bk";
  s.best_objective = -0.0;
  s.elapsed_s = 12.5;
  s.last_sequence = 30;
  s.termination = StoredTermination::kEvaluationLimit;
  s.message = "m";
  s.result = std::string("\x00r", 2);
  s.legacy_result_json = "{\"ignored\": 2}";
  s.finished_ms = 77;
  s.owner = "alice";
  return s;  // request_id '' and created_ms 0
}

TEST_F(StoreRowsTest, AStudyIsStoredAsNumbersNamesAndBytes) {
  CreateDatabase();
  const StoredStudy s = AStudy();
  {
    sql::Statement insert(*db_, "INSERT INTO studies(" + ColumnList<StoredStudy>() + ") VALUES(" +
                                    Placeholders(ColumnCount<StoredStudy>()) + ")");
    BindRow(insert, s, /*now_ms=*/1700000000123);
    ASSERT_TRUE(insert.Run().ok()) << insert.status().ToString();
  }
  {
    // As today's (and every earlier) server stores them.
    sql::Statement q(*db_,
                     "SELECT typeof(request_id), spec, typeof(state), state, phase, has_best, termination, result, "
                     "created_ms, typeof(spec_proto), length(spec_proto), hex(result_proto), owner, "
                     "typeof(best_objective) FROM studies WHERE id = 'st-1'");
    ASSERT_TRUE(q.Step()) << q.status().ToString();
    EXPECT_EQ(q.ColumnText(0), "null") << "an empty request_id is NULL";
    EXPECT_EQ(q.ColumnText(1), "") << "the legacy spec text";
    EXPECT_EQ(q.ColumnText(2), "integer");
    EXPECT_EQ(q.ColumnInt(3), 2) << "STUDY_STATE_RUNNING";
    EXPECT_EQ(q.ColumnInt(4), 3) << "STUDY_PHASE_OPTIMIZER";
    EXPECT_EQ(q.ColumnInt(5), 1);
    EXPECT_EQ(q.ColumnText(6), "STUDY_TERMINATION_EVALUATION_LIMIT");
    EXPECT_EQ(q.ColumnText(7), "") << "the legacy result text";
    EXPECT_EQ(q.ColumnInt64(8), 1700000000123) << "created_ms 0 is the write's time";
    EXPECT_EQ(q.ColumnText(9), "blob");
    EXPECT_EQ(q.ColumnInt(10), 3) << "the NUL byte survives";
    EXPECT_EQ(q.ColumnText(11), "0072");
    EXPECT_EQ(q.ColumnText(12), "alice");
    EXPECT_EQ(q.ColumnText(13), "real");
  }
  {
    sql::Statement q(*db_, "SELECT 'x', " + ColumnList<StoredStudy>() + " FROM studies WHERE id = 'st-1'");
    ASSERT_TRUE(q.Step()) << q.status().ToString();
    const StoredStudy back = ReadRow<StoredStudy>(q, /*first=*/1);
    EXPECT_EQ(back.id, "st-1");
    EXPECT_EQ(back.request_id, "");
    EXPECT_EQ(back.spec, s.spec);
    EXPECT_EQ(back.legacy_spec_json, "");
    EXPECT_EQ(back.state, StoredStudyState::kRunning);
    EXPECT_EQ(back.phase, StoredStudyPhase::kOptimizer);
    EXPECT_EQ(back.done, 21);
    EXPECT_EQ(back.failed, 1);
    EXPECT_TRUE(back.has_best);
    EXPECT_TRUE(std::signbit(back.best_objective)) << "-0.0 bit-exactly";
    EXPECT_EQ(back.termination, StoredTermination::kEvaluationLimit);
    EXPECT_EQ(back.result, s.result);
    EXPECT_EQ(back.created_ms, 1700000000123);
    EXPECT_EQ(back.finished_ms, 77);
    EXPECT_EQ(back.owner, "alice");
  }

  // The progress update rewrites the progress columns only.
  StoredStudy p = s;
  p.request_id = "not written";
  p.spec = "not written";
  p.owner = "not written";
  p.created_ms = 5;
  p.state = StoredStudyState::kSucceeded;
  p.termination = StoredTermination::kUnspecified;
  p.done = 50;
  p.result = "R";
  p.finished_ms = 99;
  {
    sql::Statement update(*db_, ProgressUpdateSql());
    BindProgress(update, p);
    ASSERT_TRUE(update.Run().ok()) << update.status().ToString();
    EXPECT_EQ(update.changes(), 1);
  }
  sql::Statement q(*db_,
                   "SELECT typeof(request_id), hex(spec_proto), owner, created_ms, state, termination, done, "
                   "result_proto, finished_ms FROM studies WHERE id = 'st-1'");
  ASSERT_TRUE(q.Step()) << q.status().ToString();
  EXPECT_EQ(q.ColumnText(0), "null");
  EXPECT_EQ(q.ColumnText(1), "0A0001");
  EXPECT_EQ(q.ColumnText(2), "alice");
  EXPECT_EQ(q.ColumnInt64(3), 1700000000123);
  EXPECT_EQ(q.ColumnInt(4), 3) << "STUDY_STATE_SUCCEEDED";
  EXPECT_EQ(q.ColumnText(5), "") << "kUnspecified is ''";
  EXPECT_EQ(q.ColumnInt(6), 50);
  EXPECT_EQ(q.ColumnBlob(7), "R");
  EXPECT_EQ(q.ColumnInt64(8), 99);
}

TEST_F(StoreRowsTest, AnEvaluationAndACycleRoundTrip) {
  CreateDatabase();
  Exec("INSERT INTO models VALUES('fp', 'm', 1)");
  StoredEvaluation e;
  e.key = "k";
  e.fingerprint = "fp";
  e.design = engine::DesignVariables::FromArray({0.5, 1.5, 0.75, 1.25, 1.125, 2.5, 0.625, 3.25});
  e.status = StoredEvaluationStatus::kDpInfeasible;
  e.message = "no path";
  e.objective = std::numeric_limits<double>::infinity();
  e.fuel_g = 1e-300;
  e.detail = std::string("\x00\x01", 2);
  e.legacy_detail_json = "{}";  // read-only: '' is written
  e.compute_s = 0.25;
  e.created_ms = 42;  // not 0: kept
  {
    sql::Statement insert(*db_, "INSERT INTO evaluations(" + ColumnList<StoredEvaluation>() + ") VALUES(" +
                                    Placeholders(ColumnCount<StoredEvaluation>()) + ")");
    BindRow(insert, e, /*now_ms=*/1);
    ASSERT_TRUE(insert.Run().ok()) << insert.status().ToString();
  }
  {
    sql::Statement q(*db_, "SELECT status, typeof(status), detail, hex(detail_proto), created_ms, i0, bat_ah "
                           "FROM evaluations");
    ASSERT_TRUE(q.Step());
    EXPECT_EQ(q.ColumnInt(0), 3) << "EVALUATION_STATUS_DP_INFEASIBLE";
    EXPECT_EQ(q.ColumnText(1), "integer");
    EXPECT_EQ(q.ColumnText(2), "");
    EXPECT_EQ(q.ColumnText(3), "0001");
    EXPECT_EQ(q.ColumnInt64(4), 42);
    EXPECT_EQ(q.ColumnDouble(5), 3.25);
    EXPECT_EQ(q.ColumnDouble(6), 0.625);
  }
  {
    sql::Statement q(*db_, "SELECT " + ColumnList<StoredEvaluation>() + " FROM evaluations");
    ASSERT_TRUE(q.Step());
    const StoredEvaluation back = ReadRow<StoredEvaluation>(q);
    EXPECT_EQ(back.key, "k");
    EXPECT_EQ(back.design, e.design);
    EXPECT_EQ(back.status, StoredEvaluationStatus::kDpInfeasible);
    EXPECT_EQ(back.objective, std::numeric_limits<double>::infinity());
    EXPECT_EQ(back.fuel_g, 1e-300);
    EXPECT_EQ(back.detail, e.detail);
    EXPECT_EQ(back.legacy_detail_json, "");
    EXPECT_EQ(back.created_ms, 42);
  }

  const StoredCycle cycle{"hill", "uploaded", "t,v\n0,0\n", "h", 0};
  {
    sql::Statement insert(*db_, "INSERT INTO cycles(" + ColumnList<StoredCycle>() + ") VALUES(" +
                                    Placeholders(ColumnCount<StoredCycle>()) + ")");
    BindRow(insert, cycle, /*now_ms=*/1700000000999);
    ASSERT_TRUE(insert.Run().ok()) << insert.status().ToString();
  }
  sql::Statement q(*db_, "SELECT " + ColumnList<StoredCycle>() + " FROM cycles");
  ASSERT_TRUE(q.Step());
  const StoredCycle back = ReadRow<StoredCycle>(q);
  EXPECT_EQ(back.name, "hill");
  EXPECT_EQ(back.source, "uploaded");
  EXPECT_EQ(back.csv, "t,v\n0,0\n");
  EXPECT_EQ(back.content_hash, "h");
  EXPECT_EQ(back.created_ms, 1700000000999);
}

TEST_F(StoreRowsTest, AnyStoredNumberReadsBackAsThatNumber) {
  CreateDatabase();
  Exec("INSERT INTO studies(id, spec, state, phase, iteration, planned, done, cache_hits, computed, infeasible, "
       "failed, has_best, best_key, best_objective, elapsed_s, last_sequence, termination, message, result, "
       "created_ms, finished_ms) VALUES('odd', '', 9, 7, 0, 0, 0, 0, 0, 0, 0, 0, '', 0, 0, 0, 'converged', '', '', "
       "1, 0)");
  sql::Statement q(*db_, "SELECT " + ColumnList<StoredStudy>() + " FROM studies");
  ASSERT_TRUE(q.Step());
  const StoredStudy back = ReadRow<StoredStudy>(q);
  EXPECT_EQ(static_cast<int>(back.state), 9);
  EXPECT_EQ(static_cast<int>(back.phase), 7);
  EXPECT_EQ(back.termination, StoredTermination::kUnspecified) << "no name in lower case";
  EXPECT_EQ(back.request_id, "") << "NULL reads as ''";
  EXPECT_EQ(back.spec, "") << "NULL spec_proto reads as empty bytes";
  EXPECT_EQ(back.owner, "") << "the column's default";
}

// ---- the names of the stored enums ----

TEST(StoredEnumNamesTest, NamesAreTheWiresEnumeratorNames) {
  EXPECT_EQ(StoredStudyStateName(StoredStudyState::kUnspecified), "STUDY_STATE_UNSPECIFIED");
  EXPECT_EQ(StoredStudyStateName(StoredStudyState::kQueued), "STUDY_STATE_QUEUED");
  EXPECT_EQ(StoredStudyStateName(StoredStudyState::kCancelled), "STUDY_STATE_CANCELLED");
  EXPECT_EQ(StoredStudyStateName(static_cast<StoredStudyState>(6)), "");
  EXPECT_EQ(StoredStudyStateName(static_cast<StoredStudyState>(-1)), "");
  EXPECT_EQ(StoredStudyPhaseName(StoredStudyPhase::kFinalCheck), "STUDY_PHASE_FINAL_CHECK");
  EXPECT_EQ(StoredStudyPhaseName(StoredStudyPhase::kDoe), "STUDY_PHASE_DOE");
  EXPECT_EQ(StoredTerminationName(StoredTermination::kNoFeasiblePoint), "STUDY_TERMINATION_NO_FEASIBLE_POINT");
  EXPECT_EQ(StoredTerminationName(StoredTermination::kOptimizerFailed), "STUDY_TERMINATION_OPTIMIZER_FAILED");
  EXPECT_EQ(StoredTerminationName(StoredTermination::kNoImprovement), "STUDY_TERMINATION_NO_IMPROVEMENT");
  EXPECT_EQ(StoredTerminationName(static_cast<StoredTermination>(10)), "");
  EXPECT_EQ(StoredEvaluationStatusName(StoredEvaluationStatus::kPerformanceInfeasible),
            "EVALUATION_STATUS_PERFORMANCE_INFEASIBLE");
  EXPECT_EQ(StoredEvaluationStatusName(StoredEvaluationStatus::kFailed), "EVALUATION_STATUS_FAILED");
}

TEST(StoredEnumNamesTest, ParseTakesExactlyTheNames) {
  EXPECT_EQ(ParseStoredStudyState("STUDY_STATE_RUNNING"), StoredStudyState::kRunning);
  EXPECT_EQ(ParseStoredStudyState("STUDY_STATE_UNSPECIFIED"), StoredStudyState::kUnspecified);
  EXPECT_EQ(ParseStoredStudyState("RUNNING"), std::nullopt);
  EXPECT_EQ(ParseStoredStudyState(""), std::nullopt);
  EXPECT_EQ(ParseStoredStudyPhase("STUDY_PHASE_BASELINE"), StoredStudyPhase::kBaseline);
  EXPECT_EQ(ParseStoredStudyPhase("study_phase_baseline"), std::nullopt);
  EXPECT_EQ(ParseStoredTermination("STUDY_TERMINATION_DOE_ONLY"), StoredTermination::kDoeOnly);
  EXPECT_EQ(ParseStoredTermination("DOE_ONLY"), std::nullopt) << "the short names are the codec's";
  EXPECT_EQ(ParseStoredEvaluationStatus("EVALUATION_STATUS_OPTIMAL"), StoredEvaluationStatus::kOptimal);
  EXPECT_EQ(ParseStoredEvaluationStatus("EVALUATION_STATUS_OPTIMAL "), std::nullopt);
}

TEST(TerminationTextTest, WritesTheNameAndReadsTheShortNamesOfSchemaOne) {
  EXPECT_EQ(TerminationText(StoredTermination::kStalled), "STUDY_TERMINATION_STALLED");
  EXPECT_EQ(TerminationText(StoredTermination::kCancelled), "STUDY_TERMINATION_CANCELLED");
  EXPECT_EQ(TerminationText(StoredTermination::kUnspecified), "");
  EXPECT_EQ(TerminationFromText("STUDY_TERMINATION_CONVERGED"), StoredTermination::kConverged);
  EXPECT_EQ(TerminationFromText("CONVERGED"), StoredTermination::kConverged);
  EXPECT_EQ(TerminationFromText("EVALUATION_LIMIT"), StoredTermination::kEvaluationLimit);
  EXPECT_EQ(TerminationFromText("STUDY_TERMINATION_UNSPECIFIED"), StoredTermination::kUnspecified);
  EXPECT_EQ(TerminationFromText(""), StoredTermination::kUnspecified);
  EXPECT_EQ(TerminationFromText("FAILED"), StoredTermination::kUnspecified)
      << "v1 wrote FAILED for a study that never ran";
  EXPECT_EQ(TerminationFromText("converged"), StoredTermination::kUnspecified);
}

}  // namespace
}  // namespace hevsize::server
