#!/usr/bin/env bash
# End-to-end checks of `cubemap_slam run`: outputs, evaluation, bad input, Ctrl-C.
set -u
cli="$1"; work="$2"
rm -rf "$work"; mkdir -p "$work"
source "$(dirname "$0")/check_helpers.sh"

check "run --help" "$cli" run --help >/dev/null
"$cli" synth --scenario room --frames 60 --supersampling 1 --out "$work/room" >/dev/null 2>&1
check "synth for run" test -s "$work/room/images.txt"

check "run on the dataset" "$cli" run --dataset "$work/room" --out "$work/out" --no-mapping-thread \
  >"$work/run.txt" 2>"$work/run_err.txt"
for f in trajectory.txt trajectory_online.txt keyframes.txt map.ply stats.json evaluation.json trajectory.png; do
  check "writes $f" test -s "$work/out/$f"
done
check "prints the ATE" grep -q "ATE RMSE" "$work/run.txt"
check "tracks nearly every frame" at_least "$(poses "$work/out/trajectory.txt")" 57
check "stats: 60 frames" test "$(json_number "$work/out/stats.json" frames)" -eq 60
check "stats: tracked frames" at_least "$(json_number "$work/out/stats.json" tracked_frames)" 57
check "stats: per-stage time" test -n "$(json_number "$work/out/stats.json" median_features_ms)"
check "stats: the scale not fixed (one camera)" grep -q '"scale": {"fixed_by_rig": false, "cameras": 1, "cube_directions": 5}' "$work/out/stats.json"
check "evaluation: the scale error" test -n "$(json_number "$work/out/evaluation.json" scale_error_percent)"
check "stats: one record per frame" test "$(grep -c '"state"' "$work/out/stats.json")" -eq 60
check "ATE within 0.3 % of the path" at_most "$(json_number "$work/out/evaluation.json" ate_rmse_percent_of_path)" 0.3  # 0.114
check "map.ply header matches its points" test "$(sed -n 's/^element vertex //p' "$work/out/map.ply")" \
  -eq "$(awk 'f {n++} /^end_header/ {f=1} END {print n}' "$work/out/map.ply")"
check "online trajectory: a pose per tracked frame" test "$(poses "$work/out/trajectory_online.txt")" -eq "$(poses "$work/out/trajectory.txt")"
check "stats: loop closing on by default" grep -q '"loop_closing": {"enabled": true' "$work/out/stats.json"
check "stats: loop counts" test -n "$(json_number "$work/out/stats.json" keyframes_checked)"
check "stats: longest tracking step" test -n "$(json_number "$work/out/stats.json" max_tracking_ms)"
check "stats: frames waiting for mapping" test -n "$(json_number "$work/out/stats.json" frames_waiting_for_mapping)"
check "keyframes are a subset in time" at_most "$(poses "$work/out/keyframes.txt")" "$(poses "$work/out/trajectory.txt")"
check "eval reads the trajectory" "$cli" eval --est "$work/out/trajectory.txt" --gt "$work/room/groundtruth.txt" >/dev/null

check "frame range and rect100" "$cli" run --dataset "$work/room" --out "$work/rect" --rig rect100 \
  --frames 10:40 --metric rt --no-mapping-thread >/dev/null 2>&1
check "run without loop closing" "$cli" run --dataset "$work/room" --out "$work/noloop" --frames 0:30 \
  --no-loop-closing --no-mapping-thread >"$work/noloop.txt" 2>&1
check "no loop closing: said and in stats" grep -q "loop closing off" "$work/noloop.txt"
check "no loop closing: stats" grep -q '"loop_closing": {"enabled": false}' "$work/noloop/stats.json"
printf '%%YAML:1.0\nLoopClosing.enabled: false\n' > "$work/noloop.yaml"
check "LoopClosing.enabled: false" "$cli" run --dataset "$work/room" --out "$work/noloop2" --frames 0:20 \
  --settings "$work/noloop.yaml" --no-mapping-thread >/dev/null 2>&1
