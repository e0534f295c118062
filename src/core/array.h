/* array.h: growable arrays and the counting sort. */
#ifndef TG_ARRAY_H
#define TG_ARRAY_H

#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

/* Resizes array p (an lvalue) to n elements; on failure returns -1 from
 * the function that uses it, p as it was. */
#define TG_RESIZE(p, n)                                                                       \
    do {                                                                                      \
        void *q_ = realloc((p), (size_t)(n) * sizeof *(p));                                   \
        if (!q_)                                                                              \
            return -1;                                                                        \
        (p) = q_;                                                                             \
    } while (0)

/* The first k in [0, n) with a[k] >= v, or n (a ascending). */
static inline int tg_first_at_least(const int32_t *a, int n, int32_t v)
{
    int lo = 0, hi = n;
    while (lo < hi) {
        const int mid = lo + (hi - lo) / 2;
        if (a[mid] < v)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}


int tg_grow(void **p, size_t *cap, size_t n, size_t sz); /* room for n of size sz, doubling */
/* Counting sort: the i in [0, n) with key[i] >= 0, by key (ascending i within
 * a key), into out; start (nkeys + 1 entries) gets each key's offset in out. */
void tg_bucket(const int32_t *key, int n, long nkeys, int32_t *start, int32_t *out);

#endif
