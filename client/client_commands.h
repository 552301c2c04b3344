// Copyright 2026 The hevsize Authors.
//
// hevsize: the command-line client of the sizing service (hevsize.v1.SizingService,
// proto/hevsize/v1/sizing_service.proto). main.cc only calls Main(); everything
// else lives here so that the pure parts (argument parsing, the exit-code
// mapping, the progress line, the CSV export, the watch reconnect loop) are
// unit-tested without a network (tests/client/client_commands_test.cc).
//
//   hevsize [--server host:port] [--json] [--timeout S] COMMAND ...
//
// Global flags may also follow the command. The usage text (kUsage) lists the
// commands and the exit codes scripts can test:
//   0  ok
//   2  bad local input: a flag, a file, a value (one line on stderr)
//   3  the study ended FAILED or CANCELLED (watch, submit --watch)
//   4  the server answered an error: "hevsize: <CODE>: <message>" on stderr
//   5  the server cannot be reached: UNAVAILABLE / DEADLINE_EXCEEDED after the
//      retries (unary calls: 3 tries), or a watch that saw no progress for 60 s
//
// Conventions
//   * Results go to stdout, errors and progress to stderr.
//   * --json prints exactly one JSON document per command on stdout: the
//     response message in proto3 JSON form (proto field names, every primitive
//     field printed, enums by name, 64-bit integers as strings) or, for
//     `export`, an array of DesignEvaluation objects.
//   * Every unary call has a deadline (30 s, --timeout S) per try and is
//     retried on UNAVAILABLE and DEADLINE_EXCEEDED (3 tries, 0.5 s and 1 s
//     apart). Every RPC of the service is safe to retry: SubmitStudy carries a
//     request_id (one random id per invocation, reused by its retries), the
//     others are reads or idempotent by contract.
//   * WatchStudy has no deadline; see RunWatchLoop.
//
// Thread safety: the functions are reentrant; Main() is for one thread.
#ifndef HEVSIZE_CLIENT_CLIENT_COMMANDS_H_
#define HEVSIZE_CLIENT_CLIENT_COMMANDS_H_

#include <grpcpp/grpcpp.h>

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/cli/flags.h"
#include "engine/common/status.h"
#include "engine/design/study_spec.h"
#include "hevsize/v1/sizing_service.grpc.pb.h"
#include "hevsize/v1/sizing_service.pb.h"

