/* bench/htr.c: tangle_htr, one process stepping a bed the size of HTR-PM's
 * core (docs/performance.md, "On MPI ranks"): does it fit in memory, and
 * what does a step cost?
 *
 *   tangle_htr [--steps S] [--threads T] [--height H]
 *
 * The bed: a cylinder of 3 m diameter, H m (default 12.75) of bed, filled with
 * rigid 8-sphere rods of the paper's 15 mm spheres (rod(8)), lying along x
 * in rows on a hexagonal lattice in y and z, each pressed 2 um into its
 * neighbours (a Hertz force of the order of a sphere's weight, so that the
 * bed's contacts are all there at once, as in a bed at rest), every rod
 * inside the wall: 425,075 clusters, 3.40 million element spheres, at a
 * solid fraction of 0.53. HTR-PM's core (3 m by about 11 m) holds some
 * 420,000 pebbles of 6 cm, the volume of one of these clusters each, at
 * 0.61; this looser lattice needs 12.75 m for as many. Rods
 * and not the paper's U- and Z-shapes: those cannot be laid out that
 * densely without a fill, which at this size would take days here. Then
 * S steps (default 300) at dt = 5e-5 s under gravity, the list rebuilt
 * after the first (which finds every contact new). Prints the bed, the
 * time of the first two steps and of the rest, sphere-steps per
 * second, and the peak memory (ru_maxrss) per sphere.
 */
#include "tangle.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

int main(int argc, char **argv)
{
    long steps = 300;
    setvbuf(stdout, NULL, _IOLBF, 0);
    int threads = 0;
    double height = 12.75;
    for (int a = 1; a + 1 < argc; a += 2) {
        if (!strcmp(argv[a], "--steps"))
            steps = atol(argv[a + 1]) > 3 ? atol(argv[a + 1]) : 3;
        else if (!strcmp(argv[a], "--threads"))
            threads = atoi(argv[a + 1]);
        else if (!strcmp(argv[a], "--height"))
            height = atof(argv[a + 1]);
    }
    tg_sim_params p = tg_sim_params_default();
    p.dt = 5e-5;
    p.threads = threads;
    tg_sim *sim = NULL;
    tg_error err = {0};
    if (tg_sim_create(&p, &sim, &err) != TG_OK) {
        fprintf(stderr, "tangle_htr: %s\n", err.msg);
        return 1;
    }
    const tg_material m = tg_material_paper();
    const int mat = tg_sim_add_material(sim, &m);
    const double r = 0.015, R = 1.5, gap = -2e-6; /* 2 um overlaps: in contact */
    tg_shape *rod = NULL;
    if (tg_shape_create("rod(8)", r, m.density, &rod, &err) != TG_OK) {
        fprintf(stderr, "tangle_htr: %s\n", err.msg);
        return 1;
    }
    /* the rod's long axis in its own frame (principal axes: which one is
     * the shape's business), turned onto x */
    int ax = 0;
    for (int k = 1; k < 3; k++)
        if (fabs(rod->pos[21 + k] - rod->pos[k]) > fabs(rod->pos[21 + ax] - rod->pos[ax]))
            ax = k;
    const double h = sqrt(0.5);
    const double q[4] = {ax == 0 ? 1.0 : h, 0.0, ax == 2 ? h : 0.0, ax == 1 ? -h : 0.0};
    const int shape = tg_sim_add_shape(sim, rod);
    /* the wall: floor, cylinder, rim above the bed */
    const double pr[3] = {0.0, R, R}, pz[3] = {0.0, 0.0, height + 1.0};
    tg_sim_add_profile(sim, 3, pr, pz, mat);
    const double d = 2 * r + gap, len = 8 * 2 * r + gap; /* the lattice */
    const double zero[3] = {0, 0, 0};
    long n = 0;
    const double t0 = now();
    for (int iz = 0;; iz++) {
        const double z = r + gap + iz * d * sqrt(3.0) / 2;
        if (z > height - r)
            break;
        for (int iy = 0;; iy++) {
            const double y = -R + r + gap + iy * d + (iz % 2 ? d / 2 : 0.0);
            if (y > R - r)
                break;
            for (int ix = 0;; ix++) {
                const double x0 = -R + ix * len + (iz % 2 ? len / 2 : 0.0);
                if (x0 + len > R)
                    break;
                /* the rod's ends must be inside the wall, a gap from it */
                const double xa = x0 + r, xb = x0 + len - gap - r;
                const double lim = (R - r - gap) * (R - r - gap);
                if (xa * xa + y * y > lim || xb * xb + y * y > lim)
                    continue;
                const double c[3] = {0.5 * (xa + xb), y, z};
                if (tg_sim_add_body(sim, shape, mat, c, q, zero, zero) < 0) {
                    fprintf(stderr, "tangle_htr: out of memory at %ld clusters\n", n);
                    return 1;
                }
                n++;
            }
        }
    }
    const double t1 = now();
    printf("htr bed: %ld rod(8) clusters, %ld spheres of %.0f mm in a %.1f m x %.1f m "
           "cylinder (made in %.1f s)\n",
           n, 8 * n, 1e3 * r, 2 * R, height, t1 - t0);
    if (tg_sim_step(sim, 1, &err) != TG_OK) {
        fprintf(stderr, "tangle_htr: %s\n", err.msg);
        return 1;
    }
    /* the first step found every contact apart at its rebuild (a bed made
     * in contact has no history), so all are late contacts (space/late.h):
     * a rebuild now makes them the list's part in contact, as in a bed that
     * came to rest */
    tg_sim_request_rebuild(sim);
    if (tg_sim_step(sim, 1, &err) != TG_OK) {
        fprintf(stderr, "tangle_htr: %s\n", err.msg);
        return 1;
    }
    const double t2 = now();
    if (tg_sim_step(sim, steps - 2, &err) != TG_OK) {
        fprintf(stderr, "tangle_htr: %s\n", err.msg);
        return 1;
    }
    const double t3 = now();
    tg_sim_stats s;
    tg_sim_get_stats(sim, &s);
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    const double per = (t3 - t2) / (steps - 2);
    printf("htr steps: the first two %.2f s (two neighbour lists made), then %.3f s a step over "
           "%ld steps: %.3e sphere-steps/s; %d pair and %d wall contacts at the end\n",
           t2 - t1, per, steps - 2, 8.0 * n / per, s.contacts, s.wall_contacts);
    printf("htr memory: peak RSS %.2f GiB = %.0f B/sphere; a 90 s discharge at dt 5e-5 s "
           "(1.8e6 steps) would take %.1f days at this rate\n",
           ru.ru_maxrss / 1048576.0, ru.ru_maxrss * 1024.0 / (8.0 * n), per * 1.8e6 / 86400);
    tg_sim_free(sim);
    return 0;
}
