// Copyright 2026 The hevsize Authors.
#include "engine/powertrain/design_variables.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/test_support.h"

namespace hevsize::engine {
namespace {

using ::hevsize::testing::StatusIs;

using ::testing::AllOf;
using ::testing::HasSubstr;

// ------------------------------------------------------------ bounds table

TEST(DesignVariableInfosTest, MatchesTheSpecSection7Table) {
  struct Row {
    const char* name;
    double lower, upper, baseline;
  };
  // Model spec section 7:
  //   mot_tor, mot_spd, motorp   1, 1, 1     [0.3, 2], [0.9, 2], [0.5, 1.5]
  //   Vdscale, Sscale            1, 1        [0.7, 1.5], [0.9, 1.2]
  //   bat_num, bat_ah            1, 1        [0.5, 3], [0.5, 3]
  //   i_0                        4.769       [2, 8]
  const Row expected[kNumDesignVariables] = {
      {"mot_tor", 0.3, 2.0, 1.0}, {"mot_spd", 0.9, 2.0, 1.0}, {"motorp", 0.5, 1.5, 1.0},
      {"vdscale", 0.7, 1.5, 1.0}, {"sscale", 0.9, 1.2, 1.0},  {"bat_num", 0.5, 3.0, 1.0},
      {"bat_ah", 0.5, 3.0, 1.0},  {"i0", 2.0, 8.0, 4.769},
  };
  const auto& infos = DesignVariableInfos();
  for (int i = 0; i < kNumDesignVariables; ++i) {
    SCOPED_TRACE(expected[i].name);
    EXPECT_STREQ(infos[i].name, expected[i].name);
    EXPECT_EQ(infos[i].lower, expected[i].lower);
    EXPECT_EQ(infos[i].upper, expected[i].upper);
    EXPECT_EQ(infos[i].baseline, expected[i].baseline);
    EXPECT_GT(std::strlen(infos[i].description), 0u);
    EXPECT_EQ(DesignVariableIndex(expected[i].name), i);
  }
  EXPECT_EQ(DesignVariableIndex("bogus"), -1);
  EXPECT_EQ(DesignVariableIndex(""), -1);
  EXPECT_EQ(DesignVariableIndex("I0"), -1);  // case matters
}

TEST(DesignVariableNamesTest, TheCanonicalOrderJoined) {
  EXPECT_EQ(DesignVariableNames(), "mot_tor, mot_spd, motorp, vdscale, sscale, bat_num, bat_ah, i0");
  EXPECT_EQ(DesignVariableNames(" "), "mot_tor mot_spd motorp vdscale sscale bat_num bat_ah i0");
  EXPECT_EQ(DesignVariableNames(""), "mot_tormot_spdmotorpvdscalesscalebat_numbat_ahi0");
}

TEST(DesignVariablesTest, BaselineEqualsTheInfoBaselines) {
  const auto values = BaselineDesign().ToArray();
  // Baseline: all scales 1, i0 = 4.769 (spec section 7).
  const std::array<double, kNumDesignVariables> expected = {1, 1, 1, 1, 1, 1, 1, 4.769};
  EXPECT_EQ(values, expected);
  EXPECT_TRUE(ValidateDesign(BaselineDesign()).ok());
}

TEST(DesignVariablesTest, ArrayOrderIsCanonical) {
  DesignVariables d;
  d.mot_tor = 1.1;
  d.mot_spd = 1.2;
  d.motorp = 1.3;
  d.vdscale = 1.4;
  d.sscale = 1.15;
  d.bat_num = 2.1;
  d.bat_ah = 2.2;
  d.i0 = 7.5;
  const std::array<double, kNumDesignVariables> expected = {1.1, 1.2, 1.3, 1.4, 1.15, 2.1, 2.2, 7.5};
  EXPECT_EQ(d.ToArray(), expected);
  EXPECT_EQ(DesignVariables::FromArray(expected), d);
}

TEST(DesignVariablesTest, PaperOptimumHasTable3Values) {
  const DesignVariables d = PaperOptimumDesign();
  // Paper Table 3: bat_ah 0.5, bat_num 1.26, i0 3.3, mot_tor 1.63, motorp 0.883, Vdscale 1.05, others 1.
  EXPECT_EQ(d.bat_ah, 0.5);
  EXPECT_EQ(d.bat_num, 1.26);
  EXPECT_EQ(d.i0, 3.3);
  EXPECT_EQ(d.mot_tor, 1.63);
  EXPECT_EQ(d.motorp, 0.883);
  EXPECT_EQ(d.vdscale, 1.05);
  EXPECT_EQ(d.mot_spd, 1.0);
  EXPECT_EQ(d.sscale, 1.0);
  EXPECT_TRUE(ValidateDesign(d).ok());
}

// -------------------------------------------------------------- ValidateDesign

TEST(ValidateDesignTest, MessageNamesTheVariableAndItsBounds) {
  DesignVariables d;
  d.bat_ah = 4;
  Status s = ValidateDesign(d);
  EXPECT_THAT(s, StatusIs(StatusCode::kInvalidArgument));
  EXPECT_EQ(s.message(), "bat_ah = 4 is outside its bounds [0.5, 3]");

  d = BaselineDesign();
  d.i0 = 1.99;
  s = ValidateDesign(d);
  EXPECT_EQ(s.message(), "i0 = 1.99 is outside its bounds [2, 8]");

  d = BaselineDesign();
  d.mot_tor = 0.29;
  EXPECT_THAT(ValidateDesign(d).message(), AllOf(HasSubstr("mot_tor"), HasSubstr("[0.3, 2]")));
  d = BaselineDesign();
  d.mot_spd = 2.5;
  EXPECT_THAT(ValidateDesign(d).message(), AllOf(HasSubstr("mot_spd"), HasSubstr("[0.9, 2]")));
  d = BaselineDesign();
  d.motorp = 0.4;
  EXPECT_THAT(ValidateDesign(d).message(), AllOf(HasSubstr("motorp"), HasSubstr("[0.5, 1.5]")));
  d = BaselineDesign();
  d.vdscale = 1.6;
  EXPECT_THAT(ValidateDesign(d).message(), AllOf(HasSubstr("vdscale"), HasSubstr("[0.7, 1.5]")));
  d = BaselineDesign();
  d.sscale = 0.8;
  EXPECT_THAT(ValidateDesign(d).message(), AllOf(HasSubstr("sscale"), HasSubstr("[0.9, 1.2]")));
  d = BaselineDesign();
  d.bat_num = 0.49;
  EXPECT_THAT(ValidateDesign(d).message(), AllOf(HasSubstr("bat_num"), HasSubstr("[0.5, 3]")));
}

TEST(ValidateDesignTest, BoundsAreInclusive) {
  const auto& infos = DesignVariableInfos();
  for (int i = 0; i < kNumDesignVariables; ++i) {
    SCOPED_TRACE(infos[i].name);
    auto v = BaselineDesign().ToArray();
    v[i] = infos[i].lower;
    EXPECT_TRUE(ValidateDesign(DesignVariables::FromArray(v)).ok());
    v[i] = infos[i].upper;
    EXPECT_TRUE(ValidateDesign(DesignVariables::FromArray(v)).ok());
    v[i] = std::nextafter(infos[i].upper, 1e9);  // one ulp above
    EXPECT_FALSE(ValidateDesign(DesignVariables::FromArray(v)).ok());
    v[i] = std::nextafter(infos[i].lower, -1e9);  // one ulp below
    EXPECT_FALSE(ValidateDesign(DesignVariables::FromArray(v)).ok());
  }
}

TEST(ValidateDesignTest, RejectsNonFiniteNamingTheVariable) {
  DesignVariables d;
  d.sscale = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ValidateDesign(d).message(), "sscale = nan is not a finite number");
  d = BaselineDesign();
  d.i0 = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ValidateDesign(d).message(), "i0 = inf is not a finite number");
}

