// Copyright 2026 The hevsize Authors.
//
// Unit tests of client/commands_evaluations.cc: the evaluation commands'
// local inputs (client/commands.h): designs, design lists, --cycle values (no
// network).
#include "client/commands.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "tests/test_support.h"

namespace hevsize::client {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

TEST(ParseDesign, NamesAndOverrides) {
  auto b = ParseDesign("baseline");
  ASSERT_TRUE(b.ok());
  EXPECT_DOUBLE_EQ(b->mot_tor(), 1);
  EXPECT_DOUBLE_EQ(b->i0(), 4.769);
  auto p = ParseDesign("paper-optimum");
  ASSERT_TRUE(p.ok());
  EXPECT_DOUBLE_EQ(p->bat_ah(), 0.5);
  EXPECT_DOUBLE_EQ(p->i0(), 3.3);
  auto o = ParseDesign("bat_ah=2, i0=3.5");
  ASSERT_TRUE(o.ok()) << o.status().ToString();
  EXPECT_DOUBLE_EQ(o->bat_ah(), 2);
  EXPECT_DOUBLE_EQ(o->i0(), 3.5);
  EXPECT_DOUBLE_EQ(o->mot_spd(), 1);
  EXPECT_FALSE(ParseDesign("bat_ah=4").ok());  // outside [0.5, 3]
  EXPECT_FALSE(ParseDesign("nonsense=1").ok());
}

TEST(ParseDesignList, FlagsThenFileLinesInOrder) {
  const std::string file =
      "# designs to look up\n"
      "bat_ah=0.5\r\n"
      "\n"
      "   \n"
      "  mot_tor=1.5,i0=4  \n"
      "paper-optimum";  // no final newline
  auto list = ParseDesignList({"baseline", "bat_num=2"}, file, "d.txt");
  ASSERT_TRUE(list.ok()) << list.status().ToString();
  ASSERT_EQ(list->size(), 5u);
  EXPECT_DOUBLE_EQ((*list)[0].bat_num(), 1);
  EXPECT_DOUBLE_EQ((*list)[1].bat_num(), 2);
  EXPECT_DOUBLE_EQ((*list)[2].bat_ah(), 0.5);
  EXPECT_DOUBLE_EQ((*list)[3].mot_tor(), 1.5);
  EXPECT_DOUBLE_EQ((*list)[3].i0(), 4);
  EXPECT_DOUBLE_EQ((*list)[4].i0(), 3.3);
}

TEST(ParseDesignList, ErrorsNameTheFlagOrTheLine) {
  auto bad_flag = ParseDesignList({"baseline", "bat_ah=9"}, "", "");
  ASSERT_FALSE(bad_flag.ok());
  EXPECT_THAT(bad_flag.status().message(), StartsWith("--design 'bat_ah=9': "));
  EXPECT_THAT(bad_flag.status().message(), HasSubstr("bat_ah"));

  auto bad_line = ParseDesignList({}, "baseline\n# x\nmot_tor=0.1\n", "d.txt");
  ASSERT_FALSE(bad_line.ok());
  EXPECT_THAT(bad_line.status().message(), StartsWith("d.txt:3: "));

  auto empty = ParseDesignList({}, "# only a comment\n\n", "d.txt");
  ASSERT_FALSE(empty.ok());
  EXPECT_THAT(empty.status().message(), HasSubstr("no design"));
}

TEST(ParseCycleFlags, NamesAndWeights) {
  auto none = ParseCycleFlags({});
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->empty());
  auto c = ParseCycleFlags({"builtin", "cwtvc:2.5", "my-route_1"});
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  ASSERT_EQ(c->size(), 3u);
  EXPECT_EQ((*c)[0].name(), "builtin");
  EXPECT_DOUBLE_EQ((*c)[0].weight(), 1);
  EXPECT_EQ((*c)[1].name(), "cwtvc");
  EXPECT_DOUBLE_EQ((*c)[1].weight(), 2.5);
  EXPECT_EQ((*c)[2].name(), "my-route_1");
  for (const char* bad : {"cwtvc:0", "cwtvc:-1", "cwtvc:", "cwtvc:x", "cwtvc:nan", "Big", "../x.csv", ""}) {
    EXPECT_FALSE(ParseCycleFlags({bad}).ok()) << bad;
  }
}

}  // namespace
}  // namespace hevsize::client
