// Copyright 2026 The hevsize Authors.
#include "server/http/http_server.h"

#include <httplib.h>

#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <utility>

#include "api/display.h"
#include "engine/common/log.h"
#include "server/http/dashboard_assets.h"

namespace hevsize::server {

namespace {

constexpr log::Logger kLog("http");

// The page's headers: nothing from elsewhere may load (the page's own
// files, inline SVG from the API, no inline script).
void SetPageHeaders(httplib::Response& res) {
  res.set_header("Content-Security-Policy",
                 "default-src 'self'; img-src 'self' data:; style-src 'self' 'unsafe-inline'; "
                 "connect-src 'self'; frame-ancestors 'none'");
  res.set_header("X-Content-Type-Options", "nosniff");
  res.set_header("Cache-Control", "no-cache");
}

void Reply(const HttpReply& r, httplib::Response& res) {
  res.status = r.status;
  SetPageHeaders(res);
  res.set_content(r.body, r.content_type.c_str());
}

// The Server-Timing header (https://www.w3.org/TR/server-timing/): the
// handler's time, which the browser's Performance API shows per request.
void SetServerTiming(std::chrono::steady_clock::time_point t0, httplib::Response& res) {
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  char text[64];
  std::snprintf(text, sizeof text, "app;dur=%.3f", ms);
  res.set_header("Server-Timing", text);
}

// The request's query parameters, each name once.
grpc::Status Params(const httplib::Request& req, QueryParams* out) {
  for (const auto& [name, value] : req.params) {
    if (!out->emplace(name, value).second) {
      return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                          "query parameter '" + api::DisplayString(name, 64) + "' is given twice");
    }
  }
  return grpc::Status::OK;
}

}  // namespace

Status CheckHttpAddress(const std::string& address) {
  const std::size_t colon = address.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == address.size()) {
    return InvalidArgumentError("--http-listen = '" + address + "' is not HOST:PORT");
  }
  const std::string port = address.substr(colon + 1);
  if (port.find_first_not_of("0123456789") != std::string::npos || port.size() > 5 || std::stoi(port) > 65535) {
    return InvalidArgumentError("--http-listen = '" + address + "': port '" + port + "' is not in [0, 65535]");
  }
  return OkStatus();
}

struct HttpServer::Impl {
  DashboardApi* api;
  StudyEventFeed* feed;
  HttpServerOptions options;
  int pool_threads = 0;
  httplib::Server server;
  std::unique_ptr<HttpGate> gate;
  std::string socket_dir;  // the private directory of the internal socket
  std::thread thread;
  bool stopped = false;
};

HttpServer::HttpServer(DashboardApi* api, StudyEventFeed* feed, int max_event_streams, HttpServerOptions options)
    : impl_(std::make_unique<Impl>()) {
  impl_->api = api;
  impl_->feed = feed;
  impl_->options = std::move(options);
  impl_->pool_threads = impl_->options.threads + max_event_streams;
}

HttpServer::~HttpServer() { Stop(); }

