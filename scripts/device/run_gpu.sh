#!/usr/bin/env bash
# On the device machine: unpacks .device-carry/gpu.tar.xz (scripts/device/pack_gpu.sh), runs test_gpu and
# bench_gpu_compliance, and writes logs and JSON to $OUT. Builds nothing.
# Usage (repo root, device): scripts/device/run_gpu.sh [benchmark filter]
set -uo pipefail
out=${OUT:-/tmp/softinv-gpu-out}
mkdir -p "$out" /tmp/softinv-gpu
tar -C /tmp/softinv-gpu -xJf .device-carry/gpu.tar.xz
dir=/tmp/softinv-gpu/gpu
{ nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.sm,clocks.max.sm --format=csv; ldd --version | head -1;
  nproc; } 2>&1 | tee "$out/machine.txt"

# The CUDA libraries: the toolkit's, else those of the Python wheels (nvidia-* packages).
cuda_dirs=/usr/local/cuda/lib64:/usr/local/cuda/lib
for lib in libcusparse.so.12 libcublas.so.13 libcusolver.so.12 libcudart.so.13; do
  found=$(find /usr/local/cuda* /usr/lib /usr/local/lib /opt -name "$lib" 2>/dev/null | head -1)
  [ -n "$found" ] && cuda_dirs=$cuda_dirs:$(dirname "$found")
done
export LD_LIBRARY_PATH=$dir/lib:$cuda_dirs:${LD_LIBRARY_PATH:-}
# Tests and benchmarks read the meshes from the compiled-in SOFTINV_SHARED_DIR (/work/shared).
[ -e /work/shared/meshes ] || { mkdir -p /work && ln -sfn "$dir/shared" /work/shared; }

# Run natively; if this glibc is older than the build machine's, through the carried loader and glibc.
launch=()
if ! "$dir/test_gpu" --gtest_list_tests > /dev/null 2>&1; then
  echo "native start failed, using the carried glibc:"; "$dir/test_gpu" --gtest_list_tests 2>&1 | head -3
  launch=("$dir/glibc/ld-linux-x86-64.so.2" --library-path "$dir/glibc:$LD_LIBRARY_PATH")
fi
ldd "$dir/test_gpu" | grep -E "not found|cusparse|cublas\.|cusolver|cudart" | tee -a "$out/machine.txt"

"${launch[@]}" "$dir/test_gpu" --gtest_output="json:$out/test_gpu.json" 2>&1 | tee "$out/test_gpu.log" | tail -40
filter=${1:-.}
OMP_NUM_THREADS=${OMP_NUM_THREADS:-16} "${launch[@]}" "$dir/bench_gpu_compliance" --benchmark_filter="$filter" \
  --benchmark_out="$out/bench_gpu.json" --benchmark_out_format=json 2>&1 | tee "$out/bench_gpu.log" | tail -30
