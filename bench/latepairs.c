/* latepairs.c: how many pairs of the Verlet list are apart, and how many of
 * those come into contact before the next rebuild (bench/latepairs.sh
 * builds it against build/libtangle.a).
 *
 * The list is split at each rebuild (sim.h, tg_late): the pairs in contact
 * then (sim->p), computed in full, and those apart (sim->q), which only get
 * a distance test; the few of those that come into contact before the next
 * rebuild are the late contacts. This counts them. (Before the split, the
 * fourteenth round of docs/performance.md, it asked the same of the whole
 * list, to see whether a split would pay.)
 *
 *   latepairs STATE STEPS
 *
 * Steps STATE at 1 thread and counts, at each step without a rebuild, the
 * two parts and the late contacts.
 */
#include "bed/run.h"
#include "io/run_files.h"
#include "step/sim.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int main(int argc, char **argv)
{
    if (argc != 3 || atoi(argv[2]) < 1) {
        fprintf(stderr, "usage: latepairs STATE STEPS\n");
        return 2;
    }
    tg_run *run;
    tg_error err;
    if (tg_run_load(argv[1], NULL, &run, &err) != TG_OK) {
        fprintf(stderr, "latepairs: %s\n", err.msg);
        return 1;
    }
    tg_run_set_threads(run, 1);
    tg_sim *sim = tg_run_sim(run);
    const int steps = atoi(argv[2]);
    long rebuilds = -1, nsteps = 0, nrebuilt = 0, late = 0, apart = 0, pairs = 0, most = 0;
    for (int s = 0; s < steps; s++) {
        if (tg_sim_step(sim, 1, &err) != TG_OK) {
            fprintf(stderr, "latepairs: %s\n", err.msg);
            return 1;
        }
        if (sim->rebuilds != rebuilds) { /* nothing late yet at a rebuild's step */
            rebuilds = sim->rebuilds;
            nrebuilt++;
            continue;
        }
        late += sim->late.n;
        apart += sim->q.n;
        pairs += sim->p.n + sim->q.n;
        most = sim->late.n > most ? sim->late.n : most;
        nsteps++;
    }
    if (nsteps == 0 || pairs == 0) {
        printf("latepairs: a rebuild at every step, nothing to count\n");
    } else {
        printf("latepairs %s: %d spheres, %d steps (%ld with a rebuild); per step without one: "
               "%.0f pairs, %.0f apart at the rebuild (%.1f%%), of which %.1f touching since "
               "(%.4f%% of the pairs; at most %ld)\n",
               argv[1], sim->s.n, steps, nrebuilt, (double)pairs / (double)nsteps,
               (double)apart / (double)nsteps, 100.0 * (double)apart / (double)pairs,
               (double)late / (double)nsteps, 100.0 * (double)late / (double)pairs, most);
    }
    tg_run_free(run);
    return 0;
}
