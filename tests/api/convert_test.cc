// Copyright 2026 The hevsize Authors.
//
// Unit tests of the proto <-> engine seam (api/convert.h): every value that
// comes in is validated with a message naming the field path and the bound,
// and what goes out round-trips. Pure functions, no network, no files.
#include "api/convert.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/design/study.h"
#include "engine/design/study_spec.h"
#include "engine/dp/dp_options.h"
#include "engine/powertrain/design_variables.h"
#include "engine/powertrain/performance.h"
#include "hevsize/v1/sizing_service.pb.h"
#include "tests/test_support.h"

namespace hevsize::api {
namespace {

using ::hevsize::testing::StatusIs;

using ::testing::HasSubstr;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

std::uint64_t Bits(double v) { return std::bit_cast<std::uint64_t>(v); }

// Expects `s` to be INVALID_ARGUMENT with exactly `message`.
template <typename T>
void ExpectInvalid(const StatusOr<T>& s, const std::string& message) {
  ASSERT_FALSE(s.ok()) << "expected INVALID_ARGUMENT: " << message;
  EXPECT_THAT(s.status(), StatusIs(StatusCode::kInvalidArgument)) << s.status().ToString();
  EXPECT_EQ(s.status().message(), message);
}
void ExpectInvalid(const Status& s, const std::string& message) {
  ASSERT_FALSE(s.ok()) << "expected INVALID_ARGUMENT: " << message;
  EXPECT_THAT(s, StatusIs(StatusCode::kInvalidArgument)) << s.ToString();
  EXPECT_EQ(s.message(), message);
}

// ---------------------------------------------------------------------------
// Design variables
// ---------------------------------------------------------------------------

hevsize::v1::DesignVariables BaselineProto() {
  hevsize::v1::DesignVariables p;
  p.set_mot_tor(1);
  p.set_mot_spd(1);
  p.set_motorp(1);
  p.set_vdscale(1);
  p.set_sscale(1);
  p.set_bat_num(1);
  p.set_bat_ah(1);
  p.set_i0(4.769);
  return p;
}

void SetVariable(hevsize::v1::DesignVariables* p, int i, double v) {
  switch (i) {
    case 0: p->set_mot_tor(v); break;
    case 1: p->set_mot_spd(v); break;
    case 2: p->set_motorp(v); break;
    case 3: p->set_vdscale(v); break;
    case 4: p->set_sscale(v); break;
    case 5: p->set_bat_num(v); break;
    case 6: p->set_bat_ah(v); break;
    case 7: p->set_i0(v); break;
    default: FAIL() << "no variable " << i;
  }
}

// The model bounds as design.proto and design_variables.h document them,
// stated by hand, with one value just outside each end.
struct VariableCase {
  const char* name;
  double lower, upper;
  double below, above;
  const char* below_text;  // "<below>" as the message prints it
  const char* above_text;
  const char* bounds_text;  // "[lower, upper]"
};
const VariableCase kVariables[] = {
    {"mot_tor", 0.3, 2.0, 0.29, 2.01, "0.29", "2.01", "[0.3, 2]"},
    {"mot_spd", 0.9, 2.0, 0.89, 2.5, "0.89", "2.5", "[0.9, 2]"},
    {"motorp", 0.5, 1.5, 0.49, 1.51, "0.49", "1.51", "[0.5, 1.5]"},
    {"vdscale", 0.7, 1.5, 0.6, 1.6, "0.6", "1.6", "[0.7, 1.5]"},
    {"sscale", 0.9, 1.2, 0.8, 1.25, "0.8", "1.25", "[0.9, 1.2]"},
    {"bat_num", 0.5, 3.0, 0.2, 3.5, "0.2", "3.5", "[0.5, 3]"},
    {"bat_ah", 0.5, 3.0, 0.4, 4, "0.4", "4", "[0.5, 3]"},
    {"i0", 2.0, 8.0, 1.5, 8.5, "1.5", "8.5", "[2, 8]"},
};

TEST(DesignFromProtoTest, AcceptsTheBaseline) {
  const auto d = DesignFromProto(BaselineProto(), "design");
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  EXPECT_EQ(*d, engine::BaselineDesign());
  EXPECT_EQ(d->i0, 4.769);
}

TEST(DesignFromProtoTest, TheHandStatedBoundsMatchTheModel) {
  for (int i = 0; i < engine::kNumDesignVariables; ++i) {
    EXPECT_STREQ(engine::DesignVariableInfos()[i].name, kVariables[i].name);
    EXPECT_EQ(engine::DesignVariableInfos()[i].lower, kVariables[i].lower) << kVariables[i].name;
    EXPECT_EQ(engine::DesignVariableInfos()[i].upper, kVariables[i].upper) << kVariables[i].name;
  }
}

TEST(DesignFromProtoTest, AcceptsBothBoundsInclusive) {
  for (int i = 0; i < engine::kNumDesignVariables; ++i) {
    for (double v : {kVariables[i].lower, kVariables[i].upper}) {
      hevsize::v1::DesignVariables p = BaselineProto();
      SetVariable(&p, i, v);
      const auto d = DesignFromProto(p, "design");
      ASSERT_TRUE(d.ok()) << kVariables[i].name << " = " << v << ": " << d.status().ToString();
      EXPECT_EQ(d->ToArray()[i], v);
    }
  }
}

TEST(DesignFromProtoTest, RejectsNonFiniteValuesNamingTheField) {
  const std::pair<double, const char*> bad[] = {{kNaN, "nan"}, {kInf, "inf"}, {-kInf, "-inf"}};
  for (int i = 0; i < engine::kNumDesignVariables; ++i) {
    for (const auto& [value, text] : bad) {
      SCOPED_TRACE(std::string(kVariables[i].name) + " = " + text);
      hevsize::v1::DesignVariables p = BaselineProto();
      SetVariable(&p, i, value);
      ExpectInvalid(DesignFromProto(p, "design"),
                    std::string("design.") + kVariables[i].name + " = " + text + " is not a finite number");
    }
  }
}

TEST(DesignFromProtoTest, RejectsValuesOutsideTheBoundsNamingFieldAndBounds) {
  for (int i = 0; i < engine::kNumDesignVariables; ++i) {
    const VariableCase& c = kVariables[i];
    SCOPED_TRACE(c.name);
    for (const auto& [value, text] : {std::pair{c.below, c.below_text}, std::pair{c.above, c.above_text}}) {
      hevsize::v1::DesignVariables p = BaselineProto();
      SetVariable(&p, i, value);
      ExpectInvalid(DesignFromProto(p, "designs[3]"), std::string("designs[3].") + c.name + " = " + text +
                                                          " is outside its bounds " + c.bounds_text);
    }
    // One ulp outside is outside too.
    hevsize::v1::DesignVariables p = BaselineProto();
    SetVariable(&p, i, std::nextafter(c.lower, -kInf));
    const auto s = DesignFromProto(p, "design");
    ASSERT_FALSE(s.ok());
    EXPECT_THAT(s.status().message(), HasSubstr(std::string("design.") + c.name + " = "));
    EXPECT_THAT(s.status().message(), HasSubstr(std::string("is outside its bounds ") + c.bounds_text));
  }
}

TEST(DesignFromProtoTest, AllZeroProtoIsRejectedAtTheFirstVariable) {
  ExpectInvalid(DesignFromProto(hevsize::v1::DesignVariables{}, "design"),
                "design.mot_tor = 0 is outside its bounds [0.3, 2]");
}

TEST(DesignToProtoTest, RoundTripIsBitExact) {
  engine::DesignVariables d;
  d.mot_tor = std::nextafter(1.0, 2.0);
  d.mot_spd = 0.1 + 0.2 + 1.0;  // 1.3000000000000000444
  d.motorp = 1.0 / 3.0 + 0.5;
  d.vdscale = std::nextafter(1.5, 0.0);
  d.sscale = 0.9;
  d.bat_num = 1.26;
  d.bat_ah = std::nextafter(0.5, 1.0);
  d.i0 = 4.769;
  const hevsize::v1::DesignVariables p = DesignToProto(d);
  const auto in = d.ToArray();
  const std::array<double, 8> out = {p.mot_tor(), p.mot_spd(), p.motorp(), p.vdscale(),
                                     p.sscale(),  p.bat_num(), p.bat_ah(), p.i0()};
  for (int i = 0; i < 8; ++i) EXPECT_EQ(Bits(out[i]), Bits(in[i])) << kVariables[i].name;

  // Through the wire bytes and back into the engine.
  std::string bytes;
  ASSERT_TRUE(p.SerializeToString(&bytes));
  hevsize::v1::DesignVariables q;
  ASSERT_TRUE(q.ParseFromString(bytes));
  const auto back = DesignFromProto(q, "design");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  const auto again = back->ToArray();
  for (int i = 0; i < 8; ++i) EXPECT_EQ(Bits(again[i]), Bits(in[i])) << kVariables[i].name;
}

TEST(DesignToProtoTest, CopiesWithoutValidatingAndKeepsTheSignOfZero) {
  engine::DesignVariables d;
  d.bat_ah = -0.0;
  d.i0 = 100;
  const hevsize::v1::DesignVariables p = DesignToProto(d);
  EXPECT_EQ(Bits(p.bat_ah()), Bits(-0.0));
  EXPECT_EQ(p.i0(), 100);
}

TEST(DesignValueTest, ReadsEachFieldByTheCanonicalIndex) {
  // Distinct values set through the generated setters (SetVariable's switch,
  // written by hand), read back by index.
  hevsize::v1::DesignVariables p;
  for (int i = 0; i < engine::kNumDesignVariables; ++i) SetVariable(&p, i, 10.0 + i);
  EXPECT_EQ(p.mot_tor(), 10.0);
  EXPECT_EQ(p.i0(), 17.0);
  for (int i = 0; i < engine::kNumDesignVariables; ++i) EXPECT_EQ(DesignValue(p, i), 10.0 + i) << kVariables[i].name;
  const std::array<double, 8> v = DesignArrayFromProto(p);
  EXPECT_EQ(v, (std::array<double, 8>{10, 11, 12, 13, 14, 15, 16, 17}));
  EXPECT_EQ(DesignValue(BaselineProto(), 7), 4.769);
  EXPECT_EQ(DesignValue(hevsize::v1::DesignVariables{}, 6), 0.0);
}

TEST(DesignValueTest, ArrayToProtoSetsEachFieldByIndex) {
  const hevsize::v1::DesignVariables p = DesignArrayToProto({0.5, 1.5, 0.75, 1.25, 1.1, 2.5, -0.0, 3.3});
  EXPECT_EQ(p.mot_tor(), 0.5);
  EXPECT_EQ(p.mot_spd(), 1.5);
  EXPECT_EQ(p.motorp(), 0.75);
  EXPECT_EQ(p.vdscale(), 1.25);
  EXPECT_EQ(p.sscale(), 1.1);
  EXPECT_EQ(p.bat_num(), 2.5);
  EXPECT_EQ(Bits(p.bat_ah()), Bits(-0.0));  // no validation, the sign kept
  EXPECT_EQ(p.i0(), 3.3);
}

// ---------------------------------------------------------------------------
// DP settings
// ---------------------------------------------------------------------------

TEST(DpOptionsFromProtoTest, ZeroFieldsAreTheDefaults) {
  const auto o = DpOptionsFromProto(hevsize::v1::DpSettings{}, "dp");
  ASSERT_TRUE(o.ok()) << o.status().ToString();
  EXPECT_EQ(o->soc_step, 0.0025);
  EXPECT_EQ(o->torque_controls, 11);
  EXPECT_EQ(o->shift_penalty_g, 0.5);
  EXPECT_EQ(o->threads, 1);
  EXPECT_EQ(o->boundary, engine::DpBoundaryMethod::kLevelSet);
  EXPECT_EQ(o->min_span_cells, 16);  // unset: the span refinement on
}

// min_span_cells is optional: an explicit 0 is the fixed grid, not the
// default; out of range it is named; a study spec carries it both ways.
TEST(DpOptionsFromProtoTest, MinSpanCellsZeroIsTheFixedGridAndRoundTrips) {
  hevsize::v1::DpSettings p;
  p.set_min_span_cells(0);
  const auto o = DpOptionsFromProto(p, "dp");
  ASSERT_TRUE(o.ok()) << o.status().ToString();
  EXPECT_EQ(o->min_span_cells, 0);
  p.set_min_span_cells(1001);
  ExpectInvalid(DpOptionsFromProto(p, "spec.dp"),
                "spec.dp: DpOptions::min_span_cells = 1001 violates 0 <= min_span_cells <= 1000");
  engine::StudySpec spec;
  spec.dp.min_span_cells = 3;
  const hevsize::v1::StudySpec proto = StudySpecToProto(spec);
  ASSERT_TRUE(proto.dp().has_min_span_cells());
  EXPECT_EQ(proto.dp().min_span_cells(), 3);
  const auto back = StudySpecFromProto(proto);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->dp.min_span_cells, 3);
}

TEST(DpOptionsFromProtoTest, SetValuesAreTaken) {
  hevsize::v1::DpSettings p;
  p.set_soc_step(0.01);
  p.set_torque_controls(21);
  p.set_shift_penalty_g(2.25);
  const auto o = DpOptionsFromProto(p, "dp");
  ASSERT_TRUE(o.ok()) << o.status().ToString();
  EXPECT_EQ(o->soc_step, 0.01);
  EXPECT_EQ(o->torque_controls, 21);
  EXPECT_EQ(o->shift_penalty_g, 2.25);
}

TEST(DpOptionsFromProtoTest, AnExplicitZeroShiftPenaltyIsZeroNotTheDefault) {
  hevsize::v1::DpSettings p;
  p.set_shift_penalty_g(0);
  const auto o = DpOptionsFromProto(p, "dp");
  ASSERT_TRUE(o.ok()) << o.status().ToString();
  EXPECT_EQ(o->shift_penalty_g, 0.0);
}

TEST(DpOptionsFromProtoTest, InvalidValuesAreNamedUnderTheField) {
  {
    hevsize::v1::DpSettings p;
    p.set_soc_step(0.5);
    ExpectInvalid(DpOptionsFromProto(p, "dp"), "dp: DpOptions::soc_step = 0.5 violates 0 < soc_step <= 0.1");
  }
  {
    hevsize::v1::DpSettings p;
    p.set_soc_step(-0.01);
    ExpectInvalid(DpOptionsFromProto(p, "dp"), "dp: DpOptions::soc_step = -0.01 violates 0 < soc_step <= 0.1");
  }
  {
    hevsize::v1::DpSettings p;
    p.set_torque_controls(1);
    ExpectInvalid(DpOptionsFromProto(p, "dp"),
                  "dp: DpOptions::torque_controls = 1 violates 2 <= torque_controls <= 1001");
  }
  {
    hevsize::v1::DpSettings p;
    p.set_torque_controls(1002);
    ExpectInvalid(DpOptionsFromProto(p, "spec.dp"),
                  "spec.dp: DpOptions::torque_controls = 1002 violates 2 <= torque_controls <= 1001");
  }
  {
    hevsize::v1::DpSettings p;
    p.set_shift_penalty_g(-1);
    ExpectInvalid(DpOptionsFromProto(p, "dp"),
                  "dp: DpOptions::shift_penalty_g = -1 violates 0 <= shift_penalty_g <= 1000");
  }
  {
    hevsize::v1::DpSettings p;
    p.set_soc_step(kNaN);
    ExpectInvalid(DpOptionsFromProto(p, "dp"), "dp.soc_step = nan is not a finite number");
  }
  {
    hevsize::v1::DpSettings p;
    p.set_shift_penalty_g(kInf);
    ExpectInvalid(DpOptionsFromProto(p, "dp"), "dp.shift_penalty_g = inf is not a finite number");
  }
}

// ---------------------------------------------------------------------------
// Cycle references
// ---------------------------------------------------------------------------

google::protobuf::RepeatedPtrField<hevsize::v1::CycleRef> Refs(
    const std::vector<std::pair<std::string, double>>& refs) {
  google::protobuf::RepeatedPtrField<hevsize::v1::CycleRef> out;
  for (const auto& [name, weight] : refs) {
    hevsize::v1::CycleRef* r = out.Add();
    r->set_name(name);
    r->set_weight(weight);
  }
  return out;
}

TEST(CyclesFromProtoTest, EmptyIsTheBuiltinCycle) {
  const auto c = CyclesFromProto(Refs({}), "cycles");
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  ASSERT_EQ(c->size(), 1u);
  EXPECT_EQ((*c)[0].cycle, "builtin");
  EXPECT_EQ((*c)[0].weight, 1.0);
}

TEST(CyclesFromProtoTest, NamesAndWeightsAreKeptInOrderAndZeroWeightMeansOne) {
  const auto c = CyclesFromProto(Refs({{"cwtvc", 2.5}, {"builtin", 0}, {"hhddt_2-b", 0.125}}), "cycles");
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  ASSERT_EQ(c->size(), 3u);
  EXPECT_EQ((*c)[0], (engine::StudyCycleSpec{"cwtvc", 2.5}));
  EXPECT_EQ((*c)[1], (engine::StudyCycleSpec{"builtin", 1.0}));
  EXPECT_EQ((*c)[2], (engine::StudyCycleSpec{"hhddt_2-b", 0.125}));
}

TEST(CyclesFromProtoTest, BadNamesAreRejectedNamingTheElement) {
  ExpectInvalid(CyclesFromProto(Refs({{"cwtvc", 1}, {"CWTVC", 1}}), "cycles"),
                "cycles[1].name = 'CWTVC' may only contain a-z, 0-9, '_' and '-'");
  ExpectInvalid(CyclesFromProto(Refs({{"my cycle", 1}}), "cycles"),
                "cycles[0].name = 'my cycle' may only contain a-z, 0-9, '_' and '-'");
  ExpectInvalid(CyclesFromProto(Refs({{"../etc", 1}}), "cycles"),
                "cycles[0].name = '../etc' may only contain a-z, 0-9, '_' and '-'");
  const std::string long_name(65, 'a');
  ExpectInvalid(CyclesFromProto(Refs({{long_name, 1}}), "cycles"),
                "cycles[0].name = '" + std::string(64, 'a') + "...(+1 bytes)' must have 1 to 64 characters");
  // A hostile name is echoed cut to 64 bytes and escaped.
  ExpectInvalid(CyclesFromProto(Refs({{std::string("a\nb\0c", 5), 1}}), "cycles"),
                "cycles[0].name = 'a\\nb\\x00c' may only contain a-z, 0-9, '_' and '-'");
  ExpectInvalid(CyclesFromProto(Refs({{"", 1}}), "cycles"), "cycles[0].name = '' must have 1 to 64 characters");
  // 64 characters is fine.
  EXPECT_TRUE(CyclesFromProto(Refs({{std::string(64, 'z'), 1}}), "cycles").ok());
}

TEST(CyclesFromProtoTest, BadWeightsAreRejectedNamingTheElement) {
  ExpectInvalid(CyclesFromProto(Refs({{"a", 1}, {"b", -1}}), "cycles"), "cycles[1].weight = -1 must be >= 0 (0 means 1)");
  ExpectInvalid(CyclesFromProto(Refs({{"a", -0.5}}), "spec.cycles"), "spec.cycles[0].weight = -0.5 must be >= 0 (0 means 1)");
  ExpectInvalid(CyclesFromProto(Refs({{"a", kNaN}}), "cycles"), "cycles[0].weight = nan is not a finite number");
  ExpectInvalid(CyclesFromProto(Refs({{"a", kInf}}), "cycles"), "cycles[0].weight = inf is not a finite number");
}

TEST(CycleWeightFromProtoTest, ZeroMeansOneAndNegativeOrNonFiniteIsNamed) {
  EXPECT_EQ(*CycleWeightFromProto(0, "w"), 1.0);
  EXPECT_EQ(*CycleWeightFromProto(-0.0, "w"), 1.0);
  EXPECT_EQ(*CycleWeightFromProto(2.5, "w"), 2.5);
  EXPECT_EQ(*CycleWeightFromProto(1e-300, "w"), 1e-300);
  ExpectInvalid(CycleWeightFromProto(-1e-300, "spec.cycles[1].weight"),
                "spec.cycles[1].weight = -1e-300 must be >= 0 (0 means 1)");
  ExpectInvalid(CycleWeightFromProto(-kInf, "w"), "w = -inf is not a finite number");
}

// Finding: two weights of 1e308 summed to inf and every normalized
// weight w/sum became 0 (0.0 L/100 km, OPTIMAL). The sum is checked:
// 1e308 + 1e308 = inf is refused; 8.9e307 * 2 = 1.78e308 < DBL_MAX passes.
TEST(CyclesFromProtoTest, Weights1e308SumOverflowIsRefused) {
  ExpectInvalid(CyclesFromProto(Refs({{"a", 1e308}, {"b", 1e308}}), "spec.cycles"),
                "spec.cycles: the weights sum to inf (overflow); the weights are normalized by their sum, so their "
                "sum must be finite");
  EXPECT_TRUE(CyclesFromProto(Refs({{"a", 8.9e307}, {"b", 8.9e307}}), "cycles").ok());
  EXPECT_TRUE(CyclesFromProto(Refs({{"a", 1e308}}), "cycles").ok()) << "one huge weight normalizes to 1";
}

TEST(StudySpecFromProtoTest, StudyNamesMustBePrintableText) {
  for (const std::string& name : {std::string("a\0b", 3), std::string("two\nlines"), std::string("\x1b[2J"),
                                 std::string("bad \xff utf-8")}) {
    hevsize::v1::StudySpec p;
    p.set_name(name);
    const auto s = StudySpecFromProto(p);
    EXPECT_THAT(s.status(), StatusIs(StatusCode::kInvalidArgument)) << name;
    EXPECT_THAT(s.status().message(), ::testing::HasSubstr("spec.name = '")) << name;
    EXPECT_THAT(s.status().message(), ::testing::HasSubstr("must be printable text")) << name;
  }
  hevsize::v1::StudySpec p;
  p.set_name("Größe — 2026");
  EXPECT_TRUE(StudySpecFromProto(p).ok());
}

TEST(ModelFromProtoTest, AHostileProfileNameIsCutAndEscaped) {
  hevsize::v1::ModelSelection m;
  m.set_profile(std::string(10000, 'p') + "\n");
  const auto r = ModelFromProto(m, "model");
  EXPECT_THAT(r.status(), StatusIs(StatusCode::kInvalidArgument));
  EXPECT_EQ(r.status().message(), "model.profile = '" + std::string(64, 'p') + "...(+9937 bytes)' is unknown");
}

TEST(CyclesFromProtoTest, AtMostSixteenCycles) {
  std::vector<std::pair<std::string, double>> refs;
  for (int i = 0; i < 16; ++i) {
    std::string name = "c";
    name += std::to_string(i);
    refs.push_back({name, 1});
  }
  const auto ok = CyclesFromProto(Refs(refs), "cycles");
  ASSERT_TRUE(ok.ok()) << ok.status().ToString();
  EXPECT_EQ(ok->size(), 16u);
  refs.push_back({"c16", 1});
  ExpectInvalid(CyclesFromProto(Refs(refs), "cycles"), "cycles has 17 cycles; at most 16");
}

// ---------------------------------------------------------------------------
// Study spec
// ---------------------------------------------------------------------------

hevsize::v1::VariableSpec* AddVariable(hevsize::v1::StudySpec* p, const std::string& name) {
  hevsize::v1::VariableSpec* v = p->add_variables();
  v->set_name(name);
  return v;
}

TEST(StudySpecFromProtoTest, AnEmptySpecIsTheEngineDefault) {
  const auto s = StudySpecFromProto(hevsize::v1::StudySpec{});
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_TRUE(*s == engine::StudySpec{});
  EXPECT_EQ(s->name, "study");
  ASSERT_EQ(s->cycles.size(), 1u);
  EXPECT_EQ(s->cycles[0].cycle, "builtin");
  EXPECT_EQ(s->doh_max, 0.4);
  EXPECT_EQ(s->top_speed_min_mph, 50);
  EXPECT_EQ(s->accel_time_max_s, 45);
  EXPECT_EQ(s->grade_min_percent, 20);
  EXPECT_EQ(s->doe_size, 0);
  EXPECT_EQ(s->seed, 1u);  // unset: the engine default 1
  EXPECT_EQ(s->optimizer, engine::StudyOptimizer::kSlsqp);
  EXPECT_EQ(s->max_iterations, 30);
  EXPECT_EQ(s->max_evaluations, 2000);
  for (int i = 0; i < engine::kNumDesignVariables; ++i) {
    EXPECT_TRUE(s->variables[i].free) << kVariables[i].name;
    EXPECT_EQ(s->variables[i].lower, kVariables[i].lower) << kVariables[i].name;
    EXPECT_EQ(s->variables[i].upper, kVariables[i].upper) << kVariables[i].name;
  }
}

TEST(StudySpecFromProtoTest, SetScalarsAreTaken) {
  hevsize::v1::StudySpec p;
  p.set_name("fleet-a");
  p.set_doh_max(0.3);
  p.set_top_speed_min_mph(55);
  p.set_accel_time_max_s(40);
  p.set_grade_min_percent(0);  // optional: an explicit 0 is 0
  p.set_doe_size(12);
  p.set_seed(77);
  p.set_optimizer(hevsize::v1::OPTIMIZER_BOBYQA);
  p.set_max_iterations(5);
  p.set_max_evaluations(50);
  p.mutable_dp()->set_torque_controls(5);
  const auto s = StudySpecFromProto(p);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->name, "fleet-a");
  EXPECT_EQ(s->doh_max, 0.3);
  EXPECT_EQ(s->top_speed_min_mph, 55);
  EXPECT_EQ(s->accel_time_max_s, 40);
  EXPECT_EQ(s->grade_min_percent, 0);
  EXPECT_EQ(s->doe_size, 12);
  EXPECT_EQ(s->seed, 77u);
  EXPECT_EQ(s->optimizer, engine::StudyOptimizer::kBobyqa);
  EXPECT_EQ(s->max_iterations, 5);
  EXPECT_EQ(s->max_evaluations, 50);
  EXPECT_EQ(s->dp.torque_controls, 5);
}

