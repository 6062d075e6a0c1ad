#!/usr/bin/env bash
# An interrupted command leaves --out as it was: SIGINT (Ctrl-C) and SIGTERM during compare
# remove its staging folder and the --out it created, and end it with exit code 130 and 143.
#
#   bash tests/interrupt_test.sh <path-to-ttgen> <source-dir>
source "$(dirname "$0")/shell_harness.sh" "$@"
# The spherical comparison takes about 30 s; the signal comes after 2 s, in its computation.
run_and_signal() {  # $1: signal, $2: --out
  "$TTGEN" compare --model "$SRC/models/twist_tilt.yaml" --variant spherical --trajectory thesis --out "$2" \
    > /dev/null 2> "$WORK/stderr" &
  local pid=$!
  sleep 2
  kill -"$1" $pid
  wait $pid
}

mkdir "$WORK/out"
echo "an earlier run" > "$WORK/out/keep.txt"
run_and_signal INT "$WORK/out"
code=$?
[ $code -eq 130 ] && ok "SIGINT: exit 130" || fail "SIGINT: exit $code"
[ "$(ls -A "$WORK/out")" = "keep.txt" ] && [ "$(cat "$WORK/out/keep.txt")" = "an earlier run" ] &&
  ok "SIGINT: --out as it was" || fail "SIGINT left: $(ls -A "$WORK/out")"

run_and_signal TERM "$WORK/created"
code=$?
[ $code -eq 143 ] && ok "SIGTERM: exit 143" || fail "SIGTERM: exit $code"
[ ! -e "$WORK/created" ] && ok "SIGTERM: the --out it created is gone" || fail "SIGTERM left: $(ls -A "$WORK/created")"

finish
