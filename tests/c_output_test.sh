#!/usr/bin/env bash
# ttgen derive --language c: NAME.h + NAME.c that compile as strict C99 with every warning an
# error, in double (the default) and in float (-DTTGEN_FLOAT), and that use nothing but <math.h>.
#   bash tests/c_output_test.sh <path-to-ttgen> <source-dir>
set -u
ttgen=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
passed=0 failed=0
ok() { echo "ok $1"; passed=$((passed + 1)); }
fail() { echo "FAIL $1: $2"; failed=$((failed + 1)); }
cc=${CC_FOR_C_OUTPUT:-gcc}
while read -r model flags; do
  out=$tmp/out
  rm -rf "$out" && mkdir "$out"
  # shellcheck disable=SC2086
  if ! "$ttgen" derive --model "$src/models/$model" $flags --language c --out "$out" > "$tmp/log" 2>&1; then
    fail "$model $flags" "ttgen derive failed: $(head -3 "$tmp/log")"; continue
  fi
  c=$(ls "$out"/*.c) h=$(ls "$out"/*.h)
  name=$(basename "$c" .c)
  [ "$(ls "$out" | wc -l)" -eq 2 ] || fail "$name" "expected exactly NAME.h and NAME.c, got $(ls "$out" | tr '\n' ' ')"
  includes=$(grep -h '^#include' "$c" "$h" | sort -u | tr '\n' ' ')
  [ "$includes" = "#include \"$name.h\" #include <math.h> " ] && ok "$name includes only <math.h>" ||
    fail "$name" "includes: $includes"
  grep -Eq '\b(malloc|calloc|free|new)\b' "$c" && fail "$name" "heap use" || ok "$name no heap"
  for real in double float; do
    def=""; [ $real = float ] && def=-DTTGEN_FLOAT
    if "$cc" -std=c99 -Wall -Wextra -Wpedantic -Werror $def -O1 -c "$c" -I "$out" -o "$tmp/$name.$real.o" 2> "$tmp/cc.log"; then
      ok "$name compiles as C99 ($real)"
    else
      fail "$name ($real)" "$(head -5 "$tmp/cc.log")"
    fi
  done
  # float: the float math functions, no double arithmetic left in the object.
  if nm "$tmp/$name.float.o" | grep -Eq ' U (sin|cos|sincos|fabs)$'; then fail "$name (float)" "calls the double math functions"; fi
done <<'TARGETS'
twist_tilt.yaml --variant quarter --rules thesis-ch3 --params ideal
twist_tilt.yaml --variant quarter --rules thesis-ch3 --params ideal --runtime-params
twist_tilt.yaml --variant full --rules thesis --params cad --runtime-params
twist_tilt.yaml --variant full --rules exact --params cad
double_pendulum.yaml --variant two_links --rules exact --params offset
TARGETS
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
