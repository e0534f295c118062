/* latepairs.c: how many pairs of the Verlet list are apart, and how many of
 * those come into contact before the next rebuild (bench/latepairs.sh
 * builds it against build/libtangle.a).
 *
 * The pair pass computes every pair of the list in full, apart or not. The
 * question behind this count (docs/performance.md, the fourteenth round):
 * would a list of the pairs in contact at the rebuild, with only a distance
 * test for the others, pay? It pays if few of the others touch before the
 * list is made again, since those would need a way of their own.
 *
 *   latepairs STATE STEPS
 *
 * Steps STATE at 1 thread. At each rebuild it keeps which pairs touch; at
 * each later step it counts those that did not then and do now.
 */
#include "run.h"
#include "sim.h"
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
    if (tg_checkpoint_read(argv[1], NULL, &run, &err) != TG_OK) {
        fprintf(stderr, "latepairs: %s\n", err.msg);
        return 1;
    }
    tg_run_set_threads(run, 1);
    tg_sim *sim = tg_run_sim(run);
    const int steps = atoi(argv[2]);
    uint8_t *split = NULL; /* touch at the last rebuild */
    int cap = 0;
    long rebuilds = -1, nsteps = 0, nrebuilt = 0, late = 0, apart = 0, pairs = 0, most = 0;
    for (int s = 0; s < steps; s++) {
        if (tg_sim_step(sim, 1, &err) != TG_OK) {
            fprintf(stderr, "latepairs: %s\n", err.msg);
            return 1;
        }
        const tg_pairs *P = &sim->p;
        if (sim->rebuilds != rebuilds) {
            if (P->n > cap) {
                uint8_t *t = realloc(split, (size_t)P->n);
                if (!t) {
                    fprintf(stderr, "latepairs: out of memory\n");
                    return 1;
                }
                split = t;
                cap = P->n;
            }
            if (P->n > 0)
                memcpy(split, P->touch, (size_t)P->n);
            rebuilds = sim->rebuilds;
            nrebuilt++;
            continue;
        }
        long l = 0, a = 0;
        for (int p = 0; p < P->n; p++) {
            a += !split[p];
            l += (!split[p]) & P->touch[p];
        }
        late += l;
        apart += a;
        pairs += P->n;
        most = l > most ? l : most;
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
    free(split);
    tg_run_free(run);
    return 0;
}
