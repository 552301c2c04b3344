// Copyright 2026 The hevsize Authors.
#include "engine/common/json.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>
#include <string_view>
#include <system_error>
#include <unordered_set>
#include <utility>

#include "engine/common/check.h"

namespace hevsize {

// ---------------------------------------------------------------------------
// Json
// ---------------------------------------------------------------------------

Json Json::Array(ArrayType elements) {
  Json j;
  j.value_ = std::move(elements);
  return j;
}

Json Json::Object() {
  Json j;
  j.value_ = ObjectType();
  return j;
}

namespace {

// "null", "a bool", ..., "an object".
const char* WithArticle(Json::Type type) {
  switch (type) {
    case Json::Type::kNull: return "null";
    case Json::Type::kBool: return "a bool";
    case Json::Type::kNumber: return "a number";
    case Json::Type::kString: return "a string";
    case Json::Type::kArray: return "an array";
    case Json::Type::kObject: return "an object";
  }
  return "unknown";
}

}  // namespace

const char* JsonTypeName(Json::Type type) {
  switch (type) {
    case Json::Type::kNull: return "null";
    case Json::Type::kBool: return "bool";
    case Json::Type::kNumber: return "number";
    case Json::Type::kString: return "string";
    case Json::Type::kArray: return "array";
    case Json::Type::kObject: return "object";
  }
  return "unknown";
}

bool Json::boolean() const {
  HEVSIZE_CHECK(is_bool()) << "Json::boolean() called on " << WithArticle(type());
  return std::get<bool>(value_);
}

double Json::number() const {
  HEVSIZE_CHECK(is_number()) << "Json::number() called on " << WithArticle(type());
  return std::get<double>(value_);
}

const std::string& Json::string() const {
  HEVSIZE_CHECK(is_string()) << "Json::string() called on " << WithArticle(type());
  return std::get<std::string>(value_);
}

const Json::ArrayType& Json::array() const {
  HEVSIZE_CHECK(is_array()) << "Json::array() called on " << WithArticle(type());
  return std::get<ArrayType>(value_);
}

void Json::push_back(Json v) {
  HEVSIZE_CHECK(is_array()) << "Json::push_back() called on " << WithArticle(type());
  std::get<ArrayType>(value_).push_back(std::move(v));
}

size_t Json::size() const {
  if (is_object()) return std::get<ObjectType>(value_).size();
  HEVSIZE_CHECK(is_array()) << "Json::size() called on " << WithArticle(type());
  return std::get<ArrayType>(value_).size();
}

const Json& Json::operator[](size_t i) const {
  HEVSIZE_CHECK(is_array()) << "Json::operator[](index) called on " << WithArticle(type());
  const ArrayType& a = std::get<ArrayType>(value_);
  HEVSIZE_CHECK(i < a.size()) << "Json array index " << i << " out of range, size " << a.size();
  return a[i];
}

Json& Json::operator[](size_t i) {
  HEVSIZE_CHECK(is_array()) << "Json::operator[](index) called on " << WithArticle(type());
  ArrayType& a = std::get<ArrayType>(value_);
  HEVSIZE_CHECK(i < a.size()) << "Json array index " << i << " out of range, size " << a.size();
  return a[i];
}

const Json::ObjectType& Json::items() const {
  HEVSIZE_CHECK(is_object()) << "Json::items() called on " << WithArticle(type());
  return std::get<ObjectType>(value_);
}

Json& Json::operator[](std::string_view key) {
  HEVSIZE_CHECK(is_object()) << "Json::operator[](\"" << key << "\") called on "
                             << WithArticle(type());
  ObjectType& members = std::get<ObjectType>(value_);
  for (auto& [k, v] : members) {
    if (k == key) return v;
  }
  members.emplace_back(std::string(key), Json());
  return members.back().second;
}

const Json& Json::operator[](std::string_view key) const {
  const Json* v = Find(key);
  HEVSIZE_CHECK(v != nullptr) << "Json object has no key \"" << key << "\"";
  return *v;
}

const Json* Json::Find(std::string_view key) const {
  HEVSIZE_CHECK(is_object()) << "Json::Find(\"" << key << "\") called on " << WithArticle(type());
  for (const auto& [k, v] : std::get<ObjectType>(value_)) {
    if (k == key) return &v;
  }
  return nullptr;
}

Json* Json::Find(std::string_view key) {
  HEVSIZE_CHECK(is_object()) << "Json::Find(\"" << key << "\") called on " << WithArticle(type());
  for (auto& [k, v] : std::get<ObjectType>(value_)) {
    if (k == key) return &v;
  }
  return nullptr;
}

void Json::Set(std::string key, Json v) {
  HEVSIZE_CHECK(is_object()) << "Json::Set(\"" << key << "\") called on " << WithArticle(type());
  ObjectType& members = std::get<ObjectType>(value_);
  for (auto& [k, old] : members) {
    if (k == key) {
      old = std::move(v);
      return;
    }
  }
  members.emplace_back(std::move(key), std::move(v));
}

bool operator==(const Json& a, const Json& b) {
  if (a.type() != b.type()) return false;
  switch (a.type()) {
    case Json::Type::kNull: return true;
    case Json::Type::kBool: return a.boolean() == b.boolean();
    case Json::Type::kNumber: return a.number() == b.number();
    case Json::Type::kString: return a.string() == b.string();
    case Json::Type::kArray: return a.array() == b.array();
    case Json::Type::kObject: return a.items() == b.items();
  }
  return false;
}

// ---------------------------------------------------------------------------
// Serialization
// ---------------------------------------------------------------------------

namespace {

constexpr double kTwoPow53 = 9007199254740992.0;

void AppendNumber(double x, std::string* out) {
  HEVSIZE_CHECK(std::isfinite(x)) << "cannot serialize the non-finite number " << x << " as JSON";
  char buf[64];
  std::to_chars_result r;
  if (x == 0 && std::signbit(x)) {
    out->append("-0");
    return;
  }
  if (std::fabs(x) < kTwoPow53 && x == std::trunc(x)) {
    r = std::to_chars(buf, buf + sizeof(buf), static_cast<int64_t>(x));
  } else {
    r = std::to_chars(buf, buf + sizeof(buf), x);
  }
  HEVSIZE_CHECK(r.ec == std::errc()) << "std::to_chars failed for " << x;
  out->append(buf, r.ptr);
}

void AppendString(std::string_view s, std::string* out) {
  static constexpr char kHex[] = "0123456789abcdef";
  out->push_back('"');
  size_t run_start = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c != '"' && c != '\\') continue;
    out->append(s.data() + run_start, i - run_start);
    run_start = i + 1;
    switch (c) {
      case '"': out->append("\\\""); break;
      case '\\': out->append("\\\\"); break;
      case '\b': out->append("\\b"); break;
      case '\f': out->append("\\f"); break;
      case '\n': out->append("\\n"); break;
      case '\r': out->append("\\r"); break;
      case '\t': out->append("\\t"); break;
      default: {
        const char esc[] = {'\\', 'u', '0', '0', kHex[c >> 4], kHex[c & 0xF]};
        out->append(esc, sizeof(esc));
      }
    }
  }
  out->append(s.data() + run_start, s.size() - run_start);
  out->push_back('"');
}

