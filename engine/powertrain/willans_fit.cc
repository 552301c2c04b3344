// Copyright 2026 The hevsize Authors.
#include "engine/powertrain/willans_fit.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include <Eigen/Dense>

#include "engine/common/format.h"
#include "engine/powertrain/willans_engine.h"

namespace hevsize::engine {
namespace {

constexpr double kPaPerBar = 1e5;

std::string_view TrimView(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

}  // namespace

StatusOr<FuelMap> ParseFuelMapCsv(std::string_view text, std::string_view source) {
  FuelMap map;
  map.source = std::string(source);
  const std::string where(source);
  int line_no = 0;
  size_t pos = 0;
  while (pos <= text.size()) {
    const size_t end = std::min(text.find('\n', pos), text.size());
    const std::string_view line = TrimView(text.substr(pos, end - pos));
    pos = end + 1;
    ++line_no;
    if (line_no == 1) continue;  // header
    if (line.empty()) continue;
    double v[3];
    int n = 0;
    size_t start = 0;
    while (true) {
      const size_t comma = line.find(',', start);
      const std::string_view tok = TrimView(line.substr(start, comma == std::string_view::npos ? line.npos : comma - start));
      if (n >= 3) {
        return InvalidArgumentError(where + ":" + std::to_string(line_no) +
                                    ": expected 3 columns (speed_rpm,torque_nm,fuel_g_per_h), found more");
      }
      const auto r = std::from_chars(tok.data(), tok.data() + tok.size(), v[n]);
      if (tok.empty() || r.ec != std::errc() || r.ptr != tok.data() + tok.size()) {
        return InvalidArgumentError(where + ":" + std::to_string(line_no) + ": '" + std::string(tok) +
                                    "' is not a number");
      }
      if (!std::isfinite(v[n])) {
        return InvalidArgumentError(where + ":" + std::to_string(line_no) + ": value '" + std::string(tok) +
                                    "' is not finite");
      }
      ++n;
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
    if (n != 3) {
      return InvalidArgumentError(where + ":" + std::to_string(line_no) + ": expected 3 columns, found " +
                                  std::to_string(n));
    }
    if (!(v[0] > 0)) {
      return InvalidArgumentError(where + ":" + std::to_string(line_no) + ": speed " + ShortestDouble(v[0]) +
                                  " rpm must be > 0");
    }
    if (v[2] < 0) {
      return InvalidArgumentError(where + ":" + std::to_string(line_no) + ": fuel rate " + ShortestDouble(v[2]) +
                                  " g/h must be >= 0");
    }
    map.points.push_back({v[0], v[1], v[2]});
  }
  const auto usable = std::count_if(map.points.begin(), map.points.end(),
                                    [](const FuelMapPoint& p) { return p.torque_nm >= 0; });
  if (usable < 7) {
    return InvalidArgumentError(where + ": " + std::to_string(usable) +
                                " points with torque >= 0; the 7-coefficient fit needs at least 7");
  }
  return map;
}

StatusOr<FuelMap> ReadFuelMapCsv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError(path + ": cannot open the fuel map");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ParseFuelMapCsv(ss.str(), path);
}

StatusOr<WillansFitResult> FitWillans(const FuelMap& map, const WillansFitOptions& o) {
  if (!(o.displacement_m3 > 0) || !std::isfinite(o.displacement_m3)) {
    return InvalidArgumentError("displacement = " + ShortestDouble(o.displacement_m3) + " m^3 must be > 0");
  }
  if (!(o.stroke_m > 0) || !std::isfinite(o.stroke_m)) {
    return InvalidArgumentError("stroke = " + ShortestDouble(o.stroke_m) + " m must be > 0");
  }
  if (!(o.lower_heating_value_j_kg > 0) || !std::isfinite(o.lower_heating_value_j_kg)) {
    return InvalidArgumentError("lower heating value must be > 0");
  }
  std::vector<FuelMapPoint> pts;
  for (const FuelMapPoint& p : map.points) {
    if (p.torque_nm >= 0) pts.push_back(p);
  }
  const int n = static_cast<int>(pts.size());
  if (n < 7) return InvalidArgumentError(map.source + ": fewer than 7 points with torque >= 0");

  Eigen::MatrixXd a(n, 7);
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i) {
    const double w = pts[i].speed_rpm * kRpmToRadPerS;
    const double cm = o.stroke_m * w / kPi;
    const double pme = 4 * kPi * pts[i].torque_nm / o.displacement_m3 / kPaPerBar;
    const double mdot = pts[i].fuel_g_h / 3.6e6;  // kg/s
    const double pma = 4 * kPi * o.lower_heating_value_j_kg * mdot / (o.displacement_m3 * w) / kPaPerBar;
    a.row(i) << pma, cm * pma, cm * cm * pma, -pma * pma, -cm * pma * pma, -1.0, -cm * cm;
    b(i) = pme;
  }
  const Eigen::VectorXd scale = a.colwise().norm().transpose();
  for (int j = 0; j < 7; ++j) {
    if (!(scale(j) > 0)) return InvalidArgumentError(map.source + ": the map does not determine coefficient " + std::to_string(j));
  }
  const Eigen::MatrixXd as = a * scale.cwiseInverse().asDiagonal();
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(as);
  if (qr.rank() < 7) {
    return InvalidArgumentError(map.source + ": the map points are degenerate (rank " +
                                std::to_string(qr.rank()) + " < 7); give more speeds and loads");
  }
  const Eigen::VectorXd x = qr.solve(b).cwiseQuotient(scale);

