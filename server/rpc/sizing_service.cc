// Copyright 2026 The hevsize Authors.
#include "server/rpc/sizing_service.h"

#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <exception>
#include <functional>
#include <optional>
#include <stdexcept>

#include "engine/dp/dp_solver.h"
#include "engine/powertrain/achievable_trace.h"
#include "engine/powertrain/design_variables.h"
#include "engine/powertrain/performance.h"
#include "engine/powertrain/powertrain.h"
#include "api/convert.h"
#include "api/display.h"
#include "api/evaluation_table.h"
#include "engine/common/log.h"
#include "engine/common/version.h"
#include "server/common/memory.h"
#include "server/rpc/rpc_status.h"
#include "server/rpc/stored_results.h"
#include "server/rpc/watch_reactor.h"
#include "server/security/auth.h"
#include "server/study/study_record.h"
#include "server/evaluation/fingerprint.h"

namespace hevsize::server {

grpc::Status ToGrpc(const Status& s) {
  if (s.ok()) return grpc::Status::OK;
  return grpc::Status(static_cast<grpc::StatusCode>(static_cast<int>(s.code())), s.message());
}

namespace {

#define HEVSIZE_GRPC_RETURN_IF_ERROR(expr)         \
  do {                                             \
    const ::hevsize::Status hevsize_s_ = (expr);   \
    if (!hevsize_s_.ok()) return ToGrpc(hevsize_s_); \
  } while (false)

constexpr log::Logger kLog("rpc");

// What StudyToProto puts of a finished study's result into the Study:
// baseline, optimum and improvement only (ListStudies, SubmitStudy,
// CancelStudy), the result without its per-evaluation lists (GetStudy with
// STUDY_VIEW_SUMMARY), or the whole result.
enum class ResultView { kSummaryOnly, kWithoutLists, kFull };

Status StudyToProto(Store* store, const StoredStudy& s, ResultView with, hevsize::v1::Study* p) {
  const bool with_result = with != ResultView::kSummaryOnly;
  p->set_id(s.id);
  p->set_request_id(s.request_id);
  HEVSIZE_ASSIGN_OR_RETURN(const StoredStudySpec stored, ReadStoredSpec(s));
  *p->mutable_spec() = api::StudySpecToProto(stored.spec);
  *p->mutable_spec()->mutable_model() = api::ModelToProto(stored.model);
  p->set_state(ToProto(s.state));
  FillProgress(s, p->mutable_progress());
  std::optional<engine::DesignVariables> best_design;
  if (s.has_best && !s.best_key.empty()) {  // one indexed read: GetStudy stays O(1)
    auto best = store->GetEvaluation(s.best_key);
    if (best.ok() && *best) {
      best_design = (*best)->design;
      *p->mutable_progress()->mutable_best_design() = api::DesignToProto(*best_design);
    }
  }
  FillObjective(stored.spec, stored.model, best_design, p->mutable_progress());
  p->set_termination(ToProto(s.termination));
  p->set_message(s.message);
  p->set_created_unix_s(s.created_ms / 1000.0);
  p->set_finished_unix_s(s.finished_ms / 1000.0);
  p->set_owner(s.owner);
  if (!s.result.empty() && !with_result) {
    // The summary only (ListStudies, SubmitStudy, CancelStudy): baseline,
    // optimum and improvement, without parsing the per-evaluation lists,
    // which grow with the study (100 000 points: 15 MB).
    if (!ParseResultSummary(s.result, p)) return InternalError("study " + s.id + ": the stored result does not parse");
  } else if (!s.result.empty()) {
    hevsize::v1::StudyResult result;
    const bool parsed =
        with == ResultView::kWithoutLists ? ParseResultWithoutLists(s.result, &result) : result.ParseFromString(s.result);
    if (!parsed) return InternalError("study " + s.id + ": the stored result does not parse");
    if (result.has_baseline()) *p->mutable_baseline() = result.baseline();
    if (result.has_optimum()) *p->mutable_optimum() = result.optimum();
    p->set_improvement_percent(result.improvement_percent());
    *p->mutable_result() = std::move(result);
  } else if (!s.legacy_result_json.empty()) {
    // Finished under schema v1, whose result was engine JSON: it stays in the
    // database untouched but is not served as a typed result.
    p->set_message(s.message + " (finished under store schema v1: the typed result is not available; "
                               "resubmitting the same spec rebuilds it from the cache without a DP run)");
  }
  return OkStatus();
}

// The evaluation context of a request's `model`, `cycles` and `dp` fields.
StatusOr<EvaluationContext> RequestContext(const StudyManager& manager, const hevsize::v1::ModelSelection& model,
                                           const google::protobuf::RepeatedPtrField<hevsize::v1::CycleRef>& cycles,
                                           const hevsize::v1::DpSettings& dp, bool error_estimate = false) {
  HEVSIZE_ASSIGN_OR_RETURN(engine::ModelParameters m, api::ModelFromProto(model, "model"));
  HEVSIZE_ASSIGN_OR_RETURN(std::vector<engine::StudyCycleSpec> c, api::CyclesFromProto(cycles, "cycles"));
  HEVSIZE_ASSIGN_OR_RETURN(engine::DpOptions d, api::DpOptionsFromProto(dp, "dp"));
  d.error_estimate = error_estimate;
  HEVSIZE_RETURN_IF_ERROR(engine::ValidateDpOptionsForModel(d, m, "dp."));
  return manager.ContextFor(m, c, d);
}

void EvaluationToProto(const StoredEvaluation& e, hevsize::v1::DesignEvaluation* p) {
  p->set_key(e.key);
  *p->mutable_design() = api::DesignToProto(e.design);
  p->set_status(ToProto(e.status));
  p->set_message(e.message);
  p->set_l_per_100km(e.objective);
  p->set_fuel_g(e.fuel_g);
  p->set_compute_s(e.compute_s);
  if (e.status == StoredEvaluationStatus::kPerformanceInfeasible) p->set_violations(e.message);
  const engine::DpOutcome outcome = StoredToOutcome(e);
  if (e.status == StoredEvaluationStatus::kOptimal) {
    p->set_grid_error_estimate_g(outcome.grid_error_estimate_g);
    if (outcome.has_wear) api::OutcomeWearToProto(outcome, p->mutable_wear());
  }
  for (const engine::CycleFuel& c : outcome.cycles) *p->add_cycles() = api::CycleFuelToProto(c);
}

// EvaluationToProto, and the mass and cost of the row's design under `model`
// with `cost` (as EvaluateDesign gives them), the lifetime fuel cost and TCO
// for an OPTIMAL row. A stored design outside today's bounds (a hand-edited
// database) keeps them unset instead of stopping the server.
void EvaluationWithCostToProto(const StoredEvaluation& e, const engine::ModelParameters& model,
                               const engine::CostParameters& cost, hevsize::v1::DesignEvaluation* p) {
  EvaluationToProto(e, p);
  if (!engine::ValidateDesign(e.design).ok()) return;
  api::SetMassAndCost(model, cost, e.design, e.status == StoredEvaluationStatus::kOptimal, e.objective,
                      p->wear().battery_life_km(), p);
}

// True for a message that names store internals: an operation name
// ("Store::InsertStudy: ...", "WriteQueue ...") or a SQLite result code.
bool IsStoreMessage(const std::string& m) {
  return m.find("[sqlite code") != std::string::npos || m.find("Store::") != std::string::npos ||
         m.find("sqlite") != std::string::npos || m.find("SQLite") != std::string::npos;
}

// The client's sentence for a store error with `code`; a full disk names
// its disk (DiskFullSentence of the store's `message`).
std::string StoreSentence(grpc::StatusCode code, const std::string& message) {
  if (code == grpc::StatusCode::RESOURCE_EXHAUSTED) {
    const std::string disk = DiskFullSentence(Status(StatusCode::kResourceExhausted, message));
    if (!disk.empty()) return "the server's storage is full: " + disk + "; nothing was stored; free space on it, then retry";
  }
  switch (code) {
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
      return "the server's storage is full; nothing was stored (retry after an operator frees space)";
    case grpc::StatusCode::UNAVAILABLE: return "the server's store is busy or failed; retry later";
    case grpc::StatusCode::DATA_LOSS: return "the server's stored data is damaged";
    case grpc::StatusCode::FAILED_PRECONDITION: return "the server's store cannot be written";
    case grpc::StatusCode::ALREADY_EXISTS: return "the record already exists";
    case grpc::StatusCode::NOT_FOUND: return "the record does not exist";
    default: return "internal storage error";
  }
}

// CheckMayCancel (server/security/auth.h) for the stored study `study_id`: OK
// when tokens are off, the caller is an admin, or the study does not exist
// (the service then answers NOT_FOUND); a store error as its code.
grpc::Status CheckMayCancelStudy(const TokenTable* tokens, Store* store, const grpc::ServerContextBase& context,
                                 const std::string& study_id) {
  const std::optional<Caller> c = CallerOf(tokens, context);
  if (!c || c->role == Role::kAdmin) return grpc::Status::OK;
  auto row = store->GetStudy(study_id);
  if (!row.ok()) {
    return grpc::Status(static_cast<grpc::StatusCode>(static_cast<int>(row.status().code())), row.status().message());
  }
  if (!*row) return grpc::Status::OK;
  return CheckMayCancel(tokens, context, study_id, (*row)->owner);
}

}  // namespace

grpc::Status ClientMessage(const char* method, const grpc::Status& status) {
  if (status.ok()) return status;
  const std::string& m = status.error_message();
  if (IsStoreMessage(m)) {
    kLog.Error("store error (the client got a plain message)",
               {{"method", method}, {"code", StatusCodeName(static_cast<StatusCode>(status.error_code()))}, {"error", m}});
    return grpc::Status(status.error_code(), StoreSentence(status.error_code(), m) + " (details in the server log)");
  }
  if (m.size() <= api::kMaxMessageBytes && api::IsPrintableText(m)) return status;
  return grpc::Status(status.error_code(), api::DisplayString(m, api::kMaxMessageBytes));
}

SizingServiceImpl::SizingServiceImpl(Store* store, EvaluationCache* cache, CycleRegistry* cycles,
                                     StudyManager* manager, hevsize::v1::ServerInfo info, RequestLimits limits,
                                     ServiceLimits service_limits, std::shared_ptr<const TokenTable> tokens)
    : store_(store),
      cache_(cache),
      cycles_(cycles),
      manager_(manager),
      info_(std::move(info)),
      limits_(limits),
      throw_in_([] {
        const char* v = std::getenv("HEVSIZE_TEST_THROW_IN");
        return std::string(v != nullptr ? v : "");
      }()),
      service_limits_(service_limits),
      tokens_(std::move(tokens)),
      watch_pool_(std::make_unique<WatchPumpPool>()) {}

SizingServiceImpl::~SizingServiceImpl() = default;

int SizingServiceImpl::OpenWatchStreams() const {
  MutexLock lock(&watch_mu_);
  return open_watches_;
}

grpc::Status SizingServiceImpl::AcquireWatch(const std::string& caller) {
  MutexLock lock(&watch_mu_);
  if (open_watches_ >= service_limits_.max_watch_streams) {
    return grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                        "the server has " + std::to_string(open_watches_) +
                            " open WatchStudy streams, the limit --max-watch-streams = " +
                            std::to_string(service_limits_.max_watch_streams) + "; retry later");
  }
  int& mine = watches_by_caller_[caller];
  if (mine >= service_limits_.max_watch_streams_per_caller) {
    if (mine == 0) watches_by_caller_.erase(caller);
    return grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                        "this caller has " + std::to_string(mine) +
                            " open WatchStudy streams, the limit --max-watch-streams-per-caller = " +
                            std::to_string(service_limits_.max_watch_streams_per_caller) +
                            "; close one first");
  }
  ++mine;
  ++open_watches_;
  return grpc::Status::OK;
}

