// Copyright 2026 The hevsize Authors.
#include "engine/cli/flags.h"

#include <charconv>
#include <cmath>

namespace hevsize::cli {

std::string ParsedFlags::Get(const std::string& name, const std::string& fallback) const {
  const auto it = values_.find(name);
  return it == values_.end() || it->second.empty() ? fallback : it->second.back();
}

const std::vector<std::string>& ParsedFlags::All(const std::string& name) const {
  static const std::vector<std::string> kEmpty;
  const auto it = values_.find(name);
  return it == values_.end() ? kEmpty : it->second;
}

StatusOr<double> ParsedFlags::GetDouble(const std::string& name, double fallback) const {
  if (!Has(name)) return fallback;
  const std::string s = Get(name);
  double v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v)) {
    return InvalidArgumentError("--" + name + ": '" + s + "' is not a finite number");
  }
  return v;
}

StatusOr<int> ParsedFlags::GetInt(const std::string& name, int fallback, int min_value, int max_value) const {
  if (!Has(name)) return fallback;
  const std::string s = Get(name);
  int v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size()) {
    return InvalidArgumentError("--" + name + ": '" + s + "' is not an integer");
  }
  if (v < min_value || v > max_value) {
    return InvalidArgumentError("--" + name + " = " + s + " is outside [" + std::to_string(min_value) + ", " +
                                std::to_string(max_value) + "]");
  }
  return v;
}

StatusOr<ParsedFlags> ParseFlags(const std::vector<std::string>& args, const std::vector<FlagSpec>& specs) {
  ParsedFlags out;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a.size() < 3 || a.rfind("--", 0) != 0) {
      out.positional_.push_back(a);
      continue;
    }
    std::string name = a.substr(2);
    std::string value;
    bool has_inline = false;
    if (const size_t eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
      has_inline = true;
    }
    const FlagSpec* spec = nullptr;
    for (const FlagSpec& s : specs) {
      if (s.name == name) spec = &s;
    }
    if (spec == nullptr) return InvalidArgumentError("unknown flag --" + name);
    if (spec->takes_value && !has_inline) {
      if (i + 1 >= args.size()) return InvalidArgumentError("flag --" + name + " needs a value");
      value = args[++i];
    } else if (!spec->takes_value && has_inline) {
      return InvalidArgumentError("flag --" + name + " takes no value");
    }
    auto& slot = out.values_[name];
    if (!slot.empty() && !spec->repeatable) return InvalidArgumentError("flag --" + name + " is given twice");
    slot.push_back(value);
  }
  return out;
}

}  // namespace hevsize::cli
