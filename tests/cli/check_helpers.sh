# Shared by the CLI test scripts: set `cli` and `work`, source this, call check / expect_error,
# then finish_checks.
failures=0; passed=0
# check NAME COMMAND...: the command succeeds.
check() {
  local name="$1"; shift
  if "$@"; then passed=$((passed + 1)); else echo "FAILED: $name"; failures=$((failures + 1)); fi
}
# expect_error NAME PATTERN ARGS...: cubemap_slam ARGS exits non-zero with exactly one error
# line, matching PATTERN (progress lines may come before it).
expect_error() {
  local name="$1" pattern="$2"; shift 2
  "$cli" "$@" >"$work/out.txt" 2>"$work/err.txt"; local rc=$?
  local lines; lines=$(grep -c "error:" "$work/err.txt")
  if [ "$rc" -ne 0 ] && [ "$lines" -eq 1 ] && grep "error:" "$work/err.txt" | grep -q -- "$pattern"; then
    passed=$((passed + 1))
  else
    echo "FAILED: $name (exit $rc, $lines error lines): $(cat "$work/err.txt")"
    failures=$((failures + 1))
  fi
}
finish_checks() {
  echo "$passed passed, $failures failed"
  [ "$failures" -eq 0 ]
}
# json_number FILE KEY: the first value of "KEY": in FILE.
json_number() {
  sed -n "s/.*\"$2\": *\([-0-9.eE+]*\).*/\1/p" "$1" | head -n 1
}
# at_least A B / at_most A B: numbers compared (awk, so decimals work).
at_least() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a >= b) }'; }
at_most() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a <= b) }'; }
# poses FILE: the poses of a TUM trajectory (lines that are no comment).
poses() { grep -vc '^#' "$1"; }
