// Copyright 2026 The hevsize Authors.
#include "client/client_commands.h"

#include <google/protobuf/util/json_util.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdarg>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iostream>
#include <memory>
#include <random>
#include <sstream>
#include <thread>

#include "engine/cli/flags.h"
#include "engine/common/format.h"
#include "engine/powertrain/design_variables.h"
#include "server/convert.h"

namespace hevsize::client {

namespace v1 = hevsize::v1;

const char kUsage[] =
    "usage: hevsize [--server HOST:PORT] [--json] [--timeout S] COMMAND [ARGS]\n"
    "\n"
    "The command-line client of the hevsize sizing service. Global flags may also\n"
    "follow the command.\n"
    "  --server HOST:PORT  the server (default $HEVSIZE_SERVER, else\n"
    "                      127.0.0.1:50051); plaintext (insecure) channel\n"
    "  --json              one JSON document on stdout (proto3 JSON: proto field\n"
    "                      names, every field printed, 64-bit integers as strings)\n"
    "  --timeout S         deadline of each unary call in seconds (default 30);\n"
    "                      unary calls are tried 3 times on UNAVAILABLE and\n"
    "                      DEADLINE_EXCEEDED\n"
    "\n"
    "commands:\n"
    "  submit SPEC.json [--request-id ID] [--watch]\n"
    "      queue a study from a StudySpec file (the form of hevsize-engine study\n"
    "      --spec; cycles by stored name, see upload-cycle) and print its id. The\n"
    "      request id (default: a new random UUID per invocation, reused by its\n"
    "      retries) makes the call idempotent: submitting again with the same\n"
    "      --request-id returns the study of the first call. --watch: then\n"
    "      continue as `watch`.\n"
    "  status ID\n"
    "      state, phase, iteration, evaluations done/planned, cache hits, best\n"
    "      fuel, elapsed, ETA, termination; when finished the Table 3 comparison\n"
    "      of the baseline and the optimum\n"
    "  list [--state queued|running|succeeded|failed|cancelled] [--page-size N]\n"
    "       [--all] [--page-token TOKEN]\n"
    "      studies, newest first; --all follows every page\n"
    "  watch ID\n"
    "      a live progress line on stderr until the study finishes, then its\n"
    "      status. A lost stream is resumed from the last event seen (backoff\n"
    "      0.2 s to 5 s; gives up after 60 s without a new event). No deadline.\n"
    "  cancel ID\n"
    "      cancel a queued or running study (a finished one is left as it is);\n"
    "      prints its state\n"
    "  evaluate [--design SPEC] [--cycle NAME[:WEIGHT]]... [--soc-step S]\n"
    "           [--controls N] [--beta G] [--trajectory out.csv]\n"
    "      one design on the server: the cached result or a fresh DP run. SPEC is\n"
    "      baseline (default), paper-optimum or k=v,... over the baseline with the\n"
    "      keys mot_tor, mot_spd, motorp, vdscale, sscale, bat_num, bat_ah, i0.\n"
    "      Cycles default to builtin, the DP settings (--soc-step, --controls,\n"
    "      --beta g per shift) to the server's. --trajectory writes the DP\n"
    "      trajectory on the first cycle as CSV (time_s,speed_mps,gear,soc,\n"
    "      engine_speed_rad_s,engine_torque_nm,motor_torque_nm,brake_torque_nm,\n"
    "      battery_power_w,battery_current_a,fuel_rate_g_s).\n"
    "  lookup [--design SPEC]... [--designs-file FILE] [--cycle NAME[:WEIGHT]]...\n"
    "         [--soc-step S] [--controls N] [--beta G]\n"
    "      which designs the cache already holds (never computes). FILE: one SPEC\n"
    "      a line, '#' comments. Cycles and DP settings must be those of the\n"
    "      evaluation to find it.\n"
    "  export ID --csv|--json [--out FILE]\n"
    "      every evaluation of a study, in evaluation order, as CSV (key,status,\n"
    "      mot_tor,mot_spd,motorp,vdscale,sscale,bat_num,bat_ah,i0,l_per_100km,\n"
    "      fuel_g,cache_hit,compute_s,message; fuel empty unless OPTIMAL) or as a\n"
    "      JSON array; to stdout or FILE (written once every page has arrived)\n"
    "  cycles\n"
    "      the built-in, shipped and uploaded drive cycles\n"
    "  upload-cycle FILE [--name NAME]\n"
    "      upload a CSV cycle (time_s,speed_mps[,grade]; at most 4 MiB). NAME\n"
    "      defaults to the file name without extension, lowercased, characters\n"
    "      other than a-z 0-9 _ - replaced by '_'\n"
    "  help\n"
    "      this text (also --help)\n"
    "\n"
    "exit codes:\n"
    "  0  ok (an infeasible design or a design not found is a result, not an\n"
    "     error)\n"
    "  2  bad local input: a flag, a file, a value (one line on stderr)\n"
    "  3  the watched study ended FAILED or CANCELLED (watch, submit --watch)\n"
    "  4  the server answered an error: \"hevsize: CODE: message\" on stderr\n"
    "  5  the server cannot be reached: UNAVAILABLE or DEADLINE_EXCEEDED after 3\n"
    "     tries; watch: no new event for 60 s\n";

namespace {

constexpr int kUnaryTries = 3;
constexpr std::array<double, kUnaryTries - 1> kRetryDelaysS = {0.5, 1.0};
constexpr int kMaxRequestIdChars = 128;           // SubmitStudyRequest.request_id
constexpr size_t kMaxCycleCsvBytes = 4u << 20;    // PutCycleRequest.csv
constexpr size_t kMaxDesignsFileBytes = 64u << 20;
constexpr int kLookupBatch = 1000;                // LookupDesignsRequest allows 10000
constexpr int kListPageSize = 1000;               // ListEvaluationsRequest maximum
constexpr int kMaxReceiveBytes = 64 << 20;

std::string Lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string Trim(std::string_view s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return std::string(s.substr(b, e - b));
}

std::string Printf(const char* format, ...) __attribute__((format(printf, 1, 2)));
std::string Printf(const char* format, ...) {
  char buf[512];
  va_list ap;
  va_start(ap, format);
  std::vsnprintf(buf, sizeof(buf), format, ap);
  va_end(ap);
  return buf;
}

// Left- / right-aligned in `width` columns (never cut).
std::string PadRight(std::string s, size_t width) {
  if (s.size() < width) s.append(width - s.size(), ' ');
  return s;
}
std::string PadLeft(std::string s, size_t width) {
  if (s.size() < width) s.insert(0, width - s.size(), ' ');
  return s;
}

std::string Sig4(double v) { return Printf("%.4g", v); }

// The enum name without its prefix ("STUDY_STATE_RUNNING" -> "RUNNING"), or
// the number for a value this build does not know.
std::string StripPrefix(const std::string& name, std::string_view prefix, int value) {
  if (name.empty()) return std::to_string(value);
  if (name.compare(0, prefix.size(), prefix) == 0) return name.substr(prefix.size());
  return name;
}

std::array<double, engine::kNumDesignVariables> DesignArray(const v1::DesignVariables& d) {
  return {d.mot_tor(), d.mot_spd(), d.motorp(), d.vdscale(), d.sscale(), d.bat_num(), d.bat_ah(), d.i0()};
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

std::string OneLine(std::string s) {
  for (char& c : s) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return s;
}

std::string FormatUnixTime(double unix_s) {
  if (!(unix_s > 0) || !std::isfinite(unix_s)) return "-";
  const std::time_t t = static_cast<std::time_t>(unix_s);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%d %H:%MZ", &tm);
  return buf;
}

// A constraint value: 4 significant digits; the converter sends 1e300 for an
// unreachable one (e.g. a 0-50 mph time when 50 mph is never reached).
std::string ConstraintNumber(double v) { return std::abs(v) >= 1e299 ? "unreachable" : Sig4(v); }

StatusOr<std::string> ReadFile(const std::string& path, size_t max_bytes, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return InvalidArgumentError(what + ": cannot read '" + path + "': " + std::strerror(errno));
  std::string text;
  char buf[1 << 16];
  while (in.read(buf, sizeof(buf)) || in.gcount() > 0) {
    text.append(buf, static_cast<size_t>(in.gcount()));
    if (text.size() > max_bytes) {
      return InvalidArgumentError(what + ": '" + path + "' is larger than " + std::to_string(max_bytes) + " bytes");
    }
  }
  if (in.bad()) return InvalidArgumentError(what + ": error reading '" + path + "'");
  return text;
}

// ---------------------------------------------------------------------------
// The command table.

struct CommandInfo {
  const char* name;
  std::vector<cli::FlagSpec> flags;
  int min_positional;
  int max_positional;
  const char* positional_name;  // for messages: "SPEC.json", "ID", "FILE"
};

const std::vector<CommandInfo>& Commands() {
  static const std::vector<CommandInfo> kCommands = {
      {"submit", {{"request-id"}, {"watch", false}}, 1, 1, "SPEC.json"},
      {"status", {}, 1, 1, "ID"},
      {"list", {{"state"}, {"page-size"}, {"all", false}, {"page-token"}}, 0, 0, ""},
      {"watch", {}, 1, 1, "ID"},
      {"cancel", {}, 1, 1, "ID"},
      {"evaluate",
       {{"design"}, {"cycle", true, true}, {"soc-step"}, {"controls"}, {"beta"}, {"trajectory"}},
       0,
       0,
       ""},
      {"lookup",
       {{"design", true, true}, {"designs-file"}, {"cycle", true, true}, {"soc-step"}, {"controls"}, {"beta"}},
       0,
       0,
       ""},
      {"export", {{"csv", false}, {"out"}}, 1, 1, "ID"},
      {"cycles", {}, 0, 0, ""},
      {"upload-cycle", {{"name"}}, 1, 1, "FILE"},
  };
  return kCommands;
}

const std::vector<cli::FlagSpec>& GlobalFlags() {
  static const std::vector<cli::FlagSpec> kGlobal = {{"server"}, {"json", false}, {"timeout"}, {"help", false}};
  return kGlobal;
}

const cli::FlagSpec* FindGlobal(const std::string& name) {
  for (const cli::FlagSpec& f : GlobalFlags()) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

}  // namespace

// ---------------------------------------------------------------------------
// Errors and exit codes

int ExitCodeForStatus(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK: return kExitOk;
    case grpc::StatusCode::UNAVAILABLE:
    case grpc::StatusCode::DEADLINE_EXCEEDED: return kExitUnreachable;
    default: return kExitServerError;
  }
}

std::string GrpcCodeName(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK: return "OK";
    case grpc::StatusCode::CANCELLED: return "CANCELLED";
    case grpc::StatusCode::UNKNOWN: return "UNKNOWN";
    case grpc::StatusCode::INVALID_ARGUMENT: return "INVALID_ARGUMENT";
    case grpc::StatusCode::DEADLINE_EXCEEDED: return "DEADLINE_EXCEEDED";
    case grpc::StatusCode::NOT_FOUND: return "NOT_FOUND";
    case grpc::StatusCode::ALREADY_EXISTS: return "ALREADY_EXISTS";
    case grpc::StatusCode::PERMISSION_DENIED: return "PERMISSION_DENIED";
    case grpc::StatusCode::RESOURCE_EXHAUSTED: return "RESOURCE_EXHAUSTED";
    case grpc::StatusCode::FAILED_PRECONDITION: return "FAILED_PRECONDITION";
    case grpc::StatusCode::ABORTED: return "ABORTED";
    case grpc::StatusCode::OUT_OF_RANGE: return "OUT_OF_RANGE";
    case grpc::StatusCode::UNIMPLEMENTED: return "UNIMPLEMENTED";
    case grpc::StatusCode::INTERNAL: return "INTERNAL";
    case grpc::StatusCode::UNAVAILABLE: return "UNAVAILABLE";
    case grpc::StatusCode::DATA_LOSS: return "DATA_LOSS";
    case grpc::StatusCode::UNAUTHENTICATED: return "UNAUTHENTICATED";
    default: break;
  }
  return "CODE_" + std::to_string(static_cast<int>(code));
}

std::string FormatRpcError(const grpc::Status& status) {
  std::string out = "hevsize: " + GrpcCodeName(status.error_code());
  if (!status.error_message().empty()) out += ": " + OneLine(status.error_message());
  return out;
}

bool IsRetryableCode(grpc::StatusCode code) {
  return code == grpc::StatusCode::UNAVAILABLE || code == grpc::StatusCode::DEADLINE_EXCEEDED;
}

// ---------------------------------------------------------------------------
// Command line

StatusOr<Invocation> ParseInvocation(const std::vector<std::string>& args, const char* env_server) {
  Invocation inv;
  // Global flags before the command; the first other token is the command.
  std::vector<std::string> merged;
  size_t i = 0;
  for (; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "-h") {
      inv.help = true;
      continue;
    }
    if (a.size() >= 3 && a.rfind("--", 0) == 0) {
      std::string name = a.substr(2);
      const bool has_inline = name.find('=') != std::string::npos;
      if (has_inline) name = name.substr(0, name.find('='));
      const cli::FlagSpec* spec = FindGlobal(name);
      if (spec == nullptr) {
        return InvalidArgumentError("unknown flag --" + name + " before the command (command flags follow it)");
      }
      merged.push_back(a);
      if (spec->takes_value && !has_inline) {
        if (i + 1 >= args.size()) return InvalidArgumentError("flag --" + name + " needs a value");
        merged.push_back(args[++i]);
      }
      continue;
    }
    inv.command = a;
    ++i;
    break;
  }
  if (inv.command == "help") {
    inv.help = true;
    inv.command.clear();
  }
  const CommandInfo* info = nullptr;
  for (const CommandInfo& c : Commands()) {
    if (c.name == inv.command) info = &c;
  }
  if (!inv.command.empty() && info == nullptr) return InvalidArgumentError("unknown command '" + inv.command + "'");