TEST(ValidateDesignTest, ReportsTheFirstOffendingVariable) {
  DesignVariables d;
  d.motorp = 9;  // index 2
  d.bat_ah = 9;  // index 6
  EXPECT_THAT(ValidateDesign(d).message(), HasSubstr("motorp"));
}

// ------------------------------------------------------- ParseDesignOverrides

TEST(ParseDesignOverridesTest, HappyPathWithSpaces) {
  const StatusOr<DesignVariables> d = ParseDesignOverrides("  mot_tor = 1.5 ,bat_ah=0.75,\ti0= 3.3  ");
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  EXPECT_EQ(d->mot_tor, 1.5);
  EXPECT_EQ(d->bat_ah, 0.75);
  EXPECT_EQ(d->i0, 3.3);
  // The rest stays at the baseline.
  EXPECT_EQ(d->mot_spd, 1.0);
  EXPECT_EQ(d->motorp, 1.0);
  EXPECT_EQ(d->vdscale, 1.0);
  EXPECT_EQ(d->sscale, 1.0);
  EXPECT_EQ(d->bat_num, 1.0);
}

TEST(ParseDesignOverridesTest, AppliesOnTopOfTheGivenBase) {
  const StatusOr<DesignVariables> d = ParseDesignOverrides("vdscale=0.9", PaperOptimumDesign());
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  DesignVariables expected = PaperOptimumDesign();
  expected.vdscale = 0.9;
  EXPECT_EQ(*d, expected);
}

