/* pairs.h: the pair pass, the hot loop of a step (SPEC §1.2 for every pair of
 * the Verlet list), and the force law of the wall contacts in the same
 * lanes. Both are written once here and compiled by pairs_base.c,
 * pairs_x86v3.c and pairs_x86v4.c at three instruction-set levels;
 * contact.c picks the widest the processor has (sim->simd).
 */
#ifndef TG_PAIRS_H
#define TG_PAIRS_H

#include "state.h"
#include "physics/law.h"
#include <stddef.h>

/* The pairs [lo, hi) of list P (sim->p, or sim->q for its late contacts:
 * tg_late), their records written at rec + 3 (p - off) and
 * rpt + 3 (p - off): one flat pass without branches, so that the compiler
 * vectorises it. Pairs apart go through the same arithmetic with zero
 * overlap and their results are masked. Every operation is an IEEE add,
 * multiply, divide or square root (no contraction into FMA: the build sets
 * -ffp-contract=off), so the vector lanes give bitwise the scalar result. */
static inline __attribute__((always_inline)) void tg_pair_range(tg_sim *sim, tg_pairs *P,
                                                                int lo, int hi,
                                                                double *rec_out, double *rpt_out,
                                                                int off,
                                                                const tg_pairconst *pc1,
                                                                const double *u1, const int tau,
                                                                int *contacts_out,
                                                                double *maxov_out)
{
    const tg_spheres *S = &sim->s;
    const double dt = sim->par.dt;
    const int no_pull = sim->par.no_pull;
    /* local restrict pointers: nothing aliases */
    /* the packed values as one array of doubles: written K[9 i + c], the
     * vectoriser gathers them (as fields of a struct it loads lane by lane) */
    const double *restrict K = (const double *)S->kin;
    const double *restrict RAD = S->rad, *restrict MASS = S->mass;
    const int32_t *restrict MAT = S->mat, *restrict PI = P->i, *restrict PJ = P->j;
    double *restrict XI = P->xi, *restrict REC = rec_out, *restrict RPT = rpt_out;
    uint8_t *restrict TOUCH = P->touch;
    const tg_pairconst *restrict pcs = &sim->pc[0][0];
    int contacts = 0;
    double maxov = 0.0;
    /* copies: the loop's stores cannot be proven not to alias u1 */
    const double uR = u1 ? u1[0] : 0.0, uRstar = u1 ? u1[2] : 0.0, umstar = u1 ? u1[3] : 0.0;
    TG_PRAGMA(omp simd reduction(+ : contacts) reduction(max : maxov))
    for (int p = lo; p < hi; p++) {
        int i = PI[p], j = PJ[p];
        const int i9 = 9 * i, j9 = 9 * j;
#define ki(c) K[i9 + (c)]
#define kj(c) K[j9 + (c)]
        double dx = kj(0) - ki(0), dy = kj(1) - ki(1), dz = kj(2) - ki(2);
        /* u1: every sphere of one radius and mass, u1 = (R, M, R*, m*) */
        double ri = u1 ? uR : RAD[i], rj = u1 ? uR : RAD[j], rs = ri + rj;
        double d2 = dx * dx + dy * dy + dz * dz;
        int touch = d2 < rs * rs;
        double d = sqrt(touch ? d2 : rs * rs);
        double delta = touch ? rs - d : 0.0;
        double inv_d = 1.0 / d;
        tg_vec3 n = v3(dx * inv_d, dy * inv_d, dz * inv_d);
        double ai = ri - 0.5 * delta, aj = rj - 0.5 * delta;
        /* contact-point velocity of i relative to j:
         * v_i + w_i x (a_i n) - v_j - w_j x (-a_j n) = dv + (a_i w_i + a_j w_j) x n */
        tg_vec3 W = v3(ai * ki(6) + aj * kj(6), ai * ki(7) + aj * kj(7), ai * ki(8) + aj * kj(8));
        tg_vec3 dv = v3(ki(3) - kj(3), ki(4) - kj(4), ki(5) - kj(5));
        tg_vec3 vrel = v3_add(dv, v3_cross(W, n));
        double Rstar = u1 ? uRstar : ri * rj / rs;
        double mstar = u1 ? umstar : MASS[i] * MASS[j] / (MASS[i] + MASS[j]);
        /* pc1: all spheres of one material, the same constants in every lane */
        const tg_pairconst *pc = pc1 ? pc1 : &pcs[MAT[i] * TG_MAX_MAT + MAT[j]];
        double *hist = XI + 3 * (size_t)p;
        double fn;
        tg_vec3 f = tg_hertz_mindlin(n, delta, vrel, Rstar, mstar, pc, hist, dt, no_pull, &fn);
        /* apart: the contact and its history end, and the record holds
         * zeros, so that the sums add it without a branch */
        hist[0] = touch ? hist[0] : 0.0;
        hist[1] = touch ? hist[1] : 0.0;
        hist[2] = touch ? hist[2] : 0.0;
        f = v3(touch ? f.x : 0.0, touch ? f.y : 0.0, touch ? f.z : 0.0);
        /* the contact point, x_i + (r_i - delta/2) n (= x_j - (r_j - delta/2) n):
         * the torque of the contact on either body about its centre of mass X
         * is (c - X) x (its force). Masked too: n is not finite when a
         * position is not, and a non-finite sphere must not spread into its
         * neighbours before the health check names it. */
        /* tau (sim->tau: every body one sphere at its centre, all of one
         * radius): instead of c, the torque about either sphere's centre,
         * (a_i n) x f = (-a_j n) x (-f) with a_i = a_j */
        tg_vec3 c = tau ? v3_scale(v3_cross(n, f), ai)
                        : v3(ki(0) + ai * n.x, ki(1) + ai * n.y, ki(2) + ai * n.z);
#undef ki
#undef kj
        c = v3(touch ? c.x : 0.0, touch ? c.y : 0.0, touch ? c.z : 0.0);
        double *rec = REC + 3 * (size_t)(p - off), *rpt = RPT + 3 * (size_t)(p - off);
        rec[0] = f.x; rec[1] = f.y; rec[2] = f.z;
        rpt[0] = c.x; rpt[1] = c.y; rpt[2] = c.z;
        TOUCH[p] = (uint8_t)touch;
        contacts += touch;
        /* u1: max(delta / R) = max(delta) / R, rounded alike (the divide is
         * monotone), so the divide is done once after the loop */
        double ov = u1 ? delta : delta / (ri < rj ? ri : rj);
        maxov = ov > maxov ? ov : maxov;
    }
    *contacts_out = contacts;
    *maxov_out = u1 ? maxov / uR : maxov;
}

