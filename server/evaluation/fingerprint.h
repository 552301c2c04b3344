// Copyright 2026 The hevsize Authors.
//
// Cache keys. An evaluation's key is a SHA-256 over the model fingerprint
// (model profile and version, every parameter table, the cycles' contents and
// weights, the DP options that change results) and the canonical bits of the
// 8 variables (-0.0 -> 0; NaN and Inf never get here, convert.h rejects
// them). A new model, cycle or grid never answers with old rows.
#ifndef HEVSIZE_SERVER_EVALUATION_FINGERPRINT_H_
#define HEVSIZE_SERVER_EVALUATION_FINGERPRINT_H_

#include <string>
#include <vector>

#include "engine/design/evaluator.h"
#include "engine/dp/dp_options.h"
#include "engine/powertrain/design_variables.h"
#include "engine/powertrain/model_parameters.h"

namespace hevsize::server {

// The canonical text that is hashed (exposed for tests and the models table):
// a header line, then one "name=value" line per field that VisitFields
// (engine/powertrain/model_parameters.h, engine/dp/dp_options.h) yields with
// FieldCheck::dp_input / DpOptionRange::affects_result, in its order (DP
// options as "dp.<field>"), then one line per cycle. A new field therefore
// enters the fingerprint by being visited; the text of the existing fields
// is unchanged byte for byte (tests/server/evaluation/fingerprint_test.cc goldens).
std::string ModelFingerprintText(const engine::ModelParameters& params,
                                 const std::vector<engine::WeightedCycle>& cycles, const engine::DpOptions& dp);
// The DP options' lines of ModelFingerprintText: "dp.<field>=<value>\n" for
// every field that changes results (not threads), in VisitFields order. The
// study manager's context memo key uses it too, so that both name the same
// options.
std::string DpOptionsFingerprintText(const engine::DpOptions& dp);
// SHA-256 hex of ModelFingerprintText. DpOptions::threads is not part of it
// (results do not depend on it); performance bounds are not either (the DP
// result does not depend on them).
std::string ModelFingerprint(const engine::ModelParameters& params, const std::vector<engine::WeightedCycle>& cycles,
                             const engine::DpOptions& dp);
// Key of the DP evaluation of `design` under `fingerprint`.
std::string EvaluationKey(const std::string& fingerprint, const engine::DesignVariables& design);
// Key of a study record whose design failed the performance constraints
// (depends on the bounds too).
std::string PerformanceRecordKey(const std::string& fingerprint, const engine::PerformanceBounds& bounds,
                                 const engine::DesignVariables& design);

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_EVALUATION_FINGERPRINT_H_
