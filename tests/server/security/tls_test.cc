// Copyright 2026 The hevsize Authors.
//
// TLS of hevsize-server (server/security/tls.h): start-up checks of the files, and
// the real server with --tls-cert/--tls-key (and --tls-client-ca) on a
// loopback port: a client with the right CA, the wrong CA, plaintext, mutual
// TLS, TLS with tokens, and the reload of a replaced certificate.
// Certificates are made at test time (tests/server/test_certificates.h).
#include "server/security/tls.h"

#include <chrono>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "server/common/sha256.h"
#include "tests/server/server_process.h"
#include "tests/server/test_certificates.h"
#include "tests/test_support.h"

namespace hevsize::server {
namespace {

using ::hevsize::testing::StatusIs;
using ::testing::HasSubstr;
namespace v1 = hevsize::v1;

std::shared_ptr<grpc::ChannelCredentials> TlsClient(const std::string& ca_pem, const testing::PemPair* client = nullptr) {
  grpc::SslCredentialsOptions o;
  o.pem_root_certs = ca_pem;
  if (client != nullptr) {
    o.pem_cert_chain = client->cert;
    o.pem_private_key = client->key;
  }
  return grpc::SslCredentials(o);
}

// GetServerInfo over a fresh channel (no connection reuse) with `creds`.
grpc::Status Ping(const std::string& address, const std::shared_ptr<grpc::ChannelCredentials>& creds,
                  const std::string& token = "") {
  grpc::ChannelArguments args;
  args.SetInt("grpc.use_local_subchannel_pool", 1);  // a new connection per channel
  auto stub = v1::SizingService::NewStub(grpc::CreateCustomChannel(address, creds, args));
  auto ctx = testing::Deadline(5);
  if (!token.empty()) ctx->AddMetadata("authorization", "Bearer " + token);
  v1::ServerInfo info;
  return stub->GetServerInfo(ctx.get(), {}, &info);
}

class TlsFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir();
    const testing::PemPair server = ca_.Issue("hevsize-test-server", /*server=*/true);
    testing::WriteFileAtomically(cert_, server.cert);
    testing::WriteFileAtomically(key_, server.key);
    testing::WriteFileAtomically(ca_file_, ca_.cert_pem());
  }
  std::string dir_;
  testing::TestCa ca_{"hevsize test CA"};
  testing::TestCa other_ca_{"another CA"};
  std::string cert_ = testing::MakeTempDir() + "/server.pem";
  std::string key_ = cert_ + ".key";
  std::string ca_file_ = cert_ + ".ca";
};

TEST_F(TlsFiles, StartupChecksNameTheFlagAndTheFile) {
  EXPECT_TRUE(ValidateTlsServerFiles({}).ok()) << "no TLS";
  EXPECT_TRUE(ValidateTlsServerFiles({cert_, key_, "", 60}).ok());
  EXPECT_TRUE(ValidateTlsServerFiles({cert_, key_, ca_file_, 1}).ok());
  EXPECT_THAT(ValidateTlsServerFiles({cert_, "", "", 60}), StatusIs(StatusCode::kInvalidArgument, "--tls-cert needs --tls-key"));
  EXPECT_THAT(ValidateTlsServerFiles({"", key_, "", 60}), StatusIs(StatusCode::kInvalidArgument, "--tls-key needs --tls-cert"));
  EXPECT_THAT(ValidateTlsServerFiles({"", "", ca_file_, 60}),
              StatusIs(StatusCode::kInvalidArgument, "--tls-client-ca needs --tls-cert and --tls-key"));
  EXPECT_THAT(ValidateTlsServerFiles({cert_, key_, "", 0}),
              StatusIs(StatusCode::kInvalidArgument, "--tls-reload-s = 0 is outside [1, 86400]"));
  EXPECT_THAT(ValidateTlsServerFiles({cert_ + ".missing", key_, "", 60}),
              StatusIs(StatusCode::kInvalidArgument, "--tls-cert: " + cert_ + ".missing cannot be read"));
  EXPECT_THAT(ValidateTlsServerFiles({key_, key_, "", 60}),
              StatusIs(StatusCode::kInvalidArgument, "--tls-cert: " + key_ + " holds no PEM certificate"));
  EXPECT_THAT(ValidateTlsServerFiles({cert_, cert_, "", 60}),
              StatusIs(StatusCode::kInvalidArgument, "--tls-key: " + cert_ + " holds no unencrypted PEM private key"));
  const std::string other_key = cert_ + ".other";
  testing::WriteFileAtomically(other_key, other_ca_.Issue("x", true).key);
  EXPECT_THAT(ValidateTlsServerFiles({cert_, other_key, "", 60}),
              StatusIs(StatusCode::kInvalidArgument,
                       "--tls-key: " + other_key + " does not match the certificate of --tls-cert"));
  EXPECT_THAT(ValidateTlsServerFiles({cert_, key_, key_, 60}),
              StatusIs(StatusCode::kInvalidArgument, "--tls-client-ca: " + key_ + " holds no PEM certificate"));
}

