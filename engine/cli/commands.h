// Copyright 2026 The hevsize Authors.
//
// The subcommands of hevsize-engine. Each takes the arguments after the
// subcommand name, prints to stdout (results) and stderr (errors, progress),
// and returns the process exit code:
//   0  success (for `performance`: the report was produced, feasible or not)
//   1  the command ran but the result is negative where a script asks for it
//      (reserved; not used by the commands below)
//   2  bad input: a flag, a file, a value; a one-line message on stderr
#ifndef HEVSIZE_ENGINE_CLI_COMMANDS_H_
#define HEVSIZE_ENGINE_CLI_COMMANDS_H_

#include <optional>
#include <string>
#include <vector>

#include "engine/cli/flags.h"
#include "engine/common/json.h"
#include "engine/common/status.h"
#include "engine/dp/dp_solver.h"
#include "engine/cycle/drive_cycle.h"
#include "engine/powertrain/design_variables.h"
#include "engine/powertrain/model_parameters.h"
#include "engine/powertrain/powertrain.h"

namespace hevsize::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitBadInput = 2;

// Prints "hevsize-engine: <message>" on stderr and returns kExitBadInput.
int Fail(const Status& s);

// What most DP commands start from: --design, --cycle and the DP flags, and
// the design's powertrain under the paper model.
struct DpSetup {
  engine::DpOptions options;
  engine::DriveCycle cycle;
  engine::DesignVariables design;
  std::optional<engine::Powertrain> powertrain;  // always set by ReadDpSetup
};
StatusOr<DpSetup> ReadDpSetup(const ParsedFlags& flags);

// "builtin" (or empty) gives the built-in cycle; anything else is a CSV path.
// The cycle's step must equal the model's Ts.
StatusOr<engine::DriveCycle> LoadCycle(const std::string& spec, const engine::ModelParameters& params);

int RunPerformance(const std::vector<std::string>& args);
int RunCycleStats(const std::vector<std::string>& args);
int RunFitEngine(const std::vector<std::string>& args);
int RunEvaluate(const std::vector<std::string>& args);
int RunConvergence(const std::vector<std::string>& args);
int RunStudyCommand(const std::vector<std::string>& args);
int RunLineScan(const std::vector<std::string>& args);

}  // namespace hevsize::cli

#endif  // HEVSIZE_ENGINE_CLI_COMMANDS_H_