TEST(ParseDesignOverridesTest, EmptyStringGivesTheBase) {
  StatusOr<DesignVariables> d = ParseDesignOverrides("");
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  EXPECT_EQ(*d, BaselineDesign());
  d = ParseDesignOverrides("   ", PaperOptimumDesign());
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  EXPECT_EQ(*d, PaperOptimumDesign());
}

TEST(ParseDesignOverridesTest, UnknownKeyIsNamed) {
  const StatusOr<DesignVariables> d = ParseDesignOverrides("mot_tor=1,motor_power=1.2");
  ASSERT_FALSE(d.ok());
  EXPECT_THAT(d.status(), StatusIs(StatusCode::kInvalidArgument));
  EXPECT_THAT(d.status().message(), AllOf(HasSubstr("unknown variable 'motor_power'"), HasSubstr("motorp")));
}

TEST(ParseDesignOverridesTest, RepeatedKeyIsAnError) {
  const StatusOr<DesignVariables> d = ParseDesignOverrides("i0=3,mot_tor=1,i0=4");
  ASSERT_FALSE(d.ok());
  EXPECT_THAT(d.status().message(), HasSubstr("'i0' is given twice"));
}

TEST(ParseDesignOverridesTest, MalformedNumbersAreNamed) {
  for (const char* text : {"i0=3.3x", "i0=", "i0=abc", "i0=3,3", "i0=+3", "i0=0x3", "i0=3 4"}) {
    SCOPED_TRACE(text);
    const StatusOr<DesignVariables> d = ParseDesignOverrides(text);
    ASSERT_FALSE(d.ok());
    EXPECT_THAT(d.status(), StatusIs(StatusCode::kInvalidArgument));
  }
  EXPECT_THAT(ParseDesignOverrides("i0=3.3x").status().message(), HasSubstr("'3.3x' of 'i0' is not a number"));
  EXPECT_THAT(ParseDesignOverrides("i0=").status().message(), HasSubstr("'' of 'i0' is not a number"));
  // "i0=3,3": the second token "3" has no '='.
  EXPECT_THAT(ParseDesignOverrides("i0=3,3").status().message(), HasSubstr("'3' is not of the form key=value"));
  EXPECT_THAT(ParseDesignOverrides("mot_tor").status().message(), HasSubstr("'mot_tor' is not of the form"));
  EXPECT_THAT(ParseDesignOverrides("mot_tor=1,,i0=3").status().message(), HasSubstr("not of the form key=value"));
}

TEST(ParseDesignOverridesTest, NanAndInfAreRejected) {
  StatusOr<DesignVariables> d = ParseDesignOverrides("bat_num=nan");
  ASSERT_FALSE(d.ok());
  EXPECT_THAT(d.status().message(), AllOf(HasSubstr("bat_num"), HasSubstr("not a finite number")));
  d = ParseDesignOverrides("bat_num=inf");
  ASSERT_FALSE(d.ok());
  EXPECT_THAT(d.status().message(), AllOf(HasSubstr("bat_num"), HasSubstr("not a finite number")));
  d = ParseDesignOverrides("i0=-inf");
  ASSERT_FALSE(d.ok());
  EXPECT_THAT(d.status().message(), HasSubstr("i0"));
}

