#!/usr/bin/env bash
# Quick start, command 2: install what is missing, build, and run the whole test
# suite through CTest; then check the server's lock annotations with clang's
# -Wthread-safety (build-clang/, when clang++ is installed); then run every
# libFuzzer target for a bounded time (build-fuzz/, clang); then build the
# store and server tests under ThreadSanitizer (a separate build in
# build-tsan/) and run them too.
# .ci/run runs exactly this. HEVSIZE_SKIP_CLANG=1 skips the clang stage,
# HEVSIZE_SKIP_FUZZ=1 the fuzzing one, HEVSIZE_SKIP_TSAN=1 the ThreadSanitizer
# one.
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

# Coverage-guided fuzzing (docs/design/testing.md): every fuzz_*_libfuzzer
# target the build defines (tests/CMakeLists.txt, hevsize_add_libfuzzer) runs
# for HEVSIZE_FUZZ_SECONDS (default 60) over a copy of its seed corpus
# tests/fuzz/corpus/fuzz_<name>/ (an empty one when it has none), under
# AddressSanitizer and LeakSanitizer; a crash, leak, timeout or an input
# over the memory limit fails the stage and leaves the input in
# build-fuzz/findings/<target>/. Skipped (with the reason) where clang is not
# installed. HEVSIZE_SKIP_FUZZ=1 skips it.
if [ "${HEVSIZE_SKIP_FUZZ:-0}" != 1 ]; then
  if command -v clang++ >/dev/null 2>&1 && command -v clang >/dev/null 2>&1; then
    FUZZ_DIR="${FUZZ_DIR:-$ROOT/build-fuzz}"
    FUZZ_SECONDS="${HEVSIZE_FUZZ_SECONDS:-60}"
    CC=clang CXX=clang++ cmake -S "$ROOT" -B "$FUZZ_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHEVSIZE_LIBFUZZER=ON \
      -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link,address" -DCMAKE_C_FLAGS="-fsanitize=fuzzer-no-link,address" \
      -DHEVSIZE_BUILD_BENCHMARKS=OFF >/dev/null
    # The targets, from the build's own list: one added in tests/CMakeLists.txt joins here.
    mapfile -t FUZZ_TARGETS < <(cmake --build "$FUZZ_DIR" --target help | grep -oE 'fuzz_[a-z0-9_]+_libfuzzer' | sort -u)
    if [ "${#FUZZ_TARGETS[@]}" -eq 0 ]; then
      echo "deploy/test.sh: the fuzz build defines no fuzz_*_libfuzzer target" >&2
      exit 1
    fi
    cmake --build "$FUZZ_DIR" -j "$(nproc)" --target "${FUZZ_TARGETS[@]}"
    for target in "${FUZZ_TARGETS[@]}"; do
      name="${target%_libfuzzer}"
      work="$FUZZ_DIR/corpus/$name"
      findings="$FUZZ_DIR/findings/$target"
      rm -rf "$work" "$findings"
      mkdir -p "$work" "$findings"
      if [ -d "$ROOT/tests/fuzz/corpus/$name" ]; then cp -R "$ROOT/tests/fuzz/corpus/$name/." "$work/"; fi
      binary="$(find "$FUZZ_DIR" -type f -name "$target" -perm -u+x | head -n 1)"
      echo "deploy/test.sh: fuzzing $target for ${FUZZ_SECONDS} s over $(ls "$work" | wc -l) seeds"
      if ! "$binary" -max_total_time="$FUZZ_SECONDS" -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 \
           -artifact_prefix="$findings/" "$work" >"$FUZZ_DIR/$target.log" 2>&1; then
        tail -n 60 "$FUZZ_DIR/$target.log" >&2
        echo "deploy/test.sh: $target found a problem; the input is in $findings/" \
             "(reproduce: $binary <input>; add it to tests/fuzz/corpus/$name/ once fixed)" >&2
        exit 1
      fi
      grep -E '^stat::number_of_executed_units|^Done' "$FUZZ_DIR/$target.log" || true
    done
    echo "deploy/test.sh: ${#FUZZ_TARGETS[@]} libFuzzer targets ran ${FUZZ_SECONDS} s each without a finding"
  else
    echo "deploy/test.sh: skipping the libFuzzer stage: clang/clang++ is not installed" \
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
