/* ranks.h: a simulation spread over MPI ranks (ranks.c).
 *
 * The vessel is cut into slabs of whole cell layers along z, the axis the
 * bed drains along; at every rebuild the cuts move so that each rank's
 * slab holds as nearly as can be the same number of spheres. A body
 * belongs to the rank whose slab holds the cell of its centre of mass; that
 * rank steps it. Every rank also holds, as ghosts, the bodies of other
 * ranks that have a sphere within reach of one of its own bodies' spheres
 * (its slab widened by the largest cluster's reach, the contact range and
 * the skin); their owners send their state every step.
 *
 * Why this gives the same bits at any rank count: each rank's arrays are the
 * whole bed's order with the bodies it does not hold left out (bodies carry
 * their place in that order as a key, exchange.h), the grid is the whole
 * bed's (its box and sphere count are reduced over the ranks), so a rank's
 * list of an owned sphere's pairs, their springs and the order in which its
 * body adds its records are those of one process; a pair between two ranks'
 * bodies is computed on both, from the same bits. Reductions are exact
 * (comm.h). docs/architecture.md, "Across processes". */
#ifndef TG_RANKS_H
#define TG_RANKS_H

#include "state.h"
#include "core/comm.h"

/* What the ranks exchanged, summed since they were set (bench-mpi). */
typedef struct tg_ranks_counts {
    long steps, rebuilds;
    double ghost_bodies, ghost_spheres; /* summed over steps: per step, divide */
    double owned_spheres;               /* summed over steps */
    double migrated;                    /* bodies that changed rank, all rebuilds */
    double seconds_refresh, seconds_rebuild; /* in the exchanges, waiting included */
} tg_ranks_counts;

/* Spreads sim over the ranks of comm (every rank must have made the same
 * simulation, bodies and all): rank 0 keeps them, the others drop theirs,
 * until the first rebuild sends each to its slab. -1: out of memory. */
int tg_ranks_use(tg_sim *sim, tg_comm *comm);
/* The rebuild's exchange: owned bodies to their new owners, ghosts to
 * where they are needed, and the bed's box (lo[3], hi[3]) and sphere
 * count for the grid. -1: out of memory. */
int tg_ranks_exchange(tg_sim *sim, double box[6], long *nsph);
/* After the rebuild: the keys of the bodies owned and who sends which
 * ghost's state. -1: out of memory. */
int tg_ranks_after_rebuild(tg_sim *sim);
/* After the first half step: the ghosts' state from their owners, and
 * whether any rank must rebuild (moved: this rank's answer). */
int tg_ranks_refresh(tg_sim *sim, int *moved);
/* 1 if a rank's value is 1 (a rebuild is due anywhere). */
int tg_ranks_any(tg_sim *sim, int v);
/* A hash of every body's state (id, position, velocity, orientation,
 * angular momentum, force, torque), in id order, over all ranks: the same
 * at any rank count, and in one process. On rank 0; 0 elsewhere. */
uint64_t tg_ranks_body_hash(tg_sim *sim);
void tg_ranks_get_counts(const tg_sim *sim, tg_ranks_counts *out);
tg_comm *tg_ranks_comm(const tg_sim *sim); /* NULL: one process */
void tg_ranks_free(tg_sim *sim);

#endif