TEST(StudySpecFromProtoTest, EveryOptimizerEnumValueMaps) {
  const std::pair<hevsize::v1::Optimizer, engine::StudyOptimizer> cases[] = {
      {hevsize::v1::OPTIMIZER_UNSPECIFIED, engine::StudyOptimizer::kSlsqp},
      {hevsize::v1::OPTIMIZER_SLSQP, engine::StudyOptimizer::kSlsqp},
      {hevsize::v1::OPTIMIZER_COBYLA, engine::StudyOptimizer::kCobyla},
      {hevsize::v1::OPTIMIZER_BOBYQA, engine::StudyOptimizer::kBobyqa},
      {hevsize::v1::OPTIMIZER_NONE, engine::StudyOptimizer::kNone},
  };
  for (const auto& [wire, engine_value] : cases) {
    hevsize::v1::StudySpec p;
    p.set_optimizer(wire);
    const auto s = StudySpecFromProto(p);
    ASSERT_TRUE(s.ok()) << s.status().ToString();
    EXPECT_EQ(s->optimizer, engine_value) << hevsize::v1::Optimizer_Name(wire);
  }
}

TEST(StudySpecFromProtoTest, AFixedVariableWithValueZeroIsTheBaseline) {
  hevsize::v1::StudySpec p;
  AddVariable(&p, "i0")->set_fixed(true);
  AddVariable(&p, "sscale")->set_fixed(true);
  hevsize::v1::VariableSpec* v = AddVariable(&p, "bat_ah");
  v->set_fixed(true);
  v->set_value(2.5);
  const auto s = StudySpecFromProto(p);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_FALSE(s->variables[7].free);
  EXPECT_EQ(s->variables[7].value, 4.769);
  EXPECT_FALSE(s->variables[4].free);
  EXPECT_EQ(s->variables[4].value, 1.0);
  EXPECT_FALSE(s->variables[6].free);
  EXPECT_EQ(s->variables[6].value, 2.5);
  EXPECT_EQ(s->num_free(), 5);
}

