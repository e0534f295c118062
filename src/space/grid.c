/* grid.c: cell grid, sphere reordering, Verlet half list and the contact
 * history that must survive both.
 *
 * At a rebuild the bodies are counting-sorted by the cell of their centre of
 * mass (stable, so the order is a function of the state alone), the spheres
 * are laid out body by body in that order, every per-sphere array is
 * permuted, cell lists are made over the new order, and the half list is
 * built from the 27 neighbouring cells: a pair is kept under
 * the sphere of lower persistent id, sorted by the partner's persistent id.
 * The previous list's pairs in contact are kept in the same canonical form,
 * so the tangential springs are carried over by one merge per sphere,
 * whatever the reordering did. Spheres of removed bodies are dropped here and the bodies compacted.
 * Cost: linear in the number of spheres (the cell count is capped at a
 * multiple of it).
 */
#include "grid.h"
#include "wall.h"
#include "core/array.h"
#include "core/loop.h"
#include "physics/body.h"
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

/* The rebuild's own use of io->mem, at least bytes of it, until the force
 * pass's schedule takes it back (the records are written and read within
 * one pass, so it is free between passes). NULL: out of memory. */
static void *borrow(const tg_grid_io *io, size_t bytes)
{
    if (tg_grow((void **)io->mem, io->mem_cap, bytes / sizeof(double) + 1, sizeof(double)))
        return NULL;
    return *io->mem;
}

/* Entries of a cell row that the neighbour scan copies at once
 * (scan_neighbours); csph has as many past its end. */
#define TG_ROW_COPY 16

int tg_grid_needs_rebuild(const tg_spheres *S, double skin)
{
    double lim = 0.25 * skin * skin; /* (skin/2)^2 */
    int need = 0;
    TG_FOR_R(S->n, i, reduction(| : need),
        const tg_sphkin *k = &S->kin[i];
        double dx = k->x - S->x0[i], dy = k->y - S->y0[i], dz = k->z - S->z0[i];
        if (dx * dx + dy * dy + dz * dz > lim)
            need |= 1;
    );
    return need;
}

static int pairs_reserve_spheres(tg_pairs *P, int n)
{
    size_t cap = (size_t)P->cap_s, cap2 = (size_t)P->wcap_s;
    if (tg_grow((void **)&P->start, &cap, (size_t)n + 1, sizeof *P->start) ||
        tg_grow((void **)&P->rstart, &cap2, (size_t)n + 1, sizeof *P->rstart))
        return -1;
    P->cap_s = (int)cap;
    P->wcap_s = (int)cap2;
    return 0;
}

#define RE(f, k) TG_RESIZE(P->f, c * (k))

/* Room for np pairs, without springs or contact flags (pairs_reserve_springs:
 * the part in contact's only; the part apart has none, tg_late). */
static int pairs_reserve(tg_pairs *P, int np)
{
    if (np > P->cap) { /* the history: partner pid */
        size_t c = P->cap ? (size_t)P->cap : 4096;
        while (c < (size_t)np)
            c *= 2;
        RE(jpid, 1);
        P->cap = (int)c;
    }
    if (np > P->wcap) {
        size_t c = P->wcap ? (size_t)P->wcap : 4096;
        while (c < (size_t)np)
            c *= 2;
        RE(i, 1); RE(j, 1); RE(rlist, 1);
        P->wcap = (int)c;
    }
    return 0;
}

/* Springs and contact flags for n pairs: the part in contact's only
 * (split_apart), so they hold nothing of the pairs apart. */
static int pairs_reserve_springs(tg_pairs *P, int n)
{
    if (n > P->xcap) {
        size_t c = P->xcap ? (size_t)P->xcap : 4096;
        while (c < (size_t)n)
            c *= 2;
        RE(xi, 3);
        RE(touch, 1);
        P->xcap = (int)c;
    }
    return 0;
}
#undef RE

int tg_grid_pairs_reserve(tg_pairs *P, int ns, int np, int springs)
{
    return pairs_reserve_spheres(P, ns) || pairs_reserve(P, np) ||
                   (springs && pairs_reserve_springs(P, np))
               ? -1
               : 0;
}

