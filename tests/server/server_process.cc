// Copyright 2026 The hevsize Authors.
#include "tests/server/server_process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>
#include <regex>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace hevsize::testing {

std::string ServerProcess::Binary() { return HEVSIZE_SERVER_BIN; }

ServerProcess::ServerProcess(std::string dir, std::vector<std::string> extra_args, std::vector<std::string> env)
    : dir_(std::move(dir)), extra_args_(std::move(extra_args)), env_(std::move(env)) {}

ServerProcess::~ServerProcess() {
  if (pid_ > 0) Stop();
}

std::string ServerProcess::log() const {
  std::ifstream in(dir_ + "/server.log");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool ServerProcess::Start() {
  const std::string port_file = dir_ + "/port";
  ::unlink(port_file.c_str());
  bool evaluator = false;
  for (size_t i = 0; i + 1 < extra_args_.size(); ++i) {
    evaluator = evaluator || (extra_args_[i] == "--role" && extra_args_[i + 1] == "evaluator");
  }
  std::vector<std::string> args = {Binary(), "--listen", "127.0.0.1:0", "--port-file", port_file};
  if (!evaluator) {
    args.push_back("--db");
    args.push_back(db_path());
  }
  const std::string http_port_file = dir_ + "/http_port";
  if (dashboard_) {
    ::unlink(http_port_file.c_str());
    args.insert(args.end(), {"--http-listen", "127.0.0.1:" + std::to_string(http_port_), "--http-port-file",
                             http_port_file});
  }
  args.insert(args.end(), extra_args_.begin(), extra_args_.end());
  // The child's environment, built before fork (the child only calls
  // async-signal-safe functions): the test's own, with env_ added/overriding.
  std::vector<std::string> env_strings;
  if (!env_.empty()) {
    for (char** e = environ; e != nullptr && *e != nullptr; ++e) {
      const std::string entry = *e;
      const std::string name = entry.substr(0, entry.find('='));
      bool overridden = false;
      for (const std::string& x : env_) overridden = overridden || x.substr(0, x.find('=')) == name;
      if (!overridden) env_strings.push_back(entry);
    }
    env_strings.insert(env_strings.end(), env_.begin(), env_.end());
  }
  std::vector<char*> envp;
  for (std::string& e : env_strings) envp.push_back(e.data());
  envp.push_back(nullptr);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string log_path = dir_ + "/server.log";
  pid_ = ::fork();
  if (pid_ == 0) {
    const int fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    ::dup2(fd, 2);
    ::dup2(fd, 1);
    if (env_.empty()) {
      ::execv(argv[0], argv.data());
    } else {
      ::execve(argv[0], argv.data(), envp.data());
    }
    ::_exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < deadline) {
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      pid_ = -1;
      return false;
    }
    std::ifstream in(port_file);
    std::ifstream http_in(http_port_file);
    if (in >> port_ && port_ > 0 && (!dashboard_ || (http_in >> http_port_ && http_port_ > 0))) {
      channel_ = grpc::CreateChannel(address(), credentials_);
      if (channel_->WaitForConnected(std::chrono::system_clock::now() + std::chrono::seconds(10))) {
        stub_ = hevsize::v1::SizingService::NewStub(channel_);
        return true;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  Kill();
  return false;
}

int ServerProcess::WaitExit(int timeout_ms) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (pid_ > 0 && std::chrono::steady_clock::now() < deadline) {
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      pid_ = -1;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return exit_code_;
}

int ServerProcess::Stop() {
  if (pid_ <= 0) return exit_code_;
  ::kill(pid_, SIGTERM);
  int status = 0;
  ::waitpid(pid_, &status, 0);
  exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  pid_ = -1;
  stub_.reset();
  channel_.reset();
  return exit_code_;
}

void ServerProcess::Kill() {
  if (pid_ <= 0) return;
  ::kill(pid_, SIGKILL);
  int status = 0;
  ::waitpid(pid_, &status, 0);
  exit_code_ = 128 + SIGKILL;
  pid_ = -1;
  stub_.reset();
  channel_.reset();
}

std::unique_ptr<hevsize::v1::SizingService::Stub> ServerProcess::NewStub() const {
  return hevsize::v1::SizingService::NewStub(grpc::CreateChannel(address(), credentials_));
}

hevsize::v1::Study WaitFinished(hevsize::v1::SizingService::Stub* stub, const std::string& id, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  hevsize::v1::Study s;
  // A server that died (a crash, a sanitizer report) answers UNAVAILABLE
  // for ever: give up after kGoneS of nothing else instead of waiting for the
  // whole timeout (or CTest's). Restarts within a test take ~1 s.
  constexpr double kGoneS = 15;
  bool unavailable = false;
  auto unavailable_since = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() < deadline) {
    hevsize::v1::GetStudyRequest get;
    get.set_id(id);
    const grpc::Status status = stub->GetStudy(Deadline().get(), get, &s);
    if (status.ok() && s.state() >= hevsize::v1::STUDY_STATE_SUCCEEDED) return s;
    if (status.error_code() == grpc::StatusCode::UNAVAILABLE) {
      const auto now = std::chrono::steady_clock::now();
      if (!unavailable) unavailable_since = now;
      unavailable = true;
      if (std::chrono::duration<double>(now - unavailable_since).count() > kGoneS) {
        ADD_FAILURE() << "study " << id << ": the server has answered UNAVAILABLE for " << kGoneS
                      << " s (did it exit? see its log): " << status.error_message();
        return s;
      }
    } else {
      unavailable = false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ADD_FAILURE() << "study " << id << " did not finish within " << timeout_s << " s";
  return s;
}

hevsize::v1::Study SubmitAndWait(hevsize::v1::SizingService::Stub* stub, const hevsize::v1::StudySpec& spec,
                                 double timeout_s) {
  hevsize::v1::SubmitStudyRequest req;
  *req.mutable_spec() = spec;
  hevsize::v1::Study study;
  const grpc::Status s = stub->SubmitStudy(Deadline().get(), req, &study);
  if (!s.ok()) {
    ADD_FAILURE() << "SubmitStudy: " << s.error_message();
    return study;
  }
  return WaitFinished(stub, study.id(), timeout_s);
}

grpc::Status PutShortCycle(hevsize::v1::SizingService::Stub* stub) {
  hevsize::v1::PutCycleRequest req;
  req.set_name("short");
  req.set_csv(ShortCycleCsv());
  hevsize::v1::Cycle resp;
  return stub->PutCycle(Deadline().get(), req, &resp);
}

std::string ShortCycleCsv() {
  std::ostringstream o;
  o << "time_s,speed_mps\n";
  for (int t = 0; t <= 100; ++t) {
    double v = 0;
    if (t >= 5 && t < 30) v = 0.45 * (t - 5);
    if (t >= 30 && t < 75) v = 11.25;
    if (t >= 75 && t < 95) v = 11.25 - 0.5625 * (t - 75);
    o << t << "," << v << "\n";
  }
  return o.str();
}

hevsize::v1::DesignVariables BaselineDesignProto() {
  hevsize::v1::DesignVariables d;
  d.set_mot_tor(1);
  d.set_mot_spd(1);
  d.set_motorp(1);
  d.set_vdscale(1);
  d.set_sscale(1);
  d.set_bat_num(1);
  d.set_bat_ah(1);
  d.set_i0(4.769);
  return d;
}

hevsize::v1::StudySpec SmallSpec() {
  hevsize::v1::StudySpec s;
  s.set_name("small");
  s.add_cycles()->set_name("short");
  const char* names[] = {"mot_tor", "mot_spd", "vdscale", "sscale", "bat_num", "bat_ah"};
  for (const char* n : names) {
    hevsize::v1::VariableSpec* v = s.add_variables();
    v->set_name(n);
    v->set_fixed(true);
  }
  hevsize::v1::VariableSpec* m = s.add_variables();
  m->set_name("motorp");
  m->set_lower(0.8);
  m->set_upper(1.2);
  hevsize::v1::VariableSpec* i = s.add_variables();
  i->set_name("i0");
  i->set_lower(3.5);
  i->set_upper(5.5);
  s.set_doe_size(6);
  s.set_max_iterations(3);
  return s;
}

std::unique_ptr<grpc::ClientContext> Deadline(double seconds) {
  auto ctx = std::make_unique<grpc::ClientContext>();
  ctx->set_deadline(std::chrono::system_clock::now() +
                    std::chrono::milliseconds(static_cast<long long>(seconds * 1000)));
  return ctx;
}

std::vector<hevsize::v1::DesignEvaluation> ListStudyEvaluations(hevsize::v1::SizingService::Stub* stub,
                                                               const std::string& id) {
  std::vector<hevsize::v1::DesignEvaluation> out;
  hevsize::v1::ListEvaluationsRequest req;
  req.set_study_id(id);
  req.set_page_size(7);  // several pages
  for (int page = 0; page < 1000; ++page) {
    hevsize::v1::ListEvaluationsResponse resp;
    const grpc::Status s = stub->ListEvaluations(Deadline().get(), req, &resp);
    if (!s.ok()) {
      ADD_FAILURE() << "ListEvaluations: " << s.error_message();
      break;
    }
    for (const hevsize::v1::DesignEvaluation& e : resp.evaluations()) out.push_back(e);
    if (resp.next_page_token().empty()) break;
    req.set_page_token(resp.next_page_token());
  }
  return out;
}

bool WaitUntil(const std::function<bool()>& pred, double timeout_s) {
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::milliseconds(static_cast<int>(timeout_s * 1000));
  while (Clock::now() < deadline) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return pred();
}

double ProcStatus(pid_t pid, const std::string& field) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  const std::string prefix = field + ":";
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(prefix, 0) == 0) return std::strtod(line.c_str() + prefix.size(), nullptr);
  }
  return -1;
}

double RssMb(pid_t pid) { return ProcStatus(pid, "VmRSS") / 1024.0; }

RssPeak::RssPeak(pid_t pid)
    : thread_([this, pid] {
        while (!stop_.load()) {
          peak_ = std::max(peak_, RssMb(pid));
          std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
        peak_ = std::max(peak_, RssMb(pid));
      }) {}

double RssPeak::Stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  return peak_;
}

int MetricsPortFromLog(const std::string& log) {
  std::smatch match;
  static const std::regex kLine(R"(msg="metrics listening" address=[0-9.]+:([0-9]+))");
  return std::regex_search(log, match, kLine) ? std::stoi(match[1]) : 0;
}

// The value of the sample whose name-and-labels are exactly `series`
// (e.g. `hevsize_studies{state="QUEUED"}`); 0 when absent.
double MetricSample(const std::string& text, const std::string& series) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.size() > series.size() && line.compare(0, series.size(), series) == 0 && line[series.size()] == ' ') {
      return std::stod(line.substr(series.size() + 1));
    }
  }
  return 0;
}

