#!/usr/bin/env bash
# End-to-end checks of `cubemap_slam remap`: outputs, --help, and bad input that must fail
# with one clear line and a non-zero exit.
set -u
cli="$1"; work="$2"; data="${CUBEMAP_SHARED_DATA:-$3}"
rm -rf "$work"; mkdir -p "$work"
source "$(dirname "$0")/check_helpers.sh"

check "top-level --help" "$cli" --help >/dev/null
check "remap --help" "$cli" remap --help >/dev/null
check "--version" "$cli" --version >/dev/null

check "demo in cross layout" "$cli" remap --demo --face-size 200 --out "$work/cross" >/dev/null 2>&1
for f in demo_fisheye.png demo_fisheye_cross.png mask_cross.png; do
  check "writes $f" test -s "$work/cross/$f"
done
check "no partial files left" test -z "$(ls "$work/cross" | grep partial)"

check "demo in faces layout" "$cli" remap --demo --layout faces --face-size 120 --margin 8 \
  --out "$work/faces" >/dev/null 2>&1
for face in front right left top bottom; do
  check "writes the $face face" test -s "$work/faces/demo_fisheye_$face.png"
  check "writes the $face mask" test -s "$work/faces/mask_$face.png"
done
check "no back face for 190 degrees" test ! -e "$work/faces/demo_fisheye_back.png"

# Any calibration file, told by content: a Kalibr double-sphere camchain named .txt.
cat > "$work/ds_camchain.txt" <<'YAML'
cam0:
  camera_model: ds
  intrinsics: [-0.172, 0.593, 158.3, 158.3, 255.0, 256.9]
  distortion_model: none
  distortion_coeffs: []
  resolution: [512, 512]
YAML
check "demo through a Kalibr double-sphere camera" "$cli" remap --demo --calib \
  "$work/ds_camchain.txt" --face-size 100 --out "$work/ds" >"$work/ds.log" 2>&1
check "says the model" grep -q "camera ds 512x512" "$work/ds.log"
check "writes the double-sphere cross" test -s "$work/ds/demo_fisheye_cross.png"
if [ -f "$data/calib/basalt/tumvi_512_eucm_calib.json" ]; then
  check "demo through basalt's EUCM calibration" "$cli" remap --demo --calib \
    "$data/calib/basalt/tumvi_512_eucm_calib.json" --face-size 100 --out "$work/eucm" >/dev/null 2>&1
  check "writes the EUCM cross" test -s "$work/eucm/demo_fisheye_cross.png"
fi

expect_error "no inputs" "no input images" remap --out "$work/none"
expect_error "missing calibration" "/nonexistent.txt: cannot open the camera file" \
  remap --calib /nonexistent.txt --demo --out "$work/x"
printf '5 1 2 3\n' > "$work/bad_calib.txt"
expect_error "malformed calibration" "bad_calib.txt:1: direct polynomial (pol): expected 5 coefficients" \
  remap --calib "$work/bad_calib.txt" --demo --out "$work/x"
expect_error "missing input" "nothere.png: no such file or folder" remap "$work/nothere.png" --out "$work/x"
echo "not an image" > "$work/broken.png"
expect_error "unreadable image" "broken.png: cannot read the image" remap "$work/broken.png" --out "$work/x"
expect_error "bad option value" "face-size: Value 0 not in range" remap --demo --face-size 0 --out "$work/x"

if [ -d "$data/real/ladybug" ]; then
  mkdir -p "$work/inputs"
  cp "$data/real/ladybug/Ladybug1.jpg" "$data/real/ladybug/Ladybug2.jpg" "$work/inputs/"
  check "remaps a folder of real images" "$cli" remap --calib "$data/calib/ladybug_fisheye.txt" \
    --layout faces --face-size 256 "$work/inputs" --out "$work/ladybug" >/dev/null 2>&1
  check "writes Ladybug2_left.png" test -s "$work/ladybug/Ladybug2_left.png"
  # A wrong-size frame stops the run; what was written before it stays.
  cp "$work/cross/demo_fisheye.png" "$work/inputs/Ladybug3.png"
  expect_error "wrong image size" "Ladybug3.png: image is 754x480, the camera is 1024x768" \
    remap --calib "$data/calib/ladybug_fisheye.txt" "$work/inputs" --out "$work/ladybug2"
  check "keeps outputs written before the failure" test -s "$work/ladybug2/Ladybug1_cross.png"
elif [ -n "${CUBEMAP_SHARED_DATA:-}" ]; then
  check "CUBEMAP_SHARED_DATA ($CUBEMAP_SHARED_DATA) holds real/ladybug" false
else
  echo "shared data not found: skipping the real-image checks"
fi

finish_checks