void SizingServiceImpl::ReleaseWatch(const std::string& caller) {
  bool last = false;
  {
    MutexLock lock(&watch_mu_);
    last = --open_watches_ == 0;
    if (auto it = watches_by_caller_.find(caller); it != watches_by_caller_.end() && --it->second <= 0) {
      watches_by_caller_.erase(it);
    }
  }
  // The last open stream closed: the freed event and stream buffers of
  // every watch go back to the system (server/common/memory.h), on the watch
  // thread, not on gRPC's callback thread that runs this.
  if (last) watch_pool_->Post([] { ReleaseFreedMemory("last watch stream closed"); });
}

template <class Handler>
grpc::Status SizingServiceImpl::Guard(const char* method, Handler&& handler) {
  try {
    if (!throw_in_.empty() && throw_in_ == method) {
      throw std::runtime_error("HEVSIZE_TEST_THROW_IN: a test asked " + throw_in_ + " to throw");
    }
    return ClientMessage(method, handler());
  } catch (const std::exception& e) {
    kLog.Error("an exception escaped a handler; answered INTERNAL", {{"method", method}, {"exception", e.what()}});
  } catch (...) {
    kLog.Error("an exception escaped a handler; answered INTERNAL", {{"method", method}, {"exception", "(not a std::exception)"}});
  }
  return grpc::Status(grpc::StatusCode::INTERNAL,
                      std::string("internal error in ") + method + "; the server logged it and keeps serving");
}

