/* array.c: growable arrays and the counting sort. */
#include "array.h"
#include <string.h>

int tg_grow(void **p, size_t *cap, size_t n, size_t sz)
{
    if (n <= *cap)
        return 0;
    size_t c = *cap ? *cap : 1024;
    while (c < n)
        c *= 2;
    void *np = realloc(*p, c * sz);
    if (!np)
        return -1;
    *p = np;
    *cap = c;
    return 0;
}

void tg_bucket(const int32_t *key, int n, long nkeys, int32_t *start, int32_t *out)
{
    memset(start, 0, (size_t)(nkeys + 1) * sizeof *start);
    for (int i = 0; i < n; i++)
        if (key[i] >= 0)
            start[key[i] + 1]++;
    for (long k = 0; k < nkeys; k++)
        start[k + 1] += start[k];
    for (int i = 0; i < n; i++) /* stable: i ascending within a key */
        if (key[i] >= 0)
            out[start[key[i]]++] = i;
    for (long k = nkeys; k > 0; k--)
        start[k] = start[k - 1];
    start[0] = 0;
}
