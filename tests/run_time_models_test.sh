#!/usr/bin/env bash
# Every model file flies, on equations compiled when the command runs: an edited copy of the copter
# and the hexacopter fly level-square; the cache (ttgen cache) survives two builders at once, a
# missing or failing compiler and an interruption with nothing half-built left in it.
#
#   bash tests/run_time_models_test.sh <path-to-ttgen> <source-dir>
source "$(dirname "$0")/shell_harness.sh" "$@"
json_key() { tail -n 1 | python3 -c "import json, sys; print(json.load(sys.stdin)['$1'])"; }
entries() { ls "$1/ttgen" 2>/dev/null | grep -c '\.so$'; }
builds() { ls -A "$1/ttgen" 2>/dev/null | grep -c '^\.ttgen-'; }
MODEL=$SRC/models/twist_tilt.yaml

# Two processes building the same entry at once both succeed; one entry, no build folder left.
export XDG_CACHE_HOME=$WORK/race
"$TTGEN" cache build --model "$MODEL" --variant spherical --rules thesis > "$WORK/a" 2>&1 &
a=$!
"$TTGEN" cache build --model "$MODEL" --variant spherical --rules thesis > "$WORK/b" 2>&1 &
b=$!
wait $a && wait $b && ok "two builders at once both succeed" || fail "two builders: $(cat "$WORK/a" "$WORK/b")"
[ "$(entries "$WORK/race")" = 1 ] && [ "$(builds "$WORK/race")" = 0 ] && ok "one entry, no build folder" ||
  fail "the cache holds $(ls -A "$WORK/race/ttgen")"
"$TTGEN" cache build --model "$MODEL" --variant spherical --rules thesis | grep -q '^cached ' &&
  ok "the third build is a cache hit" || fail "the third build compiled again"
"$TTGEN" cache list | grep -q "twist_tilt.yaml variant spherical, rules thesis" && ok "cache list names the entry" ||
  fail "cache list: $("$TTGEN" cache list)"
"$TTGEN" cache clear | grep -q "removed 1 entry" && [ "$(entries "$WORK/race")" = 0 ] && ok "cache clear empties it" ||
  fail "cache clear left $(ls -A "$WORK/race/ttgen")"

# A missing compiler, a failing one: an error naming it (with the compiler's first lines), exit 2,
# nothing in the cache.
export XDG_CACHE_HOME=$WORK/broken
CXX=/nonexistent/c++ "$TTGEN" cache build --model "$MODEL" --variant spherical > /dev/null 2> "$WORK/err"
code=$?
[ $code -eq 2 ] && grep -q "ttgen: error: cannot run the C++ compiler '/nonexistent/c++'" "$WORK/err" &&
  ok "a missing compiler: exit 2, named" || fail "a missing compiler: exit $code, $(cat "$WORK/err")"
cat > "$WORK/failing-c++" <<'SH'
#!/bin/sh
[ "$1" = --version ] && { echo "failing-c++ 1.0"; exit 0; }
echo "failing-c++: fatal error: the disk is full" >&2
exit 1
SH
chmod +x "$WORK/failing-c++"
CXX=$WORK/failing-c++ "$TTGEN" cache build --model "$MODEL" --variant spherical > /dev/null 2> "$WORK/err"
code=$?
[ $code -eq 2 ] && grep -q "exited with status 1" "$WORK/err" && grep -q "the disk is full" "$WORK/err" &&
  ok "a failing compiler: exit 2, its output shown" || fail "a failing compiler: exit $code, $(cat "$WORK/err")"
[ "$(entries "$WORK/broken")" = 0 ] && [ "$(builds "$WORK/broken")" = 0 ] && ok "nothing half-built stays" ||
  fail "the cache holds $(ls -A "$WORK/broken/ttgen")"

# A cache folder that cannot be made: named, exit 2.
touch "$WORK/a-file"
XDG_CACHE_HOME=$WORK/a-file "$TTGEN" cache build --model "$MODEL" --variant spherical > /dev/null 2> "$WORK/err"
code=$?
[ $code -eq 2 ] && grep -q "ttgen: error: cannot create the cache folder $WORK/a-file/ttgen" "$WORK/err" &&
  ok "an impossible cache folder: exit 2, named" || fail "an impossible cache folder: exit $code, $(cat "$WORK/err")"

