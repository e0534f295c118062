#!/bin/sh
# bench/lammps/run.sh: tangle against LAMMPS on this machine, on the same
# beds (make bench-lammps; docs/performance.md, "Against LAMMPS").
#
#   bench/lammps/run.sh [ROUNDS]      default 1
#   bench/lammps/run.sh one SCENE RANKS
#                                     one LAMMPS timing of bed-spheres or
#                                     bed-clusters (make bench-mpi)
#
# Each round, in turn on the same machine minutes apart:
#   - tangle_bench on bed-spheres, bed-clusters and scaling-400k at 1 and
#     2 threads;
#   - LAMMPS (the Debian package: pair granular, fix wall/gran, fix
#     rigid/small for the clusters) on the same settled beds, written from
#     tangle's cached states by data.c, at 1 and 2 MPI ranks (the package
#     has no OpenMP styles), 200 warm-up steps then 2,000 timed;
#   - LAMMPS's own scaling, on tangle's scaling-400k state (388,752 spheres
#     in 48,000 clusters, 1 and 2 ranks, 500 timed steps) against its
#     bed-clusters (the scaling-25k state), and on a bed of spheres
#     settled on a floor in a box periodic in x and y (settle.in, made once
#     and cached beside tangle's states) alone and replicated 4 x 4, seamless
#     (1 rank).
# It prints lines in tangle_bench's format, with "lammps/" before the
# scene's name and the ranks as threads, a memory line per LAMMPS run (peak
# RSS over the number of spheres, above an empty LAMMPS process, and
# LAMMPS's own count of its arrays) and a summary.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$here/../..
build=${BUILD:-$root/build}
rounds=${1:-1}
[ "$rounds" = one ] && rounds=1
command -v lmp >/dev/null || {
    echo "run.sh: needs LAMMPS's lmp (Debian package lammps; make bench-lammps installs it)" >&2
    exit 2
}
[ -x "$build/tangle_bench" ] || { echo "run.sh: no $build/tangle_bench (make build)" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
gcc -std=c11 -O2 -Wall -Wextra -Werror -fopenmp -I"$root/include" -I"$root/src" \
    "$here/data.c" "$build/libtangle.a" $(pkg-config --libs inih) -lm -o "$tmp/data"
mpi="mpirun -np 2"
[ "$(id -u)" -eq 0 ] && mpi="$mpi --allow-run-as-root"

state_of() { "$build/tangle_bench" --list | awk -v s="$1" '$1 == s { print $3 }'; }
scenes="bed-spheres bed-clusters scaling-400k"
[ "${1:-}" = one ] && scenes=$2
for s in $scenes; do
    "$build/tangle_bench" --list | grep -q "^$s .*(not made yet)" &&
        echo "making tangle's settled $s state (once: the 400k bed takes some 12 minutes here)"
    "$build/tangle_bench" --prepare --scene "$s" > "$tmp/prepare.log" 2>&1 ||
        { cat "$tmp/prepare.log"; exit 1; }
    "$tmp/data" "$(state_of "$s")" "$tmp/$s.data" "$tmp/$s.vars"
done
if [ "${1:-}" != one ]; then
    # the periodic bed, cached by the hash of its recipe and material
    cache=$(dirname "$(state_of bed-spheres)")
    key=$(cat "$here/settle.in" "$here/law.in" "$tmp/bed-spheres.vars" | grep -v '^#' | md5sum | cut -c1-16)
    pbed=$cache/lammps-periodic-$key.data
    if [ ! -f "$pbed" ]; then
        echo "making LAMMPS's periodic bed (once, about a minute and a half): $pbed"
        lmp -in "$here/settle.in" -var here "$here" -var vars "$tmp/bed-spheres.vars" -var out "$tmp/pbed.data" \
            -log none > "$tmp/settle.log" 2>&1 || { tail -20 "$tmp/settle.log"; exit 1; }
        mv "$tmp/pbed.data" "$pbed"
    fi
fi
printf 'units si\natom_style sphere\nregion b block 0 1 0 1 0 1\ncreate_box 1 b\n' > "$tmp/empty.in"
/usr/bin/time -f %M lmp -in "$tmp/empty.in" -log none > /dev/null 2> "$tmp/empty.rss"
empty_kib=$(tail -1 "$tmp/empty.rss")

# lammps NAME RANKS STEPS INPUT VARS...: one LAMMPS timing and its lines
lammps() {
    name=$1 ranks=$2 steps=$3 input=$4
    shift 4
    run="lmp"
    [ "$ranks" -gt 1 ] && run="$mpi lmp"
    /usr/bin/time -f %M $run -in "$input" -var here "$here" -var warm 200 -var steps "$steps" "$@" -log none \
        > "$tmp/lmp.log" 2> "$tmp/lmp.rss" || { tail -20 "$tmp/lmp.log" "$tmp/lmp.rss"; exit 1; }
    awk -v name="$name" -v peak="$(tail -1 "$tmp/lmp.rss")" -v base="$empty_kib" -v ranks="$ranks" '
        /^Loop time of/ { wall = $4; steps = $9; atoms = $12 }
        /^Per MPI rank memory allocation/ { own = $(NF - 3) }
        /^Neighbor list builds/ { builds = $5 }
        END {
            printf "bench %s spheres %d threads %d steps %d wall_s %.3f sphere_steps_per_s %.3e\n",
                   name, atoms, ranks, steps, wall, atoms * steps / wall
            printf "lammps %s ranks %d: %d neighbour-list builds in the timed steps\n", name, ranks, builds
            if (ranks == 1)
                printf "memory %s: peak RSS %.1f MiB = %.0f B/sphere; above the empty LAMMPS process (%.1f MiB) %.0f B/sphere; LAMMPS'\''s own count %.0f B/sphere\n",
                       name, peak / 1024, peak * 1024 / atoms, base / 1024, (peak - base) * 1024 / atoms,
                       own * 1048576 / atoms
            else
                printf "memory %s ranks %d: LAMMPS'\''s own count %.0f B/sphere (mean per rank x ranks)\n",
                       name, ranks, own * ranks * 1048576 / atoms
        }' "$tmp/lmp.log"
}

if [ "${1:-}" = one ]; then
    c=0
    [ "$2" = bed-clusters ] && c=1
    lammps "lammps/$2" "$3" 2000 "$here/bed.in" -var vars "$tmp/$2.vars" -var data "$tmp/$2.data" \
        -var clusters "$c"
    exit 0
fi
for r in $(seq "$rounds"); do
    echo "round $r of $rounds"
    for s in bed-spheres bed-clusters; do
        c=0
        [ "$s" = bed-clusters ] && c=1
        "$build/tangle_bench" --scene "$s" --threads 1,2 --steps 2000 | grep -E '^(bench|memory) '
        for ranks in 1 2; do
            lammps "lammps/$s" "$ranks" 2000 "$here/bed.in" -var vars "$tmp/$s.vars" \
                -var data "$tmp/$s.data" -var clusters "$c"
        done
    done
    "$build/tangle_bench" --scene scaling-400k --threads 1,2 | grep -E '^(bench|memory) '
    for ranks in 1 2; do
        lammps lammps/scaling-400k "$ranks" 500 "$here/bed.in" -var vars "$tmp/scaling-400k.vars" \
            -var data "$tmp/scaling-400k.data" -var clusters 1
    done
    lammps lammps/periodic 1 2000 "$here/periodic.in" -var vars "$tmp/bed-spheres.vars" \
        -var data "$pbed" -var rep 1
    lammps lammps/periodic-x16 1 500 "$here/periodic.in" -var vars "$tmp/bed-spheres.vars" \
        -var data "$pbed" -var rep 4
done | tee "$tmp/all.log"

echo
echo "summary (medians over $rounds round(s); $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) CPUs)"
awk "$(cat "$here/../median.awk")"'
    /^bench / { k = $2 " " $6; v[k, ++n[k]] = $NF; keys[k] = 1 }
    END {
        for (t = 1; t <= 2; t++)
            for (s = 0; s < 2; s++) {
                sc = s ? "bed-clusters" : "bed-spheres"
                a = sc " " t; b = "lammps/" sc " " t
                if ((a in keys) && (b in keys))
                    printf "  %-12s %d thread(s)/rank(s): tangle %.3e, LAMMPS %.3e sphere-steps/s: tangle %.2f x LAMMPS\n",
                           sc, t, med(a), med(b), med(a) / med(b)
            }
        for (t = 1; t <= 2; t++) {
            a = "bed-clusters " t; b = "scaling-400k " t
            if ((a in keys) && (b in keys))
                printf "  tangle, %d thread(s): %.1f ns per sphere-step on bed-clusters (the scaling-25k state), %.1f on scaling-400k (%+.1f%%)\n",
                       t, 1e9 / med(a), 1e9 / med(b), 100 * (med(a) / med(b) - 1)
            a = "lammps/bed-clusters " t; b = "lammps/scaling-400k " t
            if ((a in keys) && (b in keys))
                printf "  LAMMPS, %d rank(s): %.1f ns per sphere-step on bed-clusters (the scaling-25k state), %.1f on scaling-400k (%+.1f%%)  [tangle'\''s target: within 15%%]\n",
                       t, 1e9 / med(a), 1e9 / med(b), 100 * (med(a) / med(b) - 1)
        }
        a = "lammps/periodic 1"; b = "lammps/periodic-x16 1"
        if ((a in keys) && (b in keys))
            printf "  LAMMPS, 1 rank, a periodic bed of spheres and 16 seamless copies of it: %.1f and %.1f ns per sphere-step (%+.1f%%)\n",
                   1e9 / med(a), 1e9 / med(b), 100 * (med(a) / med(b) - 1)
    }' "$tmp/all.log"
