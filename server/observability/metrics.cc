// Copyright 2026 The hevsize Authors.
#include "server/observability/metrics.h"

#include <sys/stat.h>

#include <exception>
#include <optional>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

#include <prometheus/client_metric.h>
#include <prometheus/collectable.h>
#include <prometheus/counter.h>
#include <prometheus/exposer.h>
#include <prometheus/family.h>
#include <prometheus/gauge.h>
#include <prometheus/histogram.h>
#include <prometheus/metric_family.h>
#include <prometheus/registry.h>
#include <prometheus/text_serializer.h>

#include "absl/base/thread_annotations.h"
#include "engine/common/version.h"
#include "server/common/mutex.h"
#include "server/observability/process_metrics.h"

namespace hevsize::server {
namespace {

// RPCs: 0.5 ms .. 5 min (a WatchStudy stream lasts as long as its study).
const prometheus::Histogram::BucketBoundaries kRpcBuckets = {
    0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10, 30, 60, 300};
// One DP run: ~10 ms (a 101 s cycle) .. minutes (long cycles, fine grids).
const prometheus::Histogram::BucketBoundaries kDpBuckets = {0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5,
                                                            1,     2.5,  5,     10,   30,  60,   120};
// One write batch: an fsync'd commit is ~1-10 ms on a disk.
const prometheus::Histogram::BucketBoundaries kCommitBuckets = {0.0001, 0.00025, 0.0005, 0.001, 0.0025, 0.005,
                                                                0.01,   0.025,   0.05,   0.1,   0.25,   1};
const prometheus::Histogram::BucketBoundaries kBatchBuckets = {1, 2, 4, 8, 16, 32, 64, 128, 256, 1024};

const char* DpStatusName(engine::DpOutcome::Status s) {
  switch (s) {
    case engine::DpOutcome::Status::kOptimal:
      return "optimal";
    case engine::DpOutcome::Status::kInfeasible:
      return "infeasible";
    case engine::DpOutcome::Status::kFailed:
      break;
  }
  return "failed";
}

std::string StudyStateName(int state) {
  switch (state) {
    case 1:
      return "QUEUED";
    case 2:
      return "RUNNING";
    case 3:
      return "SUCCEEDED";
    case 4:
      return "FAILED";
    case 5:
      return "CANCELLED";
  }
  return std::to_string(state);
}

double FileBytes(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 ? static_cast<double>(st.st_size) : 0.0;
}

prometheus::MetricFamily OneValue(const char* name, const char* help, prometheus::MetricType type, double value) {
  prometheus::ClientMetric m;
  if (type == prometheus::MetricType::Counter) {
    m.counter.value = value;
  } else {
    m.gauge.value = value;
  }
  return prometheus::MetricFamily{name, help, type, {m}};
}

// The process_* families (server/observability/process_metrics.h), left
// out where /proc cannot be read.
void AppendProcessFamilies(std::vector<prometheus::MetricFamily>* out) {
  const std::optional<ProcessSample> s = ReadProcessSample();
  if (!s) return;
  using prometheus::MetricType;
  out->push_back(OneValue("process_cpu_seconds_total", "Total user and system CPU time spent in seconds",
                          MetricType::Counter, s->cpu_seconds));
  out->push_back(OneValue("process_resident_memory_bytes", "Resident memory size in bytes", MetricType::Gauge,
                          s->resident_bytes));
  out->push_back(OneValue("process_virtual_memory_bytes", "Virtual memory size in bytes", MetricType::Gauge,
                          s->virtual_bytes));
  out->push_back(OneValue("process_start_time_seconds", "Start time of the process since the Unix epoch in seconds",
                          MetricType::Gauge, s->start_time_seconds));
  out->push_back(OneValue("process_threads", "Threads of the process", MetricType::Gauge, s->threads));
  if (s->open_fds) {
    out->push_back(OneValue("process_open_fds", "Number of open file descriptors", MetricType::Gauge, *s->open_fds));
  }
  if (s->max_fds) {
    out->push_back(
        OneValue("process_max_fds", "Maximum number of open file descriptors", MetricType::Gauge, *s->max_fds));
  }
}

}  // namespace

struct ServerMetrics::Impl {
  // The scrape: reads the sources into the gauges, then the registry.
  class Scrape : public prometheus::Collectable {
   public:
    explicit Scrape(Impl* impl) : impl_(impl) {}
    std::vector<prometheus::MetricFamily> Collect() const override {
      impl_->Refresh();
      std::vector<prometheus::MetricFamily> families = impl_->registry->Collect();
      AppendProcessFamilies(&families);
      return families;
    }

