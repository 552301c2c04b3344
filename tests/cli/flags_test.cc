// Copyright 2026 The hevsize Authors.
#include "engine/cli/flags.h"

#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace hevsize::cli {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

const std::vector<FlagSpec> kSpecs = {
    {"design", true, true},  // repeatable
    {"cycle", true, false},
    {"json", false, false},  // boolean
    {"steps", true, false},
    {"tol", true, false},
};

TEST(ParseFlagsTest, SeparateAndInlineValues) {
  const StatusOr<ParsedFlags> f = ParseFlags({"--cycle", "a.csv", "--steps=12"}, kSpecs);
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  EXPECT_TRUE(f->Has("cycle"));
  EXPECT_EQ(f->Get("cycle"), "a.csv");
  EXPECT_EQ(f->Get("steps"), "12");
  EXPECT_FALSE(f->Has("json"));
  EXPECT_FALSE(f->Has("tol"));
  EXPECT_EQ(f->Get("tol", "fallback"), "fallback");
  EXPECT_TRUE(f->positional().empty());
}

TEST(ParseFlagsTest, InlineValueMayContainEqualsAndBeEmpty) {
  const StatusOr<ParsedFlags> f = ParseFlags({"--design=i0=3,bat_ah=0.5", "--cycle="}, kSpecs);
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  EXPECT_EQ(f->Get("design"), "i0=3,bat_ah=0.5");
  EXPECT_TRUE(f->Has("cycle"));
  EXPECT_EQ(f->Get("cycle", "x"), "");
}

TEST(ParseFlagsTest, BooleanFlag) {
  const StatusOr<ParsedFlags> f = ParseFlags({"--json"}, kSpecs);
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  EXPECT_TRUE(f->Has("json"));
  // A boolean flag does not swallow the next argument.
  const StatusOr<ParsedFlags> g = ParseFlags({"--json", "file.csv"}, kSpecs);
  ASSERT_TRUE(g.ok());
  EXPECT_TRUE(g->Has("json"));
  EXPECT_THAT(g->positional(), ElementsAre("file.csv"));
  // ... and takes no inline value.
  const StatusOr<ParsedFlags> h = ParseFlags({"--json=yes"}, kSpecs);
  ASSERT_FALSE(h.ok());
  EXPECT_EQ(h.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(h.status().message(), HasSubstr("--json takes no value"));
}

TEST(ParseFlagsTest, PositionalArgumentsKeepTheirOrder) {
  const StatusOr<ParsedFlags> f = ParseFlags({"a", "--cycle", "c", "b", "-", "-x", "--"}, kSpecs);
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  // "-", "-x" and "--" are shorter than 3 characters or lack "--": positional.
  EXPECT_THAT(f->positional(), ElementsAre("a", "b", "-", "-x", "--"));
  EXPECT_EQ(f->Get("cycle"), "c");
}

TEST(ParseFlagsTest, RepeatableFlagCollectsAllValues) {
  const StatusOr<ParsedFlags> f = ParseFlags({"--design", "baseline", "--design=i0=3", "--design", "x"}, kSpecs);
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  EXPECT_THAT(f->All("design"), ElementsAre("baseline", "i0=3", "x"));
  EXPECT_EQ(f->Get("design"), "x");  // the last one
  EXPECT_TRUE(f->All("cycle").empty());
}

TEST(ParseFlagsTest, UnknownFlag) {
  const StatusOr<ParsedFlags> f = ParseFlags({"--cycle", "a", "--bogus", "1"}, kSpecs);
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(f.status().message(), "unknown flag --bogus");
  EXPECT_EQ(ParseFlags({"--bogus=1"}, kSpecs).status().message(), "unknown flag --bogus");
}

TEST(ParseFlagsTest, MissingValue) {
  const StatusOr<ParsedFlags> f = ParseFlags({"--json", "--cycle"}, kSpecs);
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.status().message(), "flag --cycle needs a value");
}

TEST(ParseFlagsTest, RepeatedNonRepeatableFlag) {
  StatusOr<ParsedFlags> f = ParseFlags({"--cycle", "a", "--cycle=b"}, kSpecs);
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.status().message(), "flag --cycle is given twice");
  f = ParseFlags({"--json", "--json"}, kSpecs);
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.status().message(), "flag --json is given twice");
}

TEST(ParsedFlagsTest, GetDouble) {
  const StatusOr<ParsedFlags> f = ParseFlags({"--tol=1.5e-3", "--steps", "7"}, kSpecs);
  ASSERT_TRUE(f.ok());
  StatusOr<double> d = f->GetDouble("tol", 9);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(*d, 1.5e-3);
  d = f->GetDouble("cycle", 2.25);  // absent: the fallback
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(*d, 2.25);
  d = f->GetDouble("steps", 0);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(*d, 7.0);
}

TEST(ParsedFlagsTest, GetDoubleErrorsNameTheFlag) {
  for (const char* bad : {"abc", "1.5x", "", "nan", "inf", "-inf", "+1", "1,5"}) {
    SCOPED_TRACE(bad);
    const StatusOr<ParsedFlags> f = ParseFlags({"--tol", bad}, kSpecs);
    ASSERT_TRUE(f.ok());
    const StatusOr<double> d = f->GetDouble("tol", 0);
    ASSERT_FALSE(d.ok());
    EXPECT_EQ(d.status().code(), StatusCode::kInvalidArgument);
    EXPECT_EQ(d.status().message(), "--tol: '" + std::string(bad) + "' is not a finite number");
  }
}

TEST(ParsedFlagsTest, GetInt) {
  const StatusOr<ParsedFlags> f = ParseFlags({"--steps=42"}, kSpecs);
  ASSERT_TRUE(f.ok());
  StatusOr<int> i = f->GetInt("steps", 0, 1, 100);
  ASSERT_TRUE(i.ok());
  EXPECT_EQ(*i, 42);
  i = f->GetInt("tol", 5, 1, 100);  // absent: the fallback (not range-checked)
  ASSERT_TRUE(i.ok());
  EXPECT_EQ(*i, 5);
  // The bounds are inclusive.
  EXPECT_TRUE(f->GetInt("steps", 0, 42, 42).ok());
}

TEST(ParsedFlagsTest, GetIntErrors) {
  StatusOr<ParsedFlags> f = ParseFlags({"--steps=4.5"}, kSpecs);
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(f->GetInt("steps", 0, 0, 10).status().message(), "--steps: '4.5' is not an integer");
  f = ParseFlags({"--steps", "ten"}, kSpecs);
  EXPECT_EQ(f->GetInt("steps", 0, 0, 10).status().message(), "--steps: 'ten' is not an integer");
  f = ParseFlags({"--steps", "99999999999999999999"}, kSpecs);  // beyond int
  EXPECT_FALSE(f->GetInt("steps", 0, 0, 10).ok());
  f = ParseFlags({"--steps", "11"}, kSpecs);
  const StatusOr<int> i = f->GetInt("steps", 0, 0, 10);
  ASSERT_FALSE(i.ok());
  EXPECT_EQ(i.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(i.status().message(), "--steps = 11 is outside [0, 10]");
  f = ParseFlags({"--steps", "-1"}, kSpecs);
  EXPECT_EQ(f->GetInt("steps", 0, 0, 10).status().message(), "--steps = -1 is outside [0, 10]");
}

}  // namespace
}  // namespace hevsize::cli
