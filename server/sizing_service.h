// Copyright 2026 The hevsize Authors.
//
// The gRPC service hevsize.v1.SizingService (synchronous API: each call runs
// on a gRPC server thread; long work runs on the study runners and the
// evaluation pool, never inside a handler except EvaluateDesign, which waits
// for its one design). Status codes follow the table in the proto file.
//
// Thread-safe.
#ifndef HEVSIZE_SERVER_SIZING_SERVICE_H_
#define HEVSIZE_SERVER_SIZING_SERVICE_H_

#include "hevsize/v1/sizing_service.grpc.pb.h"
#include "server/cycle_registry.h"
#include "server/evaluation_cache.h"
#include "server/store.h"
#include "server/study_manager.h"

namespace hevsize::server {

class SizingServiceImpl final : public hevsize::v1::SizingService::Service {
 public:
  // `info` is what GetServerInfo returns (BaseServerInfo plus the server's
  // flags). Each request's model comes from its ModelSelection.
  SizingServiceImpl(Store* store, EvaluationCache* cache, CycleRegistry* cycles, StudyManager* manager,
                    hevsize::v1::ServerInfo info = {})
      : store_(store), cache_(cache), cycles_(cycles), manager_(manager), info_(std::move(info)) {}

  grpc::Status SubmitStudy(grpc::ServerContext*, const hevsize::v1::SubmitStudyRequest*, hevsize::v1::Study*) override;
  grpc::Status GetStudy(grpc::ServerContext*, const hevsize::v1::GetStudyRequest*, hevsize::v1::Study*) override;
  grpc::Status ListStudies(grpc::ServerContext*, const hevsize::v1::ListStudiesRequest*,
                           hevsize::v1::ListStudiesResponse*) override;
  grpc::Status CancelStudy(grpc::ServerContext*, const hevsize::v1::CancelStudyRequest*, hevsize::v1::Study*) override;
  grpc::Status WatchStudy(grpc::ServerContext*, const hevsize::v1::WatchStudyRequest*,
                          grpc::ServerWriter<hevsize::v1::StudyEvent>*) override;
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
  Store* store_;
  EvaluationCache* cache_;
  CycleRegistry* cycles_;
  StudyManager* manager_;
  const hevsize::v1::ServerInfo info_;
};

// Request limits the service enforces (also reported by GetServerInfo).
inline constexpr int kMaxDesignsPerLookup = 10000;
inline constexpr int kMaxPageSize = 1000;
inline constexpr long long kMaxCycleCsvBytes = 4LL * 1024 * 1024;

// The fixed part of GetServerInfo: version, model profile, version and
// `fingerprint` (of the default model, built-in cycle and DP settings),
// build type, compiler, gRPC and protobuf versions, the limits above.
hevsize::v1::ServerInfo BaseServerInfo(const engine::ModelParameters& params, const std::string& fingerprint);

// hevsize::Status -> grpc::Status (same code numbers).
grpc::Status ToGrpc(const Status& s);

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_SIZING_SERVICE_H_
