/* state.h: the simulation object, struct tg_sim, the force pass's schedule
 * that it holds, and the views of it that the lower layers work on; the
 * functions of the step are in sim.h.
 *
 * Layout (see docs/architecture.md):
 *  - bodies are sorted by the cell of their centre of mass at every
 *    neighbour rebuild (compacted on removal);
 *  - element spheres follow them, each body's spheres consecutive, and carry
 *    a persistent id (pid) so that contact histories can follow them;
 *  - a Verlet half list stores each candidate pair once, under the sphere of
 *    lower pid, sorted by partner pid, in two parts: the pairs in contact
 *    at the rebuild and those apart then (space/late.h). Forces are computed per
 *    pair into a record, then each body sums its spheres' records in a fixed
 *    order, so the result is bitwise the same at any thread count.
 */
#ifndef TG_STATE_H
#define TG_STATE_H

#include "tangle.h"
#include "core/array.h"
#include "core/error.h"
#include "core/loop.h"
#include "core/vec.h"
#include "physics/body.h"
#include "physics/law.h"
#include "space/grid.h"
#include "space/late.h"
#include "space/wall.h"
#include <stdint.h>

#define TG_MAX_MAT 8
/* A pair's force record is two groups of three doubles, in two arrays: the
 * force on i (rec) and the contact point (rpt; in a bed of spheres,
 * sim->tau, the torque about either sphere's centre). GCC vectorises groups of 3
 * or 8 stores, not of 6 or 7 ('make bench' shows it, in ns per pair).
 * Records live only from the block of the pair pass that writes them to the
 * bodies that read them, a few blocks later: they are kept in per-thread
 * rings (tg_sched), not per pair of the list. */


/* When each body's forces are complete (contact.c): the pair pass runs in
 * blocks of bs <= TG_BLOCK pairs, and a body is finished right after the block
 * that holds the last record it reads, while its records are still in
 * cache. Made at each rebuild and on loading (tg_contact_prepare).
 *
 * Where the records are: thread range t (blocks [nblk t/nt, nblk (t+1)/nt))
 * writes its first `head` blocks into its own head, kept through the pass
 * (bodies that begin in the range before, deferred, read them after the
 * barrier), and the rest into its own ring of `ring` pairs (a power of two):
 * pair p at 3 (p & (ring - 1)). A body's records span at most `span` blocks,
 * so a ring of span blocks or more holds every record until it is read.
 * Where the ranges are too short for this (small systems), one array holds
 * every pair's records (ring = 0). docs/architecture.md. */
#define TG_BLOCK 2048 /* 96 KiB of records; 512 to 8192 measured within 10% of each other */
typedef struct tg_sched {
    int nb, np, ns, nblk; /* bodies, pairs, spheres and blocks it was made for */
    int bs;            /* pairs per block (the last may have fewer) */
    int nt;            /* threads the blocks were split for: nblk is a multiple */
    int span;          /* blocks that any body's records span, at most */
    int ahead;         /* spheres a partner lies past its owner, at most (capped) */
    int head;          /* blocks of each range kept in its head (0: one array) */
    int ring;          /* pairs in each range's ring, a power of two (0: none) */
    size_t per;        /* pairs' worth of records per range: head, then ring */
    double *rec, *rpt; /* 3 doubles per pair each (rpt: point, or torque);
                          one block, rpt inside rec's */
    size_t cap_rec;    /* doubles of that block */
    int32_t *plo;      /* per body: the first pair record it reads, or -1 */
    int32_t *bstart;   /* nblk + 1 offsets into order */
    int32_t *order;    /* bodies by the block after which they are complete */
    int32_t *defer;    /* per thread, the bodies that wait for another's blocks */
    int32_t *sfirst;   /* nblk + 1: block k's spheres, [sfirst[k], sfirst[k+1]),
                          those whose own pairs begin in it: the pairs apart
                          that they own are tested with it (space/late.h) */
    size_t cap_b, cap_o, cap_d, cap_k, cap_f; /* entries of the arrays */
    int ndef[TG_MAX_THREADS]; /* per thread, during the pass: bodies in defer */
    /* Range t is the blocks [cut[t], cut[t + 1]). The cuts follow how fast
     * each thread got through its blocks in the passes before (pace, per
     * block; busy: the last pass's seconds), so that the threads reach the
     * barrier together even where the cores run at different speeds or the
     * ranges cost differently (set_cuts in contact.c, pace.c). Where a range
     * ends changes nothing in what is computed. */
    int32_t cut[TG_MAX_THREADS + 1];
    int32_t bcut[TG_MAX_THREADS + 1]; /* the first body of range t's first block:
                          the bodies' first half step splits at these, so
                          that a thread steps the bodies it has just summed */
    tg_pace pace;
    double busy[TG_MAX_THREADS];
} tg_sched;

