// Copyright 2026 The hevsize Authors.
//
// The gRPC service hevsize.v1.SizingService. The unary methods use the
// synchronous API (each call runs on a gRPC server thread; long work runs on
// the study runners and the evaluation pool, never inside a handler except
// EvaluateDesign, which waits for its one design). WatchStudy uses the
// callback API: an open stream holds no thread while it waits for events (it
// subscribes to StudyManager::Subscribe; its store reads run on one shared
// watch thread, its writes complete on gRPC's callback threads). Status codes follow the table in the proto file.
//
// Thread-safe.
#ifndef HEVSIZE_SERVER_RPC_SIZING_SERVICE_H_
#define HEVSIZE_SERVER_RPC_SIZING_SERVICE_H_

#include <map>
#include <memory>
#include <string>

#include "hevsize/v1/sizing_service.grpc.pb.h"
#include "server/evaluation/cycle_registry.h"
#include "server/evaluation/evaluation_cache.h"
#include "server/evaluation/request_pricing.h"
#include "server/security/auth.h"
#include "server/store/store.h"
#include "server/study/study_manager.h"

namespace hevsize::server {

// Stream limits of the service (server flags; GetServerInfo reports them).
struct ServiceLimits {
  // --max-watch-streams: WatchStudy streams open at once in total, [1, 10^7]; default 10000.
  int max_watch_streams = 10000;
  // --max-watch-streams-per-caller: ... per caller, [1, 10^7]; default 1000. The caller is
  // the token NAME under --tokens, else the peer's address without its port.
  int max_watch_streams_per_caller = 1000;
};

class WatchPumpPool;  // watch_reactor.h

class SizingServiceImpl final
    : public hevsize::v1::SizingService::WithCallbackMethod_WatchStudy<hevsize::v1::SizingService::Service> {
 public:
  // `info` is what GetServerInfo returns (BaseServerInfo plus the server's
  // flags). Each request's model comes from its ModelSelection.
  //
  // `limits` price every request that runs a DP (EvaluateDesign,
  // SubmitStudy) before it runs (server/evaluation/request_pricing.h).
  //
  // The seam: every handler runs inside one try/catch; an exception that
  // escapes one (std::bad_alloc, ...) is answered INTERNAL ("internal error
  // in EvaluateDesign; the server logged it") with an error log line naming
  // the method and the exception, and the server keeps serving. Every
  // non-OK message leaves through ClientMessage(): store errors (internal
  // operation names, SQLite codes) are logged in full and answered with a
  // plain sentence of the same code; any other message is escaped and cut to
  // api::kMaxMessageBytes.
  //
  // Test seam: when $HEVSIZE_TEST_THROW_IN names a method ("EvaluateDesign"),
  // that handler throws std::runtime_error before doing anything (tests prove
  // the seam with it); unset in production.
  //
  // `tokens` is the server's --tokens table (null without it): who a call's
  // caller is (the owner of a submitted study, who may cancel it, whose watch
  // slot a stream takes); server/security/auth.h checks the calls themselves.
  SizingServiceImpl(Store* store, EvaluationCache* cache, CycleRegistry* cycles, StudyManager* manager,
                    hevsize::v1::ServerInfo info = {}, RequestLimits limits = {},
                    ServiceLimits service_limits = {}, std::shared_ptr<const TokenTable> tokens = nullptr);
  ~SizingServiceImpl() override;  // after the gRPC server shut down

  // A WatchStudy beyond a ServiceLimits bound is RESOURCE_EXHAUSTED naming
  // the flag. Open streams now (tests).
  int OpenWatchStreams() const ABSL_LOCKS_EXCLUDED(watch_mu_);
  // Takes a watch slot for `caller` (OK), or RESOURCE_EXHAUSTED naming the
  // limit; ReleaseWatch gives it back. WatchStudy takes one per stream, and
  // so does the dashboard's event stream (server/http/http_events.h), so that
  // both count against the same --max-watch-streams(-per-caller). `caller`:
  // "token:NAME" under --tokens, else "peer:" and the peer address without
  // its port ("peer:ipv4:127.0.0.1"). The release of the last open slot
  // returns freed memory to the system on the watch thread
  // (ReleaseFreedMemory, server/common/memory.h).
  grpc::Status AcquireWatch(const std::string& caller) ABSL_LOCKS_EXCLUDED(watch_mu_);
  void ReleaseWatch(const std::string& caller) ABSL_LOCKS_EXCLUDED(watch_mu_);

  grpc::Status SubmitStudy(grpc::ServerContext*, const hevsize::v1::SubmitStudyRequest*, hevsize::v1::Study*) override;
  grpc::Status GetStudy(grpc::ServerContext*, const hevsize::v1::GetStudyRequest*, hevsize::v1::Study*) override;
  grpc::Status ListStudies(grpc::ServerContext*, const hevsize::v1::ListStudiesRequest*,
                           hevsize::v1::ListStudiesResponse*) override;
  grpc::Status CancelStudy(grpc::ServerContext*, const hevsize::v1::CancelStudyRequest*, hevsize::v1::Study*) override;
  // Callback API: sends the stored events after `after_sequence`, then each
  // new one as it is stored; finishes OK when the study is finished and every
  // event was sent (or the client went away), CANCELLED when the client
  // cancels, UNAVAILABLE when the server shuts down.
  grpc::ServerWriteReactor<hevsize::v1::StudyEvent>* WatchStudy(grpc::CallbackServerContext*,
                                                                const hevsize::v1::WatchStudyRequest*) override;
  grpc::Status EvaluateDesign(grpc::ServerContext*, const hevsize::v1::EvaluateDesignRequest*,
                              hevsize::v1::DesignEvaluation*) override;
  grpc::Status ListEvaluations(grpc::ServerContext*, const hevsize::v1::ListEvaluationsRequest*,
                               hevsize::v1::ListEvaluationsResponse*) override;
  grpc::Status LookupDesigns(grpc::ServerContext*, const hevsize::v1::LookupDesignsRequest*,
                             hevsize::v1::LookupDesignsResponse*) override;
  grpc::Status ListCycles(grpc::ServerContext*, const hevsize::v1::ListCyclesRequest*,
                          hevsize::v1::ListCyclesResponse*) override;
  grpc::Status PutCycle(grpc::ServerContext*, const hevsize::v1::PutCycleRequest*, hevsize::v1::Cycle*) override;
  grpc::Status GetServerInfo(grpc::ServerContext*, const hevsize::v1::GetServerInfoRequest*,
                             hevsize::v1::ServerInfo*) override;

 private:
  // The handlers proper; the overrides above call them through Guard().
  grpc::Status DoSubmitStudy(grpc::ServerContext*, const hevsize::v1::SubmitStudyRequest*, hevsize::v1::Study*);
  grpc::Status DoGetStudy(grpc::ServerContext*, const hevsize::v1::GetStudyRequest*, hevsize::v1::Study*);
  grpc::Status DoListStudies(grpc::ServerContext*, const hevsize::v1::ListStudiesRequest*,
                             hevsize::v1::ListStudiesResponse*);
  grpc::Status DoCancelStudy(grpc::ServerContext*, const hevsize::v1::CancelStudyRequest*, hevsize::v1::Study*);
  grpc::Status DoEvaluateDesign(grpc::ServerContext*, const hevsize::v1::EvaluateDesignRequest*,
                                hevsize::v1::DesignEvaluation*);
  grpc::Status DoListEvaluations(grpc::ServerContext*, const hevsize::v1::ListEvaluationsRequest*,
                                 hevsize::v1::ListEvaluationsResponse*);
  grpc::Status DoLookupDesigns(grpc::ServerContext*, const hevsize::v1::LookupDesignsRequest*,
                               hevsize::v1::LookupDesignsResponse*);
  grpc::Status DoPutCycle(grpc::ServerContext*, const hevsize::v1::PutCycleRequest*, hevsize::v1::Cycle*);

  // Runs `handler` inside the seam's try/catch and passes its status
  // through ClientMessage().
  template <class Handler>
  grpc::Status Guard(const char* method, Handler&& handler);

  Store* store_;
  EvaluationCache* cache_;
  CycleRegistry* cycles_;
  StudyManager* manager_;
  const hevsize::v1::ServerInfo info_;
  const RequestLimits limits_;
  const std::string throw_in_;  // $HEVSIZE_TEST_THROW_IN
  const ServiceLimits service_limits_;
  const std::shared_ptr<const TokenTable> tokens_;

  mutable Mutex watch_mu_;
  int open_watches_ ABSL_GUARDED_BY(watch_mu_) = 0;
  std::map<std::string, int> watches_by_caller_ ABSL_GUARDED_BY(watch_mu_);
  std::unique_ptr<WatchPumpPool> watch_pool_;  // the watch streams' store reads
};

// The client-visible form of a handler's status (`method` names the RPC in
// the log): store errors -- messages with an internal operation name
// ("Store::InsertStudy: ...") or a SQLite code ("[sqlite code 13]") -- are
// logged in full and answered with a plain sentence of the same code (disk
// full: RESOURCE_EXHAUSTED "the server's storage is full ..."); every other
// message is escaped and cut to api::kMaxMessageBytes (api/display.h).
grpc::Status ClientMessage(const char* method, const grpc::Status& status);

// Request limits the service enforces (also reported by GetServerInfo).
inline constexpr int kMaxDesignsPerLookup = 10000;
inline constexpr int kMaxPageSize = 1000;
inline constexpr long long kMaxCycleCsvBytes = 4LL * 1024 * 1024;
// Study ids, study request ids: longer ones are refused without being echoed.
inline constexpr std::size_t kMaxIdBytes = 128;

// The fixed part of GetServerInfo: version, model profile, version and
// `fingerprint` (of the default model, built-in cycle and DP settings),
// build type, compiler, gRPC and protobuf versions, the limits above.
// `limits` fills max_dp_memory_mb and max_cycle_samples (the coordinator adds the
// flags' other fields).
hevsize::v1::ServerInfo BaseServerInfo(const engine::ModelParameters& params, const std::string& fingerprint,
                                       const RequestLimits& limits = {});

// hevsize::Status -> grpc::Status (same code numbers).
grpc::Status ToGrpc(const Status& s);

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_RPC_SIZING_SERVICE_H_
