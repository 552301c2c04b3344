// Copyright 2026 The hevsize Authors.
//
// A request body that is not a valid protobuf message of the method's
// request type is answered INVALID_ARGUMENT, naming the type:
//
//   INVALID_ARGUMENT: the request body is not a valid hevsize.v1.GetStudyRequest
//   message (it does not parse as protobuf wire format): send a serialized
//   hevsize.v1.GetStudyRequest; a client built from another proto/ version
//   or a proxy that rewrote the body are the usual causes
//
// gRPC C++ itself answers such a call INTERNAL with an empty message (sync
// methods) or UNIMPLEMENTED with an empty message (callback methods such as
// WatchStudy), and INTERNAL is the server's bug code (docs/reference/errors.md).
// This server interceptor sees, at POST_RECV_MESSAGE, that the request did
// not deserialize (a null message), and rewrites the status the call then
// sends (PRE_SEND_STATUS). A call whose request parsed keeps its status, so a
// real INTERNAL error is never relabelled. The request type's name comes
// from the method's descriptor in the generated pool, so every RPC of both
// roles (SizingService, EvaluatorService) is covered without a list.
//
// It must come before the logging interceptor (server/rpc/rpc_logging.h) in
// the server's interceptor list: statuses pass the interceptors in list
// order, so the log line then shows the rewritten status.
//
// Thread safety: the factory is stateless; each interceptor belongs to one
// call.
#ifndef HEVSIZE_SERVER_RPC_MALFORMED_REQUEST_H_
#define HEVSIZE_SERVER_RPC_MALFORMED_REQUEST_H_

#include <memory>
#include <string>
#include <string_view>

#include <grpcpp/support/server_interceptor.h>

namespace hevsize::server {

// The full name of the request message type of the gRPC method
// "/package.Service/Method" (e.g. "hevsize.v1.GetStudyRequest"), or "" when
// the generated descriptor pool does not know the method.
std::string RequestTypeOf(std::string_view grpc_method);

// The INVALID_ARGUMENT message for a body that does not parse as the
// request type of `grpc_method`.
std::string MalformedRequestMessage(std::string_view grpc_method);

class MalformedRequestInterceptorFactory : public grpc::experimental::ServerInterceptorFactoryInterface {
 public:
  grpc::experimental::Interceptor* CreateServerInterceptor(grpc::experimental::ServerRpcInfo* info) override;
};

// For ServerBuilder::experimental().SetInterceptorCreators(), first in the list.
std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface> MakeMalformedRequestInterceptorFactory();

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_RPC_MALFORMED_REQUEST_H_
