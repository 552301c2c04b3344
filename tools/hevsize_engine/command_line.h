// Copyright 2026 The hevsize Authors.
//
// The command line of hevsize-engine (CLI11):
//
//   hevsize-engine [--help] [--version] COMMAND [flags] [ARGS]
//
// Every command has -h/--help listing its flags with their defaults and valid
// ranges (exit 0); --version prints "hevsize-engine <kVersion>" (exit 0). A
// missing or unknown command, an unknown flag, a missing value, a malformed or
// out-of-range number is exit 2 with one line on stderr naming the flag:
//   "hevsize-engine: --points: 3 is outside [5, 100001]".
//
// Thread safety: RunCommandLine is for one thread (it writes std::cout and
// std::cerr).
#ifndef HEVSIZE_TOOLS_HEVSIZE_ENGINE_COMMAND_LINE_H_
#define HEVSIZE_TOOLS_HEVSIZE_ENGINE_COMMAND_LINE_H_

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace hevsize::tool {

// Parses args (argv[1..]) and runs the command; returns the exit code.
int RunCommandLine(const std::vector<std::string>& args);

// The help text of one command ("" for the top level), as --help prints it.
std::string HelpText(const std::string& command);

}  // namespace hevsize::tool

#endif  // HEVSIZE_TOOLS_HEVSIZE_ENGINE_COMMAND_LINE_H_
