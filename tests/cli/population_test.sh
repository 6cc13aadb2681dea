#!/usr/bin/env bash
# A small random population in ctest: six random sequences of the tuning set, one per
# mounting (forward tilted up, left rolled, right, backward tilted down, a city block to the
# right and one to the left), their first 150 frames with procedural textures only (the same
# frames on every machine, whatever wallpapers it has), each run with the mapping thread.
# The table of scripts/population_table.py judges them; the full population is
# scripts/population.sh (docs/results.md, "Random population").
set -u
cli="$1"; work="$2"; source_dir="$3"
rm -rf "$work"; mkdir -p "$work/data" "$work/runs"
source "$(dirname "$0")/check_helpers.sh"
seeds=(1002 1003 1010 1004 1011 1024)
for seed in "${seeds[@]}"; do
  check "synth --random $seed" "$cli" synth --random "$seed" --frames 150 --no-photos \
    --out "$work/data/$seed" >"$work/data/$seed.log" 2>&1
  check "run $seed" "$cli" run --dataset "$work/data/$seed" --out "$work/runs/$seed" --no-report \
    >"$work/runs/$seed.log" 2>&1
done
py=/usr/bin/python3; [ -x "$py" ] || py=python3
check "population table" "$py" "$source_dir/scripts/population_table.py" "$work/data" "$work/runs" \
  --seeds "$(IFS=,; echo "${seeds[*]}")" --json "$work/table.json" >"$work/table.md"
cat "$work/table.md"
# field SEED NAME: the row's value (empty where missing).
field() {
  "$py" -c "import json,sys
rows={str(r['seed']): r for r in json.load(open(sys.argv[1]))}
v=rows.get(sys.argv[2], {}).get(sys.argv[3])
print('' if v is None else float(v))" "$work/table.json" "$1" "$2" 2>/dev/null
}
# Measured on a 2-core Intel Xeon (2.0 GHz): every sequence tracked 100 % after initialization,
# no frame lost, initialized at once, no loop (none of the 150-frame cuts reaches its
# revisit), ATE % of the path 1002 0.091, 1003 0.084, 1010 0.091, 1004 0.123, 1011 0.097, 1024 0.071; bounds 3x that.
declare -A ate_bound=([1002]=0.27 [1003]=0.25 [1010]=0.27 [1004]=0.37 [1011]=0.29 [1024]=0.21)
for seed in "${seeds[@]}"; do
  check "$seed: tracked >= 99 % after initialization" at_least "$(field "$seed" tracked)" 99
  check "$seed: initialized within 3 s" at_most "$(field "$seed" init_s)" 3
  check "$seed: no loss longer than 0.5 s" at_most "$(field "$seed" longest_loss_s)" 0.5
  check "$seed: ATE % of path" at_most "$(field "$seed" ate_percent)" "${ate_bound[$seed]}"
  check "$seed: no false loop" at_most "$(field "$seed" false_loops)" 0
  check "$seed: no wrong relocalization" at_most "$(field "$seed" wrong_relocalizations)" 0
done
finish_checks
