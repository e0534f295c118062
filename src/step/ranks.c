/* ranks.c: a simulation spread over MPI ranks (ranks.h). */
#include "ranks.h"
#include "exchange.h"
#include "core/hash.h"
#include "physics/body.h"
#include "space/wall.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* A ghost's state as its owner sends it every step. */
typedef struct ghost_rec {
    tg_vec3 pos, vel;
    tg_quat q;
    tg_vec3 angmom;
} ghost_rec;

struct tg_rankstate {
    tg_comm *comm;
    int np, me;
    int *cut;           /* np + 1 cell layers: rank r's slab is [cut[r], cut[r + 1]) */
    double halo;        /* how far past its slab a rank needs others' spheres */
    int64_t key0;       /* the first key of this rank's bodies (the whole bed's order) */
    int nkeyed;         /* bodies held at the last rebuild (or gather); those after them
                           were added since, on rank 0: keyed after the whole bed */
    int64_t nglobal;    /* bodies in the whole bed at the last rebuild (or gather) */
    int64_t nsph;       /* spheres in the whole bed, as one process counts them */
    int gathered;       /* rank 0 holds every body, with the list, since the last
                           rebuild (tg_ranks_use, tg_ranks_gather) */
    int nown_sph, nghost_sph; /* spheres of its own bodies and of its ghosts, since
                                 the last rebuild (for the counts) */
    /* the ghosts' state, fixed at each rebuild: to rank r the bodies
     * send[sstart[r] .. sstart[r + 1]), from rank s into the bodies
     * recv[rstart[s] .. rstart[s + 1]), both in the bed's order */
    int32_t *send, *recv;
    int *sstart, *rstart;
    size_t send_cap, recv_cap;
    /* byte buffers of the exchanges */
    tg_xbuf *out;        /* one per rank */
    const unsigned char **outp;
    size_t *outn, *inn, *inoff;
    unsigned char *in;
    size_t in_cap;
    tg_ranks_counts counts;
};

static int layer_owner(const struct tg_rankstate *R, int layer)
{
    int lo = 0, hi = R->np - 1; /* the last rank whose slab begins at or below */
    while (lo < hi) {
        const int mid = (lo + hi + 1) / 2;
        if (R->cut[mid] <= layer)
            lo = mid;
        else
            hi = mid - 1;
    }
    return lo;
}

/* 1 if body b has a sphere within rank r's slab widened by the halo. */
static int near_slab(const tg_sim *sim, const struct tg_rankstate *R, int b, int r)
{
    const tg_grid *G = &sim->g;
    const double zlo = r == 0 ? -INFINITY : G->lo[2] + R->cut[r] * G->cell - R->halo;
    const double zhi = r == R->np - 1 ? INFINITY : G->lo[2] + R->cut[r + 1] * G->cell + R->halo;
    const tg_bodies *B = &sim->b;
    const int32_t *sph = B->sph_of + B->first[b];
    const int n = sim->shapes[B->shape[b]]->n;
    for (int k = 0; k < n; k++) {
        const double z = sim->s.kin[sph[k]].z;
        if (z >= zlo && z <= zhi)
            return 1;
    }
    return 0;
}

/* No bodies, and an empty list that steps (a rank that holds nothing). */
static int clear_bed(tg_sim *sim)
{
    sim->b.n = 0;
    sim->s.n = 0;
    sim->s.nnear = 0;
    tg_pairs *part[2] = {&sim->p, &sim->q};
    for (int k = 0; k < 2; k++) {
        if (tg_grid_pairs_reserve(part[k], 0, 0, k == 0))
            return -1;
        part[k]->n = part[k]->ns = 0;
        part[k]->start[0] = part[k]->rstart[0] = 0;
    }
    sim->pold_ready = 0;
    return tg_late_clear(&sim->late, 0);
}

