#!/usr/bin/env bash
# The long run of docs/results.md: a rendered small_block sequence of 6000 frames (30 fps,
# 7.8 laps of the 128 m block, 200 s), run as `cubemap_slam run` runs it (mapping and loop
# closing threads), then the time per frame and the resident memory over the run drawn as
# docs/long_run.svg. Takes about 5 minutes on two cores (2 to render, 2 to run); FRAMES=N
# renders N frames instead and draws docs/long_run_N.svg.
#   [FRAMES=N] scripts/long_run.sh [WORK_FOLDER (default /tmp/cubemap_long_run)]
set -euo pipefail
cd "$(dirname "$0")/.."
work="${1:-/tmp/cubemap_long_run}"
frames="${FRAMES:-6000}"
plot=docs/long_run.svg
[ "$frames" = 6000 ] || plot="docs/long_run_$frames.svg"
cli=build/apps/cubemap_slam
[ -x "$cli" ] || { echo "long_run: build first (cmake --build build)"; exit 1; }
if [ ! -s "$work/sequence/images.txt" ]; then
  "$cli" synth --scenario small_block --frames "$frames" --supersampling 1 --out "$work/sequence"
fi
"$cli" run --dataset "$work/sequence" --out "$work/out" --write-every 1000 | tee "$work/run.txt"
stats="$work/out/stats.json"
# Per 100 frames: the median wall time per frame and the resident memory at the end.
grep -o '"index": [0-9]*.*"wall_ms": [0-9.]*, "cpu_ms": [0-9.]*, "rss_mb": [0-9.]*' "$stats" |
  sed 's/"index": \([0-9]*\).*"wall_ms": \([0-9.]*\).*"rss_mb": \([0-9.]*\)/\1 \2 \3/' \
  >"$work/frames.txt"
awk '{ bin = int($1 / 100); n[bin]++; w[bin, n[bin]] = $2; m[bin] = $3; if (bin > last) last = bin }
       END { for (b = 0; b <= last; b++) {
               k = n[b]; for (i = 1; i <= k; i++) v[i] = w[b, i];
               for (i = 2; i <= k; i++) { x = v[i]; j = i - 1; while (j >= 1 && v[j] > x) { v[j + 1] = v[j]; j-- } v[j + 1] = x }
               med = (k % 2) ? v[(k + 1) / 2] : (v[k / 2] + v[k / 2 + 1]) / 2;
               printf "%d %.3f %.1f\n", b * 100 + 50, med, m[b] } }' "$work/frames.txt" >"$work/curve.txt"
awk -v frames="$frames" '
  { x[NR] = $1; t[NR] = $2; r[NR] = $3; if ($2 > tmax) tmax = $2; if ($3 > rmax) rmax = $3 }
  END {
    W = 720; H = 300; L = 60; R = 60; T = 30; B = 40; pw = W - L - R; ph = H - T - B;
    tmax = 10 * int(tmax / 10 + 1.5); rmax = 100 * int(rmax / 100 + 1.5);
    printf "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" font-family=\"sans-serif\" font-size=\"12\">\n", W, H;
    printf "<rect width=\"%d\" height=\"%d\" fill=\"white\"/>\n", W, H;
    printf "<text x=\"%d\" y=\"18\">small_block, %d frames: median wall time per frame (per 100 frames) and resident memory</text>\n", L, frames;
    printf "<rect x=\"%d\" y=\"%d\" width=\"%d\" height=\"%d\" fill=\"none\" stroke=\"#888\"/>\n", L, T, pw, ph;
    for (i = 0; i <= 4; i++) {
      y = T + ph - ph * i / 4;
      printf "<line x1=\"%d\" y1=\"%.1f\" x2=\"%d\" y2=\"%.1f\" stroke=\"#eee\"/>\n", L, y, L + pw, y;
      printf "<text x=\"%d\" y=\"%.1f\" text-anchor=\"end\" fill=\"#1f5fbf\">%g</text>\n", L - 6, y + 4, tmax * i / 4;
      printf "<text x=\"%d\" y=\"%.1f\" fill=\"#c0392b\">%g</text>\n", L + pw + 6, y + 4, rmax * i / 4;
    }
    for (f = 0; f <= frames; f += 1000)
      printf "<text x=\"%.1f\" y=\"%d\" text-anchor=\"middle\">%d</text>\n", L + pw * f / frames, T + ph + 16, f;
    printf "<text x=\"%d\" y=\"%d\" text-anchor=\"middle\">frame</text>\n", L + pw / 2, H - 6;
    printf "<text x=\"14\" y=\"%d\" fill=\"#1f5fbf\" transform=\"rotate(-90 14 %d)\" text-anchor=\"middle\">ms per frame</text>\n", T + ph / 2, T + ph / 2;
    printf "<text x=\"%d\" y=\"%d\" fill=\"#c0392b\" transform=\"rotate(90 %d %d)\" text-anchor=\"middle\">resident MB</text>\n", W - 12, T + ph / 2, W - 12, T + ph / 2;
    printf "<polyline fill=\"none\" stroke=\"#1f5fbf\" stroke-width=\"1.5\" points=\"";
    for (i = 1; i <= NR; i++) printf "%.1f,%.1f ", L + pw * x[i] / frames, T + ph - ph * t[i] / tmax;
    printf "\"/>\n<polyline fill=\"none\" stroke=\"#c0392b\" stroke-width=\"1.5\" points=\"";
    for (i = 1; i <= NR; i++) printf "%.1f,%.1f ", L + pw * x[i] / frames, T + ph - ph * r[i] / rmax;
    printf "\"/>\n</svg>\n";
  }' "$work/curve.txt" >"$plot"
median_of() { sort -n | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }
# The map is built after the first lap (768 frames): the first thousand after it, the last.
first=$(awk '$1 >= 1000 && $1 < 2000 { print $2 }' "$work/frames.txt" | median_of)
last=$(awk -v f="$frames" '$1 >= f - 1000 { print $2 }' "$work/frames.txt" | median_of)
echo "long_run: median ms per frame, frames 1000-2000: $first; last 1000: $last" \
  "(ratio $(awk -v a="$first" -v b="$last" 'BEGIN { printf "%.3f", b / a }'))"
# Local mapping's time per keyframe, by the frame that became the keyframe (both lists are
# in insertion order).
grep -o '"index": [0-9]*, [^}]*"keyframe": true' "$stats" | sed 's/"index": \([0-9]*\).*/\1/' \
  >"$work/keyframe_frames.txt"
grep -o '"mapping_keyframe_ms": \[[^]]*\]' "$stats" | sed 's/.*\[//; s/\]//' | tr ',' '\n' |
  tr -d ' ' | grep . | paste "$work/keyframe_frames.txt" - >"$work/keyframe_ms.txt"
kf_first=$(awk '$1 >= 1000 && $1 < 2000 { print $2 }' "$work/keyframe_ms.txt" | median_of)
kf_last=$(awk -v f="$frames" '$1 >= f - 1000 { print $2 }' "$work/keyframe_ms.txt" | median_of)
echo "long_run: median local mapping ms per keyframe, frames 1000-2000: $kf_first; last 1000: $kf_last"
echo "long_run: $(grep -o '"keyframes": [0-9]*' "$stats" | head -n 1), $(grep -o '"map_points": [0-9]*' "$stats" | head -n 1), $(grep -o '"peak_rss_mb": [0-9.]*' "$stats")"
echo "long_run: wrote $plot"