namespace hevsize::client {

inline constexpr int kExitOk = 0;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitStudyFailed = 3;
inline constexpr int kExitServerError = 4;
inline constexpr int kExitUnreachable = 5;

inline constexpr char kDefaultServer[] = "127.0.0.1:50051";
inline constexpr double kDefaultTimeoutS = 30;

// The full usage text (`hevsize --help`).
extern const char kUsage[];

// ---------------------------------------------------------------------------
// Errors and exit codes

// OK -> 0; UNAVAILABLE, DEADLINE_EXCEEDED -> 5 (cannot reach the server);
// every other code -> 4 (the server answered an error).
int ExitCodeForStatus(grpc::StatusCode code);

// "INVALID_ARGUMENT", "UNAVAILABLE", ... (the canonical gRPC names); a code
// outside the enum gives "CODE_<n>".
std::string GrpcCodeName(grpc::StatusCode code);

// "hevsize: <CODE>: <message>" on one line (newlines in the message become
// spaces); "hevsize: <CODE>" when the message is empty. No trailing newline.
std::string FormatRpcError(const grpc::Status& status);

// Whether a unary call that ended with `code` is tried again.
bool IsRetryableCode(grpc::StatusCode code);

// ---------------------------------------------------------------------------
// Command line

struct Invocation {
  std::string command;           // "submit", "status", ...; empty with --help
  cli::ParsedFlags flags;        // the command's flags and positional arguments
  std::string server = kDefaultServer;
  bool json = false;
  double timeout_s = kDefaultTimeoutS;  // per try of a unary call, (0, 86400]
  bool help = false;                    // --help / -h / `help`: print kUsage
};

// Parses argv[1..]: the global flags (--server, --json, --timeout, --help)
// before or after the command, the command, then its flags (declared per
// command; see kUsage) and its positional arguments (their count is checked).
// `env_server` is $HEVSIZE_SERVER (nullptr or empty: unset); --server wins.
// Errors are INVALID_ARGUMENT naming the flag or the argument.
StatusOr<Invocation> ParseInvocation(const std::vector<std::string>& args, const char* env_server);

// ---------------------------------------------------------------------------
// Inputs

// One design: "baseline", "paper-optimum" or "k=v,..." over the baseline
// (engine::ParseDesignOverrides), bounds checked.
StatusOr<hevsize::v1::DesignVariables> ParseDesign(std::string_view text);

// The designs of `lookup`: each --design value in order, then each line of a
// designs file (`file_text`, named `file_name` in messages; empty lines and
// lines starting with '#' are skipped; "\r\n" is accepted). Errors name the
// flag ("--design 'x=1': ...") or the line ("designs.txt:3: ..."). An empty
// result is an error.
StatusOr<std::vector<hevsize::v1::DesignVariables>> ParseDesignList(const std::vector<std::string>& design_flags,
                                                                    std::string_view file_text,
                                                                    std::string_view file_name);

// --cycle values "NAME" or "NAME:WEIGHT" (weight > 0, finite; default 1).
// Names are "builtin" or [a-z0-9_-]{1,64}. No values: an empty list (the
// server's default, the built-in cycle).
StatusOr<std::vector<hevsize::v1::CycleRef>> ParseCycleFlags(const std::vector<std::string>& values);

// "queued", "running", "succeeded", "failed", "cancelled" (any case).
StatusOr<hevsize::v1::StudyState> ParseStudyState(std::string_view text);

// The cycle name `upload-cycle` derives from a path: the file name without
// its last extension, lowercased, every character outside [a-z0-9_-]
// replaced by '_', cut to 64 characters; "cycle" if nothing is left.
//   "../shared/cycles/CWTVC.csv" -> "cwtvc", "/tmp/My Route 2.csv" -> "my_route_2"
std::string DeriveCycleName(std::string_view path);

// A random request id of the form xxxxxxxx-xxxx-4xxx-yxxx-xxxxxxxxxxxx (an
// RFC 4122 version-4 UUID) from /dev/urandom; falls back to
// std::random_device when /dev/urandom cannot be read.
std::string GenerateRequestId();

// Local checks of a spec read from a file before it is sent:
//   * a cycle that is not a stored-cycle name (a CSV path, as the offline
//     tool accepts) is an error with the hint to upload it first;
// and `warnings` receives one line per setting the service API does not
// carry (doe.lhs_iterations, doe.phi_p, optimizer.xtol/ftol/fd_step/
// differences/penalty, dp.boundary differing from the defaults): the server
// uses its defaults for those. dp.threads is a local choice and ignored.
Status CheckSpecForService(const engine::StudySpec& spec, std::string_view source, std::vector<std::string>* warnings);

// ---------------------------------------------------------------------------
// Output formatting (pure)

// "42s", "3m12s", "1h05m"; "--" for a negative or non-finite value.
std::string FormatDuration(double seconds);

// "STUDY_STATE_RUNNING" -> "RUNNING", "EVALUATION_STATUS_OPTIMAL" -> "OPTIMAL",
// "STUDY_PHASE_FINAL_CHECK" -> "FINAL_CHECK".
std::string StateName(hevsize::v1::StudyState s);
std::string PhaseName(hevsize::v1::StudyPhase p);
std::string EvaluationStatusName(hevsize::v1::EvaluationStatus s);

// The one-line progress of a study, at most 80 columns, e.g.
//   "DOE         [########--------]  20/40  best 31.52 L/100km  ETA 3m12s"
//   "optimizer 3 [############----] 130/600  best 28.93 L/100km  ETA 12m05s"
// A queued study shows "queued"; a finished one its state and elapsed time.
std::string FormatProgressLine(const hevsize::v1::StudyProgress& p, hevsize::v1::StudyState state);

// "mot_tor=1.63,mot_spd=1,..." with 4 significant digits (for reading, not
// for parsing back: FormatDesign in the engine is exact).
std::string CompactDesign(const hevsize::v1::DesignVariables& d);

// Multi-line text of `status` (and the end of `watch`): id, name, state,
// phase, iteration, done/planned, cache hits, best, elapsed, ETA,
// termination and message; when the study has both a baseline and an
// optimum, the Table 3 comparison (ComparisonTable). Ends with '\n'.
std::string StudyStatusText(const hevsize::v1::Study& study);

// The Table 3 comparison: the 8 variables, fuel [g], fuel [L/100 km] of the
// baseline and the optimum, and the improvement in percent. Ends with '\n'.
std::string ComparisonTable(const hevsize::v1::Study& study);

// Multi-line text of one evaluation (evaluate, lookup): status, L/100 km and
// fuel g (when OPTIMAL), message, constraints (value / bound, ok), cache hit,
// compute time, key. Ends with '\n'.
std::string EvaluationText(const hevsize::v1::DesignEvaluation& e);

// The CSV of `export`: the header
//   key,status,mot_tor,mot_spd,motorp,vdscale,sscale,bat_num,bat_ah,i0,
//   l_per_100km,fuel_g,cache_hit,compute_s,message
// and one row per evaluation. Numbers are exact (shortest round-trip form);
// l_per_100km and fuel_g are empty unless the status is OPTIMAL (the proto
// leaves them 0); cache_hit is true/false; fields are quoted per RFC 4180
// when they hold a comma, a quote or a line break. Lines end with '\n'.
std::string EvaluationsCsvHeader();
std::string EvaluationCsvRow(const hevsize::v1::DesignEvaluation& e);
std::string EvaluationsToCsv(const google::protobuf::RepeatedPtrField<hevsize::v1::DesignEvaluation>& evaluations);

// The trajectory CSV of `evaluate --trajectory`: the header
//   time_s,speed_mps,gear,soc,engine_speed_rad_s,engine_torque_nm,
//   motor_torque_nm,brake_torque_nm,battery_power_w,battery_current_a,fuel_rate_g_s
// and one row per point, exact numbers.
std::string TrajectoryCsv(const hevsize::v1::DesignEvaluation& e);

// The table of `cycles`: name, source, samples, duration, distance,
// max/mean speed.
std::string CyclesTable(const hevsize::v1::ListCyclesResponse& r);

// The table of `list`: id, state, phase, done/planned, best, created, name.
std::string StudiesTable(const std::vector<hevsize::v1::Study>& studies);

// proto3 JSON (preserve field names, print every primitive field), with
// whitespace when `pretty`.
std::string ToJson(const google::protobuf::Message& m, bool pretty = true);

// ---------------------------------------------------------------------------
// Watch

struct WatchPolicy {
  double initial_backoff_s = 0.2;  // first wait before a reconnect
  double max_backoff_s = 5;        // the wait doubles up to this
  double give_up_s = 60;           // without a new event for this long: give up
};

// One WatchStudy stream from `after_sequence`: calls `on_event` for every
// event read and returns the stream's final status. The seam that tests
// replace (the real one opens a stream on the stub).
using WatchAttempt = std::function<grpc::Status(int64_t after_sequence,
                                                const std::function<void(const hevsize::v1::StudyEvent&)>& on_event)>;

struct WatchOutcome {
  bool finished = false;            // a TYPE_FINISHED event arrived
  hevsize::v1::StudyState state = hevsize::v1::STUDY_STATE_UNSPECIFIED;  // its final state
  int64_t last_sequence = 0;        // of the last event shown
  grpc::Status error;               // when !finished: why the watch stopped
  bool gave_up = false;             // stopped after give_up_s without progress
  int attempts = 0;                 // streams opened
};

// Watches until a TYPE_FINISHED event. Each event whose sequence is greater
// than the last one shown goes to `on_event` (so no event is shown twice,
// even if a server re-sends). When a stream ends without TYPE_FINISHED -- an
// OK end (dropped), UNAVAILABLE, CANCELLED, ABORTED, RESOURCE_EXHAUSTED or
// DEADLINE_EXCEEDED -- it reconnects from the last sequence seen after a
// backoff (initial_backoff_s doubling to max_backoff_s, reset by every new
// event), until give_up_s pass without a new event (gave_up, error = the
// last status, UNAVAILABLE if that was OK). Any other code (NOT_FOUND,
// INVALID_ARGUMENT, INTERNAL, ...) stops at once. `now_s` is a monotonic
// clock in seconds and `sleep_s` waits; both are seams for tests.
// `on_reconnect` (may be empty) is told before each wait: the status that
// ended the stream, the sequence it resumes after, and the wait in seconds.
using WatchReconnectNotice = std::function<void(const grpc::Status& why, int64_t after_sequence, double wait_s)>;
WatchOutcome RunWatchLoop(const WatchAttempt& attempt, const WatchPolicy& policy,
                          const std::function<void(const hevsize::v1::StudyEvent&)>& on_event,
                          const std::function<double()>& now_s, const std::function<void(double)>& sleep_s,
                          const WatchReconnectNotice& on_reconnect = {});

// ---------------------------------------------------------------------------
// Running

// Runs a parsed invocation against `stub`, printing to `out` and `err`;
// returns the exit code. `err_is_tty` selects the redrawn progress bar of
// `watch` (else plain lines).
int RunInvocation(const Invocation& inv, hevsize::v1::SizingService::StubInterface& stub, std::ostream& out,
                  std::ostream& err, bool err_is_tty);

// The whole program: parses argv, creates the insecure channel to the server
// and runs the command.
int Main(int argc, char** argv);

}  // namespace hevsize::client

#endif  // HEVSIZE_CLIENT_CLIENT_COMMANDS_H_
