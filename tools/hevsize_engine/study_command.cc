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
#include <optional>
#include <sstream>

#include "api/convert.h"
#include "api/evaluation_table.h"
#include "api/proto_json.h"
#include "engine/common/format.h"
#include "engine/design/evaluator.h"
#include "engine/design/study.h"
#include "engine/report/reports.h"
#include "engine/report/table3.h"
#include "tools/hevsize_engine/commands.h"

namespace hevsize::tool {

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

Status WriteOutDir(const std::string& dir, const engine::StudySpec& spec, const engine::StudyResult& r,
                   const engine::ModelParameters& params) {
  ::mkdir(dir.c_str(), 0755);
  struct stat st;
  if (::stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
    return InvalidArgumentError("--out: '" + dir + "' is not a directory and cannot be created");
  }
  std::ofstream csv(dir + "/evaluations.csv");
  if (!csv) return InvalidArgumentError("--out: cannot write " + dir + "/evaluations.csv");
  csv << api::StudyEvaluationTableCsv(spec, r, params);
  std::ofstream js(dir + "/result.json");
  js << api::MessageToJsonText(api::StudyResultToProto(spec, r, params));
  if (!csv || !js) return InvalidArgumentError("--out: write to " + dir + " failed");
  return OkStatus();
}

}  // namespace

StatusOr<engine::StudySpec> ReadStudySpecFile(std::string_view text, std::string_view source,
                                              std::optional<engine::ModelParameters>* model) {
  HEVSIZE_ASSIGN_OR_RETURN(hevsize::v1::StudySpec p, api::StudySpecFromJsonText(text, source));
  const std::string src(source);
  if (model != nullptr) {
    model->reset();
    if (p.has_model()) {
      HEVSIZE_ASSIGN_OR_RETURN(engine::ModelParameters params, api::ModelFromProto(p.model(), src + ": model"));
      *model = std::move(params);
    }
  }
  // The offline tool's cycles are files: CycleRef.name is "builtin" or a CSV
  // path (LoadCycle), which the service's name rule would refuse.
  std::vector<engine::StudyCycleSpec> cycles;
  for (int i = 0; i < p.cycles_size(); ++i) {
    const hevsize::v1::CycleRef& c = p.cycles(i);
    const std::string f = "spec.cycles[" + std::to_string(i) + "]";
    if (c.name().empty()) return InvalidArgumentError(src + ": " + f + ".name is empty (builtin or a CSV file)");
    StatusOr<double> weight = api::CycleWeightFromProto(c.weight(), f + ".weight");
    if (!weight.ok()) return InvalidArgumentError(src + ": " + weight.status().message());
    cycles.push_back({c.name(), *weight});
  }
  p.clear_cycles();
  StatusOr<engine::StudySpec> spec = api::StudySpecFromProto(p);
  if (!spec.ok()) return InvalidArgumentError(src + ": " + spec.status().message());
  if (!cycles.empty()) spec->cycles = std::move(cycles);
  return spec;
}

std::string ResolveCycleName(const std::string& name, const std::string& cycles_dir) {
  if (name == "builtin" || cycles_dir.empty() || !api::ValidateCycleName(name, "name").ok()) return name;
  return cycles_dir + "/" + name + ".csv";
}

StatusOr<StudySetup> LoadStudySetup(const std::string& spec_file, const std::string& cycle,
                                    const std::string& cycles_dir, const ModelArgs& model) {
  StudySetup setup;
  engine::StudySpec& spec = setup.spec;
  std::optional<engine::ModelParameters> spec_model;
  if (!spec_file.empty()) {
    HEVSIZE_ASSIGN_OR_RETURN(std::string text, ReadFile(spec_file));
    HEVSIZE_ASSIGN_OR_RETURN(spec, ReadStudySpecFile(text, spec_file, &spec_model));
  }
  if (!cycle.empty()) spec.cycles = {engine::StudyCycleSpec{cycle, 1.0}};
  if (spec_model.has_value() && !model.given) {
    setup.params = *std::move(spec_model);
  } else {
    HEVSIZE_ASSIGN_OR_RETURN(setup.params, ReadModel(model));
  }
  for (const engine::StudyCycleSpec& c : spec.cycles) {
    auto loaded = LoadCycle(ResolveCycleName(c.cycle, cycles_dir), setup.params);
    if (!loaded.ok()) {
      if (cycles_dir.empty() && api::ValidateCycleName(c.cycle, "name").ok() && c.cycle != "builtin") {
        return InvalidArgumentError(loaded.status().message() + " (to read stored-cycle names as NAME.csv " +
                                    "from a directory, pass --cycles-dir DIR, as for hevsize-server)");
      }
      return loaded.status();
    }
    setup.cycles.push_back(*loaded);
    setup.weighted.push_back({*loaded, c.weight});
  }
  return setup;
}