TEST(VariablesFromProtoTest, ListedVariablesOverTheDefaults) {
  hevsize::v1::StudySpec p;
  hevsize::v1::VariableSpec* i0 = AddVariable(&p, "i0");
  i0->set_fixed(true);
  i0->set_value(3.3);
  i0->set_lower(7);  // unused for a fixed variable: the model bounds stay
  AddVariable(&p, "sscale")->set_fixed(true);  // value unset: the baseline 1
  hevsize::v1::VariableSpec* bat_ah = AddVariable(&p, "bat_ah");
  bat_ah->set_upper(2.5);  // lower unset: the model's 0.5
  bat_ah->set_value(9);    // unused for a free variable
  const auto v = VariablesFromProto(p.variables(), "spec.variables");
  ASSERT_TRUE(v.ok()) << v.status().ToString();
  EXPECT_EQ((*v)[7], (engine::StudyVariable{false, 2, 8, 3.3}));
  EXPECT_EQ((*v)[4], (engine::StudyVariable{false, 0.9, 1.2, 1}));
  EXPECT_EQ((*v)[6], (engine::StudyVariable{true, 0.5, 2.5, 1}));
  EXPECT_EQ((*v)[0], (engine::StudyVariable{true, 0.3, 2, 1}));  // unlisted
  // No validation of the bounds here (engine::ValidateStudySpec's).
  AddVariable(&p, "motorp")->set_lower(99);
  const auto w = VariablesFromProto(p.variables(), "spec.variables");
  ASSERT_TRUE(w.ok()) << w.status().ToString();
  EXPECT_EQ((*w)[2].lower, 99);
}

TEST(VariablesFromProtoTest, NamesAndFiniteNumbersAreChecked) {
  hevsize::v1::StudySpec p;
  AddVariable(&p, "i0");
  AddVariable(&p, "motor");
  ExpectInvalid(VariablesFromProto(p.variables(), "v"),
                "v[1].name = 'motor' is not a design variable (mot_tor, mot_spd, motorp, vdscale, sscale, bat_num, "
                "bat_ah, i0)");
  p.mutable_variables(1)->set_name("i0");
  ExpectInvalid(VariablesFromProto(p.variables(), "v"), "v[1].name = 'i0' is given twice");
  p.mutable_variables(1)->set_name("mot_spd");
  p.mutable_variables(1)->set_fixed(true);
  p.mutable_variables(1)->set_upper(kNaN);
  ExpectInvalid(VariablesFromProto(p.variables(), "v"), "v.mot_spd.upper = nan is not a finite number");
}

TEST(VariablesToProtoTest, AllEightInCanonicalOrderAndBack) {
  std::array<engine::StudyVariable, 8> v = engine::StudySpec::DefaultVariables();
  v[3] = {false, 0.7, 1.5, 1.05};
  v[5] = {true, 0.75, 2.25, 1};
  google::protobuf::RepeatedPtrField<hevsize::v1::VariableSpec> out;
  out.Add()->set_name("stale");  // replaced
  VariablesToProto(v, &out);
  ASSERT_EQ(out.size(), 8);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(out[i].name(), kVariables[i].name);
  EXPECT_TRUE(out[3].fixed());
  EXPECT_EQ(out[3].value(), 1.05);
  EXPECT_FALSE(out[5].fixed());
  EXPECT_EQ(out[5].lower(), 0.75);
  EXPECT_EQ(out[5].upper(), 2.25);
  const auto back = VariablesFromProto(out, "spec.variables");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(*back, v);
}

TEST(StudySpecFromProtoTest, AFreeVariableWithZeroBoundsTakesTheModelBounds) {
  hevsize::v1::StudySpec p;
  AddVariable(&p, "bat_ah");  // lower = upper = 0
  hevsize::v1::VariableSpec* half = AddVariable(&p, "i0");
  half->set_lower(3);  // upper = 0: the model's 8
  hevsize::v1::VariableSpec* other = AddVariable(&p, "mot_tor");
  other->set_upper(1.5);  // lower = 0: the model's 0.3
  const auto s = StudySpecFromProto(p);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_TRUE(s->variables[6].free);
  EXPECT_EQ(s->variables[6].lower, 0.5);
  EXPECT_EQ(s->variables[6].upper, 3.0);
  EXPECT_EQ(s->variables[7].lower, 3.0);
  EXPECT_EQ(s->variables[7].upper, 8.0);
  EXPECT_EQ(s->variables[0].lower, 0.3);
  EXPECT_EQ(s->variables[0].upper, 1.5);
}

TEST(StudySpecFromProtoTest, BoundsOutsideTheModelAreNamedWithTheBound) {
  {
    hevsize::v1::StudySpec p;
    AddVariable(&p, "i0")->set_fixed(true);
    AddVariable(&p, "bat_ah")->set_lower(0.2);
    ExpectInvalid(StudySpecFromProto(p), "spec.variables.bat_ah.lower = 0.2 is below the model bound 0.5");
  }
  {
    hevsize::v1::StudySpec p;
    AddVariable(&p, "bat_ah")->set_lower(-1);
    ExpectInvalid(StudySpecFromProto(p), "spec.variables.bat_ah.lower = -1 is below the model bound 0.5");
  }
  {
    hevsize::v1::StudySpec p;
    AddVariable(&p, "bat_num")->set_upper(3.5);
    ExpectInvalid(StudySpecFromProto(p), "spec.variables.bat_num.upper = 3.5 is above the model bound 3");
  }
  {
    hevsize::v1::StudySpec p;
    hevsize::v1::VariableSpec* v = AddVariable(&p, "bat_ah");
    v->set_fixed(true);
    v->set_value(5);
    ExpectInvalid(StudySpecFromProto(p), "spec.variables.bat_ah.value = 5 is above the model bound 3");
  }
}

TEST(StudySpecFromProtoTest, LowerMustBeBelowUpper) {
  {
    hevsize::v1::StudySpec p;
    hevsize::v1::VariableSpec* v = AddVariable(&p, "bat_ah");
    v->set_lower(2);
    v->set_upper(1);
    ExpectInvalid(StudySpecFromProto(p), 
                  "spec.variables.bat_ah.lower = 2 must be < spec.variables.bat_ah.upper = 1 for a free variable");
  }
  {
    hevsize::v1::StudySpec p;
    hevsize::v1::VariableSpec* v = AddVariable(&p, "i0");
    v->set_lower(4);
    v->set_upper(4);
    ExpectInvalid(StudySpecFromProto(p), 
                  "spec.variables.i0.lower = 4 must be < spec.variables.i0.upper = 4 for a free variable");
  }
}

TEST(StudySpecFromProtoTest, UnknownAndRepeatedVariableNames) {
  {
    hevsize::v1::StudySpec p;
    AddVariable(&p, "battery");
    ExpectInvalid(StudySpecFromProto(p),
                  "spec.variables[0].name = 'battery' is not a design variable (mot_tor, mot_spd, motorp, vdscale, "
                  "sscale, bat_num, bat_ah, i0)");
  }
  {
    hevsize::v1::StudySpec p;
    AddVariable(&p, "bat_ah");
    AddVariable(&p, "bat_ah");
    ExpectInvalid(StudySpecFromProto(p), "spec.variables[1].name = 'bat_ah' is given twice");
  }
  {
    hevsize::v1::StudySpec p;
    AddVariable(&p, "BAT_AH");  // names are case-sensitive
    const auto s = StudySpecFromProto(p);
    ASSERT_FALSE(s.ok());
    EXPECT_THAT(s.status().message(), HasSubstr("spec.variables[0].name = 'BAT_AH' is not a design variable"));
  }
}

TEST(StudySpecFromProtoTest, NonFiniteVariableNumbersAreNamed) {
  {
    hevsize::v1::StudySpec p;
    AddVariable(&p, "bat_ah")->set_lower(kNaN);
    ExpectInvalid(StudySpecFromProto(p), "spec.variables.bat_ah.lower = nan is not a finite number");
  }
  {
    hevsize::v1::StudySpec p;
    AddVariable(&p, "bat_ah")->set_upper(kInf);
    ExpectInvalid(StudySpecFromProto(p), "spec.variables.bat_ah.upper = inf is not a finite number");
  }
  {
    // Checked even when unused (a free variable's value).
    hevsize::v1::StudySpec p;
    AddVariable(&p, "mot_tor");
    AddVariable(&p, "bat_ah")->set_value(-kInf);
    ExpectInvalid(StudySpecFromProto(p), "spec.variables.bat_ah.value = -inf is not a finite number");
  }
}

TEST(StudySpecFromProtoTest, AnOptimizerNumberOutsideTheEnumIsRejected) {
  // Field 10 (optimizer), varint 99: what a newer client could send.
  hevsize::v1::StudySpec p;
  ASSERT_TRUE(p.ParseFromString(std::string("\x50\x63", 2)));
  ASSERT_EQ(static_cast<int>(p.optimizer()), 99);
  ExpectInvalid(StudySpecFromProto(p), "spec.optimizer = 99 is not an Optimizer value");
}

