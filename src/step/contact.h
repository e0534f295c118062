/* contact.h: the force pass (contact.c): the pair pass in blocks, the late
 * contacts, the wall contacts, and how each body sums its records. */
#ifndef TG_CONTACT_H
#define TG_CONTACT_H

#include "state.h"

int tg_contact_prepare(tg_sim *sim); /* after a rebuild or a checkpoint load; -1: out of memory */
void tg_contact_pairs(tg_sim *sim);   /* the pair pass alone (the benchmark times it) */
/* 1 if the schedule was made for another thread count than the force pass
 * would use now: tg_contact_prepare again before tg_contact_forces */
int tg_contact_stale(const tg_sim *sim);
/* All contact forces of the current state, summed onto the bodies (their
 * force and torque). Returns 0, or TG_CONTACT_OOM if the late contacts
 * (space/late.h) found no memory. */
#define TG_CONTACT_OOM (-2)
int tg_contact_forces(tg_sim *sim);
int tg_simd_level(void); /* the widest instruction set the processor has: 0, 3 or 4 */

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
static inline const double *tg_contact_late_rec(const tg_late *L, int q, const double **pt)
{
    const tg_latelist *l = &L->cur[TG_LATE_LIST(L, q)];
    const size_t e = 3 * (size_t)TG_LATE_ENTRY(L, q);
    *pt = l->rpt + e;
    return l->rec + e;
}

/* Adds sphere s's late contacts (tg_late) as tg_spheres_force adds its
 * records: those in which it is the owner, then the partner, in pair order. */
static inline void tg_contact_late_force(const tg_sim *sim, int s, tg_vec3 X, int tau, tg_vec3 *f,
                                 tg_vec3 *t)
{
    const tg_pairs *Q = &sim->q;
    const tg_late *L = &sim->late;
    const double *rec, *pt;
    for (int q = Q->start[s]; q < Q->start[s + 1]; q++)
        if (L->hit[q]) {
            rec = tg_contact_late_rec(L, q, &pt);
            tg_add_record(v3(rec[0], rec[1], rec[2]), pt, X, tau, f, t);
        }
    for (int r = Q->rstart[s]; r < Q->rstart[s + 1]; r++)
        if (L->hit[Q->rlist[r]]) {
            rec = tg_contact_late_rec(L, Q->rlist[r], &pt);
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
            tg_contact_late_force(sim, s, X, tau, &f, &t);
    *F = f;
    *T = t;
}

#endif