int tg_ranks_use(tg_sim *sim, tg_comm *comm)
{
    struct tg_rankstate *R = calloc(1, sizeof *R);
    if (!R)
        return -1;
    R->comm = comm;
    R->np = tg_comm_size(comm);
    R->me = tg_comm_rank(comm);
    const size_t np = (size_t)R->np;
    R->cut = calloc(np + 1, sizeof *R->cut);
    R->sstart = calloc(np + 1, sizeof *R->sstart);
    R->rstart = calloc(np + 1, sizeof *R->rstart);
    R->out = calloc(np, sizeof *R->out);
    R->outp = calloc(np, sizeof *R->outp);
    R->outn = calloc(np, sizeof *R->outn);
    R->inn = calloc(np, sizeof *R->inn);
    R->inoff = calloc(np, sizeof *R->inoff);
    sim->ranks = R;
    if (!R->cut || !R->sstart || !R->rstart || !R->out || !R->outp || !R->outn || !R->inn ||
        !R->inoff)
        return -1;
    double reach = 0.0; /* the largest cluster's reach from its centre */
    for (int k = 0; k < sim->nshapes; k++)
        reach = sim->shapes[k]->bound_radius > reach ? sim->shapes[k]->bound_radius : reach;
    if (!(sim->par.skin > 0.0))
        sim->par.skin = 0.2 * (sim->rmax > 0 ? sim->rmax : 1.0);
    R->halo = reach + 2.0 * sim->rmax + sim->par.skin;
    /* rank 0 keeps the bed as it is, list and all, and steps it alone until
     * the first rebuild sends each body to its slab; its state (whether a
     * rebuild is due, whether the forces are those of the state) is the
     * run's on every rank */
    int64_t v[4] = {sim->b.n, sim->s.n, sim->need_rebuild, sim->forces_valid};
    if (R->me > 0) {
        v[0] = v[1] = v[2] = v[3] = 0;
        if (clear_bed(sim))
            return -1;
    }
    tg_comm_sum_long(comm, v, 4);
    R->nglobal = v[0];
    R->nsph = v[1];
    sim->need_rebuild = (int)v[2];
    sim->forces_valid = (int)v[3];
    R->nkeyed = sim->b.n;
    R->key0 = R->me > 0 ? R->nglobal : 0;
    R->gathered = 1;
    return 0;
}

void tg_ranks_free(tg_sim *sim)
{
    struct tg_rankstate *R = sim->ranks;
    if (!R)
        return;
    for (int r = 0; R->out && r < R->np; r++)
        tg_exchange_free(&R->out[r]);
    free(R->cut); free(R->send); free(R->recv); free(R->sstart); free(R->rstart);
    free(R->out); free(R->outp); free(R->outn); free(R->inn); free(R->inoff); free(R->in);
    free(R);
    sim->ranks = NULL;
}

int tg_ranks_any(tg_sim *sim, int v)
{
    int64_t x = v != 0;
    tg_comm_max_long(sim->ranks->comm, &x, 1);
    return x != 0;
}

/* The slabs' cuts: whole cell layers, each rank's holding as nearly as can
 * be an equal share of the spheres, by their bodies' centres. */
static int set_cuts(tg_sim *sim)
{
    struct tg_rankstate *R = sim->ranks;
    const tg_grid *G = &sim->g;
    const int nl = G->dim[2];
    int64_t *h = calloc((size_t)nl + 1, sizeof *h);
    if (!h)
        return -1;
    const tg_bodies *B = &sim->b;
    for (int b = 0; b < B->n; b++)
        if (!B->ghost[b] && B->mass[b] > 0.0)
            h[tg_grid_layer(G, B->pos[b].z)] += sim->shapes[B->shape[b]]->n;
    tg_comm_sum_long(R->comm, h, nl);
    int64_t total = 0;
    for (int l = 0; l < nl; l++)
        total += h[l];
    R->cut[0] = 0;
    int64_t cum = 0;
    int l = 0;
    for (int r = 1; r < R->np; r++) {
        const int64_t want = total * r / R->np;
        while (l < nl && cum + h[l] <= want)
            cum += h[l++];
        R->cut[r] = l;
    }
    R->cut[R->np] = nl;
    free(h);
    return 0;
}