TEST(StudySpecFromProtoTest, NonFiniteConstraintBoundsAreNamed) {
  {
    hevsize::v1::StudySpec p;
    p.set_doh_max(kNaN);
    ExpectInvalid(StudySpecFromProto(p), "spec.doh_max = nan is not a finite number");
  }
  {
    hevsize::v1::StudySpec p;
    p.set_top_speed_min_mph(kInf);
    ExpectInvalid(StudySpecFromProto(p), "spec.top_speed_min_mph = inf is not a finite number");
  }
  {
    hevsize::v1::StudySpec p;
    p.set_accel_time_max_s(-kInf);
    ExpectInvalid(StudySpecFromProto(p), "spec.accel_time_max_s = -inf is not a finite number");
  }
  {
    hevsize::v1::StudySpec p;
    p.set_grade_min_percent(kNaN);
    ExpectInvalid(StudySpecFromProto(p), "spec.grade_min_percent = nan is not a finite number");
  }
}

TEST(StudySpecFromProtoTest, EngineValidationNamesTheProtoPaths) {
  {
    // Every variable fixed: each one valid, the combination is not.
    hevsize::v1::StudySpec p;
    for (const VariableCase& c : kVariables) AddVariable(&p, c.name)->set_fixed(true);
    ExpectInvalid(StudySpecFromProto(p),
                  "spec.variables has no free variable (at least one must be free)");
  }
  {
    hevsize::v1::StudySpec p;
    p.set_doh_max(1.5);
    ExpectInvalid(StudySpecFromProto(p), "spec.doh_max = 1.5 must be in (0, 1]");
  }
  {
    hevsize::v1::StudySpec p;
    p.set_doe_size(1);
    ExpectInvalid(StudySpecFromProto(p),
                  "spec.doe_size = 1 must be 0 (5 x free variables) or in [2, 10000]");
  }
  {
    hevsize::v1::StudySpec p;
    p.set_seed((std::uint64_t{1} << 53) + 1);
    const auto s = StudySpecFromProto(p);
    ASSERT_FALSE(s.ok());
    EXPECT_THAT(s.status(), StatusIs(StatusCode::kInvalidArgument));
    EXPECT_THAT(s.status().message(), ::testing::StartsWith("spec.seed = 9007199254740993"));
  }
  {
    hevsize::v1::StudySpec p;
    p.set_max_iterations(-3);
    ExpectInvalid(StudySpecFromProto(p), "spec.max_iterations = -3 must be in [1, 10000]");
  }
}

// Whether `path` ("spec.variables.bat_ah.lower", "spec.cycles[1].weight")
// names a field of hevsize.v1.StudySpec: each segment a field of the message
// before it, [i] only on a repeated field, and spec.variables.NAME by a
// design variable's name.
bool IsStudySpecPath(const std::string& path) {
  const std::string root = "spec";
  if (path.compare(0, root.size(), root) != 0) return false;
  const google::protobuf::Descriptor* d = hevsize::v1::StudySpec::descriptor();
  std::string rest = path.substr(root.size());
  bool variable_name_next = false;
  while (!rest.empty()) {
    if (rest[0] != '.') return false;
    rest.erase(0, 1);
    const size_t end = rest.find('.');
    std::string segment = rest.substr(0, end);
    rest = end == std::string::npos ? "" : rest.substr(end);
    if (variable_name_next) {
      if (engine::DesignVariableIndex(segment) < 0) return false;
      variable_name_next = false;
      continue;
    }
    bool indexed = false;
    if (const size_t bracket = segment.find('['); bracket != std::string::npos) {
      if (segment.back() != ']') return false;
      indexed = true;
      segment.resize(bracket);
    }
    if (d == nullptr) return false;
    const google::protobuf::FieldDescriptor* f = d->FindFieldByName(segment);
    if (f == nullptr || (indexed && !f->is_repeated())) return false;
    variable_name_next = f->is_repeated() && !indexed && f->message_type() == hevsize::v1::VariableSpec::descriptor();
    d = f->message_type();
  }
  return true;
}

TEST(StudySpecPathTest, TheResolverRefusesWhatTheProtoDoesNotHave) {
  EXPECT_TRUE(IsStudySpecPath("spec.doe_size"));
  EXPECT_TRUE(IsStudySpecPath("spec.variables.bat_ah.lower"));
  EXPECT_TRUE(IsStudySpecPath("spec.variables[2].name"));
  EXPECT_TRUE(IsStudySpecPath("spec.cycles[1].weight"));
  EXPECT_TRUE(IsStudySpecPath("spec.dp.soc_step"));
  EXPECT_FALSE(IsStudySpecPath("spec.doe.size"));
  EXPECT_FALSE(IsStudySpecPath("StudySpec.doe_size"));
  EXPECT_FALSE(IsStudySpecPath("spec.constraints.doh_max"));
  EXPECT_FALSE(IsStudySpecPath("spec.variables.battery.lower"));
  EXPECT_FALSE(IsStudySpecPath("spec.variables.bat_ah.low"));
  EXPECT_FALSE(IsStudySpecPath("spec.doe_size[0]"));
  EXPECT_FALSE(IsStudySpecPath("spec.dp.threads"));  // a server setting, not a request field
  EXPECT_FALSE(IsStudySpecPath("spec.doe_size.x"));
}

// Every range and rule of engine::ValidateStudySpec that a proto spec can
// break: the message starts with the field's proto path, which the
// descriptor resolves, then " = " and the value.
TEST(StudySpecFromProtoTest, EveryValidationMessageNamesAProtoPath) {
  struct Case {
    std::string path;
    std::function<void(hevsize::v1::StudySpec*)> set;
  };
  const std::vector<Case> cases = {
      {"spec.cycles[1].weight", [](auto* p) { p->add_cycles()->set_name("builtin");
                                              p->add_cycles()->set_name("cwtvc");
                                              p->mutable_cycles(1)->set_weight(-1); }},
      {"spec.cycles[0].name", [](auto* p) { p->add_cycles()->set_name("A"); }},
      {"spec.variables[0].name", [](auto* p) { p->add_variables()->set_name("a"); }},
      {"spec.variables.bat_ah.lower", [](auto* p) { AddVariable(p, "bat_ah")->set_lower(0.2); }},
      {"spec.variables.bat_ah.upper", [](auto* p) { AddVariable(p, "bat_ah")->set_upper(4); }},
      {"spec.variables.i0.value", [](auto* p) { AddVariable(p, "i0")->set_fixed(true);
                                                p->mutable_variables(0)->set_value(1); }},
      {"spec.variables.motorp.lower", [](auto* p) { AddVariable(p, "motorp")->set_lower(1.2);
                                                    p->mutable_variables(0)->set_upper(1.1); }},
      {"spec.doh_max", [](auto* p) { p->set_doh_max(0); }},
      {"spec.top_speed_min_mph", [](auto* p) { p->set_top_speed_min_mph(201); }},
      {"spec.accel_time_max_s", [](auto* p) { p->set_accel_time_max_s(-1); }},
      {"spec.grade_min_percent", [](auto* p) { p->set_grade_min_percent(-101); }},
      {"spec.doe_size", [](auto* p) { p->set_doe_size(100001); }},
      {"spec.seed", [](auto* p) { p->set_seed(~std::uint64_t{0}); }},
      {"spec.lhs.iterations", [](auto* p) { p->mutable_lhs()->set_iterations(-1); }},
      {"spec.lhs.phi_p", [](auto* p) { p->mutable_lhs()->set_phi_p(201); }},
      {"spec.optimizer", [](auto* p) { p->set_optimizer(static_cast<hevsize::v1::Optimizer>(5)); }},
      {"spec.max_iterations", [](auto* p) { p->set_max_iterations(10001); }},
      {"spec.max_evaluations", [](auto* p) { p->set_max_evaluations(-1); }},
      {"spec.xtol", [](auto* p) { p->set_xtol(1.5); }},
      {"spec.ftol", [](auto* p) { p->set_ftol(-1); }},
      {"spec.fd_step", [](auto* p) { p->set_fd_step(0.3); }},
      {"spec.penalty", [](auto* p) { p->set_penalty(-1); }},
      {"spec.starts", [](auto* p) { p->set_starts(17); }},
      {"spec.near_optimal_percent", [](auto* p) { p->set_near_optimal_percent(-1); }},
      {"spec.dp.soc_step", [](auto* p) { p->mutable_dp()->set_soc_step(-0.01); }},
      {"spec.dp.torque_controls", [](auto* p) { p->mutable_dp()->set_torque_controls(1); }},
      {"spec.dp.shift_penalty_g", [](auto* p) { p->mutable_dp()->set_shift_penalty_g(1001); }},
      {"spec.dp.min_span_cells", [](auto* p) { p->mutable_dp()->set_min_span_cells(-1); }},
      {"spec.cost.battery_usd_per_kwh", [](auto* p) { p->mutable_cost()->set_battery_usd_per_kwh(-1); }},
      {"spec.cost.motor_usd_per_kw", [](auto* p) { p->mutable_cost()->set_motor_usd_per_kw(1001); }},
      {"spec.cost.motor_base_usd", [](auto* p) { p->mutable_cost()->set_motor_base_usd(-1); }},
      {"spec.cost.engine_usd_per_kw", [](auto* p) { p->mutable_cost()->set_engine_usd_per_kw(-1); }},
      {"spec.cost.engine_base_usd", [](auto* p) { p->mutable_cost()->set_engine_base_usd(2e6); }},
      {"spec.cost.retail_markup", [](auto* p) { p->mutable_cost()->set_retail_markup(0.9); }},
      {"spec.cost.first_year_distance_km", [](auto* p) { p->mutable_cost()->set_first_year_distance_km(-1); }},
      {"spec.cost.distance_factor_per_year", [](auto* p) { p->mutable_cost()->set_distance_factor_per_year(0); }},
      {"spec.cost.life_years", [](auto* p) { p->mutable_cost()->set_life_years(51); }},
      {"spec.cost.discount_rate_per_year", [](auto* p) { p->mutable_cost()->set_discount_rate_per_year(1.5); }},
      {"spec.cost.diesel_usd_per_l", [](auto* p) { p->mutable_cost()->set_diesel_usd_per_l(-1); }},
      {"spec.pareto.points", [](auto* p) { p->mutable_pareto()->set_points(101); }},
      {"spec.pareto.max_iterations_per_point", [](auto* p) { p->mutable_pareto()->set_max_iterations_per_point(0); }},
      {"spec.pareto.binding_tolerance", [](auto* p) { p->mutable_pareto()->set_binding_tolerance(2); }},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.path);
    hevsize::v1::StudySpec p;
    c.set(&p);
    const auto s = StudySpecFromProto(p);
    ASSERT_FALSE(s.ok());
    EXPECT_THAT(s.status(), StatusIs(StatusCode::kInvalidArgument));
    const std::string& m = s.status().message();
    EXPECT_EQ(m.substr(0, c.path.size() + 3), c.path + " = ") << m;
    EXPECT_TRUE(IsStudySpecPath(c.path));
  }
  // The one rule across variables names the repeated field.
  hevsize::v1::StudySpec p;
  for (const VariableCase& c : kVariables) AddVariable(&p, c.name)->set_fixed(true);
  const auto s = StudySpecFromProto(p);
  ASSERT_FALSE(s.ok());
  EXPECT_TRUE(IsStudySpecPath(s.status().message().substr(0, s.status().message().find(' '))));
}

// The paths promised in proto/hevsize/v1/sizing_service.proto, exactly.
TEST(StudySpecFromProtoTest, ThePromisedPathsExactly) {
  hevsize::v1::StudySpec a;
  a.set_doe_size(1);
  ExpectInvalid(StudySpecFromProto(a), "spec.doe_size = 1 must be 0 (5 x free variables) or in [2, 10000]");
  hevsize::v1::StudySpec b;
  AddVariable(&b, "i0")->set_fixed(true);
  AddVariable(&b, "bat_ah")->set_lower(0.2);
  ExpectInvalid(StudySpecFromProto(b), "spec.variables.bat_ah.lower = 0.2 is below the model bound 0.5");
  hevsize::v1::StudySpec c;
  c.add_cycles()->set_name("builtin");
  hevsize::v1::CycleRef* second = c.add_cycles();
  second->set_name("cwtvc");
  second->set_weight(-2);
  ExpectInvalid(StudySpecFromProto(c), "spec.cycles[1].weight = -2 must be >= 0 (0 means 1)");
  second->set_weight(kNaN);
  ExpectInvalid(StudySpecFromProto(c), "spec.cycles[1].weight = nan is not a finite number");
}