#define HEVSIZE_GUARDED(Method, Request, Response)                                              \
  grpc::Status SizingServiceImpl::Method(grpc::ServerContext* c, const Request* q, Response* r) { \
    return Guard(#Method, [&] { return Do##Method(c, q, r); });                                  \
  }
HEVSIZE_GUARDED(SubmitStudy, hevsize::v1::SubmitStudyRequest, hevsize::v1::Study)
HEVSIZE_GUARDED(GetStudy, hevsize::v1::GetStudyRequest, hevsize::v1::Study)
HEVSIZE_GUARDED(ListStudies, hevsize::v1::ListStudiesRequest, hevsize::v1::ListStudiesResponse)
HEVSIZE_GUARDED(CancelStudy, hevsize::v1::CancelStudyRequest, hevsize::v1::Study)
HEVSIZE_GUARDED(EvaluateDesign, hevsize::v1::EvaluateDesignRequest, hevsize::v1::DesignEvaluation)
HEVSIZE_GUARDED(ListEvaluations, hevsize::v1::ListEvaluationsRequest, hevsize::v1::ListEvaluationsResponse)
HEVSIZE_GUARDED(LookupDesigns, hevsize::v1::LookupDesignsRequest, hevsize::v1::LookupDesignsResponse)
HEVSIZE_GUARDED(PutCycle, hevsize::v1::PutCycleRequest, hevsize::v1::Cycle)
#undef HEVSIZE_GUARDED

grpc::Status SizingServiceImpl::DoSubmitStudy(grpc::ServerContext* context, const hevsize::v1::SubmitStudyRequest* req,
                                            hevsize::v1::Study* resp) {
  if (req->request_id().size() > 128) return Invalid("request_id is longer than 128 characters");
  auto spec = api::StudySpecFromProto(req->spec());
  if (!spec.ok()) return ToGrpc(spec.status());
  auto model = api::ModelFromProto(req->spec().model(), "spec.model");
  if (!model.ok()) return ToGrpc(model.status());
  // Admitted and priced before anything is stored: a study whose DP, Latin
  // hypercube or records cannot run on this server is refused now.
  HEVSIZE_GRPC_RETURN_IF_ERROR(engine::ValidateDpOptionsForModel(spec->dp, *model, "spec.dp."));
  auto ctx = manager_->ContextFor(*model, spec->cycles, engine::StudyDpOptions(*spec, *model));
  if (!ctx.ok()) return ToGrpc(ctx.status());
  HEVSIZE_GRPC_RETURN_IF_ERROR(AdmitStudy(*spec, *ctx, limits_));
  auto study = manager_->Submit(req->request_id(), *spec, *model, OwnerFor(tokens_.get(), *context));
  if (!study.ok()) return ToGrpc(study.status());
  return ToGrpc(StudyToProto(store_, *study, ResultView::kSummaryOnly, resp));
}

grpc::Status SizingServiceImpl::DoGetStudy(grpc::ServerContext*, const hevsize::v1::GetStudyRequest* req,
                                         hevsize::v1::Study* resp) {
  if (grpc::Status s = CheckId(req->id(), "id"); !s.ok()) return s;
  if (!hevsize::v1::StudyView_IsValid(req->view())) {
    return Invalid("view = " + std::to_string(req->view()) + " is not a StudyView value");
  }
  const ResultView view =
      req->view() == hevsize::v1::STUDY_VIEW_SUMMARY ? ResultView::kWithoutLists : ResultView::kFull;
  // A study that ended FAILED while its store was gone: its end is in
  // memory, and the lost file may no longer answer reads at all (SQLite's
  // disk I/O errors on a deleted file), so it is not asked for the row; the
  // lists it cannot give are left out.
  if (auto end = manager_->UnstoredEndOf(req->id())) {
    if (!StudyToProto(store_, end->row, view, resp).ok()) {
      resp->Clear();
      HEVSIZE_GRPC_RETURN_IF_ERROR(StudyToProto(store_, end->row, ResultView::kSummaryOnly, resp));
    }
    if (auto problem = manager_->StorageProblem(req->id())) resp->set_message(*problem);
    return grpc::Status::OK;
  }
  auto row = store_->GetStudy(req->id());
  if (!row.ok()) return ToGrpc(row.status());
  if (!*row) return StudyNotFound(req->id());
  HEVSIZE_GRPC_RETURN_IF_ERROR(StudyToProto(store_, **row, view, resp));
  // A storage fault the store itself cannot record (disk full, file lost).
  if (auto problem = manager_->StorageProblem(req->id())) resp->set_message(*problem);
  return grpc::Status::OK;
}

grpc::Status SizingServiceImpl::DoListStudies(grpc::ServerContext*, const hevsize::v1::ListStudiesRequest* req,
                                            hevsize::v1::ListStudiesResponse* resp) {
  if (req->page_size() < 0 || req->page_size() > kMaxPageSize) {
    return Invalid("page_size = " + std::to_string(req->page_size()) + " is outside [0, " +
                   std::to_string(kMaxPageSize) + "]");
  }
  if (!hevsize::v1::StudyState_IsValid(req->state())) return Invalid("state is not a StudyState value");
  auto page = store_->ListStudies({.state = FromProto(req->state()),
                                   .owner = req->owner(),
                                   .page_size = req->page_size() == 0 ? 50 : req->page_size(),
                                   .page_token = req->page_token()});
  if (!page.ok()) return ToGrpc(page.status());
  for (const StoredStudy& s : page->first) {
    hevsize::v1::Study* study = resp->add_studies();
    const std::optional<StudyManager::UnstoredEnd> end = manager_->UnstoredEndOf(s.id);  // as in GetStudy
    HEVSIZE_GRPC_RETURN_IF_ERROR(StudyToProto(store_, end ? end->row : s, ResultView::kSummaryOnly, study));
    if (auto problem = manager_->StorageProblem(s.id)) study->set_message(*problem);
  }
  resp->set_next_page_token(page->second);
  return grpc::Status::OK;
}

grpc::Status SizingServiceImpl::DoCancelStudy(grpc::ServerContext* context, const hevsize::v1::CancelStudyRequest* req,
                                            hevsize::v1::Study* resp) {
  if (grpc::Status s = CheckId(req->id(), "id"); !s.ok()) return s;
  if (const grpc::Status may = CheckMayCancelStudy(tokens_.get(), store_, *context, req->id()); !may.ok()) return may;
  auto s = manager_->Cancel(req->id());
  if (!s.ok()) return ToGrpc(s.status());
  return ToGrpc(StudyToProto(store_, *s, ResultView::kSummaryOnly, resp));
}

grpc::ServerWriteReactor<hevsize::v1::StudyEvent>* SizingServiceImpl::WatchStudy(
    grpc::CallbackServerContext* context, const hevsize::v1::WatchStudyRequest* req) {
  const std::string caller = WatchCaller(tokens_.get(), *context);
  return NewWatchReactor(
      store_, manager_, watch_pool_.get(), *req, !throw_in_.empty() && throw_in_ == "WatchStudy",
      [this, &caller] { return AcquireWatch(caller); }, [this, caller] { ReleaseWatch(caller); });
}

namespace {

// The request's deadline passed or its client cancelled.
bool RequestGone(grpc::ServerContext* c) {
  return c != nullptr && (c->IsCancelled() || c->deadline() < std::chrono::system_clock::now());
}

grpc::Status GoneStatus(grpc::ServerContext* c) {
  if (c != nullptr && c->deadline() < std::chrono::system_clock::now()) {
    return grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED, "the deadline passed; the evaluation was cancelled");
  }
  return grpc::Status(grpc::StatusCode::CANCELLED, "the client cancelled; the evaluation was cancelled");
}

}  // namespace