// indent < 0: compact.
void AppendValue(const Json& v, int indent, int level, std::string* out) {
  auto newline = [&](int lvl) {
    out->push_back('\n');
    out->append(static_cast<size_t>(indent) * static_cast<size_t>(lvl), ' ');
  };
  switch (v.type()) {
    case Json::Type::kNull: out->append("null"); return;
    case Json::Type::kBool: out->append(v.boolean() ? "true" : "false"); return;
    case Json::Type::kNumber: AppendNumber(v.number(), out); return;
    case Json::Type::kString: AppendString(v.string(), out); return;
    case Json::Type::kArray: {
      const Json::ArrayType& a = v.array();
      out->push_back('[');
      for (size_t i = 0; i < a.size(); ++i) {
        if (i > 0) out->push_back(',');
        if (indent >= 0) newline(level + 1);
        AppendValue(a[i], indent, level + 1, out);
      }
      if (indent >= 0 && !a.empty()) newline(level);
      out->push_back(']');
      return;
    }
    case Json::Type::kObject: {
      const Json::ObjectType& members = v.items();
      out->push_back('{');
      for (size_t i = 0; i < members.size(); ++i) {
        if (i > 0) out->push_back(',');
        if (indent >= 0) newline(level + 1);
        AppendString(members[i].first, out);
        out->append(indent >= 0 ? ": " : ":");
        AppendValue(members[i].second, indent, level + 1, out);
      }
      if (indent >= 0 && !members.empty()) newline(level);
      out->push_back('}');
      return;
    }
  }
}

}  // namespace

