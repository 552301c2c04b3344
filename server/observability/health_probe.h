// Copyright 2026 The hevsize Authors.
//
// A client of the standard gRPC health protocol (grpc.health.v1.Health/Check)
// for container and service-manager health checks: `hevsize-server --probe
// HOST:PORT` exits 0 when the server there answers SERVING. Debian ships only
// the server side of that protocol, so the call is a generic one over raw
// bytes (HealthCheckRequest / HealthCheckResponse encoded by hand: both have
// one field, number 1).
//
// Plaintext only: a server that serves TLS only cannot be probed this way
// (Kubernetes' own gRPC probes are plaintext as well).
//
// Thread-safe (no shared state).
#ifndef HEVSIZE_SERVER_OBSERVABILITY_HEALTH_PROBE_H_
#define HEVSIZE_SERVER_OBSERVABILITY_HEALTH_PROBE_H_

#include <string>

#include "engine/common/status.h"

namespace hevsize::server {

// The serving status that `address` reports for `service` ("" = the whole
// server): "SERVING", "NOT_SERVING", "UNKNOWN" or "SERVICE_UNKNOWN".
// Errors name the address: the call's own status (UNAVAILABLE when nothing
// answers, DEADLINE_EXCEEDED after timeout_s (> 0) seconds, NOT_FOUND for a
// service the server does not know), INTERNAL when the reply does not parse.
StatusOr<std::string> ProbeHealth(const std::string& address, const std::string& service, double timeout_s);

// The serving status numbers of grpc.health.v1.HealthCheckResponse as names
// (an unknown number: its decimal digits).
std::string ServingStatusName(int status);

// HealthCheckResponse bytes -> its status number (0 when absent);
// INTERNAL when the bytes are not such a message.
StatusOr<int> ParseHealthCheckResponse(const std::string& bytes);

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_OBSERVABILITY_HEALTH_PROBE_H_
