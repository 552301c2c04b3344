// Copyright 2026 The hevsize Authors.
#include "engine/common/log.h"

#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <mutex>
#include <utility>

namespace hevsize::log {
namespace {

std::atomic<int> g_format{static_cast<int>(Format::kLogfmt)};
std::atomic<int> g_min_level{static_cast<int>(Level::kInfo)};

std::mutex& SinkMutex() {
  static std::mutex mu;
  return mu;
}
std::function<void(std::string_view)>& Sink() {
  static std::function<void(std::string_view)> sink;
  return sink;
}

constexpr char kHex[] = "0123456789abcdef";

// Length of the valid UTF-8 sequence starting at s[i] (1..4), or 0 when the
// bytes there are not valid UTF-8 (a stray continuation byte, a truncated or
// overlong sequence, a surrogate, a code point above U+10FFFF). ASCII is 1.
size_t Utf8SequenceLength(std::string_view s, size_t i) {
  const auto b = [&](size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = b(i);
  if (c < 0x80) return 1;
  size_t n;
  unsigned char lo = 0x80, hi = 0xbf;  // range of the second byte
  if (c >= 0xc2 && c <= 0xdf) {
    n = 2;
  } else if (c >= 0xe0 && c <= 0xef) {
    n = 3;
    if (c == 0xe0) lo = 0xa0;  // overlong
    if (c == 0xed) hi = 0x9f;  // surrogates
  } else if (c >= 0xf0 && c <= 0xf4) {
    n = 4;
    if (c == 0xf0) lo = 0x90;  // overlong
    if (c == 0xf4) hi = 0x8f;  // above U+10FFFF
  } else {
    return 0;
  }
  if (i + n > s.size()) return 0;
  if (b(i + 1) < lo || b(i + 1) > hi) return 0;
  for (size_t k = 2; k < n; ++k) {
    if (b(i + k) < 0x80 || b(i + k) > 0xbf) return 0;
  }
  return n;
}

bool LogfmtNeedsQuotes(std::string_view s) {
  if (s.empty()) return true;
  for (size_t i = 0; i < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c <= 0x20 || c == '=' || c == '"' || c == '\\' || c == 0x7f) return true;
    const size_t n = Utf8SequenceLength(s, i);
    if (n == 0) return true;
    i += n;
  }
  return false;
}

void AppendLogfmtKey(std::string* out, std::string_view key) {
  if (key.empty()) {
    out->push_back('_');
    return;
  }
  for (const char ch : key) {
    const bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') || ch == '_' ||
                    ch == '.' || ch == '-';
    out->push_back(ok ? ch : '_');
  }
}

void AppendFieldJson(std::string* out, const Field& f) {
  AppendJsonString(out, f.key());
  out->push_back(':');
  switch (f.kind()) {
    case Field::Kind::kNumber:
    case Field::Kind::kBool:
      out->append(f.text());
      return;
    case Field::Kind::kDouble:
      if (f.text() == "nan" || f.text() == "inf" || f.text() == "-inf") {
        AppendJsonString(out, f.text());
      } else {
        out->append(f.text());
      }
      return;
    case Field::Kind::kString:
      AppendJsonString(out, f.text());
      return;
  }
}

}  // namespace

const char* LevelName(Level level) {
  switch (level) {
    case Level::kDebug:
      return "debug";
    case Level::kInfo:
      return "info";
    case Level::kWarning:
      return "warning";
    case Level::kError:
      return "error";
  }
  return "info";
}

const char* FormatName(Format format) { return format == Format::kJson ? "json" : "logfmt"; }

std::optional<Level> ParseLevel(std::string_view name) {
  if (name == "debug") return Level::kDebug;
  if (name == "info") return Level::kInfo;
  if (name == "warning" || name == "warn") return Level::kWarning;
  if (name == "error") return Level::kError;
  return std::nullopt;
}

std::optional<Format> ParseFormat(std::string_view name) {
  if (name == "logfmt") return Format::kLogfmt;
  if (name == "json") return Format::kJson;
  return std::nullopt;
}

Field::Field(std::string_view key, double value) : key_(key), kind_(Kind::kDouble) {
  if (std::isnan(value)) {
    text_ = "nan";
  } else if (std::isinf(value)) {
    text_ = value > 0 ? "inf" : "-inf";
  } else {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, value);
    text_.assign(buf, r.ptr);
  }
}

