/* Momentum and angular momentum through collisions (no gravity, no walls).
 *
 * A contact puts f on i and -f on j, and its torques about the spheres'
 * centres are (a_i n) x f and (-a_j n) x (-f) with a_i + a_j = d, the
 * distance of the centres (the contact point lies on the line of centres).
 * About any point these add up to zero: (x_i - x_j) x f + (a_i + a_j) n x f
 * = (-d n + d n) x f. A body adds its spheres' torques about its centre of
 * mass X with (x_s - X) x F_s. Every kick of the velocity-Verlet step uses
 * forces of the positions it has, and the drift moves x along v, so the
 * step keeps the total momentum P = sum m v and angular momentum about the
 * origin L = sum (m x x v + L_b) to rounding, whatever the contact law's
 * history does. Checked, relative to sum m |x| |v| + |L_b| at the start:
 *  (1) two spheres of unequal radii (15 and 6 mm), oblique, spinning, with
 *      friction: a torque on the partner taken with the owner's lever a_i
 *      breaks L by (a_i - a_j) |n x f| each step of contact;
 *  (2) two u(2:6,90) clusters, oblique, spinning: the sums of a cluster's
 *      sphere forces and torques about its centre of mass;
 *  (3) a cluster and a sphere of another radius;
 *  (4) two equal spheres: a bed of single spheres of one radius keeps the
 *      torque a (n x f) in the pair record instead of the contact point
 *      (sim->tau), which this case takes.
 * Each case must touch (contacts seen), and trade angular momentum between
 * the bodies (the bodies' own L_b change by more than 1% of the scale), so
 * that the check is not met by bodies that never interact.
 */
#include "check.h"
#include "tangle.h"
#include <stdlib.h>
#include <string.h>

#define NB 2

