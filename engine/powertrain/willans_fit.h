// Copyright 2026 The hevsize Authors.
//
// Identification of the seven Willans coefficients (paper section 2.2 (1),
// "parameter identification"; model spec section 5) from a measured fuel map.
//
// With the definitions of eq. 2.1 every map point (omega, T_e, mdot_f) gives
// p_me, p_ma and c_m, and eq. 2.4 is linear in the coefficients:
//
//   p_me = e00*p_ma + e01*c_m*p_ma + e02*c_m^2*p_ma
//          - e10*p_ma^2 - e11*c_m*p_ma^2 - p_mloss0 - p_mloss2*c_m^2
//
// which is solved by linear least squares (Eigen, column-scaled, column-pivoted
// QR) over the points with T_e >= 0 (overrun points with fuel cut carry no
// information about combustion and are skipped). Pressures are formed in bar
// internally for conditioning; the result is returned in SI.
//
// Map file format (CSV, like ../shared/engine/vecto_generic_6.9L_175kW_fuelmap.csv):
// one header line, then rows "speed_rpm,torque_nm,fuel_g_per_h".
#ifndef HEVSIZE_ENGINE_POWERTRAIN_WILLANS_FIT_H_
#define HEVSIZE_ENGINE_POWERTRAIN_WILLANS_FIT_H_

#include <string>
#include <string_view>
#include <vector>

#include "engine/common/status.h"
#include "engine/powertrain/model_parameters.h"

namespace hevsize::engine {

struct FuelMapPoint {
  double speed_rpm = 0;
  double torque_nm = 0;
  double fuel_g_h = 0;
};

struct FuelMap {
  std::string source;
  std::vector<FuelMapPoint> points;
};

// Parses the CSV text; INVALID_ARGUMENT "<source>:<line>: <problem>" on a wrong
// column count, a non-numeric or non-finite value, a speed <= 0 or a negative
// fuel rate; fewer than 7 usable points is an error too.
StatusOr<FuelMap> ParseFuelMapCsv(std::string_view text, std::string_view source);
StatusOr<FuelMap> ReadFuelMapCsv(const std::string& path);

struct WillansFitOptions {
  double displacement_m3 = 0;          // The map engine's V_d; required (> 0).
  double stroke_m = 0.125;             // Its stroke S.
  double lower_heating_value_j_kg = 43.1e6;
  // Points with T_e at or below this share of the map's largest torque are
  // left out of the fuel-rate error figures (not of the fit): at light load
  // the relative error of any Willans fit blows up and says little.
  double fuel_error_min_load = 0.10;
};

struct WillansFitResult {
  // e00, e01, e02, e10, e11, pmloss0_pa, pmloss2_pa_s2_m2 (SI), written into a
  // copy of the default EngineParameters with displacement and stroke set.
  EngineParameters coefficients;
  int points_used = 0;
  int points_skipped = 0;            // T_e < 0 rows
  double pme_rms_error_bar = 0;      // fit residual on p_me
  double pme_max_error_bar = 0;
  double fuel_rms_error_g_h = 0;     // model fuel vs map fuel, points above min load
  double fuel_max_error_g_h = 0;
  double fuel_rms_error_percent = 0;
  double fuel_max_error_percent = 0;
  int fuel_error_points = 0;
};

StatusOr<WillansFitResult> FitWillans(const FuelMap& map, const WillansFitOptions& options);

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_POWERTRAIN_WILLANS_FIT_H_
