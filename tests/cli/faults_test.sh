#!/usr/bin/env bash
# Faults in the middle of a run, through `cubemap_slam run` on a rendered sequence: each
# damaged frame gets one warning line naming it, the run goes on, the outputs are complete and
# valid. Then kill -9 mid-run (the last periodic outputs stay valid) and a full disk (one
# error line, no crash). fault_kit (tests/cli/fault_kit.cc) damages the frames and reads
# stats.json.
set -u
cli="$1"; kit="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work"
source "$(dirname "$0")/check_helpers.sh"
# lines_naming FRAME: stderr lines of the damaged run that name frame FRAME.
lines_naming() { grep -c "frame $1\b" "$work/faults_err.txt"; }
state_of() { awk -v f="$1" '$1 == f { print $2 }' "$work/states.txt"; }

# 180 frames (6 s at 30 fps) of the room; frames 70-129 become 2 s of black.
"$cli" synth --scenario room --frames 180 --supersampling 1 --out "$work/room" >/dev/null 2>&1
check "synth" test -s "$work/room/images.txt"
cp -r "$work/room" "$work/damaged"
check "faults injected" "$kit" inject "$work/damaged"

# Without the mapping thread: the run is the same every time, so its ATE bound can sit near
# the figure measured (the threaded path is the kill -9 run's below, and the unit tests').
"$cli" run --dataset "$work/damaged" --out "$work/faults" --write-every 25 --no-mapping-thread \
  >"$work/faults_out.txt" 2>"$work/faults_err.txt"
check "the damaged run exits cleanly" test $? -eq 0
for f in 20 25 30 35 45 50; do
  check "frame $f: one line" test "$(lines_naming $f)" -eq 1
  check "frame $f: a skip warning" grep -q "run: warning: skipping frame $f: " "$work/faults_err.txt"
done
check "cut short: said" grep -q "frame 20: .*000020.png.*cut short" "$work/faults_err.txt"
check "empty file: said" grep -q "frame 25: .*000025.png.*empty" "$work/faults_err.txt"
check "missing file: said" grep -q "frame 30: .*000030.png.*no such image file" "$work/faults_err.txt"
check "wrong size: said" grep -q "frame 35: .*000035.png.* is 377x240, the camera is 754x480" "$work/faults_err.txt"
check "repeated timestamp: said" grep -q "frame 45: its timestamp .* is not after" "$work/faults_err.txt"
check "decreasing timestamp: said" grep -q "frame 50: its timestamp .* is not after" "$work/faults_err.txt"
check "colour frame: one line" test "$(lines_naming 40)" -eq 1
check "colour frame: said" grep -q "run: warning: frame 40 is 8-bit colour in a sequence of 8-bit gray" "$work/faults_err.txt"
check "noise frame: at most one line" at_most "$(lines_naming 55)" 1
check "black frames: one line for the run of them" test "$(lines_naming 70)" -eq 1
check "black frames: no line for the others" test -z "$(grep -E 'frame (7[1-9]|[89][0-9]|1[01][0-9]|12[0-9])\b' "$work/faults_err.txt" | grep -v 'tracking\|relocalized\|recovered')"
check "nothing but the run's own lines on stderr" test -z "$(grep -v '^run: ' "$work/faults_err.txt")"
check "stats.json parses" "$kit" stats "$work/faults/stats.json" >"$work/states_all.txt"
tail -n +2 "$work/states_all.txt" >"$work/states.txt"
check "stats: a record per frame" test "$(head -n 1 "$work/states_all.txt")" -eq 180
for f in 20 25 30 35 45 50; do
  check "stats: frame $f skipped" test "$(state_of $f)" = skipped
done
check "stats: the colour frame tracked" test "$(state_of 40)" = ok
check "stats: a black frame not tracked ($(state_of 100))" grep -q -x "lost\|not-initialized" <<<"$(state_of 100)"
check "tracking comes back after the black" at_least "$(awk '$1 >= 130 && $2 == "ok"' "$work/states.txt" | wc -l)" 40
check "trajectory: one pose per tracked frame" test "$(poses "$work/faults/trajectory.txt")" -eq "$(grep -c ' ok$' "$work/states.txt")"
check "trajectory evaluates" "$cli" eval --est "$work/faults/trajectory.txt" --gt "$work/room/groundtruth.txt" \
  --json "$work/faults_eval.json" >/dev/null
check "ATE within 0.6 % of the path" at_most "$(json_number "$work/faults_eval.json" ate_rmse_percent_of_path)" 0.6  # 0.226
check "map.ply header matches its points" test "$(sed -n 's/^element vertex //p' "$work/faults/map.ply")" \
  -eq "$(($(wc -l <"$work/faults/map.ply") - $(grep -n end_header "$work/faults/map.ply" | cut -d: -f1)))"

# kill -9 in the middle: what the last periodic write left is whole.
"$cli" run --dataset "$work/room" --out "$work/killed" --write-every 10 --realtime \
  >/dev/null 2>"$work/killed_err.txt" &
pid=$!
for _ in $(seq 1 300); do
  [ -s "$work/killed/stats.json" ] && break
  sleep 0.1
done
sleep 1.5
kill -9 "$pid"
wait "$pid" 2>/dev/null
check "killed: periodic stats.json parses" "$kit" stats "$work/killed/stats.json" >"$work/killed_states.txt"
check "killed: stopped in the middle" at_most "$(head -n 1 "$work/killed_states.txt")" 170
check "killed: at least the first write" at_least "$(head -n 1 "$work/killed_states.txt")" 10
check "killed: trajectory evaluates" "$cli" eval --est "$work/killed/trajectory.txt" \
  --gt "$work/room/groundtruth.txt" >/dev/null
check "killed: keyframes read" "$cli" eval --est "$work/killed/keyframes.txt" \
  --gt "$work/room/groundtruth.txt" >/dev/null
check "killed: map.ply header matches its points" test "$(sed -n 's/^element vertex //p' "$work/killed/map.ply")" \
  -eq "$(($(wc -l <"$work/killed/map.ply") - $(grep -n end_header "$work/killed/map.ply" | cut -d: -f1)))"

# A full disk, as a 16 KB file-size limit: one error line, a plain exit, no crash.
(ulimit -f 16; exec "$cli" run --dataset "$work/room" --out "$work/full" --frames 0:40 \
  --write-every 20 >/dev/null 2>"$work/full_err.txt")
rc=$?
check "full disk: fails" test "$rc" -ne 0
check "full disk: no crash (exit $rc)" test "$rc" -lt 128
check "full disk: one error line" test "$(grep -c 'error:' "$work/full_err.txt")" -eq 1
check "full disk: says which file and why" grep -q "error: .*/full/.*: cannot write the file (File too large)" "$work/full_err.txt"
check "full disk: no partial files left" test -z "$(ls "$work/full" | grep partial)"
finish_checks