/* The current list's history of the pairs in contact, into the previous list (io->pold)
 * (indexed, like the list, by the spheres' pre-sort indices), for the
 * merge of the rebuild: a pair apart holds a zero spring (pairs.h), so only
 * the pairs in contact have one to carry over. Before, it was the whole
 * list's history (its arrays swapped with the list's): 29 bytes per pair
 * against 28 per contact here, and a bed at rest has 2.9 of its 4.1 pairs
 * per sphere in contact (spheres), 0.75 of 1.23 (clusters). Its springs
 * and partner pids lie in the pair records' memory, free until the
 * rebuild's tg_contact_prepare (tg_sched_borrow): apart, the records and
 * these took 87 and 86 bytes per sphere in the sphere bed. No touch array. */
static int pairs_keep_touching(const tg_grid_io *io)
{
    const tg_pairs *P = io->p;
    tg_pairs *O = io->pold;
    const int ns = P->start ? P->ns : 0;
    size_t cap_s = (size_t)O->cap_s;
    if (tg_grow((void **)&O->start, &cap_s, (size_t)ns + 1, sizeof *O->start))
        return -1;
    O->cap_s = (int)cap_s;
    /* the late contacts of the part apart (tg_late) are in contact too */
    const tg_pairs *Q = io->q;
    const tg_late *L = io->late;
    const int late = Q->start && Q->ns == ns && L->n > 0;
    TG_FOR(ns, i,
        int c = 0;
        for (int p = P->start[i]; p < P->start[i + 1]; p++)
            c += P->touch[p] != 0;
        if (late)
            for (int q = Q->start[i]; q < Q->start[i + 1]; q++)
                c += L->hit[q];
        O->start[i + 1] = c;
    );
    O->start[0] = 0;
    for (int i = 0; i < ns; i++)
        O->start[i + 1] += O->start[i];
    const int nt = O->start[ns];
    double *a = borrow(io, (size_t)nt * (3 * sizeof(double) + sizeof(uint32_t)));
    if (!a)
        return -1;
    O->xi = a;
    O->jpid = (uint32_t *)(a + 3 * (size_t)nt);
    TG_FOR(ns, i,
        int k = O->start[i];
        /* the two parts' contacts merged by partner pid (each part is in
         * that order, and a pair is in one part only) */
        int q = late ? Q->start[i] : 0;
        const int qe = late ? Q->start[i + 1] : 0;
        for (int p = P->start[i];; p++) {
            while (p < P->start[i + 1] && !P->touch[p])
                p++;
            const int inp = p < P->start[i + 1];
            for (; q < qe && (!inp || Q->jpid[q] < P->jpid[p]); q++)
                if (L->hit[q]) {
                    O->jpid[k] = Q->jpid[q];
                    memcpy(O->xi + 3 * (size_t)k, tg_late_xi(L, q), 3 * sizeof *O->xi);
                    k++;
                }
            if (!inp)
                break;
            O->jpid[k] = P->jpid[p];
            memcpy(O->xi + 3 * (size_t)k, P->xi + 3 * (size_t)p, 3 * sizeof *O->xi);
            k++;
        }
    );
    O->n = nt;
    O->ns = ns;
    return 0;
}

/* The list in its two parts (tg_late): the pairs apart (from[p] < 0 after
 * the merge) move to the part apart (io->q), in the same order, and io->p keeps those in
 * contact, each with its spring from the previous list (pold, at from[p]).
 * The late contacts begin anew: their springs were carried over with the
 * others. In parallel over contiguous chunks of spheres: each chunk's pairs
 * in contact are first packed at the start of its own stretch of the list
 * (in place, never ahead of what is still to read), their springs written
 * where they end up; then the packed runs move down in chunk order. Done
 * serially it had doubled the paper's flowing bed's "history" share at 2
 * threads (5% of the step to 12%). */