/* One level's entry point: pc1 != NULL when every sphere is of one material,
 * u1 != NULL when every sphere has one radius and one (cluster) mass: these
 * common cases are compiled apart, so that their constants are taken once
 * instead of gathered per pair. They compute the same bits as the general
 * case (the same operations on the same values). tau (with u1 only): the
 * records' second group is the torque (tg_pair_range). */
#define TG_PAIR_LEVEL(name)                                                                   \
    void name(tg_sim *sim, tg_pairs *P, int lo, int hi, double *rec, double *rpt, int off,    \
              const tg_pairconst *pc1, const double *u1, int tau, int *contacts,              \
              double *maxov)                                                                  \
    {                                                                                         \
        if (pc1 && u1 && tau)                                                                 \
            tg_pair_range(sim, P, lo, hi, rec, rpt, off, pc1, u1, 1, contacts, maxov);        \
        else if (u1 && tau)                                                                   \
            tg_pair_range(sim, P, lo, hi, rec, rpt, off, NULL, u1, 1, contacts, maxov);       \
        else if (pc1 && u1)                                                                   \
            tg_pair_range(sim, P, lo, hi, rec, rpt, off, pc1, u1, 0, contacts, maxov);        \
        else if (pc1)                                                                         \
            tg_pair_range(sim, P, lo, hi, rec, rpt, off, pc1, NULL, 0, contacts, maxov);      \
        else if (u1)                                                                          \
            tg_pair_range(sim, P, lo, hi, rec, rpt, off, NULL, u1, 0, contacts, maxov);       \
        else                                                                                  \
            tg_pair_range(sim, P, lo, hi, rec, rpt, off, NULL, NULL, 0, contacts, maxov);     \
    }

/* The pairs [lo, hi) of the list's part apart at the rebuild (sim->q,
 * tg_late): out[p - lo] = 1 where the pair touches now, by the pair pass's
 * own test on the same values, so that the two agree to the bit. Returns
 * the number that do. Without branches, in lanes. */
static inline __attribute__((always_inline)) int tg_apart_range(const tg_sim *sim, int lo,
                                                                int hi, const double *u1,
                                                                uint8_t *out)
{
    const double *restrict K = (const double *)sim->s.kin;
    const double *restrict RAD = sim->s.rad;
    const int32_t *restrict PI = sim->q.i, *restrict PJ = sim->q.j;
    uint8_t *restrict OUT = out;
    const double uR = u1 ? u1[0] : 0.0;
    int hits = 0;
    TG_PRAGMA(omp simd reduction(+ : hits))
    for (int p = lo; p < hi; p++) {
        const int i = PI[p], j = PJ[p], i9 = 9 * i, j9 = 9 * j;
        double dx = K[j9] - K[i9], dy = K[j9 + 1] - K[i9 + 1], dz = K[j9 + 2] - K[i9 + 2];
        double ri = u1 ? uR : RAD[i], rj = u1 ? uR : RAD[j], rs = ri + rj;
        double d2 = dx * dx + dy * dy + dz * dz;
        int h = d2 < rs * rs;
        OUT[p - lo] = (uint8_t)h;
        hits += h;
    }
    return hits;
}

