// Copyright 2026 The hevsize Authors.
//
// CLI11 validators shared by the command lines of hevsize-engine and hevsize
// (library hevsize_cli_validators). Each one's description is the range as the
// help shows it ("[2, 1001]", "(0, 0.1]", "{slsqp, cobyla}") and its message
// names the bad value and the range ("0 is outside (0, 0.1]", "'abc' is not a
// finite number"); CLI11 prefixes the flag.
//
// Pure functions; the validators are copyable and thread-compatible.
#ifndef HEVSIZE_TOOLS_CLI_VALIDATORS_H_
#define HEVSIZE_TOOLS_CLI_VALIDATORS_H_

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace hevsize::cli {

// A finite number in [lo, hi], or (lo, hi] when `open_low`; hi = +inf reads
// "[lo, inf)".
CLI::Validator FiniteRange(double lo, double hi, bool open_low = false);

// An integer (no sign tricks, no trailing text) in [lo, hi].
CLI::Validator IntRange(long long lo, long long hi);

// One of `names`: "'x' is not one of a, b, c".
CLI::Validator OneOf(std::vector<std::string> names);

}  // namespace hevsize::cli

#endif  // HEVSIZE_TOOLS_CLI_VALIDATORS_H_