grpc::Status SizingServiceImpl::DoEvaluateDesign(grpc::ServerContext* call, const hevsize::v1::EvaluateDesignRequest* req,
                                               hevsize::v1::DesignEvaluation* resp) {
  auto design = api::DesignFromProto(req->design(), "design");
  if (!design.ok()) return ToGrpc(design.status());
  // EvaluateDesign runs the DP with its grid error estimate (a
  // second solve at twice the SOC step); studies run without it.
  auto ctx = RequestContext(*manager_, req->model(), req->cycles(), req->dp(), /*error_estimate=*/true);
  if (!ctx.ok()) return ToGrpc(ctx.status());
  HEVSIZE_GRPC_RETURN_IF_ERROR(AdmitEvaluation(*ctx, limits_));  // before anything is allocated
  auto cost = api::CostFromProto(req->cost(), "cost");
  if (!cost.ok()) return ToGrpc(cost.status());
  if (manager_->shutting_down()) return grpc::Status(grpc::StatusCode::UNAVAILABLE, "the server is shutting down");

  // Feasibility first, on every cycle.
  auto pt = engine::Powertrain::Create(ctx->params, *design);
  if (!pt.ok()) return ToGrpc(pt.status());
  std::vector<engine::ConstraintCheck> checks;
  std::string violations;
  bool performance_ok = true;
  for (const engine::WeightedCycle& c : ctx->cycles) {
    const engine::PerformanceReport r = engine::EvaluatePerformance(*pt, &c.cycle);
    if (checks.empty()) checks = r.checks;
    performance_ok = performance_ok && r.feasible;
    for (const std::string& v : r.violations) violations += (violations.empty() ? "" : "; ") + v;
  }
  api::ChecksToProto(checks, resp->mutable_constraints());
  *resp->mutable_design() = api::DesignToProto(*design);
  if (!performance_ok) {
    resp->set_status(hevsize::v1::EVALUATION_STATUS_PERFORMANCE_INFEASIBLE);
    resp->set_message(violations);
    resp->set_violations(violations);
    api::SetMassAndCost(ctx->params, *cost, *design, /*feasible=*/false, 0, 0, resp);
    return grpc::Status::OK;
  }
  std::vector<std::string> keys;
  // The request's deadline or cancellation cancels its DP (when no other
  // request waits for the same key).
  const EvaluationCache::CancelledFn gone = [call] { return RequestGone(call); };
  std::vector<Status> store_errors;
  // A design stored by a study (which runs without the estimate: another
  // key) is answered from its row, so that EvaluateDesign never computes a
  // stored design again; its grid_error_estimate_g is then the
  // backward/forward gap alone (proto DesignEvaluation). A row with the
  // estimate is preferred.
  engine::DpOutcome o;
  std::optional<StoredEvaluation> prior;
  if (auto plain = RequestContext(*manager_, req->model(), req->cycles(), req->dp(), /*error_estimate=*/false);
      plain.ok()) {
    // One read of both rows: with the estimate (preferred), and a study's.
    if (auto rows = store_->GetEvaluations(
            {EvaluationKey(ctx->fingerprint, *design), EvaluationKey(plain->fingerprint, *design)});
        rows.ok()) {
      prior = (*rows)[0] ? (*rows)[0] : (*rows)[1];
    }
  }
  if (prior) {
    o = StoredToOutcome(*prior);
    o.cache_hit = true;
    cache_->CountHit(o);
    keys = {prior->key};
    store_errors.resize(1);
  } else {
    o = cache_->Evaluate(*ctx, {*design}, &keys, gone, &store_errors)[0];
  }
  if (o.status != engine::DpOutcome::Status::kOptimal && RequestGone(call)) return GoneStatus(call);
  if (!store_errors[0].ok()) {
    // The result is right but not cached: say so (plain words; the store's
    // message is in the log).
    resp->set_storage_error(StoreSentence(static_cast<grpc::StatusCode>(store_errors[0].code()),
                                          store_errors[0].message()) +
                            " (" + StatusCodeName(store_errors[0].code()) + "): this evaluation was not stored");
  }
  const StoredEvaluation row = OutcomeToStored(keys[0], ctx->fingerprint, *design, o);
  resp->set_key(row.key);
  resp->set_status(ToProto(row.status));
  resp->set_message(o.message);
  resp->set_l_per_100km(o.objective);
  resp->set_fuel_g(o.fuel_g);
  resp->set_grid_error_estimate_g(o.grid_error_estimate_g);
  resp->set_cache_hit(o.cache_hit);
  resp->set_compute_s(o.compute_s);
  for (const engine::CycleFuel& c : o.cycles) *resp->add_cycles() = api::CycleFuelToProto(c);
  const bool optimal = o.status == engine::DpOutcome::Status::kOptimal;
  if (optimal && o.has_wear) api::OutcomeWearToProto(o, resp->mutable_wear());
  api::SetMassAndCost(ctx->params, *cost, *design, optimal, o.objective, optimal ? o.battery_life_km : 0, resp);
  if (req->include_trajectory() && o.status == engine::DpOutcome::Status::kOptimal) {
    // Solved on the worker pool with single flight (never on this thread).
    auto r = cache_->SolveTrajectory(*ctx, *design, gone);
    if (!r.ok()) return r.status().code() == StatusCode::kCancelled ? GoneStatus(call) : ToGrpc(r.status());
    api::TrajectoryToProto((*r)->trajectory, resp->mutable_trajectory());
  }
  return grpc::Status::OK;
}