std::string Json::Dump() const {
  std::string out;
  AppendValue(*this, -1, 0, &out);
  return out;
}

std::string Json::Pretty(int indent) const {
  HEVSIZE_CHECK(indent >= 0) << "Json::Pretty(indent = " << indent << ")";
  std::string out;
  AppendValue(*this, indent, 0, &out);
  return out;
}

// ---------------------------------------------------------------------------
// Parsing
// ---------------------------------------------------------------------------

namespace {

bool IsDigit(char c) { return c >= '0' && c <= '9'; }
bool IsAlpha(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); }

// At most `max_chars` characters of `token`, with "..." when cut.
std::string Abbreviate(std::string_view token, size_t max_chars = 40) {
  if (token.size() <= max_chars) return std::string(token);
  return std::string(token.substr(0, max_chars)) + "...";
}

// How a character appears in a message: 'x', or U+XXXX / byte 0xNN.
std::string DescribeChar(std::string_view text, size_t pos) {
  const unsigned char c = static_cast<unsigned char>(text[pos]);
  char buf[32];
  if (c >= 0x21 && c < 0x7F) {
    std::snprintf(buf, sizeof(buf), "'%c'", c);
  } else if (c < 0x80) {
    std::snprintf(buf, sizeof(buf), "U+%04X", c);
  } else {
    std::snprintf(buf, sizeof(buf), "byte 0x%02X", c);
  }
  return buf;
}

// Length of the valid UTF-8 sequence starting at text[pos] (a byte >= 0x80),
// or 0 if it is invalid (overlong, surrogate, > U+10FFFF, truncated).
size_t Utf8SequenceLength(std::string_view text, size_t pos) {
  const auto byte = [&](size_t i) -> unsigned {
    return i < text.size() ? static_cast<unsigned char>(text[i]) : 0u;
  };
  const auto cont = [&](size_t i) { return (byte(i) & 0xC0) == 0x80; };
  const unsigned b0 = byte(pos);
  if (b0 >= 0xC2 && b0 <= 0xDF) return cont(pos + 1) ? 2 : 0;
  if (b0 >= 0xE0 && b0 <= 0xEF) {
    const unsigned b1 = byte(pos + 1);
    if (b0 == 0xE0 && b1 < 0xA0) return 0;  // Overlong.
    if (b0 == 0xED && b1 > 0x9F) return 0;  // U+D800..U+DFFF.
    return cont(pos + 1) && cont(pos + 2) ? 3 : 0;
  }
  if (b0 >= 0xF0 && b0 <= 0xF4) {
    const unsigned b1 = byte(pos + 1);
    if (b0 == 0xF0 && b1 < 0x90) return 0;  // Overlong.
    if (b0 == 0xF4 && b1 > 0x8F) return 0;  // > U+10FFFF.
    return cont(pos + 1) && cont(pos + 2) && cont(pos + 3) ? 4 : 0;
  }
  return 0;
}

