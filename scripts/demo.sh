#!/usr/bin/env bash
# Installs the dependencies, builds the cubemap_slam tool, and runs it on its built-in
# default: a synthetic fisheye frame from the built-in Lafida cam0 camera (754x480, 190 deg),
# remapped to the unfolded cube. Output: demo_output/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DCUBEMAP_BUILD_TESTS=OFF -DCUBEMAP_BUILD_BENCHMARKS=OFF
cmake --build build -j"$(nproc)" --target cubemap_slam_cli
build/apps/cubemap_slam remap --demo --layout cross --out demo_output
build/apps/cubemap_slam remap --demo --layout faces --margin 16 --out demo_output/faces
echo "demo: see demo_output/demo_fisheye.png (input) and demo_output/demo_fisheye_cross.png"
