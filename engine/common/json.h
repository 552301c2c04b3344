// Copyright 2026 The hevsize Authors.
//
// Json: a small JSON (RFC 8259) value type, a strict parser and typed readers.
//
//   StatusOr<Json> doc = ParseJson(text, "spec.json");
//   if (!doc.ok()) return doc.status();   // "spec.json:3:14: expected ',' or '}' ..."
//   HEVSIZE_RETURN_IF_ERROR(CheckKnownKeys(*doc, {"name", "size"}, "study"));
//   HEVSIZE_ASSIGN_OR_RETURN(int64_t size, GetInteger(*doc, "size", "study"));
//
//   Json out = Json::Object();
//   out["name"] = "baseline";            // objects keep insertion order
//   out["cost"] = 1234.5;
//   out.Set("tags", Json::Array({"a", "b"}));
//   std::string text = out.Dump();       // {"name":"baseline","cost":1234.5,"tags":["a","b"]}
//
// Values
//   A Json is one of null, bool, number, string, array or object. Numbers are
//   IEEE doubles: integers are exact up to 2^53 in magnitude, larger ones are
//   rounded (both when constructed from an integer type and when parsed).
//   Strings hold UTF-8 bytes. Objects are ordered lists of (key, value) pairs
//   with unique keys; lookups are linear in the number of members, which suits
//   the small documents (specs, reports) hevsize reads and writes.
//
//   Using an accessor of the wrong type (number() of a string, push_back on an
//   object, operator[] with an absent key on a const object, ...) is a bug and
//   stops the program (HEVSIZE_CHECK). Check the type first, or read untrusted
//   documents with the Get* helpers below, which return a Status instead.
//
// Serialization
//   Dump() and Pretty() are deterministic: members appear in insertion order.
//   Numbers that are integral with |x| < 2^53 print as integers ("3", "-12",
//   "-0" for negative zero); other numbers print in the shortest form that
//   parses back to the identical double (std::to_chars), e.g. "0.1", "1e+300".
//   So for every finite double x, ParseJson(Json(x).Dump()) is bit-identical to
//   x. Serializing NaN or an infinity is a bug (HEVSIZE_CHECK): JSON cannot
//   represent them, so callers must not store them in a Json.
//   Strings are escaped per RFC 8259: \" \\ \b \f \n \r \t, \u00XX for the
//   other control characters below U+0020; all other bytes (including UTF-8
//   sequences and '/') are written as they are.
//
// Parsing
//   ParseJson accepts exactly RFC 8259 JSON text (any value at top level,
//   surrounded by optional whitespace; a leading UTF-8 byte order mark is
//   ignored). It rejects trailing characters, duplicate object keys, NaN and
//   Infinity, leading zeros, '+' signs, numbers beyond the double range
//   (numbers below it round to a signed zero), unescaped control characters
//   and invalid UTF-8 in strings, unknown escapes, lone UTF-16 surrogates in
//   \u escapes (surrogate pairs decode to one UTF-8 code point), and nesting
//   deeper than kMaxJsonDepth arrays/objects.
//   Errors are INVALID_ARGUMENT "<source>:<line>:<column>: <problem>", with
//   1-based line and column; the column counts characters (UTF-8 code points),
//   so a tab counts as one.
//
// Thread safety: Json is a value; distinct objects may be used from different
// threads, and a const Json may be read from many threads at once.
#ifndef HEVSIZE_ENGINE_COMMON_JSON_H_
#define HEVSIZE_ENGINE_COMMON_JSON_H_

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <string>
#include <span>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "engine/common/status.h"

namespace hevsize {

namespace internal {
class JsonParser;
}  // namespace internal

class Json {
 public:
  enum class Type { kNull, kBool, kNumber, kString, kArray, kObject };

  using ArrayType = std::vector<Json>;
  using ObjectType = std::vector<std::pair<std::string, Json>>;

  // Implicit by design, so that `obj["x"] = 1.5;` and `Json::Array({1, "a"})` read well.
  Json() = default;                                                  // null
  Json(std::nullptr_t) {}                                            // NOLINT: null
  Json(bool b) : value_(b) {}                                        // NOLINT
  Json(double x) : value_(x) {}                                      // NOLINT
  Json(int x) : value_(static_cast<double>(x)) {}                    // NOLINT
  Json(int64_t x) : value_(static_cast<double>(x)) {}                // NOLINT: rounds beyond 2^53
  Json(const char* s) : value_(std::string(s)) {}                    // NOLINT
  Json(std::string s) : value_(std::move(s)) {}                      // NOLINT
  Json(std::string_view s) : value_(std::string(s)) {}               // NOLINT
  // Any other integer type (unsigned, size_t, long long, ...) is a number;
  // values beyond 2^53 in magnitude are rounded.
  template <typename T>
    requires(std::is_integral_v<T> && !std::is_same_v<T, bool> && !std::is_same_v<T, char>)
  Json(T x) : value_(static_cast<double>(x)) {}  // NOLINT
  // A pointer other than const char* would silently become a bool.
  Json(const void*) = delete;

