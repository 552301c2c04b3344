// Copyright 2026 The hevsize Authors.
//
// Scale-out end to end (server/evaluation/remote_evaluator.cc, the coordinator;
// docs/design/scale-out.md): a coordinator (hevsize-server --evaluators
// ipv4:127.0.0.1:A,127.0.0.1:B) and two evaluator processes (--role
// evaluator) on free loopback ports, against a single-process server as the
// reference:
//   * a study runs with evaluations on both evaluators (counted in their
//     metrics) and its result -- optimum, evaluation order, every point --
//     and its stored rows equal the single-process run bit for bit (every
//     column but the timings); EvaluateDesign goes remote too;
//   * SIGKILL of one evaluator mid-study loses nothing: the study finishes
//     with the same result;
//   * SIGKILL of both mid-study: the coordinator falls back to local work,
//     says so in its log and metrics, and the result is the same;
//   * an evaluator of another model version (its fingerprint perturbed with
//     the test seam HEVSIZE_TEST_FINGERPRINT_SALT) is refused: it computes
//     nothing that is used, and the coordinator says so.
// Kept robust on 2 loaded cores and under TSAN: generous deadlines, polling
// with timeouts; the kill tests run the evaluators on the portable DP kernel
// (HEVSIZE_DP_KERNEL=scalar, bit-identical, several times slower) and a
// finer grid -- under TSAN, which is slow enough by itself, neither -- so
// that the kill lands while the study runs (asserted).
#include "server/evaluation/remote_evaluator.h"

#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "google/protobuf/descriptor.h"
#include "google/protobuf/message.h"
#include "google/protobuf/reflection.h"
#include "server/store/store.h"
#include "tests/server/server_process.h"
#include "tests/test_support.h"

