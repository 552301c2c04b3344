// Copyright 2026 The hevsize Authors.
#include "server/http/http_api.h"

#include <cerrno>
#include <cstdlib>
#include <utility>
#include <vector>

#include "api/convert.h"
#include "api/display.h"
#include "api/evaluation_table.h"
#include "api/proto_json.h"
#include "engine/common/json.h"
#include "figures/figures.h"
#include "server/http/http_figures.h"

namespace hevsize::server {

int HttpStatusFor(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK: return 200;
    case grpc::StatusCode::INVALID_ARGUMENT:
    case grpc::StatusCode::FAILED_PRECONDITION:
    case grpc::StatusCode::OUT_OF_RANGE: return 400;
    case grpc::StatusCode::UNAUTHENTICATED: return 401;
    case grpc::StatusCode::PERMISSION_DENIED: return 403;
    case grpc::StatusCode::NOT_FOUND: return 404;
    case grpc::StatusCode::ALREADY_EXISTS:
    case grpc::StatusCode::ABORTED: return 409;
    case grpc::StatusCode::RESOURCE_EXHAUSTED: return 429;
    case grpc::StatusCode::CANCELLED: return 499;
    case grpc::StatusCode::UNIMPLEMENTED: return 501;
    case grpc::StatusCode::UNAVAILABLE: return 503;
    case grpc::StatusCode::DEADLINE_EXCEEDED: return 504;
    default: return 500;
  }
}

std::string GrpcCodeName(grpc::StatusCode code) {
  return StatusCodeName(static_cast<StatusCode>(static_cast<int>(code)));
}

namespace {

// A JSON string literal (quotes and escapes) of `s`.
std::string JsonQuote(const std::string& s) { return Json(s).Dump(); }

grpc::Status Invalid(const std::string& m) { return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, m); }

constexpr char kMethodPrefix[] = "/hevsize.v1.SizingService/";

}  // namespace

namespace {

HttpReply JsonError(int http_status, const std::string& name, const std::string& message) {
  HttpReply r;
  r.status = http_status;
  r.body = "{\n  \"error\": {\n    \"code\": " + std::to_string(r.status) + ",\n    \"status\": " +
           JsonQuote(name) + ",\n    \"message\": " +
           JsonQuote(api::DisplayString(message, api::kMaxMessageBytes)) + "\n  }\n}\n";
  return r;
}

}  // namespace

HttpReply ErrorReply(const grpc::Status& status) {
  return JsonError(HttpStatusFor(status.error_code()), GrpcCodeName(status.error_code()), status.error_message());
}

HttpReply HttpErrorReply(int http_status, const std::string& message) {
  const char* name = http_status == 405   ? "METHOD_NOT_ALLOWED"
                     : http_status == 408 ? "REQUEST_TIMEOUT"
                     : http_status == 413 ? "PAYLOAD_TOO_LARGE"
                     : http_status == 414 ? "URI_TOO_LONG"
                     : http_status == 431 ? "REQUEST_HEADER_FIELDS_TOO_LARGE"
                                          : "BAD_REQUEST";
  return JsonError(http_status, name, message);
}

grpc::Status CheckKnownParams(const QueryParams& params, const std::string& known) {
  const std::string padded = "," + known + ",";
  for (const auto& [name, value] : params) {
    if (padded.find("," + name + ",") == std::string::npos || name.empty()) {
      return Invalid("unknown query parameter '" + api::DisplayString(name, 64) + "'" +
                     (known.empty() ? std::string(" (this endpoint takes none)") : " (known: " + known + ")"));
    }
  }
  return grpc::Status::OK;
}

grpc::Status IntParam(const QueryParams& params, const std::string& name, long long lo, long long hi,
                      long long fallback, long long* out) {
  auto it = params.find(name);
  if (it == params.end()) {
    *out = fallback;
    return grpc::Status::OK;
  }
  const std::string& v = it->second;
  char* end = nullptr;
  errno = 0;
  const long long x = v.empty() ? 0 : std::strtoll(v.c_str(), &end, 10);
  if (v.empty() || end == nullptr || *end != '\0' || errno == ERANGE || v.find_first_of(" \t+") != std::string::npos) {
    return Invalid("query parameter " + name + " = '" + api::DisplayString(v, 64) + "' is not an integer");
  }
  if (x < lo || x > hi) {
    return Invalid("query parameter " + name + " = " + std::to_string(x) + " is outside [" + std::to_string(lo) +
                   ", " + std::to_string(hi) + "]");
  }
  *out = x;
  return grpc::Status::OK;
}