void AppendUtf8(uint32_t cp, std::string* out) {
  if (cp < 0x80) {
    out->push_back(static_cast<char>(cp));
  } else if (cp < 0x800) {
    out->push_back(static_cast<char>(0xC0 | (cp >> 6)));
    out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  } else if (cp < 0x10000) {
    out->push_back(static_cast<char>(0xE0 | (cp >> 12)));
    out->push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  } else {
    out->push_back(static_cast<char>(0xF0 | (cp >> 18)));
    out->push_back(static_cast<char>(0x80 | ((cp >> 12) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  }
}

}  // namespace

namespace internal {

class JsonParser {
 public:
  JsonParser(std::string_view text, std::string_view source) : text_(text), source_(source) {}

  StatusOr<Json> Parse() {
    // A UTF-8 byte order mark may be ignored (RFC 8259, section 8.1).
    if (text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;
    Json value;
    SkipWhitespace();
    HEVSIZE_RETURN_IF_ERROR(ParseValue(&value, 0));
    SkipWhitespace();
    if (pos_ < text_.size()) {
      return Error(pos_, "unexpected ", DescribeChar(text_, pos_), " after the JSON value");
    }
    return value;
  }

 private:
  bool AtEnd() const { return pos_ >= text_.size(); }
  char Peek() const { return text_[pos_]; }

  void SkipWhitespace() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c != ' ' && c != '\t' && c != '\n' && c != '\r') return;
      ++pos_;
    }
  }

  // "<source>:<line>:<col>: <problem>" for the character at `pos`.
  // The problem is the concatenation of `parts` (strings, string_views, C strings).
  template <typename... Parts>
  Status Error(size_t pos, const Parts&... parts) const {
    size_t line = 1;
    size_t col = 1;
    for (size_t i = 0; i < pos && i < text_.size(); ++i) {
      const unsigned char c = static_cast<unsigned char>(text_[i]);
      if (c == '\n') {
        ++line;
        col = 1;
      } else if ((c & 0xC0) != 0x80) {  // Not a UTF-8 continuation byte.
        ++col;
      }
    }
    std::string m(source_);
    m += ':';
    m += std::to_string(line);
    m += ':';
    m += std::to_string(col);
    m += ": ";
    (m += ... += parts);
    return InvalidArgumentError(std::move(m));
  }

  Status ErrorAtEnd(std::string_view what) const {
    return Error(text_.size(), what, ", got end of input");
  }

  // Parses the value starting at pos_ (no leading whitespace); `depth` is the
  // number of enclosing arrays/objects.
  Status ParseValue(Json* out, int depth) {
    if (AtEnd()) return ErrorAtEnd("expected a JSON value");
    const char c = Peek();
    switch (c) {
      case '{': return ParseObject(out, depth + 1);
      case '[': return ParseArray(out, depth + 1);
      case '"': {
        std::string s;
        HEVSIZE_RETURN_IF_ERROR(ParseString(&s));
        *out = Json(std::move(s));
        return OkStatus();
      }
      default: break;
    }
    if (c == '-' || IsDigit(c)) return ParseNumber(out);
    if (IsAlpha(c)) return ParseLiteral(out);
    if (c == '+') return Error(pos_, "numbers may not start with '+'");
    if (c == '.') return Error(pos_, "numbers must have a digit before '.'");
    return Error(pos_, "expected a JSON value, got ", DescribeChar(text_, pos_));
  }

  Status ParseLiteral(Json* out) {
    const size_t start = pos_;
    while (!AtEnd() && (IsAlpha(Peek()) || IsDigit(Peek()) || Peek() == '_')) ++pos_;
    const std::string_view word = text_.substr(start, pos_ - start);
    if (word == "null") {
      *out = Json();
    } else if (word == "true") {
      *out = Json(true);
    } else if (word == "false") {
      *out = Json(false);
    } else if (word == "NaN" || word == "nan" || word == "Infinity" || word == "inf" ||
               word == "infinity") {
      return Error(start, "'", word, "' is not valid JSON (JSON numbers are finite)");
    } else {
      return Error(start, "invalid literal '", Abbreviate(word),
                   "' (expected a value: an object, array, string, number, true, "
                   "false or null; strings need double quotes)");
    }
    return OkStatus();
  }

  Status ParseNumber(Json* out) {
    const size_t start = pos_;
    if (Peek() == '-') {
      ++pos_;
      if (!AtEnd() && IsAlpha(Peek())) {
        const size_t word_start = pos_;
        while (!AtEnd() && IsAlpha(Peek())) ++pos_;
        const std::string_view word = text_.substr(word_start, pos_ - word_start);
        if (word == "Infinity" || word == "inf" || word == "infinity" || word == "NaN" ||
            word == "nan") {
          return Error(start, "'-", word, "' is not valid JSON (JSON numbers are finite)");
        }
        return Error(word_start, "expected a digit after '-'");
      }
      if (AtEnd() || !IsDigit(Peek())) return Error(pos_, "expected a digit after '-'");
    }
    // Integer part: 0 | [1-9][0-9]*.
    const size_t int_start = pos_;
    if (Peek() == '0') {
      ++pos_;
      if (!AtEnd() && IsDigit(Peek())) {
        while (!AtEnd() && IsDigit(Peek())) ++pos_;
        return Error(start, "leading zeros are not allowed in number '",
                     Abbreviate(text_.substr(start, pos_ - start)), "'");
      }
    } else {
      while (!AtEnd() && IsDigit(Peek())) ++pos_;
    }
    const size_t int_len = pos_ - int_start;
    size_t frac_start = pos_;
    size_t frac_len = 0;
    if (!AtEnd() && Peek() == '.') {
      ++pos_;
      frac_start = pos_;
      if (AtEnd() || !IsDigit(Peek())) return Error(pos_, "expected a digit after '.' in number");
      while (!AtEnd() && IsDigit(Peek())) ++pos_;
      frac_len = pos_ - frac_start;
    }
    bool exp_negative = false;
    int64_t exponent = 0;  // Saturated at +-10^9: far beyond the double range.
    if (!AtEnd() && (Peek() == 'e' || Peek() == 'E')) {
      ++pos_;
      if (!AtEnd() && (Peek() == '+' || Peek() == '-')) {
        exp_negative = Peek() == '-';
        ++pos_;
      }
      if (AtEnd() || !IsDigit(Peek())) return Error(pos_, "expected a digit in the exponent");
      while (!AtEnd() && IsDigit(Peek())) {
        if (exponent < 1000000000) exponent = exponent * 10 + (Peek() - '0');
        ++pos_;
      }
    }
    const std::string_view token = text_.substr(start, pos_ - start);
    double value = 0;
    const auto r = std::from_chars(token.data(), token.data() + token.size(), value);
    if (r.ec == std::errc::result_out_of_range) {
      // Overflow is an error; underflow rounds to a signed zero. The decimal
      // exponent of the leading significant digit tells which.
      int64_t lead = -1;  // Index of the first nonzero digit in int+frac digits.
      for (size_t i = 0; i < int_len + frac_len; ++i) {
        const char d = i < int_len ? text_[int_start + i] : text_[frac_start + (i - int_len)];
        if (d != '0') {
          lead = static_cast<int64_t>(i);
          break;
        }
      }
      const int64_t magnitude =
          static_cast<int64_t>(int_len) - 1 - lead + (exp_negative ? -exponent : exponent);
      if (lead >= 0 && magnitude > 0) {
        return Error(start, "number '", Abbreviate(token), "' is out of range for a double");
      }
      value = token[0] == '-' ? -0.0 : 0.0;
    } else if (r.ec != std::errc() || r.ptr != token.data() + token.size()) {
      return Error(start, "invalid number '", Abbreviate(token), "'");  // Not expected.
    }
    *out = Json(value);
    return OkStatus();
  }

  // Four hex digits at pos_ (after "\u"), advancing past them.
  Status ParseHex4(size_t escape_pos, uint32_t* out) {
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) {
      if (AtEnd()) return Error(escape_pos, "\\u escape needs 4 hex digits");
      const char c = Peek();
      uint32_t d;
      if (c >= '0' && c <= '9') {
        d = c - '0';
      } else if (c >= 'a' && c <= 'f') {
        d = c - 'a' + 10;
      } else if (c >= 'A' && c <= 'F') {
        d = c - 'A' + 10;
      } else {
        return Error(escape_pos, "\\u escape needs 4 hex digits");
      }
      v = v * 16 + d;
      ++pos_;
    }
    *out = v;
    return OkStatus();
  }

  // Parses the string starting at pos_ (at the opening quote).
  Status ParseString(std::string* out) {
    const size_t open = pos_;
    ++pos_;
    while (true) {
      // Copy a run of plain ASCII characters at once.
      const size_t run = pos_;
      while (!AtEnd()) {
        const unsigned char c = static_cast<unsigned char>(Peek());
        if (c < 0x20 || c == '"' || c == '\\' || c >= 0x80) break;
        ++pos_;
      }
      out->append(text_.data() + run, pos_ - run);
      if (AtEnd()) return Error(open, "unterminated string");
      const unsigned char c = static_cast<unsigned char>(Peek());
      if (c == '"') {
        ++pos_;
        return OkStatus();
      }
      if (c < 0x20) {
        char buf[96];
        std::snprintf(buf, sizeof(buf),
                      "unescaped control character U+%04X in string (write it as an escape, "
                      "e.g. \\n or \\u%04x)",
                      c, c);
        return Error(pos_, buf);
      }
      if (c >= 0x80) {
        const size_t n = Utf8SequenceLength(text_, pos_);
        if (n == 0) return Error(pos_, "invalid UTF-8 in string (", DescribeChar(text_, pos_), ")");
        out->append(text_.data() + pos_, n);
        pos_ += n;
        continue;
      }
      // A backslash escape.
      const size_t escape_pos = pos_;
      ++pos_;
      if (AtEnd()) return Error(open, "unterminated string");
      const char e = Peek();
      ++pos_;
      switch (e) {
        case '"': out->push_back('"'); break;
        case '\\': out->push_back('\\'); break;
        case '/': out->push_back('/'); break;
        case 'b': out->push_back('\b'); break;
        case 'f': out->push_back('\f'); break;
        case 'n': out->push_back('\n'); break;
        case 'r': out->push_back('\r'); break;
        case 't': out->push_back('\t'); break;
        case 'u': {
          uint32_t cp = 0;
          HEVSIZE_RETURN_IF_ERROR(ParseHex4(escape_pos, &cp));
          if (cp >= 0xDC00 && cp <= 0xDFFF) {
            char buf[96];
            std::snprintf(buf, sizeof(buf),
                          "lone low surrogate \\u%04X in string (not preceded by \\uD800-\\uDBFF)",
                          static_cast<unsigned>(cp));
            return Error(escape_pos, buf);
          }
          if (cp >= 0xD800 && cp <= 0xDBFF) {
            uint32_t low = 0;
            const bool has_escape = text_.substr(pos_, 2) == "\\u";
            if (has_escape) {
              const size_t low_pos = pos_;
              pos_ += 2;
              HEVSIZE_RETURN_IF_ERROR(ParseHex4(low_pos, &low));
            }
            if (!has_escape || low < 0xDC00 || low > 0xDFFF) {
              char buf[112];
              std::snprintf(buf, sizeof(buf),
                            "lone high surrogate \\u%04X in string (not followed by "
                            "\\uDC00-\\uDFFF)",
                            static_cast<unsigned>(cp));
              return Error(escape_pos, buf);
            }
            cp = 0x10000 + ((cp - 0xD800) << 10) + (low - 0xDC00);
          }
          AppendUtf8(cp, out);
          break;
        }
        default: {
          constexpr std::string_view kValid =
              " in string (valid: \\\" \\\\ \\/ \\b \\f \\n \\r \\t \\uXXXX)";
          const unsigned char ue = static_cast<unsigned char>(e);
          if (ue >= 0x21 && ue < 0x7F) {
            return Error(escape_pos, "invalid escape '\\", std::string_view(&e, 1), "'", kValid);
          }
          return Error(escape_pos, "invalid escape: '\\' followed by ",
                       DescribeChar(text_, pos_ - 1), kValid);
        }
      }
    }
  }

  Status CheckDepth(int depth) const {
    if (depth > kMaxJsonDepth) {
      return Error(pos_, "nesting deeper than ", std::to_string(kMaxJsonDepth), " arrays/objects");
    }
    return OkStatus();
  }

  Status ParseArray(Json* out, int depth) {
    HEVSIZE_RETURN_IF_ERROR(CheckDepth(depth));
    ++pos_;  // '['
    Json::ArrayType elements;
    SkipWhitespace();
    if (!AtEnd() && Peek() == ']') {
      ++pos_;
      *out = Json::Array();
      return OkStatus();
    }
    while (true) {
      SkipWhitespace();
      if (!AtEnd() && Peek() == ']') return Error(pos_, "trailing ',' before ']' in array");
      Json element;
      HEVSIZE_RETURN_IF_ERROR(ParseValue(&element, depth));
      elements.push_back(std::move(element));
      SkipWhitespace();
      if (AtEnd()) return ErrorAtEnd("expected ',' or ']' after array element");
      if (Peek() == ',') {
        ++pos_;
        continue;
      }
      if (Peek() == ']') {
        ++pos_;
        break;
      }
      return Error(pos_, "expected ',' or ']' after array element");
    }
    *out = Json::Array(std::move(elements));
    return OkStatus();
  }

  Status ParseObject(Json* out, int depth) {
    HEVSIZE_RETURN_IF_ERROR(CheckDepth(depth));
    ++pos_;  // '{'
    Json::ObjectType members;
    // Keys seen so far; the linear scan of small objects is cheaper.
    std::unordered_set<std::string> seen;
    constexpr size_t kLinearScanMax = 16;
    SkipWhitespace();
    if (!AtEnd() && Peek() == '}') {
      ++pos_;
      *out = Json::Object();
      return OkStatus();
    }
    while (true) {
      SkipWhitespace();
      if (AtEnd()) return ErrorAtEnd("expected '\"' to begin an object key");
      if (Peek() != '"') {
        if (Peek() == '}') return Error(pos_, "trailing ',' before '}' in object");
        return Error(pos_, "expected '\"' to begin an object key, got ", DescribeChar(text_, pos_),
                     " (keys need double quotes)");
      }
      const size_t key_pos = pos_;
      std::string key;
      HEVSIZE_RETURN_IF_ERROR(ParseString(&key));
      bool duplicate = false;
      if (members.size() < kLinearScanMax) {
        for (const auto& member : members) duplicate = duplicate || member.first == key;
      } else {
        if (seen.empty()) {
          for (const auto& member : members) seen.insert(member.first);
        }
        duplicate = !seen.insert(key).second;
      }
      if (duplicate) return Error(key_pos, "duplicate object key \"", Abbreviate(key), "\"");
      SkipWhitespace();
      if (AtEnd()) return ErrorAtEnd("expected ':' after object key");
      if (Peek() != ':') return Error(pos_, "expected ':' after object key");
      ++pos_;
      SkipWhitespace();
      Json value;
      HEVSIZE_RETURN_IF_ERROR(ParseValue(&value, depth));
      members.emplace_back(std::move(key), std::move(value));
      SkipWhitespace();
      if (AtEnd()) return ErrorAtEnd("expected ',' or '}' after object member");
      if (Peek() == ',') {
        ++pos_;
        continue;
      }
      if (Peek() == '}') {
        ++pos_;
        break;
      }
      return Error(pos_, "expected ',' or '}' after object member");
    }
    out->value_ = std::move(members);
    return OkStatus();
  }

  std::string_view text_;
  std::string_view source_;
  size_t pos_ = 0;
};

}  // namespace internal

