// Copyright 2026 The hevsize Authors.
//
// hevsize: the command-line client of the sizing service (hevsize.v1.SizingService,
// proto/hevsize/v1/sizing_service.proto). main.cc only calls Main(); the
// command line (CLI11), the local inputs and the commands live here (defined
// in commands.cc, and by command family in commands_study.cc and
// commands_evaluations.cc: session.h); the RPC mechanics in invocation.h,
// the renderings in render.h, the watch loop in watch.h.
//
//   hevsize [--server host:port] [--json] [--timeout S]
//           [--tls-ca FILE [--tls-cert FILE --tls-key FILE]] [--token-file FILE] COMMAND ...
//
// TLS and the bearer token (HEVSIZE_TOKEN or --token-file, never argv):
// credentials.h.
//
// Global flags may also follow the command. `hevsize --help` lists the
// commands, `hevsize COMMAND --help` a command's flags with their defaults and
// ranges, `hevsize --version` prints "hevsize <kVersion>". Exit codes:
// invocation.h.
//
// Conventions
//   * Results go to stdout, errors and progress to stderr.
//   * --json prints exactly one JSON document per command on stdout: the
//     reply message in proto3 JSON (api::MessageToJsonText: lowerCamelCase
//     names, fields at their defaults left out, enums by name, 64-bit
//     integers as strings); `export` prints one ListEvaluationsResponse
//     holding every page; `report` (no single reply) prints
//     {"study", "out", "files": [...], "notDrawn": [...]}. The spec file of
//     `submit` is the same schema.
//   * `report ID --out DIR` writes the figures of a finished study
//     (report.h): DIR/index.html and DIR/NAME.svg; stdout lists the paths.
//
// Thread safety: the functions are reentrant; Main() is for one thread.
#ifndef HEVSIZE_CLIENT_COMMANDS_H_
#define HEVSIZE_CLIENT_COMMANDS_H_

#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "client/invocation.h"
#include "client/report.h"
#include "engine/common/status.h"
#include "hevsize/v1/sizing_service.grpc.pb.h"
#include "hevsize/v1/sizing_service.pb.h"

namespace hevsize::client {

// ---------------------------------------------------------------------------
// Command line

struct CommandLine {
  std::string command;             // "submit", "status", ...; empty with help/version
  std::vector<std::string> args;   // the positional arguments (their count is checked)
  std::string server = kDefaultServer;
  bool json = false;
  double timeout_s = kDefaultTimeoutS;  // per try of a unary call, (0, 86400]
  std::string tls_ca;                   // credentials.h
  std::string tls_cert;
  std::string tls_key;
  std::optional<std::string> token_file;
  // --help / -h / `help` / --version: print `text` on stdout and exit 0.
  bool help = false;
  std::string text;

  // The commands' flags (each used by the commands named).
  std::optional<std::string> request_id;     // submit
  bool watch = false;                        // submit
  std::optional<std::string> state;          // list
  int page_size = 0;                         // list, [1, 1000]; 0: the server's
  bool all = false;                          // list
  std::string page_token;                    // list
  std::string owner;                         // list: only this token NAME's studies
  std::string design = "baseline";           // evaluate
  std::vector<std::string> designs;          // lookup (repeatable)
  std::optional<std::string> designs_file;   // lookup
  std::vector<std::string> cycles;           // evaluate, lookup (repeatable)
  std::optional<double> soc_step;            // evaluate, lookup; (0, 0.1]
  std::optional<int> controls;               // evaluate, lookup; [2, 1001]
  std::optional<double> beta;                // evaluate, lookup; [0, 1000] g
  std::optional<int> min_span_cells;         // evaluate, lookup; [0, 1000]; 0: the fixed grid
  std::optional<double> pack_wear_g_per_kwh; // evaluate, lookup; [0, 1e8] g/kWh; 0: fuel only (hevsize-2027)
  std::string profile;                       // evaluate, lookup; "" = the server's default (paper-2012)
  double payload_kg = 0;                     // evaluate, lookup; [0, 20000] kg
  std::optional<std::string> trajectory;     // evaluate
  bool csv = false;                          // export
  std::string out = "-";                     // export
  std::optional<std::string> name;           // upload-cycle
  std::string report_dir;                    // report --out DIR (required)
  ReportOptions report;                      // report: --contour-x/-y, --scatter-x/-y, --max-points
  bool no_trajectories = false;              // report: no EvaluateDesign calls (no design figures)
};

// Parses argv[1..]: the global flags (--server, --json, --timeout, --help,
// --version) before or after the command, the command, then its flags and its
// positional arguments. `env_server` is $HEVSIZE_SERVER (nullptr or empty:
// unset); --server wins. Errors are INVALID_ARGUMENT naming the flag or the
// argument.
StatusOr<CommandLine> ParseCommandLine(const std::vector<std::string>& args, const char* env_server);

// The help text of one command ("" for the top level), as --help prints it.
std::string HelpText(const std::string& command);

// ---------------------------------------------------------------------------
// Inputs

// One design: "baseline", "paper-optimum" or "k=v,..." over the baseline
// (engine::ParseDesignArgument), bounds checked.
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

// The cycles of a spec to be sent: a cycle that is not a stored-cycle name
// (a CSV path, as the offline tool accepts) is an error naming
// `source`: cycles[i].name and hinting to upload the file first.
Status CheckSpecForService(const hevsize::v1::StudySpec& spec, std::string_view source);

// The spec file of `submit`: a hevsize.v1.StudySpec in proto3 JSON
// (api::StudySpecFromJsonText: an unknown field is an error naming it and
// `source`), its cycles checked by CheckSpecForService, its values by
// api::StudySpecFromProto (errors start with `source`). Returns the spec as
// written: the server fills in the defaults.
StatusOr<hevsize::v1::StudySpec> ReadSpecForService(std::string_view text, std::string_view source);

// What `submit FILE` accepts: a StudySpec, or a document with a top-level
// "spec" — a hevsize.v1.Study as `status --json` prints it, or a
// SubmitStudyRequest ({"requestId": ..., "spec": {...}}) — whose spec is
// read as above and whose requestId (empty when absent) makes the submit
// idempotent: `status ID --json > f; submit f` returns study ID again.
struct SubmitDocument {
  hevsize::v1::StudySpec spec;
  std::string request_id;  // from the document; empty for a bare spec
};
StatusOr<SubmitDocument> ReadSubmitDocument(std::string_view text, std::string_view source);

// ---------------------------------------------------------------------------
// Running

// Runs a parsed command line against `stub`, printing to `out` and `err`;
// returns the exit code. `err_is_tty` selects the redrawn progress bar of
// `watch` (else plain lines).
int RunCommand(const CommandLine& cl, hevsize::v1::SizingService::StubInterface& stub, std::ostream& out,
               std::ostream& err, bool err_is_tty);

// The whole program: parses argv, creates the channel to the server
// (MakeChannel) and runs the command.
int Main(int argc, char** argv);

}  // namespace hevsize::client

#endif  // HEVSIZE_CLIENT_COMMANDS_H_
