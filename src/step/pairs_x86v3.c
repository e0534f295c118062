/* pairs_x86v3.c: the pair pass, the test of the pairs apart and the wall contacts' force law (pairs.h) for x86-64-v3 (AVX2): CMakeLists.txt compiles this file with -march=x86-64-v3. */
#include "pairs.h"

#if defined(TG_SIMD_LEVELS) && defined(__AVX2__)
TG_PAIR_LEVEL(tg_pairs_x86v3)
TG_WALL_LEVEL(tg_walls_x86v3)
TG_APART_LEVEL(tg_apart_x86v3)
#endif
