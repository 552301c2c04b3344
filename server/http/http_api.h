// Copyright 2026 The hevsize Authors.
//
// The dashboard's JSON API (hevsize-server --http-listen;
// docs/reference/http-api.md): read-only GET endpoints that answer with exactly the proto3
// JSON (api/proto_json.h) of the gRPC messages, computed by the gRPC
// service's own handlers (SizingServiceImpl's methods, called in process):
//
//   GET /api/v1/info                        ServerInfo           (GetServerInfo)
//   GET /api/v1/studies                     ListStudiesResponse  (ListStudies)
//       ?page_size=N&page_token=T&state=STUDY_STATE_RUNNING|2&owner=NAME
//   GET /api/v1/studies/{id}                Study                (GetStudy)
//       ?view=full (default: exactly GetStudy's) | summary (the same Study
//       without result.evaluations and result.iterations, which grow with
//       the study: the page reads those through the figures)
//   GET /api/v1/studies/{id}/evaluations    ListEvaluationsResponse (ListEvaluations, study_id = id)
//       ?page_size=N&page_token=T&feasible_only=true|false&order_by_fuel=true|false
//   GET /api/v1/studies/{id}/evaluations.csv   the same page as the evaluations
//       table (text/csv; api/evaluation_table.h, docs/reference/tables.md):
//       the study's objective and each row's point (phase, iteration, scaled
//       constraints) from GetStudy; the dashboard's evaluation table
//   GET /api/v1/studies/{id}/designs/{which}   DesignEvaluation with its trajectory
//       which = baseline | optimum | KEY (64 hex digits of a stored evaluation)
//       (EvaluateDesign with include_trajectory on the study's model, first
//       cycle and DP settings: priced by --max-dp-memory-mb like it, solved
//       on the worker pool with single flight; at most
//       DashboardApiOptions::max_trajectory_solves at once, one more is
//       RESOURCE_EXHAUSTED); which = point-K: the study's K-th evaluation
//       (the data-index of a figure's point). The last 16 are cached.
//   GET /api/v1/studies/{id}/figures/...    SVG figures (server/http/http_figures.h)
//   GET /api/v1/studies/{id}/designs/{which}/figures/...
//
// Errors are JSON too, {"error": {"code": 404, "status": "NOT_FOUND",
// "message": "study 'x' does not exist"}} (the Google API error shape): the
// gRPC code's name, the HTTP status of HttpStatusFor(), and the service's
// message; a bad query parameter is INVALID_ARGUMENT naming it ("query
// parameter page_size = 'x' is not an integer", "unknown query parameter
// 'pagesize'"), an unknown path NOT_FOUND naming it.
//
// Tokens: with a TokenTable (--tokens), every API call needs
// `Authorization: Bearer TOKEN` of any role (reader suffices: the API only
// reads; a design's trajectory is solved only for designs the study already
// evaluated); without one, 401 UNAUTHENTICATED. The check is the gRPC one
// (AuthorizeCall), as for GetStudy.
//
// This file knows no HTTP library (server/http/http_server.h binds it to
// cpp-httplib). Thread-safe: Handle may be called from many threads.
#ifndef HEVSIZE_SERVER_HTTP_HTTP_API_H_
#define HEVSIZE_SERVER_HTTP_HTTP_API_H_

#include <atomic>
#include <list>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include <grpcpp/grpcpp.h>

#include "server/security/auth.h"
#include "server/common/mutex.h"
#include "server/rpc/sizing_service.h"
#include "server/store/store.h"