  std::vector<cli::FlagSpec> specs = GlobalFlags();
  if (info != nullptr) specs.insert(specs.end(), info->flags.begin(), info->flags.end());
  for (; i < args.size(); ++i) {
    if (args[i] == "-h") {
      inv.help = true;
    } else {
      merged.push_back(args[i]);
    }
  }
  auto flags = cli::ParseFlags(merged, specs);
  if (!flags.ok()) {
    return InvalidArgumentError((inv.command.empty() ? "" : inv.command + ": ") + flags.status().message());
  }
  inv.flags = std::move(*flags);
  if (inv.flags.Has("help")) inv.help = true;
  if (inv.help) return inv;
  if (info == nullptr) return InvalidArgumentError("missing COMMAND");

  const int n = static_cast<int>(inv.flags.positional().size());
  if (n < info->min_positional) {
    return InvalidArgumentError(inv.command + ": missing " + info->positional_name);
  }
  if (n > info->max_positional) {
    return InvalidArgumentError(inv.command + ": unexpected argument '" +
                                inv.flags.positional()[static_cast<size_t>(info->max_positional)] + "'");
  }
  for (const std::string& p : inv.flags.positional()) {
    if (p.empty()) return InvalidArgumentError(inv.command + ": " + info->positional_name + " is empty");
  }