grpc::Status SizingServiceImpl::DoListEvaluations(grpc::ServerContext*, const hevsize::v1::ListEvaluationsRequest* req,
                                                hevsize::v1::ListEvaluationsResponse* resp) {
  if (req->page_size() < 0 || req->page_size() > kMaxPageSize) {
    return Invalid("page_size = " + std::to_string(req->page_size()) + " is outside [0, " +
                   std::to_string(kMaxPageSize) + "]");
  }
  // A study's rows carry the mass and cost of their designs under the study's
  // model and CostSettings; the listing of all rows (of any model) does not.
  std::optional<StoredStudySpec> study;
  if (!req->study_id().empty()) {
    if (grpc::Status s = CheckId(req->study_id(), "study_id"); !s.ok()) return s;
    auto row = store_->GetStudy(req->study_id());
    if (!row.ok()) return ToGrpc(row.status());
    if (!*row) return StudyNotFound(req->study_id());
    auto spec = ReadStoredSpec(**row);
    if (!spec.ok()) return ToGrpc(spec.status());
    study = *std::move(spec);
  }
  auto page = store_->ListEvaluations({.study_id = req->study_id(),
                                       .feasible_only = req->feasible_only(),
                                       .order_by_fuel = req->order_by_fuel(),
                                       .page_size = req->page_size() == 0 ? 100 : req->page_size(),
                                       .page_token = req->page_token()});
  if (!page.ok()) return ToGrpc(page.status());
  for (const StoredEvaluation& e : page->first) {
    if (study) {
      EvaluationWithCostToProto(e, study->model, study->spec.cost, resp->add_evaluations());
    } else {
      EvaluationToProto(e, resp->add_evaluations());
    }
  }
  resp->set_next_page_token(page->second);
  return grpc::Status::OK;
}

