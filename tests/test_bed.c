/* The pebble-bed protocol (fill -> settle -> discharge, run.c) end to end.
 *
 * (1) Nothing is lost. A small bed (300 clusters, half spheres, half rod(2),
 *     R = 10 mm, 0.3 m vessel, 0.15 m outlet, default dt) is filled, settled
 *     and discharged one step at a time (tg_run_execute to t + dt). After
 *     every step: inserted = resident + falling + removed from
 *     tg_run_get_counts, for cluster counts exactly and for masses to 1e-12
 *     relative; the same numbers are made here from the sim's bodies (by id:
 *     resident if the COM is above z = 0, falling otherwise, removed once a
 *     body has left the body list or is marked for removal (mass 0); masses
 *     = density x shape volume) and must equal the run's, counts exactly and
 *     masses to 1e-12 relative. Every removed cluster must have been below
 *     -vessel.remove_depth when it went and never come back; discharged must
 *     equal the clusters seen here below z = 0 after the opening (none
 *     before) and be >= removed at every step; at the end every cluster was
 *     inserted, the outlet opened, clusters were removed and the bed is empty.
 * (2) Nothing escapes. In the same run, at every step of fill and settle
 *     (shutter closed), every element sphere centre (sim->s, updated each
 *     step) lies inside the vessel: z >= 0 and rho <= R(z) = min(R, r_out +
 *     z / tan(cone)), R(z) made here from the case.
 * (3) Packing fraction. 2200 spheres (R = 10 mm) are filled gently
 *     (fill.mode = follow, 20 mm drop, 0.15 m region) into a 0.3 m vessel
 *     with a flat floor (outlet 0.28 m, cone 10 deg: z_cone = 1.8 mm) and
 *     settled by tg_sim_step (kinetic energy < 2e-6 M g R, every cluster
 *     slower than settle.rest_speed, at four checks 100 steps apart). The probe region of bed.c (radius
 *     R_cyl - 6R, z from z_cone + 6R to bed height - 6R) must be at least 4
 *     diameters wide and tall. Its packing fraction must lie in [0.57, 0.64]
 *     (random packing of frictional spheres, mu = 0.3) from the library's
 *     lattice estimate (tg_bed_packing) and from an "exact" one made here:
 *     the volume of every sphere inside the probe cylinder (slice areas by
 *     quadrature for spheres its boundary cuts; the quadrature is checked
 *     first on known cases) minus the lenses of overlapping pairs. Agreement:
 *     lattice vs exact within 0.003 absolute (the lattice-count noise of ~500
 *     spheres at a spacing of 0.28 R is ~5e-4), and a Monte-Carlo estimate
 *     made here (400000 random points, own cell grid) vs exact within 5
 *     standard errors. After (4) the run itself settles and opens: its
 *     packing_fraction and bed_height must match the ones measured here
 *     within 0.002 and 0.01 R (the bed moves far less than the lattice
 *     spacing in between).
 * (4) A bed at rest on the closed shutter: on the bed of (3), before the
 *     opening, wall forces are recorded (tg_sim_record_wall_forces) for 400
 *     steps. The kinetic energy must stay below 1e-5 M g R, no cluster may
 *     move more than 0.01 R, and the vertical force of all walls on the bed
 *     (minus what tg_sim_wall_forces reports: shutter, cone and cylinder
 *     friction are one profile wall) must equal the weight M g within 2% at
 *     the first and last step and on average; it must also equal the sum of
 *     the contact forces on all clusters (pair forces cancel) to 1e-9 M g.
 *
 * Cost: about 25 s at -O2 on a loaded 2-core machine; the sanitizer build is
 * only ~1.2x slower here, so TG_SANITIZED does not change the case: the same
 * bed and assertions run under AddressSanitizer. One OpenMP thread: on a
 * machine shared with other jobs two threads ran 4x slower (the library's
 * results do not depend on the thread count). dt = 1e-4 s in (3)-(4) is 0.14
 * of the Rayleigh time (the config allows 0.3) and halves the cost.
 */
#include "check.h"
#include "rng.h"
#include "bed/bed.h"
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static tg_run *make_run(int n, char **ov, tg_case *c)
{
    tg_error err = {0};
    if (tg_case_load(NULL, n, ov, c, &err) != TG_OK) {
        printf("case: %s\n", err.msg);
        CHECK("case loads", 0);
        return NULL;
    }
    tg_run *run;
    if (tg_run_create(c, NULL, &run, &err) != TG_OK) {
        printf("run: %s\n", err.msg);
        CHECK("run is created", 0);
        return NULL;
    }
    return run;
}