TEST(TlsHosts, LoopbackHosts) {
  for (const char* h : {"127.0.0.1", "127.1.2.3", "localhost", "[::1]", "::1"}) EXPECT_TRUE(IsLoopbackHost(h)) << h;
  for (const char* h : {"0.0.0.0", "[::]", "10.0.0.1", "example.org", ""}) EXPECT_FALSE(IsLoopbackHost(h)) << h;
}

TEST_F(TlsFiles, TheServerSpeaksTlsOnlyToClientsTrustingItsCa) {
  testing::ServerProcess server(dir_, {"--tls-cert", cert_, "--tls-key", key_});
  server.set_channel_credentials(TlsClient(ca_.cert_pem()));
  ASSERT_TRUE(server.Start()) << server.log();
  EXPECT_TRUE(Ping(server.address(), TlsClient(ca_.cert_pem())).ok());
  // A client that trusts another CA: the handshake fails, UNAVAILABLE.
  EXPECT_THAT(Ping(server.address(), TlsClient(other_ca_.cert_pem())), StatusIs(grpc::StatusCode::UNAVAILABLE));
  // Plaintext to the TLS port: no HTTP/2 connection, UNAVAILABLE.
  EXPECT_THAT(Ping(server.address(), grpc::InsecureChannelCredentials()), StatusIs(grpc::StatusCode::UNAVAILABLE));
  EXPECT_THAT(server.log(), HasSubstr("tls=on"));
  EXPECT_EQ(server.Stop(), 0);
}

TEST_F(TlsFiles, MutualTlsRefusesClientsWithoutACertificateOfItsClientCa) {
  testing::TestCa client_ca("client CA");
  const testing::PemPair good = client_ca.Issue("team-ci", /*server=*/false);
  const testing::PemPair stranger = other_ca_.Issue("stranger", /*server=*/false);
  const std::string client_ca_file = dir_ + "/clients.pem";
  testing::WriteFileAtomically(client_ca_file, client_ca.cert_pem());
  testing::ServerProcess server(dir_, {"--tls-cert", cert_, "--tls-key", key_, "--tls-client-ca", client_ca_file});
  server.set_channel_credentials(TlsClient(ca_.cert_pem(), &good));
  ASSERT_TRUE(server.Start()) << server.log();
  EXPECT_TRUE(Ping(server.address(), TlsClient(ca_.cert_pem(), &good)).ok());
  EXPECT_THAT(Ping(server.address(), TlsClient(ca_.cert_pem())), StatusIs(grpc::StatusCode::UNAVAILABLE))
      << "no client certificate";
  EXPECT_THAT(Ping(server.address(), TlsClient(ca_.cert_pem(), &stranger)), StatusIs(grpc::StatusCode::UNAVAILABLE))
      << "a client certificate of another CA";
  EXPECT_THAT(server.log(), HasSubstr("tls=mutual"));
}

