// Copyright 2026 The hevsize Authors.
#include "engine/design/random.h"

#include <utility>

#include "engine/common/check.h"

namespace hevsize::engine {

uint64_t SplitMix64::Below(uint64_t n) {
  HEVSIZE_CHECK(n >= 1) << "SplitMix64::Below(0)";
  // 2^64 mod n, computed in 64-bit unsigned arithmetic: (2^64 - n) mod n.
  const uint64_t threshold = (0 - n) % n;
  // [threshold, 2^64) holds 2^64 - (2^64 mod n) values, a multiple of n, so
  // r % n is uniform on it.
  for (;;) {
    const uint64_t r = Next();
    if (r >= threshold) return r % n;
  }
}

void Shuffle(std::vector<int>& v, SplitMix64& rng) {
  for (size_t i = v.size(); i > 1; --i) {
    const size_t j = static_cast<size_t>(rng.Below(static_cast<uint64_t>(i)));
    std::swap(v[i - 1], v[j]);
  }
}

}  // namespace hevsize::engine
