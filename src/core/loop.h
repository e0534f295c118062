/* loop.h: the loop macros. Short loops stay on the calling thread; longer
 * ones are shared by OpenMP; kernels compiled at several instruction-set
 * levels are called through one name. */
#ifndef TG_LOOP_H
#define TG_LOOP_H

#include <time.h>

/* Loops shorter than this run inline on the calling thread: entering an
 * OpenMP region costs microseconds even when its if-clause turns it off,
 * more than a small loop. TG_FOR(n, i, body) runs body for i in [0, n);
 * TG_FOR_R adds OpenMP clauses (reductions); TG_FOR_IF takes the test
 * itself (a loop over chunks of items tests the items, not the chunks). */
#define TG_OMP_MIN 256
#define TG_MAX_THREADS 256 /* threads the force pass and the neighbour scan use, at most */
#define TG_PRAGMA(x) _Pragma(#x)
#define TG_FOR_IF(par, n, i, clauses, ...)                                                    \
    do {                                                                                      \
        const int n_ = (n);                                                                   \
        if (par) {                                                                            \
            TG_PRAGMA(omp parallel for schedule(static) clauses)                              \
            for (int i = 0; i < n_; i++) { __VA_ARGS__ }                                      \
        } else {                                                                              \
            for (int i = 0; i < n_; i++) { __VA_ARGS__ }                                      \
        }                                                                                     \
    } while (0)
#define TG_FOR_R(n, i, clauses, ...) TG_FOR_IF((n) > TG_OMP_MIN, n, i, clauses, __VA_ARGS__)
#define TG_FOR(n, i, ...) TG_FOR_R(n, i, , __VA_ARGS__)

/* The kernels of pairs.h and advance.h are compiled three times on x86-64
 * with GCC or Clang (CMakeLists.txt defines TG_SIMD_LEVELS there): for the
 * baseline, for x86-64-v3 (AVX2) and for x86-64-v4 (AVX-512). With
 * -ffp-contract=off every version computes the same bits: only the width
 * of the lanes differs (tests/test_determinism.c checks it). */

/* Calls name_x86v4, name_x86v3 or name_base with the arguments, the widest
 * that level (0, 3 or 4) allows (each a void function of one level's file). */
#ifdef TG_SIMD_LEVELS
#define TG_SIMD_CALL(level, name, ...)                                                        \
    ((level) >= 4 ? name##_x86v4(__VA_ARGS__)                                                 \
     : (level) >= 3 ? name##_x86v3(__VA_ARGS__)                                               \
                    : name##_base(__VA_ARGS__))
#else
#define TG_SIMD_CALL(level, name, ...) name##_base(__VA_ARGS__)
#endif

/* Seconds of a monotonic clock. */
static inline double tg_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

#endif
