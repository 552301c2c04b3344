// Copyright 2026 The hevsize Authors.
//
// The process's own resource use, as the Prometheus client libraries export
// it (https://prometheus.io/docs/instrumenting/writing_clientlibs/#process-metrics;
// prometheus-cpp 1.0 has no process collector): read from Linux's /proc at
// each scrape of /metrics.
//
//   process_cpu_seconds_total        counter: user + system CPU time [s]
//   process_resident_memory_bytes    gauge: resident set size [bytes]
//   process_virtual_memory_bytes     gauge: virtual memory size [bytes]
//   process_open_fds                 gauge: open file descriptors
//   process_max_fds                  gauge: the soft limit of open file descriptors
//   process_start_time_seconds       gauge: start time since the Unix epoch [s]
//   process_threads                  gauge: threads of the process
//
// Thread safety: the functions are reentrant.
#ifndef HEVSIZE_SERVER_OBSERVABILITY_PROCESS_METRICS_H_
#define HEVSIZE_SERVER_OBSERVABILITY_PROCESS_METRICS_H_

#include <optional>
#include <string_view>

namespace hevsize::server {

struct ProcessSample {
  double cpu_seconds = 0;             // utime + stime
  double resident_bytes = 0;          // rss pages x page size
  double virtual_bytes = 0;           // vsize
  double start_time_seconds = 0;      // boot time + starttime ticks / ticks per second
  double threads = 0;                 // num_threads
  std::optional<double> open_fds;     // entries of /proc/self/fd (absent when unreadable)
  std::optional<double> max_fds;      // RLIMIT_NOFILE soft limit (absent when unlimited)
};

// The fields of one /proc/[pid]/stat line (proc(5): utime is field 14,
// stime 15, num_threads 20, starttime 22, vsize 23, rss 24; the command in
// field 2 is parenthesized and may itself hold spaces and parentheses, so
// the fields are counted from its last ')'). `ticks_per_second` is
// sysconf(_SC_CLK_TCK), `page_bytes` sysconf(_SC_PAGESIZE), `boot_time_s`
// the btime line of /proc/stat. Nullopt when the line has too few fields or
// a field is not a number. Fills the fields of the stat line only.
std::optional<ProcessSample> ParseProcStat(std::string_view stat, double ticks_per_second, double page_bytes,
                                           double boot_time_s);

// The `btime N` line of /proc/stat [s since the epoch]; nullopt without one.
std::optional<double> ParseBootTime(std::string_view proc_stat);

// This process now; nullopt where /proc is not readable (then the metrics
// are left out of the exposition).
std::optional<ProcessSample> ReadProcessSample();

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_OBSERVABILITY_PROCESS_METRICS_H_