StatusOr<Json> ParseJson(std::string_view text, std::string_view source) {
  return internal::JsonParser(text, source).Parse();
}

// ---------------------------------------------------------------------------
// Typed readers
// ---------------------------------------------------------------------------

std::string JsonFieldPath(std::string_view path, std::string_view key) {
  if (path.empty()) return std::string(key);
  std::string p(path);
  p += '.';
  p += key;
  return p;
}

std::string JsonElementPath(std::string_view path, size_t index) {
  return std::string(path) + "[" + std::to_string(index) + "]";
}

namespace {

std::string Where(std::string_view path) { return path.empty() ? "top level" : std::string(path); }

// The member `key` of `obj` with type `type`, or an error.
StatusOr<const Json*> GetTyped(const Json& obj, std::string_view key, std::string_view path,
                               Json::Type type) {
  if (!obj.is_object()) {
    return InvalidArgumentError(Where(path) + ": expected an object, got " +
                                JsonTypeName(obj.type()));
  }
  const Json* v = obj.Find(key);
  if (v == nullptr)
    return InvalidArgumentError(JsonFieldPath(path, key) + ": missing required field");
  if (v->type() != type) {
    return InvalidArgumentError(JsonFieldPath(path, key) + ": expected " + WithArticle(type) +
                                ", got " + JsonTypeName(v->type()));
  }
  return v;
}

}  // namespace

