#!/usr/bin/env bash
# Installs every Debian package ironbag needs to build, test and run its demo.
# Safe to run again: only missing packages are installed. Needs root (or sudo).
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config
  curl xz-utils  # scripts/tsan-tbb.sh (make test-tsan) downloads and unpacks oneTBB's source
  clang libclang-rt-14-dev
  libeigen3-dev libnanoflann-dev libtbb-dev libboost-math-dev
  libcli11-dev nlohmann-json3-dev libpng-dev zlib1g-dev liblzf-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libembree-dev libassimp-dev libzip-dev
  pybind11-dev python3-dev python3-numpy python3-pytest
  sweethome3d-furniture
  chromium
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages already installed"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "setup: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  SUDO="sudo"
fi
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
