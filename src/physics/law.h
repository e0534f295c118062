/* law.h: the Hertz–Mindlin force law of one contact with Tsuji damping and
 * a tangential spring of history (SPEC §1.2), shared by sphere–sphere and
 * sphere–wall contacts. docs/model.md gives the equations exactly as
 * written here.
 */
#ifndef TG_LAW_H
#define TG_LAW_H

#include "tangle.h"
#include "core/vec.h"
#include <math.h>

/* Constants of a material pair, computed once (SPEC §1.2). */
typedef struct tg_pairconst {
    double Ystar; /* effective Young's modulus */
    double Gstar; /* effective shear modulus */
    double mu;
    double damp;  /* 2 sqrt(5/6) |beta| */
    double t_over_n; /* sqrt(St / Sn) = sqrt(4 G* / Y*): eta_t = eta_n * this */
} tg_pairconst;

/* The constants of materials a and b in contact (law.c). */
void tg_pairconst_set(tg_pairconst *pc, const tg_material *a, const tg_material *b);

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

#endif
