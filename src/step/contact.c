/* contact.c: contact forces of all sphere pairs and sphere–wall contacts.
 *
 * Sums stay deterministic at any thread count: every pair writes its force
 * and contact point into its own record (pairs.h), every sphere near a wall
 * its wall contacts into one (wallpass.c, before), every late contact of the
 * list's part apart into its entry of a late list (late_one; space/late.h,
 * tg_late); then each body adds its spheres' records as owner, then as
 * partner (each in list order), then their wall records, then their late
 * ones (tg_spheres_force, in sum_bodies). The walls are a pass of
 * their own before this one (wallpass.c, called by the step); the pairs,
 * late contacts and sums run block by block in one pass (blocks, below). No value is written by two threads (but a
 * late contact's flag, which two may set alike) and no sum depends on the
 * schedule.
 */
#include "contact.h"
#include "pairs.h"
#include "ranks.h"
#include "physics/shape.h"
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#else
static int omp_get_num_threads(void) { return 1; }
static int omp_get_thread_num(void) { return 0; }
#endif

int tg_simd_level(void)
{
    int level = 0;
#ifdef TG_SIMD_LEVELS
    __builtin_cpu_init();
    level = __builtin_cpu_supports("x86-64-v4") ? 4 : __builtin_cpu_supports("x86-64-v3") ? 3 : 0;
#endif
    return level;
}

/* The pair pass (pairs.h) in pieces of PF_CHUNK pairs, each after a prefetch of the
 * packed values of the spheres K->ahead past its owners. A pair's partner
 * can lie that far ahead of its owner in the rebuild's order (the spheres
 * of about a cell layer), and the owners' stream reaches those lines only
 * later: the kernel waited for them even at 24,000 spheres (bed-spheres
 * 20 -> 14 ns per pair with the prefetch, the 400k bed 31 -> 18). */
#define PF_CHUNK 512
static void pair_chunk_pf(tg_sim *sim, int lo, int hi, double *rec, double *rpt, int off,
                          const tg_pairconst *pc1, const double *u1, int *contacts, double *maxov)
{
    const int32_t *PI = sim->p.i;
    const int ns = sim->s.n, ahead = sim->sched.ahead;
    const char *K = (const char *)sim->s.kin;
    *contacts = 0;
    *maxov = 0.0;
    for (int a = lo; a < hi; a += PF_CHUNK) {
        int b = a + PF_CHUNK < hi ? a + PF_CHUNK : hi;
        int s0 = PI[a] + ahead, s1 = PI[b - 1] + ahead;
        s1 = s1 < ns ? s1 : ns - 1;
        for (size_t q = (size_t)s0 * sizeof(tg_sphkin); s0 <= s1 && q <= (size_t)s1 * sizeof(tg_sphkin);
             q += 64)
            __builtin_prefetch(K + q);
        int c;
        double m;
        TG_SIMD_CALL(sim->simd, tg_pairs, sim, &sim->p, a, b, rec, rpt, off, pc1, u1, sim->tau, &c, &m);
        *contacts += c;
        *maxov = m > *maxov ? m : *maxov;
    }
}

/* The threads that the force pass will use. */
static int pass_threads(const tg_sim *sim)
{
    int nt = 1;
#ifdef _OPENMP
    if (sim->p.n > TG_OMP_MIN || sim->b.n > TG_OMP_MIN)
        nt = omp_get_max_threads() < TG_MAX_THREADS ? omp_get_max_threads() : TG_MAX_THREADS;
#else
    (void)sim;
#endif
    return nt;
}

/* The ranges' cuts (tg_sched): each range as many blocks as its thread gets
 * through in the time the others get through theirs (their pace), evenly
 * before any pass is measured (or with cuts = TG_CUTS_EVEN), at random with
 * TG_CUTS_JITTER. Where the records are in rings, every range but the last
 * is at least 2 span blocks long: a deferred body of range t + 1 reads up to
 * span - 1 blocks at the end of range t, which must lie in its ring, past
 * its head of span blocks (schedule made nblk >= 2 span nt then). The last
 * range, which no range follows, needs one block (its records are in its
 * head or its ring, as in any range). */
