/* advance.h: the first half of a step (kick, drift and free rotation) of
 * many bodies at once, in vector lanes.
 *
 * A body's rotation is a chain of dependent operations: five turns of the
 * NO_SQUISH sequence, each a dot product, a sin/cos series and a
 * quaternion update (rotation.h). One body at a time, the processor waits
 * on that chain, and the first body pass cost as much as the pair pass in
 * the 24,000-sphere cluster bed (docs/performance.md). Here eight (AVX-512)
 * or four (AVX2) bodies go through it together. Written once, compiled by
 * advance_base.c, advance_x86v3.c and advance_x86v4.c at three
 * instruction-set levels like the pair pass (pairs.h), picked by the simulation's level (sim->simd).
 *
 * The lanes only compute, into planes of a tg_adv (unit stride: GCC does
 * not mask stores into the bodies' arrays of 3 or 4 doubles); body.c stores
 * the results and places the spheres. A lane whose body is removed, or
 * whose rotation over the step is too large for the series (sin and cos are
 * not vectorised), clears ok, and body.c advances that body the scalar way.
 * Where ok is set, every value is the same operations on the same operands
 * as body.c's kick, drift and rotate (with -ffp-contract=off the lanes
 * round alike): the same bits by either way.
 */
#ifndef TG_ADVANCE_H
#define TG_ADVANCE_H

#include "bodies.h"
#include "core/loop.h"
#include "core/rotation.h"

#define TG_ADV_CHUNK 128
typedef struct tg_adv {
    double v[3][TG_ADV_CHUNK], l[3][TG_ADV_CHUNK], x[3][TG_ADV_CHUNK], q[4][TG_ADV_CHUNK];
    /* with mats: the rotation matrix of the new q, by rows (quat_mat3), and
     * the world-frame angular velocity (body.c's omega) */
    double m[9][TG_ADV_CHUNK], w[3][TG_ADV_CHUNK];
    int32_t ok[TG_ADV_CHUNK];
} tg_adv;

/* Bodies lo + k, k < hi - lo <= TG_ADV_CHUNK, into out's planes at k.
 * tops, others: whether the chunk may hold bodies of three equal moments
 * (spheres), and bodies of other moments. The rotation of a kind that no
 * lane needs is not computed (the sphere bed's lanes spent most of their
 * time on a NO_SQUISH sequence that they then threw away). mats: also each
 * body's rotation matrix and spin, which placing its spheres needs (not
 * with tau, where a body is one sphere at its centre). */
