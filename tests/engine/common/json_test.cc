// Copyright 2026 The hevsize Authors.
#include "engine/common/json.h"

#include <array>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <ostream>
#include <random>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/test_support.h"

namespace hevsize {

// Prints a Json in gtest failure messages.
void PrintTo(const Json& j, std::ostream* os) { *os << j.Dump(); }

namespace {

using ::testing::HasSubstr;
using ::hevsize::testing::IsOk;
using ::hevsize::testing::StatusIs;

// Parses `text`, expecting success.
Json MustParse(std::string_view text) {
  StatusOr<Json> j = ParseJson(text);
  EXPECT_THAT(j, IsOk()) << "text: " << text;
  return j.ok() ? *j : Json();
}

// The error message of parsing `text` (source "t.json"), expecting failure.
std::string ParseError(std::string_view text) {
  StatusOr<Json> j = ParseJson(text, "t.json");
  EXPECT_THAT(j, StatusIs(StatusCode::kInvalidArgument)) << "text: " << text;
  return j.ok() ? "" : j.status().message();
}

uint64_t Bits(double x) {
  uint64_t b;
  std::memcpy(&b, &x, sizeof(b));
  return b;
}

double FromBits(uint64_t b) {
  double x;
  std::memcpy(&x, &b, sizeof(x));
  return x;
}

// ---------------------------------------------------------------------------
// Values
// ---------------------------------------------------------------------------

TEST(JsonTest, TypesAndAccessors) {
  EXPECT_TRUE(Json().is_null());
  EXPECT_TRUE(Json(nullptr).is_null());
  EXPECT_EQ(Json().type(), Json::Type::kNull);

  EXPECT_TRUE(Json(true).is_bool());
  EXPECT_TRUE(Json(true).boolean());
  EXPECT_FALSE(Json(false).boolean());

  EXPECT_TRUE(Json(1.5).is_number());
  EXPECT_EQ(Json(1.5).number(), 1.5);
  EXPECT_EQ(Json(7).number(), 7.0);
  EXPECT_EQ(Json(int64_t{-9}).number(), -9.0);
  EXPECT_EQ(Json(size_t{12}).number(), 12.0);
  EXPECT_EQ(Json(3u).number(), 3.0);
  EXPECT_EQ(Json(2.5f).number(), 2.5);

  EXPECT_TRUE(Json("abc").is_string());
  EXPECT_EQ(Json("abc").string(), "abc");
  EXPECT_EQ(Json(std::string("xy")).string(), "xy");
  EXPECT_EQ(Json(std::string_view("sv")).string(), "sv");

  EXPECT_TRUE(Json::Array().is_array());
  EXPECT_EQ(Json::Array().size(), 0u);
  EXPECT_TRUE(Json::Object().is_object());
  EXPECT_EQ(Json::Object().size(), 0u);

  EXPECT_STREQ(JsonTypeName(Json::Type::kNull), "null");
  EXPECT_STREQ(JsonTypeName(Json::Type::kBool), "bool");
  EXPECT_STREQ(JsonTypeName(Json::Type::kNumber), "number");
  EXPECT_STREQ(JsonTypeName(Json::Type::kString), "string");
  EXPECT_STREQ(JsonTypeName(Json::Type::kArray), "array");
  EXPECT_STREQ(JsonTypeName(Json::Type::kObject), "object");
}

TEST(JsonTest, Arrays) {
  Json a = Json::Array({1, "two", nullptr});
  a.push_back(true);
  ASSERT_EQ(a.size(), 4u);
  EXPECT_EQ(a[0].number(), 1.0);
  EXPECT_EQ(a[1].string(), "two");
  EXPECT_TRUE(a[2].is_null());
  EXPECT_TRUE(a[3].boolean());
  a[0] = 5;
  EXPECT_EQ(a.array()[0].number(), 5.0);
  const Json& ca = a;
  EXPECT_EQ(ca[1].string(), "two");
}

TEST(JsonTest, ObjectsKeepInsertionOrder) {
  Json o = Json::Object();
  o["zeta"] = 1;
  o["alpha"] = 2;
  o.Set("mid", "m");
  o.Set("zeta", 10);  // Replaced in place.
  ASSERT_EQ(o.size(), 3u);
  EXPECT_EQ(o.items()[0].first, "zeta");
  EXPECT_EQ(o.items()[0].second.number(), 10.0);
  EXPECT_EQ(o.items()[1].first, "alpha");
  EXPECT_EQ(o.items()[2].first, "mid");
  EXPECT_EQ(o.Dump(), R"({"zeta":10,"alpha":2,"mid":"m"})");

  EXPECT_TRUE(o.Contains("alpha"));
  EXPECT_FALSE(o.Contains("beta"));
  ASSERT_NE(o.Find("mid"), nullptr);
  EXPECT_EQ(o.Find("mid")->string(), "m");
  EXPECT_EQ(o.Find("beta"), nullptr);

  Json& inserted = o["new"];  // Inserts null.
  EXPECT_TRUE(inserted.is_null());
  EXPECT_EQ(o.size(), 4u);
  const Json& co = o;
  EXPECT_EQ(co["alpha"].number(), 2.0);

  *o.Find("alpha") = "changed";
  EXPECT_EQ(o["alpha"].string(), "changed");
}

TEST(JsonTest, DeepEquality) {
  EXPECT_EQ(Json(), Json(nullptr));
  EXPECT_EQ(Json(1), Json(1.0));
  EXPECT_FALSE(Json(1) == Json("1"));
  EXPECT_FALSE(Json(true) == Json(1));
  EXPECT_EQ(MustParse(R"({"a":[1,{"b":null}]})"),
            MustParse(R"( { "a" : [ 1 , { "b" : null } ] } )"));
  EXPECT_FALSE(MustParse(R"({"a":[1,{"b":null}]})") == MustParse(R"({"a":[1,{"b":false}]})"));
  EXPECT_FALSE(MustParse("[1,2]") == MustParse("[1,2,3]"));
  // Objects compare in order.
  EXPECT_FALSE(MustParse(R"({"a":1,"b":2})") == MustParse(R"({"b":2,"a":1})"));
}

TEST(JsonDeathTest, WrongTypeIsABug) {
  EXPECT_DEATH((void)Json(1).string(), "Json::string\\(\\) called on a number");
  EXPECT_DEATH((void)Json("x").number(), "Json::number\\(\\) called on a string");
  EXPECT_DEATH((void)Json().boolean(), "Json::boolean\\(\\) called on null");
  EXPECT_DEATH(Json::Object().push_back(1), "push_back\\(\\) called on an object");
  EXPECT_DEATH((void)Json::Object().array(), "array\\(\\) called on an object");
  EXPECT_DEATH((void)Json(2).size(), "size\\(\\) called on a number");
  EXPECT_DEATH((void)Json(2).Find("k"), "Find\\(\"k\"\\) called on a number");
  EXPECT_DEATH(Json::Array().Set("k", 1), "Set\\(\"k\"\\) called on an array");
  EXPECT_DEATH((void)Json::Array()["k"], "called on an array");
  EXPECT_DEATH((void)Json::Array({1})[size_t{1}], "out of range");
  const Json o = Json::Object();
  EXPECT_DEATH((void)o["missing"], "no key \"missing\"");
}

TEST(JsonDeathTest, NonFiniteNumbersCannotBeSerialized) {
  EXPECT_DEATH((void)Json(std::numeric_limits<double>::quiet_NaN()).Dump(), "non-finite");
  EXPECT_DEATH((void)Json(std::numeric_limits<double>::infinity()).Dump(), "non-finite");
  EXPECT_DEATH((void)Json::Array({-std::numeric_limits<double>::infinity()}).Pretty(),
               "non-finite");
}

// ---------------------------------------------------------------------------
// Serialization
// ---------------------------------------------------------------------------

TEST(JsonDumpTest, Scalars) {
  EXPECT_EQ(Json().Dump(), "null");
  EXPECT_EQ(Json(true).Dump(), "true");
  EXPECT_EQ(Json(false).Dump(), "false");
  EXPECT_EQ(Json("hi").Dump(), "\"hi\"");
  EXPECT_EQ(Json::Array().Dump(), "[]");
  EXPECT_EQ(Json::Object().Dump(), "{}");
}

TEST(JsonDumpTest, Numbers) {
  EXPECT_EQ(Json(0).Dump(), "0");
  EXPECT_EQ(Json(-0.0).Dump(), "-0");
  EXPECT_EQ(Json(3).Dump(), "3");
  EXPECT_EQ(Json(-12).Dump(), "-12");
  EXPECT_EQ(Json(3.0).Dump(), "3");
  EXPECT_EQ(Json(0.1).Dump(), "0.1");
  EXPECT_EQ(Json(-2.5).Dump(), "-2.5");
  EXPECT_EQ(Json(1e15).Dump(), "1000000000000000");
  EXPECT_EQ(Json(9007199254740991.0).Dump(), "9007199254740991");  // 2^53 - 1.
  EXPECT_EQ(Json(-9007199254740991.0).Dump(), "-9007199254740991");
  EXPECT_EQ(Json(9007199254740992.0).Dump(), "9007199254740992");  // 2^53: to_chars.
  EXPECT_EQ(Json(1e16).Dump(), "1e+16");
  EXPECT_EQ(Json(1e300).Dump(), "1e+300");
  EXPECT_EQ(Json(1.5e-7).Dump(), "1.5e-07");
  EXPECT_EQ(Json(DBL_MAX).Dump(), "1.7976931348623157e+308");
  EXPECT_EQ(Json(DBL_MIN).Dump(), "2.2250738585072014e-308");
  EXPECT_EQ(Json(std::numeric_limits<double>::denorm_min()).Dump(), "5e-324");
}

TEST(JsonDumpTest, StringEscapes) {
  EXPECT_EQ(Json("a\"b\\c").Dump(), R"("a\"b\\c")");
  EXPECT_EQ(Json("\b\f\n\r\t").Dump(), R"("\b\f\n\r\t")");
  EXPECT_EQ(Json(std::string("\x01\x1f\x00", 3)).Dump(), R"("\u0001\u001f\u0000")");
  EXPECT_EQ(Json("/ \x7f").Dump(), "\"/ \x7f\"");  // Not escaped.
  EXPECT_EQ(Json("h\xC3\xA9llo \xE2\x82\xAC \xF0\x9F\x98\x80").Dump(),
            "\"h\xC3\xA9llo \xE2\x82\xAC \xF0\x9F\x98\x80\"");  // UTF-8 passes through.
}

TEST(JsonDumpTest, CompactNested) {
  Json o = Json::Object();
  o["a"] = 1;
  o["b"] = Json::Array({true, nullptr});
  EXPECT_EQ(o.Dump(), R"({"a":1,"b":[true,null]})");
}

TEST(JsonDumpTest, PrettyExactText) {
  Json doc = MustParse(R"({"name":"baseline","size":[1,2.5],"empty_a":[],"empty_o":{},)"
                       R"("nested":{"ok":true,"list":[{"x":null}]}})");
  EXPECT_EQ(doc.Pretty(),
            "{\n"
            "  \"name\": \"baseline\",\n"
            "  \"size\": [\n"
            "    1,\n"
            "    2.5\n"
            "  ],\n"
            "  \"empty_a\": [],\n"
            "  \"empty_o\": {},\n"
            "  \"nested\": {\n"
            "    \"ok\": true,\n"
            "    \"list\": [\n"
            "      {\n"
            "        \"x\": null\n"
            "      }\n"
            "    ]\n"
            "  }\n"
            "}");
  EXPECT_EQ(MustParse("[1,[2]]").Pretty(4), "[\n    1,\n    [\n        2\n    ]\n]");
  EXPECT_EQ(MustParse("[1]").Pretty(0), "[\n1\n]");
  EXPECT_EQ(Json(5).Pretty(), "5");
  // Pretty output parses back to the same value.
  EXPECT_EQ(MustParse(doc.Pretty()), doc);
}

// ---------------------------------------------------------------------------
// Parsing
// ---------------------------------------------------------------------------

TEST(JsonParseTest, Scalars) {
  EXPECT_TRUE(MustParse("null").is_null());
  EXPECT_TRUE(MustParse("true").boolean());
  EXPECT_FALSE(MustParse("false").boolean());
  EXPECT_EQ(MustParse("42").number(), 42.0);
  EXPECT_EQ(MustParse("-0.5e2").number(), -50.0);
  EXPECT_EQ(MustParse("1E+2").number(), 100.0);
  EXPECT_EQ(MustParse("1e-2").number(), 0.01);
  EXPECT_EQ(MustParse("0").number(), 0.0);
  EXPECT_EQ(MustParse("0.0").number(), 0.0);
  EXPECT_EQ(MustParse("\"s\"").string(), "s");
  EXPECT_EQ(MustParse(" \t\r\n 7 \n").number(), 7.0);
}

TEST(JsonParseTest, NegativeZeroKeepsItsSign) {
  const Json z = MustParse("-0");
  EXPECT_EQ(z.number(), 0.0);
  EXPECT_TRUE(std::signbit(z.number()));
  EXPECT_EQ(z.Dump(), "-0");
  EXPECT_TRUE(std::signbit(MustParse("-0.0e5").number()));
}

TEST(JsonParseTest, UnderflowRoundsToSignedZero) {
  EXPECT_EQ(Bits(MustParse("1e-400").number()), Bits(0.0));
  EXPECT_EQ(Bits(MustParse("-1e-400").number()), Bits(-0.0));
  EXPECT_EQ(Bits(MustParse("0.0000001e-330").number()), Bits(0.0));
  EXPECT_EQ(MustParse("4.9406564584124654e-324").number(),
            std::numeric_limits<double>::denorm_min());
  EXPECT_EQ(MustParse("0e999999999999999999").number(), 0.0);
}

TEST(JsonParseTest, ContainersAndOrder) {
  const Json j = MustParse(R"( {"b": [1, "x", null, true, false, {}, []], "a": {"c": -1}} )");
  ASSERT_TRUE(j.is_object());
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j.items()[0].first, "b");
  EXPECT_EQ(j.items()[1].first, "a");
  const Json& b = j["b"];
  ASSERT_EQ(b.size(), 7u);
  EXPECT_EQ(b[0].number(), 1.0);
  EXPECT_EQ(b[1].string(), "x");
  EXPECT_TRUE(b[2].is_null());
  EXPECT_TRUE(b[3].boolean());
  EXPECT_FALSE(b[4].boolean());
  EXPECT_TRUE(b[5].is_object());
  EXPECT_TRUE(b[6].is_array());
  EXPECT_EQ(j["a"]["c"].number(), -1.0);
  EXPECT_EQ(j.Dump(), R"({"b":[1,"x",null,true,false,{},[]],"a":{"c":-1}})");
}

TEST(JsonParseTest, Escapes) {
  EXPECT_EQ(MustParse(R"("\"\\\/\b\f\n\r\t")").string(), "\"\\/\b\f\n\r\t");
  EXPECT_EQ(MustParse(R"("\u0041\u00e9\u20AC")").string(), "A\xC3\xA9\xE2\x82\xAC");
  EXPECT_EQ(MustParse(R"("\u0000")").string(), std::string("\0", 1));
  // Surrogate pairs decode to one 4-byte UTF-8 sequence.
  EXPECT_EQ(MustParse(R"("\ud83d\ude00")").string(), "\xF0\x9F\x98\x80");  // U+1F600
  EXPECT_EQ(MustParse(R"("\uD800\uDC00")").string(), "\xF0\x90\x80\x80");  // U+10000
  EXPECT_EQ(MustParse(R"("\uDBFF\uDFFF")").string(), "\xF4\x8F\xBF\xBF");  // U+10FFFF
  // Raw UTF-8 is accepted as is.
  EXPECT_EQ(MustParse("\"h\xC3\xA9 \xF0\x9F\x98\x80\"").string(), "h\xC3\xA9 \xF0\x9F\x98\x80");
  // Escaped control characters round trip.
  const std::string all_controls = [] {
    std::string s;
    for (int c = 0; c < 0x20; ++c) s.push_back(static_cast<char>(c));
    return s;
  }();
  EXPECT_EQ(MustParse(Json(all_controls).Dump()).string(), all_controls);
}

TEST(JsonParseTest, ByteOrderMarkIsIgnored) {
  EXPECT_EQ(MustParse("\xEF\xBB\xBF{\"a\":1}")["a"].number(), 1.0);
}

TEST(JsonParseTest, SourceNameDefaultsToJson) {
  StatusOr<Json> j = ParseJson("[1,");
  EXPECT_THAT(j, StatusIs(StatusCode::kInvalidArgument, "json:1:4: expected a JSON value, got end of input"));
}

TEST(JsonParseTest, ErrorMessagesHaveLineAndColumn) {
  EXPECT_EQ(ParseError("{\n  \"a\": 1,\n  \"b\": 2 \"c\"\n}"),
            "t.json:3:10: expected ',' or '}' after object member");
  EXPECT_EQ(ParseError("[1 2]"), "t.json:1:4: expected ',' or ']' after array element");
  EXPECT_EQ(ParseError("{\"a\" 1}"), "t.json:1:6: expected ':' after object key");
  EXPECT_EQ(ParseError("{a: 1}"),
            "t.json:1:2: expected '\"' to begin an object key, got 'a' (keys need double quotes)");
  EXPECT_EQ(ParseError("[1,]"), "t.json:1:4: trailing ',' before ']' in array");
  EXPECT_EQ(ParseError("{\"a\":1,}"), "t.json:1:8: trailing ',' before '}' in object");
  // The column counts characters, not bytes: "é" is one column.
  EXPECT_EQ(ParseError("[\"\xC3\xA9\" 1]"), "t.json:1:6: expected ',' or ']' after array element");
  // "\r\n" ends a line too.
  EXPECT_EQ(ParseError("[1,\r\n 2,\r\n x]"),
            "t.json:3:2: invalid literal 'x' (expected a value: an object, array, string, "
            "number, true, false or null; strings need double quotes)");
}

TEST(JsonParseTest, EmptyAndTruncatedInput) {
  EXPECT_EQ(ParseError(""), "t.json:1:1: expected a JSON value, got end of input");
  EXPECT_EQ(ParseError("   \n "), "t.json:2:2: expected a JSON value, got end of input");
  EXPECT_EQ(ParseError("["), "t.json:1:2: expected a JSON value, got end of input");
  EXPECT_EQ(ParseError("[1"),
            "t.json:1:3: expected ',' or ']' after array element, got end of input");
  EXPECT_EQ(ParseError("{"), "t.json:1:2: expected '\"' to begin an object key, got end of input");
  EXPECT_EQ(ParseError("{\"a\""), "t.json:1:5: expected ':' after object key, got end of input");
  EXPECT_EQ(ParseError("{\"a\":"), "t.json:1:6: expected a JSON value, got end of input");
  EXPECT_EQ(ParseError("{\"a\":1"),
            "t.json:1:7: expected ',' or '}' after object member, got end of input");
  EXPECT_EQ(ParseError("\"abc"), "t.json:1:1: unterminated string");
  EXPECT_EQ(ParseError("[\"abc\\"), "t.json:1:2: unterminated string");
}

TEST(JsonParseTest, RejectsTrailingGarbage) {
  EXPECT_EQ(ParseError("{} x"), "t.json:1:4: unexpected 'x' after the JSON value");
  EXPECT_EQ(ParseError("1 2"), "t.json:1:3: unexpected '2' after the JSON value");
  EXPECT_EQ(ParseError("[]\n]"), "t.json:2:1: unexpected ']' after the JSON value");
  EXPECT_EQ(ParseError("null\x01"), "t.json:1:5: unexpected U+0001 after the JSON value");
}

TEST(JsonParseTest, RejectsDuplicateKeys) {
  EXPECT_EQ(ParseError("{\"a\": 1,\n \"a\": 2}"), "t.json:2:2: duplicate object key \"a\"");
  // Also in large objects (hash set path) and nested objects.
  std::string big = "{";
  for (int i = 0; i < 40; ++i) big += "\"k" + std::to_string(i) + "\":" + std::to_string(i) + ",";
  EXPECT_THAT(ParseJson(big + "\"last\":0}"), IsOk());
  EXPECT_THAT(ParseError(big + "\"k3\":0}"), HasSubstr("duplicate object key \"k3\""));
  EXPECT_THAT(ParseError(big + "\"k39\":0}"), HasSubstr("duplicate object key \"k39\""));
  EXPECT_EQ(ParseError("{\"o\":{\"x\":1,\"x\":2}}"), "t.json:1:13: duplicate object key \"x\"");
  // The same key in different objects is fine.
  EXPECT_THAT(ParseJson(R"({"x":{"x":1},"y":{"x":2}})"), IsOk());
}

TEST(JsonParseTest, RejectsNonFiniteLiterals) {
  EXPECT_EQ(ParseError("NaN"), "t.json:1:1: 'NaN' is not valid JSON (JSON numbers are finite)");
  EXPECT_EQ(ParseError("[1, Infinity]"),
            "t.json:1:5: 'Infinity' is not valid JSON (JSON numbers are finite)");
  EXPECT_EQ(ParseError("-Infinity"),
            "t.json:1:1: '-Infinity' is not valid JSON (JSON numbers are finite)");
  EXPECT_EQ(ParseError("{\"a\": nan}"),
            "t.json:1:7: 'nan' is not valid JSON (JSON numbers are finite)");
}

TEST(JsonParseTest, RejectsBadLiterals) {
  EXPECT_THAT(ParseError("tru"), HasSubstr("t.json:1:1: invalid literal 'tru'"));
  EXPECT_THAT(ParseError("True"), HasSubstr("t.json:1:1: invalid literal 'True'"));
  EXPECT_THAT(ParseError("nulls"), HasSubstr("t.json:1:1: invalid literal 'nulls'"));
  EXPECT_EQ(ParseError("'a'"), "t.json:1:1: expected a JSON value, got '''");
  EXPECT_EQ(ParseError("[1, }"), "t.json:1:5: expected a JSON value, got '}'");
}

TEST(JsonParseTest, RejectsBadNumbers) {
  EXPECT_EQ(ParseError("012"), "t.json:1:1: leading zeros are not allowed in number '012'");
  EXPECT_EQ(ParseError("[-007]"), "t.json:1:2: leading zeros are not allowed in number '-007'");
  EXPECT_EQ(ParseError("00"), "t.json:1:1: leading zeros are not allowed in number '00'");
  EXPECT_EQ(ParseError("+1"), "t.json:1:1: numbers may not start with '+'");
  EXPECT_EQ(ParseError(".5"), "t.json:1:1: numbers must have a digit before '.'");
  EXPECT_EQ(ParseError("1."), "t.json:1:3: expected a digit after '.' in number");
  EXPECT_EQ(ParseError("1.e5"), "t.json:1:3: expected a digit after '.' in number");
  EXPECT_EQ(ParseError("-"), "t.json:1:2: expected a digit after '-'");
  EXPECT_EQ(ParseError("- 1"), "t.json:1:2: expected a digit after '-'");
  EXPECT_EQ(ParseError("1e"), "t.json:1:3: expected a digit in the exponent");
  EXPECT_EQ(ParseError("1e+"), "t.json:1:4: expected a digit in the exponent");
  EXPECT_EQ(ParseError("0x10"), "t.json:1:2: unexpected 'x' after the JSON value");
}

TEST(JsonParseTest, RejectsNumbersThatOverflowDouble) {
  EXPECT_EQ(ParseError("1e309"), "t.json:1:1: number '1e309' is out of range for a double");
  EXPECT_EQ(ParseError("{\"a\":\n  -2.5E+400}"),
            "t.json:2:3: number '-2.5E+400' is out of range for a double");
  EXPECT_EQ(ParseError("1.7976931348623159e308"),
            "t.json:1:1: number '1.7976931348623159e308' is out of range for a double");
  EXPECT_EQ(ParseError(std::string(400, '9')),
            "t.json:1:1: number '" + std::string(40, '9') + "...' is out of range for a double");
  EXPECT_EQ(MustParse("1.7976931348623157e308").number(), DBL_MAX);
}

TEST(JsonParseTest, RejectsBadStrings) {
  EXPECT_EQ(ParseError("\"a\tb\""),
            "t.json:1:3: unescaped control character U+0009 in string (write it as an escape, "
            "e.g. \\n or \\u0009)");
  EXPECT_EQ(ParseError("\"line\nbreak\""),
            "t.json:1:6: unescaped control character U+000A in string (write it as an escape, "
            "e.g. \\n or \\u000a)");
  EXPECT_EQ(ParseError(R"("a\qb")"),
            "t.json:1:3: invalid escape '\\q' in string (valid: \\\" \\\\ \\/ \\b \\f \\n \\r "
            "\\t \\uXXXX)");
  EXPECT_EQ(ParseError(R"("\u12")"), "t.json:1:2: \\u escape needs 4 hex digits");
  EXPECT_EQ(ParseError(R"("\u12G4")"), "t.json:1:2: \\u escape needs 4 hex digits");
  EXPECT_EQ(ParseError("\"\\u12"), "t.json:1:2: \\u escape needs 4 hex digits");
  EXPECT_EQ(ParseError("\"a\xFF\""), "t.json:1:3: invalid UTF-8 in string (byte 0xFF)");
  EXPECT_EQ(ParseError("\"\xC0\xAF\""),
            "t.json:1:2: invalid UTF-8 in string (byte 0xC0)");  // Overlong.
  EXPECT_EQ(ParseError("\"\xED\xA0\x80\""),
            "t.json:1:2: invalid UTF-8 in string (byte 0xED)");  // Encoded surrogate.
  EXPECT_EQ(ParseError("\"\xE2\x82\""),
            "t.json:1:2: invalid UTF-8 in string (byte 0xE2)");  // Truncated.
  EXPECT_EQ(ParseError("\"\xF4\x90\x80\x80\""),
            "t.json:1:2: invalid UTF-8 in string (byte 0xF4)");  // > U+10FFFF.
}

TEST(JsonParseTest, RejectsLoneSurrogates) {
  EXPECT_EQ(ParseError(R"("\uD800")"),
            "t.json:1:2: lone high surrogate \\uD800 in string (not followed by \\uDC00-\\uDFFF)");
  EXPECT_EQ(ParseError(R"(["x\uD83Dy"])"),
            "t.json:1:4: lone high surrogate \\uD83D in string (not followed by \\uDC00-\\uDFFF)");
  EXPECT_EQ(ParseError(R"("\uD800\u0041")"),
            "t.json:1:2: lone high surrogate \\uD800 in string (not followed by \\uDC00-\\uDFFF)");
  EXPECT_EQ(ParseError(R"("\uD800\uD800")"),
            "t.json:1:2: lone high surrogate \\uD800 in string (not followed by \\uDC00-\\uDFFF)");
  EXPECT_EQ(ParseError(R"("\uDC00")"),
            "t.json:1:2: lone low surrogate \\uDC00 in string (not preceded by \\uD800-\\uDBFF)");
  EXPECT_EQ(ParseError(R"("\ude00\ud83d")"),
            "t.json:1:2: lone low surrogate \\uDE00 in string (not preceded by \\uD800-\\uDBFF)");
  EXPECT_EQ(ParseError(R"("\uD800\u00")"), "t.json:1:8: \\u escape needs 4 hex digits");
}

TEST(JsonParseTest, NestingLimit) {
  const std::string ok = std::string(kMaxJsonDepth, '[') + std::string(kMaxJsonDepth, ']');
  EXPECT_THAT(ParseJson(ok), IsOk());
  const std::string deep =
      std::string(kMaxJsonDepth + 1, '[') + std::string(kMaxJsonDepth + 1, ']');
  EXPECT_EQ(ParseError(deep), "t.json:1:201: nesting deeper than 200 arrays/objects");
  std::string objects;
  for (int i = 0; i <= kMaxJsonDepth; ++i) objects += "{\"a\":";
  objects += "1" + std::string(kMaxJsonDepth + 1, '}');
  EXPECT_EQ(ParseError(objects), "t.json:1:1001: nesting deeper than 200 arrays/objects");
  // A very deep document fails cleanly instead of overflowing the stack.
  EXPECT_THAT(ParseError(std::string(1000000, '[')), HasSubstr("nesting deeper than 200"));
}

// ---------------------------------------------------------------------------
// Round trips
// ---------------------------------------------------------------------------

void ExpectRoundTrip(double x) {
  const std::string text = Json(x).Dump();
  StatusOr<Json> back = ParseJson(text);
  ASSERT_THAT(back, IsOk()) << text;
  ASSERT_TRUE(back->is_number()) << text;
  EXPECT_EQ(Bits(back->number()), Bits(x)) << "text " << text;
}

TEST(JsonRoundTripTest, SpecialDoubles) {
  // clang-format off
  const double kSpecial[] = {
      0.0, -0.0, 1.0, -1.0, 0.1, 1.0 / 3.0, DBL_MAX, -DBL_MAX, DBL_MIN, -DBL_MIN,
      std::numeric_limits<double>::denorm_min(), -std::numeric_limits<double>::denorm_min(),
      DBL_MIN / 3.0, DBL_EPSILON, 1.0 + DBL_EPSILON, 9007199254740991.0, 9007199254740992.0,
      9007199254740993.0, -9007199254740992.0, 1e15, 1e16, 1e22, 1e23, 123456789012345678.0, 4.35,
      5e-324, 2.2250738585072009e-308};
  // clang-format on
  for (double x : kSpecial) {
    ExpectRoundTrip(x);
  }
}

TEST(JsonRoundTripTest, RandomBitPatterns) {
  std::mt19937_64 rng(20260101);
  int tested = 0;
  for (int i = 0; i < 200000; ++i) {
    const double x = FromBits(rng());
    if (!std::isfinite(x)) continue;
    ExpectRoundTrip(x);
    ++tested;
    if (HasFailure()) break;
  }
  EXPECT_GT(tested, 190000);
}

TEST(JsonRoundTripTest, RandomSubnormalsAndIntegers) {
  std::mt19937_64 rng(7);
  for (int i = 0; i < 20000; ++i) {
    const uint64_t r = rng();
    // Subnormals: exponent bits zero, random sign and mantissa.
    ExpectRoundTrip(FromBits(r & 0x800FFFFFFFFFFFFFull));
    // Integers of every magnitude below and around 2^53.
    const int shift = static_cast<int>(r % 64);
    ExpectRoundTrip(static_cast<double>(static_cast<int64_t>(rng() >> shift)));
    ExpectRoundTrip(-static_cast<double>(rng() >> shift));
    if (HasFailure()) break;
  }
}

TEST(JsonRoundTripTest, Documents) {
  const std::string text =
      R"({"name":"a\"b\\c\n\u0001\u00e9","x":[1,-0,0.1,1e+300,5e-324,true,false,null],)"
      R"("o":{"deep":[[[{}]]],"s":"\ud83d\ude00"}})";
  const Json j = MustParse(text);
  const Json back = MustParse(j.Dump());
  EXPECT_EQ(back, j);
  EXPECT_EQ(back.Dump(), j.Dump());
  EXPECT_EQ(MustParse(j.Pretty(3)), j);
  EXPECT_EQ(j.Dump(),
            "{\"name\":\"a\\\"b\\\\c\\n\\u0001\xC3\xA9\",\"x\":[1,-0,0.1,1e+300,5e-324,true,false,"
            "null],\"o\":{\"deep\":[[[{}]]],\"s\":\"\xF0\x9F\x98\x80\"}}");
}

