#!/usr/bin/env bash
# Installs what is missing, builds, and runs the main job.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
./scripts/build.sh
./build/apps/softinv mesh generate box --size 5 --out build/demo_bar.vtk
./build/apps/softinv static --mesh build/demo_bar.vtk --young 600 --poisson 0.45 --density 4.4e-7 --gravity 0,0,-9810 --fix "x<0.001" --out build/demo_disp.csv "$@"
