/* bench.c: tangle_bench, the fixed benchmark scenes of docs/performance.md.
 *
 *   tangle_bench [--quick] [--scene NAME] [--steps N] [--threads LIST]
 *                [--repeat N] [--cache DIR] [--prepare] [--list]
 *
 * Every scene is built with the same code as a run (case file -> tg_run ->
 * fill -> settle) and timed at 1 and 2 threads. Each timing prints one line
 *   bench NAME spheres N threads T steps S wall_s W sphere_steps_per_s X
 * followed by where the time went (tg_sim_get_profile) and, per scene, the
 * memory; a summary closes the output.
 *
 * Scenes
 *   bed-spheres   ~24,000 spheres, R = 15 mm, in the 0.6 m vessel of the
 *                 quick case (Table 1 material, dt = 5e-5 s), filled
 *                 (fill.mode = follow) and settled; then 2,000 steps of the
 *                 settled bed, shutter closed.
 *   bed-clusters  the same with ~3,000 u(2:6,90) clusters (~24,000 spheres).
 *   discharge     the quick case (cases/quick.ini) from its settled state:
 *                 the outlet opens and N steps of discharge are timed
 *                 through tg_run_execute (protocol included).
 *   scaling-25k, scaling-100k, scaling-400k
 *                 the clusters bed at ~25k, ~100k and ~400k spheres: the
 *                 bed-clusters bed itself, and the same bed in a vessel 2
 *                 and 4 times as wide with 4 and 16 times the clusters,
 *                 each filled and settled alike, so that the three hold
 *                 the same depth of clusters at rest.
 *   scaling-copies
 *                 16 copies of the 25k bed stepped in turn, one step each:
 *                 the 25k bed's work with the 400k bed's working set
 *                 (SCALING_COPIES below).
 *   paper-fill, paper-flow
 *                 the paper's case (cases/paper/u90-2-6-out0.8.ini: 1.8 m
 *                 bed, 0.8 m outlet, u(2:6,90) clusters of 15 mm spheres)
 *                 half filled (made to t = 6.4 s, ~100,000 spheres); then
 *                 1,000 steps through tg_run_execute going on filling
 *                 (paper-fill), or discharging (paper-flow: the fill stopped
 *                 where it was, the outlet opened at once and 0.3 s of
 *                 discharge run before, so that the stream below the outlet
 *                 is all there). The summary turns their rates into hours
 *                 for the paper's whole case.
 *   machine lines before the first timing and after the last: what this
 *                 shared machine gives a second thread then (machine.c).
 *   outputs       what the progress line, the time series and snapshots
 *                 cost: the quick case's discharge for a fixed simulated
 *                 interval with the outputs at their default intervals,
 *                 against the same with no output directory and
 *                 output_interval huge.
 *
 * Settled states are made once, by simulation, and cached as checkpoints
 * (tg_checkpoint_write) under DIR (default: bench-cache/ beside this
 * program, e.g. build/bench-cache/). The file name carries a hash of the
 * scene's definition, so a changed definition makes a new state. Delete the
 * folder to make them again.
 *
 * Each timing runs in a child process of its own, so that the peak RSS that
 * wait4 reports (ru_maxrss) is that of one run; a scene's peak is the
 * largest of its timings'. Making a missing state runs in a
 * child of its own before, so it does not count in the timed scene's peak.
 * Internal headers: the benchmark reads the profile timers and the sizes of
 * the arrays, and uses tg_run_load and tg_checkpoint_write (io/run_files.h, io/checkpoint.h).
 */
#include "machine.h"
#include "bed/bed.h"
#include "io/checkpoint.h"
#include "io/run_files.h"
#include "step/contact.h"
#include <dirent.h>
#include <errno.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/select.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

/* ---- small helpers -------------------------------------------------------- */

static long rss_kib(void)
{
    FILE *f = fopen("/proc/self/statm", "r");
    long size = 0, res = 0;
    if (!f)
        return 0;
    if (fscanf(f, "%ld %ld", &size, &res) != 2)
        res = 0;
    fclose(f);
    return res * (sysconf(_SC_PAGESIZE) / 1024);
}

static int file_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

static uint64_t fnv(uint64_t h, const char *s)
{
    for (; *s; s++) {
        h ^= (unsigned char)*s;
        h *= 0x100000001b3ULL;
    }
    return h;
}

static void cpu_name(char *out, size_t n)
{
    snprintf(out, n, "unknown CPU");
    FILE *f = fopen("/proc/cpuinfo", "r");
    if (!f)
        return;
    char line[512];
    while (fgets(line, sizeof line, f))
        if (!strncmp(line, "model name", 10)) {
            char *c = strchr(line, ':');
            if (c) {
                c++;
                while (*c == ' ' || *c == '\t') c++;
                c[strcspn(c, "\n")] = '\0';
                snprintf(out, n, "%s", c);
            }
            break;
        }
    fclose(f);
}

/* ---- the configuration ---------------------------------------------------- */

#define MAX_OV 40

/* A settled state: the case (embedded quick.ini plus overrides) it is made
 * from by fill and settle, or another state (base) discharged for a while. */
typedef struct state_def {
    const char *name;
    const char *ov[MAX_OV];
    int nov;
    const struct state_def *base; /* made from this state (flow_t) */
    double make_dt;               /* > 0: fill and settle with this step, then
                                     go on at the case's dt (see make_settled) */
    double stop_t;                /* > 0: stop making it at this simulated time
                                     (a bed still filling), not when settled */
    double flow_t;                /* > 0: made from base: its fill
                                     stopped where it is, the outlet opened at
                                     once, then this long of discharge */
} state_def;

/* SC_BED: tg_sim_step, walls closed (SC_COPIES: SCALING_COPIES copies of
 * the state stepped in turn, one step each); SC_DISCHARGE: tg_run_execute, the
 * protocol included, from a settled state (the outlet opens at the first
 * warm-up step), or from one already discharging (flow_t), which goes on;
 * SC_FILL: tg_run_execute from a state still filling, which goes on
 * filling. */
typedef enum { SC_BED, SC_COPIES, SC_DISCHARGE, SC_FILL, SC_OUTPUTS } scene_kind;

/* The 25k bed's work with the 400k bed's working set: enough copies of the
 * 25k bed to hold as many spheres as the 400k bed (16 x 24,000 = 384,000), stepped in
 * turn, so that each copy's state has left the caches by the time it is
 * stepped again, but stays in the last-level cache through its own step
 * (12 MiB): its later passes reuse what the first one brought in. Against
 * scaling-25k it measures one sweep from memory per step; scaling-400k
 * against it, what the step's several passes over a state that fits no
 * cache cost beyond that. */
#define SCALING_COPIES 16

typedef struct {
    const char *name;
    scene_kind kind;
    const state_def *state;
    const char *group; /* "scaling" selects the four scaling-* scenes */
} scene_def;

typedef struct {
    int quick;
    long steps_bed, steps_discharge, steps_scaling, steps_paper, steps_override;
    int warm;
    int resettle;           /* steps at the case's dt after a make_dt settle */
    double outputs_interval;/* s of simulated discharge, outputs scene */
    int outputs_reps;
    int repeat;             /* timings per scene and thread count */
    int threads[4], nthreads;
    char cache[1024];
} config;

static config cfg;

/* The CPUs' busy time and total time so far, in clock ticks, from the first
 * line of /proc/stat; 0 if it cannot be read. */
static int cpu_ticks(double *busy, double *total)
{
    FILE *f = fopen("/proc/stat", "r");
    unsigned long long v[8] = {0};
    int n = f ? fscanf(f, "cpu %llu %llu %llu %llu %llu %llu %llu %llu", &v[0], &v[1], &v[2],
                       &v[3], &v[4], &v[5], &v[6], &v[7])
              : 0;
    if (f)
        fclose(f);
    if (n < 5)
        return 0;
    *total = 0.0;
    for (int k = 0; k < 8; k++)
        *total += (double)v[k];
    *busy = *total - (double)v[3] - (double)v[4]; /* less idle and iowait */
    return 1;
}

/* Threads for making states (not timed): with the machine busy, one thread
 * is much faster than two that keep waiting for each other at barriers.
 * The state does not depend on it (results are bitwise the same at any
 * thread count). Busy is judged from the CPUs' use over the last half
 * second, not from the load average: that one decays over minutes, so the
 * benchmark's own last child (a state made, a timing) kept it above 1, and
 * a fresh clone made its 400k bed at 1 thread on an idle machine (1,563 s;
 * docs/performance.md). */
