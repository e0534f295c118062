/* Damped head-on impacts (Hertz + Tsuji damping, SPEC §1.2), gravity off,
 * dt = t_c / 4000, for e = 0.97 and e = 0.5, sphere–sphere (two equal spheres,
 * R = 0.015 m) and sphere–wall (plane of the same material), at approach
 * speeds 0.5 and 2 m/s. Measured e = rebound speed / approach speed.
 *  (a) no_pull = 0: the Tsuji beta is the exact calibration for a Hertz
 *      contact (Antypov & Elliott 2011; validation-notes §2), so e must equal
 *      the target within 0.2%; the contact must end exactly when the overlap
 *      returns to 0 (contact count tied to the geometric overlap at every
 *      step, and an attractive force just before separation).
 *  (b) no_pull = 1: e must match, within 0.2%, an independent RK4 integration
 *      (40000 steps per contact) of the clamped 1-D law
 *      m* d'' = -max(0, (4/3) Y* sqrt(R*) d^1.5 + eta_n(d) d'),
 *      and for e = 0.5 it must lie clearly above the target (the clamp's
 *      known bias, validation-notes §2: 0.5503). The RK4 reference itself is
 *      checked first: without the clamp it must give the target e to 1e-5. */
#include "check.h"
#include "tangle.h"
#include <string.h>

/* ---- independent reference: RK4 of the 1-D normal law ------------------ */

typedef struct law {
    double k;     /* (4/3) Y* sqrt(R*) */
    double Ystar, Rstar, mstar;
    double damp;  /* 2 sqrt(5/6) |beta| */
    int clamp;
} law;

static double law_acc(const law *L, double d, double u)
{
    if (d <= 0.0)
        return 0.0;
    double Sn = 2.0 * L->Ystar * sqrt(L->Rstar * d);
    double eta = L->damp * sqrt(Sn * L->mstar);
    double f = L->k * d * sqrt(d) + eta * u;
    if (L->clamp && f < 0.0)
        f = 0.0;
    return -f / L->mstar;
}

static double hertz_tc(double mstar, double Rstar, double Ystar, double v)
{
    return 2.868 * pow(mstar * mstar / (Rstar * Ystar * Ystar * v), 0.2);
}

/* Integrates from d = 0, d' = v until d returns to 0; returns -d'_end / v. */
static double rk4_restitution(const law *L, double v)
{
    const double h = hertz_tc(L->mstar, L->Rstar, L->Ystar, v) / 40000.0;
    double d = 0.0, u = v;
    for (long k = 0; k < 10 * 40000L; k++) {
        double k1d = u, k1u = law_acc(L, d, u);
        double k2d = u + 0.5 * h * k1u, k2u = law_acc(L, d + 0.5 * h * k1d, k2d);
        double k3d = u + 0.5 * h * k2u, k3u = law_acc(L, d + 0.5 * h * k2d, k3d);
        double k4d = u + h * k3u, k4u = law_acc(L, d + h * k3d, k4d);
        double dn = d + h / 6.0 * (k1d + 2 * k2d + 2 * k3d + k4d);
        double un = u + h / 6.0 * (k1u + 2 * k2u + 2 * k3u + k4u);
        if (k > 0 && dn <= 0.0) {
            /* Interpolate the velocity at the zero crossing (it changes by
             * O(h * a) over the last step; a -> 0 as d -> 0). */
            double s = d / (d - dn);
            u = u + s * (un - u);
            return -u / v;
        }
        d = dn;
        u = un;
    }
    return NAN;
}

static double beta_damp(double e)
{
    double le = log(e);
    double beta = le / sqrt(le * le + M_PI * M_PI);
    return 2.0 * sqrt(5.0 / 6.0) * fabs(beta);
}

/* ---- the simulation ----------------------------------------------------- */

typedef struct impact_result {
    double e;           /* measured restitution */
    int consistent;     /* contact count > 0 exactly while overlap > 0 */
    int attractive;     /* the normal force was attractive at some step */
    int separated;      /* the contact ended within the allotted steps */
    double vdrift;      /* |v change| over 200 steps after separation / v */
} impact_result;

/* wall = 0: two equal spheres approaching at relative speed v;
 * wall = 1: one sphere hitting the plane z = 0 at speed v. */
