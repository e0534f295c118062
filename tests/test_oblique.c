/* Oblique impact of a sphere on a plane wall (Chung & Ooi 2011, Granular
 * Matter 13, 643: Test 4, and Test 6 style), against rigid-body (Walton)
 * theory where the sphere slides throughout and against the elastic
 * oblique-impact theory of Maw, Barber & Fawcett (Wear 38, 1976) where it
 * does not. Inputs of Test 4 (Al oxide sphere on an Al oxide plane): R = 2.5
 * mm, |v| = 3.9 m/s, E = 380 GPa, nu = 0.23, rho = 4000, mu = 0.092,
 * e = 0.98, no gravity, no initial spin, incidence 5..85 deg from the normal.
 *
 * Notation: v_n, v_t incoming normal and tangential centre speeds; primes
 * after the impact; e_n = v_n'/v_n as measured (the no-pull clamp puts it a
 * little above the input e, validation-notes §2, so every formula below uses
 * the measured e_n); m, R, I = 2/5 m R^2; the contact point's rigid-body
 * tangential velocity is v_c = v_x - R w_y; beta = -v_c'/v_c (Test 6).
 *
 * Checks, all angles:
 *  - spin sign: the floor's friction on a sphere moving in +x points in -x
 *    and acts at the contact point below the centre, torque
 *    (-R z) x (-F x) = +R F y, so w_y > 0; w_x = w_z = 0 and v_y = 0.
 *  - e_n equals the input e within 0.1% (the clamp shifts it by ~1e-4).
 *  - Coulomb bounds (exact for any history, since |F_t| <= mu F_n at every
 *    instant and the lever arm R - delta/2 <= R): the tangential impulse is
 *    at most mu (1+e_n) m v_n, so w' <= 2.5 mu (1+e_n) v_n / R and
 *    e_t = v_t'/v_t >= 1 - mu (1+e_n) / tan(theta).
 *  - angular momentum about the contact point: the contact force acts at
 *    depth R - delta/2 below the centre, so I w' = (R - delta/2) m (v_t - v_t')
 *    on average: w' R / (2.5 (v_t - v_t')) lies in [1 - delta_max/(2R), 1].
 * (1) Gross sliding (theta >= 40 deg, v_t/v_n > 3.5 mu (1+e) by a margin):
 *     v_t' = v_t - mu (1+e_n) v_n and w' = 2.5 mu (1+e_n) v_n / R within 1%.
 * (2) Stick / microslip (theta <= 25 deg): w' is more than 1% below the
 *     sliding value. Rigid theory puts the transition at
 *     atan(3.5 mu (1+e)) = 32.5 deg. With tangential compliance it moves
 *     down: the spring deflection that sliding holds, |xi| = mu F_n / S_t =
 *     (2 mu / (3 kappa)) delta with kappa = S_t/S_n = 2(1-nu)/(2-nu), unloads
 *     at the rate (2 mu / (3 kappa)) |d delta/dt|, and the slip keeps its
 *     direction as long as v_c exceeds that rate. v_c - (2mu/3kappa) ddelta/dt
 *     decreases monotonically during the impact (its derivative is
 *     (F_n/m)(2mu/3kappa - 3.5mu) < 0), so the sphere slides throughout iff it
 *     still holds at separation, where ddelta/dt = -e_n v_n:
 *         tan(theta) >= mu [3.5 (1+e) - 2e/(3 kappa)]  ->  29.6 deg here
 *     (tangential damping neglected; Maw et al.'s Mindlin compliance, whose
 *     full-slip displacement is 3/2 of the linear spring's, gives 28.1 deg).
 *     Checked: sliding values within 1% at every angle >= 30 deg too.
 *     Note: the rigid "5/7 rule" (rolling at separation, w' = 5 v_t / (7R))
 *     is NOT a bound once the contact is compliant. Maw et al. found the
 *     contact point's velocity reversed at separation for small angles of
 *     incidence ("psi_2 negative for low psi_1"), beta > 0, which means a spin
 *     above the rolling value: w' = (5/7)(1 + beta) v_t / R. Checked: beta > 0
 *     at 15, 20 and 25 deg.
 * (3) The no-slip limit of Maw et al. (mu -> infinity, here mu = 1e6): the
 *     tangential problem is then linear, m_c d2x/dt2 = -S_t(delta(t)) x -
 *     eta_t dx/dt with m_c = 2m/7 (the contact point's effective mass) and
 *     S_t = 8 G* sqrt(R delta) (Mindlin's no-slip stiffness), driven by the
 *     Hertz normal impact. This test integrates those equations (SPEC §1.2
 *     with the Coulomb cap removed) independently with RK4 at 40000 steps per
 *     contact, and checks beta and w' of the library (at dt = t_c/20000,
 *     see below) against it within 1% at two angles. (beta hardly depends
 *     on the angle: the problem is linear in v_t and self-similar in v_n up
 *     to the lever arm R - delta/2.) The reference gives beta = -0.948:
 *     with S_t/S_n = 0.87 and the contact point's mass 2m/7 the tangential
 *     oscillation completes about one full period during the impact, so the
 *     contact point leaves almost as fast as it came, in the same direction,
 *     and w' is only ~5% of the rigid-stick value.
 * (4) Test 6 style (R = 0.1 m, V_n = 0.2 m/s, no tangential centre velocity,
 *     backspin w0 so that V_s = R w0, Al alloy E = 70 GPa, nu = 0.33, rho =
 *     2700, mu = 0.4, e = 0.5): with chi = 3.5 mu (1+e_n) V_n / V_s, sliding
 *     throughout gives beta = chi - 1 (checked within 1% of V_s for chi <=
 *     0.9; the compliant sliding limit of (2) is chi ~ 1.09 here), and the
 *     Coulomb bound beta <= chi - 1 holds for every chi. The normal
 *     restitution is the clamped value 0.5503 of validation-notes §2.
 *
 * The time step is the Hertz contact time at 3.9 m/s (t_c = 8.05 us for this
 * elastic-on-elastic pair; 6.1 us is the rigid-wall value) over 2000.
 */
