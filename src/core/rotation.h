/* rotation.h: the free rotation of a rigid body over one step (SPEC §1.3),
 * the part of the integrator that body.c runs one body at a time and
 * advance.h eight (or four) bodies at a time in vector lanes.
 *
 * NO_SQUISH (Miller et al., J. Chem. Phys. 116, 8649, 2002): with the
 * conjugate quaternion momentum p = 2 q (0, L_body), the orientation
 * advances by exact rotations about the body axes,
 * R3(h/2) R2(h/2) R1(h) R2(h/2) R3(h/2). A body with three equal moments (a
 * single sphere, or any spherical top) turns at the constant rate
 * omega = L / I about a fixed axis, so its exact rotation is used:
 * q <- (cos x, sin(x) omega / |omega|) q with x = h |omega| / 2, written in
 * x^2 so that it needs no square root.
 *
 * `lanes` = 1 (a constant after inlining) is the vector form: sin and cos by
 * their series only, which holds for the step's angles (|x| <= 1/32), with
 * *ok cleared where an angle is larger or the renormalisation needs its
 * rare arm (tg_renorm). Where *ok stays set it computes the same
 * operations on the same values as lanes = 0, so the same bits.
 */
#ifndef TG_ROTATION_H
#define TG_ROTATION_H

#include "vec.h"

/* q (x) e_k, written out: a permutation with signs, no arithmetic */
static inline tg_quat tg_times_axis(int k, tg_quat a)
{
    tg_quat r = k == 1 ? (tg_quat){-a.x, a.w, a.z, -a.y}
              : k == 2 ? (tg_quat){-a.y, -a.z, a.w, a.x}
                       : (tg_quat){-a.z, a.y, -a.x, a.w};
    return r;
}

/* quat_renorm (vec.h). In lanes only its common arm, q (3 - |q|^2) / 2: a
 * lane that needs the other (|q|^2 off 1 by more than 1e-6, which the
 * step's rotations never cause) clears *ok and is redone the scalar way
 * (four divides and a square root in every lane were an eighth of the
 * sphere bed's lanes' time). */
static inline __attribute__((always_inline)) tg_quat tg_renorm(tg_quat q, int lanes, int *ok)
{
    if (!lanes)
        return quat_renorm(q);
    double n2 = q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z;
    double s = 1.5 - 0.5 * n2;
    *ok &= !(fabs(n2 - 1.0) > 1e-6);
    tg_quat r = {q.w * s, q.x * s, q.y * s, q.z * s};
    return r;
}

/* q <- cos(x) q + sin(x) P_k q, p likewise, with x = a (p . P_k q) and
 * a = h / (4 I_k) from the kept 1/I_k (no divide on the integrator's path).
 * P_k q = q (x) e_k. */
static inline __attribute__((always_inline)) void tg_rotate_k(int k, double a, tg_quat *q,
                                                             tg_quat *p, int lanes, int *ok)
{
    tg_quat pq = tg_times_axis(k, *q), pp = tg_times_axis(k, *p);
    double x = (p->w * pq.w + p->x * pq.x + p->y * pq.y + p->z * pq.z) * a;
    double s, c;
    if (lanes) {
        tg_sincos_small(x, &s, &c);
        *ok &= fabs(x) <= TG_SINCOS_SMALL;
    } else {
        tg_sincos(x, &s, &c);
    }
    tg_quat nq = {c * q->w + s * pq.w, c * q->x + s * pq.x, c * q->y + s * pq.y, c * q->z + s * pq.z};
    tg_quat np = {c * p->w + s * pp.w, c * p->x + s * pp.x, c * p->y + s * pp.y, c * p->z + s * pp.z};
    *q = nq;
    *p = np;
}

/* The NO_SQUISH rotation of q over h, for world-frame angular momentum L
 * and inverse principal moments iI. */
static inline __attribute__((always_inline)) tg_quat tg_rotate_nosquish(tg_quat q, tg_vec3 L,
                                                                       tg_vec3 iI, double h,
                                                                       int lanes, int *ok)
{
    tg_vec3 Lb = mat3_tmul(quat_mat3(q), L);
    tg_quat lb = {0.0, 2.0 * Lb.x, 2.0 * Lb.y, 2.0 * Lb.z};
    tg_quat p = quat_mul(q, lb);
    const double a3 = 0.125 * h * iI.z, a2 = 0.125 * h * iI.y, a1 = 0.25 * h * iI.x;
    tg_rotate_k(3, a3, &q, &p, lanes, ok);
    tg_rotate_k(2, a2, &q, &p, lanes, ok);
    tg_rotate_k(1, a1, &q, &p, lanes, ok);
    tg_rotate_k(2, a2, &q, &p, lanes, ok);
    tg_rotate_k(3, a3, &q, &p, lanes, ok);
    return tg_renorm(q, lanes, ok);
}

/* The exact rotation of a spherical top (1/I = iI for every axis). */
static inline __attribute__((always_inline)) tg_quat tg_rotate_top(tg_quat q, tg_vec3 L, double iI,
                                                                  double h, int lanes, int *ok)
{
    tg_vec3 w = v3_scale(L, iI);
    double hh = 0.5 * h, c, sx;
    double x2 = hh * hh * v3_dot(w, w);
    if (lanes) {
        tg_cos_sinc2_small(x2, &c, &sx);
        *ok &= x2 <= TG_SINC2_SMALL;
    } else {
        tg_cos_sinc2(x2, &c, &sx);
    }
    tg_quat r = {c, hh * sx * w.x, hh * sx * w.y, hh * sx * w.z};
    return tg_renorm(quat_mul(r, q), lanes, ok);
}

#endif
