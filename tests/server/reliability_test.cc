// Copyright 2026 The hevsize Authors.
//
// Reliability tests of hevsize-server (service-design.md, "Reliability tests
// worth copying"), each over the real binary on 127.0.0.1 with its own
// database in a fresh temporary directory:
//
//   1. crash replay: SIGKILL at random points of a study (fixed seeds),
//      restart on the same database; the result is bit-identical to an
//      uninterrupted run, no event is lost or repeated, no finished
//      evaluation is computed twice, and the file passes integrity_check;
//      plus a kill aimed at the window between the compute log and the
//      commit of an evaluation (see the regression notes there);
//   2. damaged storage: garbage, a newer schema, read-only files and
//      directories, an impossible path: a clear error, a non-zero exit, and
//      the file left untouched;
//   3. concurrency: 16 clients sharing design points; every shared point is
//      computed once, no "database is locked";
//   4. a full queue answers RESOURCE_EXHAUSTED;
//   5. SIGTERM during a study: exit 0, and the study resumes on restart;
//   6. a watch stream resumed across a server crash: every event once, in order;
//   7. storage faults mid-study: a full disk (a 16 MiB tmpfs) pauses
//      the study visibly and it resumes when space returns; the database file
//      deleted or replaced: NOT_SERVING, a loud log line, the study FAILED;
//      the store made read-only (ext4 forced read-only): the study FAILED,
//      SubmitStudy refused in plain words, nothing committed lost.
//
// Every loop is bounded in count and time; all traffic goes to 127.0.0.1.
// Measured numbers are printed as "[measure] ..." lines.
#include <dirent.h>
#include <fcntl.h>
#include <grp.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <latch>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "grpc/health/v1/health.grpc.pb.h"
#include "server/store/store.h"
#include "tests/server/server_process.h"
#include "tests/test_support.h"

namespace hevsize::testing {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
namespace v1 = hevsize::v1;
using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// ---------------------------------------------------------------------------
// Files and processes
// ---------------------------------------------------------------------------

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void WriteFile(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

bool Exists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

// Modification time in nanoseconds (0 if absent).
std::int64_t MtimeNs(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return 0;
  return static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
}

std::vector<std::string> ReadLines(const std::string& path) {
  std::vector<std::string> lines;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty()) lines.push_back(line);
  }
  return lines;
}

// Keys that occur more than once, with their counts.
std::map<std::string, int> Duplicates(const std::vector<std::string>& keys) {
  std::map<std::string, int> count, dup;
  for (const std::string& k : keys) ++count[k];
  for (const auto& [k, n] : count) {
    if (n > 1) dup[k] = n;
  }
  return dup;
}

std::string Describe(const std::map<std::string, int>& dup) {
  std::string s;
  for (const auto& [k, n] : dup) s += "\n  " + k + " x" + std::to_string(n);
  return s;
}

// The pid of the hevsize-server child of this process whose --db is `db`
// (ServerProcess does not expose its pid; only our own children are looked
// at). -1 if none.
pid_t FindServerPid(const std::string& db) {
  const pid_t self = ::getpid();
  pid_t found = -1;
  DIR* proc = ::opendir("/proc");
  if (proc == nullptr) return -1;
  while (dirent* e = ::readdir(proc)) {
    const pid_t pid = static_cast<pid_t>(std::atoi(e->d_name));
    if (pid <= 0) continue;
    const std::string stat = ReadFile("/proc/" + std::to_string(pid) + "/stat");
    const size_t paren = stat.rfind(')');
    if (paren == std::string::npos) continue;
    std::istringstream rest(stat.substr(paren + 1));
    std::string state;
    pid_t ppid = 0;
    rest >> state >> ppid;
    if (ppid != self) continue;
    std::string cmdline = ReadFile("/proc/" + std::to_string(pid) + "/cmdline");
    std::replace(cmdline.begin(), cmdline.end(), '\0', ' ');
    if (cmdline.find(ServerProcess::Binary()) != std::string::npos &&
        cmdline.find(" " + db + " ") != std::string::npos) {
      found = pid;
      break;
    }
  }
  ::closedir(proc);
  return found;
}

// Runs hevsize-server with `args` (after the binary), stdout and stderr to
// `log`, optionally as `uid` (a test running as root drops to an
// unprivileged user to see permissions enforced). Waits at most
// `timeout_ms`; on timeout kills it and returns -2. Else the exit code
// (128 + signal when killed by one).
// Runs `binary` (default: the built server) once with `args`, stdout and
// stderr to `log`, as `uid` when >= 0; returns its exit code, -2 when it was
// still running after `timeout_ms` (then killed), -3 when it could not start,
// 126 when it could not drop to `uid`.
int RunServerOnce(const std::vector<std::string>& args, const std::string& log, int timeout_ms, int uid = -1,
                  const std::string& binary = "") {
  std::vector<std::string> all = {binary.empty() ? ServerProcess::Binary() : binary};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) return -3;
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    if (uid >= 0) {
      if (::setgroups(0, nullptr) != 0 || ::setgid(uid) != 0 || ::setuid(uid) != 0) ::_exit(126);
    }
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(fd);
  if (pid < 0) return -3;
  const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
  while (Clock::now() < deadline) {
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return -2;
}

// ---------------------------------------------------------------------------
// RPC helpers (each bounded by a deadline)
// ---------------------------------------------------------------------------

using Stub = v1::SizingService::Stub;

grpc::Status SubmitStudy(Stub* stub, const v1::StudySpec& spec, const std::string& request_id, v1::Study* study) {
  v1::SubmitStudyRequest req;
  *req.mutable_spec() = spec;
  req.set_request_id(request_id);
  return stub->SubmitStudy(Deadline().get(), req, study);
}

std::optional<v1::Study> GetStudy(Stub* stub, const std::string& id, grpc::Status* status = nullptr) {
  v1::GetStudyRequest req;
  req.set_id(id);
  v1::Study study;
  const grpc::Status s = stub->GetStudy(Deadline(10).get(), req, &study);
  if (status != nullptr) *status = s;
  if (!s.ok()) return std::nullopt;
  return study;
}

bool IsFinished(const v1::Study& s) { return s.state() >= v1::STUDY_STATE_SUCCEEDED; }

// The events of a study with sequence > after, until the stream ends
// (the study finished) or `stop` says so. `status` receives the stream's end.
std::vector<v1::StudyEvent> Watch(Stub* stub, const std::string& id, std::int64_t after, grpc::Status* status,
                                  double timeout_s = 120) {
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(static_cast<int>(timeout_s * 1000)));
  v1::WatchStudyRequest req;
  req.set_id(id);
  req.set_after_sequence(after);
  auto reader = stub->WatchStudy(&ctx, req);
  std::vector<v1::StudyEvent> out;
  v1::StudyEvent e;
  while (out.size() < 100000 && reader->Read(&e)) out.push_back(e);
  *status = reader->Finish();
  return out;
}

// What must be identical between an uninterrupted and a replayed run: the
// sequence, type and message of an event, its evaluation's key and value,
// and the engine's progress figures (not the cache/compute counters nor the
// timings, which depend on what the cache held).
std::string EventSignature(const v1::StudyEvent& e) {
  std::ostringstream o;
  o.precision(17);
  o << e.sequence() << " type=" << e.type() << " state=" << e.state() << " msg=\"" << e.message() << "\""
    << " phase=" << e.progress().phase() << " it=" << e.progress().iteration() << " done=" << e.progress().done()
    << " planned=" << e.progress().planned() << " has_best=" << e.progress().has_best()
    << " best=" << e.progress().best_l_per_100km();
  if (e.type() == v1::StudyEvent::TYPE_EVALUATION) {
    o << " key=" << e.evaluation().key() << " status=" << e.evaluation().status()
      << " l=" << e.evaluation().l_per_100km() << " fuel=" << e.evaluation().fuel_g();
  }
  return o.str();
}

void ExpectSameDesign(const v1::DesignVariables& a, const v1::DesignVariables& b, const std::string& what) {
  EXPECT_EQ(a.mot_tor(), b.mot_tor()) << what;
  EXPECT_EQ(a.mot_spd(), b.mot_spd()) << what;
  EXPECT_EQ(a.motorp(), b.motorp()) << what;
  EXPECT_EQ(a.vdscale(), b.vdscale()) << what;
  EXPECT_EQ(a.sscale(), b.sscale()) << what;
  EXPECT_EQ(a.bat_num(), b.bat_num()) << what;
  EXPECT_EQ(a.bat_ah(), b.bat_ah()) << what;
  EXPECT_EQ(a.i0(), b.i0()) << what;
}

void ExpectIntegrityOk(const std::string& db) {
  auto store = hevsize::server::Store::Open(db);
  ASSERT_THAT(store, IsOk());
  auto ok = (*store)->IntegrityCheck();
  ASSERT_THAT(ok, IsOk());
  EXPECT_TRUE(*ok) << db << ": PRAGMA integrity_check is not ok";
}

// ---------------------------------------------------------------------------
// The reference: SmallSpec() run once, uninterrupted, on a fresh server
// ---------------------------------------------------------------------------

struct Reference {
  bool ok = false;
  v1::DesignVariables optimum;
  double optimum_l = 0;
  std::vector<std::string> keys;                 // ListEvaluations, ordinal order
  std::vector<v1::DesignEvaluation> evaluations;  // same
  std::vector<std::string> events;               // EventSignature, sequence order
  std::set<std::string> computed;                // the compute log
  int done = 0;
  double runtime_s = 0;
};

