/* Torque-free rotation of an asymmetric cluster (SPEC §1.3) against the
 * conservation laws and against Euler's equations solved exactly (Landau &
 * Lifshitz §37; validation-notes §6).
 *
 * (a) z(3:4,45), no walls, no gravity, generic orientation and angular
 *     velocity, 10^6 steps at the default dt = 5e-5 s: the kinetic energy
 *     E = 1/2 L.w and |L| stay within 1e-6 (relative) of their initial values,
 *     at the end and at every 1000th step; the world vector L itself stays
 *     within 1e-12 (no torque: it is only kicked by zero); |q| = 1 to 1e-12.
 * (b) Spin about the intermediate principal axis with a 1e-3 perturbation
 *     along axes 1 and 3 (tennis-racket / Dzhanibekov effect): the body-frame
 *     component w2 changes sign, swings to the analytic amplitude of both
 *     signs (within 1e-3), and the flip period (twice the spacing of
 *     successive zero crossings of w2) matches T = 4K(k)/lambda within 1%.
 * (c) Generic rotations near axis 1 and near axis 3: the period of w2 matches
 *     4K(k)/lambda within 1e-5 at the default dt; with coarse steps the
 *     period error falls as dt^2 (error ratio 4 +- 0.4 per halving of dt).
 * (d) The same cluster added to a settled-in bed of single spheres of one
 *     radius (whose steps take the one-sphere way, sim->tau) and stepped
 *     once turns and moves exactly as it does alone: the same quaternion,
 *     angular momentum and sphere positions, to the bit (0 difference), so
 *     its first step is not taken the spheres' way.
 * K(k) is computed with the arithmetic-geometric mean, and the analytic
 * period formula is first checked against the reference periods for
 * I = (1, 2, 3) kg m^2 in validation-notes §6 (to 1e-6).
 */
#include "check.h"
#include "tangle.h"
#include <string.h>

/* complete elliptic integral of the first kind, K(k) = pi / (2 agm(1, k')) */
static double ellip_K(double k)
{
    double a = 1.0, b = sqrt(1.0 - k * k);
    for (int i = 0; i < 60 && fabs(a - b) > 1e-16 * a; i++) {
        double an = 0.5 * (a + b);
        b = sqrt(a * b);
        a = an;
    }
    return M_PI / (2.0 * a);
}

/* Analytic period of the body-frame angular velocity of a free top with
 * principal moments I[0] < I[1] < I[2] and body-frame angular velocity w.
 * Also returns the amplitude of w2 (the sn component). */
static double free_top_period(const double I_in[3], const double w[3], double *amp2)
{
    double I1 = I_in[0], I2 = I_in[1], I3 = I_in[2];
    double twoE = I1 * w[0] * w[0] + I2 * w[1] * w[1] + I3 * w[2] * w[2];
    double L2 = I1 * I1 * w[0] * w[0] + I2 * I2 * w[1] * w[1] + I3 * I3 * w[2] * w[2];
    if (L2 < twoE * I2) { /* swap indices 1 and 3 */
        double t = I1;
        I1 = I3;
        I3 = t;
    }
    double lam = sqrt((I3 - I2) * (L2 - twoE * I1) / (I1 * I2 * I3));
    double k2 = (I2 - I1) * (twoE * I3 - L2) / ((I3 - I2) * (L2 - twoE * I1));
    if (amp2)
        *amp2 = sqrt((twoE * I3 - L2) / (I2 * (I3 - I2)));
    return 4.0 * ellip_K(sqrt(k2)) / lam;
}

