#!/usr/bin/env bash
# Run-to-run spread (issue #26, docs/results.md): runs SLAM RUNS times on each dataset folder,
# mapping thread on, and prints per dataset the ATE of every run, the keyframes and loops of
# each, and the spread (largest ATE / smallest).
#
#   scripts/spread.sh WORK_DIR CLI RUNS DATASET... [-- RUN_ARGS...]
#
# Runs go to WORK_DIR/<dataset name>/<run number>; a run already there is not repeated.
set -euo pipefail
work="${1:?usage: scripts/spread.sh WORK_DIR CLI RUNS DATASET... [-- RUN_ARGS...]}"
cli="${2:?CLI}"
runs="${3:?RUNS}"
shift 3
datasets=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do datasets+=("$1"); shift; done
[ "${1:-}" = "--" ] && shift
source "$(dirname "$0")/json_number.sh"

echo "| sequence | ATE % of path per run | keyframes per run | loops closed per run | spread (max / min) |"
echo "|---|---|---|---|---|"
for data in "${datasets[@]}"; do
  name="$(basename "$data")"
  ates=() kfs=() loops=()
  for n in $(seq 1 "$runs"); do
    out="$work/$name/$n"
    if [ ! -s "$out/evaluation.json" ]; then
      mkdir -p "$work/$name"
      "$cli" run --dataset "$data" --out "$out" --no-report "$@" >"$out.log" 2>&1 ||
        { echo "spread: run $n of $name failed (see $out.log)" >&2; continue; }
    fi
    ate="$(json_number "$out/evaluation.json" ate_rmse_percent_of_path)"
    [ -n "$ate" ] || { echo "spread: $out/evaluation.json has no ATE" >&2; continue; }
    ates+=("$(printf "%.3f" "$ate")")
    kfs+=("$(json_number "$out/stats.json" keyframes)")
    loops+=("$(json_number "$out/stats.json" accepted)")
  done
  spread=$(printf '%s\n' "${ates[@]}" | sort -g | awk 'NR == 1 { lo = $1 } { hi = $1 }
    END { if (lo > 0) printf "%.2f", hi / lo; else print "-" }')
  echo "| $name | ${ates[*]} | ${kfs[*]} | ${loops[*]} | $spread |"
done
