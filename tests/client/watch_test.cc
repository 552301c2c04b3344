// Copyright 2026 The hevsize Authors.
//
// Unit tests of client/watch.h: the reconnect loop with a scripted server and a fake clock.
#include "client/watch.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <set>
#include <sstream>

#include "tests/test_support.h"

namespace hevsize::client {
namespace {

using ::hevsize::testing::StatusIs;

namespace v1 = hevsize::v1;
using ::testing::HasSubstr;
using ::testing::StartsWith;

// ---------------------------------------------------------------------------
// Watch reconnect loop, with a scripted server and a fake clock

v1::StudyEvent Event(int64_t seq, v1::StudyEvent::Type type = v1::StudyEvent::TYPE_EVALUATION,
                     v1::StudyState state = v1::STUDY_STATE_UNSPECIFIED) {
  v1::StudyEvent e;
  e.set_sequence(seq);
  e.set_type(type);
  e.set_state(state);
  return e;
}

struct FakeClock {
  double t = 0;
  std::vector<double> sleeps;
  std::function<double()> now() {
    return [this] { return t; };
  }
  std::function<void(double)> sleep() {
    return [this](double s) {
      sleeps.push_back(s);
      t += s;
    };
  }
};

// A server that answers each attempt with a scripted list of events (taken
// after the requested sequence, as a real one does, unless `replay_all`) and
// then a status.
struct ScriptedStream {
  std::vector<v1::StudyEvent> events;
  grpc::Status end;
  bool replay_all = false;  // misbehave: re-send from the start
};

TEST(RunWatchLoop, ResumesFromTheLastSequenceWithoutDuplicates) {
  FakeClock clock;
  std::vector<ScriptedStream> script = {
      {{Event(1), Event(2), Event(3)}, grpc::Status(grpc::StatusCode::UNAVAILABLE, "gone")},
      {{Event(1), Event(2), Event(3), Event(4)}, grpc::Status::OK, /*replay_all=*/true},  // dropped, re-sends
      {{}, grpc::Status(grpc::StatusCode::UNAVAILABLE, "still down")},
      {{Event(5), Event(6, v1::StudyEvent::TYPE_FINISHED, v1::STUDY_STATE_SUCCEEDED)}, grpc::Status::OK},
  };
  std::vector<int64_t> asked;
  size_t next = 0;
  const WatchAttempt attempt = [&](int64_t after, const std::function<void(const v1::StudyEvent&)>& on_event) {
    asked.push_back(after);
    const ScriptedStream& s = script.at(next++);
    for (const v1::StudyEvent& e : s.events) {
      if (s.replay_all || e.sequence() > after) on_event(e);
    }
    return s.end;
  };
  std::vector<int64_t> shown;
  std::vector<int64_t> notices;
  const WatchOutcome o = RunWatchLoop(
      attempt, WatchPolicy{}, [&](const v1::StudyEvent& e) { shown.push_back(e.sequence()); }, clock.now(),
      clock.sleep(), [&](const grpc::Status&, int64_t after, double) { notices.push_back(after); });
  EXPECT_TRUE(o.finished);
  EXPECT_EQ(o.state, v1::STUDY_STATE_SUCCEEDED);
  EXPECT_EQ(o.last_sequence, 6);
  EXPECT_EQ(o.attempts, 4);
  EXPECT_TRUE(o.error.ok());
  EXPECT_EQ(shown, (std::vector<int64_t>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(asked, (std::vector<int64_t>{0, 3, 4, 4}));
  EXPECT_EQ(notices, (std::vector<int64_t>{3, 4, 4}));
  // Every stream brought a new event except the third: the backoff restarts
  // at 0.2 s after progress and doubles without it.
  EXPECT_EQ(clock.sleeps, (std::vector<double>{0.2, 0.2, 0.4}));
}

TEST(RunWatchLoop, BackoffDoublesToFiveSecondsAndGivesUpAfterSixty) {
  FakeClock clock;
  int attempts = 0;
  const WatchAttempt attempt = [&](int64_t, const std::function<void(const v1::StudyEvent&)>&) {
    ++attempts;
    return grpc::Status(grpc::StatusCode::UNAVAILABLE, "connection refused");
  };
  const WatchOutcome o = RunWatchLoop(attempt, WatchPolicy{}, [](const v1::StudyEvent&) {}, clock.now(), clock.sleep());
  EXPECT_FALSE(o.finished);
  EXPECT_TRUE(o.gave_up);
  EXPECT_THAT(o.error, StatusIs(grpc::StatusCode::UNAVAILABLE));
  ASSERT_GE(clock.sleeps.size(), 7u);
  const std::vector<double> head(clock.sleeps.begin(), clock.sleeps.begin() + 7);
  EXPECT_EQ(head, (std::vector<double>{0.2, 0.4, 0.8, 1.6, 3.2, 5, 5}));
  EXPECT_DOUBLE_EQ(clock.t, 60);  // the last wait is cut to end exactly at the limit
  EXPECT_EQ(attempts, static_cast<int>(clock.sleeps.size()) + 1);
  for (double s : clock.sleeps) EXPECT_LE(s, 5);
}

TEST(RunWatchLoop, ProgressResetsTheGiveUpClock) {
  FakeClock clock;
  int64_t seq = 0;
  int attempts = 0;
  // Each stream delivers one event after 50 s and then drops: never 60 s
  // without progress, so it keeps going until the study finishes.
  const WatchAttempt attempt = [&](int64_t after, const std::function<void(const v1::StudyEvent&)>& on_event) {
    EXPECT_EQ(after, seq);
    ++attempts;
    clock.t += 50;
    ++seq;
    on_event(attempts == 5 ? Event(seq, v1::StudyEvent::TYPE_FINISHED, v1::STUDY_STATE_FAILED) : Event(seq));
    clock.t += 5;
    return grpc::Status(grpc::StatusCode::UNAVAILABLE, "");
  };
  const WatchOutcome o = RunWatchLoop(attempt, WatchPolicy{}, [](const v1::StudyEvent&) {}, clock.now(), clock.sleep());
  EXPECT_TRUE(o.finished);
  EXPECT_FALSE(o.gave_up);
  EXPECT_EQ(o.state, v1::STUDY_STATE_FAILED);
  EXPECT_EQ(attempts, 5);
}

TEST(RunWatchLoop, StopsAtOnceOnAnAnswer) {
  FakeClock clock;
  const WatchAttempt attempt = [&](int64_t, const std::function<void(const v1::StudyEvent&)>&) {
    return grpc::Status(grpc::StatusCode::NOT_FOUND, "study st-9 does not exist");
  };
  const WatchOutcome o = RunWatchLoop(attempt, WatchPolicy{}, [](const v1::StudyEvent&) {}, clock.now(), clock.sleep());
  EXPECT_FALSE(o.finished);
  EXPECT_FALSE(o.gave_up);
  EXPECT_EQ(o.attempts, 1);
  EXPECT_THAT(o.error, StatusIs(grpc::StatusCode::NOT_FOUND));
  EXPECT_TRUE(clock.sleeps.empty());
}

TEST(RunWatchLoop, IgnoresEventsAfterFinished) {
  FakeClock clock;
  const WatchAttempt attempt = [&](int64_t, const std::function<void(const v1::StudyEvent&)>& on_event) {
    on_event(Event(1, v1::StudyEvent::TYPE_FINISHED, v1::STUDY_STATE_CANCELLED));
    on_event(Event(2));
    return grpc::Status(grpc::StatusCode::CANCELLED, "");  // the client cancels after FINISHED
  };
  int shown = 0;
  const WatchOutcome o = RunWatchLoop(attempt, WatchPolicy{}, [&](const v1::StudyEvent&) { ++shown; }, clock.now(),
                                      clock.sleep());
  EXPECT_TRUE(o.finished);
  EXPECT_EQ(o.state, v1::STUDY_STATE_CANCELLED);
  EXPECT_EQ(shown, 1);
  EXPECT_TRUE(o.error.ok());
}

}  // namespace
}  // namespace hevsize::client
