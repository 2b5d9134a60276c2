#!/usr/bin/env bash
# Installs the Debian packages catf needs (idempotent, non-interactive), then configures and
# builds Release into build/. Safe to run again: installed packages and a built tree are reused.
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  build-essential cmake pkg-config
  libcgal-dev libgmp-dev libmpfr-dev   # exact predicates, polygon checks
  libgeographiclib-dev                 # UTM projection of Lanelet2 maps
  libpugixml-dev nlohmann-json3-dev    # XML and JSON map formats
  libeigen3-dev
  libblosc-dev zlib1g-dev              # dataset: l5kit zarr chunks, PNG files
  libgeos-dev                          # the benchmark's comparison
  libopencv-dev                        # feasibility: distance transform; dataset: rasters
  liboctomap-dev                       # feasibility: the OctoMap obstacle layer
  libgtest-dev
  libtorch-dev                         # the predictor (CPU libtorch)
  libgloo-dev                          # the headers of libtorch's Gloo process group (distributed training)
  libopenblas0-openmp                  # a fast BLAS for libtorch (the default netlib one is ~30x slower)
  pybind11-dev python3-dev             # the Python package catf (docs/python.md)
  python3-numpy python3-pytest         # numpy in and out; its tests
  python3-matplotlib                   # its plotting example (examples/python)
  chromium                             # the tests open catf view's page headless
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  echo "setup: installing ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
