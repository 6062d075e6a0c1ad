#!/usr/bin/env bash
# A deep tree as a user brings it: a 30-link spatial chain from scripts/chain-model derives with
# its progress on stderr and nothing but the summary on stdout; a memory limit it passes stops it
# with an error naming the stage, exit code 3 and no output; a bad limit is bad input.
#
#   bash tests/deep_tree_test.sh <path-to-ttgen> <source-dir>
source "$(dirname "$0")/shell_harness.sh" "$@"

python3 "$SRC/scripts/chain-model" 30 --out "$WORK/chain30.yaml" || { echo "FAIL setup: chain-model"; exit 1; }
mkdir "$WORK/out" "$WORK/limited"

# Progress: reported from the start (--progress-after 0), as plain lines on a pipe.
"$TTGEN" derive --model "$WORK/chain30.yaml" --out "$WORK/out" --progress-after 0 > "$WORK/stdout" 2> "$WORK/stderr"
code=$?
[ $code -eq 0 ] && ok "chain30 derives" || fail "chain30 derives: exit $code"
grep -q "^ttgen: [0-9]* s, Coriolis matrix" "$WORK/stderr" && ok "progress names the stage" || fail "no stage on stderr: $(head -3 "$WORK/stderr")"
grep -q "body [0-9]* of 30" "$WORK/stderr" && ok "progress counts the bodies" || fail "no 'body k of 30' on stderr"
grep -q "ttgen: [0-9]* s" "$WORK/stdout" && fail "progress on stdout" || ok "stdout carries only the summary"
grep -q "skew-symmetric     yes" "$WORK/stdout" && ok "checks pass" || fail "checks: $(grep skew "$WORK/stdout")"
# Without --progress-after a short derivation says nothing on stderr (the pendulum: short even
# under the sanitizers).
"$TTGEN" derive --model "$SRC/models/double_pendulum.yaml" --out "$WORK/out" > /dev/null 2> "$WORK/stderr2"
[ ! -s "$WORK/stderr2" ] && ok "silent under 2 s" || fail "stderr not empty: $(head -2 "$WORK/stderr2")"

# The memory limit: measured 46 MiB at the first stage past 40 MiB; 20 MiB is passed early.
"$TTGEN" derive --model "$WORK/chain30.yaml" --out "$WORK/limited" --max-memory 20M > "$WORK/stdout3" 2> "$WORK/stderr3"
code=$?
[ $code -eq 3 ] && ok "memory limit: exit 3" || fail "memory limit: exit $code"
grep -q "^ttgen: error: memory use .* passed the limit of 20 MiB (--max-memory) while deriving, at " "$WORK/stderr3" &&
  ok "memory limit: the error names the limit and the stage" || fail "memory limit message: $(cat "$WORK/stderr3")"
[ -z "$(ls -A "$WORK/limited")" ] && ok "memory limit: nothing written" || fail "memory limit left: $(ls -A "$WORK/limited")"
[ ! -s "$WORK/stdout3" ] && ok "memory limit: nothing on stdout" || fail "memory limit printed on stdout"

"$TTGEN" derive --model "$WORK/chain30.yaml" --out "$WORK/limited" --max-memory 12X > /dev/null 2> "$WORK/stderr4"
code=$?
[ $code -eq 2 ] && grep -q "^ttgen: error: --max-memory: '12X' is not a size" "$WORK/stderr4" &&
  ok "bad --max-memory is bad input" || fail "bad --max-memory: exit $code, $(cat "$WORK/stderr4")"

finish