static int make_threads(void)
{
    long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
    if (ncpu < 2)
        return 1;
    double b0, t0, b1, t1;
    if (cpu_ticks(&b0, &t0)) {
        usleep(500000);
        if (cpu_ticks(&b1, &t1) && t1 > t0) /* others' use, in CPUs */
            return (b1 - b0) / (t1 - t0) * (double)ncpu < 0.5 ? (int)ncpu : 1;
    }
    double l[3];
    if (getloadavg(l, 3) < 1)
        return 1;
    return l[0] < 0.5 * (double)ncpu ? (int)ncpu : 1;
}

/* Full-size definitions. */
/* The beds set every key that matters, so that they do not change when the
 * quick case does: Table 1's material, R = 15 mm, dt = 5e-5 s, the quick
 * case's vessel shape (30-degree cone, 0.36 m outlet) at 0.6 m diameter, a
 * follow fill. They are filled with a taller insertion region than the
 * quick case's (0.8 m every 0.45 s instead of 0.4 m every 0.35 s) and made
 * at dt = 2e-4 s (0.18 of the Rayleigh time; the case check allows 0.3),
 * then re-settled at the case's dt = 5e-5 s (cfg.resettle steps): a settled
 * bed is a mechanical equilibrium whatever the step that got it there, and
 * this makes the states four times cheaper to make. */
/* Table 1's material, for the clusters and the walls (every scene's) */
#define TABLE1_KEYS                                                                           \
    "time.dt=5e-5", "material.youngs_modulus=1e7", "material.poisson_ratio=0.35",                \
        "material.restitution=0.97", "material.friction=0.3", "material.density=1760",           \
        "wall.youngs_modulus=1e7", "wall.poisson_ratio=0.35", "wall.restitution=0.97",           \
        "wall.friction=0.3"
#define TABLE1_NKEYS 10
#define BED_KEYS                                                                              \
    "run.end_time=60", "run.seed=1", "run.output_interval=0.02", "run.snapshot_interval=0",       \
        "run.checkpoint_interval=0", TABLE1_KEYS, "vessel.cone_angle=30",                        \
        "particles.radius=0.015", "fill.mode=follow",                                            \
        "fill.drop_height=0.1", "fill.region_height=0.8", "fill.interval=0.45",                  \
        "settle.rest_speed=0.02", "settle.hold_time=0.1", "discharge.arch_time=2"
#define BED_NKEYS 24 /* each bed adds its outlet: a key may be overridden once */
static state_def st_spheres = {
    "bed-spheres",
    {BED_KEYS, "particles.shapes=sphere", "particles.count=24000", "vessel.diameter=0.6",
     "vessel.height=3.5", "settle.max_time=2", "vessel.outlet_diameter=0.36"},
    BED_NKEYS + 6, NULL, 2e-4, 0, 0};
static state_def st_clusters = {
    "bed-clusters",
    {BED_KEYS, "particles.shapes=u(2:6,90)", "particles.count=3000", "vessel.diameter=0.6",
     "vessel.height=3.5", "settle.max_time=2", "vessel.outlet_diameter=0.36"},
    BED_NKEYS + 6, NULL, 2e-4, 0, 0};
/* The quick case as it is (cases/quick.ini, embedded), made at dt = 1.5e-4 s
 * (0.2 of its Rayleigh time with 10 mm elements), then re-settled at its
 * own dt. */
static state_def st_quick = {"quick", {"run.name=quick"}, 1, NULL, 1.5e-4, 0, 0};
/* The clusters bed at 4 and 16 times the clusters in a vessel 2 and 4 times
 * as wide, filled and settled like bed-clusters (which is the 25k bed):
 * the same material, spheres, fill and depth, so that a sphere-step should
 * cost the same in all three. The cylinder is taller (4.5 m) because a
 * wider 30-degree cone holds less (the 2.4 m bed is 3.45 m deep).
 * Before, the larger beds were stacks of copies of a slab of the 25k bed
 * in a 0.6 m column 14.7 and 54.5 m tall; such a column was not at rest
 * (its upper part fell at up to 1 m/s, closing the seams), so it rebuilt
 * every ~30 steps while the 25k bed did not rebuild at all
 * (docs/performance.md). */
#define SCALED_BED(name, count, diameter, height, settle, outlet)                              \
    {name,                                                                                    \
     {BED_KEYS, "particles.shapes=u(2:6,90)", "particles.count=" count,                       \
      "vessel.diameter=" diameter, "vessel.height=" height, "settle.max_time=" settle,        \
      "vessel.outlet_diameter=" outlet},                                                      \
     BED_NKEYS + 6, NULL, 2e-4, 0, 0}
static state_def st_s100 = SCALED_BED("scaling-100k", "12000", "1.2", "4.5", "2", "0.36");
static state_def st_s400 = SCALED_BED("scaling-400k", "48000", "2.4", "4.5", "2", "0.36");
/* The paper's case as cases/paper/u90-2-6-out0.8.ini sets it (1.8 m bed, 4 m
 * cylinder, 30-degree cone, 0.8 m outlet, 27,000 u(2:6,90) clusters of 15 mm
 * spheres, its fill), made at dt = 2e-4 s like the beds and stopped at t =
 * 6.4 s, half filled (some 13,000 clusters, 100,000 spheres): filling it
 * whole and settling it would add some half an hour (an estimate). */
static state_def st_paper = {
    "paper-half",
    {TABLE1_KEYS, "run.end_time=90", "run.seed=1", "run.output_interval=0.05",
     "run.snapshot_interval=0", "run.checkpoint_interval=0", "vessel.diameter=1.8",
     "vessel.height=4", "vessel.cone_angle=30", "vessel.outlet_diameter=0.8",
     "particles.shapes=u(2:6,90)", "particles.radius=0.015", "particles.count=27000",
     "fill.mode=follow", "fill.drop_height=0.3", "fill.region_height=0.5", "fill.interval=0.6",
     "vessel.remove_depth=0.2", "settle.rest_speed=0.01", "settle.hold_time=0.2",
     "settle.max_time=10", "discharge.arch_time=5", "discharge.layers=8"},
    TABLE1_NKEYS + 22, NULL, 2e-4, 6.4, 0};
/* The same bed discharging: the fill stopped at 6.4 s, the outlet opened at
 * once, then 0.3 s of flow, by when the stream below the outlet is all there
 * (a cluster takes 0.2 s to fall the 0.2 m to removal from rest), which sets
 * the rebuilds' pace: the first 1,000 steps after opening rebuilt 92 times,
 * the steady flow 128-148 times with clusters removed at 0.5 m. */
static state_def st_paper_flow = {"paper-flowing", {""}, 0, &st_paper, 0, 0, 0.3};

/* --quick: small versions of the same scenes, for a smoke run. */
static void make_quick(void)
{
    static state_def qs = {
        "bed-spheres",
        {BED_KEYS, "particles.shapes=sphere", "particles.count=1500", "vessel.diameter=0.3",
         "vessel.outlet_diameter=0.18", "vessel.height=1.0", "settle.max_time=0.3"},
        BED_NKEYS + 6, NULL, 2e-4, 0, 0};
    static state_def qc = {
        "bed-clusters",
        {BED_KEYS, "particles.shapes=u(2:6,90)", "particles.count=120", "vessel.diameter=0.3",
         "vessel.outlet_diameter=0.18", "vessel.height=1.0", "settle.max_time=0.3"},
        BED_NKEYS + 6, NULL, 2e-4, 0, 0};
    static state_def qq = {"quick", {"run.name=quick", "particles.count=120", "settle.max_time=0.3"}, 3, NULL, 1.5e-4, 0, 0};
    static state_def qp = {"paper-half", {"run.name=quick", "particles.count=120"}, 2, NULL, 1.5e-4, 0.3, 0};
    st_spheres = qs;
    st_clusters = qc;
    st_quick = qq;
    st_paper = qp;
    st_paper_flow.flow_t = 0.02;
    /* as the quick bed-clusters, 2 and 4 times the area */
    static state_def q100 = SCALED_BED("scaling-100k", "240", "0.424", "1.0", "0.3", "0.18");
    static state_def q400 = SCALED_BED("scaling-400k", "480", "0.6", "1.0", "0.3", "0.18");
    st_s100 = q100;
    st_s400 = q400;
}

static const scene_def scenes[] = {
    {"bed-spheres", SC_BED, &st_spheres, ""},
    {"bed-clusters", SC_BED, &st_clusters, ""},
    {"discharge", SC_DISCHARGE, &st_quick, ""},
    {"scaling-25k", SC_BED, &st_clusters, "scaling"},
    {"scaling-100k", SC_BED, &st_s100, "scaling"},
    {"scaling-400k", SC_BED, &st_s400, "scaling"},
    {"scaling-copies", SC_COPIES, &st_clusters, "scaling"},
    {"paper-fill", SC_FILL, &st_paper, "paper"},
    {"paper-flow", SC_DISCHARGE, &st_paper_flow, "paper"},
    {"outputs", SC_OUTPUTS, &st_quick, ""},
};
#define NSCENES (int)(sizeof scenes / sizeof scenes[0])

