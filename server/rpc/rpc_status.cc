// Copyright 2026 The hevsize Authors.
#include "server/rpc/rpc_status.h"

#include "api/display.h"
#include "server/rpc/sizing_service.h"

namespace hevsize::server {

grpc::Status Invalid(const std::string& m) { return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, m); }

grpc::Status CheckId(const std::string& id, const char* field) {
  if (id.empty()) return Invalid(std::string(field) + " is empty");
  if (id.size() > kMaxIdBytes) {
    return Invalid(std::string(field) + " has " + std::to_string(id.size()) + " bytes; at most " +
                   std::to_string(kMaxIdBytes));
  }
  return grpc::Status::OK;
}

grpc::Status StudyNotFound(const std::string& id) {
  return grpc::Status(grpc::StatusCode::NOT_FOUND, "study '" + api::DisplayString(id) + "' does not exist");
}

}  // namespace hevsize::server
