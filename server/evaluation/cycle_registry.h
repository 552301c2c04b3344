// Copyright 2026 The hevsize Authors.
//
// The drive cycles a server knows: the built-in one, the shipped ones (CSV
// files of a directory given at start-up, e.g. ../shared/cycles) and the ones
// uploaded with PutCycle (persisted in the store). Names are unique across
// the three sources; uploads cannot replace a built-in or shipped name.
//
// Thread-safe.
#ifndef HEVSIZE_SERVER_EVALUATION_CYCLE_REGISTRY_H_
#define HEVSIZE_SERVER_EVALUATION_CYCLE_REGISTRY_H_

#include <map>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "engine/common/status.h"
#include "engine/cycle/drive_cycle.h"
#include "server/common/mutex.h"
#include "server/store/store.h"

namespace hevsize::server {

struct CycleInfo {
  std::string name;
  std::string source;  // "builtin", "shipped", "uploaded"
  engine::CycleStats stats;
  std::string content_hash;
  // engine::CycleWarnings of the cycle (soft plausibility checks); empty for
  // every shipped cycle and the built-in one.
  std::vector<std::string> warnings;
};

class CycleRegistry {
 public:
  // Loads the built-in cycle, every *.csv of `shipped_dir` (may be empty;
  // a bad file is skipped with a warning on stderr) and the uploaded cycles
  // of `store` (one that the cycle rules now refuse, stored by an older
  // version, is skipped with a warning naming the rule).
  static StatusOr<std::unique_ptr<CycleRegistry>> Create(Store* store, const std::string& shipped_dir,
                                                         double model_time_step_s);

  // NOT_FOUND naming the cycle.
  StatusOr<engine::DriveCycle> Get(const std::string& name) const ABSL_LOCKS_EXCLUDED(mu_);
  std::vector<CycleInfo> List() const ABSL_LOCKS_EXCLUDED(mu_);
  // Validates (the cycle file rules of engine/cycle/drive_cycle.h, and the model's Ts),
  // persists, registers. INVALID_ARGUMENT naming the rule and the fix (e.g.
  // "idle: distance 0 m ... is below the 100 m minimum ..."). The returned
  // info carries the cycle's warnings. ALREADY_EXISTS for a built-in/shipped name or a
  // different upload under the same name.
  StatusOr<CycleInfo> Put(const std::string& name, const std::string& csv) ABSL_LOCKS_EXCLUDED(mu_);

 private:
  CycleRegistry(Store* store, double ts) : store_(store), time_step_s_(ts) {}
  StatusOr<CycleInfo> Add(const std::string& name, const std::string& source, engine::DriveCycle cycle,
                          const std::string& hash) ABSL_LOCKS_EXCLUDED(mu_);

  Store* store_;
  const double time_step_s_;
  mutable Mutex mu_;
  std::map<std::string, std::pair<CycleInfo, engine::DriveCycle>> cycles_ ABSL_GUARDED_BY(mu_);
};

}  // namespace hevsize::server

#endif  // HEVSIZE_SERVER_EVALUATION_CYCLE_REGISTRY_H_
