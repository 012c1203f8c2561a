#!/usr/bin/env bash
# On the device machine: unpacks .device-carry/all.tar.xz (scripts/device/pack_all.sh) and runs, writing
# logs and JSON to $OUT: the GPU equivalence tests, the compliance benchmark (every backend side by side on
# this machine) and `softinv paper` on cpu and every GPU backend compiled in. Builds nothing.
# Env: PAPER_STEPS (each robot's scenario), PAPER_TIMEOUT (s, 200), TEST_TIMEOUT (150), BENCH_TIMEOUT (200), BENCH_MIN_TIME (0.2),
# BENCH_FILTER, SKIP_PAPER=1.
set -uo pipefail
out=${OUT:-/tmp/softinv-out}
mkdir -p "$out" /tmp/softinv
unpack() {  # xz archive $1 into /tmp/softinv; python's lzma where tar has no xz
  tar -C /tmp/softinv -xJf "$1" 2>/dev/null ||
    python3 -c "import tarfile,sys; tarfile.open(sys.argv[1], 'r:xz').extractall('/tmp/softinv')" "$1"
}
unpack .device-carry/all.tar.xz
dir=/tmp/softinv/all
if [ -e .device-carry/libcudss.so.1.xz ]; then
  xz -dc .device-carry/libcudss.so.1.xz > "$dir/lib/libcudss.so.1" 2>/dev/null ||
    python3 -c "import lzma,sys,shutil; shutil.copyfileobj(lzma.open(sys.argv[1]), open(sys.argv[2],'wb'))" \
      .device-carry/libcudss.so.1.xz "$dir/lib/libcudss.so.1"
fi
{ nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv; ldd --version | head -1; nproc;
  grep -m1 "model name" /proc/cpuinfo; echo "libcudss on the machine:";
  find / -xdev -name 'libcudss*' 2>/dev/null | head; } 2>&1 | tee "$out/machine.txt"
cuda_dirs=/usr/local/cuda/lib64
for lib in libcusparse.so.12 libcublas.so.13 libcusolver.so.12 libcudart.so.13 libnvrtc.so.13; do
  found=$(find /usr/local/cuda* /usr/lib /usr/local/lib /opt -name "$lib" 2>/dev/null | head -1)
  [ -n "$found" ] && cuda_dirs=$cuda_dirs:$(dirname "$found")
done
export LD_LIBRARY_PATH=$dir/lib:$cuda_dirs:${LD_LIBRARY_PATH:-}
[ -e /work/shared/meshes ] || { mkdir -p /work && ln -sfn "$dir/shared" /work/shared; }
ldd "$dir/softinv" | grep "not found" | tee -a "$out/machine.txt"
export OPENBLAS_NUM_THREADS=1
timeout "${TEST_TIMEOUT:-150}" "$dir/test_gpu" 2>&1 | tee "$out/test_gpu.log" | tail -30
timeout "${BENCH_TIMEOUT:-200}" "$dir/bench_gpu_compliance" --benchmark_filter="${BENCH_FILTER:--Box60k/cpu-ref}" --benchmark_min_time="${BENCH_MIN_TIME:-0.2}" \
  --benchmark_out="$out/bench_gpu.json" --benchmark_out_format=json 2>&1 | tail -30
"$dir/softinv" backends 2>&1 | tee "$out/backends.txt"
[ "${SKIP_PAPER:-0}" = 1 ] && exit 0
backends=(--backend cpu --backend gpu-sparse --backend gpu-dense)
grep -q "^gpu-cudss.*yes.*yes" "$out/backends.txt" && backends+=(--backend gpu-cudss)
[ -n "${PAPER_STEPS:-}" ] && backends+=(--steps "$PAPER_STEPS")  # default: each robot's own scenario
timeout "${PAPER_TIMEOUT:-200}" "$dir/softinv" paper "${backends[@]}" \
  --out /tmp/softinv/paper 2>&1 | tee "$out/paper.log" | tail -40
cp /tmp/softinv/paper/table2.md /tmp/softinv/paper/table2.json /tmp/softinv/paper/table1.md "$out/" 2>/dev/null