  inv.json = inv.flags.Has("json");
  if (inv.flags.Has("server")) {
    inv.server = inv.flags.Get("server");
  } else if (env_server != nullptr && env_server[0] != '\0') {
    inv.server = env_server;
  }
  if (inv.server.empty()) return InvalidArgumentError("--server is empty");
  auto timeout = inv.flags.GetDouble("timeout", kDefaultTimeoutS);
  if (!timeout.ok()) return timeout.status();
  if (!(*timeout > 0) || *timeout > 86400) {
    return InvalidArgumentError("--timeout = " + inv.flags.Get("timeout") + " is outside (0, 86400] seconds");
  }
  inv.timeout_s = *timeout;
  return inv;
}

// ---------------------------------------------------------------------------
// Inputs

StatusOr<v1::DesignVariables> ParseDesign(std::string_view text) {
  HEVSIZE_ASSIGN_OR_RETURN(const engine::DesignVariables d, engine::ParseDesignArgument(std::string(text)));
  return server::DesignToProto(d);
}

StatusOr<std::vector<v1::DesignVariables>> ParseDesignList(const std::vector<std::string>& design_flags,
                                                           std::string_view file_text, std::string_view file_name) {
  std::vector<v1::DesignVariables> out;
  for (const std::string& t : design_flags) {
    auto d = ParseDesign(t);
    if (!d.ok()) return InvalidArgumentError("--design '" + t + "': " + d.status().message());
    out.push_back(*d);
  }
  size_t line_no = 0;
  size_t pos = 0;
  while (pos < file_text.size()) {
    size_t end = file_text.find('\n', pos);
    if (end == std::string_view::npos) end = file_text.size();
    ++line_no;
    const std::string line = Trim(file_text.substr(pos, end - pos));
    pos = end + 1;
    if (line.empty() || line[0] == '#') continue;
    auto d = ParseDesign(line);
    if (!d.ok()) {
      return InvalidArgumentError(std::string(file_name) + ":" + std::to_string(line_no) + ": " + d.status().message());
    }
    out.push_back(*d);
  }
  if (out.empty()) return InvalidArgumentError("no design given (--design SPEC or --designs-file FILE)");
  return out;
}

StatusOr<std::vector<v1::CycleRef>> ParseCycleFlags(const std::vector<std::string>& values) {
  std::vector<v1::CycleRef> out;
  for (const std::string& v : values) {
    std::string name = v;
    double weight = 1;
    if (const size_t colon = v.rfind(':'); colon != std::string::npos) {
      name = v.substr(0, colon);
      const std::string w = v.substr(colon + 1);
      const auto r = std::from_chars(w.data(), w.data() + w.size(), weight);
      if (w.empty() || r.ec != std::errc() || r.ptr != w.data() + w.size() || !std::isfinite(weight) ||
          !(weight > 0)) {
        return InvalidArgumentError("--cycle '" + v + "': the weight '" + w + "' is not a positive number");
      }
    }
    const Status s = server::ValidateCycleName(name, "--cycle");
    if (!s.ok()) return s;
    v1::CycleRef ref;
    ref.set_name(name);
    ref.set_weight(weight);
    out.push_back(ref);
  }
  return out;
}

StatusOr<v1::StudyState> ParseStudyState(std::string_view text) {
  const std::string t = Lower(text);
  if (t == "queued") return v1::STUDY_STATE_QUEUED;
  if (t == "running") return v1::STUDY_STATE_RUNNING;
  if (t == "succeeded") return v1::STUDY_STATE_SUCCEEDED;
  if (t == "failed") return v1::STUDY_STATE_FAILED;
  if (t == "cancelled") return v1::STUDY_STATE_CANCELLED;
  return InvalidArgumentError("--state = '" + std::string(text) +
                              "' is not one of queued, running, succeeded, failed, cancelled");
}

std::string DeriveCycleName(std::string_view path) {
  const size_t slash = path.find_last_of('/');
  std::string_view base = slash == std::string_view::npos ? path : path.substr(slash + 1);
  if (const size_t dot = base.rfind('.'); dot != std::string_view::npos && dot > 0) base = base.substr(0, dot);
  std::string name = Lower(base);
  for (char& c : name) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-')) c = '_';
  }
  if (name.size() > 64) name.resize(64);
  return name.empty() ? "cycle" : name;
}

std::string GenerateRequestId() {
  std::array<unsigned char, 16> bytes{};
  bool ok = false;
  if (std::FILE* f = std::fopen("/dev/urandom", "rb"); f != nullptr) {
    ok = std::fread(bytes.data(), 1, bytes.size(), f) == bytes.size();
    std::fclose(f);
  }
  if (!ok) {
    std::random_device rd;
    for (unsigned char& b : bytes) b = static_cast<unsigned char>(rd());
  }
  bytes[6] = static_cast<unsigned char>((bytes[6] & 0x0f) | 0x40);  // version 4
  bytes[8] = static_cast<unsigned char>((bytes[8] & 0x3f) | 0x80);  // RFC 4122 variant
  static const char kHex[] = "0123456789abcdef";
  std::string out;
  for (size_t i = 0; i < bytes.size(); ++i) {
    if (i == 4 || i == 6 || i == 8 || i == 10) out += '-';
    out += kHex[bytes[i] >> 4];
    out += kHex[bytes[i] & 0xf];
  }
  return out;
}

Status CheckSpecForService(const engine::StudySpec& spec, std::string_view source, std::vector<std::string>* warnings) {
  const std::string src(source);
  for (size_t i = 0; i < spec.cycles.size(); ++i) {
    const std::string& c = spec.cycles[i].cycle;
    if (!server::ValidateCycleName(c, "cycle").ok()) {
      return InvalidArgumentError(src + ": cycles[" + std::to_string(i) + "].cycle = '" + c +
                                  "' is not a stored cycle name ([a-z0-9_-]{1,64}); upload the file first "
                                  "(hevsize upload-cycle " +
                                  c + ") and refer to it as \"" + DeriveCycleName(c) + "\"");
    }
  }
  const engine::StudySpec d;
  auto warn = [&](bool differs, const std::string& key, const std::string& value, const std::string& fallback) {
    if (differs && warnings != nullptr) {
      warnings->push_back(src + ": " + key + " = " + value +
                          " is not carried by the service API; the server uses its default " + fallback);
    }
  };
  warn(spec.lhs.iterations != d.lhs.iterations, "doe.lhs_iterations", std::to_string(spec.lhs.iterations),
       std::to_string(d.lhs.iterations));
  warn(spec.lhs.phi_p != d.lhs.phi_p, "doe.phi_p", std::to_string(spec.lhs.phi_p), std::to_string(d.lhs.phi_p));
  warn(spec.xtol != d.xtol, "optimizer.xtol", ShortestDouble(spec.xtol), ShortestDouble(d.xtol));
  warn(spec.ftol != d.ftol, "optimizer.ftol", ShortestDouble(spec.ftol), ShortestDouble(d.ftol));
  warn(spec.fd_step != d.fd_step, "optimizer.fd_step", ShortestDouble(spec.fd_step), ShortestDouble(d.fd_step));
  warn(spec.central_differences != d.central_differences, "optimizer.differences",
       spec.central_differences ? "central" : "forward", d.central_differences ? "central" : "forward");
  warn(spec.penalty != d.penalty, "optimizer.penalty", ShortestDouble(spec.penalty), ShortestDouble(d.penalty));
  warn(spec.dp.boundary != d.dp.boundary, "dp.boundary", engine::DpBoundaryMethodName(spec.dp.boundary),
       engine::DpBoundaryMethodName(d.dp.boundary));
  return OkStatus();
}

