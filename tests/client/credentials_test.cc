// Copyright 2026 The hevsize Authors.
//
// The client's token and TLS inputs (client/credentials.h); end to end
// against a TLS server with tokens: hevsize_test.cc.
#include "client/credentials.h"

#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/test_support.h"

namespace hevsize::client {
namespace {

using ::hevsize::testing::StatusIs;
using ::testing::HasSubstr;
using ::testing::Not;

std::string Write(const std::string& name, const std::string& text) {
  static const std::string dir = testing::MakeTempDir();
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

TEST(ReadToken, TheFileWinsOverTheEnvironmentAndOnlyItsFirstLineCounts) {
  EXPECT_EQ(*ReadToken(std::nullopt, nullptr), "");
  EXPECT_EQ(*ReadToken(std::nullopt, ""), "");
  EXPECT_EQ(*ReadToken(std::nullopt, "  env-token\n"), "env-token");
  const std::string file = Write("token", "  file-token \r\nsecond line ignored\n");
  EXPECT_EQ(*ReadToken(file, "env-token"), "file-token");
}

TEST(ReadToken, BadTokensAreNamedErrorsThatNeverQuoteTheTokenOrThePath) {
  auto missing = ReadToken(Write("", "") + "/secret-path-marker", nullptr);
  EXPECT_THAT(missing, StatusIs(StatusCode::kInvalidArgument, HasSubstr("--token-file: cannot read the file")));
  EXPECT_THAT(missing.status().message(), Not(HasSubstr("secret-path-marker")));
  EXPECT_THAT(ReadToken(Write("empty", "\n"), nullptr),
              StatusIs(StatusCode::kInvalidArgument, "--token-file: the token is empty"));
  auto spaced = ReadToken(std::nullopt, "two secret-words");
  EXPECT_THAT(spaced, StatusIs(StatusCode::kInvalidArgument,
                               "HEVSIZE_TOKEN: the token holds a space, a control or a non-ASCII character"));
  EXPECT_THAT(spaced.status().message(), Not(HasSubstr("secret")));
  EXPECT_THAT(ReadToken(std::nullopt, std::string(kMaxTokenBytes + 1, 'a').c_str()),
              StatusIs(StatusCode::kInvalidArgument, "HEVSIZE_TOKEN: the token is longer than 4096 bytes"));
  EXPECT_TRUE(ReadToken(std::nullopt, std::string(kMaxTokenBytes, 'a').c_str()).ok());
}

TEST(MakeChannelCredentials, ChecksTheFlagCombinationAndThePemFiles) {
  EXPECT_TRUE(MakeChannelCredentials({}).ok()) << "plaintext";
  const std::string pem = Write("ca.pem", "-----BEGIN CERTIFICATE-----\nMIIB\n-----END CERTIFICATE-----\n");
  EXPECT_TRUE(MakeChannelCredentials({pem, "", "", ""}).ok());
  EXPECT_TRUE(MakeChannelCredentials({pem, pem, pem, ""}).ok());
  EXPECT_THAT(MakeChannelCredentials({pem, pem, "", ""}),
              StatusIs(StatusCode::kInvalidArgument, "--tls-cert needs --tls-key"));
  EXPECT_THAT(MakeChannelCredentials({pem, "", pem, ""}),
              StatusIs(StatusCode::kInvalidArgument, "--tls-key needs --tls-cert"));
  EXPECT_THAT(MakeChannelCredentials({"", pem, pem, ""}),
              StatusIs(StatusCode::kInvalidArgument, "--tls-cert and --tls-key need --tls-ca (TLS)"));
  const std::string text = Write("not.pem", "hello");
  EXPECT_THAT(MakeChannelCredentials({text, "", "", ""}),
              StatusIs(StatusCode::kInvalidArgument, "--tls-ca: " + text + " is not a PEM file"));
  EXPECT_THAT(MakeChannelCredentials({text + ".missing", "", "", ""}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("--tls-ca: cannot read " + text + ".missing")));
}

TEST(MakeSecureChannel, BuildsAChannelWithOrWithoutAToken) {
  EXPECT_TRUE(MakeSecureChannel("127.0.0.1:1", {}).ok());
  EXPECT_TRUE(MakeSecureChannel("127.0.0.1:1", {"", "", "", "a-token"}).ok());
  EXPECT_FALSE(MakeSecureChannel("127.0.0.1:1", {"", "x", "", ""}).ok());
}

}  // namespace
}  // namespace hevsize::client
