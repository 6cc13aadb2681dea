#!/usr/bin/env bash
# Before/after speed table (issue #30, docs/benchmarks.md): builds an earlier revision of this
# project and the current tree (Release, the CLI only), renders the same sequences once, runs
# both on each sequence in alternation (unpaced, mapping and loop-closing threads on, default
# settings), and writes one table of whole-process wall and CPU time per frame, tracking per
# frame, local mapping per keyframe, keyframes and ATE, with the ratios current / REV.
#
#   scripts/speed_compare.sh REV [WORK_DIR] [RUNS]
#
# REV: any revision git knows (e.g. 6cd636d). WORK_DIR (default speed_work/) keeps the
# installed builds (bin/<commit>/), the rendered sequences (data/) and the runs of the last call
# (runs/); a revision already installed there is not rebuilt, the current tree is rebuilt
# incrementally, and the runs are always made afresh. RUNS (default 2) runs per sequence and build. The earlier revision is built in
# a git worktree under a temporary folder, removed at the end. Writes WORK_DIR/speed.md.
#
# Whole-process figures are the CLI's wall and user + system time (bash's `time`) divided by
# the frames: decode, remap, features, tracking, mapping, loop closing and the final global BA.
set -euo pipefail
rev="${1:?usage: scripts/speed_compare.sh REV [WORK_DIR] [RUNS]}"
work="$(mkdir -p "${2:-speed_work}" && cd "${2:-speed_work}" && pwd)"
runs="${3:-2}"
root="$(cd "$(dirname "$0")/.." && pwd)"
source "$root/scripts/json_number.sh"
jobs="$(nproc)"

old_commit="$(git -C "$root" rev-parse --verify "$rev^{commit}")"
old_name="$(git -C "$root" rev-parse --short "$old_commit")"
new_name="$(git -C "$root" rev-parse --short HEAD)"
git -C "$root" diff --quiet HEAD -- libcubemap libcubemap_slam apps || new_name="$new_name+changes"

build_install() {  # build_install SOURCE BUILD PREFIX: configures, builds and installs the CLI
  cmake -S "$1" -B "$2" -DCMAKE_BUILD_TYPE=Release -DCUBEMAP_BUILD_TESTS=OFF \
    -DCUBEMAP_BUILD_BENCHMARKS=OFF -DCUBEMAP_BUILD_PYTHON=OFF >"$2.log" 2>&1 &&
    cmake --build "$2" --target cubemap_slam_cli -j "$jobs" >>"$2.log" 2>&1 &&
    cmake --install "$2" --prefix "$3" >>"$2.log" 2>&1 ||
    { echo "speed_compare: building $1 failed (see $2.log)" >&2; exit 1; }
}

rm -rf "$work/runs"
mkdir -p "$work/bin" "$work/data" "$work/runs"
old_prefix="$work/bin/$old_commit"
if [ ! -x "$old_prefix/bin/cubemap_slam" ]; then
  tmp="$(mktemp -d)"
  trap 'git -C "$root" worktree remove --force "$tmp/src" >/dev/null 2>&1 || true; rm -rf "$tmp"' EXIT
  echo "speed_compare: building $old_name in a worktree under $tmp" >&2
  git -C "$root" worktree add --detach "$tmp/src" "$old_commit" >/dev/null 2>&1
  build_install "$tmp/src" "$tmp/build" "$old_prefix.partial"
  rm -rf "$old_prefix" && mv "$old_prefix.partial" "$old_prefix"
fi
echo "speed_compare: building the current tree ($new_name)" >&2
new_prefix="$work/bin/current"
mkdir -p "$work/build-current"
build_install "$root" "$work/build-current" "$new_prefix"
old_cli="$old_prefix/bin/cubemap_slam"
new_cli="$new_prefix/bin/cubemap_slam"

# name and synth arguments: the room (400 frames), the small city block's loop (883 frames,
# the camera looking ahead), the large block's loop looking sideways at 15 fps (897 frames).
sequences=("room" "street_loop" "sideways_loop")
synth_args=("--scenario room --frames 400" "--scenario small_block" "--scenario block_left --fps 15")
for i in "${!sequences[@]}"; do
  dir="$work/data/${sequences[$i]}"
  if [ ! -s "$dir/.complete" ]; then
    echo "speed_compare: rendering ${sequences[$i]}" >&2
    rm -rf "$dir"
    # shellcheck disable=SC2086
    "$new_cli" synth ${synth_args[$i]} --out "$dir" >"$dir.log" 2>&1 ||
      { echo "speed_compare: rendering ${sequences[$i]} failed (see $dir.log)" >&2; exit 1; }
    date >"$dir/.complete"
  fi