#include "check.h"
#include "tangle.h"
#include <string.h>

typedef struct impact_out {
    double vel[3], omega[3]; /* after separation */
    double dmax;             /* largest overlap, m */
    long steps;
} impact_out;

/* Hertz contact time 2.868 (m^2 / (R Y*^2 v))^(1/5) of a sphere on a plane
 * of the same material. */
static double hertz_tc(const tg_material *m, double R, double mass, double v)
{
    double Ystar = m->E / (2.0 * (1.0 - m->nu * m->nu));
    return 2.868 * pow(mass * mass / (R * Ystar * Ystar * v), 0.2);
}

static double sphere_mass(double R, double rho) { return rho * 4.0 / 3.0 * M_PI * R * R * R; }

/* A sphere of radius R just above the plane z = 0 (same material), moving
 * with (vt, 0, -vn) and spinning with (0, w0y, 0); steps until it has left
 * the wall. */
static void impact(const tg_material *m, double R, double vn, double vt, double w0y,
                   double dt, impact_out *o)
{
    tg_sim_params p = tg_sim_params_default();
    p.gravity[0] = p.gravity[1] = p.gravity[2] = 0.0;
    p.dt = dt;
    p.threads = 1; /* one sphere: threads would only add barrier overhead */
    tg_error err;
    tg_shape *sh;
    tg_sim *sim;
    memset(o, 0, sizeof *o);
    if (tg_shape_create("sphere", R, m->density, &sh, &err) != TG_OK ||
        tg_sim_create(&p, &sim, &err) != TG_OK) {
        CHECK("setup", 0);
        return;
    }
    int mat = tg_sim_add_material(sim, m);
    int s = tg_sim_add_shape(sim, sh);
    double pt[3] = {0, 0, 0}, nrm[3] = {0, 0, 1};
    tg_sim_add_plane(sim, pt, nrm, mat);
    double gap = 1e-5 * R; /* a few steps of free flight */
    double x[3] = {0, 0, R + gap}, q[4] = {1, 0, 0, 0};
    double v[3] = {vt, 0, -vn}, w[3] = {0, w0y, 0};
    tg_sim_add_body(sim, s, mat, x, q, v, w);
    int touched = 0;
    long k;
    for (k = 0; k < 1000000; k++) {
        if (tg_sim_step(sim, 1, &err) != TG_OK) {
            printf("step failed: %s\n", err.msg);
            break;
        }
        tg_sim_stats st;
        tg_sim_get_stats(sim, &st);
        if (st.wall_contacts) {
            touched = 1;
            if (st.max_overlap * R > o->dmax)
                o->dmax = st.max_overlap * R;
        } else if (touched) {
            break;
        }
    }
    tg_body_state b;
    tg_sim_body_get(sim, 0, &b);
    memcpy(o->vel, b.vel, sizeof o->vel);
    memcpy(o->omega, b.omega, sizeof o->omega);
    o->steps = k;
    tg_sim_free(sim);
}

