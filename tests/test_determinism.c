/* Same case, seed and thread count: bitwise the same results (SPEC §3);
 * and the health guard stops a blow-up, leaving the last good checkpoint.
 *
 * All runs use the tests' own case (tg_test_case_text, spawn_util.h) with
 * a few keys overridden. TG_SIMD, TG_BLOCK_PAIRS, TG_CUTS and TG_LANES
 * below are the tuning fields of tg_sim_params by the names of the
 * environment variables that the tangle program reads them from
 * (tg_sim_params_tune).
 * (1) Two runs of a small case that fills, settles and discharges (100
 *     clusters, 0.4 m vessel, 1.6 s, 2 threads), one by the tangle program
 *     in its own process and one here through the library, give bitwise
 *     equal timeseries.csv and clusters.csv, and summary.txt equal but for
 *     its wall-clock lines.
 * (2) The same bed in a 0.6 m vessel with 400 clusters (batches every
 *     0.15 s) after 0.5 s (10^4 steps; 0.42 s under sanitizers): more than
 *     256 clusters, so that the per-body loops run in parallel too,
 *     hundreds of sphere contacts, wall contacts and neighbour rebuilds.
 *     tg_sim_state_hash is
 *     the same at 1, 2 and 3 threads: forces are summed in a fixed order;
 *     and the same with the pair pass capped (TG_SIMD) at x86-64-v3 and at
 *     the baseline instruction set: its vector lanes round like scalar code.
 *     The runs follow one another in this process, each on a heap that the
 *     one before left full of stale data, so that a read of memory the
 *     state does not own shows as a difference (or a crash).
 * (2b) The force pass's record rings (tg_sched in src/step/sim.h): a deep
 *     narrow bed of 1,500 spheres (0.2 m vessel) filling for 1 s (0.8 s
 *     under sanitizers), with the blocks cut to 16 pairs (TG_BLOCK_PAIRS)
 *     so that a small bed's records go to rings, deferred bodies included:
 *     the state hash at 1, 2 and 3 threads equals that of the default
 *     blocks (one array of records for a bed this small) at 1 thread, and
 *     the last schedule of the 2- and 3-thread runs (2 only, sanitized) did
 *     use rings: the test exercises what it checks. The force pass's ranges
 *     and the neighbour scan's shares are cut by each thread's measured pace
 *     (src/core/pace.c: so differently in every run); with TG_CUTS=jitter they are
 *     cut at random at every step instead, and
 *     the hash at 2 and 3 threads (2 only, sanitized) must again equal the
 *     1-thread one; the cuts are sampled every 0.05 s of the run and must
 *     have moved from the even cut at least once: where a range ends changes
 *     nothing in what is computed. Nor in the late contacts (the pairs apart
 *     at a rebuild that touch before the next: sim.h, tg_late), which each
 *     range keeps in a list of its own: the samples must find some past the
 *     first range.
 * (2c) The bodies' first half step in vector lanes (src/physics/advance.h): a
 *     cluster bed (the NO_SQUISH rotation), a sphere bed (the spherical
 *     top's) and a bed of both (lanes of either kind in one chunk: the lanes
 *     compute only the kinds a chunk holds) after 0.3 s of filling (0.2 s sanitized), every fourth body then
 *     spun up to 1,500 rad/s, beyond the sin/cos series that the lanes use,
 *     and every fourth from the third given a quaternion off unit length
 *     (|q|^2 = 1.002, the renormalisation's rare arm), so that those bodies
 *     are left to the scalar way; 200 steps on. The
 *     state hash with the lanes equals that with every body the scalar way
 *     (TG_LANES=0), at 1 and 2 threads and with the lanes at the baseline
 *     instruction set; and the lanes did leave some bodies, not all, to the
 *     scalar way: the test exercises both.
 * (3) Health guard, injected NaN: after 0.3 s a cluster's velocity (then,
 *     in a second run, another's angular velocity) is set to NaN;
 *     tg_run_execute must return TG_EHEALTH within one step, with a
 *     message naming that cluster's id and the time.
 * (4) Health guard, dt too large: dt = 1 ms (allowed past validation with
 *     time.max_dt_rayleigh = 1; that is 0.91 of the Rayleigh time) and
 *     clusters dropped from a 3 m vessel at 5 m/s: the run stops with
 *     TG_EHEALTH and a message naming the cause ("overlap" or "speed") and
 *     the time. The checkpoint.bin left (interval 0.05 s) is accepted by
 *     tg_run_resume, is the last one before the failure (t_fail - 0.05 s -
 *     dt <= t_ckpt < t_fail), and carrying on from it fails again at the
 *     same time with the same message. The tangle program on the same case
 *     exits with status 3, says "overlap" or "speed" on stderr, writes no
 *     summary.txt and leaves a checkpoint that is accepted.
 */