static void set_cuts(tg_sim *sim)
{
    tg_sched *K = &sim->sched;
    const int nt = K->nt, nblk = K->nblk;
    const int one = nblk >= nt ? 1 : 0, minlen = K->ring ? 2 * K->span : one;
    tg_pace_cut(sim->cuts, sim->step, &K->pace, nt, nblk, minlen, one, K->cut);
    /* the body whose spheres' pairs begin at each cut (spheres are in body
     * order, and their pairs in sphere order) */
    const tg_pairs *P = &sim->p;
    const int ns = sim->s.n;
    const int have = P->start && P->ns == ns && K->np > 0;
    for (int t = 0; t <= nt; t++) {
        const int s = t == nt ? ns
                      : have  ? tg_first_at_least(P->start, ns, K->cut[t] * K->bs)
                              : (int)((long)ns * t / nt);
        K->bcut[t] = t == 0 ? 0 : s < ns ? sim->s.body[s] : sim->b.n;
    }
}

/* After a pass: each thread's pace from its seconds in its range (busy),
 * then the cuts for the next pass. */
static void balance_cuts(tg_sim *sim)
{
    tg_sched *K = &sim->sched;
    for (int u = 0; u < K->nt; u++)
        tg_pace_note(&K->pace, K->nt, u, K->busy[u], K->cut[u + 1] - K->cut[u]);
    set_cuts(sim);
}

/* For every body, the range of pair records it reads (its spheres' own
 * pairs and those in which they are the partner) and the blocks where its
 * spheres' wall contacts are computed; bodies are bucketed by the block
 * that holds the last of these. */
