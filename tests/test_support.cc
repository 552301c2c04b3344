// Copyright 2026 The hevsize Authors.
#include "tests/test_support.h"

#include <sys/stat.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>

namespace hevsize::testing {
namespace {
bool Exists(const std::string& p) {
  struct stat st;
  return stat(p.c_str(), &st) == 0;
}
}  // namespace

std::string SharedDir() {
  const char* env = std::getenv("HEVSIZE_SHARED_DIR");
  std::string dir = env != nullptr ? env : HEVSIZE_SHARED_DIR;
  return Exists(dir) ? dir : std::string();
}

std::string SharedFile(const std::string& relative_path) {
  const std::string dir = SharedDir();
  if (dir.empty()) return {};
  const std::string path = dir + "/" + relative_path;
  return Exists(path) ? path : std::string();
}

std::string EngineBinary() { return HEVSIZE_ENGINE_BIN; }

int RunCommand(const std::string& command, std::string* output, bool merge_stderr) {
  const std::string full = merge_stderr ? command + " 2>&1" : command;
  FILE* pipe = popen(full.c_str(), "r");
  if (pipe == nullptr) return -1;
  std::array<char, 4096> buffer;
  output->clear();
  size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) output->append(buffer.data(), n);
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string MakeTempDir() {
  char tmpl[] = "/tmp/hevsize_test_XXXXXX";
  const char* dir = mkdtemp(tmpl);
  return dir != nullptr ? dir : std::string();
}

}  // namespace hevsize::testing