/* The bodies received by the last exchange, laid out by take (tg_exchange_unpack
 * or tg_exchange_adopt): the buffers' body counts are found by walking
 * them (exchange.c checks every record). */
static int take_received(tg_sim *sim, int (*take)(tg_sim *, const tg_xbuf *, int))
{
    struct tg_rankstate *R = sim->ranks;
    tg_xbuf *in = calloc((size_t)R->np, sizeof *in);
    if (!in)
        return -1;
    for (int s = 0; s < R->np; s++) {
        in[s].p = R->in + R->inoff[s];
        in[s].n = R->inn[s];
        in[s].nbodies = -1; /* as many as it holds */
    }
    const int st = take(sim, in, R->np);
    free(in);
    return st;
}

int tg_ranks_exchange(tg_sim *sim, double box[6], long *nsph)
{
    struct tg_rankstate *R = sim->ranks;
    const double t0 = tg_now();
    tg_bodies *B = &sim->b;
    const tg_spheres *S = &sim->s;
    /* the bed's box and sphere count, as one process's rebuild takes them:
     * every sphere not yet dropped counts, the live ones make the box */
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    int64_t n = 0;
    for (int s = 0; s < S->n; s++) {
        if (B->ghost[S->body[s]])
            continue;
        n++;
        if (B->mass[S->body[s]] > 0.0) {
            const tg_sphkin *k = &S->kin[s];
            const double c[3] = {k->x, k->y, k->z};
            for (int d = 0; d < 3; d++) {
                lo[d] = c[d] < lo[d] ? c[d] : lo[d];
                hi[d] = c[d] > hi[d] ? c[d] : hi[d];
            }
        }
    }
    tg_comm_min(R->comm, lo, 3);
    tg_comm_max(R->comm, hi, 3);
    tg_comm_sum_long(R->comm, &n, 1);
    memcpy(box, lo, sizeof lo);
    memcpy(box + 3, hi, sizeof hi);
    *nsph = (long)n;
    tg_grid_geometry(&sim->g, lo, hi, (long)n, sim->rmax, sim->par.skin);
    if (set_cuts(sim))
        return -1;
    /* every owned live body to its owner and, as a ghost, to every other
     * rank it is near; its key its place in the bed's order */
    for (int r = 0; r < R->np; r++) {
        R->out[r].n = 0;
        R->out[r].nbodies = 0;
    }
    int64_t cur[2];
    tg_ranks_key_cursor(sim, cur);
    for (int b = 0; b < B->n; b++) {
        if (B->ghost[b])
            continue;
        const int64_t k = tg_ranks_next_key(sim, b, cur);
        if (!(B->mass[b] > 0.0)) /* removed: the rebuild would drop it */
            continue;
        const int own = layer_owner(R, tg_grid_layer(&sim->g, B->pos[b].z));
        R->counts.migrated += own != R->me;
        for (int r = 0; r < R->np; r++)
            if ((r == own || near_slab(sim, R, b, r)) &&
                tg_exchange_pack(sim, b, k, r != own ? TG_PACK_GHOST : 0, &R->out[r]))
                return -1;
    }
    for (int r = 0; r < R->np; r++) {
        R->outp[r] = R->out[r].p;
        R->outn[r] = R->out[r].n;
    }
    if (tg_comm_exchange(R->comm, (const unsigned char *const *)R->outp, R->outn, &R->in,
                         &R->in_cap, R->inn, R->inoff))
        return -1;
    const int st = take_received(sim, tg_exchange_unpack);
    R->counts.seconds_rebuild += tg_now() - t0;
    R->counts.rebuilds++;
    R->gathered = 0;
    return st ? -1 : 0;
}