/* Vessel radius at height z, from the case (not from the run). */
static double vessel_radius(const tg_case *c, double z)
{
    double R = 0.5 * c->bed_diameter, ro = 0.5 * c->outlet_diameter;
    double rz = ro + z / tan(c->cone_angle_deg * M_PI / 180.0);
    return rz < R ? rz : R;
}

/* ---- (1) and (2) --------------------------------------------------------- */

static void discharge_test(void)
{
    printf("-- (1) nothing is lost, (2) nothing escapes --\n");
    char *ov[] = {"run.threads=1", "run.end_time=4", "vessel.diameter=0.3", "vessel.height=0.5",
                  "vessel.cone_angle=30", "vessel.outlet_diameter=0.15",
                  "vessel.remove_depth=0.05", "particles.shapes=sphere 0.5, rod(2) 0.5",
                  "particles.radius=0.01", "particles.count=300", "fill.mode=follow",
                  "fill.drop_height=0.02", "fill.region_height=0.1", "fill.interval=0.2",
                  "settle.rest_speed=0.02", "settle.hold_time=0.05", "settle.max_time=0.5",
                  "discharge.arch_time=1"};
    tg_case c;
    tg_run *run = make_run((int)(sizeof ov / sizeof ov[0]), ov, &c);
    if (!run)
        return;
    tg_sim *sim = tg_run_sim(run);
    const int N = c.count;
    /* mass of a cluster of each case shape, made here: density x volume */
    double shape_mass[TG_MAX_SHAPES];
    for (int k = 0; k < c.nshapes; k++) {
        tg_shape *s;
        tg_error e;
        if (tg_shape_create(c.shape[k], c.radius, c.particle.density, &s, &e) != TG_OK) {
            printf("shape %s: %s\n", c.shape[k], e.msg);
            CHECK("case shapes can be made", 0);
            tg_run_free(run);
            return;
        }
        shape_mass[k] = c.particle.density * s->volume;
        tg_shape_free(s);
    }
    char *seen = calloc((size_t)N, 1), *gone = calloc((size_t)N, 1), *out = calloc((size_t)N, 1);
    long *stamp = calloc((size_t)N, sizeof *stamp);
    double *mass = calloc((size_t)N, sizeof *mass), *lastz = calloc((size_t)N, sizeof *lastz);
    int my_ins = 0, my_rem = 0, my_dis = 0;
    double my_ins_m = 0, my_rem_m = 0;
    long steps = 0, steps_closed = 0;
    long bad_identity = 0, bad_mine = 0, bad_shape = 0, bad_removal = 0, reappeared = 0;
    long bad_dis = 0, early_exit = 0;
    double worst_id_m = 0, worst_mine_m = 0;
    double worst_out = -1e300, min_z = 1e300;
    int shown = 0;
    double dt = c.dt, t0 = now();
    tg_error err = {0};
    tg_status st = TG_OK;
    while (tg_run_phase(run) != TG_PHASE_DONE) {
        double t = tg_sim_time(sim);
        if ((st = tg_run_execute(run, t + dt, &err)) != TG_OK)
            break;
        if (tg_sim_time(sim) <= t)
            break; /* the run ended without a step */
        steps++;
        tg_phase ph = tg_run_phase(run);
        /* the bodies, counted here */
        const tg_bodies *B = &sim->b;
        int my_res = 0, my_fall = 0;
        double my_res_m = 0, my_fall_m = 0;
        for (int b = 0; b < B->n; b++) {
            int64_t id = B->id[b];
            if (id < 0 || id >= N) {
                bad_shape++;
                continue;
            }
            lastz[id] = B->pos[b].z;
            if (B->mass[b] <= 0.0)
                continue; /* marked for removal: gone at the next rebuild */
            if (gone[id])
                reappeared++;
            if (!seen[id]) {
                seen[id] = 1;
                /* the case shape of this body: the run's shapes are added in
                 * case order, so sim shape index == case shape index here */
                int k = B->shape[b];
                if (k < 0 || k >= c.nshapes) {
                    bad_shape++;
                    k = 0;
                }
                mass[id] = shape_mass[k];
                my_ins++;
                my_ins_m += mass[id];
            }
            stamp[id] = steps;
            double z = B->pos[b].z;
            if (z > 0.0) {
                my_res++;
                my_res_m += mass[id];
            } else {
                my_fall++;
                my_fall_m += mass[id];
                if (!out[id]) {
                    out[id] = 1;
                    my_dis++;
                    if (ph == TG_PHASE_FILL || ph == TG_PHASE_SETTLE)
                        early_exit++;
                }
            }
        }
        for (int id = 0; id < N; id++)
            if (seen[id] && !gone[id] && stamp[id] != steps) {
                gone[id] = 1;
                my_rem++;
                my_rem_m += mass[id];
                if (!(lastz[id] < -c.remove_depth))
                    bad_removal++;
                /* a removed body crossed z = 0 on the way: it was discharged
                 * even if it fell through in a single step */
                if (!out[id]) {
                    out[id] = 1;
                    my_dis++;
                }
            }
        tg_run_counts k;
        tg_run_get_counts(run, &k);
        int id_c = k.inserted - (k.resident + k.falling + k.removed);
        double id_m = fabs(k.inserted_mass - (k.resident_mass + k.falling_mass + k.removed_mass)) /
                      (k.inserted_mass > 0 ? k.inserted_mass : 1.0);
        if (id_c != 0)
            bad_identity++;
        if (id_m > worst_id_m)
            worst_id_m = id_m;
        int mine_c = my_ins != k.inserted || my_res != k.resident || my_fall != k.falling ||
                     my_rem != k.removed || my_ins != my_res + my_fall + my_rem;
        double ref = my_ins_m > 0 ? my_ins_m : 1.0;
        double mine_m = fmax(fmax(fabs(my_ins_m - k.inserted_mass), fabs(my_res_m - k.resident_mass)),
                             fmax(fabs(my_fall_m - k.falling_mass), fabs(my_rem_m - k.removed_mass)));
        mine_m = fmax(mine_m, fabs(my_ins_m - (my_res_m + my_fall_m + my_rem_m))) / ref;
        if (mine_m > worst_mine_m)
            worst_mine_m = mine_m;
        if (mine_c)
            bad_mine++;
        if (my_dis != k.discharged || k.discharged < k.removed)
            bad_dis++;
        if ((id_c != 0 || mine_c || my_dis != k.discharged) && shown < 5) {
            shown++;
            printf("  t = %.5f (%s): run inserted %d resident %d falling %d removed %d "
                   "discharged %d; here %d %d %d %d discharged %d\n",
                   tg_sim_time(sim), tg_phase_name(ph), k.inserted, k.resident, k.falling,
                   k.removed, k.discharged, my_ins, my_res, my_fall, my_rem, my_dis);
        }
        /* (2): shutter closed through this step */
        if (ph == TG_PHASE_FILL || ph == TG_PHASE_SETTLE) {
            steps_closed++;
            const tg_spheres *S = &sim->s;
            for (int i = 0; i < S->n; i++) {
                double rho = sqrt(S->kin[i].x * S->kin[i].x + S->kin[i].y * S->kin[i].y);
                double o = rho - vessel_radius(&c, S->kin[i].z);
                if (o > worst_out)
                    worst_out = o;
                if (S->kin[i].z < min_z)
                    min_z = S->kin[i].z;
            }
        }
    }
    if (st != TG_OK)
        printf("run failed: %s\n", err.msg);
    CHECK("the run ends without error", st == TG_OK);
    tg_run_counts k;
    tg_run_get_counts(run, &k);
    printf("  %ld steps (%ld with the shutter closed), %.1f s wall; end: %s\n", steps,
           steps_closed, now() - t0, run->end_reason);
    printf("  inserted %d (%.6g kg) resident %d falling %d removed %d (%.6g kg) discharged %d "
           "(%.6g kg), opened at t = %.4f s\n",
           k.inserted, k.inserted_mass, k.resident, k.falling, k.removed, k.removed_mass,
           k.discharged, k.discharged_mass, k.t_open);
    CHECK("all clusters were inserted", k.inserted == N);
    CHECK_ABS("steps where inserted != resident + falling + removed (counts, run)",
              (double)bad_identity, 0, 0);
    CHECK_ABS("worst |inserted - resident - falling - removed| / inserted (mass, run)",
              worst_id_m, 0, 1e-12);
    CHECK_ABS("steps where the run's counts differ from the bodies counted here",
              (double)bad_mine, 0, 0);
    CHECK_ABS("worst relative difference of the run's masses and the ones made here",
              worst_mine_m, 0, 1e-12);
    CHECK_ABS("bodies with a bad id or shape", (double)bad_shape, 0, 0);
    CHECK_ABS("removed clusters that were not below -remove_depth", (double)bad_removal, 0, 0);
    CHECK_ABS("removed clusters that came back", (double)reappeared, 0, 0);
    CHECK_ABS("steps where discharged != counted here or discharged < removed", (double)bad_dis,
              0, 0);
    CHECK_ABS("clusters below the outlet plane before the opening", (double)early_exit, 0, 0);
    CHECK("the outlet opened", k.t_open > 0);
    CHECK("clusters were removed (the discharge happened)", k.removed > 0);
    CHECK("discharged >= removed at the end", k.discharged >= k.removed);
    CHECK("the bed emptied (no arch: the outlet is 7.5 element diameters wide)", k.resident == 0);
    CHECK_ABS("removed + resident + falling at the end", k.removed + k.resident + k.falling,
              N, 0);
    printf("  shutter closed: largest rho - R(z) of a sphere centre %.4g m (R = %g m), "
           "lowest centre z = %.4g m\n",
           worst_out, c.radius, min_z);
    CHECK("steps checked with the shutter closed", steps_closed > 100);
    CHECK("no sphere centre outside the vessel wall (rho <= R(z))", worst_out <= 0.0);
    CHECK("no sphere centre below the shutter (z >= 0)", min_z >= 0.0);
    free(seen); free(gone); free(out); free(stamp); free(mass); free(lastz);
    tg_run_free(run);
}


