#!/usr/bin/env bash
# Packs the GPU test and benchmark binaries built in build-gpu, the shared libraries they need that a bare
# device machine lacks (CHOLMOD, METIS, OpenBLAS, libgomp, GoogleTest/Benchmark, libstdc++, ...; not the CUDA
# libraries, which the device has), a fallback glibc and the three shared meshes into
# .device-carry/gpu.tar.xz (ignored by git), for `run` with carry [".device-carry"].
# Usage (repo root): scripts/device/pack_gpu.sh [build-dir]
set -euo pipefail
build=${1:-build-gpu}
stage=$(mktemp -d)
mkdir -p "$stage/gpu/lib" "$stage/gpu/glibc" "$stage/gpu/shared/meshes"
cp "$build/tests/test_gpu" "$build/bench/bench_gpu_compliance" "$stage/gpu/"
skip='linux-vdso|ld-linux|libcuda|libcudart|libcublas|libcusparse|libcusolver|libnvJitLink|libc\.so|libm\.so|libpthread|libdl\.so|librt\.so'
for bin in "$stage"/gpu/test_gpu "$stage"/gpu/bench_gpu_compliance; do
  ldd "$bin" | awk '/=>/ {print $1, $3}' | while read -r name path; do
    if [[ "$name" =~ $skip ]]; then continue; fi
    cp -L "$path" "$stage/gpu/lib/$name"
  done
done
for name in libc.so.6 libm.so.6 libpthread.so.0 libdl.so.2 librt.so.1; do
  cp -L "/lib/x86_64-linux-gnu/$name" "$stage/gpu/glibc/"
done
cp -L /lib64/ld-linux-x86-64.so.2 "$stage/gpu/glibc/"
shared=${SOFTINV_SHARED_DIR:-$(pwd)/../shared}
cp "$shared"/meshes/{trunk,wheel,bar}.vtk "$stage/gpu/shared/meshes/" 2>/dev/null || echo "no shared meshes at $shared"
mkdir -p .device-carry
tar -C "$stage" -cJf .device-carry/gpu.tar.xz gpu
rm -rf "$stage"
ls -la .device-carry/gpu.tar.xz