static int schedule(tg_sim *sim)
{
    const tg_spheres *S = &sim->s;
    const tg_pairs *P = &sim->p;
    tg_sched *K = &sim->sched;
    const int nb = sim->b.n, np = P->n, ns = S->n;
    /* blocks of at most TG_BLOCK (sim->block) pairs, all of one size, as many as a
     * multiple of the pass's threads, so that their shares of pairs are
     * equal (with blocks of exactly TG_BLOCK, the quick case's 6,800 pairs
     * fell into 4 blocks: 4,096 pairs for one of 2 threads, 2,704 for the
     * other). More, smaller blocks than that cost: 24 blocks of 283 pairs
     * made the quick case's discharge 8% slower at 1 thread. */
    const int nt = pass_threads(sim), bmax = sim->block;
    int nblk = np > 0 ? (np + bmax - 1) / bmax : 1;
    if (np > 0)
        nblk = (nblk + nt - 1) / nt * nt;
    const int bs = np > 0 ? (np + nblk - 1) / nblk : bmax;
    const size_t sz = sizeof(int32_t);
    if (tg_grow((void **)&K->plo, &K->cap_b, (size_t)nb + 1, sz) ||
        tg_grow((void **)&K->order, &K->cap_o, (size_t)nb + 1, sz) ||
        tg_grow((void **)&K->defer, &K->cap_d, (size_t)nb + 1, sz) ||
        tg_grow((void **)&K->bstart, &K->cap_k, (size_t)nblk + 1, sz) ||
        tg_grow((void **)&K->sfirst, &K->cap_f, (size_t)nblk + 1, sz))
        return -1;
    int32_t *phi = K->defer; /* scratch until the buckets are made */
    const tg_bodies *B = &sim->b;
    const int have = P->start && P->ns == ns; /* a list made for these spheres */
    /* and its part apart: each of its pairs is tested in the block of its
     * owner (HOME), so that is also a block its partner's body needs */
    const tg_pairs *Q = &sim->q;
    const int haveq = np > 0 && Q->start && Q->ns == ns && Q->n > 0;
    /* sphere s goes with the block where its own pairs begin (the pairs
     * apart that it owns are tested there), so that block is also one it
     * needs */
#define HOME(s) (have ? (P->start[s] < np ? P->start[s] : np - 1) : 0)
    /* body by body, on every thread (the second waits through whatever is
     * serial in a rebuild): the first and last record of its spheres, and
     * the block of the last (phi < 0 only without pairs: one block) */
    int span = 1;
    TG_FOR_R(nb, b, reduction(max : span),
        const int32_t *sph = B->sph_of + B->first[b];
        const int nsph = sim->shapes[B->shape[b]]->n;
        int blo = -1, bhi = -1;
        for (int k = 0; k < nsph; k++) {
            const int s = sph[k];
            int lo = np > 0 ? HOME(s) : -1, hi = lo;
            if (have) {
                if (P->start[s + 1] > P->start[s])
                    hi = P->start[s + 1] - 1;
                if (P->rstart[s + 1] > P->rstart[s]) { /* ascending */
                    int a = P->rlist[P->rstart[s]], e = P->rlist[P->rstart[s + 1] - 1];
                    lo = a < lo ? a : lo;
                    hi = e > hi ? e : hi;
                }
            }
            if (haveq)
                for (int r = Q->rstart[s]; r < Q->rstart[s + 1]; r++) {
                    const int o = HOME(Q->i[Q->rlist[r]]);
                    lo = o < lo ? o : lo;
                    hi = o > hi ? o : hi;
                }
            if (lo >= 0) {
                blo = blo < 0 || lo < blo ? lo : blo;
                bhi = hi > bhi ? hi : bhi;
            }
        }
        const int kb = bhi < 0 ? 0 : bhi / bs < nblk ? bhi / bs : nblk - 1;
        K->plo[b] = blo;
        phi[b] = kb;
        if (blo >= 0 && kb - blo / bs + 1 > span)
            span = kb - blo / bs + 1;
    );
#undef HOME
    /* block k's spheres are those whose own pairs begin in it, i.e. from the
     * first sphere with HOME >= k bs (HOME is start clamped to np - 1, so
     * past np - 1 that is none) */
    for (int k = 1; k <= nblk; k++) {
        const int v = k * bs;
        const int s = np <= 0                 ? (k == nblk ? ns : 0)
                      : k == nblk || !have || v >= np ? ns
                                                      : tg_first_at_least(P->start, ns, v);
        K->sfirst[k] = s;
    }
    K->sfirst[0] = 0;
    /* the records' rings (tg_sched), where each range has room for a head
     * of span blocks and a ring of as many after it (the deferred bodies of
     * the next range read its last span - 1 blocks from the ring), and
     * where that takes less memory than one array for all */
    int ring = 1;
    while (ring < span * bs && ring < (1 << 30))
        ring *= 2;
    const int per_range = nblk / nt;
    const int rings = np > 0 && per_range >= 2 * span && ring >= span * bs &&
                      (size_t)span * bs + ring < (size_t)per_range * bs;
    const size_t per = rings ? (size_t)span * bs + ring : (size_t)np + 1;
    const size_t need = 3 * per * (rings ? (size_t)nt : 1);
    /* rec and rpt in one block, which a rebuild borrows (tg_sched_borrow) */
    if (tg_grow((void **)&K->rec, &K->cap_rec, 2 * need, sizeof(double)))
        return -1;
    K->rpt = K->rec + need;
    tg_bucket(phi, nb, nblk, K->bstart, K->order); /* body order within a block */
    K->nb = nb;
    K->np = np;
    K->ns = ns;
    K->nblk = nblk;
    K->bs = bs;
    K->nt = nt;
    /* how far ahead of its owner a partner lies, at most (pair_chunk_pf):
     * up to 8,192 spheres (590 KiB of packed values, within L2) */
    int ahead = 64;
    if (have)
        TG_FOR_R(np, p, reduction(max : ahead),
            ahead = P->j[p] - P->i[p] > ahead ? P->j[p] - P->i[p] : ahead;
        );
    K->ahead = ahead < 8192 ? ahead : 8192;
    K->span = span;
    K->head = rings ? span : 0;
    K->ring = rings ? ring : 0;
    K->per = per;
    set_cuts(sim);
    return 0;
}

