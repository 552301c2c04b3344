// Copyright 2026 The hevsize Authors.
//
// Unit tests of the evaluator protocol's seam (api/evaluator_convert.h): the
// model, DP options and cycles round-trip field for field and bit for bit,
// a DP outcome comes back bit-identical, and a malformed model names its
// field. Pure functions, no network.
#include "api/evaluator_convert.h"

#include <algorithm>
#include <iterator>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/cycle/builtin_cycle.h"
#include "engine/powertrain/design_variables.h"
#include "tests/test_support.h"

namespace hevsize::api {
namespace {

using ::hevsize::testing::FlatCycle;
using ::hevsize::testing::StatusIs;
using ::testing::HasSubstr;

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// The visited fields of two models as "name=value" lines, with doubles as
// their bits, so that equality means bit-identical.
template <class T>
std::vector<std::string> FieldLines(const T& t) {
  std::vector<std::string> out;
  engine::VisitFields(t, [&](std::string_view name, const auto& field, const auto&) {
    std::string line(name);
    using F = std::decay_t<decltype(field)>;
    auto bits = [](double v) {
      std::uint64_t b;
      std::memcpy(&b, &v, sizeof b);
      return std::to_string(b);
    };
    if constexpr (std::is_same_v<F, double>) {
      line += "=" + bits(field);
    } else if constexpr (std::is_same_v<F, int> || std::is_same_v<F, bool>) {
      line += "=" + std::to_string(field);
    } else if constexpr (std::is_same_v<F, std::string>) {
      line += "=" + field;
    } else if constexpr (std::is_same_v<F, engine::DpBoundaryMethod>) {
      line += std::string("=") + engine::DpBoundaryMethodName(field);
    } else if constexpr (std::is_same_v<F, std::vector<double>>) {
      for (double v : field) line += ";" + bits(v);
    } else {
      for (size_t i = 0; i < field.x.size(); ++i) line += ";" + bits(field.x[i]) + ":" + bits(field.y[i]);
    }
    out.push_back(line);
  });
  return out;
}

std::vector<engine::WeightedCycle> TwoCycles() {
  // 0.30000000000000004 survives; then 25 s at 5 m/s, so that the cycle is
  // longer than the 100 m minimum (4.5 + 2.5 + 24 * 5 + 2.5 = 129.5 m).
  std::vector<double> v = {0, 1.5, 3.25, 0.1 + 0.2, 0};
  v.resize(30, 5.0);
  v.push_back(0);
  engine::DriveCycle flat = FlatCycle(v, "flat");
  flat.grade.assign(v.size(), 0.0);
  const double grades[] = {0, 0.01, -0.02, 1e-17, 0};
  std::copy(std::begin(grades), std::end(grades), flat.grade.begin());
  return {{engine::BuiltinUrbanDeliveryCycle(), 2.0}, {flat, 0.5}};
}

TEST(EvaluatorConvertTest, TheModelDpOptionsAndCyclesRoundTripBitForBitUnderBothProfiles) {
  for (const char* profile : {"paper-2012", "hevsize-2026", "hevsize-2027"}) {
    SCOPED_TRACE(profile);
    engine::ModelParameters params = *engine::ModelForProfile(profile);
    params.engine.e00 = 0.1 + 0.2;  // a value with no short decimal form
    params.battery.module_voc_v.y[3] = std::nextafter(params.battery.module_voc_v.y[3], 1e9);
    engine::DpOptions dp;
    dp.soc_step = 0.004;
    dp.torque_controls = 7;
    dp.boundary = engine::DpBoundaryMethod::kNaive;
    dp.error_estimate = true;
    dp.threads = 3;
    if (std::string_view(profile) == "hevsize-2027") dp.pack_wear_g_per_kwh = 531181.25;
    const auto cycles = TwoCycles();
    const hevsize::v1::EvaluationModel wire = EvaluationModelToProto(params, cycles, dp, "f00d");
    // Through the bytes, as on the network.
    hevsize::v1::EvaluationModel parsed;
    ASSERT_TRUE(parsed.ParseFromString(wire.SerializeAsString()));
    auto back = EvaluationModelFromProto(parsed);
    ASSERT_TRUE(back.ok()) << back.status().ToString();
    EXPECT_EQ(FieldLines(back->params), FieldLines(params));
    EXPECT_EQ(FieldLines(back->dp), FieldLines(dp));
    EXPECT_EQ(back->fingerprint, "f00d");
    ASSERT_EQ(back->cycles.size(), 2u);
    for (size_t c = 0; c < 2; ++c) {
      EXPECT_EQ(back->cycles[c].cycle.name, cycles[c].cycle.name);
      EXPECT_TRUE(SameBits(back->cycles[c].weight, cycles[c].weight));
      ASSERT_EQ(back->cycles[c].cycle.speed_mps.size(), cycles[c].cycle.speed_mps.size());
      for (size_t k = 0; k < cycles[c].cycle.speed_mps.size(); ++k) {
        ASSERT_TRUE(SameBits(back->cycles[c].cycle.time_s[k], cycles[c].cycle.time_s[k]));
        ASSERT_TRUE(SameBits(back->cycles[c].cycle.speed_mps[k], cycles[c].cycle.speed_mps[k]));
        ASSERT_TRUE(SameBits(back->cycles[c].cycle.grade[k], cycles[c].cycle.grade[k]));
      }
    }
  }
}

TEST(EvaluatorConvertTest, PaperProfileSendsNoMassFields) {
  // paper-2012 visits 53 fields (model_parameters.h), hevsize-2026 63 and
  // hevsize-2027 (the default) all 73: section 13's wear and traction inputs.
  EXPECT_EQ(EvaluationModelToProto(engine::PaperModel(), TwoCycles(), {}, "").params_size(), 53);
  EXPECT_EQ(EvaluationModelToProto(*engine::ModelForProfile("hevsize-2026"), TwoCycles(), {}, "").params_size(), 63);
  EXPECT_EQ(EvaluationModelToProto(engine::DefaultModel(), TwoCycles(), {}, "").params_size(), 73);
}

hevsize::v1::EvaluationModel GoodModel() {
  return EvaluationModelToProto(engine::DefaultModel(), TwoCycles(), engine::DpOptions{}, "x");
}

TEST(EvaluatorConvertTest, AMissingUnknownDuplicateOrMistypedFieldIsNamed) {
  {
    auto m = GoodModel();
    m.mutable_params()->erase(m.mutable_params()->begin() + 5);  // vehicle.wheel_inertia_kg_m2 (after profile,
                                                                 // version, time_step_s, curb mass, payload)
    EXPECT_THAT(EvaluationModelFromProto(m),
                StatusIs(StatusCode::kInvalidArgument, "model.params: vehicle.wheel_inertia_kg_m2 is missing"));
  }
  {
    auto m = GoodModel();
    hevsize::v1::ModelField* f = m.add_params();
    f->set_name("engine.e99");
    f->set_number(1);
    EXPECT_THAT(EvaluationModelFromProto(m),
                StatusIs(StatusCode::kInvalidArgument, "model.params: 'engine.e99' is not a field of this build"));
  }
  {
    auto m = GoodModel();
    *m.add_dp() = m.dp(0);
    EXPECT_THAT(EvaluationModelFromProto(m), StatusIs(StatusCode::kInvalidArgument, "model.dp: soc_step is given twice"));
  }
  {
    auto m = GoodModel();
    m.mutable_dp(1)->set_number(11);  // torque_controls is an int
    EXPECT_THAT(EvaluationModelFromProto(m),
                StatusIs(StatusCode::kInvalidArgument, "model.dp: torque_controls is not an integer"));
  }
  {
    auto m = GoodModel();
    for (hevsize::v1::ModelField& f : *m.mutable_dp()) {
      if (f.name() == "boundary") f.set_text("cubic");
    }
    EXPECT_THAT(EvaluationModelFromProto(m),
                StatusIs(StatusCode::kInvalidArgument, HasSubstr("model.dp: boundary is not a known boundary method")));
  }
  {
    auto m = GoodModel();
    m.mutable_params(0)->set_text("paper-1999");
    EXPECT_THAT(EvaluationModelFromProto(m), StatusIs(StatusCode::kInvalidArgument, HasSubstr("paper-1999")));
  }
}

TEST(EvaluatorConvertTest, OutOfRangeValuesAndBadCyclesAreRefusedWithTheValidationMessage) {
  {
    auto m = GoodModel();
    for (hevsize::v1::ModelField& f : *m.mutable_params()) {
      if (f.name() == "engine.idle_speed_rad_s") f.set_number(-1);
    }
    EXPECT_THAT(EvaluationModelFromProto(m),
                StatusIs(StatusCode::kInvalidArgument, HasSubstr("model.params: engine.idle_speed_rad_s = -1")));
  }
  {
    auto m = GoodModel();
    for (hevsize::v1::ModelField& f : *m.mutable_dp()) {
      if (f.name() == "soc_step") f.set_number(0);
    }
    EXPECT_THAT(EvaluationModelFromProto(m), StatusIs(StatusCode::kInvalidArgument, HasSubstr("model.dp: ")));
  }
  {
    // A wear price under a profile without battery wear.
    const hevsize::v1::EvaluationModel m = EvaluationModelToProto(
        *engine::ModelForProfile("hevsize-2026"), TwoCycles(), engine::DpOptions{.pack_wear_g_per_kwh = 5}, "f00d");
    EXPECT_THAT(EvaluationModelFromProto(m),
                StatusIs(StatusCode::kInvalidArgument,
                         "model.dp.pack_wear_g_per_kwh = 5 needs a profile with battery wear (hevsize-2027); the "
                         "model is hevsize-2026"));
  }
  {
    auto m = GoodModel();
    m.mutable_cycles(1)->set_weight(-1);
    EXPECT_THAT(EvaluationModelFromProto(m),
                StatusIs(StatusCode::kInvalidArgument, "model.cycles[1].weight = -1 must be finite and > 0"));
  }
  {
    auto m = GoodModel();
    m.mutable_cycles(1)->set_speed_mps(2, std::numeric_limits<double>::quiet_NaN());
    EXPECT_THAT(EvaluationModelFromProto(m), StatusIs(StatusCode::kInvalidArgument, HasSubstr("model.cycles[1]: ")));
  }
  {
    auto m = GoodModel();
    m.clear_cycles();
    EXPECT_THAT(EvaluationModelFromProto(m),
                StatusIs(StatusCode::kInvalidArgument, "model.cycles: at least one cycle is needed"));
  }
}

// A 10 kB name (a field's, a profile's, a cycle's) is echoed by a bounded
// prefix only: every message stays under 400 bytes.
TEST(EvaluatorConvertTest, ALongNameIsEchoedByABoundedPrefixOnly) {
  const std::string long_name(10000, 'q');
  std::vector<hevsize::v1::EvaluationModel> models;
  {
    auto m = GoodModel();
    hevsize::v1::ModelField* f = m.add_params();
    f->set_name(long_name);
    f->set_number(1);
    models.push_back(m);
  }
  {
    auto m = GoodModel();
    *m.add_params() = m.params(3);
    m.mutable_params(m.params_size() - 1)->set_name(long_name);
    *m.add_params() = m.params(m.params_size() - 1);  // given twice
    models.push_back(m);
  }
  {
    auto m = GoodModel();
    m.mutable_params(0)->set_text(long_name);  // the profile
    models.push_back(m);
  }
  {
    auto m = GoodModel();
    m.mutable_cycles(1)->set_name(long_name);
    m.mutable_cycles(1)->set_speed_mps(2, std::numeric_limits<double>::quiet_NaN());
    models.push_back(m);
  }
  for (size_t i = 0; i < models.size(); ++i) {
    SCOPED_TRACE(i);
    auto in = EvaluationModelFromProto(models[i]);
    EXPECT_THAT(in, StatusIs(StatusCode::kInvalidArgument));
    EXPECT_LT(in.status().message().size(), 400u) << in.status().message();
    EXPECT_THAT(in.status().message(), HasSubstr(std::string(20, 'q')));
  }
}

TEST(EvaluatorConvertTest, ADpOutcomeComesBackBitIdentical) {
  engine::DpOutcome o;
  o.status = engine::DpOutcome::Status::kOptimal;
  o.objective = 0.1 + 0.2;
  o.fuel_g = std::nextafter(2500.0, 0.0);
  o.compute_s = 0.125;
  o.grid_error_estimate_g = 1e-300;
  o.objective_error_estimate = 5e-324;  // the smallest subnormal
  o.cycles.push_back({"a", 1.0 / 3, 2.0 / 3, 14.843, 17, 0.6000000000000001, 0.25, 1.5, 12, 3.5});
  o.cycles.push_back({"b", 7, 8, 9, 0, 0.5, 0, 0, 0, 0});
  o.cycles[0].has_wear = true;
  o.cycles[0].battery_damage = 1.0 / 3e5;
  o.cycles[0].equivalent_full_cycles = 0.1 + 0.7;
  o.has_wear = true;
  o.battery_damage_per_100km = 100 / 414117.0;
  o.battery_life_km = 414117.00000000006;
  o.peak_c_rate = 8.3;
  o.rms_c_rate = 1.0 / 7;
  o.wear_cost_g = 2.0 / 3;
  o.cache_hit = true;  // not carried: the receiver decides
  hevsize::v1::DpOutcomeMessage parsed;
  ASSERT_TRUE(parsed.ParseFromString(DpOutcomeToProto(o).SerializeAsString()));
  auto back = DpOutcomeFromProto(parsed);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->status, o.status);
  EXPECT_FALSE(back->cache_hit);
  EXPECT_TRUE(SameBits(back->objective, o.objective));
  EXPECT_TRUE(SameBits(back->fuel_g, o.fuel_g));
  EXPECT_TRUE(SameBits(back->compute_s, o.compute_s));
  EXPECT_TRUE(SameBits(back->grid_error_estimate_g, o.grid_error_estimate_g));
  EXPECT_TRUE(SameBits(back->objective_error_estimate, o.objective_error_estimate));
  ASSERT_EQ(back->cycles.size(), 2u);
  EXPECT_EQ(back->cycles[0].cycle, "a");
  EXPECT_TRUE(SameBits(back->cycles[0].fuel_g, 1.0 / 3));
  EXPECT_TRUE(SameBits(back->cycles[0].final_soc, 0.6000000000000001));
  EXPECT_EQ(back->cycles[0].shifts, 17);
  EXPECT_TRUE(SameBits(back->cycles[0].grid_error_estimate_g, 3.5));
  EXPECT_TRUE(back->cycles[0].has_wear);
  EXPECT_FALSE(back->cycles[1].has_wear);
  EXPECT_TRUE(SameBits(back->cycles[0].battery_damage, 1.0 / 3e5));
  EXPECT_TRUE(SameBits(back->cycles[0].equivalent_full_cycles, 0.1 + 0.7));
  EXPECT_TRUE(back->has_wear);
  EXPECT_TRUE(SameBits(back->battery_damage_per_100km, o.battery_damage_per_100km));
  EXPECT_TRUE(SameBits(back->battery_life_km, o.battery_life_km));
  EXPECT_TRUE(SameBits(back->peak_c_rate, o.peak_c_rate));
  EXPECT_TRUE(SameBits(back->rms_c_rate, o.rms_c_rate));
  EXPECT_TRUE(SameBits(back->wear_cost_g, o.wear_cost_g));

  engine::DpOutcome infeasible;
  infeasible.status = engine::DpOutcome::Status::kInfeasible;
  infeasible.message = "cwtvc: stage 3: the truck cannot move";
  auto i = DpOutcomeFromProto(DpOutcomeToProto(infeasible));
  ASSERT_TRUE(i.ok());
  EXPECT_EQ(i->status, engine::DpOutcome::Status::kInfeasible);
  EXPECT_EQ(i->message, infeasible.message);
  EXPECT_FALSE(i->has_wear) << "an outcome without wear has none on arrival";

  EXPECT_THAT(DpOutcomeFromProto(hevsize::v1::DpOutcomeMessage{}),
              StatusIs(StatusCode::kInvalidArgument, "outcome.status is unspecified"));
}

}  // namespace
}  // namespace hevsize::api
