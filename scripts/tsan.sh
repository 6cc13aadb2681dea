#!/usr/bin/env bash
# Builds with ThreadSanitizer and runs every test where threads share state: the map from two
# threads, the update gate, the prefetcher, local mapping, loop closing in its thread and its
# global BA in another while keyframes keep coming (the hand-built circle walk), and the
# threaded end-to-end runs (the tracker, the mapping thread, the loop closing thread). A
# reported race fails its test. Part of every CI run (scripts/test.sh). The rendered loop of
# the block (LoopClosingEndToEnd.ClosesTheLoopInItsOwnThread...) is left to the plain and the
# ASan builds: under TSan its 441 frames take longer than the whole CI run may.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh clang libclang-rt-14-dev
# clang: a third less compile time than GCC. -O1: half the compile time of -O2, and what the
# sanitizers' own docs advise.
CC=clang CXX=clang++ cmake -S . -B build-tsan -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS="-O1 -g1" \
  -DCUBEMAP_SANITIZE=thread -DCUBEMAP_BUILD_BENCHMARKS=OFF -DCUBEMAP_BUILD_APPS=OFF
cmake --build build-tsan -j"$(nproc)" --target test_libcubemap_slam_map \
  test_libcubemap_slam_map_update_gate test_libcubemap_slam_ordered_prefetcher \
  test_libcubemap_slam_local_mapping test_libcubemap_slam_loop_units \
  test_libcubemap_slam_slam_system test_libcubemap_slam_relocalization
# OMP_NUM_THREADS / OPENBLAS_NUM_THREADS=1: SuiteSparse (Ceres' sparse Schur, in BA over more
# than 60 keyframes) and its BLAS on the calling thread where they obey; libgomp is not
# instrumented and its hand-offs look like races (tests/tsan.supp covers the rest).
# halt_on_error: a reported race fails the test. Under TSan the tests run OpenCV on the
# calling thread (its TBB pool is not instrumented); tests/tsan.supp lists what libraries
# built without TSan report.
OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$PWD/tests/tsan.supp" \
  ctest --test-dir build-tsan --output-on-failure --no-tests=error -j"$(nproc)" \
    -R "libcubemap_slam/map/|map_update_gate|ordered_prefetcher|local_mapping|InItsOwnThread|Threaded"
