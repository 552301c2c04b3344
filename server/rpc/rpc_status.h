// Copyright 2026 The hevsize Authors.
//
// The statuses that the RPC handlers of server/rpc/ share (SizingServiceImpl's
// and the WatchStudy reactor's, watch_reactor.h) for a bad argument, an id
// field and a study that does not exist. Messages name the field; an id
// longer than kMaxIdBytes (sizing_service.h) is not echoed, a shorter one is
// escaped (api::DisplayString).
//
// Thread-safe (pure functions).
#ifndef HEVSIZE_SERVER_RPC_RPC_STATUS_H_
#define HEVSIZE_SERVER_RPC_RPC_STATUS_H_

#include <grpcpp/grpcpp.h>

#include <string>

namespace hevsize::server {

// INVALID_ARGUMENT with message `m`.
grpc::Status Invalid(const std::string& m);

// An id field: non-empty and at most kMaxIdBytes (a longer one is not
// echoed); OK or INVALID_ARGUMENT naming `field`.
grpc::Status CheckId(const std::string& id, const char* field);

// NOT_FOUND "study 'ID' does not exist".
grpc::Status StudyNotFound(const std::string& id);

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_RPC_RPC_STATUS_H_
