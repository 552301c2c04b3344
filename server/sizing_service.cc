// Copyright 2026 The hevsize Authors.
#include "server/sizing_service.h"

#include <grpcpp/grpcpp.h>

#include <chrono>

#include "engine/dp/dp_solver.h"
#include "engine/powertrain/achievable_trace.h"
#include "engine/powertrain/performance.h"
#include "engine/powertrain/powertrain.h"
#include "api/convert.h"
#include "engine/common/version.h"
#include "server/auth.h"
#include "server/study_record.h"
#include "server/fingerprint.h"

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

grpc::Status Invalid(const std::string& m) { return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, m); }


Status StudyToProto(Store* store, const StoredStudy& s, bool with_result, hevsize::v1::Study* p) {
  p->set_id(s.id);
  p->set_request_id(s.request_id);
  HEVSIZE_ASSIGN_OR_RETURN(const StoredStudySpec stored, ReadStoredSpec(s));
  *p->mutable_spec() = api::StudySpecToProto(stored.spec);
  *p->mutable_spec()->mutable_model() = api::ModelToProto(stored.model);
  p->set_state(static_cast<hevsize::v1::StudyState>(s.state));
  FillProgress(s, p->mutable_progress());
  if (s.has_best && !s.best_key.empty()) {  // one indexed read: GetStudy stays O(1)
    auto best = store->GetEvaluation(s.best_key);
    if (best.ok() && *best) *p->mutable_progress()->mutable_best_design() = api::DesignToProto((*best)->design);
  }
  p->set_termination(StoredTermination(s.termination));
  p->set_message(s.message);
  p->set_created_unix_s(s.created_ms / 1000.0);
  p->set_finished_unix_s(s.finished_ms / 1000.0);
  p->set_owner(s.owner);
  if (!s.result.empty()) {
    hevsize::v1::StudyResult result;
    if (!result.ParseFromString(s.result)) return InternalError("study " + s.id + ": the stored result does not parse");
    if (result.has_baseline()) *p->mutable_baseline() = result.baseline();
    if (result.has_optimum()) *p->mutable_optimum() = result.optimum();
    p->set_improvement_percent(result.improvement_percent());
    if (with_result) *p->mutable_result() = std::move(result);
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
                                           const hevsize::v1::DpSettings& dp) {
  HEVSIZE_ASSIGN_OR_RETURN(engine::ModelParameters m, api::ModelFromProto(model, "model"));
  HEVSIZE_ASSIGN_OR_RETURN(std::vector<engine::StudyCycleSpec> c, api::CyclesFromProto(cycles, "cycles"));
  HEVSIZE_ASSIGN_OR_RETURN(engine::DpOptions d, api::DpOptionsFromProto(dp, "dp"));
  return manager.ContextFor(m, c, d);
}

void EvaluationToProto(const StoredEvaluation& e, hevsize::v1::DesignEvaluation* p) {
  p->set_key(e.key);
  *p->mutable_design() = api::DesignToProto(e.design);
  p->set_status(static_cast<hevsize::v1::EvaluationStatus>(e.status));
  p->set_message(e.message);
  p->set_l_per_100km(e.objective);
  p->set_fuel_g(e.fuel_g);
  p->set_compute_s(e.compute_s);
  if (e.status == hevsize::v1::EVALUATION_STATUS_PERFORMANCE_INFEASIBLE) p->set_violations(e.message);
  for (const engine::CycleFuel& c : StoredToOutcome(e).cycles) *p->add_cycles() = api::CycleFuelToProto(c);
}

}  // namespace

grpc::Status SizingServiceImpl::SubmitStudy(grpc::ServerContext* context, const hevsize::v1::SubmitStudyRequest* req,
                                            hevsize::v1::Study* resp) {
  if (req->request_id().size() > 128) return Invalid("request_id is longer than 128 characters");
  auto spec = api::StudySpecFromProto(req->spec());
  if (!spec.ok()) return ToGrpc(spec.status());
  auto model = api::ModelFromProto(req->spec().model(), "spec.model");
  if (!model.ok()) return ToGrpc(model.status());
  auto study = manager_->Submit(req->request_id(), *spec, *model, OwnerFor(*context));
  if (!study.ok()) return ToGrpc(study.status());
  return ToGrpc(StudyToProto(store_, *study, false, resp));
}

grpc::Status SizingServiceImpl::GetStudy(grpc::ServerContext*, const hevsize::v1::GetStudyRequest* req,
                                         hevsize::v1::Study* resp) {
  if (req->id().empty()) return Invalid("id is empty");
  auto row = store_->GetStudy(req->id());
  if (!row.ok()) return ToGrpc(row.status());
  if (!*row) return grpc::Status(grpc::StatusCode::NOT_FOUND, "study '" + req->id() + "' does not exist");
  return ToGrpc(StudyToProto(store_, **row, true, resp));
}