void *tg_sched_borrow(tg_sim *sim, size_t bytes)
{
    tg_sched *K = &sim->sched;
    const size_t n = bytes / sizeof(double) + 1;
    if (tg_grow((void **)&K->rec, &K->cap_rec, n, sizeof(double)))
        return NULL;
    /* the records' layout is gone: tg_contact_forces aborts until
     * tg_contact_prepare makes it again */
    K->rpt = NULL;
    K->np = -1;
    return K->rec;
}

/* Range t's first block, and the start of its head (ring = 0) or of its
 * ring (ring = 1) in a record array (rec or rpt) of K. */
static int range_first(const tg_sched *K, int t) { return K->cut[t]; }
static double *range_recs(const tg_sched *K, double *a, int t, int ring)
{
    return a + 3 * (K->per * t + (ring ? (size_t)K->head * K->bs : 0));
}

/* Where range t's records are (tg_sched); its deferred bodies read the ring
 * of the range before (ring_of = t - 1), the others its own (ring_of = t). */
static tg_recmap recmap(const tg_sched *K, int t, int ring_of)
{
    if (!K->ring)
        return (tg_recmap){0, (uint32_t)K->np, 0, K->rec, K->rpt, K->rec, K->rpt};
    return (tg_recmap){range_first(K, t) * K->bs, (uint32_t)((size_t)K->head * K->bs),
                       (uint32_t)K->ring - 1, range_recs(K, K->rec, t, 0),
                       range_recs(K, K->rpt, t, 0), range_recs(K, K->rec, ring_of, 1),
                       range_recs(K, K->rpt, ring_of, 1)};
}

/* The pair pass over block k of range t, its records where recmap(t, t)
 * reads them: into the head, or into the ring in one or two pieces. */
static void pair_block(tg_sim *sim, int t, int k, const tg_pairconst *pc1, const double *u1,
                       int *contacts, double *maxov)
{
    const tg_sched *K = &sim->sched;
    const int np = sim->p.n, bs = K->bs;
    const int lo = k * bs < np ? k * bs : np, hi = lo + bs < np ? lo + bs : np;
    *contacts = 0;
    *maxov = 0.0;
    if (hi <= lo)
        return;
    if (!K->ring) {
        pair_chunk_pf(sim, lo, hi, K->rec, K->rpt, 0, pc1, u1, contacts, maxov);
        return;
    }
    const int k0 = range_first(K, t);
    if (k < k0 + K->head) {
        pair_chunk_pf(sim, lo, hi, range_recs(K, K->rec, t, 0), range_recs(K, K->rpt, t, 0), k0 * bs,
                      pc1, u1, contacts, maxov);
        return;
    }
    double *r = range_recs(K, K->rec, t, 1), *rp = range_recs(K, K->rpt, t, 1);
    const int a = lo & (K->ring - 1), n1 = hi - lo < K->ring - a ? hi - lo : K->ring - a;
    pair_chunk_pf(sim, lo, lo + n1, r, rp, lo - a, pc1, u1, contacts, maxov);
    if (lo + n1 < hi) { /* wrapped: the rest from the ring's start */
        int c;
        double m;
        pair_chunk_pf(sim, lo + n1, hi, r, rp, lo + n1, pc1, u1, &c, &m);
        *contacts += c;
        *maxov = m > *maxov ? m : *maxov;
    }
}

/* ---- the late contacts (space/late.h) ---------------------------------- */

/* Before a pass: the last pass's lists become the old ones (their springs
 * are read through slot), their flags go, and the current lists empty. */
static void late_begin(tg_sim *sim)
{
    tg_late *L = &sim->late;
    const tg_pairs *Q = &sim->q;
    for (int t = 0; t < L->nlist; t++) {
        tg_latelist *c = &L->cur[t];
        for (int k = 0; k < c->n; k++)
            L->flag[Q->i[c->q[k]]] = L->flag[Q->j[c->q[k]]] = 0;
        const tg_latelist x = L->old[t];
        L->old[t] = *c;
        *c = x;
        c->n = 0;
        c->oom = 0;
    }
}