/* Where the records of a body lie (tg_sched): pair p is in the head at
 * 3 (p - hlo) if 0 <= p - hlo < hn, else in the ring at 3 (p & mask). */
typedef struct tg_recmap {
    int32_t hlo;
    uint32_t hn, mask;
    const double *hrec, *hrpt, *rrec, *rrpt;
} tg_recmap;


/* Where the time goes (tangle run --profile). */
enum { TG_PROF_PAIRS, TG_PROF_WALLS, TG_PROF_NEIGH, TG_PROF_HISTORY, TG_PROF_INTEGRATE,
       TG_PROF_N };


struct tg_sim {
    tg_sim_params par;
    double t;
    long step;
    tg_shape **shapes;
    int nshapes, shapes_cap;
    tg_material mat[TG_MAX_MAT];
    int nmat;
    tg_pairconst pc[TG_MAX_MAT][TG_MAX_MAT];
    tg_bodies b;
    tg_spheres s;
    tg_pairs p;           /* the current list's pairs in contact at its rebuild */
    tg_pairs q;           /* and those apart then (tg_late) */
    tg_late late;         /* the contacts of q since the rebuild */
    tg_pairs pold;        /* the previous one, during a rebuild */
    tg_sched sched;       /* when each body's forces are complete */
    tg_grid g;
    tg_wall *walls;
    int nwalls;
    double rmax;          /* largest element radius */
    int need_rebuild;
    struct tg_rankstate *ranks; /* NULL: one process; else its ranks (ranks.c) */
    int pold_ready;       /* pold is laid out for the next rebuild (exchange.c) */
    int forces_valid;     /* forces of the current state are known */
    uint32_t next_pid;
    int64_t next_bid;
    long rebuilds;
    int contacts, wall_contacts;
    double max_overlap;
    double prof[TG_PROF_N]; /* seconds */
    /* the tuning of par (tangle.h) as the step uses it (tg_sim_tune) */
    int simd;             /* 0, 3 or 4: the kernels' instruction set (core/loop.h) */
    int lanes;            /* 1: bodies advanced in vector lanes (advance.h) */
    long advanced_scalar; /* body advances the lanes left to the scalar way */
    int block;            /* pairs per block at most: TG_BLOCK, or par.block_pairs */
    int cuts;             /* how the force pass's ranges are cut (tg_sched):
                             TG_CUTS_PACE, _EVEN or _JITTER (core/pace.h) */
    /* what every sphere shares, set at each rebuild (tg_contact_prepare):
     * the pair pass takes these once instead of per pair */
    int mat1;             /* their one material, or -1 */
    int same_rm;          /* 1 if they all have one radius and one mass: */
    double u1[4];         /* R, M, R* = R/2, m* = M/2 (computed as per pair) */
    int tau;              /* 1 if, besides, every body is one sphere at its
                             centre: the pair records hold torques (pairs.h) */
};

/* The integrator's view of the simulation (physics/body.h). */
static inline tg_rigid tg_sim_rigid(tg_sim *sim)
{
    return (tg_rigid){&sim->b, &sim->s, sim->shapes};
}

/* How the integrator steps the bodies: each thread those of its range of
 * the force pass. */
static inline tg_body_par tg_sim_body_par(const tg_sim *sim)
{
    const tg_sched *K = &sim->sched;
    return (tg_body_par){sim->par.gravity, sim->par.skin, sim->simd, sim->lanes, sim->tau,
                         K->bcut, K->nt, K->nb};
}

#endif
