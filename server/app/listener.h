// Copyright 2026 The hevsize Authors.
//
// What both server roles do the same way: bind the gRPC port with its
// credentials (TLS and/or the token check), serve /metrics, and write a port
// file. Used by the coordinator and the evaluator (server/app/coordinator.h,
// server/app/evaluator.h).
//
// Thread safety: the functions are reentrant.
#ifndef HEVSIZE_SERVER_APP_LISTENER_H_
#define HEVSIZE_SERVER_APP_LISTENER_H_

#include <functional>
#include <memory>
#include <string>

#include <grpcpp/grpcpp.h>

#include "engine/common/status.h"
#include "server/observability/metrics.h"
#include "server/security/auth.h"
#include "server/security/tls.h"

namespace hevsize::server {

// "off", "on" or "mutual": the listening port's TLS, for the log.
const char* TlsMode(const TlsServerFiles& tls);

// Builds and starts a gRPC server: `service` on `listen` with the port's
// credentials (TLS when tls.cert is set; the token check when `tokens` is
// set), the message size bound and the RPC logging interceptor; `configure`
// adds a role's own builder settings. `*port` receives the bound port.
// UNAVAILABLE "cannot listen on ADDRESS" when the port cannot be bound, also
// when another process listens on it (no SO_REUSEPORT).
StatusOr<std::unique_ptr<grpc::Server>> StartGrpcServer(
    const std::string& listen, const TlsServerFiles& tls, const std::shared_ptr<const TokenTable>& tokens,
    grpc::Service* service, int max_message_bytes, ServerMetrics* metrics, int* port,
    const std::function<void(grpc::ServerBuilder&)>& configure = {});

// Serves /metrics on `address` and logs the bound address.
Status ListenMetrics(ServerMetrics* metrics, const std::string& address);

// Writes `port` and a newline to `path` atomically (a temporary file renamed
// over it); OK and nothing written when `path` is empty.
Status WritePortFile(const std::string& path, int port);

// HOST of "HOST:PORT".
std::string HostOf(const std::string& listen);

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_APP_LISTENER_H_