int tg_ranks_after_rebuild(tg_sim *sim)
{
    struct tg_rankstate *R = sim->ranks;
    const tg_bodies *B = &sim->b;
    int64_t mine = 0;
    R->nown_sph = R->nghost_sph = 0;
    for (int b = 0; b < B->n; b++) {
        mine += !B->ghost[b];
        *(B->ghost[b] ? &R->nghost_sph : &R->nown_sph) += sim->shapes[B->shape[b]]->n;
    }
    R->key0 = tg_comm_exscan(R->comm, mine);
    int64_t all[2] = {mine, R->nown_sph};
    tg_comm_sum_long(R->comm, all, 2);
    R->nkeyed = B->n;
    R->nglobal = all[0];
    R->nsph = all[1];
    /* who sends which ghost's state: each side in its own order, which is
     * the bed's order for both */
    size_t ns = 0, nr = 0;
    for (int b = 0; b < B->n; b++) {
        if (B->ghost[b]) {
            nr++;
            continue;
        }
        for (int r = 0; r < R->np; r++)
            ns += r != R->me && near_slab(sim, R, b, r);
    }
    if (tg_grow((void **)&R->send, &R->send_cap, ns + 1, sizeof *R->send) ||
        tg_grow((void **)&R->recv, &R->recv_cap, nr + 1, sizeof *R->recv))
        return -1;
    size_t k = 0;
    for (int r = 0; r < R->np; r++) {
        R->sstart[r] = (int)k;
        for (int b = 0; b < B->n && r != R->me; b++)
            if (!B->ghost[b] && near_slab(sim, R, b, r))
                R->send[k++] = b;
    }
    R->sstart[R->np] = (int)k;
    k = 0;
    for (int s = 0; s < R->np; s++) {
        R->rstart[s] = (int)k;
        for (int b = 0; b < B->n; b++)
            if (B->ghost[b] && layer_owner(R, tg_grid_layer(&sim->g, B->pos[b].z)) == s)
                R->recv[k++] = b;
    }
    R->rstart[R->np] = (int)k;
    return k == nr ? 0 : -1;
}

int tg_ranks_refresh(tg_sim *sim, int *moved)
{
    struct tg_rankstate *R = sim->ranks;
    const double t0 = tg_now();
    tg_bodies *B = &sim->b;
    for (int r = 0; r < R->np; r++) {
        tg_xbuf *o = &R->out[r];
        o->n = 0;
        for (int k = R->sstart[r]; k < R->sstart[r + 1]; k++) {
            const int b = R->send[k];
            const ghost_rec g = {B->pos[b], B->vel[b], B->q[b], B->angmom[b]};
            if (tg_exchange_put(o, &g, sizeof g))
                return -1;
        }
        R->outp[r] = o->p;
        R->outn[r] = o->n;
    }
    if (tg_comm_exchange(R->comm, (const unsigned char *const *)R->outp, R->outn, &R->in,
                         &R->in_cap, R->inn, R->inoff))
        return -1;
    for (int s = 0; s < R->np; s++) {
        const int n = R->rstart[s + 1] - R->rstart[s];
        if (R->inn[s] != (size_t)n * sizeof(ghost_rec))
            return -1;
        for (int k = 0; k < n; k++) {
            ghost_rec g;
            memcpy(&g, R->in + R->inoff[s] + (size_t)k * sizeof g, sizeof g);
            const int b = R->recv[R->rstart[s] + k];
            B->pos[b] = g.pos;
            B->vel[b] = g.vel;
            B->q[b] = g.q;
            B->angmom[b] = g.angmom;
        }
    }
    const tg_rigid rig = tg_sim_rigid(sim);
    tg_body_place_list(&rig, R->recv, R->rstart[R->np]);
    *moved = tg_ranks_any(sim, *moved);
    R->counts.steps++;
    R->counts.ghost_bodies += R->rstart[R->np];
    R->counts.ghost_spheres += R->nghost_sph;
    R->counts.owned_spheres += R->nown_sph;
    R->counts.seconds_refresh += tg_now() - t0;
    return 0;
}

tg_comm *tg_ranks_comm(const tg_sim *sim) { return sim->ranks ? sim->ranks->comm : NULL; }

void tg_ranks_get_counts(const tg_sim *sim, tg_ranks_counts *out)
{
    if (sim->ranks)
        *out = sim->ranks->counts;
    else
        memset(out, 0, sizeof *out);
}