#include "check.h"
#include "spawn_util.h"
#include "step/sim.h"
#include "tangle.h"
#include <math.h>

static char base[2048], case_path[2200];

/* All on the tests' own case, tg_test_case_text() in spawn_util.h. */
static const char *small_sets[] = {"run.threads=2", "run.checkpoint_interval=0"};
static const char *small_sets_san[] = {"run.threads=2", "run.checkpoint_interval=0",
                                       "particles.count=60", "run.end_time=1.3"};
#define NSMALL (sizeof small_sets / sizeof small_sets[0])
#define NSMALL_SAN (sizeof small_sets_san / sizeof small_sets_san[0])

static const char *blowup_sets[] = {
    "vessel.height=3", "fill.mode=top", "fill.insert_speed=5", "time.dt=1e-3",
    "time.max_dt_rayleigh=1", "run.end_time=1.5", "run.checkpoint_interval=0.05",
};
#define NBLOW (sizeof blowup_sets / sizeof blowup_sets[0])

static int same_file(const char *d1, const char *d2, const char *name, int summary)
{
    char p1[4096], p2[4096];
    snprintf(p1, sizeof p1, "%s/%s", d1, name);
    snprintf(p2, sizeof p2, "%s/%s", d2, name);
    size_t n1, n2;
    char *a = tg_read_file(p1, &n1), *b = tg_read_file(p2, &n2);
    int same = a && b && (summary ? tg_summary_equal(a, b) : (n1 == n2 && !memcmp(a, b, n1)));
    if (a && b && !same && !summary)
        printf("     %s: %zu vs %zu bytes\n", name, n1, n2);
    free(a);
    free(b);
    return same;
}

static tg_status load(const char **sets, int n, tg_case *c)
{
    tg_error err = {0};
    tg_status st = tg_case_load(case_path, n, (char **)sets, c, &err);
    if (st != TG_OK)
        printf("FAIL case: %s\n", err.msg);
    return st;
}

/* (1) */
static void two_runs(void)
{
    const char **sets = tg_sanitized() ? small_sets_san : small_sets;
    int nsets = tg_sanitized() ? (int)NSMALL_SAN : (int)NSMALL;
    char d1[4096], d2[4096], errp[4096];
    snprintf(d1, sizeof d1, "%s/run-cli", base);
    snprintf(d2, sizeof d2, "%s/run-lib", base);
    snprintf(errp, sizeof errp, "%s/run-cli.stderr", base);
    tg_args a = {0};
    tg_args_run(&a, case_path, d1, nsets, sets);
    int rc = tg_run_cmd(&a, NULL, errp);
    tg_args_free(&a);
    CHECK_ABS("run 1 (tangle run, 2 threads): exit status", rc, 0, 0);
    if (rc)
        tg_print_file("     stderr: ", errp);

    tg_case c;
    if (load(sets, nsets, &c) != TG_OK)
        return;
    tg_run *run;
    tg_error err = {0};
    tg_status st = tg_run_create(&c, d2, &run, &err);
    if (st == TG_OK) {
        st = tg_run_execute(run, 0.0, &err);
        tg_run_free(run);
    }
    CHECK_ABS("run 2 (library, 2 threads): status", st, TG_OK, 0);
    if (st)
        printf("     %s\n", err.msg);
    CHECK("two runs: timeseries.csv bitwise equal", same_file(d1, d2, "timeseries.csv", 0));
    CHECK("two runs: clusters.csv bitwise equal", same_file(d1, d2, "clusters.csv", 0));
    CHECK("two runs: summary.txt equal but for wall_time_s, sphere_steps_per_s",
          same_file(d1, d2, "summary.txt", 1));
}

