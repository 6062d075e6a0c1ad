#!/usr/bin/env bash
# Any model file, any parameter change, no rebuild (README "After a parameter change"):
#  - simulate follows the file it is given: a copy with m_P x 10 and l_S = 0.6 gives the beta
#    deviation a regenerate + rebuild gave (12.75 deg), the committed model still 8.27 deg;
#  - the double pendulum goes from derive to checks and a CSV compare without touching code;
#  - what does not apply is refused with exit 2 and a message naming the reason.
# usage: model_files_test.sh TTGEN SOURCE_DIR
set -uo pipefail
ttgen=$1
src=$2
cd "$src"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
passed=0 failed=0
ok() { echo "ok $1"; passed=$((passed + 1)); }
fail() { echo "FAIL $1: $2"; failed=$((failed + 1)); }

# The last-line JSON's key, or nothing.
json_key() { tail -1 | python3 -c "import json, sys; print(json.loads(sys.stdin.read())[sys.argv[1]])" "$1" 2>/dev/null; }
near() { python3 -c "import sys; sys.exit(0 if abs(float(sys.argv[1]) - float(sys.argv[2])) <= float(sys.argv[3]) else 1)" "$@" 2>/dev/null; }

# 1. A parameter change reaches simulate with no rebuild.
sed 's/^    m_P: 0.049$/    m_P: 0.49/; s/^    l_S: 0.41477$/    l_S: 0.6/' models/twist_tilt.yaml > "$tmp/heavy.yaml"
if [ "$(diff models/twist_tilt.yaml "$tmp/heavy.yaml" | grep -c '^>')" != 2 ]; then
  fail heavy_copy "the sed did not change m_P and l_S"
fi
dev=$("$ttgen" simulate --model "$tmp/heavy.yaml" --experiment square --controller siso --out "$tmp/heavy" | json_key max_beta_dev_during_alpha_deg)
if near "$dev" 12.7469 0.001; then ok "simulate_follows_the_file ($dev deg)"; else fail simulate_follows_the_file "beta deviation '$dev', expected 12.7469 deg"; fi
dev=$("$ttgen" simulate --experiment square --controller siso --out "$tmp/committed" | json_key max_beta_dev_during_alpha_deg)
if near "$dev" 8.2708 0.001; then ok "committed_model ($dev deg)"; else fail committed_model "beta deviation '$dev', expected 8.2708 deg"; fi
# A structural change (a structural zero of the plant's set becomes nonzero) is handled: derived anew.
sed 's/^    I_B_xy: 0$/    I_B_xy: 0.001/' models/twist_tilt.yaml > "$tmp/structural.yaml"
if "$ttgen" simulate --model "$tmp/structural.yaml" --experiment step-tilt --controller mimo --out "$tmp/s" > "$tmp/s.txt"; then
  ok structural_change_handled
else
  fail structural_change_handled "$(tail -2 "$tmp/s.txt")"
fi
# The controller's parameter set is its own: the plant's set as the controller's model changes the result.
a=$("$ttgen" simulate --experiment square --controller mimo --out "$tmp/a" | json_key max_beta_dev_during_alpha_deg)
b=$("$ttgen" simulate --experiment square --controller mimo --controller-params cad --out "$tmp/b" | json_key max_beta_dev_during_alpha_deg)
if [ -n "$a" ] && [ -n "$b" ] && [ "$a" != "$b" ]; then ok "controller_params ($a vs $b deg)"; else fail controller_params "'$a' and '$b'"; fi

# 2. The double pendulum end to end.
pend=models/double_pendulum.yaml
if "$ttgen" derive --model $pend --out "$tmp" > "$tmp/d.txt" && grep -q "coordinates  q1 q2" "$tmp/d.txt" &&
   [ -f "$tmp/double_pendulum_two_links_exact_rods.hpp" ]; then ok pendulum_derive; else fail pendulum_derive "$(tail -3 "$tmp/d.txt")"; fi
