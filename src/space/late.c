/* late.c: the late contacts' lists (late.h). */
#include "late.h"
#include "core/array.h"
#include <stdlib.h>
#include <string.h>

int tg_late_grow(tg_latelist *l, size_t n)
{
    if (n <= l->cap)
        return 0;
    size_t c = l->cap ? l->cap : 64;
    while (c < n)
        c *= 2;
#define LR(f, k) TG_RESIZE(l->f, c * (k))
    LR(q, 1); LR(xi, 3); LR(rec, 3); LR(rpt, 3); LR(touch, 1);
#undef LR
    l->cap = c;
    return 0;
}

int tg_late_lists(tg_late *L, int n)
{
    if (n <= L->nlist)
        return 0;
    tg_latelist *c = realloc(L->cur, (size_t)n * sizeof *c);
    if (!c)
        return -1;
    L->cur = c;
    tg_latelist *o = realloc(L->old, (size_t)n * sizeof *o);
    if (!o)
        return -1;
    L->old = o;
    memset(c + L->nlist, 0, (size_t)(n - L->nlist) * sizeof *c);
    memset(o + L->nlist, 0, (size_t)(n - L->nlist) * sizeof *o);
    L->nlist = n;
    return 0;
}

int tg_late_clear(tg_late *L, int nq)
{
    const size_t n = (size_t)(nq > 0 ? nq : 0) + 1;
    if (n > L->hcap) { /* hit and slot: one capacity */
        TG_RESIZE(L->hit, n);
        TG_RESIZE(L->slot, n);
        L->hcap = n;
    }
    if (tg_late_lists(L, 1))
        return -1;
    memset(L->hit, 0, n);
    for (int t = 0; t < L->nlist; t++)
        L->cur[t].n = L->old[t].n = 0;
    L->n = 0;
    if (L->flag)
        memset(L->flag, 0, L->fcap);
    return 0;
}

int tg_late_get(const tg_late *L, int nq, int32_t *q, double *xi)
{
    int n = 0;
    for (int p = 0; p < nq && L->n > 0; p++)
        if (L->hit[p]) {
            if (q) {
                q[n] = p;
                memcpy(xi + 3 * (size_t)n, tg_late_xi(L, p), 3 * sizeof *xi);
            }
            n++;
        }
    return n;
}

int tg_late_set(tg_late *L, int nq, int n, const int32_t *q, const double *xi)
{
    if (tg_late_clear(L, nq) || tg_late_grow(&L->cur[0], (size_t)n))
        return -1;
    tg_latelist *l = &L->cur[0];
    for (int k = 0; k < n; k++) {
        l->q[k] = q[k];
        memcpy(l->xi + 3 * (size_t)k, xi + 3 * (size_t)k, 3 * sizeof *xi);
        L->hit[q[k]] = 1;
        L->slot[q[k]] = (int64_t)k << 8;
        /* the flags are for this pass's sums: none before the next */
    }
    l->n = n;
    L->n = n;
    return 0;
}

void tg_late_free(tg_late *L)
{
    for (int t = 0; t < L->nlist; t++)
        for (int k = 0; k < 2; k++) {
            tg_latelist *l = k ? &L->old[t] : &L->cur[t];
            free(l->q); free(l->xi); free(l->rec); free(l->rpt); free(l->touch);
        }
    free(L->cur); free(L->old); free(L->hit); free(L->slot); free(L->flag);
    memset(L, 0, sizeof *L);
}
