#!/usr/bin/env bash
# Installs every Debian 12 package anisofit needs to build, test and benchmark.
# Run as root (or with sudo available). Idempotent.
set -euo pipefail
PACKAGES=(
  g++ cmake make pkg-config
  ninja-build ccache mold
  libceres-dev libeigen3-dev
  libopenexr-dev libopencv-dev libpng-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev nlohmann-json3-dev libfmt-dev libssl-dev libfast-float-dev
  libpugixml-dev
  clang-format
  pybind11-dev python3-dev python3-numpy python3-pytest python3-scipy python3-pandas python3-jsonschema
  python3-setuptools python3-wheel python3-pip python3-venv
  clang libfuzzer-14-dev
  glslang-tools
  chromium-headless-shell
  blender
)
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -eq 0 ]; then
  echo "install-deps: all packages present" >&2
  exit 0
fi
echo "install-deps: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