/* body-frame vector of a world vector: R(q)^T v, q = (w, x, y, z) */
static void to_body(const double q[4], const double v[3], double out[3])
{
    double w = q[0], x = q[1], y = q[2], z = q[3];
    double m[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (x * z + w * y),
                   2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                   2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
    for (int i = 0; i < 3; i++)
        out[i] = m[i] * v[0] + m[3 + i] * v[1] + m[6 + i] * v[2];
}

static tg_sim *make_sim(double dt, const double q[4], const double w[3], double I[3])
{
    tg_error err;
    tg_material m = tg_material_paper();
    tg_shape *sh;
    if (tg_shape_create("z(3:4,45)", 0.015, m.density, &sh, &err) != TG_OK) {
        printf("shape: %s\n", err.msg);
        return NULL;
    }
    memcpy(I, sh->inertia, 3 * sizeof *I);
    tg_sim_params p = tg_sim_params_default();
    p.dt = dt;
    p.gravity[0] = p.gravity[1] = p.gravity[2] = 0.0;
    p.threads = 1;
    tg_sim *sim;
    if (tg_sim_create(&p, &sim, &err) != TG_OK) {
        printf("sim: %s\n", err.msg);
        tg_shape_free(sh);
        return NULL;
    }
    int mat = tg_sim_add_material(sim, &m);
    int s = tg_sim_add_shape(sim, sh);
    double x[3] = {0, 0, 0}, v[3] = {0, 0, 0};
    tg_sim_add_body(sim, s, mat, x, q, v, w);
    return sim;
}

static double norm3(const double v[3]) { return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

/* (a) conservation over 10^6 steps */
static void conservation(void)
{
    double q[4] = {0.9, 0.2, -0.3, 0.25}, w[3] = {3.0, -5.0, 7.0}, I[3];
    tg_sim *sim = make_sim(5e-5, q, w, I);
    if (!sim) {
        CHECK("simulation set up", 0);
        return;
    }
    printf("z(3:4,45) principal moments %.9g %.9g %.9g kg m^2\n", I[0], I[1], I[2]);
    CHECK("principal moments distinct (asymmetric top)",
          I[1] - I[0] > 0.05 * I[2] && I[2] - I[1] > 0.05 * I[2]);
    tg_body_state b;
    tg_sim_stats st;
    tg_sim_body_get(sim, 0, &b);
    tg_sim_get_stats(sim, &st);
    double L0[3], wb0[3];
    memcpy(L0, b.angmom, sizeof L0);
    to_body(b.q, b.omega, wb0);
    double E0 = 0.5 * (b.angmom[0] * b.omega[0] + b.angmom[1] * b.omega[1] + b.angmom[2] * b.omega[2]);
    double nL0 = norm3(L0);
    CHECK_REL("initial E from stats = 1/2 L.w", st.kinetic_energy, E0, 1e-14);
    CHECK_REL("initial E = 1/2 sum I w_body^2",
              E0, 0.5 * (I[0] * wb0[0] * wb0[0] + I[1] * wb0[1] * wb0[1] + I[2] * wb0[2] * wb0[2]),
              1e-12);
    double dE = 0, dEs = 0, dLn = 0, dLv = 0, dq = 0, wbmin = 1e300, wbmax = -1e300;
    tg_error err;
    int ok = 1;
    for (int chunk = 0; chunk < 1000 && ok; chunk++) {
        if (tg_sim_step(sim, 1000, &err) != TG_OK) {
            printf("step: %s\n", err.msg);
            ok = 0;
            break;
        }
        tg_sim_body_get(sim, 0, &b);
        tg_sim_get_stats(sim, &st);
        double E = 0.5 * (b.angmom[0] * b.omega[0] + b.angmom[1] * b.omega[1] + b.angmom[2] * b.omega[2]);
        double e1 = fabs(E - E0) / E0, e2 = fabs(st.kinetic_energy - E0) / E0;
        double e3 = fabs(norm3(b.angmom) - nL0) / nL0;
        double dl[3] = {b.angmom[0] - L0[0], b.angmom[1] - L0[1], b.angmom[2] - L0[2]};
        double e4 = norm3(dl) / nL0;
        double e5 = fabs(sqrt(b.q[0] * b.q[0] + b.q[1] * b.q[1] + b.q[2] * b.q[2] + b.q[3] * b.q[3]) - 1.0);
        double wb[3];
        to_body(b.q, b.omega, wb);
        if (wb[0] < wbmin) wbmin = wb[0];
        if (wb[0] > wbmax) wbmax = wb[0];
        if (e1 > dE) dE = e1;
        if (e2 > dEs) dEs = e2;
        if (e3 > dLn) dLn = e3;
        if (e4 > dLv) dLv = e4;
        if (e5 > dq) dq = e5;
    }
    CHECK("10^6 steps ran", ok);
    tg_sim_body_get(sim, 0, &b);
    double E1 = 0.5 * (b.angmom[0] * b.omega[0] + b.angmom[1] * b.omega[1] + b.angmom[2] * b.omega[2]);
    printf("after %ld steps (t = %g s): body-frame w1 ranged over [%g, %g] rad/s\n", st.steps,
           tg_sim_time(sim), wbmin, wbmax);
    CHECK("the body tumbles (body-frame w1 varies by > 10%)", wbmax - wbmin > 0.1 * norm3(w));
    CHECK_REL("E after 10^6 steps", E1, E0, 1e-6);
    CHECK_REL("|L| after 10^6 steps", norm3(b.angmom), nL0, 1e-6);
    CHECK_ABS("max |E - E0|/E0 over samples every 1000 steps (1/2 L.w)", dE, 0.0, 1e-6);
    CHECK_ABS("max |E - E0|/E0 over samples (tg_sim_get_stats)", dEs, 0.0, 1e-6);
    CHECK_ABS("max ||L| - |L0||/|L0| over samples", dLn, 0.0, 1e-6);
    CHECK_ABS("max |L - L0|/|L0| (world vector, torque-free) over samples", dLv, 0.0, 1e-12);
    CHECK_ABS("max ||q| - 1| over samples", dq, 0.0, 1e-12);
    tg_sim_free(sim);
}

/* Runs until `periods` analytic periods have passed, stepping once at a time,
 * and returns the measured period of the body-frame w2 (twice the mean
 * spacing of its zero crossings); w2min/w2max get its extremes. */
static double measure_period(double dt, const double wb0[3], double periods, double *T_an,
                             double *amp, double *w2min, double *w2max, int *ncross)
{
    double q[4] = {1, 0, 0, 0}, I[3];
    tg_sim *sim = make_sim(dt, q, wb0, I); /* q = 1: world frame = body frame */
    if (!sim)
        return NAN;
    *T_an = free_top_period(I, wb0, amp);
    long nsteps = (long)(periods * *T_an / dt) + 1;
    tg_error err;
    tg_body_state b;
    double prev = wb0[1], t_first = -1, t_last = -1;
    int n = 0;
    *w2min = 1e300;
    *w2max = -1e300;
    for (long k = 0; k < nsteps; k++) {
        if (tg_sim_step(sim, 1, &err) != TG_OK) {
            printf("step: %s\n", err.msg);
            break;
        }
        tg_sim_body_get(sim, 0, &b);
        double wb[3];
        to_body(b.q, b.omega, wb);
        double t = tg_sim_time(sim);
        if (wb[1] < *w2min) *w2min = wb[1];
        if (wb[1] > *w2max) *w2max = wb[1];
        if ((prev > 0 && wb[1] <= 0) || (prev < 0 && wb[1] >= 0)) {
            double tc = t - dt * wb[1] / (wb[1] - prev);
            if (n == 0)
                t_first = tc;
            t_last = tc;
            n++;
        }
        prev = wb[1];
    }
    tg_sim_free(sim);
    *ncross = n;
    if (n < 2)
        return NAN;
    return 2.0 * (t_last - t_first) / (n - 1);
}

/* (b) the intermediate-axis flip */
static void dzhanibekov(void)
{
    double W = 20.0, wb0[3] = {1e-3 * W, W, 1e-3 * W};
    double T, amp, lo, hi;
    int nc;
    double Tm = measure_period(5e-5, wb0, 2.3, &T, &amp, &lo, &hi, &nc);
    printf("intermediate axis, w0 = (%g, %g, %g) rad/s: analytic T = %.9g s, measured %.9g s "
           "(%d sign changes of w2), w2 in [%.6g, %.6g], amplitude %.6g\n",
           wb0[0], wb0[1], wb0[2], T, Tm, nc, lo, hi, amp);
    CHECK("w2 changes sign (the body flips) at least 4 times in 2.3 periods", nc >= 4);
    CHECK_REL("w2 swings to -amplitude (flip complete)", lo, -amp, 1e-3);
    CHECK_REL("w2 swings back to +amplitude", hi, amp, 1e-3);
    CHECK_REL("intermediate-axis flip period vs 4K(k)/lambda", Tm, T, 0.01);
}

/* (c) generic rotation near axis 1 or 3, with a dt-convergence check */
static void generic(const char *what, const double wb0[3])
{
    double T, amp, lo, hi, Tm;
    int nc;
    char buf[160];
    Tm = measure_period(5e-5, wb0, 2.5, &T, &amp, &lo, &hi, &nc);
    printf("%s, w0 = (%g, %g, %g) rad/s: analytic T = %.9g s, measured %.9g s at dt = 5e-5 "
           "(%d zero crossings of w2)\n", what, wb0[0], wb0[1], wb0[2], T, Tm, nc);
    snprintf(buf, sizeof buf, "%s: w2 crosses zero at least 4 times", what);
    CHECK(buf, nc >= 4);
    snprintf(buf, sizeof buf, "%s: period at dt = 5e-5 vs 4K(k)/lambda", what);
    CHECK_REL(buf, Tm, T, 1e-5);
    snprintf(buf, sizeof buf, "%s: w2 amplitude", what);
    CHECK_REL(buf, 0.5 * (hi - lo), amp, 1e-4);
    /* second order in dt: coarse steps where the integrator error dominates */
    double dts[3] = {4e-3, 2e-3, 1e-3}, e[3];
    for (int i = 0; i < 3; i++) {
        double Ti = measure_period(dts[i], wb0, 4.0, &T, &amp, &lo, &hi, &nc);
        e[i] = (Ti - T) / T;
        printf("  dt = %g s: period %.9g s, relative error %.4g\n", dts[i], Ti, e[i]);
    }
    snprintf(buf, sizeof buf, "%s: period error ratio dt 4e-3 / 2e-3 (second order: 4)", what);
    CHECK_REL(buf, e[0] / e[1], 4.0, 0.1);
    snprintf(buf, sizeof buf, "%s: period error ratio dt 2e-3 / 1e-3 (second order: 4)", what);
    CHECK_REL(buf, e[1] / e[2], 4.0, 0.1);
}

/* (d) */
static void added_to_spheres(void)
{
    const double q[4] = {0.9, 0.2, -0.3, 0.25}, w[3] = {3.0, -5.0, 7.0}, far[3] = {10.0, 0, 0};
    double I[3];
    tg_sim *alone = make_sim(5e-5, q, w, I);
    tg_error err;
    tg_material m = tg_material_paper();
    tg_shape *sph, *zs;
    tg_sim_params p = tg_sim_params_default();
    p.gravity[0] = p.gravity[1] = p.gravity[2] = 0.0;
    p.threads = 1;
    tg_sim *bed = NULL;
    if (!alone || tg_shape_create("sphere", 0.015, m.density, &sph, &err) != TG_OK ||
        tg_shape_create("z(3:4,45)", 0.015, m.density, &zs, &err) != TG_OK ||
        tg_sim_create(&p, &bed, &err) != TG_OK) {
        CHECK("(d) set up", 0);
        return;
    }
    const int mat = tg_sim_add_material(bed, &m), ss = tg_sim_add_shape(bed, sph),
              zi = tg_sim_add_shape(bed, zs);
    const double q1[4] = {1, 0, 0, 0}, zero[3] = {0, 0, 0};
    for (int k = 0; k < 512; k++) { /* 8 x 8 x 8 spheres 5 cm apart, at rest */
        const double x[3] = {0.05 * (k % 8), 0.05 * (k / 8 % 8), 0.05 * (k / 64)};
        tg_sim_add_body(bed, ss, mat, x, q1, zero, zero);
    }
    /* the beds' own steps first, so that they go the one-sphere way */
    tg_status s1 = tg_sim_step(bed, 2, &err);
    /* the cluster as make_sim puts it alone, but 10 m away */
    const int64_t id = tg_sim_add_body(bed, zi, mat, far, q, zero, w);
    tg_status s2 = tg_sim_step(bed, 1, &err), s3 = tg_sim_step(alone, 1, &err);
    CHECK("(d) steps", s1 == TG_OK && s2 == TG_OK && s3 == TG_OK);
    tg_body_state a, b;
    tg_sim_body_get(alone, 0, &a);
    int found = 0;
    for (int k = 0; k < tg_sim_body_count(bed); k++) {
        tg_sim_body_get(bed, k, &b);
        if (b.id == id) {
            found = 1;
            break;
        }
    }
    CHECK("(d) the added cluster is in the bed", found);
    double dq = 0.0, dl = 0.0, dx = 0.0;
    for (int c = 0; c < 4; c++)
        dq = fmax(dq, fabs(b.q[c] - a.q[c]));
    for (int c = 0; c < 3; c++) {
        dl = fmax(dl, fabs(b.angmom[c] - a.angmom[c]));
        dx = fmax(dx, fabs(b.pos[c] - far[c] - a.pos[c]));
    }
    CHECK_ABS("(d) quaternion: in the bed of spheres - alone", dq, 0.0, 0.0);
    CHECK_ABS("(d) angular momentum: in the bed - alone", dl, 0.0, 0.0);
    CHECK_ABS("(d) position, less the offset: in the bed - alone", dx, 0.0, 0.0);
    tg_sim_free(bed);
    tg_sim_free(alone);
}

int main(void)
{
    /* the analytic period itself, against validation-notes §6 (I = 1, 2, 3) */
    double I123[3] = {1, 2, 3};
    double w1[3] = {0.3, 0, 1}, w2[3] = {1, 0, 0.3}, w3[3] = {0.01, 1, 0.01};
    CHECK_REL("reference period, I=(1,2,3), w0=(0.3,0,1)", free_top_period(I123, w1, NULL), 6.331121, 1e-6);
    CHECK_REL("reference period, I=(1,2,3), w0=(1,0,0.3)", free_top_period(I123, w2, NULL), 11.755419, 1e-6);
    CHECK_REL("reference period, I=(1,2,3), w0=(0.01,1,0.01)", free_top_period(I123, w3, NULL), 39.105734, 1e-6);

    conservation();
    dzhanibekov();
    double near1[3] = {10.0, 2.0, 3.0}, near3[3] = {3.0, 2.0, 10.0};
    generic("near axis 1", near1);
    generic("near axis 3", near3);
    added_to_spheres();
    return check_done();
}
