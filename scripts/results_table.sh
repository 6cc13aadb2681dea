#!/usr/bin/env bash
# The accuracy and speed table of docs/results.md: every built-in scenario run with the cube
# rig and with the rectified 100-degree pinhole (the paper's Cube vs ORB-Rect), and the five
# optimisation metrics on the straight track (the paper's r_u vs r_t, r_f, r_a1, r_a2).
#
#   scripts/results_table.sh [WORK_DIR] [CLI]
#
# Renders each sequence once into WORK_DIR (default: results_work/; kept for re-runs), runs
# SLAM with the mapping thread (as deployed), and writes WORK_DIR/results.md. About 15
# minutes on two cores, most of it SLAM on the 1800-frame city-block loops.
set -euo pipefail
work="${1:-results_work}"
cli="${2:-build/apps/cubemap_slam}"
mkdir -p "$work"
source "$(dirname "$0")/json_number.sh"

dataset() {  # dataset SCENARIO: renders it once
  local dir="$work/data/$1"
  if [ ! -s "$dir/groundtruth.txt" ] || [ ! -s "$dir/.complete" ]; then
    "$cli" synth --scenario "$1" --out "$dir" >/dev/null
    date > "$dir/.complete"
  fi
  echo "$dir"
}

row() {  # row LABEL RUN_DIR: one table line from stats.json and evaluation.json
  local label="$1" out="$2"
  local frames tracked pts median mean ate pct
  frames=$(json_number "$out/stats.json" frames)
  tracked=$(json_number "$out/stats.json" tracked_percent)
  pts=$(json_number "$out/stats.json" mean_tracked_points)
  median=$(json_number "$out/stats.json" median_wall_ms)
  mean=$(json_number "$out/stats.json" cpu_ms_per_frame)
  ate=$(json_number "$out/evaluation.json" rmse)
  pct=$(json_number "$out/evaluation.json" ate_rmse_percent_of_path)
  printf '| %s | %s | %.1f | %.4f | %.3f | %.0f | %.1f | %.1f |\n' \
    "$label" "$frames" "$tracked" "$ate" "$pct" "$pts" "$median" "$mean"
}

run() {  # run SCENARIO NAME ARGS...: runs SLAM unless its results are there
  local scenario="$1" name="$2"; shift 2
  local data out="$work/runs/$name"
  data=$(dataset "$scenario")
  if [ ! -s "$out/evaluation.json" ]; then
    echo "results: $name" >&2
    "$cli" run --dataset "$data" --out "$out" --no-loop-closing "$@" >"$work/runs/$name.log" 2>&1
  fi
  echo "$out"
}

mkdir -p "$work/runs"
header='| run | frames | tracked % | ATE RMSE m | ATE % of path | tracked points | median ms/frame | CPU ms/frame |
|---|---|---|---|---|---|---|---|'
{
  echo "# Results"
  echo
  echo "Produced by \`scripts/results_table.sh\` on $(date -u +%Y-%m-%d), $(nproc) cores"
  echo "($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')), Release build,"
  echo "mapping thread on, 2000 ORB features, default settings. ATE after 7-DoF alignment, no loop"
  echo "closing. Time per frame: wall time from one tracked frame to the next (decode, remap and"
  echo "features of the next frames run on a worker beside tracking, mapping beside both); CPU"
  echo "per frame: all threads of the process."
  echo
  echo "## Cube vs rectified pinhole (the paper's Cube vs ORB-Rect)"
  echo
  echo "$header"
  for s in room dynamic_room rotation block_forward block_left; do
    row "$s, cube" "$(run "$s" "$s-cube" --rig cube)"
    row "$s, rect100" "$(run "$s" "$s-rect100" --rig rect100)"
  done
  echo
  echo "## Optimisation metrics on the straight track (cube rig)"
  echo
  echo "$header"
  for m in ru rt rf ra1 ra2; do
    row "straight, $m" "$(run straight "straight-$m" --metric "$m")"
  done
} > "$work/results.md.partial"
mv "$work/results.md.partial" "$work/results.md"
cat "$work/results.md"
