#!/usr/bin/env bash
# Quick start, command 1: install what is missing, build in Release, and run the
# main job on the embedded defaults: the performance and feasibility report of
# the baseline truck and of the paper's Table 3 optimum on the built-in cycle.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/deploy/install_deps.sh"
bash "$ROOT/deploy/build.sh"
BUILD_DIR="${BUILD_DIR:-$ROOT/build}"
"$BUILD_DIR/engine/hevsize-engine" performance --design baseline --design paper-optimum --cycle builtin
