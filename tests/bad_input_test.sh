#!/usr/bin/env bash
# Bad input gets a clear error, a nonzero exit code, and writes nothing.
#
#   bash tests/bad_input_test.sh <path-to-ttgen> <source-dir>
#
# Every case gets its own temp dir holding a modified copy of models/twist_tilt.yaml and an output
# dir with one sentinel file. ttgen runs with that output dir as its working directory (so a stray
# relative write would be seen too). For a bad input the case asserts: exit code nonzero (and not a
# crash by signal); stderr starts "ttgen: error:" and names the file (or the flag), the key path and
# what was expected; nothing on stdout; the output dir holds exactly the sentinel, unchanged.
# Two positive controls (derive and eval on the unmodified model) show the harness itself works.
# Prints "ok <case>" / "FAIL <case>: <why>" per case, then "N passed, M failed".

set -u

if [ $# -ne 2 ]; then
  echo "usage: $0 <path-to-ttgen> <source-dir>" >&2
  exit 2
fi
abspath() { (cd "$(dirname "$1")" && printf '%s/%s\n' "$(pwd)" "$(basename "$1")"); }
TTGEN=$(abspath "$1")
SRC=$(cd "$2" && pwd)
MODEL_SRC=$SRC/models/twist_tilt.yaml
if [ ! -x "$TTGEN" ]; then echo "FAIL setup: '$TTGEN' is not an executable"; echo "0 passed, 1 failed"; exit 1; fi
if [ ! -f "$MODEL_SRC" ]; then echo "FAIL setup: '$MODEL_SRC' not found"; echo "0 passed, 1 failed"; exit 1; fi

WORK=$(mktemp -d "${TMPDIR:-/tmp}/ttgen_bad_input.XXXXXX")
trap 'rm -rf "$WORK"' EXIT

passed=0
failed=0
ok() { echo "ok $1"; passed=$((passed + 1)); }
fail() { echo "FAIL $1: $2"; failed=$((failed + 1)); }

# --- per-case state --------------------------------------------------------------------------
CASE= CASE_DIR= OUT= MODEL= SENTINEL_SUM= RC= SETUP_ERR=
BASE_ARGS=(--variant quarter --rules exact --params ideal)

new_case() {
  CASE=$1
  CASE_DIR=$(mktemp -d "$WORK/case.XXXXXX")
  OUT=$CASE_DIR/out
  mkdir "$OUT"
  printf 'sentinel for %s\n' "$CASE" >"$OUT/sentinel.txt"
  SENTINEL_SUM=$(sha256sum <"$OUT/sentinel.txt")
  MODEL=$CASE_DIR/twist_tilt.yaml
  cp "$MODEL_SRC" "$MODEL"
  SETUP_ERR=
}

# replace OLD NEW: replaces the text OLD in the case's model copy; OLD must occur exactly once
# (so a change to the model file turns into a clear setup failure, not a silently weaker test).
replace() {
  local err
  if ! err=$(python3 - "$MODEL" "$1" "$2" 2>&1 <<'EOF'
import sys
path, old, new = sys.argv[1:4]
text = open(path).read()
n = text.count(old)
if n != 1:
    sys.exit("setup: expected exactly one occurrence of %r in the model, found %d" % (old, n))
open(path, "w").write(text.replace(old, new))
EOF
  ); then
    SETUP_ERR=${SETUP_ERR:-$err}
  fi
}

# append TEXT: appends TEXT to the model copy.
append() { printf '%s' "$1" >>"$MODEL"; }

run() {
  (cd "$OUT" && "$TTGEN" "$@") >"$CASE_DIR/stdout" 2>"$CASE_DIR/stderr"
  RC=$?
}

# The output dir must hold exactly sentinel.txt, unchanged. Prints the problem, if any.
out_dir_problem() {
  local listing
  listing=$(cd "$OUT" && ls -A)
  if [ "$listing" != "sentinel.txt" ]; then
    echo "output dir changed: holds [$(echo "$listing" | tr '\n' ' ' | sed 's/ $//')]"
  elif [ "$(sha256sum <"$OUT/sentinel.txt")" != "$SENTINEL_SUM" ]; then
    echo "sentinel file modified"
  fi
}

# expect_error NEEDLE...: the last run failed cleanly and its stderr contains every NEEDLE
# (fixed strings). A NEEDLE starting with "re:" is an extended regular expression instead.
expect_error() {
  local why=() stderr_text first n
  if [ -n "$SETUP_ERR" ]; then fail "$CASE" "$SETUP_ERR"; return; fi
  stderr_text=$(cat "$CASE_DIR/stderr")
  first=$(head -n 3 "$CASE_DIR/stderr" | tr '\n' ' ' | sed 's/ $//')
  if [ "$RC" -eq 0 ]; then why+=("exit code 0"); fi
  if [ "$RC" -ge 128 ]; then why+=("killed by signal (exit code $RC)"); fi
  if [ "$RC" -ne 0 ] && [ "$RC" -ne 2 ] && [ "$RC" -lt 128 ]; then why+=("exit code $RC, expected 2"); fi
  if ! grep -q '^ttgen: error: ' "$CASE_DIR/stderr"; then why+=("stderr has no 'ttgen: error: ' line"); fi
  for n in "$@"; do
    if [[ $n == re:* ]]; then
      grep -Eq -- "${n#re:}" "$CASE_DIR/stderr" || why+=("stderr does not match /${n#re:}/")
    else
      grep -Fq -- "$n" "$CASE_DIR/stderr" || why+=("stderr lacks '$n'")
    fi
  done
  if [ -s "$CASE_DIR/stdout" ]; then why+=("printed to stdout: $(head -c 200 "$CASE_DIR/stdout" | tr '\n' ' ')"); fi
  local p
  p=$(out_dir_problem)
  if [ -n "$p" ]; then why+=("$p"); fi
  if [ ${#why[@]} -eq 0 ]; then
    ok "$CASE"
  else
    fail "$CASE" "$(printf '%s; ' "${why[@]}")exit code $RC; stderr: ${first:-<empty>}"
  fi
}

derive_bad() { run derive --model "$MODEL" "$@" --out "$OUT"; }

# --- positive controls -----------------------------------------------------------------------
new_case control_derive
run derive --model "$MODEL" "${BASE_ARGS[@]}" --out "$OUT"
why=()
[ "$RC" -eq 0 ] || why+=("exit code $RC, stderr: $(head -n 3 "$CASE_DIR/stderr" | tr '\n' ' ')")
new_files=$(cd "$OUT" && ls -A | grep -vx 'sentinel.txt')
hpp_count=$(printf '%s\n' "$new_files" | grep -c '\.hpp$')
other=$(printf '%s\n' "$new_files" | grep -v '\.hpp$' | grep -v '^$')
[ "$hpp_count" -eq 1 ] || why+=("expected exactly 1 new .hpp, found $hpp_count")
[ -z "$other" ] || why+=("unexpected files: $(echo "$other" | tr '\n' ' ')")
[ "$(sha256sum <"$OUT/sentinel.txt")" = "$SENTINEL_SUM" ] || why+=("sentinel modified")
if [ ${#why[@]} -eq 0 ]; then ok "$CASE"; else fail "$CASE" "$(printf '%s; ' "${why[@]}")"; fi

new_case control_eval
run eval --model "$MODEL" "${BASE_ARGS[@]}" --q 0.1,0.2,0.3 --qd 0.4,0.5,60
why=()
[ "$RC" -eq 0 ] || why+=("exit code $RC, stderr: $(head -n 3 "$CASE_DIR/stderr" | tr '\n' ' ')")
python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); assert isinstance(d, dict) and "M" in d' \
  "$CASE_DIR/stdout" 2>/dev/null || why+=("stdout is not one JSON object with key M")
p=$(out_dir_problem)
[ -z "$p" ] || why+=("$p")
if [ ${#why[@]} -eq 0 ]; then ok "$CASE"; else fail "$CASE" "$(printf '%s; ' "${why[@]}")"; fi

# --- bad model files -------------------------------------------------------------------------
new_case malformed_yaml
replace '    com: [0, 0, 0]' '    com: [0, 0, 0'        # unclosed bracket (base body)
line=$(grep -n '^    com: \[0, 0, 0$' "$MODEL" | cut -d: -f1)
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "malformed YAML at line" "re:line ($line|$((line + 1)))\b" "found"

new_case missing_required_key
replace '    joint: {type: revolute, axis: [1, 0, 0], coordinate: phi}
' ''                                                 # the base body loses its joint
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "bodies[5].joint" "missing key"

new_case unknown_key
replace '  - name: base
' '  - name: base
    colour: red
'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "bodies[5].colour" "unknown key" "expected one of"

new_case negative_mass_cad
replace '    m_A: 0.33921' '    m_A: -0.3'
derive_bad --variant quarter --rules exact --params cad
expect_error "$MODEL" "instances[0] (templates.arm[0]).mass" "expected a positive mass" "'cad'" "-0.3"

new_case zero_mass
replace '    m_B: 0.31843' '    m_B: 0'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "bodies[5].mass" "expected a positive mass" "'ideal'"

new_case inertia_not_positive_definite
replace '    I_B_xx: 0.143700546' '    I_B_xx: -0.1'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "bodies[5].inertia" "positive definite"

new_case inertia_triangle_inequality
replace '    I_B_zz: 0.272965226' '    I_B_zz: 1.0'       # > I_B_xx + I_B_yy = 0.287, still positive definite
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "bodies[5].inertia" "triangle inequality"

new_case body_name_with_dash
replace '    - name: arc{i}' '    - name: arc-{i}'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "instances[0] (templates.arm[0]).name" "expected a C++ identifier" "'arc-1'"

new_case variant_name_not_identifier
replace '  quarter:   {fixed' '  quarter-1: {fixed'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "variants.quarter-1" "expected a C++ identifier"

new_case no_variants
replace 'variants:
  full:      {}                                            # 18 DOF free flight (chapter 5)
  spherical: {fixed: [x, y, z]}                            # 15 DOF on a spherical joint (chapter 4)
  quarter:   {fixed: [x, y, z, psi, theta, phi], remove: [arc2, arc3, arc4]}   # one arm, base fixed (chapter 3)' 'variants: {}'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "variants" "expected at least one variant"

new_case parameter_set_name_not_identifier
replace '  ideal:                    #' '  "ideal set":              #'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "parameter_sets.ideal set" "expected a C++ identifier"

new_case body_name_leading_digit
replace '{name: base_x, ' '{name: 1arc, '
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "bodies[0].name" "expected a C++ identifier" "'1arc'"

new_case coordinate_cpp_keyword
replace 'coordinate: x}' 'coordinate: int}'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "bodies[0].joint.coordinate" "expected a C++ identifier" "'int'" "a C++ keyword"

new_case coordinate_generated_temporary
replace 'coordinate: psi}' 'coordinate: t3}'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "bodies[3].joint.coordinate" "expected a C++ identifier" "'t3'"

new_case coordinate_generated_sine
replace 'coordinate: y}' 'coordinate: s_x}'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "bodies[1].joint.coordinate" "expected a C++ identifier" "'s_x'"

new_case parameter_not_a_number
replace '    l_S: 0.41477' '    l_S: 0.4m'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "parameter_sets.cad.l_S" "expected a finite number" "'0.4m'"

# A third set NAME: a copy of cad without m_P. It must be reported as the set missing m_P whatever
# its name, i.e. also when NAME sorts before "cad".
missing_parameter_case() {
  new_case "$1"
  python3 - "$MODEL" "$2" <<'EOF' || SETUP_ERR="setup: could not add the parameter set $2"
import sys, re
path, name = sys.argv[1:3]
text = open(path).read()
m = re.search(r"^  cad:[^\n]*\n((?:    [^\n]*\n)+)", text, re.M)
body = "".join(l + "\n" for l in m.group(1).splitlines() if not l.startswith("    m_P:"))
assert body.count("\n") == m.group(1).count("\n") - 1
assert text.endswith("\n")
open(path, "a").write("  %s:\n" % name + body)
EOF
  derive_bad --variant quarter --rules exact --params "$2"
  expect_error "$MODEL" "parameter_sets.$2.m_P" "missing value"
}
missing_parameter_case parameter_set_missing_parameter spare
missing_parameter_case parameter_set_missing_parameter_name_sorts_first bench

new_case undeclared_parameter_in_expression
replace '    com: [0, 0, 0]' '    com: [l_Q, 0, 0]'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "bodies[5].com[0]" "'l_Q' in 'l_Q' is not a parameter: no parameter set gives it a value"

# A misspelled name in a set: the expression's name is unknown, the set's is the closest.
new_case misspelled_parameter_in_a_set
replace '    m_P: 0.049' '    m_Px: 0.049'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "(templates.arm[2]).mass" "'m_P' in 'm_P' is not a parameter" "(did you mean 'm_Px'?)"

new_case unused_parameter
replace '    m_P: 0.049' "    m_P: 0.049
    m_Pp: 1"
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "parameter_sets.cad.m_Pp" "parameter 'm_Pp' is given a value but no expression of the model uses it" \
  "(did you mean 'm_P'?)"

# --- values of the wrong type (yaml-cpp would throw its own exception: an abort) -----------------
new_case name_is_a_list
replace 'name: twist_tilt' 'name: [a, b]'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" ": name: expected a single name or number, got a list"

new_case spin_not_an_integer
replace 'mount_yaw_deg: 0,   spin: +1}' 'mount_yaw_deg: 0,   spin: 0.5}'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "instances[0] (templates.arm[0]).spin" "expected +1 or -1" "'0.5'"

new_case spin_a_word
replace 'mount_yaw_deg: 0,   spin: +1}' 'mount_yaw_deg: 0,   spin: up}'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "instances[0] (templates.arm[0]).spin" "expected +1 or -1" "'up'"

new_case actuated_not_a_bool
replace 'coordinate: "alpha{i}", actuated: true' 'coordinate: "alpha{i}", actuated: maybe'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "instances[0] (templates.arm[0]).joint.actuated" "expected true or false" "'maybe'"

new_case inherit_a_list
replace '    inherit: cad' '    inherit: [cad]'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "parameter_sets.ideal.inherit" "got a list"

# Also shows the whole file is validated: the quarter variant is asked for, spherical is broken.
new_case fixed_a_mapping_in_another_variant
replace 'spherical: {fixed: [x, y, z]}' 'spherical: {fixed: {x: 1}}'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "variants.spherical.fixed" "expected a list of names, got a mapping"

new_case template_name_a_list
replace '{template: arm, i: 1,' '{template: [arm], i: 1,'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "instances[0].template" "got a list"

new_case instance_index_a_list
replace '{template: arm, i: 2,' '{template: arm, i: [2],'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "instances[1].i" "got a list"

new_case body_name_a_list
replace '{name: base_x, ' '{name: [base_x], '
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "bodies[0].name" "got a list"

new_case joint_type_a_list
replace '{type: prismatic, axis: [1, 0, 0], coordinate: x}' '{type: [prismatic], axis: [1, 0, 0], coordinate: x}'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "bodies[0].joint.type" "got a list"

new_case coordinate_a_list
replace 'coordinate: psi}' 'coordinate: [psi]}'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "bodies[3].joint.coordinate" "got a list"

new_case map_key_a_list
replace '    g0: 9.80665' '    [g0]: 9.80665'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "parameter_sets.cad" "expected a name as key, got a list"

# --- values that would break a later stage -------------------------------------------------------
new_case axis_nan
replace '{type: prismatic, axis: [1, 0, 0], coordinate: x}' '{type: prismatic, axis: [.nan, 0, 0], coordinate: x}'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "bodies[0].joint.axis[0]" "expected a finite number" "'.nan'"

new_case mount_angle_inf
replace 'mount_yaw_deg: 90,' 'mount_yaw_deg: .inf,'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "instances[1] (templates.arm[0]).mount_yaw_deg" "expected a finite number of degrees" "'.inf'"

new_case body_its_own_parent
replace '  - name: base
    parent: base_pitch' '  - name: base
    parent: base'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "bodies[5].parent" "own parent"

# d_A_z is 0 in the ideal set: a structural zero, here a denominator.
new_case structural_zero_denominator
replace 'com: [l_A + d_A_x, d_A_y, d_A_z]' 'com: [l_A + d_A_x, d_A_y, 1/d_A_z]'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "instances[0] (templates.arm[0]).com[2]" "parameter set 'ideal'" "structural zero"

new_case broken_template
mkdir "$CASE_DIR/templates"
printf '// {{file_name}}\n{{#functions}}\nvoid {{name}}();\n' >"$CASE_DIR/templates/dynamics.hpp.mustache"   # unclosed section
run derive --model "$MODEL" "${BASE_ARGS[@]}" --out "$OUT" --templates "$CASE_DIR/templates"
expect_error "$CASE_DIR/templates/dynamics.hpp.mustache" "template error"

new_case unknown_language
derive_bad "${BASE_ARGS[@]}" --language c++
expect_error "--language" "'c++'" "expected cpp" "or c"

# C: both templates are rendered before either file is written.
new_case missing_c_source_template
mkdir "$CASE_DIR/templates"
cp "$SRC/templates/dynamics.h.mustache" "$CASE_DIR/templates/"
run derive --model "$MODEL" "${BASE_ARGS[@]}" --out "$OUT" --templates "$CASE_DIR/templates" --language c
expect_error "$CASE_DIR/templates/dynamics.c.mustache" "cannot open the template"

# --- wrongly accepted before ------------------------------------------------------------------
new_case remove_a_single_name
replace 'remove: [arc2, arc3, arc4]' 'remove: arc2'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "variants.quarter.remove" "expected a list of names, got 'arc2'"

new_case fixed_a_single_name
replace 'spherical: {fixed: [x, y, z]}' 'spherical: {fixed: x}'
derive_bad --variant spherical --rules exact --params ideal
expect_error "$MODEL" "variants.spherical.fixed" "expected a list of names, got 'x'"

# The propeller stages need its spin coordinate (a locked one indexed coordinate -1).
new_case fixed_propeller_joint
replace 'spherical: {fixed: [x, y, z]}' 'spherical: {fixed: [x, y, z, gamma3]}'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "variants.spherical.fixed" "'gamma3' is the joint of propeller 'propeller3'"

new_case duplicate_key
replace '    m_A: 0.33921' '    m_A: 0.33921
    m_A: 0.5'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "parameter_sets.cad.m_A" "duplicate key"

new_case complex_mass
replace '      mass: m_A' '      mass: m_A + sqrt(-1)'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "instances[0] (templates.arm[0]).mass" "expected a real expression"

new_case number_beyond_float
replace 'com: [d_S_x, d_S_y, d_S_z]' 'com: [d_S_x + 1e400, d_S_y, d_S_z]'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "instances[0] (templates.arm[1]).com[0]" "beyond the range of float"

new_case parameter_beyond_float
replace '    m_P: 0.049' '    m_P: 1e300'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "parameter_sets.cad.m_P" "range of float" "'1e300'"

new_case derived_constant_beyond_float
replace '    l_P: 0.02859' '    l_P: 1e20'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "mass_matrix" "derived constant" "beyond float's range"

new_case exponent_tower
replace '      mass: m_A' '      mass: m_A*2^(10^10)'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "instances[0] (templates.arm[0]).mass" "an exponent must be"

new_case power_of_power
replace '      mass: m_A' '      mass: m_A*(2^99)^99'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "instances[0] (templates.arm[0]).mass" "cannot be raised again"

new_case function_not_allowed
replace '      mass: m_A' '      mass: m_A*factorial(10)'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "instances[0] (templates.arm[0]).mass" "cannot read 'm_A*factorial(10)'"

new_case parameter_name_of_the_header
replace '    c_p: 9.14e-5' '    ParameterSet: 9.14e-5'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "parameter_sets.cad.ParameterSet" "reserved by the generated code"

new_case parameter_name_reserved
replace '    c_p: 9.14e-5' '    M: 9.14e-5'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "parameter_sets.cad.M" "expected a C++ identifier" "reserved by the generated code"

new_case coordinate_reserved
replace 'coordinate: psi}' 'coordinate: g}'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "bodies[3].joint.coordinate" "expected a C++ identifier" "'g'" "reserved by the generated code"

new_case coordinate_named_like_the_headers_sin_cos
replace 'coordinate: psi}' 'coordinate: sin_cos}'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "bodies[3].joint.coordinate" "expected a C++ identifier" "'sin_cos'" "reserved by the generated code"

new_case coordinate_named_like_an_acceleration
replace 'coordinate: theta,' 'coordinate: psi_ddot,'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "bodies[4].joint.coordinate" "not of the forms" "*_ddot" "'psi_ddot'"

new_case coordinate_named_like_an_outlined_subtrees_array
replace 'coordinate: theta,' 'coordinate: subtree0_out_1,'
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "bodies[4].joint.coordinate" "not of the forms" "subtree<k>_*" "'subtree0_out_1'"

new_case nonexistent_model_file
MODEL=$CASE_DIR/no_such_model.yaml
derive_bad "${BASE_ARGS[@]}"
expect_error "$MODEL" "cannot open"

# --- bad flags -------------------------------------------------------------------------------
new_case unknown_rule
derive_bad --variant quarter --rules spin-dominant-propeller,foo --params ideal
expect_error "--rules" "unknown rule" "'foo'" "expected one of"

new_case unknown_rule_abbreviated
derive_bad --variant quarter --rules spin-dominant,foo --params ideal
expect_error "--rules" "unknown rule" "'spin-dominant'" "expected one of"

new_case unknown_rule_set
derive_bad --variant quarter --rules thesis-ch9 --params ideal
expect_error "--rules" "unknown rule or rule set" "'thesis-ch9'" "expected one of"

new_case unknown_variant
derive_bad --variant half --rules exact --params ideal
expect_error "$MODEL" "--variant" "'half'" "expects one of"

new_case unknown_parameter_set
derive_bad --variant quarter --rules exact --params nominal
expect_error "$MODEL" "--params" "'nominal'" "expects one of"

new_case out_is_a_file
run derive --model "$MODEL" "${BASE_ARGS[@]}" --out "$OUT/sentinel.txt"
expect_error "--out" "$OUT/sentinel.txt" "not a directory"

# A missing --out is created, but only once the derivation has succeeded: bad input leaves no
# folder behind; and a file on its path is refused before anything is derived.
new_case out_does_not_exist_and_the_input_is_bad
replace '    m_P: 0.049' '    m_P: -0.049'
run derive --model "$MODEL" "${BASE_ARGS[@]}" --out "$OUT/missing/deeper"
expect_error "$MODEL" "expected a positive mass"

new_case out_below_a_file
run derive --model "$MODEL" "${BASE_ARGS[@]}" --out "$OUT/sentinel.txt/sub"
expect_error "--out" "$OUT/sentinel.txt" "not a directory" "(on the path of '$OUT/sentinel.txt/sub')"

new_case out_not_writable
if [ "$(id -u)" -eq 0 ]; then
  # root writes through any permission bits: use a directory no one can create files in.
  unwritable=/sys
else
  chmod a-w "$OUT"
  unwritable=$OUT
fi
run derive --model "$MODEL" "${BASE_ARGS[@]}" --out "$unwritable"
chmod u+w "$OUT"
expect_error "--out" "'$unwritable'" "not writable"

new_case unknown_flag
derive_bad "${BASE_ARGS[@]}" --frobnicate
expect_error "--frobnicate"

new_case repeated_flag
derive_bad "${BASE_ARGS[@]}" --variant full
expect_error "--variant"

new_case rule_set_inside_a_list
derive_bad --variant quarter --rules exact,thesis --params ideal
expect_error "--rules" "'exact' is a rule set, not a rule"

new_case eval_result_not_finite
run eval --model "$MODEL" "${BASE_ARGS[@]}" --q 0,0,0 --qd 0,1e200,1e200
expect_error "--q, --qd" "expected values whose result is finite"

new_case eval_q_wrong_length
run eval --model "$MODEL" "${BASE_ARGS[@]}" --q 0.1,0.2 --qd 0,0,0
expect_error "--q:" "expected 3" "alpha1,beta1,gamma1" "got 2"

new_case eval_qd_not_a_number
run eval --model "$MODEL" "${BASE_ARGS[@]}" --q 0,0,0 --qd 0,abc,0
expect_error "--qd:" "'abc'" "not a number"

# The spherical attitude experiments' own flags, refused before anything runs.
new_case simulate_unknown_allocation
run simulate --model "$MODEL" --variant spherical --experiment yaw-pitch --controller hierarchical --allocation dls --out "$OUT"
expect_error "--allocation" "'dls'" "expected thesis or robust"

# A model the hierarchical controller cannot serve: no twist-tilt arms.
new_case simulate_model_without_arms
cp "$SRC/models/double_pendulum.yaml" "$CASE_DIR/pendulum.yaml"
run simulate --model "$CASE_DIR/pendulum.yaml" --variant two_links --params rods --controller-params rods --experiment yaw-pitch --controller hierarchical --out "$OUT"
expect_error "pendulum.yaml" "no propeller on a tilt joint on a twist joint"

# The free copter's flags (--variant full), refused before anything runs.
new_case simulate_level_square_needs_free_copter
run simulate --model "$MODEL" --variant spherical --experiment level-square --controller hierarchical --out "$OUT"
expect_error "--experiment" "'level-square'" "expected yaw-pitch, yaw-roll or roll-90"

new_case simulate_monte_carlo_negative
run simulate --model "$MODEL" --variant full --experiment level-square --controller hierarchical --monte-carlo -3 --out "$OUT"
expect_error "--monte-carlo" "-3" "expected a number of runs"

# The realistic profile's hardware file (--hardware): its errors name the file and the key.
new_case simulate_hardware_unknown_key
printf 'sensors:\n  gyro_noise: 1e-4\n' > "$CASE_DIR/hw.yaml"
run simulate --model "$MODEL" --variant full --experiment level-square --controller hierarchical --profile realistic --hardware "$CASE_DIR/hw.yaml" --out "$OUT"
expect_error "hw.yaml: sensors.gyro_noise: unknown" "gyro_noise_density"

new_case simulate_hardware_not_a_number
printf 'actuators:\n  delay_periods: two\n' > "$CASE_DIR/hw.yaml"
run simulate --model "$MODEL" --variant full --experiment level-square --controller hierarchical --profile realistic --hardware "$CASE_DIR/hw.yaml" --out "$OUT"
expect_error "hw.yaml: actuators.delay_periods: expected an integer >= 0"

new_case simulate_hardware_fix_rate
printf 'sensors:\n  fix_hz: 300\n' > "$CASE_DIR/hw.yaml"
run simulate --model "$MODEL" --variant full --experiment level-square --controller hierarchical --profile realistic --hardware "$CASE_DIR/hw.yaml" --out "$OUT"
expect_error "hw.yaml: sensors.fix_hz: expected a divisor of the sensors' 1000 Hz"

new_case simulate_hardware_needs_realistic
printf 'sensors: {}\n' > "$CASE_DIR/hw.yaml"
run simulate --model "$MODEL" --variant full --experiment level-square --controller hierarchical --hardware "$CASE_DIR/hw.yaml" --out "$OUT"
expect_error "--hardware" "add --profile realistic"

new_case simulate_realistic_one_arm
run simulate --model "$MODEL" --experiment square --controller mimo --profile realistic --out "$OUT"
expect_error "--profile" "'realistic'" "ideal profile only"

new_case simulate_monte_carlo_not_on_mujoco
run simulate --model "$MODEL" --variant full --experiment level-square --controller hierarchical --monte-carlo 4 --plant mujoco --out "$OUT"
expect_error "--monte-carlo" "exact plant" "--plant mujoco"

new_case simulate_perturb_out_of_range
run simulate --model "$MODEL" --variant full --experiment level-square --controller hierarchical --monte-carlo 4 --perturb 1.5 --out "$OUT"
expect_error "--perturb" "1.5" "expected a relative spread in [0, 1)"

# --version prints the generator version the generated headers' provenance names, exit code 0.
new_case version
run --version
why=()
[ "$RC" -eq 0 ] || why+=("exit code $RC")
version=$(cat "$CASE_DIR/stdout")
[ -n "$version" ] || why+=("nothing printed")
header=$(ls "$SRC"/generated/*.hpp | head -n 1)
grep -Fq -- "$version" "$header" || why+=("'$version' is not in $header's provenance")
if [ ${#why[@]} -eq 0 ]; then ok "$CASE"; else fail "$CASE" "$(printf '%s; ' "${why[@]}")"; fi

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
