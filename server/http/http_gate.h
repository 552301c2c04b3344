// Copyright 2026 The hevsize Authors.
//
// The dashboard listener's front gate (docs/design/dashboard.md#the-gate):
// it owns the public listening socket (--http-listen) and one epoll thread,
// reads each connection's request head without a thread per connection, and
// only hands complete requests to the HTTP server behind it (cpp-httplib on
// an AF_UNIX socket in a private directory), so that slow or hostile clients
// never hold one of the server's threads.
//
// Per connection:
//   header phase  the request line and headers (and a Content-Length body)
//                 are read into a buffer. Answered by the gate itself, then
//                 closed: 408 when the request is not complete within
//                 header_timeout_s of the accept (or of the end of the
//                 previous response), 414 for a request line beyond
//                 max_url_bytes, 431 for headers beyond max_header_bytes,
//                 413 for a body beyond max_body_bytes, 501 for a chunked
//                 request body. A keep-alive connection that sends no byte
//                 within idle_timeout_s of its previous response is closed
//                 silently.
//   forwarding    the request goes to the server with "Connection: close"
//                 and "X-Hevsize-Peer: ipv4:ADDR" (or "ipv6:[ADDR]", the
//                 client's address without the port; a client's own
//                 X-Hevsize-Peer is dropped); the response is pumped back
//                 (event streams too, as long as they last). When the client
//                 keeps the connection alive, the response's "Connection:
//                 close" becomes "keep-alive" and the connection re-enters
//                 the header phase after it: every request passes the limits.
//
// Caps, checked at each accept: beyond max_unauthenticated connections in
// the header phase that have not sent a complete request whose
// Authorization the `authorized` predicate accepts, the oldest such
// connection is evicted (503); beyond max_connections, the oldest connection
// in the header phase is evicted, and when every connection is past its
// header phase the new one is answered 503. Evicting the oldest rather than
// refusing the newest lets a real client in while tricklers fill the caps:
// it finishes its head within a round trip, long before it is the oldest.
//
// Error bodies are the API's JSON errors (server/http/http_api.h,
// HttpErrorReply). Thread-safe: Start once, then Stop once.
#ifndef HEVSIZE_SERVER_HTTP_HTTP_GATE_H_
#define HEVSIZE_SERVER_HTTP_HTTP_GATE_H_

#include <atomic>
#include <cstddef>
#include <functional>
#include <string>
#include <thread>

#include "engine/common/status.h"

namespace hevsize::server {

struct HttpLimits {
  // From the accept (or the end of the previous response) to the end of the
  // request head and body [s] (--http-header-timeout-s), [1, 3600]; default 10.
  int header_timeout_s = 10;
  // A keep-alive connection without a new request is closed after [s]
  // (--http-idle-timeout-s), [1, 3600]; default 5.
  int idle_timeout_s = 5;
  // Connections open at once (--http-max-connections), [2, 65536]; default
  // 256. Each takes two file descriptors while forwarding (RLIMIT_NOFILE).
  int max_connections = 256;
  // Header-phase connections without an authorized request yet
  // (--http-max-unauthenticated), [1, max_connections]; default 64.
  int max_unauthenticated = 64;
  // The request line, method and target and version [bytes]; default 8 KiB
  // (cpp-httplib's own limit of the target is 8 KiB too).
  std::size_t max_url_bytes = 8 * 1024;
  // The header lines after the request line [bytes]; default 16 KiB.
  std::size_t max_header_bytes = 16 * 1024;
  // A request's body (Content-Length) [bytes]; default 64 KiB.
  std::size_t max_body_bytes = 64 * 1024;
};

// OK when every field is in its range; INVALID_ARGUMENT naming the flag,
// the value and the range otherwise.
Status CheckHttpLimits(const HttpLimits& limits);

class HttpGate {
 public:
  // `authorized` is called on the gate's thread with a request's
  // Authorization header ("" when absent); it must not block.
  HttpGate(HttpLimits limits, std::function<bool(const std::string&)> authorized);
  ~HttpGate();  // Stop()

  // Binds `host`:`port` (port 0: any free port) and serves on its thread,
  // forwarding to the AF_UNIX socket at `upstream`. UNAVAILABLE naming the
  // address when it cannot bind.
  Status Start(const std::string& host, int port, const std::string& upstream);
  int port() const { return port_; }
  // Closes the listening socket and every connection, joins the thread.
  // Idempotent.
  void Stop();

 private:
  struct Loop;
  void Run();

  const HttpLimits limits_;
  const std::function<bool(const std::string&)> authorized_;
  std::string upstream_;
  int listen_fd_ = -1;
  int wake_fd_ = -1;
  int port_ = 0;
  std::thread thread_;
  std::atomic<bool> stopped_{false};
};

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_HTTP_HTTP_GATE_H_