TEST(StudySpecFromProtoTest, NestedErrorsCarryTheirPath) {
  {
    hevsize::v1::StudySpec p;
    hevsize::v1::CycleRef* r = p.add_cycles();
    r->set_name("Bad");
    ExpectInvalid(StudySpecFromProto(p), "spec.cycles[0].name = 'Bad' may only contain a-z, 0-9, '_' and '-'");
  }
  {
    hevsize::v1::StudySpec p;
    p.mutable_dp()->set_soc_step(0.5);
    ExpectInvalid(StudySpecFromProto(p), "spec.dp.soc_step = 0.5 violates 0 < soc_step <= 0.1");
  }
  {
    hevsize::v1::StudySpec p;
    p.set_name(std::string(201, 'n'));
    ExpectInvalid(StudySpecFromProto(p), "spec.name is longer than 200 characters");
    p.set_name(std::string(200, 'n'));
    EXPECT_TRUE(StudySpecFromProto(p).ok());
  }
}

engine::StudySpec CustomSpec(engine::StudyOptimizer optimizer) {
  engine::StudySpec s;
  s.name = "fleet-b sizing";
  s.cycles = {{"cwtvc", 2.0}, {"builtin", 0.5}, {"uploaded_1", 1.25}};
  s.variables[0].lower = 0.5;  // mot_tor free over [0.5, 1.8]
  s.variables[0].upper = 1.8;
  s.variables[4].free = false;  // sscale fixed at 1.1
  s.variables[4].value = 1.1;
  s.variables[6].lower = 0.6;  // bat_ah free over [0.6, 2.5]
  s.variables[6].upper = 2.5;
  s.variables[7].free = false;  // i0 fixed at 3.3
  s.variables[7].value = 3.3;
  s.doh_max = 0.55;
  s.top_speed_min_mph = 45;
  s.accel_time_max_s = 52.5;
  s.grade_min_percent = -5;
  s.doe_size = 24;
  s.seed = 9007199254740992u;  // 2^53, the largest allowed
  s.optimizer = optimizer;
  s.max_iterations = 7;
  s.max_evaluations = 123;
  s.dp.soc_step = 0.005;
  s.dp.torque_controls = 21;
  s.dp.shift_penalty_g = 0;  // an explicit zero must survive
  s.dp.boundary = engine::DpBoundaryMethod::kNaive;
  // Every optimizer option away from its default (none may be
  // silently dropped on the wire).
  s.xtol = 2.5e-3;
  s.ftol = 0;  // an explicit zero must survive
  s.fd_step = 0.03;
  s.central_differences = false;
  s.penalty = 0;
  s.lhs.iterations = 0;  // the random LHS unchanged
  s.lhs.phi_p = 7;
  s.starts = 3;
  s.near_optimal_percent = 0.5;
  return s;
}

TEST(StudySpecToProtoTest, RoundTripEqualsTheEngineSpec) {
  for (engine::StudyOptimizer o : {engine::StudyOptimizer::kSlsqp, engine::StudyOptimizer::kCobyla,
                                   engine::StudyOptimizer::kBobyqa, engine::StudyOptimizer::kNone}) {
    SCOPED_TRACE(engine::StudyOptimizerName(o));
    const engine::StudySpec spec = CustomSpec(o);
    ASSERT_TRUE(engine::ValidateStudySpec(spec).ok()) << engine::ValidateStudySpec(spec).ToString();
    const hevsize::v1::StudySpec p = StudySpecToProto(spec);
    // Through the wire bytes.
    std::string bytes;
    ASSERT_TRUE(p.SerializeToString(&bytes));
    hevsize::v1::StudySpec q;
    ASSERT_TRUE(q.ParseFromString(bytes));
    const auto back = StudySpecFromProto(q);
    ASSERT_TRUE(back.ok()) << back.status().ToString();
    EXPECT_TRUE(*back == spec);
    EXPECT_EQ(back->name, spec.name);
    EXPECT_EQ(back->cycles, spec.cycles);
    EXPECT_EQ(back->variables, spec.variables);
    EXPECT_EQ(back->seed, spec.seed);
    EXPECT_EQ(back->dp.shift_penalty_g, 0.0);
    EXPECT_EQ(back->dp.boundary, engine::DpBoundaryMethod::kNaive);
    EXPECT_EQ(back->xtol, 2.5e-3);
    EXPECT_EQ(back->ftol, 0.0);
    EXPECT_EQ(back->fd_step, 0.03);
    EXPECT_FALSE(back->central_differences);
    EXPECT_EQ(back->penalty, 0.0);
    EXPECT_EQ(back->lhs.iterations, 0);
    EXPECT_EQ(back->lhs.phi_p, 7);
  }
}

TEST(StudySpecFromProtoTest, UnsetOptimizerOptionsAreTheEngineDefaults) {
  const auto s = StudySpecFromProto(hevsize::v1::StudySpec());
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  const engine::StudySpec d;
  EXPECT_EQ(s->xtol, d.xtol);
  EXPECT_EQ(s->ftol, d.ftol);
  EXPECT_EQ(s->fd_step, d.fd_step);
  EXPECT_EQ(s->central_differences, d.central_differences);
  EXPECT_EQ(s->penalty, d.penalty);
  EXPECT_EQ(s->lhs.iterations, d.lhs.iterations);
  EXPECT_EQ(s->lhs.phi_p, d.lhs.phi_p);
  EXPECT_EQ(s->dp.boundary, engine::DpBoundaryMethod::kLevelSet);
}

TEST(StudySpecFromProtoTest, OptimizerOptionsOutOfRangeAreNamed) {
  hevsize::v1::StudySpec p;
  p.set_fd_step(kNaN);
  ExpectInvalid(StudySpecFromProto(p), "spec.fd_step = nan is not a finite number");
  p.Clear();
  p.set_xtol(0);
  const auto x = StudySpecFromProto(p);
  ASSERT_FALSE(x.ok());
  EXPECT_THAT(x.status().message(), HasSubstr("xtol"));
  p.Clear();
  p.mutable_lhs()->set_phi_p(0);
  const auto l = StudySpecFromProto(p);
  ASSERT_FALSE(l.ok());
  EXPECT_THAT(l.status().message(), HasSubstr("phi_p"));
  p.Clear();
  p.set_differences(static_cast<hevsize::v1::FiniteDifferences>(9));
  ExpectInvalid(StudySpecFromProto(p), "spec.differences = 9 is not a FiniteDifferences value");
  p.Clear();
  p.mutable_dp()->set_boundary(static_cast<hevsize::v1::DpBoundary>(7));
  ExpectInvalid(StudySpecFromProto(p), "spec.dp.boundary = 7 is not a DpBoundary value");
}

// A small hand-built study result: the baseline (feasible, 20 L/100 km), an
// optimum (18 L/100 km) and two records, one performance-infeasible.
engine::StudyResult HandResult() {
  engine::StudyResult r;
  r.termination = engine::StudyTermination::kConverged;
  r.message = "xtol reached";
  r.free_variables = {"motorp", "i0"};
  auto summary = [](double lpk, double fuel) {
    engine::DesignSummary s;
    s.available = true;
    s.feasible = true;
    s.objective = lpk;
    s.fuel_g = fuel;
    s.dp.status = engine::DpOutcome::Status::kOptimal;
    s.dp.objective = lpk;
    s.dp.fuel_g = fuel;
    s.dp.cycles = {{"builtin", fuel, lpk, 14.8, 42, 0.6}};
    engine::ConstraintCheck c;
    c.name = "doh";
    c.unit = "-";
    c.value = 0.3;
    c.bound = 0.4;
    c.ok = true;
    s.checks = {c};
    return s;
  };
  r.baseline = summary(20, 2500);
  r.optimum = summary(18, 2250);
  r.optimum.design.i0 = 4.0;
  r.improvement_percent = 10;
  engine::EvaluationRecord a;
  a.index = 0;
  a.phase = engine::StudyPhase::kBaseline;
  a.performance_ok = true;
  a.dp_run = true;
  a.dp = r.baseline.dp;
  a.feasible = true;
  a.objective = 20;
  engine::EvaluationRecord b;
  b.index = 1;
  b.phase = engine::StudyPhase::kDoe;
  b.performance_ok = false;
  b.constraints = {0.1, -1, -1, -1, std::numeric_limits<double>::infinity()};
  b.violations = "doh = 0.44 > 0.4";
  r.evaluations = {a, b};
  r.iterations = {{1, 18.5, 18.5, 0, r.optimum.design, 2}};
  r.counts.evaluated = 2;
  r.counts.performance_infeasible = 1;
  r.counts.dp_runs = 1;
  r.surface_message = "too few points";
  return r;
}

TEST(StudyResultToProtoTest, CarriesEveryPartOfTheResult) {
  const engine::StudyResult r = HandResult();
  const hevsize::v1::StudyResult p = StudyResultToProto(engine::StudySpec(), r, engine::PaperModel());
  EXPECT_EQ(p.termination(), hevsize::v1::STUDY_TERMINATION_CONVERGED);
  EXPECT_EQ(p.message(), "xtol reached");
  ASSERT_EQ(p.free_variables_size(), 2);
  EXPECT_EQ(p.baseline().l_per_100km(), 20);
  EXPECT_EQ(p.baseline().status(), hevsize::v1::EVALUATION_STATUS_OPTIMAL);
  ASSERT_EQ(p.baseline().cycles_size(), 1);
  EXPECT_EQ(p.baseline().cycles(0).shifts(), 42);
  EXPECT_TRUE(p.has_optimum());
  EXPECT_FALSE(p.has_best_doe()) << "best_doe.available is false";
  EXPECT_EQ(p.optimum().design().i0(), 4.0);
  EXPECT_EQ(p.improvement_percent(), 10);
  ASSERT_EQ(p.evaluations_size(), 2);
  EXPECT_EQ(p.evaluations(0).phase(), hevsize::v1::STUDY_PHASE_BASELINE);
  EXPECT_EQ(p.evaluations(0).l_per_100km(), 20);
  EXPECT_EQ(p.evaluations(1).status(), hevsize::v1::EVALUATION_STATUS_PERFORMANCE_INFEASIBLE);
  EXPECT_EQ(p.evaluations(1).violations(), "doh = 0.44 > 0.4");
  ASSERT_EQ(p.evaluations(1).scaled_constraints_size(), 5);
  EXPECT_EQ(p.evaluations(1).scaled_constraints(4), 1e300) << "infinity is sent as 1e300 (JSON has no inf)";
  ASSERT_EQ(p.iterations_size(), 1);
  EXPECT_EQ(p.iterations(0).evaluations(), 2);
  EXPECT_FALSE(p.has_response_surface());
  EXPECT_EQ(p.response_surface_message(), "too few points");
  EXPECT_EQ(p.counts().performance_infeasible(), 1);
  // Table 3 (report::Table3Lines): 8 variables in physical units, 5
  // component figures, one constraint's value, fuel [g] and L/100 km, 3 costs.
  ASSERT_EQ(p.table3_size(), 8 + 5 + 1 + 2 + 3);
  EXPECT_EQ(p.table3(7).name(), "final_drive_ratio");
  EXPECT_EQ(p.table3(7).group(), "variable");
  EXPECT_EQ(p.table3(7).optimum(), 4.0);
  EXPECT_TRUE(p.table3(7).has_scale());
  EXPECT_EQ(p.table3(7).optimum_scale(), 4.0);
  EXPECT_EQ(p.table3(13).name(), "doh");
  EXPECT_NEAR(p.table3(13).baseline(), 0.3, 1e-15);  // the value beside its bound, not the margin
  EXPECT_EQ(p.table3(13).bound(), "<= 0.4");
  EXPECT_EQ(p.table3(14).name(), "fuel_g");
  EXPECT_EQ(p.table3(14).baseline(), 2500);
  EXPECT_EQ(p.table3(14).optimum(), 2250);
  EXPECT_FALSE(p.table3(14).baseline_missing());
  EXPECT_EQ(p.table3(18).name(), "tco_usd");
  EXPECT_EQ(p.table3(18).unit(), "$");
}

