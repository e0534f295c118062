/* grid.h: the cell grid and the Verlet neighbour list with its contact
 * history carried over at each rebuild (grid.c). */
#ifndef TG_GRID_H
#define TG_GRID_H

#include "tangle.h"
#include "core/pace.h"
#include "physics/body.h"
#include "late.h"
#include <stddef.h>
#include <stdint.h>

/* The Verlet half list with per-pair history. The history (start, jpid,
 * xi, touch: capacity cap, xcap, cap_s) is what the previous list keeps for the
 * merge at a rebuild; the work arrays (i, j, rstart, rlist: capacity wcap,
 * wcap_s) exist in the current list only. */
typedef struct tg_pairs {
    int n, cap, wcap;
    int ns;            /* spheres the list was built for */
    int32_t *start;    /* n_spheres + 1 offsets */
    int32_t *i;        /* owner's current index (for the flat force pass) */
    int32_t *j;        /* partner's current index */
    uint32_t *jpid;    /* partner's pid (history lookup at rebuild) */
    double *xi;        /* 3 per pair: tangential spring of i relative to j */
    uint8_t *touch;    /* 1 while in contact */
    int32_t *rstart;   /* reverse index: pairs in which a sphere is j */
    int32_t *rlist;
    int cap_s, wcap_s; /* entries of start, of rstart */
    int xcap;          /* pairs' worth of xi and touch (the part in contact's only: tg_late) */
} tg_pairs;

typedef struct tg_grid {
    double lo[3], cell;
    int dim[3];
    long ncells;
    int32_t *head;        /* ncells + 1 offsets into csph */
    int32_t *csph;        /* the spheres by cell (cell lists, at the last rebuild) */
    size_t head_cap;      /* entries */
    int32_t *cellof;      /* per sphere: its cell */
    int32_t *perm;        /* new index -> old index */
    int32_t *bmap;        /* old body index -> new, -1 if removed */
    size_t sph_cap, body_cap; /* entries of cellof/perm/csph (csph: TG_ROW_COPY more), of bmap */
    int32_t *bperm;       /* bodies: new index -> old, at the reordering */
    size_t bperm_cap;
    void *scratch;        /* reorder buffer */
    size_t scratch_bytes;
    int32_t **buf;        /* per thread: partners found by the neighbour scan */
    size_t *buf_cap;      /* entries of buf[t] */
    int nbuf;
    tg_pace pace;         /* the neighbour scan's threads, per sphere */
} tg_grid;

/* What a rebuild reads and rewrites. */
typedef struct tg_grid_io {
    tg_rigid r;              /* the bodies and spheres: sorted, compacted, placed */
    tg_pairs *p, *q;         /* the new list: the parts in contact and apart (late.h) */
    tg_pairs *pold;          /* the previous list's contacts, for their springs */
    tg_late *late;           /* the late contacts of the previous part apart */
    tg_grid *g;
    /* memory (mem_cap doubles) the rebuild may take for the previous
     * list's springs: the force pass's records, free between passes */
    double **mem;
    size_t *mem_cap;
    double skin, rmax;       /* the list's skin, the largest element radius */
    int cuts;                /* how the scan's threads are cut (core/pace.h), */
    long step;               /* at this step (TG_CUTS_JITTER draws from it) */
    double *t_history;       /* seconds carrying the springs over, added to */
    int pold_ready;          /* 1: pold holds the contacts already (laid out by
                                step/exchange.c), not to be taken from p and q */
    /* NULL, or the grid's bounding box and sphere count given (a run on
     * MPI ranks: those of the whole bed, so that every rank has one grid) */
    const double *box;       /* lo[3], hi[3] */
    long box_n;
} tg_grid_io;

/* Room in P for a list of ns spheres and np pairs, and (springs) their
 * springs and contact flags (the part in contact's), kept what is there.
 * -1: out of memory. */
int tg_grid_pairs_reserve(tg_pairs *P, int ns, int np, int springs);

/* The cell grid over the box lo..hi for n spheres: cells of 2 rmax + skin,
 * larger where that would make more than 8 n + 1000 of them (a sparse
 * cloud). Sets lo, cell, dim and ncells of G. */
void tg_grid_geometry(tg_grid *G, const double lo[3], const double hi[3], long n, double rmax,
                      double skin);
/* The layer (z index) of the cell of height z, clamped into the grid. */
int tg_grid_layer(const tg_grid *G, double z);

/* 1 if a sphere has moved more than skin/2 since the last rebuild. */
int tg_grid_needs_rebuild(const tg_spheres *S, double skin);
/* The list in cell order with its histories carried over. -1: out of memory. */
int tg_grid_rebuild(const tg_grid_io *io);

#endif
