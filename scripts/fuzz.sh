#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan) and runs each for a while on its seed
# corpus in fuzz/corpus/<target> (copied to build-fuzz/corpus/<target>, where what a run
# finds is kept). Any crash, sanitizer report, leak or timeout fails the script.
#   scripts/fuzz.sh [SECONDS_PER_TARGET (default 10)] [TARGET...]
#   FUZZ_RUNS=10000000 scripts/fuzz.sh 0 settings   # a number of executions instead of a time
#   FUZZ_SEED=1: libFuzzer's seed (default: a new one each run); CI fixes it and FUZZ_RUNS so
#   that its run is the same on every machine.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh clang libclang-rt-14-dev
seconds="${1:-10}"; shift || true
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  targets=(ocam_calib_txt cubemapslam_yaml ocam_model settings image_list tum_trajectory vocabulary
           dbow2_text gray_image camera_file map_file)
fi
CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS="-O1 -g1" \
  -DCUBEMAP_BUILD_FUZZERS=ON -DCUBEMAP_SANITIZE=address,undefined -DCUBEMAP_BUILD_TESTS=OFF \
  -DCUBEMAP_BUILD_BENCHMARKS=OFF -DCUBEMAP_BUILD_APPS=OFF >/dev/null
cmake --build build-fuzz -j"$(nproc)" --target "${targets[@]/#/fuzz_}"
limit=(-max_total_time="$seconds")
if [ -n "${FUZZ_RUNS:-}" ]; then limit=(-runs="$FUZZ_RUNS"); fi
limit+=(-seed="${FUZZ_SEED:-0}")
for t in "${targets[@]}"; do
  corpus="build-fuzz/corpus/$t"
  mkdir -p "$corpus" "build-fuzz/findings/$t"
  seeds=(fuzz/corpus/"$t"/*)
  if [ ! -f "${seeds[0]}" ]; then
    echo "fuzz: $t: no seed corpus in fuzz/corpus/$t"
    exit 1
  fi
  cp "${seeds[@]}" "$corpus"/  # beside what earlier runs kept there
  # -max_len: 8 KB, or the largest seed (the calibration JSONs are 11-15 KB: cut to 8 KB they
  # are invalid files and the fuzzer never starts from a whole one).
  max_len=$(stat -c %s "${seeds[@]}" | sort -n | tail -n 1)
  [ "$max_len" -gt 8192 ] || max_len=8192
  log="build-fuzz/fuzz_$t.log"
  # -timeout: a single input taking 10 s is a finding (a parser that hangs; a loaded machine
  # stretches a millisecond input well past one second).
  if ASAN_OPTIONS="detect_leaks=1" UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1" \
     "build-fuzz/fuzz/fuzz_$t" "$corpus" "${limit[@]}" -timeout=10 -rss_limit_mb=2048 \
       -max_len="$max_len" -print_final_stats=1 -artifact_prefix="build-fuzz/findings/$t/" \
       >"$log" 2>&1; then
    runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
    speed=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log")
    echo "fuzz: $t: $runs executions ($speed/s), no finding"
  else
    echo "fuzz: $t: FINDING (build-fuzz/findings/$t/, log $log):"
    grep -E "ERROR|SUMMARY|runtime error|uncaught|terminate" "$log" | head -5
    exit 1
  fi
done
