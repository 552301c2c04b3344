// Copyright 2026 The hevsize Authors.
#include "server/app/server_config.h"

#include <cstdlib>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "client/credentials.h"
#include "engine/common/version.h"
#include "server/app/listener.h"
#include "server/observability/metrics.h"
#include "server/security/tls.h"
#include "tools/cli/validators.h"

namespace hevsize::server {
namespace {

// The flags of the server roles, bound to `c` (and `*role`, parsed after).
std::unique_ptr<CLI::App> MakeServerApp(ServerConfig* c, std::string* role) {
  auto app = std::make_unique<CLI::App>("hevsize-server: the long-running sizing service (gRPC, hevsize.v1.SizingService).",
               "hevsize-server");
  app->set_version_flag("--version", std::string("hevsize-server ") + hevsize::kVersion, "Print the version and exit");
  app->add_option("--listen", c->listen, "HOST:PORT to listen on (port 0: any free port; see --port-file)")
      ->capture_default_str();
  app->add_option("--db", c->db, "SQLite database file; its directories are created")->capture_default_str();
  app->add_option("--workers", c->workers, "DP evaluations computed at once (default: the number of cores)")
      ->capture_default_str()
      ->check(hevsize::cli::IntRange(1, 256));
  app->add_option("--concurrent-studies", c->concurrent_studies, "Studies run at once")
      ->capture_default_str()
      ->check(hevsize::cli::IntRange(1, 64));
  app->add_option("--queue-size", c->queue_size, "Studies that may wait in the queue; more are RESOURCE_EXHAUSTED")
      ->capture_default_str()
      ->check(hevsize::cli::IntRange(1, 100000));
  app->add_option("--max-dp-memory-mb", c->limits.max_dp_memory_mb,
                 "Working memory of one DP solve at most [MiB]; a request estimated beyond it is RESOURCE_EXHAUSTED")
      ->capture_default_str()
      ->check(hevsize::cli::IntRange(1, 1048576));
  app->add_option("--max-cycle-samples", c->limits.max_cycle_samples,
                 "Samples of one cycle at most; a longer cycle is RESOURCE_EXHAUSTED")
      ->capture_default_str()
      ->check(hevsize::cli::IntRange(2, 100000000));
  app->add_option("--max-study-memory-mb", c->limits.max_study_memory_mb,
                 "Estimated memory of one study at most [MiB] (its Latin hypercube, records and response surface); "
                 "a spec estimated beyond it is RESOURCE_EXHAUSTED")
      ->capture_default_str()
      ->check(hevsize::cli::IntRange(16, 1048576));
  app->add_option("--max-study-evaluations", c->limits.max_study_evaluations,
                 "DP-evaluated designs one study may plan at most; a spec planning more is RESOURCE_EXHAUSTED")
      ->capture_default_str()
      ->check(hevsize::cli::IntRange(1, 100000000));
  app->add_flag("--allow-insecure-listen", c->allow_insecure_listen,
                "Evaluator role: run without --tokens on a non-loopback --listen (anyone who reaches the port may "
                "use its cores); without it such an evaluator refuses to start");
  app->add_option("--max-watch-streams", c->service_limits.max_watch_streams,
                 "WatchStudy streams open at once in total; one more is RESOURCE_EXHAUSTED")
      ->capture_default_str()
      ->check(hevsize::cli::IntRange(1, 10000000));
  app->add_option("--max-watch-streams-per-caller", c->service_limits.max_watch_streams_per_caller,
                 "WatchStudy streams open at once per caller (its token NAME under --tokens, else its peer "
                 "address without the port); one more is RESOURCE_EXHAUSTED")
      ->capture_default_str()
      ->check(hevsize::cli::IntRange(1, 10000000));
  app->add_option("--max-queued-studies-per-owner", c->max_queued_studies_per_owner,
                 "Studies one owner (token NAME; without --tokens all callers together) may have queued; one "
                 "more is RESOURCE_EXHAUSTED")
      ->capture_default_str()
      ->check(hevsize::cli::IntRange(1, 100000));
  app->add_option("--max-study-restarts", c->max_study_restarts,
                 "Starts of a study's run that the server did not survive (it crashed, aborted or was killed) "
                 "after which start-up marks the study FAILED instead of replaying it")
      ->capture_default_str()
      ->check(hevsize::cli::IntRange(1, 1000));
  app->add_option("--max-message-bytes", c->max_message_bytes,
                 "Largest request message the server receives [bytes]; a larger one is RESOURCE_EXHAUSTED")
      ->capture_default_str()
      ->check(hevsize::cli::IntRange(1024, 1073741824));
  app->add_option("--cycles-dir", c->cycles_dir, "Directory whose *.csv cycles are shipped under their file names")
      ->capture_default_str();
  app->add_option("--port-file", c->port_file, "Write the bound port to this file (atomically) once listening")
      ->capture_default_str();
  app->add_option("--log-format", c->log_format, "Log line format on stderr")
      ->capture_default_str()
      ->check(hevsize::cli::OneOf({"logfmt", "json"}));
  app->add_option("--log-level", c->log_level, "Least severe level logged")
      ->capture_default_str()
      ->check(hevsize::cli::OneOf({"debug", "info", "warning", "error"}));
  app->add_option("--metrics-listen", c->metrics_listen,
                 "HOST:PORT serving Prometheus metrics at /metrics (e.g. 127.0.0.1:9464; port 0: any free "
                 "port, logged); default: no metrics port")
      ->capture_default_str()
      ->check(CLI::Validator(
          [](const std::string& v) { return CheckMetricsAddress(v).ok() ? "" : "not HOST:PORT: " + v; },
          "HOST:PORT"));
  app->add_option("--http-listen", c->http.listen,
                 "HOST:PORT serving the dashboard (the page, its JSON API and live event streams; e.g. "
                 "127.0.0.1:8080; port 0: any free port, logged and written to --http-port-file); read-only, "
                 "under --tokens every API call needs a token of any role; default: no dashboard")
      ->check(CLI::Validator(
          [](const std::string& v) { return CheckHttpAddress(v).ok() ? "" : "not HOST:PORT: " + v; },
          "HOST:PORT"));
  app->add_option("--http-port-file", c->http_port_file,
                 "Write the dashboard's bound port to this file (atomically) once listening");
  app->add_option("--http-max-event-streams", c->http_events.max_streams,
                 "Dashboard event streams (server-sent events) open at once; each holds one dashboard thread and "
                 "one --max-watch-streams slot; one more is RESOURCE_EXHAUSTED (HTTP 429)")
      ->capture_default_str()
      ->check(hevsize::cli::IntRange(1, 10000));
  app->add_option("--http-threads", c->http.threads, "Dashboard threads for requests other than event streams")
      ->capture_default_str()
      ->check(hevsize::cli::IntRange(2, 256));
  app->add_option("--http-header-timeout-s", c->http.limits.header_timeout_s,
                 "A dashboard connection must complete its request line and headers this long after it is "
                 "accepted (or after its previous response) [s]; then 408 and closed")
      ->capture_default_str()
      ->check(hevsize::cli::IntRange(1, 3600));
  app->add_option("--http-idle-timeout-s", c->http.limits.idle_timeout_s,
                 "A keep-alive dashboard connection without a new request is closed after this long [s]")
      ->capture_default_str()
      ->check(hevsize::cli::IntRange(1, 3600));
  app->add_option("--http-max-connections", c->http.limits.max_connections,
                 "Dashboard connections open at once; beyond it the oldest one still sending its headers is "
                 "evicted, or the new one answered 503 when none is")
      ->capture_default_str()
      ->check(hevsize::cli::IntRange(2, 65536));
  app->add_option("--http-max-unauthenticated", c->http.limits.max_unauthenticated,
                 "Dashboard connections still sending their headers that have not yet sent a complete, authorized "
                 "request; beyond it the oldest such connection is evicted (503); at most --http-max-connections")
      ->capture_default_str()
      ->check(hevsize::cli::IntRange(1, 65536));
  app->add_option("--http-heartbeat-ms", c->http_events.heartbeat_ms,
                 "An event stream sends a heartbeat comment after this long without an event [ms]")
      ->capture_default_str()
      ->check(hevsize::cli::IntRange(10, 600000));
  app->add_option("--probe", c->probe,
                 "Only check the health (grpc.health.v1, plaintext) of the server at HOST:PORT: print its "
                 "status, exit 0 when SERVING, else 1");
  app->add_option("--tls-cert", c->tls.cert,
                 "PEM certificate chain: serve TLS (with --tls-key); re-read every --tls-reload-s seconds and used "
                 "for new connections when it changed; default: plaintext");
  app->add_option("--tls-key", c->tls.key, "PEM private key of --tls-cert (unencrypted; re-read like it)");
  app->add_option("--tls-client-ca", c->tls.client_ca,
                 "PEM CA bundle: require a client certificate signed by it (mutual TLS); default: none requested");
  app->add_option("--tls-reload-s", c->tls.reload_s, "Seconds between checks of the TLS files for changes")
      ->capture_default_str()
      ->check(hevsize::cli::IntRange(1, 86400));
  app->add_option("--tokens", c->tokens_file,
                 "Token file, one 'NAME ROLE SHA256HEX' a line (ROLE reader|submitter|admin; the SHA-256 of each "
                 "token, not the token; '#' comments): every call but health checks needs 'authorization: Bearer "
                 "TOKEN' (UNAUTHENTICATED, PERMISSION_DENIED); studies record their token NAME as owner. "
                 "Default: none, every call allowed");
  app->add_option("--role", *role,
                 "server: the sizing service with its database; evaluator: a stateless DP evaluator replica "
                 "(internal EvaluatorService, no database; docs/design/scale-out.md)")
      ->capture_default_str()
      ->check(hevsize::cli::OneOf({"server", "evaluator"}));
  app->add_option("--max-connection-age-s", c->max_connection_age_s,
                 "Evaluator role: close each connection after this many seconds (running calls finish), so that "
                 "coordinators re-resolve and find new replicas")
      ->capture_default_str()
      ->check(hevsize::cli::IntRange(1, 86400));
  app->add_option("--evaluators", c->remote.target,
                 "gRPC target of evaluator replicas for the cache misses (round_robin, health-checked), e.g. "
                 "dns:///hevsize-evaluators.NS.svc.cluster.local:50052 or ipv4:127.0.0.1:50061,127.0.0.1:50062; "
                 "default: none, every evaluation on --workers");
  app->add_option("--evaluator-concurrency", c->remote.concurrency,
                 "Remote evaluations in flight at once (set it to the evaluators' --workers in total)")
      ->capture_default_str()
      ->check(hevsize::cli::IntRange(1, 1024));
  app->add_option("--evaluator-deadline-s", c->remote.deadline_s,
                 "Deadline of one remote evaluation, retries included [s]; then it is computed locally")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 86400.0));
  app->add_option("--evaluator-tls-ca", c->remote.security.tls_ca,
                 "PEM CA bundle of the evaluators' certificates: TLS to the evaluators; default: plaintext");
  app->add_option("--evaluator-tls-cert", c->remote.security.tls_cert,
                 "PEM client certificate for evaluators with --tls-client-ca (with --evaluator-tls-key)");
  app->add_option("--evaluator-tls-key", c->remote.security.tls_key, "PEM private key of --evaluator-tls-cert");
  app->add_option("--evaluator-token-file", c->evaluator_token_file,
                 "File whose first line is the bearer token (submitter or admin) sent to evaluators with --tokens");
  return app;
}

