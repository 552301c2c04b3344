// Copyright 2026 The hevsize Authors.
//
// server/observability/process_metrics.cc: a hand-written /proc/[pid]/stat
// line parsed into the process_* figures, and this test process read live.
#include "server/observability/process_metrics.h"

#include <unistd.h>

#include <ctime>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace hevsize::testing {
namespace {

using server::ParseBootTime;
using server::ParseProcStat;
using server::ReadProcessSample;

// pid 4242, command "hev size) (x" (a space and parentheses in it), then
// fields 3..24: state R, ppid 1, pgrp, session, tty, tpgid, flags, minflt,
// cminflt, majflt, cmajflt, utime 250, stime 150, cutime, cstime, priority,
// nice, num_threads 9, itrealvalue, starttime 12345, vsize 104857600,
// rss 2560, then the rest.
constexpr char kStat[] =
    "4242 (hev size) (x) R 1 4242 4242 0 -1 4194560 1000 0 0 0 250 150 0 0 20 0 9 0 12345 104857600 2560 "
    "18446744073709551615 1 1 0 0 0 0 0 0 0 0 0 17 1 0 0 0 0 0";

TEST(ParseProcStatTest, ReadsTheFieldsAfterTheLastParenthesis) {
  // ticks 100/s, pages of 4096 bytes, booted at 1.7e9 s.
  const auto s = ParseProcStat(kStat, 100, 4096, 1.7e9);
  ASSERT_TRUE(s.has_value());
  EXPECT_DOUBLE_EQ(s->cpu_seconds, 4.0);                     // (250 + 150) / 100
  EXPECT_DOUBLE_EQ(s->threads, 9);
  EXPECT_DOUBLE_EQ(s->start_time_seconds, 1.7e9 + 123.45);   // btime + 12345 / 100
  EXPECT_DOUBLE_EQ(s->virtual_bytes, 104857600);
  EXPECT_DOUBLE_EQ(s->resident_bytes, 2560.0 * 4096);        // 10 MiB
}

TEST(ParseProcStatTest, RefusesTruncatedOrNonNumericLines) {
  EXPECT_FALSE(ParseProcStat("4242 (x) R 1 2 3", 100, 4096, 0).has_value());
  EXPECT_FALSE(ParseProcStat("no parenthesis at all", 100, 4096, 0).has_value());
  std::string bad = kStat;
  bad.replace(bad.find(" 250 "), 5, " 2x0 ");  // utime not a number
  EXPECT_FALSE(ParseProcStat(bad, 100, 4096, 0).has_value());
  EXPECT_FALSE(ParseProcStat(kStat, 0, 4096, 0).has_value());  // no tick rate
}

TEST(ParseBootTimeTest, FindsTheBtimeLine) {
  EXPECT_EQ(ParseBootTime("cpu  1 2 3\nintr 5\nbtime 1766650000\nprocesses 9\n"), 1766650000.0);
  EXPECT_FALSE(ParseBootTime("cpu  1 2 3\n").has_value());
  EXPECT_FALSE(ParseBootTime("btime soon\n").has_value());
}

TEST(ReadProcessSampleTest, ThisProcessHasPlausibleFigures) {
  std::vector<char> touched(32 << 20, 1);  // 32 MiB resident at least
  const auto s = ReadProcessSample();
  ASSERT_TRUE(s.has_value()) << "/proc is not readable here";
  EXPECT_GE(s->resident_bytes, 32.0 * (1 << 20));
  EXPECT_GE(s->virtual_bytes, s->resident_bytes);
  EXPECT_GE(s->threads, 1);
  ASSERT_TRUE(s->open_fds.has_value());
  EXPECT_GE(*s->open_fds, 3);  // stdin, stdout, stderr
  // Started within the last day, not in the future (1 s of clock tick rounding).
  const double now = static_cast<double>(std::time(nullptr));
  EXPECT_LE(s->start_time_seconds, now + 1);
  EXPECT_GT(s->start_time_seconds, now - 86400);
  EXPECT_EQ(touched[touched.size() - 1], 1);
}

}  // namespace
}  // namespace hevsize::testing