grpc::Status SizingServiceImpl::DoLookupDesigns(grpc::ServerContext*, const hevsize::v1::LookupDesignsRequest* req,
                                              hevsize::v1::LookupDesignsResponse* resp) {
  if (req->designs_size() > kMaxDesignsPerLookup) {
    return Invalid("designs has " + std::to_string(req->designs_size()) + " entries; at most " +
                   std::to_string(kMaxDesignsPerLookup));
  }
  std::vector<engine::DesignVariables> designs;
  for (int i = 0; i < req->designs_size(); ++i) {
    auto d = api::DesignFromProto(req->designs(i), "designs[" + std::to_string(i) + "]");
    if (!d.ok()) return ToGrpc(d.status());
    designs.push_back(*d);
  }
  auto ctx = RequestContext(*manager_, req->model(), req->cycles(), req->dp());
  if (!ctx.ok()) return ToGrpc(ctx.status());
  auto cost = api::CostFromProto(req->cost(), "cost");
  if (!cost.ok()) return ToGrpc(cost.status());
  auto found = cache_->Lookup(*ctx, designs);
  if (!found.ok()) return ToGrpc(found.status());
  // Rows EvaluateDesign stored (with the grid error estimate: another key)
  // count as found too.
  if (auto with = RequestContext(*manager_, req->model(), req->cycles(), req->dp(), /*error_estimate=*/true);
      with.ok()) {
    std::vector<size_t> missing;
    std::vector<engine::DesignVariables> again;
    for (size_t i = 0; i < designs.size(); ++i) {
      if (!(*found)[i]) {
        missing.push_back(i);
        again.push_back(designs[i]);
      }
    }
    if (!again.empty()) {
      if (auto more = cache_->Lookup(*with, again); more.ok()) {
        for (size_t j = 0; j < missing.size(); ++j) (*found)[missing[j]] = (*more)[j];
      }
    }
  }
  for (size_t i = 0; i < designs.size(); ++i) {
    hevsize::v1::DesignEvaluation* e = resp->add_evaluations();
    if ((*found)[i]) {
      EvaluationWithCostToProto(*(*found)[i], ctx->params, *cost, e);
      e->set_cache_hit(true);
    } else {
      // Not evaluated yet: the mass and component cost are known all the same.
      e->set_key(EvaluationKey(ctx->fingerprint, designs[i]));
      *e->mutable_design() = api::DesignToProto(designs[i]);
      api::SetMassAndCost(ctx->params, *cost, designs[i], /*feasible=*/false, 0, 0, e);
    }
    resp->add_found((*found)[i].has_value());
  }
  return grpc::Status::OK;
}

