// Copyright 2026 The hevsize Authors.
//
// A portable, deterministic pseudo-random number generator for the design of
// experiments (engine/design/latin_hypercube.h) and for seeded test noise.
//
// Same seed -> same numbers on every machine, compiler and standard library:
// the generator is SplitMix64 (Steele, Lea & Flood, "Fast splittable
// pseudorandom number generators", OOPSLA 2014; the reference code is
// Vigna's splitmix64.c), and every derived quantity (uniform doubles, bounded
// integers, shuffles) is computed here from its 64-bit outputs with integer
// arithmetic or one exact scaling. Do not use std::*_distribution for anything
// that must be reproducible: their algorithms are unspecified, and libstdc++,
// libc++ and MSVC give different numbers for the same engine state.
//
// SplitMix64 passes BigCrush, has period 2^64 and a 64-bit state; it is meant
// for seeding and light simulation work, not for cryptography.
//
// Thread safety: a SplitMix64 is a small value; use one per thread.
#ifndef HEVSIZE_ENGINE_DESIGN_RANDOM_H_
#define HEVSIZE_ENGINE_DESIGN_RANDOM_H_

#include <cstdint>
#include <vector>

namespace hevsize::engine {

class SplitMix64 {
 public:
  // Any seed is valid, including 0.
  explicit SplitMix64(uint64_t seed) : state_(seed) {}

  // The next 64-bit output:
  //   x += 0x9e3779b97f4a7c15;
  //   z = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9;
  //   z = (z ^ (z >> 27)) * 0x94d049bb133111eb;
  //   return z ^ (z >> 31);
  // The first output for seed 0 is 0xe220a8397b1dcdaf.
  uint64_t Next() {
    uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }

  // Uniform on [0, 1) with 53 random bits: (Next() >> 11) * 2^-53. Exact (the
  // product is a representable double), hence identical everywhere. Consumes
  // one output.
  double Uniform01() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }

  // Uniform on {0, 1, ..., n-1}, exactly unbiased, by rejection: outputs below
  // 2^64 mod n are discarded (at most n/2^64 of them, i.e. practically never
  // for small n) and the rest are reduced mod n. Consumes one output, rarely
  // more. n >= 1 (HEVSIZE_CHECK); Below(1) is 0.
  uint64_t Below(uint64_t n);

 private:
  uint64_t state_;
};

// Fisher-Yates (Durstenfeld) shuffle: for i = size-1 down to 1, swap v[i]
// with v[Below(i + 1)]. Every permutation is equally likely; consumes
// size-1 outputs (rarely more), none for size <= 1.
void Shuffle(std::vector<int>& v, SplitMix64& rng);

}  // namespace hevsize::engine

#endif  // HEVSIZE_ENGINE_DESIGN_RANDOM_H_