   private:
    Impl* impl_;
  };

  Impl()
      : registry(std::make_shared<prometheus::Registry>()),
        build_info(prometheus::BuildGauge()
                       .Name("hevsize_build_info")
                       .Help("The server's version (always 1)")
                       .Register(*registry)),
        rpcs(prometheus::BuildCounter()
                 .Name("hevsize_rpcs_total")
                 .Help("RPCs finished, by gRPC method and status code")
                 .Register(*registry)),
        rpc_seconds(prometheus::BuildHistogram()
                        .Name("hevsize_rpc_duration_seconds")
                        .Help("RPC wall time from its start to its status, by gRPC method")
                        .Register(*registry)),
        rpcs_in_flight(prometheus::BuildGauge()
                           .Name("hevsize_rpcs_in_flight")
                           .Help("RPCs started and not yet torn down, by gRPC method")
                           .Register(*registry)),
        watch_streams(prometheus::BuildGauge()
                          .Name("hevsize_watch_streams_open")
                          .Help("Open WatchStudy streams")
                          .Register(*registry)
                          .Add({})),
        evaluations(prometheus::BuildCounter()
                        .Name("hevsize_evaluations_total")
                        .Help("Designs answered by the evaluation cache: outcome computed (a DP run) or cache_hit "
                              "(stored, or another caller's run joined); status the DP's verdict")
                        .Register(*registry)),
        dp_seconds(prometheus::BuildHistogram()
                       .Name("hevsize_evaluation_dp_seconds")
                       .Help("Wall time of each DP computation")
                       .Register(*registry)
                       .Add({}, kDpBuckets)),
        evaluations_in_flight(prometheus::BuildGauge()
                                  .Name("hevsize_evaluations_in_flight")
                                  .Help("DP computations queued or running")
                                  .Register(*registry)),
        study_queue(prometheus::BuildGauge()
                        .Name("hevsize_study_queue_depth")
                        .Help("Studies waiting for a runner")
                        .Register(*registry)),
        studies(prometheus::BuildGauge()
                    .Name("hevsize_studies")
                    .Help("Stored studies by state")
                    .Register(*registry)),
        commit_seconds(prometheus::BuildHistogram()
                           .Name("hevsize_store_commit_seconds")
                           .Help("Wall time of one store write batch, BEGIN to the end of COMMIT")
                           .Register(*registry)
                           .Add({}, kCommitBuckets)),
        commit_batch(prometheus::BuildHistogram()
                         .Name("hevsize_store_commit_batch_size")
                         .Help("Writes in one store write batch")
                         .Register(*registry)
                         .Add({}, kBatchBuckets)),
        commit_failures(prometheus::BuildCounter()
                            .Name("hevsize_store_commit_failures_total")
                            .Help("Store write batches rolled back")
                            .Register(*registry)
                            .Add({})),
        database_bytes(prometheus::BuildGauge()
                           .Name("hevsize_database_size_bytes")
                           .Help("Size of the SQLite database files: file db (the database) or wal (its -wal)")
                           .Register(*registry)),
        remote(prometheus::BuildCounter()
                   .Name("hevsize_remote_evaluations_total")
                   .Help("Cache misses sent to the evaluators (coordinator): outcome remote (computed by an "
                         "evaluator), fallback (no evaluator answered; computed locally) or refused (an evaluator "
                         "of another model fingerprint; not used)")
                   .Register(*registry)),
        served(prometheus::BuildCounter()
                   .Name("hevsize_evaluator_evaluations_total")
                   .Help("Designs this evaluator (--role evaluator) computed and streamed back, by DP verdict")
                   .Register(*registry)),
        refused(prometheus::BuildCounter()
                    .Name("hevsize_evaluator_refused_total")
                    .Help("EvaluateBatch calls this evaluator refused: reason busy (RESOURCE_EXHAUSTED), "
                          "fingerprint (FAILED_PRECONDITION) or invalid (INVALID_ARGUMENT)")
                    .Register(*registry)),
        scrape(std::make_shared<Scrape>(this)) {
    build_info.Add({{"version", kVersion}}).Set(1);
  }

