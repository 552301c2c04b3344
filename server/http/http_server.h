// Copyright 2026 The hevsize Authors.
//
// The dashboard's HTTP server (hevsize-server --http-listen HOST:PORT; off
// by default; docs/how-to/dashboard.md): cpp-httplib (Debian libcpp-httplib-dev
// 0.11) in the server process, serving
//
//   GET /                 the page (server/http/dashboard/: HTML, CSS and JS
//                         embedded into the binary at build time; it loads
//                         nothing from elsewhere)
//   GET /api/v1/...       the JSON API (server/http/http_api.h)
//   GET /api/v1/studies/{id}/events   server-sent events (server/http/http_events.h);
//                         resumes after the Last-Event-ID header or ?after=N
//
// Connections: the public socket belongs to the gate (server/http/http_gate.h:
// one epoll thread, the header timeout, the caps and the size limits of
// HttpLimits), which hands each complete request to cpp-httplib on an AF_UNIX
// socket in a private directory (mode 0700, removed by Stop), one request
// per internal connection (docs/design/dashboard.md#the-gate). The handlers
// name a client by the gate's X-Hevsize-Peer header.
//
// Threads: cpp-httplib runs each request on a thread of its pool (an event
// stream keeps its thread while it is open). The pool has
// HttpServerOptions::threads threads plus one per allowed event stream, so
// that open streams never starve ordinary requests. None of them is a gRPC
// thread, and the API reads through its own read-only store connections
// (server/app/coordinator.h), so the dashboard never blocks gRPC or the study
// writer.
//
// Only this file's .cc includes httplib.h (tests/check_include_boundaries).
// Thread-safe: Start once, then Stop once (from any thread).
#ifndef HEVSIZE_SERVER_HTTP_HTTP_SERVER_H_
#define HEVSIZE_SERVER_HTTP_HTTP_SERVER_H_

#include <memory>
#include <string>
#include <thread>

#include "engine/common/status.h"
#include "server/http/http_api.h"
#include "server/http/http_gate.h"
#include "server/http/http_events.h"

namespace hevsize::server {

struct HttpServerOptions {
  // HOST:PORT (--http-listen); port 0 binds any free port (see port()).
  std::string listen;
  // Threads for requests other than event streams, [2, 256]; default 8.
  int threads = 8;
  // The listener's timeouts, caps and size limits (--http-header-timeout-s,
  // --http-idle-timeout-s, --http-max-connections, --http-max-unauthenticated).
  HttpLimits limits;
};

// OK for "HOST:PORT" with a port in [0, 65535]; INVALID_ARGUMENT naming the
// flag otherwise.
Status CheckHttpAddress(const std::string& address);

class HttpServer {
 public:
  // `api` and `feed` outlive the server; `max_event_streams` is the feed's
  // EventFeedOptions::max_streams (the pool grows by that many threads).
  HttpServer(DashboardApi* api, StudyEventFeed* feed, int max_event_streams, HttpServerOptions options);
  ~HttpServer();  // Stop()

  // Binds and starts serving on a thread of its own. UNAVAILABLE naming the
  // address when it cannot bind.
  Status Start();
  // The bound port (after Start).
  int port() const { return port_; }
  // Ends the event streams (feed Shutdown), stops accepting, and waits for
  // the connections' threads. Idempotent.
  void Stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int port_ = 0;
};

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_HTTP_HTTP_SERVER_H_
