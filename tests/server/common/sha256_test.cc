// Copyright 2026 The hevsize Authors.
#include "server/common/sha256.h"

#include <array>
#include <cstdint>
#include <utility>
#include <random>
#include <string>

#include <gtest/gtest.h>


namespace hevsize::server {
namespace {

// The digests are computed by OpenSSL's EVP (server/common/sha256.cc).
// FIPS 180-4 examples (NIST CSRC "SHA256.pdf", "SHA2_Additional.pdf").
TEST(Sha256Test, NistVectors) {
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),  // 448 bits
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(Sha256Hex("abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmnhijklmnoijklmnopjklmnopqklmnopqrlmnopqrs"
                      "mnopqrstnopqrstu"),  // 896 bits
            "cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1");
  EXPECT_EQ(Sha256Hex(std::string(1000000, 'a')), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256Test, MillionAStreamedInOddPieces) {
  Sha256 h;
  const std::string piece(997, 'a');  // prime, so the pieces straddle block boundaries
  std::size_t left = 1000000;
  while (left > 0) {
    const std::size_t n = std::min(left, piece.size());
    h.Update(piece.data(), n);
    left -= n;
  }
  EXPECT_EQ(DigestHex(h.Finish()), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

// Lengths around the padding boundaries (55/56 bytes leave 1/0 bytes for the
// 0x80 marker before the length field), checked against coreutils sha256sum.
TEST(Sha256Test, PaddingBoundaries) {
  const std::pair<int, const char*> cases[] = {
      {55, "d5e285683cd4efc02d021a5c62014694958901005d6f71e89e0989fac77e4072"},
      {56, "04c26261370ee7541549d16dee320c723e3fd14671e66a099afe0a377c16888e"},
      {63, "75220b47218278e656f2013bb8f0c455a25eaf01e86c64924e9d48d89776d6f2"},
      {64, "7ce100971f64e7001e8fe5a51973ecdfe1ced42befe7ee8d5fd6219506b5393c"},
      {65, "9537c5fdf120482f7d58d25e9ed583f52c02b4e304ea814db1633ad565aed7e9"},
      {119, "000b48d4edf0fa7bee3c6236ecd2785baa5db4eeb8bb54341b029e0d9fa5fb0c"},
      {120, "13f05a0b594787f5ecd315edc96141bd3243203d1b7d4f0836f37308b276ba98"},
  };
  for (const auto& [length, hex] : cases) {
    EXPECT_EQ(Sha256Hex(std::string(length, 'x')), hex) << "length " << length;
  }
}

TEST(Sha256Test, AnySplitGivesTheSameDigest) {
  std::mt19937 rng(20260101);
  std::string message(3000, '\0');
  for (char& c : message) c = static_cast<char>(rng() & 0xff);  // includes NUL bytes
  const std::string expected = Sha256Hex(message);
  for (int trial = 0; trial < 50; ++trial) {
    Sha256 h;
    std::size_t pos = 0;
    while (pos < message.size()) {
      const std::size_t n = std::min<std::size_t>(rng() % 150, message.size() - pos);
      h.Update(std::string_view(message).substr(pos, n));
      pos += n;
    }
    EXPECT_EQ(DigestHex(h.Finish()), expected) << "trial " << trial;
  }
}

TEST(Sha256Test, FinishResetsForTheNextMessage) {
  Sha256 h;
  h.Update("abc");
  EXPECT_EQ(DigestHex(h.Finish()), Sha256Hex("abc"));
  EXPECT_EQ(DigestHex(h.Finish()), Sha256Hex(""));
  h.Update("ab");
  h.Update(std::string_view("c"));
  EXPECT_EQ(DigestHex(h.Finish()), Sha256Hex("abc"));
}

TEST(Sha256Test, MovedObjectKeepsItsState) {
  Sha256 a;
  a.Update("ab");
  Sha256 b = std::move(a);
  b.Update("c");
  EXPECT_EQ(DigestHex(b.Finish()), Sha256Hex("abc"));
  Sha256 c;
  c = std::move(b);
  c.Update("abc");
  EXPECT_EQ(DigestHex(c.Finish()), Sha256Hex("abc"));
}

TEST(Sha256Test, DigestHexOfKnownBytes) {
  std::array<std::uint8_t, Sha256::kDigestBytes> digest{};
  digest[0] = 0x01;
  digest[1] = 0xab;
  digest[31] = 0xf0;
  EXPECT_EQ(DigestHex(digest), "01ab" + std::string(58, '0') + "f0");
}

TEST(Sha256Test, HexIsLowercaseAnd64Long) {
  const std::string hex = Sha256Hex("hevsize");
  ASSERT_EQ(hex.size(), 64u);
  for (char c : hex) EXPECT_TRUE((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f')) << hex;
}

}  // namespace
}  // namespace hevsize::server
