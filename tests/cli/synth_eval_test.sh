#!/usr/bin/env bash
# End-to-end checks of `cubemap_slam synth` and `cubemap_slam eval`.
set -u
cli="$1"; work="$2"
rm -rf "$work"; mkdir -p "$work"
source "$(dirname "$0")/check_helpers.sh"
near() { awk -v a="$1" -v b="$2" -v tol="$3" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= tol) }'; }

check "synth --help" "$cli" synth --help >/dev/null
check "eval --help" "$cli" eval --help >/dev/null
check "synth renders a short sequence" "$cli" synth --scenario room --frames 12 --size 377x240 \
  --supersampling 1 --out "$work/room" >/dev/null 2>&1
for f in calib_results.txt images.txt groundtruth.txt images/000000.png images/000011.png; do
  check "writes $f" test -s "$work/room/$f"
done
check "12 images listed" test "$(grep -vc '^#' "$work/room/images.txt")" -eq 12
check "12 ground-truth poses" test "$(grep -vc '^#' "$work/room/groundtruth.txt")" -eq 12
check "same seed, same images" "$cli" synth --scenario room --frames 2 --size 377x240 \
  --supersampling 1 --out "$work/room2" >/dev/null 2>&1
check "deterministic" cmp -s "$work/room/images/000001.png" "$work/room2/images/000001.png"
check "remap reads the written camera" "$cli" remap --calib "$work/room/calib_results.txt" \
  --face-size 128 "$work/room/images/000000.png" --out "$work/cube" >/dev/null 2>&1
check "synthetic field of view kept" grep -q "field of view (degrees): 190" "$work/room/calib_results.txt"

# A random sequence: its draw in sequence.json, the same bytes for the same seed, an explicit
# option over the draw, JPEG frames where asked.
check "synth --random" "$cli" synth --random 7 --frames 3 --size 377x240 --out "$work/r7" >/dev/null 2>&1
check "sequence.json names the seed" grep -q '"seed": 7,' "$work/r7/sequence.json"
check "sequence.json says whether it revisits" grep -q '"revisits": ' "$work/r7/sequence.json"
check "3 frames listed" test "$(grep -vc '^#' "$work/r7/images.txt")" -eq 3
"$cli" synth --random 7 --frames 3 --size 377x240 --out "$work/r7b" >/dev/null 2>&1
check "random: same seed, same sequence.json" cmp -s "$work/r7/sequence.json" "$work/r7b/sequence.json"
first_image() { grep -v '^#' "$1/images.txt" | sed -n '3s/^[^ ]* //p'; }
check "random: same seed, same images" cmp -s "$work/r7/$(first_image "$work/r7")" "$work/r7b/$(first_image "$work/r7b")"
"$cli" synth --random 8 --frames 3 --size 377x240 --out "$work/r8" >/dev/null 2>&1
differ() { ! cmp -s "$1" "$2"; }
check "random: another seed, another draw" differ "$work/r7/sequence.json" "$work/r8/sequence.json"
check "random: --jpeg-quality over the draw" "$cli" synth --random 7 --frames 2 --size 377x240 \
  --jpeg-quality 80 --out "$work/r7j" >/dev/null 2>&1
check "JPEG frames listed" grep -q 'images/000001.jpg' "$work/r7j/images.txt"
check "JPEG frames written" test -s "$work/r7j/images/000001.jpg"
expect_error "random excludes scenario" "excludes" synth --random 3 --scenario room --out "$work/x"
expect_error "bad gain step" "expected TIME:FACTOR" synth --gain-step 3 --frames 1 --out "$work/x"

# Ground truth against itself: zero error; a scaled copy: zero after Sim3, not after SE3.
check "eval writes json and plot" "$cli" eval --est "$work/room/groundtruth.txt" \
  --gt "$work/room/groundtruth.txt" --json "$work/self.json" --plot "$work/self.png" >/dev/null
check "plot written" test -s "$work/self.png"
rmse=$(json_number "$work/self.json" rmse)
check "self ATE read" test -n "$rmse"
check "self ATE is 0" near "$rmse" 0 1e-6
awk '/^#/ {print; next} {printf "%s %.9f %.9f %.9f %s %s %s %s\n", $1, 2*$2+1, 2*$3, 2*$4, $5, $6, $7, $8}' \
  "$work/room/groundtruth.txt" > "$work/scaled.txt"
"$cli" eval --est "$work/scaled.txt" --gt "$work/room/groundtruth.txt" --json "$work/sim3.json" >/dev/null
check "Sim3 removes the scale" near "$(json_number "$work/sim3.json" rmse)" 0 1e-6
check "scale found" near "$(json_number "$work/sim3.json" scale)" 0.5 1e-6
"$cli" eval --est "$work/scaled.txt" --gt "$work/room/groundtruth.txt" --se3 --json "$work/se3.json" >/dev/null
check "SE3 keeps the scale error" awk -v v="$(json_number "$work/se3.json" rmse)" 'BEGIN { exit !(v > 0.05) }'

expect_error "unknown scenario" "unknown scenario 'moon'" synth --scenario moon --out "$work/x"
expect_error "bad size" "expected WIDTHxHEIGHT" synth --size 12by3 --out "$work/x"
expect_error "too many frames" "scenario 'straight' lasts" synth --scenario straight --frames 100000 --out "$work/x"
expect_error "missing trajectory" "nothere.txt: cannot open the trajectory file" eval --est "$work/nothere.txt" --gt "$work/room/groundtruth.txt"
printf '0 1 2 3 0 0 0 1\n0.1 1 2\n' > "$work/bad.txt"
expect_error "malformed trajectory" "bad.txt:2: expected 8 numbers" eval --est "$work/bad.txt" --gt "$work/room/groundtruth.txt"
awk '/^#/ {print; next} {$1 = $1 + 100; print}' "$work/room/groundtruth.txt" > "$work/late.txt"
expect_error "mismatched timestamps" "only 0 of 12 estimated poses" eval --est "$work/late.txt" --gt "$work/room/groundtruth.txt"

finish_checks