  WillansFitResult r;
  EngineParameters& e = r.coefficients;
  e.displacement_m3 = o.displacement_m3;
  e.stroke_m = o.stroke_m;
  e.lower_heating_value_j_kg = o.lower_heating_value_j_kg;
  e.e00 = x(0);
  e.e01 = x(1);
  e.e02 = x(2);
  e.e10 = x(3) / kPaPerBar;
  e.e11 = x(4) / kPaPerBar;
  e.pmloss0_pa = x(5) * kPaPerBar;
  e.pmloss2_pa_s2_m2 = x(6) * kPaPerBar;
  r.points_used = n;
  r.points_skipped = static_cast<int>(map.points.size()) - n;

  const Eigen::VectorXd resid = a * x - b;
  r.pme_rms_error_bar = std::sqrt(resid.squaredNorm() / n);
  r.pme_max_error_bar = resid.cwiseAbs().maxCoeff();

  // Fuel rate predicted by the fitted engine (eq. 2.4 inverted) vs the map.
  double max_torque = 0;
  for (const FuelMapPoint& p : pts) max_torque = std::max(max_torque, p.torque_nm);
  const WillansEngine engine(e, 1.0, 1.0);
  double sum_abs2 = 0, sum_rel2 = 0;
  for (const FuelMapPoint& p : pts) {
    if (p.torque_nm <= o.fuel_error_min_load * max_torque || p.fuel_g_h <= 0) continue;
    const double model = engine.FuelRate(p.torque_nm, p.speed_rpm * kRpmToRadPerS) * 3.6e6;
    const double err = model - p.fuel_g_h;
    const double rel = 100 * err / p.fuel_g_h;
    sum_abs2 += err * err;
    sum_rel2 += rel * rel;
    r.fuel_max_error_g_h = std::max(r.fuel_max_error_g_h, std::abs(err));
    r.fuel_max_error_percent = std::max(r.fuel_max_error_percent, std::abs(rel));
    ++r.fuel_error_points;
  }
  if (r.fuel_error_points > 0) {
    r.fuel_rms_error_g_h = std::sqrt(sum_abs2 / r.fuel_error_points);
    r.fuel_rms_error_percent = std::sqrt(sum_rel2 / r.fuel_error_points);
  }
  return r;
}

}  // namespace hevsize::engine