/* ---- (3) and (4) --------------------------------------------------------- */

/* A simple cell grid of the spheres, made here (not the library's). */
typedef struct {
    double lo[3], cell;
    int dim[3];
    int *head, *next;
} mygrid;

static int mygrid_cell(const mygrid *g, const double p[3], int c[3])
{
    for (int d = 0; d < 3; d++) {
        c[d] = (int)floor((p[d] - g->lo[d]) / g->cell);
        if (c[d] < 0) c[d] = 0;
        if (c[d] >= g->dim[d]) c[d] = g->dim[d] - 1;
    }
    return (c[2] * g->dim[1] + c[1]) * g->dim[0] + c[0];
}

static void mygrid_build(mygrid *g, const tg_spheres *S, double rmax)
{
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    for (int i = 0; i < S->n; i++) {
        double p[3] = {S->kin[i].x, S->kin[i].y, S->kin[i].z};
        for (int d = 0; d < 3; d++) {
            lo[d] = fmin(lo[d], p[d]);
            hi[d] = fmax(hi[d], p[d]);
        }
    }
    g->cell = 2.0 * rmax;
    long nc = 1;
    for (int d = 0; d < 3; d++) {
        g->lo[d] = lo[d];
        g->dim[d] = (int)((hi[d] - lo[d]) / g->cell) + 1;
        nc *= g->dim[d];
    }
    g->head = malloc((size_t)nc * sizeof *g->head);
    g->next = malloc((size_t)(S->n > 0 ? S->n : 1) * sizeof *g->next);
    for (long k = 0; k < nc; k++)
        g->head[k] = -1;
    for (int i = 0; i < S->n; i++) {
        double p[3] = {S->kin[i].x, S->kin[i].y, S->kin[i].z};
        int c[3], k = mygrid_cell(g, p, c);
        g->next[i] = g->head[k];
        g->head[k] = i;
    }
}

