// Copyright 2026 The hevsize Authors.
//
// The evaluator role (hevsize-server --role evaluator; docs/design/scale-out.md):
// a stateless DP evaluator replica. It serves only the internal
// EvaluatorService (server/evaluation/evaluator_service.h) and the health
// service, with no database: --workers designs at once, each connection closed
// after --max-connection-age-s so that coordinators re-resolve and find new
// replicas.
//
// Ownership and order: an Evaluator owns its metrics, its service and its
// gRPC server, declared in that order so that they are destroyed in reverse
// (the server before the service it calls, the metrics last).
//
// Thread safety: Start, Shutdown and the destructor from one thread; port()
// from any.
#ifndef HEVSIZE_SERVER_APP_EVALUATOR_H_
#define HEVSIZE_SERVER_APP_EVALUATOR_H_

#include <memory>

#include <grpcpp/grpcpp.h>

#include "engine/common/status.h"
#include "server/app/server_config.h"
#include "server/evaluation/evaluator_service.h"
#include "server/observability/metrics.h"

namespace hevsize::server {

class Evaluator {
 public:
  // Starts an evaluator of a validated `config` (role kEvaluator): listening,
  // SERVING, the port file written. An error (logged by the caller) when a
  // port cannot be bound or the port file cannot be written.
  static StatusOr<std::unique_ptr<Evaluator>> Start(const ServerConfig& config);

  ~Evaluator();  // Shutdown()
  Evaluator(const Evaluator&) = delete;
  Evaluator& operator=(const Evaluator&) = delete;

  int port() const { return port_; }

  // NOT_SERVING first (coordinators stop sending work here), then running
  // evaluations get up to 2 s to finish; every call still open after that
  // is cancelled (a coordinator computes a cancelled design elsewhere).
  // Idempotent.
  void Shutdown();

 private:
  Evaluator() = default;

  ServerMetrics metrics_;
  std::unique_ptr<EvaluatorServiceImpl> service_;
  std::unique_ptr<grpc::Server> grpc_server_;
  int port_ = 0;
  bool serving_ = false;  // Start completed
  bool stopped_ = false;
};

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_APP_EVALUATOR_H_
