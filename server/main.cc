// Copyright 2026 The hevsize Authors.
//
// hevsize-server: the long-running sizing service.
//
//   hevsize-server [--listen 127.0.0.1:50051] [--db PATH] [--workers N]
//                  [--concurrent-studies N] [--queue-size N] [--cycles-dir DIR]
//                  [--max-dp-memory-mb MB] [--max-cycle-samples N]
//                  [--port-file FILE] [--log-format logfmt|json]
//                  [--log-level debug|info|warning|error]
//                  [--metrics-listen HOST:PORT]
//   hevsize-server --probe HOST:PORT   health check (grpc.health.v1): exit 0
//                                      when SERVING, else 1 (server/health_probe.h)
//                  [--tls-cert FILE --tls-key FILE [--tls-client-ca FILE]
//                   [--tls-reload-s N]] [--tokens FILE]
//   hevsize-server -h|--help      every flag with its default and range; exit 0
//   hevsize-server --version      "hevsize-server <version>"; exit 0
//
// A bad flag or value exits 2 with a message naming the flag. Logs are
// structured lines on stderr (engine/common/log.h: logfmt "ts=... level=...
// component=... msg=..." or one JSON object per line). SIGTERM or SIGINT
// shuts down gracefully: stop accepting studies, let the running evaluation
// batches finish (their studies stay RUNNING and are replayed at the next
// start), stop the gRPC server, close the database cleanly.
//
// Security (README "Security"; server/tls.h, server/auth.h): --tls-cert and
// --tls-key serve TLS (reloaded when the files change), --tls-client-ca
// requires client certificates (mutual TLS), --tokens requires a bearer
// token with a role on every call but health checks. Without them the port
// is plaintext and open to anyone who reaches it; a non-loopback --listen
// without TLS or tokens logs a warning at start.
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>
#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>

#include "engine/common/log.h"
#include "engine/common/version.h"
#include "engine/powertrain/model_parameters.h"
#include "server/cycle_registry.h"
#include "tools/cli/validators.h"
#include "server/auth.h"
#include "server/evaluation_cache.h"
#include "server/health_probe.h"
#include "server/metrics.h"
#include "server/rpc_logging.h"
#include "server/sizing_service.h"
#include "server/store.h"
#include "server/study_manager.h"
#include "server/tls.h"