static void mygrid_free(mygrid *g)
{
    free(g->head);
    free(g->next);
}

static int point_in_spheres(const mygrid *g, const tg_spheres *S, const double p[3])
{
    int c[3];
    mygrid_cell(g, p, c);
    for (int z = c[2] - 1; z <= c[2] + 1; z++)
        for (int y = c[1] - 1; y <= c[1] + 1; y++)
            for (int x = c[0] - 1; x <= c[0] + 1; x++) {
                if (x < 0 || y < 0 || z < 0 || x >= g->dim[0] || y >= g->dim[1] || z >= g->dim[2])
                    continue;
                for (int j = g->head[(z * g->dim[1] + y) * g->dim[0] + x]; j >= 0; j = g->next[j]) {
                    double dx = S->kin[j].x - p[0], dy = S->kin[j].y - p[1], dz = S->kin[j].z - p[2];
                    if (dx * dx + dy * dy + dz * dz < S->rad[j] * S->rad[j])
                        return 1;
                }
            }
    return 0;
}

/* Area of the intersection of a disc of radius a at distance d from the
 * origin with the disc of radius rp about the origin. */
static double disc_overlap(double a, double d, double rp)
{
    if (a <= 0.0 || d >= a + rp)
        return 0.0;
    if (d + a <= rp)
        return M_PI * a * a;
    if (d + rp <= a)
        return M_PI * rp * rp;
    double c1 = (d * d + a * a - rp * rp) / (2 * d * a), c2 = (d * d + rp * rp - a * a) / (2 * d * rp);
    c1 = fmax(-1.0, fmin(1.0, c1));
    c2 = fmax(-1.0, fmin(1.0, c2));
    double k = (-d + a + rp) * (d + a - rp) * (d - a + rp) * (d + a + rp);
    return a * a * acos(c1) + rp * rp * acos(c2) - 0.5 * sqrt(fmax(k, 0.0));
}