namespace {

// The Cycle message of ListCycles and PutCycle, warnings included.
void CycleToProto(const CycleInfo& c, hevsize::v1::Cycle* p) {
  p->set_name(c.name);
  p->set_source(c.source);
  p->set_samples(c.stats.num_samples);
  p->set_duration_s(c.stats.duration_s);
  p->set_distance_km(c.stats.distance_m / 1000);
  p->set_max_speed_kmh(c.stats.max_speed_mps * 3.6);
  p->set_mean_speed_kmh(c.stats.mean_speed_mps * 3.6);
  p->set_content_hash(c.content_hash);
  for (const std::string& w : c.warnings) p->add_warnings(w);
}

}  // namespace

grpc::Status SizingServiceImpl::ListCycles(grpc::ServerContext*, const hevsize::v1::ListCyclesRequest*,
                                           hevsize::v1::ListCyclesResponse* resp) {
  return Guard("ListCycles", [&] {
  for (const CycleInfo& c : cycles_->List()) CycleToProto(c, resp->add_cycles());
  return grpc::Status::OK;
  });
}

grpc::Status SizingServiceImpl::DoPutCycle(grpc::ServerContext*, const hevsize::v1::PutCycleRequest* req,
                                         hevsize::v1::Cycle* resp) {
  // A CSV of more lines than the sample limit (header included) is refused
  // before it is parsed.
  if (const size_t lines = static_cast<size_t>(std::count(req->csv().begin(), req->csv().end(), '\n'));
      lines > static_cast<size_t>(limits_.max_cycle_samples) + 1) {
    HEVSIZE_GRPC_RETURN_IF_ERROR(CheckCycleSamples(api::DisplayString(req->name()), static_cast<double>(lines - 1), limits_));
  }
  auto info = cycles_->Put(req->name(), req->csv());
  if (!info.ok()) return ToGrpc(info.status());
  CycleToProto(*info, resp);
  return grpc::Status::OK;
}

