// Copyright 2026 The hevsize Authors.
//
// Helpers shared by the tests: where the external data lives, how to skip a
// test when it is absent, and the StatusIs/IsOk matchers.
#ifndef HEVSIZE_TESTS_TEST_SUPPORT_H_
#define HEVSIZE_TESTS_TEST_SUPPORT_H_

#include <ostream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/common/json.h"
#include "engine/common/status.h"
#include "engine/cycle/drive_cycle.h"
#include "engine/design/study_spec.h"
#include "engine/powertrain/powertrain.h"

namespace hevsize::testing {

// The shared/ directory beside the checkout (cycles, engine and battery maps),
// or the value of $HEVSIZE_SHARED_DIR when set. Empty if it does not exist.
std::string SharedDir();

// Path of a file under shared/, or empty when shared/ or the file is absent.
std::string SharedFile(const std::string& relative_path);

// Path of the built hevsize-engine binary.
std::string EngineBinary();

// Runs a shell command, returns its exit code and captures stdout (and stderr
// when `merge_stderr`).
int RunCommand(const std::string& command, std::string* output, bool merge_stderr = false);

// A fresh temporary directory, removed by the caller if it wishes.
std::string MakeTempDir();

// Writes `text` to `dir`/`name` and returns the path (ADD_FAILUREs when the
// file cannot be written).
std::string WriteFile(const std::string& dir, const std::string& name, const std::string& text);
// WriteFile(MakeTempDir(), name, text): a file of its own directory.
std::string WriteTempFile(const std::string& name, const std::string& text);

// How often `needle` (non-empty) occurs in `text`, non-overlapping.
int CountSubstring(const std::string& text, const std::string& needle);

// Parses each file with python3's xml.dom.minidom: "" when every one is
// well-formed XML, else the parser's message naming the file. "python3 is
// absent" when it cannot run (callers GTEST_SKIP on that).
std::string XmlWellFormedError(const std::vector<std::string>& paths);

// Runs `hevsize-engine <args>`, expects exit `expected_exit`, and parses its
// stdout as JSON (a null Json, with a test failure, when it does not parse).
Json RunEngineJson(const std::string& args, int expected_exit = 0);

// Runs `hevsize-engine <args>` with stdout discarded; expects exit 2 and
// exactly one line on stderr, "hevsize-engine: ..." containing `problem`.
void ExpectEngineBadInput(const std::string& args, const std::string& problem);

// A study spec with every field away from its default and awkward doubles
// (subnormals, -0.0, values one ulp inside a bound), for round trips.
engine::StudySpec CustomStudySpec();

// The baseline truck of the paper's model, or of `model` (CHECKs that it
// builds).
engine::Powertrain BaselinePowertrain();
engine::Powertrain BaselinePowertrain(const engine::ModelParameters& model);

// The causal controllers' hand-made cycles (FlatCycle):
//   StopAndGoCycle: 0 -> 10 m/s in 20 s, 30 s at 10 m/s, 10 s down to 0,
//                   4 s stopped ("short", 65 samples);
//   TwoGearCycle:   a moving start at 12 m/s (43.2 km/h) for 40 s, up to
//                   20 m/s in 20 s, 40 s at 20 m/s ("two-gear"): the DP
//                   drives the baseline in gear 8, then 9 from stage 51
//                   (61.2 km/h) on.
engine::DriveCycle StopAndGoCycle();
engine::DriveCycle TwoGearCycle();

// A flat cycle of `speed_mps` samples at Ts = 1 s, named `name` (CHECKs the
// sample rules, engine::ValidateCycleSamples: it may be a few metres long).
engine::DriveCycle FlatCycle(const std::vector<double>& speed_mps, const std::string& name = "test");

// ---------------------------------------------------------------------------
// Status matchers (Abseil 20220623 ships no status_matchers.h):
//
//   EXPECT_THAT(s, IsOk());
//   EXPECT_THAT(s, StatusIs(StatusCode::kInvalidArgument));
//   EXPECT_THAT(s, StatusIs(StatusCode::kInvalidArgument, HasSubstr("bat_ah")));
//   EXPECT_THAT(grpc_status, StatusIs(grpc::StatusCode::NOT_FOUND, "study 'x' does not exist"));
//
// They take a hevsize::Status, a hevsize::StatusOr<T>, or any status type with
// error_code() and error_message() (grpc::Status; the codes are the same
// numbers), and explain a mismatch with the actual code and message. The
// code argument is a StatusCode, another enum with the same numbers
// (grpc::StatusCode), or a Matcher<StatusCode>; the message argument is a
// string (equality) or any string matcher.
// ---------------------------------------------------------------------------
namespace internal_status {

inline Status GetStatus(const Status& s) { return s; }
template <typename T>
Status GetStatus(const StatusOr<T>& s) {
  return s.status();
}
template <typename S>
  requires requires(const S& s) {
    static_cast<int>(s.error_code());
    std::string(s.error_message());
  }
Status GetStatus(const S& s) {
  return Status(static_cast<StatusCode>(static_cast<int>(s.error_code())), std::string(s.error_message()));
}

template <typename C>
::testing::Matcher<StatusCode> CodeMatcher(C&& code) {
  using D = std::decay_t<C>;
  if constexpr (std::is_enum_v<D> && !std::is_same_v<D, StatusCode>) {
    return ::testing::Eq(static_cast<StatusCode>(static_cast<int>(code)));
  } else {
    return ::testing::MatcherCast<StatusCode>(std::forward<C>(code));
  }
}

class StatusIsImpl {
 public:
  StatusIsImpl(::testing::Matcher<StatusCode> code, ::testing::Matcher<const std::string&> message)
      : code_(std::move(code)), message_(std::move(message)) {}