static int split_apart(const tg_grid_io *io, const int32_t *from)
{
    tg_pairs *P = io->p, *Q = io->q;
    const tg_pairs *O = io->pold;
    const int m = P->ns;
    int nt = 1;
#ifdef _OPENMP
    nt = m > TG_OMP_MIN ? omp_get_max_threads() : 1;
#endif
    nt = nt < TG_MAX_THREADS ? nt : TG_MAX_THREADS;
    int32_t cut[TG_MAX_THREADS + 1], old[TG_MAX_THREADS + 1], np[TG_MAX_THREADS + 1],
        nq[TG_MAX_THREADS + 1];
    for (int t = 0; t <= nt; t++) {
        cut[t] = (int32_t)((long)m * t / nt);
        old[t] = P->start[cut[t]]; /* the chunks' stretches, before start changes */
    }
    np[0] = nq[0] = 0;
    TG_PRAGMA(omp parallel for schedule(static) num_threads(nt) if (nt > 1))
    for (int t = 0; t < nt; t++) {
        int c = 0;
        for (int p = old[t]; p < old[t + 1]; p++)
            c += from[p] >= 0;
        np[t + 1] = c;
        nq[t + 1] = old[t + 1] - old[t] - c;
    }
    for (int t = 0; t < nt; t++) { /* each chunk's first pair in either part */
        np[t + 1] += np[t];
        nq[t + 1] += nq[t];
    }
    if (pairs_reserve_spheres(Q, m) || pairs_reserve(Q, nq[nt]) ||
        pairs_reserve_springs(P, np[nt]))
        return -1;
    TG_PRAGMA(omp parallel for schedule(static) num_threads(nt) if (nt > 1))
    for (int t = 0; t < nt; t++) {
        int kl = old[t], kp = np[t], kq = nq[t]; /* packed, final, part apart */
        for (int s = cut[t]; s < cut[t + 1]; s++) {
            const int a = P->start[s], e = s + 1 < cut[t + 1] ? P->start[s + 1] : old[t + 1];
            P->start[s] = kp;
            Q->start[s] = kq;
            for (int p = a; p < e; p++) {
                if (from[p] >= 0) {
                    P->j[kl] = P->j[p];
                    P->jpid[kl] = P->jpid[p];
                    memcpy(P->xi + 3 * (size_t)kp, O->xi + 3 * (size_t)from[p],
                           3 * sizeof *P->xi);
                    kl++;
                    kp++;
                } else {
                    Q->i[kq] = s;
                    Q->j[kq] = P->j[p];
                    Q->jpid[kq] = P->jpid[p];
                    kq++;
                }
            }
        }
    }
    for (int t = 1; t < nt; t++) { /* down, in chunk order: nothing ahead is overwritten */
        const size_t n = (size_t)(np[t + 1] - np[t]);
        if (n) { /* a list without pairs has no arrays yet */
            memmove(P->j + np[t], P->j + old[t], n * sizeof *P->j);
            memmove(P->jpid + np[t], P->jpid + old[t], n * sizeof *P->jpid);
        }
    }
    P->start[m] = np[nt];
    Q->start[m] = nq[nt];
    P->n = np[nt];
    Q->n = nq[nt];
    Q->ns = m;
    TG_FOR(m, s,
        for (int p = P->start[s]; p < P->start[s + 1]; p++) {
            P->i[p] = s;
            P->touch[p] = 1;
        }
    );
    return tg_late_clear(io->late, io->q->n);
}

/* The cell of point p (clamped into the grid). */
static inline int cell_of(const tg_grid *G, double x, double y, double z)
{
    double p[3] = {x, y, z};
    int c[3];
    for (int d = 0; d < 3; d++) {
        c[d] = (int)((p[d] - G->lo[d]) / G->cell);
        if (c[d] >= G->dim[d]) c[d] = G->dim[d] - 1;
        if (c[d] < 0) c[d] = 0;
    }
    return (c[2] * G->dim[1] + c[1]) * G->dim[0] + c[0];
}

void tg_grid_geometry(tg_grid *G, const double lo[3], const double hi[3], long n, double rmax,
                      double skin)
{
    double cell = 2.0 * rmax + skin;
    long limit = 8L * n + 1000, nc;
    for (;;) {
        /* counted in double: a sphere flung far away must not overflow */
        double ncd = 1.0;
        for (int d = 0; d < 3; d++) {
            double ext = hi[d] > lo[d] ? hi[d] - lo[d] : 0.0;
            ncd *= floor(ext / cell) + 1.0;
        }
        if (ncd <= (double)limit) {
            nc = 1;
            for (int d = 0; d < 3; d++) {
                double ext = hi[d] > lo[d] ? hi[d] - lo[d] : 0.0;
                G->dim[d] = (int)(ext / cell) + 1;
                nc *= G->dim[d];
            }
            break;
        }
        /* a sparse cloud: fewer, larger cells keep the memory linear */
        cell *= fmax(1.25, cbrt(ncd / (double)limit));
    }
    memcpy(G->lo, lo, 3 * sizeof *lo);
    G->cell = cell;
    G->ncells = nc;
}