namespace hevsize::testing {
namespace {

using ::testing::HasSubstr;
namespace v1 = hevsize::v1;
using Stub = v1::SizingService::Stub;

// Clears, recursively, the fields that are wall-clock timings; everything
// else must be equal bit for bit.
void ClearTimings(google::protobuf::Message* m) {
  const google::protobuf::Descriptor* d = m->GetDescriptor();
  const google::protobuf::Reflection* r = m->GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const google::protobuf::FieldDescriptor* f = d->field(i);
    if (f->cpp_type() == google::protobuf::FieldDescriptor::CPPTYPE_MESSAGE) {
      if (f->is_repeated()) {
        for (int k = 0; k < r->FieldSize(*m, f); ++k) ClearTimings(r->MutableRepeatedMessage(m, f, k));
      } else if (r->HasField(*m, f)) {
        ClearTimings(r->MutableMessage(m, f));
      }
      continue;
    }
    const std::string& n = f->name();
    if (n == "compute_s" || n == "wall_s" || n == "elapsed_s" || n == "remaining_s" || n == "created_unix_s" ||
        n == "finished_unix_s") {
      r->ClearField(m, f);
    }
  }
}

template <class M>
std::string Untimed(M m) {
  ClearTimings(&m);
  std::string out;
  google::protobuf::io::StringOutputStream stream(&out);
  google::protobuf::io::CodedOutputStream coded(&stream);
  coded.SetSerializationDeterministic(true);
  m.SerializeToCodedStream(&coded);
  coded.Trim();
  return out;
}

// What a finished study left: its result and its stored evaluations (via
// the API, in ordinal order), timings cleared.
struct StudyRun {
  v1::Study study;
  std::vector<std::string> evaluations;
};

v1::StudySpec BitForBitSpec() { return SmallSpec(); }

// ThreadSanitizer (deploy/test.sh's TSAN stage) makes every DP 5-15x
// slower by itself: SmallSpec is then slow enough for a kill to land
// mid-study, and the finer grid and the portable kernel below would take
// beyond the deadlines.
#if defined(__SANITIZE_THREAD__)
constexpr bool kUnderTsan = true;
#else
constexpr bool kUnderTsan = false;
#endif

// A few times more work per DP than SmallSpec (finer grid), so that a kill
// lands mid-study (SmallSpec itself under TSAN).
v1::StudySpec SlowSpec() {
  v1::StudySpec spec = SmallSpec();
  if (kUnderTsan) return spec;
  spec.mutable_dp()->set_soc_step(0.001);
  spec.mutable_dp()->set_torque_controls(151);
  return spec;
}

// The evaluators' environment of the kill tests: the portable DP kernel
// (bit-identical, several times slower), not under TSAN.
std::vector<std::string> SlowEvaluatorEnv() {
  if (kUnderTsan) return {};
  return {"HEVSIZE_DP_KERNEL=scalar"};
}

std::string Submit(Stub* stub, const v1::StudySpec& spec) {
  v1::SubmitStudyRequest req;
  *req.mutable_spec() = spec;
  req.set_request_id("scale-out");
  v1::Study study;
  const grpc::Status s = stub->SubmitStudy(Deadline().get(), req, &study);
  EXPECT_TRUE(s.ok()) << s.error_message();
  return study.id();
}

StudyRun Finish(Stub* stub, const std::string& id) {
  StudyRun run;
  run.study = WaitFinished(stub, id, 600);
  run.study.clear_id();
  for (const v1::DesignEvaluation& e : ListStudyEvaluations(stub, id)) run.evaluations.push_back(Untimed(e));
  return run;
}

// Every stored evaluation row of a database, by key, without its timings
// (compute_s, created_ms): key, fingerprint, design bits, status, message,
// objective, fuel, detail bytes.
std::vector<std::string> StoredRows(const std::string& db) {
  auto store = server::Store::Open(db);
  EXPECT_TRUE(store.ok()) << store.status().ToString();
  std::vector<std::string> rows;
  if (!store.ok()) return rows;
  std::string token;
  do {
    auto page = (*store)->ListEvaluations({.page_size = 1000, .page_token = token});
    EXPECT_TRUE(page.ok()) << page.status().ToString();
    if (!page.ok()) break;
    for (const server::StoredEvaluation& e : page->first) {
      std::string row =
          e.key + "|" + e.fingerprint + "|" + std::to_string(static_cast<int>(e.status)) + "|" + e.message + "|";
      auto bits = [](double v) {
        std::uint64_t b;
        std::memcpy(&b, &v, sizeof b);
        return std::to_string(b) + ",";
      };
      for (double v : e.design.ToArray()) row += bits(v);
      row += bits(e.objective) + bits(e.fuel_g) + "|" + e.detail;
      rows.push_back(row);
    }
    token = page->second;
  } while (!token.empty());
  std::sort(rows.begin(), rows.end());
  return rows;
}

// The single-process reference: a server with --workers 2 runs `spec`.
struct Reference {
  StudyRun run;
  std::vector<std::string> rows;
};
Reference RunReference(const v1::StudySpec& spec) {
  ServerProcess server(MakeTempDir(), {"--workers", "2"});
  Reference ref;
  if (!server.Start()) {
    ADD_FAILURE() << server.log();
    return ref;
  }
  EXPECT_TRUE(PutShortCycle(server.stub()).ok());
  ref.run = Finish(server.stub(), Submit(server.stub(), spec));
  server.Stop();
  ref.rows = StoredRows(server.db_path());
  return ref;
}

void ExpectSameRun(const StudyRun& got, const Reference& ref) {
  EXPECT_EQ(got.study.state(), v1::STUDY_STATE_SUCCEEDED) << got.study.message();
  EXPECT_EQ(Untimed(got.study), Untimed(ref.run.study));
  EXPECT_EQ(got.study.optimum().l_per_100km(), ref.run.study.optimum().l_per_100km());
  ASSERT_EQ(got.evaluations.size(), ref.run.evaluations.size());
  for (size_t i = 0; i < got.evaluations.size(); ++i) EXPECT_EQ(got.evaluations[i], ref.run.evaluations[i]) << i;
}

class Evaluator {
 public:
  explicit Evaluator(std::vector<std::string> env = {})
      : process_(MakeTempDir(), {"--role", "evaluator", "--workers", "2", "--metrics-listen", "127.0.0.1:0"},
                 std::move(env)) {}
  bool Start() {
    if (!process_.Start()) return false;
    metrics_port_ = MetricsPortFromLog(process_.log());
    return metrics_port_ > 0;
  }
  double Served() { return MetricSum(ScrapeMetrics(metrics_port_), "hevsize_evaluator_evaluations_total{"); }
  double Refused(const std::string& reason) {
    return MetricSample(ScrapeMetrics(metrics_port_), R"(hevsize_evaluator_refused_total{reason=")" + reason + "\"}");
  }
  ServerProcess& process() { return process_; }