namespace {

constexpr hevsize::log::Logger kLog("server");

std::string DefaultDbPath() {
  std::string base;
  if (const char* x = std::getenv("XDG_DATA_HOME"); x != nullptr && *x) {
    base = x;
  } else if (const char* h = std::getenv("HOME"); h != nullptr && *h) {
    base = std::string(h) + "/.local/share";
  } else {
    base = "/tmp";
  }
  return base + "/hevsize/hevsize.db";
}

// mkdir -p of the directory holding `path`.
bool MakeParentDirs(const std::string& path) {
  for (size_t pos = path.find('/', 1); pos != std::string::npos; pos = path.find('/', pos + 1)) {
    const std::string dir = path.substr(0, pos);
    if (::mkdir(dir.c_str(), 0755) != 0 && errno != EEXIST) return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace hevsize;
  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::string listen = "127.0.0.1:50051";
  std::string db = DefaultDbPath();
  int workers = hw;
  int concurrent = 1;
  int queue_size = 64;
  std::string cycles_dir;
  std::string port_file;
  std::string log_format = "logfmt";
  std::string log_level = "info";
  std::string metrics_listen;
  std::string probe;
  server::RequestLimits limits;
  server::ServiceLimits service_limits;
  int max_queued_per_owner = 64;
  int max_message_bytes = 16 * 1024 * 1024;
  hevsize::server::TlsServerFiles tls;
  std::string tokens_file;

  CLI::App app("hevsize-server: the long-running sizing service (gRPC, hevsize.v1.SizingService).",
               "hevsize-server");
  app.set_version_flag("--version", std::string("hevsize-server ") + kVersion, "Print the version and exit");
  app.add_option("--listen", listen, "HOST:PORT to listen on (port 0: any free port; see --port-file)")
      ->capture_default_str();
  app.add_option("--db", db, "SQLite database file; its directories are created")->capture_default_str();
  app.add_option("--workers", workers, "DP evaluations computed at once (default: the number of cores)")
      ->capture_default_str()
      ->check(cli::IntRange(1, 256));
  app.add_option("--concurrent-studies", concurrent, "Studies run at once")
      ->capture_default_str()
      ->check(cli::IntRange(1, 64));
  app.add_option("--queue-size", queue_size, "Studies that may wait in the queue; more are RESOURCE_EXHAUSTED")
      ->capture_default_str()
      ->check(cli::IntRange(1, 100000));
  app.add_option("--max-dp-memory-mb", limits.max_dp_memory_mb,
                 "Working memory of one DP solve at most [MiB]; a request estimated beyond it is RESOURCE_EXHAUSTED")
      ->capture_default_str()
      ->check(cli::IntRange(1, 1048576));
  app.add_option("--max-cycle-samples", limits.max_cycle_samples,
                 "Samples of one cycle at most; a longer cycle is RESOURCE_EXHAUSTED")
      ->capture_default_str()
      ->check(cli::IntRange(2, 100000000));
  app.add_option("--max-watch-streams", service_limits.max_watch_streams,
                 "WatchStudy streams open at once in total; one more is RESOURCE_EXHAUSTED")
      ->capture_default_str()
      ->check(cli::IntRange(1, 10000000));
  app.add_option("--max-watch-streams-per-caller", service_limits.max_watch_streams_per_caller,
                 "WatchStudy streams open at once per caller (its token NAME under --tokens, else its peer "
                 "address without the port); one more is RESOURCE_EXHAUSTED")
      ->capture_default_str()
      ->check(cli::IntRange(1, 10000000));
  app.add_option("--max-queued-studies-per-owner", max_queued_per_owner,
                 "Studies one owner (token NAME; without --tokens all callers together) may have queued; one "
                 "more is RESOURCE_EXHAUSTED")
      ->capture_default_str()
      ->check(cli::IntRange(1, 100000));
  app.add_option("--max-message-bytes", max_message_bytes,
                 "Largest request message the server receives [bytes]; a larger one is RESOURCE_EXHAUSTED")
      ->capture_default_str()
      ->check(cli::IntRange(1024, 1073741824));
  app.add_option("--cycles-dir", cycles_dir, "Directory whose *.csv cycles are shipped under their file names")
      ->capture_default_str();
  app.add_option("--port-file", port_file, "Write the bound port to this file (atomically) once listening")
      ->capture_default_str();
  app.add_option("--log-format", log_format, "Log line format on stderr")
      ->capture_default_str()
      ->check(cli::OneOf({"logfmt", "json"}));
  app.add_option("--log-level", log_level, "Least severe level logged")
      ->capture_default_str()
      ->check(cli::OneOf({"debug", "info", "warning", "error"}));
  app.add_option("--metrics-listen", metrics_listen,
                 "HOST:PORT serving Prometheus metrics at /metrics (e.g. 127.0.0.1:9464; port 0: any free "
                 "port, logged); default: no metrics port")
      ->capture_default_str()
      ->check(CLI::Validator(
          [](const std::string& v) { return server::CheckMetricsAddress(v).ok() ? "" : "not HOST:PORT: " + v; },
          "HOST:PORT"));
  app.add_option("--probe", probe,
                 "Only check the health (grpc.health.v1, plaintext) of the server at HOST:PORT: print its "
                 "status, exit 0 when SERVING, else 1");
  app.add_option("--tls-cert", tls.cert,
                 "PEM certificate chain: serve TLS (with --tls-key); re-read every --tls-reload-s seconds and used "
                 "for new connections when it changed; default: plaintext");
  app.add_option("--tls-key", tls.key, "PEM private key of --tls-cert (unencrypted; re-read like it)");
  app.add_option("--tls-client-ca", tls.client_ca,
                 "PEM CA bundle: require a client certificate signed by it (mutual TLS); default: none requested");
  app.add_option("--tls-reload-s", tls.reload_s, "Seconds between checks of the TLS files for changes")
      ->capture_default_str()
      ->check(cli::IntRange(1, 86400));
  app.add_option("--tokens", tokens_file,
                 "Token file, one 'NAME ROLE SHA256HEX' a line (ROLE reader|submitter|admin; the SHA-256 of each "
                 "token, not the token; '#' comments): every call but health checks needs 'authorization: Bearer "
                 "TOKEN' (UNAUTHENTICATED, PERMISSION_DENIED); studies record their token NAME as owner. "
                 "Default: none, every call allowed");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version print to stdout and exit 0; every parse error
    // (its message names the flag) exits 2.
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "hevsize-server: " << e.what() << "\nRun 'hevsize-server --help' for the flags.\n";
    return 2;
  }
  log::SetFormat(*log::ParseFormat(log_format));
  log::SetMinLevel(*log::ParseLevel(log_level));
  if (!probe.empty()) {
    auto status = server::ProbeHealth(probe, "", 5.0);
    std::cout << (status.ok() ? *status : status.status().ToString()) << "\n";
    return status.ok() && *status == "SERVING" ? 0 : 1;
  }
  if (Status s = server::ValidateTlsServerFiles(tls); !s.ok()) {
    std::cerr << "hevsize-server: " << s.message() << "\n";
    return 2;
  }
  std::shared_ptr<const server::TokenTable> tokens;
  if (!tokens_file.empty()) {
    auto loaded = server::TokenTable::Load(tokens_file);  // its errors never name the path
    if (!loaded.ok()) {
      std::cerr << "hevsize-server: " << loaded.status().message() << "\n";
      return 2;
    }
    tokens = std::make_shared<const server::TokenTable>(std::move(*loaded));
    server::InstallTokenTable(tokens);  // the service's CallerOf
  }

  // Block the shutdown signals in every thread; one thread waits for them.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  if (!MakeParentDirs(db)) {
    kLog.Error(std::string("cannot create the database directory: ") + std::strerror(errno), {{"db", db}});
    return 1;
  }
  // A schema-1 database is migrated with its specs and evaluation details
  // converted to protos (their JSON is kept), so that reads parse no JSON.
  server::ServerMetrics metrics;  // outlives the store, the cache and the gRPC server
  server::StoreOptions store_options;
  store_options.on_commit = [&metrics](double s, std::size_t n, bool ok) { metrics.RecordCommit(s, n, ok); };
  store_options.legacy_upgrade = {server::UpgradeLegacySpecJson, server::UpgradeLegacyDetailJson};
  auto store = server::Store::Open(db, store_options);
  if (!store.ok()) {
    kLog.Error("cannot open the database: " + store.status().ToString(), {{"db", db}});
    return 1;
  }
  const engine::ModelParameters params = engine::DefaultModel();
  auto cycles = server::CycleRegistry::Create(store->get(), cycles_dir, params.time_step_s);
  if (!cycles.ok()) {
    kLog.Error("cannot load cycles: " + cycles.status().ToString());
    return 1;
  }
  server::EvaluationCache cache(store->get(), workers, &metrics);
  server::StudyManager manager(store->get(), &cache, cycles->get(), server::StudyManagerOptions{concurrent, queue_size, max_queued_per_owner});
  hevsize::v1::ServerInfo info = server::BaseServerInfo(
      params, manager.ContextFor(params, {engine::StudyCycleSpec{}}, engine::DpOptions{}).value().fingerprint,
      limits);
  info.set_workers(workers);
  info.set_concurrent_studies(concurrent);
  info.set_queue_size(queue_size);
  info.set_max_message_bytes(max_message_bytes);
  info.set_max_watch_streams(service_limits.max_watch_streams);
  info.set_max_watch_streams_per_caller(service_limits.max_watch_streams_per_caller);
  info.set_max_queued_studies_per_owner(max_queued_per_owner);
  server::SizingServiceImpl service(store->get(), &cache, cycles->get(), &manager, std::move(info), limits,
                                    service_limits);

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  int port = 0;
  std::shared_ptr<grpc::ServerCredentials> credentials;
  if (!tls.cert.empty()) {
    credentials = server::MakeTlsServerCredentials(tls);
    if (tokens) server::AddTokenCheck(*credentials, tokens);
  } else {
    credentials = tokens ? server::InsecureServerCredentialsWithTokens(tokens) : grpc::InsecureServerCredentials();
  }
  builder.AddListeningPort(listen, credentials, &port);
  builder.RegisterService(&service);
  builder.SetMaxReceiveMessageSize(max_message_bytes);
  std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> interceptors;
  interceptors.push_back(server::MakeRpcLoggingInterceptorFactory(&metrics));  // one log line (and count) per RPC
  builder.experimental().SetInterceptorCreators(std::move(interceptors));
  std::unique_ptr<grpc::Server> grpc_server = builder.BuildAndStart();
  if (!grpc_server || port == 0) {
    kLog.Error("cannot listen", {{"address", listen}});
    return 1;
  }
  const std::string host = listen.substr(0, listen.rfind(':'));
  kLog.Info("listening", {{"address", host + ":" + std::to_string(port)},
                          {"db", db},
                          {"workers", workers},
                          {"concurrent_studies", concurrent},
                          {"queue_size", queue_size},
                          {"max_dp_memory_mb", limits.max_dp_memory_mb},
                          {"max_cycle_samples", limits.max_cycle_samples},
                          {"tls", tls.cert.empty() ? "off" : tls.client_ca.empty() ? "on" : "mutual"},
                          {"tokens", tokens ? static_cast<int>(tokens->entries().size()) : 0}});
  if (!metrics_listen.empty()) {
    server::Store* const st = store->get();
    metrics.SetSources({[&manager] { return manager.QueueDepth(); }, [&cache] { return cache.InFlight(); },
                        [st] { return st->CountStudiesByState(); }, db});
    if (Status s = metrics.Listen(metrics_listen); !s.ok()) {
      kLog.Error(s.ToString());
      grpc_server->Shutdown();
      return 1;
    }
    const std::string metrics_host = metrics_listen.substr(0, metrics_listen.rfind(':'));
    kLog.Info("metrics listening", {{"address", metrics_host + ":" + std::to_string(metrics.port())}});
  }
  if (!server::IsLoopbackHost(host) && tls.cert.empty() && !tokens) {
    kLog.Warning("listening on a non-loopback address without TLS or tokens: anyone who reaches the port may "
                 "read, submit and cancel studies in plaintext (see --tls-cert, --tokens)",
                 {{"address", host + ":" + std::to_string(port)}});
  }
  if (!port_file.empty()) {
    const std::string tmp = port_file + ".tmp";
    std::ofstream(tmp) << port << "\n";
    std::rename(tmp.c_str(), port_file.c_str());
  }
  if (Status s = manager.Start(); !s.ok()) {
    kLog.Error("cannot start the study manager: " + s.ToString());
    metrics.Stop();
    grpc_server->Shutdown();
    return 1;
  }
  grpc_server->GetHealthCheckService()->SetServingStatus(true);

