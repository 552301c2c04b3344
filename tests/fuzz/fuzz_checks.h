// Copyright 2026 The hevsize Authors.
//
// The invariants of the fuzz targets, shared by the libFuzzer targets
// (cycle_csv_fuzz.cc, spec_json_fuzz.cc, proto_convert_fuzz.cc) and the
// seeded random-message driver that CTest runs (convert_fuzz.cc): no input
// may crash, throw, or come out "valid" with a value the engine must never
// see. A broken invariant aborts with a message naming it. See
// docs/design/testing.md (fuzzing) for the targets, their corpora and how
// long CI runs them.
#ifndef HEVSIZE_TESTS_FUZZ_FUZZ_CHECKS_H_
#define HEVSIZE_TESTS_FUZZ_FUZZ_CHECKS_H_

#include <cstdint>
#include <string_view>

namespace hevsize::fuzz {

// Inputs the seam accepted (the seeded driver prints them: the fuzzing
// reaches past the first check).
struct Accepted {
  std::int64_t designs = 0, specs = 0, cycles = 0;
};
Accepted& accepted();

// Any bytes: DisplayString of them is printable text.
void CheckDisplay(std::string_view bytes);
// Cycle CSV text -> engine::ParseCycleCsv.
void CheckCycleCsv(std::string_view csv);
// StudySpec proto3 JSON -> api::StudySpecFromJsonText, StudySpecFromProto.
void CheckSpecJson(std::string_view json);
// Serialized bytes parsed as an EvaluateDesignRequest (-> DesignFromProto,
// DpOptionsFromProto, CyclesFromProto, ModelFromProto, CostFromProto) and as
// a SubmitStudyRequest (-> StudySpecFromProto, ModelFromProto, CyclesFromProto).
void CheckEvaluateDesignRequest(std::string_view bytes);
void CheckSubmitStudyRequest(std::string_view bytes);

// The seeded drivers' common flags: --seed N, --runs N, --max-seconds S.
struct SeededRun {
  std::uint64_t seed = 1;
  std::int64_t runs = 0;  // the driver's default
  double max_seconds = 20;
};
// Takes `flag` with its `value` into `run` when it is one of those flags;
// false for any other flag (the driver's own, or a usage error).
bool TakeSeededFlag(std::string_view flag, const char* value, SeededRun* run);

// Silences protobuf's log of invalid UTF-8 strings (not news here).
void QuietProtobuf();

// A broken invariant: prints "fuzz: invariant broken: <what>" and aborts
// (libFuzzer and the seeded drivers keep the input).
[[noreturn]] void Broken(const char* what);

}  // namespace hevsize::fuzz

// Aborts through Broken, naming the condition, when `cond` is false.
#define HEVSIZE_FUZZ_CHECK(cond)                          \
  do {                                                    \
    if (!(cond)) ::hevsize::fuzz::Broken(#cond);          \
  } while (false)

#endif  // HEVSIZE_TESTS_FUZZ_FUZZ_CHECKS_H_
