#!/usr/bin/env bash
# Builds with ThreadSanitizer and runs the end-to-end tests (label end_to_end), where the
# tracker, the local mapping thread, the loop closing thread and its global BA share the map.
# About 20 minutes on two cores.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
cmake -S . -B build-tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCUBEMAP_SANITIZE=thread \
  -DCUBEMAP_BUILD_BENCHMARKS=OFF
cmake --build build-tsan -j"$(nproc)" --target test_libcubemap_slam_slam_system test_libcubemap_slam_local_mapping \
  test_libcubemap_slam_relocalization test_libcubemap_slam_loop_closing_end_to_end \
  test_libcubemap_slam_ordered_prefetcher
# OMP_NUM_THREADS / OPENBLAS_NUM_THREADS=1: SuiteSparse (Ceres' sparse Schur, in BA over more
# than 60 keyframes) and its BLAS on the calling thread where they obey; libgomp is not
# instrumented and its hand-offs look like races (tests/tsan.supp covers the rest).
# halt_on_error: a reported race fails the test. Under TSan the tests run OpenCV on the
# calling thread (its TBB pool is not instrumented); tests/tsan.supp lists what libraries
# built without TSan report.
OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$PWD/tests/tsan.supp" \
  ctest --test-dir build-tsan --output-on-failure -R "end_to_end/|local_mapping|ordered_prefetcher"
