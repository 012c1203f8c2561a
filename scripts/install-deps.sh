#!/usr/bin/env bash
# Installs the Debian 12 packages softinv needs, only those that are missing (a no-op when all are there).
# Run as root (or with sudo available). Used by both of the README's commands and by CI.
set -euo pipefail
packages=(
  build-essential cmake pkg-config git   # compilers and the build
  ninja-build                            # the build tool the scripts configure (parallel across targets)
  libeigen3-dev                          # dense and sparse linear algebra (FEM, cpu-ref backend, QP)
  libsuitesparse-dev libmetis-dev        # CHOLMOD supernodal Cholesky with METIS ordering (cpu backend)
  libopenblas-dev                        # the BLAS under CHOLMOD and the SYRK of W
  libomp-dev                             # OpenMP runtime headers
  libgtest-dev libgmock-dev              # tests
  libbenchmark-dev                       # benchmarks (bench/, built on demand)
  nlohmann-json3-dev                     # JSON: QPCC dumps, summaries, tables
  libcli11-dev                           # the command line
  libgmsh-dev                            # tetrahedral meshing of the robots' shapes
  clang libclang-rt-14-dev               # libFuzzer (the mesh-reader fuzz targets) and the tests' ASan+UBSan build
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
