/* advance_x86v4.c: the bodies' first half step in lanes (advance.h) for x86-64-v4 (AVX-512): CMakeLists.txt compiles this file with the flags of pairs_x86v4.c. */
#include "advance.h"

#if defined(TG_SIMD_LEVELS) && defined(__AVX512F__)
TG_ADVANCE_LEVEL(tg_advance_x86v4)
#endif
