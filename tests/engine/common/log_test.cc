// Copyright 2026 The hevsize Authors.
#include "engine/common/log.h"

#include <limits>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/common/json.h"
#include "tests/test_support.h"

namespace hevsize::log {
namespace {

using ::testing::HasSubstr;
using ::testing::MatchesRegex;
using ::hevsize::testing::IsOk;

constexpr char kTs[] = "2026-12-15T17:00:22.123Z";

std::string Logfmt(std::string_view value) {
  std::string out;
  AppendLogfmtValue(&out, value, false);
  return out;
}
std::string Json1(std::string_view value) {
  std::string out;
  AppendJsonString(&out, value);
  return out;
}

// Captures the records written while it lives; restores the defaults after.
class Capture {
 public:
  Capture() {
    SetSink([this](std::string_view line) {
      std::lock_guard<std::mutex> lock(mu_);
      lines_.emplace_back(line);
    });
  }
  ~Capture() {
    SetSink({});
    SetFormat(Format::kLogfmt);
    SetMinLevel(Level::kInfo);
  }
  std::vector<std::string> lines() {
    std::lock_guard<std::mutex> lock(mu_);
    return lines_;
  }

 private:
  std::mutex mu_;
  std::vector<std::string> lines_;
};

TEST(LogFormat, LogfmtRecord) {
  EXPECT_EQ(FormatRecord(Format::kLogfmt, kTs, Level::kInfo, "server", "listening",
                         {{"address", "127.0.0.1:50051"}, {"workers", 4}, {"db", "/tmp/a b.db"}}),
            "ts=2026-12-15T17:00:22.123Z level=info component=server msg=\"listening\" address=127.0.0.1:50051 "
            "workers=4 db=\"/tmp/a b.db\"\n");
}

TEST(LogFormat, JsonRecord) {
  EXPECT_EQ(FormatRecord(Format::kJson, kTs, Level::kWarning, "rpc", "call",
                         {{"method", "/a.B/C"}, {"ok", false}, {"ms", 1.5}, {"n", -3}}),
            "{\"ts\":\"2026-12-15T17:00:22.123Z\",\"level\":\"warning\",\"component\":\"rpc\",\"msg\":\"call\","
            "\"method\":\"/a.B/C\",\"ok\":false,\"ms\":1.5,\"n\":-3}\n");
}

TEST(LogFormat, LevelNamesRoundTrip) {
  for (Level l : {Level::kDebug, Level::kInfo, Level::kWarning, Level::kError}) {
    EXPECT_EQ(ParseLevel(LevelName(l)), l);
  }
  EXPECT_EQ(ParseLevel("warn"), Level::kWarning);
  EXPECT_EQ(ParseLevel("INFO"), std::nullopt);
  EXPECT_EQ(ParseFormat("json"), Format::kJson);
  EXPECT_EQ(ParseFormat("logfmt"), Format::kLogfmt);
  EXPECT_EQ(ParseFormat("text"), std::nullopt);
}

TEST(LogFormat, DoublesAreShortestRoundTrip) {
  EXPECT_EQ(Field("x", 0.1).text(), "0.1");
  EXPECT_EQ(Field("x", 25.733071842110927).text(), "25.733071842110927");
  EXPECT_EQ(Field("x", 3.0).text(), "3");
  EXPECT_EQ(Field("x", std::numeric_limits<double>::quiet_NaN()).text(), "nan");
  EXPECT_EQ(Field("x", -std::numeric_limits<double>::infinity()).text(), "-inf");
  // JSON has no NaN: the value becomes a string.
  EXPECT_THAT(FormatRecord(Format::kJson, kTs, Level::kInfo, "c", "m",
                           {{"x", std::numeric_limits<double>::infinity()}}),
              HasSubstr("\"x\":\"inf\""));
}

TEST(LogfmtEscaping, BareWhenSafeQuotedOtherwise) {
  EXPECT_EQ(Logfmt("abc"), "abc");
  EXPECT_EQ(Logfmt("/tmp/x.db"), "/tmp/x.db");
  EXPECT_EQ(Logfmt(""), "\"\"");
  EXPECT_EQ(Logfmt("a b"), "\"a b\"");
  EXPECT_EQ(Logfmt("a=b"), "\"a=b\"");
  EXPECT_EQ(Logfmt("caf\xc3\xa9"), "caf\xc3\xa9");  // valid UTF-8 stays bare and as is
}

TEST(LogfmtEscaping, QuotesBackslashesAndControlCharacters) {
  EXPECT_EQ(Logfmt("say \"hi\""), "\"say \\\"hi\\\"\"");
  EXPECT_EQ(Logfmt("C:\\dir"), "\"C:\\\\dir\"");
  EXPECT_EQ(Logfmt("a\nb"), "\"a\\nb\"");
  EXPECT_EQ(Logfmt("a\r\tb"), "\"a\\r\\tb\"");
  EXPECT_EQ(Logfmt(std::string_view("a\0b", 3)), "\"a\\x00b\"");
  EXPECT_EQ(Logfmt("\x1b[31m"), "\"\\x1b[31m\"");
  EXPECT_EQ(Logfmt("\x7f"), "\"\\x7f\"");
}

TEST(LogfmtEscaping, InvalidUtf8BytesAreHexEscaped) {
  EXPECT_EQ(Logfmt("\xff"), "\"\\xff\"");
  EXPECT_EQ(Logfmt("a\xc3"), "\"a\\xc3\"");                // truncated sequence
  EXPECT_EQ(Logfmt("\xc0\xaf"), "\"\\xc0\\xaf\"");          // overlong '/'
  EXPECT_EQ(Logfmt("\xed\xa0\x80"), "\"\\xed\\xa0\\x80\"");  // a surrogate
  EXPECT_EQ(Logfmt("\xf4\x90\x80\x80"), "\"\\xf4\\x90\\x80\\x80\"");  // above U+10FFFF
  EXPECT_EQ(Logfmt("\xe2\x82\xac \xff"), "\"\xe2\x82\xac \\xff\"");   // the euro sign stays
}

TEST(LogfmtEscaping, MsgAlwaysQuotedAndKeysSanitized) {
  EXPECT_EQ(FormatRecord(Format::kLogfmt, kTs, Level::kError, "c", "x", {{"bad key=\"", "v"}, {"", "w"}}),
            "ts=2026-12-15T17:00:22.123Z level=error component=c msg=\"x\" bad_key__=v _=w\n");
}

TEST(LogfmtEscaping, ARecordIsOneLine) {
  const std::string line =
      FormatRecord(Format::kLogfmt, kTs, Level::kInfo, "c", "line1\nline2", {{"err", "a\n\"b\"\r\n"}});
  EXPECT_EQ(line.find('\n'), line.size() - 1);
  EXPECT_THAT(line, HasSubstr("msg=\"line1\\nline2\" err=\"a\\n\\\"b\\\"\\r\\n\""));
}

TEST(JsonEscaping, Rfc8259Escapes) {
  EXPECT_EQ(Json1("plain"), "\"plain\"");
  EXPECT_EQ(Json1("q\"b\\"), "\"q\\\"b\\\\\"");
  EXPECT_EQ(Json1("\n\r\t\b\f"), "\"\\n\\r\\t\\b\\f\"");
  EXPECT_EQ(Json1(std::string_view("\0\x01\x1f", 3)), "\"\\u0000\\u0001\\u001f\"");
  EXPECT_EQ(Json1("\x7f"), "\"\x7f\"");  // DEL needs no escape in JSON
  EXPECT_EQ(Json1("caf\xc3\xa9"), "\"caf\xc3\xa9\"");
}

TEST(JsonEscaping, InvalidUtf8BecomesReplacementCharacter) {
  EXPECT_EQ(Json1("a\xff" "b"), "\"a\xef\xbf\xbd" "b\"");
  EXPECT_EQ(Json1("\xc0\xaf"), "\"\xef\xbf\xbd\xef\xbf\xbd\"");
}

TEST(JsonEscaping, HostileRecordParses) {
  const std::string nasty = std::string("q\"\\\n\r\t\x01\x7f\xff\xc3(") + std::string(1, '\0') + "\xe2\x82\xac";
  const std::string line = FormatRecord(Format::kJson, kTs, Level::kError, "comp\"", nasty,
                                        {{"k\n", nasty}, {"n", 7}, {"b", true}, {"d", 2.5}});
  ASSERT_EQ(line.back(), '\n');
  EXPECT_EQ(line.find('\n'), line.size() - 1);
  StatusOr<Json> j = ParseJson(std::string_view(line).substr(0, line.size() - 1));
  ASSERT_THAT(j, IsOk()) << line;
  EXPECT_EQ((*j)["level"].string(), "error");
  EXPECT_EQ((*j)["component"].string(), "comp\"");
  EXPECT_EQ((*j)["msg"].string(),
            std::string("q\"\\\n\r\t\x01\x7f\xef\xbf\xbd\xef\xbf\xbd(") + std::string(1, '\0') + "\xe2\x82\xac");
  EXPECT_EQ((*j)["n"].number(), 7);
  EXPECT_TRUE((*j)["b"].boolean());
  EXPECT_EQ((*j)["d"].number(), 2.5);
  EXPECT_TRUE(j->Contains("k\n"));
}

TEST(LogTimestamp, Rfc3339UtcMilliseconds) {
  EXPECT_THAT(NowTimestamp(), MatchesRegex("[0-9]{4}-[0-9]{2}-[0-9]{2}T[0-9]{2}:[0-9]{2}:[0-9]{2}\\.[0-9]{3}Z"));
}

TEST(Logger, WritesToTheSinkAtOrAboveTheMinimumLevel) {
  Capture capture;
  const Logger log("server");
  log.Debug("hidden");
  log.Info("shown", {{"k", "v"}});
  SetMinLevel(Level::kWarning);
  log.Info("hidden too");
  log.Warning("warned");
  log.Error("failed");
  const std::vector<std::string> lines = capture.lines();
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_THAT(lines[0], MatchesRegex("ts=[^ ]+Z level=info component=server msg=\"shown\" k=v\n"));
  EXPECT_THAT(lines[1], HasSubstr("level=warning component=server msg=\"warned\""));
  EXPECT_THAT(lines[2], HasSubstr("level=error"));
}

TEST(Logger, JsonFormatIsProcessWide) {
  Capture capture;
  SetFormat(Format::kJson);
  EXPECT_EQ(CurrentFormat(), Format::kJson);
  Logger("store").Info("opened", {{"path", "/x"}});
  const std::vector<std::string> lines = capture.lines();
  ASSERT_EQ(lines.size(), 1u);
  StatusOr<Json> j = ParseJson(std::string_view(lines[0]).substr(0, lines[0].size() - 1));
  ASSERT_THAT(j, IsOk()) << lines[0];
  EXPECT_EQ((*j)["component"].string(), "store");
  EXPECT_EQ((*j)["path"].string(), "/x");
}

TEST(Logger, ConcurrentRecordsAreWholeLines) {
  Capture capture;
  constexpr int kThreads = 8, kPerThread = 200;
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([t] {
      const Logger log("worker");
      for (int i = 0; i < kPerThread; ++i) log.Info("tick", {{"thread", t}, {"i", i}, {"pad", std::string(64, 'x')}});
    });
  }
  for (std::thread& th : threads) th.join();
  const std::vector<std::string> lines = capture.lines();
  ASSERT_EQ(lines.size(), static_cast<size_t>(kThreads * kPerThread));
  std::set<std::string> seen;
  for (const std::string& l : lines) {
    ASSERT_THAT(l, MatchesRegex("ts=[^ ]+ level=info component=worker msg=\"tick\" thread=[0-9] i=[0-9]+ pad=x+\n"));
    seen.insert(l.substr(l.find("thread=")));
  }
  EXPECT_EQ(seen.size(), lines.size());  // no record lost or repeated
}

}  // namespace
}  // namespace hevsize::log