grpc::Status SizingServiceImpl::ListStudies(grpc::ServerContext*, const hevsize::v1::ListStudiesRequest* req,
                                            hevsize::v1::ListStudiesResponse* resp) {
  if (req->page_size() < 0 || req->page_size() > kMaxPageSize) {
    return Invalid("page_size = " + std::to_string(req->page_size()) + " is outside [0, " +
                   std::to_string(kMaxPageSize) + "]");
  }
  if (!hevsize::v1::StudyState_IsValid(req->state())) return Invalid("state is not a StudyState value");
  auto page = store_->ListStudies(req->state(), req->page_size() == 0 ? 50 : req->page_size(), req->page_token(),
                                  req->owner());
  if (!page.ok()) return ToGrpc(page.status());
  for (const StoredStudy& s : page->first) HEVSIZE_GRPC_RETURN_IF_ERROR(StudyToProto(store_, s, false, resp->add_studies()));
  resp->set_next_page_token(page->second);
  return grpc::Status::OK;
}

grpc::Status SizingServiceImpl::CancelStudy(grpc::ServerContext* context, const hevsize::v1::CancelStudyRequest* req,
                                            hevsize::v1::Study* resp) {
  if (req->id().empty()) return Invalid("id is empty");
  if (const grpc::Status may = CheckMayCancelStudy(store_, *context, req->id()); !may.ok()) return may;
  auto s = manager_->Cancel(req->id());
  if (!s.ok()) return ToGrpc(s.status());
  return ToGrpc(StudyToProto(store_, *s, false, resp));
}

grpc::Status SizingServiceImpl::WatchStudy(grpc::ServerContext* ctx, const hevsize::v1::WatchStudyRequest* req,
                                           grpc::ServerWriter<hevsize::v1::StudyEvent>* writer) {
  if (req->id().empty()) return Invalid("id is empty");
  if (req->after_sequence() < 0) return Invalid("after_sequence = " + std::to_string(req->after_sequence()) + " must be >= 0");
  std::int64_t after = req->after_sequence();
  while (!ctx->IsCancelled()) {
    auto row = store_->GetStudy(req->id());
    if (!row.ok()) return ToGrpc(row.status());
    if (!*row) return grpc::Status(grpc::StatusCode::NOT_FOUND, "study '" + req->id() + "' does not exist");
    const bool finished = IsFinished((*row)->state);
    auto events = store_->ListEvents(req->id(), after, 500);
    if (!events.ok()) return ToGrpc(events.status());
    for (const StoredEvent& e : *events) {
      hevsize::v1::StudyEvent event;
      if (!event.ParseFromString(e.payload)) {
        return grpc::Status(grpc::StatusCode::DATA_LOSS, "event " + std::to_string(e.sequence) + " is damaged");
      }
      if (!writer->Write(event)) return grpc::Status::OK;  // the client went away
      after = e.sequence;
    }
    if (events->empty()) {
      if (finished && after >= (*row)->last_sequence) return grpc::Status::OK;
      if (manager_->shutting_down()) return grpc::Status(grpc::StatusCode::UNAVAILABLE, "the server is shutting down");
      manager_->WaitForEvents(req->id(), after, 500);
    }
  }
  return grpc::Status(grpc::StatusCode::CANCELLED, "the client cancelled the watch");
}

grpc::Status SizingServiceImpl::EvaluateDesign(grpc::ServerContext*, const hevsize::v1::EvaluateDesignRequest* req,
                                               hevsize::v1::DesignEvaluation* resp) {
  auto design = api::DesignFromProto(req->design(), "design");
  if (!design.ok()) return ToGrpc(design.status());
  auto ctx = RequestContext(*manager_, req->model(), req->cycles(), req->dp());
  if (!ctx.ok()) return ToGrpc(ctx.status());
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
    api::SetMassAndCost(ctx->params, *cost, *design, /*feasible=*/false, 0, resp);
    return grpc::Status::OK;
  }
  std::vector<std::string> keys;
  const engine::DpOutcome o = cache_->Evaluate(*ctx, {*design}, &keys)[0];
  const StoredEvaluation row = OutcomeToStored(keys[0], ctx->fingerprint, *design, o);
  resp->set_key(row.key);
  resp->set_status(static_cast<hevsize::v1::EvaluationStatus>(row.status));
  resp->set_message(o.message);
  resp->set_l_per_100km(o.objective);
  resp->set_fuel_g(o.fuel_g);
  resp->set_cache_hit(o.cache_hit);
  resp->set_compute_s(o.compute_s);
  for (const engine::CycleFuel& c : o.cycles) *resp->add_cycles() = api::CycleFuelToProto(c);
  api::SetMassAndCost(ctx->params, *cost, *design, o.status == engine::DpOutcome::Status::kOptimal, o.objective, resp);
  if (req->include_trajectory() && o.status == engine::DpOutcome::Status::kOptimal) {
    engine::DpSolver solver(ctx->dp);
    // The DP's own cycle: the achieved trace under profiles with one.
    const engine::DpResult r = solver.Solve(*pt, engine::DpCycle(*pt, ctx->cycles[0].cycle));
    const engine::DpTrajectory& t = r.trajectory;
    for (int k = 0; k < t.size(); ++k) {
      hevsize::v1::TrajectoryPoint* p = resp->add_trajectory();
      p->set_time_s(t.time_s[k]);
      p->set_speed_mps(t.speed_mps[k]);
      p->set_gear(t.gear[k]);
      p->set_soc(t.soc[k]);
      p->set_engine_speed_rad_s(t.engine_speed_rad_s[k]);
      p->set_engine_torque_nm(t.engine_torque_nm[k]);
      p->set_motor_torque_nm(t.motor_torque_nm[k]);
      p->set_brake_torque_nm(t.brake_torque_nm[k]);
      p->set_battery_power_w(t.battery_power_w[k]);
      p->set_battery_current_a(t.battery_current_a[k]);
      p->set_fuel_rate_g_s(t.fuel_rate_g_s[k]);
    }
  }
  return grpc::Status::OK;
}