  // An array holding `elements` (empty by default), an empty object.
  static Json Array(ArrayType elements = {});
  static Json Object();

  Type type() const { return static_cast<Type>(value_.index()); }
  bool is_null() const { return type() == Type::kNull; }
  bool is_bool() const { return type() == Type::kBool; }
  bool is_number() const { return type() == Type::kNumber; }
  bool is_string() const { return type() == Type::kString; }
  bool is_array() const { return type() == Type::kArray; }
  bool is_object() const { return type() == Type::kObject; }

  // The value; a check failure if the type is different.
  bool boolean() const;
  double number() const;
  const std::string& string() const;

  // Arrays. size() is also the number of members of an object.
  const ArrayType& array() const;
  void push_back(Json v);
  size_t size() const;
  const Json& operator[](size_t i) const;  // Checks i < size().
  Json& operator[](size_t i);

  // Objects, in insertion order.
  const ObjectType& items() const;
  // The value of `key`; inserts null at the end if absent. Object only.
  Json& operator[](std::string_view key);
  // The value of `key`, which must be present. Object only.
  const Json& operator[](std::string_view key) const;
  // The value of `key` or nullptr if absent. Object only.
  const Json* Find(std::string_view key) const;
  Json* Find(std::string_view key);
  bool Contains(std::string_view key) const { return Find(key) != nullptr; }
  // Replaces the value of `key` in place, or appends (key, v). Object only.
  void Set(std::string key, Json v);

  // Compact text: {"a":1,"b":[true,null]}. No trailing newline.
  std::string Dump() const;
  // Multi-line text, `indent` (>= 0) spaces per level, one element or member
  // per line, "key": value with one space, empty containers as [] and {}.
  // No trailing newline.
  std::string Pretty(int indent = 2) const;

  // Deep equality. Objects are equal only with the same members in the same
  // order. Numbers compare as doubles (0 == -0, NaN != NaN).
  friend bool operator==(const Json& a, const Json& b);

 private:
  friend class internal::JsonParser;

  // The order matches Type.
  std::variant<std::nullptr_t, bool, double, std::string, ArrayType, ObjectType> value_;
};

// "null", "bool", "number", "string", "array", "object".
const char* JsonTypeName(Json::Type type);

// The deepest nesting of arrays/objects ParseJson accepts: "[[...]]" with 200
// '[' parses, with 201 it is an error.
inline constexpr int kMaxJsonDepth = 200;

// Parses RFC 8259 JSON text; see "Parsing" above. `source` (a file name) is the
// first part of every error message.
StatusOr<Json> ParseJson(std::string_view text, std::string_view source = "json");

// Typed readers for user-written documents.
//
// `obj` is the object found at the dotted `path` ("" for the top level); the
// field is `key` and is named "<path>.<key>" (or "<key>" at the top level) in
// messages. All return INVALID_ARGUMENT:
//   "study: expected an object, got array"            (obj is not an object)
//   "study.doe.size: missing required field"          (key absent)
//   "study.doe.size: expected a number, got string"   (wrong type)
//   "study.doe.size: expected an integer, got 2.5"    (GetInteger)
//   "study.doe.size: 1e+30 is outside the int64 range" (GetInteger)
StatusOr<double> GetNumber(const Json& obj, std::string_view key, std::string_view path);
// An integral number in [-2^63, 2^63). Note that numbers are doubles, so
// integers beyond 2^53 in magnitude have already been rounded.
StatusOr<int64_t> GetInteger(const Json& obj, std::string_view key, std::string_view path);
StatusOr<bool> GetBool(const Json& obj, std::string_view key, std::string_view path);
StatusOr<std::string> GetString(const Json& obj, std::string_view key, std::string_view path);
// The member itself, which must be an array / an object; the pointer points
// into `obj` and lives as long as it does.
StatusOr<const Json*> GetArray(const Json& obj, std::string_view key, std::string_view path);
StatusOr<const Json*> GetObject(const Json& obj, std::string_view key, std::string_view path);

// OK if `obj` is an object whose keys are all in `allowed`. Otherwise
// INVALID_ARGUMENT naming the first offending key, e.g.
//   "study.doe.sise: unknown key (allowed: size, method)"
// or "study.doe: expected an object, got array".
Status CheckKnownKeys(const Json& obj, std::initializer_list<std::string_view> allowed,
                      std::string_view path);
// The same with the allowed keys in a container (a list kept elsewhere).
Status CheckKnownKeys(const Json& obj, std::span<const std::string_view> allowed, std::string_view path);

// "<path>.<key>", or "<key>" when `path` is empty: the name of a field in
// messages.
std::string JsonFieldPath(std::string_view path, std::string_view key);
// "<path>[<index>]": the name of an array element in messages.
std::string JsonElementPath(std::string_view path, size_t index);

}  // namespace hevsize

#endif  // HEVSIZE_ENGINE_COMMON_JSON_H_
