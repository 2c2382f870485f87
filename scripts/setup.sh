#!/usr/bin/env bash
# Installs the Debian packages cascade needs (only the missing ones) and builds it.
# Usage: scripts/setup.sh [build-dir]     (default: build)
#        scripts/setup.sh --deps-only       (install the packages, build nothing)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-"$root/build"}

# What each package is for: see README.md, "Dependencies".
packages=(
  cmake g++ make pkg-config
  libmujoco-dev libqhull-dev          # physics (qhull: named by mujoco's CMake config)
  libeigen3-dev                       # small dense linear algebra (balance, control)
  libcli11-dev libtomlplusplus-dev nlohmann-json3-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libglfw3-dev libgl-dev xvfb xauth ffmpeg   # offscreen video
  gnuplot-nox                         # plots
  libopenmpi-dev openmpi-bin          # training across machines (mpirun -n K cascade train)
  python3-dev pybind11-dev python3-pybind11 python3-numpy python3-pytest   # import cascade
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "cascade setup: installing ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

[ "$build" = "--deps-only" ] && exit 0

jobs=$(nproc 2>/dev/null || echo 2)
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DCASCADE_WERROR="${CASCADE_WERROR:-OFF}" >/dev/null
cmake --build "$build" -j "$jobs"
