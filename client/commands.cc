// Copyright 2026 The hevsize Authors.
#include "client/commands.h"

#include <CLI/CLI.hpp>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <random>
#include <sstream>

#include "client/credentials.h"
#include "client/report.h"
#include "client/render.h"
#include "tools/cli/validators.h"
#include "client/watch.h"
#include "engine/common/format.h"
#include "engine/common/json.h"
#include "engine/common/version.h"
#include "engine/powertrain/design_variables.h"
#include "api/convert.h"
#include "api/proto_json.h"

namespace hevsize::client {

namespace v1 = hevsize::v1;

namespace {

constexpr int kMaxRequestIdChars = 128;           // SubmitStudyRequest.request_id
constexpr size_t kMaxCycleCsvBytes = 4u << 20;    // PutCycleRequest.csv
constexpr size_t kMaxDesignsFileBytes = 64u << 20;
constexpr int kLookupBatch = 1000;                // LookupDesignsRequest allows 10000
constexpr int kListPageSize = 1000;               // ListEvaluationsRequest maximum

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
// The command line (CLI11).

using cli::FiniteRange;
using cli::IntRange;

struct Positional {
  int min = 0;
  int max = 0;
  const char* name = "";  // for messages: "SPEC.json", "ID", "FILE"
};

// The app, bound to `cl` and the `soc_step`... holders.
struct App {
  CLI::App app{"hevsize: the command-line client of the hevsize sizing service.", "hevsize"};
  CommandLine* cl = nullptr;
  double soc_step = 0, beta = 0;
  int controls = 0, min_span_cells = 0;
  std::string request_id, state, designs_file, trajectory, name;
  std::vector<std::pair<CLI::App*, Positional>> commands;
  CLI::Option* server_opt = nullptr;
  CLI::Option* token_file_opt = nullptr;
  std::string token_file;
};

constexpr char kExitCodesText[] =
    "exit codes:\n"
    "  0  ok (an infeasible design or a design not found is a result, not an error)\n"
    "  2  bad local input: a flag, a file, a value (one line on stderr)\n"
    "  3  the watched study ended FAILED or CANCELLED (watch, submit --watch)\n"
    "  4  the server answered an error: \"hevsize: CODE: message\" on stderr\n"
    "  5  the server cannot be reached: UNAVAILABLE or DEADLINE_EXCEEDED after 3\n"
    "     tries; watch: no new event for 60 s\n";

void AddEvaluationFlags(App& a, CLI::App* sub) {
  CommandLine& cl = *a.cl;
  sub->add_option("--cycle", cl.cycles,
                  "NAME[:WEIGHT] (repeatable): a stored cycle (see `cycles`) and its weight > 0 (default 1); "
                  "default: builtin");
  sub->add_option("--soc-step", a.soc_step, "DP SOC grid spacing, range (0, 0.1]; default: the server's")
      ->check(FiniteRange(0, 0.1, /*open_low=*/true));
  sub->add_option("--controls", a.controls, "DP motor-torque grid points, range [2, 1001]; default: the server's")
      ->check(IntRange(2, 1001));
  sub->add_option("--beta", a.beta, "DP shift penalty [g per gear change], range [0, 1000]; default: the server's")
      ->check(FiniteRange(0, 1000));
  sub->add_option("--min-span-cells", a.min_span_cells,
                  "DP span refinement: re-solve on a finer grid when the trajectory's SOC span covers fewer cells; "
                  "0: the fixed grid; range [0, 1000]; default: the server's (16)")
      ->check(IntRange(0, 1000));
  sub->add_option("--profile", cl.profile, "model profile: paper-2012 or hevsize-2026; default: the server's (hevsize-2026)")
      ->check(cli::OneOf({"paper-2012", "hevsize-2026"}));
  sub->add_option("--payload-kg", cl.payload_kg, "payload [kg], range [0, 20000]")
      ->check(FiniteRange(0, 20000))
      ->capture_default_str();
}

std::unique_ptr<App> MakeApp(CommandLine* cl) {
  auto a = std::make_unique<App>();
  a->cl = cl;
  CLI::App& app = a->app;
  app.footer(kExitCodesText);
  app.set_version_flag("--version", std::string("hevsize ") + kVersion);
  app.require_subcommand(0, 1);
  app.allow_extras();
  a->server_opt = app.add_option("--server", cl->server,
                                 "HOST:PORT of the server; default $HEVSIZE_SERVER, else 127.0.0.1:50051; "
                                 "plaintext (insecure) channel unless --tls-ca");
  app.add_flag("--json", cl->json,
               "one JSON document on stdout: the reply message in proto3 JSON (lowerCamelCase names, fields at "
               "their defaults left out, enums by name, 64-bit integers as strings)");
  app.add_option("--timeout", cl->timeout_s,
                 "deadline of each unary call [s], range (0, 86400]; unary calls are tried 3 times on UNAVAILABLE "
                 "and DEADLINE_EXCEEDED")
      ->check(FiniteRange(0, 86400, /*open_low=*/true))
      ->capture_default_str();
  app.add_option("--tls-ca", cl->tls_ca,
                 "PEM CA bundle that signed the server's certificate: connect with TLS (the certificate must name "
                 "the --server host); default: plaintext");
  app.add_option("--tls-cert", cl->tls_cert, "PEM client certificate for a server that requires one (mutual TLS; "
                                             "with --tls-key and --tls-ca)");
  app.add_option("--tls-key", cl->tls_key, "PEM private key of --tls-cert");
  a->token_file_opt = app.add_option("--token-file", a->token_file,
                                     "file whose first line is the bearer token sent as 'authorization: Bearer "
                                     "TOKEN'; default: $HEVSIZE_TOKEN; a token is never taken from the command line");

  auto add = [&](const char* name, const char* description, Positional p) {
    CLI::App* sub = app.add_subcommand(name, description);
    sub->fallthrough();
    sub->allow_extras();
    if (p.max > 0) sub->add_option(p.name, cl->args, p.name);
    a->commands.push_back({sub, p});
    return sub;
  };
  CLI::App* submit = add("submit",
                         "queue a study from a hevsize.v1.StudySpec in proto3 JSON (as `status --json` prints its "
                         "\"spec\" and grpcurl takes it; an unknown field is an error; cycles by stored name, see "
                         "upload-cycle) and print its id; --watch: then continue as `watch`",
                         {1, 1, "SPEC.json"});
  submit->add_option("--request-id", a->request_id,
                     "1 to 128 characters; default: a new random UUID per invocation, reused by its retries. "
                     "Submitting again with the same id returns the study of the first call");
  submit->add_flag("--watch", cl->watch, "then watch the study");
  add("status", "state, phase, iteration, evaluations, cache hits, best fuel, elapsed, ETA, termination; when "
                "finished the Table 3 comparison",
      {1, 1, "ID"});
  CLI::App* list = add("list", "studies, newest first", {0, 0, ""});
  list->add_option("--state", a->state, "only studies in this state: queued, running, succeeded, failed, cancelled");
  list->add_option("--page-size", cl->page_size, "studies per page, range [1, 1000]; default: the server's")
      ->check(IntRange(1, 1000));
  list->add_flag("--all", cl->all, "follow every page");
  list->add_option("--page-token", cl->page_token, "continue from this page token");
  list->add_option("--owner", cl->owner, "only studies submitted by this token NAME (servers with --tokens)");
  add("watch",
      "a live progress line on stderr until the study finishes, then its status; a lost stream is resumed from the "
      "last event seen (backoff 0.2 s to 5 s; gives up after 60 s without a new event); no deadline",
      {1, 1, "ID"});
  add("cancel", "cancel a queued or running study (a finished one is left as it is); prints its state",
      {1, 1, "ID"});
  CLI::App* evaluate = add("evaluate", "one design on the server: the cached result or a fresh DP run", {0, 0, ""});
  evaluate
      ->add_option("--design", cl->design,
                   "SPEC: baseline, paper-optimum or k=v,... over the baseline (keys " + engine::DesignVariableNames() +
                       ")")
      ->capture_default_str();
  AddEvaluationFlags(*a, evaluate);
  evaluate->add_option("--trajectory", a->trajectory,
                       "write the DP trajectory on the first cycle as CSV (time_s,speed_mps,gear,soc,"
                       "engine_speed_rad_s,engine_torque_nm,motor_torque_nm,brake_torque_nm,battery_power_w,"
                       "battery_current_a,fuel_rate_g_s)");
  CLI::App* lookup =
      add("lookup",
          "which designs the cache already holds (never computes); cycles and DP settings must be those of the "
          "evaluation to find it",
          {0, 0, ""});
  lookup->add_option("--design", cl->designs, "SPEC (repeatable), as for evaluate");
  lookup->add_option("--designs-file", a->designs_file, "one SPEC a line, '#' comments");
  AddEvaluationFlags(*a, lookup);
  CLI::App* exp = add("export",
                      "every evaluation of a study, in evaluation order, as CSV (fuel empty unless OPTIMAL) or with "
                      "--json as one ListEvaluationsResponse in proto3 JSON (every page in one); to stdout or FILE "
                      "(written once every page has arrived)",
                      {1, 1, "ID"});
  exp->add_flag("--csv", cl->csv, "CSV: key,status,mot_tor,...,i0,l_per_100km,fuel_g,cache_hit,compute_s,message");
  exp->add_option("--out", cl->out, "the output file; - is stdout")->capture_default_str();
  CLI::App* report = add("report",
                         "the figures of a finished study as DIR/index.html (one self-contained page: inline SVG "
                         "and CSS, Table 3) and DIR/NAME.svg each: drive cycle, history, DOE scatter, parallel "
                         "coordinates, slices, SQP iterations, effects Pareto (Fig. 5), response contours (Figs. 6, "
                         "7), baseline and optimum over time and on their engine maps (Figs. 8-11), the Pareto front; "
                         "fetches the study, and the two trajectories by EvaluateDesign (the study's first cycle, "
                         "model and DP settings). A queued or running study is refused (FAILED_PRECONDITION)",
                         {1, 1, "ID"});
  report->add_option("--out", cl->report_dir, "DIR: the output directory, created if absent; files in it are "
                                               "overwritten")
      ->required();
  std::vector<std::string> variables;  // the 8 design variables, in canonical order
  for (const engine::DesignVariableInfo& v : engine::DesignVariableInfos()) variables.push_back(v.name);
  report->add_option("--contour-x", cl->report.contour_x, "x variable of the Fig. 6 contour (a free variable)")
      ->check(cli::OneOf(variables))
      ->capture_default_str();
  report->add_option("--contour-y", cl->report.contour_y, "y variable of the Fig. 6 contour (a free variable)")
      ->check(cli::OneOf(variables))
      ->capture_default_str();
  report->add_option("--scatter-x", cl->report.scatter_x, "x variable of the DOE scatter")
      ->check(cli::OneOf(variables))
      ->capture_default_str();
  report->add_option("--scatter-y", cl->report.scatter_y, "y variable of the DOE scatter")
      ->check(cli::OneOf(variables))
      ->capture_default_str();
  report->add_option("--max-points", cl->report.max_points,
                     "evaluations drawn per figure at most, range [10, 1000000]; beyond it every best-so-far "
                     "improvement and an even sample of the rest (\"N of M shown\")")
      ->check(IntRange(10, 1000000))
      ->capture_default_str();
  report->add_flag("--no-trajectories", cl->no_trajectories,
                   "no EvaluateDesign calls (a reader token may not make them): leaves out the design figures");
  add("cycles", "the built-in, shipped and uploaded drive cycles", {0, 0, ""});
  add("info", "what the server is: version, model profile and fingerprint, build, worker and request limits",
      {0, 0, ""});
  CLI::App* upload = add("upload-cycle", "upload a CSV cycle (time_s,speed_mps[,grade]; at most 4 MiB)",
                         {1, 1, "FILE"});
  upload->add_option("--name", a->name,
                     "the stored name; default: the file name without extension, lowercased, characters other "
                     "than a-z 0-9 _ - replaced by '_'");
  add("help", "this text (also --help)", {0, 0, ""});
  return a;
}

bool IsGlobalFlag(const std::string& name) {
  return name == "--server" || name == "--json" || name == "--timeout" || name == "--help" || name == "-h" ||
         name == "--version" || name == "--tls-ca" || name == "--tls-cert" || name == "--tls-key" ||
         name == "--token-file";
}

}  // namespace

StatusOr<CommandLine> ParseCommandLine(const std::vector<std::string>& args, const char* env_server) {
  CommandLine cl;
  const std::unique_ptr<App> a = MakeApp(&cl);
  CLI::App& app = a->app;
  // Before the command only global flags: a command flag there is named as such.
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& t = args[i];
    if (t.empty() || t[0] != '-') break;
    const std::string name = t.substr(0, t.find('='));
    if (!IsGlobalFlag(name)) {
      return InvalidArgumentError("unknown flag " + name + " before the command (command flags follow it)");
    }
    const bool takes_value = name == "--server" || name == "--timeout" || name == "--tls-ca" || name == "--tls-cert" ||
                             name == "--tls-key" || name == "--token-file";
    if (takes_value && name == t) ++i;  // its value
  }
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 takes them in reverse
  try {
    app.parse(reversed);
  } catch (const CLI::CallForHelp& e) {
    std::ostringstream out, err;
    app.exit(e, out, err);
    cl.help = true;
    cl.text = out.str();
    return cl;
  } catch (const CLI::CallForAllHelp& e) {
    std::ostringstream out, err;
    app.exit(e, out, err);
    cl.help = true;
    cl.text = out.str();
    return cl;
  } catch (const CLI::CallForVersion& e) {
    cl.help = true;
    cl.text = std::string(e.what()) + "\n";
    return cl;
  } catch (const CLI::ParseError& e) {
    std::string prefix;
    for (const auto& [sub, p] : a->commands) {
      if (sub->parsed()) prefix = sub->get_name() + ": ";
    }
    return InvalidArgumentError(prefix + e.what());
  }
  const std::pair<CLI::App*, Positional>* command = nullptr;
  for (const auto& c : a->commands) {
    if (c.first->parsed()) command = &c;
  }
  if (command != nullptr) cl.command = command->first->get_name();
  // Unknown flags and arguments.
  std::vector<std::string> extras = app.remaining();
  if (command != nullptr) {
    for (const std::string& r : command->first->remaining()) extras.push_back(r);
  }
  const std::string prefix = cl.command.empty() ? "" : cl.command + ": ";
  for (const std::string& e : extras) {
    if (e.size() > 1 && e[0] == '-') return InvalidArgumentError(prefix + "unknown flag " + e.substr(0, e.find('=')));
  }
  if (command == nullptr && !extras.empty()) return InvalidArgumentError("unknown command '" + extras.back() + "'");
  if (!extras.empty()) return InvalidArgumentError(prefix + "unexpected argument '" + extras.front() + "'");
  if (cl.command == "help") {
    cl.command.clear();
    cl.help = true;
    cl.text = app.help();
    return cl;
  }
  if (command == nullptr) return InvalidArgumentError("missing COMMAND");

