// Copyright 2026 The hevsize Authors.
//
// The engine-form JSON of a StudySpec that schema 1 of the server's store
// wrote (the studies' spec_json column). Only the migration reads it:
// UpgradeLegacySpecJson (study_record.h) turns such a row into the
// serialized hevsize.v1.StudySpec of schema 2, and ReadStoredSpec reads a row
// the upgrade left as it was. Nothing writes it but LegacySpecToJson, kept
// for the reader's round-trip tests and schema-1 fixtures. The form lacks
// what came after schema 1 (objective, cost, kind, pareto, min_span_cells):
// a schema-1 spec has their defaults.
//
//   {
//     "name": "my-study",
//     "cycles": [{"cycle": "builtin", "weight": 1}],
//     "variables": {"bat_ah": {"free": true, "lower": 0.5, "upper": 3, "value": 1},
//                   "sscale": {"free": false, "value": 1}, ...},
//     "constraints": {"doh_max": 0.4, "top_speed_min_mph": 50,
//                     "accel_0_50mph_max_s": 45, "grade_6mph_min_percent": 20},
//     "doe": {"size": 0, "seed": 1, "lhs_iterations": 2000, "phi_p": 50},
//     "optimizer": {"method": "slsqp", "max_iterations": 30, "max_evaluations": 400,
//                   "xtol": 0.001, "ftol": 1e-05, "fd_step": 0.05,
//                   "differences": "central", "penalty": 10},
//     "dp": {"soc_step": 0.0025, "torque_controls": 11, "shift_penalty_g": 0.5,
//            "threads": 1, "boundary": "level-set"}
//   }
//
// Every key is optional (a missing one keeps the engine's default); unknown
// keys are errors. Pure functions; thread-safe.
#ifndef HEVSIZE_SERVER_STUDY_LEGACY_SPEC_JSON_H_
#define HEVSIZE_SERVER_STUDY_LEGACY_SPEC_JSON_H_

#include <string_view>

#include "engine/common/json.h"
#include "engine/common/status.h"
#include "engine/design/study_spec.h"

namespace hevsize::server {

// The spec in the schema-1 form; a non-finite number (only in an invalid
// spec) is written as null, which the reader refuses.
Json LegacySpecToJson(const engine::StudySpec& spec);

// Unknown keys, wrong types and non-integral integers are INVALID_ARGUMENT
// naming the JSON path ("study.doe.sise: unknown key (allowed: ...)"); the
// result is validated by engine::ValidateStudySpec (its messages name the
// proto paths: "spec.doe_size = 1 must be ...").
StatusOr<engine::StudySpec> LegacySpecFromJson(const Json& json);
// ParseJson of `text` (errors name `source`), then LegacySpecFromJson.
StatusOr<engine::StudySpec> ParseLegacySpecJson(std::string_view text, std::string_view source);

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_STUDY_LEGACY_SPEC_JSON_H_
