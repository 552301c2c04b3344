// Copyright 2026 The hevsize Authors.
#include "server/app/coordinator.h"

#include <sys/stat.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <string>
#include <utility>

#include <grpcpp/health_check_service_interface.h>

#include "engine/common/log.h"
#include "engine/powertrain/model_parameters.h"
#include "server/app/listener.h"
#include "server/study/study_record.h"

namespace hevsize::server {
namespace {

constexpr log::Logger kLog("server");

// How often the database file's identity is checked.
constexpr std::chrono::milliseconds kDatabaseWatchPeriod(1000);

// mkdir -p of the directory holding `path`.
Status MakeParentDirs(const std::string& path) {
  for (size_t pos = path.find('/', 1); pos != std::string::npos; pos = path.find('/', pos + 1)) {
    const std::string dir = path.substr(0, pos);
    if (::mkdir(dir.c_str(), 0755) != 0 && errno != EEXIST) {
      return FailedPreconditionError("cannot create the directory " + dir + " of the database " + path + ": " +
                                     std::strerror(errno));
    }
  }
  return OkStatus();
}

// `s` with `context` before its message.
Status Context(const std::string& context, const Status& s) { return Status(s.code(), context + s.message()); }

}  // namespace

Coordinator::Coordinator(const ServerConfig& config) : config_(config) {}

Coordinator::~Coordinator() { Shutdown(); }

StatusOr<std::unique_ptr<Coordinator>> Coordinator::Start(const ServerConfig& config) {
  std::unique_ptr<Coordinator> c(new Coordinator(config));
  const std::string& db = config.db;
  if (Status s = MakeParentDirs(db); !s.ok()) return s;
  // A schema-1 database is migrated with its specs and evaluation details
  // converted to protos (their JSON is kept), so that reads parse no JSON.
  StoreOptions store_options;
  ServerMetrics* metrics = &c->metrics_;
  store_options.on_commit = [metrics](double s, std::size_t n, bool ok) { metrics->RecordCommit(s, n, ok); };
  store_options.legacy_upgrade = {UpgradeLegacySpecJson, UpgradeLegacyDetailJson};
  store_options.exclusive = true;  // one server per file; `hevsize-server admin` refuses it while held
  auto store = Store::Open(db, store_options);
  if (!store.ok()) return Context("cannot open the database " + db + ": ", store.status());
  c->store_ = std::move(*store);
  const engine::ModelParameters params = engine::DefaultModel();
  auto cycles = CycleRegistry::Create(c->store_.get(), config.cycles_dir, params.time_step_s);
  if (!cycles.ok()) return Context("cannot load cycles: ", cycles.status());
  c->cycles_ = std::move(*cycles);
  if (!config.remote.target.empty()) {
    auto remote = RemoteEvaluator::Create(config.remote, metrics);
    if (!remote.ok()) return Context("cannot set up the evaluators: ", remote.status());
    c->remote_ = std::move(*remote);
  }
  c->cache_ = std::make_unique<EvaluationCache>(c->store_.get(), config.workers, metrics, c->remote_.get());
  StudyManagerOptions manager_options{.max_concurrent = config.concurrent_studies,
                                      .queue_capacity = config.queue_size,
                                      .max_queued_per_owner = config.max_queued_studies_per_owner,
                                      .max_study_restarts = config.max_study_restarts,
                                      .limits = config.limits};
  // Test seam: abort after N DP runs of a study (the crash-loop tests,
  // docs/design/reliability.md).
  if (const char* n = std::getenv("HEVSIZE_TEST_ABORT_AFTER_EVALUATIONS"); n != nullptr && *n) {
    manager_options.abort_after_evaluations = std::atoi(n);
    kLog.Warning("HEVSIZE_TEST_ABORT_AFTER_EVALUATIONS is set: the server aborts after that many DP runs of a "
                 "study (a test seam)",
                 {{"evaluations", manager_options.abort_after_evaluations}});
  }
  c->manager_ = std::make_unique<StudyManager>(c->store_.get(), c->cache_.get(), c->cycles_.get(), manager_options);
  auto context = c->manager_->ContextFor(params, {engine::StudyCycleSpec{}}, engine::DpOptions{});
  if (!context.ok()) return Context("cannot build the default study context: ", context.status());
  hevsize::v1::ServerInfo info = BaseServerInfo(params, context->fingerprint, config.limits);
  info.set_workers(config.workers);
  info.set_concurrent_studies(config.concurrent_studies);
  info.set_queue_size(config.queue_size);
  info.set_max_message_bytes(config.max_message_bytes);
  info.set_max_watch_streams(config.service_limits.max_watch_streams);
  info.set_max_watch_streams_per_caller(config.service_limits.max_watch_streams_per_caller);
  info.set_max_queued_studies_per_owner(config.max_queued_studies_per_owner);
  c->service_ = std::make_unique<SizingServiceImpl>(c->store_.get(), c->cache_.get(), c->cycles_.get(),
                                                    c->manager_.get(), info, config.limits, config.service_limits,
                                                    config.tokens);

  grpc::EnableDefaultHealthCheckService(true);
  auto server = StartGrpcServer(config.listen, config.tls, config.tokens, c->service_.get(), config.max_message_bytes,
                                metrics, &c->port_);
  if (!server.ok()) return server.status();
  c->grpc_server_ = std::move(*server);
  const std::string host = HostOf(config.listen);
  kLog.Info("listening", {{"address", host + ":" + std::to_string(c->port_)},
                          {"db", db},
                          {"workers", config.workers},
                          {"concurrent_studies", config.concurrent_studies},
                          {"queue_size", config.queue_size},
                          {"max_dp_memory_mb", config.limits.max_dp_memory_mb},
                          {"max_cycle_samples", config.limits.max_cycle_samples},
                          {"max_study_memory_mb", config.limits.max_study_memory_mb},
                          {"max_study_evaluations", config.limits.max_study_evaluations},
                          {"tls", TlsMode(config.tls)},
                          {"tokens", config.tokens ? static_cast<int>(config.tokens->entries().size()) : 0}});
  if (!config.metrics_listen.empty()) {
    StudyManager* manager = c->manager_.get();
    EvaluationCache* cache = c->cache_.get();
    Store* st = c->store_.get();
    c->metrics_.SetSources({[manager] { return manager->QueueDepth(); }, [cache] { return cache->InFlight(); },
                            [st] { return st->CountStudiesByState(); }, db});
    if (Status s = ListenMetrics(metrics, config.metrics_listen); !s.ok()) return s;
  }
  if (!config.http.listen.empty()) {
    if (Status s = c->StartDashboard(info); !s.ok()) return s;
  }
  if (!IsLoopbackHost(host) && config.tls.cert.empty() && !config.tokens) {
    kLog.Warning("listening on a non-loopback address without TLS or tokens: anyone who reaches the port may "
                 "read, submit and cancel studies in plaintext (see --tls-cert, --tokens)",
                 {{"address", host + ":" + std::to_string(c->port_)}});
  }
  if (Status s = WritePortFile(config.port_file, c->port_); !s.ok()) return s;
  if (Status s = c->manager_->Start(); !s.ok()) return Context("cannot start the study manager: ", s);
  c->grpc_server_->GetHealthCheckService()->SetServingStatus(true);
  c->db_watch_ = std::thread([raw = c.get()] { raw->WatchDatabaseFile(); });
  c->serving_ = true;
  return c;
}

Status Coordinator::StartDashboard(const hevsize::v1::ServerInfo& info) {
  StoreOptions ro;
  ro.read_connections = 4;
  auto opened = Store::OpenReadOnly(config_.db, ro);
  if (!opened.ok()) return Context("cannot open the database read-only for the dashboard: ", opened.status());
  http_store_ = std::move(opened).value();
  http_service_ = std::make_unique<SizingServiceImpl>(http_store_.get(), cache_.get(), cycles_.get(), manager_.get(),
                                                      info, config_.limits, config_.service_limits, config_.tokens);
  http_api_ = std::make_unique<DashboardApi>(http_service_.get(), http_store_.get(), config_.tokens);
  http_feed_ = std::make_unique<StudyEventFeed>(http_store_.get(), manager_.get(), service_.get(), config_.http_events);
  http_server_ = std::make_unique<HttpServer>(http_api_.get(), http_feed_.get(), config_.http_events.max_streams,
                                              config_.http);
  if (Status s = http_server_->Start(); !s.ok()) return s;
  const std::string address = HostOf(config_.http.listen) + ":" + std::to_string(http_server_->port());
  kLog.Info("dashboard listening", {{"address", address}, {"max_event_streams", config_.http_events.max_streams}});
  if (!IsLoopbackHost(HostOf(config_.http.listen)) && !config_.tokens) {
    kLog.Warning("the dashboard listens on a non-loopback address without --tokens: anyone who reaches it may "
                 "read every study (plain HTTP)",
                 {{"address", address}});
  }
  return WritePortFile(config_.http_port_file, http_server_->port());
}

// Deleted or replaced while open (another inode or device at the path), the
// database file makes the server go NOT_SERVING with a loud log line; the
// store refuses every write from then on, and the running and queued
// studies end FAILED in memory (StudyManager::StoreLost).
void Coordinator::WatchDatabaseFile() {
  for (;;) {
    {
      MutexLock lock(&watch_mu_);  // not held over the file check: Shutdown never waits for it
      if (!stop_watch_) watch_cv_.WaitWithTimeout(&watch_mu_, kDatabaseWatchPeriod);
      if (stop_watch_) return;
    }
    if (Status s = store_->CheckFileIdentity(); !s.ok()) {
      kLog.Error("DATABASE FILE LOST: " + s.message() +
                     "; health is NOT_SERVING and writes are refused; restart the server on a good file",
                 {{"db", config_.db}});
      grpc_server_->GetHealthCheckService()->SetServingStatus(false);
      manager_->StoreLost(s);  // its studies end FAILED (in memory) and stop computing
      return;
    }
  }
}

void Coordinator::Shutdown() {
  if (stopped_) return;
  stopped_ = true;
  if (db_watch_.joinable()) {
    {
      MutexLock lock(&watch_mu_);
      stop_watch_ = true;
    }
    watch_cv_.SignalAll();
    db_watch_.join();
  }
  if (grpc_server_) grpc_server_->GetHealthCheckService()->SetServingStatus(false);
  if (http_server_) http_server_->Stop();  // its streams end; it reads no more
  if (manager_) manager_->Shutdown();      // running batches finish; their studies stay RUNNING for replay
  if (grpc_server_) {
    grpc_server_->Shutdown(std::chrono::system_clock::now() + std::chrono::milliseconds(500));
    grpc_server_->Wait();
  }
  metrics_.Stop();  // no scrape reads the manager, cache or store from here on
  if (serving_) {
    kLog.Info("stopped", {{"computed", cache_->computed()},
                          {"cache_hits", cache_->hits()},
                          {"computed_remotely", cache_->computed_remotely()},
                          {"remote_fallbacks", cache_->remote_fallbacks()}});
  }
}

}  // namespace hevsize::server