/* The cache file of a state: its name and a hash of what it is made from,
 * the resolved case (every key's value, whatever the file or override that
 * gave it) and how it is made. */
static void state_path(const state_def *s, char *out, size_t n)
{
    uint64_t h = fnv(0xcbf29ce484222325ULL, "tangle-bench-2 " TG_VERSION);
    h = fnv(h, cfg.quick ? " quick" : " full");
    for (const state_def *d = s; d; d = d->base) {
        char t[160];
        /* the words of the stacked beds' definition (gone), kept so that
         * the states cached before stay valid (--quick: 100 and 100) */
        snprintf(t, sizeof t, " %s target 0 relax %d damped %d", d->name,
                 d->base ? (cfg.quick ? 100 : 1000) : 0, d->base ? (cfg.quick ? 100 : 2000) : 0);
        h = fnv(h, t);
        if (d->stop_t > 0) {
            snprintf(t, sizeof t, " stop_t %g", d->stop_t);
            h = fnv(h, t);
        }
        if (d->flow_t > 0) {
            snprintf(t, sizeof t, " flow_t %g", d->flow_t);
            h = fnv(h, t);
        }
        if (d->make_dt > 0) {
            snprintf(t, sizeof t, " make_dt %g resettle %d", d->make_dt, cfg.resettle);
            h = fnv(h, t);
        }
        if (!d->base) {
            tg_case c;
            tg_error err = {0};
            if (tg_case_load(NULL, d->nov, (char **)d->ov, &c, &err) == TG_OK) {
                const unsigned char *p = (const unsigned char *)&c;
                for (size_t i = offsetof(tg_case, name); i < sizeof c; i++) {
                    h ^= p[i];
                    h *= 0x100000001b3ULL;
                }
            } else {
                h = fnv(h, err.msg);
            }
        }
    }
    snprintf(out, n, "%s/%s%s-%016llx.ckpt", cfg.cache, s->name, cfg.quick ? "-quick" : "",
             (unsigned long long)h);
}

/* ---- results, passed from the scene's process to the parent --------------- */

typedef struct {
    char scene[32];
    int kind; /* 0: a timing, 1: the outputs measurement */
    int threads, spheres, bodies;
    long steps, sphere_steps, rebuilds;
    double wall, rate;
    double prof[TG_PROF_N];
    double contacts, wall_contacts, pairs; /* per sphere, at the end */
    long rss_kib, base_kib;
    double alloc[6];   /* bytes: spheres, bodies, pair list, previous list, grid, run */
    long state_bytes;  /* size of the cached state file */
    /* outputs */
    double wall_on, wall_off, out_time, rows, snaps, ckpt_write, sim_time, ckpt_interval;
    double wall_on_all[4], wall_off_all[4];
    int reps;
} result;

static int result_fd = -1;
static long child_base_kib; /* RSS of the scene's process before it loads anything */

static void send_result(const result *r)
{
    if (result_fd >= 0 && write(result_fd, r, sizeof *r) != (ssize_t)sizeof *r)
        fprintf(stderr, "tangle_bench: cannot pass a result to the parent\n");
}

/* What the simulation has allocated, from its capacities (bytes). */
static void alloc_bytes(const tg_run *run, double out[6])
{
    const tg_sim *sim = run->sim;
    const tg_spheres *S = &sim->s;
    const tg_bodies *B = &sim->b;
    /* the arrays of sim.h as of this writing: an estimate if they change */
    double per_sph = 5 * sizeof(int32_t) + 5 * sizeof(double) + sizeof(tg_sphkin);
    double per_slots = TG_WALL_SLOTS * (sizeof(int32_t) + 3 * sizeof(double));
    out[0] = per_sph * S->cap + (sizeof(int32_t) + 6 * sizeof(double)) * (double)S->near_cap +
             per_slots * ((double)S->old_cap + S->hist_cap) +
             (S->wf ? 3 * TG_WALL_SLOTS * sizeof(double) * (double)S->hist_cap : 0.0);
    double per_body = sizeof(int64_t) + 3 * sizeof(int32_t) + 2 * sizeof(double) + 7 * sizeof(tg_vec3) +
                      sizeof(tg_quat);
    out[1] = per_body * B->cap + sizeof(int32_t) * (double)B->sph_cap;
    const tg_pairs *P[2] = {&sim->p, &sim->pold};
    for (int k = 0; k < 2; k++) { /* history and work arrays of the current list; the
                                   * previous has only its offsets (its contacts' history
                                   * lies in the records' block: tg_grid_io.mem) */
        double per_hist = sizeof(uint32_t) + (P[k]->touch ? 1 : 0);
        double per_work = 3 * sizeof(int32_t);
        out[2 + k] = per_hist * P[k]->cap + 3 * sizeof(double) * (double)P[k]->xcap +
                     sizeof(int32_t) * (double)P[k]->cap_s +
                     per_work * P[k]->wcap + sizeof(int32_t) * (double)P[k]->wcap_s;
    }
    /* the list's part apart (no springs or flags) and its late contacts */
    const tg_pairs *Q = &sim->q;
    const tg_late *L = &sim->late;
    out[2] += (sizeof(uint32_t) + 3 * sizeof(int32_t)) * (double)Q->cap +
              2 * sizeof(int32_t) * (double)Q->cap_s + (double)L->fcap +
              (1 + sizeof(int32_t)) * (double)L->hcap;
    for (int t = 0; t < L->nlist; t++)
        out[2] += (sizeof(int32_t) + 9 * sizeof(double) + 1) *
                  (double)(L->cur[t].cap + L->old[t].cap);
    const tg_grid *G = &sim->g;
    const tg_sched *K = &sim->sched; /* with the grid: made at each rebuild */
    out[2] += sizeof(double) * (double)K->cap_rec; /* the pair records' rings */
    out[4] = sizeof(int32_t) * ((double)G->head_cap + 3.0 * G->sph_cap + G->body_cap + G->bperm_cap +
                                (double)(K->cap_b + K->cap_o + K->cap_d + K->cap_k)) +
             (double)G->scratch_bytes;
    out[5] = sizeof(tg_cluster_rec) * (double)run->c.count;
}

/* ---- making settled states -------------------------------------------------- */

/* Largest cluster speed |v| + |omega| r_bound, as run.c measures it. */
static double max_speed(const tg_run *run)
{
    const tg_sim *sim = run->sim;
    const tg_bodies *B = &sim->b;
    double vmax = 0.0;
    for (int b = 0; b < B->n; b++) {
        const tg_shape *sh = sim->shapes[B->shape[b]];
        tg_vec3 w = tg_body_omega(&sim->b, b);
        double v = v3_norm(B->vel[b]) + v3_norm(w) * sh->bound_radius;
        if (v > vmax)
            vmax = v;
    }
    return vmax;
}

static tg_run *load_state(const char *path, const char *outdir, int quiet)
{
    tg_run *run = NULL;
    tg_error err = {0};
    if (tg_run_load(path, outdir, &run, &err) != TG_OK) {
        if (!quiet)
            fprintf(stderr, "tangle_bench: %s\n", err.msg);
        return NULL;
    }
    return run;
}

static int save_state(tg_run *run, const char *path)
{
    tg_error err = {0};
    if (tg_mkdir_p(cfg.cache)) {
        fprintf(stderr, "tangle_bench: cannot create %s: %s\n", cfg.cache, strerror(errno));
        return -1;
    }
    if (tg_checkpoint_write(run, path, &err) != TG_OK) {
        fprintf(stderr, "tangle_bench: %s\n", err.msg);
        return -1;
    }
    return 0;
}

/* Fill and settle a case through tg_run_execute, and stop at the very step
 * at which the run would open the outlet: the shutter stays closed. The
 * settle test is the one of run.c (advance_phase), evaluated here on the
 * state the next advance_phase will see. */