grpc::Status SizingServiceImpl::GetServerInfo(grpc::ServerContext*, const hevsize::v1::GetServerInfoRequest*,
                                              hevsize::v1::ServerInfo* resp) {
  return Guard("GetServerInfo", [&] {
    *resp = info_;
    return grpc::Status::OK;
  });
}

hevsize::v1::ServerInfo BaseServerInfo(const engine::ModelParameters& params, const std::string& fingerprint,
                                       const RequestLimits& limits) {
  hevsize::v1::ServerInfo info;
  info.set_version(kVersion);
  info.set_model_profile(params.profile);
  info.set_model_version(std::to_string(params.version));
  info.set_model_fingerprint(fingerprint);
#ifdef HEVSIZE_BUILD_TYPE
  info.set_build_type(HEVSIZE_BUILD_TYPE);
#endif
#if defined(__clang__)
  info.set_compiler("clang " __clang_version__);
#elif defined(__GNUC__)
  info.set_compiler("gcc " __VERSION__);
#endif
  info.set_grpc_version(grpc::Version());
  // GOOGLE_PROTOBUF_VERSION is major * 10^6 + minor * 10^3 + patch ("3.21.12"; the
  // formatting of protobuf's internal VersionString).
  constexpr int kProtobuf = GOOGLE_PROTOBUF_VERSION;
  info.set_protobuf_version(std::to_string(kProtobuf / 1000000) + "." + std::to_string(kProtobuf / 1000 % 1000) +
                            "." + std::to_string(kProtobuf % 1000));
  info.set_max_cycles_per_request(api::kMaxCyclesPerRequest);
  info.set_max_designs_per_lookup(kMaxDesignsPerLookup);
  info.set_max_page_size(kMaxPageSize);
  info.set_max_cycle_csv_bytes(kMaxCycleCsvBytes);
  info.set_max_dp_memory_mb(limits.max_dp_memory_mb);
  info.set_max_cycle_samples(limits.max_cycle_samples);
  info.set_max_study_memory_mb(limits.max_study_memory_mb);
  info.set_max_study_evaluations(limits.max_study_evaluations);
  return info;
}

}  // namespace hevsize::server
