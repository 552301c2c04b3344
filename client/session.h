// Copyright 2026 The hevsize Authors.
//
// The commands of `hevsize` as one Session per run (RunCommand,
// client/commands.h): its member functions are the commands, split by family
// over three files:
//   commands.cc              the dispatch (Run), the error and JSON printing,
//                            cycles, info, upload-cycle
//   commands_study.cc        submit, status, list, watch, cancel
//   commands_evaluations.cc  evaluate, lookup, export, report
// Private to the client library (hevsize_client_lib); main.cc and the tests
// use client/commands.h.
//
// Thread safety: a Session is for one thread.
#ifndef HEVSIZE_CLIENT_SESSION_H_
#define HEVSIZE_CLIENT_SESSION_H_

#include <google/protobuf/message.h>
#include <google/protobuf/repeated_ptr_field.h>
#include <grpcpp/grpcpp.h>

#include <cstddef>
#include <ostream>
#include <string>
#include <string_view>

#include "client/commands.h"
#include "client/invocation.h"
#include "engine/common/status.h"
#include "hevsize/v1/sizing_service.grpc.pb.h"
#include "hevsize/v1/sizing_service.pb.h"

namespace hevsize::client {

// At most this many bytes of a spec file (submit) or a designs file (lookup).
inline constexpr size_t kMaxDesignsFileBytes = 64u << 20;

// The whole file at `path`; errors (INVALID_ARGUMENT) start with `what`
// (the command or the flag) and name the path, also when the file is larger
// than `max_bytes`.
StatusOr<std::string> ReadFile(const std::string& path, size_t max_bytes, const std::string& what);

// `s` with ASCII upper case letters lowered.
std::string Lower(std::string_view s);

class Session {
 public:
  Session(const CommandLine& inv, hevsize::v1::SizingService::StubInterface& stub, std::ostream& out,
          std::ostream& err, bool err_is_tty)
      : inv_(inv), caller_(stub, inv.timeout_s), out_(out), err_(err), tty_(err_is_tty) {}

  // Runs inv.command; returns the exit code (invocation.h).
  int Run();

 private:
  const std::string& Arg(size_t i) const { return inv_.args[i]; }

  // Print the error on err_ ("hevsize: ..."); return its exit code.
  int BadInput(const Status& s);
  int Fail(const grpc::Status& s);

  template <typename Request, typename Response>
  grpc::Status Call(grpc::Status (hevsize::v1::SizingService::StubInterface::*method)(grpc::ClientContext*,
                                                                                      const Request&, Response*),
                    const Request& request, Response* response) {
    return caller_.Call(method, request, response);
  }

  void PrintJson(const google::protobuf::Message& m);

  // A unary call whose reply is printed as proto3 JSON (--json) or by
  // `render` as text.
  template <typename Request, typename Response>
  int CallAndPrint(grpc::Status (hevsize::v1::SizingService::StubInterface::*method)(grpc::ClientContext*,
                                                                                     const Request&, Response*),
                   const Request& request, std::string (*render)(const Response&)) {
    Response response;
    if (grpc::Status s = Call(method, request, &response); !s.ok()) return Fail(s);
    if (inv_.json) {
      PrintJson(response);
    } else {
      out_ << render(response);
    }
    return kExitOk;
  }

  // commands_study.cc
  int Submit();
  int StatusCommand();
  int List();
  int Watch(const std::string& id);
  int Cancel();

  // commands_evaluations.cc
  hevsize::v1::ModelSelection ModelFlags() const;
  hevsize::v1::DpSettings DpFlags() const;
  int Evaluate();
  int Lookup();
  // Every stored evaluation of `study_id`, following the pages.
  grpc::Status ListAllEvaluations(const std::string& study_id,
                                  google::protobuf::RepeatedPtrField<hevsize::v1::DesignEvaluation>* all);
  int Report();
  int Export();

  // commands.cc
  int Cycles();
  int Info();
  int UploadCycle();

  const CommandLine& inv_;
  UnaryCaller caller_;
  std::ostream& out_;
  std::ostream& err_;
  const bool tty_;
};

}  // namespace hevsize::client

#endif  // HEVSIZE_CLIENT_SESSION_H_