int RunStudyCommand(const StudyArgs& a) {
  auto setup = LoadStudySetup(a.spec, a.cycle, a.cycles_dir, a.model);
  if (!setup.ok()) return Fail(setup.status());
  engine::StudySpec& spec = setup->spec;
  if (a.doe) spec.doe_size = *a.doe;
  if (a.seed) spec.seed = *a.seed;
  if (a.max_iterations) spec.max_iterations = *a.max_iterations;
  if (a.optimizer) {
    const std::string& o = *a.optimizer;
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
  if (a.objective) {
    if (*a.objective == "fuel") {
      spec.objective = engine::StudyObjective::kFuel;
    } else if (*a.objective == "tco") {
      spec.objective = engine::StudyObjective::kTco;
    } else {
      return Fail(InvalidArgumentError("--objective: '" + *a.objective + "' is not one of fuel, tco"));
    }
  }
  if (!engine::ParseControllerKind(a.controller, &spec.controller)) {
    return Fail(InvalidArgumentError("--controller: '" + a.controller + "' is not one of dp, ecms, rules"));
  }
  const int* threads = &a.threads;
  if (Status s = engine::ValidateStudySpec(spec); !s.ok()) return Fail(s);
  const engine::ModelParameters& params = setup->params;
  const std::vector<engine::DriveCycle>& cycles = setup->cycles;
  const std::vector<engine::WeightedCycle>& weighted = setup->weighted;
  if (Status s = engine::ValidateDpOptionsForModel(spec.dp, params, "spec.dp."); !s.ok()) return Fail(s);
  // A TCO study under hevsize-2027 prices battery wear in its DP (model spec 13.2).
  const engine::BatchEvaluator evaluator =
      engine::MakeLocalEvaluator(params, weighted, engine::StudyDpOptions(spec, params), *threads, spec.controller);
  ProgressBar bar(!a.quiet && ::isatty(2));
  if (spec.kind == engine::StudyKind::kPareto) {
    // The same run as `hevsize-engine pareto` and a PARETO study on the
    // server; --json prints the typed StudyResult with `pareto` set.
    const engine::ParetoResult pr = engine::RunPareto(spec, spec.pareto, params, cycles, evaluator,
                                                      [&](const engine::StudyEvent& e) { bar.Update(e); });
    if (a.json) {
      std::cout << api::MessageToJsonText(api::ParetoStudyResultToProto(spec, pr, params));
      return kExitOk;
    }
    std::cout << "Pareto study '" << spec.name << "': " << pr.message << " (fuel study "
              << engine::StudyTerminationName(pr.study.termination) << "), evaluations " << pr.counts.evaluated
              << ", DP runs " << pr.counts.dp_runs << ", wall " << FixedDouble(pr.wall_s, 1) << " s\n\n"
              << ParetoFrontTable(pr);
    return kExitOk;
  }
  const engine::StudyResult r =
      engine::RunStudy(spec, params, cycles, evaluator, [&](const engine::StudyEvent& e) { bar.Update(e); });
  if (!a.out.empty()) {
    if (Status s = WriteOutDir(a.out, spec, r, params); !s.ok()) return Fail(s);
  }
  if (a.json) {
    std::cout << api::MessageToJsonText(api::StudyResultToProto(spec, r, params));
    return kExitOk;
  }
  std::cout << "Study '" << spec.name << "' (objective " << engine::StudyObjectiveName(spec.objective)
            << ", controller " << engine::ControllerKindName(spec.controller) << "): " << engine::StudyTerminationName(r.termination) << " (" << r.message << ")\n"
            << "  evaluations " << r.counts.evaluated << ", DP runs " << r.counts.dp_runs << ", DP runs saved by "
            << "feasibility first " << r.counts.dp_runs_saved << ", DP-infeasible " << r.counts.dp_infeasible
            << ", optimizer steps " << r.iterations.size() << ", wall " << FixedDouble(r.wall_s, 1) << " s\n\n"
            << report::StudyTable3(spec, params, r) << "\n"
            << RobustnessText(r) << "\n"
            << ParetoTable(r, 15);
  return kExitOk;
}

}  // namespace hevsize::tool
