#!/bin/sh
# bench/latepairs.sh: build bench/latepairs.c against this checkout's
# build/libtangle.a (make build first) and count, on a settled state, the
# pairs of the list that are apart and those of them that touch before the
# next rebuild (docs/performance.md, the fourteenth round).
#
#   bench/latepairs.sh STATE [STEPS]
#
# STATE: a checkpoint, e.g. build/bench-cache/bed-spheres-*.ckpt
# (tangle_bench --list); STEPS: default 300.
set -eu
[ $# -ge 1 ] || { sed -n '2,10p' "$0"; exit 2; }
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
gcc -std=c11 -O2 -Wall -Wextra -Werror -fopenmp -I"$here/../include" -I"$here/../src" \
    "$here/latepairs.c" "$here/../build/libtangle.a" $(pkg-config --libs inih) -lm \
    -o "$tmp/latepairs"
"$tmp/latepairs" "$1" "${2:-300}"
