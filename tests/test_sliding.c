/* A sphere (R = 0.015 m, paper material, mu = 0.3) resting on the plane z = 0
 * under g = 9.81 is launched horizontally at v0 = 1 m/s without spin. Rigid-body
 * theory with Coulomb friction mu m g and I = (2/5) m R^2: it slides, the slip
 * v - omega R falls at (7/2) mu g, and it rolls from t* = 2 v0 / (7 mu g) on at
 * 5/7 v0. Checks: slip end time (first zero of the contact-point velocity,
 * interpolated) within 1% of t*; speed at t* and final rolling speed within 1%
 * of 5/7 v0; spin at the end within 1% of rolling (omega R = v). The sphere
 * starts at the static Hertz overlap ((3 m g / (4 Y* sqrt R))^(2/3)) and is
 * first left to rest for 0.1 s; its vertical speed must stay below 1e-4 m/s. */
#include "check.h"
#include "tangle.h"
#include <string.h>

int main(void)
{
    const double R = 0.015, v0 = 1.0, g = 9.81;
    tg_material m = tg_material_paper();
    m.mu = 0.3;
    tg_sim_params p = tg_sim_params_default();
    p.dt = 2e-5;
    p.gravity[0] = p.gravity[1] = 0.0;
    p.gravity[2] = -g;
    tg_shape *sh;
    tg_error err;
    tg_shape_create("sphere", R, m.density, &sh, &err);
    double mass = sh->mass;
    double Ystar = 1.0 / (2.0 * (1.0 - m.nu * m.nu) / m.E); /* wall of the same material */
    double dstat = pow(3.0 * mass * g / (4.0 * Ystar * sqrt(R)), 2.0 / 3.0);

    tg_sim *sim;
    tg_sim_create(&p, &sim, &err);
    int mat = tg_sim_add_material(sim, &m);
    int s = tg_sim_add_shape(sim, sh);
    double pt[3] = {0, 0, 0}, nz[3] = {0, 0, 1};
    tg_sim_add_plane(sim, pt, nz, mat);
    double q[4] = {1, 0, 0, 0}, zero[3] = {0, 0, 0};
    double x[3] = {0, 0, R - dstat};
    tg_sim_add_body(sim, s, mat, x, q, zero, zero);

    /* rest */
    long nrest = (long)(0.1 / p.dt + 0.5);
    double vzmax = 0.0;
    tg_body_state b;
    for (long k = 0; k < nrest; k++) {
        tg_sim_step(sim, 1, &err);
        tg_sim_body_get(sim, 0, &b);
        if (fabs(b.vel[2]) > vzmax)
            vzmax = fabs(b.vel[2]);
    }
    CHECK_ABS("largest vertical speed at rest (m/s, tol 1e-4)", vzmax, 0.0, 1e-4);
    CHECK_REL("overlap at rest vs static Hertz overlap (tol 1%)", R - b.pos[2], dstat, 0.01);

    double vel[3] = {v0, 0, 0};
    tg_sim_body_set_velocity(sim, 0, vel, zero);
    double t0 = tg_sim_time(sim);
    double tstar = 2.0 * v0 / (7.0 * m.mu * g);
    long nrun = (long)(6.0 * tstar / p.dt + 0.5); /* the stick oscillation decays too */
    double prev_slip = v0, prev_t = t0, prev_v = v0;
    double t_stick = -1.0, v_stick = NAN;
    for (long k = 0; k < nrun; k++) {
        if (tg_sim_step(sim, 1, &err) != TG_OK) {
            printf("step failed: %s\n", err.msg);
            break;
        }
        tg_sim_body_get(sim, 0, &b);
        double t = tg_sim_time(sim);
        /* contact-point velocity: v + omega x (-a z), a = R - delta/2 as in
         * the code's lever; rolling along +x has omega along +y. */
        double a = R - 0.5 * (R - b.pos[2]);
        double slip = b.vel[0] - a * b.omega[1];
        if (t_stick < 0 && prev_slip > 0.0 && slip <= 0.0) {
            double f = prev_slip / (prev_slip - slip);
            t_stick = prev_t + f * (t - prev_t) - t0;
            v_stick = prev_v + f * (b.vel[0] - prev_v);
        }
        prev_slip = slip;
        prev_t = t;
        prev_v = b.vel[0];
    }
    CHECK_REL("time when slip ends vs 2 v0/(7 mu g) (tol 1%)", t_stick, tstar, 0.01);
    CHECK_REL("speed when slip ends vs 5/7 v0 (tol 1%)", v_stick, 5.0 / 7.0 * v0, 0.01);
    CHECK_REL("final speed vs 5/7 v0 (tol 1%)", b.vel[0], 5.0 / 7.0 * v0, 0.01);
    CHECK_REL("final omega R vs final speed, rolling (tol 1%)", b.omega[1] * R, b.vel[0], 0.01);
    CHECK_ABS("final sideways speed (m/s, tol 1e-9)", b.vel[1], 0.0, 1e-9);
    tg_sim_free(sim);
    return check_done();
}
