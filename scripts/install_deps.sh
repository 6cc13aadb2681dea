#!/usr/bin/env bash
# Installs the Debian 12 packages cubemap-slam builds against, and any named as arguments
# (the fuzz build's clang). Idempotent: packages already present are left alone, and apt is
# not touched when nothing is missing.
set -euo pipefail

packages=(
  build-essential cmake ccache pkg-config
  libeigen3-dev
  libopencv-dev
  libopengv-dev
  libceres-dev
  libgtest-dev
  libbenchmark-dev
  libcli11-dev
  nlohmann-json3-dev
  libyaml-cpp-dev
  # The Python module (CUBEMAP_BUILD_PYTHON) and its tests.
  python3-dev pybind11-dev python3-numpy python3-pytest
  # The HTML report inlines Chart.js 3.9 and three.js r111 (MIT; docs/report.md).
  libjs-chart.js libjs-three
  # Real photographs as textures of the synthetic sequences (one 46 MB package, no
  # dependencies); the renderer falls back to procedural textures without it.
  mate-backgrounds
  "$@"
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages already installed"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  SUDO="sudo"
fi
echo "install_deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