grpc::Status BoolParam(const QueryParams& params, const std::string& name, bool fallback, bool* out) {
  auto it = params.find(name);
  if (it == params.end()) {
    *out = fallback;
    return grpc::Status::OK;
  }
  if (it->second == "true" || it->second == "1") {
    *out = true;
  } else if (it->second == "false" || it->second == "0") {
    *out = false;
  } else {
    return Invalid("query parameter " + name + " = '" + api::DisplayString(it->second, 64) +
                   "' is not true or false");
  }
  return grpc::Status::OK;
}

DashboardApi::DashboardApi(SizingServiceImpl* service, Store* store, std::shared_ptr<const TokenTable> tokens,
                           DashboardApiOptions options)
    : service_(service),
      store_(store),
      tokens_(std::move(tokens)),
      options_(options),
      figures_(std::make_unique<DashboardFigures>(service, store)) {}

DashboardApi::~DashboardApi() = default;

grpc::Status DashboardApi::Authorize(const std::string& authorization, std::string* caller) const {
  if (!tokens_) return grpc::Status::OK;
  std::vector<std::string_view> values;
  if (!authorization.empty()) values.push_back(authorization);
  // The same decision as the gRPC GetStudy call: any role may read.
  const AuthDecision d = AuthorizeCall(*tokens_, std::string(kMethodPrefix) + "GetStudy", values);
  if (d.code != grpc::StatusCode::OK) return grpc::Status(d.code, d.message);
  if (caller != nullptr && d.entry != nullptr) *caller = "token:" + d.entry->name;
  return grpc::Status::OK;
}

HttpReply DashboardApi::Get(const std::string& path, const QueryParams& params, const std::string& authorization) {
  if (grpc::Status s = Authorize(authorization); !s.ok()) return ErrorReply(s);
  const std::string prefix = "/api/v1/";
  if (path.rfind(prefix, 0) != 0) {
    return ErrorReply(grpc::Status(grpc::StatusCode::NOT_FOUND,
                                   "no endpoint at '" + api::DisplayString(path, 128) + "'"));
  }
  std::vector<std::string> parts;
  for (std::size_t at = prefix.size(); at <= path.size();) {
    const std::size_t slash = path.find('/', at);
    const std::size_t end = slash == std::string::npos ? path.size() : slash;
    parts.push_back(path.substr(at, end - at));
    if (slash == std::string::npos) break;
    at = slash + 1;
  }
  std::string json;
  grpc::Status s = grpc::Status(grpc::StatusCode::NOT_FOUND, "no endpoint at '" + api::DisplayString(path, 128) +
                                                                  "' (see docs/reference/http-api.md for the endpoints)");
  if (parts.size() == 1 && parts[0] == "info") {
    s = CheckKnownParams(params, "");
    if (s.ok()) {
      grpc::ServerContext context;
      hevsize::v1::GetServerInfoRequest req;
      hevsize::v1::ServerInfo resp;
      s = service_->GetServerInfo(&context, &req, &resp);
      if (s.ok()) json = api::MessageToJsonText(resp);
    }
  } else if (parts.size() == 1 && parts[0] == "studies") {
    s = ListStudies(params, &json);
  } else if (parts.size() == 2 && parts[0] == "studies" && !parts[1].empty()) {
    s = GetStudy(parts[1], params, &json);
  } else if (parts.size() == 3 && parts[0] == "studies" && parts[2] == "evaluations") {
    s = ListEvaluations(parts[1], params, &json);
  } else if (parts.size() == 3 && parts[0] == "studies" && parts[2] == "evaluations.csv") {
    HttpReply r;
    s = EvaluationTable(parts[1], params, &r.body);
    r.content_type = "text/csv; charset=utf-8";
    if (s.ok()) return r;
  } else if (parts.size() == 4 && parts[0] == "studies" && parts[2] == "figures") {
    HttpReply r;
    s = figures_->StudyFigure(parts[1], parts[3], params, &r);
    if (s.ok()) return r;
  } else if ((parts.size() == 4 || parts.size() == 6) && parts[0] == "studies" && parts[2] == "designs" &&
             (parts.size() == 4 || parts[4] == "figures")) {
    s = CheckKnownParams(params, parts.size() == 4 ? "" : "width,height,max_points");
    hevsize::v1::StudySpec spec;
    hevsize::v1::DesignEvaluation evaluation;
    std::string label;
    if (s.ok()) s = ResolveDesign(parts[1], parts[3], &spec, &evaluation, &label);
    if (s.ok() && parts.size() == 6) {
      HttpReply r;
      s = DashboardFigures::DesignFigure(spec, label, evaluation, parts[5], params, &r);
      if (s.ok()) return r;
    } else if (s.ok()) {
      json = api::MessageToJsonText(evaluation);
    }
  }
  if (!s.ok()) return ErrorReply(s);
  HttpReply r;
  r.body = std::move(json);
  return r;
}

