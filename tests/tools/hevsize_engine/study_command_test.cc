// Copyright 2026 The hevsize Authors.
//
// Unit tests of the study command's spec file (ReadStudySpecFile) and of
// LoadStudySetup's model: the flags when given, else the spec's `model`.
#include <fstream>
#include <optional>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/test_support.h"
#include "tools/hevsize_engine/command_line.h"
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
  EXPECT_EQ(weight.status().message(), "spec.json: spec.cycles[0].weight = -1 must be >= 0 (0 means 1)");
  auto empty = ReadStudySpecFile(R"({"cycles":[{"weight":1}]})", "spec.json");
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.status().message(), "spec.json: spec.cycles[0].name is empty (builtin or a CSV file)");
  auto doe = ReadStudySpecFile(R"({"doeSize":1})", "spec.json");
  ASSERT_FALSE(doe.ok());
  EXPECT_EQ(doe.status().message(), "spec.json: spec.doe_size = 1 must be 0 (5 x free variables) or in [2, 10000]");
}

// The same proto paths as the server's (api::StudySpecFromProto,
// engine::ValidateStudySpec), after the file's name.
TEST(ReadStudySpecFileTest, ErrorsNameTheProtoPaths) {
  auto lower = ReadStudySpecFile(R"({"variables":[{"name":"bat_ah","lower":0.2}]})", "s.json");
  ASSERT_FALSE(lower.ok());
  EXPECT_EQ(lower.status().message(), "s.json: spec.variables.bat_ah.lower = 0.2 is below the model bound 0.5");
  auto weight = ReadStudySpecFile(R"({"cycles":[{"name":"builtin"},{"name":"c.csv","weight":-3}]})", "s.json");
  ASSERT_FALSE(weight.ok());
  EXPECT_EQ(weight.status().message(), "s.json: spec.cycles[1].weight = -3 must be >= 0 (0 means 1)");
  auto soc = ReadStudySpecFile(R"({"dp":{"socStep":0.5}})", "s.json");
  ASSERT_FALSE(soc.ok());
  EXPECT_EQ(soc.status().message(), "s.json: spec.dp.soc_step = 0.5 violates 0 < soc_step <= 0.1");
}

TEST(ReadStudySpecFileTest, ReadsTheSpecsModel) {
  std::optional<engine::ModelParameters> model;
  auto s = ReadStudySpecFile(R"({"model":{"profile":"hevsize-2026","payloadKg":1500}})", "spec.json", &model);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ASSERT_TRUE(model.has_value());
  EXPECT_EQ(model->profile, "hevsize-2026");
  EXPECT_EQ(model->vehicle.payload_kg, 1500.0);
  // No `model`: nothing (the caller's default applies).
  ASSERT_TRUE(ReadStudySpecFile(R"({"name":"t"})", "spec.json", &model).ok());
  EXPECT_FALSE(model.has_value());
  // An empty `model` is the default profile, hevsize-2027, as on the server.
  ASSERT_TRUE(ReadStudySpecFile(R"({"model":{}})", "spec.json", &model).ok());
  ASSERT_TRUE(model.has_value());
  EXPECT_EQ(model->profile, "hevsize-2027");
  auto bad = ReadStudySpecFile(R"({"model":{"profile":"paper-2013"}})", "spec.json", &model);
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.status().message(), StartsWith("spec.json: model.profile: profile 'paper-2013' is unknown"));
  auto payload = ReadStudySpecFile(R"({"model":{"payloadKg":-1}})", "spec.json", &model);
  ASSERT_FALSE(payload.ok());
  EXPECT_THAT(payload.status().message(), StartsWith("spec.json: model"));
}

std::string WriteSpec(const std::string& text) { return testing::WriteTempFile("spec.json", text); }

TEST(LoadStudySetupTest, TheSpecsModelUnlessAFlagIsGiven) {
  const std::string spec = WriteSpec(R"({"model":{"profile":"hevsize-2026","payloadKg":500}})");
  ModelArgs flags;  // defaults, not given
  auto a = LoadStudySetup(spec, "", "", flags);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_EQ(a->params.profile, "hevsize-2026");
  EXPECT_EQ(a->params.vehicle.payload_kg, 500.0);
  // --profile given: it replaces the spec's whole model (payload too).
  flags.profile = "paper-2012";
  flags.given = true;
  auto b = LoadStudySetup(spec, "", "", flags);
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  EXPECT_EQ(b->params.profile, "paper-2012");
  EXPECT_EQ(b->params.vehicle.payload_kg, 0.0);
  // A spec without `model`: the flags (here their defaults: hevsize-2027).
  auto c = LoadStudySetup(WriteSpec(R"({"name":"t"})"), "", "", ModelArgs{});
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->params.profile, "hevsize-2027");
}

// study --controller: the flag (the spec's proto3 JSON does not carry it),
// named in the text and refused when unknown.
TEST(StudyCommandControllerTest, FlagSetsTheEvaluatorsController) {
  EXPECT_THAT(HelpText("study"), HasSubstr("--controller TEXT:{dp, ecms, rules}=dp"));
  std::string out;
  ASSERT_EQ(hevsize::testing::RunCommand(hevsize::testing::EngineBinary() +
                                             " study --optimizer none --doe 2 --quiet --threads 1 --controller ecms",
                                         &out),
            0)
      << out;
  EXPECT_THAT(out, HasSubstr("(objective fuel, controller ecms)"));
  hevsize::testing::ExpectEngineBadInput("study --controller pid", "--controller");
}

}  // namespace
}  // namespace hevsize::tool
