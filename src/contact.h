/* contact.h: the Hertz–Mindlin force law of one contact (SPEC §1.2), shared
 * by sphere–sphere and sphere–wall contacts. docs/model.md gives the
 * equations exactly as written here.
 */
#ifndef TG_CONTACT_H
#define TG_CONTACT_H

#include "sim.h"

/* One contact, seen from sphere i.
 *  n      unit normal from i towards the other body (sphere j or the wall)
 *  delta  overlap > 0
 *  vrel   velocity of i's contact point relative to the other's
 *  xi     tangential spring of i relative to the other, updated in place
 * Returns the force on i; *fn_out gets the (clamped) normal force magnitude.
 */
static inline __attribute__((always_inline)) tg_vec3 tg_hertz_mindlin(tg_vec3 n, double delta, tg_vec3 vrel, double Rstar,
                                       double mstar, const tg_pairconst *pc, double xi[3],
                                       double dt, int no_pull, double *fn_out)
{
    /* Written without branches (selects only): half of the pairs of a Verlet
     * list are in contact, and mispredicted branches cost more than the
     * arithmetic. delta = 0 gives zero force. */
    double sqrt_rd = sqrt(Rstar * delta);
    double vn = v3_dot(vrel, n); /* > 0 while approaching */
    double Sn = 2.0 * pc->Ystar * sqrt_rd;
    double etan = pc->damp * sqrt(Sn * mstar);
    /* (4/3) Y* sqrt(R*) delta^(3/2) == (2/3) Sn delta */
    double fn = (2.0 / 3.0) * Sn * delta + etan * vn;
    fn = no_pull && fn < 0.0 ? 0.0 : fn;

    tg_vec3 vt = v3_axpy(vrel, -vn, n);

    /* Keep the spring in the tangent plane as the normal turns, at its length. */
    tg_vec3 s = v3(xi[0], xi[1], xi[2]);
    double s2old = v3_dot(s, s);
    s = v3_axpy(s, -v3_dot(s, n), n);
    double s2new = v3_dot(s, s);
    double grow = s2new > 0.0 ? sqrt(s2old / (s2new > 0.0 ? s2new : 1.0)) : 1.0;
    s = v3_scale(s, grow);
    s = v3_axpy(s, dt, vt);

    double St = 8.0 * pc->Gstar * sqrt_rd;
    double etat = etan * pc->t_over_n; /* = damp sqrt(St m*) */
    tg_vec3 ft = v3_add(v3_scale(s, -St), v3_scale(vt, -etat));
    double ftmag2 = v3_dot(ft, ft);
    double fmax = pc->mu * fabs(fn); /* fn < 0 only without the no-pull clamp */
    /* Sliding: cap the force, and let the spring alone carry it, so that
     * unloading starts from the sliding state (-St xi = Ft when the slip
     * stops). Leaving the damping term in the reset, as LAMMPS's plain
     * mindlin does, can turn friction along the slip on the next step in a
     * strongly damped contact (tests/test_oblique.c, Test 6). */
    int slide = ftmag2 > fmax * fmax;
    /* one divide for both: k = fmax / (|Ft| St), the capped force is
     * Ft (k St) and the spring -Ft k */
    double st = St > 0.0 ? St : 1.0;
    double k = fmax / (sqrt(ftmag2) * st);
    double ratio = slide ? k * st : 1.0;
    s.x = slide ? -ft.x * k : s.x;
    s.y = slide ? -ft.y * k : s.y;
    s.z = slide ? -ft.z * k : s.z;
    ft = v3_scale(ft, ratio);
    xi[0] = s.x;
    xi[1] = s.y;
    xi[2] = s.z;
    *fn_out = fn;
    return v3_axpy(ft, -fn, n);
}

/* Pair p's force and contact point (or torque: tg_spheres_force), where m
 * says they are (tg_recmap): a select, not a branch, since both places are
 * common. */
static inline __attribute__((always_inline)) void tg_rec_at(const tg_recmap *m, int p,
                                                           const double **rec,
                                                           const double **rpt)
{
    uint32_t h = (uint32_t)(p - m->hlo);
    int in = h < m->hn;
    size_t k = in ? 3 * (size_t)h : 3 * (size_t)((uint32_t)p & m->mask);
    *rec = (in ? m->hrec : m->rrec) + k;
    *rpt = (in ? m->hrpt : m->rrpt) + k;
}

/* Adds one pair record's force fp (the record's, or minus it for the
 * partner) to *f, and its torque about X to *t: with tau the record's
 * second group as it is, else (c - X) x fp about its contact point c. */
