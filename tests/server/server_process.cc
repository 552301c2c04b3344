// Copyright 2026 The hevsize Authors.
#include "tests/server/server_process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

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
  std::vector<std::string> args = {Binary(), "--listen", "127.0.0.1:0", "--db", db_path(), "--port-file", port_file};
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
    if (in >> port_ && port_ > 0) {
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

}  // namespace hevsize::testing
