// Copyright 2026 The hevsize Authors.
#include "server/evaluation/remote_evaluator.h"

#include <chrono>
#include <algorithm>
#include <cmath>
#include <thread>

#include "api/convert.h"
#include "api/evaluator_convert.h"
#include "engine/common/log.h"

namespace hevsize::server {
namespace {

constexpr log::Logger kLog("remote");
constexpr char kCancelled[] = "cancelled: the request's deadline passed or its client cancelled";

engine::DpOutcome CancelledOutcome() {
  engine::DpOutcome o;
  o.status = engine::DpOutcome::Status::kFailed;
  o.message = kCancelled;
  return o;
}

}  // namespace

Status ValidateRemoteEvaluatorOptions(const RemoteEvaluatorOptions& o) {
  if (o.target.empty()) return InvalidArgumentError("--evaluators: the target is empty");
  if (o.concurrency < 1 || o.concurrency > 1024) {
    return InvalidArgumentError("--evaluator-concurrency = " + std::to_string(o.concurrency) +
                                " must be in [1, 1024]");
  }
  if (!std::isfinite(o.deadline_s) || o.deadline_s < 1 || o.deadline_s > 86400) {
    return InvalidArgumentError("--evaluator-deadline-s must be in [1, 86400]");
  }
  return OkStatus();
}

std::string EvaluatorServiceConfigJson() {
  return std::string(R"({"loadBalancingConfig":[{"round_robin":{}}],)") +
         R"("healthCheckConfig":{"serviceName":")" + kEvaluatorHealthService + R"("},)" +
         R"("methodConfig":[{"name":[{"service":"hevsize.v1.EvaluatorService"}],)" +
         R"("retryPolicy":{"maxAttempts":5,"initialBackoff":"0.05s","maxBackoff":"1s",)" +
         R"("backoffMultiplier":2,"retryableStatusCodes":["UNAVAILABLE","RESOURCE_EXHAUSTED"]}}]})";
}

StatusOr<std::unique_ptr<RemoteEvaluator>> RemoteEvaluator::Create(const RemoteEvaluatorOptions& options,
                                                                   ServerMetrics* metrics) {
  HEVSIZE_RETURN_IF_ERROR(ValidateRemoteEvaluatorOptions(options));
  grpc::ChannelArguments args;
  args.SetServiceConfigJSON(EvaluatorServiceConfigJson());
  args.SetInt(GRPC_ARG_ENABLE_RETRIES, 1);
  // A request carries the cycles' samples (24 bytes a second of cycle):
  // keep it retryable up to 16 MiB.
  args.SetInt(GRPC_ARG_PER_RPC_RETRY_BUFFER_SIZE, 16 << 20);
  args.SetMaxSendMessageSize(64 << 20);
  args.SetMaxReceiveMessageSize(64 << 20);
  // A replica that comes back (or a new one) is connected within ~2 s.
  args.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS, 200);
  args.SetInt(GRPC_ARG_MIN_RECONNECT_BACKOFF_MS, 200);
  args.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, 2000);
  args.SetInt(GRPC_ARG_DNS_MIN_TIME_BETWEEN_RESOLUTIONS_MS, 5000);
  auto channel = client::MakeSecureChannel(options.target, options.security, args);
  if (!channel.ok()) return InvalidArgumentError("evaluator channel: " + channel.status().message());
  // Connect now, so that the first study finds the replicas ready.
  (*channel)->GetState(/*try_to_connect=*/true);
  return std::unique_ptr<RemoteEvaluator>(new RemoteEvaluator(options, std::move(*channel), metrics));
}

RemoteEvaluator::RemoteEvaluator(RemoteEvaluatorOptions options, std::shared_ptr<grpc::Channel> channel,
                                 ServerMetrics* metrics)
    : options_(std::move(options)),
      channel_(std::move(channel)),
      stub_(hevsize::v1::EvaluatorService::NewStub(channel_)),
      metrics_(metrics) {
  cancel_watch_ = std::thread([this] { CancelWatchLoop(); });
  kLog.Info("evaluators", {{"target", options_.target},
                           {"concurrency", options_.concurrency},
                           {"deadline_s", options_.deadline_s},
                           {"tls", options_.security.tls_ca.empty() ? "off" : "on"},
                           {"token", !options_.security.token.empty()}});
}

RemoteEvaluator::~RemoteEvaluator() {
  {
    MutexLock lock(&mu_);
    stopping_ = true;
  }
  stop_cv_.SignalAll();
  cancel_watch_.join();
}

void RemoteEvaluator::CancelWatchLoop() {
  MutexLock lock(&mu_);
  while (!stopping_) {
    stop_cv_.WaitWithTimeout(&mu_, std::chrono::milliseconds(50));
    for (const auto& [call, token] : calls_) {
      if (token->cancelled()) call->TryCancel();
    }
  }
}

