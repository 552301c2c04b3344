#!/usr/bin/env bash
# Quick start, command 2: install what is missing, build, and run the whole test
# suite through CTest; then build the store and server tests under
# ThreadSanitizer (a separate build in build-tsan/) and run them too.
# .ci/run runs exactly this. HEVSIZE_SKIP_TSAN=1 skips the second part.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/deploy/install_deps.sh"
bash "$ROOT/deploy/build.sh"
BUILD_DIR="${BUILD_DIR:-$ROOT/build}"
ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$(nproc)"

if [ "${HEVSIZE_SKIP_TSAN:-0}" != 1 ]; then
  TSAN_DIR="${TSAN_DIR:-$ROOT/build-tsan}"
  TSAN_TESTS=(server_store_test server_sizing_service_test server_reliability_test)
  cmake -S "$ROOT" -B "$TSAN_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHEVSIZE_TSAN=ON \
    -DHEVSIZE_BUILD_BENCHMARKS=OFF >/dev/null
  cmake --build "$TSAN_DIR" -j "$(nproc)" --target hevsize-server "${TSAN_TESTS[@]}"
  # The server processes the tests start inherit TSAN_OPTIONS; any report
  # makes them (and so the test) fail.
  TSAN_OPTIONS="suppressions=$ROOT/tests/tsan.supp halt_on_error=1 exitcode=66" \
    ctest --test-dir "$TSAN_DIR" --output-on-failure -j 1 \
      -R "^(server_store_test|server_sizing_service_test|server_reliability_test\.Concurrency)\."
fi
