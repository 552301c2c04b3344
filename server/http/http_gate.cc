// Copyright 2026 The hevsize Authors.
#include "server/http/http_gate.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <memory>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "engine/common/log.h"
#include "server/http/http_api.h"

namespace hevsize::server {

namespace {

constexpr log::Logger kLog("http");

using Clock = std::chrono::steady_clock;

// Response bytes buffered per connection before the gate stops reading the
// server (the server then waits in its own write timeout).
constexpr std::size_t kMaxBuffered = 256 * 1024;
// A connection the gate answered itself is drained (its unread request
// discarded, so that closing does not reset the answer away) this long.
constexpr auto kDrain = std::chrono::seconds(2);
// A forwarding connection whose client reads nothing of a pending response
// for this long is closed (the server's write timeout is 10 s too).
constexpr auto kWriteStall = std::chrono::seconds(10);

bool IEquals(std::string_view a, std::string_view b) {
  return a.size() == b.size() &&
         std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) { return std::tolower(x) == std::tolower(y); });
}

bool IContains(std::string_view text, std::string_view word) {
  for (std::size_t i = 0; i + word.size() <= text.size(); ++i) {
    if (IEquals(text.substr(i, word.size()), word)) return true;
  }
  return false;
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

// The HTTP/1.1 text of a JSON error reply; `close` adds "Connection: close".
std::string ReplyText(const HttpReply& r) {
  const char* reason = r.status == 408   ? "Request Timeout"
                       : r.status == 413 ? "Payload Too Large"
                       : r.status == 414 ? "URI Too Long"
                       : r.status == 431 ? "Request Header Fields Too Large"
                       : r.status == 501 ? "Not Implemented"
                       : r.status == 503 ? "Service Unavailable"
                                         : "Bad Request";
  return "HTTP/1.1 " + std::to_string(r.status) + " " + reason + "\r\nContent-Type: " + r.content_type +
         "\r\nContent-Length: " + std::to_string(r.body.size()) + "\r\nConnection: close\r\n\r\n" + r.body;
}

std::string PeerName(int fd) {
  sockaddr_storage a{};
  socklen_t len = sizeof a;
  char text[INET6_ADDRSTRLEN] = "";
  if (::getpeername(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) return "unknown";
  if (a.ss_family == AF_INET6) {
    const auto* a6 = reinterpret_cast<const sockaddr_in6*>(&a);
    if (IN6_IS_ADDR_V4MAPPED(&a6->sin6_addr)) {
      ::inet_ntop(AF_INET, &a6->sin6_addr.s6_addr[12], text, sizeof text);
      return std::string("ipv4:") + text;
    }
    ::inet_ntop(AF_INET6, &a6->sin6_addr, text, sizeof text);
    return std::string("ipv6:[") + text + "]";
  }
  ::inet_ntop(AF_INET, &reinterpret_cast<const sockaddr_in*>(&a)->sin_addr, text, sizeof text);
  return std::string("ipv4:") + text;
}

Status RangeError(const char* flag, long long v, long long lo, long long hi) {
  return InvalidArgumentError(std::string(flag) + " = " + std::to_string(v) + " is not in [" + std::to_string(lo) +
                              ", " + std::to_string(hi) + "]");
}

}  // namespace

Status CheckHttpLimits(const HttpLimits& l) {
  if (l.header_timeout_s < 1 || l.header_timeout_s > 3600) {
    return RangeError("--http-header-timeout-s", l.header_timeout_s, 1, 3600);
  }
  if (l.idle_timeout_s < 1 || l.idle_timeout_s > 3600) {
    return RangeError("--http-idle-timeout-s", l.idle_timeout_s, 1, 3600);
  }
  if (l.max_connections < 2 || l.max_connections > 65536) {
    return RangeError("--http-max-connections", l.max_connections, 2, 65536);
  }
  if (l.max_unauthenticated < 1 || l.max_unauthenticated > l.max_connections) {
    return InvalidArgumentError("--http-max-unauthenticated = " + std::to_string(l.max_unauthenticated) +
                                " is not in [1, --http-max-connections = " + std::to_string(l.max_connections) +
                                "]; raise --http-max-connections or lower it");
  }
  if (l.max_url_bytes < 256 || l.max_header_bytes < 1024) {
    return InvalidArgumentError("the dashboard's request limits are below 256 bytes of request line or 1 KiB of headers");
  }
  return OkStatus();
}

// The event loop's state; lives on the gate's thread only.
struct HttpGate::Loop {
  enum class Phase { kHead, kForward, kClosing };
  struct Conn {
    std::uint64_t id = 0;
    int client = -1;
    int upstream = -1;
    Phase phase = Phase::kHead;
    Clock::time_point since;  // the phase's start
    Clock::time_point last_write;
    bool followup = false;    // a keep-alive connection after a response
    bool authorized = false;  // has sent a complete, authorized request
    bool keep_alive = false;  // the current request's client keeps the connection
    bool client_eof = false;
    bool upstream_eof = false;
    bool response_head_done = false;
    std::string peer;
    std::string in;           // client bytes not yet forwarded
    std::string to_upstream;
    std::string to_client;
    std::string response_head;
    std::uint32_t client_mask = 0, upstream_mask = 0;
  };

  HttpGate* gate;
  int epfd = -1;
  std::uint64_t next_id = 1;
  std::unordered_map<std::uint64_t, std::unique_ptr<Conn>> conns;
  int open = 0;             // connections not closing
  int unauthenticated = 0;  // in the head phase and not authorized

  bool Counted(const Conn& c) const { return c.phase != Phase::kClosing; }
  bool Unauth(const Conn& c) const { return c.phase == Phase::kHead && !c.authorized; }

  void SetPhase(Conn& c, Phase p) {
    open -= Counted(c);
    unauthenticated -= Unauth(c);
    c.phase = p;
    c.since = Clock::now();
    open += Counted(c);
    unauthenticated += Unauth(c);
  }

  void Watch(int fd, std::uint32_t* have, std::uint32_t want, std::uint64_t key) {
    if (fd < 0 || *have == want) return;
    epoll_event ev{};
    ev.events = want;
    ev.data.u64 = key;
    ::epoll_ctl(epfd, EPOLL_CTL_MOD, fd, &ev);
    *have = want;
  }

  void Add(int fd, std::uint64_t key, std::uint32_t* have, std::uint32_t want) {
    epoll_event ev{};
    ev.events = want;
    ev.data.u64 = key;
    ::epoll_ctl(epfd, EPOLL_CTL_ADD, fd, &ev);
    *have = want;
  }

  void UpdateMasks(Conn& c) {
    std::uint32_t cm = 0;
    if (!c.to_client.empty()) cm |= EPOLLOUT;
    if (c.phase == Phase::kClosing) cm |= EPOLLIN;
    if (c.phase == Phase::kHead && !c.client_eof) cm |= EPOLLIN | EPOLLRDHUP;
    if (c.phase == Phase::kForward && !c.client_eof) cm |= EPOLLRDHUP;
    Watch(c.client, &c.client_mask, cm, c.id << 1);
    if (c.upstream >= 0) {
      std::uint32_t um = 0;
      if (!c.to_upstream.empty()) um |= EPOLLOUT;
      if (!c.upstream_eof && c.to_client.size() < kMaxBuffered) um |= EPOLLIN;
      Watch(c.upstream, &c.upstream_mask, um, (c.id << 1) | 1);
    }
  }

  void CloseUpstream(Conn& c) {
    if (c.upstream < 0) return;
    ::close(c.upstream);  // also leaves the epoll set
    c.upstream = -1;
    c.upstream_mask = 0;
  }

  void Close(Conn& c) {
    CloseUpstream(c);
    if (c.client >= 0) ::close(c.client);
    open -= Counted(c);
    unauthenticated -= Unauth(c);
    const std::uint64_t id = c.id;
    conns.erase(id);
  }

  // Answers `r` and closes after draining the client's unread bytes.
  void Refuse(Conn& c, const HttpReply& r) {
    CloseUpstream(c);
    c.to_client = ReplyText(r);
    c.in.clear();
    c.keep_alive = false;
    SetPhase(c, Phase::kClosing);
    if (Flush(c)) UpdateMasks(c);
  }

  // Writes what the client can take; false when the connection was closed.
  bool Flush(Conn& c) {
    while (!c.to_client.empty()) {
      const ssize_t n = ::send(c.client, c.to_client.data(), c.to_client.size(), MSG_NOSIGNAL);
      if (n > 0) {
        c.to_client.erase(0, static_cast<std::size_t>(n));
        c.last_write = Clock::now();
        continue;
      }
      if (n < 0 && (errno == EAGAIN || errno == EINTR)) break;
      Close(c);
      return false;
    }
    if (!c.to_client.empty()) return true;
    if (c.phase == Phase::kClosing) {
      ::shutdown(c.client, SHUT_WR);
    } else if (c.phase == Phase::kForward && c.upstream_eof) {
      if (!c.keep_alive || c.client_eof) {
        Close(c);
        return false;
      }
      CloseUpstream(c);
      c.followup = true;
      c.response_head_done = false;
      c.response_head.clear();
      SetPhase(c, Phase::kHead);
      return Parse(c);
    }
    return true;
  }

  void Accept() {
    while (true) {
      const int fd = ::accept4(gate->listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
      if (fd < 0) {
        if (errno == EMFILE || errno == ENFILE) kLog.Warning("the dashboard cannot accept: out of file descriptors");
        return;
      }
      auto owned = std::make_unique<Conn>();
      Conn& c = *owned;
      c.id = next_id++;
      c.client = fd;
      c.peer = PeerName(fd);
      c.phase = Phase::kClosing;  // counted by SetPhase below
      conns.emplace(c.id, std::move(owned));
      Add(fd, c.id << 1, &c.client_mask, EPOLLIN | EPOLLRDHUP);
      const bool full = open >= gate->limits_.max_connections;
      if (full && !Evict(false)) {
        Refuse(c, ErrorReply(grpc::Status(grpc::StatusCode::UNAVAILABLE,
                                          "the dashboard has --http-max-connections = " +
                                              std::to_string(gate->limits_.max_connections) +
                                              " connections open, each with a request in progress; retry later")));
        continue;
      }
      if (unauthenticated >= gate->limits_.max_unauthenticated) Evict(true);
      SetPhase(c, Phase::kHead);
      UpdateMasks(c);
    }
  }

  // Evicts the oldest connection in the head phase (unauthorized ones
  // first; only those with `unauthorized_only`). False when there is none.
  bool Evict(bool unauthorized_only) {
    Conn* oldest = nullptr;
    for (auto& [id, p] : conns) {
      Conn& c = *p;
      if (c.phase != Phase::kHead || (unauthorized_only && c.authorized)) continue;
      if (oldest == nullptr || (!c.authorized && oldest->authorized) ||
          (c.authorized == oldest->authorized && c.since < oldest->since)) {
        oldest = &c;
      }
    }
    if (oldest == nullptr) return false;
    if (oldest->in.empty()) {
      Close(*oldest);  // an idle connection: closing it is ordinary HTTP
    } else {
      Refuse(*oldest, ErrorReply(grpc::Status(
                          grpc::StatusCode::UNAVAILABLE,
                          "the dashboard's listener is full of connections that have not sent their request "
                          "(--http-max-unauthenticated, --http-max-connections); this one was the oldest; retry")));
    }
    return true;
  }

  // The head phase: forwards a complete request, answers a bad one. False
  // when the connection was closed.
  bool Parse(Conn& c) {
    const HttpLimits& l = gate->limits_;
    const std::size_t blank = c.in.find_first_not_of("\r\n");  // empty lines before a request are ignored
    c.in.erase(0, blank == std::string::npos ? c.in.size() : blank);
    const std::size_t line_end = c.in.find('\n');
    if ((line_end == std::string::npos ? c.in.size() : line_end + 1) > l.max_url_bytes) {
      Refuse(c, HttpErrorReply(414, "the request line is longer than the dashboard's limit of " +
                                        std::to_string(l.max_url_bytes) + " bytes; shorten the URL"));
      return false;
    }
    if (line_end == std::string::npos) return true;
    std::size_t head_end = std::string::npos, at = line_end + 1;
    while (at < c.in.size()) {
      const std::size_t nl = c.in.find('\n', at);
      if (nl == std::string::npos) break;
      if (nl == at || (nl == at + 1 && c.in[at] == '\r')) {
        head_end = nl + 1;
        break;
      }
      at = nl + 1;
    }
    const std::size_t header_bytes = (head_end == std::string::npos ? c.in.size() : head_end) - (line_end + 1);
    if (header_bytes > l.max_header_bytes) {
      Refuse(c, HttpErrorReply(431, "the request's headers are longer than the dashboard's limit of " +
                                        std::to_string(l.max_header_bytes) + " bytes; send fewer or shorter headers"));
      return false;
    }
    if (head_end == std::string::npos) return true;

    // A complete head: rewrite it for the server.
    const std::string_view line = Trim(std::string_view(c.in).substr(0, line_end));
    const bool http11 = line.size() >= 8 && line.substr(line.size() - 8) == "HTTP/1.1";
    bool close = !http11, chunked = false;
    std::size_t body = 0;
    std::string authorization;
    std::string head(line);
    head += "\r\n";
    for (std::size_t p = line_end + 1; p < head_end;) {
      const std::size_t nl = c.in.find('\n', p);
      const std::string_view h = Trim(std::string_view(c.in).substr(p, nl - p));
      p = nl + 1;
      if (h.empty()) continue;
      const std::size_t colon = h.find(':');
      const std::string_view name = Trim(h.substr(0, colon == std::string_view::npos ? h.size() : colon));
      const std::string_view value = colon == std::string_view::npos ? "" : Trim(h.substr(colon + 1));
      if (IEquals(name, "Connection")) {
        if (IContains(value, "close")) close = true;
        if (IContains(value, "keep-alive")) close = false;
        continue;
      }
      if (IEquals(name, "Keep-Alive") || IEquals(name, "X-Hevsize-Peer") || IEquals(name, "Expect") ||
          IEquals(name, "Proxy-Connection")) {
        continue;
      }
      if (IEquals(name, "Transfer-Encoding")) chunked = true;
      if (IEquals(name, "Authorization")) authorization = std::string(value);
      if (IEquals(name, "Content-Length")) {
        if (value.empty() || value.size() > 12 || value.find_first_not_of("0123456789") != std::string_view::npos) {
          Refuse(c, ErrorReply(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                                            "Content-Length is not a number of bytes")));
          return false;
        }
        body = std::stoull(std::string(value));
      }
      head.append(h.data(), h.size());
      head += "\r\n";
    }
    if (chunked) {
      Refuse(c, ErrorReply(grpc::Status(grpc::StatusCode::UNIMPLEMENTED,
                                        "the dashboard takes no chunked request body (it only answers GET)")));
      return false;
    }
    if (body > l.max_body_bytes) {
      Refuse(c, HttpErrorReply(413, "the request's body of " + std::to_string(body) +
                                        " bytes is longer than the dashboard's limit of " +
                                        std::to_string(l.max_body_bytes) + " bytes"));
      return false;
    }
    if (c.in.size() < head_end + body) return true;  // the body is still coming
    head += "Connection: close\r\nX-Hevsize-Peer: " + c.peer + "\r\n\r\n";
    head.append(c.in, head_end, body);
    c.in.erase(0, head_end + body);  // a pipelined request waits for the response
    return Forward(c, std::move(head), close, gate->authorized_(authorization));
  }

  bool Forward(Conn& c, std::string request, bool close, bool authorized) {
    const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::strncpy(a.sun_path, gate->upstream_.c_str(), sizeof a.sun_path - 1);
    if (fd < 0 || ::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
      if (fd >= 0) ::close(fd);
      Refuse(c, ErrorReply(grpc::Status(grpc::StatusCode::UNAVAILABLE,
                                        "the dashboard cannot take more requests right now; retry")));
      return false;
    }
    if (authorized) {
      unauthenticated -= Unauth(c);
      c.authorized = true;
    }
    c.upstream = fd;
    c.upstream_eof = false;
    c.keep_alive = !close;
    c.to_upstream = std::move(request);
    c.last_write = Clock::now();
    SetPhase(c, Phase::kForward);
    Add(fd, (c.id << 1) | 1, &c.upstream_mask, EPOLLOUT | EPOLLIN);
    UpdateMasks(c);
    return true;
  }

  // The server's response bytes: the head's Connection header follows the
  // client's wish, the rest passes as it is.
  void FromUpstream(Conn& c, const char* data, std::size_t n) {
    if (c.response_head_done) {
      c.to_client.append(data, n);
      return;
    }
    c.response_head.append(data, n);
    const std::size_t end = c.response_head.find("\r\n\r\n");
    if (end == std::string::npos) {
      if (c.response_head.size() > 64 * 1024) {  // not a head the server writes: pass it as it is
        c.keep_alive = false;
        c.response_head_done = true;
        c.to_client += c.response_head;
      }
      return;
    }
    c.response_head_done = true;
    const std::string_view head(c.response_head.data(), end + 2);
    const bool delimited = IContains(head, "\ncontent-length:") || IContains(head, "\ntransfer-encoding: chunked");
    if (!delimited) c.keep_alive = false;
    std::string out;
    for (std::size_t p = 0; p < head.size();) {
      const std::size_t nl = head.find('\n', p);
      const std::string_view h = head.substr(p, nl + 1 - p);
      p = nl + 1;
      const std::size_t colon = h.find(':');
      const std::string_view name = colon == std::string_view::npos ? "" : Trim(h.substr(0, colon));
      if (IEquals(name, "Connection") || IEquals(name, "Keep-Alive")) continue;
      out.append(h.data(), h.size());
    }
    out += c.keep_alive ? "Connection: keep-alive\r\n" : "Connection: close\r\n";
    out += "\r\n";
    out.append(c.response_head, end + 4, std::string::npos);
    c.to_client += out;
    c.response_head.clear();
  }

  void OnClient(Conn& c, std::uint32_t ev) {
    if (ev & EPOLLOUT) {
      if (!Flush(c)) return;
    }
    if (ev & (EPOLLIN | EPOLLRDHUP | EPOLLHUP | EPOLLERR)) {
      if (c.phase == Phase::kForward) {
        if (ev & (EPOLLHUP | EPOLLERR)) return Close(c);
        c.client_eof = true;  // a half close: the response may still be read
      } else {
        char buf[16 * 1024];
        while (true) {
          const ssize_t n = ::recv(c.client, buf, sizeof buf, 0);
          if (n > 0) {
            if (c.phase == Phase::kClosing) continue;  // drained
            c.in.append(buf, static_cast<std::size_t>(n));
            if (c.in.size() > gate->limits_.max_url_bytes + gate->limits_.max_header_bytes +
                                  gate->limits_.max_body_bytes + 2 * sizeof buf) {
              break;  // Parse refuses it
            }
            continue;
          }
          if (n < 0 && (errno == EAGAIN || errno == EINTR)) break;
          if (c.phase == Phase::kClosing || c.in.empty() || n < 0) return Close(c);
          c.client_eof = true;  // a half close after a request: answer it
          break;
        }
        if (c.phase == Phase::kHead && !Parse(c)) return;
        if (c.phase == Phase::kHead && c.client_eof) return Close(c);  // an incomplete request, then EOF
      }
    }
    UpdateMasks(c);
  }

  void OnUpstream(Conn& c, std::uint32_t ev) {
    if (ev & EPOLLOUT) {
      while (!c.to_upstream.empty()) {
        const ssize_t n = ::send(c.upstream, c.to_upstream.data(), c.to_upstream.size(), MSG_NOSIGNAL);
        if (n > 0) {
          c.to_upstream.erase(0, static_cast<std::size_t>(n));
        } else if (n < 0 && (errno == EAGAIN || errno == EINTR)) {
          break;
        } else {
          c.upstream_eof = true;
          c.to_upstream.clear();
          break;
        }
      }
    }
    if (ev & (EPOLLIN | EPOLLHUP | EPOLLERR)) {
      char buf[64 * 1024];
      if (c.to_client.empty()) c.last_write = Clock::now();  // the stall clock starts with pending bytes
      while (c.to_client.size() < kMaxBuffered) {
        const ssize_t n = ::recv(c.upstream, buf, sizeof buf, 0);
        if (n > 0) {
          FromUpstream(c, buf, static_cast<std::size_t>(n));
          continue;
        }
        if (n < 0 && (errno == EAGAIN || errno == EINTR)) break;
        c.upstream_eof = true;
        if (!c.response_head_done) {  // the server closed without a whole head
          c.keep_alive = false;
          c.to_client += c.response_head;
          c.response_head_done = true;
        }
        break;
      }
    }
    if (!Flush(c)) return;
    UpdateMasks(c);
  }

  // Closes the connections past their deadlines; the next deadline.
  Clock::time_point Expire(Clock::time_point now) {
    const HttpLimits& l = gate->limits_;
    Clock::time_point next = now + std::chrono::seconds(60);
    std::vector<std::uint64_t> ids;
    ids.reserve(conns.size());
    for (auto& [id, p] : conns) ids.push_back(id);
    for (std::uint64_t id : ids) {
      auto it = conns.find(id);
      if (it == conns.end()) continue;
      Conn& c = *it->second;
      Clock::time_point deadline = Clock::time_point::max();
      if (c.phase == Phase::kHead) {
        deadline = c.since + std::chrono::seconds(c.followup && c.in.empty() ? l.idle_timeout_s : l.header_timeout_s);
      } else if (c.phase == Phase::kClosing) {
        deadline = c.since + kDrain;
      } else if (!c.to_client.empty()) {
        deadline = c.last_write + kWriteStall;
      }
      if (deadline > now) {
        next = std::min(next, deadline);
        continue;
      }
      if (c.phase == Phase::kHead && !(c.followup && c.in.empty())) {
        Refuse(c, HttpErrorReply(408, "the request was not complete within the dashboard's header timeout of " +
                                          std::to_string(l.header_timeout_s) + " s (--http-header-timeout-s)"));
        next = std::min(next, now + kDrain);
      } else {
        Close(c);
      }
    }
    return next;
  }
};

HttpGate::HttpGate(HttpLimits limits, std::function<bool(const std::string&)> authorized)
    : limits_(limits), authorized_(std::move(authorized)) {}

HttpGate::~HttpGate() { Stop(); }

Status HttpGate::Start(const std::string& host, int port, const std::string& upstream) {
  HEVSIZE_RETURN_IF_ERROR(CheckHttpLimits(limits_));
  upstream_ = upstream;
  if (upstream_.size() >= sizeof(sockaddr_un::sun_path)) {
    return InvalidArgumentError("the dashboard's internal socket path '" + upstream_ + "' is too long");
  }
  const std::string address = host + ":" + std::to_string(port);
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE;
  addrinfo* found = nullptr;
  if (::getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &found) != 0) {
    return Status(StatusCode::kUnavailable, "--http-listen " + address + ": cannot resolve the host");
  }
  for (addrinfo* a = found; a != nullptr && listen_fd_ < 0; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) continue;
    // SO_REUSEADDR (a restart binds again at once), not SO_REUSEPORT (a
    // second server would share the port).
    int yes = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    if (::bind(fd, a->ai_addr, a->ai_addrlen) == 0 && ::listen(fd, SOMAXCONN) == 0) {
      listen_fd_ = fd;
    } else {
      ::close(fd);
    }
  }
  ::freeaddrinfo(found);
  if (listen_fd_ < 0) {
    return Status(StatusCode::kUnavailable, "--http-listen " + address + ": cannot bind (address in use or not local?)");
  }
  sockaddr_storage bound{};
  socklen_t len = sizeof bound;
  ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&bound), &len);
  port_ = ntohs(bound.ss_family == AF_INET6 ? reinterpret_cast<sockaddr_in6*>(&bound)->sin6_port
                                            : reinterpret_cast<sockaddr_in*>(&bound)->sin_port);
  wake_fd_ = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  thread_ = std::thread([this] { Run(); });
  return OkStatus();
}

