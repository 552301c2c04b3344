// Copyright 2026 The hevsize Authors.
#include "server/app/evaluator.h"

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>
#include <utility>

#include <grpcpp/health_check_service_interface.h>

#include "engine/common/log.h"
#include "server/app/listener.h"
#include "server/evaluation/remote_evaluator.h"

namespace hevsize::server {
namespace {

constexpr log::Logger kLog("server");

// Running evaluations get this long to finish at shutdown.
constexpr auto kEvaluatorDrain = std::chrono::seconds(2);

}  // namespace

Evaluator::~Evaluator() { Shutdown(); }

StatusOr<std::unique_ptr<Evaluator>> Evaluator::Start(const ServerConfig& config) {
  std::unique_ptr<Evaluator> e(new Evaluator());
  char hostname[256] = {};
  ::gethostname(hostname, sizeof hostname - 1);
  EvaluatorOptions options;
  options.slots = config.workers;
  options.name = hostname;
  options.limits = config.limits;
  if (const char* salt = std::getenv("HEVSIZE_TEST_FINGERPRINT_SALT"); salt != nullptr && *salt) {
    options.fingerprint_salt = salt;
    kLog.Warning("HEVSIZE_TEST_FINGERPRINT_SALT is set: this evaluator computes another model fingerprint "
                 "(a test seam; coordinators refuse it)");
  }
  e->service_ = std::make_unique<EvaluatorServiceImpl>(options, &e->metrics_);
  grpc::EnableDefaultHealthCheckService(true);
  const int age_ms = config.max_connection_age_s * 1000;
  auto server = StartGrpcServer(config.listen, config.tls, config.tokens, e->service_.get(), config.max_message_bytes,
                                &e->metrics_, &e->port_, [age_ms](grpc::ServerBuilder& builder) {
                                  // Coordinators re-resolve when a connection ends: new
                                  // replicas get work. Running calls get the grace period.
                                  builder.AddChannelArgument(GRPC_ARG_MAX_CONNECTION_AGE_MS, age_ms);
                                  builder.AddChannelArgument(GRPC_ARG_MAX_CONNECTION_AGE_GRACE_MS, 600 * 1000);
                                });
  if (!server.ok()) return server.status();
  e->grpc_server_ = std::move(*server);
  const std::string address = HostOf(config.listen) + ":" + std::to_string(e->port_);
  kLog.Info("evaluator listening", {{"address", address},
                                    {"slots", config.workers},
                                    {"max_dp_memory_mb", config.limits.max_dp_memory_mb},
                                    {"max_cycle_samples", config.limits.max_cycle_samples},
                                    {"max_connection_age_s", config.max_connection_age_s},
                                    {"tls", TlsMode(config.tls)},
                                    {"tokens", config.tokens ? static_cast<int>(config.tokens->entries().size()) : 0}});
  if (!config.metrics_listen.empty()) {
    MetricsSources sources;
    EvaluatorServiceImpl* service = e->service_.get();
    sources.evaluations_in_flight = [service] { return service->InFlight(); };
    e->metrics_.SetSources(std::move(sources));
    if (Status s = ListenMetrics(&e->metrics_, config.metrics_listen); !s.ok()) return s;
  }
  if (!IsLoopbackHost(HostOf(config.listen)) && config.tls.cert.empty() && !config.tokens) {
    kLog.Warning("evaluator listening on a non-loopback address without TLS or tokens (--allow-insecure-listen): "
                 "anyone who reaches the port may use its cores (see --tls-cert, --tokens)",
                 {{"address", address}});
  }
  if (Status s = WritePortFile(config.port_file, e->port_); !s.ok()) return s;
  e->grpc_server_->GetHealthCheckService()->SetServingStatus(kEvaluatorHealthService, true);
  e->grpc_server_->GetHealthCheckService()->SetServingStatus(true);
  e->serving_ = true;
  return e;
}

void Evaluator::Shutdown() {
  if (stopped_) return;
  stopped_ = true;
  if (grpc_server_) {
    grpc_server_->GetHealthCheckService()->SetServingStatus(false);
    const auto drain_until = std::chrono::steady_clock::now() + kEvaluatorDrain;
    while (service_->InFlight() > 0 && std::chrono::steady_clock::now() < drain_until) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    grpc_server_->Shutdown(std::chrono::system_clock::now());
    grpc_server_->Wait();
  }
  metrics_.Stop();
  if (serving_) kLog.Info("stopped", {{"served", service_->served()}});
}

}  // namespace hevsize::server
