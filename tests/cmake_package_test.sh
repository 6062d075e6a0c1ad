#!/usr/bin/env bash
# The CMake package: cmake --install into a staging prefix, a consumer project
# (tests/cmake_consumer) configured against it with find_package(ttgen) derives its equations at
# build time with ttgen_add_equations; a second build derives nothing; touching the model
# re-runs the derivation; a changed parameter reaches the consumer's results.
#   bash tests/cmake_package_test.sh <ttgen build dir> <source dir>
set -u
build=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
passed=0 failed=0
ok() { echo "ok $1"; passed=$((passed + 1)); }
fail() { echo "FAIL $1: $2"; failed=$((failed + 1)); }
finish() { echo "$passed passed, $failed failed"; [ "$failed" -eq 0 ]; exit $?; }
marker="ttgen: deriving two_links/exact/offset"

if cmake --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log" 2>&1; then ok install; else fail install "$(tail -5 "$tmp/install.log")"; finish; fi
for f in bin/ttgen share/ttgen/templates/dynamics.hpp.mustache share/ttgen/templates/dynamics.c.mustache \
         lib/cmake/ttgen/ttgenConfig.cmake lib/cmake/ttgen/ttgenConfigVersion.cmake include/ttgen/runtime/controllers.hpp; do
  [ -e "$tmp/prefix/$f" ] || fail install "$f not installed"
done

cp "$src/models/double_pendulum.yaml" "$tmp/model.yaml"
if cmake -S "$src/tests/cmake_consumer" -B "$tmp/consumer" -DCMAKE_PREFIX_PATH="$tmp/prefix" \
     -DCONSUMER_MODEL="$tmp/model.yaml" > "$tmp/configure.log" 2>&1; then
  ok configure
else
  fail configure "$(tail -15 "$tmp/configure.log")"; finish
fi

build_consumer() {  # $1: log name
  cmake --build "$tmp/consumer" > "$tmp/$1.log" 2>&1
}
derivations() { grep -c "$marker" "$tmp/$1.log"; }

if build_consumer first; then ok "first build"; else fail "first build" "$(tail -15 "$tmp/first.log")"; finish; fi
[ "$(derivations first)" -eq 2 ] && ok "first build derives C++ and C" || fail "first build" "$(derivations first) derivations, expected 2"
out_cpp=$("$tmp/consumer/consumer_cpp") out_c=$("$tmp/consumer/consumer_c")
echo "  $out_cpp"
echo "  $out_c"
[ "${out_cpp#cpp }" = "${out_c#c }" ] && ok "C and C++ consumers agree" || fail "consumers" "'$out_cpp' vs '$out_c'"

build_consumer second
[ "$(derivations second)" -eq 0 ] && ok "an unchanged model derives nothing" || fail "second build" "derived again"

sleep 1; touch "$tmp/model.yaml"
build_consumer touched
[ "$(derivations touched)" -eq 2 ] && ok "touching the model re-runs the derivation" ||
  fail "touched build" "$(derivations touched) derivations, expected 2"

python3 - "$tmp/model.yaml" <<'PY'
import sys
p = sys.argv[1]
s = open(p).read()
assert s.count("    d1_x: 0.012\n") == 1
open(p, "w").write(s.replace("    d1_x: 0.012\n", "    d1_x: 0.05\n"))
PY
sleep 1; touch "$tmp/model.yaml"
build_consumer changed
new_cpp=$("$tmp/consumer/consumer_cpp") new_c=$("$tmp/consumer/consumer_c")
echo "  after d1_x 0.012 -> 0.05: $new_cpp"
[ "$new_cpp" != "$out_cpp" ] && [ "${new_cpp#cpp }" = "${new_c#c }" ] && ok "a changed parameter reaches both consumers" ||
  fail "changed build" "'$out_cpp' -> '$new_cpp', C '$new_c'"

# The install moves: the program finds its templates beside it, not in the tree it was built from.
cp -r "$tmp/prefix" "$tmp/moved"
echo "// from the moved prefix" >> "$tmp/moved/share/ttgen/templates/dynamics.hpp.mustache"
mkdir "$tmp/relocated"
"$tmp/moved/bin/ttgen" derive --model "$tmp/model.yaml" --out "$tmp/relocated" > /dev/null &&
  grep -q "// from the moved prefix" "$tmp"/relocated/*.hpp &&
  ok "a moved install uses its own templates" || fail "moved install" "did not use the moved templates"

# A renamed model: the old header is gone (no stale header compiles in its place), the new one is
# derived, and the consumer that includes the old name fails to build.
sed -i 's/^name: double_pendulum$/name: renamed_pendulum/' "$tmp/model.yaml"
build_consumer renamed && fail "renamed model" "the consumer still built against the old header" || true
[ ! -e "$tmp/consumer/ttgen_generated/double_pendulum_two_links_exact_offset.hpp" ] &&
  [ -e "$tmp/consumer/ttgen_generated/renamed_pendulum_two_links_exact_offset.hpp" ] &&
  ok "a renamed model derives its new files, the old ones removed" ||
  fail "renamed model" "$(ls "$tmp/consumer/ttgen_generated")"
finish
