#!/usr/bin/env bash
# Installs every package mocapz needs to build, test and benchmark (Debian/Ubuntu, as root).
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends \
  build-essential cmake ninja-build pkg-config \
  libeigen3-dev libtbb-dev libhdf5-dev zlib1g-dev \
  libopenblas0-pthread \
  libgtest-dev libgmock-dev nlohmann-json3-dev libcli11-dev \
  clang libclang-rt-14-dev \
  xz-utils zstd gzip python3 python3-h5py python3-numpy \
  python3-dev pybind11-dev python3-pybind11 python3-pytest \
  libopenmpi-dev openmpi-bin \
  chromium >/dev/null
# The viewer page (src/viewer) is bundled with node and npm at build time: Debian's unless the
# machine has its own (a NodeSource node brings npm, and Debian's npm would conflict with it).
if ! command -v npm >/dev/null || ! command -v node >/dev/null; then
  $SUDO apt-get install -y -qq --no-install-recommends nodejs npm >/dev/null
fi
echo "install-deps: done"
