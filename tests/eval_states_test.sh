#!/usr/bin/env bash
# ttgen eval --states: many states from one derivation. Each JSON line equals the single-state
# output of the same state; the CSV has one column per entry and one row per state; a missing
# column or a bad number is bad input with nothing on stdout.
#
#   bash tests/eval_states_test.sh <path-to-ttgen> <source-dir>
source "$(dirname "$0")/shell_harness.sh" "$@"
MODEL=$SRC/models/twist_tilt.yaml
flags=(--model "$MODEL" --variant quarter --params cad)

# Columns in another order than the model's, and columns eval ignores (t, qdd_*), as compare writes them.
cat > "$WORK/states.csv" <<'CSV'
t,qd_gamma1,q_alpha1,q_beta1,q_gamma1,qd_alpha1,qd_beta1,qdd_alpha1
0,300,0.1,0.2,0.3,0.4,0.5,9
0.1,-250,-0.7,1.1,2.0,-0.3,0.2,9
CSV
"$TTGEN" eval "${flags[@]}" --states "$WORK/states.csv" > "$WORK/batch.json" || fail "batch eval exits nonzero"
[ "$(wc -l < "$WORK/batch.json")" -eq 2 ] && ok "one JSON line a state" || fail "lines: $(wc -l < "$WORK/batch.json")"
"$TTGEN" eval "${flags[@]}" --q 0.1,0.2,0.3 --qd 0.4,0.5,300 > "$WORK/one.json"
"$TTGEN" eval "${flags[@]}" --q -0.7,1.1,2.0 --qd -0.3,0.2,-250 > "$WORK/two.json"
cat "$WORK/one.json" "$WORK/two.json" | cmp -s - "$WORK/batch.json" && ok "each line equals the single-state output" ||
  fail "batch differs from single states"

"$TTGEN" eval "${flags[@]}" --states "$WORK/states.csv" --format csv > "$WORK/batch.csv" || fail "csv eval exits nonzero"
header=$(head -1 "$WORK/batch.csv")
[ "$(echo "$header" | tr ',' '\n' | wc -l)" -eq $((9 + 9 + 3 * 4)) ] && ok "csv: 30 columns for 3 coordinates" || fail "csv header: $header"
echo "$header" | grep -q "^M_alpha1_alpha1,M_alpha1_beta1," && ok "csv columns named by coordinates" || fail "csv header: $header"
[ "$(wc -l < "$WORK/batch.csv")" -eq 3 ] && ok "csv: a row a state" || fail "csv rows: $(wc -l < "$WORK/batch.csv")"

printf 'q_alpha1,q_beta1,qd_alpha1,qd_beta1,qd_gamma1\n0,0,0,0,0\n' > "$WORK/missing.csv"
out=$("$TTGEN" eval "${flags[@]}" --states "$WORK/missing.csv" 2> "$WORK/err")
code=$?
[ $code -eq 2 ] && [ -z "$out" ] && grep -q "missing.csv: column 'q_gamma1' is missing" "$WORK/err" &&
  ok "a missing column is named" || fail "missing column: exit $code, $(cat "$WORK/err")"
printf 'q_alpha1,q_beta1,q_gamma1,qd_alpha1,qd_beta1,qd_gamma1\n0,0,0,0,0,0\n0,nan,0,0,0,0\n' > "$WORK/bad.csv"
out=$("$TTGEN" eval "${flags[@]}" --states "$WORK/bad.csv" 2> "$WORK/err")
code=$?
[ $code -eq 2 ] && [ -z "$out" ] && grep -q "bad.csv: column 'q_beta1', line 3: 'nan' is not a finite number" "$WORK/err" &&
  ok "a bad number is named by column and line" || fail "bad number: exit $code, $(cat "$WORK/err")"

finish
