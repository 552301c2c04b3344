// Copyright 2026 The hevsize Authors.
#include "server/evaluation/evaluator_service.h"

#include <chrono>
#include <deque>
#include <exception>
#include <thread>
#include <utility>
#include <vector>

#include "api/convert.h"
#include "api/display.h"
#include "engine/common/cancellation.h"
#include "engine/common/log.h"
#include "server/evaluation/fingerprint.h"
#include "server/common/memory.h"
#include "server/common/mutex.h"
#include "server/common/sha256.h"

namespace hevsize::server {
namespace {

constexpr log::Logger kLog("evaluator");

grpc::Status Refuse(ServerMetrics* metrics, const char* reason, grpc::StatusCode code, const std::string& message) {
  if (metrics != nullptr) metrics->RecordEvaluatorRefusal(reason);
  return grpc::Status(code, message);
}

}  // namespace

std::string EvaluatorFingerprint(const api::EvaluationInputs& in, const std::string& salt) {
  if (salt.empty()) return ModelFingerprint(in.params, in.cycles, in.dp);
  return Sha256Hex(ModelFingerprintText(in.params, in.cycles, in.dp) + "test-salt=" + salt + "\n");
}

StatusOr<AdmittedBatch> AdmitEvaluateBatch(const hevsize::v1::EvaluateBatchRequest& request,
                                           const RequestLimits& limits, const std::string& salt) {
  AdmittedBatch b;
  HEVSIZE_ASSIGN_OR_RETURN(b.inputs, api::EvaluationModelFromProto(request.model()));
  for (int i = 0; i < request.designs_size(); ++i) {
    HEVSIZE_ASSIGN_OR_RETURN(engine::DesignVariables d,
                             api::DesignFromProto(request.designs(i), "designs[" + std::to_string(i) + "]"));
    b.designs.push_back(d);
  }
  // The coordinator's admission, on the same decoded context (dp.threads as
  // the evaluator runs it: one per design).
  EvaluationContext context{b.inputs.params, b.inputs.cycles, b.inputs.dp, ""};
  context.dp.threads = 1;
  HEVSIZE_RETURN_IF_ERROR(AdmitEvaluation(context, limits));
  b.fingerprint = EvaluatorFingerprint(b.inputs, salt);
  b.inputs.dp.threads = 1;
  if (b.fingerprint != request.model().fingerprint()) {
    return Status(StatusCode::kFailedPrecondition,
                  "model.fingerprint '" + api::DisplayString(request.model().fingerprint(), 64) +
                      "' differs from this evaluator's for the same model, DP options and cycles: it runs another "
                      "model version (compare GetServerInfo.model_fingerprint of both builds)");
  }
  return b;
}

EvaluatorServiceImpl::EvaluatorServiceImpl(EvaluatorOptions options, ServerMetrics* metrics)
    : options_(std::move(options)), metrics_(metrics) {
  for (int i = 0; i < std::max(1, options_.slots); ++i) workers_.emplace_back([this] { WorkerLoop(); });
}

EvaluatorServiceImpl::~EvaluatorServiceImpl() {
  {
    MutexLock lock(&mu_);
    stopping_ = true;
  }
  cv_.SignalAll();
  for (std::thread& t : workers_) t.join();
}

void EvaluatorServiceImpl::Submit(std::function<void()> task) {
  {
    MutexLock lock(&mu_);
    queue_.push_back(std::move(task));
  }
  cv_.Signal();
}

void EvaluatorServiceImpl::WorkerLoop() {
  while (true) {
    std::function<void()> task;
    {
      MutexLock lock(&mu_);
      while (!stopping_ && queue_.empty()) cv_.Wait(&mu_);
      if (queue_.empty()) return;  // stopping and drained
      task = std::move(queue_.front());
      queue_.pop_front();
    }
    task();
  }
}

grpc::Status EvaluatorServiceImpl::EvaluateBatch(grpc::ServerContext* context,
                                                 const hevsize::v1::EvaluateBatchRequest* request,
                                                 grpc::ServerWriter<hevsize::v1::EvaluateBatchResult>* writer) {
  const int n = request->designs_size();
  if (n == 0) return Refuse(metrics_, "invalid", grpc::StatusCode::INVALID_ARGUMENT, "designs: at least one design is needed");
  // Reserve n slots or refuse at once.
  std::int64_t used = in_flight_.load();
  do {
    if (used + n > options_.slots) {
      return Refuse(metrics_, "busy", grpc::StatusCode::RESOURCE_EXHAUSTED,
                    "busy: " + std::to_string(used) + " of " + std::to_string(options_.slots) +
                        " slots in use, the batch needs " + std::to_string(n) + "; retry (another replica)");
    }
  } while (!in_flight_.compare_exchange_weak(used, used + n));
  struct Release {
    std::atomic<std::int64_t>* in_flight;
    int n;
    // The last batch: give its DP tables' freed pages back (server/common/memory.h).
    ~Release() {
      if (in_flight->fetch_sub(n) == n) ReleaseFreedMemory("last evaluation batch done");
    }
  } release{&in_flight_, n};

  StatusOr<AdmittedBatch> admitted = AdmitEvaluateBatch(*request, options_.limits, options_.fingerprint_salt);
  if (!admitted.ok()) {
    const Status& st = admitted.status();
    const char* reason = st.code() == StatusCode::kFailedPrecondition  ? "fingerprint"
                         : st.code() == StatusCode::kResourceExhausted ? "limit"
                                                                       : "invalid";
    if (st.code() == StatusCode::kFailedPrecondition) {
      kLog.Warning("refused a request of another model fingerprint",
                   {{"peer", context->peer()}, {"request", api::DisplayString(request->model().fingerprint(), 64)}});
    }
    return Refuse(metrics_, reason, static_cast<grpc::StatusCode>(static_cast<int>(st.code())), st.message());
  }
  const std::string own = admitted->fingerprint;
  std::vector<engine::DesignVariables> designs = std::move(admitted->designs);
  api::EvaluationInputs* inputs = &admitted->inputs;

  // The designs go to the workers (at most `slots` run at once: the slots
  // were reserved above); results are queued and written from this thread.
  // The state is shared with the tasks, which may outlive a cancelled call's
  // wait only until they are done (this handler waits for all of them).
  struct Shared {
    Mutex mu;
    CondVar cv;
    std::deque<hevsize::v1::EvaluateBatchResult> ready ABSL_GUARDED_BY(mu);
    int finished ABSL_GUARDED_BY(mu) = 0;
    CancellationToken cancel;
  };
  auto shared = std::make_shared<Shared>();
  CancellationToken& cancel = shared->cancel;
  auto in = std::make_shared<const api::EvaluationInputs>(std::move(*inputs));
  for (int i = 0; i < n; ++i) {
    Submit([this, shared, in, design = designs[i], i, own] {
      engine::DpOutcome o;
      try {
        o = engine::EvaluateDesignDp(in->params, in->cycles, in->dp, design, &shared->cancel);
      } catch (const std::exception& e) {
        kLog.Error("an evaluation threw", {{"exception", e.what()}});
        o.status = engine::DpOutcome::Status::kFailed;
        o.message = "internal error while evaluating (the evaluator logged it)";
      }
      hevsize::v1::EvaluateBatchResult r;
      r.set_index(i);
      *r.mutable_outcome() = api::DpOutcomeToProto(o);
      r.set_fingerprint(own);
      r.set_evaluator(options_.name);
      if (!shared->cancel.cancelled()) {
        ++served_;
        if (metrics_ != nullptr) metrics_->RecordServed(o.status, o.compute_s);
      }
      MutexLock lock(&shared->mu);
      shared->ready.push_back(std::move(r));
      ++shared->finished;
      shared->cv.Signal();
    });
  }
  int written = 0;
  bool write_failed = false;
  while (written < n) {
    std::deque<hevsize::v1::EvaluateBatchResult> batch;
    {
      MutexLock lock(&shared->mu);
      while (shared->ready.empty()) {
        if (shared->cv.WaitWithTimeout(&shared->mu, std::chrono::milliseconds(50)) && context->IsCancelled()) {
          cancel.Cancel();
        }
      }
      batch.swap(shared->ready);
    }
    for (hevsize::v1::EvaluateBatchResult& r : batch) {
      ++written;
      if (write_failed || cancel.cancelled()) continue;
      if (!writer->Write(r)) {
        write_failed = true;
        cancel.Cancel();  // the coordinator is gone: stop the rest
      }
    }
  }
  // Every task has pushed its result (written == n): none touches `shared`
  // or the slots any more but through its own reference.
  if (context->IsCancelled() || cancel.cancelled()) {
    return grpc::Status(grpc::StatusCode::CANCELLED, "the call was cancelled");
  }
  return grpc::Status::OK;
}

}  // namespace hevsize::server