TEST_F(TlsFiles, TokensWorkOverTls) {
  const std::string token = "tls-test-token-0123456789abcdef";
  const std::string tokens = dir_ + "/tokens";
  std::ofstream(tokens) << "ci submitter " << Sha256Hex(token) << "\n";
  testing::ServerProcess server(dir_, {"--tls-cert", cert_, "--tls-key", key_, "--tokens", tokens});
  server.set_channel_credentials(TlsClient(ca_.cert_pem()));
  ASSERT_TRUE(server.Start()) << server.log();
  EXPECT_TRUE(Ping(server.address(), TlsClient(ca_.cert_pem()), token).ok());
  EXPECT_THAT(Ping(server.address(), TlsClient(ca_.cert_pem())),
              StatusIs(grpc::StatusCode::UNAUTHENTICATED, HasSubstr("missing bearer token")));
  EXPECT_THAT(Ping(server.address(), TlsClient(ca_.cert_pem()), token + "x"),
              StatusIs(grpc::StatusCode::UNAUTHENTICATED, "unknown bearer token"));
}

TEST_F(TlsFiles, AReplacedCertificateIsServedToNewConnections) {
  testing::ServerProcess server(dir_, {"--tls-cert", cert_, "--tls-key", key_, "--tls-reload-s", "1"});
  server.set_channel_credentials(TlsClient(ca_.cert_pem()));
  ASSERT_TRUE(server.Start()) << server.log();
  ASSERT_TRUE(Ping(server.address(), TlsClient(ca_.cert_pem())).ok());
  // Rotate to a certificate of another CA: key first, then the chain (each
  // file replaced atomically).
  const testing::PemPair next = other_ca_.Issue("hevsize-test-server-2", /*server=*/true);
  testing::WriteFileAtomically(key_, next.key);
  testing::WriteFileAtomically(cert_, next.cert);
  const auto start = std::chrono::steady_clock::now();
  bool reloaded = false;
  while (std::chrono::steady_clock::now() - start < std::chrono::seconds(8)) {
    if (Ping(server.address(), TlsClient(other_ca_.cert_pem())).ok()) {
      reloaded = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  EXPECT_TRUE(reloaded) << "the new certificate was not served within 8 s\n" << server.log();
  EXPECT_THAT(Ping(server.address(), TlsClient(ca_.cert_pem())), StatusIs(grpc::StatusCode::UNAVAILABLE))
      << "the old certificate is no longer served";
}

// A non-loopback --listen without TLS or tokens warns at start; with either
// it does not. (The server listens for 2 s on every interface, then gets
// SIGTERM; nothing connects.)
TEST_F(TlsFiles, ANonLoopbackAddressWithoutTlsOrTokensLogsAWarning) {
  auto run = [&](const std::string& extra) {
    std::string out;
    const std::string command = "timeout -s TERM 2 '" + testing::ServerProcess::Binary() +
                                "' --listen 0.0.0.0:0 --db " + dir_ + "/warn.db " + extra + " 2>&1";
    testing::RunCommand(command, &out);
    return out;
  };
  const std::string plain = run("");
  EXPECT_THAT(plain, HasSubstr("listening on a non-loopback address without TLS or tokens")) << plain;
  const std::string with_tls = run("--tls-cert " + cert_ + " --tls-key " + key_);
  EXPECT_THAT(with_tls, HasSubstr("address=0.0.0.0:")) << with_tls;
  EXPECT_THAT(with_tls, ::testing::Not(HasSubstr("without TLS or tokens"))) << with_tls;
}

TEST_F(TlsFiles, BadTlsFilesAreAStartupError) {
  testing::ServerProcess server(dir_, {"--tls-cert", cert_});
  EXPECT_FALSE(server.Start());
  EXPECT_EQ(server.WaitExit(5000), 2);
  EXPECT_THAT(server.log(), HasSubstr("--tls-cert needs --tls-key"));
}

}  // namespace
}  // namespace hevsize::server
