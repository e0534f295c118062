/* body.c: rigid-cluster state and the integrator (SPEC §1.3).
 *
 * Velocity Verlet for translation; for rotation the NO_SQUISH splitting of
 * Miller et al. (J. Chem. Phys. 116, 8649, 2002): the angular momentum is
 * kicked by the torque, and the orientation advances by a Strang sequence of
 * exact rotations about the body axes, R3(h/2) R2(h/2) R1(h) R2(h/2) R3(h/2).
 * The free rotation keeps the world-frame angular momentum fixed, so it is
 * stored in the world frame and the conjugate quaternion momentum
 * p = 2 q (0, L_body) is formed only inside the drift. A body with three
 * equal moments (a single sphere) rotates exactly at omega = L / I instead.
 * A step touches each body twice: tg_body_advance (half kick, drift, place
 * the spheres) before the forces, tg_body_kick (the closing half kick and
 * a finiteness check) after the force pass has summed them onto it.
 */
#include "body.h"
#include "advance.h"
#include "shape.h"
#include "core/array.h"
#include "core/loop.h"
#include "core/rotation.h"
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#define GROW(ptr, n) TG_RESIZE(ptr, n)

int tg_body_reserve(tg_bodies *b, int n)
{
    if (n <= b->cap)
        return 0;
    int cap = b->cap ? b->cap : 64;
    while (cap < n)
        cap *= 2;
    GROW(b->id, cap); GROW(b->shape, cap); GROW(b->mat, cap); GROW(b->mass, cap);
    GROW(b->inertia, cap); GROW(b->inv_mass, cap); GROW(b->inv_inertia, cap); GROW(b->pos, cap); GROW(b->vel, cap); GROW(b->q, cap);
    GROW(b->angmom, cap); GROW(b->force, cap); GROW(b->torque, cap); GROW(b->first, cap);
    GROW(b->ghost, cap);
    b->cap = cap;
    return 0;
}

int tg_spheres_reserve(tg_spheres *s, int n)
{
    if (n <= s->cap)
        return 0;
    int cap = s->cap ? s->cap : 256;
    while (cap < n)
        cap *= 2;
    GROW(s->pid, cap); GROW(s->body, cap); GROW(s->local, cap); GROW(s->mat, cap);
    GROW(s->rad, cap); GROW(s->mass, cap);
    GROW(s->kin, cap);
    GROW(s->x0, cap); GROW(s->y0, cap); GROW(s->z0, cap);
    GROW(s->near, cap);
    s->cap = cap;
    return 0;
}

void tg_body_derive(tg_bodies *B, int b)
{
    tg_vec3 I = B->inertia[b];
    B->inv_mass[b] = 1.0 / B->mass[b];
    B->inv_inertia[b] = v3(1.0 / I.x, 1.0 / I.y, 1.0 / I.z);
}

/* One half kick of body b by its force, torque and gravity. */
static inline void kick(tg_bodies *B, int b, tg_vec3 g, double h)
{
    B->vel[b] = v3_axpy(B->vel[b], h, v3_axpy(g, B->inv_mass[b], B->force[b]));
    B->angmom[b] = v3_axpy(B->angmom[b], h, B->torque[b]);
}

/* The free rotation of body b over h (rotation.h). */
static inline __attribute__((always_inline)) void rotate(tg_bodies *B, int b, double h)
{
    tg_vec3 L = B->angmom[b];
    if (L.x == 0.0 && L.y == 0.0 && L.z == 0.0)
        return;
    const tg_vec3 I = B->inertia[b];
    int ok = 1;
    B->q[b] = v3_equal3(I)
                  ? tg_rotate_top(B->q[b], L, B->inv_inertia[b].x, h, 0, &ok)
                  : tg_rotate_nosquish(B->q[b], L, B->inv_inertia[b], h, 0, &ok);
}

/* The world-frame angular velocity of body b, with its rotation matrix m
 * (advance.h computes it alike in its lanes). */
static inline tg_vec3 omega(const tg_bodies *B, int b, tg_mat3 m)
{
    tg_vec3 L = B->angmom[b], I = B->inertia[b], iI = B->inv_inertia[b];
    if (v3_equal3(I))
        return v3_scale(L, iI.x);
    tg_vec3 Lb = mat3_tmul(m, L);
    return mat3_mul(m, v3(Lb.x * iI.x, Lb.y * iI.y, Lb.z * iI.z));
}

tg_vec3 tg_body_omega(const tg_bodies *B, int b)
{
    return omega(B, b, quat_mat3(B->q[b]));
}

/* The packed values of sphere s at the centre of its body (position X,
 * velocity V, spin w); 1 if it has moved more than half the skin since the
 * last rebuild (lim2 = (skin/2)^2). restrict: the callers' loops store
 * nothing else through these. */
