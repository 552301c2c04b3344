// Copyright 2026 The hevsize Authors.
//
// What both roles share (server/app/listener.h): the port file, the host of
// a listen address, the TLS mode named in the log.
#include "server/app/listener.h"

#include <fstream>
#include <sstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/test_support.h"

namespace hevsize::server {
namespace {

TEST(ListenerTest, PortFileHoldsThePortAndANewline) {
  const std::string path = hevsize::testing::MakeTempDir() + "/port";
  ASSERT_THAT(WritePortFile(path, 50051), testing::IsOk());
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  EXPECT_EQ(s.str(), "50051\n");
  EXPECT_THAT(WritePortFile("", 1), testing::IsOk());  // no port file asked for
  EXPECT_FALSE(WritePortFile(hevsize::testing::MakeTempDir() + "/no/such/dir/port", 1).ok());
}

TEST(ListenerTest, HostOfDropsThePort) {
  EXPECT_EQ(HostOf("127.0.0.1:50051"), "127.0.0.1");
  EXPECT_EQ(HostOf("[::1]:0"), "[::1]");
  EXPECT_EQ(HostOf("0.0.0.0:80"), "0.0.0.0");
}

TEST(ListenerTest, TlsModeNamesTheThreeModes) {
  TlsServerFiles tls;
  EXPECT_STREQ(TlsMode(tls), "off");
  tls.cert = "c.pem";
  EXPECT_STREQ(TlsMode(tls), "on");
  tls.client_ca = "ca.pem";
  EXPECT_STREQ(TlsMode(tls), "mutual");
}

}  // namespace
}  // namespace hevsize::server
