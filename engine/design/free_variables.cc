// Copyright 2026 The hevsize Authors.
#include "engine/design/free_variables.h"

#include <algorithm>

namespace hevsize::engine {

FreeVariables::FreeVariables(const StudySpec& spec) : variables_(spec.variables) {
  for (int i = 0; i < kNumDesignVariables; ++i) {
    if (variables_[i].free) indices_.push_back(i);
  }
}

DesignVariables FreeVariables::DesignAt(const std::vector<double>& u) const {
  std::array<double, kNumDesignVariables> x;
  for (int i = 0; i < kNumDesignVariables; ++i) x[i] = variables_[i].value;
  for (size_t f = 0; f < indices_.size(); ++f) {
    const StudyVariable& v = variables_[indices_[f]];
    const double uu = std::clamp(u[f], 0.0, 1.0);
    x[indices_[f]] = uu >= 1 ? v.upper : v.lower + uu * (v.upper - v.lower);
  }
  return DesignVariables::FromArray(x);
}

std::vector<double> FreeVariables::UOf(const DesignVariables& d) const {
  const auto x = d.ToArray();
  std::vector<double> u(indices_.size());
  for (size_t f = 0; f < indices_.size(); ++f) {
    const StudyVariable& v = variables_[indices_[f]];
    u[f] = std::clamp((x[indices_[f]] - v.lower) / (v.upper - v.lower), 0.0, 1.0);
  }
  return u;
}

bool FreeVariables::Contains(const DesignVariables& d) const {
  const auto x = d.ToArray();
  for (int i = 0; i < kNumDesignVariables; ++i) {
    const StudyVariable& v = variables_[i];
    if (std::find(indices_.begin(), indices_.end(), i) != indices_.end()) {
      if (!(x[i] >= v.lower && x[i] <= v.upper)) return false;
    } else if (x[i] != v.value) {
      return false;
    }
  }
  return true;
}

std::vector<double> FreeVariables::GradientInU(const std::array<double, kNumDesignVariables>& grad_x) const {
  std::vector<double> g(indices_.size());
  for (size_t f = 0; f < indices_.size(); ++f) {
    const StudyVariable& v = variables_[indices_[f]];
    g[f] = grad_x[indices_[f]] * (v.upper - v.lower);
  }
  return g;
}

}  // namespace hevsize::engine
