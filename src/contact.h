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
    double ratio = slide ? fmax / sqrt(ftmag2) : 1.0;
    ft = v3_scale(ft, ratio);
    double inv_st = -1.0 / (St > 0.0 ? St : 1.0);
    s.x = slide ? ft.x * inv_st : s.x;
    s.y = slide ? ft.y * inv_st : s.y;
    s.z = slide ? ft.z * inv_st : s.z;
    xi[0] = s.x;
    xi[1] = s.y;
    xi[2] = s.z;
    *fn_out = fn;
    return v3_axpy(ft, -fn, n);
}

#define TG_PREFETCH 24 /* reverse-index entries ahead */

/* The contact force and torque (about its centre) on sphere s: its pair
 * records as owner, then as partner, each in list order, then its wall
 * record. Records of pairs apart hold exact zeros, so they are added like
 * the others, without a branch. */
static inline __attribute__((always_inline)) void tg_sphere_force(const tg_sim *sim, int s,
                                                                 tg_vec3 *fo, tg_vec3 *to)
{
    const tg_pairs *P = &sim->p;
    const double *restrict REC = P->rec;
    const double r = sim->s.rad[s];
    tg_vec3 f = v3(0, 0, 0), t = v3(0, 0, 0);
    for (int p = P->start[s]; p < P->start[s + 1]; p++) {
        const double *rec = REC + TG_REC * (size_t)p;
        double a = r - rec[6];
        f = v3_add(f, v3(rec[0], rec[1], rec[2]));
        t = v3_add(t, v3(a * rec[3], a * rec[4], a * rec[5]));
    }
    /* the partner records lie where their owners' are, out of order: ask
     * for one a few spheres ahead (the bodies, hence these loops, walk the
     * spheres nearly in order, and the reverse index with them) */
    const int rend = P->rstart[s + 1], last = P->n - 1;
    for (int k = P->rstart[s]; k < rend; k++) {
        int ahead = k + TG_PREFETCH < last ? k + TG_PREFETCH : last;
        __builtin_prefetch(REC + TG_REC * (size_t)P->rlist[ahead]);
        const double *rec = REC + TG_REC * (size_t)P->rlist[k];
        double a = r - rec[6];
        f = v3_sub(f, v3(rec[0], rec[1], rec[2]));
        t = v3_add(t, v3(a * rec[3], a * rec[4], a * rec[5]));
    }
    int k = sim->s.near[s];
    if (k >= 0) {
        const double *w = sim->s.wrec + 6 * (size_t)k;
        f = v3_add(f, v3(w[0], w[1], w[2]));
        t = v3_add(t, v3(w[3], w[4], w[5]));
    }
    *fo = f;
    *to = t;
}

#endif