  // The label of `method`: itself, or "other" past kMaxMethodLabels.
  std::string MethodLabel(std::string_view method) ABSL_LOCKS_EXCLUDED(methods_mu) {
    std::string m(method);
    MutexLock lock(&methods_mu);
    if (methods.count(m)) return m;
    if (methods.size() < kMaxMethodLabels) {
      methods.insert(m);
      return m;
    }
    return "other";
  }

  void Refresh() const ABSL_LOCKS_EXCLUDED(sources_mu) {
    MutexLock lock(&sources_mu);
    if (sources.study_queue_depth) {
      study_queue.Add({}).Set(static_cast<double>(sources.study_queue_depth()));
    }
    if (sources.evaluations_in_flight) {
      evaluations_in_flight.Add({}).Set(static_cast<double>(sources.evaluations_in_flight()));
    }
    if (sources.studies_by_state) {
      if (auto counts = sources.studies_by_state(); counts.ok()) {
        for (int state = 1; state <= 5; ++state) {  // every state, 0 when none
          const auto it = counts->find(state);
          studies.Add({{"state", StudyStateName(state)}}).Set(it == counts->end() ? 0.0 : static_cast<double>(it->second));
        }
        for (const auto& [state, n] : *counts) {
          if (state < 1 || state > 5) studies.Add({{"state", StudyStateName(state)}}).Set(static_cast<double>(n));
        }
      }
    }
    if (!sources.database_path.empty()) {
      database_bytes.Add({{"file", "db"}}).Set(FileBytes(sources.database_path));
      database_bytes.Add({{"file", "wal"}}).Set(FileBytes(sources.database_path + "-wal"));
    }
  }

  std::shared_ptr<prometheus::Registry> registry;
  prometheus::Family<prometheus::Gauge>& build_info;
  prometheus::Family<prometheus::Counter>& rpcs;
  prometheus::Family<prometheus::Histogram>& rpc_seconds;
  prometheus::Family<prometheus::Gauge>& rpcs_in_flight;
  prometheus::Gauge& watch_streams;
  prometheus::Family<prometheus::Counter>& evaluations;
  prometheus::Histogram& dp_seconds;
  prometheus::Family<prometheus::Gauge>& evaluations_in_flight;
  prometheus::Family<prometheus::Gauge>& study_queue;
  prometheus::Family<prometheus::Gauge>& studies;
  prometheus::Histogram& commit_seconds;
  prometheus::Histogram& commit_batch;
  prometheus::Counter& commit_failures;
  prometheus::Family<prometheus::Gauge>& database_bytes;
  prometheus::Family<prometheus::Counter>& remote;
  prometheus::Family<prometheus::Counter>& served;
  prometheus::Family<prometheus::Counter>& refused;

  Mutex methods_mu;
  std::set<std::string> methods ABSL_GUARDED_BY(methods_mu);

  mutable Mutex sources_mu;  // held while a scrape reads the sources
  MetricsSources sources ABSL_GUARDED_BY(sources_mu);

