// Copyright 2026 The hevsize Authors.
#include "server/app/run.h"

#include <pthread.h>
#include <signal.h>

#include <iostream>
#include <memory>
#include <string>

#include "engine/common/log.h"
#include "server/app/coordinator.h"
#include "server/app/evaluator.h"
#include "server/observability/health_probe.h"

namespace hevsize::server {
namespace {

constexpr log::Logger kLog("server");

// Runs the started `role` until SIGTERM or SIGINT (blocked in `signals`),
// then shuts it down.
template <typename Role>
int ServeUntilSignal(const sigset_t& signals, StatusOr<std::unique_ptr<Role>> role) {
  if (!role.ok()) {
    kLog.Error(role.status().ToString());
    return 1;
  }
  int sig = 0;
  sigwait(&signals, &sig);
  kLog.Info("shutting down", {{"signal", sig == SIGTERM ? "SIGTERM" : "SIGINT"}});
  (*role)->Shutdown();
  return 0;
}

}  // namespace

int RunServer(const ServerConfig& config) {
  log::SetFormat(*log::ParseFormat(config.log_format));
  log::SetMinLevel(*log::ParseLevel(config.log_level));
  if (!config.probe.empty()) {
    auto status = ProbeHealth(config.probe, "", 5.0);
    std::cout << (status.ok() ? *status : status.status().ToString()) << "\n";
    return status.ok() && *status == "SERVING" ? 0 : 1;
  }
  // Block the shutdown signals in every thread; this one waits for them.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  if (config.role == ServerRole::kEvaluator) return ServeUntilSignal(signals, Evaluator::Start(config));
  return ServeUntilSignal(signals, Coordinator::Start(config));
}

}  // namespace hevsize::server