/* One body's state for the hash, in a fixed layout. */
typedef struct hash_rec {
    int64_t id;
    tg_vec3 pos, vel;
    tg_quat q;
    tg_vec3 angmom, force, torque;
} hash_rec;

static int by_id(const void *a, const void *b)
{
    const int64_t x = ((const hash_rec *)a)->id, y = ((const hash_rec *)b)->id;
    return (x > y) - (x < y);
}

uint64_t tg_ranks_body_hash(tg_sim *sim)
{
    struct tg_rankstate *R = sim->ranks;
    tg_comm *comm = R ? R->comm : NULL;
    const int np = tg_comm_size(comm), me = tg_comm_rank(comm);
    const tg_bodies *B = &sim->b;
    hash_rec *mine = malloc(((size_t)B->n + 1) * sizeof *mine);
    const unsigned char **send = calloc((size_t)np, sizeof *send);
    size_t *sn = calloc((size_t)np, sizeof *sn), *rn = calloc((size_t)np, sizeof *rn),
           *ro = calloc((size_t)np, sizeof *ro);
    uint64_t h = 0;
    unsigned char *in = NULL;
    size_t in_cap = 0;
    if (!mine || !send || !sn || !rn || !ro)
        goto done;
    int n = 0;
    for (int b = 0; b < B->n; b++)
        if (!B->ghost[b] && B->mass[b] > 0.0)
            mine[n++] = (hash_rec){B->id[b], B->pos[b], B->vel[b], B->q[b],
                                   B->angmom[b], B->force[b], B->torque[b]};
    send[0] = (const unsigned char *)mine; /* all to rank 0 */
    sn[0] = (size_t)n * sizeof *mine;
    if (tg_comm_exchange(comm, send, sn, &in, &in_cap, rn, ro))
        goto done;
    if (me == 0) {
        size_t total = 0;
        for (int s = 0; s < np; s++)
            total += rn[s];
        /* the ranks' parts lie one after another from offset 0 */
        hash_rec *all = (hash_rec *)(void *)in;
        const size_t m = total / sizeof *all;
        qsort(all, m, sizeof *all, by_id);
        h = tg_fnv1a(TG_FNV_START, &sim->t, sizeof sim->t);
        h = tg_fnv1a(h, all, m * sizeof *all);
    }
done:
    free(mine); free(send); free(sn); free(rn); free(ro); free(in);
    return h;
}

void tg_ranks_adopt_new(tg_sim *sim, int n0)
{
    struct tg_rankstate *R = sim->ranks;
    if (!R)
        return;
    tg_bodies *B = &sim->b;
    for (int b = n0; b < B->n; b++) {
        B->ghost[b] = R->me != 0; /* dropped elsewhere at the coming rebuild */
        R->nsph += sim->shapes[B->shape[b]]->n;
    }
}

long tg_ranks_sphere_count(const tg_sim *sim)
{
    return sim->ranks ? (long)sim->ranks->nsph : (long)sim->s.n;
}

/* Sends the same bytes to every rank and receives every rank's, in rank
 * order, into R->in (R->inn, R->inoff). -1: out of memory. */
static int allgather(struct tg_rankstate *R, const void *p, size_t n)
{
    for (int r = 0; r < R->np; r++) {
        R->outp[r] = (const unsigned char *)p;
        R->outn[r] = n;
    }
    return tg_comm_exchange(R->comm, (const unsigned char *const *)R->outp, R->outn, &R->in,
                           &R->in_cap, R->inn, R->inoff);
}

int tg_ranks_allgather(tg_sim *sim, const void *p, size_t n, const unsigned char **all,
                       size_t *total)
{
    struct tg_rankstate *R = sim->ranks;
    if (!R) {
        *all = p;
        *total = n;
        return 0;
    }
    if (allgather(R, p, n))
        return -1;
    size_t t = 0;
    for (int r = 0; r < R->np; r++)
        t += R->inn[r];
    *all = R->in; /* the ranks' parts lie one after another from offset 0 */
    *total = t;
    return 0;
}

