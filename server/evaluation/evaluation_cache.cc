// Copyright 2026 The hevsize Authors.
#include "server/evaluation/evaluation_cache.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "api/convert.h"
#include "engine/powertrain/achievable_trace.h"
#include "engine/powertrain/powertrain.h"
#include "engine/common/json.h"
#include "engine/common/log.h"
#include "hevsize/v1/sizing_service.pb.h"
#include "server/common/clock.h"
#include "server/common/memory.h"
#include "server/evaluation/fingerprint.h"

namespace hevsize::server {

EvaluationContext MakeEvaluationContext(const engine::ModelParameters& params,
                                        std::vector<engine::WeightedCycle> cycles, const engine::DpOptions& dp) {
  EvaluationContext c{params, std::move(cycles), dp, ""};
  c.dp.threads = 1;
  c.fingerprint = ModelFingerprint(c.params, c.cycles, c.dp);
  return c;
}

// StoredEvaluationStatus is hevsize.v1.EvaluationStatus, enumerator by
// enumerator.
static_assert(static_cast<int>(StoredEvaluationStatus::kUnspecified) == hevsize::v1::EVALUATION_STATUS_UNSPECIFIED);
static_assert(static_cast<int>(StoredEvaluationStatus::kOptimal) == hevsize::v1::EVALUATION_STATUS_OPTIMAL);
static_assert(static_cast<int>(StoredEvaluationStatus::kPerformanceInfeasible) ==
              hevsize::v1::EVALUATION_STATUS_PERFORMANCE_INFEASIBLE);
static_assert(static_cast<int>(StoredEvaluationStatus::kDpInfeasible) == hevsize::v1::EVALUATION_STATUS_DP_INFEASIBLE);
static_assert(static_cast<int>(StoredEvaluationStatus::kFailed) == hevsize::v1::EVALUATION_STATUS_FAILED);
static_assert(hevsize::v1::EvaluationStatus_MAX == hevsize::v1::EVALUATION_STATUS_FAILED,
              "a new hevsize.v1.EvaluationStatus needs its StoredEvaluationStatus (server/store/store.h)");

hevsize::v1::EvaluationStatus ToProto(StoredEvaluationStatus status) {
  return static_cast<hevsize::v1::EvaluationStatus>(status);
}

StoredEvaluationStatus FromProto(hevsize::v1::EvaluationStatus status) {
  return static_cast<StoredEvaluationStatus>(status);
}

StoredEvaluation OutcomeToStored(const std::string& key, const std::string& fingerprint,
                                 const engine::DesignVariables& design, const engine::DpOutcome& o) {
  StoredEvaluation s;
  s.key = key;
  s.fingerprint = fingerprint;
  s.design = design;
  s.status = FromProto(api::EvaluationStatusToProto(/*performance_ok=*/true, o));
  s.message = o.message;
  s.objective = o.objective;
  s.fuel_g = o.fuel_g;
  hevsize::v1::EvaluationDetail detail;
  for (const engine::CycleFuel& c : o.cycles) *detail.add_cycles() = api::CycleFuelToProto(c);
  detail.set_grid_error_estimate_g(o.grid_error_estimate_g);
  detail.set_objective_error_estimate(o.objective_error_estimate);
  if (o.has_wear) api::OutcomeWearToProto(o, detail.mutable_wear());
  s.detail = detail.SerializeAsString();
  s.compute_s = o.compute_s;
  s.created_ms = NowUnixMs();
  return s;
}

namespace {

// The per-cycle figures of a schema-1 detail ({"cycles": [{"cycle", "fuel_g",
// ...}]}); INVALID_ARGUMENT when it is not that JSON.
StatusOr<std::vector<engine::CycleFuel>> LegacyDetailCycles(const std::string& json) {
  HEVSIZE_ASSIGN_OR_RETURN(const Json detail, ParseJson(json, "detail"));
  std::vector<engine::CycleFuel> out;
  const Json* cycles = detail.is_object() ? detail.Find("cycles") : nullptr;
  if (cycles == nullptr || !cycles->is_array()) return out;  // "{}": a performance record
  for (const Json& c : cycles->array()) {
    engine::CycleFuel f;
    if (const Json* v = c.Find("cycle")) f.cycle = v->is_string() ? v->string() : "";
    if (const Json* v = c.Find("fuel_g")) f.fuel_g = v->is_number() ? v->number() : 0;
    if (const Json* v = c.Find("l_per_100km")) f.l_per_100km = v->is_number() ? v->number() : 0;
    if (const Json* v = c.Find("distance_km")) f.distance_km = v->is_number() ? v->number() : 0;
    if (const Json* v = c.Find("shifts")) f.shifts = v->is_number() ? static_cast<int>(v->number()) : 0;
    if (const Json* v = c.Find("final_soc")) f.final_soc = v->is_number() ? v->number() : 0;
    out.push_back(f);
  }
  return out;
}

}  // namespace

StatusOr<std::string> UpgradeLegacyDetailJson(const std::string& json) {
  HEVSIZE_ASSIGN_OR_RETURN(const std::vector<engine::CycleFuel> cycles, LegacyDetailCycles(json));
  hevsize::v1::EvaluationDetail detail;
  for (const engine::CycleFuel& c : cycles) *detail.add_cycles() = api::CycleFuelToProto(c);
  return detail.SerializeAsString();
}

engine::DpOutcome StoredToOutcome(const StoredEvaluation& s) {
  engine::DpOutcome o;
  o.status = s.status == StoredEvaluationStatus::kOptimal        ? engine::DpOutcome::Status::kOptimal
             : s.status == StoredEvaluationStatus::kDpInfeasible ? engine::DpOutcome::Status::kInfeasible
                                                                  : engine::DpOutcome::Status::kFailed;
  o.message = s.message;
  o.objective = s.objective;
  o.fuel_g = s.fuel_g;
  o.compute_s = s.compute_s;
  if (!s.detail.empty()) {
    hevsize::v1::EvaluationDetail detail;
    if (detail.ParseFromString(s.detail)) {
      for (const hevsize::v1::CycleResult& c : detail.cycles()) o.cycles.push_back(api::CycleFuelFromProto(c));
    }
    // The outcome's estimates, so that a cache hit returns them too.
    o.grid_error_estimate_g = detail.grid_error_estimate_g();
    o.objective_error_estimate = detail.objective_error_estimate();
    // The battery wear (hevsize-2027); a row stored before it has none.
    if (detail.has_wear()) api::OutcomeWearFromProto(detail.wear(), &o);
    return o;
  }
  // A schema-1 row the migration could not convert holds its detail as JSON.
  if (auto cycles = LegacyDetailCycles(s.legacy_detail_json); cycles.ok()) o.cycles = std::move(*cycles);
  return o;
}

void EvaluationCache::LogComputation(const std::string& key) {
  if (compute_log_ == nullptr) return;
  MutexLock lock(&log_mu_);
  std::fprintf(compute_log_, "%s\n", key.c_str());
  std::fflush(compute_log_);
  ::fsync(fileno(compute_log_));
}

EvaluationCache::EvaluationCache(Store* store, int worker_threads, ServerMetrics* metrics, RemoteExecutor* remote)
    : store_(store), metrics_(metrics), remote_(remote) {
  if (const char* path = std::getenv("HEVSIZE_COMPUTE_LOG"); path != nullptr && *path) {
    compute_log_ = std::fopen(path, "a");
  }
  for (int i = 0; i < std::max(1, worker_threads); ++i) local_.threads.emplace_back([this] { WorkerLoop(&local_); });
  if (remote_ != nullptr) {
    for (int i = 0; i < std::max(1, remote_->concurrency()); ++i) {
      remote_pool_.threads.emplace_back([this] { WorkerLoop(&remote_pool_); });
    }
  }
}

EvaluationCache::~EvaluationCache() {
  // Remote callers first: a declined miss is queued on the local workers.
  StopPool(&remote_pool_);
  StopPool(&local_);
  if (compute_log_ != nullptr) std::fclose(compute_log_);
}

void EvaluationCache::StopPool(Pool* pool) {
  {
    MutexLock lock(&pool->mu);
    pool->stopping = true;
  }
  pool->cv.SignalAll();
  for (std::thread& t : pool->threads) t.join();
}

void EvaluationCache::Submit(Pool* pool, std::function<void()> task) {
  {
    MutexLock lock(&pool->mu);
    pool->queue.push_back(std::move(task));
  }
  pool->cv.Signal();
}

void EvaluationCache::WorkerLoop(Pool* pool) {
  while (true) {
    std::function<void()> task;
    {
      MutexLock lock(&pool->mu);
      while (!pool->stopping && pool->queue.empty()) pool->cv.Wait(&pool->mu);
      if (pool->queue.empty()) return;  // stopping and drained
      task = std::move(pool->queue.front());
      pool->queue.pop_front();
    }
    task();
  }
}

Status EvaluationCache::EnsureModel(const EvaluationContext& context) {
  MutexLock lock(&models_mu_);
  if (models_.count(context.fingerprint)) return OkStatus();
  HEVSIZE_RETURN_IF_ERROR(
      store_->PutModel(context.fingerprint, ModelFingerprintText(context.params, context.cycles, context.dp)));
  models_.insert(context.fingerprint);
  return OkStatus();
}

template <class T>
bool EvaluationCache::Await(std::map<std::string, std::shared_ptr<Flight<T>>>* map, const std::string& key,
                            const std::shared_ptr<Flight<T>>& flight, const CancelledFn& cancelled) {
  if (!cancelled) {
    flight->result.wait();
    return true;
  }
  while (flight->result.wait_for(std::chrono::milliseconds(20)) != std::future_status::ready) {
    if (!cancelled()) continue;
    MutexLock lock(&flight_mu_);
    if (--flight->waiters == 0) {
      // No one waits any more: stop the DP and forget the flight, so that a
      // later caller starts afresh instead of joining a cancelled solve.
      flight->token->Cancel();
      if (auto it = map->find(key); it != map->end() && it->second == flight) map->erase(it);
    }
    return false;
  }
  return true;
}

namespace {

constexpr char kCancelledMessage[] = "cancelled: the request's deadline passed or its client cancelled";

engine::DpOutcome FailedOutcome(std::string message) {
  engine::DpOutcome o;
  o.status = engine::DpOutcome::Status::kFailed;
  o.message = std::move(message);
  return o;
}

}  // namespace

struct EvaluationCache::Miss {
  std::shared_ptr<const EvaluationContext> ctx;
  std::shared_ptr<std::promise<engine::DpOutcome>> promise;
  std::shared_ptr<Flight<engine::DpOutcome>> flight;
  std::string key;
  engine::DesignVariables design;
  bool remote = false;  // try the RemoteExecutor first
};

void EvaluationCache::ComputeMiss(std::shared_ptr<Miss> miss) {
  const std::shared_ptr<Flight<engine::DpOutcome>>& flight = miss->flight;
  engine::DpOutcome o;
  bool computed = false;
  bool remotely = false;
  if (flight->token->cancelled()) {
    o = FailedOutcome(kCancelledMessage);
  } else if (miss->remote) {
    std::optional<engine::DpOutcome> r;
    try {
      r = remote_->Evaluate(*miss->ctx, miss->design, *flight->token);
    } catch (const std::exception& e) {  // never terminate a remote caller
      log::Logger("cache").Error("a remote evaluation threw; computing locally",
                                 {{"key", miss->key}, {"exception", e.what()}});
    }
    if (!r.has_value()) {
      // Declined (logged and counted by the executor): the local workers
      // compute it, under the same flight.
      ++remote_fallbacks_;
      miss->remote = false;
      Submit(&local_, [this, miss] { ComputeMiss(miss); });
      return;
    }
    o = std::move(*r);
    computed = !(flight->token->cancelled() && o.status == engine::DpOutcome::Status::kFailed);
    if (!computed) o.message = kCancelledMessage;
    remotely = computed;
  } else {
    try {
      o = engine::EvaluateDesignDp(miss->ctx->params, miss->ctx->cycles, miss->ctx->dp, miss->design,
                                   flight->token.get());
      computed = !(flight->token->cancelled() && o.status == engine::DpOutcome::Status::kFailed);
      if (!computed) o.message = kCancelledMessage;
    } catch (const std::exception& e) {  // never terminate a worker
      log::Logger("cache").Error("an evaluation threw; not stored", {{"key", miss->key}, {"exception", e.what()}});
      o = FailedOutcome("internal error while evaluating (the server logged it)");
    }
  }
  if (computed) {
    ++computed_;
    if (remotely) ++computed_remotely_;
    if (metrics_ != nullptr) metrics_->RecordEvaluation(true, o.status, o.compute_s);
    // The row references its model: a model that could not be stored (a
    // full disk, say) is the error to report, not the foreign key failure
    // (NOT_FOUND) that the row's insert would then give.
    Status s = EnsureModel(*miss->ctx);
    if (s.ok()) s = store_->PutEvaluation(OutcomeToStored(miss->key, miss->ctx->fingerprint, miss->design, o));
    if (s.ok()) {
      LogComputation(miss->key);  // only finished, stored evaluations
    } else {
      log::Logger("cache").Error("storing an evaluation failed", {{"key", miss->key}, {"error", s.ToString()}});
      flight->store_status = s;
    }
  } else if (flight->token->cancelled()) {
    log::Logger("cache").Info("evaluation cancelled: no caller waits for it (not stored)", {{"key", miss->key}});
  }
  bool idle = false;
  {
    MutexLock lock(&flight_mu_);
    if (auto it = in_flight_.find(miss->key); it != in_flight_.end() && it->second == flight) in_flight_.erase(it);
    idle = in_flight_.empty();
  }
  // The last computation in flight: give the DP tables' freed pages back
  // (server/common/memory.h).
  if (idle) ReleaseFreedMemory("last computation in flight done");
  miss->promise->set_value(std::move(o));
}

std::vector<engine::DpOutcome> EvaluationCache::Evaluate(const EvaluationContext& context,
                                                         const std::vector<engine::DesignVariables>& designs,
                                                         std::vector<std::string>* keys_out,
                                                         const CancelledFn& cancelled,
                                                         std::vector<Status>* store_errors) {
  if (const Status s = EnsureModel(context); !s.ok()) {
    log::Logger("cache").Error("storing the model fingerprint failed", {{"error", s.ToString()}});
  }
  const size_t n = designs.size();
  std::vector<std::string> keys(n);
  for (size_t i = 0; i < n; ++i) keys[i] = EvaluationKey(context.fingerprint, designs[i]);
  std::vector<engine::DpOutcome> out(n);
  std::vector<bool> done(n, false);
  auto stored = store_->GetEvaluations(keys);
  if (stored.ok()) {
    for (size_t i = 0; i < n; ++i) {
      if ((*stored)[i].has_value()) {
        out[i] = StoredToOutcome(*(*stored)[i]);
        out[i].cache_hit = true;
        done[i] = true;
        ++hits_;
        if (metrics_ != nullptr) metrics_->RecordEvaluation(false, out[i].status, 0);
      }
    }
  } else {
    log::Logger("cache").Warning("cache read failed (computing instead)", {{"error", stored.status().ToString()}});
  }
  // The tasks own a copy of the context: a caller that gives up returns
  // while its computation may still be running.
  std::shared_ptr<const EvaluationContext> shared_context;
  // Single flight: join a computation in progress, or start one.
  std::vector<std::shared_ptr<Flight<engine::DpOutcome>>> flights(n);
  std::vector<bool> joined(n, false);
  for (size_t i = 0; i < n; ++i) {
    if (done[i]) continue;
    MutexLock lock(&flight_mu_);
    if (auto it = in_flight_.find(keys[i]); it != in_flight_.end()) {
      flights[i] = it->second;
      ++flights[i]->waiters;
      joined[i] = true;
      ++joined_;
      continue;
    }
    // A computation stores its row before it leaves in_flight_, so under
    // this lock a second look at the store is definitive: a key that
    // finished between the batch read above and here is a hit, not a
    // second computation.
    if (auto again = store_->GetEvaluation(keys[i]); again.ok() && again->has_value()) {
      out[i] = StoredToOutcome(**again);
      out[i].cache_hit = true;
      done[i] = true;
      ++hits_;
      if (metrics_ != nullptr) metrics_->RecordEvaluation(false, out[i].status, 0);
      continue;
    }
    if (!shared_context) shared_context = std::make_shared<const EvaluationContext>(context);
    auto flight = std::make_shared<Flight<engine::DpOutcome>>();
    auto promise = std::make_shared<std::promise<engine::DpOutcome>>();
    flight->result = promise->get_future().share();
    flights[i] = flight;
    in_flight_[keys[i]] = flight;
    auto miss = std::make_shared<Miss>(Miss{shared_context, promise, flight, keys[i], designs[i], remote_ != nullptr});
    Submit(remote_ != nullptr ? &remote_pool_ : &local_, [this, miss] { ComputeMiss(miss); });
  }
  for (size_t i = 0; i < n; ++i) {
    if (done[i]) continue;
    if (!Await(&in_flight_, keys[i], flights[i], cancelled)) {
      out[i] = FailedOutcome(kCancelledMessage);
      // Give up on the rest too (each Await returns at once now).
      continue;
    }
    out[i] = flights[i]->result.get();
    // A joined computation was paid for by someone else: a cache hit here.
    out[i].cache_hit = joined[i];
    if (metrics_ != nullptr && joined[i]) metrics_->RecordEvaluation(false, out[i].status, 0);
    if (store_errors != nullptr && !flights[i]->store_status.ok()) {
      store_errors->resize(n);
      (*store_errors)[i] = flights[i]->store_status;
    }
  }
  if (store_errors != nullptr) store_errors->resize(n);
  if (keys_out != nullptr) *keys_out = std::move(keys);
  return out;
}

std::int64_t EvaluationCache::InFlight() {
  MutexLock lock(&flight_mu_);
  return static_cast<std::int64_t>(in_flight_.size());
}

StatusOr<std::shared_ptr<const engine::DpResult>> EvaluationCache::SolveTrajectory(
    const EvaluationContext& context, const engine::DesignVariables& design, const CancelledFn& cancelled) {
  using Result = std::shared_ptr<const engine::DpResult>;
  const std::string key = EvaluationKey(context.fingerprint, design);
  std::shared_ptr<Flight<Result>> flight;
  {
    MutexLock lock(&flight_mu_);
    if (auto it = trajectories_in_flight_.find(key); it != trajectories_in_flight_.end()) {
      flight = it->second;
      ++flight->waiters;
      ++joined_;
    } else {
      flight = std::make_shared<Flight<Result>>();
      auto promise = std::make_shared<std::promise<Result>>();
      flight->result = promise->get_future().share();
      trajectories_in_flight_[key] = flight;
      Submit(&local_, [this, ctx = std::make_shared<const EvaluationContext>(context), design, key, flight, promise] {
        Result r;
        if (!flight->token->cancelled()) {
          try {
            auto pt = engine::Powertrain::Create(ctx->params, design);
            if (pt.ok()) {
              engine::DpSolver solver(ctx->dp);
              // The DP's own cycle: the achieved trace under profiles with one.
              r = std::make_shared<const engine::DpResult>(
                  solver.Solve(*pt, engine::DpCycle(*pt, ctx->cycles[0].cycle), flight->token.get()));
            }
          } catch (const std::exception& e) {
            log::Logger("cache").Error("a trajectory solve threw", {{"key", key}, {"exception", e.what()}});
          }
        }
        {
          MutexLock lock(&flight_mu_);
          if (auto it = trajectories_in_flight_.find(key); it != trajectories_in_flight_.end() && it->second == flight) {
            trajectories_in_flight_.erase(it);
          }
        }
        promise->set_value(std::move(r));
      });
    }
  }
  if (!Await(&trajectories_in_flight_, key, flight, cancelled)) return CancelledError(kCancelledMessage);
  Result r = flight->result.get();
  if (r == nullptr) {
    if (flight->token->cancelled()) return CancelledError(kCancelledMessage);
    return InternalError("the trajectory solve failed (the server logged it)");
  }
  if (r->termination == engine::DpTermination::kCancelled) return CancelledError(kCancelledMessage);
  return r;
}

void EvaluationCache::CountHit(const engine::DpOutcome& o) {
  ++hits_;
  if (metrics_ != nullptr) metrics_->RecordEvaluation(false, o.status, 0);
}

StatusOr<std::vector<std::optional<StoredEvaluation>>> EvaluationCache::Lookup(
    const EvaluationContext& context, const std::vector<engine::DesignVariables>& designs) {
  std::vector<std::string> keys;
  keys.reserve(designs.size());
  for (const engine::DesignVariables& d : designs) keys.push_back(EvaluationKey(context.fingerprint, d));
  return store_->GetEvaluations(keys);
}

}  // namespace hevsize::server