StatusOr<double> GetNumber(const Json& obj, std::string_view key, std::string_view path) {
  HEVSIZE_ASSIGN_OR_RETURN(const Json* v, GetTyped(obj, key, path, Json::Type::kNumber));
  return v->number();
}

StatusOr<int64_t> GetInteger(const Json& obj, std::string_view key, std::string_view path) {
  HEVSIZE_ASSIGN_OR_RETURN(const Json* v, GetTyped(obj, key, path, Json::Type::kNumber));
  const double x = v->number();
  if (x != std::trunc(x)) {
    return InvalidArgumentError(JsonFieldPath(path, key) + ": expected an integer, got " +
                                Json(x).Dump());
  }
  // [-2^63, 2^63), both bounds exact in double.
  if (!(x >= -9223372036854775808.0 && x < 9223372036854775808.0)) {
    return InvalidArgumentError(JsonFieldPath(path, key) + ": " + Json(x).Dump() +
                                " is outside the int64 range");
  }
  return static_cast<int64_t>(x);
}

StatusOr<bool> GetBool(const Json& obj, std::string_view key, std::string_view path) {
  HEVSIZE_ASSIGN_OR_RETURN(const Json* v, GetTyped(obj, key, path, Json::Type::kBool));
  return v->boolean();
}

StatusOr<std::string> GetString(const Json& obj, std::string_view key, std::string_view path) {
  HEVSIZE_ASSIGN_OR_RETURN(const Json* v, GetTyped(obj, key, path, Json::Type::kString));
  return v->string();
}