// The sum of the samples whose line starts with `prefix`.
double MetricSum(const std::string& text, const std::string& prefix) {
  std::istringstream in(text);
  std::string line;
  double sum = 0;
  while (std::getline(in, line)) {
    if (line.compare(0, prefix.size(), prefix) == 0) sum += std::stod(line.substr(line.rfind(' ') + 1));
  }
  return sum;
}

// GET /metrics from 127.0.0.1:port (HTTP/1.0: the server closes after the
// body). The body, or "" with a test failure.
std::string ScrapeMetrics(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (fd < 0 || ::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ADD_FAILURE() << "cannot connect to 127.0.0.1:" << port;
    if (fd >= 0) ::close(fd);
    return "";
  }
  const std::string request = "GET /metrics HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n";
  EXPECT_EQ(::send(fd, request.data(), request.size(), 0), static_cast<ssize_t>(request.size()));
  std::string reply;
  char buf[8192];
  for (ssize_t n; (n = ::recv(fd, buf, sizeof buf, 0)) > 0;) reply.append(buf, static_cast<size_t>(n));
  ::close(fd);
  const std::size_t body = reply.find("\r\n\r\n");
  EXPECT_THAT(reply.substr(0, reply.find("\r\n")), ::testing::HasSubstr(" 200 "));
  EXPECT_NE(body, std::string::npos);
  return body == std::string::npos ? "" : reply.substr(body + 4);
}

}  // namespace hevsize::testing
