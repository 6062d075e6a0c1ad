#!/usr/bin/env bash
# The command-line contract other tools rely on (README): eval's JSON keys and shapes, the derive
# summary's check lines, the last-line JSON of simulate and compare.
# usage: cli_contract_test.sh TTGEN SOURCE_DIR
set -uo pipefail
ttgen=$1
src=$2
cd "$src"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
passed=0 failed=0
check() {  # name, command producing text on stdout, python assertion over `out` (last line) / `text`
  local name=$1 cmd=$2 assertion=$3
  if text=$(eval "$cmd" 2>"$tmp/err") &&
     TEXT="$text" python3 -c "
import json, os
text = os.environ['TEXT']
lines = [l for l in text.splitlines() if l.strip()]
out = json.loads(lines[-1]) if lines and lines[-1].startswith('{') else None
$assertion" 2>"$tmp/py"; then
    echo "ok $name"; passed=$((passed + 1))
  else
    echo "FAIL $name: $(tail -3 "$tmp/err" "$tmp/py")"; failed=$((failed + 1))
  fi
}

check eval_quarter "$ttgen eval --variant quarter --rules thesis-ch3 --params ideal --q 0.1,0.2,0.3 --qd 0.5,-0.5,300" '
assert out["coordinates"] == ["alpha1", "beta1", "gamma1"]
assert len(out["M"]) == 3 and all(len(r) == 3 for r in out["M"]) and len(out["C"]) == 3
for k in ("Cqd", "f", "d", "g"): assert len(out[k]) == 3, k
assert out["M"][2][2] == 0.000519918          # I_P^z (eq. 3.54)
assert out["f"] == [0, 0, 0]                   # the thrust line meets all three axes'
check eval_full "$ttgen eval --variant full --rules thesis --params cad --q $(seq -s, 1 18 | sed 's/[0-9]*/0.1/g') --qd $(seq -s, 1 18 | sed 's/[0-9]*/0.2/g')" '
assert len(out["coordinates"]) == 18 and out["coordinates"][:3] == ["x", "y", "z"]
assert len(out["M"]) == 18 and len(out["g"]) == 18'
check derive_summary "$ttgen derive --variant quarter --rules thesis-ch3 --params ideal --out $tmp" '
for needle in ("coordinates", "M positive definite", "Mdot - 2C skew-symmetric", "mass_matrix", "coriolis_times_qd", "time"):
    assert needle in text, needle'
check simulate_json "$ttgen simulate --model models/twist_tilt.yaml --variant quarter --experiment step-tilt --controller mimo --out $tmp/sim" '
for k in ("max_beta_dev_during_alpha_deg", "max_alpha_dev_during_beta_deg", "rms_error", "peak_torque", "saturated_s", "bounded"):
    assert k in out, k
assert out["bounded"] is True'
check compare_json "$ttgen compare --model models/twist_tilt.yaml --variant quarter --trajectory thesis --out $tmp/cmp --no-plots" '
for model in ("exact-ideal", "thesis", "spin-dominant-propeller", "gyro-dominant-coupling", "symmetric-shaft", "drop-propeller-translation", "averaged-rotor"):
    assert len(out["rms_error"][model]) == 3 and len(out["max_error"][model]) == 3, model
assert max(out["rms_error"]["exact-cad"]) < 1e-9'
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
