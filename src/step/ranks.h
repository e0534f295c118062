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
 * simulation; rank 0's bodies are the bed): rank 0 keeps the bed as it is,
 * list and all, and the others drop theirs, until the first rebuild sends
 * each body to its slab. Whether a rebuild is due and whether the forces
 * are the state's are rank 0's on every rank. With the list kept (no
 * rebuild due), the force pass's schedule is to be made again on every
 * rank (tg_sim_use_ranks does both). -1: out of memory. */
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
/* Bodies [n0, b.n) were just added alike on every rank (insertion runs
 * on all, from the same stream): rank 0 steps them, keyed after the whole
 * bed, and the others hold them as ghosts until the rebuild that is due
 * drops them. */
void tg_ranks_adopt_new(tg_sim *sim, int n0);
/* The spheres of the whole bed, as one process counts them (those of
 * removed bodies until the rebuild drops them): sim->s.n in one. */
long tg_ranks_sphere_count(const tg_sim *sim);
/* Every rank's n bytes at p, in rank order, at *all (total bytes; valid
 * until the next exchange); in one process p itself. -1: out of memory. */
int tg_ranks_allgather(tg_sim *sim, const void *p, size_t n, const unsigned char **all,
                       size_t *total);
/* The bodies' order keys (their places in the whole bed's order), in
 * index order: start a cursor, then take the key of each body that is not
 * a ghost, in turn. In one process the key is the index. */
void tg_ranks_key_cursor(const tg_sim *sim, int64_t cursor[2]);
int64_t tg_ranks_next_key(const tg_sim *sim, int b, int64_t cursor[2]);
/* Every body to rank 0, with its part of the list, without a rebuild:
 * rank 0 then holds the state, list and counts (contacts, wall contacts,
 * largest overlap) of one process stepping the whole bed, and steps it
 * alone until the next rebuild spreads it again; for what reads the whole
 * bed (rows, snapshots, checkpoints). Nothing is moved if rank 0 holds it
 * all already (0); where bodies moved (1), the force pass's schedule is to
 * be made again on every rank (tg_sim_gather does both). -1: out of
 * memory or a damaged exchange. */
int tg_ranks_gather(tg_sim *sim);
void tg_ranks_get_counts(const tg_sim *sim, tg_ranks_counts *out);
tg_comm *tg_ranks_comm(const tg_sim *sim); /* NULL: one process */
void tg_ranks_free(tg_sim *sim);

#endif