  // The database file is watched (issue 11): deleted or replaced while open
  // (another inode or device at the path), the server goes NOT_SERVING with
  // a loud log line, and the store refuses every write from then on.
  std::atomic<bool> stop_watch{false};
  std::thread db_watch([&] {
    while (!stop_watch.load()) {
      for (int i = 0; i < 10 && !stop_watch.load(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
      if (stop_watch.load()) break;
      if (Status s = (*store)->CheckFileIdentity(); !s.ok()) {
        kLog.Error("DATABASE FILE LOST: " + s.message() +
                       "; health is NOT_SERVING and writes are refused; restart the server on a good file",
                   {{"db", db}});
        grpc_server->GetHealthCheckService()->SetServingStatus(false);
        break;
      }
    }
  });

  int sig = 0;
  sigwait(&signals, &sig);
  stop_watch.store(true);
  db_watch.join();
  kLog.Info("shutting down", {{"signal", sig == SIGTERM ? "SIGTERM" : "SIGINT"}});
  grpc_server->GetHealthCheckService()->SetServingStatus(false);
  manager.Shutdown();  // running batches finish; their studies stay RUNNING for replay
  grpc_server->Shutdown(std::chrono::system_clock::now() + std::chrono::milliseconds(500));
  grpc_server->Wait();
  metrics.Stop();  // no scrape reads the manager, cache or store from here on
  kLog.Info("stopped", {{"computed", cache.computed()}, {"cache_hits", cache.hits()}});
  return 0;
}