 private:
  ServerProcess process_;
  int metrics_port_ = 0;
};

class ScaleOutTest : public ::testing::Test {
 protected:
  // Starts the evaluators (each with `env`) and the coordinator over them.
  void StartAll(std::vector<std::vector<std::string>> envs) {
    std::string target = "ipv4:";
    for (auto& env : envs) {
      evaluators_.push_back(std::make_unique<Evaluator>(env));
      ASSERT_TRUE(evaluators_.back()->Start()) << evaluators_.back()->process().log();
      if (evaluators_.size() > 1) target.append(",");  // appends: GCC 12 warns (-Wrestrict) on "," + string
      target.append(evaluators_.back()->process().address());
    }
    coordinator_ = std::make_unique<ServerProcess>(
        MakeTempDir(), std::vector<std::string>{"--workers", "1", "--evaluators", target, "--evaluator-concurrency",
                                                "4", "--metrics-listen", "127.0.0.1:0", "--log-level", "debug"});
    ASSERT_TRUE(coordinator_->Start()) << coordinator_->log();
    coordinator_metrics_ = MetricsPortFromLog(coordinator_->log());
    ASSERT_GT(coordinator_metrics_, 0);
    ASSERT_TRUE(PutShortCycle(coordinator_->stub()).ok());
  }
  double Remote(const std::string& outcome) {
    return MetricSample(ScrapeMetrics(coordinator_metrics_),
                        R"(hevsize_remote_evaluations_total{outcome=")" + outcome + "\"}");
  }
  bool Running(const std::string& id) {
    v1::GetStudyRequest req;
    req.set_id(id);
    v1::Study s;
    return coordinator_->stub()->GetStudy(Deadline().get(), req, &s).ok() && s.state() < v1::STUDY_STATE_SUCCEEDED;
  }

  std::vector<std::unique_ptr<Evaluator>> evaluators_;
  std::unique_ptr<ServerProcess> coordinator_;
  int coordinator_metrics_ = 0;
};

TEST_F(ScaleOutTest, AStudyOnTwoEvaluatorsEqualsTheSingleProcessRunBitForBit) {
  const Reference ref = RunReference(BitForBitSpec());
  ASSERT_GT(ref.run.study.progress().computed(), 10);
  StartAll({{}, {}});
  const StudyRun run = Finish(coordinator_->stub(), Submit(coordinator_->stub(), BitForBitSpec()));
  ExpectSameRun(run, ref);
  // Every DP run of the study was computed by an evaluator, on both.
  const double a = evaluators_[0]->Served(), b = evaluators_[1]->Served();
  EXPECT_GT(a, 0);
  EXPECT_GT(b, 0);
  EXPECT_EQ(a + b, ref.run.study.progress().computed());
  EXPECT_EQ(Remote("remote"), a + b);
  EXPECT_EQ(Remote("fallback"), 0);
  EXPECT_EQ(Remote("refused"), 0);

  // EvaluateDesign's miss goes remote too, and answers as a local one.
  v1::EvaluateDesignRequest req;
  *req.mutable_design() = BaselineDesignProto();
  req.mutable_design()->set_i0(3.7);
  req.add_cycles()->set_name("short");
  v1::DesignEvaluation remote;
  ASSERT_TRUE(coordinator_->stub()->EvaluateDesign(Deadline(120).get(), req, &remote).ok());
  EXPECT_EQ(Remote("remote"), a + b + 1);
  ServerProcess local(MakeTempDir(), {"--workers", "1"});
  ASSERT_TRUE(local.Start()) << local.log();
  ASSERT_TRUE(PutShortCycle(local.stub()).ok());
  v1::DesignEvaluation expected;
  ASSERT_TRUE(local.stub()->EvaluateDesign(Deadline(120).get(), req, &expected).ok());
  EXPECT_EQ(Untimed(remote), Untimed(expected));

  coordinator_->Stop();
  EXPECT_EQ(StoredRows(coordinator_->db_path()).size(), ref.rows.size() + 1);
  // The study's rows (all but EvaluateDesign's) equal the reference's.
  std::vector<std::string> rows = StoredRows(coordinator_->db_path());
  for (const std::string& r : ref.rows) EXPECT_NE(std::find(rows.begin(), rows.end(), r), rows.end());
  EXPECT_THAT(coordinator_->log(), HasSubstr("computed_remotely="));
}

