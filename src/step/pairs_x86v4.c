/* pairs_x86v4.c: the pair pass, the test of the pairs apart and the wall contacts' force law (pairs.h) for x86-64-v4 (AVX-512, 512-bit lanes with gathers): CMakeLists.txt compiles this file
 * with -march=x86-64-v4 -mtune=icelake-server -mprefer-vector-width=512. */
#include "pairs.h"

#if defined(TG_SIMD_LEVELS) && defined(__AVX512F__)
TG_PAIR_LEVEL(tg_pairs_x86v4)
TG_WALL_LEVEL(tg_walls_x86v4)
TG_APART_LEVEL(tg_apart_x86v4)
#endif