/* The tuning of the runs below, set as the tangle program sets it from the
 * environment variables of the same names (tg_sim_params_tune): each knob
 * keeps its value until it is set again. */
static tg_sim_params knobs;
static void knob(const char *var, const char *val)
{
    if (tg_sim_params_tune(&knobs, var, val) != 1) {
        printf("FAIL %s is not a tuning variable\n", var);
        tg_check_failures++;
    }
}

/* A run of case c at that many threads, with the tuning variable var set
 * to val (or unset: val NULL); NULL, counted as a failure, if it cannot be
 * made. */
static tg_run *start_run(const tg_case *c, const char *var, const char *val, int threads)
{
    knob(var, val);
    tg_run *run;
    tg_error err = {0};
    if (tg_run_create(c, NULL, &run, &err) != TG_OK) {
        printf("FAIL create: %s\n", err.msg);
        tg_check_failures++;
        return NULL;
    }
    tg_run_set_threads(run, threads);
    tg_sim_tune(tg_run_sim(run), &knobs);
    return run;
}

/* (2) */
static void threads(void)
{
    const char *sets[] = {"vessel.diameter=0.6", "particles.count=400", "fill.interval=0.15",
                          "run.end_time=2", "run.checkpoint_interval=0"};
    double t_stop = tg_sanitized() ? 0.42 : 0.5;
    tg_case c;
    if (load(sets, 5, &c) != TG_OK)
        return;
    /* runs: 1, 2, 3 threads at the widest pair pass the processor has, then
     * the pair pass capped at x86-64-v3 and at the baseline (TG_SIMD) */
    const int run_threads[5] = {1, 2, 3, 2, 1};
    const char *run_simd[5] = {NULL, NULL, NULL, "3", "0"};
    uint64_t h[5] = {0};
    for (int k = 0; k < 5; k++) {
        int th = run_threads[k];
        tg_run *run = start_run(&c, "TG_SIMD", run_simd[k], th);
        if (!run)
            return;
        tg_error err = {0};
        double w0 = tg_wall_now();
        tg_status st = tg_run_execute(run, t_stop, &err);
        tg_sim *sim = tg_run_sim(run);
        tg_sim_stats s;
        tg_sim_get_stats(sim, &s);
        h[k] = tg_sim_state_hash(sim);
        printf("     %d thread%s, pair pass %s: t = %.4f s, %ld steps, %d clusters, %d contacts, "
               "%d wall contacts, %ld rebuilds, hash %016llx (%.1f s)\n",
               th, th > 1 ? "s" : "", tg_sim_simd_name(sim), tg_sim_time(sim), s.steps,
               tg_sim_body_count(sim), s.contacts, s.wall_contacts, s.rebuilds,
               (unsigned long long)h[k], tg_wall_now() - w0);
        char what[200];
        snprintf(what, sizeof what, "run %d (%d threads): tg_run_execute status", k + 1, th);
        CHECK_ABS(what, st, TG_OK, 0);
        if (k == 0) {
            /* what the test needs to mean anything */
            CHECK("more than 256 clusters (per-body loops run in parallel)", tg_sim_body_count(sim) > 256);
            CHECK("at least 200 sphere-sphere contacts", s.contacts >= 200);
            CHECK("wall contacts", s.wall_contacts > 0);
            CHECK("neighbour rebuilds", s.rebuilds > 10);
        }
        tg_run_free(run);
    }
    knob("TG_SIMD", NULL);
    CHECK("state hash: 2 threads == 1 thread", h[1] == h[0]);
    CHECK("state hash: 3 threads == 1 thread", h[2] == h[0]);
    CHECK("state hash: pair pass at x86-64-v3 (or less), 2 threads == widest, 1 thread", h[3] == h[0]);
    CHECK("state hash: pair pass at the baseline, 1 thread == widest, 1 thread", h[4] == h[0]);
}

