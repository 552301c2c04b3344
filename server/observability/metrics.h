// Copyright 2026 The hevsize Authors.
//
// The server's Prometheus metrics (Debian's prometheus-cpp) and their HTTP
// endpoint. Without --metrics-listen no port is opened; the recording calls
// still count (they are cheap) so that ServerMetrics::Text() can be read.
//
// Metrics (Prometheus text format, base units):
//
//   hevsize_build_info{version}                        gauge, always 1
//   hevsize_rpcs_total{method,code}                    counter: RPCs finished (code: OK, NOT_FOUND, ...)
//   hevsize_rpc_duration_seconds{method}               histogram: RPC wall time, start to status
//   hevsize_rpcs_in_flight{method}                     gauge: RPCs started, not yet torn down
//   hevsize_watch_streams_open                         gauge: open WatchStudy streams
//   hevsize_evaluations_total{outcome,status}          counter: designs the evaluation cache answered;
//       outcome = computed (a DP run here, or on an evaluator: --evaluators) | cache_hit (the store's row, or another caller's
//       computation joined); status = optimal | infeasible | failed (the DP's verdict)
//   hevsize_evaluation_dp_seconds                      histogram: wall time of each DP computation
//   hevsize_evaluations_in_flight                      gauge: DP computations queued or running
//   hevsize_study_queue_depth                          gauge: studies waiting for a runner
//   hevsize_studies{state}                             gauge: stored studies by state (QUEUED, RUNNING,
//       SUCCEEDED, FAILED, CANCELLED)
//   hevsize_store_commit_seconds                       histogram: one write batch, BEGIN to end of COMMIT
//   hevsize_store_commit_batch_size                    histogram: writes in one committed batch
//   hevsize_store_commit_failures_total                counter: write batches rolled back
//   hevsize_database_size_bytes{file}                  gauge: file = db (the SQLite file) | wal (its -wal)
// The process's own (server/observability/process_metrics.h, the names of the
// Prometheus client libraries; both roles): process_cpu_seconds_total,
// process_resident_memory_bytes, process_virtual_memory_bytes,
// process_open_fds, process_max_fds, process_start_time_seconds,
// process_threads.
// Scale-out (docs/design/scale-out.md), on a coordinator (--evaluators):
//   hevsize_remote_evaluations_total{outcome}          counter: cache misses sent to the evaluators;
//       outcome = remote (an evaluator computed it) | fallback (no evaluator answered: computed
//       locally) | refused (an evaluator of another model fingerprint answered; not used)
// and on an evaluator (--role evaluator; hevsize_evaluations_in_flight then counts its designs
// running, hevsize_evaluation_dp_seconds its DP runs):
//   hevsize_evaluator_evaluations_total{status}        counter: designs this evaluator computed and
//       streamed back, by the DP's verdict
//   hevsize_evaluator_refused_total{reason}            counter: batches refused; reason = busy
//       (RESOURCE_EXHAUSTED) | fingerprint (FAILED_PRECONDITION) | invalid (INVALID_ARGUMENT)
//
// The method label is the gRPC method path ("/hevsize.v1.SizingService/
// GetStudy"); at most kMaxMethodLabels distinct paths are kept, later ones
// are counted under method="other" so that a caller cannot grow the series
// without bound. Gauges read from the server's parts (queue depth, studies by
// state, database size) are read at each scrape, through MetricsSources.
//
// Thread safety: every member is safe to call from any thread, except
// SetSources, Listen and Stop, which the server role calls from one thread (SetSources
// before Listen).
#ifndef HEVSIZE_SERVER_OBSERVABILITY_METRICS_H_
#define HEVSIZE_SERVER_OBSERVABILITY_METRICS_H_

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>

#include "engine/common/status.h"
#include "engine/design/evaluator.h"

namespace hevsize::server {

inline constexpr std::size_t kMaxMethodLabels = 64;
inline constexpr char kWatchStudyMethod[] = "/hevsize.v1.SizingService/WatchStudy";

// What the scrape-time gauges read. Each is optional: an unset source leaves
// its metric out of the exposition.
struct MetricsSources {
  std::function<std::int64_t()> study_queue_depth;
  std::function<std::int64_t()> evaluations_in_flight;
  // hevsize.v1.StudyState number -> stored studies in that state.
  std::function<StatusOr<std::map<int, std::int64_t>>()> studies_by_state;
  std::string database_path;  // empty: no hevsize_database_size_bytes
};

// OK when `address` is HOST:PORT (PORT all digits); else INVALID_ARGUMENT
// naming --metrics-listen.
Status CheckMetricsAddress(const std::string& address);

class ServerMetrics {
 public:
  ServerMetrics();
  ~ServerMetrics();  // Stop()
  ServerMetrics(const ServerMetrics&) = delete;
  ServerMetrics& operator=(const ServerMetrics&) = delete;

  // ---- recording (any thread) ----
  // A finished RPC: `code` is a grpc::StatusCode number, `seconds` >= 0.
  void RecordRpc(std::string_view method, int code, double seconds);
  // An RPC started / was torn down (in-flight and open-watch gauges).
  void RpcStarted(std::string_view method);
  void RpcEnded(std::string_view method);
  // One design answered by the evaluation cache; dp_seconds is used only
  // when `computed`.
  void RecordEvaluation(bool computed, engine::DpOutcome::Status status, double dp_seconds);
  // A cache miss sent to the evaluators (coordinator): outcome "remote",
  // "fallback" or "refused" (see above).
  void RecordRemote(std::string_view outcome);
  // A design computed by this evaluator (--role evaluator) and its DP time.
  void RecordServed(engine::DpOutcome::Status status, double dp_seconds);
  // A batch this evaluator refused: reason "busy", "fingerprint", "invalid".
  void RecordEvaluatorRefusal(std::string_view reason);
  // One write batch of the store: its latency, its number of writes, and
  // whether it committed.
  void RecordCommit(double seconds, std::size_t writes, bool committed);

  // ---- exposition ----
  void SetSources(MetricsSources sources);
  // The Prometheus text exposition, as a scrape of /metrics returns it
  // (the scrape-time gauges are read first).
  std::string Text();
  // Serves GET /metrics on `address` ("HOST:PORT"; port 0: any free port).
  // INVALID_ARGUMENT naming --metrics-listen when it is not HOST:PORT,
  // UNAVAILABLE when it cannot be bound.
  Status Listen(const std::string& address);
  // The bound port after Listen (0 before).
  int port() const;
  // Closes the endpoint (idempotent); afterwards no source is called.
  void Stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_OBSERVABILITY_METRICS_H_
