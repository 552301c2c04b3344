// Copyright 2026 The hevsize Authors.
//
// The one logger of every hevsize component: structured lines on stderr.
//
//   log::Logger log("server");
//   log.Info("listening", {{"address", "127.0.0.1:50051"}, {"workers", 4}});
//
// prints, in the default logfmt format,
//
//   ts=2026-12-15T17:00:22.123Z level=info component=server msg="listening" address=127.0.0.1:50051 workers=4
//
// and in the json format (one object per line, keys in the same order)
//
//   {"ts":"2026-12-15T17:00:22.123Z","level":"info","component":"server","msg":"listening","address":"127.0.0.1:50051","workers":4}
//
// Escaping (every key and value, so that one record is always one line):
//   * logfmt: msg is always quoted; another value is quoted when it is empty
//     or holds a space, '=', '"', a backslash, a control character or a byte
//     that is not UTF-8. Inside quotes: \" \\ \n \r \t, other control bytes
//     (< 0x20, 0x7f) and bytes that are not part of valid UTF-8 as \xNN.
//     Valid multi-byte UTF-8 is written as is. A key keeps [A-Za-z0-9_.-]
//     and has every other byte replaced by '_'.
//   * json: RFC 8259 strings: \" \\ \n \r \t \b \f, other control bytes as
//     \u00NN; a byte that is not part of valid UTF-8 becomes U+FFFD (JSON
//     text is Unicode). Integers and booleans are bare; a double is its
//     shortest round-trip form, and "nan"/"inf"/"-inf" (JSON has none) are
//     strings.
//
// Time stamps are UTC, RFC 3339 with milliseconds.
//
// Thread safety: every function here may be called from any thread. Each
// record is formatted outside the lock and written whole (one fwrite under a
// process-wide mutex), so lines of concurrent threads never interleave.
// The configuration (SetFormat, SetMinLevel, SetSink) is process-wide; set
// it at start-up, before the threads that log are started.
#ifndef HEVSIZE_ENGINE_COMMON_LOG_H_
#define HEVSIZE_ENGINE_COMMON_LOG_H_

#include <cstdint>
#include <functional>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>

namespace hevsize::log {

enum class Level : int { kDebug = 0, kInfo = 1, kWarning = 2, kError = 3 };
enum class Format : int { kLogfmt = 0, kJson = 1 };

// "debug", "info", "warning", "error".
const char* LevelName(Level level);
// "logfmt", "json".
const char* FormatName(Format format);
// Inverse of LevelName (also "warn"); nullopt for anything else.
std::optional<Level> ParseLevel(std::string_view name);
// Inverse of FormatName; nullopt for anything else.
std::optional<Format> ParseFormat(std::string_view name);

// One key=value of a record. Strings are escaped; numbers and booleans are
// written bare (in json too).
class Field {
 public:
  enum class Kind { kString, kNumber, kBool, kDouble };

  Field(std::string_view key, std::string_view value) : key_(key), text_(value), kind_(Kind::kString) {}
  Field(std::string_view key, const char* value)
      : key_(key), text_(value != nullptr ? value : ""), kind_(Kind::kString) {}
  Field(std::string_view key, const std::string& value) : key_(key), text_(value), kind_(Kind::kString) {}
  Field(std::string_view key, bool value) : key_(key), text_(value ? "true" : "false"), kind_(Kind::kBool) {}
  template <typename T, typename = std::enable_if_t<std::is_integral_v<T> && !std::is_same_v<T, bool> &&
                                                    !std::is_same_v<T, char>>>
  Field(std::string_view key, T value) : key_(key), text_(std::to_string(value)), kind_(Kind::kNumber) {}
  Field(std::string_view key, double value);

  std::string_view key() const { return key_; }
  // The value's text: the string itself, the decimal integer, "true"/"false",
  // or the double's shortest round-trip form ("nan", "inf", "-inf").
  const std::string& text() const { return text_; }
  Kind kind() const { return kind_; }

 private:
  std::string_view key_;  // keys are literals or outlive the call
  std::string text_;
  Kind kind_;
};

using Fields = std::initializer_list<Field>;

// One complete record line (with its trailing '\n'), in `format`. Pure: the
// time stamp is passed in. Exposed for tests.
std::string FormatRecord(Format format, std::string_view ts, Level level, std::string_view component,
                         std::string_view msg, Fields fields);

// Appends `s` escaped (and quoted when needed; `always_quote` for msg) as a
// logfmt value, or as a JSON string with its quotes.
void AppendLogfmtValue(std::string* out, std::string_view s, bool always_quote);
void AppendJsonString(std::string* out, std::string_view s);

// The current UTC time as "2026-12-15T17:00:22.123Z".
std::string NowTimestamp();

// Process-wide configuration. Defaults: logfmt, Level::kInfo, stderr.
void SetFormat(Format format);
Format CurrentFormat();
void SetMinLevel(Level level);
Level MinLevel();
// Every record line (with its '\n') goes to `sink` instead of stderr; an
// empty function restores stderr. For tests.
void SetSink(std::function<void(std::string_view line)> sink);

// Writes one record when `level` >= MinLevel().
void Write(Level level, std::string_view component, std::string_view msg, Fields fields = {});

// A component's logger: a name and the four levels. Cheap to copy.
class Logger {
 public:
  explicit constexpr Logger(std::string_view component) : component_(component) {}

  void Debug(std::string_view msg, Fields fields = {}) const { Write(Level::kDebug, component_, msg, fields); }
  void Info(std::string_view msg, Fields fields = {}) const { Write(Level::kInfo, component_, msg, fields); }
  void Warning(std::string_view msg, Fields fields = {}) const { Write(Level::kWarning, component_, msg, fields); }
  void Error(std::string_view msg, Fields fields = {}) const { Write(Level::kError, component_, msg, fields); }
  void Log(Level level, std::string_view msg, Fields fields = {}) const { Write(level, component_, msg, fields); }

  std::string_view component() const { return component_; }

 private:
  std::string_view component_;  // a literal
};

}  // namespace hevsize::log

#endif  // HEVSIZE_ENGINE_COMMON_LOG_H_
