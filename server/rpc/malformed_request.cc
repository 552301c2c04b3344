// Copyright 2026 The hevsize Authors.
#include "server/rpc/malformed_request.h"

#include <grpcpp/grpcpp.h>

#include <google/protobuf/descriptor.h>

namespace hevsize::server {
namespace {

using grpc::experimental::InterceptionHookPoints;

class MalformedRequestInterceptor : public grpc::experimental::Interceptor {
 public:
  explicit MalformedRequestInterceptor(grpc::experimental::ServerRpcInfo* info)
      : method_(info->method() != nullptr ? info->method() : "") {}

  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::POST_RECV_MESSAGE)) {
      // gRPC passes a null message when the body did not deserialize.
      if (methods->GetRecvMessage() == nullptr) malformed_ = true;
    }
    if (malformed_ && methods->QueryInterceptionHookPoint(InterceptionHookPoints::PRE_SEND_STATUS)) {
      const grpc::StatusCode code = methods->GetSendStatus().error_code();
      // Only the codes gRPC itself sends for a body that does not parse
      // (INTERNAL from the sync handlers, UNIMPLEMENTED from the callback
      // ones); anything else (RESOURCE_EXHAUSTED from a full thread pool,
      // say) is kept.
      if (code == grpc::StatusCode::INTERNAL || code == grpc::StatusCode::UNIMPLEMENTED) {
        methods->ModifySendStatus(
            grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, MalformedRequestMessage(method_)));
      }
    }
    methods->Proceed();
  }

 private:
  const std::string method_;
  bool malformed_ = false;
};

}  // namespace

std::string RequestTypeOf(std::string_view grpc_method) {
  // "/hevsize.v1.SizingService/GetStudy" -> "hevsize.v1.SizingService.GetStudy"
  if (grpc_method.size() < 2 || grpc_method.front() != '/') return "";
  std::string name(grpc_method.substr(1));
  const std::size_t slash = name.rfind('/');
  if (slash == std::string::npos) return "";
  name[slash] = '.';
  const google::protobuf::MethodDescriptor* method =
      google::protobuf::DescriptorPool::generated_pool()->FindMethodByName(name);
  return method == nullptr ? "" : method->input_type()->full_name();
}

std::string MalformedRequestMessage(std::string_view grpc_method) {
  const std::string type = RequestTypeOf(grpc_method);
  const std::string what = type.empty() ? "request message of " + std::string(grpc_method) : type;
  return "the request body is not a valid " + what +
         " message (it does not parse as protobuf wire format): send a serialized " + what +
         "; a client built from another proto/ version or a proxy that rewrote the body are the usual causes";
}

grpc::experimental::Interceptor* MalformedRequestInterceptorFactory::CreateServerInterceptor(
    grpc::experimental::ServerRpcInfo* info) {
  return new MalformedRequestInterceptor(info);
}

std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface> MakeMalformedRequestInterceptorFactory() {
  return std::make_unique<MalformedRequestInterceptorFactory>();
}

}  // namespace hevsize::server