namespace hevsize::server {

class DashboardFigures;  // server/http/http_figures.h

// The HTTP status of a gRPC code (the grpc-gateway mapping): OK 200,
// INVALID_ARGUMENT / FAILED_PRECONDITION / OUT_OF_RANGE 400, UNAUTHENTICATED
// 401, PERMISSION_DENIED 403, NOT_FOUND 404, ALREADY_EXISTS / ABORTED 409,
// RESOURCE_EXHAUSTED 429, CANCELLED 499, UNIMPLEMENTED 501, UNAVAILABLE 503,
// DEADLINE_EXCEEDED 504, every other code 500.
int HttpStatusFor(grpc::StatusCode code);

// The gRPC name of a code: "NOT_FOUND".
std::string GrpcCodeName(grpc::StatusCode code);

struct HttpReply {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
};

// The JSON error reply of a non-OK status (see the file comment).
HttpReply ErrorReply(const grpc::Status& status);

// The JSON error reply of an HTTP status that no gRPC code maps to, which the
// listener answers itself (docs/reference/http-api.md#errors): "code" is
// `http_status` and "status" its reason in capitals, 405 METHOD_NOT_ALLOWED,
// 408 REQUEST_TIMEOUT, 413 PAYLOAD_TOO_LARGE, 414 URI_TOO_LONG,
// 431 REQUEST_HEADER_FIELDS_TOO_LARGE (any other: BAD_REQUEST).
HttpReply HttpErrorReply(int http_status, const std::string& message);

// Query parameters, each name once (a repeated name is INVALID_ARGUMENT in
// the binding).
using QueryParams = std::map<std::string, std::string>;

struct DashboardApiOptions {
  // Design trajectories (DP solves) computed at once for the dashboard, [1, 64].
  int max_trajectory_solves = 2;
};

class DashboardApi {
 public:
  // `service` answers every call (the dashboard's own SizingServiceImpl on
  // a read-only store, see server/app/coordinator.h); `tokens` is the server's
  // --tokens table or nullptr (no check). Both outlive the api.
  DashboardApi(SizingServiceImpl* service, Store* store, std::shared_ptr<const TokenTable> tokens,
               DashboardApiOptions options = {});
  ~DashboardApi();

  // OK when `authorization` (the header's value, "" when absent) may read,
  // else UNAUTHENTICATED. Always OK without tokens. `caller` (may be null)
  // receives "token:NAME" for a known token, else is left alone.
  grpc::Status Authorize(const std::string& authorization, std::string* caller = nullptr) const;

  // Answers GET `path` (without the query) with `params`; `authorization`
  // as for Authorize. Paths outside /api/v1/ are NOT_FOUND.
  HttpReply Get(const std::string& path, const QueryParams& params, const std::string& authorization);

  // The trajectory solves running now (tests).
  int TrajectorySolvesRunning() const { return trajectory_solves_.load(); }

 private:
  grpc::Status ListStudies(const QueryParams& params, std::string* json);
  grpc::Status GetStudy(const std::string& id, const QueryParams& params, std::string* json);
  grpc::Status ListEvaluations(const std::string& id, const QueryParams& params, std::string* json);
  grpc::Status ListEvaluationsPage(const std::string& id, const QueryParams& params,
                                   hevsize::v1::ListEvaluationsResponse* resp);
  // The page of ListEvaluations as the evaluations table (CSV).
  grpc::Status EvaluationTable(const std::string& id, const QueryParams& params, std::string* csv);
  // The study's spec, and the evaluation with its trajectory of design
  // `which` (see the file comment) and a label for its figures.
  grpc::Status ResolveDesign(const std::string& id, const std::string& which, hevsize::v1::StudySpec* spec,
                             hevsize::v1::DesignEvaluation* evaluation, std::string* label);

  SizingServiceImpl* const service_;
  Store* const store_;
  const std::shared_ptr<const TokenTable> tokens_;
  const DashboardApiOptions options_;
  std::atomic<int> trajectory_solves_{0};
  std::unique_ptr<DashboardFigures> figures_;

  // Solved trajectories: (study id, design bytes) -> evaluation, most recent first.
  Mutex designs_mu_;
  std::list<std::pair<std::string, hevsize::v1::DesignEvaluation>> designs_ ABSL_GUARDED_BY(designs_mu_);
};

// ---- query parameter helpers (shared with the event stream) ----

// INVALID_ARGUMENT "unknown query parameter 'x' (known: a, b)" for a name
// outside `known` (comma-separated).
grpc::Status CheckKnownParams(const QueryParams& params, const std::string& known);
// The integer value of `name` in [lo, hi], `fallback` when absent;
// INVALID_ARGUMENT naming the parameter, its value and the range.
grpc::Status IntParam(const QueryParams& params, const std::string& name, long long lo, long long hi,
                      long long fallback, long long* out);
// "true" / "false" (also 1 / 0), `fallback` when absent.
grpc::Status BoolParam(const QueryParams& params, const std::string& name, bool fallback, bool* out);

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_HTTP_HTTP_API_H_
