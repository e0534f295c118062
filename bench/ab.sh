#!/bin/sh
# bench/ab.sh: compare two builds of tangle_bench on this noisy machine by
# running them in alternation on the same cached states, and print the best
# and the median of each (docs/performance.md, "Measuring a change").
#
#   bench/ab.sh OLD_BENCH NEW_BENCH SCENE THREADS [REPEATS [STEPS [CACHE]]]
#
# OLD_BENCH, NEW_BENCH: tangle_bench programs (e.g. one built from a
# `git worktree` of the older commit); SCENE: a scene name (tangle_bench
# --list); REPEATS: runs of each (default 3); STEPS: timed steps (default
# 1000); CACHE: the settled states (default: build/bench-cache). Both builds
# must read the same states: pass the same CACHE.
set -eu
[ $# -ge 4 ] || { sed -n '2,13p' "$0"; exit 2; }
old=$1 new=$2 scene=$3 threads=$4 reps=${5:-3} steps=${6:-1000}
cache=${7:-build/bench-cache}
for b in "$old" "$new"; do
    [ -x "$b" ] || { echo "ab.sh: $b: not an executable" >&2; exit 2; }
done
rate() { # one timing: its sphere-steps per second
    "$1" --scene "$scene" --threads "$threads" --steps "$steps" --cache "$cache" 2>/dev/null |
        awk '$1 == "bench" { print $NF }'
}
o="" n=""
i=0
while [ $i -lt "$reps" ]; do
    o="$o $(rate "$old")"
    n="$n $(rate "$new")"
    i=$((i + 1))
done
summary() { # best and median of the rates in $1
    echo "$1" | tr ' ' '\n' | awk 'NF' | sort -g |
        awk '{ v[NR] = $1 } END { if (NR == 0) { print "no timings"; exit }
              m = NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2
              printf "best %.3e median %.3e of %d\n", v[NR], m, NR }'
}
echo "$scene, $threads thread(s), $steps steps, alternating:"
echo "  old: $(summary "$o")  [$o ]"
echo "  new: $(summary "$n")  [$n ]"
