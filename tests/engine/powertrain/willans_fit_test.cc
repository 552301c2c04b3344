// Copyright 2026 The hevsize Authors.
#include "engine/powertrain/willans_fit.h"

#include <cmath>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/powertrain/model_parameters.h"
#include "tests/test_support.h"

namespace hevsize::engine {
namespace {

using ::hevsize::testing::StatusIs;

using ::testing::HasSubstr;
using ::testing::StartsWith;

struct Coefficients {
  double e00, e01, e02, e10, e11, pmloss0, pmloss2;
};

// Fuel rate [g/h] of a Willans engine (model spec section 5), written out here
// independently of WillansEngine:
//   c_m = S*w/pi, p_me = 4*pi*T/V_d, e_0 = e00 + e01*c_m + e02*c_m^2, e_1 = e10 + e11*c_m,
//   x = p_me + pmloss0 + pmloss2*c_m^2, p_ma = 2x/(e_0 + sqrt(e_0^2 - 4*e_1*x)),
//   mdot = p_ma*V_d*w/(4*pi*H)
double SyntheticFuelGh(const Coefficients& c, double vd, double s, double h, double rpm, double torque) {
  const double w = rpm * kPi / 30;
  const double cm = s * w / kPi;
  const double pme = 4 * kPi * torque / vd;
  const double e0 = c.e00 + c.e01 * cm + c.e02 * cm * cm;
  const double e1 = c.e10 + c.e11 * cm;
  const double x = pme + c.pmloss0 + c.pmloss2 * cm * cm;
  const double pma = 2 * x / (e0 + std::sqrt(e0 * e0 - 4 * e1 * x));
  return pma * vd * w / (4 * kPi * h) * 3.6e6;
}

FuelMap SyntheticMap(const Coefficients& c, double vd, double s, double h) {
  FuelMap map;
  map.source = "synthetic";
  for (double rpm = 600; rpm <= 2600; rpm += 200) {
    // Two overrun rows per speed (fuel cut, 0 g/h): the fit must skip them.
    map.points.push_back({rpm, -40, 0});
    map.points.push_back({rpm, -10, 0});
    for (double t = 0; t <= 900; t += 100) map.points.push_back({rpm, t, SyntheticFuelGh(c, vd, s, h, rpm, t)});
  }
  return map;
}

void ExpectRelNear(double actual, double expected, double rel, const char* what) {
  EXPECT_NEAR(actual, expected, rel * std::abs(expected)) << what;
}

TEST(FitWillansTest, RecoversKnownCoefficientsFromExactData) {
  // Deliberately not the default profile's coefficients, so that a fit that
  // returned the defaults would fail.
  const Coefficients c{0.40, 0.012, -0.0011, 1.0e-9, 5.0e-10, 1.0e5, 500.0};
  const double vd = 9.0e-3, s = 0.14, h = 42.0e6;
  const FuelMap map = SyntheticMap(c, vd, s, h);
  WillansFitOptions o;
  o.displacement_m3 = vd;
  o.stroke_m = s;
  o.lower_heating_value_j_kg = h;
  const StatusOr<WillansFitResult> fit = FitWillans(map, o);
  ASSERT_TRUE(fit.ok()) << fit.status().ToString();
  const EngineParameters& e = fit->coefficients;
  constexpr double kRel = 1e-8;
  ExpectRelNear(e.e00, c.e00, kRel, "e00");
  ExpectRelNear(e.e01, c.e01, kRel, "e01");
  ExpectRelNear(e.e02, c.e02, kRel, "e02");
  ExpectRelNear(e.e10, c.e10, kRel, "e10");
  ExpectRelNear(e.e11, c.e11, kRel, "e11");
  ExpectRelNear(e.pmloss0_pa, c.pmloss0, kRel, "pmloss0");
  ExpectRelNear(e.pmloss2_pa_s2_m2, c.pmloss2, kRel, "pmloss2");
  EXPECT_EQ(e.displacement_m3, vd);
  EXPECT_EQ(e.stroke_m, s);
  EXPECT_EQ(e.lower_heating_value_j_kg, h);
  // 11 speeds * 10 torques used, 11 * 2 overrun rows skipped.
  EXPECT_EQ(fit->points_used, 110);
  EXPECT_EQ(fit->points_skipped, 22);
  // Exact data: residuals at rounding level.
  EXPECT_LT(fit->pme_rms_error_bar, 1e-9);
  EXPECT_LT(fit->pme_max_error_bar, 1e-8);
  EXPECT_LT(fit->fuel_rms_error_percent, 1e-7);
  EXPECT_LT(fit->fuel_max_error_percent, 1e-7);
  // Fuel error points: torque > 10 % of 900 = 90 N*m: 100..900, 9 per speed, 99 in all.
  EXPECT_EQ(fit->fuel_error_points, 99);
}

TEST(FitWillansTest, RecoversTheDefaultProfileFromItsOwnMap) {
  const EngineParameters p;
  const Coefficients c{p.e00, p.e01, p.e02, p.e10, p.e11, p.pmloss0_pa, p.pmloss2_pa_s2_m2};
  WillansFitOptions o;
  o.displacement_m3 = 7.0e-3;
  const StatusOr<WillansFitResult> fit = FitWillans(SyntheticMap(c, 7.0e-3, 0.125, 43.1e6), o);
  ASSERT_TRUE(fit.ok()) << fit.status().ToString();
  ExpectRelNear(fit->coefficients.e10, p.e10, 1e-8, "e10");
  ExpectRelNear(fit->coefficients.e11, p.e11, 1e-8, "e11");
  ExpectRelNear(fit->coefficients.pmloss2_pa_s2_m2, p.pmloss2_pa_s2_m2, 1e-8, "pmloss2");
}

TEST(FitWillansTest, VectoMapReproducesTheSpecCoefficients) {
  HEVSIZE_REQUIRE_SHARED_FILE(path, "engine/vecto_generic_6.9L_175kW_fuelmap.csv");
  const StatusOr<FuelMap> map = ReadFuelMapCsv(path);
  ASSERT_TRUE(map.ok()) << map.status().ToString();
  WillansFitOptions o;
  o.displacement_m3 = 6.871e-3;  // V_d = 6.871 L
  o.stroke_m = 0.125;
  o.lower_heating_value_j_kg = 43.1e6;
  const StatusOr<WillansFitResult> fit = FitWillans(*map, o);
  ASSERT_TRUE(fit.ok()) << fit.status().ToString();
  const EngineParameters& e = fit->coefficients;
  // Spec section 5, to 3 significant digits (relative 1e-3).
  constexpr double kRel = 1e-3;
  ExpectRelNear(e.e00, 0.2052, kRel, "e00");
  ExpectRelNear(e.e01, 0.07450, kRel, "e01");
  ExpectRelNear(e.e02, -0.004538, kRel, "e02");
  ExpectRelNear(e.e10, -2.508e-9, kRel, "e10");
  ExpectRelNear(e.e11, 2.128e-9, kRel, "e11");
  ExpectRelNear(e.pmloss0_pa, 48490, kRel, "pmloss0");
  ExpectRelNear(e.pmloss2_pa_s2_m2, 774.6, kRel, "pmloss2");
  // Spec: RMS error 0.23 bar on p_me, ~3 % on fuel (2.9 % RMS, 8.9 % max above 10 % load).
  EXPECT_NEAR(fit->pme_rms_error_bar, 0.23, 0.005);
  EXPECT_NEAR(fit->fuel_rms_error_percent, 2.9, 0.05);
  EXPECT_NEAR(fit->fuel_max_error_percent, 8.9, 0.05);
  // The file: 146 rows, of which 12 at negative torque.
  EXPECT_EQ(fit->points_used + fit->points_skipped, 146);
  EXPECT_EQ(fit->points_skipped, 12);
}

TEST(FitWillansTest, RejectsBadOptions) {
  const EngineParameters p;
  const FuelMap map = SyntheticMap({p.e00, p.e01, p.e02, p.e10, p.e11, p.pmloss0_pa, p.pmloss2_pa_s2_m2},
                                   7.0e-3, 0.125, 43.1e6);
  WillansFitOptions o;  // displacement 0: required
  StatusOr<WillansFitResult> fit = FitWillans(map, o);
  ASSERT_FALSE(fit.ok());
  EXPECT_THAT(fit.status().message(), HasSubstr("displacement"));
  o.displacement_m3 = 7e-3;
  o.stroke_m = -1;
  EXPECT_THAT(FitWillans(map, o).status().message(), HasSubstr("stroke"));
  o.stroke_m = 0.125;
  o.lower_heating_value_j_kg = std::nan("");
  EXPECT_THAT(FitWillans(map, o).status().message(), HasSubstr("lower heating value"));
}

TEST(FitWillansTest, RejectsADegenerateMap) {
  // One speed only: c_m is constant, so the c_m columns are proportional: rank < 7.
  FuelMap map;
  map.source = "one-speed.csv";
  const EngineParameters p;
  const Coefficients c{p.e00, p.e01, p.e02, p.e10, p.e11, p.pmloss0_pa, p.pmloss2_pa_s2_m2};
  for (double t = 0; t <= 900; t += 50) map.points.push_back({1400, t, SyntheticFuelGh(c, 7e-3, 0.125, 43.1e6, 1400, t)});
  WillansFitOptions o;
  o.displacement_m3 = 7e-3;
  const StatusOr<WillansFitResult> fit = FitWillans(map, o);
  ASSERT_FALSE(fit.ok());
  EXPECT_THAT(fit.status(), StatusIs(StatusCode::kInvalidArgument));
  EXPECT_THAT(fit.status().message(), HasSubstr("one-speed.csv"));
}

// ------------------------------------------------------------------ parsing

// Header plus 7 valid rows (lines 2-8); a bad line appended is line 9.
const char kGood[] =
    "engine speed [rpm],torque [Nm],fuel consumption [g/h]\n"
    "600,0,508\n"
    "600,100,1800\n"
    "1000,0,900\n"
    "1000,300,5000\n"
    "1400,0,1400\n"
    "1400,900,25000\n"
    "2000,500,18000\n";

TEST(ParseFuelMapCsvTest, ParsesValidText) {
  const StatusOr<FuelMap> map = ParseFuelMapCsv(std::string(kGood) + " 2200 , -30 ,0\r\n\n", "m.csv");
  ASSERT_TRUE(map.ok()) << map.status().ToString();
  EXPECT_EQ(map->source, "m.csv");
  ASSERT_EQ(map->points.size(), 8u);
  EXPECT_EQ(map->points[1].speed_rpm, 600);
  EXPECT_EQ(map->points[1].torque_nm, 100);
  EXPECT_EQ(map->points[1].fuel_g_h, 1800);
  EXPECT_EQ(map->points[7].speed_rpm, 2200);
  EXPECT_EQ(map->points[7].torque_nm, -30);
  EXPECT_EQ(map->points[7].fuel_g_h, 0);
}

void ExpectLineError(const std::string& bad_line, const std::string& problem) {
  const StatusOr<FuelMap> map = ParseFuelMapCsv(std::string(kGood) + bad_line + "\n", "dir/map.csv");
  ASSERT_FALSE(map.ok()) << bad_line;
  EXPECT_THAT(map.status(), StatusIs(StatusCode::kInvalidArgument));
  EXPECT_THAT(map.status().message(), StartsWith("dir/map.csv:9: ")) << bad_line;
  EXPECT_THAT(map.status().message(), HasSubstr(problem)) << bad_line;
}

TEST(ParseFuelMapCsvTest, ErrorsNameFileAndLine) {
  ExpectLineError("600,100", "expected 3 columns, found 2");
  ExpectLineError("600,100,1800,5", "expected 3 columns");
  ExpectLineError("600,abc,1800", "'abc' is not a number");
  ExpectLineError("600,,1800", "'' is not a number");
  ExpectLineError("600,100,nan", "not finite");
  ExpectLineError("600,100,inf", "not finite");
  ExpectLineError("600,100,-5", "fuel rate -5 g/h must be >= 0");
  ExpectLineError("0,100,1800", "speed 0 rpm must be > 0");
  ExpectLineError("-600,100,1800", "speed -600 rpm must be > 0");
}

TEST(ParseFuelMapCsvTest, TooFewPoints) {
  // Header + 6 rows with T >= 0 (+ one negative-torque row, which does not count).
  const std::string text =
      "h\n600,0,508\n600,100,1800\n1000,0,900\n1000,300,5000\n1400,0,1400\n1400,900,25000\n1400,-30,0\n";
  const StatusOr<FuelMap> map = ParseFuelMapCsv(text, "few.csv");
  ASSERT_FALSE(map.ok());
  EXPECT_THAT(map.status(), StatusIs(StatusCode::kInvalidArgument));
  EXPECT_THAT(map.status().message(), StartsWith("few.csv: 6 points"));
  EXPECT_THAT(map.status().message(), HasSubstr("at least 7"));
}

TEST(ReadFuelMapCsvTest, MissingFileIsNotFoundNamingThePath) {
  const std::string path = ::hevsize::testing::MakeTempDir() + "/absent.csv";
  const StatusOr<FuelMap> map = ReadFuelMapCsv(path);
  ASSERT_FALSE(map.ok());
  EXPECT_THAT(map.status(), StatusIs(StatusCode::kNotFound));
  EXPECT_THAT(map.status().message(), HasSubstr(path));
}

TEST(ReadFuelMapCsvTest, ReadsAFileAndReportsItsPathInErrors) {
  const std::string path = ::hevsize::testing::MakeTempDir() + "/bad.csv";
  {
    std::ofstream out(path);
    out << kGood << "600,100,oops\n";
  }
  const StatusOr<FuelMap> map = ReadFuelMapCsv(path);
  ASSERT_FALSE(map.ok());
  EXPECT_THAT(map.status().message(), StartsWith(path + ":9: "));
  {
    std::ofstream out(path);
    out << kGood;
  }
  const StatusOr<FuelMap> good = ReadFuelMapCsv(path);
  ASSERT_TRUE(good.ok()) << good.status().ToString();
  EXPECT_EQ(good->points.size(), 7u);
  EXPECT_EQ(good->source, path);
}

}  // namespace
}  // namespace hevsize::engine
