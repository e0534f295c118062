/* comm.c: the ranks of a run (comm.h), over MPI where the build has it. */
#include "comm.h"
#include "loop.h"
#include <stdlib.h>
#include <string.h>
#ifdef TG_MPI
#include <mpi.h>
#endif

struct tg_comm {
#ifdef TG_MPI
    MPI_Comm comm;
#endif
    int rank, size;
    tg_comm_counts counts;
};

tg_comm *tg_comm_world(void)
{
#ifdef TG_MPI
    int on = 0;
    MPI_Initialized(&on);
    if (!on)
        return NULL;
    tg_comm *c = calloc(1, sizeof *c);
    if (!c)
        return NULL;
    MPI_Comm_dup(MPI_COMM_WORLD, &c->comm);
    MPI_Comm_rank(c->comm, &c->rank);
    MPI_Comm_size(c->comm, &c->size);
    return c;
#else
    return NULL;
#endif
}

void tg_comm_free(tg_comm *c)
{
    if (!c)
        return;
#ifdef TG_MPI
    MPI_Comm_free(&c->comm);
#endif
    free(c);
}

int tg_comm_rank(const tg_comm *c) { return c ? c->rank : 0; }
int tg_comm_size(const tg_comm *c) { return c ? c->size : 1; }

void tg_comm_get_counts(const tg_comm *c, tg_comm_counts *out)
{
    if (c)
        *out = c->counts;
    else
        memset(out, 0, sizeof *out);
}

#ifdef TG_MPI
static void reduce(tg_comm *c, void *v, int n, MPI_Datatype t, MPI_Op op)
{
    if (!c || c->size == 1)
        return;
    const double t0 = tg_now();
    MPI_Allreduce(MPI_IN_PLACE, v, n, t, op, c->comm);
    c->counts.collectives++;
    c->counts.seconds += tg_now() - t0;
}
#endif

void tg_comm_max(tg_comm *c, double *v, int n)
{
#ifdef TG_MPI
    reduce(c, v, n, MPI_DOUBLE, MPI_MAX);
#else
    (void)c, (void)v, (void)n;
#endif
}

void tg_comm_min(tg_comm *c, double *v, int n)
{
#ifdef TG_MPI
    reduce(c, v, n, MPI_DOUBLE, MPI_MIN);
#else
    (void)c, (void)v, (void)n;
#endif
}

void tg_comm_sum_long(tg_comm *c, int64_t *v, int n)
{
#ifdef TG_MPI
    reduce(c, v, n, MPI_INT64_T, MPI_SUM);
#else
    (void)c, (void)v, (void)n;
#endif
}

void tg_comm_max_long(tg_comm *c, int64_t *v, int n)
{
#ifdef TG_MPI
    reduce(c, v, n, MPI_INT64_T, MPI_MAX);
#else
    (void)c, (void)v, (void)n;
#endif
}

int64_t tg_comm_exscan(tg_comm *c, int64_t v)
{
#ifdef TG_MPI
    if (!c || c->size == 1)
        return 0;
    const double t0 = tg_now();
    int64_t r = 0;
    MPI_Exscan(&v, &r, 1, MPI_INT64_T, MPI_SUM, c->comm);
    c->counts.collectives++;
    c->counts.seconds += tg_now() - t0;
    return c->rank == 0 ? 0 : r;
#else
    (void)c, (void)v;
    return 0;
#endif
}

int tg_comm_exchange(tg_comm *c, const unsigned char *const *send, const size_t *sendn,
                     unsigned char **recv, size_t *recvcap, size_t *recvn, size_t *recvoff)
{
    const int np = tg_comm_size(c), me = tg_comm_rank(c);
    if (np == 1) { /* one process: its own bytes */
        if (sendn[0] > *recvcap) {
            unsigned char *p = realloc(*recv, sendn[0]);
            if (!p)
                return -1;
            *recv = p;
            *recvcap = sendn[0];
        }
        if (sendn[0])
            memcpy(*recv, send[0], sendn[0]);
        recvn[0] = sendn[0];
        recvoff[0] = 0;
        return 0;
    }
#ifdef TG_MPI
    const double t0 = tg_now();
    /* the sizes first, then the bytes, each to and from every rank that has
     * any (a rank's own in memory) */
    int64_t *sz = malloc(2 * (size_t)np * sizeof *sz);
    if (!sz)
        return -1;
    for (int r = 0; r < np; r++)
        sz[r] = (int64_t)sendn[r];
    MPI_Alltoall(sz, 1, MPI_INT64_T, sz + np, 1, MPI_INT64_T, c->comm);
    size_t total = 0;
    for (int s = 0; s < np; s++) {
        recvoff[s] = total;
        recvn[s] = (size_t)sz[np + s];
        total += recvn[s];
    }
    free(sz);
    if (total > *recvcap) {
        unsigned char *p = realloc(*recv, total);
        if (!p)
            return -1;
        *recv = p;
        *recvcap = total;
    }
    MPI_Request *rq = malloc(2 * (size_t)np * sizeof *rq);
    if (!rq)
        return -1;
    int nr = 0;
    for (int s = 0; s < np; s++)
        if (s != me && recvn[s] > 0)
            MPI_Irecv(*recv + recvoff[s], (int)recvn[s], MPI_BYTE, s, 7, c->comm, &rq[nr++]);
    for (int r = 0; r < np; r++)
        if (r != me && sendn[r] > 0) {
            MPI_Isend(send[r], (int)sendn[r], MPI_BYTE, r, 7, c->comm, &rq[nr++]);
            c->counts.messages++;
            c->counts.bytes += (double)sendn[r];
        }
    if (recvn[me])
        memcpy(*recv + recvoff[me], send[me], recvn[me]);
    MPI_Waitall(nr, rq, MPI_STATUSES_IGNORE);
    free(rq);
    c->counts.collectives++;
    c->counts.seconds += tg_now() - t0;
    return 0;
#else
    (void)recvoff, (void)me;
    return -1;
#endif
}
