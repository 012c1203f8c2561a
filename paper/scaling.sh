#!/usr/bin/env bash
# Scaling study: runs a few steps of trunk-cup at 1, 2, 4, 8, 16 (and, with a GPU, 32) times the paper's
# DoFs on each backend and keeps each run's summary.json (phase times, DoFs) under OUT (default
# paper/scaling). cpu-ref, the one-solve-per-row reference, is run up to 4x only (it takes minutes beyond).
# Plot with: paper/make_figures.sh --scaling-dir paper/scaling
# Usage: paper/scaling.sh [softinv binary] [out dir] [steps]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
softinv=${1:-$here/../build/apps/softinv}
out=${2:-$here/scaling}
steps=${3:-3}
mkdir -p "$out"
backends=$("$softinv" backends | awk '$3 == "yes" && $1 != "auto" {print $1}' || true)
[ -n "$backends" ] || backends="cpu-ref cpu"
for backend in $backends; do
  sizes="1 2 4 8 16"
  case "$backend" in
    cpu-ref) sizes="1 2 4" ;;
    gpu-*) sizes="1 2 4 8 16 32" ;;
  esac
  for s in $sizes; do
    dir="$out/trunk-cup-$backend-$s"
    echo "scaling: trunk-cup size $s on $backend"
    "$softinv" run trunk-cup --size "$s" --steps "$steps" --backend "$backend" --frame-every 0 --out "$dir" > "$dir.log" 2>&1 ||
      echo "  (failed: see $dir.log)"
  done
done
