#!/usr/bin/env bash
# `cubemap_slam vocab`, the fault options of `synth`, and what `run` reports of tracking
# events and vocabularies.
set -u
cli="$1"; work="$2"
rm -rf "$work"; mkdir -p "$work"
source "$(dirname "$0")/check_helpers.sh"
in_range() { awk -v a="$1" -v b="$2" '!/^#/ && $1 >= a && $1 < b { n++ } END { print n + 0 }' "$3"; }

# synth faults: a gap, a covered lens, frames of another scene, a jump along the path.
check "synth with faults" "$cli" synth --scenario room --frames 70 --supersampling 1 \
  --drop 10:15 --cover 30:40 --kidnap 50:55 --teleport 60:0.5 --out "$work/faults" >/dev/null 2>&1
check "dropped frames are not listed" test "$(grep -vc '^#' "$work/faults/images.txt")" -eq 65
check "no ground truth for the other scene" test "$(poses "$work/faults/groundtruth.txt")" -eq 60
check "the jump goes back along the path" same_text "$(sed -n 's/^2\.000000000 //p' "$work/faults/groundtruth.txt" | cut -d' ' -f1)" \
  "$(sed -n 's/^0\.500000000 //p' "$work/faults/groundtruth.txt" | cut -d' ' -f1)"
expect_error "bad --cover range" "--cover" synth --scenario room --frames 10 --cover 5:2 --out "$work/x"
expect_error "bad --teleport" "--teleport" synth --scenario room --frames 10 --teleport 5 --out "$work/x"
expect_error "unknown kidnap scene" "kidnap-scenario" synth --scenario room --frames 10 \
  --kidnap 1:2 --kidnap-scenario moon --out "$work/x"

# vocab: from a dataset through the rig, reproducible bit for bit, in both formats.
"$cli" synth --scenario room --frames 20 --supersampling 1 --out "$work/room" >/dev/null 2>&1
check "vocab from a dataset" "$cli" vocab --dataset "$work/room" --every 4 --k 6 --levels 3 \
  --out "$work/v1.cmvoc" --text-out "$work/v1.txt" >"$work/vocab.txt" 2>&1
check "vocab reports its words" grep -q "words" "$work/vocab.txt"
"$cli" vocab --dataset "$work/room" --every 4 --k 6 --levels 3 --out "$work/v2.cmvoc" >/dev/null 2>&1
check "vocab is reproducible" cmp -s "$work/v1.cmvoc" "$work/v2.cmvoc"
check "DBoW2 text header" test "$(head -n 1 "$work/v1.txt")" = "6 3 0 0"
mkdir -p "$work/photos/sub"
cp "$work/room/images/000003.png" "$work/photos/a.png"
cp "$work/room/images/000011.png" "$work/photos/sub/b.png"
check "vocab from photographs" "$cli" vocab --photos "$work/photos" --k 5 --levels 2 \
  --out "$work/p.cmvoc" >/dev/null 2>&1
expect_error "vocab without input" "--dataset" vocab --out "$work/x.cmvoc"

# run with the trained vocabulary, its text form, and a damaged one.
check "run with --vocab (text)" "$cli" run --dataset "$work/room" --vocab "$work/v1.txt" \
  --out "$work/run_text" --no-mapping-thread >"$work/run_text.txt" 2>&1
check "run names the vocabulary" grep -q "vocabulary $work/v1.txt" "$work/run_text.txt"
cp "$work/v1.cmvoc" "$work/damaged.cmvoc"
printf '\x55' | dd of="$work/damaged.cmvoc" bs=1 seek=100 conv=notrunc 2>/dev/null
expect_error "damaged vocabulary" "damaged.cmvoc: at byte .*checksum" run --dataset "$work/room" \
  --vocab "$work/damaged.cmvoc" --out "$work/x"
head -c 50 "$work/v1.cmvoc" > "$work/short.cmvoc"
expect_error "truncated vocabulary" "short.cmvoc: at byte .*truncated" run --dataset "$work/room" \
  --vocab "$work/short.cmvoc" --out "$work/x"

# run on the faulty sequence with the default vocabulary: events counted and listed, no pose
# while covered or elsewhere.
check "run on faults" "$cli" run --dataset "$work/faults" --out "$work/run_faults" \
  --no-mapping-thread >"$work/run_faults.txt" 2>"$work/run_faults_err.txt"
check "run uses the default vocabulary" grep -q "vocabulary .*orb_k10_l4.cmvoc" "$work/run_faults.txt"
check "stats: uninformative frames" test "$(json_number "$work/run_faults/stats.json" uninformative_frames)" -eq 10
check "stats: losses counted" test "$(json_number "$work/run_faults/stats.json" lost)" -ge 1
check "stats: per-frame events" grep -q '"event": "uninformative"' "$work/run_faults/stats.json"
# (run numbers frames by their line in images.txt: the covered ones, 30-39, are 25-34.)
check "a line for the covered lens" grep -q "frame 25: uninformative frame" "$work/run_faults_err.txt"
check "no pose while covered" test "$(in_range 0.99 1.32 "$work/run_faults/trajectory.txt")" -eq 0
check "no pose in the other scene" test "$(in_range 1.66 1.82 "$work/run_faults/trajectory.txt")" -eq 0
check "summary line" grep -q "run: lost .* relocalized .* uninformative frames" "$work/run_faults.txt"
check "run without relocalization" "$cli" run --dataset "$work/room" --no-relocalization \
  --out "$work/run_plain" --no-mapping-thread >/dev/null 2>&1
check "no database without relocalization" test "$(json_number "$work/run_plain/stats.json" database_keyframes)" -eq 0

finish_checks