TEST(StudyResultToProtoTest, Table3OfAnInfeasibleBaselineSaysSo) {
  engine::StudyResult r;
  r.baseline.available = true;
  r.baseline.design = engine::BaselineDesign();
  r.baseline.feasible = false;
  r.baseline.violations = "accel_0_50mph_s = 50 violates <= 45";
  const hevsize::v1::StudyResult p = StudyResultToProto(engine::StudySpec{}, r, engine::PaperModel());
  int fuel_rows = 0;
  for (const hevsize::v1::Table3Row& row : p.table3()) {
    if (row.group() == "fuel" || row.name() == "tco_usd") {
      ++fuel_rows;
      EXPECT_TRUE(row.baseline_missing()) << row.name();
      EXPECT_EQ(row.baseline_marker(), "infeasible") << row.name();
      EXPECT_EQ(row.optimum_marker(), "unavailable") << row.name();
    }
    EXPECT_FALSE(row.has_optimum()) << row.name();
  }
  EXPECT_EQ(fuel_rows, 3);  // fuel_g, l_per_100km, tco_usd
}

TEST(StudyResultToProtoTest, CarriesStartsTheNearOptimalSetAndWarnings) {
  engine::StudyResult r = HandResult();
  r.objective = engine::StudyObjective::kTco;
  r.warnings = {"iteration 1: grid noise"};
  engine::StudyStart st;
  st.start = 2;
  st.start_record = 1;
  st.start_design = r.baseline.design;
  st.end = r.optimum;
  st.end_record = 0;
  st.termination = engine::StudyTermination::kStalled;
  st.message = "NLopt ROUNDOFF_LIMITED";
  st.iterations = 7;
  st.evaluations = 90;
  st.best = true;
  r.starts = {st};
  engine::NearOptimalSet& n = r.near_optimal;
  n.available = true;
  n.delta_percent = 0.25;
  n.grid_error = 120;
  n.tolerance = 215;
  n.threshold = 86215;
  n.members = {0, 1};
  engine::NearOptimalVariable v;
  v.name = "mot_spd";
  v.lower = 1.2;
  v.upper = 2.0;
  v.bound_lower = 0.9;
  v.bound_upper = 2.0;
  v.optimum = 1.3;
  v.recommended = 1.25;
  v.sensitivity_known = true;
  v.zero_sensitivity = true;
  n.variables = {v};
  n.recommended_record = 1;
  n.recommended = r.optimum;
  const hevsize::v1::StudyResult p = StudyResultToProto(engine::StudySpec(), r, engine::PaperModel());
  ASSERT_EQ(p.warnings_size(), 1);
  EXPECT_EQ(p.warnings(0), "iteration 1: grid noise");
  ASSERT_EQ(p.starts_size(), 1);
  EXPECT_EQ(p.starts(0).start(), 2);
  EXPECT_EQ(p.starts(0).start_evaluation(), 1);
  EXPECT_EQ(p.starts(0).end_evaluation(), 0);
  EXPECT_EQ(p.starts(0).end().l_per_100km(), 18);
  EXPECT_EQ(p.starts(0).termination(), hevsize::v1::STUDY_TERMINATION_STALLED);
  EXPECT_EQ(p.starts(0).message(), "NLopt ROUNDOFF_LIMITED");
  EXPECT_EQ(p.starts(0).iterations(), 7);
  EXPECT_EQ(p.starts(0).evaluations(), 90);
  EXPECT_TRUE(p.starts(0).best());
  const hevsize::v1::NearOptimalSet& q = p.near_optimal();
  EXPECT_TRUE(q.available());
  EXPECT_EQ(q.unit(), "$");
  EXPECT_EQ(q.delta_percent(), 0.25);
  EXPECT_EQ(q.grid_error(), 120);
  EXPECT_EQ(q.tolerance(), 215);
  EXPECT_EQ(q.threshold(), 86215);
  ASSERT_EQ(q.members_size(), 2);
  EXPECT_EQ(q.members(1), 1);
  ASSERT_EQ(q.variables_size(), 1);
  EXPECT_EQ(q.variables(0).name(), "mot_spd");
  EXPECT_EQ(q.variables(0).lower(), 1.2);
  EXPECT_EQ(q.variables(0).upper(), 2.0);
  EXPECT_EQ(q.variables(0).bound_lower(), 0.9);
  EXPECT_EQ(q.variables(0).recommended(), 1.25);
  EXPECT_TRUE(q.variables(0).zero_sensitivity());
  EXPECT_FALSE(q.variables(0).below_grid_error());
  EXPECT_EQ(q.recommended_evaluation(), 1);
  EXPECT_EQ(q.recommended().l_per_100km(), 18);
}

TEST(ResponseSurfaceFromProtoTest, RoundTripKeepsEveryFieldBitForBit) {
  // A linear surface over two variables: 1 + 2 terms, fit figures by hand.
  engine::ResponseSurface rs;
  rs.model = engine::ResponseSurface::Model::kLinear;
  rs.dimension = 2;
  rs.variable_names = {"motorp", "vdscale"};
  rs.terms = {{"1", -1, -1, 17.25, 0}, {"motorp", 0, -1, -0.125, 20}, {"vdscale", 1, -1, 0.5, 80}};
  rs.r_squared = 0.96;
  rs.adjusted_r_squared = 0.955;
  rs.rms_residual = 0.1165;
  rs.points = 212;
  const engine::ResponseSurface back = ResponseSurfaceFromProto(ResponseSurfaceToProto(rs));
  EXPECT_EQ(back.model, rs.model);
  EXPECT_EQ(back.dimension, 2);
  EXPECT_EQ(back.variable_names, rs.variable_names);
  ASSERT_EQ(back.terms.size(), 3u);
  for (size_t k = 0; k < rs.terms.size(); ++k) {
    EXPECT_EQ(back.terms[k].name, rs.terms[k].name);
    EXPECT_EQ(back.terms[k].i, rs.terms[k].i);
    EXPECT_EQ(back.terms[k].j, rs.terms[k].j);
    EXPECT_EQ(back.terms[k].coefficient, rs.terms[k].coefficient);
    EXPECT_EQ(back.terms[k].effect_percent, rs.terms[k].effect_percent);
  }
  EXPECT_EQ(back.r_squared, 0.96);
  EXPECT_EQ(back.adjusted_r_squared, 0.955);
  EXPECT_EQ(back.rms_residual, 0.1165);
  EXPECT_EQ(back.points, 212);
  // Every model maps back; an unset one reads as the full quadratic.
  for (const auto m : {engine::ResponseSurface::Model::kFullQuadratic, engine::ResponseSurface::Model::kMainAndSquares,
                       engine::ResponseSurface::Model::kLinear}) {
    rs.model = m;
    EXPECT_EQ(ResponseSurfaceFromProto(ResponseSurfaceToProto(rs)).model, m);
  }
  EXPECT_EQ(ResponseSurfaceFromProto(hevsize::v1::ResponseSurface()).model,
            engine::ResponseSurface::Model::kFullQuadratic);
}

TEST(StudyResultToProtoTest, NoOptimumLeavesItUnsetAndTable3WithoutOptimumColumn) {
  engine::StudyResult r = HandResult();
  r.termination = engine::StudyTermination::kNoFeasiblePoint;
  r.optimum = engine::DesignSummary();
  const hevsize::v1::StudyResult p = StudyResultToProto(engine::StudySpec(), r, engine::PaperModel());
  EXPECT_EQ(p.termination(), hevsize::v1::STUDY_TERMINATION_NO_FEASIBLE_POINT);
  EXPECT_FALSE(p.has_optimum());
  for (const hevsize::v1::Table3Row& row : p.table3()) EXPECT_FALSE(row.has_optimum()) << row.name();
}

TEST(ModelFromProtoTest, EmptyIsTheDefaultProfileAndProfilesAndPayloadAreTaken) {
  const auto empty = ModelFromProto(hevsize::v1::ModelSelection(), "model");
  ASSERT_TRUE(empty.ok()) << empty.status().ToString();
  EXPECT_EQ(empty->profile, "hevsize-2027");
  EXPECT_EQ(empty->vehicle.payload_kg, 0);
  hevsize::v1::ModelSelection named;
  named.set_profile("paper-2012");
  const auto paper = ModelFromProto(named, "model");
  ASSERT_TRUE(paper.ok()) << paper.status().ToString();
  EXPECT_EQ(paper->profile, "paper-2012");
  hevsize::v1::ModelSelection p;
  p.set_profile("hevsize-2026");
  p.set_payload_kg(5000);
  const auto h = ModelFromProto(p, "model");
  ASSERT_TRUE(h.ok()) << h.status().ToString();
  EXPECT_EQ(h->profile, "hevsize-2026");
  EXPECT_EQ(h->vehicle.payload_kg, 5000);
  const hevsize::v1::ModelSelection back = ModelToProto(*h);
  EXPECT_EQ(back.profile(), "hevsize-2026");
  EXPECT_EQ(back.payload_kg(), 5000);
}

TEST(ModelFromProtoTest, BadSelectionsAreNamed) {
  hevsize::v1::ModelSelection p;
  p.set_profile("paper-2013");
  const auto a = ModelFromProto(p, "spec.model");
  ASSERT_FALSE(a.ok());
  EXPECT_THAT(a.status().message(), HasSubstr("spec.model.profile"));
  EXPECT_THAT(a.status().message(), HasSubstr("paper-2012, hevsize-2026"));
  p.Clear();
  p.set_payload_kg(-1);
  EXPECT_FALSE(ModelFromProto(p, "model").ok());
  p.set_payload_kg(kNaN);
  ExpectInvalid(ModelFromProto(p, "model"), "model.payload_kg = nan is not a finite number");
}

TEST(EnumToProtoTest, TerminationToProtoForEveryValue) {
  using engine::StudyTermination;
  const std::vector<std::pair<StudyTermination, hevsize::v1::StudyTermination>> cases = {
      {StudyTermination::kConverged, hevsize::v1::STUDY_TERMINATION_CONVERGED},
      {StudyTermination::kStalled, hevsize::v1::STUDY_TERMINATION_STALLED},
      {StudyTermination::kIterationLimit, hevsize::v1::STUDY_TERMINATION_ITERATION_LIMIT},
      {StudyTermination::kEvaluationLimit, hevsize::v1::STUDY_TERMINATION_EVALUATION_LIMIT},
      {StudyTermination::kDoeOnly, hevsize::v1::STUDY_TERMINATION_DOE_ONLY},
      {StudyTermination::kNoFeasiblePoint, hevsize::v1::STUDY_TERMINATION_NO_FEASIBLE_POINT},
      {StudyTermination::kCancelled, hevsize::v1::STUDY_TERMINATION_CANCELLED},
      {StudyTermination::kOptimizerFailed, hevsize::v1::STUDY_TERMINATION_OPTIMIZER_FAILED},
      {StudyTermination::kNoImprovement, hevsize::v1::STUDY_TERMINATION_NO_IMPROVEMENT}};
  for (const auto& [engine_value, wire] : cases) {
    EXPECT_EQ(TerminationToProto(engine_value), wire) << engine::StudyTerminationName(engine_value);
    // The engine's short name is the proto name without its prefix.
    EXPECT_EQ("STUDY_TERMINATION_" + std::string(engine::StudyTerminationName(engine_value)),
              hevsize::v1::StudyTermination_Name(wire));
  }
}

TEST(CycleFuelToProtoTest, RoundTripIsExact) {
  const engine::CycleFuel c{"cwtvc", 1234.5678901234567, 17.25, 20.5, 37, 0.6000000000000001};
  const engine::CycleFuel back = CycleFuelFromProto(CycleFuelToProto(c));
  EXPECT_EQ(back.cycle, c.cycle);
  EXPECT_EQ(Bits(back.fuel_g), Bits(c.fuel_g));
  EXPECT_EQ(Bits(back.l_per_100km), Bits(c.l_per_100km));
  EXPECT_EQ(Bits(back.distance_km), Bits(c.distance_km));
  EXPECT_EQ(back.shifts, c.shifts);
  EXPECT_EQ(Bits(back.final_soc), Bits(c.final_soc));
  EXPECT_FALSE(back.has_wear);
}

TEST(CycleFuelToProtoTest, TheWearFiguresRoundTripBitForBit) {
  engine::CycleFuel c;
  c.cycle = "cwtvc";
  c.has_wear = true;
  c.battery_damage = 1.0 / 3e5;
  c.battery_damage_per_100km = 0.1 / 3;
  c.peak_c_rate = 8.3000000000000007;
  c.rms_c_rate = 1.0 / 7;
  c.battery_throughput_ah = 123.456789;
  c.equivalent_full_cycles = 0.9876543210987654;
  c.wear_cost_g = 2.0 / 3;
  const engine::CycleFuel back = CycleFuelFromProto(CycleFuelToProto(c));
  EXPECT_TRUE(back.has_wear);
  for (auto [a, b] : {std::pair{back.battery_damage, c.battery_damage},
                      {back.battery_damage_per_100km, c.battery_damage_per_100km},
                      {back.peak_c_rate, c.peak_c_rate},
                      {back.rms_c_rate, c.rms_c_rate},
                      {back.battery_throughput_ah, c.battery_throughput_ah},
                      {back.equivalent_full_cycles, c.equivalent_full_cycles},
                      {back.wear_cost_g, c.wear_cost_g}}) {
    EXPECT_EQ(Bits(a), Bits(b));
  }
}

