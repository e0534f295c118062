/* abstep.c: two builds of the library in one process, each stepping its own
 * copy of a settled state, in turn every SEG steps (bench/abstep.sh links it
 * against the two libraries with their symbols renamed A_tg_* and B_tg_*).
 *
 * On this machine a process's speed swings by up to 1.6x between seconds,
 * so two programs run one after the other (bench/ab.sh) need many runs to
 * tell a 5% change from the noise. Here both builds see the same seconds:
 * the ratio of each pair of segments (B's time over A's) moves far less
 * than either time. Only the public API is used, so the two builds may lay
 * out their structs differently.
 *
 *   abstep STATE THREADS SEG NSEG
 */
#include "tangle.h"
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#define DECLARE(P)                                                                            \
    tg_status P##tg_run_load(const char *path, const char *outdir, tg_run **out,             \
                                    tg_error *err);                                           \
    void P##tg_run_set_threads(tg_run *run, int threads);                                     \
    tg_sim *P##tg_run_sim(tg_run *run);                                                       \
    void P##tg_run_free(tg_run *run);                                                         \
    tg_status P##tg_sim_step(tg_sim *sim, long nsteps, tg_error *err);                        \
    void P##tg_sim_request_rebuild(tg_sim *sim);                                              \
    uint64_t P##tg_sim_state_hash(const tg_sim *sim);
DECLARE(A_)
DECLARE(B_)

#define MAXSEG 10000

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

int main(int argc, char **argv)
{
    if (argc != 5) {
        fprintf(stderr, "usage: abstep STATE THREADS SEG NSEG\n");
        return 2;
    }
    const int threads = atoi(argv[2]), seg = atoi(argv[3]), nseg = atoi(argv[4]);
    if (threads < 1 || seg < 1 || nseg < 1 || nseg > MAXSEG) {
        fprintf(stderr, "abstep: THREADS and SEG at least 1, NSEG 1 to %d\n", MAXSEG);
        return 2;
    }
    tg_run *ra = NULL, *rb = NULL;
    tg_error err = {0};
    if (A_tg_run_load(argv[1], NULL, &ra, &err) != TG_OK ||
        B_tg_run_load(argv[1], NULL, &rb, &err) != TG_OK) {
        fprintf(stderr, "abstep: %s\n", err.msg);
        return 1;
    }
    A_tg_run_set_threads(ra, threads);
    B_tg_run_set_threads(rb, threads);
    tg_sim *a = A_tg_run_sim(ra), *b = B_tg_run_sim(rb);
    /* as the benchmark does: a rebuild puts the spheres in cell order */
    A_tg_sim_request_rebuild(a);
    B_tg_sim_request_rebuild(b);
    if (A_tg_sim_step(a, 20, &err) != TG_OK || B_tg_sim_step(b, 20, &err) != TG_OK) {
        fprintf(stderr, "abstep: %s\n", err.msg);
        return 1;
    }
    static double ta[MAXSEG], tb[MAXSEG], ratio[MAXSEG];
    for (int k = 0; k < nseg; k++) {
        /* which build goes first alternates, so neither always finds the
         * caches as the other left them */
        tg_sim *first = k % 2 ? b : a, *second = k % 2 ? a : b;
        double t0 = now();
        tg_status s1 = (k % 2 ? B_tg_sim_step : A_tg_sim_step)(first, seg, &err);
        double t1 = now();
        tg_status s2 = (k % 2 ? A_tg_sim_step : B_tg_sim_step)(second, seg, &err);
        double t2 = now();
        if (s1 != TG_OK || s2 != TG_OK) {
            fprintf(stderr, "abstep: %s\n", err.msg);
            return 1;
        }
        ta[k] = 1e3 * (k % 2 ? t2 - t1 : t1 - t0) / seg;
        tb[k] = 1e3 * (k % 2 ? t1 - t0 : t2 - t1) / seg;
        ratio[k] = tb[k] / ta[k];
    }
    double mina = ta[0], minb = tb[0], suma = 0.0, sumb = 0.0;
    for (int k = 0; k < nseg; k++) {
        mina = ta[k] < mina ? ta[k] : mina;
        minb = tb[k] < minb ? tb[k] : minb;
        suma += ta[k];
        sumb += tb[k];
    }
    qsort(ratio, (size_t)nseg, sizeof *ratio, cmp_double);
    const int same = A_tg_sim_state_hash(a) == B_tg_sim_state_hash(b);
    printf("A: best %.3f mean %.3f ms/step; B: best %.3f mean %.3f ms/step; "
           "B/A median %.4f, quartiles %.4f %.4f, of %d segments of %d steps; states %s\n",
           mina, suma / nseg, minb, sumb / nseg, ratio[nseg / 2], ratio[nseg / 4],
           ratio[(3 * nseg) / 4], nseg, seg, same ? "bitwise equal" : "DIFFER");
    A_tg_run_free(ra);
    B_tg_run_free(rb);
    return 0;
}