void tg_ranks_key_cursor(const tg_sim *sim, int64_t cursor[2])
{
    cursor[0] = sim->ranks ? sim->ranks->key0 : 0;
    cursor[1] = sim->ranks ? sim->ranks->nglobal : 0;
}

int64_t tg_ranks_next_key(const tg_sim *sim, int b, int64_t cursor[2])
{
    if (!sim->ranks)
        return b;
    return b < sim->ranks->nkeyed ? cursor[0]++ : cursor[1]++;
}

int tg_ranks_gather(tg_sim *sim)
{
    struct tg_rankstate *R = sim->ranks;
    if (!R || R->gathered)
        return 0;
    const double t0 = tg_now();
    const tg_bodies *B = &sim->b;
    const tg_spheres *S = &sim->s;
    tg_xbuf *o = &R->out[0];
    o->n = 0;
    o->nbodies = 0;
    /* what one process counts in its force pass: each pair under the rank
     * of its owner sphere, each wall contact under the sphere's */
    int64_t cnt[2] = {0, 0};
    int64_t cur[2];
    tg_ranks_key_cursor(sim, cur);
    const int hasq = sim->q.start && sim->q.ns == sim->p.ns && sim->late.n > 0;
    for (int b = 0; b < B->n; b++) {
        if (B->ghost[b])
            continue;
        if (tg_exchange_pack(sim, b, tg_ranks_next_key(sim, b, cur), TG_PACK_LIST, o))
            return -1;
        const int32_t *sph = B->sph_of + B->first[b];
        for (int j = 0, n = sim->shapes[B->shape[b]]->n; j < n; j++) {
            const int s = sph[j];
            if (s < sim->p.ns) {
                for (int p = sim->p.start[s]; p < sim->p.start[s + 1]; p++)
                    cnt[0] += sim->p.touch[p] != 0;
                for (int q = hasq ? sim->q.start[s] : 0; hasq && q < sim->q.start[s + 1]; q++)
                    cnt[0] += sim->late.hit[q];
            }
            for (int x = 0; S->near[s] >= 0 && x < TG_WALL_SLOTS; x++)
                cnt[1] += S->wkey[(size_t)S->near[s] * TG_WALL_SLOTS + x] >= 0;
        }
    }
    for (int r = 0; r < R->np; r++) {
        R->outp[r] = o->p;
        R->outn[r] = r == 0 ? o->n : 0;
    }
    if (tg_comm_exchange(R->comm, (const unsigned char *const *)R->outp, R->outn, &R->in,
                         &R->in_cap, R->inn, R->inoff))
        return -1;
    int st = R->me == 0 ? take_received(sim, tg_exchange_adopt) : clear_bed(sim);
    int64_t tot[2] = {sim->b.n, sim->s.n};
    tg_comm_sum_long(R->comm, tot, 2);
    tg_comm_sum_long(R->comm, cnt, 2);
    double mo = sim->max_overlap;
    tg_comm_max(R->comm, &mo, 1);
    if (st)
        return -1;
    sim->contacts = (int)cnt[0];
    sim->wall_contacts = (int)cnt[1];
    sim->max_overlap = mo;
    /* the near list as the last rebuild made it (from x0), the slots as
     * packed taken over (as a checkpoint is read) */
    tg_wall_history_retire(&sim->s);
    if (tg_wall_mark_near(&sim->s, sim->walls, sim->nwalls, sim->par.skin))
        return -1;
    R->nglobal = tot[0];
    R->nsph = tot[1];
    R->nkeyed = sim->b.n;
    R->key0 = R->me > 0 ? R->nglobal : 0;
    for (int r = 0; r <= R->np; r++)
        R->sstart[r] = R->rstart[r] = 0;
    R->nown_sph = sim->s.n;
    R->nghost_sph = 0;
    R->gathered = 1;
    R->counts.seconds_rebuild += tg_now() - t0;
    return 1;
}
