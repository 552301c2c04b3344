// Copyright 2026 The hevsize Authors.
#include "server/rpc/rpc_logging.h"

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <random>
#include <utility>

#include <grpcpp/grpcpp.h>

#include "engine/common/log.h"
#include "engine/common/status.h"
#include "server/observability/metrics.h"

namespace hevsize::server {
namespace {

constexpr log::Logger kLog("rpc");
constexpr std::string_view kHealthPrefix = "/grpc.health.v1.Health/";

using grpc::experimental::InterceptionHookPoints;

class RpcLoggingInterceptor : public grpc::experimental::Interceptor {
 public:
  RpcLoggingInterceptor(grpc::experimental::ServerRpcInfo* info, ServerMetrics* metrics)
      : info_(info),
        metrics_(metrics),
        method_(info->method() != nullptr ? info->method() : ""),
        start_(Clock::now()) {
    if (metrics_ != nullptr) metrics_->RpcStarted(method_);
  }

  ~RpcLoggingInterceptor() override {
    if (!logged_.exchange(true)) {
      Log(grpc::Status(grpc::StatusCode::CANCELLED, "the call ended without a status (the client went away)"));
    }
    if (metrics_ != nullptr) metrics_->RpcEnded(method_);
  }

  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::POST_RECV_INITIAL_METADATA)) {
      std::string_view client_id;
      if (auto* md = methods->GetRecvInitialMetadata(); md != nullptr) {
        if (auto it = md->find(kRequestIdMetadataKey); it != md->end()) {
          client_id = std::string_view(it->second.data(), it->second.size());
        }
      }
      request_id_ = RequestIdFor(client_id);
      // Read now: the context is not to be touched from the destructor.
      if (info_->server_context() != nullptr) peer_ = info_->server_context()->peer();
    }
    if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::PRE_SEND_INITIAL_METADATA)) {
      if (auto* md = methods->GetSendInitialMetadata(); md != nullptr) md->emplace(kRequestIdMetadataKey, RequestId());
    }
    if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::PRE_SEND_STATUS)) {
      if (!logged_.exchange(true)) Log(methods->GetSendStatus());
    }
    methods->Proceed();
  }

 private:
  using Clock = std::chrono::steady_clock;

  const std::string& RequestId() {
    if (request_id_.empty()) request_id_ = RequestIdFor("");
    return request_id_;
  }

  void Log(const grpc::Status& status) {
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start_).count();
    if (metrics_ != nullptr) metrics_->RecordRpc(method_, static_cast<int>(status.error_code()), ms / 1000.0);
    const char* code = StatusCodeName(static_cast<StatusCode>(status.error_code()));
    const std::string& id = RequestId();
    if (status.ok()) {
      const log::Level level =
          std::string_view(method_).substr(0, kHealthPrefix.size()) == kHealthPrefix ? log::Level::kDebug
                                                                                       : log::Level::kInfo;
      kLog.Log(level, "rpc",
               {{"method", method_}, {"code", code}, {"duration_ms", ms}, {"request_id", id}, {"peer", peer_}});
    } else {
      kLog.Warning("rpc", {{"method", method_},
                           {"code", code},
                           {"duration_ms", ms},
                           {"request_id", id},
                           {"peer", peer_},
                           {"error", status.error_message()}});
    }
  }

  grpc::experimental::ServerRpcInfo* info_;
  ServerMetrics* const metrics_;  // may be null
  const std::string method_;
  const Clock::time_point start_;
  std::string request_id_;
  std::string peer_;
  std::atomic<bool> logged_{false};
};

}  // namespace

std::string RequestIdFor(std::string_view client_value) {
  if (!client_value.empty()) return std::string(client_value.substr(0, kMaxRequestIdBytes));
  thread_local std::mt19937_64 rng([] {
    std::random_device rd;
    return (static_cast<std::uint64_t>(rd()) << 32) ^ rd();
  }());
  char buf[24];
  std::snprintf(buf, sizeof buf, "r-%016llx", static_cast<unsigned long long>(rng()));
  return buf;
}

grpc::experimental::Interceptor* RpcLoggingInterceptorFactory::CreateServerInterceptor(
    grpc::experimental::ServerRpcInfo* info) {
  return new RpcLoggingInterceptor(info, metrics_);
}

std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface> MakeRpcLoggingInterceptorFactory(
    ServerMetrics* metrics) {
  return std::make_unique<RpcLoggingInterceptorFactory>(metrics);
}

}  // namespace hevsize::server
