// Copyright 2026 The hevsize Authors.
//
// server/http/http_gate.h: its limits' check; the gate in process in front of
// a scripted AF_UNIX server (what it forwards, keep-alive, the 503 when every
// connection is busy); and through the real hevsize-server --http-listen:
// trickling connections that never finish their headers neither delay an
// authorized GET nor outlive --http-header-timeout-s, a long URL is 414, long
// headers 431, and the connection caps evict the oldest trickler so that a
// real client gets in. Raw sockets on 127.0.0.1 only.
#include "server/http/http_gate.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/server/http/http_client.h"
#include "tests/server/server_process.h"
#include "tests/test_support.h"

namespace hevsize::server {
namespace {

using ::hevsize::testing::HttpGet;
using ::hevsize::testing::MakeTempDir;
using ::hevsize::testing::ServerProcess;
using ::hevsize::testing::StatusIs;
using ::testing::HasSubstr;
using ::testing::StartsWith;
using Clock = std::chrono::steady_clock;

int Connect(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  EXPECT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  return fd;
}

void Send(int fd, const std::string& text) {
  for (std::size_t at = 0; at < text.size();) {
    const ssize_t n = ::send(fd, text.data() + at, text.size() - at, MSG_NOSIGNAL);
    if (n <= 0) return;  // the server refused and closed: its answer is read next
    at += static_cast<std::size_t>(n);
  }
}

// What arrives on `fd` until `done` (of what arrived) holds, the server
// closes it, or `timeout_s` passes.
std::string ReadUntil(int fd, double timeout_s, const std::function<bool(const std::string&)>& done) {
  std::string out;
  const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (Clock::now() < end && !done(out)) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 50) <= 0) continue;
    char buf[4096];
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    out.append(buf, static_cast<std::size_t>(n));
  }
  return out;
}

std::string ReadUntilClosed(int fd, double timeout_s) {
  return ReadUntil(fd, timeout_s, [](const std::string&) { return false; });
}

// One response whose head and Content-Length body have arrived.
std::string ReadResponse(int fd) {
  return ReadUntil(fd, 10, [](const std::string& out) {
    const std::size_t head = out.find("\r\n\r\n"), cl = out.find("Content-Length: ");
    return head != std::string::npos && cl != std::string::npos &&
           out.size() >= head + 4 + std::stoul(out.substr(cl + 16));
  });
}

TEST(CheckHttpLimits, NamesTheFlagAndTheRange) {
  EXPECT_TRUE(CheckHttpLimits(HttpLimits{}).ok());
  HttpLimits l;
  l.header_timeout_s = 0;
  EXPECT_THAT(CheckHttpLimits(l), StatusIs(StatusCode::kInvalidArgument, "--http-header-timeout-s = 0 is not in [1, 3600]"));
  l = HttpLimits{};
  l.max_connections = 10;
  l.max_unauthenticated = 11;
  EXPECT_THAT(CheckHttpLimits(l), StatusIs(StatusCode::kInvalidArgument,
                                           HasSubstr("--http-max-unauthenticated = 11 is not in [1, "
                                                     "--http-max-connections = 10]")));
}