// ---------------------------------------------------------------------------
// Typed readers
// ---------------------------------------------------------------------------

class JsonReaderTest : public ::testing::Test {
 protected:
  Json doc_ = MustParse(R"({"n": 2.5, "i": -42, "big": 1e30, "b": true, "s": "text",
                            "arr": [1], "obj": {}, "nul": null, "max": 9223372036854775807,
                            "min": -9223372036854775808})");
};

TEST_F(JsonReaderTest, ValuesOfTheRightType) {
  EXPECT_EQ(*GetNumber(doc_, "n", "study.doe"), 2.5);
  EXPECT_EQ(*GetNumber(doc_, "i", "study.doe"), -42.0);
  EXPECT_EQ(*GetInteger(doc_, "i", "study.doe"), -42);
  EXPECT_EQ(*GetBool(doc_, "b", "study.doe"), true);
  EXPECT_EQ(*GetString(doc_, "s", "study.doe"), "text");
  EXPECT_EQ((*GetArray(doc_, "arr", ""))->size(), 1u);
  EXPECT_TRUE((*GetObject(doc_, "obj", ""))->is_object());
  EXPECT_EQ(*GetInteger(doc_, "min", ""), std::numeric_limits<int64_t>::min());
}

TEST_F(JsonReaderTest, WrongTypeNamesThePath) {
  EXPECT_EQ(GetNumber(doc_, "s", "study.doe").status().message(),
            "study.doe.s: expected a number, got string");
  EXPECT_EQ(GetNumber(doc_, "nul", "study.doe").status().message(),
            "study.doe.nul: expected a number, got null");
  EXPECT_EQ(GetInteger(doc_, "b", "x").status().message(), "x.b: expected a number, got bool");
  EXPECT_EQ(GetBool(doc_, "n", "x").status().message(), "x.n: expected a bool, got number");
  EXPECT_EQ(GetString(doc_, "arr", "x").status().message(), "x.arr: expected a string, got array");
  EXPECT_EQ(GetArray(doc_, "obj", "x").status().message(), "x.obj: expected an array, got object");
  EXPECT_EQ(GetObject(doc_, "arr", "x").status().message(), "x.arr: expected an object, got array");
  EXPECT_EQ(GetString(doc_, "n", "").status().message(), "n: expected a string, got number");
  EXPECT_THAT(GetString(doc_, "n", ""), StatusIs(StatusCode::kInvalidArgument));
}