TEST(ParseDesignOverridesTest, OutOfBoundsIsRejectedWithTheBound) {
  const StatusOr<DesignVariables> d = ParseDesignOverrides("bat_ah=4");
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.status().message(), "design: bat_ah = 4 is outside its bounds [0.5, 3]");
}

TEST(ParseDesignOverridesTest, AcceptsExponentNotation) {
  const StatusOr<DesignVariables> d = ParseDesignOverrides("i0=5e0,bat_num=25e-1");
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  EXPECT_EQ(d->i0, 5.0);
  EXPECT_EQ(d->bat_num, 2.5);
}

// ------------------------------------------------------- ParseDesignArgument

TEST(ParseDesignArgumentTest, NamesAndOverrides) {
  StatusOr<DesignVariables> d = ParseDesignArgument("baseline");
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->ToArray(), BaselineDesign().ToArray());
  d = ParseDesignArgument("paper-optimum");
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->ToArray(), PaperOptimumDesign().ToArray());
  // Overrides go over the baseline: i0 = 3.3, mot_tor = 1.2, the rest 1.
  d = ParseDesignArgument("mot_tor=1.2,i0=3.3");
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  EXPECT_EQ(d->mot_tor, 1.2);
  EXPECT_EQ(d->i0, 3.3);
  EXPECT_EQ(d->bat_ah, 1.0);
  EXPECT_EQ(ParseDesignArgument("bat_ah=4").status().message(), "design: bat_ah = 4 is outside its bounds [0.5, 3]");
  EXPECT_FALSE(ParseDesignArgument("Baseline").ok());  // names are exact
}

// -------------------------------------------------------------- FormatDesign

TEST(FormatDesignTest, BaselineText) {
  EXPECT_EQ(FormatDesign(BaselineDesign()),
            "mot_tor=1,mot_spd=1,motorp=1,vdscale=1,sscale=1,bat_num=1,bat_ah=1,i0=4.769");
  EXPECT_EQ(FormatDesign(PaperOptimumDesign()),
            "mot_tor=1.63,mot_spd=1,motorp=0.883,vdscale=1.05,sscale=1,bat_num=1.26,bat_ah=0.5,i0=3.3");
}

TEST(FormatDesignTest, RoundTripsBitExactly) {
  std::mt19937_64 rng(20260101);  // fixed seed
  const auto& infos = DesignVariableInfos();
  for (int trial = 0; trial < 500; ++trial) {
    std::array<double, kNumDesignVariables> v;
    for (int i = 0; i < kNumDesignVariables; ++i) {
      std::uniform_real_distribution<double> u(infos[i].lower, infos[i].upper);
      v[i] = u(rng);
    }
    const DesignVariables d = DesignVariables::FromArray(v);
    const std::string text = FormatDesign(d);
    const StatusOr<DesignVariables> back = ParseDesignOverrides(text);
    ASSERT_TRUE(back.ok()) << text << ": " << back.status().ToString();
    const auto w = back->ToArray();
    for (int i = 0; i < kNumDesignVariables; ++i) {
      // Bit-exact: compare the representations, not a tolerance.
      uint64_t a, b;
      std::memcpy(&a, &v[i], sizeof a);
      std::memcpy(&b, &w[i], sizeof b);
      ASSERT_EQ(a, b) << text << " variable " << infos[i].name;
    }
  }
  // Values that need 17 significant digits.
  DesignVariables d;
  d.i0 = std::nextafter(3.3, 4.0);             // 3.3000000000000003
  d.bat_ah = std::nextafter(1.0, 2.0);         // 1.0000000000000002
  const StatusOr<DesignVariables> back = ParseDesignOverrides(FormatDesign(d));
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->i0, d.i0);
  EXPECT_EQ(back->bat_ah, d.bat_ah);
  EXPECT_NE(back->i0, 3.3);  // the test can tell the two apart
}

}  // namespace
}  // namespace hevsize::engine