#define TG_APART_LEVEL(name)                                                                  \
    int name(const tg_sim *sim, int lo, int hi, const double *u1, uint8_t *out)               \
    {                                                                                         \
        return u1 ? tg_apart_range(sim, lo, hi, u1, out)                                      \
                  : tg_apart_range(sim, lo, hi, NULL, out);                                   \
    }

/* Wall contacts, gathered by contact.c (walls_range: the geometry and the
 * history's matching stay scalar, one sphere at a time), then their force
 * law in lanes: one contact at a time, its chain of square roots and
 * divides kept the scalar wall pass at 80-180 ns per near-wall sphere, a
 * tenth of the cluster bed's step. In: the unit normal n from the sphere
 * to the wall, the overlap, the contact point's velocity v, the sphere's
 * radius R and (cluster) mass m, a = R - delta/2 (the lever arm), the
 * material pair (index into sim->pc), the spring xi (3 per contact,
 * updated). Out: the force f on the sphere and its torque about the
 * sphere's centre, (n x f) a. The same operations as the scalar way. */
#define TG_WLANES 128
typedef struct tg_wlanes {
    double n[3][TG_WLANES], delta[TG_WLANES], v[3][TG_WLANES], R[TG_WLANES], m[TG_WLANES],
        a[TG_WLANES], xi[3 * TG_WLANES], f[3][TG_WLANES], t[3][TG_WLANES];
    int32_t pc[TG_WLANES];
} tg_wlanes;

static inline __attribute__((always_inline)) void tg_wall_lanes(const tg_sim *sim, tg_wlanes *w,
                                                                int n)
{
    const tg_pairconst *restrict pcs = &sim->pc[0][0];
    const double dt = sim->par.dt;
    const int no_pull = sim->par.no_pull;
    tg_wlanes *restrict o = w;
    TG_PRAGMA(omp simd)
    for (int k = 0; k < n; k++) {
        const tg_vec3 nn = v3(o->n[0][k], o->n[1][k], o->n[2][k]);
        double fn;
        const tg_vec3 f = tg_hertz_mindlin(nn, o->delta[k], v3(o->v[0][k], o->v[1][k], o->v[2][k]),
                                           o->R[k], o->m[k], &pcs[o->pc[k]], o->xi + 3 * k, dt,
                                           no_pull, &fn);
        const tg_vec3 t = v3_scale(v3_cross(nn, f), o->a[k]);
        o->f[0][k] = f.x; o->f[1][k] = f.y; o->f[2][k] = f.z;
        o->t[0][k] = t.x; o->t[1][k] = t.y; o->t[2][k] = t.z;
    }
}

#define TG_WALL_LEVEL(name)                                                                   \
    void name(const tg_sim *sim, tg_wlanes *w, int n) { tg_wall_lanes(sim, w, n); }

void tg_walls_base(const tg_sim *sim, tg_wlanes *w, int n);
void tg_walls_x86v3(const tg_sim *sim, tg_wlanes *w, int n);
void tg_walls_x86v4(const tg_sim *sim, tg_wlanes *w, int n);

void tg_pairs_base(tg_sim *sim, tg_pairs *P, int lo, int hi, double *rec, double *rpt, int off,
                   const tg_pairconst *pc1, const double *u1, int tau, int *contacts,
                   double *maxov);
void tg_pairs_x86v3(tg_sim *sim, tg_pairs *P, int lo, int hi, double *rec, double *rpt, int off,
                    const tg_pairconst *pc1, const double *u1, int tau, int *contacts,
                    double *maxov);
void tg_pairs_x86v4(tg_sim *sim, tg_pairs *P, int lo, int hi, double *rec, double *rpt, int off,
                    const tg_pairconst *pc1, const double *u1, int tau, int *contacts,
                    double *maxov);
int tg_apart_base(const tg_sim *sim, int lo, int hi, const double *u1, uint8_t *out);
int tg_apart_x86v3(const tg_sim *sim, int lo, int hi, const double *u1, uint8_t *out);
int tg_apart_x86v4(const tg_sim *sim, int lo, int hi, const double *u1, uint8_t *out);

#endif
