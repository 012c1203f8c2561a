#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ with clang in build-fuzz/ and runs each for a bounded time,
# seeded with tests/data/ (and ../shared/meshes/ when present). Fails on any crash or sanitizer report.
# Usage: scripts/fuzz.sh [seconds per target, default 20]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-20}"
generator=(); [ -f build-fuzz/CMakeCache.txt ] || generator=(-G Ninja)
cmake -S . -B build-fuzz "${generator[@]}" -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Release \
  -DSOFTINV_CUDA=OFF -DSOFTINV_BUILD_TESTS=OFF -DSOFTINV_BUILD_FUZZ=ON >/dev/null
targets=(fuzz_vtk_reader fuzz_msh_reader fuzz_stl_reader)
cmake --build build-fuzz --target "${targets[@]}" -j"$(nproc)"
for target in "${targets[@]}"; do
  ext="${target#fuzz_}"; ext="${ext%_reader}"
  corpus="build-fuzz/corpus/${target}"
  mkdir -p "${corpus}"
  find tests/data ../shared/meshes -maxdepth 1 -name "*.${ext}" -exec cp -f {} "${corpus}/" \; 2>/dev/null || true
  echo "== ${target}: ${seconds} s"
  # -rss_limit_mb: a reader that allocates for a huge announced count fails here, as it should.
  set +e
  UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 "build-fuzz/fuzz/${target}" "${corpus}" \
    -max_total_time="${seconds}" -max_len=200000 -rss_limit_mb=1024 -malloc_limit_mb=512 \
    -artifact_prefix="build-fuzz/${target}-" -print_final_stats=1 2>&1 | tail -n 20
  status="${PIPESTATUS[0]}"
  set -e
  if [ "${status}" != "0" ]; then
    echo "fuzz.sh: ${target} failed (exit ${status}); reproducer in build-fuzz/${target}-*" >&2
    exit 1
  fi
done
echo "fuzz.sh: all targets ran ${seconds} s each without a crash"
