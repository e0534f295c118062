/* late.h: the late contacts of the neighbour list's part apart (late.c).
 *
 * The list comes in two parts, split at every rebuild (grid.c): the pairs
 * in contact at the rebuild (sim->p), which the pair pass computes in
 * full, and those apart then (sim->q), each in the same canonical form
 * (under the owner of lower pid, by partner pid). In the benchmark beds
 * 28-42% of the list is apart at a rebuild, and computing them in full was
 * 15-23% of the step (docs/performance.md). The pairs apart take only a
 * distance test in the force pass, while their owner's spheres are in the
 * cache. The few that come into contact before the next rebuild (late
 * contacts: at most 0.2% of the pairs apart in every benchmark bed) are
 * computed there with the same force law into the late list of the pass's
 * range, and their bodies add them after all their other records. A late
 * contact's spring lives in the late list from pass to pass (slot says
 * where it was at the last one): a pair apart has none, so the part apart
 * holds neither springs nor contact flags. The force pass fills the lists
 * (step/contact.c); a rebuild carries their springs over (grid.c). */
#ifndef TG_LATE_H
#define TG_LATE_H

#include <stddef.h>
#include <stdint.h>

typedef struct tg_latelist {
    int n;             /* its late contacts, ascending pair of the part apart */
    size_t cap;        /* entries of each array */
    int32_t *q;        /* their pairs in the part apart */
    double *xi;        /* 3 per contact: its tangential spring */
    double *rec, *rpt; /* 3 each per contact, as the pair records (step/sim.h) */
    uint8_t *touch;    /* per contact: the pair pass's flag (always 1 after it) */
    int oom;           /* no room could be made: the step fails */
} tg_latelist;

typedef struct tg_late {
    tg_latelist *cur, *old; /* per range of the force pass: this pass, the last one */
    int nlist;         /* lists of each */
    int n;             /* late contacts of the last pass in all */
    uint8_t *hit;      /* per pair apart: 1 if it touched at the last pass */
    int64_t *slot;     /* per pair apart with hit: its entry, k << 8 | range (64
                          bits: a bed that begins in contact has one per contact) */
    size_t hcap;       /* entries of hit and slot */
    uint8_t *flag;     /* per sphere: 1 if it has a late contact (fcap entries) */
    size_t fcap;
} tg_late;

/* Where pair q of the part apart (hit) has its late contact: list and entry. */
#define TG_LATE_LIST(L, q) ((L)->slot[q] & 255)
#define TG_LATE_ENTRY(L, q) ((size_t)((L)->slot[q] >> 8))

/* The spring of pair q of the part apart, or NULL if it is apart. */
static inline double *tg_late_xi(const tg_late *L, int q)
{
    return L->hit[q] ? L->cur[TG_LATE_LIST(L, q)].xi + 3 * (size_t)TG_LATE_ENTRY(L, q) : NULL;
}

/* Room for n contacts in list l; at least n lists of each kind in L, those
 * there kept. -1: out of memory. */
int tg_late_grow(tg_latelist *l, size_t n);
int tg_late_lists(tg_late *L, int n);
/* Room for the nq pairs of a new part apart (their hit and slot), all
 * apart; -1: out of memory. */
int tg_late_clear(tg_late *L, int nq);
/* The late contacts in pair order, for the checkpoint: their count, or
 * with q and xi (room for the count) their pairs and springs. tg_late_set
 * makes n of them the last pass's, in a part apart of nq pairs; -1: out of
 * memory. */
int tg_late_get(const tg_late *L, int nq, int32_t *q, double *xi);
int tg_late_set(tg_late *L, int nq, int n, const int32_t *q, const double *xi);
void tg_late_free(tg_late *L);

#endif
