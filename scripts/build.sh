#!/usr/bin/env bash
# Configures and builds softinv into build/ (Release). Extra arguments go to CMake's configure step.
set -euo pipefail
cd "$(dirname "$0")/.."
# Ninja compiles the objects of every target side by side (Make waits for a target's dependencies first),
# for a fresh build folder; one configured earlier keeps its generator.
generator=(); [ -f build/CMakeCache.txt ] || generator=(-G Ninja)
cmake -S . -B build "${generator[@]}" -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build build -j"$(nproc)"
