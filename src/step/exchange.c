/* exchange.c: packing bodies with their spheres, wall histories and
 * springs, and laying a simulation out again from packed bodies
 * (exchange.h). */
#include "exchange.h"
#include "physics/body.h"
#include <stdlib.h>
#include <string.h>

/* The records of a packed body, one after another: a body_rec, its
 * sphere_recs in shape order, then its springs. Fixed layouts, so that a
 * buffer means the same on every rank of one build. */
typedef struct body_rec {
    int64_t id, key;
    int32_t shape, mat;
    int32_t nsph, nspring;
    int32_t ghost;
    int32_t list;      /* 0: no list block; 1: its spheres' pairs follow (TG_PACK_LIST); -1:
                          carried so, but added since the last rebuild (in no pair yet) */
    int32_t nlist_p, nlist_q; /* the block's pairs in the two parts */
    double mass;
    tg_vec3 inertia, pos, vel;
    tg_quat q;
    tg_vec3 angmom, force, torque;
} body_rec;

typedef struct sphere_rec {
    uint32_t pid;
    int32_t mat;
    int32_t near;      /* 1 if it has wall slots (near a wall at the last rebuild) */
    int32_t pad;
    double rad, mass;
    tg_sphkin kin;
    double x0, y0, z0;
    int32_t wkey[TG_WALL_SLOTS];
    double wxi[3 * TG_WALL_SLOTS];
} sphere_rec;

/* An entry of a list block: a pair in which the body's sphere is the owner
 * (the lower pid), in list order (by partner pid): in the part in contact
 * (flag: its contact flag, xi its spring) or the part apart (flag: 1 if it
 * is a late contact, xi its spring then). Before them, per sphere, its
 * counts in the two parts (int32 each). */
typedef struct list_rec {
    uint32_t jpid;
    int32_t flag;
    double xi[3];
} list_rec;

/* A pair's spring, under the sphere of lower pid (the list's canonical
 * form): the spring of lo relative to hi. */
typedef struct spring_rec {
    uint32_t lo, hi;
    double xi[3];
} spring_rec;

void tg_exchange_free(tg_xbuf *buf)
{
    free(buf->p);
    memset(buf, 0, sizeof *buf);
}

int tg_exchange_put(tg_xbuf *buf, const void *v, size_t n)
{
    if (tg_grow((void **)&buf->p, &buf->cap, buf->n + n, 1))
        return -1;
    memcpy(buf->p + buf->n, v, n);
    buf->n += n;
    return 0;
}

/* 1 if the list holds sphere s: not added since the last rebuild (new
 * bodies come after the others, in no pair yet). */
static int listed(const tg_sim *sim, int s)
{
    return sim->p.start && s < sim->p.ns;
}

/* Calls f(ctx, lo, hi, xi) for every pair in contact that sphere s is in:
 * its own pairs (the part in contact, then the late contacts of the part
 * apart), then those in which it is the partner. */
typedef int (*spring_fn)(void *ctx, uint32_t lo, uint32_t hi, const double *xi);
static int each_spring(const tg_sim *sim, int s, spring_fn f, void *ctx)
{
    const tg_pairs *P = &sim->p, *Q = &sim->q;
    const tg_late *L = &sim->late;
    const tg_spheres *S = &sim->s;
    if (!listed(sim, s)) /* added since the last rebuild: in no pair yet */
        return 0;
    const int late = Q->start && Q->ns == P->ns && L->n > 0;
    for (int p = P->start[s]; p < P->start[s + 1]; p++)
        if (P->touch[p] && f(ctx, S->pid[s], P->jpid[p], P->xi + 3 * (size_t)p))
            return -1;
    if (late)
        for (int q = Q->start[s]; q < Q->start[s + 1]; q++)
            if (L->hit[q] && f(ctx, S->pid[s], Q->jpid[q], tg_late_xi(L, q)))
                return -1;
    for (int r = P->rstart[s]; r < P->rstart[s + 1]; r++) {
        const int p = P->rlist[r];
        if (P->touch[p] && f(ctx, S->pid[P->i[p]], S->pid[s], P->xi + 3 * (size_t)p))
            return -1;
    }
    if (late)
        for (int r = Q->rstart[s]; r < Q->rstart[s + 1]; r++) {
            const int q = Q->rlist[r];
            if (L->hit[q] && f(ctx, S->pid[Q->i[q]], S->pid[s], tg_late_xi(L, q)))
                return -1;
        }
    return 0;
}