int tg_grid_layer(const tg_grid *G, double z)
{
    int c = (int)((z - G->lo[2]) / G->cell);
    if (c >= G->dim[2]) c = G->dim[2] - 1;
    if (c < 0) c = 0;
    return c;
}

/* Bounding box and cell size; then the new sphere order, which drops the
 * spheres of removed bodies (mass <= 0): bodies by the cell of their centre
 * of mass (a stable counting sort), each body's spheres together in shape
 * order. So a body's spheres are neighbours in every sphere array and the
 * per-body passes stream through them, while the order stays spatial for
 * the pair pass. Fills perm (new -> old) and cellof (per old sphere) and
 * returns the number of spheres kept, or -1. */
static int sort_spheres(const tg_grid_io *io)
{
    tg_spheres *S = io->r.s;
    tg_bodies *B = io->r.b;
    tg_grid *G = io->g;
    int n = S->n;
    if (tg_grow((void **)&G->cellof, &G->sph_cap, (size_t)n + 1, sizeof(int32_t)))
        return -1;
    /* perm and csph share the capacity of cellof */
    void *np = realloc(G->perm, (G->sph_cap) * sizeof(int32_t));
    if (!np)
        return -1;
    G->perm = np;
    np = realloc(G->csph, (G->sph_cap + TG_ROW_COPY) * sizeof(int32_t));
    if (!np)
        return -1;
    G->csph = np;
    if (tg_grow((void **)&G->bmap, &G->body_cap, (size_t)B->n + 1, sizeof(int32_t)) ||
        tg_grow((void **)&G->bperm, &G->bperm_cap, (size_t)B->n + 1, sizeof(int32_t)))
        return -1;

    /* min and max are exact, so the reduction's order does not matter */
    double lx = 1e300, ly = 1e300, lz = 1e300, hx = -1e300, hy = -1e300, hz = -1e300;
    TG_FOR_R(n, i, reduction(min : lx, ly, lz) reduction(max : hx, hy, hz),
        if (B->mass[S->body[i]] > 0.0) {
            const tg_sphkin *k = &S->kin[i];
            if (k->x < lx) lx = k->x;
            if (k->x > hx) hx = k->x;
            if (k->y < ly) ly = k->y;
            if (k->y > hy) hy = k->y;
            if (k->z < lz) lz = k->z;
            if (k->z > hz) hz = k->z;
        }
    );
    double lo[3] = {lx, ly, lz}, hi[3] = {hx, hy, hz};
    if (io->box) {
        memcpy(lo, io->box, sizeof lo);
        memcpy(hi, io->box + 3, sizeof hi);
    }
    tg_grid_geometry(G, lo, hi, io->box ? io->box_n : n, io->rmax, io->skin);
    const long nc = G->ncells;
    if (tg_grow((void **)&G->head, &G->head_cap, (size_t)nc + 1, sizeof(int32_t)))
        return -1;

    TG_FOR(n, i,
        G->cellof[i] = B->mass[S->body[i]] > 0.0 ? cell_of(G, S->kin[i].x, S->kin[i].y, S->kin[i].z) : -1;
    );
    /* the bodies by cell (bperm holds their cells, head the offsets until
     * cell_lists makes the spheres'); removed bodies (cell -1) drop out */
    int32_t *bcell = G->bperm, *border = G->bmap;
    for (int b = 0; b < B->n; b++)
        bcell[b] = B->mass[b] > 0.0 ? cell_of(G, B->pos[b].x, B->pos[b].y, B->pos[b].z) : -1;
    tg_bucket(bcell, B->n, nc, G->head, border);
    int live = G->head[nc];
    int m = 0;
    for (int q = 0; q < live; q++) {
        int b = border[q], ns = io->r.shapes[B->shape[b]]->n;
        for (int k = 0; k < ns; k++)
            G->perm[m++] = B->sph_of[B->first[b] + k];
    }
    return m;
}

/* The cell lists over the new order: csph[head[c] .. head[c + 1]) are the
 * spheres of cell c, ascending. */
static void cell_lists(const tg_grid_io *io, int m)
{
    tg_grid *G = io->g;
    tg_bucket(G->cellof, m, G->ncells, G->head, G->csph);
    /* what the scan's fixed-size copies read past the last cell (never used) */
    memset(G->csph + m, 0, sizeof(int32_t) * TG_ROW_COPY);
}

