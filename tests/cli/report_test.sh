#!/usr/bin/env bash
# `cubemap_slam report` and the report.html `run` writes, opened in a real browser: headless
# Chromium loads the page offline, its script reports no error, and a screenshot shows every
# chart drawn and the 3D view rendered.
set -u
cli="$1"; work="$2"; checker="$3"
rm -rf "$work"; mkdir -p "$work"
source "$(dirname "$0")/check_helpers.sh"
browser=$(command -v chromium || command -v chromium-browser || true)

check "synth" "$cli" synth --scenario room --frames 90 --fps 15 --supersampling 1 \
  --out "$work/room" >/dev/null 2>&1
check "run writes the report" "$cli" run --dataset "$work/room" --out "$work/out" >"$work/run.txt" 2>&1
check "report.html is there" test -s "$work/out/report.html"
check "the run says so" grep -q "report.html" "$work/run.txt"
check "the ground truth is kept for it" test -s "$work/out/groundtruth.txt"
check "report rewrites it" "$cli" report "$work/out" --out "$work/page.html" --layout >"$work/layout.txt"
sed -i '1d' "$work/layout.txt"  # the "wrote" line
check "seven panels" test "$(wc -l <"$work/layout.txt")" = 7
check "self-contained: no external script or style" \
  bash -c "! grep -Eq '<script[^>]+src=|<link[^>]+href=|https?://[^\"]*\\.js' '$work/page.html'"
check "Chart.js and three.js inlined" grep -q "Chart.js v3" "$work/page.html"
check "per-keyframe mapping times in stats.json" grep -q '"mapping_keyframe_ms": \[[0-9]' \
  "$work/out/stats.json"
expect_error "not a run folder" "stats.json: cannot open the file" report "$work/room"

if [ -z "$browser" ]; then
  echo "FAILED: no chromium to open the page in (apt-get install chromium)"
  failures=$((failures + 1))
else
  flags=(--headless --no-sandbox --disable-gpu --enable-unsafe-swiftshader --use-gl=angle
         --use-angle=swiftshader --hide-scrollbars --window-size=1360,1800
         --virtual-time-budget=15000 --user-data-dir="$work/profile")
  "$browser" "${flags[@]}" --enable-logging=stderr --dump-dom "file://$work/page.html" \
    >"$work/dom.html" 2>"$work/browser.txt"
  check "the page's script ran to the end" grep -q 'data-status="drawn"' "$work/dom.html"
  check "no console error" bash -c "! grep -Eq 'Uncaught|CONSOLE.*[Ee]rror' '$work/browser.txt'"
  "$browser" "${flags[@]}" --screenshot="$work/report.png" "file://$work/page.html" \
    >/dev/null 2>&1
  check "a screenshot" test -s "$work/report.png"
  check "every chart drawn, the 3D view rendered" "$checker" "$work/report.png" \
    "$work/layout.txt" 600
fi
finish_checks
