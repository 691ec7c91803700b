#!/usr/bin/env bash
# Installs everything libilp needs from Debian 12 packages. Idempotent: does nothing when all
# packages are present. Run as root (or with sudo available).
set -euo pipefail
PACKAGES=(
  build-essential cmake pkg-config git
  libembree-dev libeigen3-dev libopenmesh-dev libboost-program-options-dev
  nlohmann-json3-dev libpng-dev libtinygltf-dev doctest-dev coinor-libclp-dev
  opencl-headers ocl-icd-opencl-dev pocl-opencl-icd clinfo
  clang-14 libclang-rt-14-dev doxygen
  python3-dev pybind11-dev python3-pybind11 python3-numpy python3-pytest
  blender
)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