// ---------------------------------------------------------------------------
// Output formatting

std::string FormatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--";
  const long long t = std::llround(seconds);
  if (t < 60) return std::to_string(t) + "s";
  if (t < 3600) return Printf("%lldm%02llds", t / 60, t % 60);
  return Printf("%lldh%02lldm", t / 3600, (t % 3600) / 60);
}

std::string StateName(v1::StudyState s) { return StripPrefix(v1::StudyState_Name(s), "STUDY_STATE_", s); }
std::string PhaseName(v1::StudyPhase p) { return StripPrefix(v1::StudyPhase_Name(p), "STUDY_PHASE_", p); }
std::string EvaluationStatusName(v1::EvaluationStatus s) {
  return StripPrefix(v1::EvaluationStatus_Name(s), "EVALUATION_STATUS_", s);
}

namespace {

// "baseline", "DOE", "optimizer 3", "final check", or "" when unknown.
std::string PhaseLabel(const v1::StudyProgress& p) {
  switch (p.phase()) {
    case v1::STUDY_PHASE_BASELINE: return "baseline";
    case v1::STUDY_PHASE_DOE: return "DOE";
    case v1::STUDY_PHASE_OPTIMIZER: return "optimizer " + std::to_string(p.iteration());
    case v1::STUDY_PHASE_FINAL_CHECK: return "final check";
    default: return "starting";
  }
}

bool IsFinished(v1::StudyState s) {
  return s == v1::STUDY_STATE_SUCCEEDED || s == v1::STUDY_STATE_FAILED || s == v1::STUDY_STATE_CANCELLED;
}

}  // namespace

std::string FormatProgressLine(const v1::StudyProgress& p, v1::StudyState state) {
  constexpr int kBarWidth = 16;
  if (state == v1::STUDY_STATE_QUEUED) return "queued";
  const std::string label = IsFinished(state) ? StateName(state) : PhaseLabel(p);
  const int done = std::max(0, p.done());
  const int planned = std::max(0, p.planned());
  int filled = 0;
  if (planned > 0) {
    filled = static_cast<int>(std::lround(static_cast<double>(kBarWidth) * std::min(done, planned) / planned));
  } else if (IsFinished(state)) {
    filled = kBarWidth;
  }
  std::string line = PadRight(label, 12) + "[" + std::string(static_cast<size_t>(filled), '#') +
                     std::string(static_cast<size_t>(kBarWidth - filled), '-') + "] " +
                     PadLeft(std::to_string(done), 4) + "/" + PadRight(std::to_string(planned), 4);
  line += p.has_best() ? "  best " + FixedDouble(p.best_l_per_100km(), 3) + " L/100km" : "  best --";
  if (IsFinished(state)) {
    line += "  in " + FormatDuration(p.elapsed_s());
  } else {
    line += "  ETA " + (done > 0 ? FormatDuration(p.remaining_s()) : std::string("--"));
  }
  return line;
}

std::string CompactDesign(const v1::DesignVariables& d) {
  const auto v = DesignArray(d);
  std::string out;
  for (int i = 0; i < engine::kNumDesignVariables; ++i) {
    if (i > 0) out += ',';
    out += std::string(engine::DesignVariableInfos()[static_cast<size_t>(i)].name) + "=" + Sig4(v[static_cast<size_t>(i)]);
  }
  return out;
}

std::string ComparisonTable(const v1::Study& study) {
  const v1::DesignEvaluation& b = study.baseline();
  const v1::DesignEvaluation& o = study.optimum();
  auto row = [](const std::string& label, const std::string& x, const std::string& y) {
    return "  " + PadRight(label, 18) + PadLeft(x, 12) + PadLeft(y, 12) + "\n";
  };
  auto fuel = [](const v1::DesignEvaluation& e, bool litres) {
    if (e.status() != v1::EVALUATION_STATUS_OPTIMAL) return EvaluationStatusName(e.status());
    return litres ? FixedDouble(e.l_per_100km(), 3) : FixedDouble(e.fuel_g(), 1);
  };
  std::string out = "Table 3 (baseline vs optimum)\n";
  out += row("", "baseline", "optimum");
  const auto bv = DesignArray(b.design());
  const auto ov = DesignArray(o.design());
  for (size_t i = 0; i < bv.size(); ++i) {
    out += row(engine::DesignVariableInfos()[i].name, FixedDouble(bv[i], 3), FixedDouble(ov[i], 3));
  }
  out += row("fuel [g]", fuel(b, false), fuel(o, false));
  out += row("fuel [L/100 km]", fuel(b, true), fuel(o, true));
  const bool both = b.status() == v1::EVALUATION_STATUS_OPTIMAL && o.status() == v1::EVALUATION_STATUS_OPTIMAL;
  out += row("improvement [%]", "", both ? FixedDouble(study.improvement_percent(), 2) : "--");
  return out;
}

std::string StudyStatusText(const v1::Study& study) {
  const v1::StudyProgress& p = study.progress();
  auto line = [](const std::string& label, const std::string& value) { return PadRight(label, 13) + value + "\n"; };
  std::string out;
  out += line("study", study.id() + (study.spec().name().empty() ? "" : "  (" + study.spec().name() + ")"));
  out += line("state", StateName(study.state()));
  if (study.state() != v1::STUDY_STATE_QUEUED) {
    std::string phase = PhaseName(p.phase());
    if (p.phase() == v1::STUDY_PHASE_OPTIMIZER || p.iteration() > 0) {
      phase += ", iteration " + std::to_string(p.iteration());
    }
    out += line("phase", phase);
  }
  out += line("evaluations", std::to_string(p.done()) + " done of " + std::to_string(p.planned()) + " planned (" +
                                 std::to_string(p.cache_hits()) + " cache hits, " + std::to_string(p.computed()) +
                                 " computed, " + std::to_string(p.infeasible()) + " infeasible, " +
                                 std::to_string(p.failed()) + " failed)");
  if (p.has_best()) {
    out += line("best", FixedDouble(p.best_l_per_100km(), 3) + " L/100 km  " + CompactDesign(p.best_design()));
  } else {
    out += line("best", "-- (no feasible design yet)");
  }
  out += line("elapsed", FormatDuration(p.elapsed_s()));
  if (!IsFinished(study.state())) {
    out += line("ETA", p.done() > 0 ? FormatDuration(p.remaining_s()) : "--");
  }
  out += line("created", FormatUnixTime(study.created_unix_s()));
  if (study.finished_unix_s() > 0) out += line("finished", FormatUnixTime(study.finished_unix_s()));
  if (!study.termination().empty()) out += line("termination", study.termination());
  if (!study.message().empty()) out += line("message", OneLine(study.message()));
  if (IsFinished(study.state()) && study.has_baseline() && study.has_optimum()) {
    out += "\n" + ComparisonTable(study);
  }
  return out;
}

std::string EvaluationText(const v1::DesignEvaluation& e) {
  auto line = [](const std::string& label, const std::string& value) { return PadRight(label, 13) + value + "\n"; };
  std::string out;
  out += line("design", CompactDesign(e.design()));
  out += line("status", EvaluationStatusName(e.status()));
  if (e.status() == v1::EVALUATION_STATUS_OPTIMAL) {
    out += line("fuel", FixedDouble(e.l_per_100km(), 3) + " L/100 km, " + FixedDouble(e.fuel_g(), 1) + " g");
  }
  if (!e.message().empty()) out += line("message", OneLine(e.message()));
  if (e.constraints_size() > 0) {
    out += "constraints  (value / bound)\n";
    for (const v1::ConstraintValue& c : e.constraints()) {
      const std::string name = c.name() + " [" + (c.unit().empty() ? "-" : c.unit()) + "]";
      out += "  " + PadRight(name, 26) + PadRight(ConstraintNumber(c.value()) + " / " + Sig4(c.bound()), 22) +
             (c.ok() ? "ok" : "VIOLATED") + "\n";
    }
  }
  out += line("cache hit", e.cache_hit() ? "yes" : "no");
  out += line("compute", FixedDouble(e.compute_s(), 3) + " s");
  if (!e.key().empty()) out += line("key", e.key());
  return out;
}