done

# One run: its folder gets time.txt (wall, user, system seconds) beside the CLI's outputs.
run_one() {  # run_one CLI SEQUENCE OUT
  local out="$3"
  mkdir -p "$out"
  local TIMEFORMAT='%R %U %S'
  { time "$1" run --dataset "$work/data/$2" --out "$out" --no-report >"$out/log.txt" 2>&1; } \
    2>"$out/time.partial" || { echo "speed_compare: $out failed (see $out/log.txt)" >&2; return 1; }
  mv "$out/time.partial" "$out/time.txt"
}

for n in $(seq 1 "$runs"); do
  for s in "${sequences[@]}"; do
    for build in old new; do
      if [ "$build" = old ]; then cli="$old_cli" label="$old_commit"; else cli="$new_cli" label="$new_name"; fi
      echo "speed_compare: run $n of $s, $build ($label)" >&2
      run_one "$cli" "$s" "$work/runs/$s/$label/$n"
    done
  done
done

# Per run, one line: wall_ms cpu_ms tracking_ms mapping_wall_ms mapping_cpu_ms keyframes ate%.
measures() {  # measures RUN_DIR
  local out="$1" frames wall user sys
  frames="$(json_number "$out/stats.json" frames)"
  read -r wall user sys <"$out/time.txt"
  echo "$frames $wall $user $sys $(json_number "$out/stats.json" median_tracking_ms)" \
    "$(json_number "$out/stats.json" median_keyframe_ms)" \
    "$(json_number "$out/stats.json" median_keyframe_cpu_ms)" \
    "$(json_number "$out/stats.json" keyframes)" \
    "$(json_number "$out/evaluation.json" ate_rmse_percent_of_path 2>/dev/null || echo nan)" |
    awk '{ printf "%.2f %.2f %.2f %.1f %.1f %d %.3f\n", 1e3 * $2 / $1, 1e3 * ($3 + $4) / $1,
           $5, $6, $7, $8, $9 }'
}

# A column over the runs of one build: "min–max" (or the one value) and the mean.
column_of() {  # column_of SEQUENCE LABEL FIELD
  for n in $(seq 1 "$runs"); do measures "$work/runs/$1/$2/$n"; done |
    awk -v f="$3" '{ v = $f; s += v; if (NR == 1 || v < lo) lo = v; if (NR == 1 || v > hi) hi = v }
      END { if (lo == hi) printf "%s %s\n", lo, s / NR; else printf "%s–%s %s\n", lo, hi, s / NR }'
}

cpu="$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
names=("wall ms / frame" "CPU ms / frame" "tracking ms / frame (median)"
  "mapping ms / keyframe (median, wall)" "mapping CPU ms / keyframe (median)" "keyframes"
  "ATE % of path")
{
  echo "# Speed: $new_name against $old_name"
  echo
  echo "Produced by \`scripts/speed_compare.sh $rev\` on $(date -u +%Y-%m-%d), $(nproc) cores ($cpu),"
  echo "Release, unpaced, mapping and loop closing on, default settings; $runs runs per sequence"
  echo "and build, alternating. Ranges over the runs; the ratio is of the means (current / $old_name)."
  echo
  echo "| sequence | measure | $old_name | $new_name | ratio |"
  echo "|---|---|---|---|---|"
  for s in "${sequences[@]}"; do
    for field in 1 2 3 4 5 6 7; do
      read -r old_range old_mean <<<"$(column_of "$s" "$old_commit" "$field")"
      read -r new_range new_mean <<<"$(column_of "$s" "$new_name" "$field")"
      ratio="$(awk -v a="$old_mean" -v b="$new_mean" 'BEGIN { if (a > 0) printf "%.2f", b / a; else print "-" }')"
      echo "| $s | ${names[$((field - 1))]} | $old_range | $new_range | $ratio |"
    done
  done
} >"$work/speed.md.partial"
mv "$work/speed.md.partial" "$work/speed.md"
cat "$work/speed.md"
