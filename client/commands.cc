// Copyright 2026 The hevsize Authors.
#include "client/commands.h"

#include <CLI/CLI.hpp>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "api/convert.h"
#include "api/proto_json.h"
#include "client/credentials.h"
#include "client/render.h"
#include "client/session.h"
#include "engine/common/format.h"
#include "engine/common/version.h"
#include "engine/powertrain/design_variables.h"
#include "tools/cli/validators.h"

namespace hevsize::client {

namespace v1 = hevsize::v1;

std::string Lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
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

namespace {

constexpr size_t kMaxCycleCsvBytes = 4u << 20;  // PutCycleRequest.csv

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
  double soc_step = 0, beta = 0, pack_wear_g_per_kwh = 0;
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
  sub->add_option("--pack-wear-g-per-kwh", a.pack_wear_g_per_kwh,
                  "DP wear price [g of fuel per kWh of pack per pack life]: the DP minimizes fuel + this x pack kWh x "
                  "battery damage; 0: fuel only; profile hevsize-2027 only; range [0, 1e8]; default 0")
      ->check(FiniteRange(0, 1e8));
  sub->add_option("--profile", cl.profile, "model profile: paper-2012, hevsize-2026 or hevsize-2027; default: the server's (hevsize-2027)")
      ->check(cli::OneOf({"paper-2012", "hevsize-2026", "hevsize-2027"}));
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
                       "write the DP trajectory on the first cycle as CSV (the trajectory table: stage,time_s,"
                       "speed_mps,gear,shift,soc,...,fuel_rate_g_s, as hevsize-engine evaluate --trajectory)");
  CLI::App* lookup =
      add("lookup",
          "which designs the cache already holds (never computes); cycles and DP settings must be those of the "
          "evaluation to find it",
          {0, 0, ""});
  lookup->add_option("--design", cl->designs, "SPEC (repeatable), as for evaluate");
  lookup->add_option("--designs-file", a->designs_file, "one SPEC a line, '#' comments");
  AddEvaluationFlags(*a, lookup);
  CLI::App* exp = add("export",
                      "every evaluation of a study, in evaluation order, as CSV (the evaluations table of "
                      "docs/reference/tables.md; fuel empty unless OPTIMAL) or with "
                      "--json as one ListEvaluationsResponse in proto3 JSON (every page in one); to stdout or FILE "
                      "(written once every page has arrived)",
                      {1, 1, "ID"});
  exp->add_flag("--csv", cl->csv, "CSV: mot_tor,...,i0,status,objective,l_per_100km,fuel_g,mass,cost,tco_usd,...,key,cache_hit");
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
  if (given("--pack-wear-g-per-kwh")) cl.pack_wear_g_per_kwh = a->pack_wear_g_per_kwh;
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
// Inputs (the study's in commands_study.cc, the evaluations' in
// commands_evaluations.cc)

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

// ---------------------------------------------------------------------------
// Running (the study commands in commands_study.cc, the evaluation commands
// in commands_evaluations.cc)

int Session::Run() {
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

int Session::BadInput(const Status& s) {
  err_ << "hevsize: " << OneLine(s.message()) << "\n";
  return kExitBadInput;
}

int Session::Fail(const grpc::Status& s) {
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

void Session::PrintJson(const google::protobuf::Message& m) { out_ << api::MessageToJsonText(m); }

int Session::Cycles() {
  return CallAndPrint(&v1::SizingService::StubInterface::ListCycles, v1::ListCyclesRequest(), &CyclesTable);
}

int Session::Info() {
  return CallAndPrint(&v1::SizingService::StubInterface::GetServerInfo, v1::GetServerInfoRequest(),
                      &ServerInfoText);
}

int Session::UploadCycle() {
  const std::string& path = Arg(0);
  auto csv = ReadFile(path, kMaxCycleCsvBytes, "upload-cycle");
  if (!csv.ok()) return BadInput(csv.status());
  v1::PutCycleRequest request;
  request.set_name(inv_.name ? *inv_.name : DeriveCycleName(path));
  if (Status s = api::ValidateCycleName(request.name(), "--name"); !s.ok()) return BadInput(s);
  request.set_csv(std::move(*csv));
  v1::Cycle cycle;
  if (grpc::Status s = Call(&v1::SizingService::StubInterface::PutCycle, request, &cycle); !s.ok()) return Fail(s);
  // Accepted, but implausible (docs/reference/drive-cycle-csv.md#warnings).
  for (const std::string& w : cycle.warnings()) err_ << "hevsize: warning: cycle " << cycle.name() << ": " << w << "\n";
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