static int permute_spheres(const tg_grid_io *io, int m)
{
    tg_spheres *S = io->r.s;
    tg_grid *G = io->g;
    /* one double per sphere: the fields are permuted one component at a
     * time; and room for one body field (tg_body_reorder: at most a
     * quaternion per body) */
    size_t need = (size_t)m * sizeof(double), nb = (size_t)io->r.b->n * sizeof(tg_quat);
    need = (need > nb ? need : nb) + 64;
    if (need > G->scratch_bytes) {
        void *np = realloc(G->scratch, need);
        if (!np)
            return -1;
        G->scratch = np;
        G->scratch_bytes = need;
    }
    int32_t *perm = G->perm;
    double *td = G->scratch;
    int32_t *ti = G->scratch;
#define PD(a)                                                                                 \
    do {                                                                                      \
        TG_FOR(m, i, td[i] = S->a[perm[i]];);                                                \
        memcpy(S->a, td, (size_t)m * sizeof *td);                                             \
    } while (0)
#define PI(a)                                                                                 \
    do {                                                                                      \
        TG_FOR(m, i, ti[i] = (int32_t)S->a[perm[i]];);                                       \
        memcpy(S->a, ti, (size_t)m * sizeof *ti);                                             \
    } while (0)
    PI(pid); PI(body); PI(local); PI(mat); PI(near);
    PD(rad); PD(mass);
#undef PD
#undef PI
    /* The packed values are not permuted: they are a function of the bodies'
     * state (tg_body_advance placed them from it this step), so they are
     * placed again after the bodies' reordering, in parallel, with the same
     * bits (tg_grid_rebuild). Following the permutation's cycles through
     * 72-byte records was serial and took a sixth of the paper bed's rebuild
     * at 2 threads. */
    /* the wall histories stay where they are, as the old ones; each sphere
     * takes along where its own is (near), and tg_wall_mark_near moves
     * them */
    tg_wall_history_retire(S);
    for (int i = 0; i < m; i++)
        ti[i] = G->cellof[perm[i]];
    memcpy(G->cellof, ti, (size_t)m * sizeof *ti);
    S->n = m;
    return 0;
}

/* The cells around sphere i: the three cells of a row in x are consecutive
 * in the cell lists, so the 27 cells are (at most) 9 ranges of csph.
 * Returns their number; *total gets the spheres in them. */
static int rows_around(const tg_grid_io *io, int i, int lo[9], int hi[9], int *total)
{
    const tg_grid *G = io->g;
    int c = G->cellof[i];
    int cx = c % G->dim[0], cy = (c / G->dim[0]) % G->dim[1], cz = c / (G->dim[0] * G->dim[1]);
    int x0 = cx > 0 ? cx - 1 : 0, x1 = cx + 1 < G->dim[0] ? cx + 1 : cx;
    int nr = 0, n = 0;
    for (int z = cz - 1; z <= cz + 1; z++) {
        if (z < 0 || z >= G->dim[2]) continue;
        for (int y = cy - 1; y <= cy + 1; y++) {
            if (y < 0 || y >= G->dim[1]) continue;
            int row = (z * G->dim[1] + y) * G->dim[0];
            lo[nr] = G->head[row + x0];
            hi[nr] = G->head[row + x1 + 1];
            n += hi[nr] - lo[nr];
            nr++;
        }
    }
    *total = n;
    return nr;
}

/* The candidate test of sphere i against the spheres list[0 .. n), written
 * to out; returns how many pass. Without branches (about half the
 * candidates pass, at random): every candidate is written and the count
 * moves on only for those that pass. */
static inline int test_candidates(const tg_grid_io *io, int i, const int32_t *restrict list, int n,
                                  int32_t *restrict out)
{
    const tg_spheres *S = io->r.s;
    const double *restrict X = S->x0, *restrict Y = S->y0, *restrict Z = S->z0, *restrict R = S->rad;
    const uint32_t *restrict PID = S->pid;
    const int32_t *restrict BODY = S->body;
    const uint32_t pi = PID[i];
    const int bi = BODY[i];
    const double xi = X[i], yi = Y[i], zi = Z[i], ri = R[i] + io->skin;
    int k = 0;
    if (!io->r.b->ghost[bi]) {
        for (int c = 0; c < n; c++) {
            int j = list[c];
            double dx = X[j] - xi, dy = Y[j] - yi, dz = Z[j] - zi, rc = ri + R[j];
            out[k] = j;
            k += (PID[j] > pi) & (BODY[j] != bi) & (dx * dx + dy * dy + dz * dz < rc * rc);
        }
        return k;
    }
    /* a ghost's sphere (on MPI ranks): only its pairs with this rank's own
     * bodies; a pair of two ghosts is their owners' to compute */
    const uint8_t *restrict GH = io->r.b->ghost;
    for (int c = 0; c < n; c++) {
        int j = list[c];
        double dx = X[j] - xi, dy = Y[j] - yi, dz = Z[j] - zi, rc = ri + R[j];
        out[k] = j;
        k += (PID[j] > pi) & (BODY[j] != bi) & !GH[BODY[j]] &
             (dx * dx + dy * dy + dz * dz < rc * rc);
    }
    return k;
}

