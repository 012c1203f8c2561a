#!/usr/bin/env bash
# Installs what is missing, builds, runs every test; then the sanitizer (ASan + UBSan) build of the tests.
# This is the README's test command and what CI runs.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
./scripts/build.sh
# ctest -j runs two OpenMP processes side by side on the cores: with the default (spinning) wait policy their
# idle threads take each other's cores. Passive waiting ran two robot tests side by side in 5.4 s against 8.1 s
# (2-core Xeon). It changes no result, only how idle threads wait.
export OMP_WAIT_POLICY=passive
(cd build && ctest --output-on-failure -j"$(nproc)" --timeout 600)
./scripts/fuzz.sh "${SOFTINV_FUZZ_SECONDS:-15}"
if [ "${SOFTINV_SKIP_SANITIZE:-0}" != "1" ]; then
  # clang: it compiles the instrumented tests about 1.8 times faster than GCC 12 (measured on the solvers'
  # unity batch, 150 s against 264 s on a 2-core Xeon). The robots' full default scenarios skip under ASan.
  generator=(); [ -f build-sanitize/CMakeCache.txt ] || generator=(-G Ninja)
  cmake -S . -B build-sanitize "${generator[@]}" -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
    -DCMAKE_BUILD_TYPE=Sanitize -DSOFTINV_CUDA=OFF >/dev/null
  cmake --build build-sanitize -j"$(nproc)" --target test_core test_cpu test_gpu test_solvers test_robots
  (cd build-sanitize && ASAN_OPTIONS=detect_leaks=0 UBSAN_OPTIONS=print_stacktrace=1 \
     ctest --output-on-failure -j"$(nproc)" --timeout 900)
fi