/* After a pass: the count, and 1 if a list ran out of memory. */
static int late_end(tg_sim *sim)
{
    tg_late *L = &sim->late;
    int oom = 0;
    L->n = 0;
    for (int t = 0; t < L->nlist; t++) {
        L->n += L->cur[t].n;
        oom |= L->cur[t].oom;
    }
    return oom;
}

/* Pair q of sim->q touches now: its force through the pair pass itself
 * (one pair, so with its bits) with the spring it had at the last pass or a
 * new one, into list t of this pass. */
static void late_one(tg_sim *sim, int t, int q, const tg_pairconst *pc1, const double *u1,
                     int *contacts, double *maxov)
{
    const tg_pairs *Q = &sim->q;
    tg_late *L = &sim->late;
    tg_latelist *l = &L->cur[t];
    if (tg_late_grow(l, (size_t)l->n + 1)) {
        l->oom = 1;
        L->hit[q] = 0;
        return;
    }
    const int e = l->n;
    double *xi = l->xi + 3 * (size_t)e;
    if (L->hit[q])
        memcpy(xi, L->old[TG_LATE_LIST(L, q)].xi + 3 * (size_t)TG_LATE_ENTRY(L, q),
               3 * sizeof *xi);
    else
        xi[0] = xi[1] = xi[2] = 0.0;
    /* pair q as entry e of a list whose springs and flags are l's (e <= q:
     * the entries before are pairs before q) */
    tg_pairs one = {0};
    one.i = Q->i + (q - e);
    one.j = Q->j + (q - e);
    one.xi = l->xi;
    one.touch = l->touch;
    int c;
    double m;
    TG_SIMD_CALL(sim->simd, tg_pairs, sim, &one, e, e + 1, l->rec, l->rpt, 0, pc1, u1, sim->tau, &c, &m);
    *contacts += c;
    *maxov = m > *maxov ? m : *maxov;
    l->q[e] = q;
    l->n++;
    L->hit[q] = 1;
    L->slot[q] = (int64_t)e << 8 | t;
    /* a body whose sphere is in a pair of another range waits for the
     * barrier (tg_sched), so no flag is read while written; two ranges may
     * set one sphere's */
    __atomic_store_n(&L->flag[Q->i[q]], 1, __ATOMIC_RELAXED);
    __atomic_store_n(&L->flag[Q->j[q]], 1, __ATOMIC_RELAXED);
}

/* The pairs of sim->q whose owners go with block k (tg_sched: sfirst), of
 * range t: their distance test in lanes, a chunk at a time, then the few
 * that touch now, and those that touched at the last pass, in pair order. */
#define APART_CHUNK 512
static void apart_block(tg_sim *sim, int t, int k, const tg_pairconst *pc1, const double *u1,
                        int *contacts, double *maxov)
{
    const tg_pairs *Q = &sim->q;
    tg_late *L = &sim->late;
    const tg_sched *K = &sim->sched;
    *contacts = 0;
    *maxov = 0.0;
    if (Q->n <= 0)
        return;
    const int lo = Q->start[K->sfirst[k]], hi = Q->start[K->sfirst[k + 1]];
    uint8_t now[APART_CHUNK + 8];
    for (int a = lo; a < hi; a += APART_CHUNK) {
        const int b = a + APART_CHUNK < hi ? a + APART_CHUNK : hi;
        TG_SIMD_CALL(sim->simd, tg_apart, sim, a, b, u1, now);
        for (int q0 = a; q0 < b; q0 += 8) { /* eight at once: hits are rare */
            const size_t m = b - q0 < 8 ? (size_t)(b - q0) : 8;
            uint64_t wn = 0, wo = 0;
            memcpy(&wn, now + (q0 - a), m);
            memcpy(&wo, L->hit + q0, m);
            if (!(wn | wo))
                continue;
            for (int q = q0; q < q0 + (int)m; q++) {
                if (now[q - a])
                    late_one(sim, t, q, pc1, u1, contacts, maxov);
                else
                    L->hit[q] = 0; /* apart again: its spring goes */
            }
        }
    }
}