/* Partners of sphere i in those ranges, written to out (room for every
 * sphere of the ranges); returns their number. A row holds a few spheres
 * (3 on average in the paper's bed, 4.6 in the sphere bed), and a loop per
 * row mispredicted its end nine times a sphere: the rows are copied into
 * one list first, TG_ROW_COPY entries each whatever their length (a copy of
 * fixed size, no loop: csph has that much room past its end), and tested
 * in one loop. Longer rows (a sparse cloud's large cells) are tested where
 * they lie. The partners' order does not matter: each sphere's are sorted
 * by pid afterwards. */
static int scan_neighbours(const tg_grid_io *io, int i, const int *lo, const int *hi, int nr,
                           int32_t *restrict out)
{
    const int32_t *CS = io->g->csph;
    int32_t cand[9 * TG_ROW_COPY];
    int n = 0, k = 0;
    for (int r = 0; r < nr; r++) {
        const int len = hi[r] - lo[r];
        if (len <= TG_ROW_COPY) {
            memcpy(cand + n, CS + lo[r], sizeof(int32_t) * TG_ROW_COPY);
            n += len;
        } else {
            k += test_candidates(io, i, CS + lo[r], len, out + k);
        }
    }
    return k + test_candidates(io, i, cand, n, out + k);
}

/* The half list's partners, in one scan: each thread takes a contiguous
 * range of spheres, as many as its pace in the scans before says it gets
 * through in the others' time (pace.c), and writes their partners into its
 * own buffer (kept between rebuilds), with the counts in P->start[i + 1];
 * then, the offsets known, the buffers are copied into place. -1: out of
 * memory. */
static int scan_all(const tg_grid_io *io, int m)
{
    tg_grid *G = io->g;
    tg_pairs *P = io->p;
    int nt = 1;
#ifdef _OPENMP
    nt = m > TG_OMP_MIN ? omp_get_max_threads() : 1;
#endif
    if (nt > TG_MAX_THREADS)
        nt = TG_MAX_THREADS;
    if (nt > G->nbuf) {
        int32_t **b = realloc(G->buf, (size_t)nt * sizeof *b);
        size_t *c = b ? realloc(G->buf_cap, (size_t)nt * sizeof *c) : NULL;
        if (b)
            G->buf = b;
        if (!c)
            return -1;
        G->buf_cap = c;
        for (int t = G->nbuf; t < nt; t++) {
            G->buf[t] = NULL;
            G->buf_cap[t] = 0;
        }
        G->nbuf = nt;
    }
    int lo_t[TG_MAX_THREADS + 1], used = 1, fail = 0;
    size_t n_t[TG_MAX_THREADS];
    int32_t cut[TG_MAX_THREADS + 1];
    double busy[TG_MAX_THREADS];
    tg_pace_cut(io->cuts, io->step, &G->pace, nt, m, 0, 0, cut);
    TG_PRAGMA(omp parallel num_threads(nt) if (nt > 1) reduction(| : fail))
    {
        int t = 0, tn = 1;
#ifdef _OPENMP
        t = omp_get_thread_num();
        tn = omp_get_num_threads();
#endif
        const double t0 = tg_now();
        int lo = tn == nt ? cut[t] : (int)((long)m * t / tn);
        int hi = tn == nt ? cut[t + 1] : (int)((long)m * (t + 1) / tn);
        size_t k = 0;
        for (int i = lo; i < hi && !fail; i++) {
            int rl[9], rh[9], total;
            int nr = rows_around(io, i, rl, rh, &total);
            if (tg_grow((void **)&G->buf[t], &G->buf_cap[t], k + (size_t)total, sizeof(int32_t))) {
                fail = 1;
                break;
            }
            int c = scan_neighbours(io, i, rl, rh, nr, G->buf[t] + k);
            P->start[i + 1] = c;
            k += (size_t)c;
        }
        lo_t[t] = lo;
        n_t[t] = k;
        busy[t] = tg_now() - t0;
        if (t == 0)
            used = tn;
    }
    if (fail)
        return -1;
    if (used == nt && nt > 1)
        for (int t = 0; t < nt; t++)
            tg_pace_note(&G->pace, nt, t, busy[t], cut[t + 1] - cut[t]);
    P->start[0] = 0;
    for (int i = 0; i < m; i++)
        P->start[i + 1] += P->start[i];
    if (pairs_reserve(P, P->start[m]))
        return -1;
    for (int t = 0; t < used; t++)
        if (n_t[t] > 0)
            memcpy(P->j + P->start[lo_t[t]], G->buf[t], n_t[t] * sizeof *P->j);
    return 0;
}

