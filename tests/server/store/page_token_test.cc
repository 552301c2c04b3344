// Copyright 2026 The hevsize Authors.
//
// Unit tests of the store's page tokens (server/store/page_token.h): the encoding
// is stable (hand-computed hex), round trips are exact, anything else is
// INVALID_ARGUMENT, and page sizes resolve within their bounds.
#include "server/store/page_token.h"

#include <cstdint>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "tests/test_support.h"

namespace hevsize::server {
namespace {

using ::hevsize::testing::StatusIs;

TEST(PageTokenTest, EncodingIsHexOfKindAndFields) {
  // "S:123:0:id" = 53 3a 31 32 33 3a 30 3a 69 64.
  EXPECT_EQ(EncodePageToken({kStudiesToken, 123, 0, "id"}), "533a3132333a303a6964");
  // "O:-1:7:" = 4f 3a 2d 31 3a 37 3a.
  EXPECT_EQ(EncodePageToken({kStudyByOrdinalToken, -1, 7, ""}), "4f3a2d313a373a");
}

TEST(PageTokenTest, RoundTripsEveryFieldExactly) {
  const PageToken cases[] = {
      {kStudiesToken, 1700000000123, 0, "st-1"},
      {kStudyByObjectiveToken, DoubleBits(-0.0), 42, "k:with:colons"},
      {kAllByObjectiveToken, DoubleBits(std::numeric_limits<double>::infinity()), 0, std::string("nul\0byte", 8)},
      {kAllByCreationToken, std::numeric_limits<std::int64_t>::min(), std::numeric_limits<std::int64_t>::max(), "k"},
  };
  for (const PageToken& t : cases) {
    auto decoded = DecodePageToken(EncodePageToken(t), t.kind);
    ASSERT_TRUE(decoded.ok()) << decoded.status().ToString();
    EXPECT_EQ(decoded->kind, t.kind);
    EXPECT_EQ(decoded->a, t.a);
    EXPECT_EQ(decoded->b, t.b);
    EXPECT_EQ(decoded->text, t.text);
  }
}

TEST(PageTokenTest, MalformedTokensAreInvalidArgument) {
  const std::string good = EncodePageToken({kStudiesToken, 5, 0, "x"});
  const std::string bad[] = {
      "",                                              // too short
      good.substr(1),                                  // odd length
      "zz" + good.substr(2),                           // not hex
      "533A3132333A303A6964",                          // upper case is not what Encode makes
      EncodePageToken({kAllByCreationToken, 5, 0, "x"}),  // another listing's token
      "533a78783a303a6964",                            // "S:xx:0:id": a is not a number
      "533a3132333a",                                  // "S:123:": b is missing
  };
  for (const std::string& token : bad) {
    auto decoded = DecodePageToken(token, kStudiesToken);
    EXPECT_THAT(decoded.status(), StatusIs(StatusCode::kInvalidArgument)) << token;
    EXPECT_EQ(decoded.status().message(), "page_token is malformed") << token;
  }
}

TEST(PageTokenTest, DoubleBitsAreTheIeeeBits) {
  EXPECT_EQ(DoubleBits(0.0), 0);
  EXPECT_EQ(DoubleBits(-0.0), std::numeric_limits<std::int64_t>::min());  // only the sign bit
  EXPECT_EQ(DoubleBits(1.0), 0x3ff0000000000000);
  EXPECT_EQ(BitsDouble(0x4000000000000000), 2.0);
}

TEST(PageTokenTest, PageSizeZeroIsTheDefaultAndTheBoundsAreOneToAThousand) {
  EXPECT_EQ(*ResolvePageSize(0, 50), 50);
  EXPECT_EQ(*ResolvePageSize(1, 50), 1);
  EXPECT_EQ(*ResolvePageSize(1000, 50), 1000);
  auto big = ResolvePageSize(1001, 100);
  EXPECT_THAT(big.status(), StatusIs(StatusCode::kInvalidArgument));
  EXPECT_EQ(big.status().message(), "page_size = 1001 is outside [0, 1000] (0 means the default, 100)");
  EXPECT_THAT(ResolvePageSize(-1, 100).status(), StatusIs(StatusCode::kInvalidArgument));
}

}  // namespace
}  // namespace hevsize::server