/* (2b) */
static void rings(void)
{
    const char *sets[] = {"vessel.diameter=0.2", "vessel.outlet_diameter=0.1",
                          "vessel.height=1.6", "particles.shapes=sphere",
                          "particles.count=1500", "fill.interval=0.15",
                          "fill.region_height=0.6", "run.end_time=2", "run.checkpoint_interval=0"};
    const double t_stop = tg_sanitized() ? 0.8 : 1.0;
    tg_case c;
    if (load(sets, 9, &c) != TG_OK)
        return;
    const int run_threads[4] = {1, 1, 2, 3};
    const char *run_block[4] = {NULL, "16", "16", "16"};
    uint64_t h[4] = {0};
    int ring[4] = {0}, nrun = tg_sanitized() ? 3 : 4;
    for (int k = 0; k < nrun; k++) {
        tg_run *run = start_run(&c, "TG_BLOCK_PAIRS", run_block[k], run_threads[k]);
        if (!run)
            return;
        tg_error err = {0};
        tg_status st = tg_run_execute(run, t_stop, &err);
        tg_sim *sim = tg_run_sim(run);
        const tg_sched *K = &sim->sched;
        h[k] = tg_sim_state_hash(sim);
        ring[k] = K->ring;
        printf("     %d thread%s, blocks of <= %d pairs: %d pairs in %d blocks, records %s "
               "(span %d blocks), hash %016llx\n",
               run_threads[k], run_threads[k] > 1 ? "s" : "", sim->block, K->np, K->nblk,
               K->ring ? "in rings" : "in one array", K->span, (unsigned long long)h[k]);
        char what[200];
        snprintf(what, sizeof what, "rings run %d: tg_run_execute status", k + 1);
        CHECK_ABS(what, st, TG_OK, 0);
        tg_run_free(run);
    }
    /* ranges cut at random at every step */
    const int jit_threads[2] = {2, 3};
    const int njit = tg_sanitized() ? 1 : 2;
    knob("TG_CUTS", "jitter");
    for (int k = 0; k < njit; k++) {
        tg_run *run = start_run(&c, "TG_BLOCK_PAIRS", "16", jit_threads[k]);
        if (!run)
            break;
        tg_error err = {0};
        tg_status st = TG_OK;
        int moved = 0, samples = 0, late = 0, late_far = 0;
        for (double t = 0.05; t < t_stop + 1e-9 && st == TG_OK; t += 0.05) {
            st = tg_run_execute(run, t < t_stop ? t : t_stop, &err);
            const tg_sim *sim = tg_run_sim(run);
            const tg_sched *K = &sim->sched;
            for (int r = 1; r < K->nt; r++) {
                moved |= K->cut[r] != (int)((long)K->nblk * r / K->nt);
                late_far += r < sim->late.nlist ? sim->late.cur[r].n : 0;
            }
            late += sim->late.n;
            samples++;
        }
        uint64_t hj = tg_sim_state_hash(tg_run_sim(run));
        printf("     %d threads, blocks of <= 16 pairs, ranges cut at random: %s in %d samples, "
               "%d late contacts in them (%d found past the first range), hash %016llx\n",
               jit_threads[k], moved ? "cuts moved" : "cuts never moved", samples, late,
               late_far, (unsigned long long)hj);
        char what[200];
        snprintf(what, sizeof what, "rings, random cuts, %d threads: tg_run_execute status",
                 jit_threads[k]);
        CHECK_ABS(what, st, TG_OK, 0);
        snprintf(what, sizeof what, "rings: random cuts, %d threads == default blocks, 1 thread",
                 jit_threads[k]);
        CHECK(what, hj == h[0]);
        snprintf(what, sizeof what, "rings: random cuts, %d threads: the cuts did move",
                 jit_threads[k]);
        CHECK(what, moved);
        snprintf(what, sizeof what,
                 "rings: random cuts, %d threads: late contacts (sim.h, tg_late) found past "
                 "the first range",
                 jit_threads[k]);
        CHECK(what, late_far > 0);
        tg_run_free(run);
    }
    knob("TG_CUTS", NULL);
    knob("TG_BLOCK_PAIRS", NULL);
    CHECK("rings: blocks of 16 pairs, 1 thread == default blocks", h[1] == h[0]);
    CHECK("rings: blocks of 16 pairs, 2 threads == default blocks", h[2] == h[0]);
    CHECK("rings: the 2-thread run's records were in rings", ring[2] > 0);
    if (nrun > 3) {
        CHECK("rings: blocks of 16 pairs, 3 threads == default blocks", h[3] == h[0]);
        CHECK("rings: the 3-thread run's records were in rings", ring[3] > 0);
    }
}

