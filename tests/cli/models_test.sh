#!/usr/bin/env bash
# SLAM through every camera model: one room rendered through the built-in OCamCalib camera and
# through the same camera converted to Kannala-Brandt, double sphere, extended unified and
# unified (calib convert), and through a wide pinhole with radial-tangential distortion. Each
# run tracks every frame; the fisheye models' ATE is within 1.5x of the OCamCalib run's.
set -u
cli="$1"; work="$2"
rm -rf "$work"; mkdir -p "$work"
source "$(dirname "$0")/check_helpers.sh"
frames=80

render() {  # render NAME [synth options]: the room through a camera, into $work/NAME
  local name="$1"; shift
  "$cli" synth --scenario room --frames "$frames" --supersampling 1 "$@" --out "$work/$name" \
    >"$work/synth_$name.txt" 2>&1
}
track() {  # track NAME: run on $work/NAME; prints the ATE in percent of the path
  local name="$1"
  "$cli" run --dataset "$work/$name" --out "$work/out_$name" --no-mapping-thread \
    >"$work/run_$name.txt" 2>&1
  check "$name: runs" test -s "$work/out_$name/evaluation.json"
  check "$name: the run names the model" grep -q "camera $(model_of "$name") 754x480" "$work/run_$name.txt"
  check "$name: tracks every frame" test "$(json_number "$work/out_$name/stats.json" tracked_frames)" -eq "$frames"
}
model_of() { case "$1" in ocam) echo ocam;; kb) echo kb4;; pinhole) echo pinhole-radtan;; *) echo "$1";; esac; }
ate() { json_number "$work/out_$1/evaluation.json" ate_rmse_percent_of_path; }

render ocam
check "the OCamCalib dataset" test -s "$work/ocam/calib_results.txt"
track ocam
reference="$(ate ocam)"
echo "ocam: ATE $reference % of the path"
# The reference the other models are held to, bounded itself (80 frames: measured 0.093 %; the
# others 0.076-0.100, 0.82-1.08x of it).
check "ocam: ATE within 0.18 % of the path" at_most "$reference" 0.18
for model in kb ds eucm ucm; do
  check "$model: converted" "$cli" calib convert --from "$work/ocam/calib_results.txt" --to "$model" \
    --out "$work/$model.yaml" >/dev/null
  render "$model" --calib "$work/$model.yaml"
  check "$model: the dataset's camera is a Kalibr camera.yaml" grep -q "camera_model" "$work/$model/camera.yaml"
  track "$model"
  echo "$model: ATE $(ate "$model") % of the path ($(awk -v a="$(ate "$model")" -v b="$reference" 'BEGIN { printf "%.2f", a / b }') x the OCamCalib run's)"
  check "$model: ATE within 1.5x of the OCamCalib run's" at_most "$(ate "$model")" "$(awk -v r="$reference" 'BEGIN { print 1.5 * r }')"
done

# Kalibr files carry no field of view (ours keep it in a comment line): without the line, every
# model's cone runs to the image corners, and the run reads the lens circle off the frames.
for model in kb ds eucm ucm; do
  cp -r "$work/$model" "$work/${model}_nofov"
  sed -i '/field of view/d' "$work/${model}_nofov/camera.yaml"
  "$cli" run --dataset "$work/${model}_nofov" --out "$work/out_${model}_nofov" --frames 0:5 \
    --no-mapping-thread >"$work/run_${model}_nofov.txt" 2>&1
  fov=$(sed -n 's/.*field of view \([0-9.]*\) deg (detected from the lens circle.*/\1/p' "$work/run_${model}_nofov.txt" | head -n 1)
  check "$model without the line: the lens circle detected (got '$fov')" at_least "$fov" 189.5
  check "$model without the line: 190 degrees (got '$fov')" at_most "$fov" 190.5
done

# A pinhole sees 123 degrees, not 190: the same room, tracked, its ATE reported.
cat > "$work/pinhole.yaml" <<'YAML'
cam0:
  camera_model: pinhole
  intrinsics: [260.0, 260.0, 376.5, 239.5]
  distortion_model: radtan
  distortion_coeffs: [-0.05, 0.01, 0.0005, -0.0003]
  resolution: [754, 480]
YAML
render pinhole --calib "$work/pinhole.yaml"
track pinhole
echo "pinhole-radtan: ATE $(ate pinhole) % of the path"
check "pinhole: ATE within 0.3 % of the path" at_most "$(ate pinhole)" 0.3  # 0.150
finish_checks
