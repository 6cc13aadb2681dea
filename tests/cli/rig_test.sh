#!/usr/bin/env bash
# Rig datasets: `synth --rig` renders every camera of a rig in the EuRoC / TUM-VI layout
# (mav0/camN/data.csv, mav0/mocap0/data.csv, rig.yaml), `run --dataset` reads the layout and
# `--cameras N` runs monocular on one of its cameras against that camera's ground truth (the
# body's moved by the rig's extrinsics); the errors. Bounds at most 3x the figures measured
# (beside each; AMD EPYC, without the mapping thread, so the same on any machine).
set -u
cli="$1"; work="$2"
rm -rf "$work"; mkdir -p "$work"
source "$(dirname "$0")/check_helpers.sh"

stereo="$work/stereo"
check "synth a stereo rig" "$cli" synth --scenario room --frames 150 --supersampling 1 \
  --rig stereo --out "$stereo" >"$work/synth.txt"
check "synth: says the rig" grep -q "rig stereo of 2 cameras" "$work/synth.txt"
check "rig.yaml" grep -q "name: cam1" "$stereo/rig.yaml"
check "150 images of cam1" test "$(grep -vc '^#' "$stereo/mav0/cam1/data.csv")" -eq 150
check "the body's ground truth" test "$(grep -vc '^#' "$stereo/mav0/mocap0/data.csv")" -eq 150
check "the rig: cam1 10 cm right of cam0" sh -c \
  "'$cli' calib rig '$stereo/rig.yaml' | grep -q 'cam0 - cam1: baseline 0.1000 m'"
for c in 0 1; do
  out="$work/run$c"
  check "run on camera $c" "$cli" run --dataset "$stereo" --cameras "$c" --out "$out" \
    --no-report --no-mapping-thread >"$out.txt" 2>&1
  check "camera $c: says which" grep -q "camera $c (cam$c) of a 2-camera rig" "$out.txt"
  check "camera $c: all frames tracked" test "$(json_number "$out/stats.json" tracked_frames)" -eq 150
  # Against the camera's own ground truth: 0.043 % (cam0), 0.038 % (cam1).
  check "camera $c: ATE within 0.13 %" at_most \
    "$(json_number "$out/evaluation.json" ate_rmse_percent_of_path)" 0.13
done
# cam1's path is not cam0's: its ground truth is the body's moved by the rig (3.28 m against
# 3.20 m).
check "cam1's own path" at_least "$(json_number "$work/run1/evaluation.json" path_length_m)" 3.25
check "cam0's own path" at_most "$(json_number "$work/run0/evaluation.json" path_length_m)" 3.23
# A rig run and the checks every one gets: every frame tracked from the first, the scale
# fixed by the rig, partner keyframes in the map beside camera 0's (keyframes.txt lists
# camera 0's, one per instant; the totals' first count holds both), the ATE after a rigid
# alignment (no scale) and the scale error within their bounds.
# check_rig_run NAME DATASET CAMERAS FRAMES RIG_CAMERAS MIN_PARTNER_KEYFRAMES SE3_BOUND SCALE_BOUND
#   [more run options]
check_rig_run() {
  local name="$1" dataset="$2" cameras="$3" frames="$4" count="$5" partners="$6" se3="$7" sc="$8"
  shift 8
  out="$work/${name}_run"
  check "$name run" "$cli" run --dataset "$dataset" --cameras "$cameras" --out "$out" \
    --no-report --no-mapping-thread "$@" >"$out.txt" 2>&1
  check "$name: all frames tracked" test "$(json_number "$out/stats.json" tracked_frames)" -eq "$frames"
  check "$name: tracked from the first frame" test "$(awk '!/^#/ {print $1; exit}' "$out/trajectory.txt")" = 0.000000000
  check "$name: the scale fixed by the rig" grep -q "\"fixed_by_rig\": true, \"cameras\": $count" "$out/stats.json"
  local map_keyframes
  map_keyframes=$(sed -n 's/^ *"totals": {[^}]*"keyframes": \([0-9]*\).*/\1/p' "$out/stats.json")
  check "$name: partners' keyframes in the map" test \
    "$(( ${map_keyframes:-0} - $(grep -vc '^#' "$out/keyframes.txt") ))" -ge "$partners"
  check "$name: rigid alignment" "$cli" eval --est "$out/trajectory.txt" --gt "$out/groundtruth.txt" \
    --se3 --json "$out/se3.json" >/dev/null
  check "$name: ATE without scale within $se3 %" at_most \
    "$(json_number "$out/se3.json" ate_rmse_percent_of_path)" "$se3"
  local scale
  scale=$(json_number "$out/se3.json" scale_error_percent)
  check "$name: scale within $sc %" at_most "${scale#-}" "$sc"
}
# Stereo: camera 0 tracked, camera 1 its partner; the map starts from the first stereo frame,
# metric, and every keyframe gets its partner's keyframe (observing the local map's points,
# one pose in BA). Measured: 150 of 150 frames tracked from frame 0, 51 keyframes in the map
# of which 26 partners', ATE after a rigid alignment (no scale) 0.045 % of the path, scale
# 0.0033 %, after Sim(3) 0.045 % (monocular cam0 0.043 %).
check_rig_run stereo "$stereo" 0,1 150 2 9 0.12 0.0099
check "stereo: says the partner" grep -q "partner camera 1 (cam1, 0.100 m away)" "$out.txt"
check "stereo: keyframes.txt without partners' keyframes" test \
  "$(awk '!/^#/ {print $1}' "$out/keyframes.txt" | sort | uniq -d | wc -l)" -eq 0
