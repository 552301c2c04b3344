// Copyright 2026 The hevsize Authors.
//
// libFuzzer target fuzz_cycle_csv_libfuzzer: the bytes are cycle CSV text
// for engine::ParseCycleCsv (tests/fuzz/fuzz_checks.h). Seed corpus:
// tests/fuzz/corpus/fuzz_cycle_csv/ (small synthetic cycles).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "tests/fuzz/fuzz_checks.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  hevsize::fuzz::CheckDisplay(bytes);
  hevsize::fuzz::CheckCycleCsv(bytes);
  return 0;
}
