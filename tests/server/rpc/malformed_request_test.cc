// Copyright 2026 The hevsize Authors.
//
// Request bodies that are not protobuf (server/rpc/malformed_request.cc):
// every RPC of both roles, over the real hevsize-server on 127.0.0.1, answers
// garbage bytes INVALID_ARGUMENT naming its request type; an in-process
// server on 127.0.0.1 shows that a handler's own INTERNAL is kept.
#include "server/rpc/malformed_request.h"

#include <future>
#include <memory>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <google/protobuf/descriptor.h>
#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include "hevsize/v1/evaluator.grpc.pb.h"
#include "hevsize/v1/sizing_service.grpc.pb.h"
#include "server/rpc/rpc_logging.h"
#include "tests/server/server_process.h"
#include "tests/test_support.h"

namespace hevsize::testing {
namespace {

using ::testing::HasSubstr;
namespace v1 = hevsize::v1;
using server::MalformedRequestMessage;
using server::RequestTypeOf;

// Eleven 0xff bytes: a varint tag longer than ten bytes, which no protobuf
// message parses (hand-checked: a varint has at most 10 bytes).
const std::string kGarbage(11, '\xff');

grpc::Status RawCall(const std::shared_ptr<grpc::Channel>& channel, const std::string& method,
                     const std::string& body) {
  grpc::GenericStub stub(channel);
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
  grpc::Slice slice(body);
  grpc::ByteBuffer request(&slice, 1);
  grpc::ByteBuffer response;
  std::promise<grpc::Status> done;
  stub.UnaryCall(&ctx, method, grpc::StubOptions(), &request, &response,
                 [&done](grpc::Status s) { done.set_value(std::move(s)); });
  return done.get_future().get();
}

// "/hevsize.v1.SizingService/GetStudy" for every method of `service`.
std::vector<const google::protobuf::MethodDescriptor*> Methods(const google::protobuf::ServiceDescriptor* service) {
  std::vector<const google::protobuf::MethodDescriptor*> out;
  for (int i = 0; i < service->method_count(); ++i) out.push_back(service->method(i));
  return out;
}

const google::protobuf::ServiceDescriptor* Service(const std::string& name) {
  // Named here so that the linker keeps both files' descriptors in the pool.
  (void)v1::GetStudyRequest::descriptor();
  (void)v1::EvaluateBatchRequest::descriptor();
  return google::protobuf::DescriptorPool::generated_pool()->FindServiceByName(name);
}

std::string Path(const google::protobuf::MethodDescriptor* m) {
  return "/" + m->service()->full_name() + "/" + m->name();
}

void ExpectEveryMethodRefusesGarbage(const ServerProcess& server, const google::protobuf::ServiceDescriptor* service) {
  ASSERT_NE(service, nullptr);
  const auto methods = Methods(service);
  ASSERT_FALSE(methods.empty());
  for (const auto* m : methods) {
    SCOPED_TRACE(Path(m));
    const grpc::Status s = RawCall(server.channel(), Path(m), kGarbage);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << s.error_message();
    EXPECT_THAT(s.error_message(),
                HasSubstr("the request body is not a valid " + m->input_type()->full_name() + " message"));
  }
}

TEST(MalformedRequest, EverySizingServiceRpcAnswersGarbageInvalidArgumentNamingItsRequestType) {
  ServerProcess server(MakeTempDir(), {"--workers", "1"});
  ASSERT_TRUE(server.Start()) << server.log();
  // 11 methods today, WatchStudy (a callback streaming method) among them.
  ASSERT_NE(Service("hevsize.v1.SizingService"), nullptr);
  EXPECT_EQ(Service("hevsize.v1.SizingService")->method_count(), 11);
  ExpectEveryMethodRefusesGarbage(server, Service("hevsize.v1.SizingService"));
  // The log line shows the rewritten status, not INTERNAL.
  EXPECT_THAT(server.log(), HasSubstr("code=INVALID_ARGUMENT"));
  EXPECT_THAT(server.log(), ::testing::Not(HasSubstr("code=INTERNAL")));
}

TEST(MalformedRequest, TheEvaluatorRoleAnswersGarbageInvalidArgumentToo) {
  ServerProcess server(MakeTempDir(), {"--role", "evaluator", "--workers", "1"});
  ASSERT_TRUE(server.Start()) << server.log();
  ExpectEveryMethodRefusesGarbage(server, Service("hevsize.v1.EvaluatorService"));
}

TEST(MalformedRequest, AValidBodyStillReachesTheHandler) {
  ServerProcess server(MakeTempDir(), {"--workers", "1"});
  ASSERT_TRUE(server.Start()) << server.log();
  v1::GetStudyRequest req;
  req.set_id("no-such-study");
  const grpc::Status s = RawCall(server.channel(), "/hevsize.v1.SizingService/GetStudy", req.SerializeAsString());
  EXPECT_EQ(s.error_code(), grpc::StatusCode::NOT_FOUND) << s.error_message();
}

TEST(MalformedRequest, RequestTypeOfNamesTheInputTypeOrNothing) {
  ASSERT_NE(Service("hevsize.v1.EvaluatorService"), nullptr);
  EXPECT_EQ(RequestTypeOf("/hevsize.v1.SizingService/EvaluateDesign"), "hevsize.v1.EvaluateDesignRequest");
  EXPECT_EQ(RequestTypeOf("/hevsize.v1.EvaluatorService/EvaluateBatch"), "hevsize.v1.EvaluateBatchRequest");
  EXPECT_EQ(RequestTypeOf("/hevsize.v1.SizingService/NoSuchMethod"), "");
  EXPECT_EQ(RequestTypeOf("nonsense"), "");
  EXPECT_THAT(MalformedRequestMessage("/x.Y/Z"), HasSubstr("not a valid request message of /x.Y/Z message"));
}

// A handler whose own answer is INTERNAL: it must reach the client as is.
class InternalGetStudy final : public v1::SizingService::Service {
 public:
  grpc::Status GetStudy(grpc::ServerContext*, const v1::GetStudyRequest*, v1::Study*) override {
    return grpc::Status(grpc::StatusCode::INTERNAL, "a bug on purpose");
  }
};

TEST(MalformedRequest, AHandlersOwnInternalErrorIsNotRelabelled) {
  InternalGetStudy service;
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
  builder.RegisterService(&service);
  std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> interceptors;
  interceptors.push_back(server::MakeMalformedRequestInterceptorFactory());
  interceptors.push_back(server::MakeRpcLoggingInterceptorFactory());
  builder.experimental().SetInterceptorCreators(std::move(interceptors));
  std::unique_ptr<grpc::Server> srv = builder.BuildAndStart();
  ASSERT_NE(srv, nullptr);
  ASSERT_NE(port, 0);
  auto channel = grpc::CreateChannel("127.0.0.1:" + std::to_string(port), grpc::InsecureChannelCredentials());

  v1::GetStudyRequest req;
  req.set_id("s-1");
  const grpc::Status real = RawCall(channel, "/hevsize.v1.SizingService/GetStudy", req.SerializeAsString());
  EXPECT_EQ(real.error_code(), grpc::StatusCode::INTERNAL);
  EXPECT_EQ(real.error_message(), "a bug on purpose");

  const grpc::Status garbage = RawCall(channel, "/hevsize.v1.SizingService/GetStudy", kGarbage);
  EXPECT_EQ(garbage.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(garbage.error_message(), HasSubstr("hevsize.v1.GetStudyRequest"));

  // The same call again on the same server: the rewrite is per call.
  const grpc::Status again = RawCall(channel, "/hevsize.v1.SizingService/GetStudy", req.SerializeAsString());
  EXPECT_EQ(again.error_code(), grpc::StatusCode::INTERNAL);
  srv->Shutdown();
}

}  // namespace
}  // namespace hevsize::testing