/* ---- the no-slip reference: SPEC §1.2 without the Coulomb cap, in 2D ---- */

typedef struct ns_par {
    double m, I, R, Ystar, Gstar, damp;
} ns_par;

/* state: z, vz, vx, wy, xi. Returns 0 once the normal force is clamped. */
static int ns_deriv(const ns_par *P, const double y[5], double d[5])
{
    double delta = P->R - y[0];
    double fn = 0.0, ft = 0.0, vc = y[2] - P->R * y[3], a = P->R;
    int on = 0;
    if (delta > 0.0) {
        a = P->R - 0.5 * delta;
        vc = y[2] - a * y[3];
        double Sn = 2.0 * P->Ystar * sqrt(P->R * delta);
        double St = 8.0 * P->Gstar * sqrt(P->R * delta);
        fn = (2.0 / 3.0) * Sn * delta - P->damp * sqrt(Sn * P->m) * y[1];
        if (fn > 0.0) {
            on = 1;
            ft = -St * y[4] - P->damp * sqrt(St * P->m) * vc;
        } else {
            fn = 0.0; /* no pull, and no tangential force without a normal one */
        }
    }
    d[0] = y[1];
    d[1] = fn / P->m;
    d[2] = ft / P->m;
    d[3] = -a * ft / P->I;
    d[4] = on ? vc : 0.0;
    return on;
}

/* Integrates one impact from first touch to separation with RK4; fills the
 * outgoing vz, vx, wy. */
static void ns_reference(const ns_par *P, double vn, double vt, double dt, double out[3])
{
    double y[5] = {P->R, -vn, vt, 0.0, 0.0}, k1[5], k2[5], k3[5], k4[5], t[5];
    for (long n = 0; n < 10000000; n++) {
        int on = ns_deriv(P, y, k1);
        if (!on && n > 0)
            break;
        for (int i = 0; i < 5; i++) t[i] = y[i] + 0.5 * dt * k1[i];
        ns_deriv(P, t, k2);
        for (int i = 0; i < 5; i++) t[i] = y[i] + 0.5 * dt * k2[i];
        ns_deriv(P, t, k3);
        for (int i = 0; i < 5; i++) t[i] = y[i] + dt * k3[i];
        ns_deriv(P, t, k4);
        for (int i = 0; i < 5; i++) y[i] += dt / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    }
    out[0] = y[1];
    out[1] = y[2];
    out[2] = y[3];
}

/* ------------------------------------------------------------------------ */

static tg_material al_oxide(double mu)
{
    tg_material m = {380e9, 0.23, 0.98, mu, 4000.0};
    return m;
}