// The flags of the other role that a role refuses, and why.
constexpr const char* kServerOnlyFlags[] = {
    "--db", "--max-study-restarts", "--evaluators", "--cycles-dir", "--concurrent-studies", "--queue-size", "--evaluator-concurrency",
    "--evaluator-deadline-s", "--evaluator-tls-ca", "--evaluator-tls-cert", "--evaluator-tls-key",
    "--evaluator-token-file", "--http-listen", "--http-port-file", "--http-max-event-streams", "--http-threads",
    "--http-heartbeat-ms", "--http-header-timeout-s", "--http-idle-timeout-s", "--http-max-connections",
    "--http-max-unauthenticated", "--max-study-memory-mb", "--max-study-evaluations"};
constexpr const char* kEvaluatorLinkFlags[] = {"--evaluator-tls-ca", "--evaluator-tls-cert", "--evaluator-tls-key",
                                               "--evaluator-token-file"};

Status RoleFlagsError(const ServerConfig& c) {
  if (c.role == ServerRole::kEvaluator) {
    for (const char* flag : kServerOnlyFlags) {
      if (c.given.count(flag) > 0) {
        return InvalidArgumentError(std::string(flag) +
                                    ": not a flag of --role evaluator (it has no database and no studies)");
      }
    }
  } else if (c.given.count("--max-connection-age-s") > 0) {
    return InvalidArgumentError("--max-connection-age-s: only for --role evaluator");
  }
  if (c.remote.target.empty()) {
    for (const char* flag : kEvaluatorLinkFlags) {
      if (c.given.count(flag) > 0) return InvalidArgumentError(std::string(flag) + " needs --evaluators");
    }
  }
  return OkStatus();
}

