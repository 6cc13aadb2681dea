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
# is_number A: A is a finite decimal number (not empty, no text, no nan or inf).
is_number() { [[ "$1" =~ ^[-+]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][-+]?[0-9]+)?$ ]]; }
# numbers A B: both are numbers; otherwise prints both values (a missing key, file or value
# shows as empty) and fails.
numbers() {
  is_number "$1" && is_number "$2" && return 0
  echo "  not a number: '$1' or '$2'" >&2
  return 1
}
# at_least A B / at_most A B: numbers compared (awk, so decimals work); fails where either is
# not a number.
at_least() { numbers "$1" "$2" && awk -v a="$1" -v b="$2" 'BEGIN { exit !(a + 0 >= b + 0) }'; }
at_most() { numbers "$1" "$2" && awk -v a="$1" -v b="$2" 'BEGIN { exit !(a + 0 <= b + 0) }'; }
# same_text A B: A and B are equal and not empty (two commands that both found nothing do not
# agree).
same_text() {
  [ -n "$1" ] && [ "$1" = "$2" ] && return 0
  echo "  differ or empty: '$1' and '$2'" >&2
  return 1
}
# poses FILE: the poses of a TUM trajectory (lines that are no comment).
poses() { grep -vc '^#' "$1"; }