static void test4(void)
{
    const double R = 2.5e-3, V = 3.9, deg = M_PI / 180.0;
    tg_material m = al_oxide(0.092);
    const double mu = m.mu;
    double mass = sphere_mass(R, m.density);
    double tc = hertz_tc(&m, R, mass, V);
    double dt = tc / 2000.0;
    double kappa = 2.0 * (1.0 - m.nu) / (2.0 - m.nu);
    printf("Test 4: t_c(3.9 m/s) = %.4g s, dt = %.4g s, S_t/S_n = %.4f\n", tc, dt, kappa);
    printf("  rigid transition atan(3.5 mu (1+e)) = %.2f deg; compliant (this model) %.2f deg\n",
           atan(3.5 * mu * (1 + m.e)) / deg,
           atan(mu * (3.5 * (1 + m.e) - 2 * m.e / (3 * kappa))) / deg);

    static const double angles[] = {5, 10, 15, 20, 25, 28, 30, 31, 35, 40, 45, 50, 60, 70, 80, 85};
    const int na = (int)(sizeof angles / sizeof angles[0]);
    printf("  theta   e_n       e_t      e_t(slide) w'[rad/s] w'(slide) w'/w'(slide) 5vt/7R "
           "beta\n");
    char what[160];
    for (int i = 0; i < na; i++) {
        double th = angles[i] * deg;
        double vn = V * cos(th), vt = V * sin(th);
        impact_out o;
        impact(&m, R, vn, vt, 0.0, dt, &o);
        double en = o.vel[2] / vn, et = o.vel[0] / vt, w = o.omega[1];
        double w_slide = 2.5 * mu * (1 + en) * vn / R;
        double vt_slide = vt - mu * (1 + en) * vn;
        double beta = -(o.vel[0] - R * w) / vt;
        printf("  %5.1f  %.6f  %.5f  %.5f   %8.3f  %8.3f  %.5f    %8.3f  %+.4f\n", angles[i], en,
               et, vt_slide / vt, w, w_slide, w / w_slide, 5.0 * vt / (7.0 * R), beta);

        snprintf(what, sizeof what, "%g deg: w_y > 0, w_x = w_z = 0, v_y = 0", angles[i]);
        CHECK(what, w > 0 && o.omega[0] == 0.0 && o.omega[2] == 0.0 && o.vel[1] == 0.0);
        snprintf(what, sizeof what, "%g deg: normal restitution e_n = e", angles[i]);
        CHECK_REL(what, en, m.e, 1e-3);
        snprintf(what, sizeof what, "%g deg: Coulomb bound w' <= 2.5 mu(1+e_n) v_n/R", angles[i]);
        CHECK(what, w <= w_slide * (1 + 1e-9));
        snprintf(what, sizeof what, "%g deg: Coulomb bound v_t' >= v_t - mu(1+e_n) v_n",
                 angles[i]);
        CHECK(what, o.vel[0] >= vt_slide - 1e-9 * vt);
        double lever = w * R / (2.5 * (vt - o.vel[0]));
        snprintf(what, sizeof what,
                 "%g deg: w'R/(2.5(v_t-v_t')) = %.6f in [1 - dmax/2R, 1] = [%.6f, 1]", angles[i],
                 lever, 1 - o.dmax / (2 * R));
        CHECK(what, lever <= 1 + 1e-9 && lever >= 1 - o.dmax / (2 * R) - 1e-9);

        if (angles[i] >= 30) {
            /* (1): gross sliding; >= 40 deg is the brief's margin, 30 and 31
             * deg lie between the compliant (29.6) and rigid (32.5)
             * transitions */
            snprintf(what, sizeof what, "%g deg: sliding v_t' = v_t - mu(1+e_n)v_n", angles[i]);
            CHECK_REL(what, o.vel[0], vt_slide, 0.01);
            snprintf(what, sizeof what, "%g deg: sliding w' = 2.5 mu(1+e_n)v_n/R", angles[i]);
            CHECK_REL(what, w, w_slide, 0.01);
        }
        if (angles[i] <= 25) {
            /* (2): sticks for part of the impact */
            snprintf(what, sizeof what, "%g deg: w'/w'(slide) = %.4f < 0.99 (sticks)", angles[i],
                     w / w_slide);
            CHECK(what, w < 0.99 * w_slide);
        }
        if (angles[i] >= 15 && angles[i] <= 25) {
            snprintf(what, sizeof what,
                     "%g deg: beta = %.4f > 0 (Maw: contact velocity reversed, w' > 5v_t/7R)",
                     angles[i], beta);
            CHECK(what, beta > 0 && w > 5.0 * vt / (7.0 * R));
        }
    }

    /* (3) the no-slip limit */
    tg_material ms = al_oxide(1e6);
    ns_par P;
    P.m = mass;
    P.I = 0.4 * mass * R * R;
    P.R = R;
    P.Ystar = m.E / (2.0 * (1.0 - m.nu * m.nu));
    P.Gstar = 1.0 / (2.0 * (2.0 - m.nu) / (m.E / (2.0 * (1.0 + m.nu))));
    {
        double le = log(m.e), b = le / sqrt(le * le + M_PI * M_PI);
        P.damp = 2.0 * sqrt(5.0 / 6.0) * fabs(b);
    }
    static const double ns_angles[] = {10, 45};
    for (int i = 0; i < 2; i++) {
        double th = ns_angles[i] * deg;
        double vn = V * cos(th), vt = V * sin(th);
        impact_out o;
        /* dt / 10 here: w' is now the small difference (5/7)(1 + beta) v_t/R
         * with 1 + beta ~ 0.05, which magnifies ~20x the first-order error
         * of the spring's start (the first step in contact adds v_c dt to
         * xi however late in the step the touch came; measured: up to 2% of
         * w' at t_c/2000, converging linearly in dt to the RK4 value) */
        impact(&ms, R, vn, vt, 0.0, dt / 10.0, &o);
        double ref[3];
        ns_reference(&P, vn, vt, hertz_tc(&m, R, mass, vn) / 40000.0, ref);
        double beta = -(o.vel[0] - R * o.omega[1]) / vt;
        double beta_ref = -(ref[1] - R * ref[2]) / vt;
        printf("  no-slip %g deg: e_n %.6f (ref %.6f), beta %.5f (ref %.5f), w' %.4f (ref %.4f)"
               " rad/s, rigid-stick w' %.3f\n",
               ns_angles[i], o.vel[2] / vn, ref[0] / vn, beta, beta_ref, o.omega[1], ref[2],
               5.0 * vt / (7.0 * R));
        snprintf(what, sizeof what, "no-slip %g deg: beta = Maw no-slip (RK4)", ns_angles[i]);
        CHECK_REL(what, beta, beta_ref, 0.01);
        snprintf(what, sizeof what, "no-slip %g deg: w' = Maw no-slip (RK4)", ns_angles[i]);
        CHECK_REL(what, o.omega[1], ref[2], 0.01);
    }
}

