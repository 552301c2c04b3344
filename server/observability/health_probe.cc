// Copyright 2026 The hevsize Authors.
#include "server/observability/health_probe.h"

#include <chrono>
#include <cstdint>
#include <future>
#include <vector>

#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/support/byte_buffer.h>

namespace hevsize::server {
namespace {

constexpr char kCheckMethod[] = "/grpc.health.v1.Health/Check";

// Reads a base-128 varint at `pos`; false when the bytes end first.
bool ReadVarint(const std::string& b, std::size_t* pos, std::uint64_t* out) {
  *out = 0;
  for (int shift = 0; shift < 64 && *pos < b.size(); shift += 7) {
    const auto byte = static_cast<unsigned char>(b[(*pos)++]);
    *out |= static_cast<std::uint64_t>(byte & 0x7f) << shift;
    if ((byte & 0x80) == 0) return true;
  }
  return false;
}

}  // namespace

std::string ServingStatusName(int status) {
  switch (status) {
    case 0:
      return "UNKNOWN";
    case 1:
      return "SERVING";
    case 2:
      return "NOT_SERVING";
    case 3:
      return "SERVICE_UNKNOWN";
  }
  return std::to_string(status);
}

StatusOr<int> ParseHealthCheckResponse(const std::string& bytes) {
  int status = 0;
  std::size_t pos = 0;
  while (pos < bytes.size()) {
    std::uint64_t tag = 0;
    if (!ReadVarint(bytes, &pos, &tag)) return InternalError("health reply: truncated field tag");
    const int wire = static_cast<int>(tag & 7);
    std::uint64_t value = 0;
    if (wire == 0) {
      if (!ReadVarint(bytes, &pos, &value)) return InternalError("health reply: truncated varint");
      if ((tag >> 3) == 1) status = static_cast<int>(value);
    } else if (wire == 2) {
      if (!ReadVarint(bytes, &pos, &value) || value > bytes.size() - pos) {
        return InternalError("health reply: truncated length-delimited field");
      }
      pos += value;
    } else if (wire == 1 || wire == 5) {
      const std::size_t n = wire == 1 ? 8 : 4;
      if (n > bytes.size() - pos) return InternalError("health reply: truncated fixed field");
      pos += n;
    } else {
      return InternalError("health reply: wire type " + std::to_string(wire) + " is not valid");
    }
  }
  return status;
}

StatusOr<std::string> ProbeHealth(const std::string& address, const std::string& service, double timeout_s) {
  // HealthCheckRequest{service}: field 1, length-delimited (omitted when "").
  std::string request;
  if (!service.empty()) {
    request.push_back(0x0a);
    for (std::uint64_t n = service.size(); ; n >>= 7) {
      if (n < 0x80) {
        request.push_back(static_cast<char>(n));
        break;
      }
      request.push_back(static_cast<char>((n & 0x7f) | 0x80));
    }
    request += service;
  }
  grpc::Slice slice(request);
  grpc::ByteBuffer req(&slice, 1);
  grpc::ByteBuffer resp;
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() +
                       std::chrono::microseconds(static_cast<std::int64_t>(timeout_s * 1e6)));
  grpc::GenericStub stub(grpc::CreateChannel(address, grpc::InsecureChannelCredentials()));
  std::promise<grpc::Status> done;
  stub.UnaryCall(&context, kCheckMethod, grpc::StubOptions(), &req, &resp,
                 [&done](grpc::Status s) { done.set_value(std::move(s)); });
  const grpc::Status s = done.get_future().get();
  if (!s.ok()) {
    return Status(static_cast<StatusCode>(s.error_code()), address + ": health check: " + s.error_message());
  }
  std::vector<grpc::Slice> slices;
  if (!resp.Dump(&slices).ok()) return InternalError(address + ": health reply cannot be read");
  std::string bytes;
  for (const grpc::Slice& sl : slices) bytes.append(reinterpret_cast<const char*>(sl.begin()), sl.size());
  HEVSIZE_ASSIGN_OR_RETURN(const int status, ParseHealthCheckResponse(bytes));
  return ServingStatusName(status);
}

}  // namespace hevsize::server