TEST_F(JsonReaderTest, MissingFieldAndNonObject) {
  EXPECT_EQ(GetNumber(doc_, "size", "study.doe").status().message(),
            "study.doe.size: missing required field");
  EXPECT_EQ(GetBool(doc_, "flag", "").status().message(), "flag: missing required field");
  EXPECT_EQ(GetNumber(doc_["arr"], "size", "study.arr").status().message(),
            "study.arr: expected an object, got array");
  EXPECT_EQ(GetString(Json(3), "k", "").status().message(),
            "top level: expected an object, got number");
}

TEST_F(JsonReaderTest, IntegerChecks) {
  EXPECT_EQ(GetInteger(doc_, "n", "study.doe").status().message(),
            "study.doe.n: expected an integer, got 2.5");
  EXPECT_EQ(GetInteger(doc_, "big", "study.doe").status().message(),
            "study.doe.big: 1e+30 is outside the int64 range");
  // 9223372036854775807 rounds to 2^63 as a double, which is out of range.
  EXPECT_EQ(GetInteger(doc_, "max", "").status().message(),
            "max: 9223372036854775808 is outside the int64 range");
}

TEST(JsonPathTest, Paths) {
  EXPECT_EQ(JsonFieldPath("", "a"), "a");
  EXPECT_EQ(JsonFieldPath("study.doe", "size"), "study.doe.size");
  EXPECT_EQ(JsonElementPath("study.points", 3), "study.points[3]");
  EXPECT_EQ(JsonFieldPath(JsonElementPath("p", 0), "x"), "p[0].x");
}

