// Copyright 2026 The hevsize Authors.
//
// Tokens and roles (server/security/auth.h): the token file parser, the decision
// table, and the real hevsize-server with --tokens on a plaintext loopback
// port (the TLS side: tls_test.cc). Tokens are random per test; the file
// holds their SHA-256 only.
#include "server/security/auth.h"

#include <chrono>
#include <fstream>
#include <random>
#include <thread>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "grpc/health/v1/health.grpc.pb.h"
#include "server/common/sha256.h"
#include "tests/server/server_process.h"
#include "tests/test_support.h"

namespace hevsize::server {
namespace {

using ::hevsize::testing::StatusIs;
using ::testing::HasSubstr;
using ::testing::Not;
namespace v1 = hevsize::v1;

constexpr char kHashA[] = "2cf24dba5fb0a30e26e83b2ac5b9e29e1b161e5c1fa7425e73043362938b9824";  // sha256("hello")
constexpr char kHashB[] = "486ea46224d1bb4fb680f34f7c9ad96a8f24ec88be73ea8e5a6c65260e9cb8a7";  // sha256("world")

std::string RandomToken() {
  std::random_device rd;
  std::string t = "t-";
  const char* hex = "0123456789abcdef";
  for (int i = 0; i < 40; ++i) t += hex[rd() % 16];
  return t;
}

// ---- the token file ----

TEST(TokenFile, ParsesNamesRolesAndHashesSkippingCommentsAndBlankLines) {
  const std::string text = std::string("# hevsize tokens\n\n") + "alice submitter " + kHashA +
                           "  # rotated 2026-12\n" + "\tops\tadmin\t" + "486EA46224D1BB4FB680F34F7C9AD96A8F24EC88BE73EA8E5A6C65260E9CB8A7\r\n";
  auto t = TokenTable::Parse(text);
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  ASSERT_EQ(t->entries().size(), 2u);
  EXPECT_EQ(t->entries()[0].name, "alice");
  EXPECT_EQ(t->entries()[0].role, Role::kSubmitter);
  EXPECT_EQ(t->entries()[0].line, 3);
  EXPECT_EQ(DigestHex(t->entries()[0].sha256), kHashA);
  EXPECT_EQ(t->entries()[1].name, "ops");
  EXPECT_EQ(t->entries()[1].role, Role::kAdmin);
  EXPECT_EQ(DigestHex(t->entries()[1].sha256), kHashB) << "upper-case hex is read too";

  ASSERT_NE(t->Find("hello"), nullptr);
  EXPECT_EQ(t->Find("hello")->name, "alice");
  EXPECT_EQ(t->Find("world")->name, "ops");
  EXPECT_EQ(t->Find("hello "), nullptr);
  EXPECT_EQ(t->Find(""), nullptr);
  EXPECT_EQ(t->Find(kHashA), nullptr) << "the hash is not the token";
}

TEST(TokenFile, EachBadLineIsAnErrorNamingItsLineNumber) {
  const std::string ok = std::string("alice reader ") + kHashA + "\n";
  const std::pair<std::string, std::string> cases[] = {
      {ok + "bob reader\n", "line 2: expected 3 fields NAME ROLE SHA256HEX, found 2"},
      {ok + "\n# c\nbob owner " + kHashB + "\n", "line 4: ROLE 'owner' is not reader, submitter or admin"},
      {ok + "bob reader hello\n", "line 2: SHA256HEX has 5 characters, not 64 (the file holds the SHA-256 of each token, not the token)"},
      {ok + "bob reader " + std::string(63, 'a') + "g\n", "line 2: SHA256HEX is not 64 hex digits"},
      {ok + "bob admin " + kHashA + "\n", "line 2: the same hash as line 1 (each token once)"},
      {ok + "alice admin " + kHashB + "\n", "line 2: NAME 'alice' is listed with two roles"},
      {ok + "bo/b reader " + kHashB + "\n", "line 2: NAME may hold only A-Z a-z 0-9 _ . @ -"},
      {ok + "bob reader " + kHashB + " extra\n", "line 2: expected 3 fields NAME ROLE SHA256HEX, found 4"},
      {"# nothing\n\n", "holds no token (lines: NAME ROLE SHA256HEX)"},
  };
  for (const auto& [text, message] : cases) {
    SCOPED_TRACE(text);
    EXPECT_THAT(TokenTable::Parse(text), StatusIs(StatusCode::kInvalidArgument, message));
  }
  // Rotation: a NAME with two tokens of the same role.
  EXPECT_TRUE(TokenTable::Parse(ok + "alice reader " + kHashB + "\n").ok());
}

TEST(TokenFile, LoadErrorsNeverNameThePath) {
  const std::string dir = testing::MakeTempDir();
  const std::string path = dir + "/secret-tokens.txt";
  auto missing = TokenTable::Load(path);
  EXPECT_THAT(missing, StatusIs(StatusCode::kInvalidArgument, HasSubstr("--tokens: cannot read the file")));
  EXPECT_THAT(missing.status().message(), Not(HasSubstr("secret-tokens")));
  std::ofstream(path) << "alice reader " << kHashA << "\nbob\n";
  auto bad = TokenTable::Load(path);
  EXPECT_THAT(bad, StatusIs(StatusCode::kInvalidArgument,
                            "--tokens: line 2: expected 3 fields NAME ROLE SHA256HEX, found 1"));
}

// ---- the decision table ----

TEST(AuthorizeCall, FollowsTheDocumentedTable) {
  auto t = TokenTable::Parse(std::string("r reader ") + kHashA + "\ns submitter " + kHashB + "\n");
  ASSERT_TRUE(t.ok());
  const std::string svc = "/hevsize.v1.SizingService/";
  auto decide = [&](const std::string& method, std::vector<std::string_view> auth) {
    return AuthorizeCall(*t, method, auth);
  };
  EXPECT_EQ(decide("/grpc.health.v1.Health/Check", {}).code, grpc::StatusCode::OK) << "health is open";
  EXPECT_EQ(decide("/grpc.health.v1.Health/Watch", {"Bearer nonsense"}).code, grpc::StatusCode::OK);

  AuthDecision d = decide(svc + "GetStudy", {});
  EXPECT_EQ(d.code, grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(d.message, "missing bearer token: this server needs metadata 'authorization: Bearer TOKEN'");
  d = decide(svc + "GetStudy", {"Basic aGVsbG8="});
  EXPECT_EQ(d.code, grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(d.message, "authorization metadata is not 'Bearer TOKEN'");
  d = decide(svc + "GetStudy", {"Bearer hellx"});
  EXPECT_EQ(d.code, grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(d.message, "unknown bearer token");
  EXPECT_EQ(decide(svc + "GetStudy", {"Bearer hello", "Bearer world"}).code, grpc::StatusCode::UNAUTHENTICATED);

  for (const char* read : {"GetStudy", "ListStudies", "WatchStudy", "ListEvaluations", "LookupDesigns", "ListCycles",
                           "GetServerInfo"}) {
    SCOPED_TRACE(read);
    d = decide(svc + read, {"Bearer hello"});
    EXPECT_EQ(d.code, grpc::StatusCode::OK);
    ASSERT_NE(d.entry, nullptr);
    EXPECT_EQ(d.entry->name, "r");
  }
  EXPECT_EQ(decide("/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo", {"bearer hello"}).code,
            grpc::StatusCode::OK)
      << "reflection: any role; 'bearer' in any case";
  EXPECT_EQ(decide("/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo", {}).code,
            grpc::StatusCode::UNAUTHENTICATED);
  for (const char* write : {"SubmitStudy", "CancelStudy", "PutCycle", "EvaluateDesign"}) {
    SCOPED_TRACE(write);
    d = decide(svc + write, {"Bearer hello"});
    EXPECT_EQ(d.code, grpc::StatusCode::PERMISSION_DENIED);
    EXPECT_EQ(d.message, std::string("token 'r' has role reader; ") + write + " needs submitter or admin");
    EXPECT_EQ(decide(svc + write, {"Bearer world"}).code, grpc::StatusCode::OK);
  }
}

// ---- the real server ----

class TokenServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir();
    tokens_path_ = dir_ + "/tokens-file-path-marker";
    std::ofstream(tokens_path_) << "# test tokens\n"
                                << "viewer reader " << Sha256Hex(reader_) << "\n"
                                << "alice submitter " << Sha256Hex(alice_) << "\n"
                                << "bob submitter " << Sha256Hex(bob_) << "\n"
                                << "ops admin " << Sha256Hex(admin_) << "\n";
    server_ = std::make_unique<testing::ServerProcess>(
        dir_, std::vector<std::string>{"--workers", "2", "--tokens", tokens_path_, "--log-level", "debug"});
    ASSERT_TRUE(server_->Start()) << server_->log();
    v1::PutCycleRequest req;
    req.set_name("short");
    req.set_csv(testing::ShortCycleCsv());
    v1::Cycle cycle;
    ASSERT_TRUE(server_->stub()->PutCycle(As(alice_).get(), req, &cycle).ok());
  }
  void TearDown() override {
    if (!server_) return;
    server_->Stop();
    const std::string log = server_->log();
    for (const std::string& secret : {reader_, alice_, bob_, admin_, std::string("tokens-file-path-marker")}) {
      EXPECT_THAT(log, Not(HasSubstr(secret))) << "a token or the token file's path is in the log";
    }
    for (const std::string& secret : {reader_, alice_, bob_, admin_}) {
      EXPECT_THAT(log, Not(HasSubstr(Sha256Hex(secret)))) << "a token hash is in the log";
    }
  }

  // A context with a deadline and, unless empty, the token.
  static std::unique_ptr<grpc::ClientContext> As(const std::string& token) {
    auto ctx = testing::Deadline(30);
    if (!token.empty()) ctx->AddMetadata("authorization", "Bearer " + token);
    return ctx;
  }

  grpc::Status Submit(const std::string& token, v1::Study* study, const std::string& request_id = "",
                      std::uint64_t seed = 1) {
    v1::SubmitStudyRequest req;
    *req.mutable_spec() = testing::SmallSpec();
    req.mutable_spec()->set_doe_size(40);  // long enough to be cancelled while queued or running
    req.mutable_spec()->set_max_iterations(30);
    req.mutable_spec()->set_seed(seed);
    req.set_request_id(request_id);
    return server_->stub()->SubmitStudy(As(token).get(), req, study);
  }

  grpc::Status Cancel(const std::string& token, const std::string& id, v1::Study* study) {
    v1::CancelStudyRequest req;
    req.set_id(id);
    return server_->stub()->CancelStudy(As(token).get(), req, study);
  }

  std::string dir_;
  std::string tokens_path_;
  const std::string reader_ = RandomToken(), alice_ = RandomToken(), bob_ = RandomToken(), admin_ = RandomToken();
  std::unique_ptr<testing::ServerProcess> server_;
};

TEST_F(TokenServerTest, NoTokenOrAWrongOneIsUnauthenticated) {
  v1::ServerInfo info;
  EXPECT_THAT(server_->stub()->GetServerInfo(As("").get(), {}, &info),
              StatusIs(grpc::StatusCode::UNAUTHENTICATED,
                       "missing bearer token: this server needs metadata 'authorization: Bearer TOKEN'"));
  const std::string wrong = RandomToken();
  const grpc::Status s = server_->stub()->GetServerInfo(As(wrong).get(), {}, &info);
  EXPECT_THAT(s, StatusIs(grpc::StatusCode::UNAUTHENTICATED, "unknown bearer token"));
  EXPECT_THAT(s.error_message(), Not(HasSubstr(wrong)));
  v1::Study study;
  EXPECT_THAT(Submit(wrong, &study), StatusIs(grpc::StatusCode::UNAUTHENTICATED));
  EXPECT_TRUE(server_->stub()->GetServerInfo(As(reader_).get(), {}, &info).ok());
  EXPECT_FALSE(info.version().empty());
}

TEST_F(TokenServerTest, HealthChecksNeedNoToken) {
  auto health = grpc::health::v1::Health::NewStub(server_->channel());
  grpc::health::v1::HealthCheckRequest req;
  grpc::health::v1::HealthCheckResponse resp;
  ASSERT_TRUE(health->Check(testing::Deadline().get(), req, &resp).ok());
  EXPECT_EQ(resp.status(), grpc::health::v1::HealthCheckResponse::SERVING);
}

TEST_F(TokenServerTest, AReaderReadsButCannotSubmitUploadOrEvaluate) {
  v1::Study study;
  EXPECT_THAT(Submit(reader_, &study),
              StatusIs(grpc::StatusCode::PERMISSION_DENIED, "token 'viewer' has role reader; SubmitStudy needs "
                                                            "submitter or admin"));
  v1::PutCycleRequest put;
  put.set_name("other");
  put.set_csv(testing::ShortCycleCsv());
  v1::Cycle cycle;
  EXPECT_THAT(server_->stub()->PutCycle(As(reader_).get(), put, &cycle),
              StatusIs(grpc::StatusCode::PERMISSION_DENIED));
  v1::EvaluateDesignRequest eval;
  *eval.mutable_design() = testing::BaselineDesignProto();
  eval.add_cycles()->set_name("short");
  v1::DesignEvaluation evaluation;
  EXPECT_THAT(server_->stub()->EvaluateDesign(As(reader_).get(), eval, &evaluation),
              StatusIs(grpc::StatusCode::PERMISSION_DENIED));
  v1::ListCyclesResponse cycles;
  ASSERT_TRUE(server_->stub()->ListCycles(As(reader_).get(), {}, &cycles).ok());
  for (const v1::Cycle& c : cycles.cycles()) EXPECT_NE(c.name(), "other");
  v1::ListStudiesResponse list;
  EXPECT_TRUE(server_->stub()->ListStudies(As(reader_).get(), {}, &list).ok());
  EXPECT_EQ(list.studies_size(), 0);
  EXPECT_TRUE(server_->stub()->EvaluateDesign(As(bob_).get(), eval, &evaluation).ok()) << "a submitter evaluates";
}

// Every call here shares one connection (server_->stub()): the owner is the
// token of each call, not the connection's first caller.
TEST_F(TokenServerTest, StudiesRecordTheirOwnerWhoAloneOrAnAdminMayCancel) {
  v1::Study a1, a2, b1;
  ASSERT_TRUE(Submit(alice_, &a1).ok());
  ASSERT_TRUE(Submit(alice_, &a2).ok());
  ASSERT_TRUE(Submit(bob_, &b1).ok());
  EXPECT_EQ(a1.owner(), "alice");
  EXPECT_EQ(b1.owner(), "bob");
  v1::GetStudyRequest get;
  get.set_id(a1.id());
  v1::Study got;
  ASSERT_TRUE(server_->stub()->GetStudy(As(reader_).get(), get, &got).ok());
  EXPECT_EQ(got.owner(), "alice");

  // ListStudies by owner.
  v1::ListStudiesRequest list;
  list.set_owner("alice");
  v1::ListStudiesResponse page;
  ASSERT_TRUE(server_->stub()->ListStudies(As(reader_).get(), list, &page).ok());
  ASSERT_EQ(page.studies_size(), 2);
  EXPECT_EQ(page.studies(0).id(), a2.id());
  EXPECT_EQ(page.studies(1).id(), a1.id());
  list.set_owner("bob");
  ASSERT_TRUE(server_->stub()->ListStudies(As(reader_).get(), list, &page).ok());
  ASSERT_EQ(page.studies_size(), 1);
  EXPECT_EQ(page.studies(0).owner(), "bob");

  // Another owner: PERMISSION_DENIED, and the study goes on.
  v1::Study cancelled;
  EXPECT_THAT(Cancel(bob_, a1.id(), &cancelled),
              StatusIs(grpc::StatusCode::PERMISSION_DENIED,
                       "study '" + a1.id() + "' was submitted by another token; only its owner or an admin may "
                                             "cancel it"));
  EXPECT_THAT(Cancel(reader_, a1.id(), &cancelled), StatusIs(grpc::StatusCode::PERMISSION_DENIED));
  ASSERT_TRUE(server_->stub()->GetStudy(As(reader_).get(), get, &got).ok());
  EXPECT_NE(got.state(), v1::STUDY_STATE_CANCELLED);

  // The owner, and an admin for someone else's (a study that finished
  // meanwhile is returned unchanged: the call is allowed either way).
  EXPECT_TRUE(Cancel(alice_, a2.id(), &cancelled).ok());
  EXPECT_EQ(cancelled.owner(), "alice");
  EXPECT_TRUE(Cancel(admin_, b1.id(), &cancelled).ok());
  EXPECT_EQ(cancelled.owner(), "bob");
  EXPECT_TRUE(Cancel(admin_, a1.id(), &cancelled).ok());
  EXPECT_THAT(Cancel(bob_, "no-such-study", &cancelled), StatusIs(grpc::StatusCode::NOT_FOUND));
}

// A request id is an idempotency key of its owner (the token NAME) and its
// spec: bob's rq-1 is a study of bob's that he may cancel, never alice's
// (whose id he is not told); alice's retry of rq-1 is her study; rq-1 with
// another spec (seed 2) is ALREADY_EXISTS naming her first study.
TEST_F(TokenServerTest, RequestIdsAreScopedToTheirOwnerAndSpec) {
  v1::Study alice, bob, retry, other;
  ASSERT_TRUE(Submit(alice_, &alice, "rq-1").ok());
  EXPECT_EQ(alice.owner(), "alice");
  ASSERT_TRUE(Submit(bob_, &bob, "rq-1").ok());
  EXPECT_NE(bob.id(), alice.id());
  EXPECT_EQ(bob.owner(), "bob");
  EXPECT_EQ(bob.request_id(), "rq-1");
  EXPECT_THAT(bob.DebugString(), Not(HasSubstr(alice.id())));

  ASSERT_TRUE(Submit(alice_, &retry, "rq-1").ok());
  EXPECT_EQ(retry.id(), alice.id()) << "an idempotent retry";
  ASSERT_TRUE(Submit(bob_, &retry, "rq-1").ok());
  EXPECT_EQ(retry.id(), bob.id());

  EXPECT_THAT(Submit(alice_, &other, "rq-1", 2),
              StatusIs(grpc::StatusCode::ALREADY_EXISTS, "request_id 'rq-1' was used for study '" + alice.id() +
                                                             "' with a different spec; use a new request id"));
  const grpc::Status bobs = Submit(bob_, &other, "rq-1", 2);
  EXPECT_THAT(bobs, StatusIs(grpc::StatusCode::ALREADY_EXISTS, HasSubstr("'" + bob.id() + "'")));
  EXPECT_THAT(bobs.error_message(), Not(HasSubstr(alice.id())));

  v1::ListStudiesResponse page;
  ASSERT_TRUE(server_->stub()->ListStudies(As(reader_).get(), {}, &page).ok());
  EXPECT_EQ(page.studies_size(), 2) << "two studies: alice's and bob's";

  v1::Study cancelled;
  EXPECT_TRUE(Cancel(bob_, bob.id(), &cancelled).ok()) << "bob cancels his own rq-1";
  EXPECT_EQ(cancelled.owner(), "bob");
  EXPECT_TRUE(Cancel(alice_, alice.id(), &cancelled).ok());
}

TEST(TokenServerStart, ABadTokenFileIsAStartupErrorNamingTheLineNotThePath) {
  const std::string dir = testing::MakeTempDir();
  const std::string path = dir + "/tokens-path-marker";
  std::ofstream(path) << "alice submitter " << kHashA << "\nbob superuser " << kHashB << "\n";
  testing::ServerProcess server(dir, {"--tokens", path});
  EXPECT_FALSE(server.Start());
  EXPECT_EQ(server.WaitExit(5000), 2);
  const std::string log = server.log();
  EXPECT_THAT(log, HasSubstr("--tokens: line 2: ROLE 'superuser' is not reader, submitter or admin")) << log;
  EXPECT_THAT(log, Not(HasSubstr("tokens-path-marker"))) << log;
}

TEST(TokenServerStart, WithoutTokensEveryCallIsAllowedAndStudiesHaveNoOwner) {
  const std::string dir = testing::MakeTempDir();
  testing::ServerProcess server(dir, {"--workers", "1"});
  ASSERT_TRUE(server.Start()) << server.log();
  v1::SubmitStudyRequest req;
  *req.mutable_spec() = testing::SmallSpec();
  req.mutable_spec()->mutable_cycles(0)->set_name("builtin");
  v1::Study study;
  ASSERT_TRUE(server.stub()->SubmitStudy(testing::Deadline().get(), req, &study).ok());
  EXPECT_EQ(study.owner(), "");
  v1::CancelStudyRequest cancel;
  cancel.set_id(study.id());
  EXPECT_TRUE(server.stub()->CancelStudy(testing::Deadline().get(), cancel, &study).ok());
}

}  // namespace
}  // namespace hevsize::server