  const Positional& p = command->second;
  const int n = static_cast<int>(cl.args.size());
  if (n < p.min) return InvalidArgumentError(prefix + "missing " + p.name);
  if (n > p.max) {
    return InvalidArgumentError(prefix + "unexpected argument '" + cl.args[static_cast<size_t>(p.max)] + "'");
  }
  for (const std::string& arg : cl.args) {
    if (arg.empty()) return InvalidArgumentError(prefix + p.name + " is empty");
  }
  CLI::App* sub = command->first;
  auto given = [&](const char* flag) { return sub->get_option_no_throw(flag) != nullptr && sub->count(flag) > 0; };
  if (given("--soc-step")) cl.soc_step = a->soc_step;
  if (given("--controls")) cl.controls = a->controls;
  if (given("--beta")) cl.beta = a->beta;
  if (given("--min-span-cells")) cl.min_span_cells = a->min_span_cells;
  if (given("--request-id")) cl.request_id = a->request_id;
  if (given("--state")) cl.state = a->state;
  if (given("--designs-file")) cl.designs_file = a->designs_file;
  if (given("--trajectory")) cl.trajectory = a->trajectory;
  if (given("--name")) cl.name = a->name;
  if (a->token_file_opt->count() > 0) cl.token_file = a->token_file;
  if (a->server_opt->count() == 0 && env_server != nullptr && env_server[0] != '\0') cl.server = env_server;
  if (cl.server.empty()) return InvalidArgumentError("--server is empty");
  return cl;
}

