// Copyright 2026 The hevsize Authors.
//
// libFuzzer target fuzz_proto_convert_libfuzzer: the bytes, parsed as an
// EvaluateDesignRequest and as a SubmitStudyRequest, through the proto ->
// engine conversion (api/convert.h; tests/fuzz/fuzz_checks.h). Seed corpus:
// tests/fuzz/corpus/fuzz_proto_convert/, serialized requests written by
// `fuzz_convert --write-proto-corpus DIR`.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "tests/fuzz/fuzz_checks.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  hevsize::fuzz::QuietProtobuf();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  hevsize::fuzz::CheckEvaluateDesignRequest(bytes);
  hevsize::fuzz::CheckSubmitStudyRequest(bytes);
  return 0;
}
