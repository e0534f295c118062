/* check.h: the assertions every test uses. A check states the number it
 * measured, the number it expected and the tolerance, so a failure says how
 * far off it was. The program's exit status is the number of failures. */
#ifndef TG_CHECK_H
#define TG_CHECK_H
#include <math.h>
#include <stdio.h>

static int tg_check_failures = 0;
static int tg_check_count = 0;

/* |got - want| <= rel * |want| */
#define CHECK_REL(what, got, want, rel)                                                       \
    do {                                                                                      \
        double g_ = (got), w_ = (want), r_ = (rel);                                           \
        double e_ = fabs(g_ - w_) / (fabs(w_) > 0 ? fabs(w_) : 1.0);                          \
        tg_check_count++;                                                                     \
        int ok_ = e_ <= r_;                                                                   \
        if (!ok_) tg_check_failures++;                                                        \
        printf("%s %s: got %.10g want %.10g rel.err %.3g (tol %.3g)\n", ok_ ? "ok  " : "FAIL",\
               what, g_, w_, e_, r_);                                                         \
    } while (0)

/* |got - want| <= abs */
#define CHECK_ABS(what, got, want, tol)                                                       \
    do {                                                                                      \
        double g_ = (got), w_ = (want), t_ = (tol);                                           \
        tg_check_count++;                                                                     \
        int ok_ = fabs(g_ - w_) <= t_;                                                        \
        if (!ok_) tg_check_failures++;                                                        \
        printf("%s %s: got %.10g want %.10g abs.err %.3g (tol %.3g)\n", ok_ ? "ok  " : "FAIL",\
               what, g_, w_, fabs(g_ - w_), t_);                                              \
    } while (0)

#define CHECK(what, cond)                                                                     \
    do {                                                                                      \
        tg_check_count++;                                                                     \
        int ok_ = (cond) ? 1 : 0;                                                             \
        if (!ok_) tg_check_failures++;                                                        \
        printf("%s %s\n", ok_ ? "ok  " : "FAIL", what);                                       \
    } while (0)

static inline int check_done(void)
{
    printf("%d checks, %d failed\n", tg_check_count, tg_check_failures);
    return tg_check_failures ? 1 : 0;
}
#endif
