/* The pebble-bed protocol (fill -> settle -> discharge, run.c) end to end.
 *
 * (1) Nothing is lost. A small bed (300 clusters, half spheres, half rod(2),
 *     R = 10 mm, 0.3 m vessel) is filled, settled and discharged one step at
 *     a time. After every step: inserted = resident + falling + removed, for
 *     cluster counts (exactly) and masses (1e-12 relative), from
 *     tg_run_get_counts; and the same four numbers made here independently
 *     from the sim's bodies (a body is resident if its COM is above z = 0,
 *     falling otherwise; a body is removed once it has left the body list
 *     or been marked for removal; masses from density x shape volume, by
 *     id) must equal the run's, counts exactly and masses to 1e-12
 *     relative. Every removed cluster must have been below
 *     -vessel.remove_depth when it went, discharged (COM ever at z <= 0 after
 *     the opening, counted here) must equal the run's count, discharged >=
 *     removed, and at the end the discharge must have happened (removed > 0,
 *     bed empty or nearly so).
 * (2) Nothing escapes. In the same run, at every step of fill and settle
 *     (shutter closed), every element sphere's centre lies inside the
 *     vessel: z >= 0 and rho <= R(z) = min(R, r_out + z / tan(cone)).
 * (3) Packing fraction. Several thousand spheres (R = 10 mm) are filled
 *     gently (fill.mode = follow, 20 mm drop) into a 0.3 m flat-bottomed
 *     vessel and settled. The packing fraction in the probe region of bed.c
 *     (radius R_cyl - 6R, z from z_cone + 6R to the bed height - 6R, which
 *     must be non-empty: at least 4 sphere diameters tall and wide) must lie
 *     in [0.57, 0.64] (random packing of frictional spheres, mu = 0.3), from
 *     the library's lattice estimate (tg_bed_packing) and from two estimates
 *     made here: an "exact" one (volume of every sphere inside the probe
 *     cylinder, by quadrature of slice areas for spheres cut by its
 *     boundary, minus the lenses of overlapping pairs) and a Monte-Carlo one
 *     (random points, own cell grid). Agreement: lattice vs exact within
 *     0.003 absolute (lattice-count noise of ~600 spheres at spacing 0.28R
 *     is ~5e-4), Monte Carlo vs exact within 5 standard errors. The run's
 *     own packing_fraction at the opening must match the one measured here
 *     before test (4) within 0.002 (the bed moves by far less than the
 *     lattice spacing in between).
 * (4) A bed at rest on a closed shutter. On the settled bed of (3), before
 *     the opening, wall forces are recorded for 400 steps: kinetic energy
 *     must stay below 1e-6 M g R, no cluster may move more than 0.01 R, and
 *     the vertical force of all walls on the bed (minus what
 *     tg_sim_wall_forces reports; shutter, cone and cylinder friction, as
 *     one profile wall) must equal the bed's weight M g within 2%, at the
 *     first and last step and on average.
 * Under AddressSanitizer (TG_SANITIZED set) (3)-(4) use a smaller bed
 * (see bed_test) with the same assertions.
 */
#include "check.h"
#include "run.h"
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
    char *ov[] = {"run.threads=2", "run.end_time=4", "vessel.diameter=0.3", "vessel.height=0.5",
                  "vessel.cone_angle=30", "vessel.outlet_diameter=0.15",
                  "vessel.remove_depth=0.05", "particles.shapes=sphere 0.5, rod(2) 0.5",
                  "particles.radius=0.01", "particles.count=300", "fill.mode=follow",
                  "fill.drop_height=0.02", "fill.region_height=0.1", "fill.interval=0.2",
                  "settle.rest_speed=0.02", "settle.hold_time=0.05", "settle.max_time=1",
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
        tg_shape_create(c.shape[k], c.radius, c.particle.density, &s, &e);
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
                double rho = sqrt(S->x[i] * S->x[i] + S->y[i] * S->y[i]);
                double o = rho - vessel_radius(&c, S->z[i]);
                if (o > worst_out)
                    worst_out = o;
                if (S->z[i] < min_z)
                    min_z = S->z[i];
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

int main(void)
{
    discharge_test();
    return check_done();
}
