// Copyright 2026 The hevsize Authors.
//
// The CLI11 validators shared by hevsize-engine and hevsize
// (tools/cli/validators.h): accepted values, the bound in the message, and the
// range in the help's description.
#include "tools/cli/validators.h"

#include <limits>
#include <string>

#include <gtest/gtest.h>

namespace hevsize::cli {
namespace {

// Runs the validator on `text`: "" when accepted, else its message.
std::string Check(const CLI::Validator& v, std::string text) { return v(text); }

TEST(FiniteRangeTest, ClosedAndOpenBounds) {
  const CLI::Validator closed = FiniteRange(0, 1000);
  EXPECT_EQ(Check(closed, "0"), "");
  EXPECT_EQ(Check(closed, "1000"), "");
  EXPECT_EQ(Check(closed, "1000.5"), "1000.5 is outside [0, 1000]");
  EXPECT_EQ(Check(closed, "-1"), "-1 is outside [0, 1000]");
  EXPECT_EQ(closed.get_description(), "[0, 1000]");
  const CLI::Validator open = FiniteRange(0, 0.1, /*open_low=*/true);
  EXPECT_EQ(Check(open, "0"), "0 is outside (0, 0.1]");
  EXPECT_EQ(Check(open, "0.1"), "");
  EXPECT_EQ(Check(open, "1e-3"), "");
  EXPECT_EQ(open.get_description(), "(0, 0.1]");
}

TEST(FiniteRangeTest, RejectsNonNumbersAndNonFinite) {
  const CLI::Validator v = FiniteRange(-1e300, 1e300);
  for (const char* bad : {"abc", "", "1x", "nan", "inf", "-inf", "1,5"}) {
    EXPECT_EQ(Check(v, bad), std::string("'") + bad + "' is not a finite number") << bad;
  }
}

TEST(FiniteRangeTest, AnInfiniteUpperBoundReadsInf) {
  const CLI::Validator v = FiniteRange(0, std::numeric_limits<double>::infinity(), /*open_low=*/true);
  EXPECT_EQ(v.get_description(), "(0, inf)");
  EXPECT_EQ(Check(v, "1e300"), "");
}

TEST(IntRangeTest, IntegersOnlyWithinTheBounds) {
  const CLI::Validator v = IntRange(2, 1001);
  EXPECT_EQ(v.get_description(), "[2, 1001]");
  EXPECT_EQ(Check(v, "2"), "");
  EXPECT_EQ(Check(v, "1001"), "");
  EXPECT_EQ(Check(v, "1"), "1 is outside [2, 1001]");
  EXPECT_EQ(Check(v, "1002"), "1002 is outside [2, 1001]");
  for (const char* bad : {"", "2.5", "x", "3 ", "0x10"}) {
    EXPECT_EQ(Check(v, bad), std::string("'") + bad + "' is not an integer") << bad;
  }
  // The 2^53 bound of seeds fits.
  EXPECT_EQ(Check(IntRange(0, 9007199254740992LL), "9007199254740992"), "");
}

TEST(OneOfTest, NamesTheChoices) {
  const CLI::Validator v = OneOf({"slsqp", "cobyla", "none"});
  EXPECT_EQ(v.get_description(), "{slsqp, cobyla, none}");
  EXPECT_EQ(Check(v, "cobyla"), "");
  EXPECT_EQ(Check(v, "newton"), "'newton' is not one of slsqp, cobyla, none");
}

}  // namespace
}  // namespace hevsize::cli
