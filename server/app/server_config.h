// Copyright 2026 The hevsize Authors.
//
// hevsize-server's configuration: every flag as plain data with its default,
// the command-line parser that fills it, and the one validation function.
//
//   hevsize-server [--listen 127.0.0.1:50051] [--db PATH] [--workers N]
//                  [--concurrent-studies N] [--queue-size N] [--cycles-dir DIR]
//                  [--max-dp-memory-mb MB] [--max-cycle-samples N]
//                  [--max-study-memory-mb MB] [--max-study-evaluations N]
//                  [--port-file FILE] [--log-format logfmt|json]
//                  [--log-level debug|info|warning|error]
//                  [--metrics-listen HOST:PORT]
//                  [--http-listen HOST:PORT [--http-port-file FILE]
//                   [--http-max-event-streams N] [--http-threads N]
//                   [--http-heartbeat-ms MS] [--http-header-timeout-s S]
//                   [--http-idle-timeout-s S] [--http-max-connections N]
//                   [--http-max-unauthenticated N]]
//                                  the dashboard (server/http/http_server.h)
//                  [--tls-cert FILE --tls-key FILE [--tls-client-ca FILE]
//                   [--tls-reload-s N]] [--tokens FILE]
//                  [--evaluators TARGET [--evaluator-concurrency N]
//                   [--evaluator-deadline-s S] [--evaluator-tls-ca FILE
//                   [--evaluator-tls-cert FILE --evaluator-tls-key FILE]]
//                   [--evaluator-token-file FILE]]
//   hevsize-server --role evaluator [--listen HOST:PORT] [--workers N]
//                  [--max-connection-age-s S] [--metrics-listen HOST:PORT]
//                  [--tls-* ...] [--tokens FILE | --allow-insecure-listen]
//                  [--max-dp-memory-mb MB] [--max-cycle-samples N]
//                  [--port-file FILE] [--log-*]
//   hevsize-server admin --db PATH list|fail ID [--reason TEXT]|cancel ID
//                                      offline: the database of a stopped
//                                      server (server/app/admin.h)
//   hevsize-server --probe HOST:PORT   health check (grpc.health.v1): exit 0
//                                      when SERVING, else 1
//   hevsize-server -h|--help      every flag with its default and range; exit 0
//   hevsize-server --version      "hevsize-server <version>"; exit 0
//
// A bad flag or value exits 2 with one line naming the flag (the reference
// of every flag: docs/reference/hevsize-server.md).
//
// Thread safety: the functions are reentrant; a ServerConfig is plain data.
#ifndef HEVSIZE_SERVER_APP_SERVER_CONFIG_H_
#define HEVSIZE_SERVER_APP_SERVER_CONFIG_H_

#include <memory>
#include <set>
#include <string>
#include <vector>

#include "engine/common/status.h"
#include "server/evaluation/remote_evaluator.h"
#include "server/evaluation/request_pricing.h"
#include "server/http/http_events.h"
#include "server/http/http_server.h"
#include "server/rpc/sizing_service.h"
#include "server/security/auth.h"
#include "server/security/tls.h"

namespace hevsize::server {

enum class ServerRole {
  kServer,     // the sizing service with its database (a coordinator with --evaluators)
  kEvaluator,  // a stateless DP evaluator replica: EvaluatorService, no database
};

struct ServerConfig {
  ServerRole role = ServerRole::kServer;        // --role server|evaluator
  std::string listen = "127.0.0.1:50051";       // --listen HOST:PORT; port 0: any free port
  std::string db;                               // --db; default DefaultDbPath()
  int workers = 1;                              // --workers [1, 256]; default: the number of cores
  int concurrent_studies = 1;                   // --concurrent-studies [1, 64]
  int queue_size = 64;                          // --queue-size [1, 100000]
  int max_queued_studies_per_owner = 64;        // --max-queued-studies-per-owner [1, 100000]
  int max_study_restarts = 2;                   // --max-study-restarts [1, 1000]
  int max_message_bytes = 16 * 1024 * 1024;     // --max-message-bytes [1024, 2^30]
  std::string cycles_dir;                       // --cycles-dir: *.csv shipped under their names
  std::string port_file;                        // --port-file: the bound port, written atomically
  std::string log_format = "logfmt";            // --log-format logfmt|json
  std::string log_level = "info";               // --log-level debug|info|warning|error
  std::string metrics_listen;                   // --metrics-listen HOST:PORT; empty: no /metrics
  std::string probe;                            // --probe HOST:PORT: only check that server's health
  RequestLimits limits;                         // --max-dp-memory-mb, --max-cycle-samples, --max-study-*
  ServiceLimits service_limits;                 // --max-watch-streams[-per-caller]
  TlsServerFiles tls;                           // --tls-cert, --tls-key, --tls-client-ca, --tls-reload-s
  std::string tokens_file;                      // --tokens; empty: every call allowed
  HttpServerOptions http;                       // --http-listen, --http-threads, the listener's limits
  EventFeedOptions http_events;                 // --http-max-event-streams, --http-heartbeat-ms
  std::string http_port_file;                   // --http-port-file
  int max_connection_age_s = 300;               // --max-connection-age-s [1, 86400] (evaluator role)
  RemoteEvaluatorOptions remote;                // --evaluators, --evaluator-* (server role)
  std::string evaluator_token_file;             // --evaluator-token-file
  // --allow-insecure-listen: an evaluator on a non-loopback --listen without
  // --tokens starts (with a warning) instead of refusing (exit 2). The
  // server role accepts the flag and only warns either way.
  bool allow_insecure_listen = false;

  // The flags given on the command line (e.g. "--db"), for the checks of
  // flags that belong to one role only. Empty for a config built in code.
  std::set<std::string> given;

  // Filled by ValidateServerConfig from the files above: the token table of
  // --tokens (null without it) and, in remote.security.token, the token of
  // --evaluator-token-file.
  std::shared_ptr<const TokenTable> tokens;
};

// $XDG_DATA_HOME/hevsize/hevsize.db, else $HOME/.local/share/hevsize/hevsize.db,
// else /tmp/hevsize/hevsize.db.
std::string DefaultDbPath();

// Checks what the flags' own ranges cannot: the role's flags (a database flag
// under --role evaluator, --max-connection-age-s under the server role, an
// --evaluator-* flag without --evaluators), the TLS files, the dashboard's
// limits (CheckHttpLimits: --http-max-unauthenticated at most
// --http-max-connections), and loads the
// token files into `config->tokens` and `config->remote.security.token`.
// INVALID_ARGUMENT (or the file's error) whose message starts with the flag.
Status ValidateServerConfig(ServerConfig* config);

// What a command line asks for.
struct CommandLine {
  // >= 0: print `text` (stdout when 0: --help, --version; else stderr: the
  // error line, which names the flag) and exit with it. -1: run `config`.
  int exit_code = -1;
  std::string text;
  ServerConfig config;  // parsed and validated when exit_code is -1
};

// Parses argv[1..] into a validated ServerConfig. `hardware_threads` is the
// --workers default.
CommandLine ParseServerCommandLine(const std::vector<std::string>& args, int hardware_threads);

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_APP_SERVER_CONFIG_H_
