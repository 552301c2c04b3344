// Copyright 2026 The hevsize Authors.
//
// SplitMix64 and Shuffle (engine/design/random.h): the outputs match the
// reference SplitMix64 bit for bit (so designs are identical on every
// machine), Uniform01 and Below are exact functions of those outputs, Below is
// in range and uniform, and Shuffle returns a permutation.
#include "engine/design/random.h"

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

#include <gtest/gtest.h>

namespace hevsize::engine {
namespace {

// Reference values of the standard SplitMix64 (Vigna's splitmix64.c),
// computed independently with Python's arbitrary-precision integers:
//   x += 0x9e3779b97f4a7c15; z = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9;
//   z = (z ^ (z >> 27)) * 0x94d049bb133111eb; return z ^ (z >> 31)   (mod 2^64)
TEST(SplitMix64Test, ReferenceOutputsSeed0) {
  SplitMix64 rng(0);
  EXPECT_EQ(rng.Next(), 0xe220a8397b1dcdafULL);
  EXPECT_EQ(rng.Next(), 0x6e789e6aa1b965f4ULL);
  EXPECT_EQ(rng.Next(), 0x06c45d188009454fULL);
  EXPECT_EQ(rng.Next(), 0xf88bb8a8724c81ecULL);
}

TEST(SplitMix64Test, ReferenceOutputsSeed1) {
  SplitMix64 rng(1);
  EXPECT_EQ(rng.Next(), 0x910a2dec89025cc1ULL);
  EXPECT_EQ(rng.Next(), 0xbeeb8da1658eec67ULL);
  EXPECT_EQ(rng.Next(), 0xf893a2eefb32555eULL);
  EXPECT_EQ(rng.Next(), 0x71c18690ee42c90bULL);
}

TEST(SplitMix64Test, SameSeedSameStream) {
  SplitMix64 a(12345), b(12345), c(12346);
  bool all_equal_to_c = true;
  for (int k = 0; k < 100; ++k) {
    const uint64_t va = a.Next();
    EXPECT_EQ(va, b.Next());
    all_equal_to_c = all_equal_to_c && va == c.Next();
  }
  EXPECT_FALSE(all_equal_to_c);
}

TEST(SplitMix64Test, Uniform01IsTheTop53BitsScaled) {
  // (0xe220a8397b1dcdaf >> 11) * 2^-53 = 0.8833108082136426 (exact in double).
  SplitMix64 rng(0);
  EXPECT_EQ(rng.Uniform01(), 0.8833108082136426);
  SplitMix64 ref(0);
  ref.Next();
  for (int k = 0; k < 1000; ++k) {
    const uint64_t bits = ref.Next() >> 11;
    const double u = rng.Uniform01();
    EXPECT_EQ(u, static_cast<double>(bits) / 9007199254740992.0);  // 2^53
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
  }
}

TEST(SplitMix64Test, BelowReference) {
  // 2^64 mod 10 = 6, so outputs >= 6 (all of these) are reduced mod 10:
  // 0xe220a8397b1dcdaf mod 10 = 5, then 0, 9, 4, 7, 0, 3, 0 (Python).
  SplitMix64 rng(0);
  const std::vector<uint64_t> expected = {5, 0, 9, 4, 7, 0, 3, 0};
  for (uint64_t e : expected) EXPECT_EQ(rng.Below(10), e);
  SplitMix64 one(7);
  for (int k = 0; k < 10; ++k) EXPECT_EQ(one.Below(1), 0u);
}

TEST(SplitMix64Test, BelowInRangeForAwkwardBounds) {
  // n = 2^63 + 1 rejects almost half of the outputs (2^64 mod n = 2^63 - 1):
  // the worst case of the rejection loop.
  SplitMix64 rng(3);
  for (uint64_t n : {uint64_t{2}, uint64_t{3}, uint64_t{7}, uint64_t{1} << 32, (uint64_t{1} << 63) + 1,
                     ~uint64_t{0}}) {
    for (int k = 0; k < 2000; ++k) EXPECT_LT(rng.Below(n), n) << n;
  }
}

TEST(SplitMix64Test, BelowIsRoughlyUniform) {
  // Chi-square of 1e5 draws of Below(10) against 1e4 expected per bin:
  // 9 degrees of freedom, P(chi2_9 > 27.88) = 0.001. The seed is fixed, so the
  // test is deterministic; the bound documents how far from uniform it may be.
  SplitMix64 rng(2026);
  constexpr int kDraws = 100000;
  std::vector<int> count(10, 0);
  for (int k = 0; k < kDraws; ++k) ++count[rng.Below(10)];
  double chi2 = 0;
  for (int c : count) {
    const double diff = c - kDraws / 10.0;
    chi2 += diff * diff / (kDraws / 10.0);
  }
  EXPECT_LT(chi2, 27.88);
  RecordProperty("below10_chi2", std::to_string(chi2));
}

TEST(ShuffleTest, ReferencePermutation) {
  // Seed 0, {0,1,2,3,4}: j = Below(5) = 0, Below(4) = 0, Below(3) = 1,
  // Below(2) = 0 (Python), so the swaps (4,0), (3,0), (2,1), (1,0) give
  // [4,1,2,3,0] -> [3,1,2,4,0] -> [3,2,1,4,0] -> [2,3,1,4,0].
  SplitMix64 rng(0);
  std::vector<int> v = {0, 1, 2, 3, 4};
  Shuffle(v, rng);
  EXPECT_EQ(v, (std::vector<int>{2, 3, 1, 4, 0}));
}

TEST(ShuffleTest, IsAPermutation) {
  SplitMix64 rng(99);
  for (int n : {0, 1, 2, 3, 10, 257}) {
    std::vector<int> v(n);
    std::iota(v.begin(), v.end(), 0);
    for (int round = 0; round < 5; ++round) {
      Shuffle(v, rng);
      std::vector<int> sorted = v;
      std::sort(sorted.begin(), sorted.end());
      for (int i = 0; i < n; ++i) ASSERT_EQ(sorted[i], i) << "n = " << n;
    }
  }
}

TEST(ShuffleTest, AllPermutationsOfThreeAppear) {
  // 6000 shuffles of {0,1,2}: each of the 6 orders is expected 1000 times;
  // for a fair shuffle a count outside [850, 1150] has probability < 1e-6.
  SplitMix64 rng(5);
  std::vector<int> count(6, 0);
  for (int k = 0; k < 6000; ++k) {
    std::vector<int> v = {0, 1, 2};
    Shuffle(v, rng);
    int index = 0;
    const std::vector<std::vector<int>> orders = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    while (orders[index] != v) ++index;
    ++count[index];
  }
  for (int c : count) {
    EXPECT_GT(c, 850);
    EXPECT_LT(c, 1150);
  }
}

}  // namespace
}  // namespace hevsize::engine
