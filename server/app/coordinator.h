// Copyright 2026 The hevsize Authors.
//
// The server role (hevsize-server's default): the sizing service with its
// SQLite database, its study manager, the evaluation cache (a coordinator of
// evaluator replicas with --evaluators; docs/design/scale-out.md), /metrics
// and the dashboard (--http-listen).
//
// Ownership and order: a Coordinator owns every component and declares them
// in dependency order, so that destruction (the reverse) stops each
// component before what it uses: the metrics (read by the scrape of every
// other component's gauges) are declared first and destroyed last; then the
// store, the cycle registry, the remote evaluators (used by the cache), the
// cache, the study manager, the gRPC service and server, the dashboard's own
// read-only store, service, API, event feed and HTTP server, and the
// database-file watch. Shutdown() stops them explicitly in the order below.
//
// Thread safety: Start, Shutdown and the destructor from one thread; the
// accessors from any.
#ifndef HEVSIZE_SERVER_APP_COORDINATOR_H_
#define HEVSIZE_SERVER_APP_COORDINATOR_H_

#include <memory>
#include <thread>

#include <grpcpp/grpcpp.h>

#include "absl/base/thread_annotations.h"
#include "engine/common/status.h"
#include "server/app/server_config.h"
#include "server/common/mutex.h"
#include "server/evaluation/cycle_registry.h"
#include "server/evaluation/evaluation_cache.h"
#include "server/evaluation/remote_evaluator.h"
#include "server/http/http_api.h"
#include "server/http/http_events.h"
#include "server/http/http_server.h"
#include "server/observability/metrics.h"
#include "server/rpc/sizing_service.h"
#include "server/store/store.h"
#include "server/study/study_manager.h"

namespace hevsize::server {

class Coordinator {
 public:
  // Starts the server of a validated `config` (role kServer): the database
  // opened (its directories created; a schema-1 database migrated), the
  // cycles loaded, gRPC listening and SERVING, /metrics and the dashboard
  // when asked for, the port files written, the studies left RUNNING by the
  // last run replayed, and the database file watched. An error (logged by
  // the caller) when any of these fails; what was started is stopped again.
  static StatusOr<std::unique_ptr<Coordinator>> Start(const ServerConfig& config);

  ~Coordinator();  // Shutdown()
  Coordinator(const Coordinator&) = delete;
  Coordinator& operator=(const Coordinator&) = delete;

  int port() const { return port_; }
  int http_port() const { return http_server_ ? http_server_->port() : 0; }  // 0 without --http-listen

  // Graceful: NOT_SERVING, the dashboard's streams end, the study manager
  // stops taking work (running batches finish; their studies stay RUNNING
  // and are replayed at the next start), gRPC stops (calls get 0.5 s), the
  // metrics port closes, the database closes. Idempotent.
  void Shutdown();

 private:
  explicit Coordinator(const ServerConfig& config);
  Status StartDashboard(const hevsize::v1::ServerInfo& info);
  void WatchDatabaseFile();

  ServerConfig config_;
  ServerMetrics metrics_;
  std::unique_ptr<Store> store_;
  std::unique_ptr<CycleRegistry> cycles_;
  std::unique_ptr<RemoteEvaluator> remote_;
  std::unique_ptr<EvaluationCache> cache_;
  std::unique_ptr<StudyManager> manager_;
  std::unique_ptr<SizingServiceImpl> service_;
  std::unique_ptr<grpc::Server> grpc_server_;
  int port_ = 0;
  // The dashboard: its own read-only store connections and its own service
  // instance over them (the gRPC service's handlers, never its threads or
  // connections); its event streams share the gRPC watch limits.
  std::unique_ptr<Store> http_store_;
  std::unique_ptr<SizingServiceImpl> http_service_;
  std::unique_ptr<DashboardApi> http_api_;
  std::unique_ptr<StudyEventFeed> http_feed_;
  std::unique_ptr<HttpServer> http_server_;
  // The database-file watch (WatchDatabaseFile), stopped through stop_watch_.
  Mutex watch_mu_;
  CondVar watch_cv_;
  bool stop_watch_ ABSL_GUARDED_BY(watch_mu_) = false;
  std::thread db_watch_;
  bool serving_ = false;  // Start completed
  bool stopped_ = false;
};

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_APP_COORDINATOR_H_
