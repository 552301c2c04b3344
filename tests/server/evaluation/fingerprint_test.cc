// Copyright 2026 The hevsize Authors.
//
// Unit tests of the cache keys (server/evaluation/fingerprint.h): a model fingerprint is
// a pure function of everything the DP result depends on, and of nothing
// else; evaluation keys separate designs to the last bit except for the sign
// of zero. No files, no network.
#include "server/evaluation/fingerprint.h"

#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <gtest/gtest.h>

#include "engine/cycle/builtin_cycle.h"
#include "engine/cycle/drive_cycle.h"
#include "engine/design/evaluator.h"
#include "engine/dp/dp_options.h"
#include "engine/powertrain/design_variables.h"
#include "engine/powertrain/model_parameters.h"
#include "server/common/sha256.h"
#include "server/evaluation/evaluation_cache.h"
#include "tests/test_support.h"

namespace hevsize::server {
namespace {

// A 60-sample launch / cruise / stop cycle at Ts = 1 s.
engine::DriveCycle ShortCycle() {
  engine::DriveCycle c;
  c.name = "short";
  c.source = "test";
  c.time_step_s = 1.0;
  for (int k = 0; k < 60; ++k) {
    double v = 0;
    if (k >= 2 && k <= 22) v = 0.5 * (k - 2);        // launch at 0.5 m/s^2 to 10 m/s
    else if (k > 22 && k <= 40) v = 10.0;            // cruise
    else if (k > 40 && k <= 50) v = 10.0 - (k - 40);  // stop at 1 m/s^2
    c.time_s.push_back(k);
    c.speed_mps.push_back(v);
    c.grade.push_back(0.0);
  }
  return c;
}

std::vector<engine::WeightedCycle> Cycles() { return {{ShortCycle(), 1.0}}; }

std::string Fp(const engine::ModelParameters& p, const std::vector<engine::WeightedCycle>& c,
               const engine::DpOptions& dp) {
  return ModelFingerprint(p, c, dp);
}

bool IsLowerHex64(const std::string& s) {
  if (s.size() != 64) return false;
  for (char c : s) {
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  }
  return true;
}

const std::string& BaseFp() {
  static const std::string fp = Fp(engine::PaperModel(), Cycles(), engine::DpOptions{});
  return fp;
}

TEST(ShortCycleTest, IsAValidCycle) {
  const Status s = engine::ValidateCycle(ShortCycle());
  EXPECT_TRUE(s.ok()) << s.ToString();
}

TEST(ModelFingerprintTest, IsDeterministicAnd64HexChars) {
  const std::string a = Fp(engine::PaperModel(), Cycles(), engine::DpOptions{});
  const std::string b = Fp(engine::PaperModel(), Cycles(), engine::DpOptions{});
  EXPECT_EQ(a, b);
  EXPECT_TRUE(IsLowerHex64(a)) << a;
  EXPECT_EQ(ModelFingerprintText(engine::PaperModel(), Cycles(), engine::DpOptions{}),
            ModelFingerprintText(engine::PaperModel(), Cycles(), engine::DpOptions{}));
  // Fresh copies of everything give the same result.
  engine::ModelParameters p = engine::PaperModel();
  std::vector<engine::WeightedCycle> c = Cycles();
  engine::DpOptions dp;
  EXPECT_EQ(Fp(p, c, dp), a);
}

TEST(ModelFingerprintTest, TextNamesTheProfileAndVersion) {
  const std::string text = ModelFingerprintText(engine::PaperModel(), Cycles(), engine::DpOptions{});
  EXPECT_NE(text.find("profile=paper-2012\n"), std::string::npos) << text;
  EXPECT_NE(text.find("version=1\n"), std::string::npos) << text;
  EXPECT_NE(text.find("cycle=short "), std::string::npos) << text;
}

TEST(ModelFingerprintTest, ChangesWithModelParameters) {
  std::set<std::string> seen = {BaseFp()};
  auto expect_new = [&](const engine::ModelParameters& p, const char* what) {
    const std::string fp = Fp(p, Cycles(), engine::DpOptions{});
    EXPECT_NE(fp, BaseFp()) << what;
    EXPECT_TRUE(seen.insert(fp).second) << what << " collides with an earlier change";
  };
  {
    engine::ModelParameters p = engine::PaperModel();
    p.vehicle.curb_mass_kg = 16001;
    expect_new(p, "vehicle.curb_mass_kg");
  }
  {
    engine::ModelParameters p = engine::PaperModel();
    p.vehicle.payload_kg = 1000;
    expect_new(p, "vehicle.payload_kg");
  }
  {
    engine::ModelParameters p = engine::PaperModel();
    p.engine.e01 = std::nextafter(p.engine.e01, 1.0);  // one ulp
    expect_new(p, "engine.e01 (one ulp)");
  }
  {
    engine::ModelParameters p = engine::PaperModel();
    p.engine.pmloss0_pa = 48491;
    expect_new(p, "engine.pmloss0_pa");
  }
  {
    engine::ModelParameters p = engine::PaperModel();
    p.engine.full_load_torque_nm.y[5] = 901;
    expect_new(p, "engine.full_load_torque_nm.y[5]");
  }
  {
    engine::ModelParameters p = engine::PaperModel();
    p.battery.module_voc_v.y[3] = 12.216;
    expect_new(p, "battery.module_voc_v.y[3]");
  }
  {
    engine::ModelParameters p = engine::PaperModel();
    p.battery.module_r_charge_ohm.x[1] = 0.11;
    expect_new(p, "battery.module_r_charge_ohm.x[1]");
  }
  {
    engine::ModelParameters p = engine::PaperModel();
    p.battery.soc_initial = 0.55;
    expect_new(p, "battery.soc_initial");
  }
  {
    engine::ModelParameters p = engine::PaperModel();
    p.motor.efficiency = 0.91;
    expect_new(p, "motor.efficiency");
  }
  {
    engine::ModelParameters p = engine::PaperModel();
    p.driveline.gear_ratios[8] = 0.85;
    expect_new(p, "driveline.gear_ratios[8]");
  }
  {
    engine::ModelParameters p = engine::PaperModel();
    p.version = 2;
    expect_new(p, "version");
  }
  {
    engine::ModelParameters p = engine::PaperModel();
    p.profile = "other";
    expect_new(p, "profile");
  }
}

TEST(ModelFingerprintTest, DoesNotDependOnPerformanceBounds) {
  engine::ModelParameters p = engine::PaperModel();
  p.bounds.doh_max = 0.9;
  p.bounds.grade_min = 0.1;
  EXPECT_EQ(Fp(p, Cycles(), engine::DpOptions{}), BaseFp());
}

TEST(ModelFingerprintTest, ChangesWithTheCycleContentsAndWeight) {
  {
    std::vector<engine::WeightedCycle> c = Cycles();
    c[0].cycle.speed_mps[30] = 10.001;  // one speed sample
    EXPECT_NE(Fp(engine::PaperModel(), c, engine::DpOptions{}), BaseFp());
  }
  {
    std::vector<engine::WeightedCycle> c = Cycles();
    c[0].cycle.speed_mps[30] = std::nextafter(10.0, 11.0);  // one ulp of one sample
    EXPECT_NE(Fp(engine::PaperModel(), c, engine::DpOptions{}), BaseFp());
  }
  {
    std::vector<engine::WeightedCycle> c = Cycles();
    c[0].cycle.grade[10] = 0.01;
    EXPECT_NE(Fp(engine::PaperModel(), c, engine::DpOptions{}), BaseFp());
  }
  {
    std::vector<engine::WeightedCycle> c = Cycles();
    c[0].weight = 2.0;
    EXPECT_NE(Fp(engine::PaperModel(), c, engine::DpOptions{}), BaseFp());
  }
  {
    std::vector<engine::WeightedCycle> c = Cycles();
    c.push_back({ShortCycle(), 1.0});  // a second cycle
    EXPECT_NE(Fp(engine::PaperModel(), c, engine::DpOptions{}), BaseFp());
  }
  {
    // -0.0 and 0.0 samples are the same cycle.
    std::vector<engine::WeightedCycle> c = Cycles();
    c[0].cycle.speed_mps[0] = -0.0;
    c[0].cycle.grade[0] = -0.0;
    EXPECT_EQ(Fp(engine::PaperModel(), c, engine::DpOptions{}), BaseFp());
  }
}

TEST(ModelFingerprintTest, ChangesWithTheDpOptionsThatChangeResults) {
  std::set<std::string> seen = {BaseFp()};
  auto expect_new = [&](const engine::DpOptions& dp, const char* what) {
    const std::string fp = Fp(engine::PaperModel(), Cycles(), dp);
    EXPECT_NE(fp, BaseFp()) << what;
    EXPECT_TRUE(seen.insert(fp).second) << what << " collides with an earlier change";
  };
  {
    engine::DpOptions dp;
    dp.soc_step = 0.005;
    expect_new(dp, "soc_step");
  }
  {
    engine::DpOptions dp;
    dp.torque_controls = 12;
    expect_new(dp, "torque_controls");
  }
  {
    engine::DpOptions dp;
    dp.shift_penalty_g = 0.0;
    expect_new(dp, "shift_penalty_g");
  }
  {
    engine::DpOptions dp;
    dp.boundary = engine::DpBoundaryMethod::kNaive;
    expect_new(dp, "boundary");
  }
  {
    engine::DpOptions dp;
    dp.error_estimate = true;  // the stored rows carry the estimate
    expect_new(dp, "error_estimate");
  }
}

TEST(ModelFingerprintTest, NamesTheDpAlgorithmVersion) {
  // A DP that gives other results for the same options bumps
  // kDpAlgorithmVersion (engine/dp/dp_options.h): 2 since the
  // boundary extension, 3 since its cubic cost-to-go, so rows of an older DP
  // are not reused.
  const std::string text = ModelFingerprintText(engine::PaperModel(), Cycles(), engine::DpOptions{});
  EXPECT_NE(text.find("\ndp.algorithm=" + std::to_string(engine::kDpAlgorithmVersion) + "\n"), std::string::npos)
      << text;
  EXPECT_EQ(engine::kDpAlgorithmVersion, 3);
}

// A cycle that starts moving starts in the best gear at SOC_0 since
// 2026-12-22 (it was infeasible by the spec's gear 1 before): its fingerprint
// names that rule, so its old rows are not reused; a cycle from standstill
// (ShortCycle: v(0) = 0) does not, so every other key stays what it was.
TEST(ModelFingerprintTest, NamesTheMovingStartRuleOnlyForACycleThatStartsMoving) {
  const std::string still = ModelFingerprintText(engine::PaperModel(), Cycles(), engine::DpOptions{});
  EXPECT_EQ(still.find("dp.moving_start"), std::string::npos) << still;
  engine::DriveCycle moving = ShortCycle();
  moving.speed_mps[0] = 1.0;
  const std::string text =
      ModelFingerprintText(engine::PaperModel(), {{ShortCycle(), 0.5}, {moving, 0.5}}, engine::DpOptions{});
  EXPECT_NE(text.find("\ndp.moving_start=best_initial_gear\n"), std::string::npos) << text;
}

TEST(ModelFingerprintTest, DoesNotChangeWithDpThreads) {
  for (int threads : {2, 8, 256}) {
    engine::DpOptions dp;
    dp.threads = threads;
    EXPECT_EQ(Fp(engine::PaperModel(), Cycles(), dp), BaseFp()) << threads;
    EXPECT_EQ(ModelFingerprintText(engine::PaperModel(), Cycles(), dp),
              ModelFingerprintText(engine::PaperModel(), Cycles(), engine::DpOptions{}));
  }
}

TEST(EvaluationKeyTest, IsDeterministicAnd64HexChars) {
  const std::string k = EvaluationKey(BaseFp(), engine::BaselineDesign());
  EXPECT_EQ(k, EvaluationKey(BaseFp(), engine::BaselineDesign()));
  EXPECT_TRUE(IsLowerHex64(k)) << k;
  EXPECT_NE(k, BaseFp());
}

TEST(EvaluationKeyTest, DiffersForOneUlpInAnyVariable) {
  const engine::DesignVariables base = engine::BaselineDesign();
  const std::string k0 = EvaluationKey(BaseFp(), base);
  std::set<std::string> keys = {k0};
  for (int i = 0; i < engine::kNumDesignVariables; ++i) {
    for (double direction : {-1.0, 1.0}) {
      auto v = base.ToArray();
      v[i] = std::nextafter(v[i], direction * std::numeric_limits<double>::infinity());
      const std::string k = EvaluationKey(BaseFp(), engine::DesignVariables::FromArray(v));
      EXPECT_NE(k, k0) << engine::DesignVariableInfos()[i].name << " " << direction;
      EXPECT_TRUE(keys.insert(k).second) << engine::DesignVariableInfos()[i].name << " " << direction;
    }
  }
  EXPECT_EQ(keys.size(), 17u);
}

TEST(EvaluationKeyTest, SwappedValuesAreDifferentDesigns) {
  engine::DesignVariables a;
  a.bat_num = 1.5;
  a.bat_ah = 2.0;
  engine::DesignVariables b;
  b.bat_num = 2.0;
  b.bat_ah = 1.5;
  EXPECT_NE(EvaluationKey(BaseFp(), a), EvaluationKey(BaseFp(), b));
}

TEST(EvaluationKeyTest, NegativeZeroIsZero) {
  // Out of the model bounds on purpose: the key function does not validate.
  engine::DesignVariables pos;
  pos.bat_ah = 0.0;
  pos.mot_tor = 0.0;
  engine::DesignVariables neg;
  neg.bat_ah = -0.0;
  neg.mot_tor = -0.0;
  ASSERT_TRUE(std::signbit(neg.bat_ah));
  EXPECT_EQ(EvaluationKey(BaseFp(), pos), EvaluationKey(BaseFp(), neg));
  EXPECT_NE(EvaluationKey(BaseFp(), pos), EvaluationKey(BaseFp(), engine::BaselineDesign()));
}

TEST(EvaluationKeyTest, DependsOnTheFingerprint) {
  engine::DpOptions dp;
  dp.soc_step = 0.005;
  const std::string other = Fp(engine::PaperModel(), Cycles(), dp);
  EXPECT_NE(EvaluationKey(BaseFp(), engine::BaselineDesign()), EvaluationKey(other, engine::BaselineDesign()));
}

TEST(PerformanceRecordKeyTest, DiffersFromTheEvaluationKeyAndChangesWithBounds) {
  const engine::DesignVariables d = engine::PaperOptimumDesign();
  const engine::PerformanceBounds bounds;
  const std::string perf = PerformanceRecordKey(BaseFp(), bounds, d);
  EXPECT_TRUE(IsLowerHex64(perf)) << perf;
  EXPECT_EQ(perf, PerformanceRecordKey(BaseFp(), bounds, d));
  EXPECT_NE(perf, EvaluationKey(BaseFp(), d));

  std::set<std::string> keys = {perf};
  auto expect_new = [&](const engine::PerformanceBounds& b, const char* what) {
    const std::string k = PerformanceRecordKey(BaseFp(), b, d);
    EXPECT_NE(k, perf) << what;
    EXPECT_TRUE(keys.insert(k).second) << what;
  };
  {
    engine::PerformanceBounds b;
    b.doh_max = 0.5;
    expect_new(b, "doh_max");
  }
  {
    engine::PerformanceBounds b;
    b.top_speed_min_m_s = 20;
    expect_new(b, "top_speed_min_m_s");
  }
  {
    engine::PerformanceBounds b;
    b.accel_time_max_s = 40;
    expect_new(b, "accel_time_max_s");
  }
  {
    engine::PerformanceBounds b;
    b.accel_target_m_s = 20;
    expect_new(b, "accel_target_m_s");
  }
  {
    engine::PerformanceBounds b;
    b.grade_speed_m_s = 3;
    expect_new(b, "grade_speed_m_s");
  }
  {
    engine::PerformanceBounds b;
    b.grade_min = 0.15;
    expect_new(b, "grade_min");
  }
  // And with the design.
  engine::DesignVariables d2 = d;
  d2.i0 = std::nextafter(d2.i0, 10.0);
  EXPECT_NE(PerformanceRecordKey(BaseFp(), bounds, d2), perf);
}

// ------------------------------------------------------------------ goldens

// The fingerprints and keys of the default model (PaperModel()), the default
// DP options (DpOptions{}) and one cycle of weight 1, recorded after the
// error estimate and the boundary extension added dp.error_estimate and dp.algorithm=2 (the boundary extension
// changed the DP's results, so rows of the older DP must not be reused), and
// again after its cubic cost-to-go (dp.algorithm=3), and after the span
// refinement (dp.min_span_cells=16, which changes the results of short-span
// cycles). Before (min_span_cells): builtin c5b3f5c4..., C-WTVC 68c87386...,
// baseline evaluation key 20856d35..., performance key 9e06baa1....
// Before (algorithm 2): builtin 6a5e933d..., C-WTVC a18e0c9c..., baseline
// evaluation key d56facd0..., performance key 7e5f5bf2....
// Before that (commit ba1bf56): builtin cb73a1de..., C-WTVC 70297a40...,
// baseline evaluation key 7833ea34..., performance key 65a6904f....
// Stored cache rows are keyed by these: a change here orphans every stored
// evaluation.
constexpr char kBuiltinFingerprint[] = "c23f8109e96d06cb5b4a2df5b1fb4f2613be3bfabd0b680f7dd84bc2c0c67a9e";
constexpr char kCwtvcFingerprint[] = "49f08d566647d54a39eedb99a0e1fdcfc6908b4adf7438c3effb464955e4a0ca";
constexpr char kBuiltinBaselineEvaluationKey[] = "ce2231b7952d5a0a85d1654b64f429e7fcdd77b010126368dad6ab0fe83e3153";
constexpr char kBuiltinBaselinePerformanceKey[] = "df70c2d3eddaad05bb4634c5b85522664ebdcdf4bf8b18966775d3e98f44fb0b";

// The text behind kBuiltinFingerprint, recorded the same way.
constexpr char kBuiltinFingerprintText[] = R"(hevsize-model-fingerprint 1
profile=paper-2012
version=1
time_step_s=1
vehicle.curb_mass_kg=16000
vehicle.payload_kg=0
vehicle.wheel_inertia_kg_m2=30
vehicle.wheel_radius_m=0.5
vehicle.drag_coefficient=0.7
vehicle.frontal_area_m2=8
vehicle.rolling_resistance=0.008
vehicle.air_density_kg_m3=1.2
vehicle.gravity_m_s2=9.81
driveline.gear_ratios=12.11;8.08;5.93;4.42;3.36;2.41;1.76;1.32;1;
driveline.gear_efficiency=0.97
driveline.final_drive_efficiency=0.97
driveline.viscous_loss_nms=0.05
engine.displacement_m3=0.007
engine.stroke_m=0.125
engine.e00=0.2052
engine.e01=0.0745
engine.e02=-0.004538
engine.e10=-2.508e-09
engine.e11=2.128e-09
engine.pmloss0_pa=48490
engine.pmloss2_pa_s2_m2=774.6
engine.lower_heating_value_j_kg=43100000
engine.fuel_density_kg_l=0.832
engine.idle_speed_rad_s=62.83185307179586
engine.max_speed_rad_s=272.2713633111154
engine.rated_power_w=155000
engine.full_load_torque_nm=62.83185307179586:450;83.7758040957278:627;104.71975511965977:802.1;125.66370614359172:900;146.60765716752368:900;167.5516081914556:900;188.49555921538757:822.3;209.43951023931953:740.1;230.3834612632515:672.8;251.32741228718345:611;261.79938779914943:532.8;272.2713633111154:0;
motor.max_torque_nm=600
motor.max_speed_rad_s=251.32741228718345
motor.max_power_w=94000
motor.efficiency=0.9
battery.modules=25
battery.module_capacity_ah=60
battery.terminal_resistance_ohm=2e-04
battery.module_voc_v=0:10.847;0.1:11.628;0.2:11.92;0.4:12.215;0.6:12.556;0.8:13.028;1:13.535;
battery.module_r_discharge_ohm=0:0.02931;0.1:0.00617;0.2:0.00342;0.4:0.00201;0.6:0.00206;0.8:0.00225;1:0.00233;
battery.module_r_charge_ohm=0:0.00505;0.1:0.00277;0.2:0.00221;0.4:0.0018;0.6:0.00188;0.8:0.00237;1:0.00237;
battery.max_discharge_c_rate=10
battery.max_charge_c_rate=6
battery.soc_min=0.4
battery.soc_max=0.8
battery.soc_initial=0.6
battery.module_nominal_voltage_v=12.5
dp.soc_step=0.0025
dp.torque_controls=11
dp.shift_penalty_g=0.5
dp.boundary=level-set
dp.error_estimate=0
dp.min_span_cells=16
dp.algorithm=3
cycle=builtin-urban-delivery weight=1 step=1 samples=1827 content=390141a9c938d58e11278a87c1d0c786dceb0f058d9666ca33a34620cd518166
)";

TEST(ModelFingerprintGoldenTest, DefaultModelOnTheBuiltinCycle) {
  const std::vector<engine::WeightedCycle> cycles = {{engine::BuiltinUrbanDeliveryCycle(), 1.0}};
  const std::string fp = ModelFingerprint(engine::PaperModel(), cycles, engine::DpOptions{});
  EXPECT_EQ(fp, kBuiltinFingerprint);
  EXPECT_EQ(EvaluationKey(fp, engine::BaselineDesign()), kBuiltinBaselineEvaluationKey);
  EXPECT_EQ(PerformanceRecordKey(fp, engine::PerformanceBounds{}, engine::BaselineDesign()),
            kBuiltinBaselinePerformanceKey);
  // The text, byte for byte.
  EXPECT_EQ(ModelFingerprintText(engine::PaperModel(), cycles, engine::DpOptions{}), kBuiltinFingerprintText);
}

TEST(ModelFingerprintGoldenTest, DefaultModelOnCwtvc) {
  HEVSIZE_REQUIRE_SHARED_FILE(path, "cycles/cwtvc.csv");
  StatusOr<engine::DriveCycle> cycle = engine::ReadCycleCsv(path);
  ASSERT_TRUE(cycle.ok()) << cycle.status().ToString();
  EXPECT_EQ(ModelFingerprint(engine::PaperModel(), {{*cycle, 1.0}}, engine::DpOptions{}), kCwtvcFingerprint);
}

// -------------------------------------------- every field moves the key

// Changes one field by the smallest step its type has.
void Perturb(double& v) { v = std::nextafter(v, std::numeric_limits<double>::infinity()); }
void Perturb(int& v) { ++v; }
void Perturb(std::string& v) { v += "x"; }
void Perturb(std::vector<double>& v) { Perturb(v.back()); }
void Perturb(engine::LinearTable& t) { Perturb(t.y.front()); }
void Perturb(bool& b) { b = !b; }
void Perturb(engine::DpBoundaryMethod& m) {
  m = m == engine::DpBoundaryMethod::kLevelSet ? engine::DpBoundaryMethod::kNaive : engine::DpBoundaryMethod::kLevelSet;
}

// Perturbs field number `index` (VisitFields order) of `s`; returns its name.
template <class S>
std::string PerturbField(S& s, int index) {
  int i = 0;
  std::string name;
  engine::VisitFields(s, [&](std::string_view field_name, auto& field, const auto&) {
    if (i++ == index) {
      Perturb(field);
      name = std::string(field_name);
    }
  });
  return name;
}

template <class S>
int CountFields(const S& s) {
  int n = 0;
  engine::VisitFields(s, [&](std::string_view, const auto&, const auto&) { ++n; });
  return n;
}

TEST(ModelFingerprintTest, EveryModelFieldMovesTheFingerprintOrThePerformanceKey) {
  const engine::ModelParameters base = engine::PaperModel();
  const engine::DesignVariables d = engine::BaselineDesign();
  const std::string perf = PerformanceRecordKey(BaseFp(), base.bounds, d);
  const int n = CountFields(base);
  // 3 top-level fields + vehicle 9, driveline 4, engine 15, motor 4, battery
  // 12, bounds 6 (model_parameters_test guards these against the structs).
  ASSERT_EQ(n, 53);
  std::set<std::string> seen = {BaseFp()};
  int dp_inputs = 0;
  for (int i = 0; i < n; ++i) {
    engine::ModelParameters p = base;
    const std::string name = PerturbField(p, i);
    SCOPED_TRACE(name);
    bool dp_input = true;
    int j = 0;
    engine::VisitFields(p, [&](std::string_view, const auto&, const engine::FieldCheck& c) {
      if (j++ == i) dp_input = c.dp_input;
    });
    const std::string fp = Fp(p, Cycles(), engine::DpOptions{});
    if (dp_input) {
      ++dp_inputs;
      EXPECT_NE(fp, BaseFp());
      EXPECT_TRUE(seen.insert(fp).second) << "collides with an earlier field";
    } else {
      // A performance bound: not in the fingerprint, in the performance key.
      EXPECT_EQ(name.rfind("bounds.", 0), 0u);
      EXPECT_EQ(fp, BaseFp());
      EXPECT_NE(PerformanceRecordKey(BaseFp(), p.bounds, d), perf);
    }
  }
  EXPECT_EQ(dp_inputs, 47);
}

// The DP lines are one piece (the study manager's memo key uses it too):
// every option but threads, in VisitFields order, as the text has them.
TEST(ModelFingerprintTest, DpOptionsTextIsTheFingerprintsDpLines) {
  engine::DpOptions dp;
  dp.threads = 7;
  const std::string lines = DpOptionsFingerprintText(dp);
  EXPECT_EQ(lines,
            "dp.soc_step=0.0025\ndp.torque_controls=11\ndp.shift_penalty_g=0.5\ndp.boundary=level-set\n"
            "dp.error_estimate=0\ndp.min_span_cells=16\n");
  EXPECT_NE(ModelFingerprintText(engine::PaperModel(), Cycles(), dp).find(lines), std::string::npos);
}

TEST(ModelFingerprintTest, EveryDpOptionThatChangesResultsMovesTheFingerprint) {
  const int n = CountFields(engine::DpOptions{});
  ASSERT_EQ(n, 8);  // dp_options_test guards this against the struct (pack_wear_g_per_kwh the 8th)
  std::set<std::string> seen = {BaseFp()};
  for (int i = 0; i < n; ++i) {
    engine::DpOptions dp;
    const std::string name = PerturbField(dp, i);
    SCOPED_TRACE(name);
    bool affects = true;
    int j = 0;
    engine::VisitFields(dp, [&](std::string_view, const auto&, const engine::DpOptionRange& r) {
      if (j++ == i) affects = r.affects_result;
    });
    const std::string fp = Fp(engine::PaperModel(), Cycles(), dp);
    if (affects) {
      EXPECT_NE(fp, BaseFp());
      EXPECT_TRUE(seen.insert(fp).second);
    } else {
      EXPECT_EQ(name, "threads");
      EXPECT_EQ(fp, BaseFp());
    }
  }
}


// ------------------------------------------------------------------ profiles

engine::ModelParameters Hevsize2026() {
  StatusOr<engine::ModelParameters> p = engine::ModelForProfile("hevsize-2026");
  HEVSIZE_CHECK(p.ok()) << p.status().ToString();
  return *p;
}

TEST(ModelFingerprintProfileTest, Paper2012TextIsTheGoldenOne) {
  // ModelForProfile("paper-2012") is PaperModel(): the golden text, byte for byte.
  const std::vector<engine::WeightedCycle> cycles = {{engine::BuiltinUrbanDeliveryCycle(), 1.0}};
  EXPECT_EQ(ModelFingerprintText(*engine::ModelForProfile("paper-2012"), cycles, engine::DpOptions{}),
            kBuiltinFingerprintText);
  // The fields paper-2012 does not use stay out of its text.
  engine::ModelParameters p = engine::PaperModel();
  p.mass.battery_module_mass_kg = 20;
  p.bounds.trace_shortfall_max_percent = 5;
  EXPECT_EQ(ModelFingerprintText(p, cycles, engine::DpOptions{}), kBuiltinFingerprintText);
  EXPECT_EQ(PerformanceRecordKey(ModelFingerprint(p, cycles, engine::DpOptions{}), p.bounds,
                                 engine::BaselineDesign()),
            kBuiltinBaselinePerformanceKey);
}

TEST(ModelFingerprintProfileTest, Hevsize2026DiffersAndCoversItsInputs) {
  const engine::ModelParameters base = Hevsize2026();
  const std::string text = ModelFingerprintText(base, Cycles(), engine::DpOptions{});
  EXPECT_NE(text.find("profile=hevsize-2026\n"), std::string::npos) << text;
  EXPECT_NE(text.find("bounds.trace_shortfall_max_percent=1\n"), std::string::npos) << text;
  EXPECT_NE(text.find("mass.base_vehicle_mass_kg=16000\n"), std::string::npos) << text;
  EXPECT_NE(text.find("mass.battery_module_mass_kg=13.4\n"), std::string::npos) << text;
  EXPECT_NE(text.find("mass.baseline_engine_power_kw=155\n"), std::string::npos) << text;
  const std::string fp = Fp(base, Cycles(), engine::DpOptions{});
  EXPECT_NE(fp, BaseFp());
  std::set<std::string> seen = {BaseFp(), fp};
  auto expect_new = [&](const engine::ModelParameters& p, const char* what) {
    const std::string f = Fp(p, Cycles(), engine::DpOptions{});
    EXPECT_TRUE(seen.insert(f).second) << what;
  };
  engine::ModelParameters p = base;
  p.vehicle.payload_kg = 5000;
  expect_new(p, "payload 5000");
  p.vehicle.payload_kg = 5001;
  expect_new(p, "payload 5001");
  p = base;
  p.bounds.trace_shortfall_max_percent = 0.5;
  expect_new(p, "trace_shortfall_max_percent");
  p = base;
  p.mass.motor_mass_kg_per_nm = 0.2;
  expect_new(p, "mass.motor_mass_kg_per_nm");
  // And paper-2012 with a payload differs from both.
  engine::ModelParameters q = engine::PaperModel();
  q.vehicle.payload_kg = 5000;
  expect_new(q, "paper-2012 payload 5000");
}

// Cache keys in stored databases stay valid: the model fingerprint and the
// evaluation key of the paper's baseline design on the built-in cycle under
// the default DP options, computed the way the server does (CycleRegistry
// names the built-in cycle "builtin"; MakeEvaluationContext), pinned to the
// values that the hand-written SHA-256 of schema-v1 servers produced.
// The DP's error estimate and algorithm version added "dp.error_estimate=0"
// and "dp.algorithm=2" (now 3: the cubic cost-to-go) to the text on purpose (the DP's results changed, so rows
// of the older DP must not be reused): today's keys are new (algorithm 2:
// 03521888... and 928fb4fd...), and the text without those two lines still
// hashes to the v1 servers' values. The span refinement added
// "dp.min_span_cells=16" the same way (before it: e44594b1... and 9c0e8967...).
TEST(EvaluationKeyTest, StoredCacheKeysStayValid) {
  engine::DriveCycle builtin = engine::BuiltinUrbanDeliveryCycle();
  builtin.name = "builtin";
  const EvaluationContext context =
      MakeEvaluationContext(engine::PaperModel(), {{builtin, 1.0}}, engine::DpOptions{});
  const std::string key = EvaluationKey(context.fingerprint, engine::BaselineDesign());
  EXPECT_EQ(context.fingerprint, "6e6f251dd8b86c6f0928f60874994e47b14baeadf8c16d61f622727fa8f1e314");
  EXPECT_EQ(key, "aa484b20ec7ff26379a09dd3e844eb4be6da538f370ef00ed4e5d7b8077490e8");
  std::string v1_text = ModelFingerprintText(engine::PaperModel(), {{builtin, 1.0}}, engine::DpOptions{});
  for (const std::string line : {"dp.error_estimate=0\n", "dp.min_span_cells=16\n", "dp.algorithm=3\n"}) {
    const size_t at = v1_text.find(line);
    ASSERT_NE(at, std::string::npos) << line;
    v1_text.erase(at, line.size());
  }
  const std::string v1_fingerprint = Sha256Hex(v1_text);
  EXPECT_EQ(v1_fingerprint, "13d873c93810657345fd554d5dfd3ce622a8add36c15a59a4d63ba968dbd4627");
  EXPECT_EQ(EvaluationKey(v1_fingerprint, engine::BaselineDesign()),
            "2da31330520e479f99dbfd08e0413b5121ba0891d407189151d1fa22a3fe2898");
}

}  // namespace
}  // namespace hevsize::server