std::string HelpText(const std::string& command) {
  CommandLine cl;
  const std::unique_ptr<App> a = MakeApp(&cl);
  if (command.empty()) return a->app.help();
  return a->app.get_subcommand(command)->help("hevsize");
}

// ---------------------------------------------------------------------------
// Inputs

StatusOr<v1::DesignVariables> ParseDesign(std::string_view text) {
  HEVSIZE_ASSIGN_OR_RETURN(const engine::DesignVariables d, engine::ParseDesignArgument(text));
  return api::DesignToProto(d);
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
    const Status s = api::ValidateCycleName(name, "--cycle");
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

Status CheckSpecForService(const v1::StudySpec& spec, std::string_view source) {
  const std::string src(source);
  for (int i = 0; i < spec.cycles_size(); ++i) {
    const std::string& c = spec.cycles(i).name();
    if (!api::ValidateCycleName(c, "cycle").ok()) {
      return InvalidArgumentError(src + ": cycles[" + std::to_string(i) + "].name = '" + c +
                                  "' is not a stored cycle name ([a-z0-9_-]{1,64}); upload the file first "
                                  "(hevsize upload-cycle " +
                                  c + ") and refer to it as \"" + DeriveCycleName(c) + "\"");
    }
  }
  return OkStatus();
}

StatusOr<v1::StudySpec> ReadSpecForService(std::string_view text, std::string_view source) {
  HEVSIZE_ASSIGN_OR_RETURN(v1::StudySpec spec, api::StudySpecFromJsonText(text, source));
  HEVSIZE_RETURN_IF_ERROR(CheckSpecForService(spec, source));
  const StatusOr<engine::StudySpec> checked = api::StudySpecFromProto(spec);
  if (!checked.ok()) {
    const std::string& m = checked.status().message();
    const std::string src(source);
    return InvalidArgumentError(m.rfind(src, 0) == 0 ? m : src + ": " + m);
  }
  return spec;
}

StatusOr<SubmitDocument> ReadSubmitDocument(std::string_view text, std::string_view source) {
  SubmitDocument doc;
  // A document with a top-level "spec" is a Study (or a SubmitStudyRequest,
  // whose fields are a subset of the Study's); anything else is a spec.
  const StatusOr<Json> json = ParseJson(text, source);
  const bool wrapped = json.ok() && json->is_object() && json->Find("spec") != nullptr;
  if (!wrapped) {
    HEVSIZE_ASSIGN_OR_RETURN(doc.spec, ReadSpecForService(text, source));
    return doc;
  }
  v1::Study study;
  HEVSIZE_RETURN_IF_ERROR(api::MessageFromJsonText(text, source, &study));
  const std::string spec_source = std::string(source) + ": spec";
  HEVSIZE_ASSIGN_OR_RETURN(doc.spec, ReadSpecForService(api::MessageToJsonText(study.spec()), spec_source));
  doc.request_id = study.request_id();
  return doc;
}

// ---------------------------------------------------------------------------
// Running

namespace {

class Session {
 public:
  Session(const CommandLine& inv, v1::SizingService::StubInterface& stub, std::ostream& out, std::ostream& err,
          bool err_is_tty)
      : inv_(inv), caller_(stub, inv.timeout_s), out_(out), err_(err), tty_(err_is_tty) {}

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
    if (c == "report") return Report();
    if (c == "cycles") return Cycles();
    if (c == "info") return Info();
    if (c == "upload-cycle") return UploadCycle();
    return BadInput(InvalidArgumentError("unknown command '" + c + "'"));
  }

 private:
  const std::string& Arg(size_t i) const { return inv_.args[i]; }

  int BadInput(const Status& s) {
    err_ << "hevsize: " << OneLine(s.message()) << "\n";
    return kExitBadInput;
  }

  int Fail(const grpc::Status& s) {
    err_ << FormatRpcError(s);
    if (IsRetryableCode(s.error_code())) {
      const int tries = caller_.tries();
      err_ << " [server " << inv_.server << ", " << tries << (tries == 1 ? " try" : " tries");
      if (s.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED) {
        err_ << " of " << ShortestDouble(inv_.timeout_s) << " s each; a fresh DP run may need a longer --timeout";
      }
      err_ << "]";
    }
    err_ << "\n";
    return ExitCodeForStatus(s.error_code());
  }

  template <typename Request, typename Response>
  grpc::Status Call(grpc::Status (v1::SizingService::StubInterface::*method)(grpc::ClientContext*, const Request&,
                                                                             Response*),
                    const Request& request, Response* response) {
    return caller_.Call(method, request, response);
  }

  void PrintJson(const google::protobuf::Message& m) { out_ << api::MessageToJsonText(m); }

  v1::ModelSelection ModelFlags() const {
    v1::ModelSelection m;
    m.set_profile(inv_.profile);
    m.set_payload_kg(inv_.payload_kg);
    return m;
  }

  v1::DpSettings DpFlags() const {
    v1::DpSettings dp;
    dp.set_soc_step(inv_.soc_step.value_or(0));
    dp.set_torque_controls(inv_.controls.value_or(0));
    if (inv_.beta) dp.set_shift_penalty_g(*inv_.beta);
    if (inv_.min_span_cells) dp.set_min_span_cells(*inv_.min_span_cells);
    return dp;
  }

  int Submit() {
    const std::string& path = Arg(0);
    auto text = ReadFile(path, kMaxDesignsFileBytes, "submit");
    if (!text.ok()) return BadInput(text.status());
    auto doc = ReadSubmitDocument(*text, path);
    if (!doc.ok()) return BadInput(doc.status());

    v1::SubmitStudyRequest request;
    request.set_request_id(inv_.request_id             ? *inv_.request_id
                           : !doc->request_id.empty() ? doc->request_id
                                                      : GenerateRequestId());
    if (request.request_id().empty() || request.request_id().size() > kMaxRequestIdChars) {
      return BadInput(InvalidArgumentError("--request-id must have 1 to " + std::to_string(kMaxRequestIdChars) +
                                           " characters"));
    }
    *request.mutable_spec() = std::move(doc->spec);
    v1::Study study;
    if (grpc::Status s = Call(&v1::SizingService::StubInterface::SubmitStudy, request, &study); !s.ok()) {
      return Fail(s);
    }
    if (inv_.watch) {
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
    if (inv_.state) {
      auto state = ParseStudyState(*inv_.state);
      if (!state.ok()) return BadInput(state.status());
      request.set_state(*state);
    }
    request.set_page_size(inv_.page_size);
    request.set_page_token(inv_.page_token);
    request.set_owner(inv_.owner);
    const bool all = inv_.all;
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
    const WatchAttempt attempt = StreamAttempt(caller_.stub(), id);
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
      caller_.set_tries(o.attempts);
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
    auto design = ParseDesign(inv_.design);
    if (!design.ok()) return BadInput(design.status());  // "design: bat_ah = 9 is outside ..."
    *request.mutable_design() = *design;
    auto cycles = ParseCycleFlags(inv_.cycles);
    if (!cycles.ok()) return BadInput(cycles.status());
    for (const v1::CycleRef& c : *cycles) *request.add_cycles() = c;
    *request.mutable_dp() = DpFlags();
    *request.mutable_model() = ModelFlags();
    const bool trajectory = inv_.trajectory.has_value();
    const std::string trajectory_path = inv_.trajectory.value_or("");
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
    const std::string file_name = inv_.designs_file.value_or("");
    if (inv_.designs_file) {
      auto text = ReadFile(file_name, kMaxDesignsFileBytes, "--designs-file");
      if (!text.ok()) return BadInput(text.status());
      file_text = std::move(*text);
    }
    auto designs = ParseDesignList(inv_.designs, file_text, file_name);
    if (!designs.ok()) return BadInput(designs.status());
    auto cycles = ParseCycleFlags(inv_.cycles);
    if (!cycles.ok()) return BadInput(cycles.status());
    const v1::DpSettings dp = DpFlags();

    v1::LookupDesignsResponse combined;
    for (size_t begin = 0; begin < designs->size(); begin += kLookupBatch) {
      const size_t end = std::min(designs->size(), begin + kLookupBatch);
      v1::LookupDesignsRequest request;
      for (size_t i = begin; i < end; ++i) *request.add_designs() = (*designs)[i];
      for (const v1::CycleRef& c : *cycles) *request.add_cycles() = c;
      *request.mutable_dp() = dp;
      *request.mutable_model() = ModelFlags();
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
    out_ << LookupText(*designs, combined);
    return kExitOk;
  }

  // Every stored evaluation of `study_id`, following the pages.
  grpc::Status ListAllEvaluations(const std::string& study_id,
                                  google::protobuf::RepeatedPtrField<v1::DesignEvaluation>* all) {
    v1::ListEvaluationsRequest request;
    request.set_study_id(study_id);
    request.set_page_size(kListPageSize);
    while (true) {
      v1::ListEvaluationsResponse page;
      if (grpc::Status s = Call(&v1::SizingService::StubInterface::ListEvaluations, request, &page); !s.ok()) {
        return s;
      }
      for (v1::DesignEvaluation& e : *page.mutable_evaluations()) *all->Add() = std::move(e);
      if (page.next_page_token().empty()) return grpc::Status::OK;
      if (page.next_page_token() == request.page_token()) {
        return grpc::Status(grpc::StatusCode::INTERNAL, "the server returned the same page token twice");
      }
      request.set_page_token(page.next_page_token());
    }
  }

  // `hevsize report ID --out DIR` (report.h): the directory is checked first,
  // then GetStudy, the stored rows when the result holds no evaluations, the
  // baseline's and the optimum's trajectories, and the files are written.
  int Report() {
    const std::string& id = Arg(0);
    const std::string& dir = inv_.report_dir;
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) return BadInput(InvalidArgumentError("--out: cannot create directory '" + dir + "': " + ec.message()));
    const std::string probe = dir + "/.hevsize-report-probe";
    {
      std::ofstream f(probe, std::ios::binary | std::ios::trunc);
      if (!f) {
        return BadInput(InvalidArgumentError("--out: cannot write in '" + dir + "': " + std::strerror(errno)));
      }
    }
    std::filesystem::remove(probe, ec);

    v1::GetStudyRequest get;
    get.set_id(id);
    v1::Study study;
    if (grpc::Status s = Call(&v1::SizingService::StubInterface::GetStudy, get, &study); !s.ok()) return Fail(s);
    if (Status s = CheckReportable(study); !s.ok()) {
      return Fail(grpc::Status(grpc::StatusCode::FAILED_PRECONDITION, s.message()));
    }
    std::vector<v1::DesignEvaluation> rows;
    if (study.result().evaluations_size() == 0) {
      google::protobuf::RepeatedPtrField<v1::DesignEvaluation> all;
      if (grpc::Status s = ListAllEvaluations(id, &all); !s.ok()) return Fail(s);
      rows.assign(all.begin(), all.end());
    }
    std::vector<ReportDesign> designs;
    if (!inv_.no_trajectories) {
      const v1::StudyResult& r = study.result();
      std::vector<std::pair<std::string, v1::DesignVariables>> wanted;
      if (r.has_baseline()) wanted.push_back({"baseline", r.baseline().design()});
      if (r.has_optimum()) wanted.push_back({"optimum", r.optimum().design()});
      for (const auto& [name, design] : wanted) {
        v1::EvaluateDesignRequest request;
        *request.mutable_design() = design;
        if (study.spec().cycles_size() > 0) *request.add_cycles() = study.spec().cycles(0);
        *request.mutable_dp() = study.spec().dp();
        *request.mutable_model() = study.spec().model();
        *request.mutable_cost() = study.spec().cost();
        request.set_include_trajectory(true);
        ReportDesign d;
        d.name = name;
        if (grpc::Status s = Call(&v1::SizingService::StubInterface::EvaluateDesign, request, &d.evaluation); !s.ok()) {
          const int code = Fail(s);
          err_ << "hevsize: report: the " << name << "'s trajectory needs EvaluateDesign (a submitter token); "
               << "--no-trajectories leaves the design figures out\n";
          return code;
        }
        designs.push_back(std::move(d));
      }
    }
    std::vector<std::string> notes;
    auto files = BuildReport(study, rows, designs, inv_.report, &notes);
    if (!files.ok()) return BadInput(files.status());
    for (const ReportFile& f : *files) {
      const std::string path = dir + "/" + f.name;
      std::ofstream out(path, std::ios::binary | std::ios::trunc);
      if (!out) return BadInput(InvalidArgumentError("--out: cannot write '" + path + "': " + std::strerror(errno)));
      out << f.content;
      out.close();
      if (!out) return BadInput(InvalidArgumentError("--out: write to '" + path + "' failed"));
    }
    for (const std::string& n : notes) err_ << "hevsize: report: not drawn: " << n << "\n";
    if (inv_.json) {
      Json j = Json::Object();
      j["study"] = id;
      j["out"] = dir;
      Json names = Json::Array();
      for (const ReportFile& f : *files) names.push_back(f.name);
      j["files"] = names;
      Json skipped = Json::Array();
      for (const std::string& n : notes) skipped.push_back(n);
      j["notDrawn"] = skipped;
      out_ << j.Dump() << "\n";
    } else {
      for (const ReportFile& f : *files) out_ << dir << "/" << f.name << "\n";
    }
    err_ << "hevsize: wrote " << files->size() << " files to " << dir << "\n";
    return kExitOk;
  }

  int Export() {
    const bool csv = inv_.csv;
    if (csv == inv_.json) return BadInput(InvalidArgumentError("export: give exactly one of --csv and --json"));
    v1::ListEvaluationsResponse combined;  // every page; no next_page_token
    google::protobuf::RepeatedPtrField<v1::DesignEvaluation>& all = *combined.mutable_evaluations();
    if (grpc::Status s = ListAllEvaluations(Arg(0), &all); !s.ok()) return Fail(s);
    std::string text;
    if (csv) {
      text = EvaluationsToCsv(all);
    } else {
      text = api::MessageToJsonText(combined);
    }
    const std::string& path = inv_.out;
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

  // A unary call whose reply is printed as proto3 JSON (--json) or by
  // `render` as text.
  template <typename Request, typename Response>
  int CallAndPrint(grpc::Status (v1::SizingService::StubInterface::*method)(grpc::ClientContext*, const Request&,
                                                                           Response*),
                   const Request& request, std::string (*render)(const Response&)) {
    Response response;
    if (grpc::Status s = Call(method, request, &response); !s.ok()) return Fail(s);
    if (inv_.json) {
      PrintJson(response);
    } else {
      out_ << render(response);
    }
    return kExitOk;
  }

  int Cycles() {
    return CallAndPrint(&v1::SizingService::StubInterface::ListCycles, v1::ListCyclesRequest(), &CyclesTable);
  }

  int Info() {
    return CallAndPrint(&v1::SizingService::StubInterface::GetServerInfo, v1::GetServerInfoRequest(),
                        &ServerInfoText);
  }

  int UploadCycle() {
    const std::string& path = Arg(0);
    auto csv = ReadFile(path, kMaxCycleCsvBytes, "upload-cycle");
    if (!csv.ok()) return BadInput(csv.status());
    v1::PutCycleRequest request;
    request.set_name(inv_.name ? *inv_.name : DeriveCycleName(path));
    if (Status s = api::ValidateCycleName(request.name(), "--name"); !s.ok()) return BadInput(s);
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

  const CommandLine& inv_;
  UnaryCaller caller_;
  std::ostream& out_;
  std::ostream& err_;
  const bool tty_;
};

}  // namespace

int RunCommand(const CommandLine& cl, v1::SizingService::StubInterface& stub, std::ostream& out, std::ostream& err,
               bool err_is_tty) {
  Session session(cl, stub, out, err, err_is_tty);
  const int code = session.Run();
  out.flush();
  return code;
}

int Main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  auto cl = ParseCommandLine(args, std::getenv("HEVSIZE_SERVER"));
  if (!cl.ok()) {
    std::cerr << "hevsize: " << OneLine(cl.status().message()) << " (see hevsize --help)\n";
    return kExitBadInput;
  }
  if (cl->help) {
    std::cout << cl->text;
    return kExitOk;
  }
  auto token = ReadToken(cl->token_file, std::getenv(kTokenEnvironmentVariable));
  if (!token.ok()) {
    std::cerr << "hevsize: " << OneLine(token.status().message()) << "\n";
    return kExitBadInput;
  }
  auto channel = MakeSecureChannel(cl->server, ChannelSecurity{cl->tls_ca, cl->tls_cert, cl->tls_key, *token});
  if (!channel.ok()) {
    std::cerr << "hevsize: " << OneLine(channel.status().message()) << "\n";
    return kExitBadInput;
  }
  const std::unique_ptr<v1::SizingService::Stub> stub = v1::SizingService::NewStub(*channel);
  return RunCommand(*cl, *stub, std::cout, std::cerr, ::isatty(STDERR_FILENO) == 1);
}

}  // namespace hevsize::client