const Reference& Ref() {
  static const Reference ref = [] {
    Reference r;
    const std::string dir = MakeTempDir();
    ServerProcess server(dir, {"--workers", "2"}, {"HEVSIZE_COMPUTE_LOG=" + dir + "/computed.log"});
    if (!server.Start()) {
      ADD_FAILURE() << "reference server did not start: " << server.log();
      return r;
    }
    if (!PutShortCycle(server.stub()).ok()) return r;
    v1::Study study;
    const auto t0 = Clock::now();
    const grpc::Status s = SubmitStudy(server.stub(), SmallSpec(), "reference", &study);
    if (!s.ok()) {
      ADD_FAILURE() << s.error_message();
      return r;
    }
    const v1::Study f = WaitFinished(server.stub(), study.id());
    r.runtime_s = SecondsSince(t0);
    if (f.state() != v1::STUDY_STATE_SUCCEEDED) {
      ADD_FAILURE() << "reference study: " << f.state() << " " << f.message();
      return r;
    }
    r.optimum = f.optimum().design();
    r.optimum_l = f.optimum().l_per_100km();
    r.done = f.progress().done();
    r.evaluations = ListStudyEvaluations(server.stub(), study.id());
    for (const v1::DesignEvaluation& e : r.evaluations) r.keys.push_back(e.key());
    grpc::Status ws;
    for (const v1::StudyEvent& e : Watch(server.stub(), study.id(), 0, &ws)) r.events.push_back(EventSignature(e));
    EXPECT_THAT(ws, IsOk());
    EXPECT_EQ(server.Stop(), 0);
    const std::vector<std::string> log = ReadLines(dir + "/computed.log");
    r.computed.insert(log.begin(), log.end());
    EXPECT_EQ(log.size(), r.computed.size()) << "the uninterrupted reference computed a key twice";
    r.ok = f.optimum().has_design() && !r.keys.empty() && !r.events.empty() && r.done >= 4;
    std::cout << "[measure] reference: done=" << r.done << " evaluations=" << r.keys.size()
              << " events=" << r.events.size() << " computed=" << log.size() << " study_s=" << r.runtime_s
              << " optimum_l_per_100km=" << r.optimum_l << "\n";
    return r;
  }();
  return ref;
}

// Asserts everything a finished replayed study shares with the reference.
void ExpectMatchesReference(Stub* stub, const v1::Study& f, const std::string& what) {
  const Reference& ref = Ref();
  ASSERT_EQ(f.state(), v1::STUDY_STATE_SUCCEEDED) << what << ": " << f.message();
  ExpectSameDesign(f.optimum().design(), ref.optimum, what + ": optimum design");
  EXPECT_EQ(f.optimum().l_per_100km(), ref.optimum_l) << what;
  EXPECT_EQ(f.progress().done(), ref.done) << what;

  std::vector<std::string> keys;
  for (const v1::DesignEvaluation& e : ListStudyEvaluations(stub, f.id())) keys.push_back(e.key());
  EXPECT_EQ(keys, ref.keys) << what << ": ListEvaluations keys differ from the reference";

  grpc::Status ws;
  const std::vector<v1::StudyEvent> events = Watch(stub, f.id(), 0, &ws);
  EXPECT_THAT(ws, IsOk()) << what;
  ASSERT_EQ(events.size(), ref.events.size()) << what << ": event count";
  for (size_t i = 0; i < events.size(); ++i) {
    EXPECT_EQ(events[i].sequence(), static_cast<std::int64_t>(i + 1)) << what << ": event " << i;
    EXPECT_EQ(EventSignature(events[i]), ref.events[i]) << what << ": event " << i;
  }
  EXPECT_EQ(f.progress().last_sequence(), static_cast<std::int64_t>(ref.events.size())) << what;
}

// ---------------------------------------------------------------------------
// 1. Crash replay
// ---------------------------------------------------------------------------

struct KillPoint {
  std::string how;  // "done>=T" or "after D ms"
  int done_seen = -1;
  int state_seen = 0;
  int log_lines = 0;               // compute-log lines when the server died
  std::set<std::string> durable;   // of the reference's computed keys, those stored when it died
  int logged_not_durable = 0;      // logged as computed, but not in the store
};

// Of `keys`, those stored in the database `db` of a dead server: read from a
// copy of db and its WAL so that the original is left as the crash left it.
std::set<std::string> DurableKeys(const std::string& db, const std::set<std::string>& keys) {
  std::set<std::string> out;
  const std::string copy = MakeTempDir() + "/copy.sqlite";
  WriteFile(copy, ReadFile(db));
  if (Exists(db + "-wal")) WriteFile(copy + "-wal", ReadFile(db + "-wal"));
  auto store = hevsize::server::Store::Open(copy);
  if (!store.ok()) {
    ADD_FAILURE() << "the crashed database does not open: " << store.status().ToString();
    return out;
  }
  const std::vector<std::string> list(keys.begin(), keys.end());
  auto rows = (*store)->GetEvaluations(list);
  if (!rows.ok()) {
    ADD_FAILURE() << rows.status().ToString();
    return out;
  }
  for (size_t i = 0; i < list.size(); ++i) {
    if ((*rows)[i].has_value()) out.insert(list[i]);
  }
  return out;
}

TEST(CrashReplay, SigkillAtRandomPointsReplaysToTheIdenticalResult) {
  const Reference& ref = Ref();
  ASSERT_TRUE(ref.ok);
  const unsigned seeds[] = {11, 23, 37, 41, 59, 73, 89, 97};
  const auto t_all = Clock::now();
  int seeds_killed_mid_study = 0;
  for (const unsigned seed : seeds) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const auto t0 = Clock::now();
    std::mt19937 rng(seed);
    const std::string dir = MakeTempDir();
    const std::string compute_log = dir + "/computed.log";
    // Each SIGKILL is an unclean stop like a crash: with the default
    // --max-study-restarts 2 the third start would fail the study
    // (CrashLoop tests that); here the replay itself is under test.
    ServerProcess server(dir, {"--workers", "2", "--max-study-restarts", "1000"},
                         {"HEVSIZE_COMPUTE_LOG=" + compute_log});
    ASSERT_TRUE(server.Start()) << server.log();
    ASSERT_THAT(PutShortCycle(server.stub()), IsOk());
    v1::Study study;
    const grpc::Status submitted = SubmitStudy(server.stub(), SmallSpec(), "crash-" + std::to_string(seed), &study);
    ASSERT_THAT(submitted, IsOk());
    const std::string id = study.id();

    const int kills = 1 + static_cast<int>(rng() % 2);  // some seeds kill twice
    std::vector<KillPoint> points;
    int floor_done = 0;
    for (int k = 0; k < kills; ++k) {
      KillPoint p;
      // The first kill by progress (a DP run takes ~10 ms and the study
      // ~0.3-0.6 s, so a 50-800 ms delay often lands after the end); a
      // second kill by progress or by time.
      const bool by_progress = k == 0 || rng() % 2 == 0;
      const int lo = std::min(floor_done + 1, ref.done - 2);
      const int target = std::uniform_int_distribution<int>(std::max(1, lo), ref.done - 2)(rng);
      const int delay_ms = std::uniform_int_distribution<int>(50, 800)(rng);
      if (by_progress) {
        p.how = "done>=" + std::to_string(target);
        const auto deadline = Clock::now() + std::chrono::seconds(60);
        while (Clock::now() < deadline) {  // tight poll: a DP run takes ~10 ms
          if (auto s = GetStudy(server.stub(), id)) {
            p.done_seen = s->progress().done();
            p.state_seen = s->state();
            if (p.done_seen >= target || IsFinished(*s)) break;
          }
          std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
      } else {
        p.how = "after " + std::to_string(delay_ms) + " ms";
        std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
        if (auto s = GetStudy(server.stub(), id)) {
          p.done_seen = s->progress().done();
          p.state_seen = s->state();
        }
      }
      server.Kill();
      floor_done = std::max(floor_done, p.done_seen);
      // What the crash left durable, read from a copy (the original stays as
      // the server left it, for the restart to recover).
      p.log_lines = static_cast<int>(ReadLines(compute_log).size());
      p.durable = DurableKeys(server.db_path(), ref.computed);
      const std::vector<std::string> logged = ReadLines(compute_log);
      for (const std::string& k : logged) {
        if (!p.durable.count(k)) ++p.logged_not_durable;
      }
      points.push_back(p);
      ASSERT_TRUE(server.Start()) << "restart " << k + 1 << ": " << server.log();
    }
    const v1::Study f = WaitFinished(server.stub(), id);
    ExpectMatchesReference(server.stub(), f, "seed " + std::to_string(seed));
    bool mid_study = false;
    for (const KillPoint& p : points) mid_study = mid_study || (p.state_seen == v1::STUDY_STATE_RUNNING && p.done_seen < ref.done);
    seeds_killed_mid_study += mid_study;

    const std::vector<std::string> log = ReadLines(compute_log);
    // The server's invariant, independent of when the log line is written:
    // an evaluation that was durable when the server died is answered by the
    // cache after the restart, never computed again.
    for (const KillPoint& p : points) {
      for (size_t i = p.log_lines; i < log.size(); ++i) {
        EXPECT_FALSE(p.durable.count(log[i])) << log[i] << " was stored before the kill (" << p.how
                                              << ") and computed again after the restart";
      }
    }
    // Regression (fixed): the compute log once held a key twice after a
    // SIGKILL: EvaluationCache logged the key *before* PutEvaluation made the
    // row durable, so a kill between the two left a logged key with no row,
    // computed and logged again after the restart. Now a key is logged only
    // once its row is durable, so a logged key is a finished one.
    const auto dup = Duplicates(log);
    EXPECT_TRUE(dup.empty()) << "finished evaluations computed twice:" << Describe(dup);
    const std::set<std::string> computed(log.begin(), log.end());
    // Every computed key is one the reference computed (with the log written
    // after the store, a key durable but not yet logged at the kill is never
    // logged: a subset, not equality).
    EXPECT_TRUE(std::includes(ref.computed.begin(), ref.computed.end(), computed.begin(), computed.end()))
        << "a key was computed that the reference never computed";
    const std::string server_log = server.log();
    EXPECT_EQ(server.Stop(), 0) << server_log;
    ExpectIntegrityOk(server.db_path());

    std::ostringstream m;
    m << "[measure] crash seed=" << seed << " kills=" << points.size();
    for (const KillPoint& p : points) {
      m << " [" << p.how << ": done_seen=" << p.done_seen << " state=" << p.state_seen << " log=" << p.log_lines
        << " durable=" << p.durable.size() << " logged_not_durable=" << p.logged_not_durable << "]";
    }
    m << " compute_log=" << log.size() << " distinct=" << computed.size() << " (reference " << ref.computed.size()
      << ") final_progress_computed=" << f.progress().computed() << " cache_hits=" << f.progress().cache_hits()
      << " replays_logged=" << [&] {
           int n = 0;
           for (size_t pos = server_log.find("replaying"); pos != std::string::npos;
                pos = server_log.find("replaying", pos + 1)) {
             ++n;
           }
           return n;
         }()
      << " seconds=" << SecondsSince(t0);
    std::cout << m.str() << "\n";
    if (::testing::Test::HasFailure()) std::cout << server_log << "\n";
  }
  std::cout << "[measure] crash replay total seconds=" << SecondsSince(t_all)
            << " seeds_killed_mid_study=" << seeds_killed_mid_study << "\n";
  EXPECT_GE(seeds_killed_mid_study, 5) << "too few kills landed inside a running study";
}