grpc::Status SizingServiceImpl::ListEvaluations(grpc::ServerContext*, const hevsize::v1::ListEvaluationsRequest* req,
                                                hevsize::v1::ListEvaluationsResponse* resp) {
  if (req->page_size() < 0 || req->page_size() > kMaxPageSize) {
    return Invalid("page_size = " + std::to_string(req->page_size()) + " is outside [0, " +
                   std::to_string(kMaxPageSize) + "]");
  }
  if (!req->study_id().empty()) {
    auto row = store_->GetStudy(req->study_id());
    if (!row.ok()) return ToGrpc(row.status());
    if (!*row) return grpc::Status(grpc::StatusCode::NOT_FOUND, "study '" + req->study_id() + "' does not exist");
  }
  auto page = store_->ListEvaluations(req->study_id(), req->feasible_only(), req->order_by_fuel(),
                                      req->page_size() == 0 ? 100 : req->page_size(), req->page_token());
  if (!page.ok()) return ToGrpc(page.status());
  for (const StoredEvaluation& e : page->first) EvaluationToProto(e, resp->add_evaluations());
  resp->set_next_page_token(page->second);
  return grpc::Status::OK;
}

grpc::Status SizingServiceImpl::LookupDesigns(grpc::ServerContext*, const hevsize::v1::LookupDesignsRequest* req,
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
  auto found = cache_->Lookup(*ctx, designs);
  if (!found.ok()) return ToGrpc(found.status());
  for (size_t i = 0; i < designs.size(); ++i) {
    hevsize::v1::DesignEvaluation* e = resp->add_evaluations();
    if ((*found)[i]) {
      EvaluationToProto(*(*found)[i], e);
      e->set_cache_hit(true);
    } else {
      e->set_key(EvaluationKey(ctx->fingerprint, designs[i]));
      *e->mutable_design() = api::DesignToProto(designs[i]);
    }
    resp->add_found((*found)[i].has_value());
  }
  return grpc::Status::OK;
}

grpc::Status SizingServiceImpl::ListCycles(grpc::ServerContext*, const hevsize::v1::ListCyclesRequest*,
                                           hevsize::v1::ListCyclesResponse* resp) {
  for (const CycleInfo& c : cycles_->List()) {
    hevsize::v1::Cycle* p = resp->add_cycles();
    p->set_name(c.name);
    p->set_source(c.source);
    p->set_samples(c.stats.num_samples);
    p->set_duration_s(c.stats.duration_s);
    p->set_distance_km(c.stats.distance_m / 1000);
    p->set_max_speed_kmh(c.stats.max_speed_mps * 3.6);
    p->set_mean_speed_kmh(c.stats.mean_speed_mps * 3.6);
    p->set_content_hash(c.content_hash);
  }
  return grpc::Status::OK;
}

grpc::Status SizingServiceImpl::PutCycle(grpc::ServerContext*, const hevsize::v1::PutCycleRequest* req,
                                         hevsize::v1::Cycle* resp) {
  auto info = cycles_->Put(req->name(), req->csv());
  if (!info.ok()) return ToGrpc(info.status());
  resp->set_name(info->name);
  resp->set_source(info->source);
  resp->set_samples(info->stats.num_samples);
  resp->set_duration_s(info->stats.duration_s);
  resp->set_distance_km(info->stats.distance_m / 1000);
  resp->set_max_speed_kmh(info->stats.max_speed_mps * 3.6);
  resp->set_mean_speed_kmh(info->stats.mean_speed_mps * 3.6);
  resp->set_content_hash(info->content_hash);
  return grpc::Status::OK;
}

grpc::Status SizingServiceImpl::GetServerInfo(grpc::ServerContext*, const hevsize::v1::GetServerInfoRequest*,
                                              hevsize::v1::ServerInfo* resp) {
  *resp = info_;
  return grpc::Status::OK;
}

hevsize::v1::ServerInfo BaseServerInfo(const engine::ModelParameters& params, const std::string& fingerprint) {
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
  info.set_protobuf_version(google::protobuf::internal::VersionString(GOOGLE_PROTOBUF_VERSION));
  info.set_max_cycles_per_request(api::kMaxCyclesPerRequest);
  info.set_max_designs_per_lookup(kMaxDesignsPerLookup);
  info.set_max_page_size(kMaxPageSize);
  info.set_max_cycle_csv_bytes(kMaxCycleCsvBytes);
  return info;
}

}  // namespace hevsize::server