  void DescribeTo(std::ostream* os) const {
    *os << "has a status code that ";
    code_.DescribeTo(os);
    *os << ", and a message that ";
    message_.DescribeTo(os);
  }
  void DescribeNegationTo(std::ostream* os) const {
    *os << "has a status code that ";
    code_.DescribeNegationTo(os);
    *os << ", or a message that ";
    message_.DescribeNegationTo(os);
  }
  bool MatchAndExplain(const Status& s, ::testing::MatchResultListener* listener) const {
    *listener << "which is " << s.ToString();
    return code_.Matches(s.code()) && message_.Matches(s.message());
  }

 private:
  ::testing::Matcher<StatusCode> code_;
  ::testing::Matcher<const std::string&> message_;
};

class IsOkImpl {
 public:
  void DescribeTo(std::ostream* os) const { *os << "is OK"; }
  void DescribeNegationTo(std::ostream* os) const { *os << "is not OK"; }
  bool MatchAndExplain(const Status& s, ::testing::MatchResultListener* listener) const {
    if (!s.ok()) *listener << "which is " << s.ToString();
    return s.ok();
  }
};

// Adapts an Impl (over Status) to Matcher<T> for each status type T.
template <typename Impl, typename T>
class MonoStatusMatcher : public ::testing::MatcherInterface<const T&> {
 public:
  explicit MonoStatusMatcher(Impl impl) : impl_(std::move(impl)) {}
  void DescribeTo(std::ostream* os) const override { impl_.DescribeTo(os); }
  void DescribeNegationTo(std::ostream* os) const override { impl_.DescribeNegationTo(os); }
  bool MatchAndExplain(const T& actual, ::testing::MatchResultListener* listener) const override {
    return impl_.MatchAndExplain(GetStatus(actual), listener);
  }

 private:
  Impl impl_;
};

template <typename Impl>
class PolymorphicStatusMatcher {
 public:
  explicit PolymorphicStatusMatcher(Impl impl) : impl_(std::move(impl)) {}
  template <typename T>
  operator ::testing::Matcher<T>() const {  // NOLINT: implicit by design
    using Value = std::remove_cv_t<std::remove_reference_t<T>>;
    return ::testing::Matcher<T>(new MonoStatusMatcher<Impl, Value>(impl_));
  }

 private:
  Impl impl_;
};

}  // namespace internal_status

// Matches a status whose code matches `code` and whose message matches
// `message` (any message when omitted).
template <typename CodeMatcher, typename MessageMatcher>
internal_status::PolymorphicStatusMatcher<internal_status::StatusIsImpl> StatusIs(CodeMatcher&& code,
                                                                                  MessageMatcher&& message) {
  return internal_status::PolymorphicStatusMatcher<internal_status::StatusIsImpl>(internal_status::StatusIsImpl(
      internal_status::CodeMatcher(std::forward<CodeMatcher>(code)),
      ::testing::MatcherCast<const std::string&>(std::forward<MessageMatcher>(message))));
}
template <typename CodeMatcher>
internal_status::PolymorphicStatusMatcher<internal_status::StatusIsImpl> StatusIs(CodeMatcher&& code) {
  return StatusIs(std::forward<CodeMatcher>(code), ::testing::_);
}

// Matches an OK status (a StatusOr that holds a value).
inline internal_status::PolymorphicStatusMatcher<internal_status::IsOkImpl> IsOk() {
  return internal_status::PolymorphicStatusMatcher<internal_status::IsOkImpl>(internal_status::IsOkImpl());
}

}  // namespace hevsize::testing

namespace hevsize {
// gtest prints a code by name, a Status (and a StatusOr's status) in failure
// messages.
inline void PrintTo(StatusCode code, std::ostream* os) { *os << StatusCodeName(code); }
inline void PrintTo(const Status& s, std::ostream* os) { *os << s.ToString(); }
template <typename T>
void PrintTo(const StatusOr<T>& s, std::ostream* os) {
  if (s.ok()) {
    *os << "OK: " << ::testing::PrintToString(*s);
  } else {
    *os << s.status().ToString();
  }
}
}  // namespace hevsize

// Skips the current test with a message when a shared/ file is missing.
#define HEVSIZE_REQUIRE_SHARED_FILE(var, rel)                                       \
  const std::string var = ::hevsize::testing::SharedFile(rel);                      \
  if (var.empty()) {                                                                \
    GTEST_SKIP() << "shared/" << rel << " not found (set HEVSIZE_SHARED_DIR); skipped"; \
  }

#endif  // HEVSIZE_TESTS_TEST_SUPPORT_H_
