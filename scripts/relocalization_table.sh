#!/usr/bin/env bash
# The relocalization table of docs/results.md: rendered sequences with a gap, a covered lens
# and frames of another scene, each run with the default vocabulary and with
# --no-relocalization (recovery through the reference keyframe only, as before), against the
# same walk uninterrupted.
#
#   scripts/relocalization_table.sh [WORK_DIR] [CLI]
#
# Writes WORK_DIR/relocalization.md. About ten minutes on two cores. Runs use the mapping
# thread (as deployed), so figures vary a little from run to run.
set -euo pipefail
work="${1:-relocalization_work}"
cli="${2:-build/apps/cubemap_slam}"
mkdir -p "$work/data" "$work/runs"
source "$(dirname "$0")/json_number.sh"

dataset() {  # dataset NAME SYNTH_ARGS...: renders once
  local name="$1"; shift
  local dir="$work/data/$name"
  if [ ! -s "$dir/.complete" ]; then
    "$cli" synth "$@" --out "$dir" >/dev/null
    date > "$dir/.complete"
  fi
  echo "$dir"
}

# first_back RUN_DIR FIRST: the first tracked line of images.txt at or after FIRST (-1: none)
first_back() {
  awk -v f="$2" 'BEGIN { found = -1 }
    /"index"/ { match($0, /"index": [0-9]+/); i = substr($0, RSTART + 9, RLENGTH - 9) + 0;
                if (i >= f && found < 0 && $0 ~ /"state": "ok"/) found = i }
    END { print found }' "$1/stats.json"
}

row() {  # row LABEL DATA FIRST_BACK RUN_ARGS...
  local label="$1" data="$2" back="$3"; shift 3
  local out="$work/runs/$(basename "$data")$(echo "$*" | tr -d ' -')"
  if [ ! -s "$out/stats.json" ]; then
    "$cli" run --dataset "$data" --out "$out" "$@" >"$out.log" 2>&1 || true
  fi
  local tracked ate pct reloc lost first
  tracked=$(json_number "$out/stats.json" tracked_percent)
  ate=$(json_number "$out/evaluation.json" rmse)
  pct=$(json_number "$out/evaluation.json" ate_rmse_percent_of_path)
  reloc=$(( $(json_number "$out/stats.json" relocalized) + $(json_number "$out/stats.json" recovered) ))
  lost=$(json_number "$out/stats.json" lost)
  first="-"
  if [ "$back" -ge 0 ]; then
    first=$(first_back "$out" "$back")
    if [ "$first" -ge 0 ]; then first=$((first - back)); else first="never"; fi
  fi
  printf '| %s | %.1f | %s | %.4f | %.3f | %s | %s |\n' "$label" "$tracked" "$first" "$ate" "$pct" \
    "$lost" "$reloc"
}

room_plain=$(dataset room_plain --scenario room --frames 300)
room_gap=$(dataset room_gap --scenario room --frames 300 --drop 150:180 --teleport 180:1.0)
room_cover=$(dataset room_cover --scenario room --frames 300 --cover 150:180)
room_kidnap=$(dataset room_kidnap --scenario room --frames 300 --kidnap 150:180)
room_unmapped=$(dataset room_unmapped --scenario room --frames 300 --drop 150:270)
street_plain=$(dataset street_plain --scenario straight --frames 300)
street_short=$(dataset street_short --scenario straight --frames 300 --cover 150:162)
street_cover=$(dataset street_cover --scenario straight --frames 300 --cover 150:210)
street_gap=$(dataset street_gap --scenario straight --frames 300 --drop 150:180 --teleport 180:1.0)

{
  echo "Produced by \`scripts/relocalization_table.sh\` on $(date -u +%Y-%m-%d), $(nproc) cores"
  echo "($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')), Release build, mapping thread on."
  echo "\"back after\": frames from the first frame after the fault (the first line of images.txt"
  echo "after the gap, the first uncovered frame, the first frame back from the other scene) to"
  echo "the first tracked one; 0 is the first frame back."
  echo
  echo "| run | tracked % | back after | ATE RMSE m | ATE % of path | losses | recoveries |"
  echo "|---|---|---|---|---|---|---|"
  # Lines of images.txt: after --drop A:B the first frame back is line A.
  row "room, uninterrupted" "$room_plain" -1
  row "room, 1 s gap, back at a mapped place" "$room_gap" 150
  row "same, --no-relocalization" "$room_gap" 150 --no-relocalization
  row "room, 1 s covered lens" "$room_cover" 180
  row "same, --no-relocalization" "$room_cover" 180 --no-relocalization
  row "room, 1 s in another scene" "$room_kidnap" 180
  row "same, --no-relocalization" "$room_kidnap" 180 --no-relocalization
  row "room, 4 s gap into an unmapped part" "$room_unmapped" 150
  row "street, uninterrupted" "$street_plain" -1
  row "street, 0.4 s covered (3.2 m)" "$street_short" 162
  row "same, --no-relocalization" "$street_short" 162 --no-relocalization
  row "street, 1 s gap, back 32 m behind" "$street_gap" 150
  row "same, --no-relocalization" "$street_gap" 150 --no-relocalization
  row "street, 2 s covered (16 m)" "$street_cover" 210
  row "same, --no-relocalization" "$street_cover" 210 --no-relocalization
} > "$work/relocalization.md"
cat "$work/relocalization.md"
