// Copyright 2026 The hevsize Authors.
#include "server/evaluation/cycle_registry.h"

#include <dirent.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "engine/common/format.h"
#include "engine/common/log.h"
#include "engine/cycle/builtin_cycle.h"
#include "api/convert.h"
#include "server/common/sha256.h"

namespace hevsize::server {
namespace {

std::string CycleHash(const engine::DriveCycle& c) {
  std::ostringstream o;
  for (size_t i = 0; i < c.speed_mps.size(); ++i) {
    o << ShortestDouble(c.time_s[i]) << ',' << ShortestDouble(c.speed_mps[i]) << ',' << ShortestDouble(c.grade[i])
      << '\n';
  }
  return Sha256Hex(o.str());
}

}  // namespace

StatusOr<CycleInfo> CycleRegistry::Add(const std::string& name, const std::string& source, engine::DriveCycle cycle,
                                       const std::string& hash) {
  if (std::abs(cycle.time_step_s - time_step_s_) > 1e-9 * time_step_s_) {
    return InvalidArgumentError("cycle '" + name + "': time step " + ShortestDouble(cycle.time_step_s) +
                                " s differs from the model's Ts = " + ShortestDouble(time_step_s_) + " s");
  }
  cycle.name = name;
  CycleInfo info{name, source, engine::ComputeCycleStats(cycle), hash, engine::CycleWarnings(cycle)};
  for (const std::string& w : info.warnings) {
    log::Logger("cycles").Warning("implausible cycle", {{"cycle", name}, {"warning", w}});
  }
  MutexLock lock(&mu_);
  // First come, first kept: built-in, then shipped, then uploaded; a later
  // source never replaces a name (an upload cannot shadow a shipped cycle).
  if (const auto it = cycles_.find(name); it != cycles_.end()) {
    return Status(StatusCode::kAlreadyExists,
                  "cycle '" + name + "' is already a " + it->second.first.source + " cycle");
  }
  cycles_.emplace(name, std::make_pair(info, std::move(cycle)));
  return info;
}

StatusOr<std::unique_ptr<CycleRegistry>> CycleRegistry::Create(Store* store, const std::string& shipped_dir,
                                                                double ts) {
  std::unique_ptr<CycleRegistry> r(new CycleRegistry(store, ts));
  engine::DriveCycle builtin = engine::BuiltinUrbanDeliveryCycle();
  const std::string builtin_hash = CycleHash(builtin);
  HEVSIZE_RETURN_IF_ERROR(r->Add("builtin", "builtin", std::move(builtin), builtin_hash).status());
  if (!shipped_dir.empty()) {
    if (DIR* dir = opendir(shipped_dir.c_str())) {
      std::vector<std::string> files;
      while (dirent* e = readdir(dir)) {
        const std::string n = e->d_name;
        if (n.size() > 4 && n.substr(n.size() - 4) == ".csv") files.push_back(n);
      }
      closedir(dir);
      std::sort(files.begin(), files.end());
      for (const std::string& f : files) {
        const std::string name = f.substr(0, f.size() - 4);
        auto cycle = engine::ReadCycleCsv(shipped_dir + "/" + f);
        if (!cycle.ok() || !api::ValidateCycleName(name, "name").ok()) {
          log::Logger("cycles").Warning("skipping a shipped cycle",
                                        {{"file", f}, {"error", cycle.ok() ? "bad name" : cycle.status().message()}});
          continue;
        }
        const std::string hash = CycleHash(*cycle);
        auto added = r->Add(name, "shipped", std::move(*cycle), hash);
        if (!added.ok()) {
          log::Logger("cycles").Warning("skipping a shipped cycle", {{"file", f}, {"error", added.status().message()}});
        }
      }
    } else {
      log::Logger("cycles").Warning("cycles directory not found; only built-in and uploaded cycles",
                                    {{"dir", shipped_dir}});
    }
  }
  HEVSIZE_ASSIGN_OR_RETURN(std::vector<StoredCycle> uploaded, store->ListCycles());
  for (const StoredCycle& c : uploaded) {
    auto cycle = engine::ParseCycleCsv(c.csv, c.name);
    if (!cycle.ok()) {
      // Accepted by an older version whose rules were looser (an idle cycle,
      // a km/h file): kept in the store, not served.
      log::Logger("cycles").Warning("skipping an uploaded cycle the cycle rules now refuse",
                                    {{"cycle", c.name}, {"error", cycle.status().message()}});
      continue;
    }
    auto added = r->Add(c.name, "uploaded", std::move(*cycle), c.content_hash);
    if (added.status().code() == StatusCode::kAlreadyExists) {
      log::Logger("cycles").Warning("ignoring an uploaded cycle",
                                    {{"cycle", c.name}, {"error", added.status().message()}});
      continue;
    }
    HEVSIZE_RETURN_IF_ERROR(added.status());
  }
  return r;
}

StatusOr<engine::DriveCycle> CycleRegistry::Get(const std::string& name) const {
  MutexLock lock(&mu_);
  const auto it = cycles_.find(name);
  if (it == cycles_.end()) return NotFoundError("cycle '" + name + "' is not known (see ListCycles)");
  return it->second.second;
}

std::vector<CycleInfo> CycleRegistry::List() const {
  MutexLock lock(&mu_);
  std::vector<CycleInfo> out;
  for (const auto& [name, entry] : cycles_) out.push_back(entry.first);
  return out;
}

StatusOr<CycleInfo> CycleRegistry::Put(const std::string& name, const std::string& csv) {
  HEVSIZE_RETURN_IF_ERROR(api::ValidateCycleName(name, "name"));
  if (csv.size() > 4 * 1024 * 1024) return InvalidArgumentError("csv is larger than 4 MiB");
  HEVSIZE_ASSIGN_OR_RETURN(engine::DriveCycle cycle, engine::ParseCycleCsv(csv, name));
  const std::string hash = CycleHash(cycle);
  {
    MutexLock lock(&mu_);
    const auto it = cycles_.find(name);
    if (it != cycles_.end()) {
      if (it->second.first.source != "uploaded") {
        return Status(StatusCode::kAlreadyExists, "cycle '" + name + "' is a " + it->second.first.source + " cycle");
      }
      if (it->second.first.content_hash == hash) return it->second.first;
      return Status(StatusCode::kAlreadyExists, "cycle '" + name + "' exists with different contents");
    }
  }
  if (std::abs(cycle.time_step_s - time_step_s_) > 1e-9 * time_step_s_) {
    return InvalidArgumentError("csv: time step " + ShortestDouble(cycle.time_step_s) +
                                " s differs from the model's Ts = " + ShortestDouble(time_step_s_) + " s");
  }
  HEVSIZE_RETURN_IF_ERROR(store_->PutCycle(StoredCycle{name, "uploaded", csv, hash, 0}));
  return Add(name, "uploaded", std::move(cycle), hash);
}

}  // namespace hevsize::server