static int count_spring(void *ctx, uint32_t lo, uint32_t hi, const double *xi)
{
    (void)lo, (void)hi, (void)xi;
    ++*(int32_t *)ctx;
    return 0;
}

static int put_spring(void *ctx, uint32_t lo, uint32_t hi, const double *xi)
{
    spring_rec r = {lo, hi, {xi[0], xi[1], xi[2]}};
    return tg_exchange_put(ctx, &r, sizeof r);
}


/* The list block of body b's spheres (list_rec), or its pair counts
 * (out NULL). */
static int put_list(const tg_sim *sim, int b, tg_xbuf *out, int32_t *np, int32_t *nq)
{
    const tg_pairs *P = &sim->p, *Q = &sim->q;
    const tg_late *L = &sim->late;
    const tg_bodies *B = &sim->b;
    const int32_t *sph = B->sph_of + B->first[b];
    const int n = sim->shapes[B->shape[b]]->n;
    const int hasq = Q->start && Q->ns == P->ns;
    *np = *nq = 0;
    for (int k = 0; k < n; k++) {
        const int s = sph[k];
        const int32_t c[2] = {P->start[s + 1] - P->start[s],
                              hasq ? Q->start[s + 1] - Q->start[s] : 0};
        *np += c[0];
        *nq += c[1];
        if (out && tg_exchange_put(out, c, sizeof c))
            return -1;
    }
    for (int k = 0; k < n && out; k++) {
        const int s = sph[k];
        for (int p = P->start[s]; p < P->start[s + 1]; p++) {
            list_rec r = {P->jpid[p], P->touch[p], {0, 0, 0}};
            memcpy(r.xi, P->xi + 3 * (size_t)p, sizeof r.xi);
            if (tg_exchange_put(out, &r, sizeof r))
                return -1;
        }
        for (int q = hasq ? Q->start[s] : 0; hasq && q < Q->start[s + 1]; q++) {
            const double *xi = L->n > 0 ? tg_late_xi(L, q) : NULL;
            list_rec r = {Q->jpid[q], xi != NULL, {0, 0, 0}};
            if (xi)
                memcpy(r.xi, xi, sizeof r.xi);
            if (tg_exchange_put(out, &r, sizeof r))
                return -1;
        }
    }
    return 0;
}

