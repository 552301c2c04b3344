// Copyright 2026 The hevsize Authors.
//
// A small command-line parser for hevsize-engine: `--name value`,
// `--name=value`, boolean `--name`, repeated flags and positional arguments.
// Every flag a command accepts is declared up front; an unknown flag, a
// missing value or a malformed number is an INVALID_ARGUMENT naming the flag.
#ifndef HEVSIZE_ENGINE_CLI_FLAGS_H_
#define HEVSIZE_ENGINE_CLI_FLAGS_H_

#include <map>
#include <string>
#include <vector>

#include "engine/common/status.h"

namespace hevsize::cli {

struct FlagSpec {
  std::string name;      // without "--"
  bool takes_value = true;
  bool repeatable = false;
};

class ParsedFlags {
 public:
  bool Has(const std::string& name) const { return values_.count(name) > 0; }
  // Last value of a flag, or `fallback`.
  std::string Get(const std::string& name, const std::string& fallback = "") const;
  const std::vector<std::string>& All(const std::string& name) const;
  const std::vector<std::string>& positional() const { return positional_; }

  StatusOr<double> GetDouble(const std::string& name, double fallback) const;
  StatusOr<int> GetInt(const std::string& name, int fallback, int min_value, int max_value) const;

 private:
  friend StatusOr<ParsedFlags> ParseFlags(const std::vector<std::string>& args,
                                          const std::vector<FlagSpec>& specs);
  std::map<std::string, std::vector<std::string>> values_;
  std::vector<std::string> positional_;
};

StatusOr<ParsedFlags> ParseFlags(const std::vector<std::string>& args, const std::vector<FlagSpec>& specs);

}  // namespace hevsize::cli

#endif  // HEVSIZE_ENGINE_CLI_FLAGS_H_