static impact_result impact(double e, double v, int wall, int no_pull, law *L)
{
    const double R = 0.015;
    tg_material m = tg_material_paper();
    m.e = e;
    tg_sim_params p = tg_sim_params_default();
    p.gravity[0] = p.gravity[1] = p.gravity[2] = 0.0;
    p.no_pull = no_pull;
    tg_shape *sh;
    tg_error err;
    tg_shape_create("sphere", R, m.density, &sh, &err);
    double msph = sh->mass;
    /* SPEC §1.2: both sides have this material (the wall too), so
     * 1/Y* = 2 (1 - nu^2) / E; walls have infinite R and m. */
    double Ystar = 1.0 / (2.0 * (1.0 - m.nu * m.nu) / m.E);
    double Rstar = wall ? R : R / 2.0;
    double mstar = wall ? msph : msph / 2.0;
    L->Ystar = Ystar;
    L->Rstar = Rstar;
    L->mstar = mstar;
    L->k = (4.0 / 3.0) * Ystar * sqrt(Rstar);
    L->damp = beta_damp(e);
    L->clamp = no_pull;

    double tc = hertz_tc(mstar, Rstar, Ystar, v);
    double dmax = pow(15.0 * mstar * v * v / (16.0 * Ystar * sqrt(Rstar)), 0.4);
    p.dt = tc / 4000.0;
    tg_sim *sim;
    tg_sim_create(&p, &sim, &err);
    int mat = tg_sim_add_material(sim, &m);
    int s = tg_sim_add_shape(sim, sh);
    double q[4] = {1, 0, 0, 0}, w[3] = {0, 0, 0};
    double gap = 0.2 * dmax;
    if (wall) {
        double pt[3] = {0, 0, 0}, nz[3] = {0, 0, 1};
        tg_sim_add_plane(sim, pt, nz, mat);
        double x[3] = {0, 0, R + gap}, vv[3] = {0, 0, -v};
        tg_sim_add_body(sim, s, mat, x, q, vv, w);
    } else {
        double xa[3] = {-R - gap / 2, 0, 0}, xb[3] = {R + gap / 2, 0, 0};
        double va[3] = {v / 2, 0, 0}, vb[3] = {-v / 2, 0, 0};
        tg_sim_add_body(sim, s, mat, xa, q, va, w);
        tg_sim_add_body(sim, s, mat, xb, q, vb, w);
    }

    impact_result r = {NAN, 1, 0, 0, NAN};
    int touched = 0;
    long after = -1;
    double vsep = 0.0, vnow = 0.0;
    for (long k = 0; k < 20 * 4000L; k++) {
        if (tg_sim_step(sim, 1, &err) != TG_OK)
            break;
        tg_sim_stats st;
        tg_sim_get_stats(sim, &st);
        double ov, fn;
        if (wall) {
            tg_body_state a;
            tg_sim_body_get(sim, 0, &a);
            ov = R - a.pos[2];
            fn = a.force[2];           /* > 0: repulsive */
            vnow = a.vel[2];           /* rebound speed, > 0 after */
        } else {
            tg_body_state a, b;
            tg_sim_body_get(sim, 0, &a);
            tg_sim_body_get(sim, 1, &b);
            ov = 2 * R - (b.pos[0] - a.pos[0]);
            fn = b.force[0];
            vnow = b.vel[0] - a.vel[0];
        }
        int in = (wall ? st.wall_contacts : st.contacts) > 0;
        if (in != (ov > 0.0))
            r.consistent = 0;
        if (in && fn < 0.0)
            r.attractive = 1;
        if (ov > 0.0)
            touched = 1;
        if (touched && ov <= 0.0 && after < 0) {
            after = k;
            vsep = vnow;
            r.separated = 1;
        }
        if (after >= 0 && k - after >= 200)
            break;
    }
    r.e = vnow / v;
    r.vdrift = fabs(vnow - vsep) / v;
    tg_sim_free(sim);
    return r;
}

int main(void)
{
    const double es[2] = {0.97, 0.5};
    const double vs[2] = {0.5, 2.0};
    char what[160];
    for (int wall = 0; wall <= 1; wall++) {
        const char *kind = wall ? "sphere-wall" : "sphere-sphere";
        for (int ie = 0; ie < 2; ie++) {
            for (int iv = 0; iv < 2; iv++) {
                double e = es[ie], v = vs[iv];
                law L;
                /* (a) no clamp: exact calibration */
                impact_result a = impact(e, v, wall, 0, &L);
                snprintf(what, sizeof what, "%s e=%g v=%g no_pull=0: contact ended", kind, e, v);
                CHECK(what, a.separated);
                snprintf(what, sizeof what,
                         "%s e=%g v=%g no_pull=0: in contact exactly while overlap > 0", kind,
                         e, v);
                CHECK(what, a.consistent);
                snprintf(what, sizeof what,
                         "%s e=%g v=%g no_pull=0: attractive force before separation", kind, e,
                         v);
                CHECK(what, a.attractive);
                snprintf(what, sizeof what,
                         "%s e=%g v=%g no_pull=0: free flight after separation (|dv|/v, tol 1e-12)",
                         kind, e, v);
                CHECK_ABS(what, a.vdrift, 0.0, 1e-12);
                snprintf(what, sizeof what,
                         "%s e=%g v=%g no_pull=0: e vs target (tol 0.2%%)", kind, e, v);
                CHECK_REL(what, a.e, e, 2e-3);
                /* the reference integrator, without the clamp, against theory */
                L.clamp = 0;
                double e_rk_free = rk4_restitution(&L, v);
                snprintf(what, sizeof what,
                         "%s e=%g v=%g RK4 reference without clamp vs target (tol 1e-5)", kind,
                         e, v);
                CHECK_REL(what, e_rk_free, e, 1e-5);

                /* (b) clamp: against the independent RK4 of the clamped law */
                impact_result b = impact(e, v, wall, 1, &L);
                double e_rk = rk4_restitution(&L, v);
                snprintf(what, sizeof what, "%s e=%g v=%g no_pull=1: contact ended", kind, e, v);
                CHECK(what, b.separated);
                snprintf(what, sizeof what,
                         "%s e=%g v=%g no_pull=1: never attractive", kind, e, v);
                CHECK(what, !b.attractive);
                snprintf(what, sizeof what,
                         "%s e=%g v=%g no_pull=1: e vs RK4 of clamped law (tol 0.2%%)", kind, e,
                         v);
                CHECK_REL(what, b.e, e_rk, 2e-3);
                if (e < 0.9) {
                    snprintf(what, sizeof what,
                             "%s e=%g v=%g no_pull=1: clamp bias, e > target + 0.02 (got %.5f)",
                             kind, e, v, b.e);
                    CHECK(what, b.e > e + 0.02);
                }
            }
        }
    }
    return check_done();
}
