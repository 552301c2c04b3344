// Copyright 2026 The hevsize Authors.
//
// Unit tests of the study command's spec file (ReadStudySpecFile).
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tools/hevsize_engine/commands.h"

namespace hevsize::tool {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

TEST(ReadStudySpecFileTest, Proto3JsonWithDefaults) {
  auto s = ReadStudySpecFile(R"({"name":"t","doeSize":8,"seed":"7","maxIterations":3})", "spec.json");
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->name, "t");
  EXPECT_EQ(s->doe_size, 8);
  EXPECT_EQ(s->seed, 7u);
  EXPECT_EQ(s->max_iterations, 3);
  // No cycles: the built-in one, weight 1.
  ASSERT_EQ(s->cycles.size(), 1u);
  EXPECT_EQ(s->cycles[0].weight, 1.0);
  const engine::StudySpec d;
  EXPECT_EQ(s->cycles[0].cycle, d.cycles[0].cycle);
  EXPECT_EQ(s->xtol, d.xtol);
}

TEST(ReadStudySpecFileTest, CyclesMayBeFiles) {
  auto s = ReadStudySpecFile(R"({"cycles":[{"name":"../shared/cycles/cwtvc.csv","weight":2},{"name":"builtin"}]})",
                             "spec.json");
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ASSERT_EQ(s->cycles.size(), 2u);
  EXPECT_EQ(s->cycles[0].cycle, "../shared/cycles/cwtvc.csv");
  EXPECT_EQ(s->cycles[0].weight, 2.0);
  EXPECT_EQ(s->cycles[1].cycle, "builtin");
  EXPECT_EQ(s->cycles[1].weight, 1.0);  // 0 means 1
}

TEST(ResolveCycleNameTest, NamesResolveUnderTheCyclesDirLikeTheServer) {
  EXPECT_EQ(ResolveCycleName("cwtvc", "/data/cycles"), "/data/cycles/cwtvc.csv");
  EXPECT_EQ(ResolveCycleName("hhddt_cruise", "d"), "d/hhddt_cruise.csv");
  EXPECT_EQ(ResolveCycleName("builtin", "d"), "builtin") << "the built-in cycle is never a file";
  EXPECT_EQ(ResolveCycleName("../x/cwtvc.csv", "d"), "../x/cwtvc.csv") << "a path is not a name";
  EXPECT_EQ(ResolveCycleName("cwtvc", ""), "cwtvc") << "without a directory a name is a path";
}

TEST(ReadStudySpecFileTest, ErrorsNameTheFileAndTheField) {
  auto unknown = ReadStudySpecFile(R"({"doe":{"size":8}})", "spec.json");
  ASSERT_FALSE(unknown.ok());
  EXPECT_THAT(unknown.status().message(), HasSubstr("spec.json"));
  EXPECT_THAT(unknown.status().message(), HasSubstr("doe"));
  auto weight = ReadStudySpecFile(R"({"cycles":[{"name":"builtin","weight":-1}]})", "spec.json");
  ASSERT_FALSE(weight.ok());
  EXPECT_THAT(weight.status().message(), StartsWith("spec.json: cycles[0].weight = -1"));
  auto empty = ReadStudySpecFile(R"({"cycles":[{"weight":1}]})", "spec.json");
  ASSERT_FALSE(empty.ok());
  EXPECT_THAT(empty.status().message(), HasSubstr("cycles[0].name is empty"));
  auto doe = ReadStudySpecFile(R"({"doeSize":1})", "spec.json");
  ASSERT_FALSE(doe.ok());
  EXPECT_THAT(doe.status().message(), StartsWith("spec.json: "));
}

}  // namespace
}  // namespace hevsize::tool