TEST(CheckKnownKeysTest, AcceptsKnownKeys) {
  const Json j = MustParse(R"({"size": 1, "method": "lhs"})");
  EXPECT_THAT(CheckKnownKeys(j, {"size", "method", "seed"}, "study.doe"), IsOk());
  EXPECT_THAT(CheckKnownKeys(Json::Object(), {}, "x"), IsOk());
}

TEST(CheckKnownKeysTest, NamesTheUnknownKeyAndPath) {
  const Json j = MustParse(R"({"size": 1, "sise": 2, "other": 3})");
  const Status s = CheckKnownKeys(j, {"size", "method"}, "study.doe");
  EXPECT_THAT(s, StatusIs(StatusCode::kInvalidArgument, "study.doe.sise: unknown key (allowed: size, method)"));
  EXPECT_EQ(CheckKnownKeys(j, {"size"}, "").message(), "sise: unknown key (allowed: size)");
  EXPECT_EQ(CheckKnownKeys(j, {}, "x").message(), "x.size: unknown key (allowed: none)");
  EXPECT_EQ(CheckKnownKeys(Json::Array(), {"a"}, "study").message(),
            "study: expected an object, got array");
}

TEST(CheckKnownKeysTest, TheAllowedKeysMayComeFromAContainer) {
  const std::array<std::string_view, 2> allowed = {"bat_ah", "i0"};
  EXPECT_THAT(CheckKnownKeys(MustParse(R"({"i0": 4})"), allowed, "v"), IsOk());
  EXPECT_EQ(CheckKnownKeys(MustParse(R"({"i0": 4, "i1": 5})"), allowed, "v").message(),
            "v.i1: unknown key (allowed: bat_ah, i0)");
  const std::vector<std::string_view> none;
  EXPECT_EQ(CheckKnownKeys(MustParse(R"({"a": 1})"), none, "x").message(), "x.a: unknown key (allowed: none)");
  EXPECT_EQ(CheckKnownKeys(Json(1.0), allowed, "v").message(), "v: expected an object, got number");
}

}  // namespace
}  // namespace hevsize