static inline __attribute__((always_inline)) int put_centred(tg_sphkin *restrict K,
                                                             const double *restrict X0,
                                                             const double *restrict Y0,
                                                             const double *restrict Z0, int s,
                                                             tg_vec3 X, tg_vec3 V, tg_vec3 w,
                                                             double lim2)
{
    K[s] = (tg_sphkin){X.x, X.y, X.z, V.x, V.y, V.z, w.x, w.y, w.z};
    const double dx = X.x - X0[s], dy = X.y - Y0[s], dz = X.z - Z0[s];
    return dx * dx + dy * dy + dz * dz > lim2;
}

/* The spheres of body b from its state, given its rotation matrix m and
 * angular velocity w (place computes them; the lanes compute them alike,
 * advance.h); a body that is one sphere at its centre needs neither.
 * Returns 1 if one of them has moved more than half the skin since the last
 * neighbour rebuild (lim2 = (skin/2)^2): the list must be rebuilt. */
static inline __attribute__((always_inline)) int place_with(const tg_rigid *r, int b, tg_mat3 m,
                                                            tg_vec3 w, double lim2)
{
    const tg_bodies *B = r->b;
    tg_spheres *S = r->s;
    const tg_shape *sh = r->shapes[B->shape[b]];
    tg_vec3 X = B->pos[b], V = B->vel[b];
    const int32_t *sph = B->sph_of + B->first[b];
    int moved = 0;
    if (tg_shape_centred(sh)) /* the same values as below, without the rotation matrix */
        return put_centred(S->kin, S->x0, S->y0, S->z0, sph[0], X, V,
                           v3_scale(B->angmom[b], B->inv_inertia[b].x), lim2);
    for (int k = 0; k < sh->n; k++) {
        int s = sph[k];
        const tg_sphkin K = tg_body_sphere_kin(X, V, w, tg_body_sphere_offset(sh, m, k));
        S->kin[s] = K;
        double dx = K.x - S->x0[s], dy = K.y - S->y0[s], dz = K.z - S->z0[s];
        moved |= dx * dx + dy * dy + dz * dz > lim2;
    }
    return moved;
}

/* Positions and velocities of body b's spheres from the body's state alone
 * (place_with: a sphere at its body's centre takes neither m nor w). */
static inline __attribute__((always_inline)) int place(const tg_rigid *r, int b, double lim2)
{
    const tg_mat3 m = quat_mat3(r->b->q[b]);
    return place_with(r, b, m, omega(r->b, b, m), lim2);
}

void tg_body_place_spheres(const tg_rigid *r)
{
    TG_FOR(r->b->n, b, place(r, b, 0.0););
}

void tg_body_place_list(const tg_rigid *r, const int32_t *list, int n)
{
    TG_FOR(n, k, place(r, list[k], 0.0););
}

/* The calling thread of its team: its bodies [*lo, *hi) of n, those of its range of the
 * force pass where the split is for this team (p->bcut), so that it steps
 * the bodies whose records it has just summed, while they are in its cache
 * (the sphere bed at 2 threads: 1.05e7 sphere-steps/s with equal shares of
 * bodies, 1.16e7 so, 8.4e6 with chunks handed out as threads came free;
 * docs/performance.md); bodies added since the split was made (past
 * p->nb) go to the last thread. No body's result depends on which thread
 * steps it. */
static void thread_bodies(const tg_body_par *p, int n, int *lo, int *hi)
{
    int u = 0, nu = 1;
#ifdef _OPENMP
    u = omp_get_thread_num();
    nu = omp_get_num_threads();
#endif
    const int mine = p->bcut && p->nt == nu && p->nb <= n;
    int a = mine ? p->bcut[u] : (int)((long)n * u / nu);
    int e = u + 1 == nu ? n : mine ? p->bcut[u + 1] : (int)((long)n * (u + 1) / nu);
    *lo = a < n ? a : n;
    *hi = e < n ? e : n;
}

/* Bodies [lo, hi) (at most TG_ADV_CHUNK) through the first half of a step:
 * kick, drift and rotation in vector lanes (advance.h), stored here; the
 * bodies the lanes left (ok = 0) the scalar way; then their spheres placed,
 * a lane's from the rotation matrix and spin that the lanes computed too
 * (one body at a time, they were 4% of the cluster bed's step).
 * tau (p->tau: every body one sphere at its centre, a constant in each
 * caller): a lane's sphere is placed from the lanes' values with no shape
 * to look up, the same values as place's (the storing and placing loop was
 * half of the sphere bed's first pass, most of it the look-up and the
 * pointers reloaded past each store of a sphere: docs/performance.md). */
