/* Elastic head-on impact of two equal spheres (e = 1) against Hertz theory:
 * contact duration t_c = 2.868 (m*^2 / (R* Y*^2 v))^(1/5) and largest overlap
 * delta_max = (15 m* v^2 / (16 Y* sqrt(R*)))^(2/5), within 1%, at v = 0.1, 1
 * and 5 m/s (v is the relative approach speed). */
#include "check.h"
#include "tangle.h"
#include <string.h>

static void impact(double v)
{
    const double R = 0.015;
    tg_material m = tg_material_paper();
    m.e = 1.0;
    tg_sim_params p = tg_sim_params_default();
    p.gravity[2] = 0.0;
    double Ystar = m.E / (2.0 * (1.0 - m.nu * m.nu));
    double Rstar = R / 2.0;
    tg_shape *sh;
    tg_error err;
    tg_shape_create("sphere", R, m.density, &sh, &err);
    double mstar = sh->mass / 2.0;
    double tc = 2.868 * pow(mstar * mstar / (Rstar * Ystar * Ystar * v), 0.2);
    double dmax = pow(15.0 * mstar * v * v / (16.0 * Ystar * sqrt(Rstar)), 0.4);
    p.dt = tc / 4000.0;
    tg_sim *sim;
    tg_sim_create(&p, &sim, &err);
    int mat = tg_sim_add_material(sim, &m);
    int s = tg_sim_add_shape(sim, sh);
    double q[4] = {1, 0, 0, 0}, w[3] = {0, 0, 0};
    double gap = 0.2 * dmax;
    double xa[3] = {-R - gap / 2, 0, 0}, xb[3] = {R + gap / 2, 0, 0};
    double va[3] = {v / 2, 0, 0}, vb[3] = {-v / 2, 0, 0};
    tg_sim_add_body(sim, s, mat, xa, q, va, w);
    tg_sim_add_body(sim, s, mat, xb, q, vb, w);
    double t_in = -1, t_out = -1, prev_ov = -gap, best = 0;
    for (long k = 0; k < 20 * 4000 && t_out < 0; k++) {
        tg_sim_step(sim, 1, &err);
        tg_body_state a, b;
        tg_sim_body_get(sim, 0, &a);
        tg_sim_body_get(sim, 1, &b);
        double ov = 2 * R - fabs(b.pos[0] - a.pos[0]);
        double t = tg_sim_time(sim);
        /* linear interpolation of the zero crossings */
        if (prev_ov <= 0 && ov > 0)
            t_in = t - p.dt * ov / (ov - prev_ov);
        if (prev_ov > 0 && ov <= 0)
            t_out = t - p.dt * ov / (ov - prev_ov);
        if (ov > best)
            best = ov;
        prev_ov = ov;
    }
    char what[64];
    snprintf(what, sizeof what, "contact duration at v=%g m/s", v);
    CHECK_REL(what, t_out - t_in, tc, 0.01);
    snprintf(what, sizeof what, "largest overlap at v=%g m/s", v);
    CHECK_REL(what, best, dmax, 0.01);
    tg_body_state b;
    tg_sim_body_get(sim, 1, &b);
    snprintf(what, sizeof what, "rebound speed at v=%g m/s (e=1)", v);
    CHECK_REL(what, b.vel[0], v / 2, 1e-3);
    tg_sim_free(sim);
}

int main(void)
{
    impact(0.1);
    impact(1.0);
    impact(5.0);
    return check_done();
}