grpc::Status DashboardApi::ListStudies(const QueryParams& params, std::string* json) {
  if (grpc::Status s = CheckKnownParams(params, "page_size,page_token,state,owner"); !s.ok()) return s;
  hevsize::v1::ListStudiesRequest req;
  long long page_size = 0;
  if (grpc::Status s = IntParam(params, "page_size", 0, kMaxPageSize, 0, &page_size); !s.ok()) return s;
  req.set_page_size(static_cast<int>(page_size));
  if (auto it = params.find("page_token"); it != params.end()) req.set_page_token(it->second);
  if (auto it = params.find("owner"); it != params.end()) req.set_owner(it->second);
  if (auto it = params.find("state"); it != params.end()) {
    hevsize::v1::StudyState state;
    long long number = 0;
    if (hevsize::v1::StudyState_Parse(it->second, &state)) {
      req.set_state(state);
    } else if (IntParam(params, "state", 0, 5, 0, &number).ok() && hevsize::v1::StudyState_IsValid(static_cast<int>(number))) {
      req.set_state(static_cast<hevsize::v1::StudyState>(number));
    } else {
      return Invalid("query parameter state = '" + api::DisplayString(it->second, 64) +
                     "' is not a StudyState (STUDY_STATE_RUNNING or its number 0-5)");
    }
  }
  grpc::ServerContext context;
  hevsize::v1::ListStudiesResponse resp;
  grpc::Status s = service_->ListStudies(&context, &req, &resp);
  if (s.ok()) *json = api::MessageToJsonText(resp);
  return s;
}

grpc::Status DashboardApi::GetStudy(const std::string& id, const QueryParams& params, std::string* json) {
  if (grpc::Status s = CheckKnownParams(params, "view"); !s.ok()) return s;
  const std::string view = params.count("view") ? params.at("view") : "full";
  if (view != "full" && view != "summary") {
    return Invalid("query parameter view = '" + api::DisplayString(view, 64) + "' is not full or summary");
  }
  grpc::ServerContext context;
  hevsize::v1::GetStudyRequest req;
  req.set_id(id);
  req.set_view(view == "summary" ? hevsize::v1::STUDY_VIEW_SUMMARY : hevsize::v1::STUDY_VIEW_FULL);
  hevsize::v1::Study resp;
  grpc::Status s = service_->GetStudy(&context, &req, &resp);
  if (!s.ok()) return s;
  *json = api::MessageToJsonText(resp);
  return s;
}

grpc::Status DashboardApi::ListEvaluations(const std::string& id, const QueryParams& params, std::string* json) {
  hevsize::v1::ListEvaluationsResponse resp;
  grpc::Status s = ListEvaluationsPage(id, params, &resp);
  if (s.ok()) *json = api::MessageToJsonText(resp);
  return s;
}

grpc::Status DashboardApi::ListEvaluationsPage(const std::string& id, const QueryParams& params,
                                               hevsize::v1::ListEvaluationsResponse* resp) {
  if (grpc::Status s = CheckKnownParams(params, "page_size,page_token,feasible_only,order_by_fuel"); !s.ok()) return s;
  hevsize::v1::ListEvaluationsRequest req;
  req.set_study_id(id);
  long long page_size = 0;
  bool feasible_only = false, order_by_fuel = false;
  if (grpc::Status s = IntParam(params, "page_size", 0, kMaxPageSize, 0, &page_size); !s.ok()) return s;
  if (grpc::Status s = BoolParam(params, "feasible_only", false, &feasible_only); !s.ok()) return s;
  if (grpc::Status s = BoolParam(params, "order_by_fuel", false, &order_by_fuel); !s.ok()) return s;
  req.set_page_size(static_cast<int>(page_size));
  req.set_feasible_only(feasible_only);
  req.set_order_by_fuel(order_by_fuel);
  if (auto it = params.find("page_token"); it != params.end()) req.set_page_token(it->second);
  grpc::ServerContext context;
  return service_->ListEvaluations(&context, &req, resp);
}

grpc::Status DashboardApi::EvaluationTable(const std::string& id, const QueryParams& params, std::string* csv) {
  hevsize::v1::ListEvaluationsResponse page;
  if (grpc::Status s = ListEvaluationsPage(id, params, &page); !s.ok()) return s;
  grpc::ServerContext context;
  hevsize::v1::GetStudyRequest req;
  req.set_id(id);
  hevsize::v1::Study study;
  if (grpc::Status s = service_->GetStudy(&context, &req, &study); !s.ok()) return s;
  *csv = api::EvaluationTableCsv(page.evaluations(), &study);
  return grpc::Status::OK;
}