  std::shared_ptr<Scrape> scrape;
  std::unique_ptr<prometheus::Exposer> exposer;  // Listen and Stop only
  int port = 0;
};

ServerMetrics::ServerMetrics() : impl_(std::make_unique<Impl>()) {}

ServerMetrics::~ServerMetrics() { Stop(); }

void ServerMetrics::RecordRpc(std::string_view method, int code, double seconds) {
  const std::string m = impl_->MethodLabel(method);
  impl_->rpcs.Add({{"method", m}, {"code", StatusCodeName(static_cast<StatusCode>(code))}}).Increment();
  impl_->rpc_seconds.Add({{"method", m}}, kRpcBuckets).Observe(seconds);
}

void ServerMetrics::RpcStarted(std::string_view method) {
  impl_->rpcs_in_flight.Add({{"method", impl_->MethodLabel(method)}}).Increment();
  if (method == kWatchStudyMethod) impl_->watch_streams.Increment();
}

void ServerMetrics::RpcEnded(std::string_view method) {
  impl_->rpcs_in_flight.Add({{"method", impl_->MethodLabel(method)}}).Decrement();
  if (method == kWatchStudyMethod) impl_->watch_streams.Decrement();
}

void ServerMetrics::RecordEvaluation(bool computed, engine::DpOutcome::Status status, double dp_seconds) {
  impl_->evaluations.Add({{"outcome", computed ? "computed" : "cache_hit"}, {"status", DpStatusName(status)}})
      .Increment();
  if (computed) impl_->dp_seconds.Observe(dp_seconds);
}

void ServerMetrics::RecordRemote(std::string_view outcome) {
  impl_->remote.Add({{"outcome", std::string(outcome)}}).Increment();
}

void ServerMetrics::RecordServed(engine::DpOutcome::Status status, double dp_seconds) {
  impl_->served.Add({{"status", DpStatusName(status)}}).Increment();
  impl_->dp_seconds.Observe(dp_seconds);
}

void ServerMetrics::RecordEvaluatorRefusal(std::string_view reason) {
  impl_->refused.Add({{"reason", std::string(reason)}}).Increment();
}

void ServerMetrics::RecordCommit(double seconds, std::size_t writes, bool committed) {
  impl_->commit_seconds.Observe(seconds);
  impl_->commit_batch.Observe(static_cast<double>(writes));
  if (!committed) impl_->commit_failures.Increment();
}

void ServerMetrics::SetSources(MetricsSources sources) {
  MutexLock lock(&impl_->sources_mu);
  impl_->sources = std::move(sources);
}

std::string ServerMetrics::Text() {
  std::ostringstream out;
  prometheus::TextSerializer().Serialize(out, impl_->scrape->Collect());
  return out.str();
}

Status CheckMetricsAddress(const std::string& address) {
  const std::size_t colon = address.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == address.size() || address.size() - colon > 6 ||
      address.find_first_not_of("0123456789", colon + 1) != std::string::npos ||
      std::stoi(address.substr(colon + 1)) > 65535) {
    return InvalidArgumentError("--metrics-listen '" + address + "' is not HOST:PORT");
  }
  return OkStatus();
}

Status ServerMetrics::Listen(const std::string& address) {
  HEVSIZE_RETURN_IF_ERROR(CheckMetricsAddress(address));
  try {
    auto exposer = std::make_unique<prometheus::Exposer>(address, /*num_threads=*/2);
    exposer->RegisterCollectable(impl_->scrape);
    const std::vector<int> ports = exposer->GetListeningPorts();
    impl_->port = ports.empty() ? 0 : ports.front();
    impl_->exposer = std::move(exposer);
  } catch (const std::exception& e) {
    return Status(StatusCode::kUnavailable, "--metrics-listen " + address + ": cannot listen (" + e.what() + ")");
  }
  return OkStatus();
}

int ServerMetrics::port() const { return impl_->port; }

void ServerMetrics::Stop() {
  impl_->exposer.reset();  // joins the HTTP threads
  MutexLock lock(&impl_->sources_mu);
  impl_->sources = MetricsSources{};
}

}  // namespace hevsize::server