/* Volume of a sphere (centre at distance d from the axis, height zc, radius
 * r) inside the cylinder rho <= rp, z0 <= z <= z1: exact when it lies wholly
 * inside or outside, else slices z = zc + r sin(th) integrated by composite
 * Simpson in th (smooth, no end singularities). */
static double sphere_in_cylinder(double d, double zc, double r, double rp, double z0, double z1)
{
    if (d - r >= rp || zc + r <= z0 || zc - r >= z1)
        return 0.0;
    if (d + r <= rp && zc - r >= z0 && zc + r <= z1)
        return 4.0 / 3.0 * M_PI * r * r * r;
    double lo = fmax(z0, zc - r), hi = fmin(z1, zc + r);
    double a = asin(fmax(-1.0, fmin(1.0, (lo - zc) / r)));
    double b = asin(fmax(-1.0, fmin(1.0, (hi - zc) / r)));
    const int n = 512;
    double h = (b - a) / n, sum = 0.0;
    for (int k = 0; k <= n; k++) {
        double th = a + k * h, ct = cos(th);
        double f = disc_overlap(r * ct, d, rp) * r * ct;
        sum += f * (k == 0 || k == n ? 1.0 : (k % 2 ? 4.0 : 2.0));
    }
    return sum * h / 3.0;
}

/* The slice quadrature on cases with known answers: a sphere cut in half by
 * the probe's floor, and one cut by the floor and a ceiling at zc + r/2
 * (cap of height r/2 removed: pi h^2 (3r - h) / 3), with the lateral wall
 * far away, within 1e-9; one well inside the wall and cut by the floor
 * gives the same as on the axis. */
static void quadrature_test(void)
{
    printf("-- the slice quadrature of the packing estimate --\n");
    double r = 0.01, half = 2.0 / 3.0 * M_PI * r * r * r, h = 0.5 * r;
    CHECK_REL("sphere cut by the floor", sphere_in_cylinder(0.0, 0.0, r, 1.0, 0.0, 1.0), half, 1e-9);
    CHECK_REL("sphere cut by floor and ceiling",
              sphere_in_cylinder(0.0, 0.0, r, 1.0, 0.0, h),
              half - M_PI * h * h * (3 * r - h) / 3.0, 1e-9);
    CHECK_REL("sphere cut by the floor, off axis", sphere_in_cylinder(0.5, 0.0, r, 0.6, 0.0, 1.0),
              half, 1e-9);
}

static uint64_t mc_state = 0x2545f4914f6cdd1dULL;
static double mc_uniform(void) { return rng_uniform(&mc_state); }

static double max_cluster_speed(const tg_sim *sim)
{
    double vmax = 0.0;
    for (int b = 0; b < sim->b.n; b++) {
        tg_body_state s;
        tg_sim_body_get(sim, b, &s);
        double v = sqrt(s.vel[0] * s.vel[0] + s.vel[1] * s.vel[1] + s.vel[2] * s.vel[2]);
        double w = sqrt(s.omega[0] * s.omega[0] + s.omega[1] * s.omega[1] + s.omega[2] * s.omega[2]);
        double vb = v + w * sim->shapes[s.shape]->bound_radius;
        if (vb > vmax)
            vmax = vb;
    }
    return vmax;
}

/* The bed is taken to be at rest when it has been calm (kinetic energy and
 * speeds below the bounds) at this many checks in a row, 100 steps apart:
 * one calm check can fall just before a small collapse (a state calm at
 * one check then moved a cluster by 0.07 R in the 400 steps after). */
#define REST_CHECKS 4

