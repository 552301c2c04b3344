// Copyright 2026 The hevsize Authors.
//
// HEVSIZE_CHECK(condition) << "context";
//
// A failed check is a bug: it prints the file, the line, the condition and the
// streamed context to stderr and aborts. Checks stay on in Release builds.
// Never use a check for bad user input; return a Status instead.
#ifndef HEVSIZE_ENGINE_COMMON_CHECK_H_
#define HEVSIZE_ENGINE_COMMON_CHECK_H_

#include <sstream>

namespace hevsize::internal {

class CheckFailure {
 public:
  CheckFailure(const char* file, int line, const char* condition);
  [[noreturn]] ~CheckFailure();
  std::ostream& stream() { return stream_; }

 private:
  std::ostringstream stream_;
};

// Makes `cond ? (void)0 : CheckVoidify() & stream` well-formed.
struct CheckVoidify {
  void operator&(std::ostream&) {}
};

}  // namespace hevsize::internal

#define HEVSIZE_CHECK(condition)                \
  (condition) ? (void)0                         \
              : ::hevsize::internal::CheckVoidify() & \
                    ::hevsize::internal::CheckFailure(__FILE__, __LINE__, #condition).stream()

#endif  // HEVSIZE_ENGINE_COMMON_CHECK_H_
