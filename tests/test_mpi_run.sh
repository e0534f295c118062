#!/bin/sh
# test_mpi_run.sh TANGLE MPIEXEC [PLAIN_TANGLE]: a case run on MPI ranks
# through fill, settle and discharge gives the bytes of one process, and a
# run stopped with a checkpoint at one rank count resumes at another and
# ends with the same bytes (docs/architecture.md, "Across processes").
#
# The case: the quick case made small: 120 u(2:6,90) clusters (960 spheres)
# in a 0.3 m bed over a 0.25 m outlet, filled in 7 batches (0 .. 0.48 s),
# settled for 0.2 s, discharged until 1.5 s (every cluster leaves and is
# removed), at dt = 1e-4 s: 15,000 steps, a row every 0.01 s, snapshots
# every 0.5 s, checkpoints every 0.4 s.
#
# Asserted, byte for byte (cmp): timeseries.csv and clusters.csv of
#  - 1 rank (and, given PLAIN_TANGLE, one process of the build without MPI),
#  - 2, 3 and 4 ranks at 1 thread each, and 2 ranks at 2 threads each,
#  - a run stopped (tangle run --stop-at) at 4 ranks in the settle and
#    resumed at 1; stopped at 1 in the discharge and resumed at 3; stopped
#    at 3 in the fill and resumed at 2;
# and that the runs crossed the phases (the reference's rows hold fill,
# settle and discharge, and every cluster was discharged).
set -u
TANGLE=$1
MPIEXEC=$2
PLAIN=${3:-}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
CASE="--set particles.count=120 --set vessel.diameter=0.3 --set vessel.height=0.6
 --set vessel.outlet_diameter=0.25 --set run.end_time=1.5 --set settle.max_time=0.2
 --set fill.interval=0.08 --set fill.region_height=0.12 --set time.dt=1e-4
 --set run.snapshot_interval=0.5 --set run.checkpoint_interval=0.4
 --set run.output_interval=0.01"
fail=0

mpi() { # mpi N ARGS...: tangle on N ranks
    n=$1
    shift
    "$MPIEXEC" --oversubscribe -np "$n" "$TANGLE" "$@" > "$work/log" 2>&1 || {
        echo "FAIL: $MPIEXEC -np $n tangle $*"
        tail -5 "$work/log"
        fail=1
    }
}

same() { # same DIR WHAT: DIR's files are the reference's
    for f in timeseries.csv clusters.csv; do
        if cmp -s "$work/ref/$f" "$1/$f"; then
            echo "ok: $2: $f identical ($(wc -l < "$1/$f") lines)"
        else
            echo "FAIL: $2: $f differs from 1 rank's"
            fail=1
        fi
    done
}

# shellcheck disable=SC2086
mpi 1 run quick -o "$work/ref" $CASE
for phase in fill settle discharge; do
    if grep -q ",$phase," "$work/ref/timeseries.csv"; then
        echo "ok: the reference has rows of the $phase"
    else
        echo "FAIL: the reference has no row of the $phase"
        fail=1
    fi
done
if grep -q '^discharged_clusters_end 120$' "$work/ref/summary.txt"; then
    echo "ok: all 120 clusters discharged"
else
    echo "FAIL: not every cluster discharged: $(grep discharged_clusters_end "$work/ref/summary.txt")"
    fail=1
fi
if [ -n "$PLAIN" ] && [ -x "$PLAIN" ]; then
    # shellcheck disable=SC2086
    "$PLAIN" run quick -o "$work/plain" $CASE > "$work/log" 2>&1 || fail=1
    same "$work/plain" "one process of the build without MPI"
fi
for n in 2 3 4; do
    # shellcheck disable=SC2086
    mpi $n run quick -o "$work/r$n" $CASE
    same "$work/r$n" "$n ranks"
done
# shellcheck disable=SC2086
mpi 2 run quick -o "$work/t2" $CASE --set run.threads=2
same "$work/t2" "2 ranks of 2 threads"

# stop STOP_RANKS T RESUME_RANKS: stopped at T, resumed
stop() {
    d="$work/s$1-$3"
    # shellcheck disable=SC2086
    mpi "$1" run quick -o "$d" $CASE --stop-at "$2"
    if ! grep -q "checkpoint written" "$work/log" || [ ! -s "$d/checkpoint.bin" ]; then
        echo "FAIL: the run at $1 ranks did not stop with a checkpoint at t = $2 s"
        fail=1
    fi
    mpi "$3" resume "$d"
    same "$d" "stopped at $1 ranks at t = $2 s, resumed at $3"
}
stop 4 0.55 1
stop 1 0.9 3
stop 3 0.3 2

[ $fail -eq 0 ] && echo "test_mpi_run: all passed"
exit $fail
