#!/usr/bin/env bash
# Fails when regenerating from models/ would change generated/ (byte for byte), or when
# generated/ holds a header no target produces. Also checks determinism: two runs, same bytes.
set -euo pipefail
ttgen=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/a" "$tmp/b"
"$src/scripts/regenerate" --ttgen "$ttgen" --out "$tmp/a"
"$src/scripts/regenerate" --ttgen "$ttgen" --out "$tmp/b"
if ! diff -r "$tmp/a" "$tmp/b" > /dev/null; then
  echo "FAIL: two derivations of the same input differ"; exit 1
fi
if ! diff -r "$tmp/a" "$src/generated" > "$tmp/diff.txt"; then
  echo "FAIL: generated/ is stale; run scripts/regenerate and commit the result"
  head -40 "$tmp/diff.txt"
  exit 1
fi
echo "generated/ is current ($(ls "$src/generated" | grep -c '\.hpp$') headers)"
echo "1 passed, 0 failed"