// The window of the (fixed) bug above, hit on purpose: the server is killed as soon
// as a new key appears in the compute log, i.e. between LogComputation and
// the commit of PutEvaluation. Expected (correct) behaviour: a key in the log
// is a finished, durable evaluation, so the restart never computes a logged
// key again.
TEST(CrashReplay, KillRightAfterAComputeLogLine) {
  const Reference& ref = Ref();
  ASSERT_TRUE(ref.ok);
  int window_hits = 0, duplicated_runs = 0;
  constexpr int kAttempts = 3;
  const int after_lines[kAttempts] = {3, 9, 14};  // during the DOE batch and the optimizer
  for (int attempt = 0; attempt < kAttempts; ++attempt) {
    SCOPED_TRACE("attempt " + std::to_string(attempt));
    const std::string dir = MakeTempDir();
    const std::string compute_log = dir + "/computed.log";
    ServerProcess server(dir, {"--workers", "2"}, {"HEVSIZE_COMPUTE_LOG=" + compute_log});
    ASSERT_TRUE(server.Start()) << server.log();
    ASSERT_THAT(PutShortCycle(server.stub()), IsOk());
    v1::Study study;
    ASSERT_THAT(SubmitStudy(server.stub(), SmallSpec(), "window", &study), IsOk());
    // Count newlines: the log line is written with one fprintf+fflush.
    bool grew = false;
    const auto deadline = Clock::now() + std::chrono::seconds(60);
    for (long polls = 0; polls < 100000000 && Clock::now() < deadline; ++polls) {
      const std::string text = ReadFile(compute_log);
      if (std::count(text.begin(), text.end(), '\n') > after_lines[attempt]) {
        grew = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(50));
    }
    server.Kill();
    ASSERT_TRUE(grew) << "the compute log never reached " << after_lines[attempt] + 1 << " lines";
    const std::vector<std::string> at_kill = ReadLines(compute_log);
    const std::set<std::string> durable = DurableKeys(server.db_path(), ref.computed);
    int not_durable = 0;
    for (const std::string& k : at_kill) not_durable += durable.count(k) == 0;
    window_hits += not_durable > 0;

    ASSERT_TRUE(server.Start()) << server.log();
    const v1::Study f = WaitFinished(server.stub(), study.id());
    ExpectMatchesReference(server.stub(), f, "window attempt " + std::to_string(attempt));
    const std::vector<std::string> log = ReadLines(compute_log);
    for (size_t i = at_kill.size(); i < log.size(); ++i) {
      EXPECT_FALSE(durable.count(log[i])) << log[i] << " was stored before the kill and computed again";
    }
    const auto dup = Duplicates(log);
    duplicated_runs += !dup.empty();
    // BUG: see SigkillAtRandomPointsReplaysToTheIdenticalResult: a key logged
    // but not yet stored when the server died is computed and logged again.
    EXPECT_TRUE(dup.empty()) << not_durable << " logged key(s) were not durable at the kill; computed twice:"
                             << Describe(dup);
    EXPECT_EQ(server.Stop(), 0);
    ExpectIntegrityOk(server.db_path());
    std::cout << "[measure] window attempt=" << attempt << " log_at_kill=" << at_kill.size()
              << " durable_at_kill=" << durable.size() << " logged_not_durable=" << not_durable
              << " compute_log_final=" << log.size() << " duplicates=" << dup.size() << "\n";
  }
  std::cout << "[measure] window: hits=" << window_hits << "/" << kAttempts << " runs_with_duplicates=" << duplicated_runs
            << "\n";
}

// ---------------------------------------------------------------------------
// 2. Damaged storage
// ---------------------------------------------------------------------------

// A db made by a real server run (schema, the short cycle and one evaluation).
std::string MakeValidDb(const std::string& dir) {
  ServerProcess server(dir, {"--workers", "1"});
  if (!server.Start()) {
    ADD_FAILURE() << server.log();
    return "";
  }
  EXPECT_THAT(PutShortCycle(server.stub()), IsOk());
  EXPECT_EQ(server.Stop(), 0);
  return server.db_path();
}

struct Snapshot {
  std::string bytes;
  std::int64_t mtime_ns = 0;
};
Snapshot Snap(const std::string& path) { return {ReadFile(path), MtimeNs(path)}; }
void ExpectUntouched(const Snapshot& before, const std::string& path) {
  const Snapshot after = Snap(path);
  EXPECT_TRUE(after.bytes == before.bytes) << path << " was modified (" << before.bytes.size() << " -> "
                                           << after.bytes.size() << " bytes)";
  EXPECT_EQ(after.mtime_ns, before.mtime_ns) << path << ": mtime changed";
  EXPECT_FALSE(Exists(path + "-journal")) << path << "-journal was created";
}

// Starts a ServerProcess that must fail: returns its exit code, checks the
// time it took.
int ExpectStartFails(ServerProcess& server, double max_s = 10) {
  const auto t0 = Clock::now();
  EXPECT_FALSE(server.Start()) << "the server started on a damaged database";
  const int code = server.WaitExit(static_cast<int>(max_s * 1000));
  const double took = SecondsSince(t0);
  EXPECT_LT(took, max_s) << "the server took too long to give up";
  std::cout << "[measure] refused start-up: exit=" << code << " seconds=" << took << "\n";
  return code;
}

TEST(DamagedStorage, GarbageFileIsNotAnSqliteDatabase) {
  const std::string dir = MakeTempDir();
  ServerProcess server(dir, {"--workers", "1"});
  std::mt19937 rng(20260101);
  std::string garbage(8192, '\0');
  for (char& c : garbage) c = static_cast<char>(rng() & 0xff);
  WriteFile(server.db_path(), garbage);
  const Snapshot before = Snap(server.db_path());
  const int code = ExpectStartFails(server);
  EXPECT_NE(code, 0);
  EXPECT_THAT(server.log(), HasSubstr("not an SQLite database")) << server.log();
  EXPECT_THAT(server.log(), HasSubstr(server.db_path()));
  ExpectUntouched(before, server.db_path());
  EXPECT_FALSE(Exists(server.db_path() + "-wal"));
  EXPECT_FALSE(Exists(server.db_path() + "-shm"));
}

TEST(DamagedStorage, NewerSchemaVersionIsRefused) {
  const std::string dir = MakeTempDir();
  const std::string db = MakeValidDb(dir);
  ASSERT_FALSE(db.empty());
  ASSERT_FALSE(Exists(db + "-wal")) << "a clean stop leaves no WAL";
  std::string bytes = ReadFile(db);
  ASSERT_GE(bytes.size(), 100u);
  ASSERT_EQ(bytes.substr(0, 16), std::string("SQLite format 3\0", 16));
  ASSERT_EQ(bytes.substr(60, 4), std::string("\0\0\0\6", 4)) << "user_version 6 (kStoreSchemaVersion)";
  bytes[60] = 0;
  bytes[61] = 0;
  bytes[62] = 0;
  bytes[63] = 7;  // user_version, big-endian
  WriteFile(db, bytes);
  std::remove((dir + "/server.log").c_str());
  const Snapshot before = Snap(db);
  ServerProcess server(dir, {"--workers", "1"});
  const int code = ExpectStartFails(server);
  EXPECT_NE(code, 0);
  const std::string log = server.log();
  EXPECT_THAT(log, HasSubstr("version 7")) << log;
  EXPECT_THAT(log, HasSubstr("newer")) << log;
  ExpectUntouched(before, db);
}

// The three read-only layouts: file, directory, both.
struct ReadOnlyCase {
  const char* name;
  mode_t file_mode;
  mode_t dir_mode;
};
constexpr ReadOnlyCase kReadOnlyCases[] = {
    {"file 0444 in a writable dir", 0444, 0755},
    {"file 0644 in a 0555 dir", 0644, 0555},
    {"file 0444 in a 0555 dir", 0444, 0555},
};

// Root bypasses permission bits (access(W_OK) succeeds on a 0444 file), so
// as root the server would open a read-only-looking store read-write: the
// ServerProcess form of the test is skipped; ReadOnlyAsUnprivilegedUser
// below covers it by dropping to uid 65534.
TEST(DamagedStorage, ReadOnlyFileOrDirectoryIsRefused) {
  if (::geteuid() == 0) {
    GTEST_SKIP() << "running as root: root bypasses file permissions (access(W_OK) succeeds on a 0444 file in a "
                    "0555 directory), so the server would legitimately open the store read-write; run as a "
                    "non-root user to exercise this (ReadOnlyAsUnprivilegedUser covers it under root)";
  }
  for (const ReadOnlyCase& c : kReadOnlyCases) {
    SCOPED_TRACE(c.name);
    const std::string dir = MakeTempDir();
    const std::string db = MakeValidDb(dir);
    ASSERT_FALSE(db.empty());
    WriteFile(dir + "/server.log", "");  // exists: the server can append in a read-only dir
    // The harness cannot unlink a stale port file in a read-only dir, and
    // would wait for a server on the old port.
    std::remove((dir + "/port").c_str());
    ::chmod(db.c_str(), c.file_mode);
    ::chmod(dir.c_str(), c.dir_mode);
    const Snapshot before = Snap(db);
    ServerProcess server(dir, {"--workers", "1"});
    const int code = ExpectStartFails(server);
    ::chmod(dir.c_str(), 0755);
    ::chmod(db.c_str(), 0644);
    EXPECT_NE(code, 0);
    EXPECT_THAT(server.log(), HasSubstr("read-only")) << server.log();
    ExpectUntouched(before, db);
  }
}