static inline __attribute__((always_inline)) void tg_advance_lanes(const tg_bodies *B,
                                                                  const double *g, int lo,
                                                                  int hi, double dt,
                                                                  tg_adv *out, int tops,
                                                                  int others, int mats)
{
    /* as doubles: the vectoriser gathers array elements, not struct fields */
    const double *restrict V = (const double *)B->vel, *restrict X = (const double *)B->pos;
    const double *restrict L = (const double *)B->angmom, *restrict Q = (const double *)B->q;
    const double *restrict F = (const double *)B->force, *restrict T = (const double *)B->torque;
    const double *restrict I = (const double *)B->inertia;
    const double *restrict II = (const double *)B->inv_inertia;
    const double *restrict IM = B->inv_mass, *restrict M = B->mass;
    tg_adv *restrict o = out;
    const double gx = g[0], gy = g[1], gz = g[2];
    const double h = 0.5 * dt;
    const int n = hi - lo;
    TG_PRAGMA(omp simd)
    for (int k = 0; k < n; k++) {
        const int b = lo + k, b3 = 3 * b, b4 = 4 * b;
        /* kick(dt/2) and drift(dt): body.c's kick and v3_axpy */
        const double im = IM[b];
        const tg_vec3 v = v3(V[b3] + h * (gx + im * F[b3]), V[b3 + 1] + h * (gy + im * F[b3 + 1]),
                             V[b3 + 2] + h * (gz + im * F[b3 + 2]));
        const tg_vec3 l = v3(L[b3] + h * T[b3], L[b3 + 1] + h * T[b3 + 1], L[b3 + 2] + h * T[b3 + 2]);
        const tg_quat q0 = {Q[b4], Q[b4 + 1], Q[b4 + 2], Q[b4 + 3]};
        const tg_vec3 iI = v3(II[b3], II[b3 + 1], II[b3 + 2]);
        /* both rotations, the body's kind selected (no branch in the lanes) */
        int ok_top = 1, ok_ns = 1;
        const tg_quat qt = tops ? tg_rotate_top(q0, l, iI.x, dt, 1, &ok_top) : q0;
        const tg_quat qn = others ? tg_rotate_nosquish(q0, l, iI, dt, 1, &ok_ns) : q0;
        const int top = !others ? 1 : !tops ? 0 : (I[b3] == I[b3 + 1]) & (I[b3 + 1] == I[b3 + 2]);
        const int still = (l.x == 0.0) & (l.y == 0.0) & (l.z == 0.0); /* q as it was */
        const tg_quat q1 = {still ? q0.w : top ? qt.w : qn.w, still ? q0.x : top ? qt.x : qn.x,
                            still ? q0.y : top ? qt.y : qn.y, still ? q0.z : top ? qt.z : qn.z};
        o->q[0][k] = q1.w;
        o->q[1][k] = q1.x;
        o->q[2][k] = q1.y;
        o->q[3][k] = q1.z;
        if (mats) { /* what placing the spheres needs, as body.c's place computes it */
            const tg_mat3 m = quat_mat3(q1);
            const tg_vec3 lb = mat3_tmul(m, l);
            const tg_vec3 wn = mat3_mul(m, v3(lb.x * iI.x, lb.y * iI.y, lb.z * iI.z));
            const tg_vec3 wt = v3_scale(l, iI.x);
            o->m[0][k] = m.xx; o->m[1][k] = m.xy; o->m[2][k] = m.xz;
            o->m[3][k] = m.yx; o->m[4][k] = m.yy; o->m[5][k] = m.yz;
            o->m[6][k] = m.zx; o->m[7][k] = m.zy; o->m[8][k] = m.zz;
            o->w[0][k] = top ? wt.x : wn.x;
            o->w[1][k] = top ? wt.y : wn.y;
            o->w[2][k] = top ? wt.z : wn.z;
        }
        o->v[0][k] = v.x; o->v[1][k] = v.y; o->v[2][k] = v.z;
        o->l[0][k] = l.x; o->l[1][k] = l.y; o->l[2][k] = l.z;
        o->x[0][k] = X[b3] + dt * v.x;
        o->x[1][k] = X[b3 + 1] + dt * v.y;
        o->x[2][k] = X[b3 + 2] + dt * v.z;
        /* & rather than &&: nothing loaded under a mask */
        o->ok[k] = (M[b] > 0.0) & (still | (top ? ok_top : ok_ns));
    }
}

/* 1 if every body of [lo, hi) has three equal moments, 0 if none has, -1
 * if some have. */
static inline int tg_advance_kind(const tg_bodies *B, int lo, int hi)
{
    const tg_vec3 *I = B->inertia;
    int tops = 0;
    for (int b = lo; b < hi; b++)
        tops += v3_equal3(I[b]);
    return tops == hi - lo ? 1 : tops == 0 ? 0 : -1;
}

/* One level's entry point (advance_*.c): the lanes for the kinds of body
 * that the chunk holds (in a bed of spheres, tau, known): bodies lo .. hi
 * of B under gravity g. */
#define TG_ADVANCE_LEVEL(name)                                                                \
    void name(const tg_bodies *B, const double *g, int tau, int lo, int hi, double dt,       \
              tg_adv *out)                                                                \
    {                                                                                         \
        const int kind = tau ? 2 : tg_advance_kind(B, lo, hi);                               \
        if (kind == 2) /* tau: spheres, placed from the lanes' values alone (body.c) */        \
            tg_advance_lanes(B, g, lo, hi, dt, out, 1, 0, 0);                                  \
        else if (kind == 1)                                                                   \
            tg_advance_lanes(B, g, lo, hi, dt, out, 1, 0, 1);                                  \
        else if (kind == 0)                                                                   \
            tg_advance_lanes(B, g, lo, hi, dt, out, 0, 1, 1);                                  \
        else                                                                                  \
            tg_advance_lanes(B, g, lo, hi, dt, out, 1, 1, 1);                                  \
    }

void tg_advance_base(const tg_bodies *B, const double *g, int tau, int lo, int hi, double dt,
                     tg_adv *out);
void tg_advance_x86v3(const tg_bodies *B, const double *g, int tau, int lo, int hi, double dt,
                      tg_adv *out);
void tg_advance_x86v4(const tg_bodies *B, const double *g, int tau, int lo, int hi, double dt,
                      tg_adv *out);

#endif
