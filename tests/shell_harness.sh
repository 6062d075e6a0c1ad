# Sourced by the shell tests: TTGEN and SRC from the arguments, a WORK folder removed at exit,
# ok / fail that count, and finish that reports and sets the exit code.
#   source "$(dirname "$0")/shell_harness.sh" "$@"     # args: <path-to-ttgen> <source-dir>
set -u
TTGEN=$1
SRC=$2
WORK=$(mktemp -d "${TMPDIR:-/tmp}/ttgen_$(basename "$0" .sh).XXXXXX")
trap 'rm -rf "$WORK"' EXIT
failed=0
fail() { echo "FAIL $1"; failed=$((failed + 1)); }
ok() { echo "ok $1"; }
finish() { [ $failed -eq 0 ] && echo "all passed" || { echo "$failed failed"; exit 1; }; }
