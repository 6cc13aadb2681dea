#!/usr/bin/env bash
# Builds with AddressSanitizer (LeakSanitizer included) and UndefinedBehaviorSanitizer and
# runs the whole unit suite (every test but the end_to_end label) under them. Any report
# fails its test: UBSan stops at the first finding, ASan at its first error, LSan at exit.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh clang libclang-rt-14-dev
# clang: a third less compile time than GCC for the same sanitized build. -O1 -g1: the
# fastest build that still reports lines, as the sanitizers advise; assertions on.
CC=clang CXX=clang++ cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS="-O1 -g1" \
  -DCUBEMAP_SANITIZE=address,undefined \
  -DCUBEMAP_BUILD_BENCHMARKS=OFF
# Only what the sanitized tests run: the unit test binaries and the tool (the CLI tests and the
# leak check), not the end-to-end binaries, the CLI tests' helpers or the benchmarks.
targets=$(cmake --build build-asan --target help | sed -n 's/^\.\.\. \(test_[a-z0-9_]*\)$/\1/p' |
  grep -v -E '^test_libcubemap_slam_(slam_system|relocalization|loop_closing_end_to_end)$')
# shellcheck disable=SC2086
cmake --build build-asan -j"$(nproc)" --target cubemap_slam_cli $targets
unit_tests() {
  ASAN_OPTIONS="detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1" \
  UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
  LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp:print_suppressions=0" \
    ctest --test-dir build-asan --output-on-failure -j"$(nproc)" -LE end_to_end -E '_NOT_BUILT$' "$@"
}
# LeakSanitizer's tracer now and then crashes at exit, after a test has passed ("Tracer caught
# signal 11 ... LeakSanitizer has encountered a fatal error": a fault of the runtime seen in
# many projects, google/sanitizers#1353). When every failed test is a passed GoogleTest with
# that crash and no sanitizer report, those tests run once more; anything else fails here.
only_tracer_crashes() {
  awk '
    /^[0-9]+\/[0-9]+ Testing: / { name = $3; passed = crash = report = 0 }
    /^\[  PASSED  \] / { passed = 1 }
    /^Tracer caught signal/ { crash = 1 }
    /ERROR: (AddressSanitizer|LeakSanitizer: detected)|runtime error:|^\[  FAILED  \]/ { report = 1 }
    /^Test Failed\./ { failed++; if (!(passed && crash && !report)) other = 1; else list = list " " name }
    END { if (failed == 0 || other) exit 1; print "asan: LeakSanitizer'"'"'s tracer crashed at the exit of" list "; once more:" }
  ' build-asan/Testing/Temporary/LastTest.log
}
if ! unit_tests; then
  only_tracer_crashes || exit 1
  unit_tests --rerun-failed
fi
# The command-line tool end to end under all three sanitizers: the small city block at 15
# frames/s, the stream cut for 3 s after frame 119 and going on from 3 s back along the path
# (a relocalization 12 m off, within the camera's reach over the gap) and its loop closed at
# the end (then a global BA), with the mapping and loop closing threads. It must exit without
# a report, and must have relocalized and closed the loop (else it tested less than it says).
# Without the gap the jump is beyond reach and is accepted only on decisive support (150
# inliers), which thread timing decides: 119 in one ASan run, 196-351 in plain ones; that run
# started a new map instead and never merged it (the hand-over was beyond reach as well).
work="build-asan/end_to_end"
rm -rf "$work"
# The sequence is the run's input, not what it checks: rendered by the plain build when there
# is one (scripts/test.sh builds it first), which renders it several times faster.
renderer=build-asan/apps/cubemap_slam
[ -x build-test/apps/cubemap_slam ] && renderer=build-test/apps/cubemap_slam
"$renderer" synth --scenario small_block --fps 15 --supersampling 1 \
  --drop 120:165 --teleport 165:5 --frames 535 --out "$work/block" >/dev/null
ASAN_OPTIONS="detect_leaks=1" LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp" \
  UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
  build-asan/apps/cubemap_slam run --dataset "$work/block" --out "$work/out" >"$work/run.txt" 2>&1 ||
  { echo "asan: the end-to-end run failed:"; tail -n 30 "$work/run.txt"; exit 1; }
relocalized=$(sed -n 's/^run: lost .* relocalized \([0-9]*\),.*/\1/p' "$work/run.txt")
closed=$(sed -n 's/^run: loops detected [0-9]*, closed \([0-9]*\),.*/\1/p' "$work/run.txt")
if [ "${relocalized:-0}" -lt 1 ] || [ "${closed:-0}" -lt 1 ]; then
  echo "asan: the end-to-end run relocalized '${relocalized}' times and closed '${closed}' loops (needs 1 each):"
  tail -n 8 "$work/run.txt"
  exit 1
fi
echo "asan: 490 threaded frames (relocalized $relocalized, $closed loop closed) without a leak or an error report"
