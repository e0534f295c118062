#!/bin/sh
# Runs a list of paper cases one after another and compares them.
#   cases/paper/run-all.sh [CASE.ini ...]     (default: every case here)
# Each case runs into out/paper/NAME; a finished run is skipped, an
# interrupted one is resumed from its checkpoint, one killed before its
# first checkpoint is started again. Then one plot per shape
# family overlays the runs that are done (out/paper/compare-*.png).
set -e
top=$(cd "$(dirname "$0")/../.." && pwd)
tangle="$top/build/tangle"
[ -x "$tangle" ] || make -C "$top" build
[ $# -gt 0 ] || set -- "$top"/cases/paper/*.ini
for c in "$@"; do
  name=$(basename "$c" .ini)
  dir="$top/out/paper/$name"
  if [ -f "$dir/summary.txt" ]; then echo "$name: done"; continue; fi
  if [ -f "$dir/checkpoint.bin" ]; then "$tangle" resume "$dir"
  else "$tangle" run "$c" -o "$dir" --overwrite; fi # no checkpoint: start again
done
cd "$top/out/paper"
for fam in u z; do
  for out in 0.8 0.9; do
    runs=$(ls -d ${fam}*-out${out} spheres-out${out} 2>/dev/null | while read d; do [ -f "$d/summary.txt" ] && echo "$d"; done)
    [ -n "$runs" ] && "$tangle" plot $runs -o "compare-${fam}-out${out}.png" || true
  done
done