void HttpGate::Run() {
  Loop loop;
  loop.gate = this;
  loop.epfd = ::epoll_create1(EPOLL_CLOEXEC);
  epoll_event ev{};
  ev.events = EPOLLIN;
  ev.data.u64 = 0;  // ids start at 1: key 0 is the listener, 1 the wake-up
  ::epoll_ctl(loop.epfd, EPOLL_CTL_ADD, listen_fd_, &ev);
  ev.data.u64 = 1;
  ::epoll_ctl(loop.epfd, EPOLL_CTL_ADD, wake_fd_, &ev);
  // Deadlines are checked at the earliest one and at least every 250 ms
  // while connections are open (new ones are not earlier than that).
  constexpr auto kTick = std::chrono::milliseconds(250);
  Clock::time_point next = Clock::now() + std::chrono::seconds(60), last = Clock::now();
  epoll_event events[128];
  while (!stopped_.load()) {
    const auto until = loop.conns.empty() ? next : std::min(next, last + kTick);
    const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now()).count() + 1;
    const int n = ::epoll_wait(loop.epfd, events, 128, static_cast<int>(std::clamp<long long>(wait, 0, 60000)));
    for (int i = 0; i < n; ++i) {
      const std::uint64_t key = events[i].data.u64;
      if (key == 0) {
        loop.Accept();
        continue;
      }
      if (key == 1) continue;  // Stop
      auto it = loop.conns.find(key >> 1);
      if (it == loop.conns.end()) continue;  // closed earlier in this batch
      if (key & 1) {
        if (it->second->upstream >= 0) loop.OnUpstream(*it->second, events[i].events);
      } else {
        loop.OnClient(*it->second, events[i].events);
      }
    }
    const auto now = Clock::now();
    if (now >= next || now - last >= kTick) {
      next = loop.Expire(now);
      last = now;
    }
  }
  for (auto& [id, c] : loop.conns) {
    if (c->upstream >= 0) ::close(c->upstream);
    ::close(c->client);
  }
  ::close(loop.epfd);
}

void HttpGate::Stop() {
  if (stopped_.exchange(true)) return;
  if (wake_fd_ >= 0) {
    const std::uint64_t one = 1;
    [[maybe_unused]] ssize_t n = ::write(wake_fd_, &one, sizeof one);
  }
  if (thread_.joinable()) thread_.join();
  if (listen_fd_ >= 0) ::close(listen_fd_);
  if (wake_fd_ >= 0) ::close(wake_fd_);
  listen_fd_ = wake_fd_ = -1;
}

}  // namespace hevsize::server