/* Block k of range t: its pairs in contact (pair_block), then the test of
 * the pairs apart that go with it (apart_block). */
static void block_pairs(tg_sim *sim, int t, int k, const tg_pairconst *pc1, const double *u1,
                        int *contacts, double *maxov)
{
    int c;
    double m;
    pair_block(sim, t, k, pc1, u1, contacts, maxov);
    apart_block(sim, t, k, pc1, u1, &c, &m);
    *contacts += c;
    *maxov = m > *maxov ? m : *maxov;
}

/* Room for the late contacts' flags and lists for this pass's ranges. */
static int late_prepare(tg_sim *sim, int nt)
{
    tg_late *L = &sim->late;
    const size_t ns = (size_t)sim->s.n + 1;
    if (ns > L->fcap) {
        uint8_t *f = realloc(L->flag, ns);
        if (!f)
            return -1;
        memset(f + L->fcap, 0, ns - L->fcap);
        L->flag = f;
        L->fcap = ns;
    }
    /* hit and slot: made with the part apart (tg_late_clear); some room in
     * each range's lists, so that a pass seldom allocates (the benchmark
     * beds had at most 0.2% of their pairs apart in late contact) */
    if (tg_late_lists(L, nt))
        return -1;
    const size_t room = 64 + (size_t)(sim->q.n > 0 ? sim->q.n : 0) / 256;
    for (int t = 0; t < nt; t++)
        if (tg_late_grow(&L->cur[t], room) || tg_late_grow(&L->old[t], room))
            return -1;
    return 0;
}

int tg_contact_prepare(tg_sim *sim)
{
    const tg_spheres *S = &sim->s;
    int mat1 = S->n > 0 ? S->mat[0] : -1, same = S->n > 0;
    for (int s = 1; s < S->n; s++) {
        mat1 = S->mat[s] == mat1 ? mat1 : -1;
        same &= S->rad[s] == S->rad[0] && S->mass[s] == S->mass[0];
    }
    sim->mat1 = mat1;
    sim->same_rm = same;
    int centred = same;
    TG_FOR_R(sim->b.n, b, reduction(& : centred),
        centred &= tg_shape_centred(sim->shapes[sim->b.shape[b]]););
    double r = same ? S->rad[0] : 0.0, m = same ? S->mass[0] : 0.0;
    if (sim->ranks) { /* the whole bed's answer, the same on every rank */
        const int has = S->n > 0;
        double lo[6] = {has ? S->mat[0] : INFINITY, has ? S->rad[0] : INFINITY,
                        has ? S->mass[0] : INFINITY, has ? mat1 >= 0 : 1, has ? same : 1,
                        has ? centred : 1};
        double hi[4] = {has ? S->mat[0] : -INFINITY, has ? S->rad[0] : -INFINITY,
                        has ? S->mass[0] : -INFINITY, has};
        tg_comm *c = tg_ranks_comm(sim);
        tg_comm_min(c, lo, 6);
        tg_comm_max(c, hi, 4);
        const int any = hi[3] > 0.0;
        mat1 = any && lo[3] > 0.0 && lo[0] == hi[0] ? (int)lo[0] : -1;
        same = any && lo[4] > 0.0 && lo[1] == hi[1] && lo[2] == hi[2];
        centred = same && lo[5] > 0.0;
        sim->mat1 = mat1;
        sim->same_rm = same;
        r = same ? lo[1] : 0.0;
        m = same ? lo[2] : 0.0;
    }
    sim->tau = centred;
    sim->u1[0] = r;
    sim->u1[1] = m;
    sim->u1[2] = same ? r * r / (r + r) : 0.0;
    sim->u1[3] = same ? m * m / (m + m) : 0.0;
    return late_prepare(sim, pass_threads(sim)) || schedule(sim) ? -1 : 0;
}

