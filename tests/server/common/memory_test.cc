// Copyright 2026 The hevsize Authors.
//
// ReleaseFreedMemory (server/common/memory.h): the freed blocks of a
// fragmented heap come back to the system; live ones stay.
#include "server/common/memory.h"

#include <cstring>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

namespace hevsize::server {
namespace {

TEST(ResidentBytes, IsPositiveAndGrowsWithTouchedMemory) {
  const std::int64_t before = ResidentBytes();
  ASSERT_GT(before, 0);
  // 64 MiB touched: the resident set grows by at least half of it.
  std::vector<char> block(64 << 20);
  std::memset(block.data(), 1, block.size());
  EXPECT_GT(ResidentBytes() - before, 32 << 20);
}

#if defined(__GLIBC__)
TEST(ReleaseFreedMemory, ReturnsTheFreedPagesOfAFragmentedHeap) {
  // 160 MiB in 40 960 blocks of 4 KiB (below the mmap threshold: they live
  // in the arena), every 64th kept: freeing the others leaves 157.5 MiB of
  // free pages between live blocks, which free() itself cannot return (no
  // free space at the top of the heap).
  constexpr int kBlocks = 40960;
  constexpr std::size_t kBytes = 4096;
  std::vector<std::unique_ptr<char[]>> blocks(kBlocks);
  for (auto& b : blocks) {
    b.reset(new char[kBytes]);
    std::memset(b.get(), 7, kBytes);
  }
  for (int i = 0; i < kBlocks; ++i) {
    if (i % 64 != 63) blocks[i].reset();
  }
  const std::int64_t freed = ResidentBytes();
  EXPECT_TRUE(ReleaseFreedMemory("test"));
  const std::int64_t trimmed = ResidentBytes();
  // At least 100 of the ~157 MiB come back (pages that share a live block stay).
  EXPECT_GT(freed - trimmed, std::int64_t{100} << 20) << "before " << freed << " B, after " << trimmed << " B";
  // The live blocks are intact.
  for (int i = 63; i < kBlocks; i += 64) ASSERT_EQ(blocks[i][kBytes - 1], 7);
}
#endif

}  // namespace
}  // namespace hevsize::server