int tg_exchange_pack(const tg_sim *sim, int b, int64_t key, int how, tg_xbuf *buf)
{
    const int ghost = (how & TG_PACK_GHOST) != 0, with_list = (how & TG_PACK_LIST) != 0;
    const tg_bodies *B = &sim->b;
    const tg_spheres *S = &sim->s;
    const tg_shape *sh = sim->shapes[B->shape[b]];
    const int32_t *sph = B->sph_of + B->first[b];
    body_rec br;
    memset(&br, 0, sizeof br);
    br.id = B->id[b];
    br.key = key;
    br.ghost = ghost != 0;
    br.shape = B->shape[b];
    br.mat = B->mat[b];
    br.nsph = sh->n;
    const int in_list = sh->n > 0 && listed(sim, sph[0]);
    br.list = with_list ? (in_list ? 1 : -1) : 0;
    if (br.list == 1)
        put_list(sim, b, NULL, &br.nlist_p, &br.nlist_q);
    for (int k = 0; k < sh->n && !with_list; k++) /* the block holds the springs */
        each_spring(sim, sph[k], count_spring, &br.nspring);
    br.mass = B->mass[b];
    br.inertia = B->inertia[b];
    br.pos = B->pos[b];
    br.vel = B->vel[b];
    br.q = B->q[b];
    br.angmom = B->angmom[b];
    br.force = B->force[b];
    br.torque = B->torque[b];
    if (tg_exchange_put(buf, &br, sizeof br))
        return -1;
    for (int k = 0; k < sh->n; k++) {
        const int s = sph[k];
        sphere_rec r;
        memset(&r, 0, sizeof r);
        r.pid = S->pid[s];
        r.mat = S->mat[s];
        r.rad = S->rad[s];
        r.mass = S->mass[s];
        r.kin = S->kin[s];
        r.x0 = S->x0[s];
        r.y0 = S->y0[s];
        r.z0 = S->z0[s];
        const int n = S->near[s];
        r.near = n >= 0;
        for (int q = 0; q < TG_WALL_SLOTS; q++) {
            r.wkey[q] = n >= 0 ? S->wkey[(size_t)n * TG_WALL_SLOTS + q] : -1;
            for (int d = 0; d < 3; d++)
                r.wxi[3 * q + d] = n >= 0 ? S->wxi[3 * ((size_t)n * TG_WALL_SLOTS + q) + d] : 0.0;
        }
        if (tg_exchange_put(buf, &r, sizeof r))
            return -1;
    }
    for (int k = 0; k < sh->n && !with_list; k++)
        if (each_spring(sim, sph[k], put_spring, buf))
            return -1;
    int32_t np, nq;
    if (br.list == 1 && put_list(sim, b, buf, &np, &nq))
        return -1;
    buf->nbodies++;
    return 0;
}

/* Where a packed body lies, and its key. */
typedef struct body_ref {
    int64_t key;
    const unsigned char *at;
} body_ref;

static int by_key(const void *a, const void *b)
{
    const int64_t x = ((const body_ref *)a)->key, y = ((const body_ref *)b)->key;
    return (x > y) - (x < y);
}

/* A spring with the local index of its owner sphere. */
typedef struct spring_at {
    int32_t owner;
    uint32_t hi;
    const double *xi;
} spring_at;

static int by_owner_partner(const void *a, const void *b)
{
    const spring_at *x = a, *y = b;
    if (x->owner != y->owner)
        return (x->owner > y->owner) - (x->owner < y->owner);
    return (x->hi > y->hi) - (x->hi < y->hi);
}

typedef struct pid_at {
    uint32_t pid;
    int32_t s;
} pid_at;

static int by_pid(const void *a, const void *b)
{
    const uint32_t x = ((const pid_at *)a)->pid, y = ((const pid_at *)b)->pid;
    return (x > y) - (x < y);
}

/* The bytes of a packed body's list block. */
static size_t list_bytes(const body_rec *br)
{
    return br->list == 1 ? (size_t)br->nsph * 2 * sizeof(int32_t) +
                               ((size_t)br->nlist_p + (size_t)br->nlist_q) * sizeof(list_rec)
                         : 0;
}

static int adopt_lists(tg_sim *sim, const body_ref *refs, int m, const pid_at *pids);

