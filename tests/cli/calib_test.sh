#!/usr/bin/env bash
# `cubemap_slam calib convert`: a rendered sequence's OCamCalib camera (190 degrees) to
# Kannala-Brandt and on to double sphere and back to OCamCalib, each fit's figures, and the
# errors; `calib compare`: each written file against the source, pixel by pixel (a check that
# does not take the fitter's word for its RMS); `calib rig`: a three-camera Kalibr camchain
# printed, written as our rig YAML and read back, and its errors. Bounds at most 3x the figures
# measured (beside each).
set -u
cli="$1"; work="$2"
rm -rf "$work"; mkdir -p "$work"
source "$(dirname "$0")/check_helpers.sh"
rms() { sed -n 's/.*RMS \([0-9.]*\) px.*/\1/p' "$1" | head -n 1; }

"$cli" synth --scenario room --frames 1 --supersampling 1 --out "$work/room" >/dev/null 2>&1
calib="$work/room/calib_results.txt"
check "synth writes a camera" test -s "$calib"
check "convert to kb" "$cli" calib convert --from "$calib" --to kb --out "$work/kb.yaml" \
  >"$work/kb.txt"
check "kb: RMS within 0.1 px" at_most "$(rms "$work/kb.txt")" 0.1  # 0.063
check "kb: says up to where it holds" grep -q "within 0.1 px up to [0-9.]* deg" "$work/kb.txt"
check "kb: a Kalibr file" grep -q "distortion_model: equidistant" "$work/kb.yaml"
check "kb: keeps the field of view" grep -q "# field of view (degrees): 190" "$work/kb.yaml"
check "kb to ds" "$cli" calib convert --from "$work/kb.yaml" --to ds --out "$work/ds.yaml" \
  >"$work/ds.txt"
check "ds: RMS within 1 px" at_most "$(rms "$work/ds.txt")" 1.0  # 0.38
check "ds back to ocam" "$cli" calib convert --from "$work/ds.yaml" --to ocam \
  --out "$work/back.txt" >"$work/back_out.txt"
compare() {  # compare FILE: calib compare of the source with FILE, its output in FILE.compare
  "$cli" calib compare --a "$calib" --b "$1" >"$1.compare" 2>&1
}
check "compare: kb.yaml against the source" compare "$work/kb.yaml"
check "compare: kb.yaml within 0.1 px" at_most "$(rms "$work/kb.yaml.compare")" 0.1  # 0.061
check "compare: the roll the conversion said" \
  grep -q "roll -0.20[0-9]* deg" "$work/kb.yaml.compare"
check "compare: the whole lens" grep -q "up to 95.0 deg" "$work/kb.yaml.compare"
check "compare: ds.yaml against the source" compare "$work/ds.yaml"
check "compare: ds.yaml within 1 px" at_most "$(rms "$work/ds.yaml.compare")" 1.0  # 0.45
check "compare: back.txt against the source" compare "$work/back.txt"
check "compare: back to OCamCalib within 1 px" at_most "$(rms "$work/back.txt.compare")" 1.0  # 0.42
expect_error "compare: a missing file" "none.yaml: cannot open the camera file" \
  calib compare --a "$calib" --b "$work/none.yaml"
check "ocam: a calib_results.txt that run reads" "$cli" calib convert --from "$work/back.txt" \
  --to eucm --out "$work/eucm.yaml" >/dev/null
check "--fov narrows the fit" "$cli" calib convert --from "$calib" --fov 120 --to kb \
  --out "$work/kb120.yaml" >"$work/kb120.txt"
check "--fov: up to 60 deg" grep -q "up to 60.0 deg" "$work/kb120.txt"

expect_error "an unknown target" "--to fov: expected ocam, kb, ds, eucm or ucm" \
  calib convert --from "$calib" --to fov --out "$work/x.yaml"
expect_error "a missing file" "none.yaml: cannot open the camera file" \
  calib convert --from "$work/none.yaml" --to kb --out "$work/x.yaml"
expect_error "a camera the file lacks" "has 1 camera, no camera 2" \
  calib convert --from "$work/kb.yaml" --cam 2 --to ds --out "$work/x.yaml"
check "no output after an error" test ! -e "$work/x.yaml"

# A camchain: cam1 10 cm to the right of cam0, cam2 turned 90 degrees to the right of cam1.
camera() {  # camera NAME FX: one Kalibr camera section
  printf '%s:\n  camera_model: pinhole\n  distortion_model: equidistant\n' "$1"
  printf '  intrinsics: [%s, %s, 255.0, 256.0]\n' "$2" "$2"
  printf '  distortion_coeffs: [0.0035, 0.0007, -0.002, 0.0002]\n  resolution: [512, 512]\n'
}
{
  camera cam0 190
  camera cam1 191
  printf '  T_cn_cnm1:\n  - [1, 0, 0, -0.1]\n  - [0, 1, 0, 0]\n  - [0, 0, 1, 0]\n  - [0, 0, 0, 1]\n'
  camera cam2 192
  printf '  T_cn_cnm1:\n  - [0, 0, -1, 0]\n  - [0, 1, 0, 0]\n  - [1, 0, 0, 0]\n  - [0, 0, 0, 1]\n'
} >"$work/chain.yaml"
check "rig: prints a camchain" "$cli" calib rig "$work/chain.yaml" --out "$work/rig/rig.yaml" \
  >"$work/rig.txt"
check "rig: three cameras on cam0" grep -q "3 cameras, body frame cam0" "$work/rig.txt"
check "rig: cam1 beside cam0" grep -q "cam0 - cam1: baseline 0.1000 m, optical axes 0.00 deg" \
  "$work/rig.txt"
check "rig: cam2 looks to the right" grep -q "cam2: kb4 512x512.*centre (0.1000, 0.0000, 0.0000) m, looking along (1.000, 0.000, 0.000)" \
  "$work/rig.txt"
check "rig: cam1 - cam2 at 90 deg" grep -q "cam1 - cam2: baseline 0.0000 m, optical axes 90.00 deg" \
  "$work/rig.txt"
check "rig: a camera file per camera" test -s "$work/rig/rig_cam2.yaml"
check "rig: our rig YAML reads back" "$cli" calib rig "$work/rig/rig.yaml" >"$work/rig_back.txt"
# (a written camera carries its field of view, so it no longer reads as the image corners')
check "rig: the same rig" diff <(grep -v "calib rig:" "$work/rig.txt" | sed 's/ (to the image corners)//') \
  <(grep -v "calib rig:" "$work/rig_back.txt")
{ camera cam0 190; camera cam1 191; } >"$work/no_pose.yaml"
expect_error "rig: a camera without its pose" "no_pose.yaml:8: cam1.T_cn_cnm1: missing" \
  calib rig "$work/no_pose.yaml" --out "$work/rig2/rig.yaml"
check "rig: no output after an error" test ! -e "$work/rig2/rig.yaml"
finish_checks
