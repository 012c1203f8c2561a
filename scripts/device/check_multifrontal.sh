#!/usr/bin/env bash
# gpu-multifrontal's kernels on the device, after run_all.sh has unpacked the binaries in /tmp/softinv/all:
# compute-sanitizer memcheck and racecheck over its tests, then Nsight Compute's duration of every kernel of
# three factor + W steps (`softinv compliance`, 100 random rows) on the shared trunk and on the cup.
# Writes $OUT/sanitizer.log and $OUT/ncu_{trunk,cup}.txt.
# Usage (repo root, on the device): bash scripts/device/check_multifrontal.sh
# Env: STEPS ("sanitize ncu"; "phases" times the two bodies' phases without ncu)
set -uo pipefail
dir=/tmp/softinv/all
out=${OUT:-/tmp/softinv/out}
mkdir -p "$out"
export LD_LIBRARY_PATH="$dir/lib:${LD_LIBRARY_PATH:-}"
export PATH="$PATH:/usr/local/cuda/bin"
steps=" ${STEPS:-sanitize ncu} "
if [[ "$steps" == *" sanitize "* ]]; then
  for tool in memcheck racecheck; do
    timeout 150 compute-sanitizer --tool "$tool" "$dir/test_gpu" --gtest_filter='GpuBackends.Multifrontal*' \
      2>&1 | tee -a "$out/sanitizer.log" | grep -E "ERROR SUMMARY|PASSED|FAILED|RACECHECK SUMMARY" 
  done
fi
if [[ "$steps" == *" ncu "* || "$steps" == *" phases "* ]]; then
  "$dir/softinv" mesh generate cup --out /tmp/softinv/cup.vtk > /dev/null
  for body in trunk cup; do
    if [ "$body" = trunk ]; then args=(--mesh "$dir/shared/meshes/trunk.vtk" --fix "z<20"); else
      args=(--mesh /tmp/softinv/cup.vtk --fix "z<0.000001" --young 500); fi
    "$dir/softinv" compliance "${args[@]}" --backend gpu-multifrontal --repeat 20 2>&1 | tail -6 > "$out/phases_$body.txt"
    [[ "$steps" == *" ncu "* ]] && timeout 150 ncu --clock-control none --print-summary per-kernel --metrics gpu__time_duration.sum \
      "$dir/softinv" compliance "${args[@]}" --backend gpu-multifrontal --repeat 3 > "$out/ncu_$body.txt" 2>&1
    echo "$body: $(grep -c 'gpu__time_duration' "$out/ncu_$body.txt") kernels; phases (median of 20):"
    cat "$out/phases_$body.txt"
  done
fi