std::string EvaluationsCsvHeader() {
  std::string h = "key,status";
  for (const engine::DesignVariableInfo& info : engine::DesignVariableInfos()) h += std::string(",") + info.name;
  h += ",l_per_100km,fuel_g,cache_hit,compute_s,message\n";
  return h;
}

std::string EvaluationCsvRow(const v1::DesignEvaluation& e) {
  // Appends only: GCC 12 warns falsely (-Wrestrict) on "," + std::string&&.
  std::string row = CsvField(e.key());
  auto field = [&row](const std::string& f) {
    row += ',';
    row += f;
  };
  field(EvaluationStatusName(e.status()));
  for (double v : DesignArray(e.design())) field(ShortestDouble(v));
  const bool optimal = e.status() == v1::EVALUATION_STATUS_OPTIMAL;
  field(optimal ? ShortestDouble(e.l_per_100km()) : "");
  field(optimal ? ShortestDouble(e.fuel_g()) : "");
  field(e.cache_hit() ? "true" : "false");
  field(ShortestDouble(e.compute_s()));
  field(CsvField(e.message()));
  row += '\n';
  return row;
}

std::string EvaluationsToCsv(const google::protobuf::RepeatedPtrField<v1::DesignEvaluation>& evaluations) {
  std::string out = EvaluationsCsvHeader();
  for (const v1::DesignEvaluation& e : evaluations) out += EvaluationCsvRow(e);
  return out;
}

std::string TrajectoryCsv(const v1::DesignEvaluation& e) {
  std::string out =
      "time_s,speed_mps,gear,soc,engine_speed_rad_s,engine_torque_nm,motor_torque_nm,brake_torque_nm,"
      "battery_power_w,battery_current_a,fuel_rate_g_s\n";
  for (const v1::TrajectoryPoint& t : e.trajectory()) {
    out += ShortestDouble(t.time_s()) + "," + ShortestDouble(t.speed_mps()) + "," + std::to_string(t.gear()) + "," +
           ShortestDouble(t.soc()) + "," + ShortestDouble(t.engine_speed_rad_s()) + "," +
           ShortestDouble(t.engine_torque_nm()) + "," + ShortestDouble(t.motor_torque_nm()) + "," +
           ShortestDouble(t.brake_torque_nm()) + "," + ShortestDouble(t.battery_power_w()) + "," +
           ShortestDouble(t.battery_current_a()) + "," + ShortestDouble(t.fuel_rate_g_s()) + "\n";
  }
  return out;
}

std::string CyclesTable(const v1::ListCyclesResponse& r) {
  size_t name_width = 4;
  for (const v1::Cycle& c : r.cycles()) name_width = std::max(name_width, c.name().size());
  std::string out = PadRight("NAME", name_width) + "  " + PadRight("SOURCE", 9) + PadLeft("SAMPLES", 8) +
                    PadLeft("DURATION", 10) + PadLeft("DIST km", 9) + PadLeft("MAX km/h", 10) +
                    PadLeft("MEAN km/h", 11) + "\n";
  for (const v1::Cycle& c : r.cycles()) {
    out += PadRight(c.name(), name_width) + "  " + PadRight(c.source(), 9) + PadLeft(std::to_string(c.samples()), 8) +
           PadLeft(FormatDuration(c.duration_s()), 10) + PadLeft(FixedDouble(c.distance_km(), 3), 9) +
           PadLeft(FixedDouble(c.max_speed_kmh(), 1), 10) + PadLeft(FixedDouble(c.mean_speed_kmh(), 2), 11) + "\n";
  }
  return out;
}

std::string StudiesTable(const std::vector<v1::Study>& studies) {
  size_t id_width = 2;
  for (const v1::Study& s : studies) id_width = std::max(id_width, s.id().size());
  std::string out = PadRight("ID", id_width) + "  " + PadRight("STATE", 10) + PadRight("PHASE", 12) +
                    PadLeft("DONE/PLANNED", 12) + PadLeft("BEST L/100km", 14) + "  " + PadRight("CREATED", 18) +
                    "NAME\n";
  for (const v1::Study& s : studies) {
    const v1::StudyProgress& p = s.progress();
    const std::string phase = s.state() == v1::STUDY_STATE_QUEUED ? "-" : PhaseName(p.phase());
    out += PadRight(s.id(), id_width) + "  " + PadRight(StateName(s.state()), 10) + PadRight(phase, 12) +
           PadLeft(std::to_string(p.done()) + "/" + std::to_string(p.planned()), 12) +
           PadLeft(p.has_best() ? FixedDouble(p.best_l_per_100km(), 3) : "--", 14) + "  " +
           PadRight(FormatUnixTime(s.created_unix_s()), 18) + s.spec().name() + "\n";
  }
  return out;
}

std::string ToJson(const google::protobuf::Message& m, bool pretty) {
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = pretty;
  options.always_print_primitive_fields = true;
  options.preserve_proto_field_names = true;
  std::string out;
  const auto status = google::protobuf::util::MessageToJsonString(m, &out, options);
  HEVSIZE_CHECK(status.ok()) << "MessageToJsonString: " << status.ToString();
  while (!out.empty() && out.back() == '\n') out.pop_back();
  return out;
}

// ---------------------------------------------------------------------------
// Watch

namespace {

bool IsReconnectableCode(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK:  // the stream ended without TYPE_FINISHED: dropped
    case grpc::StatusCode::UNAVAILABLE:
    case grpc::StatusCode::CANCELLED:
    case grpc::StatusCode::ABORTED:
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
    case grpc::StatusCode::DEADLINE_EXCEEDED: return true;
    default: return false;
  }
}

}  // namespace

WatchOutcome RunWatchLoop(const WatchAttempt& attempt, const WatchPolicy& policy,
                          const std::function<void(const v1::StudyEvent&)>& on_event,
                          const std::function<double()>& now_s, const std::function<void(double)>& sleep_s,
                          const WatchReconnectNotice& on_reconnect) {
  WatchOutcome o;
  double last_progress_s = now_s();
  double backoff_s = policy.initial_backoff_s;
  const auto filter = [&](const v1::StudyEvent& ev) {
    if (o.finished || ev.sequence() <= o.last_sequence) return;
    o.last_sequence = ev.sequence();
    last_progress_s = now_s();
    backoff_s = policy.initial_backoff_s;
    on_event(ev);
    if (ev.type() == v1::StudyEvent::TYPE_FINISHED) {
      o.finished = true;
      o.state = ev.state();
    }
  };
  while (true) {
    ++o.attempts;
    grpc::Status s = attempt(o.last_sequence, filter);
    if (o.finished) {
      o.error = grpc::Status::OK;
      return o;
    }
    if (!IsReconnectableCode(s.error_code())) {
      o.error = s;
      return o;
    }
    if (s.ok()) s = grpc::Status(grpc::StatusCode::UNAVAILABLE, "the event stream ended before the study finished");
    const double quiet_s = now_s() - last_progress_s;
    if (quiet_s >= policy.give_up_s) {
      o.error = s;
      o.gave_up = true;
      return o;
    }
    const double wait_s = std::min(backoff_s, policy.give_up_s - quiet_s);
    if (on_reconnect) on_reconnect(s, o.last_sequence, wait_s);
    sleep_s(wait_s);
    backoff_s = std::min(backoff_s * 2, policy.max_backoff_s);
  }
}

