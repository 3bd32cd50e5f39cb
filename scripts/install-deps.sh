#!/usr/bin/env bash
# Installs every Debian 12 package asv needs. Idempotent: installs only what is missing.
# Needs root or sudo. Nothing outside Debian's archive is downloaded.
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config ninja-build
  libvisp-dev libopencv-dev libeigen3-dev libapriltag-dev
  liblcm-dev liblcm-bin liblcm-java openjdk-17-jdk-headless libjchart2d-java python3
  libgtest-dev libgmock-dev libbenchmark-dev
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
  gnuplot-nox iproute2 nftables
  pybind11-dev python3-dev python3-numpy python3-pytest
  clang libclang-rt-14-dev libomp-dev cppcheck clang-tidy lld
  opencv-doc
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "install-deps: missing packages (${missing[*]}) and not root; run as root or install sudo" >&2
    exit 1
  fi
fi

echo "install-deps: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