// Whether `uid` may access(`path`, `mode`) (checked in a child that drops to
// it, so that every directory on the way is searched with its rights).
bool AccessibleBy(int uid, const std::string& path, int mode) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (::setgroups(0, nullptr) != 0 || ::setgid(uid) != 0 || ::setuid(uid) != 0) ::_exit(2);
    ::_exit(::access(path.c_str(), mode) == 0 ? 0 : 1);
  }
  if (pid < 0) return false;
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

// The server binary copied into a fresh 0755 directory (and 0755 itself):
// the build tree lies inside the checkout, which may be in a private (0700)
// directory that another uid cannot search, so exec'ing the built binary
// as that uid would fail (exit 127). Empty on failure.
std::string ServerCopyInOpenDir() {
  const std::string dir = MakeTempDir();
  if (dir.empty() || ::chmod(dir.c_str(), 0755) != 0) return "";
  const std::string copy = dir + "/hevsize-server";
  std::error_code ec;
  std::filesystem::copy_file(ServerProcess::Binary(), copy, ec);
  if (ec || ::chmod(copy.c_str(), 0755) != 0) return "";
  return copy;
}

TEST(DamagedStorage, ReadOnlyAsUnprivilegedUser) {
  if (::geteuid() != 0) GTEST_SKIP() << "covered by ReadOnlyFileOrDirectoryIsRefused when not root";
  constexpr int kNobody = 65534;
  const std::string binary = ServerCopyInOpenDir();
  ASSERT_FALSE(binary.empty()) << "cannot copy " << ServerProcess::Binary() << " into a 0755 temporary directory";
  struct RemoveCopy {
    std::string dir;
    ~RemoveCopy() {
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
    }
  } remove_copy{binary.substr(0, binary.rfind('/'))};
  if (!AccessibleBy(kNobody, binary, X_OK)) {
    GTEST_SKIP() << "uid " << kNobody << " cannot execute " << binary
                 << " (a directory above it is not searchable by others, or the file system is mounted noexec)";
  }
  for (const ReadOnlyCase& c : kReadOnlyCases) {
    SCOPED_TRACE(c.name);
    const std::string dir = MakeTempDir();
    const std::string db = MakeValidDb(dir);
    ASSERT_FALSE(db.empty());
    ::chmod(db.c_str(), c.file_mode);
    ::chmod(dir.c_str(), c.dir_mode);  // mkdtemp's 0700 would hide the file from uid 65534 altogether
    if (!AccessibleBy(kNobody, db, R_OK)) {
      ::chmod(dir.c_str(), 0755);
      ::chmod(db.c_str(), 0644);
      GTEST_SKIP() << "uid " << kNobody << " cannot read " << db << " (mode " << std::oct << c.file_mode
                   << " in a " << c.dir_mode << std::dec << " directory): a directory above it is not searchable";
    }
    const Snapshot before = Snap(db);
    const std::string log = MakeTempDir() + "/server.log";
    const auto t0 = Clock::now();
    const int code =
        RunServerOnce({"--listen", "127.0.0.1:0", "--db", db, "--workers", "1"}, log, 10000, kNobody, binary);
    const double took = SecondsSince(t0);
    ::chmod(dir.c_str(), 0755);
    ::chmod(db.c_str(), 0644);
    const std::string out = ReadFile(log);
    ASSERT_NE(code, 126) << "cannot drop to uid " << kNobody;
    ASSERT_NE(code, 127) << "uid " << kNobody << " cannot exec " << binary << ": " << out;
    EXPECT_NE(code, 0) << out;
    EXPECT_NE(code, -2) << "still running after 10 s: " << out;
    EXPECT_THAT(out, HasSubstr("read-only")) << out;
    EXPECT_THAT(out, HasSubstr(db)) << out;
    ExpectUntouched(before, db);
    std::cout << "[measure] read-only as uid 65534 (" << c.name << "): exit=" << code << " seconds=" << took << "\n";
  }
}

TEST(DamagedStorage, UncreatableLocationIsAClearError) {
  const std::string dir = MakeTempDir();
  const std::string file = dir + "/regular-file";
  WriteFile(file, "not a directory\n");
  const Snapshot before = Snap(file);
  const std::string db = file + "/sub/db.sqlite";
  const auto t0 = Clock::now();
  const int code = RunServerOnce({"--listen", "127.0.0.1:0", "--db", db, "--workers", "1"}, dir + "/server.log", 10000);
  const double took = SecondsSince(t0);
  const std::string out = ReadFile(dir + "/server.log");
  EXPECT_NE(code, 0) << out;
  EXPECT_NE(code, -2) << "still running after 10 s: " << out;
  EXPECT_LT(code, 128) << "died of a signal: " << out;
  EXPECT_THAT(out, HasSubstr("level=error")) << out;
  EXPECT_THAT(out, HasSubstr(db)) << out;
  EXPECT_THAT(out, HasSubstr("database")) << out;
  ExpectUntouched(before, file);
  std::cout << "[measure] uncreatable db path: exit=" << code << " seconds=" << took << " log: " << out;
}

// ---------------------------------------------------------------------------
// 3. Concurrency
// ---------------------------------------------------------------------------

std::unique_ptr<Stub> OwnStub(const std::string& address, int index) {
  grpc::ChannelArguments args;
  args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);  // a connection of its own
  args.SetInt("hevsize.test.client", index);
  auto channel = grpc::CreateCustomChannel(address, grpc::InsecureChannelCredentials(), args);
  // Connect before the start line: sixteen first connects racing one
  // another under ThreadSanitizer once failed one connect attempt
  // ("failed to connect to all addresses"), and an RPC issued without
  // wait_for_ready fails on the first transient connect error. The test
  // is about the server's concurrency, not connect retries.
  EXPECT_TRUE(channel->WaitForConnected(std::chrono::system_clock::now() + std::chrono::seconds(30)))
      << "client " << index << " could not connect to " << address;
  return v1::SizingService::NewStub(channel);
}

TEST(Concurrency, SixteenClientsSharingDesignsComputeEachOnce) {
  const Reference& ref = Ref();
  ASSERT_TRUE(ref.ok);
  // The shared designs: the reference study's first 10 distinct ones
  // (baseline, DOE points, optimizer points): the studies ask for them too.
  std::vector<v1::DesignVariables> designs;
  {
    std::set<std::string> seen;
    for (const v1::DesignEvaluation& e : ref.evaluations) {
      if (designs.size() < 10 && seen.insert(e.key()).second) designs.push_back(e.design());
    }
  }
  ASSERT_EQ(designs.size(), 10u);

  const std::string dir = MakeTempDir();
  const std::string compute_log = dir + "/computed.log";
  ServerProcess server(dir, {"--workers", "2", "--concurrent-studies", "4", "--queue-size", "64"},
                       {"HEVSIZE_COMPUTE_LOG=" + compute_log});
  ASSERT_TRUE(server.Start()) << server.log();
  ASSERT_THAT(PutShortCycle(server.stub()), IsOk());

  std::mutex mu;
  int rpcs = 0;
  std::vector<std::string> errors;
  auto record = [&](const char* what, const grpc::Status& s) {
    std::lock_guard<std::mutex> lock(mu);
    ++rpcs;
    if (!s.ok()) errors.push_back(std::string(what) + ": " + std::to_string(s.error_code()) + " " + s.error_message());
  };
  std::map<std::string, std::set<double>> values;  // key -> l_per_100km seen by EvaluateDesign
  std::vector<v1::Study> finished(8);

  const auto t0 = Clock::now();
  std::latch go(16);
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&, t] {
      auto stub = OwnStub(server.address(), t);
      v1::StudySpec spec = SmallSpec();
      spec.set_name("concurrent-" + std::to_string(t));
      if (t >= 6) spec.set_seed(t - 4);  // 2, 3: other DOE points, the same baseline
      go.arrive_and_wait();
      v1::Study study;
      const grpc::Status s = SubmitStudy(stub.get(), spec, "concurrent-req-" + std::to_string(t), &study);
      record("SubmitStudy", s);
      if (!s.ok()) return;
      const auto deadline = Clock::now() + std::chrono::minutes(3);
      while (Clock::now() < deadline) {
        grpc::Status gs;
        auto got = GetStudy(stub.get(), study.id(), &gs);
        record("GetStudy", gs);
        if (got && IsFinished(*got)) {
          finished[t] = *got;
          return;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(25));
      }
    });
  }
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&, t] {
      auto stub = OwnStub(server.address(), 8 + t);
      std::vector<int> order(designs.size());
      for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
      std::mt19937 rng(1000 + t);
      std::shuffle(order.begin(), order.end(), rng);
      go.arrive_and_wait();
      for (int i : order) {
        v1::EvaluateDesignRequest req;
        *req.mutable_design() = designs[i];
        req.add_cycles()->set_name("short");
        v1::DesignEvaluation resp;
        const grpc::Status s = stub->EvaluateDesign(Deadline(120).get(), req, &resp);
        record("EvaluateDesign", s);
        if (s.ok() && !resp.key().empty()) {
          std::lock_guard<std::mutex> lock(mu);
          values[resp.key()].insert(resp.l_per_100km());
        }
      }
    });
  }
  for (std::thread& th : threads) th.join();
  const double took = SecondsSince(t0);

  for (const std::string& e : errors) ADD_FAILURE() << e;
  for (const std::string& e : errors) EXPECT_THAT(e, Not(HasSubstr("locked")));
  for (int t = 0; t < 8; ++t) {
    EXPECT_EQ(finished[t].state(), v1::STUDY_STATE_SUCCEEDED) << "study " << t << ": " << finished[t].message();
  }
  // The six SmallSpec() copies all reach the reference optimum.
  for (int t = 0; t < 6; ++t) {
    ExpectSameDesign(finished[t].optimum().design(), ref.optimum, "concurrent study " + std::to_string(t));
    EXPECT_EQ(finished[t].optimum().l_per_100km(), ref.optimum_l) << t;
  }
  for (const auto& [key, seen] : values) EXPECT_EQ(seen.size(), 1u) << key << ": different values for one key";

  const std::vector<std::string> log = ReadLines(compute_log);
  const auto dup = Duplicates(log);
  EXPECT_TRUE(dup.empty()) << "shared designs computed more than once (single flight + cache):" << Describe(dup);
  const std::string server_log = server.log();
  EXPECT_EQ(server.Stop(), 0);
  EXPECT_THAT(server_log, Not(HasSubstr("locked")));
  int computed_sum = 0, hits_sum = 0;
  for (const v1::Study& s : finished) {
    computed_sum += s.progress().computed();
    hits_sum += s.progress().cache_hits();
  }
  std::cout << "[measure] concurrency: rpcs=" << rpcs << " errors=" << errors.size() << " compute_log=" << log.size()
            << " distinct=" << std::set<std::string>(log.begin(), log.end()).size()
            << " studies_computed_sum=" << computed_sum << " studies_cache_hits_sum=" << hits_sum
            << " seconds=" << took << "\n";
  if (::testing::Test::HasFailure()) std::cout << server_log << "\n";
}