int tg_grid_rebuild(const tg_grid_io *io)
{
    tg_spheres *S = io->r.s;
    int m = sort_spheres(io);
    if (m < 0)
        return -1;
    double t_keep = tg_now();
    if (!io->pold_ready && pairs_keep_touching(io))
        return -1;
    *io->t_history += tg_now() - t_keep;
    const tg_pairs *O = io->pold;

    if (permute_spheres(io, m))
        return -1;
    cell_lists(io, m);
    if (tg_body_compact(io->r.b, io->r.s, io->g->bmap))
        return -1;
    /* bodies in the order of their spheres; the scratch buffer is free again
     * after permute_spheres, and large enough */
    tg_body_reorder(io->r.b, io->r.s, io->g->bmap, io->g->bperm, io->g->scratch);
    if (tg_body_map_spheres(&io->r))
        return -1;
    tg_body_place_spheres(&io->r); /* the packed values in the new order */
    /* the positions of this rebuild, which the scan below reads (three
     * arrays: fewer bytes per candidate than the packed values) */
    TG_FOR(m, i,
        S->x0[i] = S->kin[i].x;
        S->y0[i] = S->kin[i].y;
        S->z0[i] = S->kin[i].z;
    );

    tg_pairs *P = io->p;
    if (pairs_reserve_spheres(P, m) || scan_all(io, m))
        return -1;
    int np = P->start[m];
    P->n = np;
    P->ns = m;
    const int32_t *perm = io->g->perm;

    TG_FOR(m, i,
        int a = P->start[i], e = P->start[i + 1];
        for (int p = a; p < e; p++) {
            P->i[p] = i;
            P->jpid[p] = S->pid[P->j[p]];
        }
        /* insertion sort by partner pid: lists are short */
        for (int p = a + 1; p < e; p++) {
            uint32_t kp = P->jpid[p];
            int32_t kj = P->j[p];
            int q = p - 1;
            while (q >= a && P->jpid[q] > kp) {
                P->jpid[q + 1] = P->jpid[q];
                P->j[q + 1] = P->j[q];
                q--;
            }
            P->jpid[q + 1] = kp;
            P->j[q + 1] = kj;
        }
    );
    double t_hist = tg_now();
    /* which pairs were in contact: those the old list of the same sphere
     * holds, with the index of their spring there (into rlist, free until
     * the reverse index below) */
    int32_t *from = P->rlist;
    TG_FOR(m, i,
        int a = P->start[i], e = P->start[i + 1];
        int o = perm[i];
        int oa = 0, oe = 0;
        if (o < O->ns) { /* spheres added since have no old list */
            oa = O->start[o];
            oe = O->start[o + 1];
        }
        for (int p = a; p < e; p++) {
            while (oa < oe && O->jpid[oa] < P->jpid[p])
                oa++;
            from[p] = oa < oe && O->jpid[oa] == P->jpid[p] ? oa : -1;
        }
    );
    /* the springs go with the part in contact */
    if (split_apart(io, from))
        return -1;
    *io->t_history += tg_now() - t_hist;
    io->pold->xi = NULL; /* the records' memory again from here */
    io->pold->jpid = NULL;
    /* reverse index: for each sphere the pairs in which it is the partner,
     * in ascending pair order */
    tg_bucket(P->j, P->n, m, P->rstart, P->rlist);
    tg_bucket(io->q->j, io->q->n, m, io->q->rstart, io->q->rlist);
    return 0;
}
