#!/usr/bin/env bash
# Map reuse through `cubemap_slam run`: --save-map, --load-map, --localize on a second walk
# through a mapped room, continued mapping in a loaded map, and every bad map file.
set -u
cli="$1"; work="$2"; vocab_k3="$3"
rm -rf "$work"; mkdir -p "$work"
source "$(dirname "$0")/check_helpers.sh"

check "synth the first walk" "$cli" synth --scenario room --frames 200 --fps 10 --supersampling 1 \
  --out "$work/walk1" >/dev/null 2>&1
check "synth a second walk" "$cli" synth --scenario room --walk 2 --frames 150 --fps 10 \
  --supersampling 1 --out "$work/walk2" >/dev/null 2>&1
expect_error "a walk the scenario does not have" "--walk: walk 2 is not one of straight" \
  synth --scenario straight --walk 2 --frames 2 --out "$work/nowalk"

# Map the first walk and save the map.
check "map the first walk" "$cli" run --dataset "$work/walk1" --out "$work/out1" \
  --save-map "$work/room.cmmap" --no-loop-closing --no-mapping-thread >"$work/run1.txt" 2>&1
check "the map is written" test -s "$work/room.cmmap"
check "the save is reported" grep -q "map saved to $work/room.cmmap: [0-9]* keyframes" "$work/run1.txt"
check "no partial file is left" test ! -e "$work/room.cmmap.partial"

# Localize the second walk in it: poses in the first walk's map frame.
check "localize the second walk" "$cli" run --dataset "$work/walk2" --out "$work/out2" \
  --load-map "$work/room.cmmap" --localize >"$work/run2.txt" 2>&1
check "the load is reported" grep -q "run: map $work/room.cmmap: [0-9]* keyframes" "$work/run2.txt"
check "localization mode is said" grep -q "mapping off (localization)" "$work/run2.txt"
tracked=$(json_number "$work/out2/stats.json" tracked_percent)
check "95 % of the second walk localized ($tracked %)" at_least "$tracked" 95
check "no keyframe inserted" test "$(json_number "$work/out2/stats.json" keyframes_inserted)" = 0
map_keyframes() { grep -o '"keyframes": [0-9]*' "$1" | head -n 1; }  # the totals' (the first)
check "the map's keyframes unchanged" same_text "$(map_keyframes "$work/out2/stats.json")" \
  "$(map_keyframes "$work/out1/stats.json")"
# ATE of the second walk placed by the first run's alignment (its SE3 and the map's scale).
check "eval in the first map's frame" "$cli" eval --est "$work/out2/trajectory.txt" \
  --gt "$work/walk2/groundtruth.txt" --align-est "$work/out1/trajectory.txt" \
  --align-gt "$work/walk1/groundtruth.txt" --json "$work/in_map.json" >/dev/null 2>&1
ate=$(json_number "$work/in_map.json" ate_rmse_percent_of_path)
check "ATE in the first map's frame ($ate % of the path) below 0.25 %" at_most "$ate" 0.25  # 0.084
own=$("$cli" eval --est "$work/out2/trajectory.txt" --gt "$work/walk2/groundtruth.txt" \
  --json "$work/own.json" >/dev/null 2>&1; json_number "$work/own.json" ate_rmse_percent_of_path)
echo "second walk: $tracked % localized, ATE $ate % of the path in the first map's frame ($own % aligned on its own)"

# Mapping on in a loaded map: the map grows from where the first walk left it.
check "map the second walk into the loaded map" "$cli" run --dataset "$work/walk2" \
  --out "$work/out3" --load-map "$work/room.cmmap" --save-map "$work/room2.cmmap" \
  --frames 0:80 >/dev/null 2>&1
check "the map grew" at_least "$(json_number "$work/out3/stats.json" keyframes_inserted)" 1
check "continued mapping tracks" at_least "$(json_number "$work/out3/stats.json" tracked_percent)" 95
check "the grown map loads" "$cli" run --dataset "$work/walk1" --frames 0:10 --out "$work/out4" \
  --load-map "$work/room2.cmmap" --localize >/dev/null 2>&1

# Bad map files and maps of something else: one line, naming the file.
size=$(stat -c %s "$work/room.cmmap")
cp "$work/room.cmmap" "$work/damaged.cmmap"
printf '\x55' | dd of="$work/damaged.cmmap" bs=1 seek=$((size / 2)) conv=notrunc 2>/dev/null
expect_error "damaged map" "damaged.cmmap: at byte .*checksum mismatch" run --dataset "$work/walk2" \
  --out "$work/bad" --load-map "$work/damaged.cmmap" --localize
head -c $((size / 3)) "$work/room.cmmap" >"$work/truncated.cmmap"
expect_error "truncated map" "truncated.cmmap: at byte .*truncated" run --dataset "$work/walk2" \
  --out "$work/bad" --load-map "$work/truncated.cmmap" --localize
: >"$work/empty.cmmap"
expect_error "empty map file" "empty.cmmap: not a cubemap_slam map file" run \
  --dataset "$work/walk2" --out "$work/bad" --load-map "$work/empty.cmmap"
expect_error "foreign file" "images.txt: not a cubemap_slam map file" run --dataset "$work/walk2" \
  --out "$work/bad" --load-map "$work/walk2/images.txt"
expect_error "missing map" "nothing.cmmap: cannot open the map file" run --dataset "$work/walk2" \
  --out "$work/bad" --load-map "$work/nothing.cmmap"
expect_error "another vocabulary" "room.cmmap: the map was built with another vocabulary" run \
  --dataset "$work/walk2" --out "$work/bad" --load-map "$work/room.cmmap" --vocab "$vocab_k3"
check "synth through a smaller camera" "$cli" synth --scenario room --frames 3 --size 640x408 \
  --supersampling 1 --out "$work/small" >/dev/null 2>&1
expect_error "another camera" "room.cmmap: the map was built with another camera" run \
  --dataset "$work/small" --out "$work/bad" --load-map "$work/room.cmmap" --localize
expect_error "another rig" "room.cmmap: the map was built with another rig" run \
  --dataset "$work/walk2" --out "$work/bad" --load-map "$work/room.cmmap" --rig rect100
expect_error "--localize alone" "--localize needs --load-map" run --dataset "$work/walk2" \
  --out "$work/bad" --localize
expect_error "no vocabulary" "--load-map needs the vocabulary" run --dataset "$work/walk2" \
  --out "$work/bad" --load-map "$work/room.cmmap" --no-relocalization
# A map that cannot be written: one line, and the run's other outputs are there.
expect_error "unwritable map" "no_such_dir/m.cmmap: cannot write the file" run \
  --dataset "$work/walk2" --frames 0:20 --out "$work/unwritable" \
  --save-map "$work/no_such_dir/m.cmmap"
check "outputs written before the map" test -s "$work/unwritable/trajectory.txt"

finish_checks
