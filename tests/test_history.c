/* Tangential contact history (the Mindlin spring xi) survives neighbour-list
 * rebuilds and the reordering of the spheres, and is removed when a contact
 * ends.
 *
 * Each scenario runs identical simulations side by side:
 *   A  bodies added in one order, only the rebuilds the skin criterion asks
 *      for;
 *   B  the same bodies added in another order, with extra far-away
 *      bystanders (so pids, body indices and cell order all differ, and the
 *      owner of the sphere pair flips, which exercises the sign convention of
 *      xi: i relative to j, i the lower pid), and tg_sim_request_rebuild()
 *      before every step;
 *   C  as A, but every spring is zeroed before every step: what a rebuild
 *      that lost the history would give.
 * A and B must give the same force and torque on every body at every step,
 * to 1e-12 of that body's force (torque) scale; C must differ clearly.
 *
 * 1. Sphere-sphere: an oblique impact with spin (no gravity) that sticks and
 *    slides (in mid-impact B also removes a body and inserts one), then two
 *    re-impacts: one after a short separation (the pair stays in the list)
 *    and one after a long one (the pair leaves the list).
 *    At the first step of each re-impact the force must be that of a fresh
 *    spring, reproduced from the library's own state and force law: the
 *    spring is vt dt, |ft| = (St dt + eta_t) |vt| (below the Coulomb limit),
 *    under a tenth of the previous impact's peak |ft|.
 * 2. Sphere-wall, on a plane tilted 10 degrees (gravity tilted): a rod(2)
 *    lying downhill that must stick (static friction carries m g sin(theta));
 *    a sphere sliding with backspin; bystanders rolling downhill, one of them
 *    removed mid-run in B only; and two touching spheres inserted mid-run,
 *    whose contact must start fresh.
 * 3. Sphere-wall, level plane: a sphere bouncing with spin, whose every
 *    landing must start from a fresh spring.
 * 4. Bodies inserted between rebuilds: the history merge must read only the
 *    old list's own entries, not the unused capacity beyond them (white box:
 *    the test plants a stale record there).
 * 5. A wall switched off ends its contacts: no force on the sphere, none
 *    reported on the wall, no spring left, and a fresh spring when it is
 *    switched on again.
 * Forces are compared as vectors: max over steps of |F_A - F_B| divided by
 * the largest |F_A| of that body (likewise torques).
 */
#include "check.h"
#include "rng.h"
#include "step/contact.h"
#include "tangle.h"
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

static uint64_t rng_state = 0x243f6a8885a308d3ULL;
static double urand(double lo, double hi) { return lo + (hi - lo) * rng_uniform(&rng_state); }

static const double R = 0.015;

static void die(const char *what, const tg_error *err)
{
    fprintf(stderr, "%s: %s\n", what, err ? err->msg : "failed");
    exit(1);
}

static tg_sim *make_sim(double dt, const double g[3], int *mat, int *sph, int *rod2)
{
    tg_sim_params p = tg_sim_params_default();
    p.dt = dt;
    p.threads = 1; /* tiny systems: no thread overhead */
    memcpy(p.gravity, g, sizeof p.gravity);
    tg_sim *sim;
    tg_error err;
    if (tg_sim_create(&p, &sim, &err))
        die("tg_sim_create", &err);
    tg_material m = tg_material_paper();
    *mat = tg_sim_add_material(sim, &m);
    tg_shape *s;
    if (tg_shape_create("sphere", R, m.density, &s, &err))
        die("sphere", &err);
    *sph = tg_sim_add_shape(sim, s);
    if (tg_shape_create("rod(2)", R, m.density, &s, &err))
        die("rod(2)", &err);
    *rod2 = tg_sim_add_shape(sim, s);
    return sim;
}

static int64_t add(tg_sim *sim, int shape, int mat, const double x[3], const double v[3],
                   const double w[3])
{
    const double q[4] = {1, 0, 0, 0};
    int64_t id = tg_sim_add_body(sim, shape, mat, x, q, v, w);
    if (id < 0)
        die("tg_sim_add_body", NULL);
    return id;
}

static void step1(tg_sim *sim)
{
    tg_error err;
    if (tg_sim_step(sim, 1, &err) != TG_OK)
        die("tg_sim_step", &err);
}

static int body_index(const tg_sim *sim, int64_t id)
{
    for (int b = 0; b < sim->b.n; b++)
        if (sim->b.id[b] == id)
            return b;
    return -1;
}

static tg_body_state state(const tg_sim *sim, int64_t id)
{
    tg_body_state s;
    int b = body_index(sim, id);
    if (b < 0) {
        fprintf(stderr, "body %lld missing\n", (long long)id);
        exit(1);
    }
    tg_sim_body_get(sim, b, &s);
    return s;
}

/* Sphere index of a single-sphere body. */
static int sphere_of(const tg_sim *sim, int64_t id)
{
    return sim->b.sph_of[sim->b.first[body_index(sim, id)]];
}

static void set_vel(tg_sim *sim, int64_t id, const double v[3], const double w[3])
{
    tg_sim_body_set_velocity(sim, body_index(sim, id), v, w);
}

/* Every spring of the simulation to zero (simulation C). */
static void zero_history(tg_sim *sim)
{
    tg_pairs *P = &sim->p;
    if (P->xi)
        memset(P->xi, 0, 3 * (size_t)P->n * sizeof *P->xi);
    for (int q = 0; q < sim->q.n && sim->late.n > 0; q++) { /* the list's part apart:
                                                               sim.h, tg_late */
        double *xi = tg_late_xi(&sim->late, q);
        if (xi)
            xi[0] = xi[1] = xi[2] = 0.0;
    }
    if (sim->s.nnear > 0)
        memset(sim->s.wxi, 0, 3 * TG_WALL_SLOTS * (size_t)sim->s.nnear * sizeof *sim->s.wxi);
}

