#!/usr/bin/env bash
# Packs, for one device run, the CUDA build's test_gpu, bench_gpu_compliance and softinv binaries, the
# non-CUDA shared libraries they need (CHOLMOD, OpenBLAS, gmsh and its OpenCASCADE libraries, ...) and the
# shared meshes into .device-carry/ (ignored by git); scripts/device/run_all.sh uses them on the device.
# Carry both .device-carry/all.tar.xz and, in a build with cuDSS, .device-carry/libcudss.so.1.xz.
# Usage (repo root): scripts/device/pack_all.sh [build-dir]
set -euo pipefail
build=${1:-build-gpu}
stage=$(mktemp -d)
mkdir -p "$stage/all/lib" "$stage/all/shared/meshes" .device-carry
cp "$build/tests/test_gpu" "$build/bench/bench_gpu_compliance" "$build/apps/softinv" "$stage/all/"
skip='linux-vdso|ld-linux|libcuda|libcudss|libnvrtc|libcudart|libcublas|libcusparse|libcusolver|libnvJitLink|libc\.so|libm\.so|libpthread|libdl\.so|librt\.so'
for bin in "$stage"/all/test_gpu "$stage"/all/bench_gpu_compliance "$stage"/all/softinv; do
  ldd "$bin" | awk '/=>/ {print $1, $3}' | while read -r name path; do
    [[ "$name" =~ $skip ]] || cp -L "$path" "$stage/all/lib/$name"
  done
done
cp "${SOFTINV_SHARED_DIR:-$(pwd)/../shared}"/meshes/{trunk,wheel,bar}.vtk "$stage/all/shared/meshes/"
tar -C "$stage" -cf - all | xz -T2 "-${XZ_LEVEL:-6}" > .device-carry/all.tar.xz
rm -rf "$stage"
# cuDSS (gpu-cudss) travels on its own, compressed once: .device-carry/libcudss.so.1.xz (~?? MB of 167).
lib=$(ldd "$build/apps/softinv" | awk '/libcudss/ {print $3}')
if [ -n "$lib" ] && [ ! -e .device-carry/libcudss.so.1.xz ]; then xz -9 -T2 -c "$lib" > .device-carry/libcudss.so.1.xz; fi
ls -la .device-carry/
