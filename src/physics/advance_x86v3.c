/* advance_x86v3.c: the bodies' first half step in lanes (advance.h) for x86-64-v3 (AVX2): CMakeLists.txt compiles this file with the flags of pairs_x86v3.c. */
#include "advance.h"

#if defined(TG_SIMD_LEVELS) && defined(__AVX2__)
TG_ADVANCE_LEVEL(tg_advance_x86v3)
#endif
