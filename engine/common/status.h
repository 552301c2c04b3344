// Copyright 2026 The hevsize Authors.
//
// Status and StatusOr: the error vocabulary of hevsize.
//
// The codes are numerically identical to gRPC's (and Abseil's), so that the
// server can map them one to one. hevsize distinguishes three kinds of failure
// (docs/reference/errors.md):
//   * a bug stops the program (HEVSIZE_CHECK, engine/common/check.h);
//   * bad input (a request field, a flag, a file) returns a non-OK Status whose
//     message names the field, the line or the bound;
//   * a solver outcome (an infeasible design, an iteration limit, a
//     cancellation) is a value inside a result struct, never a Status.
//
// Thread safety: Status and StatusOr are values; distinct objects may be used
// from different threads without synchronization.
#ifndef HEVSIZE_ENGINE_COMMON_STATUS_H_
#define HEVSIZE_ENGINE_COMMON_STATUS_H_

#include <optional>
#include <string>
#include <utility>

#include "engine/common/check.h"

namespace hevsize {

// Same numbers as grpc::StatusCode and absl::StatusCode.
enum class StatusCode : int {
  kOk = 0,
  kCancelled = 1,
  kUnknown = 2,
  kInvalidArgument = 3,       // Bad input; the message names the field/line/bound.
  kDeadlineExceeded = 4,
  kNotFound = 5,              // An identity (study, cycle, file) does not exist.
  kAlreadyExists = 6,
  kPermissionDenied = 7,
  kResourceExhausted = 8,     // A queue or a quota is full; retry later.
  kFailedPrecondition = 9,    // The system is in the wrong state for this call.
  kAborted = 10,
  kOutOfRange = 11,
  kUnimplemented = 12,
  kInternal = 13,             // A bug.
  kUnavailable = 14,          // Transient; retry the call.
  kDataLoss = 15,             // Stored data is damaged.
  kUnauthenticated = 16,
};

// Returns "INVALID_ARGUMENT" etc.
const char* StatusCodeName(StatusCode code);

class [[nodiscard]] Status {
 public:
  Status() = default;  // OK.
  Status(StatusCode code, std::string message)
      : code_(code), message_(code == StatusCode::kOk ? std::string() : std::move(message)) {}

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }

  // "INVALID_ARGUMENT: design.bat_ah = 4 is outside [0.5, 3]" or "OK".
  std::string ToString() const;

  friend bool operator==(const Status& a, const Status& b) {
    return a.code_ == b.code_ && a.message_ == b.message_;
  }

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

inline Status OkStatus() { return Status(); }
inline Status InvalidArgumentError(std::string m) {
  return Status(StatusCode::kInvalidArgument, std::move(m));
}
inline Status NotFoundError(std::string m) { return Status(StatusCode::kNotFound, std::move(m)); }
inline Status FailedPreconditionError(std::string m) {
  return Status(StatusCode::kFailedPrecondition, std::move(m));
}
inline Status InternalError(std::string m) { return Status(StatusCode::kInternal, std::move(m)); }
inline Status CancelledError(std::string m) { return Status(StatusCode::kCancelled, std::move(m)); }
inline Status DataLossError(std::string m) { return Status(StatusCode::kDataLoss, std::move(m)); }

// A value or a non-OK Status. Accessing the value of a non-OK StatusOr is a
// bug and stops the program.
template <typename T>
class [[nodiscard]] StatusOr {
 public:
  StatusOr(Status status) : status_(std::move(status)) {  // NOLINT: implicit by design.
    HEVSIZE_CHECK(!status_.ok()) << "StatusOr constructed from an OK Status without a value";
  }
  StatusOr(T value) : value_(std::move(value)) {}  // NOLINT: implicit by design.

  bool ok() const { return status_.ok(); }
  const Status& status() const { return status_; }

  const T& value() const& {
    HEVSIZE_CHECK(ok()) << "value() of a non-OK StatusOr: " << status_.ToString();
    return *value_;
  }
  T& value() & {
    HEVSIZE_CHECK(ok()) << "value() of a non-OK StatusOr: " << status_.ToString();
    return *value_;
  }
  T&& value() && {
    HEVSIZE_CHECK(ok()) << "value() of a non-OK StatusOr: " << status_.ToString();
    return std::move(*value_);
  }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }

 private:
  Status status_;
  std::optional<T> value_;
};

}  // namespace hevsize

#define HEVSIZE_STATUS_CONCAT_INNER_(a, b) a##b
#define HEVSIZE_STATUS_CONCAT_(a, b) HEVSIZE_STATUS_CONCAT_INNER_(a, b)

// Returns from the enclosing function if `expr` (a Status) is not OK.
#define HEVSIZE_RETURN_IF_ERROR(expr)                 \
  do {                                                \
    ::hevsize::Status hevsize_status_ = (expr);       \
    if (!hevsize_status_.ok()) return hevsize_status_; \
  } while (false)

// `lhs = value of expr` (a StatusOr), or returns its Status.
#define HEVSIZE_ASSIGN_OR_RETURN(lhs, expr)                                       \
  auto HEVSIZE_STATUS_CONCAT_(hevsize_statusor_, __LINE__) = (expr);              \
  if (!HEVSIZE_STATUS_CONCAT_(hevsize_statusor_, __LINE__).ok())                  \
    return HEVSIZE_STATUS_CONCAT_(hevsize_statusor_, __LINE__).status();          \
  lhs = std::move(HEVSIZE_STATUS_CONCAT_(hevsize_statusor_, __LINE__)).value()

#endif  // HEVSIZE_ENGINE_COMMON_STATUS_H_
