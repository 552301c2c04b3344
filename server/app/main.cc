// Copyright 2026 The hevsize Authors.
//
// hevsize-server: the long-running sizing service. The flags are in
// server/app/server_config.h, the roles in server/app/coordinator.h and
// server/app/evaluator.h; docs/reference/hevsize-server.md is their reference.
#include <algorithm>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include <grpcpp/ext/proto_server_reflection_plugin.h>

#include "server/app/admin.h"
#include "server/app/run.h"
#include "server/app/server_config.h"

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "admin") {  // offline, no service (server/app/admin.h)
    return hevsize::server::RunAdmin(std::vector<std::string>(argv + 2, argv + argc), std::cout, std::cerr);
  }
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const hevsize::server::CommandLine cl =
      hevsize::server::ParseServerCommandLine(std::vector<std::string>(argv + 1, argv + argc), cores);
  if (cl.exit_code >= 0) {
    (cl.exit_code == 0 ? std::cout : std::cerr) << cl.text;
    return cl.exit_code;
  }
  // gRPC server reflection of the sizing service (not of the evaluator role).
  if (cl.config.role == hevsize::server::ServerRole::kServer) grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  return hevsize::server::RunServer(cl.config);
}
