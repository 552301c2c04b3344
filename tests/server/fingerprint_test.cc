// Copyright 2026 The hevsize Authors.
//
// Unit tests of the cache keys (server/fingerprint.h): a model fingerprint is
// a pure function of everything the DP result depends on, and of nothing
// else; evaluation keys separate designs to the last bit except for the sign
// of zero. No files, no network.
#include "server/fingerprint.h"

#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/cycle/drive_cycle.h"
#include "engine/design/evaluator.h"
#include "engine/dp/dp_options.h"
#include "engine/powertrain/design_variables.h"
#include "engine/powertrain/model_parameters.h"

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

}  // namespace
}  // namespace hevsize::server