/* (2c) */
static void lanes_case(const char *shape, int count)
{
    char sh[64], cnt[64];
    snprintf(sh, sizeof sh, "particles.shapes=%s", shape);
    snprintf(cnt, sizeof cnt, "particles.count=%d", count);
    const char *sets[] = {"run.checkpoint_interval=0", sh, cnt, "fill.interval=0.1"};
    tg_case c;
    if (load(sets, 4, &c) != TG_OK)
        return;
    const double t_fill = tg_sanitized() ? 0.2 : 0.3;
    const int run_threads[4] = {1, 1, 2, 1};
    const char *var[4] = {"TG_LANES", "TG_LANES", "TG_LANES", "TG_SIMD"};
    const char *val[4] = {NULL, "0", NULL, "0"};
    uint64_t h[4] = {0};
    long scalar[4] = {0}, advances = 0;
    for (int k = 0; k < 4; k++) {
        tg_run *run = start_run(&c, var[k], val[k], run_threads[k]);
        if (!run)
            return;
        tg_error err = {0};
        tg_status st = tg_run_execute(run, t_fill, &err);
        tg_sim *sim = tg_run_sim(run);
        const int nb = tg_sim_body_count(sim);
        for (int b = 0; b < nb; b += 4) {
            tg_body_state s;
            tg_sim_body_get(sim, b, &s);
            double w[3] = {1500.0 * (b % 3 == 0), 1500.0 * (b % 3 == 1), 1500.0 * (b % 3 == 2)};
            tg_sim_body_set_velocity(sim, b, s.vel, w);
        }
        /* and every fourth body from the third off unit length by 2e-3 in
         * |q|^2, so that its renormalisation takes the rare arm, which the
         * lanes also leave to the scalar way (src/core/rotation.h) */
        for (int b = 2; b < nb; b += 4) {
            tg_quat *q = &sim->b.q[b];
            *q = (tg_quat){1.001 * q->w, 1.001 * q->x, 1.001 * q->y, 1.001 * q->z};
        }
        const long before = sim->advanced_scalar;
        if (st == TG_OK)
            st = tg_sim_step(sim, 200, &err);
        h[k] = tg_sim_state_hash(sim);
        scalar[k] = sim->advanced_scalar - before;
        advances = 200L * nb;
        printf("     %s bed, %d thread%s, %s=%s: %d bodies, %ld of %ld body steps the scalar way, "
               "hash %016llx\n", shape, run_threads[k], run_threads[k] > 1 ? "s" : "", var[k],
               val[k] ? val[k] : "(unset)", nb, scalar[k], advances, (unsigned long long)h[k]);
        char what[200];
        snprintf(what, sizeof what, "lanes, %s bed, run %d: status", shape, k + 1);
        CHECK_ABS(what, st, TG_OK, 0);
        tg_run_free(run);
    }
    knob("TG_LANES", NULL);
    knob("TG_SIMD", NULL);
    char what[200];
    snprintf(what, sizeof what, "lanes, %s bed: lanes == every body the scalar way, 1 thread", shape);
    CHECK(what, h[0] == h[1]);
    snprintf(what, sizeof what, "lanes, %s bed: 2 threads == 1 thread", shape);
    CHECK(what, h[2] == h[0]);
    snprintf(what, sizeof what, "lanes, %s bed: lanes at the baseline == widest", shape);
    CHECK(what, h[3] == h[0]);
    snprintf(what, sizeof what, "lanes, %s bed: the lanes left some body steps to the scalar way, not all", shape);
    CHECK(what, scalar[0] > 0 && scalar[0] < advances && scalar[1] == advances);
}