# Interrupted while it derives and compiles (once its build folder exists: a background job of a
# script starts with SIGINT ignored, until ttgen installs its handler): exit 130, nothing half-built.
"$TTGEN" cache build --model "$SRC/models/hexa_twist_tilt.yaml" --variant full > /dev/null 2>&1 &
pid=$!
for _ in $(seq 600); do [ "$(builds "$WORK/broken")" = 0 ] || break; sleep 0.1; done
kill -INT $pid
wait $pid
code=$?
[ $code -eq 130 ] && [ "$(entries "$WORK/broken")" = 0 ] && [ "$(builds "$WORK/broken")" = 0 ] &&
  ok "interrupted: exit 130, nothing half-built" || fail "interrupted: exit $code, $(ls -A "$WORK/broken/ttgen")"
unset XDG_CACHE_HOME CXX  # the suite's cache from here (ctest sets it)
[ -n "${SUITE_CACHE:-}" ] && export XDG_CACHE_HOME=$SUITE_CACHE

# The committed copter and an edited copy (propellers 50 % heavier, longer arms) fly the free
# copter's level square with no rebuild; their errors differ.
fly() {  # $1 model, $2 out
  "$TTGEN" simulate --model "$1" --variant full --experiment level-square --controller hierarchical --reference full \
    --controller-rules thesis-ch3 --controller-params cad --out "$2" 2> "$WORK/fly_err"
}
sed -e 's/m_P: 0.049/m_P: 0.0735/' -e 's/l_S: 0.41477/l_S: 0.45/' "$MODEL" > "$WORK/edited.yaml"
cmp -s "$MODEL" "$WORK/edited.yaml" && fail "the edit changed nothing"
fly "$MODEL" "$WORK/committed" > "$WORK/committed.out" || fail "the committed copter: $(cat "$WORK/fly_err")"
fly "$WORK/edited.yaml" "$WORK/edited" > "$WORK/edited.out" || fail "the edited copy: $(cat "$WORK/fly_err")"
c=$(json_key max_position_error_m < "$WORK/committed.out")
e=$(json_key max_position_error_m < "$WORK/edited.out")
python3 -c "import sys; c, e = $c, $e; sys.exit(0 if e < 0.02 and abs(c - e) > 1e-4 else 1)" &&
  ok "the edited copy flies within 2 cm, its own error ($e m against $c m)" ||
  fail "the edited copy: $e m against the committed $c m"

# The hexacopter (6 arms at 60 deg) flies it too: bounded, within 2 cm and 0.5 deg.
fly "$SRC/models/hexa_twist_tilt.yaml" "$WORK/hexa" > "$WORK/hexa.out" || fail "the hexa: $(cat "$WORK/fly_err")"
arms=$(json_key arms < "$WORK/hexa.out")
p=$(json_key max_position_error_m < "$WORK/hexa.out")
a=$(json_key max_attitude_error_deg < "$WORK/hexa.out")
python3 -c "import sys; sys.exit(0 if $arms == 6 and $p < 0.02 and $a < 0.5 else 1)" &&
  ok "the hexa flies level-square ($p m, $a deg)" || fail "the hexa: $arms arms, $p m, $a deg"

# The hexacopter loses arm 1's propeller at 20 s and flies on five: bounded, within 10 cm and 3 deg
# (measured 9.9 cm, 1.87 deg), and back within 1 cm (after 6.3 s). Nominal model, perfect sensing.
"$TTGEN" simulate --model "$SRC/models/hexa_twist_tilt.yaml" --variant full --experiment rotor-failure \
  --controller hierarchical --reference full --out "$WORK/failure" > "$WORK/failure.out" \
  2> "$WORK/fly_err" || fail "the rotor failure: $(cat "$WORK/fly_err")"
p=$(json_key max_position_error_m < "$WORK/failure.out")
a=$(json_key max_attitude_error_deg < "$WORK/failure.out")
r=$(json_key recovery_s < "$WORK/failure.out")
python3 -c "import sys; sys.exit(0 if $p < 0.1 and $a < 3 and $r is not None else 1)" 2>/dev/null &&
  ok "the hexa flies on after a rotor failure ($p m, $a deg, back within 1 cm after $r s)" ||
  fail "the rotor failure: $p m, $a deg, recovery $r"

finish
