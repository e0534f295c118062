/* hgrid.h: a coarse hash grid of spheres for overlap queries while placing
 * clusters (insertion, and the benchmark's stacked beds): a head per cell
 * and a next per sphere. Cells must be at least one sphere diameter, so
 * that the 27 cells around a point hold every sphere that can touch it;
 * points outside the box are clamped into its border cells. */
#ifndef TG_HGRID_H
#define TG_HGRID_H

typedef struct tg_hgrid {
    double lo[3], cell;
    int dim[3];
    int *head, *next, n, cap;
    double *x; /* 4 per sphere: x y z r */
} tg_hgrid;

/* A grid with cells of size cell over the box [lo, hi] plus one cell on every side. */
int tg_hgrid_init(tg_hgrid *g, double cell, const double lo[3], const double hi[3]);
void tg_hgrid_free(tg_hgrid *g);
int tg_hgrid_add(tg_hgrid *g, const double p[3], double r);
/* 1 if a sphere (p, r) overlaps one in the grid (centre distance < sum of radii) */
int tg_hgrid_overlaps(const tg_hgrid *g, const double p[3], double r);
/* the largest r + r' - d over the spheres in the 27 cells around p, -1e300 if none */
double tg_hgrid_max_overlap(const tg_hgrid *g, const double p[3], double r);

#endif