/* tg_exchange_unpack, or (adopt) tg_exchange_adopt. */
static int unpack(tg_sim *sim, const tg_xbuf *bufs, int nbuf, int adopt)
{
    size_t cap = 0;
    body_ref *refs = NULL;
    /* the bodies of every buffer, walked record by record */
    int m = 0, ns = 0, nsp = 0, st = 0;
    for (int k = 0; k < nbuf && !st; k++) {
        const unsigned char *p = bufs[k].p, *end = p + bufs[k].n;
        const int nbk = bufs[k].nbodies;
        for (int j = 0; nbk < 0 ? p < end : j < nbk; j++) {
            if (tg_grow((void **)&refs, &cap, (size_t)m + 2, sizeof *refs)) {
                st = -1;
                break;
            }
            body_rec br;
            if ((size_t)(end - p) < sizeof br) {
                st = -2;
                break;
            }
            memcpy(&br, p, sizeof br);
            const size_t len = sizeof br + (size_t)br.nsph * sizeof(sphere_rec) +
                               (size_t)br.nspring * sizeof(spring_rec) + list_bytes(&br);
            if (br.shape < 0 || br.shape >= sim->nshapes || br.mat < 0 || br.mat >= sim->nmat ||
                br.nsph != sim->shapes[br.shape]->n || br.nspring < 0 || br.nlist_p < 0 ||
                br.nlist_q < 0 || br.list < -1 || br.list > 1 || (adopt && br.list == 0) ||
                (size_t)(end - p) < len) {
                st = -2;
                break;
            }
            refs[m].key = br.key;
            refs[m].at = p;
            m++;
            ns += br.nsph;
            nsp += br.nspring;
            p += len;
        }
    }
    if (st || (nbuf > 0 && !refs && tg_grow((void **)&refs, &cap, 1, sizeof *refs))) {
        free(refs);
        return st ? st : -1;
    }
    if (!refs)
        return -1;
    qsort(refs, (size_t)m, sizeof *refs, by_key);
    tg_bodies *B = &sim->b;
    tg_spheres *S = &sim->s;
    int nnear = 0;
    if (tg_body_reserve(B, m + 1) || tg_spheres_reserve(S, ns + 1)) {
        free(refs);
        return -1;
    }
    B->n = 0;
    S->n = 0;
    for (int k = 0; k < m; k++) { /* wall slots: one set per near sphere */
        body_rec br;
        memcpy(&br, refs[k].at, sizeof br);
        for (int j = 0; j < br.nsph; j++) {
            sphere_rec r;
            memcpy(&r, refs[k].at + sizeof br + (size_t)j * sizeof r, sizeof r);
            nnear += r.near != 0;
        }
    }
    if (tg_wall_history_reserve(S, nnear + 1, 0)) {
        free(refs);
        return -1;
    }
    spring_at *sp = malloc(((size_t)nsp + 1) * sizeof *sp);
    pid_at *pids = malloc(((size_t)ns + 1) * sizeof *pids);
    if (!sp || !pids) {
        free(refs);
        free(sp);
        free(pids);
        return -1;
    }
    int nn = 0, n_sp = 0;
    for (int k = 0; k < m; k++) {
        body_rec br;
        memcpy(&br, refs[k].at, sizeof br);
        const int b = B->n++;
        B->id[b] = br.id;
        B->shape[b] = br.shape;
        B->mat[b] = br.mat;
        B->mass[b] = br.mass;
        B->inertia[b] = br.inertia;
        tg_body_derive(B, b);
        B->pos[b] = br.pos;
        B->vel[b] = br.vel;
        B->q[b] = br.q;
        B->angmom[b] = br.angmom;
        B->force[b] = br.force;
        B->torque[b] = br.torque;
        B->ghost[b] = (uint8_t)br.ghost;
        const unsigned char *p = refs[k].at + sizeof br;
        for (int j = 0; j < br.nsph; j++, p += sizeof(sphere_rec)) {
            sphere_rec r;
            memcpy(&r, p, sizeof r);
            const int s = S->n++;
            S->pid[s] = r.pid;
            S->body[s] = b;
            S->local[s] = j;
            S->mat[s] = r.mat;
            S->rad[s] = r.rad;
            S->mass[s] = r.mass;
            S->kin[s] = r.kin;
            S->x0[s] = r.x0;
            S->y0[s] = r.y0;
            S->z0[s] = r.z0;
            S->near[s] = r.near ? nn : -1;
            if (r.near) {
                memcpy(S->wkey + (size_t)nn * TG_WALL_SLOTS, r.wkey, sizeof r.wkey);
                memcpy(S->wxi + (size_t)nn * 3 * TG_WALL_SLOTS, r.wxi, sizeof r.wxi);
                nn++;
            }
            pids[s].pid = r.pid;
            pids[s].s = s;
        }
        for (int j = 0; j < br.nspring; j++, p += sizeof(spring_rec)) {
            const spring_rec *r = (const spring_rec *)(const void *)p;
            sp[n_sp].owner = (int32_t)r->lo; /* a pid until mapped below */
            sp[n_sp].hi = r->hi;
            sp[n_sp].xi = r->xi;
            n_sp++;
        }
    }
    S->nnear = nn;
    const tg_rigid rig = tg_sim_rigid(sim);
    if (tg_body_map_spheres(&rig)) {
        free(refs);
        free(sp);
        free(pids);
        return -1;
    }
    if (adopt) { /* the lists as packed: no rebuild */
        qsort(pids, (size_t)S->n, sizeof *pids, by_pid);
        st = adopt_lists(sim, refs, m, pids);
        free(refs);
        free(sp);
        free(pids);
        return st;
    }
    free(refs);
    /* each spring under its owner's index here; a pair whose owner is not
     * here cannot form here, and a pair packed with both its bodies comes
     * twice, alike: one of each is kept */
    qsort(pids, (size_t)S->n, sizeof *pids, by_pid);
    int kept = 0;
    for (int k = 0; k < n_sp; k++) {
        const pid_at key = {(uint32_t)sp[k].owner, 0};
        const pid_at *f = bsearch(&key, pids, (size_t)S->n, sizeof *pids, by_pid);
        if (f) {
            sp[kept] = sp[k];
            sp[kept].owner = f->s;
            kept++;
        }
    }
    free(pids);
    qsort(sp, (size_t)kept, sizeof *sp, by_owner_partner);
    int u = 0;
    for (int k = 0; k < kept; k++)
        if (u == 0 || sp[k].owner != sp[u - 1].owner || sp[k].hi != sp[u - 1].hi)
            sp[u++] = sp[k];
    /* the previous list's contacts (pold), as the rebuild reads them: per
     * sphere, by partner pid; their springs and pids in the records' memory,
     * which is free until the rebuild's schedule (space/grid.h, tg_grid_io) */
    tg_pairs *O = &sim->pold;
    tg_sched *K = &sim->sched;
    size_t cap_s = (size_t)O->cap_s;
    const size_t need = ((size_t)u * (3 * sizeof(double) + sizeof(uint32_t))) / sizeof(double) + 1;
    if (tg_grow((void **)&O->start, &cap_s, (size_t)S->n + 1, sizeof *O->start) ||
        tg_grow((void **)&K->rec, &K->cap_rec, need, sizeof(double))) {
        free(sp);
        return -1;
    }
    O->cap_s = (int)cap_s;
    K->rpt = NULL; /* the records' layout is gone until the rebuild's schedule */
    K->np = -1;
    O->xi = K->rec;
    O->jpid = (uint32_t *)(K->rec + 3 * (size_t)u);
    memset(O->start, 0, ((size_t)S->n + 1) * sizeof *O->start);
    for (int k = 0; k < u; k++) {
        O->start[sp[k].owner + 1]++;
        O->jpid[k] = sp[k].hi;
        memcpy(O->xi + 3 * (size_t)k, sp[k].xi, 3 * sizeof(double));
    }
    for (int s = 0; s < S->n; s++)
        O->start[s + 1] += O->start[s];
    O->n = u;
    O->ns = S->n;
    free(sp);
    /* the lists refer to the old layout: the rebuild makes them anew from
     * pold, and the late contacts begin anew with it */
    sim->p.ns = sim->q.ns = -1;
    sim->late.n = 0;
    sim->pold_ready = 1;
    sim->need_rebuild = 1;
    return 0;
}

