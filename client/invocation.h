// Copyright 2026 The hevsize Authors.
//
// How the client calls the sizing service (hevsize.v1.SizingService): the
// channel, the deadline of each unary call, its retries, and the mapping of
// gRPC codes to exit codes and error lines.
//
//   * Every unary call has a deadline (30 s, --timeout S) per try and is
//     retried on UNAVAILABLE and DEADLINE_EXCEEDED (3 tries, 0.5 s and 1 s
//     apart). Every RPC of the service is safe to retry: SubmitStudy carries a
//     request_id (one random id per invocation, reused by its retries), the
//     others are reads or idempotent by contract.
//   * WatchStudy has no deadline (watch.h).
//
// Exit codes scripts can test:
//   0  ok
//   2  bad local input: a flag, a file, a value (one line on stderr)
//   3  the study ended FAILED or CANCELLED (watch, submit --watch)
//   4  the server answered an error: "hevsize: <CODE>: <message>" on stderr
//   5  the server cannot be reached: UNAVAILABLE / DEADLINE_EXCEEDED after the
//      retries (unary calls: 3 tries), or a watch that saw no progress for 60 s
//
// Thread safety: the functions are reentrant; a UnaryCaller is for one thread.
#ifndef HEVSIZE_CLIENT_INVOCATION_H_
#define HEVSIZE_CLIENT_INVOCATION_H_

#include <grpcpp/grpcpp.h>

#include <array>
#include <chrono>
#include <memory>
#include <string>

#include "hevsize/v1/sizing_service.grpc.pb.h"

namespace hevsize::client {

inline constexpr int kExitOk = 0;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitStudyFailed = 3;
inline constexpr int kExitServerError = 4;
inline constexpr int kExitUnreachable = 5;

inline constexpr char kDefaultServer[] = "127.0.0.1:50051";
inline constexpr double kDefaultTimeoutS = 30;     // per try, (0, 86400]
inline constexpr int kUnaryTries = 3;
inline constexpr std::array<double, kUnaryTries - 1> kRetryDelaysS = {0.5, 1.0};
inline constexpr int kMaxReceiveBytes = 64 << 20;  // replies up to 64 MiB (trajectories, pages)

// OK -> 0; UNAVAILABLE, DEADLINE_EXCEEDED -> 5 (cannot reach the server);
// every other code -> 4 (the server answered an error).
int ExitCodeForStatus(grpc::StatusCode code);

// "INVALID_ARGUMENT", "UNAVAILABLE", ... (the canonical gRPC names); a code
// outside the enum gives "CODE_<n>".
std::string GrpcCodeName(grpc::StatusCode code);

// "hevsize: <CODE>: <message>" on one line (newlines in the message become
// spaces); "hevsize: <CODE>" when the message is empty. No trailing newline.
std::string FormatRpcError(const grpc::Status& status);

// Whether a unary call that ended with `code` is tried again.
bool IsRetryableCode(grpc::StatusCode code);

// Waits `s` seconds (nothing when s <= 0).
void SleepSeconds(double s);
// A monotonic clock in seconds.
double MonotonicSeconds();

// The insecure (plaintext) channel to `server` ("host:port"): replies up to
// kMaxReceiveBytes, keepalive pings every 6 min (servers refuse pings more
// often than every 5 min) so that a dead connection under a quiet watch
// stream is noticed.
std::shared_ptr<grpc::Channel> MakeChannel(const std::string& server);
// The channel arguments of MakeChannel (for other credentials: credentials.h).
grpc::ChannelArguments DefaultChannelArguments();

// Unary calls with the deadline per try and the retries.
class UnaryCaller {
 public:
  UnaryCaller(hevsize::v1::SizingService::StubInterface& stub, double timeout_s) : stub_(stub), timeout_s_(timeout_s) {}

  // Calls `method` up to kUnaryTries times while it ends UNAVAILABLE or
  // DEADLINE_EXCEEDED, each try with a fresh context and deadline, waiting
  // kRetryDelaysS between tries; returns the last status.
  template <typename Request, typename Response>
  grpc::Status Call(grpc::Status (hevsize::v1::SizingService::StubInterface::*method)(grpc::ClientContext*,
                                                                                      const Request&, Response*),
                    const Request& request, Response* response) {
    for (int attempt = 1;; ++attempt) {
      grpc::ClientContext context;
      context.set_deadline(std::chrono::system_clock::now() +
                           std::chrono::duration_cast<std::chrono::system_clock::duration>(
                               std::chrono::duration<double>(timeout_s_)));
      response->Clear();
      const grpc::Status s = (stub_.*method)(&context, request, response);
      tries_ = attempt;
      if (s.ok() || !IsRetryableCode(s.error_code()) || attempt >= kUnaryTries) return s;
      SleepSeconds(kRetryDelaysS[static_cast<size_t>(attempt - 1)]);
    }
  }

  // Tries of the last call (for error messages); settable for the watch.
  int tries() const { return tries_; }
  void set_tries(int n) { tries_ = n; }
  double timeout_s() const { return timeout_s_; }
  hevsize::v1::SizingService::StubInterface& stub() { return stub_; }

 private:
  hevsize::v1::SizingService::StubInterface& stub_;
  const double timeout_s_;
  int tries_ = 0;
};

}  // namespace hevsize::client

#endif  // HEVSIZE_CLIENT_INVOCATION_H_