TEST(OutcomeWearToProtoTest, RoundTripsAndSetsHasWear) {
  engine::DpOutcome o;
  o.has_wear = true;
  o.battery_damage_per_100km = 100 / 414117.0;
  o.battery_life_km = 414117.00000000006;
  o.peak_c_rate = 3.125;
  o.rms_c_rate = 0.1 + 0.2;
  o.wear_cost_g = 1e-300;
  hevsize::v1::OutcomeWear p;
  OutcomeWearToProto(o, &p);
  engine::DpOutcome back;
  EXPECT_FALSE(back.has_wear);
  OutcomeWearFromProto(p, &back);
  EXPECT_TRUE(back.has_wear);
  EXPECT_EQ(Bits(back.battery_damage_per_100km), Bits(o.battery_damage_per_100km));
  EXPECT_EQ(Bits(back.battery_life_km), Bits(o.battery_life_km));
  EXPECT_EQ(Bits(back.peak_c_rate), Bits(o.peak_c_rate));
  EXPECT_EQ(Bits(back.rms_c_rate), Bits(o.rms_c_rate));
  EXPECT_EQ(Bits(back.wear_cost_g), Bits(o.wear_cost_g));
}

TEST(PackLifeFullCyclesTest, FullCyclesPerPassOverDamagePerPass) {
  // Two cycles: 0.5 + 1.5 full cycles per pass, damage 1e-4 + 3e-4 per
  // pass: 2 / 4e-4 = 5 000 full cycles per pack; no wear: 0.
  hevsize::v1::DesignEvaluation e;
  EXPECT_EQ(PackLifeFullCycles(e), 0);
  hevsize::v1::CycleResult* a = e.add_cycles();
  a->set_equivalent_full_cycles(0.5);
  a->set_battery_damage(1e-4);
  hevsize::v1::CycleResult* b = e.add_cycles();
  b->set_equivalent_full_cycles(1.5);
  b->set_battery_damage(3e-4);
  EXPECT_NEAR(PackLifeFullCycles(e), 5000, 1e-9);
}

TEST(StudySpecToProtoTest, WritesEveryVariableInCanonicalOrder) {
  const hevsize::v1::StudySpec p = StudySpecToProto(CustomSpec(engine::StudyOptimizer::kCobyla));
  ASSERT_EQ(p.variables_size(), 8);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(p.variables(i).name(), kVariables[i].name);
  EXPECT_FALSE(p.variables(0).fixed());
  EXPECT_EQ(p.variables(0).lower(), 0.5);
  EXPECT_EQ(p.variables(0).upper(), 1.8);
  EXPECT_TRUE(p.variables(7).fixed());
  EXPECT_EQ(p.variables(7).value(), 3.3);
  EXPECT_EQ(p.optimizer(), hevsize::v1::OPTIMIZER_COBYLA);
  EXPECT_EQ(p.cycles_size(), 3);
  EXPECT_EQ(p.cycles(1).name(), "builtin");
  EXPECT_EQ(p.cycles(1).weight(), 0.5);
  EXPECT_TRUE(p.has_doh_max());
  EXPECT_EQ(p.doh_max(), 0.55);
  EXPECT_TRUE(p.dp().has_shift_penalty_g());
  EXPECT_EQ(p.dp().torque_controls(), 21);
}

TEST(EnumToProtoTest, PhaseToProtoForEveryValue) {
  EXPECT_EQ(PhaseToProto(engine::StudyPhase::kBaseline), hevsize::v1::STUDY_PHASE_BASELINE);
  EXPECT_EQ(PhaseToProto(engine::StudyPhase::kDoe), hevsize::v1::STUDY_PHASE_DOE);
  EXPECT_EQ(PhaseToProto(engine::StudyPhase::kOptimizer), hevsize::v1::STUDY_PHASE_OPTIMIZER);
  EXPECT_EQ(PhaseToProto(engine::StudyPhase::kFinalCheck), hevsize::v1::STUDY_PHASE_FINAL_CHECK);
  EXPECT_EQ(PhaseToProto(static_cast<engine::StudyPhase>(42)), hevsize::v1::STUDY_PHASE_UNSPECIFIED);
}

TEST(EnumToProtoTest, OptimizerToProtoForEveryValue) {
  EXPECT_EQ(OptimizerToProto(engine::StudyOptimizer::kSlsqp), hevsize::v1::OPTIMIZER_SLSQP);
  EXPECT_EQ(OptimizerToProto(engine::StudyOptimizer::kCobyla), hevsize::v1::OPTIMIZER_COBYLA);
  EXPECT_EQ(OptimizerToProto(engine::StudyOptimizer::kBobyqa), hevsize::v1::OPTIMIZER_BOBYQA);
  EXPECT_EQ(OptimizerToProto(engine::StudyOptimizer::kNone), hevsize::v1::OPTIMIZER_NONE);
  EXPECT_EQ(OptimizerToProto(static_cast<engine::StudyOptimizer>(42)), hevsize::v1::OPTIMIZER_UNSPECIFIED);
}

TEST(ChecksToProtoTest, CopiesEveryFieldAndMapsInfinityTo1e300) {
  engine::ConstraintCheck doh;
  doh.name = "doh";
  doh.unit = "-";
  doh.value = 0.3125;
  doh.bound = 0.4;
  doh.ok = true;
  engine::ConstraintCheck accel;
  accel.name = "accel_0_50mph_s";
  accel.unit = "s";
  accel.value = kInf;  // never reaches 50 mph
  accel.bound = 45;
  accel.ok = false;
  google::protobuf::RepeatedPtrField<hevsize::v1::ConstraintValue> out;
  out.Add()->set_name("already-there");
  ChecksToProto({doh, accel}, &out);
  ASSERT_EQ(out.size(), 3);  // appends
  EXPECT_EQ(out[0].name(), "already-there");
  EXPECT_EQ(out[1].name(), "doh");
  EXPECT_EQ(out[1].unit(), "-");
  EXPECT_EQ(out[1].value(), 0.3125);
  EXPECT_EQ(out[1].bound(), 0.4);
  EXPECT_TRUE(out[1].ok());
  EXPECT_EQ(out[2].name(), "accel_0_50mph_s");
  EXPECT_EQ(out[2].unit(), "s");
  EXPECT_EQ(out[2].value(), 1e300);
  EXPECT_EQ(out[2].bound(), 45);
  EXPECT_FALSE(out[2].ok());
}

TEST(ValidateCycleNameTest, AcceptsTheAlphabetAndLengthsOneTo64) {
  for (const std::string& name : {std::string("a"), std::string("builtin"), std::string("cwtvc"),
                                  std::string("hhddt_2-b"), std::string("0123456789"),
                                  std::string("abcdefghijklmnopqrstuvwxyz_-"), std::string(64, 'x')}) {
    const Status s = ValidateCycleName(name, "name");
    EXPECT_TRUE(s.ok()) << name << ": " << s.ToString();
  }
}

TEST(ValidateCycleNameTest, RejectsOtherCharactersAndLengths) {
  ExpectInvalid(ValidateCycleName("", "name"), "name = '' must have 1 to 64 characters");
  ExpectInvalid(ValidateCycleName(std::string(65, 'x'), "cycle.name"),
                "cycle.name = '" + std::string(64, 'x') + "...(+1 bytes)' must have 1 to 64 characters");  // echo cut
  for (const std::string& bad : {std::string("Cwtvc"), std::string("a b"), std::string("a.csv"),
                                 std::string("a/b"), std::string("tab\t"), std::string("caf\xc3\xa9"),
                                 std::string("a\0b", 3)}) {
    const Status s = ValidateCycleName(bad, "name");
    EXPECT_FALSE(s.ok()) << bad;
    EXPECT_THAT(s, StatusIs(StatusCode::kInvalidArgument));
    EXPECT_THAT(s.message(), HasSubstr("may only contain a-z, 0-9, '_' and '-'"));
  }
}

}  // namespace

// Seed 0 is a valid seed (engine range [0, 2^53]); the proto field is
// optional, so 0 is carried as 0 and only an unset seed means 1.
TEST(StudySpecFromProtoTest, SeedZeroSurvivesTheRoundTrip) {
  engine::StudySpec spec;
  spec.seed = 0;
  auto back = StudySpecFromProto(StudySpecToProto(spec));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->seed, 0u);
}

// --- Objective, cost, kind, Pareto, mass and cost ---------------------

TEST(CostFromProtoTest, UnsetFieldsKeepTheSpecDefaultsAndSetOnesAreTaken) {
  const auto d = CostFromProto(hevsize::v1::CostSettings(), "spec.cost");
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  EXPECT_EQ(d->battery_usd_per_kwh, 440.0);
  EXPECT_EQ(d->life_years, 10);
  EXPECT_EQ(d->diesel_usd_per_l, 0.83);
  hevsize::v1::CostSettings p;
  p.set_battery_usd_per_kwh(0);  // explicit 0 is a price, not "unset"
  p.set_life_years(15);
  p.set_diesel_usd_per_l(1.25);
  const auto c = CostFromProto(p, "spec.cost");
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->battery_usd_per_kwh, 0.0);
  EXPECT_EQ(c->life_years, 15);
  EXPECT_EQ(c->diesel_usd_per_l, 1.25);
  EXPECT_EQ(c->motor_usd_per_kw, 23.0);
  // Round trip: every field set explicitly.
  const auto back = CostFromProto(CostToProto(*c), "x");
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->life_years, 15);
  EXPECT_EQ(back->battery_usd_per_kwh, 0.0);
}

TEST(CostFromProtoTest, BadValuesNameTheField) {
  hevsize::v1::CostSettings p;
  p.set_retail_markup(std::nan(""));
  EXPECT_THAT(CostFromProto(p, "spec.cost"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("spec.cost.retail_markup = nan")));
  hevsize::v1::CostSettings q;
  q.set_life_years(0);
  EXPECT_THAT(CostFromProto(q, "spec.cost"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("spec.cost: ")));
  hevsize::v1::StudySpec s;
  s.mutable_cost()->set_discount_rate_per_year(2);
  EXPECT_THAT(StudySpecFromProto(s), StatusIs(StatusCode::kInvalidArgument, HasSubstr("spec.cost")));
}

TEST(StudySpecFromProtoTest, ObjectiveKindAndParetoSettingsRoundTrip) {
  hevsize::v1::StudySpec p;
  EXPECT_EQ(StudySpecFromProto(p)->kind, engine::StudyKind::kSizing);
  EXPECT_EQ(StudySpecFromProto(p)->objective, engine::StudyObjective::kFuel);
  EXPECT_EQ(StudySpecFromProto(p)->pareto.points, 10);
  p.set_objective(hevsize::v1::STUDY_OBJECTIVE_TCO);
  p.set_kind(hevsize::v1::STUDY_KIND_PARETO);
  p.mutable_pareto()->set_points(4);
  p.mutable_pareto()->set_max_iterations_per_point(3);
  p.mutable_cost()->set_diesel_usd_per_l(1.5);
  const auto s = StudySpecFromProto(p);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->objective, engine::StudyObjective::kTco);
  EXPECT_EQ(s->kind, engine::StudyKind::kPareto);
  EXPECT_EQ(s->pareto.points, 4);
  EXPECT_EQ(s->pareto.max_iterations_per_point, 3);
  EXPECT_EQ(s->pareto.binding_tolerance, 1e-3);
  EXPECT_EQ(s->cost.diesel_usd_per_l, 1.5);
  const auto back = StudySpecFromProto(StudySpecToProto(*s));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_TRUE(*back == *s);
}

