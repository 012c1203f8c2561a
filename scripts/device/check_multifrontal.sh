#!/usr/bin/env bash
# gpu-multifrontal's kernels on the device, after run_all.sh has unpacked the binaries in /tmp/softinv/all:
# compute-sanitizer memcheck and racecheck over its tests, then Nsight Compute's duration of every kernel of
# NCU_REPEAT factor + W steps (`softinv compliance`, 100 random rows) on the shared trunk, on the cup and
# (BODIES) on a 60k-DoF box (`softinv mesh generate box --nodes 20000`, 180 × 35 × 35 mm, its x < 1 end fixed).
# Writes $OUT/sanitizer.log, $OUT/phases_<body>[_<backend>].txt and $OUT/ncu_<body>.txt.
# Usage (repo root, on the device): bash scripts/device/check_multifrontal.sh
# Env: STEPS ("sanitize ncu"; "phases" times the bodies' phases without ncu), BODIES ("trunk cup"; also
# "box"), PHASE_BACKENDS ("gpu-multifrontal"; the phases of each, side by side), NCU_REPEAT (3), NCU_TIMEOUT (150 s),
# NCU_CACHE ("all": ncu flushes the caches before each kernel; "none" keeps them warm, as in a real step)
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
  for body in ${BODIES:-trunk cup}; do
    case "$body" in
      trunk) args=(--mesh "$dir/shared/meshes/trunk.vtk" --fix "z<20") ;;
      cup) "$dir/softinv" mesh generate cup --out /tmp/softinv/cup.vtk > /dev/null
        args=(--mesh /tmp/softinv/cup.vtk --fix "z<0.000001" --young 500) ;;
      box) "$dir/softinv" mesh generate box --nodes 20000 --out /tmp/softinv/box.vtk > /dev/null
        args=(--mesh /tmp/softinv/box.vtk --fix "x<1") ;;
      *) echo "unknown body $body"; continue ;;
    esac
    for backend in ${PHASE_BACKENDS:-gpu-multifrontal}; do
      suffix=""
      if [ "$backend" != gpu-multifrontal ]; then suffix="_$backend"; fi
      "$dir/softinv" compliance "${args[@]}" --backend "$backend" --repeat 20 2>&1 | tail -6 > "$out/phases_$body$suffix.txt"
      echo "$body, $backend: phases (median of 20):"
      cat "$out/phases_$body$suffix.txt"
    done
    [[ "$steps" == *" ncu "* ]] && timeout "${NCU_TIMEOUT:-150}" ncu --clock-control none --cache-control "${NCU_CACHE:-all}" --print-summary per-kernel \
      --metrics gpu__time_duration.sum "$dir/softinv" compliance "${args[@]}" --backend gpu-multifrontal \
      --repeat "${NCU_REPEAT:-3}" > "$out/ncu_$body.txt" 2>&1 &&
      echo "$body: $(grep -c 'gpu__time_duration' "$out/ncu_$body.txt") kernels in ncu_$body.txt"
  done
fi
