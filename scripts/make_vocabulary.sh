#!/usr/bin/env bash
# Rebuilds the default vocabulary data/vocabulary/orb_k10_l4.cmvoc bit for bit: ORB on the
# photographs of Debian 12's plasma-workspace-wallpapers (4:5.27.5-2; not the textures the
# synthetic sequences are rendered with, which come from mate-backgrounds), k 10, L 4, seed 1.
#   bash scripts/make_vocabulary.sh [OUT]   (default: the file in the repository)
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-data/vocabulary/orb_k10_l4.cmvoc}"
if ! dpkg-query -W -f='${Status}' plasma-workspace-wallpapers 2>/dev/null | grep -q "install ok installed"; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends plasma-workspace-wallpapers
fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target cubemap_slam_cli
build/apps/cubemap_slam vocab --photos /usr/share/wallpapers --max-side 2560 --photo-features 8000 \
  --k 10 --levels 4 --seed 1 --out "$out"