TEST(StudySpecFromProtoTest, BadKindObjectiveAndParetoNameTheField) {
  hevsize::v1::StudySpec p;
  p.set_kind(static_cast<hevsize::v1::StudyKind>(7));
  EXPECT_THAT(StudySpecFromProto(p), StatusIs(StatusCode::kInvalidArgument, HasSubstr("spec.kind = 7")));
  hevsize::v1::StudySpec q;
  q.set_objective(static_cast<hevsize::v1::StudyObjective>(9));
  EXPECT_THAT(StudySpecFromProto(q), StatusIs(StatusCode::kInvalidArgument, HasSubstr("spec.objective = 9")));
  hevsize::v1::StudySpec r;
  r.mutable_pareto()->set_points(1);
  EXPECT_THAT(StudySpecFromProto(r),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("spec.pareto.points = 1 must be in [2, 100]")));
  hevsize::v1::StudySpec t;
  t.mutable_pareto()->set_binding_tolerance(std::numeric_limits<double>::infinity());
  EXPECT_THAT(StudySpecFromProto(t),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("spec.pareto.binding_tolerance = inf")));
}

TEST(SetMassAndCostTest, BaselineAndABiggerPackByHand) {
  // Baseline, paper-2012: M = 16 000 kg, no change; cost (model spec 11):
  // battery 440 * 18.75 = 8 250 $, motor 23 * 94 + 500 = 2 662 $, engine
  // 50 * 155 + 6 250 = 14 000 $, retail 1.2 * 24 912 = 29 894.4 $.
  hevsize::v1::DesignEvaluation e;
  SetMassAndCost(engine::PaperModel(), engine::CostParameters(), engine::DesignVariables(), /*feasible=*/true,
                 /*l_per_100km=*/20, /*battery_life_km=*/0, &e);
  EXPECT_EQ(e.vehicle_mass_kg(), 16000);
  EXPECT_EQ(e.component_mass().battery_kg(), 0);
  EXPECT_NEAR(e.cost().battery_usd(), 8250, 1e-9);
  EXPECT_NEAR(e.cost().motor_usd(), 2662, 1e-9);
  EXPECT_NEAR(e.cost().engine_usd(), 14000, 1e-9);
  EXPECT_NEAR(e.cost().retail_usd(), 29894.4, 1e-9);
  EXPECT_NEAR(e.fuel_cost_usd(), engine::LifetimeFuelCostUsd(engine::CostParameters(), 20), 1e-9);
  EXPECT_NEAR(e.tco_usd(), 29894.4 + e.fuel_cost_usd(), 1e-9);
  EXPECT_FALSE(e.has_replacement()) << "no wear: no replacement";
  // hevsize-2026, bat_num 2: the pack doubles; dM's battery term is
  // battery_module_mass_kg * 25 modules * (2 - 1) (component_mass.h).
  engine::DesignVariables d;
  d.bat_num = 2;
  hevsize::v1::DesignEvaluation f;
  SetMassAndCost(*engine::ModelForProfile("hevsize-2026"), engine::CostParameters(), d, /*feasible=*/false, 0, 0, &f);
  const engine::ComponentMass m = engine::ComputeComponentMass(engine::MassParameters(), d);
  EXPECT_GT(m.battery_kg, 0);
  EXPECT_EQ(f.component_mass().battery_kg(), m.battery_kg);
  EXPECT_EQ(f.vehicle_mass_kg(), 16000 + m.delta_kg());
  EXPECT_NEAR(f.cost().battery_usd(), 16500, 1e-9);
  EXPECT_EQ(f.tco_usd(), 0) << "no TCO without a feasible fuel figure";
}

TEST(SetMassAndCostTest, APackLifeAddsItsReplacementsToTheTcoByHand) {
  // Baseline, default costs (model spec 13.2): pack price 1.2 * 8 250 =
  // 9 900 $. The truck drives S(10) = 59 400 (1 - 0.923^10) / 0.077 =
  // 425 240.0 km. A pack of 300 000 km is used up in year 6: 294 443.3 km
  // after 6 years, year 6 drives 36 728.2 km, t1 = 6 + 5 556.7 / 36 728.2 =
  // 6.1513 years; cost 9 900 / 1.03^6.1513 = 8 254.09 $; the second pack has
  // used f = 425 240.0 / 300 000 - 1 = 0.41747 of its life at 10 years:
  // credit 9 900 * 0.58253 / 1.03^10 = 4 291.25 $; net 3 962.84 $.
  hevsize::v1::DesignEvaluation e;
  SetMassAndCost(*engine::ModelForProfile("hevsize-2027"), engine::CostParameters(), engine::DesignVariables(),
                 /*feasible=*/true, /*l_per_100km=*/20, /*battery_life_km=*/300000, &e);
  ASSERT_TRUE(e.has_replacement());
  const hevsize::v1::PackReplacement& r = e.replacement();
  EXPECT_NEAR(r.pack_price_usd(), 9900, 1e-9);
  EXPECT_EQ(r.life_km(), 300000);
  EXPECT_NEAR(r.life_years(), 6.1513, 1e-4);
  EXPECT_EQ(r.replacements(), 1);
  ASSERT_EQ(r.times_years_size(), 1);
  EXPECT_NEAR(r.times_years(0), 6.1513, 1e-4);
  EXPECT_NEAR(r.replacement_cost_usd(), 8254.09, 0.01);
  EXPECT_NEAR(r.credit_usd(), 4291.25, 0.01);
  EXPECT_NEAR(r.net_usd(), 3962.84, 0.01);
  EXPECT_NEAR(e.tco_usd(), 29894.4 + e.fuel_cost_usd() + r.net_usd(), 1e-6);
  // Back to the engine's struct, field for field.
  const engine::PackReplacement back = PackReplacementFromProto(r);
  EXPECT_EQ(back.replacements, 1);
  EXPECT_EQ(back.times_years, std::vector<double>{r.times_years(0)});
  EXPECT_EQ(back.net_usd, r.net_usd());
  EXPECT_EQ(back.used_fraction_at_end, r.used_fraction_at_end());
}

TEST(DpOptionsFromProtoTest, PackWearRoundTripsAndIsRangeChecked) {
  hevsize::v1::DpSettings p;
  EXPECT_EQ(DpOptionsFromProto(p, "dp")->pack_wear_g_per_kwh, 0) << "unset: fuel only";
  p.set_pack_wear_g_per_kwh(531181.5);
  const auto o = DpOptionsFromProto(p, "dp");
  ASSERT_TRUE(o.ok()) << o.status().ToString();
  EXPECT_EQ(o->pack_wear_g_per_kwh, 531181.5);
  engine::StudySpec spec;
  spec.dp.pack_wear_g_per_kwh = 7.25;
  const hevsize::v1::StudySpec proto = StudySpecToProto(spec);
  ASSERT_TRUE(proto.dp().has_pack_wear_g_per_kwh());
  EXPECT_EQ(proto.dp().pack_wear_g_per_kwh(), 7.25);
  const auto back = StudySpecFromProto(proto);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->dp.pack_wear_g_per_kwh, 7.25);
  p.set_pack_wear_g_per_kwh(std::numeric_limits<double>::quiet_NaN());
  ExpectInvalid(DpOptionsFromProto(p, "dp"), "dp.pack_wear_g_per_kwh = nan is not a finite number");
  p.set_pack_wear_g_per_kwh(-1);
  EXPECT_THAT(DpOptionsFromProto(p, "dp"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("pack_wear_g_per_kwh = -1")));
}

TEST(ParetoFrontToProtoTest, CarriesThePointsCountsAndTheTcoMark) {
  engine::ParetoResult r;
  r.ok = true;
  r.message = "2 non-dominated points of 3";
  engine::ParetoPoint a, b;
  a.feasible = b.feasible = true;
  a.l_per_100km = 19;
  a.retail_cost_usd = a.cost.retail_usd = 20000;
  a.tco_usd = 100000;
  b.l_per_100km = 18;
  b.retail_cost_usd = b.cost.retail_usd = 30000;
  b.tco_usd = 95000;
  b.tco_optimal = true;
  b.binding = {"retail_cost <= eps", "doh"};
  r.front = {a, b};
  r.sweep = {a, b, b};
  r.tco_index = 1;
  r.counts.evaluated = 50;
  r.counts.points_dominated = 1;
  const hevsize::v1::ParetoFront p = ParetoFrontToProto(r);
  ASSERT_EQ(p.front_size(), 2);
  EXPECT_EQ(p.front(0).l_per_100km(), 19);
  EXPECT_EQ(p.front(1).retail_cost_usd(), 30000);
  EXPECT_TRUE(p.front(1).tco_optimal());
  ASSERT_EQ(p.front(1).binding_size(), 2);
  EXPECT_EQ(p.front(1).binding(1), "doh");
  EXPECT_EQ(p.tco_index(), 1);
  EXPECT_EQ(p.sweep_size(), 3);
  EXPECT_EQ(p.counts().evaluated(), 50);
  EXPECT_EQ(p.counts().points_dominated(), 1);
  EXPECT_TRUE(p.ok());
}

TEST(ParetoFrontToProtoTest, CarriesOutcomesMergedCountAndGaps) {
  engine::ParetoResult r;
  engine::ParetoPoint a, b;
  a.feasible = b.feasible = true;
  a.run_outcome = engine::ParetoRunOutcome::kMerged;
  a.outcome_detail = "merged into the point of eps 27000 $ (0.09 $ and 0.0004 L/100 km apart)";
  a.objective_error_estimate = 0.0125;
  b.run_outcome = engine::ParetoRunOutcome::kStalled;
  r.sweep = {a, b};
  r.front = {b};
  r.counts.points_merged = 1;
  r.counts.points_stalled = 1;
  engine::ParetoGap g;
  g.from_usd = 26688.73;
  g.to_usd = 30000;
  g.epsilon_from_usd = 28500;
  g.epsilon_to_usd = 29000;
  g.stalled = 2;
  g.infeasible = 1;
  g.reason = "2 epsilon runs stalled, 1 epsilon bound without a feasible design (eps 28500 ... 29000 $)";
  r.gaps = {g};
  const hevsize::v1::ParetoFront p = ParetoFrontToProto(r);
  EXPECT_EQ(p.sweep(0).run_outcome(), hevsize::v1::PARETO_RUN_OUTCOME_MERGED);
  EXPECT_EQ(p.sweep(0).outcome_detail(), a.outcome_detail);
  EXPECT_EQ(p.sweep(0).objective_error_estimate(), 0.0125);
  EXPECT_EQ(p.sweep(1).run_outcome(), hevsize::v1::PARETO_RUN_OUTCOME_STALLED);
  EXPECT_EQ(p.front(0).run_outcome(), hevsize::v1::PARETO_RUN_OUTCOME_STALLED);
  EXPECT_EQ(p.counts().points_merged(), 1);
  EXPECT_EQ(p.counts().points_stalled(), 1);
  ASSERT_EQ(p.gaps_size(), 1);
  EXPECT_EQ(p.gaps(0).from_usd(), 26688.73);
  EXPECT_EQ(p.gaps(0).to_usd(), 30000);
  EXPECT_EQ(p.gaps(0).epsilon_from_usd(), 28500);
  EXPECT_EQ(p.gaps(0).epsilon_to_usd(), 29000);
  EXPECT_EQ(p.gaps(0).stalled(), 2);
  EXPECT_EQ(p.gaps(0).infeasible(), 1);
  EXPECT_EQ(p.gaps(0).reason(), g.reason);
}

TEST(CycleFuelToProtoTest, CarriesTheTraceFigures) {
  engine::CycleFuel c;
  c.cycle = "uddshdv";
  c.distance_shortfall_percent = 0.037;
  c.max_speed_deficit_kmh = 2.12;
  c.full_power_s = 16;
  const engine::CycleFuel back = CycleFuelFromProto(CycleFuelToProto(c));
  EXPECT_EQ(back.distance_shortfall_percent, 0.037);
  EXPECT_EQ(back.max_speed_deficit_kmh, 2.12);
  EXPECT_EQ(back.full_power_s, 16);
}

TEST(CycleFuelToProtoTest, CarriesTheGridErrorEstimate) {
  engine::CycleFuel c;
  c.cycle = "short";
  c.grid_error_estimate_g = 6.252412443792082;
  const hevsize::v1::CycleResult p = CycleFuelToProto(c);
  EXPECT_EQ(p.grid_error_estimate_g(), 6.252412443792082);
  EXPECT_EQ(CycleFuelFromProto(p).grid_error_estimate_g, 6.252412443792082);
}

TEST(CycleFuelToProtoTest, CarriesTheGridStep) {
  engine::CycleFuel c;
  c.cycle = "stop_and_go";
  c.soc_step = 0.000155;  // a span-refined grid
  const hevsize::v1::CycleResult p = CycleFuelToProto(c);
  EXPECT_EQ(p.soc_step(), 0.000155);
  EXPECT_EQ(CycleFuelFromProto(p).soc_step, 0.000155);
}

}  // namespace hevsize::api