/* (3) */
static void nan_injection(int omega)
{
    const char **sets = small_sets;
    tg_case c;
    if (load(sets, (int)NSMALL, &c) != TG_OK)
        return;
    c.threads = 1;
    tg_run *run;
    tg_error err = {0};
    tg_run_create(&c, NULL, &run, &err);
    tg_status st = tg_run_execute(run, 0.3, &err);
    CHECK_ABS(omega ? "NaN omega: 0.3 s run first" : "NaN velocity: 0.3 s run first", st, TG_OK, 0);
    tg_sim *sim = tg_run_sim(run);
    int idx = omega ? tg_sim_body_count(sim) / 2 : 0;
    tg_body_state b;
    tg_sim_body_get(sim, idx, &b);
    double v[3] = {b.vel[0], b.vel[1], b.vel[2]}, w[3] = {b.omega[0], b.omega[1], b.omega[2]};
    if (omega) w[1] = NAN;
    else v[2] = NAN;
    tg_sim_body_set_velocity(sim, idx, v, w);
    long steps0 = 0;
    tg_sim_stats s;
    tg_sim_get_stats(sim, &s);
    steps0 = s.steps;
    memset(&err, 0, sizeof err);
    st = tg_run_execute(run, 0.4, &err);
    tg_sim_get_stats(sim, &s);
    printf("     %s of cluster %lld (index %d): %s\n", omega ? "NaN omega" : "NaN velocity", (long long)b.id, idx, err.msg);
    char what[300], want[64], tw[64];
    snprintf(what, sizeof what, "%s: tg_run_execute returns TG_EHEALTH", omega ? "NaN omega" : "NaN velocity");
    CHECK_ABS(what, st, TG_EHEALTH, 0);
    snprintf(what, sizeof what, "%s: stopped within one step", omega ? "NaN omega" : "NaN velocity");
    CHECK_ABS(what, s.steps - steps0, 1, 0);
    snprintf(want, sizeof want, "cluster %lld ", (long long)b.id);
    snprintf(tw, sizeof tw, "t = %.6f s", tg_sim_time(sim));
    snprintf(what, sizeof what, "%s: message names '%s' and '%s'", omega ? "NaN omega" : "NaN velocity", want, tw);
    CHECK(what, strstr(err.msg, want) && strstr(err.msg, tw));
    tg_run_free(run);
}

/* The time a health message states ("at t = X s"), -1 if none. */
static double msg_time(const char *msg)
{
    const char *p = strstr(msg, "t = ");
    return p ? strtod(p + 4, NULL) : -1.0;
}