static void cross(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

static double norm(const double a[3]) { return sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

/* Total momentum P, angular momentum L about the origin, the scale
 * sum m |x| |v| + |L_b|, and each body's own L_b. */
static void totals(const tg_sim *sim, const double m[NB], double P[3], double L[3], double *scale,
                   double Lb[NB][3])
{
    memset(P, 0, 3 * sizeof *P);
    memset(L, 0, 3 * sizeof *L);
    *scale = 0.0;
    for (int b = 0; b < NB; b++) {
        tg_body_state s;
        tg_sim_body_get(sim, b, &s);
        double xv[3];
        cross(s.pos, s.vel, xv);
        for (int d = 0; d < 3; d++) {
            P[d] += m[b] * s.vel[d];
            L[d] += m[b] * xv[d] + s.angmom[d];
            Lb[b][d] = s.angmom[d];
        }
        *scale += m[b] * norm(s.pos) * norm(s.vel) + norm(s.angmom);
    }
}

/* Two bodies of shapes spec[0], spec[1] (element radii rad[]) at x[], with
 * velocities v[], spins w[] and orientations q[]; runs until they have
 * touched and parted, and checks P and L. */
static void collide(const char *name, const char *const spec[NB], const double rad[NB],
                    const double x[NB][3], const double v[NB][3], const double w[NB][3],
                    const double q[NB][4])
{
    printf("-- %s --\n", name);
    tg_error err;
    tg_material mat = tg_material_paper();
    mat.mu = 0.5; /* friction that slides and sticks in one impact */
    tg_sim_params p = tg_sim_params_default();
    p.gravity[0] = p.gravity[1] = p.gravity[2] = 0.0;
    p.dt = 1e-5;
    p.threads = 1;
    tg_sim *sim;
    if (tg_sim_create(&p, &sim, &err) != TG_OK) {
        printf("sim: %s\n", err.msg);
        CHECK("sim created", 0);
        return;
    }
    int mi = tg_sim_add_material(sim, &mat);
    double m[NB];
    for (int b = 0; b < NB; b++) {
        tg_shape *sh;
        if (tg_shape_create(spec[b], rad[b], mat.density, &sh, &err) != TG_OK) {
            printf("shape %s: %s\n", spec[b], err.msg);
            CHECK("shape made", 0);
            tg_sim_free(sim);
            return;
        }
        m[b] = sh->mass;
        int s = tg_sim_add_shape(sim, sh);
        tg_sim_add_body(sim, s, mi, x[b], q[b], v[b], w[b]);
    }
    double P0[3], L0[3], scale, Lb0[NB][3];
    totals(sim, m, P0, L0, &scale, Lb0);
    double dP = 0.0, dL = 0.0, P[3], L[3], sc, Lb[NB][3];
    int touched = 0, parted = 0;
    long steps = 0, in_contact = 0;
    tg_status st = TG_OK;
    while (!parted && steps < 200000 && st == TG_OK) {
        st = tg_sim_step(sim, 1, &err);
        steps++;
        tg_sim_stats ss;
        tg_sim_get_stats(sim, &ss);
        touched |= ss.contacts > 0;
        in_contact += ss.contacts > 0;
        parted = touched && ss.contacts == 0 && steps > in_contact + 100;
        totals(sim, m, P, L, &sc, Lb);
        double eP[3], eL[3];
        for (int d = 0; d < 3; d++) {
            eP[d] = P[d] - P0[d];
            eL[d] = L[d] - L0[d];
        }
        dP = fmax(dP, norm(eP));
        dL = fmax(dL, norm(eL));
    }
    if (st != TG_OK)
        printf("step: %s\n", err.msg);
    double pscale = m[0] * norm(v[0]) + m[1] * norm(v[1]);
    double traded = 0.0;
    for (int b = 0; b < NB; b++) {
        double e[3] = {Lb[b][0] - Lb0[b][0], Lb[b][1] - Lb0[b][1], Lb[b][2] - Lb0[b][2]};
        traded = fmax(traded, norm(e));
    }
    printf("  %ld steps, %ld in contact; the bodies' own angular momentum changed by up to %.3g of "
           "the scale %.3g kg m^2/s\n",
           steps, in_contact, traded / scale, scale);
    CHECK("steps run without error", st == TG_OK);
    CHECK("the bodies touched and parted", touched && parted);
    CHECK("angular momentum was traded (> 1% of the scale)", traded > 0.01 * scale);
    CHECK_ABS("largest |P - P0| / sum m |v|", dP / pscale, 0, 1e-12);
    CHECK_ABS("largest |L - L0| / sum (m |x| |v| + |L_b|)", dL / scale, 0, 1e-12);
    tg_sim_free(sim);
}

int main(void)
{
    const double q0[4] = {1, 0, 0, 0};
    /* a turned orientation: 40 deg about (1, 2, 3)/|.| */
    const double h = 0.5 * 40.0 * M_PI / 180.0, a[3] = {1, 2, 3}, na = sqrt(14.0);
    const double q1[4] = {cos(h), sin(h) * a[0] / na, sin(h) * a[1] / na, sin(h) * a[2] / na};
    {
        const char *spec[NB] = {"sphere", "sphere"};
        const double rad[NB] = {0.015, 0.006};
        /* B passes A off-centre (impact parameter 0.6 of the radii's sum) */
        const double x[NB][3] = {{0.0, 0.0, 0.0}, {0.04, 0.6 * 0.021, 0.002}};
        const double v[NB][3] = {{0.3, 0.0, 0.05}, {-0.5, 0.0, 0.0}};
        const double w[NB][3] = {{0.0, 0.0, 40.0}, {15.0, -60.0, 0.0}};
        const double q[NB][4] = {{1, 0, 0, 0}, {1, 0, 0, 0}};
        collide("(1) two spheres of unequal radii", spec, rad, x, v, w, q);
    }
    {
        const char *spec[NB] = {"u(2:6,90)", "u(2:6,90)"};
        const double rad[NB] = {0.01, 0.01};
        const double x[NB][3] = {{0.0, 0.0, 0.0}, {0.09, 0.015, 0.01}};
        const double v[NB][3] = {{0.2, 0.0, 0.0}, {-0.3, 0.0, 0.02}};
        const double w[NB][3] = {{0.0, 3.0, 1.0}, {-2.0, 0.0, 4.0}};
        const double q[NB][4] = {{q0[0], q0[1], q0[2], q0[3]}, {q1[0], q1[1], q1[2], q1[3]}};
        collide("(2) two u(2:6,90) clusters", spec, rad, x, v, w, q);
    }
    {
        const char *spec[NB] = {"u(2:6,90)", "sphere"};
        const double rad[NB] = {0.01, 0.016};
        const double x[NB][3] = {{0.0, 0.0, 0.0}, {0.08, 0.02, 0.0}};
        const double v[NB][3] = {{0.25, 0.0, 0.0}, {-0.25, 0.0, 0.0}};
        const double w[NB][3] = {{0.0, 0.0, 5.0}, {0.0, 10.0, 0.0}};
        const double q[NB][4] = {{q1[0], q1[1], q1[2], q1[3]}, {q0[0], q0[1], q0[2], q0[3]}};
        collide("(3) a cluster and a sphere of another radius", spec, rad, x, v, w, q);
    }
    {
        const char *spec[NB] = {"sphere", "sphere"};
        const double rad[NB] = {0.01, 0.01};
        const double x[NB][3] = {{0.0, 0.0, 0.0}, {0.03, 0.6 * 0.02, -0.003}};
        const double v[NB][3] = {{0.2, 0.0, 0.0}, {-0.4, 0.05, 0.0}};
        const double w[NB][3] = {{0.0, 30.0, 120.0}, {-60.0, 0.0, 45.0}};
        const double q[NB][4] = {{1, 0, 0, 0}, {1, 0, 0, 0}};
        collide("(4) two equal spheres", spec, rad, x, v, w, q);
    }
    return check_done();
}
