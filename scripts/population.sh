#!/usr/bin/env bash
# The random population (docs/results.md, "Random population"): renders one random sequence per
# seed of SEEDS (a file of seeds, one per line: data/population/tune.seeds or holdout.seeds, or
# a number N for the first N tuning seeds), runs SLAM on each and prints the table.
#
#   scripts/population.sh SEEDS [WORK_DIR] [CLI] [-- RUN_ARGS...]
#
# Renders are kept in WORK_DIR/data/<seed> for re-runs; runs go to WORK_DIR/runs/<label>/<seed>,
# the label naming RUN_ARGS (default: "default"). The table goes to WORK_DIR/<set>_<label>.md.
# Installs the texture pool's wallpaper packages (about 120 MB) when they are missing.
set -euo pipefail
cd "$(dirname "$0")/.."
seeds="${1:?usage: scripts/population.sh SEEDS [WORK_DIR] [CLI] [-- RUN_ARGS...]}"
work="${2:-population_work}"
cli="${3:-build/apps/cubemap_slam}"
shift $(( $# < 3 ? $# : 3 ))
[ "${1:-}" = "--" ] && shift
run_args=("$@")
label="default"
[ ${#run_args[@]} -gt 0 ] && label="$(printf '%s' "${run_args[*]}" | tr -c 'a-zA-Z0-9_.-' '_')"
if [[ "$seeds" =~ ^[0-9]+$ ]]; then
  mapfile -t list < <(head -n "$seeds" data/population/tune.seeds)
  set_name="tune$seeds"
else
  mapfile -t list < <(grep -v '^#' "$seeds")
  set_name="$(basename "$seeds" .seeds)"
fi
bash scripts/install_deps.sh gnome-backgrounds ukui-wallpapers lomiri-wallpapers sway-backgrounds desktop-base >/dev/null
mkdir -p "$work/data" "$work/runs/$label"
for seed in "${list[@]}"; do
  data="$work/data/$seed"
  if [ ! -s "$data/.complete" ]; then
    echo "population: rendering $seed" >&2
    rm -rf "$data"
    "$cli" synth --random "$seed" --out "$data" >"$work/data/$seed.log" 2>&1
    date > "$data/.complete"
  fi
  out="$work/runs/$label/$seed"
  if [ ! -s "$out/stats.json" ]; then
    echo "population: running $seed ($label)" >&2
    "$cli" run --dataset "$data" --out "$out" --no-report "${run_args[@]}" >"$out.log" 2>&1 ||
      echo "population: the run of $seed failed (see $out.log)" >&2
  fi
done
# Debian's python3 (python3-numpy), not a user's own first on the PATH.
py=/usr/bin/python3; [ -x "$py" ] || py=python3
"$py" scripts/population_table.py "$work/data" "$work/runs/$label" --label="$label" \
  --seeds "$(IFS=,; echo "${list[*]}")" \
  --json "$work/${set_name}_$label.json" | tee "$work/${set_name}_$label.md"
