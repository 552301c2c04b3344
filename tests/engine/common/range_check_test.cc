// Copyright 2026 The hevsize Authors.
//
// engine/common/range_check.h: the bounds, open and closed ends, non-finite
// values, and that CheckRanges stops at the first failure in order.
#include "engine/common/range_check.h"

#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/test_support.h"

namespace hevsize {
namespace {

using ::hevsize::testing::IsOk;
using ::hevsize::testing::StatusIs;

TEST(CheckRangeTest, ClosedAndOpenEnds) {
  EXPECT_THAT(CheckRange("x", 0, 0, false, 1, "[0, 1]"), IsOk());
  EXPECT_THAT(CheckRange("x", 1, 0, false, 1, "[0, 1]"), IsOk());
  EXPECT_THAT(CheckRange("x", 0, 0, true, 1, "(0, 1]"),
              StatusIs(StatusCode::kInvalidArgument, "x = 0 must be in (0, 1]"));
  EXPECT_THAT(CheckRange("x", 1.5, 0, false, 1, "[0, 1]"),
              StatusIs(StatusCode::kInvalidArgument, "x = 1.5 must be in [0, 1]"));
  EXPECT_THAT(CheckRange("x", -0.25, 0, false, 1, "[0, 1]"),
              StatusIs(StatusCode::kInvalidArgument, "x = -0.25 must be in [0, 1]"));
}

TEST(CheckRangeTest, NonFiniteValuesAreOutside) {
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_THAT(CheckRange("x", std::numeric_limits<double>::quiet_NaN(), 0, false, 1, "[0, 1]"),
              StatusIs(StatusCode::kInvalidArgument, "x = nan must be in [0, 1]"));
  EXPECT_THAT(CheckRange("x", inf, 0, false, inf, "[0, inf)"), StatusIs(StatusCode::kInvalidArgument));
}

TEST(CheckRangesTest, PrefixesTheNameAndStopsAtTheFirstFailure) {
  EXPECT_THAT(CheckRanges("P.", {{"a", 1, 0, false, 2, "[0, 2]"}, {"b", 3, 0, false, 2, "[0, 2]"}}),
              StatusIs(StatusCode::kInvalidArgument, "P.b = 3 must be in [0, 2]"));
  EXPECT_THAT(CheckRanges("P.", {{"a", -1, 0, false, 2, "[0, 2]"}, {"b", 3, 0, false, 2, "[0, 2]"}}),
              StatusIs(StatusCode::kInvalidArgument, "P.a = -1 must be in [0, 2]"));
  EXPECT_THAT(CheckRanges("P.", {{"a", 1, 0, false, 2, "[0, 2]"}}), IsOk());
  EXPECT_THAT(CheckRanges("P.", {}), IsOk());
}

}  // namespace
}  // namespace hevsize
