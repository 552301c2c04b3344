// Copyright 2026 The hevsize Authors.
//
// The normalized coordinates of a study's free design variables (model spec
// section 9): u in [0, 1]^d over the free variables of a StudySpec, in the
// canonical order, x_i = lower_i + u_f (upper_i - lower_i); the fixed
// variables keep their values. The study driver and the Pareto sweep both
// optimize in these coordinates.
//
// Immutable after construction; thread-safe.
#ifndef HEVSIZE_ENGINE_DESIGN_FREE_VARIABLES_H_
#define HEVSIZE_ENGINE_DESIGN_FREE_VARIABLES_H_

#include <array>
#include <vector>

#include "engine/design/study_spec.h"
#include "engine/powertrain/design_variables.h"

namespace hevsize::engine {

class FreeVariables {
 public:
  // The spec's free variables (copied; the spec need not outlive this).
  explicit FreeVariables(const StudySpec& spec);

  int size() const { return static_cast<int>(indices_.size()); }
  // Canonical indices (DesignVariableInfos()) of the free variables, in order.
  const std::vector<int>& indices() const { return indices_; }

  // The design at `u` (size() entries, each clamped to [0, 1]; u >= 1 gives
  // the upper bound exactly, not lower + 1 * span).
  DesignVariables DesignAt(const std::vector<double>& u) const;
  // The coordinates of `d`, clamped to [0, 1].
  std::vector<double> UOf(const DesignVariables& d) const;
  // Whether `d` lies in the study's space: every free variable inside its
  // bounds, every fixed one at its value (exactly).
  bool Contains(const DesignVariables& d) const;
  // The gradient in u of a function whose gradient in x is `grad_x`
  // (chain rule: grad_x[i] (upper_i - lower_i)).
  std::vector<double> GradientInU(const std::array<double, kNumDesignVariables>& grad_x) const;

 private:
  std::array<StudyVariable, kNumDesignVariables> variables_;
  std::vector<int> indices_;
};

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_DESIGN_FREE_VARIABLES_H_
