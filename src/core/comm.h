/* comm.h: the processes of a run on MPI ranks (comm.c): a thin layer over
 * the few collectives the step needs, which is one process and no MPI at
 * all in a build without it (TG_MPI off) or for a NULL communicator.
 *
 * Every collective here is exact: sums of integers, minima and maxima, and
 * exchanges of bytes; no floating-point sum is ever reduced across ranks,
 * so nothing computed depends on the number of ranks. */
#ifndef TG_COMM_H
#define TG_COMM_H

#include "tangle.h"
#include <stddef.h>
#include <stdint.h>


/* What a communicator has sent since it was made (bench-mpi). */
typedef struct tg_comm_counts {
    long messages;      /* point-to-point messages of exchanges, not empty */
    double bytes;       /* bytes in them */
    long collectives;   /* reductions */
    double seconds;     /* in the calls, waiting included */
} tg_comm_counts;

/* tg_comm_world, tg_comm_free, tg_comm_rank and tg_comm_size: tangle.h. */
/* In place over all ranks; with NULL they leave v as it is. */
void tg_comm_max(tg_comm *c, double *v, int n);
void tg_comm_min(tg_comm *c, double *v, int n);
void tg_comm_sum_long(tg_comm *c, int64_t *v, int n);
void tg_comm_max_long(tg_comm *c, int64_t *v, int n);
/* The sum of v over the ranks before this one (0 on rank 0). */
int64_t tg_comm_exscan(tg_comm *c, int64_t v);
/* Every rank sends send[r] (sendn[r] bytes) to rank r and receives from
 * each rank s its bytes into *recv (grown as needed: *recvcap bytes),
 * rank s's at recvoff[s], recvn[s] bytes; recvn and recvoff have a slot
 * per rank. -1: out of memory. */
int tg_comm_exchange(tg_comm *c, const unsigned char *const *send, const size_t *sendn,
                     unsigned char **recv, size_t *recvcap, size_t *recvn, size_t *recvoff);
void tg_comm_get_counts(const tg_comm *c, tg_comm_counts *out);

#endif