static int make_settled(const state_def *d, const char *path)
{
    tg_case c;
    tg_error err = {0};
    if (tg_case_load(NULL, d->nov, (char **)d->ov, &c, &err) != TG_OK) {
        fprintf(stderr, "tangle_bench: case of %s: %s\n", d->name, err.msg);
        return -1;
    }
    c.threads = make_threads();
    const double case_dt = c.dt;
    if (d->make_dt > 0)
        c.dt = d->make_dt;
    tg_run *run;
    if (tg_run_create(&c, NULL, &run, &err) != TG_OK) {
        fprintf(stderr, "tangle_bench: %s\n", err.msg);
        return -1;
    }
    tg_sim *sim = run->sim;
    fprintf(stderr,
            "bench: making the %s of %s (once, then cached): %d clusters of %s, R = %g m, "
            "vessel %g m wide, %g m cylinder, cone %g deg, outlet %g m; dt %g s (made at %g s); "
            "%d thread%s\n",
            d->stop_t > 0 ? "state" : "settled state", d->name, c.count, c.shape[0], c.radius,
            c.bed_diameter, c.bed_height, c.cone_angle_deg, c.outlet_diameter, case_dt, c.dt,
            c.threads, c.threads > 1 ? "s" : "");
    double w0 = tg_now(), wlast = w0;
    long ss = 0;
    int rc = 0;
    const char *why = "";
    while (rc == 0) {
        double t = sim->t;
        long n;
        if (d->stop_t > 0.0 && t >= d->stop_t - 0.5 * c.dt) {
            why = "stop time";
            break;
        }
        if (run->phase == TG_PHASE_FILL) {
            n = 1000;
        } else if (run->phase == TG_PHASE_SETTLE) {
            double ms = max_speed(run), rs = run->rest_since;
            if (ms < c.rest_speed) {
                if (rs < 0.0)
                    rs = t;
            } else {
                rs = -1.0;
            }
            if (rs >= 0.0 && t - rs >= c.hold_time) {
                why = "at rest";
                break;
            }
            if (t - run->t_fill_end >= c.settle_max_time) {
                why = "settle.max_time reached";
                break;
            }
            /* While something moves faster than rest_speed the run cannot
             * open within hold_time: step in chunks shorter than that. */
            n = 1;
            if (ms >= c.rest_speed) {
                n = (long)(0.5 * c.hold_time / c.dt);
                long left = (long)((c.settle_max_time - (t - run->t_fill_end)) / c.dt) - 2;
                if (n > left)
                    n = left;
                if (n < 1)
                    n = 1;
            }
        } else {
            fprintf(stderr, "tangle_bench: %s left the settle phase unexpectedly\n", d->name);
            rc = -1;
            break;
        }
        if (d->stop_t > 0.0) { /* no step past the stop time */
            long left = lround((d->stop_t - t) / c.dt);
            n = left < n ? (left > 0 ? left : 1) : n;
        }
        long s0 = sim->step;
        int nsph = sim->s.n;
        if (tg_run_execute(run, t + (double)n * c.dt, &err) != TG_OK) {
            fprintf(stderr, "tangle_bench: making %s: %s\n", d->name, err.msg);
            rc = -1;
            break;
        }
        ss += (sim->step - s0) * (long)nsph;
        if (run->phase == TG_PHASE_DISCHARGE) {
            /* the run opened inside a chunk (should not happen): close the
             * shutter again; at most one step ran with it open */
            fprintf(stderr, "tangle_bench: warning: %s opened at t = %.4f s; shutter closed again\n",
                    d->name, sim->t);
            sim->walls[run->vessel].first_seg = 0;
            run->phase = TG_PHASE_SETTLE;
            run->t_open = -1.0;
            why = "opened";
            break;
        }
        double w = tg_now();
        if (w - wlast > 20.0) {
            wlast = w;
            tg_run_counts k;
            tg_run_get_counts(run, &k);
            fprintf(stderr, "bench:   %s t = %.3f s %-7s %d/%d clusters in, %d spheres, %.3g sphere-steps/s\n",
                    d->name, sim->t, tg_phase_name(run->phase), k.inserted, c.count, sim->s.n,
                    ss / (w - w0));
        }
    }
    if (rc == 0 && d->make_dt > 0) {
        /* back to the case's step: step count and times kept consistent
         * (t = step dt), then re-settled at that step */
        double t = sim->t;
        sim->par.dt = case_dt;
        run->c.dt = case_dt;
        sim->step = lround(t / case_dt);
        sim->t = sim->step * case_dt;
        if (tg_sim_step(sim, cfg.resettle, &err) != TG_OK) {
            fprintf(stderr, "tangle_bench: re-settling %s: %s\n", d->name, err.msg);
            rc = -1;
        }
        fprintf(stderr, "bench:   %s: made at dt = %g s up to t = %.3f s, then %d steps at dt = %g s\n",
                d->name, d->make_dt, t, cfg.resettle, case_dt);
    }
    if (rc == 0) {
        double h = tg_bed_height(run);
        double phi = tg_bed_packing(run, h);
        tg_sim_stats st;
        tg_sim_get_stats(sim, &st);
        fprintf(stderr,
                "bench: made %s: %d clusters, %d spheres, stopped at t = %.3f s (%s; fill %s at "
                "%.3f s), bed height %.3f m, packing fraction %.3f, max overlap %.3g R, max speed "
                "%.3g m/s, %.0f s wall\n",
                d->name, sim->b.n, sim->s.n, sim->t, why, run->t_fill_end >= 0.0 ? "ended" : "going on",
                run->t_fill_end >= 0.0 ? run->t_fill_end : sim->t, h, phi, st.max_overlap,
                max_speed(run), tg_now() - w0);
        rc = save_state(run, path);
    }
    tg_run_free(run);
    return rc;
}

/* d from its base, a bed still filling: no more clusters, so the settle
 * ends at once and the outlet opens at the next step; then d->flow_t of
 * discharge through the protocol. */
static int make_flowing(const state_def *d, const char *base_path, const char *path)
{
    tg_run *run = load_state(base_path, NULL, 0);
    if (!run)
        return -1;
    tg_run_set_threads(run, make_threads());
    run->c.count = run->inserted;
    run->c.settle_max_time = 0.0;
    double t0 = run->sim->t, w0 = tg_now();
    tg_error err = {0};
    tg_status st = tg_run_execute(run, t0 + d->flow_t, &err);
    if (st != TG_OK) {
        fprintf(stderr, "tangle_bench: %s: %s\n", d->name, err.msg);
        tg_run_free(run);
        return -1;
    }
    fprintf(stderr,
            "bench: made %s: %s opened at t = %.3f s, %.2f s of discharge: %ld clusters out, %d "
            "spheres left, %.0f s wall\n",
            d->name, d->base->name, run->t_open, run->sim->t - run->t_open, (long)run->discharged,
            run->sim->s.n, tg_now() - w0);
    int rc = save_state(run, path);
    tg_run_free(run);
    return rc;
}

/* Makes the state (and what it is made from) if it is not cached. */
static int ensure_state(const state_def *d)
{
    char path[2048];
    state_path(d, path, sizeof path);
    if (file_exists(path)) {
        uint32_t ver = tg_checkpoint_version(path);
        tg_run *run = load_state(path, NULL, 1);
        if (run) {
            /* an older format loads, but costs more memory while it does:
             * written again in the current one, so that a scene's peak RSS
             * is that of its state */
            int rc = ver < TG_CKPT_VERSION ? save_state(run, path) : 0;
            if (ver < TG_CKPT_VERSION)
                fprintf(stderr, "bench: %s rewritten from format %u to %u\n", path, ver, TG_CKPT_VERSION);
            tg_run_free(run);
            return rc;
        }
        fprintf(stderr, "bench: cached %s unreadable (older format?): made again\n", path);
    }
    if (d->base) {
        if (ensure_state(d->base))
            return -1;
        char bp[2048];
        state_path(d->base, bp, sizeof bp);
        return make_flowing(d, bp, path);
    }
    return make_settled(d, path);
}

/* ---- timing ---------------------------------------------------------------- */

static void print_profile(const result *r)
{
    static const char *short_names[TG_PROF_N] = {"pairs", "walls", "neighbour", "history",
                                                  "sums+integration"};
    double known = 0.0;
    printf("profile %s threads %d:", r->scene, r->threads);
    for (int k = 0; k < TG_PROF_N; k++) {
        printf(" %s %.1f%%", short_names[k], 100.0 * r->prof[k] / r->wall);
        known += r->prof[k];
    }
    printf(" untimed %.1f%% | %ld rebuilds, %.2f pairs/sphere in the list, %.2f contacts/sphere, "
           "%.3f wall contacts/sphere\n",
           100.0 * (r->wall - known) / r->wall, r->rebuilds, r->pairs, r->contacts, r->wall_contacts);
}

static void print_bench(const result *r)
{
    printf("bench %s spheres %d threads %d steps %ld wall_s %.3f sphere_steps_per_s %.4g\n", r->scene,
           r->spheres, r->threads, r->steps, r->wall, r->rate);
    print_profile(r);
    fflush(stdout);
}

