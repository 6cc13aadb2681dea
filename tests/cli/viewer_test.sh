#!/usr/bin/env bash
# `run --viewer` for real under Xvfb: the window shows the cube cross with features and the
# map from above (a screenshot of Xvfb's screen, checked for both), q quits the run as Ctrl-C
# does (outputs written), and without a display the run says so in one line and goes on.
set -u
cli="$1"; work="$2"; checker="$3"
rm -rf "$work"; mkdir -p "$work/fb"
source "$(dirname "$0")/check_helpers.sh"

check "synth" "$cli" synth --scenario room --frames 400 --fps 20 --supersampling 1 \
  --out "$work/room" >/dev/null 2>&1
env -u DISPLAY "$cli" run --dataset "$work/room" --frames 0:20 --out "$work/nodisplay" --viewer \
  --no-report >"$work/nodisplay.txt" 2>"$work/nodisplay_err.txt"
check "no display: the run goes on" test -s "$work/nodisplay/trajectory.txt"
check "no display: one line says so" test "$(grep -c 'no display' "$work/nodisplay_err.txt")" = 1

if ! command -v xvfb-run >/dev/null; then
  echo "FAILED: no xvfb-run (apt-get install xvfb)"
  failures=$((failures + 1))
else
  # Inside Xvfb: the run with its window; after a while, the screen is copied and q pressed.
  xvfb-run -a -s "-screen 0 1600x800x24 -fbdir $work/fb" bash -c "
    '$cli' run --dataset '$work/room' --out '$work/viewer' --viewer --no-report \
      >'$work/viewer.txt' 2>'$work/viewer_err.txt' &
    pid=\$!
    # stats.json appears after 100 frames (--write-every): the map has grown by then.
    for i in \$(seq 1 240); do
      [ -s '$work/viewer/stats.json' ] && break
      sleep 0.5
    done
    sleep 1
    cp '$work/fb/Xvfb_screen0' '$work/screen.xwd'
    if command -v xdotool >/dev/null; then
      xdotool search --name cubemap_slam windowactivate --sync key q 2>/dev/null || xdotool key q
    else
      kill -INT \$pid
    fi
    wait \$pid
    echo \$? >'$work/viewer_rc.txt'"
  check "the run under the viewer ended well" test "$(cat "$work/viewer_rc.txt")" = 0
  if command -v xdotool >/dev/null; then
    check "q quits before the end" grep -q "interrupted; writing what was done" "$work/viewer_err.txt"
  fi
  check "outputs written after quitting" test -s "$work/viewer/trajectory.txt"
  check "the viewer's cost is reported" grep -q "run: viewer: [0-9.]* ms per frame" "$work/viewer.txt"
  cost=$(sed -n 's/run: viewer: \([0-9.]*\) ms per frame.*/\1/p' "$work/viewer.txt")
  check "the tracking thread spends at most 1 ms per frame on it ($cost ms)" at_most "${cost:-9}" 1
  # The cross: its seams alone are about 4 500 coloured pixels, the features' circles far more.
  printf 'cross 0 0 860 660 30000\ntop_view 880 0 640 660 500\n' >"$work/layout.txt"
  check "the window shows the cross with features and the map" "$checker" "$work/screen.xwd" \
    "$work/layout.txt" 500 "$work/viewer.png"
fi
finish_checks
