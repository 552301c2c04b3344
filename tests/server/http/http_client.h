// Copyright 2026 The hevsize Authors.
//
// The dashboard tests' HTTP client (cpp-httplib's, on 127.0.0.1 only): plain
// GETs and a server-sent-events reader that parses the stream into events.
#ifndef HEVSIZE_TESTS_SERVER_HTTP_HTTP_CLIENT_H_
#define HEVSIZE_TESTS_SERVER_HTTP_HTTP_CLIENT_H_

#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace hevsize::testing {

using HttpHeaders = std::vector<std::pair<std::string, std::string>>;

struct HttpResult {
  int status = 0;  // 0: no answer (connection refused, timeout)
  std::string body;
  std::map<std::string, std::string> headers;  // the last value of each name
  std::string header(const std::string& name) const {
    auto it = headers.find(name);
    return it == headers.end() ? "" : it->second;
  }
};

// GET http://127.0.0.1:PORT`path` (path with its query), 30 s timeouts.
HttpResult HttpGet(int port, const std::string& path, const HttpHeaders& headers = {});

// One server-sent event as a client sees it (data lines joined with "\n").
struct SseEvent {
  std::string id;
  std::string event = "message";
  std::string data;
};

struct SseResult {
  int status = 0;                // the response's HTTP status (0: no answer)
  std::string error_body;        // the body when status is not 200
  std::vector<SseEvent> events;  // in order; comments (heartbeats) not included
  int comments = 0;              // ": ..." lines seen (heartbeats)
  bool ended = false;            // an "end" event arrived
};

// Reads the event stream at `path` until an "end" event, until `stop`
// (called after each piece of the stream received, events and comments
// parsed; may be empty) returns true, until the server
// closes the stream, or `timeout_s` (then a test failure).
SseResult ReadSse(int port, const std::string& path, const HttpHeaders& headers,
                  const std::function<bool(const SseResult&)>& stop, double timeout_s = 120);

}  // namespace hevsize::testing

#endif  // HEVSIZE_TESTS_SERVER_HTTP_HTTP_CLIENT_H_
