// Copyright 2026 The hevsize Authors.
//
// Unit tests of api/display.h: untrusted strings escaped and cut.
#include "api/display.h"

#include <string>

#include <gtest/gtest.h>

namespace hevsize::api {
namespace {

TEST(DisplayStringTest, PrintableTextIsKept) {
  EXPECT_EQ(DisplayString("st-0123abcd"), "st-0123abcd");
  EXPECT_EQ(DisplayString("Größe — ok"), "Größe — ok");  // valid UTF-8 stays
  EXPECT_EQ(DisplayString("a\\b"), "a\\\\b");             // a backslash is doubled
}

TEST(DisplayStringTest, ControlBytesAndInvalidUtf8AreEscaped) {
  EXPECT_EQ(DisplayString(std::string("a\0b", 3)), "a\\x00b");
  EXPECT_EQ(DisplayString("l1\nl2\r\t"), "l1\\nl2\\r\\t");
  EXPECT_EQ(DisplayString("\x1b[2J"), "\\x1b[2J");    // no terminal escape sequence survives
  EXPECT_EQ(DisplayString("\x7f"), "\\x7f");
  EXPECT_EQ(DisplayString("\xff\xfe"), "\\xff\\xfe");  // not UTF-8
  EXPECT_EQ(DisplayString("\xc3"), "\\xc3");          // truncated sequence
  EXPECT_EQ(DisplayString("\xc0\xaf"), "\\xc0\\xaf");  // overlong '/'
  EXPECT_EQ(DisplayString("\xed\xa0\x80"), "\\xed\\xa0\\x80");  // a surrogate
  EXPECT_EQ(DisplayString("\xc2\x85"), "\\xc2\\x85");  // C1 NEL
  EXPECT_EQ(DisplayString("\xe2\x80\xa8"), "\\xe2\\x80\\xa8");  // U+2028
}

TEST(DisplayStringTest, LongInputIsCutOnACharacterBoundary) {
  EXPECT_EQ(DisplayString(std::string(10240, 'x')), std::string(64, 'x') + "...(+10176 bytes)");
  EXPECT_EQ(DisplayString("abcdef", 3), "abc...(+3 bytes)");
  // "é" is 2 bytes: a cut at 2 bytes after "a" keeps "a" and leaves 2 bytes.
  EXPECT_EQ(DisplayString("aé", 2), "a...(+2 bytes)");
  EXPECT_EQ(DisplayString("", 3), "");
}

TEST(IsPrintableTextTest, AcceptsTextRejectsControlsAndBadUtf8) {
  EXPECT_TRUE(IsPrintableText("study 1"));
  EXPECT_TRUE(IsPrintableText("Größe — 燃料"));
  EXPECT_FALSE(IsPrintableText(""));
  EXPECT_FALSE(IsPrintableText(std::string("a\0", 2)));
  EXPECT_FALSE(IsPrintableText("a\nb"));
  EXPECT_FALSE(IsPrintableText("tab\there"));
  EXPECT_FALSE(IsPrintableText("\xff"));
}

}  // namespace
}  // namespace hevsize::api