check "LoopClosing.enabled: stats" grep -q '"loop_closing": {"enabled": false}' "$work/noloop2/stats.json"
printf '%%YAML:1.0\nLoopClosing.minInliers: lots\n' > "$work/badloop.yaml"
expect_error "bad loop setting" "badloop.yaml:2: key 'LoopClosing.minInliers'" run --dataset "$work/room" \
  --out "$work/x" --settings "$work/badloop.yaml"
check "range: 30 frames in stats" test "$(json_number "$work/rect/stats.json" frames)" -eq 30

# A frame that cannot be read is skipped with a warning.
cp -r "$work/room" "$work/broken"
echo "not a png" > "$work/broken/images/000030.png"
check "a broken image is skipped" "$cli" run --dataset "$work/broken" --out "$work/broken_out" \
  --frames 0:40 --no-mapping-thread >/dev/null 2>"$work/broken_err.txt"
check "warning names the image" grep -q "warning: skipping frame 30.*000030.png" "$work/broken_err.txt"
check "skipped frame in stats" grep -q '"state": "skipped"' "$work/broken_out/stats.json"

# Ctrl-C: a paced run (--realtime: 60 frames take 2 s) is interrupted once 20 frames are done;
# it stops there and still writes complete outputs of what it did.
"$cli" run --dataset "$work/room" --out "$work/interrupted" --realtime --write-every 10 \
  >/dev/null 2>"$work/int_err.txt" &
pid=$!
for _ in $(seq 1 300); do  # the periodic stats.json of frame 20 (at most 30 s)
  at_least "$(json_number "$work/interrupted/stats.json" frames 2>/dev/null)" 20 2>/dev/null && break
  sleep 0.1
done
kill -INT "$pid"
wait "$pid"
check "interrupted run exits cleanly" test $? -eq 0
check "interrupted run says so" grep -q "run: interrupted; writing what was done" "$work/int_err.txt"
interrupted_frames="$(json_number "$work/interrupted/stats.json" frames)"
check "interrupted run stopped mid-way ($interrupted_frames of 60 frames)" at_most "$interrupted_frames" 50
check "interrupted run: its frames in the final stats" at_least "$interrupted_frames" 20
check "interrupted run: a record per frame done" \
  test "$(grep -c '"state"' "$work/interrupted/stats.json")" -eq "$interrupted_frames"
check "interrupted run writes a readable trajectory" "$cli" eval --est "$work/interrupted/trajectory.txt" \
  --gt "$work/room/groundtruth.txt" >/dev/null
check "interrupted run: poses up to where it stopped" at_most "$(poses "$work/interrupted/trajectory.txt")" \
  "$interrupted_frames"
check "no partial files left" test -z "$(ls "$work/interrupted" | grep partial)"

expect_error "missing dataset" "images.txt\|no such\|cannot" run --dataset "$work/nowhere" --out "$work/x"
expect_error "needs an input" "one of --dataset" run --out "$work/x"
expect_error "bad metric" "--metric" run --dataset "$work/room" --out "$work/x" --metric rz
expect_error "bad rig" "--rig" run --dataset "$work/room" --out "$work/x" --rig sphere
expect_error "bad range" "--frames" run --dataset "$work/room" --out "$work/x" --frames 50:10
expect_error "images need a camera" "--calib" run --images "$work/room/images" --fps 30 --out "$work/x"
mkdir -p "$work/empty"
printf '# nothing\n' > "$work/empty/images.txt"
cp "$work/room/calib_results.txt" "$work/empty/"
expect_error "empty sequence" "no images listed" run --dataset "$work/empty" --out "$work/x"
check "image folder with --fps runs" "$cli" run --images "$work/room/images" --fps 30 \
  --calib "$work/room/calib_results.txt" --frames 0:20 --out "$work/folder" --no-mapping-thread >/dev/null 2>&1