static void test6(void)
{
    const double R = 0.1, Vn = 0.2;
    tg_material m = {70e9, 0.33, 0.5, 0.4, 2700.0};
    double mass = sphere_mass(R, m.density);
    double tc = hertz_tc(&m, R, mass, Vn);
    double dt = tc / 2000.0;
    printf("Test 6: t_c = %.4g s, dt = %.4g s\n", tc, dt);
    static const double chis[] = {0.1, 0.3, 0.5, 0.7, 0.9, 1.5, 3.0, 6.0};
    const int nc = (int)(sizeof chis / sizeof chis[0]);
    char what[160];
    printf("  chi(nominal) chi(e_n)  e_n      beta      chi-1\n");
    for (int i = 0; i < nc; i++) {
        /* backspin w_y < 0 makes the contact point move in +x at V_s = R w0 */
        double w0 = 3.5 * m.mu * (1 + m.e) * Vn / (chis[i] * R);
        impact_out o;
        impact(&m, R, Vn, 0.0, -w0, dt, &o);
        double en = o.vel[2] / Vn;
        double Vs = R * w0;
        double chi = 3.5 * m.mu * (1 + en) * Vn / Vs;
        double beta = -(o.vel[0] - R * o.omega[1]) / Vs;
        printf("  %5.2f        %.5f  %.5f  %+.5f  %+.5f\n", chis[i], chi, en, beta, chi - 1);
        /* e = 0.5 with the no-pull clamp comes out 0.5503 (validation-notes
         * §2, RK4 of the same normal law) */
        snprintf(what, sizeof what, "Test 6 chi=%.3f: clamped normal restitution", chi);
        CHECK_REL(what, en, 0.5503, 1e-3);
        snprintf(what, sizeof what, "Test 6 chi=%.3f: Coulomb bound beta <= chi - 1", chi);
        CHECK(what, beta <= chi - 1 + 1e-9);
        if (chis[i] <= 0.9) {
            /* |beta - (chi-1)| relative to V_s: 1% of the incoming slip.
             * A miss here by up to 0.16 with the Coulomb bound still holding
             * means the friction fell below mu F_n (or pointed along the
             * slip) during gross sliding: with e = 0.5 the tangential
             * damping is large, and a spring reset that includes it
             * (xi = -(F_t + eta_t v_t)/S_t) leaves xi pointing against the
             * friction; S_t then grows faster than eta_t and the capped
             * force flips to the slip direction early in the contact. */
            snprintf(what, sizeof what, "Test 6 chi=%.3f: sliding beta = chi - 1", chi);
            CHECK_ABS(what, beta, chi - 1, 0.01);
        }
    }
}

int main(void)
{
    test4();
    test6();
    return check_done();
}