// ---------------------------------------------------------------------------
// 4. Queue full
// ---------------------------------------------------------------------------

TEST(QueueFull, ThirdStudyIsResourceExhausted) {
  const std::string dir = MakeTempDir();
  ServerProcess server(dir, {"--workers", "2", "--queue-size", "1", "--concurrent-studies", "1"});
  ASSERT_TRUE(server.Start()) << server.log();
  ASSERT_THAT(PutShortCycle(server.stub()), IsOk());
  std::vector<std::string> accepted;
  int exhausted = 0;
  for (int i = 0; i < 3; ++i) {
    v1::StudySpec spec = SmallSpec();
    spec.set_name("queue-" + std::to_string(i));
    v1::Study study;
    const grpc::Status s = SubmitStudy(server.stub(), spec, "queue-req-" + std::to_string(i), &study);
    if (s.ok()) {
      accepted.push_back(study.id());
    } else {
      EXPECT_THAT(s, StatusIs(grpc::StatusCode::RESOURCE_EXHAUSTED, HasSubstr("queue")));
      ++exhausted;
    }
  }
  EXPECT_GE(exhausted, 1);
  for (const std::string& id : accepted) {
    v1::CancelStudyRequest req;
    req.set_id(id);
    v1::Study study;
    EXPECT_THAT(server.stub()->CancelStudy(Deadline().get(), req, &study), IsOk());
  }
  for (const std::string& id : accepted) {
    const v1::Study f = WaitFinished(server.stub(), id, 60);
    EXPECT_TRUE(f.state() == v1::STUDY_STATE_CANCELLED || f.state() == v1::STUDY_STATE_SUCCEEDED) << f.state();
  }
  std::cout << "[measure] queue full: accepted=" << accepted.size() << " exhausted=" << exhausted << "\n";
  EXPECT_EQ(server.Stop(), 0);
}

// ---------------------------------------------------------------------------
// 5. Graceful shutdown during a study
// ---------------------------------------------------------------------------

