// Copyright 2026 The hevsize Authors.
//
// hevsize-server: the long-running sizing service.
//
//   hevsize-server [--listen 127.0.0.1:50051] [--db PATH] [--workers N]
//                  [--concurrent-studies N] [--queue-size N] [--cycles-dir DIR]
//                  [--port-file FILE]
//
// Logs are structured lines on stderr ("ts=... level=... msg=..."). SIGTERM or
// SIGINT shuts down gracefully: stop accepting studies, let the running
// evaluation batches finish (their studies stay RUNNING and are replayed at
// the next start), stop the gRPC server, close the database cleanly.
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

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

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>

#include "engine/cli/flags.h"
#include "engine/common/log.h"
#include "engine/powertrain/model_parameters.h"
#include "server/cycle_registry.h"
#include "server/evaluation_cache.h"
#include "server/sizing_service.h"
#include "server/store.h"
#include "server/study_manager.h"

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

int Usage(const std::string& error) {
  std::cerr << "hevsize-server: " << error << "\n"
            << "usage: hevsize-server [--listen HOST:PORT] [--db PATH] [--workers N] [--concurrent-studies N]\n"
            << "                      [--queue-size N] [--cycles-dir DIR] [--port-file FILE]\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace hevsize;
  const std::vector<std::string> args(argv + 1, argv + argc);
  auto flags = cli::ParseFlags(args, {{"listen"}, {"db"}, {"workers"}, {"concurrent-studies"}, {"queue-size"},
                                      {"cycles-dir"}, {"port-file"}, {"help", false}});
  if (!flags.ok()) return Usage(flags.status().message());
  if (flags->Has("help")) {
    Usage("help");
    return 0;
  }
  if (!flags->positional().empty()) return Usage("unexpected argument '" + flags->positional()[0] + "'");
  const std::string listen = flags->Get("listen", "127.0.0.1:50051");
  const std::string db = flags->Get("db", DefaultDbPath());
  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  auto workers = flags->GetInt("workers", hw, 1, 256);
  auto concurrent = flags->GetInt("concurrent-studies", 1, 1, 64);
  auto queue_size = flags->GetInt("queue-size", 64, 1, 100000);
  for (const Status& s : {workers.status(), concurrent.status(), queue_size.status()}) {
    if (!s.ok()) return Usage(s.message());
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
  auto store = server::Store::Open(db);
  if (!store.ok()) {
    kLog.Error("cannot open the database: " + store.status().ToString(), {{"db", db}});
    return 1;
  }
  const engine::ModelParameters params = engine::PaperModel();
  auto cycles = server::CycleRegistry::Create(store->get(), flags->Get("cycles-dir", ""), params.time_step_s);
  if (!cycles.ok()) {
    kLog.Error("cannot load cycles: " + cycles.status().ToString());
    return 1;
  }
  server::EvaluationCache cache(store->get(), *workers);
  server::StudyManager manager(store->get(), &cache, cycles->get(), params,
                               server::StudyManagerOptions{*concurrent, *queue_size});
  server::SizingServiceImpl service(store->get(), &cache, cycles->get(), &manager, params);

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort(listen, grpc::InsecureServerCredentials(), &port);
  builder.RegisterService(&service);
  builder.SetMaxReceiveMessageSize(16 * 1024 * 1024);
  std::unique_ptr<grpc::Server> grpc_server = builder.BuildAndStart();
  if (!grpc_server || port == 0) {
    kLog.Error("cannot listen", {{"address", listen}});
    return 1;
  }
  const std::string host = listen.substr(0, listen.rfind(':'));
  kLog.Info("listening", {{"address", host + ":" + std::to_string(port)},
                          {"db", db},
                          {"workers", *workers},
                          {"concurrent_studies", *concurrent},
                          {"queue_size", *queue_size}});
  if (flags->Has("port-file")) {
    const std::string tmp = flags->Get("port-file") + ".tmp";
    std::ofstream(tmp) << port << "\n";
    std::rename(tmp.c_str(), flags->Get("port-file").c_str());
  }
  if (Status s = manager.Start(); !s.ok()) {
    kLog.Error("cannot start the study manager: " + s.ToString());
    grpc_server->Shutdown();
    return 1;
  }
  grpc_server->GetHealthCheckService()->SetServingStatus(true);

  int sig = 0;
  sigwait(&signals, &sig);
  kLog.Info("shutting down", {{"signal", sig == SIGTERM ? "SIGTERM" : "SIGINT"}});
  grpc_server->GetHealthCheckService()->SetServingStatus(false);
  manager.Shutdown();  // running batches finish; their studies stay RUNNING for replay
  grpc_server->Shutdown(std::chrono::system_clock::now() + std::chrono::milliseconds(500));
  grpc_server->Wait();
  kLog.Info("stopped", {{"computed", cache.computed()}, {"cache_hits", cache.hits()}});
  return 0;
}