/* (4) */
static void blowup(void)
{
    tg_case c;
    if (load(blowup_sets, (int)NBLOW, &c) != TG_OK)
        return;
    char dir[4096];
    snprintf(dir, sizeof dir, "%s/blowup", base);
    tg_run *run;
    tg_error err = {0};
    tg_run_create(&c, dir, &run, &err);
    tg_status st = tg_run_execute(run, 0.0, &err);
    double t_fail = tg_sim_time(tg_run_sim(run));
    char msg1[1024];
    snprintf(msg1, sizeof msg1, "%s", err.msg);
    tg_run_free(run);
    printf("     dt = 1 ms: %s\n", msg1);
    CHECK_ABS("dt too large: tg_run_execute returns TG_EHEALTH", st, TG_EHEALTH, 0);
    CHECK("dt too large: message names the cause (overlap or speed)", strstr(msg1, "overlap") || strstr(msg1, "speed"));
    char what[300];
    snprintf(what, sizeof what, "dt too large: message states the time of the failure (t = %.6f s)", t_fail);
    CHECK_ABS(what, msg_time(msg1), t_fail, 1e-6);
    CHECK("dt too large: it failed after some checkpoints (t > 0.2 s)", t_fail > 0.2);

    tg_run *r2;
    memset(&err, 0, sizeof err);
    st = tg_run_resume(dir, &r2, &err);
    CHECK_ABS("dt too large: checkpoint.bin left is accepted by tg_run_resume", st, TG_OK, 0);
    if (st != TG_OK) {
        printf("     %s\n", err.msg);
        return;
    }
    double t_ck = tg_sim_time(tg_run_sim(r2));
    snprintf(what, sizeof what, "dt too large: checkpoint is the last good one: t_fail - t_ckpt = %.4f s in (0, %g]",
             t_fail - t_ck, c.checkpoint_interval + c.dt);
    CHECK(what, t_ck < t_fail && t_fail - t_ck <= c.checkpoint_interval + c.dt + 1e-9);
    memset(&err, 0, sizeof err);
    st = tg_run_execute(r2, 0.0, &err);
    CHECK_ABS("dt too large: resumed from the checkpoint, fails again: TG_EHEALTH", st, TG_EHEALTH, 0);
    CHECK_ABS("dt too large: ... at the same time", tg_sim_time(tg_run_sim(r2)), t_fail, 0);
    CHECK("dt too large: ... with the same message", !strcmp(err.msg, msg1));
    tg_run_free(r2);

    /* the program: exit status 3 */
    char d3[4096], errp[4096], p[4200];
    snprintf(d3, sizeof d3, "%s/blowup-cli", base);
    snprintf(errp, sizeof errp, "%s/blowup-cli.stderr", base);
    tg_args a = {0};
    tg_args_run(&a, case_path, d3, (int)NBLOW, blowup_sets);
    int rc = tg_run_cmd(&a, NULL, errp);
    tg_args_free(&a);
    CHECK_ABS("tangle run, dt too large: exit status 3", rc, 3, 0);
    CHECK("tangle run, dt too large: stderr names overlap or speed",
          tg_file_contains(errp, "overlap") || tg_file_contains(errp, "speed"));
    snprintf(p, sizeof p, "%s/summary.txt", d3);
    CHECK("tangle run, dt too large: no summary.txt written", !tg_exists(p));
    snprintf(p, sizeof p, "%s/clusters.csv", d3);
    CHECK("tangle run, dt too large: no clusters.csv written", !tg_exists(p));
    memset(&err, 0, sizeof err);
    st = tg_run_resume(d3, &r2, &err);
    CHECK_ABS("tangle run, dt too large: its checkpoint is accepted", st, TG_OK, 0);
    if (st == TG_OK)
        tg_run_free(r2);
}

int main(int argc, char **argv)
{
    (void)argc;
    setvbuf(stdout, NULL, _IOLBF, 0); /* the log survives a crash */
    /* Several threads on a loaded machine: OpenMP's default busy-waiting at
     * barriers can make a run many times slower. Passive waiting changes
     * the speed only (results must not depend on it); libgomp reads the
     * variable when it loads, hence the re-exec. */
    if (!getenv("OMP_WAIT_POLICY")) {
        setenv("OMP_WAIT_POLICY", "PASSIVE", 1);
        execv("/proc/self/exe", argv);
    }
    if (tg_make_tmpdir("tg_determinism", base, sizeof base)) {
        perror("mkdtemp");
        return 1;
    }
    printf("working in %s%s\n", base, tg_sanitized() ? " (sanitized: smaller cases)" : "");
    if (tg_write_test_case(base, case_path, sizeof case_path)) {
        CHECK("writing the case file", 0);
        return check_done();
    }
    two_runs();
    threads();
    rings();
    lanes_case("u(2:6,90)", 100);
    lanes_case("sphere", 400);
    lanes_case("sphere 0.5, u(2:6,90) 0.5", 200);
    nan_injection(0);
    nan_injection(1);
    blowup();
    return tg_leave_workdir(base, check_done());
}