TEST(GracefulShutdown, SigtermDuringAStudyExitsZeroAndTheStudyResumes) {
  const Reference& ref = Ref();
  ASSERT_TRUE(ref.ok);
  const std::string dir = MakeTempDir();
  const std::string compute_log = dir + "/computed.log";
  // One worker and the portable DP kernel (bit-identical results, ~6x
  // slower than two workers with AVX2): with the faster DP the whole
  // small study took 0.13 s, so the SIGTERM often came after it finished.
  ServerProcess server(dir, {"--workers", "1"},
                       {"HEVSIZE_COMPUTE_LOG=" + compute_log, "HEVSIZE_DP_KERNEL=scalar"});
  ASSERT_TRUE(server.Start()) << server.log();
  ASSERT_THAT(PutShortCycle(server.stub()), IsOk());
  v1::Study study;
  ASSERT_THAT(SubmitStudy(server.stub(), SmallSpec(), "graceful", &study), IsOk());
  int done_at_term = -1;
  {
    const auto deadline = Clock::now() + std::chrono::seconds(60);
    while (Clock::now() < deadline) {
      if (auto s = GetStudy(server.stub(), study.id())) {
        done_at_term = s->progress().done();
        ASSERT_FALSE(IsFinished(*s)) << "the study finished before it could be interrupted";
        if (s->state() == v1::STUDY_STATE_RUNNING && done_at_term > 2) break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  ASSERT_GT(done_at_term, 2);
  const pid_t pid = FindServerPid(server.db_path());
  ASSERT_GT(pid, 0) << "cannot find the server's pid";
  const auto t0 = Clock::now();
  ASSERT_EQ(::kill(pid, SIGTERM), 0);
  const int code = server.WaitExit(30000);
  const double took = SecondsSince(t0);
  if (server.running()) server.Kill();
  EXPECT_EQ(code, 0) << server.log();
  EXPECT_LT(took, 30);
  EXPECT_THAT(server.log(), HasSubstr("msg=\"stopped\""));

  // Stopped, not cancelled: the row stays RUNNING for the next start.
  auto stored_state = hevsize::server::StoredStudyState::kUnspecified;
  int stored_done = 0;
  {
    auto store = hevsize::server::Store::Open(server.db_path());
    ASSERT_THAT(store, IsOk());
    auto row = (*store)->GetStudy(study.id());
    ASSERT_TRUE(row.ok() && row->has_value());
    stored_state = (*row)->state;
    stored_done = (*row)->done;
  }
  EXPECT_EQ(stored_state, hevsize::server::StoredStudyState::kRunning)
      << "SIGTERM must leave the study RUNNING for replay";

  ASSERT_TRUE(server.Start()) << server.log();
  std::vector<int> states;
  v1::Study f;
  {
    const auto deadline = Clock::now() + std::chrono::seconds(120);
    while (Clock::now() < deadline) {
      if (auto s = GetStudy(server.stub(), study.id())) {
        if (states.empty() || states.back() != s->state()) states.push_back(s->state());
        if (IsFinished(*s)) {
          f = *s;
          break;
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  ASSERT_FALSE(states.empty());
  EXPECT_EQ(states.back(), v1::STUDY_STATE_SUCCEEDED);
  for (int s : states) {
    EXPECT_TRUE(s == v1::STUDY_STATE_RUNNING || s == v1::STUDY_STATE_QUEUED || s == v1::STUDY_STATE_SUCCEEDED) << s;
  }
  EXPECT_THAT(server.log(), HasSubstr("msg=\"replaying unfinished studies\" count=1"));
  EXPECT_THAT(server.log(), HasSubstr("msg=\"study replayed after restart\" study=" + study.id()));
  ExpectMatchesReference(server.stub(), f, "after SIGTERM");
  const std::vector<std::string> log = ReadLines(compute_log);
  const auto dup = Duplicates(log);
  EXPECT_TRUE(dup.empty()) << "computed twice across a graceful restart:" << Describe(dup);
  EXPECT_EQ(server.Stop(), 0);
  ExpectIntegrityOk(server.db_path());
  std::string seq;
  for (int s : states) seq += std::to_string(s) + " ";
  std::cout << "[measure] graceful: done_at_sigterm=" << done_at_term << " stored_done=" << stored_done
            << " exit=" << code << " stop_seconds=" << took << " states_after_restart=" << seq
            << " compute_log=" << log.size() << "\n";
}

// ---------------------------------------------------------------------------
// 6. Watch across a restart
// ---------------------------------------------------------------------------

TEST(WatchAcrossRestart, ResumedStreamHasEveryEventOnceInOrder) {
  const Reference& ref = Ref();
  ASSERT_TRUE(ref.ok);
  const std::string dir = MakeTempDir();
  ServerProcess server(dir, {"--workers", "2"});
  ASSERT_TRUE(server.Start()) << server.log();
  ASSERT_THAT(PutShortCycle(server.stub()), IsOk());
  v1::Study study;
  ASSERT_THAT(SubmitStudy(server.stub(), SmallSpec(), "watch", &study), IsOk());

  std::vector<v1::StudyEvent> seen;
  grpc::Status first_end;
  int done_at_kill = -1;
  bool finished_at_kill = false;
  {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
    v1::WatchStudyRequest req;
    req.set_id(study.id());
    auto reader = server.stub()->WatchStudy(&ctx, req);
    v1::StudyEvent e;
    constexpr size_t kKillAfter = 5;  // events read before the crash
    while (seen.size() < kKillAfter && reader->Read(&e)) seen.push_back(e);
    if (auto s = GetStudy(server.stub(), study.id())) {
      done_at_kill = s->progress().done();
      finished_at_kill = IsFinished(*s);
    }
    server.Kill();  // the stream breaks mid-study
    for (int i = 0; i < 100000 && reader->Read(&e); ++i) seen.push_back(e);  // whatever was in flight
    first_end = reader->Finish();
  }
  EXPECT_THAT(first_end, Not(IsOk())) << "the stream should break when the server dies";
  EXPECT_FALSE(finished_at_kill) << "the study finished before the crash: the test did not cut it mid-study";
  ASSERT_FALSE(seen.empty());
  const std::int64_t last = seen.back().sequence();
  const size_t before_restart = seen.size();

  ASSERT_TRUE(server.Start()) << server.log();
  grpc::Status end;
  for (const v1::StudyEvent& e : Watch(server.stub(), study.id(), last, &end)) seen.push_back(e);
  EXPECT_THAT(end, IsOk());
  ASSERT_EQ(seen.size(), ref.events.size());
  for (size_t i = 0; i < seen.size(); ++i) {
    EXPECT_EQ(seen[i].sequence(), static_cast<std::int64_t>(i + 1)) << i;
    EXPECT_EQ(EventSignature(seen[i]), ref.events[i]) << i;
  }
  EXPECT_EQ(seen.back().type(), v1::StudyEvent::TYPE_FINISHED);
  EXPECT_EQ(seen.back().state(), v1::STUDY_STATE_SUCCEEDED);
  std::cout << "[measure] watch: events_before_crash=" << before_restart << " last_sequence=" << last
            << " done_at_kill=" << done_at_kill << " first_stream_end=" << first_end.error_code()
            << " total=" << seen.size() << "\n";
  EXPECT_EQ(server.Stop(), 0);
}

// ---------------------------------------------------------------------------
// 7. Storage faults mid-study
// ---------------------------------------------------------------------------

// SmallSpec at a finer grid (201 SOC nodes, 51 torque controls: ~0.1 s per
// DP run on "short"), so that a fault lands mid-study.
v1::StudySpec SlowSmallSpec() {
  v1::StudySpec spec = SmallSpec();
  // Slow enough to act mid-study after the ~3x faster DP.
  spec.mutable_dp()->set_soc_step(0.001);
  spec.mutable_dp()->set_torque_controls(151);
  return spec;
}

bool StudyMessageHas(Stub* stub, const std::string& id, const std::string& text) {
  auto s = GetStudy(stub, id);
  return s && s->message().find(text) != std::string::npos;
}

// A tmpfs mounted on `dir` for the life of the object (root only).
struct Tmpfs {
  std::string dir;
  bool mounted = false;
  Tmpfs(const std::string& d, const char* size) : dir(d) {
    ::mkdir(dir.c_str(), 0755);
    mounted = ::mount("tmpfs", dir.c_str(), "tmpfs", 0, (std::string("size=") + size).c_str()) == 0;
  }
  ~Tmpfs() {
    if (mounted) ::umount2(dir.c_str(), MNT_DETACH);
  }
};

// Fills the file system of `path` until a write fails (ENOSPC); the bytes written.
std::int64_t FillDisk(const std::string& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) return -1;
  const std::string chunk(64 * 1024, 'f');
  std::int64_t total = 0;
  while (true) {
    const ssize_t n = ::write(fd, chunk.data(), chunk.size());
    if (n <= 0) break;
    total += n;
  }
  ::close(fd);
  return total;
}

// Finding: with the disk full the study stayed "RUNNING, DOE, 1 of 41" for
// good, no client was told, fresh evaluations were silently not stored,
// SubmitStudy said UNAVAILABLE, and the server did not recover. Now: the
// study pauses (GetStudy says so), SubmitStudy is RESOURCE_EXHAUSTED in
// plain words, EvaluateDesign says its result was not stored, and when space
// returns the study resumes and succeeds with every event once, integrity ok.
TEST(StorageFaults, DiskFullMidStudyPausesVisiblyAndResumes) {
  if (::geteuid() != 0) GTEST_SKIP() << "mounting a tmpfs needs root";
  const std::string dir = MakeTempDir();
  Tmpfs disk(dir + "/small-disk", "16m");
  if (!disk.mounted) GTEST_SKIP() << "cannot mount a tmpfs here: " << std::strerror(errno);
  const std::string filler = disk.dir + "/filler";
  {
    ServerProcess server(dir, {"--workers", "1"});
    server.set_db_path(disk.dir + "/db.sqlite");
    ASSERT_TRUE(server.Start()) << server.log();
    ASSERT_THAT(PutShortCycle(server.stub()), IsOk());
    v1::Study study;
    ASSERT_THAT(SubmitStudy(server.stub(), SlowSmallSpec(), "disk-full", &study), IsOk());
    ASSERT_TRUE(WaitUntil([&] {
      auto s = GetStudy(server.stub(), study.id());
      return s && s->progress().done() >= 2;
    }, 60));
    const std::int64_t filled = FillDisk(filler);
    ASSERT_GT(filled, 0);
    EXPECT_TRUE(WaitUntil([&] { return StudyMessageHas(server.stub(), study.id(), "paused: the server's storage is full"); }, 30))
        << server.log();
    auto paused = GetStudy(server.stub(), study.id());
    ASSERT_TRUE(paused);
    EXPECT_EQ(paused->state(), v1::STUDY_STATE_RUNNING);
    EXPECT_LT(paused->progress().done(), paused->progress().planned());
    // SubmitStudy: RESOURCE_EXHAUSTED (not UNAVAILABLE), no store internals.
    v1::Study other;
    const grpc::Status full = SubmitStudy(server.stub(), SmallSpec(), "while-full", &other);
    const std::string disk_full = "the disk holding " + disk.dir + "/db.sqlite is full (SQLITE_FULL)";
    EXPECT_THAT(full, StatusIs(grpc::StatusCode::RESOURCE_EXHAUSTED, HasSubstr("storage is full: " + disk_full)));
    EXPECT_THAT(full.error_message(), HasSubstr("free space on it, then retry"));
    EXPECT_THAT(full.error_message(), Not(HasSubstr("[sqlite code")));
    EXPECT_THAT(full.error_message(), Not(HasSubstr("Store::")));
    // The paused study names the disk too.
    EXPECT_TRUE(StudyMessageHas(server.stub(), study.id(), disk_full)) << GetStudy(server.stub(), study.id())->message();
    // PutCycle of a new cycle: the same.
    {
      v1::PutCycleRequest put;
      put.set_name("while-full");
      put.set_csv(ShortCycleCsv() + "\n");
      v1::Cycle cycle;
      const grpc::Status s = server.stub()->PutCycle(Deadline().get(), put, &cycle);
      EXPECT_THAT(s, StatusIs(grpc::StatusCode::RESOURCE_EXHAUSTED, HasSubstr(disk_full)));
    }
    // A fresh evaluation: right figures, and it says it was not stored.
    v1::EvaluateDesignRequest eval;
    *eval.mutable_design() = BaselineDesignProto();
    eval.mutable_design()->set_i0(4.0);
    eval.add_cycles()->set_name("short");
    v1::DesignEvaluation resp;
    ASSERT_THAT(server.stub()->EvaluateDesign(Deadline(60).get(), eval, &resp), IsOk());
    EXPECT_EQ(resp.status(), v1::EVALUATION_STATUS_OPTIMAL);
    EXPECT_THAT(resp.storage_error(), HasSubstr("this evaluation was not stored"));
    EXPECT_THAT(resp.storage_error(), HasSubstr(disk_full));
    // Finding: a model not stored yet (other DP settings) said "the record
    // does not exist (NOT_FOUND)". Now the full disk, as above.
    eval.mutable_dp()->set_torque_controls(9);
    v1::DesignEvaluation fresh;
    ASSERT_THAT(server.stub()->EvaluateDesign(Deadline(60).get(), eval, &fresh), IsOk());
    EXPECT_EQ(fresh.status(), v1::EVALUATION_STATUS_OPTIMAL);
    EXPECT_THAT(fresh.storage_error(), HasSubstr(disk_full));
    EXPECT_THAT(fresh.storage_error(), HasSubstr("(RESOURCE_EXHAUSTED): this evaluation was not stored"));
    EXPECT_THAT(fresh.storage_error(), Not(HasSubstr("NOT_FOUND")));
    // Space returns: the study resumes and finishes.
    ASSERT_EQ(::unlink(filler.c_str()), 0);
    const v1::Study f = WaitFinished(server.stub(), study.id(), 120);
    EXPECT_EQ(f.state(), v1::STUDY_STATE_SUCCEEDED) << f.message();
    // Nothing lost: every evaluation of the study, those before, during and
    // after the pause, is stored and linked.
    EXPECT_EQ(static_cast<int>(ListStudyEvaluations(server.stub(), study.id()).size()), f.progress().done());
    EXPECT_THAT(f.message(), Not(HasSubstr("storing")));
    EXPECT_THAT(server.log(), HasSubstr("study paused: storing its progress failed"));
    EXPECT_THAT(server.log(), HasSubstr("study resumed: its progress is stored again"));
    // Every event once, in order.
    grpc::ClientContext ctx;
    v1::WatchStudyRequest watch;
    watch.set_id(study.id());
    auto reader = server.stub()->WatchStudy(&ctx, watch);
    v1::StudyEvent e;
    std::int64_t expected = 1;
    while (reader->Read(&e)) EXPECT_EQ(e.sequence(), expected++);
    EXPECT_THAT(reader->Finish(), IsOk());
    std::cout << "[measure] disk full mid-study: filled " << filled << " bytes at done=" << paused->progress().done()
              << "; resumed and finished with " << (expected - 1) << " events\n";
    EXPECT_EQ(server.Stop(), 0);
  }
  ExpectIntegrityOk(disk.dir + "/db.sqlite");
}

// Finding: the database file deleted while running went unnoticed (the
// study went on, everything was gone at restart). Deleted or replaced by
// another file, the server now logs it loudly, goes NOT_SERVING, refuses
// writes in plain words, and the study ends FAILED (shown by GetStudy).
TEST(StorageFaults, DatabaseDeletedOrReplacedMidStudyGoesNotServing) {
  for (const std::string mode : {"deleted", "replaced"}) {
    SCOPED_TRACE(mode);
    const std::string dir = MakeTempDir();
    ServerProcess server(dir, {"--workers", "1"});
    ASSERT_TRUE(server.Start()) << server.log();
    ASSERT_THAT(PutShortCycle(server.stub()), IsOk());
    v1::Study study;
    ASSERT_THAT(SubmitStudy(server.stub(), SlowSmallSpec(), "lost-" + mode, &study), IsOk());
    ASSERT_TRUE(WaitUntil([&] {
      auto s = GetStudy(server.stub(), study.id());
      return s && s->progress().done() >= 1;
    }, 60));
    const std::string db = server.db_path();
    if (mode == "deleted") {
      ASSERT_EQ(::unlink(db.c_str()), 0);
    } else {
      WriteFile(db + ".new", ReadFile(db));
      ASSERT_EQ(::rename((db + ".new").c_str(), db.c_str()), 0);
    }
    EXPECT_TRUE(WaitUntil([&] { return server.log().find("DATABASE FILE LOST") != std::string::npos; }, 10))
        << server.log();
    EXPECT_THAT(server.log(), HasSubstr("was " + mode + " while open"));
    auto health = grpc::health::v1::Health::NewStub(server.channel());
    grpc::health::v1::HealthCheckRequest hreq;
    grpc::health::v1::HealthCheckResponse hresp;
    ASSERT_THAT(health->Check(Deadline().get(), hreq, &hresp), IsOk());
    EXPECT_EQ(hresp.status(), grpc::health::v1::HealthCheckResponse::NOT_SERVING);
    v1::Study other;
    const grpc::Status refused = SubmitStudy(server.stub(), SmallSpec(), "after-loss", &other);
    EXPECT_THAT(refused, StatusIs(grpc::StatusCode::FAILED_PRECONDITION, HasSubstr("cannot be written")));
    EXPECT_THAT(refused.error_message(), Not(HasSubstr("Store::")));
    EXPECT_TRUE(WaitUntil([&] {
      return StudyMessageHas(server.stub(), study.id(), "FAILED (not stored)") ||
             StudyMessageHas(server.stub(), study.id(), "failing: the server's store cannot be written");
    }, 60)) << server.log();
    EXPECT_EQ(server.Stop(), 0);
  }
}

// Lines of `log` that contain every one of `parts`.
int CountLines(const std::string& log, const std::vector<std::string>& parts) {
  std::istringstream in(log);
  int n = 0;
  for (std::string line; std::getline(in, line);) {
    bool all = true;
    for (const std::string& p : parts) all = all && line.find(p) != std::string::npos;
    n += all ? 1 : 0;
  }
  return n;
}

// A study whose run ends at once, FAILED, when the database file is deleted
// under it: GetStudy, ListStudies and a WatchStudy opened before show FAILED
// with the reason within a few seconds (the watch ends with the TYPE_FINISHED
// event), its DP runs stop, and the log has one line for the study, not one
// per evaluation.
TEST(StorageFaults, StudyEndsFailedWithinSecondsOfItsDatabaseBeingDeleted) {
  const std::string dir = MakeTempDir();
  ServerProcess server(dir, {"--workers", "1"});
  ASSERT_TRUE(server.Start()) << server.log();
  ASSERT_THAT(PutShortCycle(server.stub()), IsOk());
  v1::Study study;
  ASSERT_THAT(SubmitStudy(server.stub(), SlowSmallSpec(), "lost-ends", &study), IsOk());
  ASSERT_TRUE(WaitUntil([&] {
    auto s = GetStudy(server.stub(), study.id());
    return s && s->progress().done() >= 1;
  }, 60));
  grpc::ClientContext watch_context;
  watch_context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
  v1::WatchStudyRequest wreq;
  wreq.set_id(study.id());
  auto watch = server.stub()->WatchStudy(&watch_context, wreq);
  const auto t0 = Clock::now();
  ASSERT_EQ(::unlink(server.db_path().c_str()), 0);
  std::optional<v1::Study> failed;
  EXPECT_TRUE(WaitUntil([&] {
    failed = GetStudy(server.stub(), study.id());
    return failed && failed->state() == v1::STUDY_STATE_FAILED;
  }, 10)) << server.log();
  const double seconds = SecondsSince(t0);
  ASSERT_TRUE(failed);
  EXPECT_EQ(failed->state(), v1::STUDY_STATE_FAILED);
  EXPECT_THAT(failed->message(), HasSubstr("FAILED (not stored): the database file "));
  EXPECT_THAT(failed->message(), HasSubstr("was deleted while open"));
  EXPECT_THAT(failed->message(), HasSubstr("docs/operations/backup-and-recovery.md"));
  EXPECT_THAT(failed->message(), Not(HasSubstr("Store::")));
  // ListStudies reads the lost file's rows, which SQLite answers or refuses
  // (disk I/O error) from run to run; answered, it shows the in-memory end.
  v1::ListStudiesRequest lreq;
  v1::ListStudiesResponse lresp;
  const grpc::Status listed = server.stub()->ListStudies(Deadline().get(), lreq, &lresp);
  if (listed.ok()) {
    ASSERT_EQ(lresp.studies_size(), 1);
    EXPECT_EQ(lresp.studies(0).state(), v1::STUDY_STATE_FAILED);
  } else {
    EXPECT_EQ(listed.error_code(), grpc::StatusCode::UNAVAILABLE) << listed.error_message();
  }
  // The watcher sees the end: the last event is TYPE_FINISHED, then OK.
  v1::StudyEvent event, last;
  while (watch->Read(&event)) last = event;
  EXPECT_THAT(watch->Finish(), IsOk());
  EXPECT_EQ(last.type(), v1::StudyEvent::TYPE_FINISHED);
  EXPECT_EQ(last.state(), v1::STUDY_STATE_FAILED);
  // It stopped computing: its progress no longer moves.
  const int done = failed->progress().done();
  const std::string log_at_end = server.log();
  const int errors_at_end = CountLines(log_at_end, {"level=error"});
  EXPECT_FALSE(WaitUntil([&] { return CountLines(server.log(), {"level=error"}) > errors_at_end; }, 3))
      << "still logging errors after the study ended:\n" << server.log();
  EXPECT_EQ(CountLines(server.log(), {"study failing", study.id()}), 1) << server.log();
  // The study's own error lines (the file lost, the study failing): a
  // handful, not one per evaluation. The test's GetStudy polls that the lost
  // file refused until the study's in-memory end existed log one line per
  // call (component=rpc), which is the client's count, not the study's.
  const int study_errors =
      CountLines(server.log(), {"level=error"}) - CountLines(server.log(), {"level=error component=rpc"});
  EXPECT_LE(study_errors, 6) << server.log();
  std::cout << "[measure] database deleted mid-study: FAILED after " << seconds << " s at done=" << done
            << "; error lines of the study=" << study_errors << "\n";
  EXPECT_EQ(server.Stop(), 0) << server.log();
}

// A study whose run aborts the server (HEVSIZE_TEST_ABORT_AFTER_EVALUATIONS,
// as a std::bad_alloc would) is replayed at each restart and aborts it
// again; after --max-study-restarts (default 2) such starts the next start
// marks it FAILED with the reason instead of replaying it, and the server
// serves (GetStudy, EvaluateDesign), the hook still set.
TEST(CrashLoop, AStudyThatAbortsTheServerIsFailedAfterTwoStartsAndTheServerServes) {
  const std::string dir = MakeTempDir();
  const std::vector<std::string> hook = {"HEVSIZE_TEST_ABORT_AFTER_EVALUATIONS=3"};
  std::string id;
  {
    ServerProcess server(dir, {"--workers", "1"}, hook);
    ASSERT_TRUE(server.Start()) << server.log();
    ASSERT_THAT(PutShortCycle(server.stub()), IsOk());
    v1::Study study;
    ASSERT_THAT(SubmitStudy(server.stub(), SmallSpec(), "crash-loop", &study), IsOk());
    id = study.id();
    EXPECT_EQ(server.WaitExit(60000), 128 + SIGABRT) << server.log();
    EXPECT_THAT(server.log(), HasSubstr("HEVSIZE_TEST_ABORT_AFTER_EVALUATIONS: aborting"));
  }
  {
    // The replay aborts again (maybe before Start sees the port: a fast replay).
    ServerProcess server(dir, {"--workers", "1"}, hook);
    (void)server.Start();
    EXPECT_EQ(server.WaitExit(60000), 128 + SIGABRT) << server.log();
    EXPECT_THAT(server.log(), HasSubstr("study replayed after restart"));
  }
  ServerProcess server(dir, {"--workers", "1"}, hook);
  ASSERT_TRUE(server.Start()) << server.log();
  // The port answers before the study manager has started (health turns
  // SERVING after it): poll.
  std::optional<v1::Study> s;
  EXPECT_TRUE(WaitUntil([&] {
    s = GetStudy(server.stub(), id);
    return s && s->state() == v1::STUDY_STATE_FAILED;
  }, 10));
  ASSERT_TRUE(s);
  EXPECT_EQ(s->state(), v1::STUDY_STATE_FAILED) << server.log();
  EXPECT_THAT(s->message(), HasSubstr("the server stopped 2 times while running this study (last at 20"));
  EXPECT_THAT(s->message(), HasSubstr("it was not replayed"));
  EXPECT_THAT(s->message(), HasSubstr("docs/operations/backup-and-recovery.md#a-study-that-crashes-the-server"));
  EXPECT_EQ(CountLines(server.log(), {"study not replayed", id}), 1) << server.log();
  v1::EvaluateDesignRequest eval;
  *eval.mutable_design() = BaselineDesignProto();
  eval.add_cycles()->set_name("short");
  v1::DesignEvaluation resp;
  ASSERT_THAT(server.stub()->EvaluateDesign(Deadline(60).get(), eval, &resp), IsOk());
  EXPECT_EQ(resp.status(), v1::EVALUATION_STATUS_OPTIMAL);
  EXPECT_EQ(server.Stop(), 0) << server.log();
}

// `hevsize-server admin` on a copy of a database that a server left with a
// RUNNING study (SIGKILL): list shows it, fail changes it, a server started
// afterwards does not replay it; while that server runs, admin refuses the
// file (exit 1) and names the reason.
TEST(Admin, FailOnACopyOfTheDatabaseKeepsTheNextServerFromReplayingTheStudy) {
  const std::string dir = MakeTempDir();
  std::string id;
  {
    ServerProcess server(dir, {"--workers", "1"});
    ASSERT_TRUE(server.Start()) << server.log();
    ASSERT_THAT(PutShortCycle(server.stub()), IsOk());
    v1::Study study;
    ASSERT_THAT(SubmitStudy(server.stub(), SlowSmallSpec(), "admin", &study), IsOk());
    id = study.id();
    ASSERT_TRUE(WaitUntil([&] {
      auto s = GetStudy(server.stub(), id);
      return s && s->progress().done() >= 1;
    }, 60));
    server.Kill();
  }
  const std::string copy_dir = MakeTempDir();
  const std::string copy = copy_dir + "/db.sqlite";
  for (const std::string suffix : {"", "-wal"}) {
    if (Exists(dir + "/db.sqlite" + suffix)) WriteFile(copy + suffix, ReadFile(dir + "/db.sqlite" + suffix));
  }
  const std::string bin = ServerProcess::Binary();
  const auto admin = [&](const std::string& args, int* code) {
    std::string out;
    if (FILE* f = ::popen((bin + " admin " + args + " 2>&1").c_str(), "r")) {
      char buf[512];
      while (std::fgets(buf, sizeof buf, f) != nullptr) out += buf;
      const int status = ::pclose(f);
      *code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    }
    return out;
  };
  int code = -1;
  std::string out = admin("--db " + copy + " list", &code);
  EXPECT_EQ(code, 0) << out;
  EXPECT_THAT(out, HasSubstr("ID\tSTATE\tOWNER\tRUN_STARTS\tUNENDED\tCREATED\tMESSAGE\n"));
  EXPECT_THAT(out, HasSubstr(id + "\tRUNNING\t-\t1\t1\t20")) << "one start, which the server did not survive";
  out = admin("--db " + copy + " fail " + id + " --reason 'crashes the server'", &code);
  EXPECT_EQ(code, 0) << out;
  out = admin("--db " + copy + " list", &code);
  EXPECT_THAT(out, HasSubstr(id + "\tFAILED\t-\t1\t1\t20"));
  EXPECT_THAT(out, HasSubstr("crashes the server"));
  out = admin("--db " + copy + " cancel " + id, &code);
  EXPECT_EQ(code, 1) << out;
  EXPECT_THAT(out, HasSubstr("is already FAILED; only QUEUED or RUNNING studies can be failed or cancelled"));
  out = admin("--db " + copy + " fail st-nosuch", &code);
  EXPECT_EQ(code, 1) << out;
  EXPECT_THAT(out, HasSubstr("study 'st-nosuch' does not exist"));
  out = admin("--db " + copy + " fail", &code);
  EXPECT_EQ(code, 2) << out;
  EXPECT_THAT(out, HasSubstr("ID is required"));
  out = admin("list", &code);
  EXPECT_EQ(code, 2) << out;
  EXPECT_THAT(out, HasSubstr("--db is required"));

  ServerProcess server(copy_dir, {"--workers", "1"});
  ASSERT_TRUE(server.Start()) << server.log();
  EXPECT_THAT(server.log(), Not(HasSubstr("study replayed after restart")));
  auto s = GetStudy(server.stub(), id);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->state(), v1::STUDY_STATE_FAILED);
  EXPECT_EQ(s->message(), "crashes the server");
  out = admin("--db " + copy + " list", &code);
  EXPECT_EQ(code, 1) << out;
  EXPECT_THAT(out, HasSubstr("is in use by another process (a running hevsize-server?)"));
  EXPECT_EQ(server.Stop(), 0) << server.log();
}

// Output of a shell command (trailing newline cut); empty on failure.
std::string Run(const std::string& command) {
  std::string out;
  if (FILE* f = ::popen((command + " 2>/dev/null").c_str(), "r")) {
    char buf[256];
    while (std::fgets(buf, sizeof buf, f) != nullptr) out += buf;
    if (::pclose(f) != 0) out.clear();
  }
  while (!out.empty() && out.back() == '\n') out.pop_back();
  return out;
}

// A small ext4 file system on a loop device, mounted on `dir` with
// errors=remount-ro (root, losetup and mkfs.ext4 needed). A tmpfs cannot be
// made read-only under a running server: mount(MS_REMOUNT | MS_RDONLY)
// answers EBUSY while any file on it is open for writing (measured: with or
// without MS_BIND), and SQLite keeps db, -wal and -shm open. What does make
// a store read-only under a running server is the kernel's forced remount
// after a file-system error; trigger_fs_error raises one on purpose.
struct Ext4Disk {
  std::string dir, image, loop;
  bool mounted = false;
  std::string error;
  Ext4Disk(const std::string& d, const std::string& img) : dir(d), image(img) {
    ::mkdir(dir.c_str(), 0755);
    if (::truncate(image.c_str(), 0) != 0) WriteFile(image, "");
    if (::truncate(image.c_str(), 32 << 20) != 0) { error = "truncate"; return; }
    if (::system(("mkfs.ext4 -q -F " + image + " >/dev/null 2>&1").c_str()) != 0) { error = "mkfs.ext4"; return; }
    loop = Run("losetup -f --show " + image);
    if (loop.empty()) { error = "losetup -f"; return; }
    mounted = Mount();
    if (!mounted) error = std::string("mount ext4: ") + std::strerror(errno);
  }
  bool Mount() { return ::mount(loop.c_str(), dir.c_str(), "ext4", 0, "errors=remount-ro") == 0; }
  // The kernel's forced read-only remount; true once writes fail with EROFS.
  bool ForceReadOnly() {
    const std::string name = loop.substr(loop.rfind('/') + 1);
    WriteFile("/sys/fs/ext4/" + name + "/trigger_fs_error", "hevsize reliability test\n");
    return WaitUntil([&] {
      const int fd = ::open((dir + "/probe").c_str(), O_WRONLY | O_CREAT, 0644);
      if (fd >= 0) ::close(fd);
      return fd < 0 && errno == EROFS;
    }, 5);
  }
  // Read-write again (after the server stopped): unmount and mount anew
  // (an aborted ext4 journal refuses MS_REMOUNT back to read-write).
  bool Remount() { return ::umount(dir.c_str()) == 0 && Mount(); }
  ~Ext4Disk() {
    if (mounted) ::umount2(dir.c_str(), MNT_DETACH);
    if (!loop.empty()) ::system(("losetup -d " + loop + " >/dev/null 2>&1").c_str());
    ::unlink(image.c_str());
  }
};

// The store made read-only mid-study (the file system remounted
// read-only by the kernel, as after a disk error). The study ends FAILED
// with the reason in GetStudy (its progress cannot be stored: the server does
// not wait for a store that will not come back), SubmitStudy is refused in
// plain words (FAILED_PRECONDITION, no store internals), and once the file
// system is read-write again every row committed before the fault is there
// and integrity_check is ok.
TEST(StorageFaults, StoreMadeReadOnlyMidStudyIsSurfaced) {
  if (::geteuid() != 0) GTEST_SKIP() << "a loop-mounted ext4 needs root";
  const std::string dir = MakeTempDir();
  Ext4Disk disk(dir + "/ro-disk", dir + "/ro-disk.img");
  if (!disk.mounted) GTEST_SKIP() << "cannot mount an ext4 image here (" << disk.error << ")";
  const std::string db = disk.dir + "/db.sqlite";
  const auto t0 = Clock::now();
  std::string study_id;
  std::set<std::string> keys_before;
  int done_before = 0;
  {
    ServerProcess server(dir, {"--workers", "1"});
    server.set_db_path(db);
    ASSERT_TRUE(server.Start()) << server.log();
    ASSERT_THAT(PutShortCycle(server.stub()), IsOk());
    v1::Study study;
    ASSERT_THAT(SubmitStudy(server.stub(), SlowSmallSpec(), "read-only", &study), IsOk());
    study_id = study.id();
    ASSERT_TRUE(WaitUntil([&] {
      auto s = GetStudy(server.stub(), study.id());
      return s && s->progress().done() >= 1;
    }, 60));
    // What is committed now must survive.
    auto before = GetStudy(server.stub(), study.id());
    ASSERT_TRUE(before);
    done_before = before->progress().done();
    for (const v1::DesignEvaluation& e : ListStudyEvaluations(server.stub(), study.id())) keys_before.insert(e.key());
    ASSERT_TRUE(disk.ForceReadOnly()) << "the ext4 image did not go read-only";
    // The study ends FAILED in the server; its row cannot record that (the
    // store is read-only), so GetStudy says it in the message.
    const auto ended = [&](const v1::Study& s) {
      return s.state() == v1::STUDY_STATE_FAILED || s.message().find("FAILED (not stored)") != std::string::npos;
    };
    EXPECT_TRUE(WaitUntil([&] {
      auto s = GetStudy(server.stub(), study.id());
      return s && ended(*s);
    }, 15)) << server.log();
    auto failed = GetStudy(server.stub(), study.id());
    ASSERT_TRUE(failed);
    EXPECT_TRUE(ended(*failed)) << failed->message();
    EXPECT_THAT(failed->message(), HasSubstr("FAILED_PRECONDITION"));
    EXPECT_THAT(failed->message(), Not(HasSubstr("paused")));
    EXPECT_THAT(failed->message(), Not(HasSubstr("sqlite")));
    EXPECT_THAT(failed->message(), Not(HasSubstr("Store::")));
    v1::Study other;
    const grpc::Status refused = SubmitStudy(server.stub(), SmallSpec(), "while-read-only", &other);
    EXPECT_THAT(refused, StatusIs(grpc::StatusCode::FAILED_PRECONDITION, HasSubstr("cannot be written")));
    EXPECT_THAT(refused.error_message(), Not(HasSubstr("sqlite")));
    EXPECT_THAT(refused.error_message(), Not(HasSubstr("Store::")));
    EXPECT_THAT(server.log(), HasSubstr("study failing: storing its progress failed"));
    std::cout << "[measure] read-only mid-study: done_before=" << done_before << " failed_at_done="
              << failed->progress().done() << " message=\"" << failed->message() << "\" seconds=" << SecondsSince(t0)
              << "\n";
    EXPECT_EQ(server.Stop(), 0) << server.log();
  }
  ASSERT_TRUE(disk.Remount()) << std::strerror(errno);
  ExpectIntegrityOk(db);
  auto store = hevsize::server::Store::Open(db);
  ASSERT_THAT(store, IsOk());
  auto row = (*store)->GetStudy(study_id);
  ASSERT_THAT(row, IsOk());
  ASSERT_TRUE(row->has_value()) << "the study row was lost";
  EXPECT_GE((*row)->done, done_before);
  auto evaluations = (*store)->ListEvaluations({.study_id = study_id, .page_size = 1000});
  ASSERT_THAT(evaluations, IsOk());
  std::set<std::string> keys_after;
  for (const auto& e : evaluations->first) keys_after.insert(e.key);
  for (const std::string& k : keys_before) EXPECT_TRUE(keys_after.count(k)) << "committed evaluation lost: " << k;
  EXPECT_GE(static_cast<int>(keys_after.size()), done_before);
}

}  // namespace
}  // namespace hevsize::testing

