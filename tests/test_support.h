// Copyright 2026 The hevsize Authors.
//
// Helpers shared by the tests: where the external data lives, and how to skip
// a test when it is absent.
#ifndef HEVSIZE_TESTS_TEST_SUPPORT_H_
#define HEVSIZE_TESTS_TEST_SUPPORT_H_

#include <string>

#include <gtest/gtest.h>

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

}  // namespace hevsize::testing

// Skips the current test with a message when a shared/ file is missing.
#define HEVSIZE_REQUIRE_SHARED_FILE(var, rel)                                       \
  const std::string var = ::hevsize::testing::SharedFile(rel);                      \
  if (var.empty()) {                                                                \
    GTEST_SKIP() << "shared/" << rel << " not found (set HEVSIZE_SHARED_DIR); skipped"; \
  }

#endif  // HEVSIZE_TESTS_TEST_SUPPORT_H_