void tg_contact_pairs(tg_sim *sim)
{
    const tg_sched *K = &sim->sched;
    int contacts = 0;
    double maxov = 0.0;
    const tg_pairconst *pc1 = sim->mat1 >= 0 ? &sim->pc[sim->mat1][sim->mat1] : NULL;
    const double *u1 = sim->same_rm ? sim->u1 : NULL;
    late_begin(sim);
    /* range by range, as the force pass writes them */
    TG_PRAGMA(omp parallel for schedule(static) num_threads(K->nt) if (K->nt > 1)
              reduction(+ : contacts) reduction(max : maxov))
    for (int t = 0; t < K->nt; t++) {
        const int k0 = range_first(K, t), k1 = range_first(K, t + 1);
        for (int k = k0; k < k1; k++) {
            int c;
            double m;
            block_pairs(sim, t, k, pc1, u1, &c, &m);
            contacts += c;
            maxov = m > maxov ? m : maxov;
        }
    }
    late_end(sim);
    sim->contacts = contacts;
    sim->max_overlap = maxov;
}

int tg_contact_stale(const tg_sim *sim) { return sim->sched.nt != pass_threads(sim); }

/* The contact force and torque on body b from its spheres' records, where
 * m says the pair records are (tg_recmap), into its force and torque.
 * tau: sim->tau, a constant in each of the callers' loops. */
static inline __attribute__((always_inline)) void sum_body(tg_sim *sim, int b,
                                                          const tg_recmap *m, const int tau)
{
    tg_bodies *B = &sim->b;
    tg_vec3 F = v3(0, 0, 0), T = v3(0, 0, 0), X = B->pos[b];
    const int32_t *sph = B->sph_of + B->first[b];
    if (tau) { /* one sphere: no shape to look up */
        tg_spheres_force(sim, sph[0], sph[0] + 1, X, 1, m, &F, &T);
    } else {
        const int n = sim->shapes[B->shape[b]]->n;
        /* in runs of consecutive spheres: one run after a rebuild (grid.c) */
        for (int k = 0; k < n;) {
            int e = k + 1;
            while (e < n && sph[e] == sph[e - 1] + 1)
                e++;
            tg_spheres_force(sim, sph[k], sph[k] + (e - k), X, tau, m, &F, &T);
            k = e;
        }
    }
    B->force[b] = F;
    B->torque[b] = T;
}

/* sum_body for the bodies list[0..n), with tau a constant in each loop so
 * that the sums are compiled for it. */
static void sum_bodies(tg_sim *sim, const int32_t *list, int n, const tg_recmap *m)
{
    if (sim->tau)
        for (int k = 0; k < n; k++)
            sum_body(sim, list[k], m, 1);
    else
        for (int k = 0; k < n; k++)
            sum_body(sim, list[k], m, 0);
}

/* The pair pass in blocks, each block followed by the wall contacts of its
 * spheres and then by the bodies that block completes (tg_sched). Range t
 * is the blocks [nblk t/nt, nblk (t+1)/nt); a body whose records begin
 * before its range's first block waits in defer until every range is
 * through. Which thread finishes a body, and when, changes nothing in what
 * it computes: every record is written before it is read, and each body
 * adds its own in a fixed order. */
typedef struct {
    int contacts;
    double maxov;
    double t[2]; /* seconds in pairs, sums */
} pass_out;

/* Range t: its blocks and the bodies they complete; the deferred ones are
 * listed in defer (from bstart[k0]) and counted in ndef[t]. */
static void range_pass(tg_sim *sim, int t, const tg_pairconst *pc1, const double *u1,
                       pass_out *o)
{
    tg_sched *K = &sim->sched; /* ndef[t] is this range's to write */
    const int k0 = range_first(K, t), k1 = range_first(K, t + 1);
    const int first = k0 * K->bs;
    const tg_recmap map = recmap(K, t, t);
    int32_t *defer = K->defer + K->bstart[k0];
    int nd = 0;
    for (int k = k0; k < k1; k++) {
        double t0 = tg_now();
        int c;
        double m;
        block_pairs(sim, t, k, pc1, u1, &c, &m);
        o->contacts += c;
        o->maxov = m > o->maxov ? m : o->maxov;
        double t1 = tg_now();
        /* the bodies complete now, in runs between deferred ones */
        const int32_t *list = K->order + K->bstart[k];
        int n = K->bstart[k + 1] - K->bstart[k], run = 0;
        for (int q = 0; q < n; q++) {
            int b = list[q];
            if (K->plo[b] < 0 || K->plo[b] >= first)
                continue;
            if (q > run)
                sum_bodies(sim, list + run, q - run, &map);
            run = q + 1;
            defer[nd++] = b;
        }
        if (n > run)
            sum_bodies(sim, list + run, n - run, &map);
        o->t[0] += t1 - t0;
        o->t[1] += tg_now() - t1;
    }
    K->ndef[t] = nd;
}