// The client's credential messages name its own flags (--tls-ca ...): name
// the server's (--evaluator-tls-ca ...).
std::string AsEvaluatorFlags(std::string m) {
  for (const char* f : {"--tls-ca", "--tls-cert", "--tls-key"}) {
    for (size_t pos = m.find(f); pos != std::string::npos; pos = m.find(f, pos + 13)) {
      m.replace(pos, 2, "--evaluator-");
    }
  }
  return m;
}

}  // namespace

std::string DefaultDbPath() {
  std::string base;
  if (const char* x = std::getenv("XDG_DATA_HOME"); x != nullptr && *x) {
    base = x;
  } else if (const char* h = std::getenv("HOME"); h != nullptr && *h) {
    base = std::string(h) + "/.local/share";
  } else {
    base = "/tmp";
  }
  return base + "/hevsize/hevsize.db";
}

Status ValidateServerConfig(ServerConfig* c) {
  if (Status s = RoleFlagsError(*c); !s.ok()) return s;
  // An evaluator is a trust boundary: beyond loopback it needs tokens
  // (docs/operations/security.md#evaluators).
  if (c->role == ServerRole::kEvaluator && c->tokens_file.empty() && !c->allow_insecure_listen &&
      !IsLoopbackHost(HostOf(c->listen))) {
    return InvalidArgumentError("--listen " + c->listen +
                                ": an evaluator listening beyond loopback needs --tokens FILE (its callers' bearer "
                                "tokens), or --allow-insecure-listen to run it open to anyone who reaches the port");
  }
  if (Status s = ValidateTlsServerFiles(c->tls); !s.ok()) return s;
  if (Status s = CheckHttpLimits(c->http.limits); !s.ok()) return s;
  c->tokens = nullptr;
  if (!c->tokens_file.empty()) {
    auto loaded = TokenTable::Load(c->tokens_file);  // its errors never name the path
    if (!loaded.ok()) return loaded.status();
    c->tokens = std::make_shared<const TokenTable>(std::move(*loaded));
  }
  if (!c->remote.target.empty()) {
    if (!c->evaluator_token_file.empty()) {
      auto token = client::ReadToken(c->evaluator_token_file, nullptr);
      if (!token.ok()) {
        std::string m = token.status().message();
        if (m.rfind("--token-file: ", 0) == 0) m = m.substr(14);
        return InvalidArgumentError("--evaluator-token-file: " + m);
      }
      c->remote.security.token = *token;
    }
    if (auto creds = client::MakeChannelCredentials(c->remote.security); !creds.ok()) {
      return InvalidArgumentError(AsEvaluatorFlags(creds.status().message()));
    }
  }
  return OkStatus();
}

