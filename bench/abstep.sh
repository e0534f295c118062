#!/bin/sh
# bench/abstep.sh: compare two builds of the library in one process, each
# stepping its own copy of a settled state in turn (bench/abstep.c), and
# print the median ratio of their times (docs/performance.md, "Measuring a
# change").
#
#   bench/abstep.sh OLD_LIB NEW_LIB STATE THREADS [SEG [NSEG]]
#
# OLD_LIB, NEW_LIB: libtangle.a of the two builds (e.g. one from a
# `git worktree` of the older commit, built with cmake -DCMAKE_BUILD_TYPE=Release);
# STATE: a checkpoint, e.g. build/bench-cache/bed-spheres-*.ckpt
# (tangle_bench --list); SEG: steps per segment (default 50); NSEG:
# segments of each (default 60). A ratio below 1 means the new build is
# faster; the states' hashes say whether both computed the same bits.
set -eu
[ $# -ge 4 ] || { sed -n '2,15p' "$0"; exit 2; }
old=$1 new=$2 state=$3 threads=$4 seg=${5:-50} nseg=${6:-60}
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# Rename each library's own symbols (every one is tg_*) so that both link
# into one program: A_tg_* for the old, B_tg_* for the new.
nm --defined-only -g "$old" "$new" | awk 'NF == 3 && $3 ~ /^tg_/ { print $3 }' | sort -u > "$tmp/syms"
# the state is read by tg_run_load, which builds before it was split out of
# the checkpoint (tg_checkpoint_read, the same arguments) do not have
map() { # map LIB PREFIX
    nm --defined-only -g "$1" | awk -v P="$2" -v S="$tmp/syms" '
        NF == 3 { have[$3] = 1 }
        END { old = !("tg_run_load" in have)
              while ((getline s < S) > 0)
                  if ((s in have) && !(old && s == "tg_checkpoint_read")) print s " " P s
              if (old) print "tg_checkpoint_read " P "tg_run_load" }'
}
map "$old" A_ > "$tmp/a.map"
map "$new" B_ > "$tmp/b.map"
objcopy --redefine-syms="$tmp/a.map" "$old" "$tmp/liba.a"
objcopy --redefine-syms="$tmp/b.map" "$new" "$tmp/libb.a"
gcc -std=c11 -O2 -Wall -Wextra -Werror -fopenmp -I"$here/../include" "$here/abstep.c" \
    "$tmp/liba.a" "$tmp/libb.a" $(pkg-config --libs inih) -lm -o "$tmp/abstep"
"$tmp/abstep" "$state" "$threads" "$seg" "$nseg"