static inline __attribute__((always_inline)) int advance_chunk(const tg_rigid *r,
                                                               const tg_body_par *p, int lo,
                                                               int hi, double dt, tg_vec3 g,
                                                               double lim2, int *scalar,
                                                               const int tau)
{
    tg_bodies *B = r->b;
    tg_adv a;
    if (!p->lanes)
        memset(a.ok, 0, sizeof a.ok);
    else
        TG_SIMD_CALL(p->simd, tg_advance, B, p->gravity, tau, lo, hi, dt, &a);
    tg_sphkin *restrict K = r->s->kin;
    const double *restrict X0 = r->s->x0, *restrict Y0 = r->s->y0, *restrict Z0 = r->s->z0;
    const int32_t *restrict first = B->first, *restrict sph_of = B->sph_of;
    const tg_vec3 *restrict iI = B->inv_inertia;
    int moved = 0;
    const uint8_t *restrict ghost = B->ghost;
    for (int b = lo; b < hi; b++) {
        const int k = b - lo;
        if (ghost[b]) /* its owner steps it and sends its state (step/ranks.c) */
            continue;
        if (a.ok[k]) {
            B->vel[b] = v3(a.v[0][k], a.v[1][k], a.v[2][k]);
            B->angmom[b] = v3(a.l[0][k], a.l[1][k], a.l[2][k]);
            B->pos[b] = v3(a.x[0][k], a.x[1][k], a.x[2][k]);
            B->q[b] = (tg_quat){a.q[0][k], a.q[1][k], a.q[2][k], a.q[3][k]};
            if (tau) {
                const double ii = iI[b].x;
                moved |= put_centred(K, X0, Y0, Z0, sph_of[first[b]],
                                     v3(a.x[0][k], a.x[1][k], a.x[2][k]),
                                     v3(a.v[0][k], a.v[1][k], a.v[2][k]),
                                     v3(a.l[0][k] * ii, a.l[1][k] * ii, a.l[2][k] * ii), lim2);
                continue;
            }
            const tg_mat3 m = {a.m[0][k], a.m[1][k], a.m[2][k], a.m[3][k], a.m[4][k],
                               a.m[5][k], a.m[6][k], a.m[7][k], a.m[8][k]};
            moved |= place_with(r, b, m, v3(a.w[0][k], a.w[1][k], a.w[2][k]), lim2);
            continue;
        } else if (B->mass[b] > 0.0) { /* else removed: dropped at the coming rebuild */
            ++*scalar;
            kick(B, b, g, 0.5 * dt);
            B->pos[b] = v3_axpy(B->pos[b], dt, B->vel[b]);
            rotate(B, b, dt);
        }
        moved |= place(r, b, lim2);
    }
    return moved;
}

int tg_body_advance(const tg_rigid *r, const tg_body_par *p, double dt, long *scalar)
{
    const tg_vec3 g = v3(p->gravity[0], p->gravity[1], p->gravity[2]);
    const double lim2 = 0.25 * p->skin * p->skin;
    const int n = r->b->n;
    int moved = 0, nscalar = 0;
    TG_PRAGMA(omp parallel if (n > TG_OMP_MIN) reduction(| : moved) reduction(+ : nscalar))
    {
        int lo, hi;
        thread_bodies(p, n, &lo, &hi);
        for (int c = lo; c < hi; c += TG_ADV_CHUNK) {
            const int e = c + TG_ADV_CHUNK < hi ? c + TG_ADV_CHUNK : hi;
            moved |= p->tau ? advance_chunk(r, p, c, e, dt, g, lim2, &nscalar, 1)
                            : advance_chunk(r, p, c, e, dt, g, lim2, &nscalar, 0);
        }
    }
    *scalar += nscalar;
    return moved;
}

int tg_body_kick(tg_bodies *B, const tg_body_par *p, double h)
{
    const tg_vec3 g = v3(p->gravity[0], p->gravity[1], p->gravity[2]);
    const int n = B->n;
    int bad = n;
    TG_PRAGMA(omp parallel if (n > TG_OMP_MIN) reduction(min : bad))
    {
        int lo, hi;
        thread_bodies(p, n, &lo, &hi);
        for (int b = lo; b < hi; b++) {
            if (!(B->mass[b] > 0.0) || B->ghost[b]) /* removed, or another's */
                continue;
            kick(B, b, g, h);
            const double s = B->pos[b].x + B->pos[b].y + B->pos[b].z + B->vel[b].x +
                             B->vel[b].y + B->vel[b].z + B->angmom[b].x + B->angmom[b].y +
                             B->angmom[b].z;
            if (!isfinite(s) && b < bad)
                bad = b;
        }
    }
    return bad;
}

