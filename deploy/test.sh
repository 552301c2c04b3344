#!/usr/bin/env bash
# Quick start, command 2: install what is missing, build, and run the whole test
# suite through CTest; then check the server's lock annotations with clang's
# -Wthread-safety (build-clang/, when clang++ is installed); then build the
# store and server tests under ThreadSanitizer (a separate build in
# build-tsan/) and run them too.
# .ci/run runs exactly this. HEVSIZE_SKIP_CLANG=1 skips the clang stage,
# HEVSIZE_SKIP_TSAN=1 the ThreadSanitizer one.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/deploy/install_deps.sh"
bash "$ROOT/deploy/build.sh"
BUILD_DIR="${BUILD_DIR:-$ROOT/build}"
ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$(nproc)"

# Clang's thread-safety analysis of the server's locks (ABSL_GUARDED_BY and
# friends): a separate build in build-clang/ of the server libraries only, any
# finding an error. Skipped (with the reason) where clang++ is not installed.
# HEVSIZE_SKIP_CLANG=1 skips it.
if [ "${HEVSIZE_SKIP_CLANG:-0}" != 1 ]; then
  if command -v clang++ >/dev/null 2>&1 && command -v clang >/dev/null 2>&1; then
    CLANG_DIR="${CLANG_DIR:-$ROOT/build-clang}"
    CC=clang CXX=clang++ cmake -S "$ROOT" -B "$CLANG_DIR" -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_CXX_FLAGS="-Wthread-safety -Werror=thread-safety" \
      -DHEVSIZE_BUILD_TESTS=OFF -DHEVSIZE_BUILD_BENCHMARKS=OFF >/dev/null
    cmake --build "$CLANG_DIR" -j "$(nproc)" --target hevsize_store hevsize_evaluation hevsize_study hevsize_rpc hevsize_http hevsize_server_app
    echo "deploy/test.sh: clang -Wthread-safety build of the server libraries passed"
  else
    echo "deploy/test.sh: skipping the clang -Wthread-safety stage: clang/clang++ is not installed" \
      "(apt-get install clang to run it)"
  fi
fi

if [ "${HEVSIZE_SKIP_TSAN:-0}" != 1 ]; then
  TSAN_DIR="${TSAN_DIR:-$ROOT/build-tsan}"
  TSAN_TESTS=(server_store_test server_sizing_service_test server_watch_reactor_test server_reliability_test
              server_auth_test server_tls_test server_evaluator_service_test server_remote_evaluator_test
              server_coordinator_test server_evaluator_test
              engine_dp_dp_threads_test engine_dp_dp_backward_pass_test engine_dp_dp_solver_test
              engine_design_study_test)
  cmake -S "$ROOT" -B "$TSAN_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHEVSIZE_TSAN=ON \
    -DHEVSIZE_BUILD_BENCHMARKS=OFF >/dev/null
  cmake --build "$TSAN_DIR" -j "$(nproc)" --target hevsize-server "${TSAN_TESTS[@]}"
  # The server processes the tests start inherit TSAN_OPTIONS; any report
  # makes them (and so the test) fail.
  TSAN_OPTIONS="suppressions=$ROOT/tests/tsan.supp halt_on_error=1 exitcode=66" \
    ctest --test-dir "$TSAN_DIR" --output-on-failure -j 1 \
      -R "^(server_store_test|server_sizing_service_test|server_watch_reactor_test|server_reliability_test\.Concurrency|server_auth_test|server_tls_test|server_evaluator_service_test|server_remote_evaluator_test|server_coordinator_test|server_evaluator_test|engine_dp_dp_threads_test|engine_dp_dp_backward_pass_test\.DpBackwardPassTest\.(TablesAreBitIdenticalForAnyThreadCount|LateJoinerGivesTheSameTables|LateJoinerSetupOnALongCycleGivesTheSameTables)|engine_dp_dp_solver_test\.(DpSolverThreadsTest|DpSolverCancellationRaceTest|DpSolverErrorEstimateTest\.SameBitsForAnyThreadCount)|engine_design_study_test\.StudyMultiStartTest\.(FourStarts|MoreStarts|MultiStartIsDeterministic|FewerFarApart))"
fi