// ---------------------------------------------------------------------------
// Running

namespace {

void SleepSeconds(double s) {
  if (s > 0) std::this_thread::sleep_for(std::chrono::duration<double>(s));
}

double MonotonicSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// The progress display of `watch` on stderr: one line redrawn with '\r' on a
// terminal (a phase change keeps the previous line), plain lines otherwise
// (phases, optimizer steps, the end, every 25th evaluation).
class ProgressPrinter {
 public:
  ProgressPrinter(std::ostream& err, bool tty) : err_(err), tty_(tty) {}

  void Event(const v1::StudyEvent& ev) {
    const v1::StudyState state =
        ev.type() == v1::StudyEvent::TYPE_FINISHED ? ev.state() : v1::STUDY_STATE_RUNNING;
    const std::string line = FormatProgressLine(ev.progress(), state);
    if (!tty_) {
      // A log, not an animation: phases, optimizer steps, the end, and every
      // 25th evaluation.
      if (ev.type() == v1::StudyEvent::TYPE_EVALUATION && ev.progress().done() % 25 != 0) return;
      err_ << line;
      if (ev.type() != v1::StudyEvent::TYPE_EVALUATION && !ev.message().empty()) err_ << "  " << OneLine(ev.message());
      err_ << "\n" << std::flush;
      return;
    }
    if (ev.type() == v1::StudyEvent::TYPE_PHASE) EndLine();
    err_ << "\r" << line;
    if (line.size() < drawn_) err_ << std::string(drawn_ - line.size(), ' ');
    err_ << std::flush;
    drawn_ = line.size();
    open_ = true;
  }

  // A line that stays (a reconnect notice), below the current bar.
  void Note(const std::string& text) {
    EndLine();
    err_ << text << "\n" << std::flush;
  }

  void EndLine() {
    if (open_) err_ << "\n" << std::flush;
    open_ = false;
    drawn_ = 0;
  }

 private:
  std::ostream& err_;
  const bool tty_;
  size_t drawn_ = 0;
  bool open_ = false;
};

class Session {
 public:
  Session(const Invocation& inv, v1::SizingService::StubInterface& stub, std::ostream& out, std::ostream& err,
          bool err_is_tty)
      : inv_(inv), stub_(stub), out_(out), err_(err), tty_(err_is_tty) {}

  int Run() {
    const std::string& c = inv_.command;
    if (c == "submit") return Submit();
    if (c == "status") return StatusCommand();
    if (c == "list") return List();
    if (c == "watch") return Watch(Arg(0));
    if (c == "cancel") return Cancel();
    if (c == "evaluate") return Evaluate();
    if (c == "lookup") return Lookup();
    if (c == "export") return Export();
    if (c == "cycles") return Cycles();
    if (c == "upload-cycle") return UploadCycle();
    return BadInput(InvalidArgumentError("unknown command '" + c + "'"));
  }

 private:
  const std::string& Arg(size_t i) const { return inv_.flags.positional()[i]; }

  int BadInput(const Status& s) {
    err_ << "hevsize: " << OneLine(s.message()) << "\n";
    return kExitBadInput;
  }

  int Fail(const grpc::Status& s) {
    err_ << FormatRpcError(s);
    if (IsRetryableCode(s.error_code())) {
      err_ << " [server " << inv_.server << ", " << tries_ << (tries_ == 1 ? " try" : " tries");
      if (s.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED) {
        err_ << " of " << ShortestDouble(inv_.timeout_s) << " s each; a fresh DP run may need a longer --timeout";
      }
      err_ << "]";
    }
    err_ << "\n";
    return ExitCodeForStatus(s.error_code());
  }

  // A unary call with the deadline per try and the retries on UNAVAILABLE /
  // DEADLINE_EXCEEDED.
  template <typename Request, typename Response>
  grpc::Status Call(grpc::Status (v1::SizingService::StubInterface::*method)(grpc::ClientContext*, const Request&,
                                                                             Response*),
                    const Request& request, Response* response) {
    for (int attempt = 1;; ++attempt) {
      grpc::ClientContext context;
      context.set_deadline(std::chrono::system_clock::now() +
                           std::chrono::duration_cast<std::chrono::system_clock::duration>(
                               std::chrono::duration<double>(inv_.timeout_s)));
      response->Clear();
      const grpc::Status s = (stub_.*method)(&context, request, response);
      tries_ = attempt;
      if (s.ok() || !IsRetryableCode(s.error_code()) || attempt >= kUnaryTries) return s;
      SleepSeconds(kRetryDelaysS[static_cast<size_t>(attempt - 1)]);
    }
  }

  void PrintJson(const google::protobuf::Message& m) { out_ << ToJson(m) << "\n"; }

  StatusOr<v1::DpSettings> DpFlags() {
    v1::DpSettings dp;
    HEVSIZE_ASSIGN_OR_RETURN(const double soc_step, inv_.flags.GetDouble("soc-step", 0));
    HEVSIZE_ASSIGN_OR_RETURN(const int controls, inv_.flags.GetInt("controls", 0, 2, 1001));
    if (inv_.flags.Has("soc-step") && !(soc_step > 0 && soc_step <= 0.1)) {
      return InvalidArgumentError("--soc-step = " + inv_.flags.Get("soc-step") + " is outside (0, 0.1]");
    }
    dp.set_soc_step(soc_step);
    dp.set_torque_controls(controls);
    if (inv_.flags.Has("beta")) {
      HEVSIZE_ASSIGN_OR_RETURN(const double beta, inv_.flags.GetDouble("beta", 0));
      if (!(beta >= 0 && beta <= 1000)) {
        return InvalidArgumentError("--beta = " + inv_.flags.Get("beta") + " is outside [0, 1000] g");
      }
      dp.set_shift_penalty_g(beta);
    }
    return dp;
  }

  int Submit() {
    const std::string& path = Arg(0);
    auto text = ReadFile(path, kMaxDesignsFileBytes, "submit");
    if (!text.ok()) return BadInput(text.status());
    auto spec = engine::ParseStudySpec(*text, path);
    if (!spec.ok()) {
      const std::string& m = spec.status().message();
      return BadInput(InvalidArgumentError(m.rfind(path, 0) == 0 ? m : path + ": " + m));
    }
    std::vector<std::string> warnings;
    if (Status s = CheckSpecForService(*spec, path, &warnings); !s.ok()) return BadInput(s);
    for (const std::string& w : warnings) err_ << "hevsize: warning: " << w << "\n";

    v1::SubmitStudyRequest request;
    request.set_request_id(inv_.flags.Has("request-id") ? inv_.flags.Get("request-id") : GenerateRequestId());
    if (request.request_id().empty() || request.request_id().size() > kMaxRequestIdChars) {
      return BadInput(InvalidArgumentError("--request-id must have 1 to " + std::to_string(kMaxRequestIdChars) +
                                           " characters"));
    }
    *request.mutable_spec() = server::StudySpecToProto(*spec);
    v1::Study study;
    if (grpc::Status s = Call(&v1::SizingService::StubInterface::SubmitStudy, request, &study); !s.ok()) {
      return Fail(s);
    }
    if (inv_.flags.Has("watch")) {
      if (!inv_.json) out_ << study.id() << "\n" << std::flush;
      return Watch(study.id());
    }
    if (inv_.json) {
      PrintJson(study);
    } else {
      out_ << study.id() << "\n";
    }
    return kExitOk;
  }

