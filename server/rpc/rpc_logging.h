// Copyright 2026 The hevsize Authors.
//
// One log line per RPC (component=rpc), written by a gRPC server interceptor
// when the call sends its status:
//
//   level=info component=rpc msg="rpc" method=/hevsize.v1.SizingService/GetStudy
//     code=OK duration_ms=0.412 request_id=r-3f9c0a17d2b4e861 peer=ipv4:127.0.0.1:51234
//
// A non-OK status is logged at warning, with its message in error="..."
// (escaped by engine/common/log.h). The request id is the client's
// `x-request-id` metadata when it sends one (at most kMaxRequestIdBytes
// bytes are kept), else a generated "r-" + 16 hex digits; either way the
// server returns it in its initial metadata as `x-request-id`, so that the
// client can quote it. A call that ends without a status being sent (the
// client went away) is logged once when the call is torn down, with
// code=CANCELLED. Health checks (grpc.health.v1.Health) that succeed are
// logged at debug only, so that a prober does not flood the log.
//
// With a ServerMetrics (server/observability/metrics.h), the same interceptor counts each
// RPC there (hevsize_rpcs_total, hevsize_rpc_duration_seconds, in flight and
// open watch streams) at the moment it logs it.
//
// Thread safety: the factory is shared by all calls (it is stateless); each
// interceptor belongs to one call.
#ifndef HEVSIZE_SERVER_RPC_RPC_LOGGING_H_
#define HEVSIZE_SERVER_RPC_RPC_LOGGING_H_

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>

#include <grpcpp/support/server_interceptor.h>

namespace hevsize::server {

class ServerMetrics;

inline constexpr char kRequestIdMetadataKey[] = "x-request-id";
inline constexpr std::size_t kMaxRequestIdBytes = 128;

// The request id of a call: `client_value` cut to kMaxRequestIdBytes, or,
// when it is empty, a fresh random "r-" + 16 lowercase hex digits.
std::string RequestIdFor(std::string_view client_value);

class RpcLoggingInterceptorFactory : public grpc::experimental::ServerInterceptorFactoryInterface {
 public:
  // `metrics` (not owned; may be null) must outlive the server.
  explicit RpcLoggingInterceptorFactory(ServerMetrics* metrics = nullptr) : metrics_(metrics) {}
  grpc::experimental::Interceptor* CreateServerInterceptor(grpc::experimental::ServerRpcInfo* info) override;

 private:
  ServerMetrics* const metrics_;
};

// For ServerBuilder::experimental().SetInterceptorCreators().
std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface> MakeRpcLoggingInterceptorFactory(
    ServerMetrics* metrics = nullptr);

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_RPC_RPC_LOGGING_H_
