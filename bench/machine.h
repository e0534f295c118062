/* machine.h: the reference loops that say what this machine gives a second
 * thread at the moment (machine.c). */
#ifndef BENCH_MACHINE_H
#define BENCH_MACHINE_H


enum { BENCH_ARITH, BENCH_CHASE, BENCH_STREAM, BENCH_UNITS, BENCH_NLOOPS };

typedef struct {
    double speedup[BENCH_NLOOPS]; /* 2 t(one copy) / t(two copies at once) */
    double one[BENCH_NLOOPS];     /* one copy: ns per step, ns per read, GB/s, ns per step */
    double sink;                  /* the loops' results, kept so they are computed */
} bench_machine_result;

/* Times the loops (quick: a tenth of the work). Returns 0, or -1 when the
 * memory for them could not be had. */
int bench_machine(int quick, bench_machine_result *m);

#endif
