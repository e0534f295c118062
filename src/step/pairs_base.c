/* pairs_base.c: the pair pass, the test of the pairs apart and the wall contacts' force law (pairs.h) for the baseline instruction set of the build (SSE2 on x86-64). */
#include "pairs.h"

TG_PAIR_LEVEL(tg_pairs_base)
TG_WALL_LEVEL(tg_walls_base)
TG_APART_LEVEL(tg_apart_base)
