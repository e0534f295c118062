#!/bin/sh
# bench/mpi.sh: tangle on MPI ranks (make bench-mpi; docs/performance.md,
# "On MPI ranks"). Lines in tangle_bench's format, with the ranks added:
#  - the MPI build at 1 rank against the plain build, bed-spheres and
#    bed-clusters at 1 thread, in turn, ROUNDS times (default 3);
#  - weak scaling: bed-clusters, one bed per rank (--stack), 1 and 2 ranks;
#  - the exchanges' counts per step and rank at 1, 2 and 4 ranks (4 share
#    the 2 cores here: --oversubscribe; their timings mean nothing);
#  - LAMMPS on the bed-clusters state at 2 ranks (bench/lammps/run.sh), if
#    its lmp is there (make bench-lammps installs it);
#  - one process on a bed of HTR-PM's size, 3.4 million spheres, 300 steps
#    at 2 threads (tangle_htr, bench/htr.c): its memory and a step's cost.
#
#   bench/mpi.sh [ROUNDS]     BUILD, BUILD_MPI: the two builds
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$here/..
build=${BUILD:-$root/build}
bmpi=${BUILD_MPI:-$root/build-mpi}
rounds=${1:-3}
for p in "$build/tangle_bench" "$bmpi/tangle_bench_mpi"; do
    [ -x "$p" ] || { echo "mpi.sh: no $p (make build build-mpi)" >&2; exit 2; }
done
mpi="mpirun --oversubscribe"
[ "$(id -u)" -eq 0 ] && mpi="$mpi --allow-run-as-root"
export OMP_WAIT_POLICY=PASSIVE
state_of() { "$build/tangle_bench" --list | awk -v s="$1" '$1 == s { print $3 }'; }
for s in bed-spheres bed-clusters; do
    "$build/tangle_bench" --prepare --scene "$s" > /dev/null
done
sph=$(state_of bed-spheres)
clu=$(state_of bed-clusters)
echo "machine: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) CPUs"
for r in $(seq "$rounds"); do
    echo "round $r of $rounds"
    for s in bed-spheres bed-clusters; do
        st=$sph
        [ "$s" = bed-clusters ] && st=$clu
        "$build/tangle_bench" --scene "$s" --threads 1 --steps 2000 | grep '^bench '
        $mpi -np 1 "$bmpi/tangle_bench_mpi" "$st" "mpi/$s" --steps 2000 | grep '^bench '
    done
    for n in 1 2; do
        $mpi -np "$n" "$bmpi/tangle_bench_mpi" "$clu" "weak/bed-clusters" --stack "$n" --steps 1000
    done
done | tee "${TMPDIR:-/tmp}/tangle-bench-mpi.log"
for n in 1 2 4; do
    $mpi -np "$n" "$bmpi/tangle_bench_mpi" "$clu" "counts/bed-clusters" --stack "$n" --steps 300
done
if command -v lmp > /dev/null; then
    BUILD=$build sh "$here/lammps/run.sh" one bed-clusters 2 | grep '^bench '
else
    echo "LAMMPS: not installed (make bench-lammps installs it)"
fi
for t in 1 2; do
    "$build/tangle_htr" --threads "$t" --steps 300 | sed "s/^htr /htr, $t thread(s): /"
done
echo
echo "summary (medians over $rounds round(s))"
awk "$(cat "$here/median.awk")"'
    /^bench / { k = $2 " " $8; v[k, ++n[k]] = $NF; keys[k] = 1 }
    END {
        for (s = 0; s < 2; s++) {
            sc = s ? "bed-clusters" : "bed-spheres"
            a = sc " 2000"; b = "mpi/" sc " 1"
            if ((a in keys) && (b in keys))
                printf "  %-12s 1 thread: plain %.3e, MPI build at 1 rank %.3e sphere-steps/s: %+.1f%% [goal: within 5%%]\n",
                       sc, med(a), med(b), 100 * (med(b) / med(a) - 1)
        }
        a = "weak/bed-clusters 1"; b = "weak/bed-clusters 2"
        if ((a in keys) && (b in keys))
            printf "  weak scaling, a bed-clusters bed per rank: 1 rank %.3e, 2 ranks %.3e sphere-steps/s: efficiency %.0f%% [goal: >= 90%%]\n",
                   med(a), med(b), 100 * med(b) / (2 * med(a))
    }' "${TMPDIR:-/tmp}/tangle-bench-mpi.log"