static double dnorm(const double a[3], const double b[3])
{
    double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
    return sqrt(dx * dx + dy * dy + dz * dz);
}
static double norm3(const double a[3]) { return sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

/* 1 if owner i and partner j are a pair of the current list (in either of
 * its parts: sim.h, tg_late), and then in *xi the spring of the pair (its
 * own in the part in contact; in the part apart its late contact's, or
 * NULL when it has none: a spring of zero). */
static int find_pair_xi(const tg_sim *sim, int i, int j, const double **xi)
{
    static const double none[3] = {0, 0, 0};
    const tg_pairs *P = &sim->p, *Q = &sim->q;
    for (int p = P->start[i]; p < P->start[i + 1]; p++)
        if (P->j[p] == j) {
            *xi = P->xi + 3 * (size_t)p;
            return 1;
        }
    if (Q->start && Q->ns == sim->s.n)
        for (int p = Q->start[i]; p < Q->start[i + 1]; p++)
            if (Q->j[p] == j) {
                *xi = sim->late.n > 0 && tg_late_xi(&sim->late, p) ? tg_late_xi(&sim->late, p)
                                                                    : none;
                return 1;
            }
    *xi = NULL;
    return 0;
}

/* The spring of owner i and partner j, or NULL if they are no pair. */
static const double *pair_xi(const tg_sim *sim, int i, int j)
{
    const double *xi;
    find_pair_xi(sim, i, j, &xi);
    return xi;
}

static int find_pair(const tg_sim *sim, int i, int j)
{
    const double *xi;
    return find_pair_xi(sim, i, j, &xi) ? 1 : -1;
}

/* One contact re-evaluated from the library's state after a step (the
 * sphere arrays still hold the positions and the half-step velocities the
 * forces were computed from), with the given spring xi0. */
typedef struct {
    tg_vec3 f;          /* force on the owner / on the sphere */
    double fn, ft, mufn;
    double ft_fresh;    /* (St dt + eta_t) |vt|: a fresh spring's |ft| */
    tg_vec3 vtdt;       /* vt dt: a fresh spring after one step */
} contact_eval;

static contact_eval eval_law(const tg_sim *sim, tg_vec3 n, double delta, tg_vec3 vrel,
                             double Rstar, double mstar, const tg_pairconst *pc, const double xi0[3])
{
    contact_eval e;
    double xi[3] = {xi0[0], xi0[1], xi0[2]};
    double dt = sim->par.dt;
    e.f = tg_hertz_mindlin(n, delta, vrel, Rstar, mstar, pc, xi, dt, sim->par.no_pull, &e.fn);
    tg_vec3 ftv = v3_axpy(e.f, e.fn, n);
    e.ft = v3_norm(ftv);
    e.mufn = pc->mu * e.fn;
    tg_vec3 vt = v3_axpy(vrel, -v3_dot(vrel, n), n);
    double St = 8.0 * pc->Gstar * sqrt(Rstar * delta);
    double etat = pc->damp * sqrt(St * mstar);
    e.ft_fresh = (St * dt + etat) * v3_norm(vt);
    e.vtdt = v3_scale(vt, dt);
    return e;
}

/* Sphere pair (i owner), as contact.c evaluates it. */
static contact_eval eval_pair(const tg_sim *sim, int i, int j, const double xi0[3])
{
    const tg_spheres *S = &sim->s;
    double dx = S->kin[j].x - S->kin[i].x, dy = S->kin[j].y - S->kin[i].y, dz = S->kin[j].z - S->kin[i].z;
    double rs = S->rad[i] + S->rad[j];
    double d = sqrt(dx * dx + dy * dy + dz * dz);
    double delta = rs - d;
    tg_vec3 n = v3(dx / d, dy / d, dz / d);
    double ai = S->rad[i] - 0.5 * delta, aj = S->rad[j] - 0.5 * delta;
    tg_vec3 wi = v3(S->kin[i].wx, S->kin[i].wy, S->kin[i].wz), wj = v3(S->kin[j].wx, S->kin[j].wy, S->kin[j].wz);
    tg_vec3 ci = v3_add(v3(S->kin[i].vx, S->kin[i].vy, S->kin[i].vz), v3_cross(wi, v3_scale(n, ai)));
    tg_vec3 cj = v3_add(v3(S->kin[j].vx, S->kin[j].vy, S->kin[j].vz), v3_cross(wj, v3_scale(n, -aj)));
    double Rstar = S->rad[i] * S->rad[j] / rs;
    double mstar = S->mass[i] * S->mass[j] / (S->mass[i] + S->mass[j]);
    return eval_law(sim, n, delta, v3_sub(ci, cj), Rstar, mstar, &sim->pc[S->mat[i]][S->mat[j]],
                    xi0);
}

/* Sphere s on wall 0, the plane z = 0 with normal +z, as contact.c does it. */
static contact_eval eval_floor(const tg_sim *sim, int s, const double xi0[3])
{
    const tg_spheres *S = &sim->s;
    const tg_wall *w = &sim->walls[0];
    tg_vec3 c = v3(S->kin[s].x, S->kin[s].y, S->kin[s].z);
    double delta = S->rad[s] - v3_dot(v3_sub(c, w->point), w->normal);
    tg_vec3 n = v3_scale(w->normal, -1.0);
    double a = S->rad[s] - 0.5 * delta;
    tg_vec3 vrel = v3_add(v3(S->kin[s].vx, S->kin[s].vy, S->kin[s].vz),
                          v3_cross(v3(S->kin[s].wx, S->kin[s].wy, S->kin[s].wz), v3_scale(n, a)));
    return eval_law(sim, n, delta, vrel, S->rad[s], S->mass[s], &sim->pc[S->mat[s]][w->mat], xi0);
}

/* The checks of a contact's first step: the owner body's force is the force
 * law with a zero spring, the spring is now vt dt, and |ft| = (St dt +
 * eta_t)|vt| (below the Coulomb limit), small against the previous contact's
 * peak |ft|. xi_now is the library's spring of this contact now. */
static void check_fresh(const char *label, const tg_body_state *owner, contact_eval fresh,
                        const double *xi_now, double ft_peak)
{
    char what[200];
    double f[3] = {fresh.f.x, fresh.f.y, fresh.f.z};
    double fmag = norm3(f);
    snprintf(what, sizeof what, "%s: body force = force law with a zero spring (|F| %.4g N)",
             label, fmag);
    CHECK_ABS(what, dnorm(owner->force, f), 0.0, 1e-12 * fmag);
    double vtdt[3] = {fresh.vtdt.x, fresh.vtdt.y, fresh.vtdt.z};
    snprintf(what, sizeof what, "%s: spring after the first step = vt dt (|vt dt| %.4g m)", label,
             norm3(vtdt));
    CHECK_ABS(what, xi_now ? dnorm(xi_now, vtdt) : 1e300, 0.0, 1e-12 * norm3(vtdt));
    snprintf(what, sizeof what, "%s: below the Coulomb limit (|ft| %.4g N < mu fn %.4g N)", label,
             fresh.ft, fresh.mufn);
    CHECK(what, fresh.ft < fresh.mufn);
    snprintf(what, sizeof what, "%s: |ft| = (St dt + eta_t)|vt|", label);
    CHECK_REL(what, fresh.ft, fresh.ft_fresh, 1e-10);
    if (ft_peak > 0) {
        snprintf(what, sizeof what, "%s: |ft| %.4g N < 0.1 x the previous contact's peak %.4g N",
                 label, fresh.ft, ft_peak);
        CHECK(what, fresh.ft < 0.1 * ft_peak);
    }
}

/* ---- 1. sphere-sphere --------------------------------------------------- */

#define NB1 48

static void pair_test(void)
{
    printf("--- sphere-sphere: oblique impact, re-impacts ---\n");
    const double dt = 5e-6, g0[3] = {0, 0, 0};
    const double gap = 2e-4;
    const double x1[3] = {-R - gap / 2, 0, 0}, x2[3] = {R + gap / 2, 0, 0};
    const double v1[3] = {0.5, 0.05, 0.03}, v2[3] = {-0.5, -0.05, 0.0};
    const double w1[3] = {3, 0, 2}, w2[3] = {0, -4, 1};
    double byx[NB1 + 8][3], byv[NB1 + 8][3];
    for (int k = 0; k < NB1 + 8; k++) {
        /* a lattice 0.06 m apart, well away from the pair; B gets 8 more */
        byx[k][0] = 0.3 + 0.06 * (k % 4) + (k >= NB1 ? -0.7 : 0.0);
        byx[k][1] = 0.3 + 0.06 * ((k / 4) % 4);
        byx[k][2] = -0.1 + 0.06 * (k / 16);
        for (int d = 0; d < 3; d++)
            byv[k][d] = urand(-0.17, 0.17);
    }
    const double zero[3] = {0, 0, 0};
    tg_sim *sim[3];
    int64_t id1[3], id2[3], by_removed = -1;
    int mat = 0, sph = 0, rod2 = 0;
    for (int v = 0; v < 3; v++) {
        sim[v] = make_sim(dt, g0, &mat, &sph, &rod2);
        if (v != 1) {
            id1[v] = add(sim[v], sph, mat, x1, v1, w1);
            id2[v] = add(sim[v], sph, mat, x2, v2, w2);
            for (int k = 0; k < NB1; k++)
                add(sim[v], sph, mat, byx[k], byv[k], zero);
        } else {
            for (int k = NB1 - 1; k >= NB1 / 2; k--) {
                int64_t id = add(sim[v], sph, mat, byx[k], byv[k], zero);
                if (k == NB1 - 1)
                    by_removed = id;
            }
            id2[v] = add(sim[v], sph, mat, x2, v2, w2);
            for (int k = 0; k < NB1 / 2; k++)
                add(sim[v], sph, mat, byx[k], byv[k], zero);
            id1[v] = add(sim[v], sph, mat, x1, v1, w1);
            for (int k = NB1; k < NB1 + 8; k++)
                add(sim[v], sph, mat, byx[k], byv[k], zero);
        }
    }
    tg_sim *A = sim[0], *B = sim[1], *C = sim[2];
    step1(A);
    step1(B);
    step1(C);
    {
        uint32_t pa1 = A->s.pid[sphere_of(A, id1[0])], pa2 = A->s.pid[sphere_of(A, id2[0])];
        uint32_t pb1 = B->s.pid[sphere_of(B, id1[1])], pb2 = B->s.pid[sphere_of(B, id2[1])];
        CHECK("the pair's owner differs: sphere 1 in A, sphere 2 in B", pa1 < pa2 && pb2 < pb1);
    }

    double dF = 0, dT = 0, Fs = 0, Ts = 0, dFC = 0, ftpeak = 0, ftpeak_step = 0;
    double ftC_at_peak = 0;
    long stick = 0, slide = 0, contact_rebuildsA = 0, rbA = A->rebuilds, reordered = 0;
    int mid_impact = 0;
    int phase = 0, touched = 0, fresh_checks = 0;
    double ft_prev_peak = 0;
    long k;
    for (k = 1; k < 20000 && phase < 5; k++) {
        if (phase == 0) {
            zero_history(C);
            step1(C);
        }
        /* in B only, mid-impact: remove a bystander, then insert one */
        if (k == 150)
            tg_sim_remove_body(B, body_index(B, by_removed));
        if (k == 250) {
            const double far[3] = {-0.5, -0.5, -0.5};
            add(B, sph, mat, far, zero, zero);
        }
        tg_sim_request_rebuild(B);
        step1(A);
        step1(B);
        tg_body_state a1 = state(A, id1[0]), a2 = state(A, id2[0]);
        if (sphere_of(A, id1[0]) != sphere_of(B, id1[1]))
            reordered++;
        tg_body_state b1 = state(B, id1[1]), b2 = state(B, id2[1]);
        double d = dnorm(a1.pos, a2.pos);
        int incontact = d < 2 * R;
        if (k == 150 || k == 250)
            mid_impact += incontact && body_index(B, by_removed) < 0;
        if (incontact && A->rebuilds != rbA)
            contact_rebuildsA++;
        rbA = A->rebuilds;
        const tg_body_state *as[2] = {&a1, &a2}, *bs[2] = {&b1, &b2};
        for (int s = 0; s < 2; s++) {
            double e = dnorm(as[s]->force, bs[s]->force);
            if (e > dF) dF = e;
            e = dnorm(as[s]->torque, bs[s]->torque);
            if (e > dT) dT = e;
            if (norm3(as[s]->force) > Fs) Fs = norm3(as[s]->force);
            if (norm3(as[s]->torque) > Ts) Ts = norm3(as[s]->torque);
        }
        /* normal and tangential parts of the force on sphere 1 in A */
        double n[3], fn = 0, ft[3], ftm;
        for (int q = 0; q < 3; q++) {
            n[q] = (a2.pos[q] - a1.pos[q]) / d;
            fn -= a1.force[q] * n[q];
        }
        for (int q = 0; q < 3; q++)
            ft[q] = a1.force[q] + fn * n[q];
        ftm = norm3(ft);
        const double mu = A->mat[0].mu;
        if (phase == 0) {
            tg_body_state c1 = state(C, id1[2]);
            double e = dnorm(a1.force, c1.force);
            if (e > dFC) dFC = e;
            if (incontact) {
                touched = 1;
                if (ftm < (1 - 1e-9) * mu * fn) stick++;
                else slide++;
                if (ftm > ftpeak) {
                    ftpeak = ftm;
                    ftpeak_step = (double)k;
                    double fc[3], fnc = 0;
                    for (int q = 0; q < 3; q++) fnc -= c1.force[q] * n[q];
                    for (int q = 0; q < 3; q++) fc[q] = c1.force[q] + fnc * n[q];
                    ftC_at_peak = norm3(fc);
                }
            }
        } else if (incontact && ftm > ft_prev_peak) {
            ft_prev_peak = ftm;
        }
        if ((phase == 0 || phase == 2) && touched && !incontact &&
            d - 2 * R >= (phase == 0 ? 1e-3 : 1e-2)) {
            if (phase == 2) {
                /* far apart: the pair has left both lists */
                int in_list = 0;
                tg_sim *X[2] = {A, B};
                int64_t i1s[2] = {id1[0], id1[1]}, i2s[2] = {id2[0], id2[1]};
                for (int v = 0; v < 2; v++) {
                    int s1 = sphere_of(X[v], i1s[v]), s2 = sphere_of(X[v], i2s[v]);
                    in_list += find_pair(X[v], s1, s2) >= 0 || find_pair(X[v], s2, s1) >= 0;
                }
                CHECK("after the long separation the pair is out of the lists of A and B",
                      in_list == 0);
            }
            /* send them back at each other */
            tg_sim *X[2] = {A, B};
            int64_t i1s[2] = {id1[0], id1[1]}, i2s[2] = {id2[0], id2[1]};
            for (int v = 0; v < 2; v++) {
                int64_t ids[2] = {i1s[v], i2s[v]};
                for (int s = 0; s < 2; s++) {
                    tg_body_state st = state(X[v], ids[s]);
                    double vv[3] = {-st.vel[0], -st.vel[1], -st.vel[2]};
                    double ww[3] = {-st.omega[0], -st.omega[1], -st.omega[2]};
                    set_vel(X[v], ids[s], vv, ww);
                }
            }
            if (phase == 0)
                ft_prev_peak = ftpeak;
            phase++;
            touched = 0;
        } else if ((phase == 1 || phase == 3) && incontact) {
            /* the first step of a re-impact */
            tg_sim *X[2] = {A, B};
            int64_t i1s[2] = {id1[0], id1[1]}, i2s[2] = {id2[0], id2[1]};
            for (int v = 0; v < 2; v++) {
                int s1 = sphere_of(X[v], i1s[v]), s2 = sphere_of(X[v], i2s[v]);
                int owner1 = X[v]->s.pid[s1] < X[v]->s.pid[s2];
                int i = owner1 ? s1 : s2, j = owner1 ? s2 : s1;
                const double *pxi = pair_xi(X[v], i, j);
                const double zero3[3] = {0, 0, 0};
                contact_eval fresh = eval_pair(X[v], i, j, zero3);
                tg_body_state ow = state(X[v], owner1 ? i1s[v] : i2s[v]);
                char label[80];
                snprintf(label, sizeof label, "%s, re-impact %d (%s separation), step %ld",
                         v ? "B" : "A", phase == 1 ? 1 : 2, phase == 1 ? "short" : "long", k);
                check_fresh(label, &ow, fresh, pxi, ft_prev_peak);
                fresh_checks++;
            }
            ft_prev_peak = 0;
            touched = 1;
            phase++;
        } else if (phase == 4 && !incontact) {
            phase++;
        }
    }
    printf("impact 1: %ld sticking and %ld sliding contact steps, peak |ft| %.4g N at step %.0f "
           "(C, springs reset every step: %.4g N); force scale %.4g N, torque scale %.4g N m; "
           "%ld natural rebuilds of A during contact; %ld steps\n",
           stick, slide, ftpeak, ftpeak_step, ftC_at_peak, Fs, Ts, contact_rebuildsA, k);
    CHECK("all phases ran (impact, 2 re-impacts)", phase == 5 && fresh_checks == 4);
    CHECK("B rebuilt its list at every step", B->rebuilds >= k);
    CHECK("B removed a bystander and inserted a body during impact 1", mid_impact == 2 &&
          tg_sim_body_count(B) == tg_sim_body_count(A) + 8);
    printf("sphere 1 had different sphere indices in A and B at %ld of %ld steps\n", reordered,
           k - 1);
    CHECK("the sphere order differs between A and B", reordered > 0);
    CHECK("impact 1 sticks for a while", stick >= 20);
    CHECK("impact 1 slides for a while", slide >= 20);
    CHECK_ABS("A vs B: max |dF| over all steps / force scale", dF / Fs, 0.0, 1e-12);
    CHECK_ABS("A vs B: max |dT| over all steps / torque scale", dT / Ts, 0.0, 1e-12);
    char what[160];
    snprintf(what, sizeof what, "A vs C (springs reset): max |dF| / force scale = %.3g > 0.05",
             dFC / Fs);
    CHECK(what, dFC / Fs > 0.05);
    snprintf(what, sizeof what,
             "peak |ft| with history %.4g N > 3 x the reset one at that step (%.4g N)", ftpeak,
             ftC_at_peak);
    CHECK(what, ftpeak > 3 * ftC_at_peak);
    for (int v = 0; v < 3; v++)
        tg_sim_free(sim[v]);
}

/* ---- 2. sphere-wall, tilted plane --------------------------------------- */

#define NB2 12
#define NSTEP2 4000

typedef struct {
    int64_t id[3]; /* in A, B, C; -1 where absent */
    double dF, dT, Fs, Ts;
    const char *name;
} tracked;

static void track(tracked *t, const tg_sim *A, const tg_sim *B)
{
    if (t->id[0] < 0)
        return;
    tg_body_state a = state(A, t->id[0]), b = state(B, t->id[1]);
    double e = dnorm(a.force, b.force);
    if (e > t->dF) t->dF = e;
    e = dnorm(a.torque, b.torque);
    if (e > t->dT) t->dT = e;
    if (norm3(a.force) > t->Fs) t->Fs = norm3(a.force);
    if (norm3(a.torque) > t->Ts) t->Ts = norm3(a.torque);
}

static void report(const tracked *t, int k)
{
    char what[160];
    snprintf(what, sizeof what, "A vs B: %s %d: max |dF| / its force scale (%.3g N)", t->name, k,
             t->Fs);
    CHECK_ABS(what, t->Fs > 0 ? t->dF / t->Fs : t->dF, 0.0, 1e-12);
    snprintf(what, sizeof what, "A vs B: %s %d: max |dT| / its torque scale (%.3g N m)", t->name,
             k, t->Ts);
    CHECK_ABS(what, t->Ts > 0 ? t->dT / t->Ts : t->dT, 0.0, 1e-12);
}

static void wall_test(void)
{
    printf("--- sphere-wall: plane tilted 10 degrees ---\n");
    const double th = 10.0 * M_PI / 180.0, gmag = 9.81;
    const double g[3] = {gmag * sin(th), 0.0, -gmag * cos(th)};
    const double dt = 5e-5;
    tg_material m = tg_material_paper();
    double Ystar = m.E / (2.0 * (1.0 - m.nu * m.nu));
    double msph = m.density * 4.0 / 3.0 * M_PI * R * R * R;
    /* Hertz equilibrium overlap of one sphere under its weight's normal
     * component: N = 4/3 Y* sqrt(R) d^1.5 (the rod's spheres carry the same) */
    double N1 = msph * gmag * cos(th);
    double deq = pow(3.0 * N1 / (4.0 * Ystar * sqrt(R)), 2.0 / 3.0);
    const double zero[3] = {0, 0, 0};
    const double xrod[3] = {0, 0, R - deq};
    const double xsl[3] = {0, 0.3, R - deq}, vsl[3] = {0, 0.5, 0}, wsl[3] = {20, 0, 0};
    double byx[NB2 + 6][3];
    for (int k = 0; k < NB2 + 6; k++) {
        byx[k][0] = 0.4 + 0.1 * (k % 3);
        byx[k][1] = -0.3 + 0.1 * (k / 3);
        byx[k][2] = R - deq;
    }
    /* two spheres inserted mid-run in free flight, just touching and
     * approaching along their line of centres u, with a little slip */
    const double u[3] = {0.6, 0.0, 0.8};
    const double xn1[3] = {-0.3, 0.6, 0.15};
    double xn2[3], vn1[3], vn2[3];
    for (int d = 0; d < 3; d++) {
        xn2[d] = xn1[d] + (2 * R - 1e-7) * u[d];
        vn1[d] = 0.2 * u[d];
        vn2[d] = -0.2 * u[d];
    }
    vn1[1] += 0.02;
    const double wn1[3] = {0, 0, 1}, wn2[3] = {1, 0, 0};

    enum { T_ROD, T_SLIDE, T_NEW1, T_NEW2, T_BY };
    tracked tr[T_BY + NB2];
    memset(tr, 0, sizeof tr);
    for (int t = 0; t < T_BY + NB2; t++)
        tr[t].id[0] = tr[t].id[1] = tr[t].id[2] = -1;
    tr[T_ROD].name = "rod";
    tr[T_SLIDE].name = "slider";
    tr[T_NEW1].name = "inserted";
    tr[T_NEW2].name = "inserted";
    for (int k = 0; k < NB2; k++)
        tr[T_BY + k].name = "bystander";

    tg_sim *sim[3];
    int mat = 0, sph = 0, rod2 = 0;
    for (int v = 0; v < 3; v++) {
        sim[v] = make_sim(dt, g, &mat, &sph, &rod2);
        const double pt[3] = {0, 0, 0}, nz[3] = {0, 0, 1};
        tg_sim_add_plane(sim[v], pt, nz, mat);
        if (v != 1) {
            tr[T_ROD].id[v] = add(sim[v], rod2, mat, xrod, zero, zero);
            tr[T_SLIDE].id[v] = add(sim[v], sph, mat, xsl, vsl, wsl);
            for (int k = 0; k < NB2; k++)
                tr[T_BY + k].id[v] = add(sim[v], sph, mat, byx[k], zero, zero);
        } else {
            for (int k = NB2 + 5; k >= NB2; k--)
                add(sim[v], sph, mat, byx[k], zero, zero);
            for (int k = NB2 - 1; k >= NB2 / 2; k--)
                tr[T_BY + k].id[v] = add(sim[v], sph, mat, byx[k], zero, zero);
            tr[T_SLIDE].id[v] = add(sim[v], sph, mat, xsl, vsl, wsl);
            for (int k = NB2 / 2 - 1; k >= 0; k--)
                tr[T_BY + k].id[v] = add(sim[v], sph, mat, byx[k], zero, zero);
            tr[T_ROD].id[v] = add(sim[v], rod2, mat, xrod, zero, zero);
        }
    }
    tg_sim *A = sim[0], *B = sim[1], *C = sim[2];
    double mrod = A->b.mass[body_index(A, tr[T_ROD].id[0])];
    double rod_x0 = xrod[0], vmaxA = 0, vmaxC = 0;
    long slide_steps = 0, slide_bad = 0, stick_rod = 0, slide_rod = 0, reordered = 0;
    const int removed = T_BY + 4;
    for (long k = 1; k <= NSTEP2; k++) {
        if (k == 1500) /* remove a bystander, in B only */
            tg_sim_remove_body(B, body_index(B, tr[removed].id[1]));
        if (k == 2500) /* insert the pair; in B in the other order */
            for (int v = 0; v < 3; v++) {
                if (v != 1) {
                    tr[T_NEW1].id[v] = add(sim[v], sph, mat, xn1, vn1, wn1);
                    tr[T_NEW2].id[v] = add(sim[v], sph, mat, xn2, vn2, wn2);
                } else {
                    tr[T_NEW2].id[v] = add(sim[v], sph, mat, xn2, vn2, wn2);
                    tr[T_NEW1].id[v] = add(sim[v], sph, mat, xn1, vn1, wn1);
                }
            }
        zero_history(C);
        tg_sim_request_rebuild(B);
        step1(A);
        step1(B);
        step1(C);
        if (k == 1500) {
            CHECK("a bystander was removed from B", body_index(B, tr[removed].id[1]) < 0);
            for (int v = 0; v < 3; v++)
                tr[removed].id[v] = -1;
        }
        for (int t = 0; t < T_BY + NB2; t++)
            track(&tr[t], A, B);
        if (sphere_of(A, tr[T_SLIDE].id[0]) != sphere_of(B, tr[T_SLIDE].id[1]))
            reordered++;
        /* the rod: sticking or sliding at its wall contacts, and its speed */
        {
            tg_body_state a = state(A, tr[T_ROD].id[0]), c = state(C, tr[T_ROD].id[2]);
            if (k > 100) {
                if (norm3(a.vel) > vmaxA) vmaxA = norm3(a.vel);
                if (norm3(c.vel) > vmaxC) vmaxC = norm3(c.vel);
            }
            double ft = hypot(a.force[0], a.force[1]);
            if (ft < (1 - 1e-9) * A->mat[0].mu * a.force[2]) stick_rod++;
            else slide_rod++;
        }
        /* slider: where it slips, |ft| = mu fn */
        {
            int s = sphere_of(A, tr[T_SLIDE].id[0]);
            const double z3[3] = {0, 0, 0};
            contact_eval e = eval_floor(A, s, z3);
            if (v3_norm(e.vtdt) / dt > 0.01) {
                tg_body_state a = state(A, tr[T_SLIDE].id[0]);
                double fn = a.force[2], ft = hypot(a.force[0], a.force[1]);
                slide_steps++;
                if (!(fn > 0) || fabs(ft - A->mat[0].mu * fn) > 1e-12 * fn)
                    slide_bad++;
            }
        }
        /* the inserted pair: fresh at its first force evaluation */
        if (k == 2500) {
            tg_sim *X[2] = {A, B};
            for (int v = 0; v < 2; v++) {
                int s1 = sphere_of(X[v], tr[T_NEW1].id[v]), s2 = sphere_of(X[v], tr[T_NEW2].id[v]);
                int owner1 = X[v]->s.pid[s1] < X[v]->s.pid[s2];
                int i = owner1 ? s1 : s2, j = owner1 ? s2 : s1;
                const double *pxi = pair_xi(X[v], i, j);
                const double z3[3] = {0, 0, 0};
                contact_eval fresh = eval_pair(X[v], i, j, z3);
                tg_body_state ow = state(X[v], owner1 ? tr[T_NEW1].id[v] : tr[T_NEW2].id[v]);
                char label[80];
                snprintf(label, sizeof label, "%s, inserted pair, step %ld", v ? "B" : "A", k);
                check_fresh(label, &ow, fresh, pxi, 0.0);
            }
        }
    }
    tg_body_state ra = state(A, tr[T_ROD].id[0]), rc = state(C, tr[T_ROD].id[2]);
    double slipA = ra.pos[0] - rod_x0, slipC = rc.pos[0] - rod_x0;
    printf("rod(2), %.4g kg, m g sin(theta) = %.4g N: %ld sticking, %ld sliding steps; after %d "
           "steps it moved %.3g m downhill with history (speed <= %.3g m/s), %.3g m with springs "
           "reset every step (speed up to %.3g m/s)\n",
           mrod, mrod * g[0], stick_rod, slide_rod, NSTEP2, slipA, vmaxA, slipC, vmaxC);
    printf("slider: %ld slipping steps; its sphere index differed between A and B at %ld steps\n",
           slide_steps, reordered);
    CHECK("the sphere order differs between A and B", reordered > 0);
    CHECK("B rebuilt its list at every step", B->rebuilds >= NSTEP2);
    CHECK("rod sticks with history: moved < 1e-4 m", fabs(slipA) < 1e-4);
    CHECK("rod sticks with history: speed < 0.01 m/s after the first 100 steps", vmaxA < 0.01);
    CHECK("rod slides without history: moved > 1e-3 m", slipC > 1e-3);
    CHECK("slider slips for a while", slide_steps >= 100);
    CHECK("slider: |ft| = mu fn at every slipping step (1e-12)", slide_bad == 0);
    for (int t = 0; t < T_BY + NB2; t++)
        if (t != removed)
            report(&tr[t], t);
    for (int v = 0; v < 3; v++)
        tg_sim_free(sim[v]);
}

/* ---- 3. sphere-wall, landings ------------------------------------------- */

#define NB3 8

static void bounce_test(void)
{
    printf("--- sphere-wall: a bouncing sphere's landings ---\n");
    const double g[3] = {0, 0, -9.81}, dt = 5e-5, zero[3] = {0, 0, 0};
    const double xb[3] = {0, 0, R + 0.002}, vb[3] = {0.02, 0.03, -0.5}, wb[3] = {1, -2, 5};
    tg_sim *sim[2];
    tracked tb;
    memset(&tb, 0, sizeof tb);
    tb.name = "bouncer";
    int mat = 0, sph = 0, rod2 = 0;
    for (int v = 0; v < 2; v++) {
        sim[v] = make_sim(dt, g, &mat, &sph, &rod2);
        const double pt[3] = {0, 0, 0}, nz[3] = {0, 0, 1};
        tg_sim_add_plane(sim[v], pt, nz, mat);
        /* resting bystanders, in B before the bouncer and more of them */
        int nb = v ? NB3 + 4 : NB3;
        if (!v)
            tb.id[v] = add(sim[v], sph, mat, xb, vb, wb);
        for (int k = 0; k < nb; k++) {
            double x[3] = {0.2 + 0.05 * (k % 4), -0.1 + 0.05 * (k / 4), R};
            add(sim[v], sph, mat, x, zero, zero);
        }
        if (v)
            tb.id[v] = add(sim[v], sph, mat, xb, vb, wb);
    }
    tg_sim *A = sim[0], *B = sim[1];
    long landings = 0, air = 0;
    int prev = 0;
    double ft_peak = 0, ft_prev_peak = 0;
    for (long k = 1; k <= 12000 && landings < 4; k++) {
        tg_sim_request_rebuild(B);
        step1(A);
        step1(B);
        track(&tb, A, B);
        int sA = sphere_of(A, tb.id[0]);
        int contact = A->s.kin[sA].z < A->s.rad[sA];
        tg_body_state a = state(A, tb.id[0]);
        if (contact) {
            double ft = hypot(a.force[0], a.force[1]);
            if (ft > ft_peak) ft_peak = ft;
        } else {
            air++;
        }
        if (!contact && prev) { /* lift-off: the peak |ft| of that contact */
            ft_prev_peak = ft_peak;
            ft_peak = 0;
        }
        /* a landing after a flight (the first contact of the run is not one) */
        if (contact && !prev && air > 100) {
            landings++;
            tg_sim *X[2] = {A, B};
            for (int v = 0; v < 2; v++) {
                int s = sphere_of(X[v], tb.id[v]);
                const double z3[3] = {0, 0, 0};
                contact_eval fresh = eval_floor(X[v], s, z3);
                tg_body_state b = state(X[v], tb.id[v]);
                const double *xi = NULL;
                for (int q = 0; q < TG_WALL_SLOTS && tg_sphere_wkey(&X[v]->s, s); q++)
                    if (tg_sphere_wkey(&X[v]->s, s)[q] == 0)
                        xi = tg_sphere_wxi(&X[v]->s, s) + 3 * q;
                char label[80];
                snprintf(label, sizeof label, "%s, landing %ld, step %ld", v ? "B" : "A", landings,
                         k);
                check_fresh(label, &b, fresh, xi, ft_prev_peak);
            }
            air = 0;
        }
        prev = contact;
    }
    CHECK("the bouncer landed (after the first contact) 4 times", landings == 4);
    report(&tb, 0);
    for (int v = 0; v < 2; v++)
        tg_sim_free(sim[v]);
}

/* ---- 4. inserted bodies: the merge reads only the old list's entries ----- */

/* At a rebuild the springs are carried from the previous list by sphere:
 * start[o] .. start[o + 1] of the old list, o the sphere's index then. The
 * old list has entries only for the spheres it was built with (start[0 ..
 * m_old], pairs [0, n_old)); spheres appended since (new bodies) have none.
 * Whatever lies in the unused capacity beyond must never be read. To make
 * any such read visible, the unused tail of start[] is filled with offsets
 * to one plausible stale record just past the list's end: a touching
 * contact with the pid the second inserted sphere will get and a large
 * spring. The inserted pair must still start from a fresh spring. */
static void stale_tail_test(void)
{
    printf("--- inserted bodies: the merge reads only the old list's entries ---\n");
    const double g0[3] = {0, 0, 0}, zero[3] = {0, 0, 0};
    int mat, sph, rod2;
    tg_sim *sim = make_sim(5e-5, g0, &mat, &sph, &rod2);
    for (int k = 0; k < 6; k++) {
        /* 1 mm apart: in each other's lists (skin 3 mm), not touching */
        const double x[3] = {(2 * R + 0.001) * k, 0, 0};
        add(sim, sph, mat, x, zero, zero);
    }
    /* and one pressed 1 um into the last: the list's part in contact (sim.h,
     * tg_late) holds a pair, so it has springs' room past its end */
    const double x7[3] = {(2 * R + 0.001) * 5 + 2 * R - 1e-6, 0, 0};
    add(sim, sph, mat, x7, zero, zero);
    for (int k = 0; k < 5; k++)
        step1(sim);
    tg_sim_request_rebuild(sim);
    step1(sim);
    tg_pairs *P = &sim->p;
    int m = sim->s.n;
    int room = P->n > 0 && sim->q.n > 0 && P->cap_s > m + 1 && P->cap > P->n + 1 &&
               P->xcap > P->n + 1;
    CHECK("room for the stale record in the list's unused capacity", room);
    if (!room) {
        tg_sim_free(sim);
        return;
    }
    for (int i = m + 1; i < P->cap_s; i++)
        P->start[i] = P->n + 1;
    P->jpid[P->n] = sim->next_pid + 1;
    P->touch[P->n] = 1;
    P->xi[3 * (size_t)P->n] = 2e-5;
    P->xi[3 * (size_t)P->n + 1] = 1e-5;
    P->xi[3 * (size_t)P->n + 2] = 0.0;
    /* two spheres inserted just touching, approaching, with a little slip */
    const double x1[3] = {0.1, 0.3, 0}, x2[3] = {0.1 + 2 * R - 1e-7, 0.3, 0};
    const double v1[3] = {0.2, 0.02, 0}, v2[3] = {-0.2, 0, 0};
    int64_t i1 = add(sim, sph, mat, x1, v1, zero);
    int64_t i2 = add(sim, sph, mat, x2, v2, zero);
    step1(sim);
    int s1 = sphere_of(sim, i1), s2 = sphere_of(sim, i2);
    int owner1 = sim->s.pid[s1] < sim->s.pid[s2];
    int i = owner1 ? s1 : s2, j = owner1 ? s2 : s1;
    const double z3[3] = {0, 0, 0};
    contact_eval fresh = eval_pair(sim, i, j, z3);
    tg_body_state ow = state(sim, owner1 ? i1 : i2);
    check_fresh("inserted pair, stale record in the unused capacity", &ow, fresh,
                pair_xi(sim, i, j), 0.0);
    tg_sim_free(sim);
}

/* ---- 5. a wall switched off ends its contacts --------------------------- */

/* A sphere rolling down a plane tilted 10 degrees carries a tangential spring
 * (static friction, 2/7 m g sin(theta)). Switching the plane off ends the
 * contact: the sphere feels no wall force, the plane is reported to feel
 * none, and the spring must go, so that when the plane is switched back on
 * the contact starts from a fresh spring. */
static void wall_toggle_test(void)
{
    printf("--- a wall switched off and on again ---\n");
    const double th = 10.0 * M_PI / 180.0, gmag = 9.81;
    const double g[3] = {gmag * sin(th), 0.0, -gmag * cos(th)}, zero[3] = {0, 0, 0};
    tg_material m = tg_material_paper();
    double Ystar = m.E / (2.0 * (1.0 - m.nu * m.nu));
    double msph = m.density * 4.0 / 3.0 * M_PI * R * R * R;
    double deq = pow(3.0 * msph * gmag * cos(th) / (4.0 * Ystar * sqrt(R)), 2.0 / 3.0);
    int mat, sph, rod2;
    tg_sim *sim = make_sim(5e-5, g, &mat, &sph, &rod2);
    const double pt[3] = {0, 0, 0}, nz[3] = {0, 0, 1}, x[3] = {0, 0, R - deq};
    int wall = tg_sim_add_plane(sim, pt, nz, mat);
    CHECK("wall-force recording on", tg_sim_record_wall_forces(sim) == 0);
    int64_t id = add(sim, sph, mat, x, zero, zero);
    double ft_peak = 0;
    for (int k = 0; k < 1000; k++) {
        step1(sim);
        tg_body_state b = state(sim, id);
        double ft = hypot(b.force[0], b.force[1]);
        if (ft > ft_peak) ft_peak = ft;
    }
    int s = sphere_of(sim, id);
    const int32_t *keys = tg_sphere_wkey(&sim->s, s);
    double spring = keys ? norm3(tg_sphere_wxi(&sim->s, s)) : 0.0;
    printf("rolling: spring %.4g m, peak |ft| %.4g N (2/7 m g sin(theta) = %.4g N)\n", spring,
           ft_peak, 2.0 / 7.0 * msph * g[0]);
    CHECK("rolling on the plane: a spring is carried", spring > 1e-7 && keys && keys[0] == 0);
    tg_sim_wall_enable(sim, wall, 0);
    step1(sim);
    step1(sim);
    tg_body_state b = state(sim, id);
    double fw[3];
    tg_sim_wall_forces(sim, fw);
    CHECK_ABS("plane off: wall force on the sphere", norm3(b.force), 0.0, 0.0);
    CHECK_ABS("plane off: force the plane is reported to feel", norm3(fw), 0.0, 0.0);
    s = sphere_of(sim, id);
    int slots = 0;
    for (int q = 0; q < TG_WALL_SLOTS && tg_sphere_wkey(&sim->s, s); q++)
        slots += tg_sphere_wkey(&sim->s, s)[q] >= 0;
    CHECK_ABS("plane off: wall contacts remembered by the sphere", slots, 0, 0);
    tg_sim_wall_enable(sim, wall, 1);
    step1(sim);
    s = sphere_of(sim, id);
    const double z3[3] = {0, 0, 0};
    contact_eval fresh = eval_floor(sim, s, z3);
    b = state(sim, id);
    const double *xi = NULL;
    for (int q = 0; q < TG_WALL_SLOTS && tg_sphere_wkey(&sim->s, s); q++)
        if (tg_sphere_wkey(&sim->s, s)[q] == 0)
            xi = tg_sphere_wxi(&sim->s, s) + 3 * q;
    check_fresh("plane on again, first step", &b, fresh, xi, ft_peak);
    tg_sim_free(sim);
}

int main(void)
{
    pair_test();
    wall_test();
    bounce_test();
    stale_tail_test();
    wall_toggle_test();
    return check_done();
}
