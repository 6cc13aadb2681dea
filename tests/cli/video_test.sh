#!/usr/bin/env bash
# `cubemap_slam run --video`: SLAM on a video made from a rendered sequence (Motion-JPEG, as
# video_kit writes it), the frame rate, and the video's faults: frames of the wrong size, a
# recording cut short, a file that is no video, a missing file.
set -u
cli="$1"; kit="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work"
source "$(dirname "$0")/check_helpers.sh"
last_time() { grep -v '^#' "$1" | tail -n 1 | cut -d' ' -f1; }

"$cli" synth --scenario room --frames 90 --supersampling 1 --out "$work/room" >/dev/null 2>&1
check "synth for the video" test -s "$work/room/images.txt"
check "video of 90 frames" test "$("$kit" write "$work/room" "$work/room.avi" 30)" = 90
calib="$work/room/calib_results.txt"

check "run on the video" "$cli" run --video "$work/room.avi" --calib "$calib" --out "$work/out" \
  --no-mapping-thread >"$work/run.txt" 2>"$work/run_err.txt"
check "stats: 90 frames" test "$(json_number "$work/out/stats.json" frames)" -eq 90
check "stats: tracked frames" at_least "$(json_number "$work/out/stats.json" tracked_frames)" 85
check "frame i at i / 30 s" at_most "$(last_time "$work/out/trajectory.txt")" 2.97
check "eval against the rendered ground truth" "$cli" eval --est "$work/out/trajectory.txt" \
  --gt "$work/room/groundtruth.txt" --json "$work/eval.json" >/dev/null
check "ATE within 0.24 % of the path" \
  at_most "$(json_number "$work/eval.json" ate_rmse_percent_of_path)" 0.24  # 0.081
check "no warning on a whole video" test -z "$(grep 'warning' "$work/run_err.txt")"

check "--fps overrides the container's rate" "$cli" run --video "$work/room.avi" --calib "$calib" \
  --fps 15 --frames 0:20 --no-mapping-thread --out "$work/fps15" >/dev/null 2>&1
check "frame 19 at 19 / 15 s" at_least "$(last_time "$work/fps15/trajectory.txt")" 1.2
check "frame 19 at 19 / 15 s (at most)" at_most "$(last_time "$work/fps15/trajectory.txt")" 1.27

# Faults. Every frame of a video has the video's size: one error, before any frame.
"$kit" write "$work/room" "$work/small.avi" 30 640x480 >/dev/null
expect_error "frames of the wrong size" "small.avi: the video is 640x480, the camera is 754x480" \
  run --video "$work/small.avi" --calib "$calib" --out "$work/small_out"
check "wrong size: no outputs" test ! -e "$work/small_out/trajectory.txt"

"$kit" cut "$work/room.avi" "$work/cut.avi"
check "a video cut short runs to where it ends" "$cli" run --video "$work/cut.avi" \
  --calib "$calib" --out "$work/cut_out" >"$work/cut.txt" 2>"$work/cut_err.txt"
check "cut short: one warning" test "$(grep -c 'warning' "$work/cut_err.txt")" -eq 1
check "cut short: the warning says where" grep -q "cut.avi: the video ends after [0-9]* frames" \
  "$work/cut_err.txt"
cut_frames="$(json_number "$work/cut_out/stats.json" frames)"
check "cut short: frames up to the cut" at_least "$cut_frames" 30
check "cut short: not past it" at_most "$cut_frames" 60
check "cut short: every frame it held tracked" \
  test "$(json_number "$work/cut_out/stats.json" tracked_frames)" -ge $((cut_frames - 3))
check "cut short: a trajectory" at_least "$(poses "$work/cut_out/trajectory.txt")" 30

printf 'not a video\n' >"$work/text.avi"
expect_error "a file that is no video" "text.avi: cannot open the video" \
  run --video "$work/text.avi" --calib "$calib" --out "$work/text_out"
expect_error "a missing video" "none.avi: no such file" \
  run --video "$work/none.avi" --calib "$calib" --out "$work/none_out"
expect_error "a video needs a camera" "need --calib" run --video "$work/room.avi" --out "$work/x"
finish_checks