/* Member u of a team of nu: the ranges u, u + nu, .. (one each when the
 * team has a thread per range), then, after every range's records are
 * written, an even share of all the deferred bodies (most are the later
 * ranges': a body's records begin before its last block). */
static void blocks(tg_sim *sim, int u, int nu, const tg_pairconst *pc1, const double *u1,
                   pass_out *o)
{
    tg_sched *K = &sim->sched;
    const double t0 = tg_now();
    for (int t = u; t < K->nt; t += nu)
        range_pass(sim, t, pc1, u1, o);
    K->busy[u] = tg_now() - t0; /* this thread's own slot */
#ifdef _OPENMP
#pragma omp barrier
#endif
    double t3 = tg_now();
    int total = 0;
    for (int t = 0; t < K->nt; t++)
        total += K->ndef[t];
    int a = (int)((long)total * u / nu), b = (int)((long)total * (u + 1) / nu);
    for (int t = 0, at = 0; t < K->nt && at < b; at += K->ndef[t], t++) {
        int lo = a > at ? a - at : 0, hi = b - at < K->ndef[t] ? b - at : K->ndef[t];
        if (hi > lo) {
            const int32_t *list = K->defer + K->bstart[range_first(K, t)];
            const tg_recmap map = recmap(K, t, t - 1); /* t > 0: range 0 defers none */
            sum_bodies(sim, list + lo, hi - lo, &map);
        }
    }
    o->t[1] += tg_now() - t3;
}

int tg_contact_forces(tg_sim *sim)
{
    double t0 = tg_now();
    const tg_sched *K = &sim->sched;
    /* made at the last rebuild or load for this state; anything else is a bug */
    if (K->nb != sim->b.n || K->np != sim->p.n || K->ns != sim->s.n)
        abort();
    const tg_pairconst *pc1 = sim->mat1 >= 0 ? &sim->pc[sim->mat1][sim->mat1] : NULL;
    const double *u1 = sim->same_rm ? sim->u1 : NULL;
    pass_out all = {0, 0.0, {0, 0}}, t0out = all;
    late_begin(sim);
    /* a thread per range (the caller makes them agree: tg_contact_stale) */
    const int nt = K->nt;
    if (nt == 1) {
        blocks(sim, 0, 1, pc1, u1, &all);
        t0out = all;
    } else {
        int contacts = 0;
        double maxov = 0.0;
        TG_PRAGMA(omp parallel num_threads(nt) reduction(+ : contacts) reduction(max : maxov))
        {
            pass_out o = {0, 0.0, {0, 0}};
            blocks(sim, omp_get_thread_num(), omp_get_num_threads(), pc1, u1, &o);
            contacts += o.contacts;
            maxov = o.maxov > maxov ? o.maxov : maxov;
            if (omp_get_thread_num() == 0)
                t0out = o;
        }
        all.contacts = contacts;
        all.maxov = maxov;
        balance_cuts(sim);
    }
    if (late_end(sim))
        return TG_CONTACT_OOM;
    sim->contacts = all.contacts;
    sim->max_overlap = all.maxov;
    /* the pass's wall time, split as thread 0 spent it */
    double w = tg_now() - t0, sum = t0out.t[0] + t0out.t[1];
    static const int slot[2] = {TG_PROF_PAIRS, TG_PROF_INTEGRATE};
    for (int k = 0; k < 2; k++)
        sim->prof[slot[k]] += sum > 0.0 ? w * t0out.t[k] / sum : w / 2.0;
    return 0;
}
