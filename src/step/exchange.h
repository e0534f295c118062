/* exchange.h: bodies packed with everything they carry, and a simulation's
 * bodies replaced by packed ones (exchange.c): what a body needs to move
 * to another process of a run on MPI ranks, where each rank steps the
 * bodies whose centre lies in its slab of the vessel (docs/architecture.md,
 * "Across processes").
 *
 * A packed body holds its state, its order key (where it stands in the
 * order of the whole bed: its index at the last rebuild in one process),
 * its spheres with their wall histories, and the springs of every pair in
 * contact that one of its spheres is in. Unpacking lays bodies out by key
 * and carries the springs over, each once, so that the rebuild that
 * follows makes the very list, histories and order that a rebuild of the
 * bodies where they were would have made: stepping on is bit for bit the
 * same (tests/test_exchange.c). */
#ifndef TG_EXCHANGE_H
#define TG_EXCHANGE_H

#include "state.h"

/* A growable byte buffer of packed bodies. */
typedef struct tg_xbuf {
    unsigned char *p;
    size_t n, cap;
    int nbodies;
} tg_xbuf;

/* How a body is packed: as a ghost (a copy of a body another rank steps),
 * and with its spheres' part of the list (the pairs each owns, in both
 * parts, with springs and flags: for tg_exchange_adopt). */
enum { TG_PACK_GHOST = 1, TG_PACK_LIST = 2 };

/* Appends body b of sim, with order key `key`, to buf, packed as `how`
 * says (TG_PACK_*, or 0). The body's springs are read from the current
 * list, so this is for the state between a force pass and the next
 * rebuild. -1: out of memory. */
int tg_exchange_pack(const tg_sim *sim, int b, int64_t key, int how, tg_xbuf *buf);
/* Replaces every body of sim by the packed bodies of bufs[0 .. nbuf) (a
 * buffer's nbodies, or all it holds where that is -1), laid out by key
 * (keys are unique), and makes the next rebuild carry over their
 * springs; the rebuild is requested. -1: out of memory; -2: a packed body
 * is not one this simulation can hold (unknown shape or material), or a
 * buffer is damaged. */
int tg_exchange_unpack(tg_sim *sim, const tg_xbuf *bufs, int nbuf);
/* Replaces every body of sim by the packed bodies of bufs, all packed with
 * TG_PACK_LIST, laid out by key, with the list as they carry it: the list,
 * springs and late contacts that one process stepping them all would hold
 * (the bodies added since the last rebuild, last, in none), so that it
 * steps on without a rebuild; the wall slots come as packed (their near
 * list is to be made again, tg_wall_mark_near) and the force pass's
 * schedule is to be made (tg_contact_prepare). -1: out of memory; -2: a
 * damaged buffer, or a partner that no buffer holds. */
int tg_exchange_adopt(tg_sim *sim, const tg_xbuf *bufs, int nbuf);
void tg_exchange_free(tg_xbuf *buf);
/* Appends n bytes to buf (growing it); -1: out of memory. */
int tg_exchange_put(tg_xbuf *buf, const void *v, size_t n);

#endif
