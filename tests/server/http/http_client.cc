// Copyright 2026 The hevsize Authors.
#include "tests/server/http/http_client.h"

#include <httplib.h>

#include <chrono>

#include <gtest/gtest.h>

namespace hevsize::testing {

namespace {

httplib::Headers ToHeaders(const HttpHeaders& headers) {
  httplib::Headers h;
  for (const auto& [k, v] : headers) h.emplace(k, v);
  return h;
}

}  // namespace

HttpResult HttpGet(int port, const std::string& path, const HttpHeaders& headers) {
  httplib::Client client("127.0.0.1", port);
  client.set_connection_timeout(30, 0);
  client.set_read_timeout(30, 0);
  HttpResult out;
  auto res = client.Get(path.c_str(), ToHeaders(headers));
  if (!res) return out;
  out.status = res->status;
  out.body = res->body;
  for (const auto& [k, v] : res->headers) out.headers[k] = v;
  return out;
}

SseResult ReadSse(int port, const std::string& path, const HttpHeaders& headers,
                  const std::function<bool(const SseResult&)>& stop, double timeout_s) {
  httplib::Client client("127.0.0.1", port);
  client.set_connection_timeout(30, 0);
  client.set_read_timeout(static_cast<time_t>(timeout_s), 0);
  SseResult out;
  std::string buffer;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  bool stopped = false;
  auto res = client.Get(
      path.c_str(), ToHeaders(headers),
      [&](const httplib::Response& r) {
        out.status = r.status;
        return true;
      },
      [&](const char* data, size_t n) {
        if (out.status != 200) {
          out.error_body.append(data, n);
          return true;
        }
        buffer.append(data, n);
        std::size_t cut;
        while ((cut = buffer.find("\n\n")) != std::string::npos) {
          const std::string block = buffer.substr(0, cut);
          buffer.erase(0, cut + 2);
          SseEvent e;
          bool any = false;
          std::size_t at = 0;
          while (at <= block.size()) {
            std::size_t nl = block.find('\n', at);
            if (nl == std::string::npos) nl = block.size();
            const std::string line = block.substr(at, nl - at);
            at = nl + 1;
            if (line.empty()) continue;
            if (line[0] == ':') {
              ++out.comments;
              continue;
            }
            const std::size_t colon = line.find(':');
            const std::string field = line.substr(0, colon);
            std::string value = colon == std::string::npos ? "" : line.substr(colon + 1);
            if (!value.empty() && value[0] == ' ') value.erase(0, 1);
            if (field == "id") {
              e.id = value;
              any = true;
            } else if (field == "event") {
              e.event = value;
              any = true;
            } else if (field == "data") {
              e.data += (e.data.empty() ? "" : "\n") + value;
              any = true;
            }
          }
          if (!any || (e.data.empty() && e.id.empty() && e.event == "message")) continue;  // e.g. "retry:"
          if (e.event == "end") out.ended = true;
          out.events.push_back(std::move(e));
          if (out.ended) {
            stopped = true;
            return false;
          }
        }
        if (stop && stop(out)) {
          stopped = true;
          return false;
        }
        if (std::chrono::steady_clock::now() > deadline) return false;
        return true;
      });
  if (!res && !stopped && out.status == 0) return out;  // no answer
  if (!stopped && !out.ended && std::chrono::steady_clock::now() > deadline) {
    ADD_FAILURE() << "the event stream " << path << " did not end within " << timeout_s << " s";
  }
  return out;
}

}  // namespace hevsize::testing