check "image folder: trajectory written" test -s "$work/folder/trajectory.txt"

# The lens' field of view: a calib_results.txt without the line (as the toolbox writes it)
# gets it from the lens circle, not from the image corners (which would add the back face).
cp -r "$work/room" "$work/nofov"
sed -i '/field of view/d' "$work/nofov/calib_results.txt"
check "no field-of-view line runs" "$cli" run --dataset "$work/nofov" --out "$work/nofov_out" --frames 0:15 \
  --no-mapping-thread >"$work/nofov.txt" 2>&1
check "field of view detected and said" grep -q "field of view 190.0 deg (detected from the lens circle" "$work/nofov.txt"
check "five faces, not six" grep -q "rig cube (5 faces" "$work/nofov.txt"
"$cli" synth --scenario room --frames 30 --supersampling 1 --cover 0:12 --out "$work/covered" >/dev/null 2>&1
sed -i '/field of view/d' "$work/covered/calib_results.txt"
check "a covered start runs" "$cli" run --dataset "$work/covered" --out "$work/covered_out" --no-mapping-thread \
  >"$work/covered.txt" 2>&1
check "covered start: the circle from the lit frames" grep -q "field of view 190.0 deg (detected from the lens circle in 10 frames)" "$work/covered.txt"
check "--fov is honoured" "$cli" run --dataset "$work/nofov" --out "$work/fov_flag" --frames 0:10 --fov 186 \
  --no-mapping-thread >"$work/fov_flag.txt" 2>&1
check "--fov said" grep -q "field of view 186.0 deg (from --fov)" "$work/fov_flag.txt"
printf '%%YAML:1.0\nCamera.fov: 188\n' > "$work/fov.yaml"
check "Camera.fov with --dataset" "$cli" run --dataset "$work/nofov" --out "$work/fov_set" --frames 0:10 \
  --settings "$work/fov.yaml" --no-mapping-thread >"$work/fov_set.txt" 2>&1
check "Camera.fov said" grep -q "field of view 188.0 deg (from Camera.fov)" "$work/fov_set.txt"
check "the file's own line is used" grep -q "field of view 190.0 deg (from the camera file)" "$work/run.txt"
expect_error "field of view out of range" "\-\-fov" run --dataset "$work/nofov" --out "$work/x" --fov 0.5
# Determinism: without the mapping thread two runs give the same bytes (the front end's
# worker hands frames over in order; RANSAC is seeded).
for k in 1 2; do
  "$cli" run --dataset "$work/room" --out "$work/same$k" --frames 0:40 --no-mapping-thread >/dev/null 2>&1
done
check "--no-mapping-thread: identical trajectories" cmp -s "$work/same1/trajectory.txt" "$work/same2/trajectory.txt"
check "--no-mapping-thread: identical keyframes" cmp -s "$work/same1/keyframes.txt" "$work/same2/keyframes.txt"
check "--realtime runs" "$cli" run --dataset "$work/room" --out "$work/realtime" --frames 0:8 --realtime \
  --no-mapping-thread >/dev/null 2>&1
check "--realtime: every frame" test "$(json_number "$work/realtime/stats.json" frames)" -eq 8
check "--realtime: a lag per frame" test "$(grep -c '"lag_ms": [0-9]' "$work/realtime/stats.json")" -eq 8
check "--realtime: lag summary" grep -q '"realtime": {"enabled": true, "frames": 8, "frame_period_ms": 33.33' \
  "$work/realtime/stats.json"
check "--realtime: largest lag" test -n "$(json_number "$work/realtime/stats.json" max_lag_ms)"
check "unpaced: no lag" grep -q '"realtime": {"enabled": false}' "$work/out/stats.json"
check "stats: wall and CPU time per frame" test -n "$(json_number "$work/out/stats.json" cpu_ms_per_frame)"
check "stats: median time per keyframe" test -n "$(json_number "$work/out/stats.json" median_keyframe_ms)"
finish_checks