// The gate in front of a scripted server: an AF_UNIX listener whose
// connections the test accepts and answers (or not) itself.
class GateTest : public ::testing::Test {
 protected:
  void StartGate(HttpLimits limits) {
    path_ = MakeTempDir() + "/s.sock";
    upstream_ = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path_.c_str());
    ASSERT_EQ(::bind(upstream_, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    ASSERT_EQ(::listen(upstream_, 64), 0);
    gate_ = std::make_unique<HttpGate>(limits, [](const std::string& auth) { return auth == "Bearer good"; });
    ASSERT_TRUE(gate_->Start("127.0.0.1", 0, path_).ok());
  }
  void TearDown() override {
    if (gate_) gate_->Stop();
    for (int fd : accepted_) ::close(fd);
    if (upstream_ >= 0) ::close(upstream_);
  }
  // The next forwarded connection and the request on it.
  int AcceptForwarded(std::string* request) {
    pollfd p{upstream_, POLLIN, 0};
    if (::poll(&p, 1, 5000) != 1) return -1;
    const int fd = ::accept(upstream_, nullptr, nullptr);
    accepted_.push_back(fd);
    *request = ReadUntilHeadEnd(fd);
    return fd;
  }
  static std::string ReadUntilHeadEnd(int fd) {
    std::string out;
    char c;
    while (out.find("\r\n\r\n") == std::string::npos && ::recv(fd, &c, 1, 0) == 1) out += c;
    return out;
  }
  std::string path_;
  int upstream_ = -1;
  std::vector<int> accepted_;
  std::unique_ptr<HttpGate> gate_;
};

TEST_F(GateTest, ForwardsOneRequestPerServerConnectionWithThePeerAndKeepsTheClientAlive) {
  StartGate(HttpLimits{});
  const int client = Connect(gate_->port());
  Send(client, "GET /a HTTP/1.1\r\nHost: x\r\nX-Hevsize-Peer: ipv4:6.6.6.6\r\nAuthorization: Bearer good\r\n\r\n");
  std::string request;
  int server = AcceptForwarded(&request);
  ASSERT_GE(server, 0);
  EXPECT_THAT(request, StartsWith("GET /a HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer good\r\n"));
  EXPECT_THAT(request, HasSubstr("Connection: close\r\nX-Hevsize-Peer: ipv4:127.0.0.1\r\n\r\n"));
  EXPECT_THAT(request, ::testing::Not(HasSubstr("6.6.6.6"))) << "a client's own peer header is dropped";
  Send(server, "HTTP/1.1 200 OK\r\nContent-Length: 2\r\nConnection: close\r\n\r\nok");
  ::shutdown(server, SHUT_WR);
  const std::string first = ReadResponse(client);
  EXPECT_THAT(first, StartsWith("HTTP/1.1 200 OK\r\nContent-Length: 2\r\n"));
  EXPECT_THAT(first, HasSubstr("Connection: keep-alive\r\n\r\nok"));
  EXPECT_THAT(first, ::testing::Not(HasSubstr("close")));

  // The same client connection, a second request: a new server connection.
  Send(client, "GET /b HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
  server = AcceptForwarded(&request);
  ASSERT_GE(server, 0);
  EXPECT_THAT(request, StartsWith("GET /b HTTP/1.1\r\n"));
  Send(server, "HTTP/1.1 200 OK\r\nContent-Length: 3\r\nConnection: close\r\n\r\nyes");
  ::shutdown(server, SHUT_WR);
  const std::string second = ReadUntilClosed(client, 5);
  EXPECT_THAT(second, HasSubstr("Connection: close\r\n\r\nyes")) << "the client asked to close";
  ::close(client);
}

TEST_F(GateTest, AConnectionBeyondTheCapWhileEveryOneIsBusyIs503) {
  HttpLimits limits;
  limits.max_connections = 2;
  limits.max_unauthenticated = 2;
  StartGate(limits);
  // Two requests the scripted server never answers: both past their headers.
  std::vector<int> clients;
  for (int i = 0; i < 2; ++i) {
    clients.push_back(Connect(gate_->port()));
    Send(clients.back(), "GET /slow HTTP/1.1\r\nHost: x\r\n\r\n");
    std::string request;
    ASSERT_GE(AcceptForwarded(&request), 0);
  }
  const int third = Connect(gate_->port());
  const std::string refused = ReadUntilClosed(third, 5);
  EXPECT_THAT(refused, StartsWith("HTTP/1.1 503 Service Unavailable\r\n"));
  EXPECT_THAT(refused, HasSubstr("\"code\": 503"));
  EXPECT_THAT(refused, HasSubstr("\"status\": \"UNAVAILABLE\""));
  EXPECT_THAT(refused, HasSubstr("--http-max-connections = 2"));
  ::close(third);
  for (int fd : clients) ::close(fd);
}

// ---- through the real server ----

// SHA-256 of "dashboard-reader-token" (printf %s TOKEN | sha256sum).
constexpr char kTokens[] = "viewer reader a4ed628977ce2a9aa7b96d294484a067494fa0ba847146ad865d9da47a48ec1e\n";
const testing::HttpHeaders kAuth = {{"Authorization", "Bearer dashboard-reader-token"}};

std::unique_ptr<ServerProcess> StartServer(std::vector<std::string> flags) {
  const std::string dir = MakeTempDir();
  flags.insert(flags.end(), {"--tokens", testing::WriteFile(dir, "tokens", kTokens)});
  auto server = std::make_unique<ServerProcess>(dir, flags);
  server->enable_dashboard();
  EXPECT_TRUE(server->Start()) << server->log();
  return server;
}

TEST(DashboardListener, TricklersDoNotDelayAnAuthorizedGetAndAreClosedAfterTheHeaderTimeout) {
  // 60 tricklers are more than the server's threads (8 + 32 event streams)
  // and fewer than --http-max-unauthenticated (64): none is evicted.
  auto server = StartServer({"--http-header-timeout-s", "2"});
  const int port = server->http_port();
  std::vector<int> tricklers;
  const auto opened = Clock::now();
  for (int i = 0; i < 60; ++i) {
    tricklers.push_back(Connect(port));
    Send(tricklers.back(), "G");
  }
  std::atomic<bool> stop{false};
  std::thread trickle([&] {  // one more byte each every 0.5 s, never the end of the headers
    const std::string rest = "ET / HTTP/1.1\r\nX-Slow: aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa";
    for (std::size_t k = 0; !stop.load() && k < rest.size(); ++k) {
      for (int fd : tricklers) ::send(fd, &rest[k], 1, MSG_NOSIGNAL | MSG_DONTWAIT);
      for (int t = 0; t < 10 && !stop.load(); ++t) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
  // Five GETs while they trickle (within the first 1.5 s, before the timeout).
  for (int i = 0; i < 5; ++i) {
    const auto t0 = Clock::now();
    const auto r = HttpGet(port, "/api/v1/info", kAuth);
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    EXPECT_EQ(r.status, 200);
    EXPECT_LT(s, 1.0) << "GET " << i << " took " << s << " s among the tricklers (bound: 1 s)";
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  // Each trickler is answered 408 and closed, 2 s after its accept (the
  // gate checks every 0.25 s: by 2.25 s; allow 4 s for a loaded machine).
  for (int fd : tricklers) {
    const std::string answer = ReadUntilClosed(fd, 6);
    const double s = std::chrono::duration<double>(Clock::now() - opened).count();
    EXPECT_THAT(answer, StartsWith("HTTP/1.1 408 Request Timeout\r\n"));
    EXPECT_THAT(answer, HasSubstr("\"code\": 408"));
    EXPECT_THAT(answer, HasSubstr("\"status\": \"REQUEST_TIMEOUT\""));
    EXPECT_THAT(answer, HasSubstr("--http-header-timeout-s"));
    EXPECT_GE(s, 1.9);
    EXPECT_LT(s, 6.0);
  }
  stop = true;
  trickle.join();
  for (int fd : tricklers) ::close(fd);
  EXPECT_EQ(HttpGet(port, "/api/v1/info", kAuth).status, 200);
}

TEST(DashboardListener, ALongUrlIs414AndLongHeadersAre431WithTheirOwnJsonErrors) {
  auto server = StartServer({});
  const int port = server->http_port();
  int fd = Connect(port);
  Send(fd, "GET /" + std::string(100000, 'a') + " HTTP/1.1\r\nHost: x\r\n\r\n");
  std::string answer = ReadUntilClosed(fd, 10);
  ::close(fd);
  EXPECT_THAT(answer, StartsWith("HTTP/1.1 414 URI Too Long\r\n"));
  EXPECT_THAT(answer, HasSubstr("\"code\": 414"));
  EXPECT_THAT(answer, HasSubstr("\"status\": \"URI_TOO_LONG\""));
  EXPECT_THAT(answer, HasSubstr("longer than the dashboard's limit of 8192 bytes"));

  fd = Connect(port);
  Send(fd, "GET / HTTP/1.1\r\nHost: x\r\nX-Big: " + std::string(20000, 'b') + "\r\n\r\n");
  answer = ReadUntilClosed(fd, 10);
  ::close(fd);
  EXPECT_THAT(answer, StartsWith("HTTP/1.1 431 Request Header Fields Too Large\r\n"));
  EXPECT_THAT(answer, HasSubstr("\"code\": 431"));
  EXPECT_THAT(answer, HasSubstr("\"status\": \"REQUEST_HEADER_FIELDS_TOO_LARGE\""));
  EXPECT_THAT(answer, HasSubstr("16384 bytes"));

  // Just within both limits (8015 + 2 bytes of request line, 15841 of
  // headers; cpp-httplib takes header lines of up to 8 KiB each): the page.
  fd = Connect(port);
  Send(fd, "GET /?" + std::string(8000, 'q') + " HTTP/1.1\r\nHost: x\r\nX-Big1: " + std::string(7900, 'b') +
               "\r\nX-Big2: " + std::string(7900, 'b') + "\r\nConnection: close\r\n\r\n");
  EXPECT_THAT(ReadUntilClosed(fd, 10), StartsWith("HTTP/1.1 200 OK\r\n"));
  ::close(fd);
}

TEST(DashboardListener, AtTheCapsTheOldestTricklerIsEvictedAndAnAuthorizedClientGetsIn) {
  auto server =
      StartServer({"--http-max-connections", "8", "--http-max-unauthenticated", "4", "--http-header-timeout-s", "60"});
  const int port = server->http_port();
  std::vector<int> tricklers;
  for (int i = 0; i < 4; ++i) {
    tricklers.push_back(Connect(port));
    Send(tricklers.back(), "GET / HTTP/1.1\r\n");
  }
  // A fifth unauthenticated connection evicts the first (503), and so does
  // the authorized client's own connection: it gets its answer.
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the gate accepted all four
  const int fifth = Connect(port);
  Send(fifth, "GET / HTTP/1.1\r\n");
  const std::string evicted = ReadUntilClosed(tricklers[0], 5);
  EXPECT_THAT(evicted, StartsWith("HTTP/1.1 503 Service Unavailable\r\n"));
  EXPECT_THAT(evicted, HasSubstr("\"code\": 503"));
  EXPECT_THAT(evicted, HasSubstr("--http-max-unauthenticated"));
  for (int i = 0; i < 3; ++i) EXPECT_EQ(HttpGet(port, "/api/v1/info", kAuth).status, 200);
  for (int fd : tricklers) ::close(fd);
  ::close(fifth);
}

}  // namespace
}  // namespace hevsize::server