int tg_exchange_unpack(tg_sim *sim, const tg_xbuf *bufs, int nbuf)
{
    return unpack(sim, bufs, nbuf, 0);
}

int tg_exchange_adopt(tg_sim *sim, const tg_xbuf *bufs, int nbuf)
{
    return unpack(sim, bufs, nbuf, 1);
}

/* The pair of list entry r of sphere s, into part P at k (its spring and
 * flag where P has them); 0, or -2 if the partner is not here. */
static int adopt_pair(tg_pairs *P, int k, int s, const list_rec *r, const pid_at *pids, int ns,
                      int springs)
{
    const pid_at key = {r->jpid, 0};
    const pid_at *f = bsearch(&key, pids, (size_t)ns, sizeof *pids, by_pid);
    if (!f)
        return -2;
    P->i[k] = s;
    P->j[k] = f->s;
    P->jpid[k] = r->jpid;
    if (springs) {
        memcpy(P->xi + 3 * (size_t)k, r->xi, sizeof r->xi);
        P->touch[k] = (uint8_t)(r->flag != 0);
    }
    return 0;
}

/* The two parts of the list and the late contacts from the bodies' list
 * blocks (refs, in key order; pids sorted): the bodies in the list first,
 * then those added since, as one process holds them. */
static int adopt_lists(tg_sim *sim, const body_ref *refs, int m, const pid_at *pids)
{
    tg_pairs *P = &sim->p, *Q = &sim->q;
    const tg_spheres *S = &sim->s;
    long np = 0, nq = 0;
    int ns = 0, k = 0;
    for (; k < m; k++) { /* the bodies in the list, then none */
        body_rec br;
        memcpy(&br, refs[k].at, sizeof br);
        if (br.list != 1)
            break;
        np += br.nlist_p;
        nq += br.nlist_q;
        ns += br.nsph;
    }
    for (int r = k; r < m; r++) {
        body_rec br;
        memcpy(&br, refs[r].at, sizeof br);
        if (br.list == 1)
            return -2;
    }
    if (np > INT32_MAX || nq > INT32_MAX || tg_grid_pairs_reserve(P, ns, (int)np, 1) ||
        tg_grid_pairs_reserve(Q, ns, (int)nq, 0))
        return -1;
    int32_t *late_q = malloc(((size_t)nq + 1) * sizeof *late_q);
    double *late_xi = malloc((3 * (size_t)nq + 1) * sizeof *late_xi);
    int st = late_q && late_xi ? 0 : -1, nl = 0, s = 0, kp = 0, kq = 0;
    P->start[0] = Q->start[0] = 0;
    for (int b = 0; b < k && !st; b++) {
        body_rec br;
        memcpy(&br, refs[b].at, sizeof br);
        const unsigned char *cnt = refs[b].at + sizeof br + (size_t)br.nsph * sizeof(sphere_rec);
        const unsigned char *e = cnt + (size_t)br.nsph * 2 * sizeof(int32_t);
        for (int j = 0; j < br.nsph && !st; j++, s++) {
            int32_t c[2];
            memcpy(c, cnt + (size_t)j * sizeof c, sizeof c);
            for (int x = 0; x < c[0] && !st; x++, e += sizeof(list_rec), kp++) {
                list_rec r;
                memcpy(&r, e, sizeof r);
                st = kp < np ? adopt_pair(P, kp, s, &r, pids, S->n, 1) : -2;
            }
            for (int x = 0; x < c[1] && !st; x++, e += sizeof(list_rec), kq++) {
                list_rec r;
                memcpy(&r, e, sizeof r);
                st = kq < nq ? adopt_pair(Q, kq, s, &r, pids, S->n, 0) : -2;
                if (!st && r.flag) {
                    late_q[nl] = kq;
                    memcpy(late_xi + 3 * (size_t)nl, r.xi, sizeof r.xi);
                    nl++;
                }
            }
            P->start[s + 1] = kp;
            Q->start[s + 1] = kq;
        }
    }
    if (!st && (kp != np || kq != nq))
        st = -2;
    if (!st) {
        P->n = kp;
        Q->n = kq;
        P->ns = Q->ns = ns;
        tg_bucket(P->j, P->n, ns, P->rstart, P->rlist);
        tg_bucket(Q->j, Q->n, ns, Q->rstart, Q->rlist);
        st = tg_late_set(&sim->late, Q->n, nl, late_q, late_xi);
    }
    free(late_q);
    free(late_xi);
    tg_sched *K = &sim->sched;
    K->rpt = NULL; /* the records' layout is made by tg_contact_prepare */
    K->np = -1;
    sim->pold_ready = 0;
    return st;
}