/* The profile timers of runs[0 .. nrun), summed into out, and their rebuilds. */
static long sum_profile(tg_run *const *runs, int nrun, double *out)
{
    long reb = 0;
    for (int k = 0; k < TG_PROF_N; k++)
        out[k] = 0.0;
    for (int c = 0; c < nrun; c++) {
        const char *names[TG_PROF_N];
        double p[TG_PROF_N];
        tg_sim_get_profile(runs[c]->sim, p, names, TG_PROF_N);
        for (int k = 0; k < TG_PROF_N; k++)
            out[k] += p[k];
        reb += runs[c]->sim->rebuilds;
    }
    return reb;
}

/* r from nrun runs of one state (the stats and arrays of the first, which
 * are every copy's) timed for wall seconds since p0 and reb0 (sum_profile). */
static void finish_result(result *r, tg_run *const *runs, int nrun, const double *p0, long reb0,
                          double wall)
{
    tg_run *run = runs[0];
    tg_sim *sim = run->sim;
    double p1[TG_PROF_N];
    r->rebuilds = sum_profile(runs, nrun, p1) - reb0;
    for (int k = 0; k < TG_PROF_N; k++)
        r->prof[k] = p1[k] - p0[k];
    r->wall = wall;
    r->rate = wall > 0 ? (double)r->sphere_steps / wall : 0.0;
    tg_sim_stats st;
    tg_sim_get_stats(sim, &st);
    int n = sim->s.n > 0 ? sim->s.n : 1;
    r->contacts = 2.0 * st.contacts / n;
    r->wall_contacts = (double)st.wall_contacts / n;
    r->pairs = (double)(sim->p.n + sim->q.n) / n; /* both parts (sim.h, tg_late) */
    r->rss_kib = rss_kib();
    alloc_bytes(run, r->alloc);
    for (int k = 0; k < 6; k++)
        r->alloc[k] *= nrun;
}

static void pass_pairs(tg_sim *sim) { tg_contact_pairs(sim); }
/* dt = 0: the pass does all its work and leaves the state as it is */
static void pass_advance(tg_sim *sim)
{
    const tg_rigid r = tg_sim_rigid(sim);
    const tg_body_par p = tg_sim_body_par(sim);
    tg_body_advance(&r, &p, 0.0, &sim->advanced_scalar);
}

/* One pass alone at each instruction-set level the processor has, on the
 * state the timing left (best of 10 calls each), per item (n of them): a
 * level that is no faster than the baseline means the compiler has stopped
 * vectorising that pass's loop, which a change to it can do silently. */
static void pass_levels(const char *what, const char *scene, const char *unit, tg_sim *sim,
                        void (*pass)(tg_sim *), int n)
{
    const int levels[3] = {0, 3, 4};
    const int have = sim->simd;
    printf("%s %s:", what, scene);
    for (int k = 0; k < 3 && levels[k] <= have; k++) {
        sim->simd = levels[k];
        double best = 1e300;
        for (int rep = 0; rep < 10; rep++) {
            double t0 = tg_now();
            pass(sim);
            double t = tg_now() - t0;
            best = t < best ? t : best;
        }
        printf(" %s %.2f ns/%s", tg_sim_simd_name(sim), 1e9 * best / (n > 0 ? n : 1), unit);
    }
    printf(" (1 thread, best of 10)\n");
    sim->simd = have;
}

/* The pair pass (GCC once stopped vectorising it over a group of 7 stores
 * per pair) and the bodies' first half step (its lanes stopped being
 * vectorised for clusters over a local array in the loop, and the cluster
 * bed's step took 27% longer) alone. The pair pass changes the springs; the
 * scene is done with. */
static void lane_passes(const char *scene, tg_sim *sim)
{
    pass_levels("pair pass", scene, "pair", sim, pass_pairs, sim->p.n);
    pass_levels("advance pass", scene, "body", sim, pass_advance, sim->b.n);
}

/* One timing of a scene at a thread count, from its cached state. */
static int time_scene(const scene_def *sc, const char *path, int threads, long steps, result *r)
{
    memset(r, 0, sizeof *r);
    snprintf(r->scene, sizeof r->scene, "%s", sc->name);
    r->threads = threads;
    r->base_kib = child_base_kib;
    struct stat fst;
    tg_run *runs[SCALING_COPIES] = {0};
    const int nrun = sc->kind == SC_COPIES ? SCALING_COPIES : 1;
    if (stat(path, &fst) == 0)
        r->state_bytes = nrun * (long)fst.st_size;
    int loaded = 0;
    tg_error err = {0};
    tg_status st = TG_OK;
    for (; loaded < nrun; loaded++) {
        if (!(runs[loaded] = load_state(path, NULL, 0))) {
            st = TG_ENOMEM;
            break;
        }
        tg_run_set_threads(runs[loaded], threads);
        /* a rebuild in the warm-up allocates both pair lists before the timing */
        tg_sim_request_rebuild(runs[loaded]->sim);
    }
    tg_run *run = runs[0];
    tg_sim *sim = loaded ? run->sim : NULL;
    double p0[TG_PROF_N];
    if (st == TG_OK && (sc->kind == SC_BED || sc->kind == SC_COPIES)) {
        for (int c = 0; c < nrun && st == TG_OK; c++)
            st = tg_sim_step(runs[c]->sim, cfg.warm, &err);
        if (st == TG_OK) {
            long reb0 = sum_profile(runs, nrun, p0);
            r->spheres = nrun * sim->s.n;
            r->bodies = nrun * sim->b.n;
            double w0 = tg_now();
            if (nrun == 1)
                st = tg_sim_step(sim, steps, &err);
            else
                for (long k = 0; k < steps && st == TG_OK; k++)
                    for (int c = 0; c < nrun && st == TG_OK; c++)
                        st = tg_sim_step(runs[c]->sim, 1, &err);
            double w1 = tg_now();
            r->steps = steps;
            r->sphere_steps = steps * (long)r->spheres;
            finish_result(r, runs, nrun, p0, reb0, w1 - w0);
            if (threads == 1 && sc->kind == SC_BED)
                lane_passes(sc->name, sim);
        }
    } else if (st == TG_OK) { /* through the protocol: SC_DISCHARGE's outlet opens at the first
              * warm-up step (or has opened), SC_FILL fills on */
        double dt = run->c.dt;
        if ((st = tg_run_execute(run, sim->t + cfg.warm * dt, &err)) == TG_OK) {
            long reb0 = sum_profile(runs, 1, p0), s0 = sim->step, ss0 = run->sphere_steps;
            r->spheres = sim->s.n;
            r->bodies = sim->b.n;
            double w0 = tg_now();
            st = tg_run_execute(run, sim->t + steps * dt, &err);
            double w1 = tg_now();
            r->steps = sim->step - s0;
            r->sphere_steps = run->sphere_steps - ss0;
            finish_result(r, runs, 1, p0, reb0, w1 - w0);
        }
    }
    if (st != TG_OK && loaded == nrun)
        fprintf(stderr, "tangle_bench: %s: %s\n", sc->name, err.msg);
    for (int c = 0; c < loaded; c++)
        tg_run_free(runs[c]);
    return st == TG_OK ? 0 : -1;
}

/* Removes a folder and what it holds (a run's output folder). */
static void remove_tree(const char *dir)
{
    DIR *d = opendir(dir);
    if (d) {
        struct dirent *e;
        while ((e = readdir(d))) {
            if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, ".."))
                continue;
            char p[2048];
            snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
            struct stat st;
            if (lstat(p, &st) == 0 && S_ISDIR(st.st_mode))
                remove_tree(p);
            else
                remove(p);
        }
        closedir(d);
    }
    rmdir(dir);
}

typedef struct {
    double wall, out_time, rows, snaps, ckpt_write, sim_time;
} outputs_run;

/* One run of the quick case's discharge for cfg.outputs_interval of
 * simulated time, with the outputs on (an output folder, the case's
 * intervals: time series, progress line, snapshots; checkpoints off, timed
 * apart) or off (no folder, output_interval huge). */