static inline __attribute__((always_inline)) void tg_add_record(tg_vec3 fp, const double *pt,
                                                               tg_vec3 X, int tau, tg_vec3 *f,
                                                               tg_vec3 *t)
{
    *f = v3_add(*f, fp);
    *t = v3_add(*t, tau ? v3(pt[0], pt[1], pt[2])
                        : v3_cross(v3(pt[0] - X.x, pt[1] - X.y, pt[2] - X.z), fp));
}

/* Late contact q's record (tg_late): its force at the result, its second
 * group (point, or torque) at *pt. */
static inline const double *tg_late_rec(const tg_late *L, int q, const double **pt)
{
    const tg_latelist *l = &L->cur[TG_LATE_LIST(L, q)];
    const size_t e = 3 * (size_t)TG_LATE_ENTRY(L, q);
    *pt = l->rpt + e;
    return l->rec + e;
}

/* Adds sphere s's late contacts (tg_late) as tg_spheres_force adds its
 * records: those in which it is the owner, then the partner, in pair order. */
static inline void tg_late_force(const tg_sim *sim, int s, tg_vec3 X, int tau, tg_vec3 *f,
                                 tg_vec3 *t)
{
    const tg_pairs *Q = &sim->q;
    const tg_late *L = &sim->late;
    const double *rec, *pt;
    for (int q = Q->start[s]; q < Q->start[s + 1]; q++)
        if (L->hit[q]) {
            rec = tg_late_rec(L, q, &pt);
            tg_add_record(v3(rec[0], rec[1], rec[2]), pt, X, tau, f, t);
        }
    for (int r = Q->rstart[s]; r < Q->rstart[s + 1]; r++)
        if (L->hit[Q->rlist[r]]) {
            rec = tg_late_rec(L, Q->rlist[r], &pt);
            tg_add_record(v3(-rec[0], -rec[1], -rec[2]), pt, X, tau, f, t);
        }
}

/* Adds to (*F, *T) the contact forces on the spheres [s0, s1) and their
 * torques about X: the pair records in which they are the owner, then those
 * in which they are the partner (each in list order), then their wall
 * records (m: where the pair records are), then, sphere by sphere, their
 * late contacts (tg_late). Records of pairs apart hold exact zeros, so they are added like
 * the others, without a branch. A body's spheres are consecutive after
 * every rebuild, so a body is one such run. With tau (sim->tau: every body
 * one sphere at its centre, all of one radius and mass) the records hold
 * the contact's torque about either sphere's centre instead of the contact
 * point (pairs.h), and it is added as it is: no cross product per record
 * (bed-spheres +10% at 1 thread, +17% at 2: docs/performance.md). */
static inline __attribute__((always_inline)) void tg_spheres_force(const tg_sim *sim, int s0,
                                                                  int s1, tg_vec3 X, int tau,
                                                                  const tg_recmap *m,
                                                                  tg_vec3 *F, tg_vec3 *T)
{
    const tg_pairs *P = &sim->p;
    const tg_spheres *S = &sim->s;
    tg_vec3 f = *F, t = *T;
    for (int p = P->start[s0]; p < P->start[s1]; p++) {
        const double *rec, *pt;
        tg_rec_at(m, p, &rec, &pt);
        tg_add_record(v3(rec[0], rec[1], rec[2]), pt, X, tau, &f, &t);
    }
    /* the partner records lie where their owners' are, out of order (in
     * the cache: written a few blocks ago at most) */
    const int rend = P->rstart[s1];
    for (int k = P->rstart[s0]; k < rend; k++) {
        const double *rec, *pt;
        tg_rec_at(m, P->rlist[k], &rec, &pt);
        tg_add_record(v3(-rec[0], -rec[1], -rec[2]), pt, X, tau, &f, &t);
    }
    for (int s = s0; s < s1; s++) {
        int k = S->near[s];
        if (k >= 0) {
            const double *w = S->wrec + 6 * (size_t)k;
            const tg_vec3 fw = v3(w[0], w[1], w[2]), tw = v3(w[3], w[4], w[5]);
            f = v3_add(f, fw);
            /* tw is about the sphere's centre, which with tau is X */
            t = v3_add(t, tau ? tw
                              : v3_add(v3_cross(v3(S->kin[s].x - X.x, S->kin[s].y - X.y,
                                                   S->kin[s].z - X.z),
                                                fw),
                                       tw));
        }
    }
    for (int s = s0; s < s1; s++) /* flag: made with the schedule (tg_contact_prepare) */
        if (sim->late.flag[s]) /* seldom */
            tg_late_force(sim, s, X, tau, &f, &t);
    *F = f;
    *T = t;
}

#endif