  int StatusCommand() {
    v1::GetStudyRequest request;
    request.set_id(Arg(0));
    v1::Study study;
    if (grpc::Status s = Call(&v1::SizingService::StubInterface::GetStudy, request, &study); !s.ok()) return Fail(s);
    if (inv_.json) {
      PrintJson(study);
    } else {
      out_ << StudyStatusText(study);
    }
    return kExitOk;
  }

  int List() {
    v1::ListStudiesRequest request;
    if (inv_.flags.Has("state")) {
      auto state = ParseStudyState(inv_.flags.Get("state"));
      if (!state.ok()) return BadInput(state.status());
      request.set_state(*state);
    }
    auto page_size = inv_.flags.GetInt("page-size", 0, 1, 1000);
    if (!page_size.ok()) return BadInput(page_size.status());
    request.set_page_size(*page_size);
    request.set_page_token(inv_.flags.Get("page-token"));
    const bool all = inv_.flags.Has("all");
    v1::ListStudiesResponse combined;
    while (true) {
      v1::ListStudiesResponse page;
      if (grpc::Status s = Call(&v1::SizingService::StubInterface::ListStudies, request, &page); !s.ok()) {
        return Fail(s);
      }
      for (v1::Study& st : *page.mutable_studies()) *combined.add_studies() = std::move(st);
      combined.set_next_page_token(page.next_page_token());
      if (!all || page.next_page_token().empty()) break;
      if (page.next_page_token() == request.page_token()) {
        return Fail(grpc::Status(grpc::StatusCode::INTERNAL, "the server returned the same page token twice"));
      }
      request.set_page_token(page.next_page_token());
    }
    if (inv_.json) {
      PrintJson(combined);
      return kExitOk;
    }
    out_ << StudiesTable({combined.studies().begin(), combined.studies().end()});
    if (!combined.next_page_token().empty()) {
      err_ << "hevsize: more studies: --all, or --page-token " << combined.next_page_token() << "\n";
    }
    return kExitOk;
  }

  int Watch(const std::string& id) {
    ProgressPrinter printer(err_, tty_);
    const WatchAttempt attempt = [&](int64_t after, const std::function<void(const v1::StudyEvent&)>& on_event) {
      grpc::ClientContext context;  // no deadline: a study may run for hours
      v1::WatchStudyRequest request;
      request.set_id(id);
      request.set_after_sequence(after);
      std::unique_ptr<grpc::ClientReaderInterface<v1::StudyEvent>> reader = stub_.WatchStudy(&context, request);
      v1::StudyEvent event;
      while (reader->Read(&event)) {
        on_event(event);
        if (event.type() == v1::StudyEvent::TYPE_FINISHED) {
          context.TryCancel();  // nothing follows; do not wait for the server to close
          break;
        }
      }
      return reader->Finish();
    };
    const WatchReconnectNotice notice = [&](const grpc::Status& why, int64_t after, double wait_s) {
      printer.Note(FormatRpcError(why) + "; reconnecting after event " + std::to_string(after) + " in " +
                   FixedDouble(wait_s, 1) + " s");
    };
    const WatchOutcome o = RunWatchLoop(
        attempt, WatchPolicy{}, [&](const v1::StudyEvent& ev) { printer.Event(ev); }, MonotonicSeconds, SleepSeconds,
        notice);
    printer.EndLine();
    if (!o.finished) {
      if (o.gave_up) {
        err_ << FormatRpcError(o.error) << " [server " << inv_.server << "; no new event for "
             << FixedDouble(WatchPolicy{}.give_up_s, 0) << " s, giving up]\n";
        return kExitUnreachable;
      }
      tries_ = o.attempts;
      return Fail(o.error);
    }
    v1::GetStudyRequest request;
    request.set_id(id);
    v1::Study study;
    if (grpc::Status s = Call(&v1::SizingService::StubInterface::GetStudy, request, &study); !s.ok()) return Fail(s);
    if (inv_.json) {
      PrintJson(study);
    } else {
      out_ << StudyStatusText(study);
    }
    const v1::StudyState final_state = IsFinished(study.state()) ? study.state() : o.state;
    return final_state == v1::STUDY_STATE_SUCCEEDED ? kExitOk : kExitStudyFailed;
  }

  int Cancel() {
    v1::CancelStudyRequest request;
    request.set_id(Arg(0));
    v1::Study study;
    if (grpc::Status s = Call(&v1::SizingService::StubInterface::CancelStudy, request, &study); !s.ok()) {
      return Fail(s);
    }
    if (inv_.json) {
      PrintJson(study);
    } else {
      out_ << study.id() << " " << StateName(study.state()) << "\n";
    }
    return kExitOk;
  }

  int Evaluate() {
    v1::EvaluateDesignRequest request;
    auto design = ParseDesign(inv_.flags.Get("design", "baseline"));
    if (!design.ok()) return BadInput(design.status());  // "design: bat_ah = 9 is outside ..."
    *request.mutable_design() = *design;
    auto cycles = ParseCycleFlags(inv_.flags.All("cycle"));
    if (!cycles.ok()) return BadInput(cycles.status());
    for (const v1::CycleRef& c : *cycles) *request.add_cycles() = c;
    auto dp = DpFlags();
    if (!dp.ok()) return BadInput(dp.status());
    *request.mutable_dp() = *dp;
    const bool trajectory = inv_.flags.Has("trajectory");
    const std::string trajectory_path = inv_.flags.Get("trajectory");
    request.set_include_trajectory(trajectory);
    // Open the output before the (possibly long) DP run, so that a bad path fails first.
    std::ofstream trajectory_out;
    if (trajectory) {
      trajectory_out.open(trajectory_path, std::ios::binary | std::ios::trunc);
      if (!trajectory_out) {
        return BadInput(InvalidArgumentError("--trajectory: cannot write '" + trajectory_path +
                                             "': " + std::strerror(errno)));
      }
    }
    v1::DesignEvaluation e;
    if (grpc::Status s = Call(&v1::SizingService::StubInterface::EvaluateDesign, request, &e); !s.ok()) {
      return Fail(s);
    }
    const int points = e.trajectory_size();
    if (trajectory) {
      trajectory_out << TrajectoryCsv(e);
      trajectory_out.close();
      if (!trajectory_out) return BadInput(InvalidArgumentError("--trajectory: write to '" + trajectory_path + "' failed"));
      e.clear_trajectory();  // in the file, not in the printed result
    }
    if (inv_.json) {
      PrintJson(e);
    } else {
      out_ << EvaluationText(e);
      if (trajectory) out_ << PadRight("trajectory", 13) << points << " points -> " << trajectory_path << "\n";
    }
    if (trajectory && points == 0) {
      err_ << "hevsize: warning: no trajectory (status " << EvaluationStatusName(e.status()) << "); "
           << trajectory_path << " holds only the header\n";
    }
    return kExitOk;
  }

