// Copyright 2026 The hevsize Authors.
//
// libFuzzer target fuzz_spec_json_libfuzzer: the bytes are StudySpec
// proto3 JSON for api::StudySpecFromJsonText, then StudySpecFromProto
// (tests/fuzz/fuzz_checks.h). Seed corpus: tests/fuzz/corpus/fuzz_spec_json/
// (deploy/default_study.json and small variations).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "tests/fuzz/fuzz_checks.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  hevsize::fuzz::QuietProtobuf();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  hevsize::fuzz::CheckSpecJson(std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