rows=$("$ttgen" checks --model $pend | grep -c '^| [a-z_]* | exact |')
if [ "$rows" = 2 ]; then ok "pendulum_checks (2 variants, exact only)"; else fail pendulum_checks "$rows rows"; fi
rows=$("$ttgen" checks --variant quarter --rules exact --rules thesis | grep -c '^| quarter |')
if [ "$rows" = 2 ]; then ok checks_filters; else fail checks_filters "$rows rows"; fi
python3 - "$tmp/swing.csv" <<'PY'
import math, sys
rows = ["t,q_q1,q_q2,qd_q1,qd_q2,qdd_q1,qdd_q2"]
for k in range(501):
    t, w1, w2 = k * 2e-3, math.pi, 1.6 * math.pi
    rows.append(",".join(repr(v) for v in [t, 0.8 * math.sin(w1 * t), 0.5 * math.sin(w2 * t), 0.8 * w1 * math.cos(w1 * t),
                                           0.5 * w2 * math.cos(w2 * t), -0.8 * w1 * w1 * math.sin(w1 * t), -0.5 * w2 * w2 * math.sin(w2 * t)]))
open(sys.argv[1], "w").write("\n".join(rows) + "\n")
PY
out=$("$ttgen" compare --model $pend --trajectory "$tmp/swing.csv" --measured-params offset --predicted-params rods --no-plots --out "$tmp/cmp" | tail -1)
if OUT="$out" python3 -c "
import json, os
j = json.loads(os.environ['OUT'])
assert j['reference'] == 'mujoco-offset', j['reference']
assert sorted(j['rms_error']) == ['exact-offset', 'exact-rods'], sorted(j['rms_error'])
assert max(j['max_error']['exact-offset']) < 1e-13    # the zero reference (measured 3.6e-15)
assert j['rms_error']['exact-rods'][0] > 1e-2          # the first link's CoM offset matters
"; then ok pendulum_compare_csv; else fail pendulum_compare_csv "$out"; fi

# 3. Refused with exit 2 and the reason.
refused() {  # name, expected message part, command...
  local name=$1 part=$2; shift 2
  "$@" > "$tmp/out" 2> "$tmp/err"
  local rc=$?
  if [ $rc = 2 ] && grep -q "^ttgen: error: .*$part" "$tmp/err"; then ok "$name"; else fail "$name" "exit $rc: $(cat "$tmp/err")"; fi
}
refused thesis_trajectory_needs_the_copter "no thesis motion for coordinate 'q1'" \
  "$ttgen" compare --model $pend --measured-params offset --predicted-params rods --out "$tmp/c2"
refused rule_without_propeller "does not apply" "$ttgen" derive --model $pend --rules thesis --out "$tmp"
refused simulate_needs_one_arm "need one arm" "$ttgen" simulate --model $pend --params rods --controller-params rods --experiment square --controller siso --out "$tmp/p"
if scripts/regenerate --model $tmp/heavy.yaml --out "$tmp" 2> "$tmp/err"; then fail regenerate_unknown_model "exit 0"
elif grep -q "lists no target" "$tmp/err"; then ok regenerate_unknown_model; else fail regenerate_unknown_model "$(cat "$tmp/err")"; fi

# 4. Output is all-or-nothing and leaves no stale file of the same command behind.
mkdir -p "$tmp/o"
touch "$tmp/o/torques_exact-ideal.png" "$tmp/o/plots.gp" "$tmp/o/mine.txt"
"$ttgen" compare --model $pend --trajectory "$tmp/swing.csv" --measured-params offset --predicted-params rods --no-plots --out "$tmp/o" > /dev/null
if [ ! -e "$tmp/o/torques_exact-ideal.png" ] && [ ! -e "$tmp/o/plots.gp" ] && [ -e "$tmp/o/mine.txt" ] && [ -e "$tmp/o/errors.csv" ] &&
   [ -z "$(ls -A "$tmp/o" | grep '^\.ttgen-')" ]; then ok compare_replaces_its_own_files; else fail compare_replaces_its_own_files "$(ls -A "$tmp/o")"; fi
echo "not a directory" > "$tmp/file"
refused out_is_a_file "is not a directory" "$ttgen" simulate --experiment square --controller siso --out "$tmp/file"
if [ "$(cat "$tmp/file")" = "not a directory" ]; then ok out_file_untouched; else fail out_file_untouched "changed"; fi
# A trajectory of another model is refused before anything is written: no directory appears.
refused failed_compare_writes_nothing "is not expected" "$ttgen" compare --variant quarter --trajectory "$tmp/swing.csv" --out "$tmp/none"
if [ ! -e "$tmp/none" ]; then ok failed_compare_left_no_directory; else fail failed_compare_left_no_directory "$(ls -A "$tmp/none")"; fi

echo "$passed passed, $failed failed"
[ "$failed" = 0 ]
