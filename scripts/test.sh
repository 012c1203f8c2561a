#!/usr/bin/env bash
# Installs what is missing, builds, runs every test; then the sanitizer (ASan + UBSan) build of the tests.
# This is the README's test command and what CI runs.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
./scripts/build.sh
(cd build && ctest --output-on-failure -j"$(nproc)" --timeout 600)
./scripts/fuzz.sh "${SOFTINV_FUZZ_SECONDS:-15}"
if [ "${SOFTINV_SKIP_SANITIZE:-0}" != "1" ]; then
  generator=(); [ -f build-sanitize/CMakeCache.txt ] || generator=(-G Ninja)
  cmake -S . -B build-sanitize "${generator[@]}" -DCMAKE_BUILD_TYPE=Sanitize -DSOFTINV_CUDA=OFF >/dev/null
  cmake --build build-sanitize -j"$(nproc)" --target test_core test_cpu test_gpu test_solvers test_robots
  (cd build-sanitize && ASAN_OPTIONS=detect_leaks=0 UBSAN_OPTIONS=print_stacktrace=1 \
     ctest --output-on-failure -j"$(nproc)" --timeout 900 -LE slow)
fi