static int outputs_once(const char *path, int on, outputs_run *o)
{
    char dir[1200];
    snprintf(dir, sizeof dir, "%s/outputs-run", cfg.cache);
    remove_tree(dir);
    tg_run *run = load_state(path, on ? dir : NULL, 0);
    if (!run)
        return -1;
    memset(o, 0, sizeof *o);
    tg_sim *sim = run->sim;
    tg_error err = {0};
    tg_run_set_threads(run, 2);
    double dt = run->c.dt;
    run->c.checkpoint_interval = 0.0;
    if (!on) {
        run->c.output_interval = 1e9;
        run->c.snapshot_interval = 0.0;
        run->next_output = 1e300;
    } else if (run->c.snapshot_interval > 0.0) {
        /* the state was made without an output folder, so no snapshot was
         * taken: the next one is where a run with a folder would take it */
        double si = run->c.snapshot_interval;
        run->next_snapshot = si * ceil((sim->t + 0.5 * dt) / si);
    }
    tg_sim_request_rebuild(sim);
    tg_status st = tg_run_execute(run, sim->t + cfg.warm * dt, &err);
    double ot0 = run->output_time, t0 = sim->t;
    int sn0 = run->snapshots;
    double w0 = tg_now();
    if (st == TG_OK)
        st = tg_run_execute(run, t0 + cfg.outputs_interval, &err);
    o->wall = tg_now() - w0;
    o->out_time = run->output_time - ot0;
    o->sim_time = sim->t - t0;
    o->rows = on ? floor(o->sim_time / run->c.output_interval + 0.5) : 0.0;
    o->snaps = run->snapshots - sn0;
    if (st == TG_OK && on) {
        char f[1300];
        snprintf(f, sizeof f, "%s/checkpoint-test.bin", dir);
        double c0 = tg_now();
        st = tg_checkpoint_write(run, f, &err);
        o->ckpt_write = tg_now() - c0;
    }
    if (st != TG_OK)
        fprintf(stderr, "tangle_bench: outputs: %s\n", err.msg);
    tg_run_free(run);
    if (on)
        remove_tree(dir);
    return st == TG_OK ? 0 : -1;
}

static int outputs_scene(const scene_def *sc, const char *path, result *r)
{
    memset(r, 0, sizeof *r);
    snprintf(r->scene, sizeof r->scene, "%s", sc->name);
    r->kind = 1;
    r->threads = 2;
    r->base_kib = child_base_kib;
    r->reps = cfg.outputs_reps;
    tg_case c;
    tg_error err = {0};
    tg_case_load(NULL, st_quick.nov, (char **)st_quick.ov, &c, &err);
    outputs_run best_on = {1e300, 0, 0, 0, 0, 0}, best_off = {1e300, 0, 0, 0, 0, 0};
    for (int rep = 0; rep < cfg.outputs_reps && rep < 4; rep++) {
        for (int v = 0; v < 2; v++) {
            int on = (rep % 2 == 0) ? v == 0 : v == 1; /* on, off, off, on, ... */
            outputs_run o;
            if (outputs_once(path, on, &o))
                return -1;
            if (on) {
                r->wall_on_all[rep] = o.wall;
                if (o.wall < best_on.wall) best_on = o;
            } else {
                r->wall_off_all[rep] = o.wall;
                if (o.wall < best_off.wall) best_off = o;
            }
        }
    }
    r->wall_on = best_on.wall;
    r->wall_off = best_off.wall;
    r->out_time = best_on.out_time;
    r->rows = best_on.rows;
    r->snaps = best_on.snaps;
    r->ckpt_write = best_on.ckpt_write;
    r->sim_time = best_on.sim_time;
    r->ckpt_interval = c.checkpoint_interval;
    printf("bench outputs: quick case discharge, %.3g s simulated, threads 2, %d runs each way "
           "(best of each)\n", best_on.sim_time, cfg.outputs_reps);
    printf("bench outputs: with outputs (time series every %g s: %.0f rows; progress line every %g s "
           "of wall time, 0.5 s on a terminal; snapshots every %g s: %.0f written): wall_s %.3f, of "
           "which the output code %.4f s = %.3f%%\n",
           c.output_interval, best_on.rows, c.progress_interval, c.snapshot_interval, best_on.snaps,
           best_on.wall, best_on.out_time, 100.0 * best_on.out_time / best_on.wall);
    printf("bench outputs: without outputs (no folder, output_interval huge): wall_s %.3f\n",
           best_off.wall);
    printf("bench outputs: with - without: %+.2f%% of the run's time (machine noise included; all "
           "runs: on", 100.0 * (best_on.wall - best_off.wall) / best_off.wall);
    for (int k = 0; k < r->reps && k < 4; k++) printf(" %.3f", r->wall_on_all[k]);
    printf(", off");
    for (int k = 0; k < r->reps && k < 4; k++) printf(" %.3f", r->wall_off_all[k]);
    printf(")\n");
    if (c.checkpoint_interval > 0)
        printf("bench outputs: not included above: one checkpoint write takes %.3f s; at the case's "
               "checkpoint_interval = %g s of simulated time that is %.2f%% of the run's time\n",
               best_on.ckpt_write, c.checkpoint_interval,
               100.0 * best_on.ckpt_write / (best_on.wall / best_on.sim_time * c.checkpoint_interval));
    else
        printf("bench outputs: not included above: one checkpoint write takes %.3f s\n", best_on.ckpt_write);
    fflush(stdout);
    return 0;
}

static long steps_of(const scene_def *sc)
{
    if (cfg.steps_override > 0)
        return cfg.steps_override;
    if (sc->state == &st_paper || sc->state == &st_paper_flow)
        return cfg.steps_paper;
    if (sc->kind == SC_DISCHARGE)
        return cfg.steps_discharge;
    if (!strcmp(sc->group, "scaling"))
        return cfg.steps_scaling;
    return cfg.steps_bed;
}

/* The body of a scene's process. */
/* The timing a child makes: thread count cfg.threads[cur_t], repeat cur_rep
 * (set by the parent before the fork). */
static int cur_t, cur_rep;

/* One timing of a scene, in a process of its own; the first also prints
 * the scene's memory line. */
static int run_timing(const scene_def *sc)
{
    child_base_kib = rss_kib();
    char path[2048];
    state_path(sc->state, path, sizeof path);
    result r;
    if (sc->kind == SC_OUTPUTS)
        return outputs_scene(sc, path, &r) ? 1 : (send_result(&r), 0);
    if (time_scene(sc, path, cfg.threads[cur_t], steps_of(sc), &r))
        return 1;
    print_bench(&r);
    send_result(&r);
    if (cur_t == 0 && cur_rep == 0) {
        const result *m = &r;
        double n = m->spheres > 0 ? m->spheres : 1;
        double tot = 0;
        for (int k = 0; k < 6; k++) tot += m->alloc[k];
        printf("memory %s: RSS %.1f MiB while stepping (%.1f MiB before loading): %.0f B/sphere; "
               "allocated by the sim %.0f B/sphere = spheres %.0f + bodies %.0f + pair list %.0f + "
               "previous pair list %.0f + grid %.0f + run %.0f; state file %.0f B/sphere\n",
               sc->name, m->rss_kib / 1024.0, m->base_kib / 1024.0,
               (m->rss_kib - m->base_kib) * 1024.0 / n, tot / n, m->alloc[0] / n, m->alloc[1] / n,
               m->alloc[2] / n, m->alloc[3] / n, m->alloc[4] / n, m->alloc[5] / n, m->state_bytes / n);
        fflush(stdout);
    }
    return 0;
}