StatusOr<const Json*> GetArray(const Json& obj, std::string_view key, std::string_view path) {
  return GetTyped(obj, key, path, Json::Type::kArray);
}

StatusOr<const Json*> GetObject(const Json& obj, std::string_view key, std::string_view path) {
  return GetTyped(obj, key, path, Json::Type::kObject);
}

Status CheckKnownKeys(const Json& obj, std::initializer_list<std::string_view> allowed,
                      std::string_view path) {
  return CheckKnownKeys(obj, std::span<const std::string_view>(allowed.begin(), allowed.size()), path);
}

Status CheckKnownKeys(const Json& obj, std::span<const std::string_view> allowed, std::string_view path) {
  if (!obj.is_object()) {
    return InvalidArgumentError(Where(path) + ": expected an object, got " +
                                JsonTypeName(obj.type()));
  }
  for (const auto& [key, value] : obj.items()) {
    bool known = false;
    for (std::string_view a : allowed) {
      if (a == key) {
        known = true;
        break;
      }
    }
    if (known) continue;
    std::string m = JsonFieldPath(path, key) + ": unknown key (allowed: ";
    bool first = true;
    for (std::string_view a : allowed) {
      if (!first) m += ", ";
      m += a;
      first = false;
    }
    if (first) m += "none";
    m += ")";
    return InvalidArgumentError(std::move(m));
  }
  return OkStatus();
}

}  // namespace hevsize