grpc::Status DashboardApi::ResolveDesign(const std::string& id, const std::string& which,
                                         hevsize::v1::StudySpec* spec, hevsize::v1::DesignEvaluation* evaluation,
                                         std::string* label) {
  // The study's view (cached, shared with the figures): its spec, its
  // evaluations in order (the first is the baseline), its optimum or best.
  std::shared_ptr<const figures::StudyView> view;
  if (grpc::Status s = figures_->View(id, &view); !s.ok()) return s;
  *spec = view->spec;
  *label = which;
  hevsize::v1::DesignVariables design;
  if (which == "baseline") {
    if (view->has_baseline) {
      design = view->baseline.design();
    } else if (!view->evaluations.empty()) {
      design = view->evaluations.front().design();  // phase BASELINE: the study's first evaluation
    } else {
      return grpc::Status(grpc::StatusCode::FAILED_PRECONDITION,
                          "study '" + api::DisplayString(id) + "' has evaluated no design yet");
    }
  } else if (which == "optimum") {
    if (view->has_optimum) {
      design = view->optimum.design();
    } else if (view->progress.has_best()) {
      design = view->progress.best_design();  // the best so far, while it runs
    } else {
      return grpc::Status(grpc::StatusCode::FAILED_PRECONDITION,
                          "study '" + api::DisplayString(id) + "' has no feasible design yet");
    }
  } else if (which.rfind("point-", 0) == 0) {
    QueryParams index_param{{"point-", which.substr(6)}};
    long long index = 0;
    if (grpc::Status s = IntParam(index_param, "point-", 0, 1LL << 40, 0, &index); !s.ok()) {
      return Invalid("design '" + api::DisplayString(which, 80) + "': point-K needs an evaluation index K >= 0");
    }
    if (index >= static_cast<long long>(view->evaluations.size())) {
      return grpc::Status(grpc::StatusCode::NOT_FOUND, "study '" + api::DisplayString(id) + "' has " +
                                                           std::to_string(view->evaluations.size()) +
                                                           " evaluations; point-" + std::to_string(index) +
                                                           " is not one of them");
    }
    design = view->evaluations[static_cast<std::size_t>(index)].design();
    *label = "point " + std::to_string(index);
  } else {
    const bool hex = which.size() == 64 && which.find_first_not_of("0123456789abcdef") == std::string::npos;
    if (!hex) {
      return Invalid("design '" + api::DisplayString(which, 80) +
                     "' is not baseline, optimum or an evaluation key (64 lowercase hex digits)");
    }
    auto row = store_->GetEvaluation(which);
    if (!row.ok()) return ClientMessage("DashboardDesign", ToGrpc(row.status()));
    if (!*row) return grpc::Status(grpc::StatusCode::NOT_FOUND, "no stored evaluation has key " + which);
    design = api::DesignToProto((*row)->design);
  }

  const std::string cache_key = id + "|" + design.SerializeAsString();
  {
    MutexLock lock(&designs_mu_);
    for (auto it = designs_.begin(); it != designs_.end(); ++it) {
      if (it->first == cache_key) {
        designs_.splice(designs_.begin(), designs_, it);
        *evaluation = designs_.front().second;
        return grpc::Status::OK;
      }
    }
  }
  struct Slot {  // one of max_trajectory_solves
    std::atomic<int>* n;
    ~Slot() { n->fetch_sub(1); }
  };
  if (trajectory_solves_.fetch_add(1) >= options_.max_trajectory_solves) {
    trajectory_solves_.fetch_sub(1);
    return grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                        "the dashboard is solving " + std::to_string(options_.max_trajectory_solves) +
                            " design trajectories, its limit; retry in a moment");
  }
  Slot slot{&trajectory_solves_};
  hevsize::v1::EvaluateDesignRequest req;
  *req.mutable_design() = design;
  if (spec->cycles_size() > 0) *req.add_cycles() = spec->cycles(0);
  *req.mutable_dp() = spec->dp();
  // The DP the study's evaluations ran: a TCO study's prices the pack's wear
  // (engine::StudyDpOptions).
  if (auto s = api::StudySpecFromProto(*spec); s.ok()) {
    if (auto m = api::ModelFromProto(spec->model(), "spec.model"); m.ok()) {
      const double w = engine::StudyDpOptions(*s, *m).pack_wear_g_per_kwh;
      if (w > 0) req.mutable_dp()->set_pack_wear_g_per_kwh(w);
    }
  }
  *req.mutable_model() = spec->model();
  *req.mutable_cost() = spec->cost();
  req.set_include_trajectory(true);
  grpc::ServerContext eval_context;
  grpc::Status s = service_->EvaluateDesign(&eval_context, &req, evaluation);
  if (!s.ok()) return s;
  MutexLock lock(&designs_mu_);
  designs_.emplace_front(cache_key, *evaluation);
  if (designs_.size() > 16) designs_.pop_back();
  return s;
}

}  // namespace hevsize::server