CommandLine ParseServerCommandLine(const std::vector<std::string>& args, int hardware_threads) {
  CommandLine out;
  ServerConfig& c = out.config;
  c.db = DefaultDbPath();
  c.workers = hardware_threads < 1 ? 1 : hardware_threads;
  std::string role = "server";
  const std::unique_ptr<CLI::App> app = MakeServerApp(&c, &role);
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 takes the arguments in reverse
  try {
    app->parse(reversed);
  } catch (const CLI::ParseError& e) {
    // --help and --version print to stdout and exit 0; every parse error
    // (its message names the flag) exits 2.
    std::ostringstream o, err;
    app->exit(e, o, err);  // the --help or --version text into `o`
    if (e.get_exit_code() == 0) {
      out.exit_code = 0;
      out.text = o.str();
    } else {
      out.exit_code = 2;
      out.text = std::string("hevsize-server: ") + e.what() + "\nRun 'hevsize-server --help' for the flags.\n";
    }
    return out;
  }
  c.role = role == "evaluator" ? ServerRole::kEvaluator : ServerRole::kServer;
  for (const CLI::Option* option : app->get_options()) {
    if (option->count() > 0) c.given.insert(option->get_name());
  }
  if (Status s = ValidateServerConfig(&c); !s.ok()) {
    out.exit_code = 2;
    out.text = "hevsize-server: " + s.message() + "\n";
  }
  return out;
}

}  // namespace hevsize::server