TEST_F(ScaleOutTest, KillingOneEvaluatorMidStudyLosesNothing) {
  const Reference ref = RunReference(SlowSpec());
  StartAll({SlowEvaluatorEnv(), SlowEvaluatorEnv()});
  const std::string id = Submit(coordinator_->stub(), SlowSpec());
  ASSERT_TRUE(WaitUntil([&] { return evaluators_[0]->Served() >= 2; }, 300));
  ASSERT_TRUE(Running(id)) << "the study finished before the kill; make SlowSpec slower";
  evaluators_[0]->process().Kill();
  const StudyRun run = Finish(coordinator_->stub(), id);
  ExpectSameRun(run, ref);
  EXPECT_GT(evaluators_[1]->Served(), 0);
  coordinator_->Stop();
  EXPECT_EQ(StoredRows(coordinator_->db_path()), ref.rows);
}

TEST_F(ScaleOutTest, KillingBothEvaluatorsFallsBackToLocalWork) {
  const Reference ref = RunReference(SlowSpec());
  StartAll({SlowEvaluatorEnv(), SlowEvaluatorEnv()});
  const std::string id = Submit(coordinator_->stub(), SlowSpec());
  ASSERT_TRUE(WaitUntil([&] { return evaluators_[0]->Served() + evaluators_[1]->Served() >= 3; }, 300));
  ASSERT_TRUE(Running(id)) << "the study finished before the kill; make SlowSpec slower";
  evaluators_[0]->process().Kill();
  evaluators_[1]->process().Kill();
  const StudyRun run = Finish(coordinator_->stub(), id);
  ExpectSameRun(run, ref);
  EXPECT_GT(Remote("fallback"), 0);
  EXPECT_GT(Remote("remote"), 0);
  EXPECT_THAT(coordinator_->log(), HasSubstr("no evaluator answers; evaluating locally until one does"));
  coordinator_->Stop();
  EXPECT_EQ(StoredRows(coordinator_->db_path()), ref.rows);
}

TEST_F(ScaleOutTest, AnEvaluatorOfAnotherModelVersionIsRefusedAndNeverMixedIn) {
  const Reference ref = RunReference(BitForBitSpec());
  StartAll({{}, {"HEVSIZE_TEST_FINGERPRINT_SALT=another-build"}});
  const StudyRun run = Finish(coordinator_->stub(), Submit(coordinator_->stub(), BitForBitSpec()));
  ExpectSameRun(run, ref);
  EXPECT_EQ(evaluators_[1]->Served(), 0);
  EXPECT_GT(evaluators_[1]->Refused("fingerprint"), 0);
  // Every DP run: by the good evaluator, or (when round_robin picked the
  // foreign one 16 times in a row for a design, improbable) locally.
  EXPECT_GT(evaluators_[0]->Served(), 0);
  EXPECT_EQ(evaluators_[0]->Served() + Remote("fallback"), ref.run.study.progress().computed()) << coordinator_->log();
  EXPECT_EQ(Remote("remote"), evaluators_[0]->Served());
  EXPECT_EQ(Remote("refused"), evaluators_[1]->Refused("fingerprint"));
  EXPECT_THAT(coordinator_->log(), HasSubstr("an evaluator of another model version was refused; trying another"));
  EXPECT_THAT(coordinator_->log(), HasSubstr(evaluators_[1]->process().address()));
  coordinator_->Stop();
  EXPECT_EQ(StoredRows(coordinator_->db_path()), ref.rows);
}

}  // namespace
}  // namespace hevsize::testing
