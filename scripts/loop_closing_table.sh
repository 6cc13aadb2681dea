#!/usr/bin/env bash
# The loop closing table of docs/results.md: every built-in scenario run with loop closing
# (the default) and with --no-loop-closing, mapping thread on (as deployed).
#
#   scripts/loop_closing_table.sh [WORK_DIR] [CLI]
#
# A closed loop is true when the ground truth puts its two keyframes' frames within 3 m of
# each other ("false loops" counts the others). "first loop": the frame of the first closed
# loop, and the frame where the camera is back at its start (the block loops run 15 % past it).
# Writes WORK_DIR/loop_closing.md. About 25 minutes on two cores, most of it the two
# 1800-frame block loops; renders are kept in WORK_DIR for re-runs.
set -euo pipefail
work="${1:-loop_closing_work}"
cli="${2:-build/apps/cubemap_slam}"
mkdir -p "$work/data" "$work/runs"
source "$(dirname "$0")/json_number.sh"

dataset() {  # dataset SCENARIO: renders once
  local dir="$work/data/$1"
  if [ ! -s "$dir/.complete" ]; then
    "$cli" synth --scenario "$1" --out "$dir" >/dev/null
    date > "$dir/.complete"
  fi
  echo "$dir"
}

run() {  # run SCENARIO NAME ARGS...
  local scenario="$1" name="$2"; shift 2
  local data out="$work/runs/$name"
  data=$(dataset "$scenario")
  if [ ! -s "$out/evaluation.json" ]; then
    echo "loop closing table: $name" >&2
    "$cli" run --dataset "$data" --out "$out" "$@" >"$work/runs/$name.log" 2>&1
  fi
  echo "$out"
}

# loops RUN_DIR GROUNDTRUTH: "closed false first_frame" from stats.json's loops list
loops() {
  awk 'BEGIN { n = 0 } NR == FNR { if ($0 !~ /^#/ && NF >= 4) { x[n] = $2; y[n] = $3; z[n] = $4; n++ } next }
    /"loop_closing"/ {
      line = $0; closed = 0; bad = 0; first = "-"
      while (match(line, /"frame": [0-9]+, "loop_keyframe": [0-9]+, "loop_frame": [0-9]+/)) {
        part = substr(line, RSTART, RLENGTH); line = substr(line, RSTART + RLENGTH)
        split(part, f, /[^0-9]+/); a = f[2]; b = f[4]
        d = sqrt((x[a] - x[b]) ^ 2 + (y[a] - y[b]) ^ 2 + (z[a] - z[b]) ^ 2)
        closed++; if (d > 3.0) bad++; if (first == "-") first = a
      }
      print closed, bad, first
    }' "$2" "$1/stats.json"
}

revisit() {  # revisit SCENARIO FRAMES: the frame where a loop scenario is back at its start
  case "$1" in block_forward|block_left|small_block) echo $(( $2 * 100 / 115 )) ;; *) echo "-" ;; esac
}

{
  echo "Produced by \`scripts/loop_closing_table.sh\` on $(date -u +%Y-%m-%d), $(nproc) cores"
  echo "($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')), Release build,"
  echo "mapping thread on, default settings and vocabulary."
  echo
  echo "| scenario | frames | ATE % without | ATE % with | online ATE % with | loops closed | false loops | first loop / revisit frame | global BAs | longest tracking ms with / without |"
  echo "|---|---|---|---|---|---|---|---|---|---|"
  for s in small_block block_forward block_left straight room dynamic_room rotation; do
    with=$(run "$s" "$s-loop")
    without=$(run "$s" "$s-noloop" --no-loop-closing)
    data="$work/data/$s"
    frames=$(json_number "$with/stats.json" frames)
    online=$(sed -n 's/.*"evaluation_online": {[^}]*"ate_rmse_percent_of_path": *\([-0-9.eE+]*\).*/\1/p' "$with/stats.json")
    read -r closed bad first < <(loops "$with" "$data/groundtruth.txt")
    printf '| %s | %s | %.3f | %.3f | %.3f | %s | %s | %s / %s | %s | %.0f / %.0f |\n' "$s" "$frames" \
      "$(json_number "$without/evaluation.json" ate_rmse_percent_of_path)" \
      "$(json_number "$with/evaluation.json" ate_rmse_percent_of_path)" "$online" \
      "$closed" "$bad" "$first" "$(revisit "$s" "$frames")" \
      "$(json_number "$with/stats.json" global_bundle_adjustments)" \
      "$(json_number "$with/stats.json" max_tracking_ms)" "$(json_number "$without/stats.json" max_tracking_ms)"
  done
} > "$work/loop_closing.md.partial"
mv "$work/loop_closing.md.partial" "$work/loop_closing.md"
cat "$work/loop_closing.md"