check "stereo: ATE after Sim(3) within 0.117 %" at_most \
  "$(json_number "$out/evaluation.json" ate_rmse_percent_of_path)" 0.117
# The partner's faces in every frame's tracking too (--track-partners). Measured: 150 of 150,
# 30 partner keyframes, ATE without scale 0.052 %, scale -0.14 %, after Sim(3) 0.035 %.
check_rig_run stereo_tracked "$stereo" 0,1 150 2 10 0.156 0.42 --track-partners
check "stereo, partners tracked: ATE after Sim(3) within 0.105 %" at_most \
  "$(json_number "$out/evaluation.json" ate_rmse_percent_of_path)" 0.105
expect_error "a partner at the camera" "--cameras: camera 0 twice" \
  run --dataset "$stereo" --cameras 0,0 --out "$work/x"
expect_error "a bad camera list" "--cameras: expected N (one camera) or N,M" \
  run --dataset "$stereo" --cameras 0,x --out "$work/x"
expect_error "a partner the rig lacks" "--cameras 3: the rig of" \
  run --dataset "$stereo" --cameras 0,3 --out "$work/x"
expect_error "a camera twice among partners" "--cameras: camera 1 twice" \
  run --dataset "$stereo" --cameras 0,1,1 --out "$work/x"
# Three cameras (front, left, right, 6.4 cm from the front one): camera 0 tracked, both others
# its partners. Measured: 100 of 100 frames from frame 0, 33 keyframes of which 13 partners',
# ATE without scale 0.121 % of the path, scale -0.26 % (monocular cam0 after Sim(3) 0.070 %).
check "lafida3: three cameras" "$cli" synth --scenario room --frames 100 \
  --supersampling 1 --rig lafida3 --out "$work/lafida3" >/dev/null
check "lafida3: cam2's images" test -s "$work/lafida3/mav0/cam2/data/33333333.png"
check_rig_run lafida3 "$work/lafida3" 0,1,2 100 3 5 0.36 0.76
check "lafida3: says both partners" grep -q "partner camera 1 (cam1, 0.064 m away), partner camera 2 (cam2, 0.064 m away)" "$out.txt"
# Sideways along a street: the partners' overlaps give too few stereo points for a map of
# their own (62-113 per partner on these views), so the map starts monocular from frames 0
# and 1 and their stereo depths make it metric at once. Measured (60 frames): 4 partner
# keyframes, ATE without scale 0.290 %, scale -0.94 % (with the monocular map's own scale,
# before it was made metric: 2.007 % and -4.52 %).
check "lafida3 sideways" "$cli" synth --scenario block_left --frames 60 --supersampling 1 \
  --rig lafida3 --out "$work/lafida3_left" >/dev/null
check_rig_run lafida3_left "$work/lafida3_left" 0,1,2 60 3 2 0.87 2.8
# Relocalization on both cameras: frames 80-100 rendered in another scene (a kidnap) start a
# map of their own; back in the room the frame relocalizes into the first map through both
# cameras' matches (measured: at frame 100, 219 inliers of which 99 the partner's; the
# frames of the room 0.040 % ATE after Sim(3)).
check "synth a kidnapped stereo rig" "$cli" synth --scenario room --frames 160 --kidnap 80:100 \
  --supersampling 1 --rig stereo --out "$work/kidnap" >/dev/null
out="$work/kidnap_run"
check "kidnapped run" "$cli" run --dataset "$work/kidnap" --cameras 0,1 --out "$out" --no-report \
  --no-mapping-thread >"$out.txt" 2>&1
check "kidnapped: relocalized once" test "$(json_number "$out/stats.json" relocalized)" -eq 1
check "kidnapped: relocalized on both cameras" grep -q \
  "relocalized at frame 10[0-4] against keyframe [0-9]* ([0-9]* inliers, [0-9]* of them on partner cameras)" \
  "$out.txt"
check "kidnapped: ATE within 0.12 %" at_most \
  "$(json_number "$out/evaluation.json" ate_rmse_percent_of_path)" 0.12
check "dual360: two cameras" "$cli" synth --scenario room --frames 1 --supersampling 1 \
  --rig dual360 --out "$work/dual360" >/dev/null