std::shared_ptr<const hevsize::v1::EvaluationModel> RemoteEvaluator::ModelFor(const EvaluationContext& context) {
  MutexLock lock(&mu_);
  auto& slot = models_[context.fingerprint];
  if (!slot) {
    if (models_.size() > 16) {  // a handful of models at once; forget the rest
      models_.clear();
      auto& fresh = models_[context.fingerprint];
      fresh = std::make_shared<const hevsize::v1::EvaluationModel>(
          api::EvaluationModelToProto(context.params, context.cycles, context.dp, context.fingerprint));
      return fresh;
    }
    slot = std::make_shared<const hevsize::v1::EvaluationModel>(
        api::EvaluationModelToProto(context.params, context.cycles, context.dp, context.fingerprint));
  }
  return slot;
}

void RemoteEvaluator::Fallback(const std::string& why, const std::string& peer) {
  ++fallbacks_;
  if (metrics_ != nullptr) metrics_->RecordRemote("fallback");
  if (!falling_back_.exchange(true)) {
    kLog.Warning("no evaluator answers; evaluating locally until one does",
                 {{"target", options_.target}, {"reason", why}, {"peer", peer}});
  }
}

std::optional<engine::DpOutcome> RemoteEvaluator::Evaluate(const EvaluationContext& context,
                                                           const engine::DesignVariables& design,
                                                           const CancellationToken& cancel) {
  hevsize::v1::EvaluateBatchRequest request;
  *request.mutable_model() = *ModelFor(context);
  *request.add_designs() = api::DesignToProto(design);
  // One deadline over every attempt; busy answers are retried until then.
  const auto deadline =
      std::chrono::system_clock::now() + std::chrono::milliseconds(static_cast<std::int64_t>(options_.deadline_s * 1000));
  auto busy_backoff = std::chrono::milliseconds(50);
  for (int attempt = 1; attempt <= kRefusalAttempts;) {
    if (cancel.cancelled()) return CancelledOutcome();
    grpc::ClientContext call;
    call.set_deadline(deadline);
    {
      MutexLock lock(&mu_);
      calls_.insert({&call, &cancel});
    }
    std::unique_ptr<grpc::ClientReader<hevsize::v1::EvaluateBatchResult>> reader = stub_->EvaluateBatch(&call, request);
    hevsize::v1::EvaluateBatchResult result;
    const bool got = reader->Read(&result);
    for (hevsize::v1::EvaluateBatchResult extra; reader->Read(&extra);) {
    }
    const grpc::Status status = reader->Finish();
    {
      MutexLock lock(&mu_);
      calls_.erase({&call, &cancel});
    }
    const std::string peer = call.peer();
    if (cancel.cancelled()) return CancelledOutcome();
    const bool refused = status.error_code() == grpc::StatusCode::FAILED_PRECONDITION ||
                         (status.ok() && got && result.fingerprint() != context.fingerprint);
    if (refused) {
      ++refusals_;
      if (metrics_ != nullptr) metrics_->RecordRemote("refused");
      bool first = false;
      {
        MutexLock lock(&mu_);
        first = refused_peers_.insert(peer).second;
      }
      // Once per evaluator address at warning level, then at debug.
      kLog.Log(first ? log::Level::kWarning : log::Level::kDebug,
               "an evaluator of another model version was refused; trying another",
               {{"peer", peer},
                {"evaluator", result.evaluator()},
                {"fingerprint", context.fingerprint},
                {"answer", status.ok() ? "fingerprint " + result.fingerprint() : status.error_message()},
                {"attempt", attempt}});
      ++attempt;
      continue;
    }
    if (status.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED && std::chrono::system_clock::now() < deadline) {
      // Every replica tried was busy (the channel's retry policy tried up to
      // 5): they answer, so wait and ask again rather than compute here.
      std::this_thread::sleep_for(busy_backoff);
      busy_backoff = std::min(busy_backoff * 2, std::chrono::milliseconds(1000));
      continue;
    }
    if (!status.ok() || !got) {
      Fallback(status.ok() ? "the evaluator sent no result"
                           : std::string(StatusCodeName(static_cast<StatusCode>(status.error_code()))) + ": " +
                                 status.error_message(),
               peer);
      return std::nullopt;
    }
    StatusOr<engine::DpOutcome> outcome = api::DpOutcomeFromProto(result.outcome());
    if (!outcome.ok() || result.index() != 0) {
      Fallback("the evaluator sent a malformed result", peer);
      return std::nullopt;
    }
    ++remote_;
    if (metrics_ != nullptr) metrics_->RecordRemote("remote");
    if (falling_back_.exchange(false)) {
      kLog.Info("an evaluator answers again; evaluating remotely", {{"peer", peer}});
    }
    return std::move(*outcome);
  }
  Fallback("every evaluator that answered runs another model version (FAILED_PRECONDITION)", "");
  return std::nullopt;
}

}  // namespace hevsize::server
