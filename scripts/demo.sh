#!/usr/bin/env bash
# Installs the dependencies, builds the cubemap_slam tool, and runs it on its built-in
# default: a synthetic fisheye sequence (10 s walking around a furnished room) rendered with
# ground truth through the built-in Lafida cam0 camera (754x480, 190 deg), monocular cubemap
# SLAM on it, the evaluation against the ground truth and a plot. Output: demo_output/. Also
# builds the Python module (build/python/cubemap*.so, docs/python.md).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DCUBEMAP_BUILD_TESTS=OFF -DCUBEMAP_BUILD_BENCHMARKS=OFF \
  -DCUBEMAP_BUILD_PYTHON=ON
cmake --build build -j"$(nproc)" --target cubemap_slam_cli cubemap_python
build/apps/cubemap_slam synth --scenario room --frames 300 --out demo_output/room
build/apps/cubemap_slam run --dataset demo_output/room --out demo_output/slam
build/apps/cubemap_slam remap --calib demo_output/room/calib_results.txt --layout cross \
  demo_output/room/images/000000.png demo_output/room/images/000150.png --out demo_output/cube
echo "demo: fisheye frames in demo_output/room/images, two cube crosses in demo_output/cube,"
echo "      SLAM outputs in demo_output/slam (trajectory.txt, keyframes.txt, map.ply,"
echo "      stats.json, evaluation.json) and the trajectory plot demo_output/slam/trajectory.png;"
echo "      the Python module: PYTHONPATH=build/python python3 -c 'import cubemap' (docs/python.md)"