namespace {

// The one escaping loop of both formats: a quoted string with \" \\ \n \r \t
// (and, for JSON, \b \f); other control bytes as \xNN (logfmt) or \u00NN
// (JSON); a byte that starts no valid UTF-8 sequence as \xNN (logfmt) or
// U+FFFD (JSON, which must stay valid UTF-8).
void AppendQuoted(std::string* out, std::string_view s, Format format) {
  const bool json = format == Format::kJson;
  out->push_back('"');
  for (size_t i = 0; i < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    const char* escape = nullptr;
    switch (c) {
      case '"': escape = "\\\""; break;
      case '\\': escape = "\\\\"; break;
      case '\n': escape = "\\n"; break;
      case '\r': escape = "\\r"; break;
      case '\t': escape = "\\t"; break;
      case '\b': escape = json ? "\\b" : nullptr; break;
      case '\f': escape = json ? "\\f" : nullptr; break;
      default: break;
    }
    if (escape != nullptr) {
      out->append(escape);
      ++i;
      continue;
    }
    const size_t n = Utf8SequenceLength(s, i);
    const bool control = c < 0x20 || (!json && c == 0x7f);
    if (control || (n == 0 && !json)) {
      out->append(json ? "\\u00" : "\\x");
      out->push_back(kHex[c >> 4]);
      out->push_back(kHex[c & 0xf]);
      ++i;
    } else if (n == 0) {
      out->append("\xef\xbf\xbd");  // U+FFFD REPLACEMENT CHARACTER
      ++i;
    } else {
      out->append(s.substr(i, n));
      i += n;
    }
  }
  out->push_back('"');
}

}  // namespace

void AppendLogfmtValue(std::string* out, std::string_view s, bool always_quote) {
  if (!always_quote && !LogfmtNeedsQuotes(s)) {
    out->append(s);
    return;
  }
  AppendQuoted(out, s, Format::kLogfmt);
}

void AppendJsonString(std::string* out, std::string_view s) { AppendQuoted(out, s, Format::kJson); }

std::string FormatRecord(Format format, std::string_view ts, Level level, std::string_view component,
                         std::string_view msg, Fields fields) {
  std::string out;
  out.reserve(96 + msg.size() + 24 * fields.size());
  if (format == Format::kJson) {
    out.append("{\"ts\":");
    AppendJsonString(&out, ts);
    out.append(",\"level\":\"");
    out.append(LevelName(level));
    out.append("\",\"component\":");
    AppendJsonString(&out, component);
    out.append(",\"msg\":");
    AppendJsonString(&out, msg);
    for (const Field& f : fields) {
      out.push_back(',');
      AppendFieldJson(&out, f);
    }
    out.append("}\n");
    return out;
  }
  out.append("ts=");
  AppendLogfmtValue(&out, ts, false);
  out.append(" level=");
  out.append(LevelName(level));
  out.append(" component=");
  AppendLogfmtValue(&out, component, false);
  out.append(" msg=");
  AppendLogfmtValue(&out, msg, true);
  for (const Field& f : fields) {
    out.push_back(' ');
    AppendLogfmtKey(&out, f.key());
    out.push_back('=');
    AppendLogfmtValue(&out, f.text(), false);
  }
  out.push_back('\n');
  return out;
}

std::string NowTimestamp() {
  const auto now = std::chrono::system_clock::now();
  const std::int64_t ms_total =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count();
  const std::time_t t = static_cast<std::time_t>(ms_total / 1000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[40];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday,
                tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms_total % 1000));
  return buf;
}

void SetFormat(Format format) { g_format.store(static_cast<int>(format), std::memory_order_relaxed); }
Format CurrentFormat() { return static_cast<Format>(g_format.load(std::memory_order_relaxed)); }
void SetMinLevel(Level level) { g_min_level.store(static_cast<int>(level), std::memory_order_relaxed); }
Level MinLevel() { return static_cast<Level>(g_min_level.load(std::memory_order_relaxed)); }

void SetSink(std::function<void(std::string_view line)> sink) {
  std::lock_guard<std::mutex> lock(SinkMutex());
  Sink() = std::move(sink);
}

void Write(Level level, std::string_view component, std::string_view msg, Fields fields) {
  if (static_cast<int>(level) < g_min_level.load(std::memory_order_relaxed)) return;
  const std::string line = FormatRecord(CurrentFormat(), NowTimestamp(), level, component, msg, fields);
  std::lock_guard<std::mutex> lock(SinkMutex());
  if (Sink()) {
    Sink()(line);
    return;
  }
  std::fwrite(line.data(), 1, line.size(), stderr);
  std::fflush(stderr);
}

}  // namespace hevsize::log