check "dual360: back to back" sh -c \
  "'$cli' calib rig '$work/dual360/rig.yaml' | grep -q 'baseline 0.0300 m, optical axes 180.00 deg'"

# A back-to-back 360 rig that first only turns (3 s in place at 60 deg/s, then the room's walk):
# camera 0 sees no parallax, the rig's motion across its two cameras starts a metric map
# (measured: 150 of 150 frames from the first, 25 partner keyframes, ATE without scale
# 0.440 %, scale -1.45 %).
check "synth a turning dual360 rig" "$cli" synth --scenario room --frames 150 --spin 3:60 \
  --supersampling 1 --rig dual360 --out "$work/spin" >/dev/null
check_rig_run spin "$work/spin" 0,1 150 2 8 1.3 4.4
check "spin: the two cameras' faces look all six ways" grep -q '"cube_directions": 6' \
  "$work/spin_run/stats.json"
# The same start before a far city block (random scenes of the population, 2.5 s of turning,
# then the walk): 3 cm of baseline gives no depth beyond a few metres.
# - Seed 3007 (50 deg/s): the matches fit the turn with any translation, its points as far
#   away. That start was once taken, with frame 2 2.6e8 m away; now the rig's start counts only
#   the points its cameras' offsets alone give depth, and the map starts monocular when the walk
#   begins. Measured: the farthest posed frame 0.128 m from the start.
check "synth a turn before a far block" "$cli" synth --random 3007 --frames 80 --spin 2.5:50 \
  --supersampling 1 --rig dual360 --out "$work/far" >/dev/null
out="$work/far_run"
check "far block run" "$cli" run --dataset "$work/far" --cameras 0,1 --out "$out" --no-report \
  --no-mapping-thread >"$out.txt" 2>&1
check "far block: every posed frame within 0.38 m of the start" at_most "$(awk \
  '!/^#/ { d = sqrt($2 * $2 + $3 * $3 + $4 * $4); if (d > m) m = d; n++ } END { if (n) print m }' \
  "$out/trajectory.txt")" 0.38
# - Seed 3003 (backward, 75 deg/s): the rig's start holds a map of the ground near the rig,
#   which tracks 20-30 points and is lost within a second of the turn. Lost with three
#   instants (six keyframes with the partners'), it is young: it goes, and the walk starts the
#   map (before, the partners' keyframes made it old, and trajectory.txt held the turn alone,
#   a path of 0 m). Measured: 46 frames in trajectory.txt, 8.51 m of path, ATE after Sim(3)
#   0.081 %.
check "synth a backward turn before a far block" "$cli" synth --random 3003 --frames 120 \
  --spin 2.5:75 --supersampling 1 --rig dual360 --out "$work/far2" >/dev/null
out="$work/far2_run"
check "backward far block run" "$cli" run --dataset "$work/far2" --cameras 0,1 --out "$out" \
  --no-mapping-thread >"$out.txt" 2>&1
check "backward far block: the map holds the walk (2.9 m at least)" at_least \
  "$(json_number "$out/evaluation.json" path_length_m)" 2.9
check "backward far block: ATE within 0.24 %" at_most \
  "$(json_number "$out/evaluation.json" ate_rmse_percent_of_path)" 0.24
# That monocular start had too few stereo depths in the cameras' 10-degree overlaps to be
# scaled, so the run does not call its scale the rig's, though partner keyframes joined later.
check "backward far block: the scale not fixed by the rig" grep -q \
  '"fixed_by_rig": false, "cameras": 2' "$out/stats.json"
check "backward far block: the report says why" grep -q "the map started monocular" \
  "$out/report.html"
expect_error "--spin without a turn" "--spin: expected SECONDS\[:RATE\]" \
  synth --scenario room --frames 1 --spin 0:60 --out "$work/y"

expect_error "a camera the rig lacks" "--cameras 2: the rig of .*rig.yaml has 2 camera(s)" \
  run --dataset "$stereo" --cameras 2 --out "$work/x"
"$cli" synth --scenario room --frames 2 --supersampling 1 --out "$work/mono" >/dev/null 2>&1
expect_error "--cameras on a one-camera dataset" "only a rig dataset" \
  run --dataset "$work/mono" --cameras 1 --out "$work/x"
expect_error "an unknown rig" "--rig: 'trio' is neither stereo, lafida3, dual360 nor a calibration file" \
  synth --scenario room --frames 1 --rig trio --out "$work/y"
expect_error "--rig with --calib" "no --calib or --size with it" \
  synth --scenario room --frames 1 --rig stereo --calib "$stereo/rig_cam0.yaml" --out "$work/y"
rm -f "$stereo/rig.yaml"
expect_error "a rig dataset without its calibration" "give the rig.s calibration with --calib" \
  run --dataset "$stereo" --out "$work/x"
check "--calib names it" "$cli" run --dataset "$stereo" --calib "$work/dual360/rig.yaml" \
  --frames 0:3 --out "$work/z" --no-report --no-mapping-thread >/dev/null 2>&1
finish_checks
