// Copyright 2026 The hevsize Authors.
//
// hevsize-engine study: a sizing study offline.
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "engine/cli/commands.h"
#include "engine/cli/flags.h"
#include "engine/report/reports.h"
#include "engine/common/format.h"
#include "engine/design/evaluator.h"
#include "engine/design/study.h"

namespace hevsize::cli {
using namespace report;
namespace {


StatusOr<std::string> ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError(path + ": cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A one-line progress bar on stderr, redrawn in place.
class ProgressBar {
 public:
  explicit ProgressBar(bool enabled) : enabled_(enabled), start_(std::chrono::steady_clock::now()) {}
  void Update(const engine::StudyEvent& e) {
    if (!enabled_) return;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const int done = e.evaluations_done, planned = std::max(e.evaluations_planned, done);
    const double frac = planned > 0 ? static_cast<double>(done) / planned : 0.0;
    const int width = 24, filled = static_cast<int>(frac * width);
    std::string bar(filled, '#');
    bar.resize(width, '.');
    const double eta = done > 0 ? elapsed * (planned - done) / done : 0.0;
    char line[256];
    std::snprintf(line, sizeof(line), "\r[%s] %-11s it %2d  %4d/%-4d evals  best %s L/100km  %5.0f s  ETA %4.0f s ",
                  bar.c_str(), engine::StudyPhaseName(e.phase), e.iteration, done, planned,
                  e.has_best ? FixedDouble(e.best_objective, 4).c_str() : "   -   ", elapsed, eta);
    std::cerr << line << std::flush;
    if (e.type == engine::StudyEvent::Type::kFinished) std::cerr << "\n";
  }

 private:
  bool enabled_;
  std::chrono::steady_clock::time_point start_;
};

Status WriteOutDir(const std::string& dir, const engine::StudySpec& spec, const engine::StudyResult& r) {
  ::mkdir(dir.c_str(), 0755);
  struct stat st;
  if (::stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
    return InvalidArgumentError("--out: '" + dir + "' is not a directory and cannot be created");
  }
  std::ofstream csv(dir + "/evaluations.csv");
  if (!csv) return InvalidArgumentError("--out: cannot write " + dir + "/evaluations.csv");
  csv << StudyEvaluationsCsv(r);
  std::ofstream js(dir + "/result.json");
  js << StudyResultToJson(spec, r).Pretty() << "\n";
  if (!csv || !js) return InvalidArgumentError("--out: write to " + dir + " failed");
  return OkStatus();
}

}  // namespace

int RunStudyCommand(const std::vector<std::string>& args) {
  auto flags = ParseFlags(args, {{"spec"}, {"cycle"}, {"doe"}, {"seed"}, {"optimizer"}, {"threads"}, {"out"},
                                 {"max-iterations"}, {"json", false}, {"quiet", false}});
  if (!flags.ok()) return Fail(flags.status());
  if (!flags->positional().empty()) {
    return Fail(InvalidArgumentError("study: unexpected argument '" + flags->positional()[0] + "'"));
  }
  engine::StudySpec spec;
  if (flags->Has("spec")) {
    auto text = ReadFile(flags->Get("spec"));
    if (!text.ok()) return Fail(text.status());
    auto parsed = engine::ParseStudySpec(*text, flags->Get("spec"));
    if (!parsed.ok()) return Fail(parsed.status());
    spec = *parsed;
  }
  if (flags->Has("cycle")) spec.cycles = {engine::StudyCycleSpec{flags->Get("cycle"), 1.0}};
  auto doe = flags->GetInt("doe", spec.doe_size, 0, 100000);
  if (!doe.ok()) return Fail(doe.status());
  spec.doe_size = *doe;
  auto seed = flags->GetDouble("seed", static_cast<double>(spec.seed));
  if (!seed.ok()) return Fail(seed.status());
  if (*seed < 0 || *seed != std::floor(*seed) || *seed > 9007199254740992.0) {
    return Fail(InvalidArgumentError("--seed must be an integer in [0, 2^53]"));
  }
  spec.seed = static_cast<std::uint64_t>(*seed);
  auto iters = flags->GetInt("max-iterations", spec.max_iterations, 1, 10000);
  if (!iters.ok()) return Fail(iters.status());
  spec.max_iterations = *iters;
  if (flags->Has("optimizer")) {
    const std::string o = flags->Get("optimizer");
    if (o == "slsqp") {
      spec.optimizer = engine::StudyOptimizer::kSlsqp;
    } else if (o == "cobyla") {
      spec.optimizer = engine::StudyOptimizer::kCobyla;
    } else if (o == "bobyqa") {
      spec.optimizer = engine::StudyOptimizer::kBobyqa;
    } else if (o == "none") {
      spec.optimizer = engine::StudyOptimizer::kNone;
    } else {
      return Fail(InvalidArgumentError("--optimizer: '" + o + "' is not one of slsqp, cobyla, bobyqa, none"));
    }
  }
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  auto threads = flags->GetInt("threads", static_cast<int>(hw), 1, 256);
  if (!threads.ok()) return Fail(threads.status());
  if (Status s = engine::ValidateStudySpec(spec); !s.ok()) return Fail(s);

  const engine::ModelParameters params = engine::PaperModel();
  std::vector<engine::DriveCycle> cycles;
  std::vector<engine::WeightedCycle> weighted;
  for (const engine::StudyCycleSpec& c : spec.cycles) {
    auto cycle = LoadCycle(c.cycle, params);
    if (!cycle.ok()) return Fail(cycle.status());
    cycles.push_back(*cycle);
    weighted.push_back({*cycle, c.weight});
  }
  const engine::BatchEvaluator evaluator = engine::MakeLocalEvaluator(params, weighted, spec.dp, *threads);
  ProgressBar bar(!flags->Has("quiet") && ::isatty(2));
  const engine::StudyResult r =
      engine::RunStudy(spec, params, cycles, evaluator, [&](const engine::StudyEvent& e) { bar.Update(e); });
  if (flags->Has("out")) {
    if (Status s = WriteOutDir(flags->Get("out"), spec, r); !s.ok()) return Fail(s);
  }
  if (flags->Has("json")) {
    std::cout << StudyResultToJson(spec, r).Pretty() << "\n";
    return kExitOk;
  }
  std::cout << "Study '" << spec.name << "': " << engine::StudyTerminationName(r.termination) << " (" << r.message
            << ")\n"
            << "  evaluations " << r.counts.evaluated << ", DP runs " << r.counts.dp_runs << ", DP runs saved by "
            << "feasibility first " << r.counts.dp_runs_saved << ", DP-infeasible " << r.counts.dp_infeasible
            << ", optimizer steps " << r.iterations.size() << ", wall " << FixedDouble(r.wall_s, 1) << " s\n\n"
            << Table3(r) << "\n"
            << ParetoTable(r, 15);
  return kExitOk;
}

}  // namespace hevsize::cli