/* Runs fn(sc) in a child; returns its exit status and its peak RSS. */
static int in_child(int (*fn)(const scene_def *), const scene_def *sc, int fd, long *maxrss)
{
    fflush(stdout);
    fflush(stderr);
    pid_t pid = fork();
    if (pid < 0) {
        fprintf(stderr, "tangle_bench: fork: %s\n", strerror(errno));
        return 1;
    }
    if (pid == 0) {
        /* a scene does not outlive the benchmark (timeout, Ctrl-C) */
        prctl(PR_SET_PDEATHSIG, SIGTERM);
        if (getppid() == 1)
            _exit(1);
        result_fd = fd;
        int rc = fn(sc);
        fflush(stdout);
        fflush(stderr);
        _exit(rc);
    }
    int status = 0;
    struct rusage ru;
    memset(&ru, 0, sizeof ru);
    if (wait4(pid, &status, 0, &ru) < 0)
        return 1;
    if (maxrss)
        *maxrss = ru.ru_maxrss;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

static int prepare_scene(const scene_def *sc) { return ensure_state(sc->state) ? 1 : 0; }

/* ---- summary ---------------------------------------------------------------- */

#define MAX_RESULTS 128

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Median, lowest and highest rate of a scene's timings at a thread count;
 * returns how many there are. */
static int median_rate(const result *res, int nres, const char *scene, int threads, double *med,
                       double *lo, double *hi)
{
    double v[MAX_RESULTS];
    int n = 0;
    for (int k = 0; k < nres; k++)
        if (res[k].kind == 0 && res[k].threads == threads && !strcmp(res[k].scene, scene))
            v[n++] = res[k].rate;
    if (!n)
        return 0;
    qsort(v, (size_t)n, sizeof *v, cmp_d);
    *med = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
    *lo = v[0];
    *hi = v[n - 1];
    return n;
}

/* The reference loops (machine.c), in a process of their own like every
 * timing: libgomp's threads do not survive a fork, so the parent never
 * starts any. */
static int machine_child(const scene_def *sc)
{
    (void)sc;
    bench_machine_result m;
    if (bench_machine(cfg.quick, &m))
        return 1;
    return write(result_fd, &m, sizeof m) == (ssize_t)sizeof m ? 0 : 1;
}

/* At the start (when = "start") or the end; *ok = 0 if they did not run. */
static void machine_line(const char *when, bench_machine_result *m, int *ok)
{
    int fds[2];
    *ok = 0;
    if (pipe(fds))
        return;
    /* a result is far smaller than a pipe's buffer: the child never blocks */
    if (!in_child(machine_child, NULL, fds[1], NULL) &&
        read(fds[0], m, sizeof *m) == (ssize_t)sizeof *m)
        *ok = 1;
    close(fds[0]);
    close(fds[1]);
    if (!*ok) {
        printf("machine %s: the reference loops did not run\n", when);
        return;
    }
    printf("machine %s: two copies of a loop at once on 2 threads run %.2f (arithmetic), %.2f "
           "(random reads, 32 MiB each), %.2f (streamed sum, 32 MiB each), %.2f (twelve chains: "
           "the cores' units) times as fast as one; one copy: %.2f ns per step, %.0f ns per read, "
           "%.1f GB/s, %.2f ns per step of the twelve\n",
           when, m->speedup[BENCH_ARITH], m->speedup[BENCH_CHASE], m->speedup[BENCH_STREAM],
           m->speedup[BENCH_UNITS], m->one[BENCH_ARITH], m->one[BENCH_CHASE],
           m->one[BENCH_STREAM], m->one[BENCH_UNITS]);
    fflush(stdout);
}

static void summary(const result *res, int nres, const long *peak, const int *ran, double load0[3],
                    const bench_machine_result mach[2], const int mach_ok[2])
{
    char cpu[256];
    cpu_name(cpu, sizeof cpu);
    double load1[3] = {0, 0, 0};
    if (getloadavg(load1, 3) < 0)
        load1[0] = load1[1] = load1[2] = -1;
    printf("\nsummary (%s%s; %ld online CPUs; load average %.2f %.2f %.2f at the start, %.2f %.2f "
           "%.2f at the end)\n",
           cpu, cfg.quick ? "; --quick: small smoke-test scenes, not the benchmark" : "",
           sysconf(_SC_NPROCESSORS_ONLN), load0[0], load0[1], load0[2], load1[0], load1[1], load1[2]);
    if (mach_ok[0] && mach_ok[1])
        printf("  the machine's own 2-thread speed-up (machine.c; start / end): arithmetic %.2f / %.2f, "
               "random reads %.2f / %.2f, streamed sum %.2f / %.2f, the cores' units %.2f / %.2f\n",
               mach[0].speedup[BENCH_ARITH], mach[1].speedup[BENCH_ARITH],
               mach[0].speedup[BENCH_CHASE], mach[1].speedup[BENCH_CHASE],
               mach[0].speedup[BENCH_STREAM], mach[1].speedup[BENCH_STREAM],
               mach[0].speedup[BENCH_UNITS], mach[1].speedup[BENCH_UNITS]);
    printf("  sphere-steps/s%s:\n", cfg.repeat > 1 ? " (median of the repeats, and their range)" : "");
    printf("  %-14s %8s %24s %24s %9s   %s\n", "scene", "spheres", "1 thread", "2 threads",
           "speed-up", "target 1.0e7 / 1.8e7 (bed scenes)");
    for (int s = 0; s < NSCENES; s++) {
        if (!ran[s] || scenes[s].kind == SC_OUTPUTS)
            continue;
        double m1, m2, lo1, hi1, lo2, hi2;
        int n1 = median_rate(res, nres, scenes[s].name, 1, &m1, &lo1, &hi1);
        int n2 = median_rate(res, nres, scenes[s].name, 2, &m2, &lo2, &hi2);
        if (!n1 && !n2)
            continue;
        int nsph = 0;
        for (int k = 0; k < nres; k++)
            if (!strcmp(res[k].scene, scenes[s].name)) nsph = res[k].spheres;
        char a[48] = "-", b[48] = "-", sp[32] = "-", tg[96] = "";
        if (n1) snprintf(a, sizeof a, n1 > 1 ? "%.3g (%.3g-%.3g)" : "%.3g", m1, lo1, hi1);
        if (n2) snprintf(b, sizeof b, n2 > 1 ? "%.3g (%.3g-%.3g)" : "%.3g", m2, lo2, hi2);
        if (n1 && n2) snprintf(sp, sizeof sp, "%.2f", m2 / m1);
        if (!strncmp(scenes[s].name, "bed-", 4))
            snprintf(tg, sizeof tg, "%.0f%% / %.0f%% of target", n1 ? 100 * m1 / 1.0e7 : 0.0,
                     n2 ? 100 * m2 / 1.8e7 : 0.0);
        printf("  %-14s %8d %24s %24s %9s   %s\n", scenes[s].name, nsph, a, b, sp, tg);
    }
    /* scaling */
    const char *sz[3] = {"scaling-25k", "scaling-100k", "scaling-400k"};
    for (int t = 1; t <= 2; t++) {
        double ref = 0.0, ref100 = 0.0, ns400 = 0.0;
        int any = 0;
        for (int i = 0; i < 3; i++) {
            double m, lo, hi;
            if (!median_rate(res, nres, sz[i], t, &m, &lo, &hi) || !(m > 0))
                continue;
            int nsph = 0;
            for (int k = 0; k < nres; k++)
                if (!strcmp(res[k].scene, sz[i])) nsph = res[k].spheres;
            double ns = 1e9 / m;
            if (i == 0) ref = ns;
            if (i == 1) ref100 = ns;
            if (i == 2) ns400 = ns;
            if (!any) printf("  scaling, %d thread%s: time per sphere-step", t, t > 1 ? "s" : "");
            any = 1;
            if (ref > 0 && i > 0)
                printf("; %d spheres %.1f ns (%+.1f%% vs 25k)", nsph, ns, 100 * (ns / ref - 1));
            else
                printf("; %d spheres %.1f ns", nsph, ns);
        }
        /* beyond the last-level cache (a 25k bed's ~12 MiB fits in it, a
         * 100k bed's does not): how the cost grows from there on */
        if (ref100 > 0 && ns400 > 0)
            printf("; 400k vs 100k %+.1f%%", 100 * (ns400 / ref100 - 1));
        /* the 400k bed's excess, split: the caches (the copies against 25k),
         * and the rest (400k against the copies) */
        double mc, lo, hi;
        if (median_rate(res, nres, "scaling-copies", t, &mc, &lo, &hi) && mc > 0) {
            double nc = 1e9 / mc;
            if (!any) printf("  scaling, %d thread%s: time per sphere-step", t, t > 1 ? "s" : "");
            any = 1;
            printf("; %d copies of the 25k bed in turn %.1f ns", SCALING_COPIES, nc);
            if (ref > 0) printf(" (%+.1f%% vs 25k)", 100 * (nc / ref - 1));
            if (ns400 > 0) printf(" (the 400k bed %+.1f%% vs them)", 100 * (ns400 / nc - 1));
        }
        if (any) printf("  [target: 400k within 15%% of 25k]\n");
    }
    /* the paper's case: 216,000 spheres for 90 s at dt = 5e-5 s is at most
     * 3.9e11 sphere-steps (fewer: the bed fills, then empties) */
    for (int t = 1; t <= 2; t++) {
        double mf, mo, lo, hi;
        int nf = median_rate(res, nres, "paper-fill", t, &mf, &lo, &hi);
        int no = median_rate(res, nres, "paper-flow", t, &mo, &lo, &hi);
        if (!nf && !no)
            continue;
        const double paper = 216000.0 * 90.0 / 5e-5;
        printf("  the paper's case (at most %.2g sphere-steps), %d thread%s:", paper, t, t > 1 ? "s" : "");
        if (nf && mf > 0) printf(" %.1f h at the paper-fill rate;", paper / mf / 3600.0);
        if (no && mo > 0) printf(" %.1f h at the paper-flow rate;", paper / mo / 3600.0);
        printf("  [target: under 6 h on 2 threads]\n");
    }
    /* memory */
    printf("  memory (target <= 512 B per element sphere):\n");
    for (int s = 0; s < NSCENES; s++) {
        if (!ran[s] || scenes[s].kind == SC_OUTPUTS)
            continue;
        const result *r = NULL; /* the scene's first timing: see run_timing */
        for (int k = 0; k < nres && !r; k++)
            if (!strcmp(res[k].scene, scenes[s].name) && res[k].kind == 0) r = &res[k];
        if (!r)
            continue;
        double n = r->spheres > 0 ? r->spheres : 1;
        double tot = 0;
        for (int k = 0; k < 6; k++) tot += r->alloc[k];
        printf("    %-14s %8d spheres: peak RSS (ru_maxrss) %.1f MiB = %.0f B/sphere; while stepping "
               "%.0f B/sphere above the empty process; allocated by the sim %.0f B/sphere\n",
               scenes[s].name, r->spheres, peak[s] / 1024.0, peak[s] * 1024.0 / n,
               (r->rss_kib - r->base_kib) * 1024.0 / n, tot / n);
    }
    for (int k = 0; k < nres; k++)
        if (res[k].kind == 1)
            printf("  outputs (time series, progress, snapshots at the quick case's intervals; target < 2%%): "
                   "output code %.3f%% of the run's time (timed inside the run); with - without "
                   "outputs %+.2f%%; a checkpoint write %.3f s\n",
                   100.0 * res[k].out_time / res[k].wall_on,
                   100.0 * (res[k].wall_on - res[k].wall_off) / res[k].wall_off, res[k].ckpt_write);
}

/* ---- main -------------------------------------------------------------------- */

static int usage(void)
{
    fprintf(stderr, "usage: tangle_bench [--quick] [--scene NAME] [--steps N] [--threads LIST] "
                    "[--repeat N] [--cache DIR] [--prepare] [--list]\n"
                    "  --quick        small versions of the scenes, few steps: a smoke run\n"
                    "  --scene NAME   one scene (or 'scaling' for the scaling-* scenes, 'paper' for the\n"
                    "                 two paper-size ones); --list names them\n"
                    "  --steps N      timed steps of every scene (default 2000 beds, 4000 discharge,\n"
                    "                 500 scaling, 1000 paper)\n"
                    "  --threads LIST thread counts, e.g. 1,2 (default)\n"
                    "  --repeat N     time each scene N times per thread count (1..9); the summary\n"
                    "                 gives the median and the range\n"
                    "  --cache DIR    where settled states are kept (default bench-cache/ beside the "
                    "program)\n"
                    "  --prepare      only make the settled states that are not cached yet\n");
    return 2;
}

int main(int argc, char **argv)
{
    const char *only = NULL, *cache = NULL;
    int prepare_only = 0, list = 0;
    memset(&cfg, 0, sizeof cfg);
    cfg.steps_bed = 2000;
    cfg.steps_discharge = 4000;
    cfg.steps_scaling = 500;
    cfg.steps_paper = 1000;
    cfg.warm = 20;
    cfg.resettle = 1000;
    cfg.outputs_interval = 0.5;
    cfg.outputs_reps = 2;
    cfg.repeat = 1;
    cfg.threads[0] = 1;
    cfg.threads[1] = 2;
    cfg.nthreads = 2;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--quick")) {
            cfg.quick = 1;
        } else if (!strcmp(argv[i], "--scene") && i + 1 < argc) {
            only = argv[++i];
        } else if (!strcmp(argv[i], "--steps") && i + 1 < argc) {
            char *end;
            cfg.steps_override = strtol(argv[++i], &end, 10);
            if (*end || cfg.steps_override <= 0) return usage();
        } else if (!strcmp(argv[i], "--threads") && i + 1 < argc) {
            cfg.nthreads = 0;
            char buf[64];
            snprintf(buf, sizeof buf, "%s", argv[++i]);
            for (char *tok = strtok(buf, ","); tok && cfg.nthreads < 4; tok = strtok(NULL, ",")) {
                int t = atoi(tok);
                if (t <= 0) return usage();
                cfg.threads[cfg.nthreads++] = t;
            }
            if (cfg.nthreads == 0) return usage();
        } else if (!strcmp(argv[i], "--cache") && i + 1 < argc) {
            cache = argv[++i];
        } else if (!strcmp(argv[i], "--repeat") && i + 1 < argc) {
            cfg.repeat = atoi(argv[++i]);
            if (cfg.repeat < 1 || cfg.repeat > 9) return usage();
        } else if (!strcmp(argv[i], "--prepare")) {
            prepare_only = 1;
        } else if (!strcmp(argv[i], "--list")) {
            list = 1;
        } else {
            return usage();
        }
    }
    if (cfg.quick) {
        make_quick();
        cfg.steps_bed = cfg.steps_scaling = 50;
        cfg.steps_discharge = 100;
        cfg.steps_paper = 100;
        cfg.warm = 5;
        cfg.resettle = 50;
        cfg.outputs_interval = 0.02;
    }
    if (cache) {
        snprintf(cfg.cache, sizeof cfg.cache, "%s", cache);
    } else {
        char exe[900];
        ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
        if (n > 0) {
            exe[n] = '\0';
            char *slash = strrchr(exe, '/');
            if (slash) *slash = '\0';
            snprintf(cfg.cache, sizeof cfg.cache, "%s/bench-cache", exe);
        } else {
            snprintf(cfg.cache, sizeof cfg.cache, "bench-cache");
        }
    }
    if (list) {
        for (int s = 0; s < NSCENES; s++) {
            char path[2048];
            state_path(scenes[s].state, path, sizeof path);
            printf("%-14s state %s (%s)\n", scenes[s].name, path, file_exists(path) ? "cached" : "not made yet");
        }
        printf("%-14s the four scaling-* scenes\n", "scaling");
        return 0;
    }
    int ran[NSCENES] = {0}, any = 0;
    for (int s = 0; s < NSCENES; s++)
        if (!only || !strcmp(only, scenes[s].name) || !strcmp(only, scenes[s].group)) {
            ran[s] = 1;
            any = 1;
        }
    if (!any) {
        fprintf(stderr, "tangle_bench: no scene '%s' (--list names them)\n", only);
        return 2;
    }
    double load0[3] = {0, 0, 0};
    if (getloadavg(load0, 3) < 0)
        load0[0] = load0[1] = load0[2] = -1;
    printf("tangle_bench %s%s: states cached in %s; load average %.2f %.2f %.2f\n", TG_VERSION,
           cfg.quick ? " --quick" : "", cfg.cache, load0[0], load0[1], load0[2]);
    fflush(stdout);

    int fds[2];
    if (pipe(fds)) {
        fprintf(stderr, "tangle_bench: pipe: %s\n", strerror(errno));
        return 1;
    }
    result res[MAX_RESULTS];
    int nres = 0, fails = 0;
    long peak[NSCENES] = {0};
    for (int s = 0; s < NSCENES; s++) {
        if (!ran[s])
            continue;
        if (in_child(prepare_scene, &scenes[s], -1, NULL)) {
            fprintf(stderr, "tangle_bench: %s: no settled state\n", scenes[s].name);
            ran[s] = 0;
            fails++;
        }
    }
    /* Each timing in a process of its own: several loads in one would count
     * in its peak what the allocator kept of the earlier ones (+50 B per
     * sphere for the cluster bed's 1- and 2-thread timings). Repeat by
     * repeat over all scenes, so that this machine's slow drift (a factor
     * up to 1.6 over minutes) falls on every scene and size alike instead
     * of on whichever was timed in a slow minute. */
    int bad[NSCENES] = {0};
    bench_machine_result mach[2];
    int mach_ok[2] = {0, 0};
    if (!prepare_only)
        machine_line("start", &mach[0], &mach_ok[0]);
    for (int rep = 0; rep < cfg.repeat && !prepare_only; rep++)
        for (int s = 0; s < NSCENES; s++) {
            if (!ran[s] || bad[s] || (scenes[s].kind == SC_OUTPUTS && rep > 0))
                continue;
            int nt = scenes[s].kind == SC_OUTPUTS ? 1 : cfg.nthreads;
            for (int t = 0; t < nt && !bad[s]; t++) {
                cur_t = t;
                cur_rep = rep;
                long pk = 0;
                if (in_child(run_timing, &scenes[s], fds[1], &pk)) {
                    fails++;
                    bad[s] = 1;
                }
                peak[s] = pk > peak[s] ? pk : peak[s];
                /* collect what the child sent (a pipe holds far more than a
                 * timing's record) */
                for (;;) {
                    fd_set rd;
                    FD_ZERO(&rd);
                    FD_SET(fds[0], &rd);
                    struct timeval tv = {0, 0};
                    if (select(fds[0] + 1, &rd, NULL, NULL, &tv) <= 0)
                        break;
                    result r;
                    if (read(fds[0], &r, sizeof r) != (ssize_t)sizeof r)
                        break;
                    if (nres < MAX_RESULTS)
                        res[nres++] = r;
                }
            }
        }
    close(fds[0]);
    close(fds[1]);
    if (!prepare_only) {
        machine_line("end", &mach[1], &mach_ok[1]);
        summary(res, nres, peak, ran, load0, mach, mach_ok);
    }
    return fails ? 1 : 0;
}
