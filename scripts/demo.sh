#!/usr/bin/env bash
# Installs the dependencies, builds the cubemap_slam tool, and runs it on its built-in
# default: a short synthetic fisheye sequence of a room, rendered with ground truth through
# the built-in Lafida cam0 camera (754x480, 190 deg), then remapped onto the cube.
# Output: demo_output/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DCUBEMAP_BUILD_TESTS=OFF -DCUBEMAP_BUILD_BENCHMARKS=OFF
cmake --build build -j"$(nproc)" --target cubemap_slam_cli
build/apps/cubemap_slam synth --scenario room --frames 30 --out demo_output/room
build/apps/cubemap_slam remap --calib demo_output/room/calib_results.txt --layout cross \
  demo_output/room/images --out demo_output/cube
build/apps/cubemap_slam eval --est demo_output/room/groundtruth.txt \
  --gt demo_output/room/groundtruth.txt --plot demo_output/room_trajectory.png
echo "demo: fisheye frames in demo_output/room/images, cube crosses in demo_output/cube,"
echo "      the trajectory in demo_output/room_trajectory.png"