/* Puts the bodies in the order in which their spheres first appear in the
 * sphere arrays (grid.c has laid the spheres out body by body, bodies by
 * cell), so that the per-body passes walk the sphere arrays in order. bmap
 * (n + 1 entries) gets old
 * index -> new, perm (n) new -> old; scratch holds n of the widest field.
 * The order is a function of the state alone (deterministic). first[] and
 * sph_of[] must be recomputed after (tg_body_map_spheres). */
void tg_body_reorder(tg_bodies *B, tg_spheres *S, int32_t *bmap, int32_t *perm, void *scratch)
{
    const int n = B->n;
    for (int b = 0; b < n; b++)
        bmap[b] = -1;
    int m = 0;
    for (int s = 0; s < S->n; s++) {
        int b = S->body[s];
        if (bmap[b] < 0) {
            bmap[b] = m;
            perm[m++] = b;
        }
    }
    for (int b = 0; b < n; b++) /* a body without spheres keeps its place at the end */
        if (bmap[b] < 0) {
            bmap[b] = m;
            perm[m++] = b;
        }
#define PERMUTE(a)                                                                            \
    do {                                                                                      \
        __typeof__(B->a[0]) *t_ = scratch;                                                    \
        TG_FOR(n, k, t_[k] = B->a[perm[k]];);                                                 \
        memcpy(B->a, t_, (size_t)n * sizeof *t_);                                             \
    } while (0)
    PERMUTE(id); PERMUTE(shape); PERMUTE(mat); PERMUTE(mass); PERMUTE(inertia);
    PERMUTE(inv_mass); PERMUTE(inv_inertia); PERMUTE(pos);
    PERMUTE(vel); PERMUTE(q); PERMUTE(angmom); PERMUTE(force); PERMUTE(torque);
    PERMUTE(ghost);
#undef PERMUTE
    TG_FOR(S->n, s, S->body[s] = bmap[S->body[s]];);
}

/* Recomputes first[] and sph_of[] from the spheres' (body, local) tags. */
int tg_body_map_spheres(const tg_rigid *r)
{
    tg_bodies *B = r->b;
    int total = 0;
    for (int b = 0; b < B->n; b++) {
        B->first[b] = total;
        total += r->shapes[B->shape[b]]->n;
    }
    if (total > B->sph_cap) {
        int cap = B->sph_cap ? B->sph_cap : 256;
        while (cap < total)
            cap *= 2;
        GROW(B->sph_of, cap);
        B->sph_cap = cap;
    }
    const tg_spheres *S = r->s;
    TG_FOR(S->n, s, B->sph_of[B->first[S->body[s]] + S->local[s]] = s;);
    return 0;
}

int tg_body_map_last(const tg_rigid *r, int s0)
{
    tg_bodies *B = r->b;
    const int b = B->n - 1, n = r->shapes[B->shape[b]]->n;
    const int off = b > 0 ? B->first[b - 1] + r->shapes[B->shape[b - 1]]->n : 0;
    if (off + n > B->sph_cap) {
        int cap = B->sph_cap ? B->sph_cap : 256;
        while (cap < off + n)
            cap *= 2;
        GROW(B->sph_of, cap);
        B->sph_cap = cap;
    }
    B->first[b] = off;
    for (int k = 0; k < n; k++)
        B->sph_of[off + k] = s0 + k;
    return 0;
}

/* Removes bodies marked by mass <= 0 (their spheres are already gone),
 * keeping the others in order. bmap gets old index -> new index or -1. */
int tg_body_compact(tg_bodies *B, tg_spheres *S, int32_t *bmap)
{
    int m = 0;
    for (int b = 0; b < B->n; b++) {
        if (B->mass[b] <= 0.0) {
            bmap[b] = -1;
            continue;
        }
        bmap[b] = m;
        if (m != b) {
            B->id[m] = B->id[b]; B->shape[m] = B->shape[b]; B->mat[m] = B->mat[b];
            B->mass[m] = B->mass[b]; B->inertia[m] = B->inertia[b];
            B->inv_mass[m] = B->inv_mass[b]; B->inv_inertia[m] = B->inv_inertia[b]; B->pos[m] = B->pos[b];
            B->vel[m] = B->vel[b]; B->q[m] = B->q[b]; B->angmom[m] = B->angmom[b];
            B->force[m] = B->force[b]; B->torque[m] = B->torque[b]; B->ghost[m] = B->ghost[b];
        }
        m++;
    }
    if (m == B->n)
        return 0;
    B->n = m;
    for (int s = 0; s < S->n; s++)
        S->body[s] = bmap[S->body[s]];
    return 0;
}