static void bed_test(void)
{
    printf("-- (3) packing fraction, (4) a bed at rest on the shutter --\n");
    /* a flat-bottomed vessel: outlet 0.28 m in a 0.3 m cylinder, cone 10 deg
     * (z_cone = 1.8 mm), so the shutter is the floor */
    char *ov[] = {"run.threads=1", "run.end_time=10", "time.dt=1e-4", "vessel.diameter=0.3",
                  "vessel.height=0.6", "vessel.cone_angle=10", "vessel.outlet_diameter=0.28",
                  "particles.shapes=sphere", "particles.radius=0.01", "particles.count=2200",
                  "fill.mode=follow", "fill.drop_height=0.02", "fill.region_height=0.15",
                  "fill.interval=0.2", "settle.rest_speed=0.02", "settle.hold_time=0.02",
                  "settle.max_time=2"};
    int nov = (int)(sizeof ov / sizeof ov[0]);
    tg_case c;
    tg_run *run = make_run(nov, ov, &c);
    if (!run)
        return;
    tg_sim *sim = tg_run_sim(run);
    tg_error err = {0};
    tg_status st = TG_OK;
    double dt = c.dt, t0 = now();
    /* fill, through the run */
    while (st == TG_OK && tg_run_phase(run) == TG_PHASE_FILL)
        st = tg_run_execute(run, tg_sim_time(sim) + dt, &err);
    double t_fill = tg_sim_time(sim);
    /* settle by stepping the sim only (the run would open the outlet), until
     * the kinetic energy is below 2e-6 M g R and every cluster slower than
     * settle.rest_speed. A few rattlers keep rocking at a few mm/s for
     * long (e = 0.97, no rolling resistance), so the speed alone is a poor
     * test of rest. */
    double M = 0.0, grav = -sim->par.gravity[2];
    for (int b = 0; b < sim->b.n; b++)
        M += sim->b.mass[b];
    double W = M * grav, r = c.radius;
    double vmax = 1e9, ke = 1e9;
    int calm = 0;
    while (st == TG_OK && tg_sim_time(sim) < t_fill + c.settle_max_time) {
        st = tg_sim_step(sim, 100, &err);
        tg_sim_stats ss;
        tg_sim_get_stats(sim, &ss);
        ke = ss.kinetic_energy;
        vmax = max_cluster_speed(sim);
        calm = vmax < c.rest_speed && ke < 2e-6 * W * r ? calm + 1 : 0;
        if (calm == REST_CHECKS)
            break;
    }
    if (st != TG_OK)
        printf("run failed: %s\n", err.msg);
    CHECK("fill and settle end without error", st == TG_OK);
    printf("  filled at t = %.3f s, settled (max speed %.3g m/s, kinetic energy %.3g M g R) at "
           "t = %.3f s, %.1f s wall\n",
           t_fill, vmax, ke / (W * r), tg_sim_time(sim), now() - t0);
    CHECK("the bed came to rest (kinetic energy < 2e-6 M g R, speeds < settle.rest_speed)",
          vmax < c.rest_speed && ke < 2e-6 * W * r);
    CHECK("the bed is still in the settle phase (shutter closed)", tg_run_phase(run) == TG_PHASE_SETTLE);

    /* (3) the probe region of bed.c */
    const tg_spheres *S = &sim->s;
    double m = 6.0 * r;
    double Rc = 0.5 * c.bed_diameter;
    double z_cone = (Rc - 0.5 * c.outlet_diameter) * tan(c.cone_angle_deg * M_PI / 180.0);
    double H = tg_bed_height(run);
    double rp = Rc - m, z0 = z_cone + m, z1 = H - m;
    printf("  %d spheres, bed height %.4f m; probe: radius %.4f m, z %.4f .. %.4f m\n", S->n, H, rp,
           z0, z1);
    CHECK("the probe region is at least 4 diameters wide", rp >= 4 * 2 * r);
    CHECK("the probe region is at least 4 diameters tall", z1 - z0 >= 4 * 2 * r);
    double t1 = now();
    double phi_lat = tg_bed_packing(run, H);
    double t_lat = now() - t1;
    /* exact: spheres inside the probe, minus the lenses of overlapping pairs
     * whose lens centre is inside (triple overlaps are far smaller still) */
    mygrid g;
    mygrid_build(&g, S, sim->rmax);
    double Vin = 0.0, Vlens = 0.0, worst_ov = 0.0;
    int nin = 0;
    for (int i = 0; i < S->n; i++) {
        double d = sqrt(S->kin[i].x * S->kin[i].x + S->kin[i].y * S->kin[i].y);
        double v = sphere_in_cylinder(d, S->kin[i].z, S->rad[i], rp, z0, z1);
        Vin += v;
        nin += v > 0.0;
        double p[3] = {S->kin[i].x, S->kin[i].y, S->kin[i].z};
        int cc[3];
        mygrid_cell(&g, p, cc);
        for (int z = cc[2] - 1; z <= cc[2] + 1; z++)
            for (int y = cc[1] - 1; y <= cc[1] + 1; y++)
                for (int x = cc[0] - 1; x <= cc[0] + 1; x++) {
                    if (x < 0 || y < 0 || z < 0 || x >= g.dim[0] || y >= g.dim[1] || z >= g.dim[2])
                        continue;
                    for (int j = g.head[(z * g.dim[1] + y) * g.dim[0] + x]; j >= 0; j = g.next[j]) {
                        if (j <= i)
                            continue;
                        double dx = S->kin[j].x - S->kin[i].x, dy = S->kin[j].y - S->kin[i].y, dz = S->kin[j].z - S->kin[i].z;
                        double dd = sqrt(dx * dx + dy * dy + dz * dz), r1 = S->rad[i], r2 = S->rad[j];
                        if (dd >= r1 + r2)
                            continue;
                        worst_ov = fmax(worst_ov, (r1 + r2 - dd) / fmin(r1, r2));
                        /* the lens lies between the two spheres' surfaces */
                        double s1 = (dd * dd + r1 * r1 - r2 * r2) / (2 * dd) / dd;
                        double lx = S->kin[i].x + s1 * dx, ly = S->kin[i].y + s1 * dy, lz = S->kin[i].z + s1 * dz;
                        if (lx * lx + ly * ly <= rp * rp && lz >= z0 && lz <= z1)
                            Vlens += M_PI * (r1 + r2 - dd) * (r1 + r2 - dd) *
                                     (dd * dd + 2 * dd * (r1 + r2) - 3 * (r1 - r2) * (r1 - r2)) /
                                     (12 * dd);
                    }
                }
    }
    double Vp = M_PI * rp * rp * (z1 - z0);
    double phi_ex = (Vin - Vlens) / Vp;
    /* Monte Carlo */
    const long nmc = 400000;
    long hit = 0;
    for (long k = 0; k < nmc;) {
        double p[3] = {rp * (2 * mc_uniform() - 1), rp * (2 * mc_uniform() - 1),
                       z0 + (z1 - z0) * mc_uniform()};
        if (p[0] * p[0] + p[1] * p[1] > rp * rp)
            continue;
        k++;
        hit += point_in_spheres(&g, S, p);
    }
    mygrid_free(&g);
    double phi_mc = (double)hit / nmc, se = sqrt(phi_mc * (1 - phi_mc) / nmc);
    printf("  %d spheres meet the probe; lenses %.3g of the probe volume (largest overlap %.3g R); "
           "lattice estimate took %.2f s\n",
           nin, Vlens / Vp, worst_ov, t_lat);
    printf("  packing fraction: lattice (tg_bed_packing) %.5f, exact %.5f, Monte Carlo %.5f +- %.5f\n",
           phi_lat, phi_ex, phi_mc, se);
    CHECK("lattice packing fraction is a number", isfinite(phi_lat));
    CHECK("packing fraction (lattice) in [0.57, 0.64]", phi_lat >= 0.57 && phi_lat <= 0.64);
    CHECK("packing fraction (exact) in [0.57, 0.64]", phi_ex >= 0.57 && phi_ex <= 0.64);
    CHECK_ABS("packing fraction: lattice vs exact", phi_lat, phi_ex, 0.003);
    CHECK_ABS("packing fraction: Monte Carlo vs exact (5 standard errors)", phi_mc, phi_ex, 5 * se);

    /* (4) the bed at rest on the closed shutter */
    const tg_bodies *B = &sim->b;
    int nb = B->n;
    double *pos0 = malloc(3 * (size_t)nb * sizeof *pos0);
    for (int b = 0; b < nb; b++) {
        for (int d = 0; d < 3; d++)
            pos0[3 * b + d] = (&B->pos[b].x)[d];
    }
    CHECK("wall forces can be recorded", tg_sim_record_wall_forces(sim) == 0);
    int nw = sim->nwalls;
    double *wf = calloc(3 * (size_t)nw, sizeof *wf);
    const int nrest = 400;
    double ke_max = 0.0, f_min = 1e300, f_max = -1e300, f_sum = 0.0, f_first = 0.0, f_last = 0.0;
    double worst_bal = 0.0;
    tg_sim_stats ss;
    tg_sim_get_stats(sim, &ss);
    double ke0 = ss.kinetic_energy;
    for (int k = 0; k < nrest && st == TG_OK; k++) {
        if ((st = tg_sim_step(sim, 1, &err)) != TG_OK)
            break;
        tg_sim_wall_forces(sim, wf);
        double fz = 0.0;
        for (int w = 0; w < nw; w++)
            fz -= wf[3 * w + 2]; /* the bed feels minus what the walls feel */
        /* the same from the bodies: pair forces cancel, so the sum of the
         * contact forces on all clusters is the walls' force on the bed */
        double fb = 0.0;
        for (int b = 0; b < B->n; b++) {
            tg_body_state bs;
            tg_sim_body_get(sim, b, &bs);
            fb += bs.force[2];
        }
        worst_bal = fmax(worst_bal, fabs(fb - fz) / W);
        if (k == 0)
            f_first = fz;
        f_last = fz;
        f_sum += fz;
        f_min = fmin(f_min, fz);
        f_max = fmax(f_max, fz);
        tg_sim_get_stats(sim, &ss);
        ke_max = fmax(ke_max, ss.kinetic_energy);
    }
    CHECK("the rest steps run without error", st == TG_OK);
    CHECK_ABS("bodies present", B->n, nb, 0);
    double dmax = 0.0;
    for (int b = 0; b < nb && b < B->n; b++) {
        double dd = 0.0;
        for (int d = 0; d < 3; d++) {
            double e = (&B->pos[b].x)[d] - pos0[3 * b + d];
            dd += e * e;
        }
        dmax = fmax(dmax, sqrt(dd));
    }
    /* where the support comes from: wall features of the profile (shutter
     * face 1, cone face 3, cylinder face 5; even numbers: rim circles) */
    double part[4] = {0, 0, 0, 0};
    for (int i = 0; i < S->n; i++)
        for (int k = 0; k < TG_WALL_SLOTS && tg_sphere_wkey(S, i); k++) {
            int32_t key = tg_sphere_wkey(S, i)[k];
            if (key < 0)
                continue;
            double fz = tg_sphere_wf(S, i)[3 * k + 2];
            int f = key % 256;
            part[f == 1 ? 0 : f == 3 ? 1 : f == 5 ? 2 : 3] += fz;
        }
    printf("  %d clusters, weight M g = %.6g N; vertical wall force on the bed over %d steps: "
           "first %.6g, last %.6g, mean %.6g, min %.6g, max %.6g N\n",
           nb, W, nrest, f_first, f_last, f_sum / nrest, f_min, f_max);
    printf("  last step, by wall feature: shutter %.5g N, cone %.5g N, cylinder (friction) %.5g N, "
           "rim circles %.5g N\n",
           part[0], part[1], part[2], part[3]);
    printf("  kinetic energy %.3g J at the start, largest %.3g J (M g R = %.3g J); largest cluster "
           "displacement %.3g R\n",
           ke0, ke_max, W * r, dmax / r);
    CHECK_REL("mean vertical wall force on the bed / weight", f_sum / nrest / W, 1.0, 0.02);
    CHECK_REL("vertical wall force at the first step / weight", f_first / W, 1.0, 0.02);
    CHECK_REL("vertical wall force at the last step / weight", f_last / W, 1.0, 0.02);
    CHECK_ABS("worst |sum of cluster contact forces - wall force| / weight", worst_bal, 0, 1e-9);
    CHECK_ABS("largest kinetic energy / (M g R)", ke_max / (W * r), 0, 1e-5);
    CHECK_ABS("largest cluster displacement / R", dmax / r, 0, 0.01);
    free(pos0);
    free(wf);

    /* the run's own measurement at its opening: it must see the same bed */
    while (st == TG_OK && tg_run_phase(run) == TG_PHASE_SETTLE)
        st = tg_run_execute(run, tg_sim_time(sim) + dt, &err);
    tg_run_counts k;
    tg_run_get_counts(run, &k);
    printf("  the run opened at t = %.4f s: bed height %.5f m, packing fraction %.5f\n", k.t_open,
           k.bed_height, k.packing_fraction);
    CHECK("the run opened the outlet", st == TG_OK && k.t_open > 0);
    CHECK_ABS("the run's packing fraction vs the one measured before (4)", k.packing_fraction,
              phi_lat, 0.002);
    CHECK_ABS("the run's bed height vs the one measured before (4), m", k.bed_height, H, 0.01 * r);
    printf("  bed test: %.1f s wall\n", now() - t0);
    tg_run_free(run);
}

int main(void)
{
    setvbuf(stdout, NULL, _IONBF, 0); /* a crash still shows how far it got */
    quadrature_test();
    discharge_test();
    bed_test();
    return check_done();
}
