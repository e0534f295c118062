/* pace.h: how fast each thread got through its share of a loop, and the
 * shares cut from it, so that the threads reach the barrier together. */
#ifndef TG_PACE_H
#define TG_PACE_H

#include "loop.h"
#include <stdint.h>

/* How fast each thread got through its share of a loop (pace.c). */
typedef struct tg_pace {
    double spi[TG_MAX_THREADS]; /* seconds per item, a running mean; 0: none yet */
    int nt;                     /* the team it was measured for */
} tg_pace;

/* How tg_pace_cut cuts: by the threads' pace, evenly, or at random at every
 * call (tests: where a share ends must change nothing that is computed). */
enum { TG_CUTS_PACE = 0, TG_CUTS_EVEN = 1, TG_CUTS_JITTER = 2 };

/* thread u of a team of nt took seconds for items: its pace's running mean */
void tg_pace_note(tg_pace *p, int nt, int u, double seconds, long items);
/* cut (nt + 1 entries) splits [0, n) into nt contiguous shares in proportion
 * to the threads' speeds (even before any is measured, or with mode
 * TG_CUTS_EVEN; at random with TG_CUTS_JITTER, a function of step): each share but the last at
 * least minlen items, the last at least lastmin (the caller makes
 * n >= (nt - 1) minlen + lastmin) */
void tg_pace_cut(int mode, long step, const tg_pace *p, int nt, int n, int minlen, int lastmin,
                 int32_t *cut);

#endif