Status HttpServer::Start() {
  HEVSIZE_RETURN_IF_ERROR(CheckHttpAddress(impl_->options.listen));
  Impl* const impl = impl_.get();
  httplib::Server& svr = impl->server;
  const int threads = impl->pool_threads;
  svr.new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<size_t>(threads)); };
  // The internal socket: the gate connects once per request, so its
  // listen backlog is raised from cpp-httplib's 5 once bound.
  socket_t listener = INVALID_SOCKET;
  svr.set_address_family(AF_UNIX);
  svr.set_socket_options([&listener](socket_t sock) { listener = sock; });
  svr.set_payload_max_length(impl->options.limits.max_body_bytes);
  svr.set_keep_alive_max_count(1);
  svr.set_read_timeout(10, 0);
  svr.set_write_timeout(10, 0);

  // The live feed first (the API route below would match it too).
  svr.Get(R"(/api/v1/studies/([^/]+)/events)", [impl](const httplib::Request& req, httplib::Response& res) {
    const auto t0 = std::chrono::steady_clock::now();
    std::string caller;
    if (grpc::Status s = impl->api->Authorize(req.get_header_value("Authorization"), &caller); !s.ok()) {
      return Reply(ErrorReply(s), res);
    }
    if (caller.empty()) caller = "peer:" + req.get_header_value("X-Hevsize-Peer");  // as WatchStudy names a peer
    QueryParams params;
    grpc::Status s = Params(req, &params);
    if (s.ok()) s = CheckKnownParams(params, "after");
    long long after = 0;
    if (s.ok()) s = IntParam(params, "after", 0, INT64_MAX, 0, &after);
    if (s.ok() && req.has_header("Last-Event-ID")) {  // a reconnecting EventSource: it wins over ?after=
      QueryParams header{{"Last-Event-ID", req.get_header_value("Last-Event-ID")}};
      s = IntParam(header, "Last-Event-ID", 0, INT64_MAX, 0, &after);
    }
    std::unique_ptr<StudyEventFeed::Stream> stream;
    if (s.ok()) s = impl->feed->Open(req.matches[1], after, caller, &stream);
    if (!s.ok()) return Reply(ErrorReply(s), res);
    SetServerTiming(t0, res);  // the time to open the stream
    std::shared_ptr<StudyEventFeed::Stream> shared(std::move(stream));
    res.set_header("Cache-Control", "no-cache");
    res.set_header("X-Accel-Buffering", "no");
    res.set_header("X-Content-Type-Options", "nosniff");
    res.set_chunked_content_provider(
        "text/event-stream",
        [shared](size_t /*offset*/, httplib::DataSink& sink) {
          shared->Run([&sink](std::string_view text) { return sink.write(text.data(), text.size()); });
          sink.done();
          return true;
        },
        [shared](bool /*success*/) mutable { shared.reset(); });
  });

  svr.Get(R"(/api/v1/.*)", [impl](const httplib::Request& req, httplib::Response& res) {
    const auto t0 = std::chrono::steady_clock::now();
    QueryParams params;
    if (grpc::Status s = Params(req, &params); !s.ok()) {
      Reply(ErrorReply(s), res);
    } else {
      Reply(impl->api->Get(req.path, params, req.get_header_value("Authorization")), res);
    }
    SetServerTiming(t0, res);
  });

  svr.Get(R"(/[A-Za-z0-9_.\-]*)", [](const httplib::Request& req, httplib::Response& res) {
    const DashboardAsset* asset = FindDashboardAsset(req.path);
    if (asset == nullptr) {
      return Reply(ErrorReply(grpc::Status(grpc::StatusCode::NOT_FOUND,
                                           "no page at '" + api::DisplayString(req.path, 128) + "'")),
                   res);
    }
    SetPageHeaders(res);
    res.set_content(std::string(asset->body), std::string(asset->content_type).c_str());
  });

  // cpp-httplib's own answers (an unknown route 404, a malformed request
  // 400, its size limits 413/414) with a JSON body whose code is the status.
  svr.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
    if (!res.body.empty()) return;
    const int status = res.status;
    const HttpReply r =
        status == 404 ? ErrorReply(grpc::Status(grpc::StatusCode::NOT_FOUND,
                                                "no endpoint at '" + api::DisplayString(req.path, 128) + "'"))
        : status == 400
            ? ErrorReply(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                                      "the dashboard only answers well-formed GET requests (HTTP 400)"))
            : HttpErrorReply(status, "the dashboard only answers GET requests within its size limits (HTTP " +
                                         std::to_string(status) + ")");
    res.set_content(r.body, r.content_type.c_str());
    res.status = status;
  });
  svr.set_exception_handler([](const httplib::Request& req, httplib::Response& res, std::exception_ptr ep) {
    std::string what = "(not a std::exception)";
    try {
      if (ep) std::rethrow_exception(ep);
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
    }
    kLog.Error("an exception escaped a dashboard handler; answered INTERNAL", {{"path", req.path}, {"exception", what}});
    Reply(ErrorReply(grpc::Status(grpc::StatusCode::INTERNAL,
                                  "internal error in the dashboard; the server logged it and keeps serving")),
          res);
  });

  const std::string& listen = impl->options.listen;
  const std::size_t colon = listen.rfind(':');
  std::string host = listen.substr(0, colon);
  if (host.size() > 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
  const int want = std::atoi(listen.c_str() + colon + 1);

  char dir[] = "/tmp/hevsize-http-XXXXXX";  // mode 0700: no other user reaches the server past the gate
  if (::mkdtemp(dir) == nullptr) {
    return Status(StatusCode::kUnavailable, "--http-listen " + listen + ": cannot create a private directory in /tmp");
  }
  impl->socket_dir = dir;
  const std::string path = impl->socket_dir + "/http.sock";
  // (the port is ignored for AF_UNIX, but 0 would ask cpp-httplib for the bound TCP port)
  if (!svr.bind_to_port(path, 80) || listener == INVALID_SOCKET) {
    return Status(StatusCode::kUnavailable, "--http-listen " + listen + ": cannot bind the internal socket " + path);
  }
  ::listen(listener, SOMAXCONN);
  svr.set_socket_options([](socket_t) {});  // `listener` is gone after Start
  DashboardApi* const api = impl->api;
  impl->gate = std::make_unique<HttpGate>(impl->options.limits, [api](const std::string& authorization) {
    return api->Authorize(authorization).ok();
  });
  HEVSIZE_RETURN_IF_ERROR(impl->gate->Start(host, want, path));
  port_ = impl->gate->port();
  // cpp-httplib's stop() does nothing before its loop runs: wait for it, so
  // that a Stop right after Start cannot leave the loop running.
  impl->thread = std::thread([impl] { impl->server.listen_after_bind(); });
  for (int ms = 0; !svr.is_running() && ms < 5000; ++ms) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  return OkStatus();
}

void HttpServer::Stop() {
  if (!impl_ || impl_->stopped) return;
  impl_->stopped = true;
  impl_->feed->Shutdown();  // open streams return from Run, their threads come free
  if (impl_->gate) impl_->gate->Stop();
  impl_->server.stop();
  if (impl_->thread.joinable()) impl_->thread.join();
  if (!impl_->socket_dir.empty()) {
    std::error_code ignored;
    std::filesystem::remove_all(impl_->socket_dir, ignored);
  }
}

}  // namespace hevsize::server
