#!/usr/bin/env bash
# Quick start, command 1: install what is missing, build in Release, and run the
# main job on the embedded defaults (deploy/run_main.sh): the performance
# report of the baseline and of the paper's Table 3 optimum, then a server with
# a fresh database runs the default sizing study submitted by the client, with
# live progress and the Table 3 comparison at the end.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/deploy/install_deps.sh"
bash "$ROOT/deploy/build.sh"
bash "$ROOT/deploy/run_main.sh"
