// Copyright 2026 The hevsize Authors.
//
// The 8 scaled design variables of the sizing problem (paper eq. 3.1 and 3.4;
// model spec section 7), their bounds, names and parsing.
//
//   mot_tor  motor torque scale        Mt = mot_tor * 600 N*m       [0.3, 2]
//   mot_spd  motor speed scale         Ms = mot_spd * 2400 rpm      [0.9, 2]
//   motorp   motor power scale         Mp = motorp * 94 kW          [0.5, 1.5]
//   vdscale  engine displacement scale Vd = vdscale * 7.0 L         [0.7, 1.5]
//   sscale   engine stroke scale       S  = sscale * 0.125 m        [0.9, 1.2]
//   bat_num  module-count scale        n  = bat_num * 25 (continuous) [0.5, 3]
//   bat_ah   capacity scale            C  = bat_ah * 60 Ah          [0.5, 3]
//   i0       final-drive ratio (unscaled)                           [2, 8]
//
// The names are the keys of `--design k=v,...` and of every JSON document.
#ifndef HEVSIZE_ENGINE_POWERTRAIN_DESIGN_VARIABLES_H_
#define HEVSIZE_ENGINE_POWERTRAIN_DESIGN_VARIABLES_H_

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "engine/common/status.h"

namespace hevsize::engine {

inline constexpr int kNumDesignVariables = 8;

struct DesignVariables {
  double mot_tor = 1.0;
  double mot_spd = 1.0;
  double motorp = 1.0;
  double vdscale = 1.0;
  double sscale = 1.0;
  double bat_num = 1.0;
  double bat_ah = 1.0;
  double i0 = 4.769;

  // In the order of DesignVariableInfos().
  std::array<double, kNumDesignVariables> ToArray() const;
  static DesignVariables FromArray(const std::array<double, kNumDesignVariables>& v);

  friend bool operator==(const DesignVariables&, const DesignVariables&) = default;
};

// The exact bits of the 8 values in canonical order, -0 read as 0: a key under
// which two designs are the same exactly when their values are (the studies'
// memos, the Pareto sweep's record). Designs are validated: no NaN.
using DesignBits = std::array<std::uint64_t, kNumDesignVariables>;
DesignBits BitsOf(const DesignVariables& d);

struct DesignVariableInfo {
  const char* name;         // "mot_tor"
  const char* description;  // "motor torque scale (Mt = mot_tor * 600 N*m)"
  double lower;             // Bound of the model spec.
  double upper;
  double baseline;
};

// The 8 variables in canonical order: mot_tor, mot_spd, motorp, vdscale,
// sscale, bat_num, bat_ah, i0.
const std::array<DesignVariableInfo, kNumDesignVariables>& DesignVariableInfos();

// Index of a variable by name, or -1.
int DesignVariableIndex(std::string_view name);

// The 8 names in canonical order joined by `separator`: "mot_tor, mot_spd,
// motorp, vdscale, sscale, bat_num, bat_ah, i0" (the list of every message
// and help text that names them all).
std::string DesignVariableNames(std::string_view separator = ", ");

// The baseline truck (all scales 1, i0 = 4.769).
inline DesignVariables BaselineDesign() { return DesignVariables{}; }

// The paper's Table 3 optimum: bat_ah 0.5, bat_num 1.26, i0 3.3, mot_tor 1.63,
// motorp 0.883, Vdscale 1.05, others 1.
DesignVariables PaperOptimumDesign();

// OK when every variable is finite and inside its bounds; otherwise
// INVALID_ARGUMENT naming the first offending variable and its bound, e.g.
// "bat_ah = 4 is outside its bounds [0.5, 3]".
Status ValidateDesign(const DesignVariables& d);

// Parses "k=v,k=v" (whitespace allowed around tokens) on top of `base`.
// Unknown keys, repeated keys, malformed or non-finite numbers are errors that
// name the token. Bounds are checked as by ValidateDesign.
StatusOr<DesignVariables> ParseDesignOverrides(std::string_view text,
                                               const DesignVariables& base = BaselineDesign());

// A design as the command-line tools take it: "baseline" (BaselineDesign),
// "paper-optimum" (PaperOptimumDesign), or "k=v,..." over the baseline
// (ParseDesignOverrides; errors name the token or the bound).
StatusOr<DesignVariables> ParseDesignArgument(std::string_view text);

// "mot_tor=1,mot_spd=1,..." with shortest round-trip numbers.
std::string FormatDesign(const DesignVariables& d);

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_POWERTRAIN_DESIGN_VARIABLES_H_
