// Copyright 2026 The hevsize Authors.
#include "server/app/listener.h"

#include <cstdio>
#include <fstream>
#include <utility>
#include <vector>

#include "engine/common/log.h"
#include "server/rpc/malformed_request.h"
#include "server/rpc/rpc_logging.h"

namespace hevsize::server {
namespace {

constexpr log::Logger kLog("server");

std::shared_ptr<grpc::ServerCredentials> ServerCredentials(const TlsServerFiles& tls,
                                                           const std::shared_ptr<const TokenTable>& tokens) {
  if (!tls.cert.empty()) {
    std::shared_ptr<grpc::ServerCredentials> credentials = MakeTlsServerCredentials(tls);
    if (tokens) AddTokenCheck(*credentials, tokens);
    return credentials;
  }
  return tokens ? InsecureServerCredentialsWithTokens(tokens) : grpc::InsecureServerCredentials();
}

}  // namespace

const char* TlsMode(const TlsServerFiles& tls) {
  return tls.cert.empty() ? "off" : tls.client_ca.empty() ? "on" : "mutual";
}

std::string HostOf(const std::string& listen) { return listen.substr(0, listen.rfind(':')); }

StatusOr<std::unique_ptr<grpc::Server>> StartGrpcServer(const std::string& listen, const TlsServerFiles& tls,
                                                        const std::shared_ptr<const TokenTable>& tokens,
                                                        grpc::Service* service, int max_message_bytes,
                                                        ServerMetrics* metrics, int* port,
                                                        const std::function<void(grpc::ServerBuilder&)>& configure) {
  grpc::ServerBuilder builder;
  builder.AddListeningPort(listen, ServerCredentials(tls, tokens), port);
  builder.RegisterService(service);
  builder.SetMaxReceiveMessageSize(max_message_bytes);
  // A port another process already listens on is an error, not a second
  // listener sharing it (gRPC sets SO_REUSEPORT by default).
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  if (configure) configure(builder);
  std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> interceptors;
  // First: the logging interceptor then logs the status it rewrites.
  interceptors.push_back(MakeMalformedRequestInterceptorFactory());
  interceptors.push_back(MakeRpcLoggingInterceptorFactory(metrics));
  builder.experimental().SetInterceptorCreators(std::move(interceptors));
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (!server || *port == 0) return Status(StatusCode::kUnavailable, "cannot listen on " + listen);
  return server;
}

Status ListenMetrics(ServerMetrics* metrics, const std::string& address) {
  if (Status s = metrics->Listen(address); !s.ok()) return s;
  kLog.Info("metrics listening", {{"address", HostOf(address) + ":" + std::to_string(metrics->port())}});
  return OkStatus();
}

Status WritePortFile(const std::string& path, int port) {
  if (path.empty()) return OkStatus();
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    out << port << "\n";
    if (!out.flush()) return Status(StatusCode::kUnavailable, "cannot write the port file " + tmp);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    return Status(StatusCode::kUnavailable, "cannot rename " + tmp + " to " + path);
  }
  return OkStatus();
}

}  // namespace hevsize::server
