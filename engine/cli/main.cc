// Copyright 2026 The hevsize Authors.
//
// hevsize-engine: the offline tool for people and scripts without a server.
#include <iostream>
#include <string>
#include <vector>

#include "engine/cli/commands.h"

namespace {

constexpr char kUsage[] =
    "usage: hevsize-engine COMMAND [flags]\n"
    "\n"
    "commands:\n"
    "  performance [--design SPEC]... [--cycle FILE|builtin] [--json]\n"
    "      performance constraints and feasibility of one or more designs; SPEC is\n"
    "      'baseline', 'paper-optimum' or k=v,... over the baseline with the keys\n"
    "      mot_tor, mot_spd, motorp, vdscale, sscale, bat_num, bat_ah, i0\n"
    "  cycle-stats FILE|builtin [--json]\n"
    "      statistics of a drive cycle (CSV time_s,speed_mps[,grade])\n"
    "  fit-engine MAP.csv --displacement-l L [--stroke-m S] [--lhv-mj-kg H] [--json]\n"
    "      least-squares Willans coefficients of a fuel map (speed rpm, torque N*m, fuel g/h)\n"
    "  evaluate [--design SPEC] [--cycle FILE|builtin] [--soc-step S] [--controls N]\n"
    "           [--beta G] [--threads N] [--boundary level-set|naive] [--trajectory out.csv] [--json]\n"
    "      performance check, then the DP: fuel (g, L/100 km, mpg), shifts, final SOC, wall time\n"
    "  convergence [--design SPEC] [--cycle ...] [--soc-steps a,b,...] [--control-counts n,m,...]\n"
    "           [--boundary ...] [--json]\n"
    "      DP fuel for a sequence of refined grids\n"
    "  line-scan [--design SPEC] [--cycle ...] [--variable NAME] [--points N] [--step DU]\n"
    "      DP fuel along a line in one normalized variable: the grid noise behind fd_step\n"
    "  study [--spec spec.json] [--cycle FILE|builtin] [--doe N] [--seed S]\n"
    "        [--optimizer slsqp|cobyla|bobyqa|none] [--max-iterations N] [--threads N]\n"
    "        [--out DIR] [--json] [--quiet]\n"
    "      a sizing study: optimal Latin hypercube, then SQP; Table 3 and the effect Pareto\n"
    "\n"
    "exit codes: 0 success, 2 bad input (a one-line message on stderr)\n";

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "hevsize-engine: missing COMMAND (see hevsize-engine --help)\n";
    return hevsize::cli::kExitBadInput;
  }
  if (std::string(argv[1]) == "--help" || std::string(argv[1]) == "help") {
    std::cout << kUsage;
    return 0;
  }
  const std::string command = argv[1];
  const std::vector<std::string> args(argv + 2, argv + argc);
  if (command == "performance") return hevsize::cli::RunPerformance(args);
  if (command == "cycle-stats") return hevsize::cli::RunCycleStats(args);
  if (command == "fit-engine") return hevsize::cli::RunFitEngine(args);
  if (command == "evaluate") return hevsize::cli::RunEvaluate(args);
  if (command == "convergence") return hevsize::cli::RunConvergence(args);
  if (command == "study") return hevsize::cli::RunStudyCommand(args);
  if (command == "line-scan") return hevsize::cli::RunLineScan(args);
  std::cerr << "hevsize-engine: unknown command '" << command << "' (see hevsize-engine --help)\n";
  return hevsize::cli::kExitBadInput;
}
