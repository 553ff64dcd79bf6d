#!/usr/bin/env bash
# Installs limbnav's build and run dependencies from Debian 12 packages.
# Idempotent: packages already installed are left alone and apt is not
# touched at all when nothing is missing.
#   bash scripts/install_deps.sh          install what is missing
#   bash scripts/install_deps.sh --list   print the package names, one a line
# LIMBNAV_WITH_MPI=1 adds OpenMPI (the test suite's MPI campaign tests).
#
# OpenCV: only the three modules the code uses (core, imgproc, imgcodecs).
# Their -dev packages ship headers and libraries but no OpenCVConfig.cmake,
# which only the libopencv-dev meta package has, with every other module,
# Qt5, VTK and GDAL (372 packages, 247 MB to download against 153 and
# 112 MB; docs/performance.md). cmake/FindOpenCVModules.cmake finds them.
# tests/check_build_deps.py checks that every package the configure step
# finds is installed by this list.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libceres-dev libgoogle-glog-dev libgflags-dev
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev
  liberfa-dev libyaml-cpp-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  clang libclang-rt-14-dev
  python3-numpy python3-matplotlib
)
if [[ "${LIMBNAV_WITH_MPI:-0}" == "1" ]]; then
  PACKAGES+=(libopenmpi-dev openmpi-bin)
fi

if [[ "${1:-}" == "--list" ]]; then
  printf '%s\n' "${PACKAGES[@]}"
  exit 0
elif [[ $# -gt 0 ]]; then
  echo "install_deps: unknown argument '$1' (only --list)" >&2
  exit 2
fi

missing=()
for pkg in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$pkg")
  fi
done

if (( ${#missing[@]} == 0 )); then
  echo "install_deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

echo "install_deps: installing ${missing[*]}"
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
