/* machine.c: what this machine gives a second thread at the moment.
 *
 * This machine is two vCPUs of a shared host: whether two threads run
 * twice as fast as one depends on what the host's other guests load at
 * that moment, and a 2-thread timing of the simulation alone cannot tell
 * its own losses from the machine's (docs/performance.md: the same code's
 * speed-up moved from 1.24 to 1.8 between spells). So the benchmark times
 * four reference loops, each as one copy alone and as two copies at once
 * on two threads, at its start and its end. Two copies of one loop share
 * nothing but the machine, so 2 t(one) / t(two) is the most that any code
 * bound like that loop can gain from a second thread then:
 *  - arithmetic: a dependent chain of multiplies and adds in registers;
 *  - random reads: a chase through a random cycle over 32 MiB per copy,
 *    each read a miss to memory (like the gathers of far partners);
 *  - streamed sum: a sum over 32 MiB per copy, again and again
 *    (memory bandwidth);
 *  - the cores' units: twelve independent chains of multiplies and adds in
 *    twelve registers, 24 instructions a step that keep a core's four
 *    floating-point pipes about three quarters busy (9 cycles a step
 *    alone here). The first two loops wait on latency, so they would run
 *    twice as fast on one core's two hardware threads as on two cores;
 *    this one would not: at most about 1.5 on hardware threads sharing
 *    those pipes (48 instructions a step on four), near 2 on two cores.
 */
#include "machine.h"
#include "step/sim.h" /* tg_now */
#include <stdint.h>
#include <stdlib.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#define CHASE_N (8L << 20) /* entries of 4 bytes: 32 MiB per copy */
#define STREAM_N (4L << 20) /* doubles: 32 MiB per copy */

/* The empty asm keeps the chain in registers and in order: without it GCC
 * may fold or reorder the loop, and the timing would not be of this one. */
static __attribute__((noinline)) void arith(long n, double *out)
{
    double a = out[0], b = out[1];
    for (long i = 0; i < n; i++) {
        a = a * 1.0000001 + 1e-9;
        b = b * 0.9999999 + 1e-9;
        __asm__ volatile("" : "+x"(a), "+x"(b));
    }
    out[0] = a;
    out[1] = b;
}

static __attribute__((noinline)) void units(long n, double *out)
{
    double a0 = out[0], a1 = a0 + 1e-3, a2 = a0 + 2e-3, a3 = a0 + 3e-3, a4 = a0 + 4e-3,
           a5 = a0 + 5e-3, a6 = a0 + 6e-3, a7 = a0 + 7e-3, a8 = a0 + 8e-3, a9 = a0 + 9e-3,
           a10 = a0 + 1e-2, a11 = a0 + 1.1e-2;
    const double m = 0.9999999, c = 1e-9;
    for (long i = 0; i < n; i++) {
#define CH(x) x = x * m + c
        CH(a0); CH(a1); CH(a2); CH(a3); CH(a4); CH(a5);
        CH(a6); CH(a7); CH(a8); CH(a9); CH(a10); CH(a11);
#undef CH
        __asm__ volatile("" : "+x"(a0), "+x"(a1), "+x"(a2), "+x"(a3), "+x"(a4), "+x"(a5),
                         "+x"(a6), "+x"(a7), "+x"(a8), "+x"(a9), "+x"(a10), "+x"(a11));
    }
    out[0] = a0 + a1 + a2 + a3 + a4 + a5 + a6 + a7 + a8 + a9 + a10 + a11;
}

static __attribute__((noinline)) void chase(const uint32_t *next, long n, double *out)
{
    uint32_t p = 0;
    for (long i = 0; i < n; i++)
        p = next[p];
    out[0] += p;
}

static __attribute__((noinline)) void stream(const double *a, long n, int passes, double *out)
{
    double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
    for (int r = 0; r < passes; r++)
        for (long i = 0; i < n; i += 4) {
            s0 += a[i];
            s1 += a[i + 1];
            s2 += a[i + 2];
            s3 += a[i + 3];
        }
    out[0] += s0 + s1 + s2 + s3;
}

/* One random cycle through all n entries (Sattolo's shuffle), so that the
 * chase visits every entry once before it repeats. */
static void random_cycle(uint32_t *next, long n, uint64_t seed)
{
    for (long i = 0; i < n; i++)
        next[i] = (uint32_t)i;
    for (long i = n - 1; i > 0; i--) {
        seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
        long j = (long)((seed >> 33) % (uint64_t)i);
        uint32_t t = next[i];
        next[i] = next[j];
        next[j] = t;
    }
}

typedef struct {
    uint32_t *next[2];
    double *arr[2];
    long narith, nchase, passes, nunits;
} loops;

/* Loop k of copy c (0 or 1). */
static void run_loop(const loops *L, int k, int c, double *out)
{
    if (k == 0)
        arith(L->narith, out);
    else if (k == 1)
        chase(L->next[c], L->nchase, out);
    else if (k == 2)
        stream(L->arr[c], STREAM_N, (int)L->passes, out);
    else
        units(L->nunits, out);
}

int bench_machine(int quick, bench_machine_result *m)
{
    loops L = {{NULL, NULL}, {NULL, NULL}, quick ? 20000000L : 200000000L,
               quick ? 200000L : 2000000L, quick ? 2 : 16, quick ? 5000000L : 50000000L};
    int ok = 1;
    for (int c = 0; c < 2; c++) {
        L.next[c] = malloc(CHASE_N * sizeof(uint32_t));
        L.arr[c] = malloc(STREAM_N * sizeof(double));
        if (!L.next[c] || !L.arr[c]) {
            ok = 0;
            continue;
        }
        random_cycle(L.next[c], CHASE_N, 0x9e3779b97f4a7c15ULL + (uint64_t)c);
        for (long i = 0; i < STREAM_N; i++)
            L.arr[c][i] = (double)(i & 1023);
    }
    double sink[2][16] = {{1.0, 1.0}, {1.0, 1.0}}; /* a line apart: no false sharing */
    for (int k = 0; k < BENCH_NLOOPS && ok; k++) {
        run_loop(&L, k, 0, sink[0]); /* pages touched and caches warm for both timings */
        double t0 = tg_now();
        run_loop(&L, k, 0, sink[0]);
        double one = tg_now() - t0;
        double t1 = tg_now();
#ifdef _OPENMP
#pragma omp parallel num_threads(2)
        run_loop(&L, k, omp_get_thread_num() & 1, sink[omp_get_thread_num() & 1]);
#else
        run_loop(&L, k, 0, sink[0]);
        run_loop(&L, k, 1, sink[1]);
#endif
        double two = tg_now() - t1;
        m->speedup[k] = two > 0 ? 2.0 * one / two : 0.0;
        m->one[k] = k == 0   ? one / (double)L.narith * 1e9 /* ns per step of the chain */
                    : k == 1 ? one / (double)L.nchase * 1e9 /* ns per read */
                    : k == 2 ? (double)L.passes * STREAM_N * sizeof(double) / one / 1e9 /* GB/s */
                             : one / (double)L.nunits * 1e9; /* ns per step of the twelve */
    }
    m->sink = sink[0][0] + sink[1][0];
    for (int c = 0; c < 2; c++) {
        free(L.next[c]);
        free(L.arr[c]);
    }
    return ok ? 0 : -1;
}