  int Lookup() {
    std::string file_text;
    const std::string file_name = inv_.flags.Get("designs-file");
    if (inv_.flags.Has("designs-file")) {
      auto text = ReadFile(file_name, kMaxDesignsFileBytes, "--designs-file");
      if (!text.ok()) return BadInput(text.status());
      file_text = std::move(*text);
    }
    auto designs = ParseDesignList(inv_.flags.All("design"), file_text, file_name);
    if (!designs.ok()) return BadInput(designs.status());
    auto cycles = ParseCycleFlags(inv_.flags.All("cycle"));
    if (!cycles.ok()) return BadInput(cycles.status());
    auto dp = DpFlags();
    if (!dp.ok()) return BadInput(dp.status());

    v1::LookupDesignsResponse combined;
    for (size_t begin = 0; begin < designs->size(); begin += kLookupBatch) {
      const size_t end = std::min(designs->size(), begin + kLookupBatch);
      v1::LookupDesignsRequest request;
      for (size_t i = begin; i < end; ++i) *request.add_designs() = (*designs)[i];
      for (const v1::CycleRef& c : *cycles) *request.add_cycles() = c;
      *request.mutable_dp() = *dp;
      v1::LookupDesignsResponse page;
      if (grpc::Status s = Call(&v1::SizingService::StubInterface::LookupDesigns, request, &page); !s.ok()) {
        return Fail(s);
      }
      const int n = static_cast<int>(end - begin);
      if (page.evaluations_size() != n || page.found_size() != n) {
        return Fail(grpc::Status(grpc::StatusCode::INTERNAL,
                                 "LookupDesigns answered " + std::to_string(page.evaluations_size()) +
                                     " evaluations and " + std::to_string(page.found_size()) + " flags for " +
                                     std::to_string(n) + " designs"));
      }
      for (v1::DesignEvaluation& e : *page.mutable_evaluations()) *combined.add_evaluations() = std::move(e);
      for (bool f : page.found()) combined.add_found(f);
    }
    if (inv_.json) {
      PrintJson(combined);
      return kExitOk;
    }
    int found = 0;
    for (int i = 0; i < combined.found_size(); ++i) {
      const v1::DesignEvaluation& e = combined.evaluations(i);
      std::string line = PadLeft(std::to_string(i + 1), 4) + "  " + CompactDesign((*designs)[static_cast<size_t>(i)]);
      if (!combined.found(i)) {
        line += "  not found";
      } else {
        ++found;
        line += "  found  " + EvaluationStatusName(e.status());
        if (e.status() == v1::EVALUATION_STATUS_OPTIMAL) {
          line += "  " + FixedDouble(e.l_per_100km(), 3) + " L/100 km  " + FixedDouble(e.fuel_g(), 1) + " g";
        } else if (!e.message().empty()) {
          line += "  " + OneLine(e.message());
        }
        if (!e.key().empty()) line += "  key " + e.key();
      }
      out_ << line << "\n";
    }
    out_ << "found " << found << " of " << combined.found_size() << "\n";
    return kExitOk;
  }

  int Export() {
    const bool csv = inv_.flags.Has("csv");
    if (csv == inv_.json) return BadInput(InvalidArgumentError("export: give exactly one of --csv and --json"));
    v1::ListEvaluationsRequest request;
    request.set_study_id(Arg(0));
    request.set_page_size(kListPageSize);
    google::protobuf::RepeatedPtrField<v1::DesignEvaluation> all;
    while (true) {
      v1::ListEvaluationsResponse page;
      if (grpc::Status s = Call(&v1::SizingService::StubInterface::ListEvaluations, request, &page); !s.ok()) {
        return Fail(s);
      }
      for (v1::DesignEvaluation& e : *page.mutable_evaluations()) *all.Add() = std::move(e);
      if (page.next_page_token().empty()) break;
      if (page.next_page_token() == request.page_token()) {
        return Fail(grpc::Status(grpc::StatusCode::INTERNAL, "the server returned the same page token twice"));
      }
      request.set_page_token(page.next_page_token());
    }
    std::string text;
    if (csv) {
      text = EvaluationsToCsv(all);
    } else {
      // One compact object a line: valid JSON that also greps and streams well.
      text = "[";
      for (int i = 0; i < all.size(); ++i) text += (i == 0 ? "\n" : ",\n") + ToJson(all[i], /*pretty=*/false);
      text += all.empty() ? "]\n" : "\n]\n";
    }
    const std::string path = inv_.flags.Get("out", "-");
    if (path == "-") {
      out_ << text;
      return kExitOk;
    }
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    if (!f) return BadInput(InvalidArgumentError("--out: cannot write '" + path + "': " + std::strerror(errno)));
    f << text;
    f.close();
    if (!f) return BadInput(InvalidArgumentError("--out: write to '" + path + "' failed"));
    err_ << "hevsize: wrote " << all.size() << " evaluations to " << path << "\n";
    return kExitOk;
  }

  int Cycles() {
    v1::ListCyclesResponse response;
    if (grpc::Status s = Call(&v1::SizingService::StubInterface::ListCycles, v1::ListCyclesRequest(), &response);
        !s.ok()) {
      return Fail(s);
    }
    if (inv_.json) {
      PrintJson(response);
    } else {
      out_ << CyclesTable(response);
    }
    return kExitOk;
  }

  int UploadCycle() {
    const std::string& path = Arg(0);
    auto csv = ReadFile(path, kMaxCycleCsvBytes, "upload-cycle");
    if (!csv.ok()) return BadInput(csv.status());
    v1::PutCycleRequest request;
    request.set_name(inv_.flags.Has("name") ? inv_.flags.Get("name") : DeriveCycleName(path));
    if (Status s = server::ValidateCycleName(request.name(), "--name"); !s.ok()) return BadInput(s);
    request.set_csv(std::move(*csv));
    v1::Cycle cycle;
    if (grpc::Status s = Call(&v1::SizingService::StubInterface::PutCycle, request, &cycle); !s.ok()) return Fail(s);
    if (inv_.json) {
      PrintJson(cycle);
    } else {
      out_ << "cycle " << cycle.name() << " (" << cycle.source() << "): " << cycle.samples() << " samples, "
           << FormatDuration(cycle.duration_s()) << ", " << FixedDouble(cycle.distance_km(), 3) << " km, max "
           << FixedDouble(cycle.max_speed_kmh(), 1) << " km/h, mean " << FixedDouble(cycle.mean_speed_kmh(), 2)
           << " km/h, hash " << cycle.content_hash() << "\n";
    }
    return kExitOk;
  }

  const Invocation& inv_;
  v1::SizingService::StubInterface& stub_;
  std::ostream& out_;
  std::ostream& err_;
  const bool tty_;
  int tries_ = 0;  // of the last unary call
};

}  // namespace

int RunInvocation(const Invocation& inv, v1::SizingService::StubInterface& stub, std::ostream& out, std::ostream& err,
                  bool err_is_tty) {
  Session session(inv, stub, out, err, err_is_tty);
  const int code = session.Run();
  out.flush();
  return code;
}

int Main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  auto inv = ParseInvocation(args, std::getenv("HEVSIZE_SERVER"));
  if (!inv.ok()) {
    std::cerr << "hevsize: " << inv.status().message() << " (see hevsize --help)\n";
    return kExitBadInput;
  }
  if (inv->help) {
    std::cout << kUsage;
    return kExitOk;
  }
  grpc::ChannelArguments channel_args;
  channel_args.SetMaxReceiveMessageSize(kMaxReceiveBytes);
  // Detect a dead connection under a long, quiet watch stream. Servers refuse
  // pings more often than every 5 min by default (GOAWAY "too_many_pings").
  channel_args.SetInt(GRPC_ARG_KEEPALIVE_TIME_MS, 6 * 60 * 1000);
  channel_args.SetInt(GRPC_ARG_KEEPALIVE_TIMEOUT_MS, 20 * 1000);
  channel_args.SetInt(GRPC_ARG_HTTP2_MAX_PINGS_WITHOUT_DATA, 0);
  const std::shared_ptr<grpc::Channel> channel =
      grpc::CreateCustomChannel(inv->server, grpc::InsecureChannelCredentials(), channel_args);
  const std::unique_ptr<v1::SizingService::Stub> stub = v1::SizingService::NewStub(channel);
  return RunInvocation(*inv, *stub, std::cout, std::cerr, ::isatty(STDERR_FILENO) == 1);
}

}  // namespace hevsize::client
