/* hgrid.c: the placing grid of hgrid.h. */
#include "hgrid.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

int tg_hgrid_init(tg_hgrid *g, double cell, const double lo[3], const double hi[3])
{
    memset(g, 0, sizeof *g);
    g->cell = cell;
    size_t nc = 1;
    for (int d = 0; d < 3; d++) {
        g->lo[d] = lo[d] - cell;
        g->dim[d] = (int)((hi[d] - lo[d] + 2 * cell) / cell) + 1;
        nc *= (size_t)g->dim[d];
    }
    g->head = malloc(nc * sizeof *g->head);
    if (!g->head)
        return -1;
    for (size_t k = 0; k < nc; k++)
        g->head[k] = -1;
    return 0;
}

void tg_hgrid_free(tg_hgrid *g)
{
    free(g->head);
    free(g->next);
    free(g->x);
    memset(g, 0, sizeof *g);
}

static int cell_of(const tg_hgrid *g, const double p[3], int c[3])
{
    for (int d = 0; d < 3; d++) {
        c[d] = (int)floor((p[d] - g->lo[d]) / g->cell);
        if (c[d] < 0) c[d] = 0;
        if (c[d] >= g->dim[d]) c[d] = g->dim[d] - 1;
    }
    return (c[2] * g->dim[1] + c[1]) * g->dim[0] + c[0];
}

int tg_hgrid_add(tg_hgrid *g, const double p[3], double r)
{
    if (g->n == g->cap) {
        int cap = g->cap ? 2 * g->cap : 4096;
        int *nn = realloc(g->next, (size_t)cap * sizeof *nn);
        if (!nn) return -1;
        g->next = nn;
        double *nx = realloc(g->x, 4 * (size_t)cap * sizeof *nx);
        if (!nx) return -1;
        g->x = nx;
        g->cap = cap;
    }
    int c[3];
    int id = cell_of(g, p, c);
    memcpy(g->x + 4 * g->n, p, 3 * sizeof *p);
    g->x[4 * g->n + 3] = r;
    g->next[g->n] = g->head[id];
    g->head[id] = g->n++;
    return 0;
}

/* The worst of the 27 cells around p: with stop_at_touch, 1 at the first
 * sphere closer than r + r' (and *worst untouched), else the largest
 * overlap in *worst. */
static int scan(const tg_hgrid *g, const double p[3], double r, int stop_at_touch, double *worst)
{
    int c[3];
    cell_of(g, p, c);
    for (int z = c[2] - 1; z <= c[2] + 1; z++)
        for (int y = c[1] - 1; y <= c[1] + 1; y++)
            for (int x = c[0] - 1; x <= c[0] + 1; x++) {
                if (x < 0 || y < 0 || z < 0 || x >= g->dim[0] || y >= g->dim[1] || z >= g->dim[2])
                    continue;
                for (int k = g->head[(z * g->dim[1] + y) * g->dim[0] + x]; k >= 0; k = g->next[k]) {
                    const double *q = g->x + 4 * k;
                    double dx = q[0] - p[0], dy = q[1] - p[1], dz = q[2] - p[2], rr = q[3] + r;
                    double d2 = dx * dx + dy * dy + dz * dz;
                    if (stop_at_touch) {
                        if (d2 < rr * rr)
                            return 1;
                    } else {
                        double ov = rr - sqrt(d2);
                        if (ov > *worst)
                            *worst = ov;
                    }
                }
            }
    return 0;
}

int tg_hgrid_overlaps(const tg_hgrid *g, const double p[3], double r)
{
    return scan(g, p, r, 1, NULL);
}

double tg_hgrid_max_overlap(const tg_hgrid *g, const double p[3], double r)
{
    double worst = -1e300;
    scan(g, p, r, 0, &worst);
    return worst;
}
